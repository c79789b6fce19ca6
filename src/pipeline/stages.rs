//! What each stage of the pipeline computes, as plain functions: the surface, the contact
//! modulus and curve options, the fitted model, its damping, the level runs and their spectra.
//! [`super::Pipeline`] chains them behind their caches.

use rayon::prelude::*;

use crate::contact::{ContactSolver, CurveOptions, ForceDisplacement};
use crate::dynamics::sweep::DAMPING_SEARCH_LEVEL_RANGE_PCT;
use crate::dynamics::winkler::fit_units;
use crate::dynamics::{
    self, AutoDamping, Drive, LevelRun, RunOptions, SingleSpring, Sweep, Unit, Winkler, WinklerFit,
    WinklerFitOptions,
};
use crate::error::{Error, Result, require_in_range, require_positive};
use crate::material::contact_modulus_pa;
use crate::monitor::Monitor;
use crate::resources::ensure_fits;
use crate::scenario::{Damping, ModelKind, Scenario, SurfaceKind, SurfaceSpec, validate_levels};
use crate::spectra::{LevelSpectra, SpectraOptions, level_spectra};
use crate::surface::import::{ImportOptions, import_surface};
use crate::surface::{Surface, paper_profile};

/// Refuse a grid whose surface and solver would not fit in memory, before building it.
fn ensure_grid_fits(rows: usize, cols: usize) -> Result<()> {
    let cells = (rows as u64).saturating_mul(cols as u64);
    let needed = cells.saturating_mul(8) + ContactSolver::memory_estimate_bytes(rows, cols);
    ensure_fits(
        || format!("a contact grid of {rows} x {cols} cells"),
        needed,
    )
}

/// Build the surface a scenario describes.
pub fn build_surface(spec: &SurfaceSpec) -> Result<Surface> {
    spec.validate()?;
    match spec.kind {
        SurfaceKind::ProfileA | SurfaceKind::ProfileB | SurfaceKind::ProfileC => {
            let (rows, cols) = spec.grid_shape();
            ensure_grid_fits(rows, cols)?;
            let profile = spec.kind.paper_profile().ok_or_else(|| {
                Error::invalid(
                    "surface.kind",
                    format!("{:?}", spec.kind),
                    "a paper profile",
                )
            })?;
            paper_profile(
                profile,
                spec.seed,
                rows,
                cols,
                spec.grid_spacing_m,
                spec.lowpass_cutoff_m,
                spec.max_height_m,
            )
        }
        SurfaceKind::Flat => {
            let (rows, cols) = spec.grid_shape();
            ensure_grid_fits(rows, cols)?;
            Surface::flat(rows, cols, spec.grid_spacing_m)
        }
        SurfaceKind::PowerLaw => {
            let side = 2 * (spec.power_law_alpha_m / spec.grid_spacing_m).round() as usize + 1;
            ensure_grid_fits(side, side)?;
            Surface::power_law(
                spec.power_law_exponent,
                spec.power_law_alpha_m,
                spec.grid_spacing_m,
            )
        }
        SurfaceKind::Imported => {
            let path = spec
                .imported_path
                .as_deref()
                .ok_or_else(|| Error::invalid("surface.imported_path", "none", "a surface file"))?;
            let surface = import_surface(path, &import_options(spec))?.surface;
            ensure_grid_fits(surface.rows(), surface.cols())?;
            Ok(surface)
        }
    }
}

/// How a scenario's imported surface is prepared (docs/model.md#measured-surfaces).
pub fn import_options(spec: &SurfaceSpec) -> ImportOptions {
    ImportOptions {
        grid_spacing_m: spec.grid_spacing_m,
        pixel_m: spec.imported_pixel_m,
        footprint_m: [spec.length_x_m, spec.length_y_m],
        crop_m: spec.imported_crop_m,
        remove_tilt: spec.imported_remove_tilt,
    }
}

/// The contact modulus E* of the scenario's soil and plate, in Pa.
pub fn scenario_contact_modulus_pa(scenario: &Scenario) -> Result<f64> {
    scenario.soil.validate("soil")?;
    scenario.plate.validate("plate")?;
    Ok(contact_modulus_pa(&scenario.soil, &scenario.plate))
}

/// Curve options from a scenario.
pub fn curve_options(scenario: &Scenario) -> CurveOptions {
    CurveOptions {
        max_force_n: scenario.curve.max_force_n,
        steps: scenario.curve.steps,
        max_coarse_factor: 4,
        ..CurveOptions::default()
    }
}

// ---- The dynamics stages (docs/model.md#the-sweep to docs/model.md#spectra): curve → model →
// drive levels → spectra. ----
//
// Split so that each change redoes only what it must: a new curve refits the model
// ([`fit_model`]); new damping, sweep or damping search level re-resolves the damping
// ([`damp_model`]); new drive levels rerun only those levels ([`run_levels`]); the spectra of
// a run ([`spectra_of_runs`]) depend on the run alone.

/// The dynamic model of a scenario.
#[derive(Debug, Clone, PartialEq)]
pub enum DynamicModel {
    /// The plate on one nonlinear spring (docs/model.md#single-nonlinear-spring).
    SingleSpring(SingleSpring),
    /// The plate on a Winkler unit set (docs/model.md#winkler-multispring).
    Winkler(Winkler),
}

impl DynamicModel {
    /// Static displacement x_s in m.
    pub fn static_displacement_m(&self) -> f64 {
        match self {
            DynamicModel::SingleSpring(m) => m.static_displacement_m(),
            DynamicModel::Winkler(m) => m.static_displacement_m(),
        }
    }

    /// Number of contact units (1 for the single spring).
    pub fn unit_count(&self) -> usize {
        match self {
            DynamicModel::SingleSpring(_) => 1,
            DynamicModel::Winkler(m) => m.unit_count(),
        }
    }

    /// The model's name as the command line spells it.
    pub fn name(&self) -> &'static str {
        match self {
            DynamicModel::SingleSpring(_) => "spring",
            DynamicModel::Winkler(_) => "winkler",
        }
    }
}

/// A model with its masses, loads and contact springs set, before its damping is resolved.
#[derive(Debug, Clone, PartialEq)]
pub struct FittedModel {
    /// The model (damping as given; zero for an automatic damping still to be found).
    pub model: DynamicModel,
    /// The Winkler fit, when the units were fitted to a curve.
    pub fit: Option<WinklerFit>,
}

/// Fit the scenario's model to a curve: the single spring stands on the curve itself; the
/// Winkler units are fitted to it (docs/model.md#winkler-multispring) over the loads
/// F_s ± F_max.
pub fn fit_model(scenario: &Scenario, curve: &ForceDisplacement) -> Result<FittedModel> {
    let loads = &scenario.loads;
    let plate_mass_kg = scenario.vibrator.plate_mass_kg;
    match scenario.model.kind {
        ModelKind::SingleSpring => Ok(FittedModel {
            model: DynamicModel::SingleSpring(SingleSpring::new(
                curve.clone(),
                plate_mass_kg,
                loads.static_force_n,
                0.0,
            )?),
            fit: None,
        }),
        ModelKind::Winkler => {
            let options = WinklerFitOptions::new(
                scenario.model.unit_stiffness_fraction,
                scenario.model.contact_to_ground_stiffness_ratio,
                plate_mass_kg,
                loads.static_force_n,
                loads.max_drive_force_n,
            );
            let fit = fit_units(curve, &options)?;
            let model = Winkler::new(plate_mass_kg, loads.static_force_n, &fit.units)?;
            Ok(FittedModel {
                model: DynamicModel::Winkler(model),
                fit: Some(fit),
            })
        }
    }
}

/// A Winkler model on a given unit set (e.g. read with `--springs`), keeping its dampers.
pub fn model_from_units(scenario: &Scenario, units: &[Unit]) -> Result<FittedModel> {
    Ok(FittedModel {
        model: DynamicModel::Winkler(Winkler::new(
            scenario.vibrator.plate_mass_kg,
            scenario.loads.static_force_n,
            units,
        )?),
        fit: None,
    })
}

/// How the damping of a model is set.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DampingRule {
    /// Found automatically at one declared drive level, whatever levels are run: the single
    /// spring's smallest damping that never lifts off, the Winkler model's that keeps a unit in
    /// contact (docs/model.md#single-nonlinear-spring, docs/model.md#winkler-multispring).
    Auto {
        /// The drive level of the search, in % (`model.damping_search_level_pct`).
        search_level_pct: f64,
    },
    /// This value: N s/m for the single spring, a ground damping ratio for Winkler.
    Value(f64),
    /// Keep the dampers the model already has (a given unit set).
    Keep,
}

impl DampingRule {
    /// The rule a scenario states for its model kind.
    pub fn of(scenario: &Scenario) -> Self {
        let damping = match scenario.model.kind {
            ModelKind::SingleSpring => scenario.model.spring_damping_ns_per_m,
            ModelKind::Winkler => scenario.model.ground_damping_ratio,
        };
        match damping {
            Damping::Auto => DampingRule::Auto {
                search_level_pct: scenario.model.damping_search_level_pct(),
            },
            Damping::Value(v) => DampingRule::Value(v),
        }
    }
}

/// The damping a model ended up with.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct DampingReport {
    /// What the value is: `spring_damping_ns_per_m` or `ground_damping_ratio`.
    pub quantity: &'static str,
    /// The value (for a given unit set, the mean of its units' ratios).
    pub value: f64,
    /// Whether it was found automatically.
    pub automatic: bool,
    /// The drive level the automatic search used, in %.
    pub search_level_pct: Option<f64>,
    /// The automatic search (contact kept or not, runs).
    pub search: Option<AutoDamping>,
}

impl DampingReport {
    /// The report of `value` of `quantity`, found by `search` at its level in % (`None`: given).
    fn new(quantity: &'static str, value: f64, search: Option<(f64, AutoDamping)>) -> Self {
        DampingReport {
            quantity,
            value,
            automatic: search.is_some(),
            search_level_pct: search.map(|(level_pct, _)| level_pct),
            search: search.map(|(_, found)| found),
        }
    }
}

/// A model ready to run, with its damping.
#[derive(Debug, Clone, PartialEq)]
pub struct DampedModel {
    /// The model.
    pub model: DynamicModel,
    /// Its damping.
    pub damping: DampingReport,
}

/// The sweep, drive and integrator settings of a scenario.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DriveSettings {
    /// The sweep.
    pub sweep: Sweep,
    /// Peak driving force at 100 %, in N.
    pub max_drive_force_n: f64,
    /// Integrator settings.
    pub run: RunOptions,
}

impl DriveSettings {
    /// The settings a scenario states.
    pub fn of(scenario: &Scenario) -> Result<Self> {
        let run = scenario.model.run_options();
        run.validate()?;
        Ok(DriveSettings {
            sweep: Sweep::new(&scenario.sweep)?,
            max_drive_force_n: require_positive(
                "loads.max_drive_force_n",
                scenario.loads.max_drive_force_n,
            )?,
            run,
        })
    }

    /// The drive at `level_pct`.
    pub fn drive(&self, level_pct: f64) -> Result<Drive> {
        Drive::new(self.sweep, level_pct, self.max_drive_force_n)
    }
}

/// Resolve the damping of a fitted model by `rule`. An automatic damping is searched at the
/// rule's own declared level, so the damping never depends on the levels that are run.
pub fn damp_model(
    fitted: &FittedModel,
    rule: DampingRule,
    settings: &DriveSettings,
    monitor: &Monitor,
) -> Result<DampedModel> {
    match &fitted.model {
        DynamicModel::SingleSpring(m) => {
            let (value, search) = match rule {
                DampingRule::Value(c) => (c, None),
                DampingRule::Keep => (m.damping_ns_per_m(), None),
                DampingRule::Auto { search_level_pct } => {
                    let drive = search_drive(settings, search_level_pct)?;
                    let found = m.auto_damping(&drive, &settings.run, monitor)?;
                    (found.value, Some((search_level_pct, found)))
                }
            };
            Ok(DampedModel {
                model: DynamicModel::SingleSpring(m.with_damping(value)?),
                damping: DampingReport::new("spring_damping_ns_per_m", value, search),
            })
        }
        DynamicModel::Winkler(m) => {
            let (model, value, search) = match rule {
                DampingRule::Value(z) => (m.with_damping_ratio(z)?, z, None),
                DampingRule::Keep => {
                    let units = m.units();
                    let mean_ratio =
                        units.iter().map(Unit::damping_ratio).sum::<f64>() / units.len() as f64;
                    (m.clone(), mean_ratio, None)
                }
                DampingRule::Auto { search_level_pct } => {
                    let drive = search_drive(settings, search_level_pct)?;
                    let found = m.auto_damping_ratio(&drive, &settings.run, monitor)?;
                    let model = m.with_damping_ratio(found.value)?;
                    (model, found.value, Some((search_level_pct, found)))
                }
            };
            Ok(DampedModel {
                model: DynamicModel::Winkler(model),
                damping: DampingReport::new("ground_damping_ratio", value, search),
            })
        }
    }
}

/// The drive of the automatic damping search, its level checked against
/// [`DAMPING_SEARCH_LEVEL_RANGE_PCT`].
fn search_drive(settings: &DriveSettings, search_level_pct: f64) -> Result<Drive> {
    let [low, high] = DAMPING_SEARCH_LEVEL_RANGE_PCT;
    require_in_range(
        "model.damping_search_level_pct",
        search_level_pct,
        low,
        high,
    )?;
    settings.drive(search_level_pct)
}

/// Run one drive level of a model.
pub fn run_level(
    model: &DynamicModel,
    settings: &DriveSettings,
    level_pct: f64,
    monitor: &Monitor,
) -> Result<LevelRun> {
    let drive = settings.drive(level_pct)?;
    match model {
        DynamicModel::SingleSpring(m) => dynamics::run_level(m, &drive, &settings.run, monitor),
        DynamicModel::Winkler(m) => dynamics::run_level(m, &drive, &settings.run, monitor),
    }
}

/// Run every drive level, in parallel.
pub fn run_levels(
    model: &DynamicModel,
    settings: &DriveSettings,
    levels_pct: &[f64],
    monitor: &Monitor,
) -> Result<Vec<LevelRun>> {
    validate_levels(levels_pct)?;
    levels_pct
        .par_iter()
        .map(|&level| run_level(model, settings, level, monitor))
        .collect()
}

/// The spectra of every run, in parallel.
pub fn spectra_of_runs(
    runs: &[LevelRun],
    settings: &DriveSettings,
    options: &SpectraOptions,
) -> Result<Vec<LevelSpectra>> {
    runs.par_iter()
        .map(|run| level_spectra(run, &settings.sweep, options))
        .collect()
}

/// Everything the dynamics stage produces for a scenario on a curve.
#[derive(Debug, Clone)]
pub struct DynamicsRun {
    /// The fitted model (and its fit).
    pub fitted: FittedModel,
    /// The model as run, with its damping.
    pub damped: DampedModel,
    /// One run per drive level, in the scenario's order.
    pub runs: Vec<LevelRun>,
    /// Their spectra.
    pub spectra: Vec<LevelSpectra>,
}
