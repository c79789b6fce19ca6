//! The explorer's job for the worker: the stages one request runs through — a preview on a
//! coarse grid, then the scenario's own grid, then its variants — with what they reuse from
//! earlier requests through the staged pipeline's caches.

use std::sync::Arc;

use vibrocontact::contact::{CurveOptions, CurveRun, ForceDisplacement, forces_at_displacements};
use vibrocontact::dynamics::Decoupling;
use vibrocontact::dynamics::winkler::static_force_n;
use vibrocontact::error::{Error, Result};
use vibrocontact::monitor::Monitor;
use vibrocontact::pipeline::{
    Capacity, CurveKey, DynamicModel, DynamicsRequest, FlatPunchKey, Pipeline, Recent,
    StagedSummaries,
};
use vibrocontact::scenario::{Scenario, VibratorKind};
use vibrocontact::spectra::{SpectraOptions, window_of, wrapped_phase_deg};
use vibrocontact::surface::Surface;

use super::fault::{self, Fault};
use super::report::vibrator_summary;
use super::results::{
    ContactMap, LevelSpectrum, LevelWindow, Resolution, Results, VariantResults, ViewSettings,
};
use super::worker::{self, Context, Job, Stamped};
use preview::{
    at_resolution, basis_of, plan_preview_spacing_m, planned_resolution, preview_level_count,
    preview_levels, wants_preview,
};

mod field_spectra;
mod forces;
#[cfg(test)]
mod latency;
mod preview;
mod signature;
#[cfg(test)]
mod tests;

/// The explorer's worker.
pub type Worker = worker::Worker<Explorer>;
/// What the explorer's worker reports.
pub type Update = worker::Update<Box<Results>>;

/// Entries kept per kind: the preview and the full resolution of the current scenario, and
/// a preset's variants.
const RECENT_ENTRIES: usize = 12;
/// Level runs kept whole: the last passes' (a preview's two or three and up to nine levels at
/// full resolution), so that the Signature and Field spectra views of a changed receiver need
/// no run again; a 13 s run at 2 kHz holds about 2 MB (ten series of 26 000 samples), so 25 MB
/// in all.
const RECENT_LEVEL_RUNS: usize = 12;
/// Level summaries kept: every level of the preview, the full resolution and the variants
/// (their time series are dropped, so cached levels cost kilobytes, not megabytes).
const RECENT_RUNS: usize = 80;
/// Points per spectrum handed to the charts: groups of about 0.5 Hz over the 72 Hz sweep,
/// finer than a chart column and coarse enough to calm the bin-to-bin scatter.
const MAX_SPECTRUM_POINTS: usize = 150;
/// Where the Fig. 5 window starts unless the view says otherwise: three quarters into the
/// sweep (late, as in the paper), the default of the spectra.
pub const DEFAULT_WINDOW_FRACTION: f64 = 0.75;
/// What the contact map depends on: the curve, whether it is the plan's (on the planning
/// grid, under the full curve's key) and the load it is drawn at.
#[derive(Debug, Clone, PartialEq)]
struct MapKey {
    curve: CurveKey,
    planned: bool,
    load_bits: u64,
}

/// Results of earlier requests that later ones may reuse: the pipeline's stages (the flat-plate
/// reference among them, by grid alone), and the explorer's own (the contact map, the
/// signatures and Fig. 8).
#[derive(Debug)]
pub struct Cache {
    pipeline: Pipeline,
    maps: Recent<MapKey, Arc<ContactMap>>,
    run_views: signature::RunViewCache,
}

impl Default for Cache {
    fn default() -> Self {
        Cache {
            pipeline: Pipeline::with_capacity(Capacity {
                models: RECENT_ENTRIES,
                runs: RECENT_LEVEL_RUNS,
                summaries: RECENT_RUNS,
            }),
            maps: Recent::with_capacity(RECENT_ENTRIES),
            run_views: Recent::with_capacity(RECENT_RUNS),
        }
    }
}

/// A request for the results of one scenario.
#[derive(Debug, Clone)]
pub struct Request {
    /// What to compute.
    pub scenario: Scenario,
    /// How to look at it.
    pub view: ViewSettings,
}

/// The explorer's job: [`compute`] on its cache; `fault` may make it panic on its first
/// request ([`Fault::WorkerPanic`]).
#[derive(Debug)]
pub struct Explorer {
    cache: Cache,
    panic_next: bool,
}

impl Job for Explorer {
    type Request = Request;
    type Output = Box<Results>;

    fn run(&mut self, request: &Request, context: &Context<Box<Results>>) -> Result<()> {
        if std::mem::take(&mut self.panic_next) {
            panic!("injected fault ({}=worker-panic)", fault::VARIABLE);
        }
        compute(
            &request.scenario,
            &request.view,
            context.generation(),
            context.monitor(),
            &mut self.cache,
            &|| context.check().is_err(),
            &|results| context.send(Box::new(results)),
        )
    }

    fn reset(&mut self) {
        self.cache = Cache::default();
    }
}

impl Stamped for Box<Results> {
    fn stamp(&mut self, generation: u64) {
        self.generation = generation;
    }

    fn generation(&self) -> u64 {
        self.generation
    }
}

impl Worker {
    /// Start the explorer's worker thread.
    pub fn spawn(fault: Fault) -> Self {
        Worker::start(Explorer {
            cache: Cache::default(),
            panic_next: fault == Fault::WorkerPanic,
        })
    }

    /// Ask for `scenario`'s results, cancelling whatever runs now. Returns the generation.
    pub fn submit(&mut self, scenario: Scenario, view: ViewSettings) -> u64 {
        self.request(Request { scenario, view })
    }
}

/// Points (mm, kN) of a curve.
fn curve_points(run: &CurveRun) -> Vec<(f64, f64)> {
    let c = &run.curve;
    c.displacement_m()
        .iter()
        .zip(c.force_n())
        .map(|(d, f)| (d * 1e3, f * 1e-3))
        .collect()
}

/// The pressure under the plate at `load_n`, from one solve at the curve's displacement for it,
/// to the curves' criterion (its force within 2e-6 of a 1e-10 solve, about a quarter fewer
/// convolutions than single solves' 1e-6 in f64).
fn contact_map(
    surface: &Surface,
    run: &CurveRun,
    e_star: f64,
    load_n: f64,
    monitor: &Monitor,
) -> Result<ContactMap> {
    let d = run
        .curve
        .displacement_carrying("contact map load", load_n)?;
    let solved = forces_at_displacements(
        surface,
        e_star,
        &[d],
        &CurveOptions::default().tolerance,
        monitor,
    )?;
    Ok(ContactMap {
        rows: surface.rows(),
        cols: surface.cols(),
        heights_mm: surface.heights_m().iter().map(|h| h * 1e3).collect(),
        pressure_mpa: solved
            .final_scaled_pressure
            .iter()
            .map(|p| p * e_star * 1e-6)
            .collect(),
        load_kn: solved.reports[0].force_n * 1e-3,
        contact_fraction: solved.reports[0].contact_fraction,
    })
}

/// Run every stage of `scenario` at each resolution, sending results as they are ready; each
/// pass's wall time is collected through a monitor into [`Results::timings`].
pub fn compute(
    scenario: &Scenario,
    view: &ViewSettings,
    generation: u64,
    monitor: &Monitor,
    cache: &mut Cache,
    newer_waiting: &dyn Fn() -> bool,
    send: &dyn Fn(Results),
) -> Result<()> {
    scenario.validate()?;
    let passes: &[bool] = if wants_preview(scenario) {
        &[true, false]
    } else {
        &[false]
    };
    let mut results = Results::empty(generation, scenario);
    results.window_start_s = view
        .window_start_s
        .unwrap_or(DEFAULT_WINDOW_FRACTION * scenario.sweep.duration_s);
    let mut run = RequestRun {
        cache,
        monitor,
        phases: Monitor::none().with_timings(),
        newer_waiting,
        send,
        results,
    };
    for &preview in passes {
        run.resolution_pass(scenario, preview, view)?;
    }
    run.variants(scenario)
}

/// One request as it runs: where its work is cached, monitored, timed and sent.
struct RequestRun<'a> {
    cache: &'a mut Cache,
    monitor: &'a Monitor,
    /// Collects the wall time of each pass.
    phases: Monitor,
    newer_waiting: &'a dyn Fn() -> bool,
    send: &'a dyn Fn(Results),
    /// What has been computed so far.
    results: Results,
}

impl RequestRun<'_> {
    /// `Err(Cancelled)` once a newer request waits.
    fn checkpoint(&self) -> Result<()> {
        if (self.newer_waiting)() {
            Err(Error::Cancelled)
        } else {
            Ok(())
        }
    }

    /// Send the results so far, with the timings so far.
    fn publish(&mut self) {
        self.results.timings = self
            .phases
            .timings()
            .into_iter()
            .map(|t| (t.stage, t.elapsed))
            .collect();
        (self.send)(self.results.clone());
    }

    /// The curve, the dynamics and the contact map of `scenario` at one resolution, and at full
    /// resolution its signatures and Fig. 8, each sent as soon as it is ready.
    fn resolution_pass(
        &mut self,
        scenario: &Scenario,
        preview: bool,
        view: &ViewSettings,
    ) -> Result<()> {
        self.checkpoint()?;
        let (cache, monitor) = (&mut *self.cache, self.monitor);
        let planned = match preview {
            true => plan_preview_spacing_m(scenario, &mut cache.pipeline, monitor)?,
            false => None,
        };
        let (s, resolution) = match planned {
            Some(spacing_m) => planned_resolution(scenario, spacing_m),
            None => at_resolution(scenario, preview),
        };
        let label = resolution.label();
        let results = &mut self.results;
        let curve = self.phases.timed(&format!("curve ({label})"), || {
            let curve = match planned {
                Some(_) => cache.pipeline.planned_curve(scenario, monitor)?,
                None => cache.pipeline.curve(&s, monitor)?,
            };
            let footprint = FlatPunchKey::on(&curve.surface, curve.contact_modulus_pa);
            let stiffness = cache.pipeline.flat_punch_of(footprint, monitor)?;
            results.set_curve(resolution, curve_points(&curve.run), stiffness);
            Ok::<_, Error>(curve)
        })?;
        self.publish();
        self.checkpoint()?;
        let levels = if preview {
            preview_levels(&s.drive_levels_pct, preview_level_count())
        } else {
            s.drive_levels_pct.clone()
        };
        let basis = basis_of(&curve, planned.is_some());
        let (cache, results) = (&mut *self.cache, &mut self.results);
        self.phases.timed(&format!("dynamics ({label})"), || {
            let request = DynamicsRequest::of(&s).at_levels(&levels).on(basis);
            dynamics_stage(&request, &curve.run.curve, cache, monitor, results)
        })?;
        self.results.dynamics_resolution = Some(resolution);
        self.publish();
        self.checkpoint()?;
        let load_n = view.map_load_n.unwrap_or(s.loads.static_force_n);
        let key = MapKey {
            curve: curve.key.clone(),
            planned: planned.is_some(),
            load_bits: load_n.to_bits(),
        };
        let maps = &mut self.cache.maps;
        let map = self.phases.timed(&format!("contact map ({label})"), || {
            maps.get_or_try(key, || {
                let e_star = curve.contact_modulus_pa;
                contact_map(&curve.surface, &curve.run, e_star, load_n, monitor).map(Arc::new)
            })
        })?;
        self.results.contact_map = Some((*map).clone());
        self.publish();
        // The signatures and Fig. 8 wait for the full pass: a preview's would delay it by a
        // fifth of the preview, and their views say "computing" until then.
        if preview {
            return Ok(());
        }
        self.run_views_pass(&s, &levels, &label)
    }

    /// The curves and spectra of the scenario's variants, at full resolution, each sent as
    /// soon as it is ready.
    fn variants(&mut self, scenario: &Scenario) -> Result<()> {
        for (index, variant) in scenario.variants.iter().enumerate() {
            self.checkpoint()?;
            // A variant that sets nothing new (the preset's "reference" entry) is this scenario.
            let s = scenario.variant(index)?;
            if s == without_variants(scenario) {
                continue;
            }
            let (cache, monitor) = (&mut *self.cache, self.monitor);
            let computed = self.phases.timed(&format!("variant {}", index + 1), || {
                variant_results(&s, &variant.label, cache, monitor)
            })?;
            self.results.variants.push(computed);
            self.publish();
        }
        Ok(())
    }
}

/// The scenario as its variants see it: without the variant list itself.
fn without_variants(scenario: &Scenario) -> Scenario {
    Scenario {
        variants: Vec::new(),
        ..scenario.clone()
    }
}

/// Curve and spectra of a variant scenario `s`, at full resolution.
fn variant_results(
    s: &Scenario,
    label: &str,
    cache: &mut Cache,
    monitor: &Monitor,
) -> Result<VariantResults> {
    let curve = cache.pipeline.curve(s, monitor)?;
    let mut scratch = Results::empty(0, s);
    let request = DynamicsRequest::of(s);
    dynamics_stage(&request, &curve.run.curve, cache, monitor, &mut scratch)?;
    Ok(VariantResults {
        label: label.to_string(),
        curve: curve_points(&curve.run),
        spectra: scratch.spectra,
    })
}

/// Fit (or reuse) the model, resolve (or reuse) its damping, run (or reuse) each level
/// through the pipeline and turn the runs into pane contents.
fn dynamics_stage(
    request: &DynamicsRequest,
    curve: &ForceDisplacement,
    cache: &mut Cache,
    monitor: &Monitor,
    results: &mut Results,
) -> Result<()> {
    let staged = cache
        .pipeline
        .summaries(request, &SpectraOptions::default(), monitor)?;
    results.set_dynamics(&staged, curve);
    results.full_vibrator = request.scenario.vibrator.kind == VibratorKind::Full;
    Ok(())
}

/// At most `limit` points: consecutive points are averaged in equal groups (a running mean
/// over about (range / limit), which keeps harmonic stripes wider than that visible).
fn thin(points: Vec<(f64, f64)>, limit: usize) -> Vec<(f64, f64)> {
    if points.len() <= limit {
        return points;
    }
    let group = points.len().div_ceil(limit);
    points
        .chunks(group)
        .map(|c| {
            let n = c.len() as f64;
            (
                c.iter().map(|p| p.0).sum::<f64>() / n,
                c.iter().map(|p| p.1).sum::<f64>() / n,
            )
        })
        .collect()
}

/// One line about a level's contact: never lost, or for how long and how far.
fn decoupling_text(d: &Decoupling) -> String {
    if d.decoupled {
        format!(
            "off {:.2} s, {:.2} mm clear",
            d.decoupled_time_s,
            d.max_separation_m * 1e3
        )
    } else {
        String::new()
    }
}

impl Results {
    /// Fill the dynamics panes from the level runs.
    fn set_dynamics(&mut self, staged: &StagedSummaries, curve: &ForceDisplacement) {
        self.levels_pct = staged.levels.iter().map(|v| v.level_pct).collect();
        self.spectra = staged
            .levels
            .iter()
            .map(|v| {
                let sp = &v.spectra;
                let t = &sp.transfer;
                let log_amplitude = t
                    .frequency_hz
                    .iter()
                    .zip(&t.amplitude_m_per_n)
                    .filter(|(f, a)| f.is_finite() && a.is_finite() && **a > 0.0)
                    .map(|(f, a)| (*f, a.log10()))
                    .collect();
                let phase_deg = t
                    .frequency_hz
                    .iter()
                    .zip(&t.phase_deg)
                    .filter(|(f, p)| f.is_finite() && p.is_finite())
                    .map(|(f, p)| (*f, *p))
                    .collect();
                LevelSpectrum {
                    level_pct: v.level_pct,
                    log_amplitude: thin(log_amplitude, MAX_SPECTRUM_POINTS),
                    phase_deg: thin(phase_deg, MAX_SPECTRUM_POINTS)
                        .into_iter()
                        .map(|(f, p)| (f, wrapped_phase_deg(p)))
                        .collect(),
                    resonance_hz: Some(sp.resonance.frequency_hz).filter(|f| f.is_finite()),
                    peak_amplitude_m_per_n: Some(sp.resonance.peak_amplitude_m_per_n)
                        .filter(|a| a.is_finite() && *a > 0.0),
                    harmonic_distortion: sp.distortion.overall,
                    decoupling: decoupling_text(&v.decoupling),
                    decoupled_time_s: v.decoupling.time_off_s(),
                }
            })
            .collect();
        let window_length_s = SpectraOptions::default().window_length_s;
        self.windows = staged
            .levels
            .iter()
            .map(|v| {
                let w = window_of(
                    &v.acceleration_m_per_s2,
                    v.sample_rate_hz,
                    v.level_pct,
                    self.window_start_s,
                    window_length_s,
                );
                LevelWindow {
                    level_pct: v.level_pct,
                    points: w
                        .time_s
                        .iter()
                        .zip(&w.acceleration_per_level_m_per_s2)
                        .filter(|(t, a)| t.is_finite() && a.is_finite())
                        .map(|(t, a)| (*t, *a))
                        .collect(),
                }
            })
            .collect();
        self.forces = staged
            .levels
            .iter()
            .map(|v| forces::level_force_spectra(v))
            .collect();
        let damped = &staged.damped;
        self.damping = Some(damped.damping);
        self.fit = staged.fitted.fit.as_ref().map(|fit| {
            let d_end = curve.displacement_m().last().copied().unwrap_or(0.0);
            (0..=80)
                .map(|k| {
                    let d = d_end * k as f64 / 80.0;
                    (d * 1e3, static_force_n(&fit.units, d) * 1e-3)
                })
                .collect()
        });
        let how = if damped.damping.automatic {
            "auto"
        } else {
            "given"
        };
        self.model_summary = match &damped.model {
            DynamicModel::SingleSpring(_) => format!(
                "single spring, damping {:.0} kN s/m ({how})",
                damped.damping.value * 1e-3
            ),
            DynamicModel::Winkler(m) => format!(
                "Winkler, {} units, damping ratio {:.3} ({how})",
                m.unit_count(),
                damped.damping.value
            ),
            DynamicModel::Vibrator(m) => vibrator_summary(m, &damped.damping),
        };
    }

    /// Results with nothing computed yet.
    fn empty(generation: u64, scenario: &Scenario) -> Self {
        Results {
            generation,
            curve_resolution: Resolution::Preview { spacing_mm: 0.0 },
            dynamics_resolution: None,
            curve: Vec::new(),
            flat: Vec::new(),
            fit: None,
            static_force_kn: scenario.loads.static_force_n * 1e-3,
            max_drive_force_kn: scenario.loads.max_drive_force_n * 1e-3,
            levels_pct: scenario.drive_levels_pct.clone(),
            spectra: Vec::new(),
            windows: Vec::new(),
            window_start_s: 0.0,
            contact_map: None,
            variants: Vec::new(),
            model_summary: String::new(),
            forces: Vec::new(),
            full_vibrator: scenario.vibrator.kind == VibratorKind::Full,
            signatures: None,
            field_spectra: Vec::new(),
            damping: None,
            timings: Vec::new(),
        }
    }

    /// Set the curve and the flat reference line over the same force range.
    fn set_curve(
        &mut self,
        resolution: Resolution,
        curve: Vec<(f64, f64)>,
        flat_stiffness_n_per_m: f64,
    ) {
        let f_max_kn = curve.last().map_or(0.0, |p| p.1);
        let d_flat_mm = f_max_kn * 1e3 / flat_stiffness_n_per_m * 1e3;
        self.flat = vec![(0.0, 0.0), (d_flat_mm, f_max_kn)];
        self.curve = curve;
        self.curve_resolution = resolution;
    }
}
