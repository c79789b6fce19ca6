//! What each stage depends on: one key type per stage, built from exactly the scenario's
//! fields that change its result, so that a change redoes only the stages it invalidates.
//!
//! Keys compare with `==` (the stage caches are short lists, see [`super::cache::Recent`]);
//! they hold floating-point values, so they are not `Eq` or `Hash`.

use std::sync::Arc;

use crate::contact::ForceDisplacement;
use crate::dynamics::Unit;
use crate::material::Material;
use crate::scenario::{CurveSpec, GroundSpec, ModelKind, Scenario, SurfaceSpec, Vibrator};
use crate::spectra::SpectraOptions;

use super::damping::DampingRule;
use super::stages::DriveSettings;

/// What a surface depends on: its spec alone.
pub type SurfaceKey = SurfaceSpec;

/// What a contact curve depends on: the surface, both materials and the curve's own spec.
#[derive(Debug, Clone, PartialEq)]
pub struct CurveKey {
    /// The surface.
    pub surface: SurfaceSpec,
    /// The soil.
    pub soil: Material,
    /// The plate.
    pub plate: Material,
    /// Force limit and steps of the curve.
    pub curve: CurveSpec,
}

impl CurveKey {
    /// The curve key of a scenario.
    pub fn of(s: &Scenario) -> Self {
        CurveKey {
            surface: s.surface.clone(),
            soil: s.soil,
            plate: s.plate,
            curve: s.curve.clone(),
        }
    }
}

/// What the dynamic model stands on.
#[derive(Debug, Clone, PartialEq)]
pub enum Basis {
    /// The scenario's own contact curve, solved through the curve stage.
    Solved,
    /// A force–displacement curve given whole (e.g. read with `--curve`).
    Curve(Arc<ForceDisplacement>),
    /// A Winkler unit set given whole (e.g. read with `--springs`): it is mounted, not fitted.
    Units(Arc<Vec<Unit>>),
}

/// The basis as the fit stage's key holds it: a solved curve by its own key.
#[derive(Debug, Clone, PartialEq)]
pub enum BasisKey {
    /// A solved curve.
    Solved(CurveKey),
    /// A given curve.
    Curve(Arc<ForceDisplacement>),
    /// A given unit set.
    Units(Arc<Vec<Unit>>),
}

impl BasisKey {
    /// The key of `basis` for scenario `s`.
    pub fn of(s: &Scenario, basis: &Basis) -> Self {
        match basis {
            Basis::Solved => BasisKey::Solved(CurveKey::of(s)),
            Basis::Curve(curve) => BasisKey::Curve(curve.clone()),
            Basis::Units(units) => BasisKey::Units(units.clone()),
        }
    }
}

/// What a fitted model depends on: its basis and the model's own parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct FitKey {
    /// The curve or unit set it stands on.
    pub basis: BasisKey,
    /// Single spring or Winkler.
    pub kind: ModelKind,
    /// Winkler unit-stiffness fraction.
    pub unit_stiffness_fraction: f64,
    /// Winkler k_c : k_g.
    pub contact_to_ground_stiffness_ratio: f64,
    /// Plate mass in kg.
    pub plate_mass_kg: f64,
    /// Static hold-down force in N.
    pub static_force_n: f64,
    /// Peak driving force in N (the Winkler fit spans F_s ± F_max).
    pub max_drive_force_n: f64,
    /// The bodies (plate only or full vibrator) and their supports.
    pub vibrator: Vibrator,
    /// The ground's density and damping choice (a radiating ground is mounted at the fit).
    pub ground: GroundSpec,
    /// The soil (the ground impedance depends on it).
    pub soil: Material,
    /// The footprint, length_x × length_y in m (the ground impedance and K_h depend on it).
    pub footprint_m: [f64; 2],
}

impl FitKey {
    /// The fit key of scenario `s` on `basis`.
    pub fn of(s: &Scenario, basis: &Basis) -> Self {
        FitKey {
            basis: BasisKey::of(s, basis),
            kind: s.model.kind,
            unit_stiffness_fraction: s.model.unit_stiffness_fraction,
            contact_to_ground_stiffness_ratio: s.model.contact_to_ground_stiffness_ratio,
            plate_mass_kg: s.vibrator.plate_mass_kg,
            static_force_n: s.loads.static_force_n,
            max_drive_force_n: s.loads.max_drive_force_n,
            vibrator: s.vibrator.clone(),
            ground: s.ground,
            soil: s.soil,
            footprint_m: [s.surface.length_x_m, s.surface.length_y_m],
        }
    }
}

/// What a damped model depends on: the fit, the damping rule (an automatic one with its
/// declared search level, never the levels that are run) and the drive settings.
#[derive(Debug, Clone, PartialEq)]
pub struct DampKey {
    /// The fitted model.
    pub fit: FitKey,
    /// How the damping is set.
    pub rule: DampingRule,
    /// Sweep, peak force and integrator settings.
    pub settings: DriveSettings,
}

/// What one drive level's run depends on: the damped model and the level.
#[derive(Debug, Clone, PartialEq)]
pub struct LevelKey {
    /// The damped model.
    pub damp: DampKey,
    /// Drive level in %.
    pub level_pct: f64,
}

/// What one level's spectra depend on: its run and the spectral options.
#[derive(Debug, Clone, PartialEq)]
pub struct SpectraKey {
    /// The run.
    pub level: LevelKey,
    /// Windows, bands and picks of the analysis.
    pub options: SpectraOptions,
}
