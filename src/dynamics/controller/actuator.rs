//! The discrete ground-force loop (docs/model.md#the-ground-force-controller): a digital
//! controller updated once per output sample, its amplitude A and phase correction ψ held over
//! the integrator's sub-steps while the sinusoid is evaluated at every stage.
//!
//! At each sample the [`Demodulator`] gives, over the last cycle of the sweep phase, the
//! phasors of the pilot P, the actuator force F, the weighted sum W and the phase reference R.
//! Their ratios H_W = W / F and H_R = R / F are the ground's transfer at the window's
//! frequency, whatever A and ψ did inside the window; referred to the present A and ψ the
//! errors are ln(L F_max) − ln(A |H_W|) and arg(H_R) + ψ, and
//!
//! ```text
//! ln A ← ln A + α_A (ln(L F_max) − ln(A |H_W|))      α_A = 1 − exp(−Δt / τ_A)
//! ψ    ← ψ    − α_φ wrap(arg H_R + ψ)                 α_φ = 1 − exp(−Δt / τ_φ)
//! ```
//!
//! integral action on ln A and on ψ with time constants τ_A and τ_φ. Referring the window's
//! measurement to the present A and ψ keeps the window's half-cycle delay out of the loop, so
//! it is stable for any time constant down to a sample. The loop starts at the open-loop
//! values, runs through the start taper and the untapered sweep, and holds A and ψ through the
//! end taper: there the drive winds down faster than the ground's response within one cycle,
//! and a loop that went on would read that lag as a falling transfer and push A up.

use std::f64::consts::PI;

use realfft::num_complex::Complex64;

use super::demodulate::Demodulator;
use super::report::{ControlReport, Observation};
use super::spec::ControlSpec;
use crate::dynamics::sweep::Sweep;

/// The actuator's command held over one sample interval.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Actuation {
    /// Amplitude A in N.
    pub amplitude_n: f64,
    /// Phase correction ψ in rad.
    pub phase_rad: f64,
    /// Largest |F_a| in N.
    pub limit_n: f64,
}

impl Actuation {
    /// The unclipped command A w(t) sin(2π φ(t) + ψ), in N.
    pub fn command_n(&self, sweep: &Sweep, t_s: f64) -> f64 {
        let w = sweep.taper(t_s);
        if w == 0.0 {
            0.0
        } else {
            self.amplitude_n * w * (2.0 * PI * sweep.phase_cycles(t_s) + self.phase_rad).sin()
        }
    }

    /// The actuator force F_a: the command clipped at ± the limit, in N.
    pub fn force_n(&self, sweep: &Sweep, t_s: f64) -> f64 {
        self.command_n(sweep, t_s)
            .clamp(-self.limit_n, self.limit_n)
    }
}

/// The loop's state through one run.
#[derive(Debug, Clone)]
pub struct GroundForceLoop {
    spec: ControlSpec,
    sweep: Sweep,
    target_n: f64,
    /// Start of the end taper, in s: A and ψ are held from here.
    hold_from_s: f64,
    actuation: Actuation,
    demodulator: Demodulator<4>,
    amplitude_gain: f64,
    phase_gain: f64,
    observations: Vec<Observation>,
    clipped_samples: usize,
}

impl GroundForceLoop {
    /// The loop at its open-loop start (A = L F_max, ψ = 0) for a weighted-sum target of
    /// `target_n` = L F_max on `sweep`.
    pub fn new(spec: ControlSpec, sweep: Sweep, target_n: f64) -> Self {
        let dt = sweep.sample_interval_s();
        let samples = sweep.sample_count();
        GroundForceLoop {
            spec,
            sweep,
            target_n,
            hold_from_s: sweep.duration_s() - sweep.taper_s(),
            actuation: Actuation {
                amplitude_n: target_n,
                phase_rad: 0.0,
                limit_n: spec.actuator_force_limit_n,
            },
            demodulator: Demodulator::with_capacity(samples),
            amplitude_gain: 1.0 - (-dt / spec.amplitude_time_constant_s).exp(),
            phase_gain: 1.0 - (-dt / spec.phase_time_constant_s).exp(),
            observations: Vec::with_capacity(samples),
            clipped_samples: 0,
        }
    }

    /// The command for the next sample interval.
    pub fn actuation(&self) -> Actuation {
        self.actuation
    }

    /// Take the sample at `t_s`: the actuator force applied there, the weighted sum and the
    /// phase reference (N); update A and ψ for the next interval.
    pub fn observe(&mut self, t_s: f64, actuator_n: f64, weighted_sum_n: f64, reference_n: f64) {
        if self.actuation.command_n(&self.sweep, t_s).abs() > self.actuation.limit_n {
            self.clipped_samples += 1;
        }
        let phi = self.sweep.phase_cycles(t_s);
        let pilot = self.sweep.signal(t_s);
        let phasors = self
            .demodulator
            .push(phi, [pilot, actuator_n, weighted_sum_n, reference_n]);
        let Some([p, f, w, r]) = phasors else {
            return;
        };
        if t_s > self.hold_from_s || p.norm() == 0.0 || f.norm() == 0.0 {
            return;
        }
        self.observations.push(Observation {
            time_s: t_s,
            amplitude_error: w.norm() / (self.target_n * p.norm()) - 1.0,
            phase_error_rad: (r / p).arg(),
            actuator_amplitude_n: self.actuation.amplitude_n,
            phase_correction_rad: self.actuation.phase_rad,
        });
        self.update(w / f, r / f);
    }

    /// One step of integral action on ln A and ψ from the transfers H_W and H_R.
    fn update(&mut self, weighted_sum_per_actuator: Complex64, reference_per_actuator: Complex64) {
        let a = &mut self.actuation;
        let referred = a.amplitude_n * weighted_sum_per_actuator.norm();
        if referred > 0.0 && referred.is_finite() {
            a.amplitude_n *= (self.amplitude_gain * (self.target_n / referred).ln()).exp();
        }
        let error = (reference_per_actuator * Complex64::from_polar(1.0, a.phase_rad)).arg();
        if error.is_finite() {
            a.phase_rad -= self.phase_gain * error;
        }
    }

    /// The run's controller report.
    pub fn report(self) -> ControlReport {
        ControlReport::of(
            self.spec,
            &self.sweep,
            self.target_n,
            self.observations,
            self.clipped_samples,
        )
    }
}
