//! Signal helpers of the spectra and the field records (docs/model.md#spectra,
//! docs/model.md#field-records): the forward and inverse real FFT (one planner per thread, which
//! keeps the plan of every length it has made), mean removal, the low-cut ramp, double
//! integration in the frequency domain, and the normalised correlation with a pilot.

use std::cell::RefCell;
use std::f64::consts::PI;

use realfft::RealFftPlanner;
use realfft::num_complex::Complex64;

thread_local! {
    /// The real-FFT planner of this thread.
    static PLANNER: RefCell<RealFftPlanner<f64>> = RefCell::new(RealFftPlanner::new());
}

/// Forward real FFT of `signal` zero-padded to `n` (n / 2 + 1 bins; `signal` must not be
/// longer than `n`).
pub fn spectrum(signal: &[f64], n: usize) -> Vec<Complex64> {
    let fft = PLANNER.with_borrow_mut(|planner| planner.plan_fft_forward(n));
    let mut input = vec![0.0; n];
    input[..signal.len()].copy_from_slice(signal);
    let mut output = fft.make_output_vec();
    // Lengths come from the plan itself, so the transform cannot fail.
    fft.process(&mut input, &mut output)
        .expect("buffers sized by the FFT plan");
    output
}

/// The power-of-two FFT length that holds `len` samples and at least as many zeros after them,
/// so that products of spectra act as linear, not circular, convolutions and correlations.
pub fn linear_fft_length(len: usize) -> usize {
    (2 * len).next_power_of_two()
}

/// The normalised cross-correlation of a signal (the ground force) with the pilot.
#[derive(Debug, Clone, PartialEq)]
pub struct PilotCorrelation {
    /// The coefficient of largest magnitude (signed), in [-1, 1].
    pub peak: f64,
    /// Its lag in s: positive when the ground force lags the pilot.
    pub lag_s: f64,
    /// Lags within the half-width asked for, in s.
    pub window_lag_s: Vec<f64>,
    /// The coefficients at those lags.
    pub window_coefficient: Vec<f64>,
}

/// The values minus their mean (DC removed).
pub fn without_mean(values: &[f64]) -> Vec<f64> {
    let mean = values.iter().sum::<f64>() / values.len().max(1) as f64;
    values.iter().map(|v| v - mean).collect()
}

/// Weight of the low-cut ramp at `f_hz`: 0 below `corners_hz[0]`, a raised cosine up to 1 at
/// `corners_hz[1]`, 1 above.
pub fn low_cut_weight(f_hz: f64, corners_hz: [f64; 2]) -> f64 {
    let [lo, hi] = corners_hz;
    if f_hz <= lo {
        0.0
    } else if f_hz >= hi {
        1.0
    } else {
        0.5 * (1.0 - (PI * (f_hz - lo) / (hi - lo)).cos())
    }
}

/// X = −A / (2πf)² times the low-cut weight, bin by bin (bin spacing `df_hz`); the DC bin is
/// zero.
pub fn double_integrate(
    acceleration_spectrum: &[Complex64],
    df_hz: f64,
    low_cut_hz: [f64; 2],
) -> Vec<Complex64> {
    acceleration_spectrum
        .iter()
        .enumerate()
        .map(|(k, a)| {
            let f = k as f64 * df_hz;
            let weight = low_cut_weight(f, low_cut_hz);
            if weight == 0.0 {
                Complex64::new(0.0, 0.0)
            } else {
                -a * weight / (2.0 * PI * f).powi(2)
            }
        })
        .collect()
}

/// Inverse real FFT of a one-sided spectrum of length `n` / 2 + 1, scaled by 1 / `n` so that
/// it inverts [`spectrum`].
pub fn inverse_spectrum(one_sided: &[Complex64], n: usize) -> Vec<f64> {
    if n == 0 {
        return Vec::new();
    }
    let fft = PLANNER.with_borrow_mut(|planner| planner.plan_fft_inverse(n));
    let mut input = fft.make_input_vec();
    let bins = input.len().min(one_sided.len());
    input[..bins].copy_from_slice(&one_sided[..bins]);
    // A real signal has real DC and Nyquist bins; drop rounding in their imaginary parts.
    input[0].im = 0.0;
    if n % 2 == 0
        && let Some(last) = input.last_mut()
    {
        last.im = 0.0;
    }
    let mut output = fft.make_output_vec();
    // The buffers come from the plan and the edge bins are real, so the transform cannot fail.
    fft.process(&mut input, &mut output)
        .expect("buffers sized by the FFT plan");
    let scale = 1.0 / n as f64;
    output.iter_mut().for_each(|v| *v *= scale);
    output
}

/// The normalised cross-correlation r(τ) = Σ_t s(t + τ) p(t) / √(Σ s² Σ p²) of `signal` with
/// `pilot` (both with their means removed), over every lag, with the lags within
/// ±`window_half_s` kept; `None` when either is constant.
pub fn pilot_correlation(
    signal: &[f64],
    pilot: &[f64],
    sample_rate_hz: f64,
    window_half_s: f64,
) -> Option<PilotCorrelation> {
    let len = signal.len().min(pilot.len());
    let s = without_mean(&signal[..len]);
    let p = without_mean(&pilot[..len]);
    let energy =
        (s.iter().map(|v| v * v).sum::<f64>() * p.iter().map(|v| v * v).sum::<f64>()).sqrt();
    if !(energy.is_finite() && energy > 0.0) {
        return None;
    }
    let m = linear_fft_length(len);
    let cross: Vec<Complex64> = spectrum(&s, m)
        .iter()
        .zip(spectrum(&p, m))
        .map(|(a, b)| a * b.conj())
        .collect();
    let circular = inverse_spectrum(&cross, m);
    // Lag τ in samples is at index τ (τ ≥ 0) or m + τ (τ < 0).
    let coefficient = |lag: i64| circular[lag.rem_euclid(m as i64) as usize] / energy;
    let longest = len as i64 - 1;
    let peak_lag = (-longest..=longest)
        .max_by(|&a, &b| coefficient(a).abs().total_cmp(&coefficient(b).abs()))
        .unwrap_or(0);
    let half = ((window_half_s * sample_rate_hz).round() as i64).min(longest);
    Some(PilotCorrelation {
        peak: coefficient(peak_lag),
        lag_s: peak_lag as f64 / sample_rate_hz,
        window_lag_s: (-half..=half).map(|k| k as f64 / sample_rate_hz).collect(),
        window_coefficient: (-half..=half).map(coefficient).collect(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Samples of `f` at `fs` for `n` samples.
    fn sampled(n: usize, fs: f64, f: impl Fn(f64) -> f64) -> Vec<f64> {
        (0..n).map(|k| f(k as f64 / fs)).collect()
    }

    #[test]
    fn an_exact_sine_is_integrated_exactly_and_low_frequencies_are_cut() {
        // 4096 samples at 512 Hz: 16 Hz and 1 Hz fit whole periods, so no padding or leakage.
        let (n, fs) = (4096, 512.0);
        let w = 2.0 * PI * 16.0;
        let x0 = 1.5e-4;
        let drift = 2.0 * PI;
        let a = sampled(n, fs, |t| {
            -x0 * w * w * (w * t).sin() + 0.3 + 0.02 * (drift * t).sin()
        });
        let x = inverse_spectrum(
            &double_integrate(&spectrum(&without_mean(&a), n), fs / n as f64, [4.0, 8.0]),
            n,
        );
        let exact = sampled(n, fs, |t| x0 * (w * t).sin());
        let error = x
            .iter()
            .zip(&exact)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(error < 1e-9 * x0, "largest error {error} m");
    }

    #[test]
    fn the_low_cut_ramp_halves_its_middle() {
        assert_eq!(low_cut_weight(3.9, [4.0, 8.0]), 0.0);
        assert!((low_cut_weight(6.0, [4.0, 8.0]) - 0.5).abs() < 1e-12);
        assert_eq!(low_cut_weight(8.0, [4.0, 8.0]), 1.0);
    }

    #[test]
    fn a_signal_correlates_with_itself_and_finds_a_delay() {
        let fs = 500.0;
        let chirp = sampled(3000, fs, |t| {
            (2.0 * PI * (8.0 * t + 6.0 * t * t)).sin() * (PI * t / 6.0).sin()
        });
        let own = pilot_correlation(&chirp, &chirp, fs, 0.25).unwrap();
        assert!(
            (own.peak - 1.0).abs() < 1e-12 && own.lag_s == 0.0,
            "{} at {} s",
            own.peak,
            own.lag_s
        );
        let centre = own.window_lag_s.len() / 2;
        assert_eq!(own.window_lag_s[centre], 0.0);
        assert!((own.window_coefficient[centre] - 1.0).abs() < 1e-12);
        let delay = 17;
        let mut late = vec![0.0; delay];
        late.extend_from_slice(&chirp[..chirp.len() - delay]);
        let inverted: Vec<f64> = late.iter().map(|v| -2.0 * v).collect();
        let found = pilot_correlation(&inverted, &chirp, fs, 0.25).unwrap();
        assert!(
            (found.lag_s - delay as f64 / fs).abs() < 1e-12,
            "{}",
            found.lag_s
        );
        assert!(found.peak < -0.95, "{}", found.peak);
        assert!(pilot_correlation(&chirp, &vec![2.0; 3000], fs, 0.25).is_none());
    }
}
