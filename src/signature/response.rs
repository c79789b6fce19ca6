//! The far-field P wave below the plate (docs/model.md#the-signature-at-depth): the homogeneous
//! elastic half-space's P speed, the on-axis displacement of a vertical surface force (Miller &
//! Pursey 1954), an optional constant-Q attenuation, and the vertical geophone's velocity.

use std::f64::consts::PI;

use realfft::num_complex::Complex64;
use serde::{Deserialize, Serialize};

use crate::dynamics::ground::SOIL_DENSITY_RANGE_KG_PER_M3;
use crate::error::{Error, Result, number_text, require_in_range, require_positive};
use crate::spectra::{inverse_spectrum, linear_fft_length, spectrum};

/// Valid receiver depths z, in m: deep enough to be in the far field of the plate and of the
/// sweep's longest wavelength (about 100 m at 8 Hz on the reference soil), shallower than a
/// deep borehole.
pub const RECEIVER_DEPTH_RANGE_M: [f64; 2] = [10.0, 10_000.0];
/// The receiver depth of the paper's borehole geophone (Fig. 11), in m.
pub const DEFAULT_RECEIVER_DEPTH_M: f64 = 850.0;
/// Valid constant quality factors Q of the P wave: 5 (very lossy near-surface soil) to 1000
/// (practically elastic rock).
pub const QUALITY_FACTOR_RANGE: [f64; 2] = [5.0, 1000.0];
/// Largest Poisson ratio the P speed accepts: V_p grows without bound as ν → 1/2.
pub const MAX_POISSON_RATIO: f64 = 0.499;

/// The homogeneous elastic half-space the P wave travels through.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HalfSpace {
    shear_modulus_pa: f64,
    poisson_ratio: f64,
    density_kg_per_m3: f64,
}

impl HalfSpace {
    /// The soil of shear modulus G, Poisson ratio ν in [0, [`MAX_POISSON_RATIO`]] and density
    /// ρ in [`SOIL_DENSITY_RANGE_KG_PER_M3`].
    pub fn new(shear_modulus_pa: f64, poisson_ratio: f64, density_kg_per_m3: f64) -> Result<Self> {
        require_positive("soil.shear_modulus_pa", shear_modulus_pa)?;
        if !(poisson_ratio.is_finite() && (0.0..=MAX_POISSON_RATIO).contains(&poisson_ratio)) {
            return Err(Error::invalid(
                "soil.poisson_ratio",
                number_text(poisson_ratio),
                &format!(
                    "a number in [0, {MAX_POISSON_RATIO}] for the P wave (its speed is unbounded at 0.5)"
                ),
            ));
        }
        let [low, high] = SOIL_DENSITY_RANGE_KG_PER_M3;
        require_in_range("ground.density_kg_per_m3", density_kg_per_m3, low, high)?;
        Ok(HalfSpace {
            shear_modulus_pa,
            poisson_ratio,
            density_kg_per_m3,
        })
    }

    /// The P-wave modulus λ + 2G = 2G (1 − ν) / (1 − 2ν) = ρ V_p², in Pa.
    pub fn p_wave_modulus_pa(&self) -> f64 {
        let nu = self.poisson_ratio;
        2.0 * self.shear_modulus_pa * (1.0 - nu) / (1.0 - 2.0 * nu)
    }

    /// V_p = √((λ + 2G) / ρ), in m/s.
    pub fn p_wave_speed_m_per_s(&self) -> f64 {
        (self.p_wave_modulus_pa() / self.density_kg_per_m3).sqrt()
    }
}

/// Where the geophone sits and how the ground attenuates: the scenario's optional `receiver`
/// section, in RON `receiver: (depth_m: 850.0, quality_factor: Some(60.0))`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Receiver {
    /// Depth z below the plate's centre, in m.
    #[serde(default = "default_depth")]
    pub depth_m: f64,
    /// Constant quality factor Q of the P wave; `None`: purely elastic.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub quality_factor: Option<f64>,
}

fn default_depth() -> f64 {
    DEFAULT_RECEIVER_DEPTH_M
}

impl Default for Receiver {
    /// The paper's borehole geophone at 850 m in an elastic ground.
    fn default() -> Self {
        Receiver {
            depth_m: DEFAULT_RECEIVER_DEPTH_M,
            quality_factor: None,
        }
    }
}

impl Receiver {
    /// Check z in [`RECEIVER_DEPTH_RANGE_M`] and Q (if any) in [`QUALITY_FACTOR_RANGE`].
    pub fn validate(&self) -> Result<()> {
        let [low, high] = RECEIVER_DEPTH_RANGE_M;
        require_in_range("receiver.depth_m", self.depth_m, low, high)?;
        if let Some(q) = self.quality_factor {
            let [low, high] = QUALITY_FACTOR_RANGE;
            require_in_range("receiver.quality_factor", q, low, high)?;
        }
        Ok(())
    }
}

/// The on-axis far-field P response of the half-space at the receiver.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FarField {
    /// The receiver it is the response at.
    pub receiver: Receiver,
    /// P speed V_p, in m/s.
    pub p_wave_speed_m_per_s: f64,
    /// Travel time z / V_p, in s.
    pub travel_time_s: f64,
    /// u_z / F = 1 / (2π ρ V_p² z), in m/N.
    pub displacement_per_force_m_per_n: f64,
    /// t* = z / (V_p Q), in s (0 without Q).
    pub attenuation_time_s: f64,
}

impl FarField {
    /// The response of `ground` at `receiver` (validated).
    pub fn new(ground: &HalfSpace, receiver: &Receiver) -> Result<Self> {
        receiver.validate()?;
        let v_p = ground.p_wave_speed_m_per_s();
        let z = receiver.depth_m;
        Ok(FarField {
            receiver: *receiver,
            p_wave_speed_m_per_s: v_p,
            travel_time_s: z / v_p,
            displacement_per_force_m_per_n: 1.0 / (2.0 * PI * ground.p_wave_modulus_pa() * z),
            attenuation_time_s: receiver.quality_factor.map_or(0.0, |q| z / (v_p * q)),
        })
    }

    /// The geophone's velocity per unit surface force at `f_hz`:
    /// i 2π f · e^(−i 2π f z/V_p) · e^(−π f t*) / (2π ρ V_p² z), in m/s per N. The attenuation
    /// is the constant-Q amplitude decay alone, without Kolsky–Futterman dispersion (a zero-phase
    /// operator), so it widens the wavelet without moving its peak.
    pub fn velocity_per_force(&self, f_hz: f64) -> Complex64 {
        let w = 2.0 * PI * f_hz;
        let gain =
            self.displacement_per_force_m_per_n * (-PI * f_hz * self.attenuation_time_s).exp();
        Complex64::new(0.0, w * gain) * Complex64::from_polar(1.0, -w * self.travel_time_s)
    }

    /// Samples the arrival needs after the force's last one: the travel time, rounded up.
    pub fn delay_samples(&self, sample_rate_hz: f64) -> usize {
        (self.travel_time_s * sample_rate_hz).ceil() as usize
    }

    /// The vertical geophone's velocity trace (m/s, down positive) from the dynamic force on the
    /// ground (N, down positive) sampled at `sample_rate_hz`, as long as the force plus the
    /// travel time. Applied in the frequency domain on a zero-padded FFT, so the delay is exact
    /// to a fraction of a sample and nothing wraps around.
    pub fn geophone_velocity_m_per_s(&self, force_n: &[f64], sample_rate_hz: f64) -> Vec<f64> {
        let len = force_n.len() + self.delay_samples(sample_rate_hz);
        let n = linear_fft_length(len);
        let df_hz = sample_rate_hz / n as f64;
        let response: Vec<Complex64> = spectrum(force_n, n)
            .iter()
            .enumerate()
            .map(|(k, f)| f * self.velocity_per_force(k as f64 * df_hz))
            .collect();
        let mut trace = inverse_spectrum(&response, n);
        trace.truncate(len);
        trace
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn reference() -> HalfSpace {
        HalfSpace::new(100e6, 0.45, 1800.0).unwrap()
    }

    #[test]
    fn the_reference_soil_has_the_p_speed_of_its_moduli() {
        // V_s = 235.7 m/s, V_p / V_s = √(2 (1 − ν) / (1 − 2ν)) = √11.
        let v_p = reference().p_wave_speed_m_per_s();
        assert!((v_p - (100e6f64 / 1800.0).sqrt() * 11f64.sqrt()).abs() < 1e-9);
        assert!((v_p - 781.7).abs() < 0.1, "{v_p}");
    }

    #[test]
    fn a_sine_force_arrives_delayed_with_the_far_field_amplitude() {
        // 40 Hz over 4 s at 1 kHz, with a Hann window so that it starts and ends at zero.
        let (fs, f) = (1000.0, 40.0);
        let receiver = Receiver {
            depth_m: 850.0,
            quality_factor: Some(50.0),
        };
        let far = FarField::new(&reference(), &receiver).unwrap();
        let force: Vec<f64> = (0..4000)
            .map(|k| {
                let t = k as f64 / fs;
                (PI * t / 4.0).sin().powi(2) * 1e5 * (2.0 * PI * f * t).sin()
            })
            .collect();
        let trace = far.geophone_velocity_m_per_s(&force, fs);
        assert_eq!(trace.len(), 4000 + far.delay_samples(fs));
        // At the window's centre the force is a pure sine; its velocity is 2πf u0 cos(...).
        let t = 2.0 + far.travel_time_s;
        let k = (t * fs).round() as usize;
        let t_k = k as f64 / fs - far.travel_time_s;
        let gain = far.displacement_per_force_m_per_n * (-PI * f * far.attenuation_time_s).exp();
        let exact =
            1e5 * gain * 2.0 * PI * f * (2.0 * PI * f * t_k).cos() * (PI * t_k / 4.0).sin().powi(2);
        let peak = 1e5 * gain * 2.0 * PI * f;
        assert!(
            (trace[k] - exact).abs() < 2e-3 * peak,
            "{} vs {exact}",
            trace[k]
        );
    }

    #[test]
    fn depths_q_and_poisson_ratios_outside_their_ranges_are_refused() {
        for (depth_m, quality_factor) in [
            (5.0, None),
            (2e4, None),
            (850.0, Some(2.0)),
            (850.0, Some(f64::NAN)),
        ] {
            let r = Receiver {
                depth_m,
                quality_factor,
            };
            assert!(r.validate().is_err(), "{r:?}");
        }
        let err = HalfSpace::new(100e6, 0.5, 1800.0).unwrap_err().to_string();
        assert!(
            err.contains("soil.poisson_ratio") && err.contains("0.499"),
            "{err}"
        );
    }
}
