//! The ground side of a scenario (docs/model.md#ground-impedance): its impedance from the
//! soil, the flat-punch stiffness K_h of the plate's footprint on the scenario's grid, and the
//! damping report's numbers.

use crate::contact::{ForceDisplacement, Tolerance, forces_at_displacements};
use crate::dynamics::{GroundImpedance, Radiation};
use crate::error::Result;
use crate::material::contact_modulus_pa;
use crate::monitor::Monitor;
use crate::scenario::{GroundDamping, ModelKind, Scenario};
use crate::surface::Surface;

/// Displacement of the flat-punch solve, in m (the problem is linear: any will do).
const FLAT_PUNCH_DISPLACEMENT_M: f64 = 1e-4;

/// The radiation model a scenario asks for, if any.
pub fn radiation_of(scenario: &Scenario) -> Option<Radiation> {
    match scenario.ground.damping {
        GroundDamping::Calibrated => None,
        GroundDamping::Radiation => Some(Radiation::Lysmer),
        GroundDamping::RadiationCone => Some(Radiation::WolfCone),
    }
}

/// The impedance of the scenario's plate footprint (length_x × length_y) on its soil.
pub fn ground_impedance(scenario: &Scenario) -> Result<GroundImpedance> {
    GroundImpedance::new(
        &scenario.soil,
        scenario.ground.density_kg_per_m3,
        scenario.surface.length_x_m * scenario.surface.length_y_m,
    )
}

/// Whether the scenario's model needs K_h: the single spring in series with a radiating
/// ground (docs/model.md#single-spring-and-radiation).
pub fn needs_flat_punch(scenario: &Scenario) -> bool {
    scenario.model.kind == ModelKind::SingleSpring && radiation_of(scenario).is_some()
}

/// What K_h depends on: the footprint's grid and the contact modulus.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlatPunchKey {
    /// Grid rows and columns of the footprint.
    pub shape: (usize, usize),
    /// Grid spacing in m.
    pub spacing_m: f64,
    /// Contact modulus E* in Pa.
    pub contact_modulus_pa: f64,
}

impl FlatPunchKey {
    /// The key of scenario `s`.
    pub fn of(s: &Scenario) -> Self {
        FlatPunchKey {
            shape: s.surface.grid_shape(),
            spacing_m: s.surface.grid_spacing_m,
            contact_modulus_pa: contact_modulus_pa(&s.soil, &s.plate),
        }
    }

    /// The key of the flat plate on the grid of `surface` (whose shape a power-law body or an
    /// imported surface sets itself) with contact modulus E*.
    pub fn on(surface: &Surface, contact_modulus_pa: f64) -> Self {
        FlatPunchKey {
            shape: (surface.rows(), surface.cols()),
            spacing_m: surface.spacing_m(),
            contact_modulus_pa,
        }
    }
}

/// K_h = F/d of the rigid flat punch of the footprint on the same grid and kernel as the
/// contact curve: one solve in full contact, in N/m.
pub fn flat_punch_stiffness_n_per_m(key: &FlatPunchKey, monitor: &Monitor) -> Result<f64> {
    let (rows, cols) = key.shape;
    let flat = Surface::flat(rows, cols, key.spacing_m)?;
    let run = forces_at_displacements(
        &flat,
        key.contact_modulus_pa,
        &[FLAT_PUNCH_DISPLACEMENT_M],
        &Tolerance::default(),
        monitor,
    )?;
    let force_n = run.reports.last().map_or(0.0, |r| r.force_n);
    Ok(force_n / FLAT_PUNCH_DISPLACEMENT_M)
}

/// The ground's numbers a fitted model carries for its damping report.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GroundFacts {
    /// The impedance from the soil.
    pub impedance: GroundImpedance,
    /// K_h, where the model needed it.
    pub flat_punch_stiffness_n_per_m: Option<f64>,
    /// The curve's tangent stiffness at the static load (the fitted units' for a given unit
    /// set), in N/m.
    pub tangent_stiffness_n_per_m: f64,
}

/// The tangent stiffness of `curve` at `static_force_n`, in N/m.
pub fn tangent_at_load(curve: &ForceDisplacement, static_force_n: f64) -> f64 {
    curve.stiffness_at(curve.displacement_at(static_force_n))
}
