//! The controller's causal demodulation of the fundamental along the sweep phase
//! (docs/model.md#the-ground-force-controller): for a signal s and the sweep phase φ(t) in
//! cycles, the phasor Â e^{iθ} = 2i ⟨s e^{−i2πφ}⟩ over the last whole cycle of φ, so that
//! s = Â sin(2πφ + θ) gives back Â and θ.
//!
//! The mean is taken in φ, not in time: over exactly one cycle of φ the 2f ripple
//! e^{−i4πφ} and every harmonic integrate to zero even while the frequency sweeps, which a
//! mean over a fixed time does not. It is written here because it must run sample by sample
//! inside the integration (the spectra's demodulation works on a finished record): running
//! trapezoid sums in φ, the window's start interpolated between two samples.

use std::f64::consts::PI;

use realfft::num_complex::Complex64;

/// Running demodulation of `N` signals over the last cycle of the sweep phase.
#[derive(Debug, Clone)]
pub struct Demodulator<const N: usize> {
    /// φ at each sample, in cycles.
    phase_cycles: Vec<f64>,
    /// Trapezoid sums ∫ s e^{−i2πφ} dφ from the first sample to each sample.
    sums: Vec<[Complex64; N]>,
    /// The signals at each sample.
    values: Vec<[f64; N]>,
    /// s e^{−i2πφ} at the last sample.
    last: [Complex64; N],
    /// The last sample at or before the window's start.
    start: usize,
}

impl<const N: usize> Default for Demodulator<N> {
    fn default() -> Self {
        Self::with_capacity(0)
    }
}

impl<const N: usize> Demodulator<N> {
    /// An empty demodulator with room for `samples`.
    pub fn with_capacity(samples: usize) -> Self {
        Demodulator {
            phase_cycles: Vec::with_capacity(samples),
            sums: Vec::with_capacity(samples),
            values: Vec::with_capacity(samples),
            last: [Complex64::new(0.0, 0.0); N],
            start: 0,
        }
    }

    /// Add the signals' values at sweep phase `phase_cycles` (non-decreasing); the phasors
    /// over the last cycle, once a whole cycle has been seen.
    pub fn push(&mut self, phase_cycles: f64, values: [f64; N]) -> Option<[Complex64; N]> {
        let turn = Complex64::from_polar(1.0, -2.0 * PI * phase_cycles);
        let now: [Complex64; N] = std::array::from_fn(|i| values[i] * turn);
        let sum = match (self.sums.last(), self.phase_cycles.last()) {
            (Some(previous), Some(&phi)) => {
                let half_step = 0.5 * (phase_cycles - phi);
                std::array::from_fn(|i| previous[i] + half_step * (self.last[i] + now[i]))
            }
            _ => [Complex64::new(0.0, 0.0); N],
        };
        self.phase_cycles.push(phase_cycles);
        self.sums.push(sum);
        self.values.push(values);
        self.last = now;
        self.over_last_cycle()
    }

    /// 2i × the mean over the last cycle of φ, or `None` before a whole cycle.
    fn over_last_cycle(&mut self) -> Option<[Complex64; N]> {
        let k = self.phase_cycles.len() - 1;
        let from = self.phase_cycles[k] - 1.0;
        if self.phase_cycles[0] > from {
            return None;
        }
        while self.phase_cycles[self.start + 1] <= from {
            self.start += 1;
        }
        let (j, phi, s) = (self.start, &self.phase_cycles, &self.values);
        let u = (from - phi[j]) / (phi[j + 1] - phi[j]);
        let turn_j = Complex64::from_polar(1.0, -2.0 * PI * phi[j]);
        let turn_from = Complex64::from_polar(1.0, -2.0 * PI * from);
        let two_i = Complex64::new(0.0, 2.0);
        Some(std::array::from_fn(|i| {
            // The trapezoid from sample j to the window's start, the signal interpolated
            // there and the turn exact.
            let s_from = s[j][i] + u * (s[j + 1][i] - s[j][i]);
            let part = 0.5 * (from - phi[j]) * (s[j][i] * turn_j + s_from * turn_from);
            two_i * (self.sums[k][i] - self.sums[j][i] - part)
        }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::sweep::paper_sweep;

    #[test]
    fn a_swept_sine_gives_its_amplitude_and_phase_and_the_ripple_stays_out() {
        let sweep = paper_sweep();
        let mut demodulator = Demodulator::<2>::with_capacity(sweep.sample_count());
        let (mut worst_amplitude, mut worst_phase): (f64, f64) = (0.0, 0.0);
        let mut seen = 0;
        for k in 0..(sweep.duration_s() * sweep.sample_rate_hz()) as usize {
            let phi = sweep.phase_cycles(sweep.time_s(k));
            let s = 3.0 * (2.0 * PI * phi + 0.7).sin();
            // A second harmonic and a third, as a nonlinear contact makes them.
            let distorted = s + 0.5 * (4.0 * PI * phi).sin() + 0.3 * (6.0 * PI * phi).cos();
            if let Some([p, q]) = demodulator.push(phi, [s, distorted]) {
                seen += 1;
                for z in [p, q] {
                    worst_amplitude = worst_amplitude.max((z.norm() / 3.0 - 1.0).abs());
                    worst_phase = worst_phase.max((z.arg() - 0.7).abs());
                }
            }
        }
        assert!(seen > 20_000, "{seen}");
        assert!(worst_amplitude < 1e-3, "amplitude error {worst_amplitude}");
        assert!(worst_phase.to_degrees() < 0.1, "phase error {worst_phase}");
    }

    #[test]
    fn nothing_is_given_before_a_whole_cycle() {
        let mut demodulator = Demodulator::<1>::default();
        assert!(demodulator.push(0.0, [1.0]).is_none());
        assert!(demodulator.push(0.6, [1.0]).is_none());
        assert!(demodulator.push(1.0, [1.0]).is_some());
    }
}
