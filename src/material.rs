//! Linear elastic materials and the contact modulus (docs/model.md#materials).

use serde::{Deserialize, Serialize};

use crate::error::{Result, require_in_range, require_positive};

/// Valid Poisson ratios ν (0.5: incompressible; auxetic bodies, ν < 0, are left out).
pub const POISSON_RATIO_RANGE: [f64; 2] = [0.0, 0.5];
/// Valid soil shear moduli G, in Pa (1 MPa, a very soft clay, to 100 GPa).
pub const SOIL_SHEAR_MODULUS_RANGE_PA: [f64; 2] = [1e6, 1e11];
/// Valid base-plate shear moduli G, in Pa (1 MPa to 1 TPa; steel is 80 GPa).
pub const PLATE_SHEAR_MODULUS_RANGE_PA: [f64; 2] = [1e6, 1e12];

/// An isotropic linear elastic body.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Material {
    /// Shear modulus G in Pa.
    pub shear_modulus_pa: f64,
    /// Poisson ratio ν, in [0, 0.5].
    pub poisson_ratio: f64,
}

impl Material {
    /// The paper's reference soil: G = 100 MPa, ν = 0.45.
    pub const REFERENCE_SOIL: Material = Material {
        shear_modulus_pa: 100e6,
        poisson_ratio: 0.45,
    };
    /// The steel base plate: G = 80 GPa, ν = 0.3.
    pub const STEEL: Material = Material {
        shear_modulus_pa: 80e9,
        poisson_ratio: 0.3,
    };

    /// Check G > 0 and ν inside [`POISSON_RATIO_RANGE`]; `name` prefixes the parameter names
    /// in errors.
    pub fn validate(&self, name: &str) -> Result<()> {
        require_positive(&format!("{name}.shear_modulus_pa"), self.shear_modulus_pa)?;
        let [low, high] = POISSON_RATIO_RANGE;
        require_in_range(
            &format!("{name}.poisson_ratio"),
            self.poisson_ratio,
            low,
            high,
        )?;
        Ok(())
    }

    /// Young's modulus E = 2G(1 + ν) in Pa.
    pub fn youngs_modulus_pa(&self) -> f64 {
        2.0 * self.shear_modulus_pa * (1.0 + self.poisson_ratio)
    }

    /// This body's compliance in the contact modulus, (1 − ν)/(2G) = (1 − ν²)/E, in 1/Pa.
    fn contact_compliance_per_pa(&self) -> f64 {
        (1.0 - self.poisson_ratio) / (2.0 * self.shear_modulus_pa)
    }
}

/// Contact modulus E* of two bodies, in Pa: 1/E* = (1−ν1)/(2G1) + (1−ν2)/(2G2)
/// (docs/model.md#materials).
pub fn contact_modulus_pa(a: &Material, b: &Material) -> f64 {
    1.0 / (a.contact_compliance_per_pa() + b.contact_compliance_per_pa())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steel_on_reference_soil_is_about_363_mpa() {
        let e_star = contact_modulus_pa(&Material::STEEL, &Material::REFERENCE_SOIL);
        // 1/E* = 0.55/200e6 + 0.7/160e9 exactly.
        let exact = 1.0 / (0.55 / 200e6 + 0.7 / 160e9);
        assert!((e_star - exact).abs() / exact < 1e-14);
        assert!((e_star / 1e6 - 363.06).abs() < 0.01, "{e_star}");
    }

    #[test]
    fn identical_bodies_give_g_over_one_minus_nu() {
        let m = Material {
            shear_modulus_pa: 200e6,
            poisson_ratio: 0.45,
        };
        let e_star = contact_modulus_pa(&m, &m);
        // 1/E* = 2 (1 - ν) / (2G), so E* = G / (1 - ν).
        assert!((e_star - 200e6 / 0.55).abs() / e_star < 1e-14);
    }

    #[test]
    fn validation_names_parameter_and_range() {
        let bad = Material {
            shear_modulus_pa: 1e8,
            poisson_ratio: 0.6,
        };
        let msg = bad.validate("soil").unwrap_err().to_string();
        assert!(msg.contains("soil.poisson_ratio"), "{msg}");
        assert!(msg.contains("0.6"), "{msg}");
        assert!(msg.contains("[0, 0.5]"), "{msg}");
        let nan = Material {
            shear_modulus_pa: f64::NAN,
            poisson_ratio: 0.3,
        };
        assert!(nan.validate("plate").is_err());
        let incompressible = Material {
            shear_modulus_pa: 1e8,
            poisson_ratio: 0.5,
        };
        assert!(incompressible.validate("soil").is_ok());
    }
}
