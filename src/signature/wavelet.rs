//! A trace correlated with the pilot, as a wavelet (docs/model.md#the-signature-at-depth): the
//! correlation and its envelope from one spectrum, the envelope's peak refined between samples
//! by a parabola, and the main lobe's width at half the envelope's maximum.

use realfft::num_complex::Complex64;

use crate::spectra::inverse_spectrum;

/// Half the span of lags kept around a wavelet's reference time, in s (the paper's Fig. 11
/// shows about ±0.1 s).
pub const WAVELET_HALF_SPAN_S: f64 = 0.15;

/// Where a wavelet peaks and how wide it is.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct WaveletPeak {
    /// Time of the envelope's maximum, refined by a parabola through it and its neighbours,
    /// in s (the arrival time; positive when the trace lags the pilot).
    pub time_s: f64,
    /// The envelope's value there (the parabola's vertex).
    pub envelope: f64,
    /// The sample of largest |value| (signed) within the main lobe, and its time in s.
    pub extremum: f64,
    /// Time of that sample, in s.
    pub extremum_time_s: f64,
    /// Full width of the envelope's main lobe at half its maximum, in s (linear between the
    /// samples where it crosses the half).
    pub half_maximum_width_s: f64,
}

/// A correlated trace around its reference time.
#[derive(Debug, Clone, PartialEq)]
pub struct Wavelet {
    /// Lags of the kept samples, in s.
    pub lag_s: Vec<f64>,
    /// The correlation with the normed pilot at those lags (the trace's unit).
    pub value: Vec<f64>,
    /// Its envelope |r + i H[r]| (H the Hilbert transform).
    pub envelope: Vec<f64>,
    /// The peak and width.
    pub peak: WaveletPeak,
}

/// The wavelet of a correlation given by its one-sided spectrum `cross` on an FFT of length
/// `n` (lag τ ≥ 0 at index τ, τ < 0 at n + τ): lags from −`max_lag_back` to `max_lag_ahead`
/// samples are searched for the envelope's peak; the samples within [`WAVELET_HALF_SPAN_S`] of
/// `reference_s` are kept.
pub fn wavelet(
    cross: &[Complex64],
    n: usize,
    sample_rate_hz: f64,
    max_lags: [usize; 2],
    reference_s: f64,
) -> Wavelet {
    kept_wavelet(cross, n, sample_rate_hz, max_lags, Some(reference_s))
}

/// [`wavelet`] kept within [`WAVELET_HALF_SPAN_S`] of its own peak: for a record, whose
/// travel time is not known beforehand.
pub fn wavelet_around_peak(
    cross: &[Complex64],
    n: usize,
    sample_rate_hz: f64,
    max_lags: [usize; 2],
) -> Wavelet {
    kept_wavelet(cross, n, sample_rate_hz, max_lags, None)
}

/// The wavelet kept around `reference_s`, or around its peak's sample when None.
fn kept_wavelet(
    cross: &[Complex64],
    n: usize,
    sample_rate_hz: f64,
    [max_lag_back, max_lag_ahead]: [usize; 2],
    reference_s: Option<f64>,
) -> Wavelet {
    let value = inverse_spectrum(cross, n);
    // H[r]: every positive-frequency bin turned by −90°.
    let quadrature: Vec<Complex64> = cross
        .iter()
        .map(|c| c * Complex64::new(0.0, -1.0))
        .collect();
    let quadrature = inverse_spectrum(&quadrature, n);
    let at = |lag: i64| lag.rem_euclid(n as i64) as usize;
    let envelope = |lag: i64| value[at(lag)].hypot(quadrature[at(lag)]);
    let lags = -(max_lag_back as i64)..=max_lag_ahead as i64;
    let top = lags
        .clone()
        .max_by(|&a, &b| envelope(a).total_cmp(&envelope(b)))
        .unwrap_or(0);
    let (e_minus, e_0, e_plus) = (envelope(top - 1), envelope(top), envelope(top + 1));
    let curvature = e_minus - 2.0 * e_0 + e_plus;
    let shift = if curvature < 0.0 {
        (0.5 * (e_minus - e_plus) / curvature).clamp(-0.5, 0.5)
    } else {
        0.0
    };
    let vertex = e_0 - 0.25 * (e_minus - e_plus) * shift;
    let half = 0.5 * vertex;
    let crossing = |step: i64| {
        let mut lag = top;
        while envelope(lag + step) > half && lags.contains(&(lag + step)) {
            lag += step;
        }
        let (inside, outside) = (envelope(lag), envelope(lag + step));
        let fraction = if inside > outside {
            (inside - half) / (inside - outside)
        } else {
            0.0
        };
        (lag, lag as f64 + step as f64 * fraction)
    };
    let (first, left) = crossing(-1);
    let (last, right) = crossing(1);
    let extremum_lag = (first..=last)
        .max_by(|&a, &b| value[at(a)].abs().total_cmp(&value[at(b)].abs()))
        .unwrap_or(top);
    let span = (WAVELET_HALF_SPAN_S * sample_rate_hz).round() as i64;
    let centre = reference_s.map_or(top, |t| (t * sample_rate_hz).round() as i64);
    let kept = centre - span..=centre + span;
    Wavelet {
        lag_s: kept.clone().map(|k| k as f64 / sample_rate_hz).collect(),
        value: kept.clone().map(|k| value[at(k)]).collect(),
        envelope: kept.map(envelope).collect(),
        peak: WaveletPeak {
            time_s: (top as f64 + shift) / sample_rate_hz,
            envelope: vertex,
            extremum: value[at(extremum_lag)],
            extremum_time_s: extremum_lag as f64 / sample_rate_hz,
            half_maximum_width_s: (right - left) / sample_rate_hz,
        },
    }
}

#[cfg(test)]
mod tests {
    use std::f64::consts::PI;

    use super::*;
    use crate::spectra::spectrum;

    #[test]
    fn a_gaussian_pulse_peaks_between_samples_with_its_width() {
        // A modulated Gaussian exp(−t²/2σ²) cos(2π f t) at t0 = 0.2503 s: its envelope peaks at
        // t0 and is 2σ √(2 ln 2) wide at half maximum.
        let (fs, n, sigma, f, t0) = (1000.0, 4096, 0.01, 60.0, 0.2503);
        let pulse: Vec<f64> = (0..n)
            .map(|k| {
                let t = k as f64 / fs - t0;
                (-t * t / (2.0 * sigma * sigma)).exp() * (2.0 * PI * f * t).cos()
            })
            .collect();
        let w = wavelet(&spectrum(&pulse, n), n, fs, [100, 1000], 0.25);
        assert!((w.peak.time_s - t0).abs() < 0.05 / fs, "{}", w.peak.time_s);
        assert!((w.peak.envelope - 1.0).abs() < 1e-3, "{}", w.peak.envelope);
        let fwhm = 2.0 * sigma * (2.0 * 2f64.ln()).sqrt();
        assert!(
            (w.peak.half_maximum_width_s - fwhm).abs() < 0.01 * fwhm,
            "{w:?}"
        );
        assert!((w.peak.extremum_time_s - 0.250).abs() < 0.6 / fs);
        assert_eq!(w.lag_s.len(), 301);
    }
}
