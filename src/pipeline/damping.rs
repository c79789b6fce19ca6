//! The damping stage (docs/model.md#the-damping-choice): the paper's calibrated value, its
//! automatic rule at one declared drive level, or the radiation dashpot from the soil; and
//! the damping report that states what was chosen and what it implies.

use crate::dynamics::sweep::DAMPING_SEARCH_LEVEL_RANGE_PCT;
use crate::dynamics::{AutoDamping, LevelRun, Radiation, Unit, VibratorModel, Winkler};
use crate::error::{Result, require_in_range};
use crate::monitor::Monitor;
use crate::scenario::{Damping, ModelKind, Scenario};
use crate::spectra::LevelSpectra;

use super::ground::{GroundFacts, radiation_of};
use super::stages::{DriveSettings, DynamicModel, FittedModel};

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
    /// The radiation dashpot the fit put on the ground side (docs/model.md#ground-impedance).
    Radiation(Radiation),
}

impl DampingRule {
    /// The rule a scenario states for its model kind.
    pub fn of(scenario: &Scenario) -> Self {
        if let Some(radiation) = radiation_of(scenario) {
            return DampingRule::Radiation(radiation);
        }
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

/// The damping a model ended up with, and what it implies (docs/model.md#the-damping-report).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct DampingReport {
    /// The choice: `calibrated`, `automatic`, `given units`, `radiation` or `radiation + cone`.
    pub choice: &'static str,
    /// What the value is: `spring_damping_ns_per_m`, `ground_damping_ratio` or
    /// `radiation_dashpot_ns_per_m`.
    pub quantity: &'static str,
    /// The value (for a given unit set, the mean of its units' ratios).
    pub value: f64,
    /// Whether it was found automatically.
    pub automatic: bool,
    /// The drive level the automatic search used, in %.
    pub search_level_pct: Option<f64>,
    /// The automatic search (contact kept or not, runs).
    pub search: Option<AutoDamping>,
    /// Total dashpot of the model (the plate's c, or Σ c_g of the ground units), in N s/m.
    pub dashpot_ns_per_m: f64,
    /// Mass the ground adds (Wolf's cone), in kg.
    pub trapped_mass_kg: f64,
    /// ζ = C / (2 √(k_t (M_b + ΔM))): the damping ratio of the plate on the curve's tangent
    /// k_t at the static load with the total dashpot.
    pub system_damping_ratio: f64,
    /// The curve's tangent stiffness k_t at the static load, in N/m.
    pub tangent_stiffness_n_per_m: f64,
    /// Lysmer's static stiffness K_L = 4 G r0 / (1 − ν), in N/m (the stiffness check).
    pub lysmer_stiffness_n_per_m: f64,
    /// Lysmer's radiation dashpot C_L, in N s/m.
    pub lysmer_dashpot_ns_per_m: f64,
    /// The flat punch K_h on the same grid, where the model used it, in N/m.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub flat_punch_stiffness_n_per_m: Option<f64>,
    /// Shear-wave speed V_s, in m/s.
    pub shear_wave_speed_m_per_s: f64,
    /// Equivalent radius r0 of the footprint, in m.
    pub equivalent_radius_m: f64,
}

/// What a damping stage resolved, before the report adds the ground's numbers.
struct Resolved {
    model: DynamicModel,
    choice: &'static str,
    quantity: &'static str,
    value: f64,
    search: Option<(f64, AutoDamping)>,
}

impl DampingReport {
    fn new(resolved: &Resolved, plate_mass_kg: f64, ground: &GroundFacts) -> Self {
        let (dashpot, trapped) = total_dashpot_and_trapped_mass(&resolved.model, plate_mass_kg);
        let k_t = ground.tangent_stiffness_n_per_m;
        let z = &ground.impedance;
        DampingReport {
            choice: resolved.choice,
            quantity: resolved.quantity,
            value: resolved.value,
            automatic: resolved.search.is_some(),
            search_level_pct: resolved.search.map(|(level_pct, _)| level_pct),
            search: resolved.search.map(|(_, found)| found),
            dashpot_ns_per_m: dashpot,
            trapped_mass_kg: trapped,
            system_damping_ratio: dashpot / (2.0 * (k_t * (plate_mass_kg + trapped)).sqrt()),
            tangent_stiffness_n_per_m: k_t,
            lysmer_stiffness_n_per_m: z.lysmer_stiffness_n_per_m,
            lysmer_dashpot_ns_per_m: z.lysmer_dashpot_ns_per_m,
            flat_punch_stiffness_n_per_m: ground.flat_punch_stiffness_n_per_m,
            shear_wave_speed_m_per_s: z.shear_wave_speed_m_per_s,
            equivalent_radius_m: z.equivalent_radius_m,
        }
    }
}

/// The model's total dashpot in N s/m and its trapped mass in kg.
fn total_dashpot_and_trapped_mass(model: &DynamicModel, plate_mass_kg: f64) -> (f64, f64) {
    let units = |w: &Winkler| {
        (
            w.total_dashpot_ns_per_m(),
            (w.total_ground_mass_kg() - plate_mass_kg).max(0.0),
        )
    };
    match model {
        DynamicModel::SingleSpring(m) => (m.damping_ns_per_m(), 0.0),
        DynamicModel::Winkler(w) => units(w),
        DynamicModel::Vibrator(VibratorModel::Spring(m)) => (m.support().damping_ns_per_m(), 0.0),
        DynamicModel::Vibrator(VibratorModel::Series(m)) => {
            (m.support().dashpot_ns_per_m(), m.support().node_mass_kg())
        }
        DynamicModel::Vibrator(VibratorModel::Units(m)) => units(m.support()),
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

fn radiation_choice(radiation: Radiation) -> &'static str {
    match radiation {
        Radiation::Lysmer => "radiation",
        Radiation::WolfCone => "radiation + cone",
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
    let resolved = resolve(&fitted.model, rule, settings, monitor)?;
    let plate_mass_kg = plate_mass_kg(&resolved.model);
    let damping = DampingReport::new(&resolved, plate_mass_kg, &fitted.ground);
    Ok(DampedModel {
        model: resolved.model,
        damping,
    })
}

fn plate_mass_kg(model: &DynamicModel) -> f64 {
    match model {
        DynamicModel::SingleSpring(m) => m.plate_mass_kg(),
        DynamicModel::Winkler(m) => m.plate_mass_kg(),
        DynamicModel::Vibrator(m) => m.bodies().plate_mass_kg,
    }
}

fn resolve(
    model: &DynamicModel,
    rule: DampingRule,
    settings: &DriveSettings,
    monitor: &Monitor,
) -> Result<Resolved> {
    const SPRING: &str = "spring_damping_ns_per_m";
    const RATIO: &str = "ground_damping_ratio";
    let calibrated = |model, quantity, value| Resolved {
        model,
        choice: "calibrated",
        quantity,
        value,
        search: None,
    };
    let automatic = |model, quantity, level, found: AutoDamping| Resolved {
        model,
        choice: "automatic",
        quantity,
        value: found.value,
        search: Some((level, found)),
    };
    if let DampingRule::Radiation(radiation) = rule {
        let (dashpot, _) = total_dashpot_and_trapped_mass(model, plate_mass_kg(model));
        return Ok(Resolved {
            model: model.clone(),
            choice: radiation_choice(radiation),
            quantity: "radiation_dashpot_ns_per_m",
            value: dashpot,
            search: None,
        });
    }
    Ok(match model {
        DynamicModel::SingleSpring(m) => match rule {
            DampingRule::Value(c) => {
                calibrated(DynamicModel::SingleSpring(m.with_damping(c)?), SPRING, c)
            }
            DampingRule::Auto { search_level_pct } => {
                let drive = search_drive(settings, search_level_pct)?;
                let found = m.auto_damping(&drive, &settings.run, monitor)?;
                let damped = DynamicModel::SingleSpring(m.with_damping(found.value)?);
                automatic(damped, SPRING, search_level_pct, found)
            }
            _ => calibrated(model.clone(), SPRING, m.damping_ns_per_m()),
        },
        DynamicModel::Winkler(m) => match rule {
            DampingRule::Value(z) => {
                calibrated(DynamicModel::Winkler(m.with_damping_ratio(z)?), RATIO, z)
            }
            DampingRule::Auto { search_level_pct } => {
                let drive = search_drive(settings, search_level_pct)?;
                let found = m.auto_damping_ratio(&drive, &settings.run, monitor)?;
                let damped = DynamicModel::Winkler(m.with_damping_ratio(found.value)?);
                automatic(damped, RATIO, search_level_pct, found)
            }
            _ => Resolved {
                choice: "given units",
                ..calibrated(model.clone(), RATIO, mean_ratio(m))
            },
        },
        DynamicModel::Vibrator(v) => {
            let quantity = if matches!(v, VibratorModel::Units(_)) {
                RATIO
            } else {
                SPRING
            };
            match rule {
                DampingRule::Value(value) => calibrated(
                    DynamicModel::Vibrator(v.with_damping(value)?),
                    quantity,
                    value,
                ),
                DampingRule::Auto { search_level_pct } => {
                    let drive = search_drive(settings, search_level_pct)?;
                    match v.auto_damping(&drive, &settings.run, monitor)? {
                        Some(found) => {
                            let damped = DynamicModel::Vibrator(v.with_damping(found.value)?);
                            automatic(damped, quantity, search_level_pct, found)
                        }
                        None => calibrated(model.clone(), quantity, 0.0),
                    }
                }
                _ => {
                    let value = match v {
                        VibratorModel::Units(m) => mean_ratio(m.support()),
                        VibratorModel::Spring(m) => m.support().damping_ns_per_m(),
                        VibratorModel::Series(m) => m.support().dashpot_ns_per_m(),
                    };
                    Resolved {
                        choice: "given units",
                        ..calibrated(model.clone(), quantity, value)
                    }
                }
            }
        }
    })
}

fn mean_ratio(m: &Winkler) -> f64 {
    let units = m.units();
    units.iter().map(Unit::damping_ratio).sum::<f64>() / units.len() as f64
}

/// The drive of the automatic damping search, its level checked against
/// [`DAMPING_SEARCH_LEVEL_RANGE_PCT`].
fn search_drive(settings: &DriveSettings, search_level_pct: f64) -> Result<crate::dynamics::Drive> {
    let [low, high] = DAMPING_SEARCH_LEVEL_RANGE_PCT;
    require_in_range(
        "model.damping_search_level_pct",
        search_level_pct,
        low,
        high,
    )?;
    settings.drive(search_level_pct)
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
