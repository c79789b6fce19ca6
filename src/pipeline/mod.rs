//! The one pipeline the explorer, the command line and the figures all drive: scenario →
//! surface → quasistatic curve → fitted model → damped model → drive-level runs → spectra.
//!
//! - [`stages`]: what each stage computes, as plain functions;
//! - [`keys`]: what each stage depends on, one key type per stage;
//! - [`cache`]: the bounded least-recently-used cache each stage keeps;
//! - [`Pipeline`] (here): the stages chained once, each served from its cache when its key is
//!   unchanged, so that a sweep change reuses the curve and a drive-level change reuses the
//!   damped model. Every stage that runs reports its wall time through the [`Monitor`]
//!   ([`Monitor::timed`], stage names in [`stage`]).

pub mod cache;
pub mod damping;
pub mod ground;
pub mod keys;
pub mod stages;

use std::sync::Arc;

use rayon::prelude::*;

use crate::contact::{CurvePlan, CurveRun, compute_curve, plan_curve, solve_planned};
use crate::dynamics::{Decoupling, LevelForces, LevelRun, level_forces};
use crate::error::Result;
use crate::monitor::Monitor;
use crate::scenario::Scenario;
use crate::spectra::{
    ForceSpectra, LevelSpectra, SpectraOptions, force_spectra, level_spectra as level_spectra_of,
};
use crate::surface::Surface;

pub use cache::Recent;
pub use damping::{DampedModel, DampingReport, DampingRule, DynamicsRun, damp_model};
pub use ground::{FlatPunchKey, GroundFacts, flat_punch_stiffness_n_per_m};
pub use keys::{Basis, BasisKey, CurveKey, DampKey, FitKey, LevelKey, SpectraKey, SurfaceKey};
pub use stages::{
    DriveSettings, DynamicModel, FittedModel, build_surface, curve_options, fit_model,
    fit_model_with, import_options, model_from_units, run_level, run_levels,
    scenario_contact_modulus_pa, spectra_of_runs,
};

/// The stage names timings are recorded under.
pub mod stage {
    /// Building the surface.
    pub const SURFACE: &str = "surface";
    /// Solving the quasistatic curve (or reading a given one).
    pub const CURVE: &str = "curve";
    /// Fitting the model to the curve (or mounting a given unit set).
    pub const FIT: &str = "fit";
    /// Solving the flat punch K_h of the footprint (single spring on a radiating ground).
    pub const FLAT_PUNCH: &str = "flat punch";
    /// Resolving the damping.
    pub const DAMPING: &str = "damping";
    /// Running the drive levels.
    pub const LEVELS: &str = "levels";
    /// The spectra of the runs.
    pub const SPECTRA: &str = "spectra";
}

/// How many values each stage's cache keeps.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Capacity {
    /// Surfaces, curves, fitted and damped models.
    pub models: usize,
    /// Level runs with their time series, and their spectra (a run of the 12 s sweep holds
    /// about 1 MB).
    pub runs: usize,
    /// Level summaries (a fifth of a run: the acceleration series and the spectra).
    pub summaries: usize,
}

impl Default for Capacity {
    /// Enough for one scenario and a few of its variants.
    fn default() -> Self {
        Capacity {
            models: 12,
            runs: 12,
            summaries: 12,
        }
    }
}

/// Curve plans kept for [`Pipeline::planned_curve`]: the current scenario's and the one
/// before (a plan at 5 mm holds about 3 MB of coarse pressures).
const PLANS_KEPT: usize = 2;

/// A surface and its curve, as the curve stage hands them on.
#[derive(Debug, Clone)]
pub struct StagedCurve {
    /// What the curve depends on.
    pub key: CurveKey,
    /// The surface.
    pub surface: Arc<Surface>,
    /// The curve with the work it took.
    pub run: Arc<CurveRun>,
    /// The contact modulus E* it was solved with, in Pa.
    pub contact_modulus_pa: f64,
}

/// What the dynamics stages are asked for: a scenario, what its model stands on, how it is
/// damped and which drive levels to run.
#[derive(Debug, Clone)]
pub struct DynamicsRequest<'a> {
    /// The scenario.
    pub scenario: &'a Scenario,
    /// What the model stands on.
    pub basis: Basis,
    /// How the damping is set (an automatic damping at its own search level).
    pub rule: DampingRule,
    /// The drive levels to run, in % (they do not change the damping).
    pub levels_pct: &'a [f64],
}

impl<'a> DynamicsRequest<'a> {
    /// Every drive level of `scenario` on its solved curve, damped as it says.
    pub fn of(scenario: &'a Scenario) -> Self {
        DynamicsRequest {
            scenario,
            basis: Basis::Solved,
            rule: DampingRule::of(scenario),
            levels_pct: &scenario.drive_levels_pct,
        }
    }

    /// The same request on another basis.
    pub fn on(self, basis: Basis) -> Self {
        DynamicsRequest { basis, ..self }
    }

    /// The same request with another damping rule.
    pub fn damped_by(self, rule: DampingRule) -> Self {
        DynamicsRequest { rule, ..self }
    }

    /// The same request for other drive levels.
    pub fn at_levels(self, levels_pct: &'a [f64]) -> Self {
        DynamicsRequest { levels_pct, ..self }
    }
}

/// What the dynamics stages produce, shared with the caches.
#[derive(Debug, Clone)]
pub struct StagedDynamics {
    /// The drive settings the runs used.
    pub settings: DriveSettings,
    /// The fitted model (and its fit).
    pub fitted: Arc<FittedModel>,
    /// The model as run, with its damping.
    pub damped: Arc<DampedModel>,
    /// One run per requested level, in the request's order.
    pub runs: Vec<Arc<LevelRun>>,
    /// Their spectra.
    pub spectra: Vec<Arc<LevelSpectra>>,
}

/// What is kept of one drive level once its other time series are dropped: its contact
/// report, its spectra and the plate acceleration (for windows placed later).
#[derive(Debug, Clone, PartialEq)]
pub struct LevelSummary {
    /// Drive level in %.
    pub level_pct: f64,
    /// Loss of contact during the run.
    pub decoupling: Decoupling,
    /// Sample rate of the acceleration, in Hz.
    pub sample_rate_hz: f64,
    /// Plate acceleration in m/s².
    pub acceleration_m_per_s2: Vec<f64>,
    /// The level's spectra.
    pub spectra: Arc<LevelSpectra>,
    /// The forces' report (docs/model.md#forces), the stroke against the scenario's limit.
    pub forces: LevelForces,
    /// The spectra of the force series over the swept band.
    pub force_spectra: ForceSpectra,
}

impl LevelSummary {
    /// The summary of `run` with its `spectra`, the stroke compared with `stroke_limit_m`.
    fn of(
        run: &LevelRun,
        spectra: Arc<LevelSpectra>,
        settings: &DriveSettings,
        stroke_limit_m: f64,
    ) -> Result<Self> {
        Ok(LevelSummary {
            level_pct: run.level_pct,
            decoupling: run.decoupling,
            sample_rate_hz: run.sample_rate_hz,
            acceleration_m_per_s2: run.acceleration_m_per_s2.clone(),
            spectra,
            forces: level_forces(run, stroke_limit_m)?,
            force_spectra: force_spectra(run, &settings.sweep),
        })
    }
}

/// What the dynamics stages produce when only level summaries are wanted.
#[derive(Debug, Clone)]
pub struct StagedSummaries {
    /// The fitted model (and its fit).
    pub fitted: Arc<FittedModel>,
    /// The model as run, with its damping.
    pub damped: Arc<DampedModel>,
    /// One summary per requested level, in the request's order.
    pub levels: Vec<Arc<LevelSummary>>,
}

impl StagedDynamics {
    /// The results as owned values (copied only where a cache still shares them).
    pub fn into_run(self) -> DynamicsRun {
        DynamicsRun {
            fitted: Arc::unwrap_or_clone(self.fitted),
            damped: Arc::unwrap_or_clone(self.damped),
            runs: self.runs.into_iter().map(Arc::unwrap_or_clone).collect(),
            spectra: self.spectra.into_iter().map(Arc::unwrap_or_clone).collect(),
        }
    }
}

/// The staged pipeline: every stage behind its own bounded cache.
#[derive(Debug)]
pub struct Pipeline {
    surfaces: Recent<SurfaceKey, Arc<Surface>>,
    curves: Recent<CurveKey, Arc<CurveRun>>,
    plans: Recent<CurveKey, Arc<CurvePlan>>,
    fits: Recent<FitKey, Arc<FittedModel>>,
    flat_punches: Recent<FlatPunchKey, f64>,
    damped: Recent<DampKey, Arc<DampedModel>>,
    runs: Recent<LevelKey, Arc<LevelRun>>,
    spectra: Recent<SpectraKey, Arc<LevelSpectra>>,
    summaries: Recent<SpectraKey, Arc<LevelSummary>>,
}

impl Default for Pipeline {
    fn default() -> Self {
        Self::with_capacity(Capacity::default())
    }
}

impl Pipeline {
    /// A pipeline with empty caches of the default capacity.
    pub fn new() -> Self {
        Self::default()
    }

    /// A pipeline with empty caches of `capacity`.
    pub fn with_capacity(capacity: Capacity) -> Self {
        Pipeline {
            surfaces: Recent::with_capacity(capacity.models),
            curves: Recent::with_capacity(capacity.models),
            plans: Recent::with_capacity(PLANS_KEPT),
            fits: Recent::with_capacity(capacity.models),
            flat_punches: Recent::with_capacity(capacity.models),
            damped: Recent::with_capacity(capacity.models),
            runs: Recent::with_capacity(capacity.runs),
            spectra: Recent::with_capacity(capacity.runs),
            summaries: Recent::with_capacity(capacity.summaries),
        }
    }

    /// The surface of scenario `s`.
    pub fn surface(&mut self, s: &Scenario, monitor: &Monitor) -> Result<Arc<Surface>> {
        self.surfaces.get_or_try(s.surface.clone(), || {
            monitor.timed(stage::SURFACE, || build_surface(&s.surface).map(Arc::new))
        })
    }

    /// The surface and force–displacement curve of scenario `s`, solved from its kept plan
    /// ([`Pipeline::planned_curve`]) if there is one: the same curve to the last bit.
    pub fn curve(&mut self, s: &Scenario, monitor: &Monitor) -> Result<StagedCurve> {
        let contact_modulus_pa = scenario_contact_modulus_pa(s)?;
        let surface = self.surface(s, monitor)?;
        let key = CurveKey::of(s);
        let plans = &mut self.plans;
        let run = self.curves.get_or_try(key.clone(), || {
            monitor.timed(stage::CURVE, || {
                match plans.get(&key) {
                    Some(plan) => solve_planned(&surface, &plan, monitor),
                    None => compute_curve(&surface, contact_modulus_pa, &curve_options(s), monitor),
                }
                .map(Arc::new)
            })
        })?;
        Ok(StagedCurve {
            key,
            surface,
            run,
            contact_modulus_pa,
        })
    }

    /// The plan of scenario `s`'s curve as a curve of its own: the planned points on the
    /// planning grid (its surface coarsened, [`CurvePlan`]), kept so that a later
    /// [`Pipeline::curve`] of `s` skips the plan. Its key is the curve's own: whatever is
    /// cached under it must tell the two apart.
    pub fn planned_curve(&mut self, s: &Scenario, monitor: &Monitor) -> Result<StagedCurve> {
        let contact_modulus_pa = scenario_contact_modulus_pa(s)?;
        let surface = self.surface(s, monitor)?;
        let key = CurveKey::of(s);
        let plan = self.plans.get_or_try(key.clone(), || {
            monitor.timed(stage::CURVE, || {
                plan_curve(&surface, contact_modulus_pa, &curve_options(s), monitor).map(Arc::new)
            })
        })?;
        Ok(StagedCurve {
            key,
            surface: Arc::new(plan.coarse_surface.clone()),
            run: Arc::new(plan.planned.clone()),
            contact_modulus_pa,
        })
    }

    /// The model of the request, fitted to (or mounted on) its basis.
    pub fn fitted(
        &mut self,
        request: &DynamicsRequest,
        monitor: &Monitor,
    ) -> Result<Arc<FittedModel>> {
        let s = request.scenario;
        let key = FitKey::of(s, &request.basis);
        if let Some(fitted) = self.fits.get(&key) {
            return Ok(fitted);
        }
        let flat_punch = match (&request.basis, ground::needs_flat_punch(s)) {
            (Basis::Units(_), _) | (_, false) => None,
            _ => Some(self.flat_punch(s, monitor)?),
        };
        let fitted = match &request.basis {
            Basis::Solved => {
                let curve = self.curve(s, monitor)?;
                monitor.timed(stage::FIT, || {
                    fit_model_with(s, &curve.run.curve, flat_punch)
                })
            }
            Basis::Curve(curve) => {
                monitor.timed(stage::FIT, || fit_model_with(s, curve, flat_punch))
            }
            Basis::Units(units) => monitor.timed(stage::FIT, || model_from_units(s, units)),
        }
        .map(Arc::new)?;
        self.fits.insert(key, fitted.clone());
        Ok(fitted)
    }

    /// K_h of scenario `s`: the flat punch of its footprint on its grid
    /// (docs/model.md#single-spring-and-radiation), solved once per grid and contact modulus.
    pub fn flat_punch(&mut self, s: &Scenario, monitor: &Monitor) -> Result<f64> {
        self.flat_punch_of(FlatPunchKey::of(s), monitor)
    }

    /// K_h of the footprint `key` describes, solved once per grid and contact modulus: a
    /// change of the surface's heights reuses it.
    pub fn flat_punch_of(&mut self, key: FlatPunchKey, monitor: &Monitor) -> Result<f64> {
        self.flat_punches.get_or_try(key, || {
            monitor.timed(stage::FLAT_PUNCH, || {
                flat_punch_stiffness_n_per_m(&key, monitor)
            })
        })
    }

    /// The fitted and the damped model of the request.
    pub fn damped(
        &mut self,
        request: &DynamicsRequest,
        monitor: &Monitor,
    ) -> Result<(Arc<FittedModel>, Arc<DampedModel>, DampKey)> {
        let s = request.scenario;
        let settings = DriveSettings::of(s)?;
        let fitted = self.fitted(request, monitor)?;
        let key = DampKey {
            fit: FitKey::of(s, &request.basis),
            rule: request.rule,
            settings,
        };
        let damped = self.damped.get_or_try(key.clone(), || {
            monitor.timed(stage::DAMPING, || {
                damp_model(&fitted, request.rule, &settings, monitor).map(Arc::new)
            })
        })?;
        Ok((fitted, damped, key))
    }

    /// Every stage of the request: the models, the runs of its levels (the missing ones in
    /// parallel) and their spectra with `options`.
    pub fn dynamics(
        &mut self,
        request: &DynamicsRequest,
        options: &SpectraOptions,
        monitor: &Monitor,
    ) -> Result<StagedDynamics> {
        let settings = DriveSettings::of(request.scenario)?;
        let (fitted, damped, damp_key) = self.damped(request, monitor)?;
        let keys = level_keys(&damp_key, request.levels_pct);
        let runs = level_runs(&mut self.runs, &keys, &damped.model, &settings, monitor)?;
        let spectra = level_spectra(&mut self.spectra, &keys, &runs, &settings, options, monitor)?;
        Ok(StagedDynamics {
            settings,
            fitted,
            damped,
            runs,
            spectra,
        })
    }

    /// The models of the request and a summary of each of its levels: cached summaries reused,
    /// the others run (in parallel) and summarised, their time series then dropped.
    pub fn summaries(
        &mut self,
        request: &DynamicsRequest,
        options: &SpectraOptions,
        monitor: &Monitor,
    ) -> Result<StagedSummaries> {
        crate::scenario::validate_levels(request.levels_pct)?;
        let settings = DriveSettings::of(request.scenario)?;
        let (fitted, damped, damp_key) = self.damped(request, monitor)?;
        let keys = level_keys(&damp_key, request.levels_pct);
        let Pipeline {
            runs,
            spectra,
            summaries,
            ..
        } = self;
        let levels = summaries.get_many_or_try(&spectra_keys(&keys, options), |missing| {
            let missing: Vec<LevelKey> = missing.iter().map(|&k| keys[k].clone()).collect();
            let made_runs = level_runs(runs, &missing, &damped.model, &settings, monitor)?;
            let made_spectra =
                level_spectra(spectra, &missing, &made_runs, &settings, options, monitor)?;
            let stroke_limit_m = request.scenario.vibrator.stroke_limit_m;
            made_runs
                .par_iter()
                .zip(made_spectra)
                .map(|(run, spectra)| {
                    LevelSummary::of(run, spectra, &settings, stroke_limit_m).map(Arc::new)
                })
                .collect()
        })?;
        Ok(StagedSummaries {
            fitted,
            damped,
            levels,
        })
    }
}

/// The runs of `keys` through `cache`: cached ones reused, the others run in parallel.
fn level_runs(
    cache: &mut Recent<LevelKey, Arc<LevelRun>>,
    keys: &[LevelKey],
    model: &DynamicModel,
    settings: &DriveSettings,
    monitor: &Monitor,
) -> Result<Vec<Arc<LevelRun>>> {
    let levels: Vec<f64> = keys.iter().map(|k| k.level_pct).collect();
    crate::scenario::validate_levels(&levels)?;
    cache.get_many_or_try(keys, |missing| {
        monitor.timed(stage::LEVELS, || {
            missing
                .par_iter()
                .map(|&k| run_level(model, settings, levels[k], monitor).map(Arc::new))
                .collect()
        })
    })
}

/// The spectra of `runs` (run `k` has key `keys[k]`) through `cache`: cached ones reused, the
/// others computed in parallel.
fn level_spectra(
    cache: &mut Recent<SpectraKey, Arc<LevelSpectra>>,
    keys: &[LevelKey],
    runs: &[Arc<LevelRun>],
    settings: &DriveSettings,
    options: &SpectraOptions,
    monitor: &Monitor,
) -> Result<Vec<Arc<LevelSpectra>>> {
    cache.get_many_or_try(&spectra_keys(keys, options), |missing| {
        monitor.timed(stage::SPECTRA, || {
            missing
                .par_iter()
                .map(|&k| level_spectra_of(&runs[k], &settings.sweep, options).map(Arc::new))
                .collect()
        })
    })
}

/// The run key of each level on the damped model of `damp`.
fn level_keys(damp: &DampKey, levels_pct: &[f64]) -> Vec<LevelKey> {
    levels_pct
        .iter()
        .map(|&level_pct| LevelKey {
            damp: damp.clone(),
            level_pct,
        })
        .collect()
}

/// The spectra key of each run key with `options`.
fn spectra_keys(keys: &[LevelKey], options: &SpectraOptions) -> Vec<SpectraKey> {
    keys.iter()
        .map(|level| SpectraKey {
            level: level.clone(),
            options: *options,
        })
        .collect()
}

/// Surface and force–displacement curve of a scenario, solved once.
pub fn surface_and_curve(scenario: &Scenario, monitor: &Monitor) -> Result<(Surface, CurveRun)> {
    let curve = Pipeline::new().curve(scenario, monitor)?;
    Ok((
        Arc::unwrap_or_clone(curve.surface),
        Arc::unwrap_or_clone(curve.run),
    ))
}

/// Every dynamics stage of a request, once, with owned results.
pub fn run_dynamics_once(
    request: &DynamicsRequest,
    options: &SpectraOptions,
    monitor: &Monitor,
) -> Result<DynamicsRun> {
    let staged = Pipeline::new().dynamics(request, options, monitor)?;
    Ok(staged.into_run())
}

/// The whole dynamics stage of a scenario on `curve` with the default spectral options.
pub fn run_dynamics(
    scenario: &Scenario,
    curve: &crate::contact::ForceDisplacement,
    monitor: &Monitor,
) -> Result<DynamicsRun> {
    let request = DynamicsRequest::of(scenario).on(Basis::Curve(Arc::new(curve.clone())));
    run_dynamics_once(&request, &SpectraOptions::default(), monitor)
}

#[cfg(test)]
mod tests;
