//! What each stage of the pipeline computes, as plain functions: the surface, the contact
//! modulus and curve options, the fitted model, its damping, the level runs and their spectra.
//! [`super::Pipeline`] chains them behind their caches.

use rayon::prelude::*;

use crate::contact::{ContactSolver, CurveOptions, ForceDisplacement};
use crate::dynamics::winkler::fit_units;
use crate::dynamics::{
    self, Bodies, ControlSpec, Drive, LevelRun, RunOptions, SeriesGround, SingleSpring, Sweep,
    Unit, Vibrator, VibratorModel, Winkler, WinklerFit, WinklerFitOptions,
};
use crate::error::{Error, Result, require_positive};
use crate::material::contact_modulus_pa;
use crate::monitor::Monitor;
use crate::resources::ensure_fits;
use crate::scenario::{
    ModelKind, Scenario, SurfaceKind, SurfaceSpec, VibratorKind, validate_levels,
};

use super::ground::{
    FlatPunchKey, GroundFacts, flat_punch_stiffness_n_per_m, ground_impedance, needs_flat_punch,
    radiation_of, tangent_at_load,
};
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

/// The dynamic model of a scenario. One value per damped model, kept behind an `Arc` in the
/// caches and never in a large array, so the variants' sizes are left unequal rather than
/// boxed (boxing would also hide the variants from pattern matching).
#[derive(Debug, Clone, PartialEq)]
#[allow(clippy::large_enum_variant)]
pub enum DynamicModel {
    /// The plate on one nonlinear spring (docs/model.md#single-nonlinear-spring).
    SingleSpring(SingleSpring),
    /// The plate on a Winkler unit set (docs/model.md#winkler-multispring).
    Winkler(Winkler),
    /// The full vibrator on either contact model, or the plate on the single spring in series
    /// with the ground impedance (docs/model.md#the-full-vibrator).
    Vibrator(VibratorModel),
}

impl DynamicModel {
    /// Static displacement x_s in m.
    pub fn static_displacement_m(&self) -> f64 {
        match self {
            DynamicModel::SingleSpring(m) => m.static_displacement_m(),
            DynamicModel::Winkler(m) => m.static_displacement_m(),
            DynamicModel::Vibrator(m) => m.static_displacement_m(),
        }
    }

    /// The bodies above the contact (the plate alone for the paper's models).
    pub fn bodies(&self) -> Option<&Bodies> {
        match self {
            DynamicModel::Vibrator(m) => Some(m.bodies()),
            _ => None,
        }
    }

    /// Number of contact units (1 for the single spring).
    pub fn unit_count(&self) -> usize {
        match self {
            DynamicModel::SingleSpring(_) => 1,
            DynamicModel::Winkler(m) => m.unit_count(),
            DynamicModel::Vibrator(m) => m.unit_count(),
        }
    }

    /// The model's name as the command line spells it.
    pub fn name(&self) -> &'static str {
        match self {
            DynamicModel::SingleSpring(_) => "spring",
            DynamicModel::Winkler(_) => "winkler",
            DynamicModel::Vibrator(VibratorModel::Units(_)) => "winkler",
            DynamicModel::Vibrator(_) => "spring",
        }
    }
}

/// A model with its masses, loads and contact springs set, before its damping is resolved.
#[derive(Debug, Clone, PartialEq)]
pub struct FittedModel {
    /// The model (damping as given; zero for an automatic damping still to be found; the
    /// radiation dashpot for a radiating ground).
    pub model: DynamicModel,
    /// The Winkler fit, when the units were fitted to a curve.
    pub fit: Option<WinklerFit>,
    /// The ground's numbers for the damping report.
    pub ground: GroundFacts,
}

/// Fit the scenario's model to a curve: the single spring stands on the curve itself; the
/// Winkler units are fitted to it (docs/model.md#winkler-multispring) over the loads
/// F_s ± F_max; a radiating ground and the full vibrator are mounted on that
/// (docs/model.md#the-full-vibrator). K_h, where needed, is solved here (the pipeline passes
/// its cached value to [`fit_model_with`]).
pub fn fit_model(scenario: &Scenario, curve: &ForceDisplacement) -> Result<FittedModel> {
    let flat_punch = if needs_flat_punch(scenario) {
        let key = FlatPunchKey::of(scenario);
        Some(flat_punch_stiffness_n_per_m(&key, &Monitor::none())?)
    } else {
        None
    };
    fit_model_with(scenario, curve, flat_punch)
}

/// [`fit_model`] with K_h given (required for the single spring on a radiating ground).
pub fn fit_model_with(
    scenario: &Scenario,
    curve: &ForceDisplacement,
    flat_punch_stiffness_n_per_m: Option<f64>,
) -> Result<FittedModel> {
    let loads = &scenario.loads;
    let plate_mass_kg = scenario.vibrator.plate_mass_kg;
    let ground = GroundFacts {
        impedance: ground_impedance(scenario)?,
        flat_punch_stiffness_n_per_m,
        tangent_stiffness_n_per_m: tangent_at_load(curve, loads.static_force_n),
    };
    match scenario.model.kind {
        ModelKind::SingleSpring => {
            let spring =
                SingleSpring::new(curve.clone(), plate_mass_kg, loads.static_force_n, 0.0)?;
            let model = mount_spring(scenario, spring, &ground)?;
            Ok(FittedModel {
                model,
                fit: None,
                ground,
            })
        }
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
                model: mount_units(scenario, model, &ground)?,
                fit: Some(fit),
                ground,
            })
        }
    }
}

/// A Winkler model on a given unit set (e.g. read with `--springs`), keeping its dampers
/// (unless the scenario's ground radiates).
pub fn model_from_units(scenario: &Scenario, units: &[Unit]) -> Result<FittedModel> {
    let model = Winkler::new(
        scenario.vibrator.plate_mass_kg,
        scenario.loads.static_force_n,
        units,
    )?;
    let ground = GroundFacts {
        impedance: ground_impedance(scenario)?,
        flat_punch_stiffness_n_per_m: None,
        tangent_stiffness_n_per_m: model.static_stiffness_n_per_m(),
    };
    Ok(FittedModel {
        model: mount_units(scenario, model, &ground)?,
        fit: None,
        ground,
    })
}

/// The bodies the scenario puts on the contact: `None` for the paper's plate only.
fn full_bodies(scenario: &Scenario) -> Result<Option<Bodies>> {
    match scenario.vibrator.kind {
        VibratorKind::PlateOnly => Ok(None),
        VibratorKind::Full => Bodies::full(
            scenario.vibrator.plate_mass_kg,
            scenario.loads.static_force_n,
            &scenario.vibrator.full_spec(),
        )
        .map(Some),
    }
}

/// The single spring as the scenario mounts it: alone (the paper's), in series with a
/// radiating ground, under the full vibrator.
fn mount_spring(
    scenario: &Scenario,
    spring: SingleSpring,
    ground: &GroundFacts,
) -> Result<DynamicModel> {
    let bodies = full_bodies(scenario)?;
    let Some(radiation) = radiation_of(scenario) else {
        return Ok(match bodies {
            None => DynamicModel::SingleSpring(spring),
            Some(b) => DynamicModel::Vibrator(VibratorModel::Spring(Vibrator::new(b, spring)?)),
        });
    };
    let k_h = ground.flat_punch_stiffness_n_per_m.ok_or_else(|| {
        Error::invalid(
            "flat-punch stiffness K_h",
            "none",
            "a solved flat punch for the single spring on a radiating ground",
        )
    })?;
    let series = SeriesGround::new(
        spring.curve(),
        k_h,
        ground.impedance.dashpot_ns_per_m(radiation),
        ground.impedance.trapped_mass_kg(radiation),
        scenario.loads.static_force_n,
    )?;
    let bodies = match bodies {
        Some(b) => b,
        None => Bodies::plate_only(
            scenario.vibrator.plate_mass_kg,
            scenario.loads.static_force_n,
        )?,
    };
    Ok(DynamicModel::Vibrator(VibratorModel::Series(
        Vibrator::new(bodies, series)?,
    )))
}

/// The Winkler units as the scenario mounts them: radiation dampers and trapped mass on the
/// ground side when the ground radiates, under the full vibrator.
fn mount_units(scenario: &Scenario, units: Winkler, ground: &GroundFacts) -> Result<DynamicModel> {
    let units = match radiation_of(scenario) {
        Some(radiation) => units.with_radiation(
            ground.impedance.dashpot_ns_per_m(radiation),
            ground.impedance.trapped_mass_kg(radiation),
        )?,
        None => units,
    };
    Ok(match full_bodies(scenario)? {
        None => DynamicModel::Winkler(units),
        Some(b) => DynamicModel::Vibrator(VibratorModel::Units(Vibrator::new(b, units)?)),
    })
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
    /// Open loop or ground-force control (docs/model.md#the-ground-force-controller).
    pub control: ControlSpec,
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
            control: scenario.vibrator.control_spec(),
        })
    }

    /// The drive at `level_pct`.
    pub fn drive(&self, level_pct: f64) -> Result<Drive> {
        Drive::new(self.sweep, level_pct, self.max_drive_force_n)?.with_control(self.control)
    }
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
        DynamicModel::Vibrator(m) => m.run_level(&drive, &settings.run, monitor),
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
