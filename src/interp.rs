//! Monotone piecewise-cubic Hermite interpolation (Fritsch & Carlson 1980, with the Fritsch–
//! Butland harmonic-mean slopes used by PCHIP): between monotone data it never overshoots, so
//! an interpolated force–displacement curve keeps growing with displacement.

/// A monotone cubic through strictly increasing abscissae.
#[derive(Debug, Clone, PartialEq)]
pub struct MonotoneCubic {
    x: Vec<f64>,
    y: Vec<f64>,
    slope: Vec<f64>,
}

impl MonotoneCubic {
    /// Build the interpolant. `x` must be strictly increasing and as long as `y` (≥ 2 points);
    /// callers validate their data first, so a violation here is a programming error.
    pub fn new(x: &[f64], y: &[f64]) -> Self {
        assert!(
            x.len() >= 2 && x.len() == y.len(),
            "need ≥ 2 matching points"
        );
        assert!(
            x.windows(2).all(|w| w[1] > w[0]),
            "x must increase strictly"
        );
        let n = x.len();
        let secant: Vec<f64> = (0..n - 1)
            .map(|i| (y[i + 1] - y[i]) / (x[i + 1] - x[i]))
            .collect();
        let mut slope = vec![0.0; n];
        slope[0] = end_slope(
            x[1] - x[0],
            x.get(2).map_or(0.0, |x2| x2 - x[1]),
            &secant,
            0,
        );
        slope[n - 1] = if n == 2 {
            secant[0]
        } else {
            end_slope(x[n - 1] - x[n - 2], x[n - 2] - x[n - 3], &secant, n - 2)
        };
        for i in 1..n - 1 {
            let (s0, s1) = (secant[i - 1], secant[i]);
            slope[i] = if s0 * s1 <= 0.0 {
                0.0
            } else {
                let (h0, h1) = (x[i] - x[i - 1], x[i + 1] - x[i]);
                let (w0, w1) = (2.0 * h1 + h0, h1 + 2.0 * h0);
                (w0 + w1) / (w0 / s0 + w1 / s1)
            };
        }
        MonotoneCubic {
            x: x.to_vec(),
            y: y.to_vec(),
            slope,
        }
    }

    /// Abscissae.
    pub fn x(&self) -> &[f64] {
        &self.x
    }

    /// Ordinates.
    pub fn y(&self) -> &[f64] {
        &self.y
    }

    /// Index i of the interval [x_i, x_{i+1}] holding `t` (clamped to the ends).
    fn interval(&self, t: f64) -> usize {
        let k = self.x.partition_point(|&xi| xi <= t);
        k.saturating_sub(1).min(self.x.len() - 2)
    }

    /// Value at `t`; outside the data the end tangents continue linearly.
    pub fn value(&self, t: f64) -> f64 {
        let n = self.x.len();
        if t <= self.x[0] {
            return self.y[0] + self.slope[0] * (t - self.x[0]);
        }
        if t >= self.x[n - 1] {
            return self.y[n - 1] + self.slope[n - 1] * (t - self.x[n - 1]);
        }
        let i = self.interval(t);
        let h = self.x[i + 1] - self.x[i];
        let s = (t - self.x[i]) / h;
        let (h00, h10, h01, h11) = hermite_basis(s);
        h00 * self.y[i]
            + h10 * h * self.slope[i]
            + h01 * self.y[i + 1]
            + h11 * h * self.slope[i + 1]
    }

    /// Derivative at `t` (the end tangents outside the data).
    pub fn derivative(&self, t: f64) -> f64 {
        let n = self.x.len();
        if t <= self.x[0] {
            return self.slope[0];
        }
        if t >= self.x[n - 1] {
            return self.slope[n - 1];
        }
        let i = self.interval(t);
        let h = self.x[i + 1] - self.x[i];
        let s = (t - self.x[i]) / h;
        let d00 = 6.0 * s * s - 6.0 * s;
        let d10 = 3.0 * s * s - 4.0 * s + 1.0;
        let d01 = -d00;
        let d11 = 3.0 * s * s - 2.0 * s;
        (d00 * self.y[i] + d01 * self.y[i + 1]) / h + d10 * self.slope[i] + d11 * self.slope[i + 1]
    }
}

fn hermite_basis(s: f64) -> (f64, f64, f64, f64) {
    let s2 = s * s;
    let s3 = s2 * s;
    (
        2.0 * s3 - 3.0 * s2 + 1.0,
        s3 - 2.0 * s2 + s,
        -2.0 * s3 + 3.0 * s2,
        s3 - s2,
    )
}

/// PCHIP's one-sided three-point end slope, limited to keep the end monotone.
fn end_slope(h0: f64, h1: f64, secant: &[f64], i: usize) -> f64 {
    let d0 = secant[i];
    if secant.len() < 2 {
        return d0;
    }
    let d1 = if i == 0 { secant[1] } else { secant[i - 1] };
    let d = ((2.0 * h0 + h1) * d0 - h0 * d1) / (h0 + h1);
    if d * d0 <= 0.0 {
        0.0
    } else if d0 * d1 <= 0.0 && d.abs() > 3.0 * d0.abs() {
        3.0 * d0
    } else {
        d
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reproduces_data_and_a_straight_line() {
        let x = [0.0, 1.0, 3.0, 4.0];
        let y = [1.0, 3.0, 7.0, 9.0];
        let f = MonotoneCubic::new(&x, &y);
        for (a, b) in x.iter().zip(&y) {
            assert!((f.value(*a) - b).abs() < 1e-14);
        }
        assert!((f.value(2.2) - 5.4).abs() < 1e-12);
        assert!((f.derivative(2.2) - 2.0).abs() < 1e-12);
        assert!((f.value(5.0) - 11.0).abs() < 1e-12);
    }

    #[test]
    fn monotone_data_gives_monotone_values() {
        let x = [0.0, 0.1, 0.2, 1.0, 1.1, 3.0];
        let y = [0.0, 0.0, 5.0, 5.1, 9.0, 9.0];
        let f = MonotoneCubic::new(&x, &y);
        let mut last = f64::NEG_INFINITY;
        for k in 0..=3000 {
            let v = f.value(k as f64 * 0.001);
            assert!(v >= last - 1e-12);
            last = v;
        }
    }
}
