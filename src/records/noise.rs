//! Measurement noise on a synthetic record (docs/model.md#field-records): white Gaussian noise
//! of a stated rms, in m/s², added to each accelerometer channel, seeded so that a run is
//! reproducible. The pilot is the controller's own electrical signal and stays clean; so does
//! a geophone column (its noise would be in m/s, a different sensor).

use std::f64::consts::TAU;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::synthetic::SyntheticRecord;
use crate::error::{Result, require_in_range};

/// Valid noise rms per accelerometer channel, in m/s² (10 m/s² is about 1 g: far beyond any
/// usable record).
pub const NOISE_RMS_RANGE_M_S2: [f64; 2] = [0.0, 10.0];
/// The default noise rms, in m/s²: 0.01 m/s² (about 1 mg) over the record's whole band, an
/// estimate of the wide-band noise floor of a vibrator's piezoelectric accelerometers and their
/// recording channel, not a measured value. (The truck's own shaking is driven by the sweep and
/// is part of the model's signal, not noise.)
pub const DEFAULT_NOISE_RMS_M_S2: f64 = 0.01;

/// White Gaussian noise of one rms on every accelerometer channel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeasurementNoise {
    /// Standard deviation of every sample's noise, in m/s².
    pub rms_m_s2: f64,
    /// Seed of the ChaCha8 generator.
    pub seed: u64,
}

/// Channels a record's noise is drawn for, each from its own ChaCha stream.
const CHANNELS: u64 = 2;

impl MeasurementNoise {
    /// Check the rms (named `noise rms` in the error).
    pub fn validate(&self) -> Result<()> {
        let [low, high] = NOISE_RMS_RANGE_M_S2;
        require_in_range("noise rms", self.rms_m_s2, low, high).map(|_| ())
    }

    /// Add the noise to every sweep of `record`; `take` numbers the record in a sequence so
    /// that every take, sweep and channel gets its own ChaCha stream of the one seed.
    pub fn apply(&self, record: &mut SyntheticRecord, take: u64) -> Result<()> {
        self.validate()?;
        let sweeps = record.sweeps.len() as u64;
        for (k, sweep) in record.sweeps.iter_mut().enumerate() {
            let first_stream = (take * sweeps + k as u64) * CHANNELS;
            let channels = [
                &mut sweep.reaction_mass_accel_m_s2,
                &mut sweep.base_plate_accel_m_s2,
            ];
            for (c, channel) in channels.into_iter().enumerate() {
                let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
                rng.set_stream(first_stream + c as u64);
                for v in channel.iter_mut() {
                    *v += self.rms_m_s2 * standard_normal(&mut rng);
                }
            }
        }
        Ok(())
    }
}

/// One standard normal draw by the Box–Muller transform (exact; written here rather than
/// adding a distributions crate for one formula).
fn standard_normal(rng: &mut impl Rng) -> f64 {
    // 1 − u lies in (0, 1], so the logarithm is finite.
    let u: f64 = 1.0 - rng.random::<f64>();
    let v: f64 = rng.random();
    (-2.0 * u.ln()).sqrt() * (TAU * v).cos()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::records::SyntheticSweep;

    fn quiet_record(samples: usize) -> SyntheticRecord {
        let sweep = |level_pct| SyntheticSweep {
            level_pct,
            reaction_mass_accel_m_s2: vec![0.0; samples],
            base_plate_accel_m_s2: vec![0.0; samples],
            pilot: vec![0.0; samples],
            geophone_m_per_s: None,
        };
        SyntheticRecord {
            comments: Vec::new(),
            sample_rate_hz: 1000.0,
            sweeps: vec![sweep(10.0), sweep(50.0)],
        }
    }

    #[test]
    fn the_noise_has_its_rms_and_zero_mean_independent_per_channel_and_reproducible() {
        let noise = MeasurementNoise {
            rms_m_s2: 0.5,
            seed: 7,
        };
        let mut record = quiet_record(200_000);
        noise.apply(&mut record, 3).unwrap();
        let stats = |v: &[f64]| {
            let n = v.len() as f64;
            let mean = v.iter().sum::<f64>() / n;
            (mean, (v.iter().map(|x| x * x).sum::<f64>() / n).sqrt())
        };
        let s = &record.sweeps[0];
        for channel in [&s.reaction_mass_accel_m_s2, &s.base_plate_accel_m_s2] {
            let (mean, rms) = stats(channel);
            // 200,000 draws: the rms within 1 % (its spread is 0.5 · 0.16 %), the mean within
            // 5 standard errors.
            assert!((rms / 0.5 - 1.0).abs() < 0.01, "rms {rms}");
            assert!(mean.abs() < 5.0 * 0.5 / (200_000f64).sqrt(), "mean {mean}");
        }
        assert!(s.pilot.iter().all(|p| *p == 0.0), "the pilot stays clean");
        let correlation: f64 = s
            .reaction_mass_accel_m_s2
            .iter()
            .zip(&s.base_plate_accel_m_s2)
            .map(|(a, b)| a * b)
            .sum::<f64>()
            / (200_000.0 * 0.25);
        assert!(
            correlation.abs() < 0.02,
            "channels correlated: {correlation}"
        );
        assert_ne!(
            record.sweeps[0].base_plate_accel_m_s2,
            record.sweeps[1].base_plate_accel_m_s2
        );
        let mut again = quiet_record(200_000);
        noise.apply(&mut again, 3).unwrap();
        assert_eq!(again, record);
        let mut other_take = quiet_record(200_000);
        noise.apply(&mut other_take, 4).unwrap();
        assert_ne!(other_take, record);
    }

    #[test]
    fn a_noise_rms_outside_its_range_is_refused_naming_it() {
        for rms in [-0.1, 10.5, f64::NAN] {
            let noise = MeasurementNoise {
                rms_m_s2: rms,
                seed: 1,
            };
            let e = noise
                .apply(&mut quiet_record(4), 0)
                .unwrap_err()
                .to_string();
            assert!(e.contains("noise rms") && e.contains("10"), "{e}");
        }
    }
}
