//! The signature at depth (docs/model.md#the-signature-at-depth, the paper's Fig. 11): per drive
//! level, the weighted-sum ground force and a vertical geophone below the plate, each correlated
//! with the normed pilot, their peaks' times and the shift of each from the lowest level.
//!
//! - [`response`]: the half-space's far-field P response (Miller & Pursey 1954) and Q;
//! - [`wavelet`]: a correlation as a wavelet, its envelope's peak and width;
//! - here: one level's signature from its run (or from a record's traces), and the shifts
//!   across levels.

pub mod response;
pub mod wavelet;

use std::io::Write;

use realfft::num_complex::Complex64;
use serde::Serialize;

pub use response::{
    DEFAULT_RECEIVER_DEPTH_M, FarField, HalfSpace, QUALITY_FACTOR_RANGE, RECEIVER_DEPTH_RANGE_M,
    Receiver,
};
pub use wavelet::{WAVELET_HALF_SPAN_S, Wavelet, WaveletPeak, wavelet, wavelet_around_peak};

use crate::dynamics::{LevelRun, Sweep};
use crate::error::{Error, Result};
use crate::scenario::Scenario;
use crate::spectra::{linear_fft_length, spectrum, without_mean};

/// The far-field response of a scenario's soil (G, ν, ρ) at `receiver`.
pub fn far_field_of(scenario: &Scenario, receiver: &Receiver) -> Result<FarField> {
    let ground = HalfSpace::new(
        scenario.soil.shear_modulus_pa,
        scenario.soil.poisson_ratio,
        scenario.ground.density_kg_per_m3,
    )?;
    FarField::new(&ground, receiver)
}

/// One drive level's signature.
#[derive(Debug, Clone, PartialEq)]
pub struct LevelSignature {
    /// Drive level in %.
    pub level_pct: f64,
    /// The weighted sum −(M_r ẍ_r + M_b ẍ_b) correlated with the normed pilot, in N, around
    /// lag 0 (Fig. 11a).
    pub weighted_sum: Wavelet,
    /// The geophone's velocity correlated with the normed pilot, in m/s, around the travel
    /// time (Fig. 11b).
    pub geophone: Wavelet,
}

/// The signature of `run` on `sweep`: its weighted sum and the geophone that the force into
/// the deeper ground (minus the static load) excites through `far`, each correlated with the
/// pilot s(t) normed to Σ p² = 1 sample² (so a trace A·p correlates to a peak A). Both
/// correlations come from one FFT length that holds the run, the travel time and as many zeros,
/// so no lag wraps.
pub fn level_signature(run: &LevelRun, sweep: &Sweep, far: &FarField) -> Result<LevelSignature> {
    let len = run.len();
    let fs = run.sample_rate_hz;
    let pilot: Vec<f64> = (0..len).map(|k| sweep.signal(run.time_s(k))).collect();
    let pilot_energy: f64 = pilot.iter().map(|p| p * p).sum();
    if !(pilot_energy.is_finite() && pilot_energy > 0.0) {
        return Err(Error::invalid(
            "signature pilot",
            "a silent sweep",
            "a sweep with energy on the run's samples",
        ));
    }
    let delay = far.delay_samples(fs);
    let n = linear_fft_length(len + delay);
    let df_hz = fs / n as f64;
    let pilot_conj: Vec<Complex64> = spectrum(&pilot, n)
        .iter()
        .map(|p| p.conj() / pilot_energy)
        .collect();
    let ground: Vec<f64> = run
        .forces
        .ground_force_n
        .iter()
        .map(|f| f - run.static_force_n)
        .collect();
    let ws_cross: Vec<Complex64> = spectrum(&run.forces.weighted_sum_force_n, n)
        .iter()
        .zip(&pilot_conj)
        .map(|(s, p)| s * p)
        .collect();
    let geo_cross: Vec<Complex64> = spectrum(&ground, n)
        .iter()
        .zip(&pilot_conj)
        .enumerate()
        .map(|(k, (s, p))| s * p * far.velocity_per_force(k as f64 * df_hz))
        .collect();
    let back = len - 1;
    Ok(LevelSignature {
        level_pct: run.level_pct,
        weighted_sum: wavelet(&ws_cross, n, fs, [back, back], 0.0),
        geophone: wavelet(&geo_cross, n, fs, [back, back + delay], far.travel_time_s),
    })
}

/// A recorded trace (its mean removed) correlated with the record's pilot normed to unit
/// energy, r(τ) = Σ_t x(t + τ) p(t) / Σ_t p², as a wavelet kept around its own envelope peak,
/// searched over every lag of the record: Fig. 11 from a record, the model's
/// [`level_signature`] when the trace is the model's. None for a silent pilot.
pub fn pilot_wavelet(trace: &[f64], pilot: &[f64], sample_rate_hz: f64) -> Option<Wavelet> {
    let len = trace.len().min(pilot.len());
    let pilot = &pilot[..len];
    let pilot_energy: f64 = pilot.iter().map(|p| p * p).sum();
    if len < 2 || !(pilot_energy.is_finite() && pilot_energy > 0.0) {
        return None;
    }
    let n = linear_fft_length(len);
    let cross: Vec<Complex64> = spectrum(&without_mean(&trace[..len]), n)
        .iter()
        .zip(spectrum(pilot, n))
        .map(|(x, p)| x * p.conj() / pilot_energy)
        .collect();
    Some(wavelet_around_peak(
        &cross,
        n,
        sample_rate_hz,
        [len - 1, len - 1],
    ))
}

/// One level's peaks against the lowest level's (docs/model.md#the-signature-at-depth).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SignatureShift {
    /// Drive level in %.
    pub level_pct: f64,
    /// The weighted-sum wavelet's peak.
    pub weighted_sum: WaveletPeak,
    /// The geophone wavelet's peak.
    pub geophone: WaveletPeak,
    /// The weighted sum's peak time minus the lowest level's, in ms.
    pub weighted_sum_shift_ms: f64,
    /// The geophone's peak time minus the lowest level's, in ms (positive: later).
    pub geophone_shift_ms: f64,
    /// The geophone's peak time minus the weighted sum's, in ms: the travel time as the
    /// field would read it from the two wavelets.
    pub geophone_after_weighted_sum_ms: f64,
}

/// Every level's peaks and their shifts from the lowest level (the first of the lowest drive
/// level); empty for no levels.
pub fn signature_shifts(levels: &[LevelSignature]) -> Vec<SignatureShift> {
    let Some(lowest) = levels
        .iter()
        .min_by(|a, b| a.level_pct.total_cmp(&b.level_pct))
    else {
        return Vec::new();
    };
    let (ws0, geo0) = (lowest.weighted_sum.peak.time_s, lowest.geophone.peak.time_s);
    levels
        .iter()
        .map(|l| SignatureShift {
            level_pct: l.level_pct,
            weighted_sum: l.weighted_sum.peak,
            geophone: l.geophone.peak,
            weighted_sum_shift_ms: 1e3 * (l.weighted_sum.peak.time_s - ws0),
            geophone_shift_ms: 1e3 * (l.geophone.peak.time_s - geo0),
            geophone_after_weighted_sum_ms: 1e3
                * (l.geophone.peak.time_s - l.weighted_sum.peak.time_s),
        })
        .collect()
}

/// The CSV header of [`write_signature_csv`].
pub const SIGNATURE_HEADER: &str = "level_pct,weighted_sum_lag_ms,weighted_sum_n,weighted_sum_envelope_n,geophone_lag_ms,geophone_m_per_s,geophone_envelope_m_per_s";

/// Write the wavelets of `levels` as CSV ([`SIGNATURE_HEADER`]): per level, the weighted-sum
/// wavelet and the geophone's, sample by sample (lags in ms), with their envelopes.
pub fn write_signature_csv(levels: &[LevelSignature], w: &mut dyn Write) -> std::io::Result<()> {
    writeln!(w, "{SIGNATURE_HEADER}")?;
    for l in levels {
        let (ws, geo) = (&l.weighted_sum, &l.geophone);
        for k in 0..ws.lag_s.len().min(geo.lag_s.len()) {
            writeln!(
                w,
                "{},{:e},{:e},{:e},{:e},{:e},{:e}",
                l.level_pct,
                ws.lag_s[k] * 1e3,
                ws.value[k],
                ws.envelope[k],
                geo.lag_s[k] * 1e3,
                geo.value[k],
                geo.envelope[k]
            )?;
        }
    }
    Ok(())
}
