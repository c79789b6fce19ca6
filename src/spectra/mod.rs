//! Spectra of a drive-level run (docs/model.md#spectra): the transfer from driving force to
//! dynamic plate displacement over the swept band, the resonance pick, harmonic distortion along
//! the sweep, and the Fig. 5 acceleration window. The FFT and the other signal helpers, shared
//! with the field records, are in `signal.rs` and re-exported here.

use std::f64::consts::PI;

use realfft::num_complex::Complex64;

use crate::dynamics::{LevelRun, Sweep};
use crate::error::{Error, Result, require_in_range, require_non_negative, require_positive};

pub mod forces;
mod signal;

pub use forces::{ForceSpectra, force_spectra};

pub use signal::{
    PilotCorrelation, double_integrate, inverse_spectrum, linear_fft_length, low_cut_weight,
    pilot_correlation, spectrum, without_mean,
};

/// Choices of the spectral analysis, with the defaults of docs/model.md#spectra.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpectraOptions {
    /// Water level: |F_d|² is floored at this share of max |F_d|² before dividing.
    pub water_level: f64,
    /// Width of the running mean applied to |H| before the peak is picked, in Hz.
    pub smoothing_hz: f64,
    /// The band searched for the resonance, in Hz.
    pub resonance_band_hz: [f64; 2],
    /// Highest harmonic order in the distortion (2nd … this); orders whose frequency would
    /// pass 0.45 × the sample rate at the sweep's end are left out.
    pub max_harmonic: usize,
    /// Length of the Hann window of the harmonic analysis, in s.
    pub distortion_window_s: f64,
    /// Hop between distortion estimates, in s.
    pub distortion_hop_s: f64,
    /// Start of the Fig. 5 acceleration window in s; `None` puts it 3/4 into the sweep.
    pub window_start_s: Option<f64>,
    /// Length of the acceleration window in s.
    pub window_length_s: f64,
}

impl Default for SpectraOptions {
    fn default() -> Self {
        SpectraOptions {
            water_level: 1e-3,
            smoothing_hz: 1.0,
            resonance_band_hz: [12.0, 75.0],
            max_harmonic: 5,
            distortion_window_s: 0.5,
            distortion_hop_s: 0.1,
            window_start_s: None,
            window_length_s: 0.1,
        }
    }
}

impl SpectraOptions {
    /// Check the options against a sweep.
    pub fn validate(&self, sweep: &Sweep) -> Result<()> {
        require_in_range("water level", self.water_level, 0.0, 1.0)?;
        require_non_negative("smoothing width (Hz)", self.smoothing_hz)?;
        let [lo, hi] = self.resonance_band_hz;
        require_positive("resonance band start (Hz)", lo)?;
        if !(hi.is_finite() && hi > lo) {
            return Err(Error::invalid(
                "resonance band end (Hz)",
                hi,
                &format!("more than the band start {lo} Hz"),
            ));
        }
        if !(2..=20).contains(&self.max_harmonic) {
            return Err(Error::invalid(
                "highest harmonic",
                self.max_harmonic,
                "an integer in [2, 20]",
            ));
        }
        require_positive("distortion window (s)", self.distortion_window_s)?;
        require_positive("distortion hop (s)", self.distortion_hop_s)?;
        require_positive("acceleration window length (s)", self.window_length_s)?;
        let record_s = sweep.duration_s() + sweep.tail_s();
        let start = self.acceleration_window_start_s(sweep);
        if !(start.is_finite() && start >= 0.0 && start + self.window_length_s <= record_s) {
            return Err(Error::invalid(
                "acceleration window start (s)",
                start,
                &format!(
                    "a start >= 0 with start + length {} s within the {record_s} s record",
                    self.window_length_s
                ),
            ));
        }
        Ok(())
    }

    /// The start of the acceleration window for `sweep`, in s.
    pub fn acceleration_window_start_s(&self, sweep: &Sweep) -> f64 {
        self.window_start_s.unwrap_or(0.75 * sweep.duration_s())
    }
}

/// Transfer H(f) = X(f) / F_d(f) over the swept band.
#[derive(Debug, Clone, PartialEq)]
pub struct Transfer {
    /// Frequencies in Hz (FFT bins from f1 to f2).
    pub frequency_hz: Vec<f64>,
    /// |H| in m/N.
    pub amplitude_m_per_n: Vec<f64>,
    /// Phase of H in degrees, unwrapped along frequency from the lowest bin.
    pub phase_deg: Vec<f64>,
}

/// The resonance pick of one level.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Resonance {
    /// Frequency of the smoothed |H| peak, refined by a parabola on log|H|, in Hz.
    pub frequency_hz: f64,
    /// The smoothed |H| at the refined peak, in m/N.
    pub peak_amplitude_m_per_n: f64,
    /// The peak lies on an edge of the search band (no true maximum inside it).
    pub at_band_edge: bool,
}

/// Harmonic distortion of the plate acceleration along the sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct Distortion {
    /// Centres of the analysis windows, in s.
    pub time_s: Vec<f64>,
    /// Sweep frequency at those times, in Hz.
    pub frequency_hz: Vec<f64>,
    /// Harmonic orders analysed (2, 3, …).
    pub orders: Vec<usize>,
    /// |A_k| / |A_1| per order (outer index as `orders`), per window.
    pub ratio: Vec<Vec<f64>>,
    /// √(Σ_k |A_k|²) / |A_1| per window.
    pub total: Vec<f64>,
    /// The same over the whole untapered sweep: √(Σ_t Σ_k |A_k|² / Σ_t |A_1|²).
    pub overall: f64,
}

/// The Fig. 5 view: acceleration divided by the drive level in a short window.
#[derive(Debug, Clone, PartialEq)]
pub struct AccelerationWindow {
    /// Sample times in s.
    pub time_s: Vec<f64>,
    /// ẍ / L in m/s² (L the drive level as a fraction).
    pub acceleration_per_level_m_per_s2: Vec<f64>,
    /// (max + min) / (max − min) of the acceleration in the window: 0 for a sine, growing
    /// as the waveform turns sawtooth-like.
    pub asymmetry: f64,
}

/// Everything the spectra derive from one level.
#[derive(Debug, Clone, PartialEq)]
pub struct LevelSpectra {
    /// Drive level in %.
    pub level_pct: f64,
    /// Transfer function.
    pub transfer: Transfer,
    /// Resonance pick.
    pub resonance: Resonance,
    /// Harmonic distortion.
    pub distortion: Distortion,
    /// Acceleration window.
    pub window: AccelerationWindow,
}

/// All the spectra of one run on `sweep`.
pub fn level_spectra(
    run: &LevelRun,
    sweep: &Sweep,
    options: &SpectraOptions,
) -> Result<LevelSpectra> {
    options.validate(sweep)?;
    if run.is_empty() || run.sample_rate_hz != sweep.sample_rate_hz() {
        return Err(Error::invalid(
            "run",
            format!("{} samples at {} Hz", run.len(), run.sample_rate_hz),
            &format!(
                "a recorded run at the sweep's {} Hz",
                sweep.sample_rate_hz()
            ),
        ));
    }
    let transfer = transfer(run, sweep, options);
    let resonance = pick_resonance(&transfer, options)?;
    Ok(LevelSpectra {
        level_pct: run.level_pct,
        resonance,
        distortion: distortion(run, sweep, options),
        window: acceleration_window(run, sweep, options),
        transfer,
    })
}

/// H = X F_d* / max(|F_d|², water level · max|F_d|²), X of x − x_s, both zero-padded to one
/// power-of-two length, kept from f1 to f2.
pub fn transfer(run: &LevelRun, sweep: &Sweep, options: &SpectraOptions) -> Transfer {
    let n = run.len().next_power_of_two();
    let x: Vec<f64> = run
        .displacement_m
        .iter()
        .map(|x| x - run.static_displacement_m)
        .collect();
    transfer_of_spectra(
        &spectrum(&x, n),
        &spectrum(&run.drive_force_n, n),
        run.sample_rate_hz / n as f64,
        [sweep.start_hz(), sweep.end_hz()],
        options.water_level,
    )
}

/// H = X F_d* / max(|F_d|², water level · max|F_d|²) from the one-sided spectra of one FFT
/// length with bin spacing `df_hz`, kept over the bins in `band_hz`, phase unwrapped from the
/// lowest bin (docs/model.md#spectra; the field records pass X of the double-integrated plate
/// acceleration).
pub fn transfer_of_spectra(
    x_spectrum: &[Complex64],
    f_spectrum: &[Complex64],
    df_hz: f64,
    band_hz: [f64; 2],
    water_level: f64,
) -> Transfer {
    let floor = water_level
        * f_spectrum
            .iter()
            .map(|f| f.norm_sqr())
            .fold(0.0_f64, f64::max);
    let bins = x_spectrum.len().min(f_spectrum.len());
    let first = (band_hz[0] / df_hz).ceil() as usize;
    let last = ((band_hz[1] / df_hz).floor() as usize).min(bins.saturating_sub(1));
    let count = (last + 1).saturating_sub(first);
    let mut out = Transfer {
        frequency_hz: Vec::with_capacity(count),
        amplitude_m_per_n: Vec::with_capacity(count),
        phase_deg: Vec::with_capacity(count),
    };
    let mut previous_phase: Option<f64> = None;
    for k in first..=last {
        let f = f_spectrum[k];
        let h = x_spectrum[k] * f.conj() / f.norm_sqr().max(floor).max(f64::MIN_POSITIVE);
        let mut phase = h.arg().to_degrees();
        if let Some(p) = previous_phase {
            phase -= 360.0 * ((phase - p) / 360.0).round();
        }
        previous_phase = Some(phase);
        out.frequency_hz.push(k as f64 * df_hz);
        out.amplitude_m_per_n.push(h.norm());
        out.phase_deg.push(phase);
    }
    out
}

/// A phase in degrees wrapped to (−180°, 180°], for display: the transfer's phase is unwrapped
/// from the lowest bin and slips by whole turns at the deep notches of high drive levels,
/// which a chart would show as jumps of 360°.
pub fn wrapped_phase_deg(phase_deg: f64) -> f64 {
    let wrapped = (phase_deg + 180.0).rem_euclid(360.0) - 180.0;
    if wrapped == -180.0 { 180.0 } else { wrapped }
}

/// Peak of the running mean of |H| in the resonance band, refined by a parabola through the
/// logarithms of the peak bin and its neighbours.
pub fn pick_resonance(transfer: &Transfer, options: &SpectraOptions) -> Result<Resonance> {
    let f = &transfer.frequency_hz;
    let [lo, hi] = options.resonance_band_hz;
    let inside: Vec<usize> = (0..f.len()).filter(|&k| f[k] >= lo && f[k] <= hi).collect();
    let (Some(&first), Some(&last)) = (inside.first(), inside.last()) else {
        return Err(Error::invalid(
            "resonance band (Hz)",
            format!("[{lo}, {hi}]"),
            &format!(
                "a band inside the swept {} - {} Hz",
                f.first().unwrap_or(&0.0),
                f.last().unwrap_or(&0.0)
            ),
        ));
    };
    let df = if f.len() > 1 { f[1] - f[0] } else { 1.0 };
    let smooth = running_mean(
        &transfer.amplitude_m_per_n,
        (0.5 * options.smoothing_hz / df).round() as usize,
    );
    let peak = (first..=last)
        .max_by(|&a, &b| smooth[a].total_cmp(&smooth[b]))
        .unwrap_or(first);
    if peak == first || peak == last || smooth[peak] <= 0.0 {
        return Ok(Resonance {
            frequency_hz: f[peak],
            peak_amplitude_m_per_n: smooth[peak],
            at_band_edge: true,
        });
    }
    let (a, b, c) = (
        smooth[peak - 1].ln(),
        smooth[peak].ln(),
        smooth[peak + 1].ln(),
    );
    let curvature = a - 2.0 * b + c;
    let shift = if curvature < 0.0 {
        (0.5 * (a - c) / curvature).clamp(-0.5, 0.5)
    } else {
        0.0
    };
    Ok(Resonance {
        frequency_hz: f[peak] + shift * df,
        peak_amplitude_m_per_n: (b - 0.25 * (a - c) * shift).exp(),
        at_band_edge: false,
    })
}

/// Mean over ±`half` neighbours (fewer at the ends).
fn running_mean(values: &[f64], half: usize) -> Vec<f64> {
    let mut prefix = Vec::with_capacity(values.len() + 1);
    prefix.push(0.0);
    for v in values {
        prefix.push(prefix.last().unwrap_or(&0.0) + v);
    }
    (0..values.len())
        .map(|k| {
            let a = k.saturating_sub(half);
            let b = (k + half + 1).min(values.len());
            (prefix[b] - prefix[a]) / (b - a) as f64
        })
        .collect()
}

/// Harmonic amplitudes of the acceleration by demodulation along the sweep phase: A_k(t) =
/// Σ w a(t') e^(−i 2π k φ(t')) / Σ w over a Hann window centred on t, for windows inside the
/// untapered sweep.
pub fn distortion(run: &LevelRun, sweep: &Sweep, options: &SpectraOptions) -> Distortion {
    let fs = run.sample_rate_hz;
    let highest = ((0.45 * fs / sweep.end_hz()).floor() as usize).min(options.max_harmonic);
    let orders: Vec<usize> = (2..=highest).collect();
    let half = (0.5 * options.distortion_window_s * fs).round() as usize;
    let weights: Vec<f64> = (0..=2 * half)
        .map(|j| 0.5 - 0.5 * (PI * j as f64 / half as f64).cos())
        .collect();
    let weight_sum: f64 = weights.iter().sum();
    let first = ((sweep.taper_s() * fs).ceil() as usize) + half;
    let end = (((sweep.duration_s() - sweep.taper_s()) * fs).floor() as usize).min(run.len());
    let hop = ((options.distortion_hop_s * fs).round() as usize).max(1);
    let mut out = Distortion {
        time_s: Vec::new(),
        frequency_hz: Vec::new(),
        orders: orders.clone(),
        ratio: vec![Vec::new(); orders.len()],
        total: Vec::new(),
        overall: 0.0,
    };
    let (mut fundamental_energy, mut harmonic_energy) = (0.0, 0.0);
    // The windows overlap (a hop shorter than a window): each sample's phasor once.
    let origin = first - half;
    let phasors: Vec<Complex64> = (origin..end)
        .map(|k| sweep_phasor(sweep, run.time_s(k)))
        .collect();
    let mut centre = first;
    while centre + half < end {
        let start = centre - half;
        let amplitudes = harmonic_amplitudes(
            &run.acceleration_m_per_s2[start..],
            &phasors[start - origin..],
            &weights,
            highest,
        );
        let a1 = amplitudes[0] / weight_sum;
        let harmonics: Vec<f64> = amplitudes[1..].iter().map(|a| a / weight_sum).collect();
        let energy: f64 = harmonics.iter().map(|a| a * a).sum();
        fundamental_energy += a1 * a1;
        harmonic_energy += energy;
        let t = run.time_s(centre);
        out.time_s.push(t);
        out.frequency_hz.push(sweep.frequency_hz(t));
        for (series, a) in out.ratio.iter_mut().zip(&harmonics) {
            series.push(ratio(*a, a1));
        }
        out.total.push(ratio(energy.sqrt(), a1));
        centre += hop;
    }
    out.overall = ratio(harmonic_energy.sqrt(), fundamental_energy.sqrt());
    out
}

/// a / b, or 0 when there is no fundamental to compare with.
fn ratio(a: f64, b: f64) -> f64 {
    if b > 0.0 { a / b } else { 0.0 }
}

/// e^(−i 2π φ(t)), the sweep's phasor at `t_s`.
fn sweep_phasor(sweep: &Sweep, t_s: f64) -> Complex64 {
    let phase = 2.0 * PI * sweep.phase_cycles(t_s);
    Complex64::new(phase.cos(), -phase.sin())
}

/// |Σ_j w_j a_j e^(−i 2π k φ_j)| for k = 1 … `highest`, over the window's accelerations a_j
/// and the sweep's phasors e^(−i 2π φ_j) from its first sample on.
fn harmonic_amplitudes(
    acceleration_m_per_s2: &[f64],
    phasors: &[Complex64],
    weights: &[f64],
    highest: usize,
) -> Vec<f64> {
    let mut sums = vec![Complex64::new(0.0, 0.0); highest];
    for ((w, a), &base) in weights.iter().zip(acceleration_m_per_s2).zip(phasors) {
        let weighted = w * a;
        let mut z = base;
        for sum in sums.iter_mut() {
            *sum += weighted * z;
            z *= base;
        }
    }
    sums.iter().map(|s| s.norm()).collect()
}

/// ẍ / L in the window of the options, and its asymmetry.
pub fn acceleration_window(
    run: &LevelRun,
    sweep: &Sweep,
    options: &SpectraOptions,
) -> AccelerationWindow {
    window_of(
        &run.acceleration_m_per_s2,
        run.sample_rate_hz,
        run.level_pct,
        options.acceleration_window_start_s(sweep),
        options.window_length_s,
    )
}

/// ẍ / L of an acceleration series sampled at `sample_rate_hz`, from `start_s` for `length_s`
/// (clipped to the series), and its asymmetry (max + min)/(max − min): 0 for a sine.
pub fn window_of(
    acceleration_m_per_s2: &[f64],
    sample_rate_hz: f64,
    level_pct: f64,
    start_s: f64,
    length_s: f64,
) -> AccelerationWindow {
    let n = acceleration_m_per_s2.len();
    let start = ((start_s.max(0.0) * sample_rate_hz).round() as usize).min(n);
    let end = (start + (length_s.max(0.0) * sample_rate_hz).round() as usize + 1).min(n);
    let level = level_pct / 100.0;
    let scale = if level > 0.0 { 1.0 / level } else { 1.0 };
    let time_s: Vec<f64> = (start..end).map(|k| k as f64 / sample_rate_hz).collect();
    let a: Vec<f64> = acceleration_m_per_s2[start..end]
        .iter()
        .map(|a| a * scale)
        .collect();
    let max = a.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let min = a.iter().copied().fold(f64::INFINITY, f64::min);
    let asymmetry = if max > min {
        (max + min) / (max - min)
    } else {
        0.0
    };
    AccelerationWindow {
        time_s,
        acceleration_per_level_m_per_s2: a,
        asymmetry,
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn phases_are_wrapped_to_a_half_open_turn() {
        use super::wrapped_phase_deg as w;
        assert_eq!(w(-90.0), -90.0);
        assert_eq!(w(-450.0), -90.0);
        assert_eq!(w(-500.0), -140.0);
        assert_eq!(w(190.0), -170.0);
        assert_eq!(w(-180.0), 180.0);
        assert_eq!(w(180.0), 180.0);
        assert_eq!(w(540.0), 180.0);
        assert!((w(-600.0) - 120.0).abs() < 1e-12);
    }

    use super::*;
    use crate::dynamics::Decoupling;

    fn sweep() -> Sweep {
        crate::dynamics::sweep::paper_sweep()
    }

    #[test]
    fn a_gaussian_peak_is_refined_exactly() {
        let frequency_hz: Vec<f64> = (0..600).map(|k| 10.0 + 0.1 * k as f64).collect();
        let amplitude_m_per_n = frequency_hz
            .iter()
            .map(|f| 1e-8 * (-(f - 43.37_f64).powi(2) / 8.0).exp())
            .collect();
        let t = Transfer {
            phase_deg: vec![0.0; frequency_hz.len()],
            frequency_hz,
            amplitude_m_per_n,
        };
        let exact = SpectraOptions {
            smoothing_hz: 0.0,
            ..Default::default()
        };
        let r = pick_resonance(&t, &exact).unwrap();
        assert!((r.frequency_hz - 43.37).abs() < 1e-9, "{r:?}");
        assert!((r.peak_amplitude_m_per_n / 1e-8 - 1.0).abs() < 1e-9);
        assert!(!r.at_band_edge);
        let smoothed = pick_resonance(&t, &SpectraOptions::default()).unwrap();
        assert!((smoothed.frequency_hz - 43.37).abs() < 0.01, "{smoothed:?}");
        let outside = SpectraOptions {
            resonance_band_hz: [100.0, 120.0],
            ..Default::default()
        };
        assert!(pick_resonance(&t, &outside).is_err());
    }

    /// A run whose acceleration is a sweep-locked fundamental plus a 3rd harmonic.
    fn harmonic_run(third: f64) -> LevelRun {
        let s = sweep();
        let n = s.sample_count();
        let phase = |k: usize| 2.0 * PI * s.phase_cycles(s.time_s(k));
        LevelRun {
            level_pct: 50.0,
            drive_amplitude_n: 1.0,
            sample_rate_hz: s.sample_rate_hz(),
            step_s: s.sample_interval_s(),
            static_displacement_m: 0.0,
            static_force_n: 1.0,
            drive_force_n: (0..n).map(|k| s.signal(s.time_s(k))).collect(),
            displacement_m: (0..n).map(|k| s.signal(s.time_s(k))).collect(),
            velocity_m_per_s: vec![0.0; n],
            acceleration_m_per_s2: (0..n)
                .map(|k| 2.0 * (phase(k) + 0.3).sin() + third * (3.0 * phase(k)).cos())
                .collect(),
            contact_force_n: vec![1.0; n],
            decoupling: Decoupling::kept_contact(1.0),
            forces: Default::default(),
            control: None,
        }
    }

    #[test]
    fn demodulation_measures_a_known_harmonic() {
        let run = harmonic_run(0.2);
        let d = distortion(&run, &sweep(), &SpectraOptions::default());
        assert_eq!(d.orders, vec![2, 3, 4, 5]);
        assert!((d.overall - 0.1).abs() < 1e-3, "{}", d.overall);
        for k in 0..d.time_s.len() {
            assert!(
                (d.ratio[1][k] - 0.1).abs() < 2e-3,
                "{} s: {}",
                d.time_s[k],
                d.ratio[1][k]
            );
            // Leakage of the fundamental: 0.25 % at the first window (11 Hz), less above.
            assert!(
                d.ratio[0][k] < 3e-3 && d.ratio[2][k] < 3e-3,
                "{} s: {} {}",
                d.time_s[k],
                d.ratio[0][k],
                d.ratio[2][k]
            );
        }
        assert!(d.time_s[0] >= 0.5 && *d.time_s.last().unwrap() <= 11.5);
    }

    #[test]
    fn identical_signals_have_unit_transfer_and_zero_phase() {
        let run = harmonic_run(0.0);
        let t = transfer(&run, &sweep(), &SpectraOptions::default());
        assert!(
            (t.frequency_hz[0] - 8.0).abs() < 0.1
                && (t.frequency_hz.last().unwrap() - 80.0).abs() < 0.1
        );
        assert!(t.amplitude_m_per_n.iter().all(|a| (a - 1.0).abs() < 1e-9));
        assert!(t.phase_deg.iter().all(|p| p.abs() < 1e-6));
        let w = acceleration_window(&run, &sweep(), &SpectraOptions::default());
        assert_eq!(w.time_s[0], 9.0);
        assert_eq!(w.time_s.len(), 201);
        assert!(
            (w.acceleration_per_level_m_per_s2[0] - 2.0 * run.acceleration_m_per_s2[18000]).abs()
                < 1e-12
        );
        assert!(w.asymmetry.abs() < 0.01);
    }

    #[test]
    fn options_outside_their_ranges_are_named() {
        let s = sweep();
        let bad = |o: SpectraOptions| o.validate(&s).unwrap_err().to_string();
        let e = bad(SpectraOptions {
            window_start_s: Some(12.95),
            ..Default::default()
        });
        assert!(e.contains("acceleration window start"), "{e}");
        let e = bad(SpectraOptions {
            resonance_band_hz: [50.0, 40.0],
            ..Default::default()
        });
        assert!(e.contains("resonance band end"), "{e}");
        let e = bad(SpectraOptions {
            water_level: 2.0,
            ..Default::default()
        });
        assert!(e.contains("water level"), "{e}");
    }
}
