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
    /// Write f(t, y + a k) into `rate`: one RK4 stage. `stage` has room for y + a k; a system
    /// may instead form the stage state unit by unit inside its own rate loop (one pass over
    /// the states instead of two), with the same sums.
    fn stage_rate(
        &self,
        t_s: f64,
        state: &[f64],
        a: f64,
        k: &[f64],
        stage: &mut [f64],
        rate: &mut [f64],
    ) {
        offset(stage, state, a, k);
        self.rate(t_s, stage, rate);
    }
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
        system.rate(t_s, state, &mut self.k1);
        self.step_from_start_rate(system, t_s, state, h_s);
    }

    /// The same step with its first stage, k1 = f(t, y), already written into
    /// [`Rk4::start_rate_mut`] (a caller that evaluates it together with something else,
    /// e.g. the contact state, which takes the same overlaps).
    pub fn step_from_start_rate<S: System>(
        &mut self,
        system: &S,
        t_s: f64,
        state: &mut [f64],
        h_s: f64,
    ) {
        let half = 0.5 * h_s;
        let stage = &mut self.stage;
        system.stage_rate(t_s + half, state, half, &self.k1, stage, &mut self.k2);
        system.stage_rate(t_s + half, state, half, &self.k2, stage, &mut self.k3);
        system.stage_rate(t_s + h_s, state, h_s, &self.k3, stage, &mut self.k4);
        update(state, h_s / 6.0, [&self.k1, &self.k2, &self.k3, &self.k4]);
    }

    /// The rate f(t, y) at the start of the last step (its first stage), e.g. the acceleration
    /// at a sample.
    pub fn start_rate(&self) -> &[f64] {
        &self.k1
    }

    /// Room for the first stage of the next step, f(t, y), before
    /// [`Rk4::step_from_start_rate`].
    pub fn start_rate_mut(&mut self) -> &mut [f64] {
        &mut self.k1
    }
}

/// y ← y + h/6 (k1 + 2 k2 + 2 k3 + k4), `sixth` = h/6: with AVX2 where the processor has it
/// (the same operations in the same order, so the same values).
fn update(state: &mut [f64], sixth: f64, stages: [&[f64]; 4]) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the processor has AVX2, checked just above.
        return unsafe { update_avx2(state, sixth, stages) };
    }
    update_portable(state, sixth, stages);
}

/// [`update`] compiled for AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn update_avx2(state: &mut [f64], sixth: f64, stages: [&[f64]; 4]) {
    update_portable(state, sixth, stages);
}

/// The body of [`update`]: slices of one length, so the loop runs without bounds checks and
/// vectorises.
#[inline(always)]
fn update_portable(state: &mut [f64], sixth: f64, [k1, k2, k3, k4]: [&[f64]; 4]) {
    let n = state.len();
    let (k1, k2, k3, k4) = (&k1[..n], &k2[..n], &k3[..n], &k4[..n]);
    for i in 0..n {
        state[i] += sixth * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
    }
}

/// out = y + a · k (slices of one length: no bounds checks, vectorised).
pub fn offset(out: &mut [f64], y: &[f64], a: f64, k: &[f64]) {
    let n = out.len();
    let (y, k) = (&y[..n], &k[..n]);
    for i in 0..n {
        out[i] = y[i] + a * k[i];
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
