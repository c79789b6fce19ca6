//! Fixed-step classical 4th-order Runge–Kutta (docs/model.md#numerics).
//!
//! The contact forces are continuous with a kink where a spring touches, the systems have
//! 2 or 2N + 2 states and are not stiff, and the output is wanted on a fixed sample grid: a
//! fixed-step RK4 fits all three. It is a dozen lines, so it is written here rather than taken
//! from an ODE crate, and it keeps its stage buffers between steps so a run allocates once.

/// A first-order system ẏ = f(t, y).
pub trait System {
    /// Number of states.
    fn dimension(&self) -> usize;
    /// Write f(t, y) into `rate`.
    fn rate(&self, t_s: f64, state: &[f64], rate: &mut [f64]);
}

/// Stage buffers of the classical RK4 scheme.
#[derive(Debug, Clone)]
pub struct Rk4 {
    k1: Vec<f64>,
    k2: Vec<f64>,
    k3: Vec<f64>,
    k4: Vec<f64>,
    stage: Vec<f64>,
}

impl Rk4 {
    /// Buffers for a system of `dimension` states.
    pub fn new(dimension: usize) -> Self {
        let zeros = || vec![0.0; dimension];
        Rk4 {
            k1: zeros(),
            k2: zeros(),
            k3: zeros(),
            k4: zeros(),
            stage: zeros(),
        }
    }

    /// Advance `state` from `t_s` by `h_s`:
    /// y ← y + h/6 (k1 + 2 k2 + 2 k3 + k4).
    pub fn step<S: System>(&mut self, system: &S, t_s: f64, state: &mut [f64], h_s: f64) {
        let half = 0.5 * h_s;
        system.rate(t_s, state, &mut self.k1);
        offset(&mut self.stage, state, half, &self.k1);
        system.rate(t_s + half, &self.stage, &mut self.k2);
        offset(&mut self.stage, state, half, &self.k2);
        system.rate(t_s + half, &self.stage, &mut self.k3);
        offset(&mut self.stage, state, h_s, &self.k3);
        system.rate(t_s + h_s, &self.stage, &mut self.k4);
        let sixth = h_s / 6.0;
        let stages = self.k1.iter().zip(&self.k2).zip(&self.k3).zip(&self.k4);
        for (y, (((k1, k2), k3), k4)) in state.iter_mut().zip(stages) {
            *y += sixth * (k1 + 2.0 * (k2 + k3) + k4);
        }
    }

    /// The rate f(t, y) at the start of the last step (its first stage), e.g. the acceleration
    /// at a sample.
    pub fn start_rate(&self) -> &[f64] {
        &self.k1
    }
}

/// out = y + a · k
fn offset(out: &mut [f64], y: &[f64], a: f64, k: &[f64]) {
    for ((o, &yi), &ki) in out.iter_mut().zip(y).zip(k) {
        *o = yi + a * ki;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// m ẍ + c ẋ + k x = 0.
    struct Oscillator {
        mass_kg: f64,
        damping_ns_per_m: f64,
        stiffness_n_per_m: f64,
    }

    impl System for Oscillator {
        fn dimension(&self) -> usize {
            2
        }
        fn rate(&self, _t: f64, y: &[f64], r: &mut [f64]) {
            r[0] = y[1];
            r[1] = -(self.damping_ns_per_m * y[1] + self.stiffness_n_per_m * y[0]) / self.mass_kg;
        }
    }

    /// Exact free response from x(0) = x0, ẋ(0) = 0 of an underdamped oscillator.
    fn exact(o: &Oscillator, x0: f64, t: f64) -> f64 {
        let wn = (o.stiffness_n_per_m / o.mass_kg).sqrt();
        let zeta = o.damping_ns_per_m / (2.0 * (o.stiffness_n_per_m * o.mass_kg).sqrt());
        let wd = wn * (1.0 - zeta * zeta).sqrt();
        x0 * (-zeta * wn * t).exp() * ((wd * t).cos() + zeta * wn / wd * (wd * t).sin())
    }

    fn max_error(o: &Oscillator, h: f64, periods: f64) -> f64 {
        let period = 2.0 * std::f64::consts::PI / (o.stiffness_n_per_m / o.mass_kg).sqrt();
        let steps = (periods * period / h).round() as usize;
        let mut rk = Rk4::new(o.dimension());
        let mut y = [1e-3, 0.0];
        let mut worst: f64 = 0.0;
        for k in 0..steps {
            rk.step(o, k as f64 * h, &mut y, h);
            worst = worst.max((y[0] - exact(o, 1e-3, (k + 1) as f64 * h)).abs());
        }
        worst / 1e-3
    }

    #[test]
    fn matches_the_exact_damped_oscillator_with_fourth_order_error() {
        // 2200 kg on 5e8 N/m (76 Hz) with 5 % damping, 20 periods.
        let o = Oscillator {
            mass_kg: 2200.0,
            stiffness_n_per_m: 5e8,
            damping_ns_per_m: 0.05 * 2.0 * (5e8_f64 * 2200.0).sqrt(),
        };
        let coarse = max_error(&o, 2.5e-4, 20.0);
        let fine = max_error(&o, 1.25e-4, 20.0);
        assert!(coarse < 3e-5, "{coarse}");
        let order = (coarse / fine).log2();
        assert!((3.7..4.3).contains(&order), "order {order}");
    }
}
