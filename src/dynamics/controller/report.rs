//! What the controller did in one run (docs/model.md#the-ground-force-controller): when it
//! settled, how far the weighted sum's fundamental stayed from the target and the reference's
//! phase from the pilot's, and how often the actuator was at its limit.

use serde::Serialize;

use super::spec::ControlSpec;
use crate::dynamics::sweep::Sweep;

/// Amplitude error within which the loop counts as settled (1 %).
pub const SETTLED_AMPLITUDE_ERROR: f64 = 0.01;
/// Phase error within which the loop counts as settled, in degrees.
pub const SETTLED_PHASE_ERROR_DEG: f64 = 2.0;

/// The loop's errors at one sample, measured over the last cycle of the sweep phase.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Observation {
    pub time_s: f64,
    /// |Ŵ| / (L F_max |P̂|) − 1.
    pub amplitude_error: f64,
    /// arg(R̂ / P̂) in rad.
    pub phase_error_rad: f64,
    pub actuator_amplitude_n: f64,
    pub phase_correction_rad: f64,
}

/// The controller report of one run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ControlReport {
    /// The loop's settings.
    pub spec: ControlSpec,
    /// The weighted sum's target fundamental L F_max, in N.
    pub target_n: f64,
    /// Start of the span the errors are judged over, in s: the first sample whose one-cycle
    /// window lies after the start taper.
    pub judged_from_s: f64,
    /// End of that span, in s: the start of the end taper.
    pub judged_to_s: f64,
    /// The first time, from the first whole cycle of the sweep, after which the amplitude error
    /// stays within 1 % and the phase error within 2° to the span's end, in s (`None`: never).
    pub settle_time_s: Option<f64>,
    /// The sweep frequency there, in Hz.
    pub settle_frequency_hz: Option<f64>,
    /// Rms amplitude error over the span after settling (the whole span when it never
    /// settled).
    pub amplitude_error_rms: f64,
    /// Largest |amplitude error| after settling (over the whole span when it never settled).
    pub amplitude_error_max: f64,
    /// Largest |phase error| after settling, in degrees (likewise).
    pub phase_error_max_deg: f64,
    /// Fraction of the sweep's samples at which the command exceeded the actuator limit.
    pub limit_fraction: f64,
    /// Largest actuator amplitude A the loop asked for, in N.
    pub peak_actuator_amplitude_n: f64,
    /// Whether the weighted sum reached its target and stayed there.
    pub target_reached: bool,
    /// Time of each sample from the first whole cycle to the span's end, in s.
    #[serde(skip)]
    pub time_s: Vec<f64>,
    /// Amplitude error at each sample from the first whole cycle to the span's end.
    #[serde(skip)]
    pub amplitude_error: Vec<f64>,
    /// Phase error at each sample from the first whole cycle to the span's end, in degrees.
    #[serde(skip)]
    pub phase_error_deg: Vec<f64>,
    /// Actuator amplitude A at each sample from the first whole cycle to the span's end, in N.
    #[serde(skip)]
    pub actuator_amplitude_n: Vec<f64>,
    /// Phase correction ψ at each sample from the first whole cycle to the span's end, in degrees.
    #[serde(skip)]
    pub phase_correction_deg: Vec<f64>,
}

impl ControlReport {
    pub(super) fn of(
        spec: ControlSpec,
        sweep: &Sweep,
        target_n: f64,
        observations: Vec<Observation>,
        clipped_samples: usize,
    ) -> Self {
        let first_phase = sweep.phase_cycles(sweep.taper_s()) + 1.0;
        let judged_to_s = sweep.duration_s() - sweep.taper_s();
        let untapered = |o: &Observation| sweep.phase_cycles(o.time_s) >= first_phase;
        let seen: Vec<&Observation> = observations
            .iter()
            .filter(|o| o.time_s <= judged_to_s)
            .collect();
        let within = |o: &&Observation| {
            o.amplitude_error.abs() <= SETTLED_AMPLITUDE_ERROR
                && o.phase_error_rad.to_degrees().abs() <= SETTLED_PHASE_ERROR_DEG
        };
        let settled_from = seen.iter().rposition(|o| !within(o)).map_or(0, |k| k + 1);
        let settle_time_s = seen.get(settled_from).map(|o| o.time_s);
        let judged: Vec<&Observation> = seen.iter().copied().filter(|o| untapered(o)).collect();
        let after: Vec<&Observation> = judged
            .iter()
            .copied()
            .filter(|o| settle_time_s.is_none_or(|t| o.time_s >= t))
            .collect();
        let count = after.len().max(1) as f64;
        let sweep_samples = (sweep.duration_s() * sweep.sample_rate_hz()).max(1.0);
        ControlReport {
            spec,
            target_n,
            judged_from_s: judged.first().map_or(judged_to_s, |o| o.time_s),
            judged_to_s,
            settle_time_s,
            settle_frequency_hz: settle_time_s.map(|t| sweep.frequency_hz(t)),
            amplitude_error_rms: (after.iter().map(|o| o.amplitude_error.powi(2)).sum::<f64>()
                / count)
                .sqrt(),
            amplitude_error_max: after
                .iter()
                .fold(0.0, |m, o| m.max(o.amplitude_error.abs())),
            phase_error_max_deg: after
                .iter()
                .fold(0.0, |m, o| m.max(o.phase_error_rad.to_degrees().abs())),
            limit_fraction: clipped_samples as f64 / sweep_samples,
            peak_actuator_amplitude_n: observations
                .iter()
                .fold(target_n, |m, o| m.max(o.actuator_amplitude_n)),
            target_reached: settle_time_s.is_some(),
            time_s: seen.iter().map(|o| o.time_s).collect(),
            amplitude_error: seen.iter().map(|o| o.amplitude_error).collect(),
            phase_error_deg: seen
                .iter()
                .map(|o| o.phase_error_rad.to_degrees())
                .collect(),
            actuator_amplitude_n: seen.iter().map(|o| o.actuator_amplitude_n).collect(),
            phase_correction_deg: seen
                .iter()
                .map(|o| o.phase_correction_rad.to_degrees())
                .collect(),
        }
    }

    /// One line on what the loop achieved, naming the actuator limit when it kept the target
    /// out of reach.
    pub fn verdict(&self) -> String {
        let errors = format!(
            "amplitude error rms {:.2} % max {:.2} %, phase error max {:.2} deg",
            100.0 * self.amplitude_error_rms,
            100.0 * self.amplitude_error_max,
            self.phase_error_max_deg
        );
        match (self.settle_time_s, self.settle_frequency_hz) {
            (Some(t), Some(f)) => format!(
                "target reached: settled at {t:.3} s ({f:.1} Hz); {errors}; at the actuator \
                 limit {:.1} % of the sweep",
                100.0 * self.limit_fraction
            ),
            _ if self.limit_fraction > 0.0 => format!(
                "target NOT reached: the actuator limit of {:.0} kN clipped the drive for \
                 {:.1} % of the sweep (the ground needs up to {:.0} kN); {errors}",
                self.spec.actuator_force_limit_n / 1e3,
                100.0 * self.limit_fraction,
                self.peak_actuator_amplitude_n / 1e3
            ),
            _ => format!(
                "target NOT reached: the errors stay above {:.0} % / {SETTLED_PHASE_ERROR_DEG:.0} \
                 deg to the end of the sweep; {errors}",
                100.0 * SETTLED_AMPLITUDE_ERROR
            ),
        }
    }
}
