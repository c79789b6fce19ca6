//! The stages one request runs through, with what they reuse from earlier requests.

use std::sync::Arc;
use std::time::Instant;

use vibrocontact::contact::{CurveRun, Tolerance, compute_curve, forces_at_displacements};
use vibrocontact::dynamics::Decoupling;
use vibrocontact::dynamics::winkler::static_force_n;
use vibrocontact::error::{Error, Result};
use vibrocontact::material::Material;
use vibrocontact::monitor::Monitor;
use vibrocontact::pipeline::{
    DampedModel, DampingRule, DriveSettings, DynamicModel, FittedModel, build_surface,
    curve_options, damp_model, fit_model, run_level, scenario_contact_modulus_pa,
};
use vibrocontact::scenario::{CurveSpec, ModelKind, Scenario, SurfaceKind, SurfaceSpec, SweepSpec};
use vibrocontact::spectra::{
    LevelSpectra, SpectraOptions, level_spectra, window_of, wrapped_phase_deg,
};
use vibrocontact::surface::Surface;

use super::results::{
    ContactMap, LevelSpectrum, LevelWindow, Resolution, Results, VariantResults, ViewSettings,
};

/// Preview grids are at least this coarse, in m: a 1.8 × 1.0 m plate is then 90 × 50 cells
/// and its curve takes a few tens of milliseconds.
pub const PREVIEW_SPACING_M: f64 = 0.02;

/// A small cache holding the last few values by key, least recently used dropped first.
#[derive(Debug)]
struct Recent<K, V> {
    entries: Vec<(K, V)>,
    capacity: usize,
}

impl<K, V> Recent<K, V> {
    fn with_capacity(capacity: usize) -> Self {
        Recent {
            entries: Vec::new(),
            capacity,
        }
    }
}

impl<K, V> Default for Recent<K, V> {
    fn default() -> Self {
        Self::with_capacity(RECENT_ENTRIES)
    }
}

/// Entries kept per kind: the preview and the full resolution of the current scenario, and
/// a preset's variants.
const RECENT_ENTRIES: usize = 12;
/// Level runs kept: every level of the preview, the full resolution and the variants.
const RECENT_RUNS: usize = 80;
/// Points per spectrum handed to the charts: groups of about 0.5 Hz over the 72 Hz sweep,
/// finer than a chart column and coarse enough to calm the bin-to-bin scatter.
const MAX_SPECTRUM_POINTS: usize = 150;
/// Where the Fig. 5 window starts unless the view says otherwise: three quarters into the
/// sweep (late, as in the paper), the default of the spectra.
pub const DEFAULT_WINDOW_FRACTION: f64 = 0.75;
/// Drive levels of the preview pass: the lowest, a middle one and the highest.
const PREVIEW_LEVELS: usize = 3;

impl<K: PartialEq, V: Clone> Recent<K, V> {
    fn get_or_try(&mut self, key: K, make: impl FnOnce() -> Result<V>) -> Result<V> {
        if let Some(k) = self.entries.iter().position(|(k, _)| *k == key) {
            let entry = self.entries.remove(k);
            let value = entry.1.clone();
            self.entries.push(entry);
            return Ok(value);
        }
        let value = make()?;
        if self.entries.len() >= self.capacity {
            self.entries.remove(0);
        }
        self.entries.push((key, value.clone()));
        Ok(value)
    }
}

/// What a contact curve depends on.
#[derive(Debug, Clone, PartialEq)]
struct CurveKey {
    surface: SurfaceSpec,
    soil: Material,
    plate: Material,
    curve: CurveSpec,
}

impl CurveKey {
    fn of(s: &Scenario) -> Self {
        CurveKey {
            surface: s.surface.clone(),
            soil: s.soil,
            plate: s.plate,
            curve: s.curve.clone(),
        }
    }
}

/// What the contact map depends on: the curve and the load it is drawn at.
#[derive(Debug, Clone, PartialEq)]
struct MapKey {
    curve: CurveKey,
    load_bits: u64,
}

/// What a fitted model depends on: the curve and the model's own parameters.
#[derive(Debug, Clone, PartialEq)]
struct FitKey {
    curve: CurveKey,
    kind: ModelKind,
    unit_stiffness_fraction: f64,
    stiffness_ratio: f64,
    plate_mass_kg: f64,
    static_force_n: f64,
    max_drive_force_n: f64,
}

impl FitKey {
    fn of(s: &Scenario, curve: CurveKey) -> Self {
        FitKey {
            curve,
            kind: s.model.kind,
            unit_stiffness_fraction: s.model.unit_stiffness_fraction,
            stiffness_ratio: s.model.contact_to_ground_stiffness_ratio,
            plate_mass_kg: s.vibrator.plate_mass_kg,
            static_force_n: s.loads.static_force_n,
            max_drive_force_n: s.loads.max_drive_force_n,
        }
    }
}

/// What a damped model depends on: the fit, the damping rule and the drive it is tuned at.
#[derive(Debug, Clone, PartialEq)]
struct DampKey {
    fit: FitKey,
    rule: DampingRule,
    sweep: SweepSpec,
    steps_per_sample: usize,
    highest_level_pct: f64,
}

/// What the panes need of one drive level's run: its contact report and its spectra (the
/// time series are dropped, so cached levels cost kilobytes, not megabytes).
#[derive(Debug)]
struct LevelOutcome {
    level_pct: f64,
    decoupling: Decoupling,
    spectra: LevelSpectra,
    /// The plate acceleration, kept so the Fig. 5 window can move without a rerun.
    acceleration_m_per_s2: Vec<f64>,
    sample_rate_hz: f64,
}

/// What one drive level's run depends on.
#[derive(Debug, Clone, PartialEq)]
struct RunKey {
    damp: DampKey,
    level_pct: f64,
}

/// Results of earlier requests that later ones may reuse.
#[derive(Debug, Default)]
pub struct Cache {
    surfaces: Recent<SurfaceSpec, Arc<Surface>>,
    curves: Recent<CurveKey, Arc<CurveRun>>,
    flat_stiffness: Recent<CurveKey, f64>,
    maps: Recent<MapKey, Arc<ContactMap>>,
    fits: Recent<FitKey, Arc<FittedModel>>,
    damped: Recent<DampKey, Arc<DampedModel>>,
    runs: Option<Recent<RunKey, Arc<LevelOutcome>>>,
}

/// The scenario at a resolution: the preview coarsens the grid, never refines it.
fn at_resolution(scenario: &Scenario, preview: bool) -> (Scenario, Resolution) {
    let mut s = scenario.clone();
    let spacing = s.surface.grid_spacing_m;
    if preview && s.surface.kind != SurfaceKind::Imported {
        s.surface.grid_spacing_m = spacing.max(PREVIEW_SPACING_M);
        if s.surface.kind == SurfaceKind::PowerLaw {
            s.surface.grid_spacing_m = s
                .surface
                .grid_spacing_m
                .min(s.surface.power_law_alpha_m / 8.0);
        }
        (
            s.clone(),
            Resolution::Preview {
                spacing_mm: s.surface.grid_spacing_m * 1e3,
            },
        )
    } else {
        (
            s,
            Resolution::Full {
                spacing_mm: spacing * 1e3,
            },
        )
    }
}

/// Whether a preview pass is worth running before the full one.
fn wants_preview(scenario: &Scenario) -> bool {
    let (preview, _) = at_resolution(scenario, true);
    preview.surface.grid_spacing_m > scenario.surface.grid_spacing_m * 1.5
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

/// Stiffness F/d of the flat plate on the same footprint and materials, from one solve.
fn flat_stiffness(surface: &Surface, e_star: f64, monitor: &Monitor) -> Result<f64> {
    let flat = Surface::flat(surface.rows(), surface.cols(), surface.spacing_m())?;
    let d = 1e-4;
    let run = forces_at_displacements(&flat, e_star, &[d], &Tolerance::default(), monitor)?;
    Ok(run.reports[0].force_n / d)
}

/// The pressure under the plate at `load_n`, from one solve at the curve's displacement for it.
fn contact_map(
    surface: &Surface,
    run: &CurveRun,
    e_star: f64,
    load_n: f64,
    monitor: &Monitor,
) -> Result<ContactMap> {
    let d = run.curve.displacement_at(load_n);
    if !d.is_finite() {
        return Err(Error::invalid(
            "contact map load",
            load_n,
            "a load the curve reaches",
        ));
    }
    let solved = forces_at_displacements(surface, e_star, &[d], &Tolerance::default(), monitor)?;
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

/// Run every stage of `scenario` at each resolution, sending results as they are ready.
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
    for &preview in passes {
        let (s, resolution) = at_resolution(scenario, preview);
        let checkpoint = || {
            if newer_waiting() {
                Err(Error::Cancelled)
            } else {
                Ok(())
            }
        };
        checkpoint()?;
        let started = Instant::now();
        let CachedCurve {
            surface,
            run,
            key,
            e_star,
        } = cached_curve(&s, cache, monitor)?;
        let stiffness = cache
            .flat_stiffness
            .get_or_try(key.clone(), || flat_stiffness(&surface, e_star, monitor))?;
        results.set_curve(resolution, curve_points(&run), stiffness);
        results
            .timings
            .push((format!("curve ({})", resolution.label()), started.elapsed()));
        send(results.clone());
        checkpoint()?;
        let started = Instant::now();
        let levels = if preview {
            preview_levels(&s.drive_levels_pct)
        } else {
            s.drive_levels_pct.clone()
        };
        dynamics_stage(&s, &run, key.clone(), &levels, cache, monitor, &mut results)?;
        results.dynamics_resolution = Some(resolution);
        results.timings.push((
            format!("dynamics ({})", resolution.label()),
            started.elapsed(),
        ));
        send(results.clone());
        checkpoint()?;
        let started = Instant::now();
        let load_n = view.map_load_n.unwrap_or(s.loads.static_force_n);
        let map = cache.maps.get_or_try(
            MapKey {
                curve: key,
                load_bits: load_n.to_bits(),
            },
            || contact_map(&surface, &run, e_star, load_n, monitor).map(Arc::new),
        )?;
        results.contact_map = Some((*map).clone());
        results.timings.push((
            format!("contact map ({})", resolution.label()),
            started.elapsed(),
        ));
        send(results.clone());
    }
    for index in 0..scenario.variants.len() {
        if newer_waiting() {
            return Err(Error::Cancelled);
        }
        let started = Instant::now();
        // A variant that sets nothing new (the preset's "reference" entry) is this scenario.
        if let Some(variant) = variant_results(scenario, index, cache, monitor)? {
            results.variants.push(variant);
            results
                .timings
                .push((format!("variant {}", index + 1), started.elapsed()));
            send(results.clone());
        }
    }
    Ok(())
}

/// The scenario as its variants see it: without the variant list itself.
fn without_variants(scenario: &Scenario) -> Scenario {
    Scenario {
        variants: Vec::new(),
        ..scenario.clone()
    }
}

/// A scenario's surface and curve, through the cache.
struct CachedCurve {
    surface: Arc<Surface>,
    run: Arc<CurveRun>,
    key: CurveKey,
    e_star: f64,
}

fn cached_curve(s: &Scenario, cache: &mut Cache, monitor: &Monitor) -> Result<CachedCurve> {
    let e_star = scenario_contact_modulus_pa(s)?;
    let surface = cache.surfaces.get_or_try(s.surface.clone(), || {
        build_surface(&s.surface).map(Arc::new)
    })?;
    let key = CurveKey::of(s);
    let run = cache.curves.get_or_try(key.clone(), || {
        compute_curve(&surface, e_star, &curve_options(s), monitor).map(Arc::new)
    })?;
    Ok(CachedCurve {
        surface,
        run,
        key,
        e_star,
    })
}

/// Curve and spectra of variant `index` of the (current) scenario, at full resolution; None
/// when the variant is the scenario itself.
fn variant_results(
    scenario: &Scenario,
    index: usize,
    cache: &mut Cache,
    monitor: &Monitor,
) -> Result<Option<VariantResults>> {
    let s = scenario.variant(index)?;
    if s == without_variants(scenario) {
        return Ok(None);
    }
    let curve = cached_curve(&s, cache, monitor)?;
    let mut scratch = Results::empty(0, &s);
    dynamics_stage(
        &s,
        &curve.run,
        curve.key,
        &s.drive_levels_pct,
        cache,
        monitor,
        &mut scratch,
    )?;
    Ok(Some(VariantResults {
        label: scenario.variants[index].label.clone(),
        curve: curve_points(&curve.run),
        spectra: scratch.spectra,
    }))
}

/// The preview's levels: lowest, middle and highest of the scenario's.
fn preview_levels(levels: &[f64]) -> Vec<f64> {
    if levels.len() <= PREVIEW_LEVELS {
        return levels.to_vec();
    }
    let mut sorted = levels.to_vec();
    sorted.sort_by(f64::total_cmp);
    vec![
        sorted[0],
        sorted[sorted.len() / 2],
        sorted[sorted.len() - 1],
    ]
}

/// Fit (or reuse) the model, resolve (or reuse) its damping, run (or reuse) each level and
/// turn the runs into pane contents.
fn dynamics_stage(
    s: &Scenario,
    run: &CurveRun,
    curve_key: CurveKey,
    levels: &[f64],
    cache: &mut Cache,
    monitor: &Monitor,
    results: &mut Results,
) -> Result<()> {
    let settings = DriveSettings::of(s)?;
    let fit_key = FitKey::of(s, curve_key);
    let fitted = cache
        .fits
        .get_or_try(fit_key.clone(), || fit_model(s, &run.curve).map(Arc::new))?;
    let rule = DampingRule::of(s);
    let damp_key = DampKey {
        fit: fit_key,
        rule,
        sweep: s.sweep.clone(),
        steps_per_sample: s.model.integration_steps_per_sample,
        highest_level_pct: s.drive_levels_pct.iter().copied().fold(0.0, f64::max),
    };
    let damped = cache.damped.get_or_try(damp_key.clone(), || {
        damp_model(&fitted, rule, &settings, &s.drive_levels_pct, monitor).map(Arc::new)
    })?;
    let runs = cache
        .runs
        .get_or_insert_with(|| Recent::with_capacity(RECENT_RUNS));
    let options = SpectraOptions::default();
    let mut per_level = Vec::with_capacity(levels.len());
    let missing: Vec<f64> = levels
        .iter()
        .copied()
        .filter(|&l| {
            !runs.entries.iter().any(|(k, _)| {
                *k == RunKey {
                    damp: damp_key.clone(),
                    level_pct: l,
                }
            })
        })
        .collect();
    let computed: Vec<Result<(f64, Arc<LevelOutcome>)>> = {
        use rayon::prelude::*;
        missing
            .par_iter()
            .map(|&level| {
                let level_run = run_level(&damped.model, &settings, level, monitor)?;
                let spectra = level_spectra(&level_run, &settings.sweep, &options)?;
                Ok((
                    level,
                    Arc::new(LevelOutcome {
                        level_pct: level_run.level_pct,
                        decoupling: level_run.decoupling,
                        spectra,
                        sample_rate_hz: level_run.sample_rate_hz,
                        acceleration_m_per_s2: level_run.acceleration_m_per_s2,
                    }),
                ))
            })
            .collect()
    };
    for outcome in computed {
        let (level, value) = outcome?;
        runs.get_or_try(
            RunKey {
                damp: damp_key.clone(),
                level_pct: level,
            },
            || Ok(value),
        )?;
    }
    for &level in levels {
        let value = runs.get_or_try(
            RunKey {
                damp: damp_key.clone(),
                level_pct: level,
            },
            || Err(Error::invalid("drive level", level, "a level that was run")),
        )?;
        per_level.push(value);
    }
    results.set_dynamics(s, &fitted, &damped, &per_level, &run.curve);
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
    fn set_dynamics(
        &mut self,
        s: &Scenario,
        fitted: &FittedModel,
        damped: &DampedModel,
        per_level: &[Arc<LevelOutcome>],
        curve: &vibrocontact::contact::ForceDisplacement,
    ) {
        self.levels_pct = per_level.iter().map(|v| v.level_pct).collect();
        self.spectra = per_level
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
                }
            })
            .collect();
        let window_length_s = SpectraOptions::default().window_length_s;
        self.windows = per_level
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
        self.fit = fitted.fit.as_ref().map(|fit| {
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
        };
        let _ = s;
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
