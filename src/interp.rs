//! Monotone piecewise-cubic Hermite interpolation (Fritsch & Carlson 1980, with the Fritsch–
//! Butland harmonic-mean slopes used by PCHIP): between monotone data it never overshoots, so
//! an interpolated force–displacement curve keeps growing with displacement. [`PowerLawCubic`]
//! runs the same cubic on ln y over ln(x − x₀), for data that start like a power law.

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

/// A monotone interpolant of non-negative, non-decreasing data that start at zero and grow like
/// a power of the distance from their onset x₀ (the last abscissa with y = 0), such as a
/// contact force near first contact (docs/model.md#quasistatic-contact-solver, "The curve
/// between its points"):
///
/// ```text
/// y = 0                                   x ≤ x₀
/// y = H(x)                                x₀ < x < x₁   (x₁ the first point with y > 0)
/// ln y = C(ln(x − x₀))                    x₁ ≤ x ≤ x_N  (C the monotone cubic of ln y)
/// y = y_N + y'_N (x − x_N)                x > x_N      (the end tangent)
/// ```
///
/// H is the cubic Hermite piece of y from 0 to y₁ with PCHIP's three-point end slope at x₀
/// and the log–log cubic's slope at x₁ (limited to three times the piece's secant, which keeps
/// it monotone): on a grid the first point of a contact curve has a cell or a few in contact,
/// so the stiffness at first contact stays finite, as the Winkler fit needs, and the slope is
/// continuous at x₁. A pure power law y = c (x − x₀)ⁿ is reproduced exactly from x₁ to x_N
/// (and everywhere up to x_N for n = 1). Data without a zero followed by two positive points
/// (y > 0 at the first abscissa, or a single positive point) fall back to the monotone cubic
/// of y itself.
#[derive(Debug, Clone, PartialEq)]
pub struct PowerLawCubic {
    shape: Shape,
}

#[derive(Debug, Clone, PartialEq)]
enum Shape {
    /// The monotone cubic of y over x.
    Linear(MonotoneCubic),
    /// The monotone cubic of ln y over ln(x − onset) from the first positive point on (boxed:
    /// it is twice the size of the other, and curves sit inside the dynamics' models).
    LogLog(Box<LogLogCubic>),
}

#[derive(Debug, Clone, PartialEq)]
struct LogLogCubic {
    onset: f64,
    first_x: f64,
    first_y: f64,
    onset_slope: f64,
    first_slope: f64,
    last_x: f64,
    last_y: f64,
    last_slope: f64,
    log_cubic: MonotoneCubic,
}

impl PowerLawCubic {
    /// Build the interpolant. `x` must be strictly increasing, `y` non-negative and
    /// non-decreasing, both of the same length ≥ 2; callers validate their data first, so a
    /// violation here is a programming error.
    pub fn new(x: &[f64], y: &[f64]) -> Self {
        assert!(
            y.windows(2).all(|w| w[1] >= w[0]) && y.iter().all(|&v| v >= 0.0),
            "y must be non-negative and non-decreasing"
        );
        let zeros = y.partition_point(|&v| v <= 0.0);
        let shape = if zeros == 0 || x.len() - zeros < 2 {
            Shape::Linear(MonotoneCubic::new(x, y))
        } else {
            Shape::LogLog(Box::new(LogLogCubic::new(
                x[zeros - 1],
                &x[zeros..],
                &y[zeros..],
            )))
        };
        PowerLawCubic { shape }
    }

    /// Value at `t`.
    pub fn value(&self, t: f64) -> f64 {
        match &self.shape {
            Shape::Linear(cubic) => cubic.value(t),
            Shape::LogLog(log) => log.value(t),
        }
    }

    /// Derivative at `t`.
    pub fn derivative(&self, t: f64) -> f64 {
        match &self.shape {
            Shape::Linear(cubic) => cubic.derivative(t),
            Shape::LogLog(log) => log.derivative(t),
        }
    }
}

impl LogLogCubic {
    /// From the onset and the points with y > 0 (at least two).
    fn new(onset: f64, x: &[f64], y: &[f64]) -> Self {
        let log_x: Vec<f64> = x.iter().map(|&xi| (xi - onset).ln()).collect();
        let log_y: Vec<f64> = y.iter().map(|yi| yi.ln()).collect();
        let log_cubic = MonotoneCubic::new(&log_x, &log_y);
        let n = x.len();
        let last_slope = log_cubic.derivative(log_x[n - 1]) * y[n - 1] / (x[n - 1] - onset);
        let (h0, h1) = (x[0] - onset, x[1] - x[0]);
        let secants = [y[0] / h0, (y[1] - y[0]) / h1];
        let first_slope = (log_cubic.derivative(log_x[0]) * secants[0]).min(3.0 * secants[0]);
        LogLogCubic {
            onset,
            first_x: x[0],
            first_y: y[0],
            onset_slope: end_slope(h0, h1, &secants, 0),
            first_slope,
            last_x: x[n - 1],
            last_y: y[n - 1],
            last_slope,
            log_cubic,
        }
    }

    fn value(&self, t: f64) -> f64 {
        if t <= self.onset {
            0.0
        } else if t < self.first_x {
            let h = self.first_x - self.onset;
            let (_, h10, h01, h11) = hermite_basis((t - self.onset) / h);
            h10 * h * self.onset_slope + h01 * self.first_y + h11 * h * self.first_slope
        } else if t <= self.last_x {
            self.log_cubic.value((t - self.onset).ln()).exp()
        } else {
            self.last_y + self.last_slope * (t - self.last_x)
        }
    }

    /// dy/dx = (y / (x − x₀)) · d ln y / d ln(x − x₀).
    fn derivative(&self, t: f64) -> f64 {
        if t <= self.onset {
            0.0
        } else if t < self.first_x {
            let h = self.first_x - self.onset;
            let s = (t - self.onset) / h;
            let d10 = 3.0 * s * s - 4.0 * s + 1.0;
            let d01 = 6.0 * s - 6.0 * s * s;
            let d11 = 3.0 * s * s - 2.0 * s;
            d10 * self.onset_slope + d01 * self.first_y / h + d11 * self.first_slope
        } else if t <= self.last_x {
            let log_t = (t - self.onset).ln();
            self.log_cubic.derivative(log_t) * self.log_cubic.value(log_t).exp() / (t - self.onset)
        } else {
            self.last_slope
        }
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

    /// Abscissae from positive gaps, starting at `start`.
    fn abscissae(start: f64, gaps: &[f64]) -> Vec<f64> {
        let mut x = vec![start];
        for g in gaps {
            x.push(x[x.len() - 1] + g);
        }
        x
    }

    /// `zeros` leading zeros, then growth by `steps` (some of them zero: flat stretches).
    fn ordinates(zeros: usize, first: f64, steps: &[f64]) -> Vec<f64> {
        let mut y = vec![0.0; zeros];
        y.push(first);
        for s in steps {
            y.push(y[y.len() - 1] + s);
        }
        y
    }

    proptest::proptest! {
        #[test]
        fn power_law_cubic_is_monotone_non_negative_and_continuous(
            gaps in proptest::collection::vec(1e-3..1.0f64, 12),
            zeros in 1usize..4,
            first in 1e-3..10.0f64,
            steps in proptest::collection::vec(
                proptest::prop_oneof![proptest::strategy::Just(0.0), 0.0..50.0f64], 8),
        ) {
            let y = ordinates(zeros, first, &steps);
            let x = abscissae(0.0, &gaps[..y.len() - 1]);
            let f = PowerLawCubic::new(&x, &y);
            for (xk, yk) in x.iter().zip(&y) {
                proptest::prop_assert!((f.value(*xk) - yk).abs() <= 1e-12 * yk.max(1.0));
                let eps = 1e-12 * (x[x.len() - 1] - x[0]);
                let jump = (f.value(xk + eps) - f.value(xk - eps)).abs();
                proptest::prop_assert!(jump <= 1e-6 * y[y.len() - 1], "jump {jump} at {xk}");
            }
            let (lo, hi) = (x[0] - 0.5, 1.5 * x[x.len() - 1]);
            let mut last = 0.0;
            for k in 0..=4000 {
                let t = lo + (hi - lo) * k as f64 / 4000.0;
                let v = f.value(t);
                proptest::prop_assert!(v >= 0.0 && v >= last * (1.0 - 1e-14), "{v} after {last} at {t}");
                proptest::prop_assert!(f.derivative(t) >= 0.0);
                last = v;
            }
        }

        #[test]
        fn power_law_cubic_reproduces_a_power_law_exactly(
            n in 1.0..4.0f64,
            c in 1e-3..1e9f64,
            onset in 0.0..1e-3f64,
            gaps in proptest::collection::vec(1e-6..1e-3f64, 2..40),
            at in 0.0..1.0f64,
        ) {
            let x = abscissae(onset, &gaps);
            let y: Vec<f64> = x.iter().map(|&xi| c * (xi - onset).powf(n)).collect();
            let f = PowerLawCubic::new(&x, &y);
            let t = x[1] + at * (x[x.len() - 1] - x[1]);
            let exact = c * (t - onset).powf(n);
            proptest::prop_assert!((f.value(t) - exact).abs() <= 1e-12 * exact, "{} vs {exact}", f.value(t));
            let slope = n * c * (t - onset).powf(n - 1.0);
            proptest::prop_assert!((f.derivative(t) - slope).abs() <= 1e-10 * slope);
            // Below the first positive point the law itself for n = 1.
            let below = onset + at * (x[1] - onset);
            let line = PowerLawCubic::new(&x, &x.iter().map(|&xi| c * (xi - onset)).collect::<Vec<_>>());
            proptest::prop_assert!((line.value(below) - c * (below - onset)).abs() <= 1e-12 * c * (x[1] - onset));
        }
    }

    #[test]
    fn power_law_cubic_is_zero_up_to_the_last_zero_and_flat_where_the_data_are() {
        // A measured curve: three zeros, then F = 5 (d − 2)^2 at d = 3, 4, then flat.
        let x = [0.0, 1.0, 2.0, 3.0, 4.0, 5.0];
        let y = [0.0, 0.0, 0.0, 5.0, 20.0, 20.0];
        let f = PowerLawCubic::new(&x, &y);
        assert_eq!(f.value(1.5), 0.0);
        assert_eq!(f.value(2.0), 0.0);
        assert!(f.value(2.5) > 0.0 && f.value(2.5) < 5.0);
        assert!((f.value(4.5) - 20.0).abs() < 1e-12);
        assert!((f.value(6.0) - 20.0).abs() < 1e-12);
    }

    #[test]
    fn power_law_cubic_without_a_zero_is_the_monotone_cubic() {
        let x = [0.0, 1.0, 3.0, 4.0];
        let y = [1.0, 3.0, 7.0, 9.0];
        let (p, m) = (PowerLawCubic::new(&x, &y), MonotoneCubic::new(&x, &y));
        for t in [-1.0, 0.5, 2.2, 3.9, 5.0] {
            assert_eq!(p.value(t), m.value(t));
            assert_eq!(p.derivative(t), m.derivative(t));
        }
    }

    #[test]
    fn below_the_first_positive_point_the_stiffness_is_finite_and_continuous() {
        // y = 10 x^2 from x = 1 on; PCHIP's end slope at 0 is (3·10 − 30)/2 = 0 here, so a
        // steeper start (y = 20 at 1, 40 at 2) gives a positive one: (3·20 − 20)/2 = 20.
        let x = [0.0, 1.0, 2.0, 3.0];
        let f = PowerLawCubic::new(&x, &[0.0, 20.0, 40.0, 90.0]);
        assert!((f.derivative(1e-12) - 20.0).abs() < 1e-9);
        let g = PowerLawCubic::new(&x, &[0.0, 10.0, 40.0, 90.0]);
        assert!((g.value(1.5) - 22.5).abs() < 1e-12);
        assert!((g.derivative(1.0 - 1e-9) - g.derivative(1.0 + 1e-9)).abs() < 1e-6);
        assert!((g.derivative(1.0) - 20.0).abs() < 1e-12);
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
