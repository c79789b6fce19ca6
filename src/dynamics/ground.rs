//! The ground's impedance from the soil (docs/model.md#ground-impedance): a rigid footprint on
//! an elastic half-space seen as a spring, a radiation dashpot and, for Wolf's cone on a nearly
//! incompressible soil, a trapped mass.
//!
//! ```text
//! V_s = √(G/ρ),  r0 = √(A/π)
//! Lysmer & Richart (1966):  K_L = 4 G r0 / (1 − ν),   C_L = 3.4 r0² √(ρ G) / (1 − ν)
//! Wolf (1994), cone:        C = ρ V A,  V = V_p (ν ≤ 1/3) or 2 V_s (1/3 < ν ≤ 1/2),
//!                           ΔM = 2.4 (ν − 1/3) ρ A r0 (ν > 1/3, else 0)
//! ```

use std::f64::consts::PI;

use serde::{Deserialize, Serialize};

use crate::error::{Result, require_in_range, require_positive};
use crate::material::Material;

/// Valid soil densities ρ, in kg/m³ (dry loose sand to dense wet gravel).
pub const SOIL_DENSITY_RANGE_KG_PER_M3: [f64; 2] = [1000.0, 2500.0];
/// The default soil density, in kg/m³ (a moist sandy or silty soil).
pub const DEFAULT_SOIL_DENSITY_KG_PER_M3: f64 = 1800.0;

/// Which physical model gives the radiation damping.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Radiation {
    /// Lysmer's analog: dashpot C_L, no added mass.
    Lysmer,
    /// Wolf's cone: dashpot ρ V A and, for ν > 1/3, the trapped mass ΔM.
    WolfCone,
}

/// The impedance of the plate's footprint on the soil half-space.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct GroundImpedance {
    /// Soil density ρ in kg/m³.
    pub density_kg_per_m3: f64,
    /// Shear-wave speed V_s = √(G/ρ) in m/s.
    pub shear_wave_speed_m_per_s: f64,
    /// Footprint area A in m².
    pub footprint_area_m2: f64,
    /// Equivalent radius r0 = √(A/π) in m.
    pub equivalent_radius_m: f64,
    /// Lysmer's static stiffness K_L = 4 G r0 / (1 − ν) in N/m.
    pub lysmer_stiffness_n_per_m: f64,
    /// Lysmer's dashpot C_L = 3.4 r0² √(ρ G) / (1 − ν) in N s/m.
    pub lysmer_dashpot_ns_per_m: f64,
    /// The cone's wave speed: V_p for ν ≤ 1/3, 2 V_s above, in m/s.
    pub cone_wave_speed_m_per_s: f64,
    /// The cone's dashpot ρ V A in N s/m.
    pub cone_dashpot_ns_per_m: f64,
    /// The cone's trapped mass 2.4 (ν − 1/3) ρ A r0 (0 for ν ≤ 1/3), in kg.
    pub cone_trapped_mass_kg: f64,
}

impl GroundImpedance {
    /// The impedance of a footprint of `footprint_area_m2` on `soil` of `density_kg_per_m3`.
    pub fn new(soil: &Material, density_kg_per_m3: f64, footprint_area_m2: f64) -> Result<Self> {
        soil.validate("soil")?;
        let [low, high] = SOIL_DENSITY_RANGE_KG_PER_M3;
        let rho = require_in_range("ground.density_kg_per_m3", density_kg_per_m3, low, high)?;
        let area = require_positive("plate footprint area (m2)", footprint_area_m2)?;
        let (g, nu) = (soil.shear_modulus_pa, soil.poisson_ratio);
        let vs = (g / rho).sqrt();
        let r0 = (area / PI).sqrt();
        let cone_speed = if nu <= 1.0 / 3.0 {
            vs * (2.0 * (1.0 - nu) / (1.0 - 2.0 * nu)).sqrt()
        } else {
            2.0 * vs
        };
        Ok(GroundImpedance {
            density_kg_per_m3: rho,
            shear_wave_speed_m_per_s: vs,
            footprint_area_m2: area,
            equivalent_radius_m: r0,
            lysmer_stiffness_n_per_m: 4.0 * g * r0 / (1.0 - nu),
            lysmer_dashpot_ns_per_m: 3.4 * r0 * r0 * (rho * g).sqrt() / (1.0 - nu),
            cone_wave_speed_m_per_s: cone_speed,
            cone_dashpot_ns_per_m: rho * cone_speed * area,
            cone_trapped_mass_kg: 2.4 * (nu - 1.0 / 3.0).max(0.0) * rho * area * r0,
        })
    }

    /// The radiation dashpot of `radiation`, in N s/m.
    pub fn dashpot_ns_per_m(&self, radiation: Radiation) -> f64 {
        match radiation {
            Radiation::Lysmer => self.lysmer_dashpot_ns_per_m,
            Radiation::WolfCone => self.cone_dashpot_ns_per_m,
        }
    }

    /// The trapped mass of `radiation`, in kg (Lysmer's analog has none).
    pub fn trapped_mass_kg(&self, radiation: Radiation) -> f64 {
        match radiation {
            Radiation::Lysmer => 0.0,
            Radiation::WolfCone => self.cone_trapped_mass_kg,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reference_soil_under_the_paper_plate() {
        // G = 100 MPa, ν = 0.45, ρ = 1800 kg/m³, A = 1.8 m² (docs/model.md#ground-impedance).
        let z = GroundImpedance::new(&Material::REFERENCE_SOIL, 1800.0, 1.8).unwrap();
        assert!((z.shear_wave_speed_m_per_s - 235.70).abs() < 0.01);
        assert!((z.equivalent_radius_m - 0.75694).abs() < 1e-5);
        assert!((z.lysmer_stiffness_n_per_m / 5.5050e8 - 1.0).abs() < 1e-4);
        assert!((z.lysmer_dashpot_ns_per_m / 1.5027e6 - 1.0).abs() < 1e-4);
        // Cone: V = 2 V_s for ν > 1/3; ΔM = 2.4 (0.45 − 1/3) · 1800 · 1.8 · r0.
        assert!((z.cone_dashpot_ns_per_m - 1800.0 * 2.0 * 235.702 * 1.8).abs() < 5.0);
        let trapped = 2.4 * (0.45 - 1.0 / 3.0) * 1800.0 * 1.8 * z.equivalent_radius_m;
        assert!((z.cone_trapped_mass_kg - trapped).abs() < 1e-9);
        assert_eq!(z.trapped_mass_kg(Radiation::Lysmer), 0.0);
    }

    #[test]
    fn a_compressible_soil_radiates_at_the_pressure_wave_speed_without_trapped_mass() {
        let soil = Material {
            shear_modulus_pa: 100e6,
            poisson_ratio: 0.25,
        };
        let z = GroundImpedance::new(&soil, 2000.0, 1.0).unwrap();
        let vp = (100e6_f64 / 2000.0).sqrt() * 3.0_f64.sqrt();
        assert!((z.cone_wave_speed_m_per_s / vp - 1.0).abs() < 1e-12);
        assert_eq!(z.cone_trapped_mass_kg, 0.0);
    }

    #[test]
    fn a_density_outside_its_range_is_refused_with_the_range() {
        let err = GroundImpedance::new(&Material::REFERENCE_SOIL, 900.0, 1.8)
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("ground.density_kg_per_m3") && err.contains("900"),
            "{err}"
        );
    }
}
