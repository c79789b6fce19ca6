//! Exact force–displacement of axisymmetric power-law bodies f(r) = c rⁿ on a half-space, by the
//! method of dimensionality reduction (Popov 2013; Heß 2012) (docs/model.md#exact-solutions,
//! Fig. 2):
//!
//!   κ(n) = √π Γ(n/2 + 1) / Γ(n/2 + 1/2),   d = κ c aⁿ,
//!   F = (2n/(n+1)) κ c E* a^(n+1) = (2n/(n+1)) E* (κ c)^(−1/n) d^((n+1)/n).
//!
//! n = 1 is the cone, n = 2 Hertz (c = 1/(2R)), n → ∞ the flat punch F = 2 E* a d.

use crate::error::Result;
use crate::surface::power_law_coefficient;

/// An axisymmetric body f(r) = c rⁿ, with c = α^(1−n) as in Fig. 2.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PowerLawBody {
    /// Exponent n ≥ 1.
    pub exponent: f64,
    /// Shape factor c in m^(1−n).
    pub coefficient: f64,
}

impl PowerLawBody {
    /// The body of Fig. 2: f(r) = α^(1−n) rⁿ, so f(α) = α.
    pub fn from_alpha(exponent: f64, alpha_m: f64) -> Result<Self> {
        Ok(PowerLawBody {
            exponent,
            coefficient: power_law_coefficient(exponent, alpha_m)?,
        })
    }

    /// κ(n) = √π Γ(n/2 + 1) / Γ(n/2 + 1/2).
    pub fn kappa(&self) -> f64 {
        kappa(self.exponent)
    }

    /// Contact radius a = (d / (κ c))^(1/n) in m.
    pub fn contact_radius_m(&self, d_m: f64) -> f64 {
        (d_m.max(0.0) / (self.kappa() * self.coefficient)).powf(1.0 / self.exponent)
    }

    /// Force F(d) in N for a contact modulus E*.
    pub fn force_n(&self, d_m: f64, contact_modulus_pa: f64) -> f64 {
        let n = self.exponent;
        let a = self.contact_radius_m(d_m);
        2.0 * n / (n + 1.0) * self.kappa() * self.coefficient * contact_modulus_pa * a.powf(n + 1.0)
    }

    /// Displacement at which the force reaches `force_n`.
    pub fn displacement_m(&self, force_n: f64, contact_modulus_pa: f64) -> f64 {
        let n = self.exponent;
        let kc = self.kappa() * self.coefficient;
        let a = (force_n.max(0.0) / (2.0 * n / (n + 1.0) * kc * contact_modulus_pa))
            .powf(1.0 / (n + 1.0));
        kc * a.powf(n)
    }
}

/// κ(n) = √π Γ(n/2 + 1) / Γ(n/2 + 1/2), through log-gamma so large n do not overflow.
pub fn kappa(n: f64) -> f64 {
    (0.5 * std::f64::consts::PI.ln() + libm::lgamma(0.5 * n + 1.0) - libm::lgamma(0.5 * n + 0.5))
        .exp()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kappa_known_values() {
        assert!((kappa(1.0) - std::f64::consts::FRAC_PI_2).abs() < 1e-13);
        assert!((kappa(2.0) - 2.0).abs() < 1e-13);
        assert!((kappa(4.0) - 8.0 / 3.0).abs() < 1e-13);
    }

    #[test]
    fn hertz_is_n_equals_two() {
        // F = (4/3) E* √R d^(3/2) with c = 1/(2R); a = √(R d).
        let (r, e, d): (f64, f64, f64) = (0.3, 2e8, 1e-4);
        let body = PowerLawBody::from_alpha(2.0, 2.0 * r).unwrap();
        let hertz = 4.0 / 3.0 * e * r.sqrt() * d.powf(1.5);
        assert!((body.force_n(d, e) - hertz).abs() / hertz < 1e-13);
        assert!((body.contact_radius_m(d) - (r * d).sqrt()).abs() < 1e-15);
        assert!((body.displacement_m(hertz, e) - d).abs() < 1e-16);
    }

    #[test]
    fn log_log_slope_is_n_plus_one_over_n() {
        for n in [1.0, 2.0, 4.0, 8.0] {
            let body = PowerLawBody::from_alpha(n, 0.25).unwrap();
            let (d1, d2) = (1e-4, 2e-4);
            let slope = (body.force_n(d2, 1e8) / body.force_n(d1, 1e8)).ln() / 2f64.ln();
            assert!((slope - (n + 1.0) / n).abs() < 1e-12);
        }
    }
}
