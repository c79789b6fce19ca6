//! The forces a user reads, per drive level (docs/model.md#forces): how far the weighted-sum
//! estimate is from the true contact force, how far the force into the deeper ground is from
//! the contact force, and the reaction-mass stroke against its limit.

use serde::Serialize;

use super::run::LevelRun;
use crate::error::{Result, require_in_range};

/// Valid reaction-mass stroke limits (half the actuator's stroke), in m.
pub const STROKE_LIMIT_RANGE_M: [f64; 2] = [0.005, 0.5];
/// The default stroke limit, in m: ±5 cm, a typical 60,000 lbf vibrator's actuator.
pub const DEFAULT_STROKE_LIMIT_M: f64 = 0.05;

/// The size of a difference of two force series over the run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ForceDifferences {
    /// RMS over every sample, in N.
    pub rms_n: f64,
    /// Largest magnitude, in N.
    pub peak_n: f64,
    /// RMS in % of the drive amplitude.
    pub rms_pct_of_drive: f64,
    /// Peak in % of the drive amplitude.
    pub peak_pct_of_drive: f64,
}

impl ForceDifferences {
    /// The RMS and peak of `difference`, also in % of `drive_amplitude_n`.
    pub fn of(difference: impl Iterator<Item = f64>, drive_amplitude_n: f64) -> Self {
        let (mut sum, mut peak, mut count) = (0.0, 0.0_f64, 0usize);
        for d in difference {
            sum += d * d;
            peak = peak.max(d.abs());
            count += 1;
        }
        let rms_n = (sum / count.max(1) as f64).sqrt();
        let pct = |v: f64| {
            if drive_amplitude_n > 0.0 {
                100.0 * v / drive_amplitude_n
            } else {
                0.0
            }
        };
        ForceDifferences {
            rms_n,
            peak_n: peak,
            rms_pct_of_drive: pct(rms_n),
            peak_pct_of_drive: pct(peak),
        }
    }
}

/// The forces' report of one drive level.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LevelForces {
    /// Drive level in %.
    pub level_pct: f64,
    /// (F_c − F_s) − F_ws: the weighted sum's error as an estimate of the dynamic contact force.
    pub weighted_sum_error: ForceDifferences,
    /// F_ground − F_c: what the ground masses' inertia (Winkler) or the ground node takes.
    pub ground_minus_contact: ForceDifferences,
    /// Largest |x_r − x_b| from its static position, in m (0 without a reaction mass).
    pub reaction_stroke_peak_m: f64,
    /// When it happened, in s from the sweep start.
    pub reaction_stroke_peak_s: f64,
    /// The stroke limit it is compared with, in m.
    pub stroke_limit_m: f64,
    /// When the stroke first exceeded the limit, in s (None, and left out of the JSON: it
    /// never did).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stroke_breach_s: Option<f64>,
    /// Largest |vehicle displacement| from its static position, in m.
    pub vehicle_peak_m: f64,
}

/// The forces' report of `run` with the stroke compared with `stroke_limit_m`.
pub fn level_forces(run: &LevelRun, stroke_limit_m: f64) -> Result<LevelForces> {
    let [low, high] = STROKE_LIMIT_RANGE_M;
    require_in_range("vibrator.stroke_limit_m", stroke_limit_m, low, high)?;
    let f = &run.forces;
    let contact = &run.contact_force_n;
    let weighted_sum_error = ForceDifferences::of(
        contact
            .iter()
            .zip(&f.weighted_sum_force_n)
            .map(|(c, ws)| (c - run.static_force_n) - ws),
        run.drive_amplitude_n,
    );
    let ground_minus_contact = ForceDifferences::of(
        f.ground_force_n.iter().zip(contact).map(|(g, c)| g - c),
        run.drive_amplitude_n,
    );
    let (mut peak, mut peak_k) = (0.0_f64, 0);
    for (k, s) in f.reaction_stroke_m.iter().enumerate() {
        if s.abs() > peak {
            (peak, peak_k) = (s.abs(), k);
        }
    }
    let stroke_breach_s = f
        .reaction_stroke_m
        .iter()
        .position(|s| s.abs() > stroke_limit_m)
        .map(|k| run.time_s(k));
    Ok(LevelForces {
        level_pct: run.level_pct,
        weighted_sum_error,
        ground_minus_contact,
        reaction_stroke_peak_m: peak,
        reaction_stroke_peak_s: run.time_s(peak_k),
        stroke_limit_m,
        stroke_breach_s,
        vehicle_peak_m: f
            .vehicle_displacement_m
            .iter()
            .fold(0.0, |m: f64, x| m.max(x.abs())),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn differences_are_rms_and_peak_in_percent_of_the_drive() {
        let d = ForceDifferences::of([3.0, -4.0].into_iter(), 100.0);
        assert!((d.rms_n - (12.5_f64).sqrt()).abs() < 1e-12);
        assert_eq!(d.peak_n, 4.0);
        assert!((d.peak_pct_of_drive - 4.0).abs() < 1e-12);
    }
}
