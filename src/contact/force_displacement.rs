//! The quasistatic force–displacement curve F(d) that the dynamic models stand on.

use crate::error::{Error, Result};
use crate::interp::PowerLawCubic;

/// A force–displacement curve: d ≥ 0 strictly increasing from first contact, F non-decreasing.
///
/// Between the points it is interpolated by a monotone cubic of ln F over ln(d − d₀) from
/// the last point with F = 0 (d₀), so that it follows the power law F ∝ (d − d₀)ⁿ near first
/// contact ([`PowerLawCubic`]); F = 0 for d ≤ 0 (the plate has lifted off) and up to d₀, and
/// it continues linearly past the last point
/// (docs/model.md#quasistatic-contact-solver, "The curve between its points").
#[derive(Debug, Clone, PartialEq)]
pub struct ForceDisplacement {
    displacement_m: Vec<f64>,
    force_n: Vec<f64>,
    contact_fraction: Vec<f64>,
    interpolant: PowerLawCubic,
}

impl ForceDisplacement {
    /// Validate and build a curve. A curve that does not start at d = 0 gets the point
    /// (0, 0, 0) in front; contact fractions may be empty (unknown) or one per point.
    pub fn new(
        displacement_m: Vec<f64>,
        force_n: Vec<f64>,
        contact_fraction: Vec<f64>,
    ) -> Result<Self> {
        let (mut d, mut f, mut c) = (displacement_m, force_n, contact_fraction);
        if d.len() != f.len() || !(c.is_empty() || c.len() == d.len()) {
            return Err(Error::invalid(
                "force-displacement curve",
                format!(
                    "{} displacements, {} forces, {} contact fractions",
                    d.len(),
                    f.len(),
                    c.len()
                ),
                "one force (and optionally one contact fraction) per displacement",
            ));
        }
        validate_points(&d, &f, &c)?;
        if c.is_empty() {
            c = vec![f64::NAN; d.len()];
        }
        if d[0] > 0.0 {
            d.insert(0, 0.0);
            f.insert(0, 0.0);
            c.insert(0, 0.0);
        }
        if d.len() < 3 {
            return Err(Error::invalid(
                "force-displacement curve",
                format!("{} points", d.len()),
                "at least 3 points",
            ));
        }
        let interpolant = PowerLawCubic::new(&d, &f);
        Ok(ForceDisplacement {
            displacement_m: d,
            force_n: f,
            contact_fraction: c,
            interpolant,
        })
    }

    /// Displacements in m.
    pub fn displacement_m(&self) -> &[f64] {
        &self.displacement_m
    }

    /// Forces in N.
    pub fn force_n(&self) -> &[f64] {
        &self.force_n
    }

    /// Contact fractions (NaN where the curve came without them).
    pub fn contact_fraction(&self) -> &[f64] {
        &self.contact_fraction
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.displacement_m.len()
    }

    /// Always false: a curve has at least 3 points.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The largest force on the curve, in N.
    pub fn max_force_n(&self) -> f64 {
        *self.force_n.last().unwrap_or(&0.0)
    }

    /// Contact force F_c(d) in N: zero when lifted off (d ≤ 0), the power-law cubic on the
    /// curve, linear past the end.
    pub fn force_at(&self, d_m: f64) -> f64 {
        if d_m <= 0.0 {
            0.0
        } else {
            self.interpolant.value(d_m).max(0.0)
        }
    }

    /// Tangent stiffness dF/dd in N/m (zero when lifted off).
    pub fn stiffness_at(&self, d_m: f64) -> f64 {
        if d_m <= 0.0 {
            0.0
        } else {
            self.interpolant.derivative(d_m).max(0.0)
        }
    }

    /// [`Self::displacement_at`] for a load a model needs the curve to carry: an error naming
    /// `parameter` and its value when the curve ends flat below it.
    pub fn displacement_carrying(&self, parameter: &str, force_n: f64) -> Result<f64> {
        let d_m = self.displacement_at(force_n);
        if d_m.is_finite() {
            return Ok(d_m);
        }
        Err(Error::invalid(
            parameter,
            force_n,
            &format!(
                "a load the curve reaches (it ends flat at {} N)",
                self.max_force_n()
            ),
        ))
    }

    /// The smallest displacement at which the force reaches `force_n` (bisection on the
    /// monotone interpolant; past the end, the linear continuation).
    pub fn displacement_at(&self, force_n: f64) -> f64 {
        if force_n <= 0.0 {
            return 0.0;
        }
        let (mut lo, mut hi) = (0.0, *self.displacement_m.last().unwrap_or(&0.0));
        while self.force_at(hi) < force_n {
            let slope = self.stiffness_at(hi);
            if slope <= 0.0 {
                return f64::INFINITY;
            }
            hi += (force_n - self.force_at(hi)) / slope * 1.01 + f64::EPSILON;
        }
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if self.force_at(mid) >= force_n {
                hi = mid;
            } else {
                lo = mid;
            }
            if hi - lo <= 1e-15 * hi {
                break;
            }
        }
        hi
    }
}

fn validate_points(d: &[f64], f: &[f64], c: &[f64]) -> Result<()> {
    for (k, (&dk, &fk)) in d.iter().zip(f).enumerate() {
        let point = |what: &str| format!("curve point {} {what}", k + 1);
        if !dk.is_finite() || dk < 0.0 {
            return Err(Error::invalid(
                &point("displacement_m"),
                dk,
                "a finite number >= 0",
            ));
        }
        if !fk.is_finite() || fk < 0.0 {
            return Err(Error::invalid(
                &point("force_n"),
                fk,
                "a finite number >= 0",
            ));
        }
        if k > 0 && dk <= d[k - 1] {
            return Err(Error::invalid(
                &point("displacement_m"),
                dk,
                &format!("more than the previous displacement {}", d[k - 1]),
            ));
        }
        if k > 0 && fk < f[k - 1] {
            return Err(Error::invalid(
                &point("force_n"),
                fk,
                &format!(
                    "at least the previous force {} (force must not fall with displacement)",
                    f[k - 1]
                ),
            ));
        }
        if let Some(&ck) = c.get(k)
            && !(0.0..=1.0).contains(&ck)
        {
            return Err(Error::invalid(
                &point("contact_fraction"),
                ck,
                "a number in [0, 1]",
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line() -> ForceDisplacement {
        ForceDisplacement::new(vec![0.0, 1e-3, 2e-3], vec![0.0, 1e5, 2e5], vec![]).unwrap()
    }

    #[test]
    fn zero_when_lifted_off_and_linear_beyond_the_end() {
        let c = line();
        assert_eq!(c.force_at(-1e-4), 0.0);
        assert!((c.force_at(1.5e-3) - 1.5e5).abs() < 1e-6);
        assert!((c.force_at(3e-3) - 3e5).abs() < 1e-6);
        assert!((c.displacement_at(2.5e5) - 2.5e-3).abs() < 1e-12);
        assert!((c.stiffness_at(0.5e-3) - 1e8).abs() < 1e-3);
    }

    #[test]
    fn prepends_first_contact() {
        let c = ForceDisplacement::new(vec![1e-3, 2e-3], vec![1.0, 3.0], vec![]).unwrap();
        assert_eq!(c.displacement_m()[0], 0.0);
        assert_eq!(c.len(), 3);
    }

    #[test]
    fn rejects_bad_curves() {
        let bad = |d: Vec<f64>, f: Vec<f64>| {
            ForceDisplacement::new(d, f, vec![])
                .unwrap_err()
                .to_string()
        };
        assert!(bad(vec![0.0, 1.0], vec![0.0, 1.0]).contains("at least 3 points"));
        assert!(
            bad(vec![0.0, 2.0, 1.0], vec![0.0, 1.0, 2.0]).contains("curve point 3 displacement_m")
        );
        assert!(bad(vec![0.0, 1.0, 2.0], vec![0.0, 2.0, 1.0]).contains("must not fall"));
        assert!(bad(vec![0.0, 1.0, f64::NAN], vec![0.0, 2.0, 3.0]).contains("NaN"));
    }
}
