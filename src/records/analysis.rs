//! The analysis of a field record's sweeps (docs/model.md#field-records): ground and drive
//! forces, the plate displacement by double integration, the transfer and its resonance, and
//! the correlation of the ground force with the pilot, and with a geophone column the
//! signature (docs/model.md#the-signature-at-depth): both traces correlated with the pilot.

use rayon::prelude::*;

use super::format::{
    BASE_PLATE_COLUMN, CORRELATION_WINDOW_S, LOW_CUT_START_FRACTION, MIN_SAMPLES_PER_END_PERIOD,
    REACTION_MASS_COLUMN, Record, Segment, SplitBy, TIME_STEP_TOLERANCE, describe,
};
use crate::dynamics::{PLATE_MASS_RANGE_KG, REACTION_MASS_RANGE_KG, Sweep, SweepSpec};
use crate::error::{Error, Result, require_in_range};
use crate::signature::{LevelSignature, pilot_wavelet};
use crate::spectra::{
    PilotCorrelation, Resonance, SpectraOptions, Transfer, double_integrate, inverse_spectrum,
    pick_resonance, pilot_correlation, spectrum, transfer_of_spectra, without_mean,
};

/// What the analysis of a record needs besides the record.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AnalysisOptions {
    /// Reaction mass M_rm in kg.
    pub reaction_mass_kg: f64,
    /// Base-plate mass M_bp in kg.
    pub plate_mass_kg: f64,
    /// Sweep start f1 in Hz: the transfer starts here, the low-cut ramp ends here.
    pub start_hz: f64,
    /// Sweep end f2 in Hz.
    pub end_hz: f64,
    /// Sweep length in s: every segment must last at least this long.
    pub sweep_duration_s: f64,
    /// Water level and resonance pick, as for the model (docs/model.md#spectra).
    pub spectra: SpectraOptions,
}

impl AnalysisOptions {
    /// Options for the masses with the scenario's sweep defaults (8–80 Hz over 12 s) and the
    /// model's spectral defaults.
    pub fn new(reaction_mass_kg: f64, plate_mass_kg: f64) -> Self {
        AnalysisOptions {
            reaction_mass_kg,
            plate_mass_kg,
            start_hz: 8.0,
            end_hz: 80.0,
            sweep_duration_s: 12.0,
            spectra: SpectraOptions::default(),
        }
    }

    /// Check the options: the masses in the ranges a scenario allows them, the sweep as a
    /// scenario's (errors named `sweep.start_hz`, `sweep.end_hz` and `sweep.duration_s`).
    pub fn validate(&self) -> Result<()> {
        let [low, high] = REACTION_MASS_RANGE_KG;
        require_in_range("reaction_mass_kg", self.reaction_mass_kg, low, high)?;
        let [low, high] = PLATE_MASS_RANGE_KG;
        require_in_range("plate_mass_kg", self.plate_mass_kg, low, high)?;
        // The sweep as far as the analysis knows it. Its tail, as long as the sweep, only keeps
        // the check of the Fig. 5 acceleration window (unused here) satisfied.
        let nominal = Sweep::new(&SweepSpec {
            start_hz: self.start_hz,
            end_hz: self.end_hz,
            duration_s: self.sweep_duration_s,
            taper_s: 0.0,
            tail_s: self.sweep_duration_s,
            sample_rate_hz: MIN_SAMPLES_PER_END_PERIOD * self.end_hz.abs(),
        })?;
        self.spectra.validate(&nominal)
    }

    /// Corner frequencies of the low-cut ramp, in Hz.
    pub fn low_cut_hz(&self) -> [f64; 2] {
        [LOW_CUT_START_FRACTION * self.start_hz, self.start_hz]
    }
}

/// Everything the analysis derives from one sweep of a record.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepAnalysis {
    /// Value of the split column (1 for an unsplit file).
    pub label: f64,
    /// File lines of the sweep.
    pub lines: [usize; 2],
    /// Sample rate in Hz.
    pub sample_rate_hz: f64,
    /// Time of the first sample in s.
    pub start_time_s: f64,
    /// F_ws = −(M_rm a_rm + M_bp a_bp), in N (force on the ground, down positive).
    pub weighted_sum_force_n: Vec<f64>,
    /// F_drive = −M_rm a_rm, in N (force on the plate).
    pub drive_force_n: Vec<f64>,
    /// Plate displacement from the double integration, in m (down positive; nothing below the
    /// low-cut ramp, so no static offset or slow drift).
    pub displacement_m: Vec<f64>,
    /// X / F_drive over the swept band.
    pub transfer: Transfer,
    /// The resonance pick of the spectra (docs/model.md#spectra).
    pub resonance: Resonance,
    /// Correlation of F_ws with the pilot, when the record has one.
    pub pilot_correlation: Option<PilotCorrelation>,
    /// With a pilot and a geophone: F_ws and the geophone correlated with the normed pilot
    /// (Fig. 11a, b from the record), labelled with the sweep's label.
    pub signature: Option<LevelSignature>,
}

impl SweepAnalysis {
    /// Time of sample k in s.
    pub fn time_s(&self, k: usize) -> f64 {
        self.start_time_s + k as f64 / self.sample_rate_hz
    }
}

/// The analysis of every sweep of a record.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordAnalysis {
    /// What split the record.
    pub split_by: SplitBy,
    /// One analysis per sweep, in file order.
    pub sweeps: Vec<SweepAnalysis>,
}

/// Analyse every sweep of `record`, in parallel.
pub fn analyze_record(record: &Record, options: &AnalysisOptions) -> Result<RecordAnalysis> {
    options.validate()?;
    let sweeps = record
        .segments
        .par_iter()
        .map(|segment| analyze_segment(record, segment, options))
        .collect::<Result<Vec<_>>>()?;
    Ok(RecordAnalysis {
        split_by: record.split_by,
        sweeps,
    })
}

/// A segment must be long enough for the sweep, sampled fast enough, and driven.
fn check_segment(record: &Record, segment: &Segment, options: &AnalysisOptions) -> Result<()> {
    let at = |message: String| Error::file_at(&record.path, segment.first_line, None, message);
    let what = describe(record.split_by, segment);
    // A record exactly one sweep long has T f_s + 1 samples; allow for rounded times.
    if segment.duration_s() < options.sweep_duration_s * (1.0 - TIME_STEP_TOLERANCE) {
        return Err(at(format!(
            "{what} lasts {:.3} s, too short to hold the sweep (sweep.duration_s = {} s)",
            segment.duration_s(),
            options.sweep_duration_s
        )));
    }
    let needed_hz = MIN_SAMPLES_PER_END_PERIOD * options.end_hz;
    if segment.sample_rate_hz < needed_hz {
        return Err(at(format!(
            "{what} is sampled at {:.1} Hz; a sweep to sweep.end_hz = {} Hz needs at least \
             {needed_hz} Hz",
            segment.sample_rate_hz, options.end_hz
        )));
    }
    for (column, values) in [
        (REACTION_MASS_COLUMN, &segment.reaction_mass_accel_m_s2),
        (BASE_PLATE_COLUMN, &segment.base_plate_accel_m_s2),
    ] {
        if without_mean(values).iter().all(|v| *v == 0.0) {
            return Err(at(format!(
                "{what}: {column} is constant, there is no vibration to analyse"
            )));
        }
    }
    Ok(())
}

fn analyze_segment(
    record: &Record,
    segment: &Segment,
    options: &AnalysisOptions,
) -> Result<SweepAnalysis> {
    check_segment(record, segment, options)?;
    let a_rm = without_mean(&segment.reaction_mass_accel_m_s2);
    let a_bp = without_mean(&segment.base_plate_accel_m_s2);
    let drive_force_n: Vec<f64> = a_rm.iter().map(|a| -options.reaction_mass_kg * a).collect();
    let weighted_sum_force_n = weighted_sum_force_n(
        &a_rm,
        &a_bp,
        options.reaction_mass_kg,
        options.plate_mass_kg,
    );
    let n = segment.len().next_power_of_two();
    let df_hz = segment.sample_rate_hz / n as f64;
    let x_spectrum = double_integrate(&spectrum(&a_bp, n), df_hz, options.low_cut_hz());
    let mut displacement_m = inverse_spectrum(&x_spectrum, n);
    displacement_m.truncate(segment.len());
    let transfer = transfer_of_spectra(
        &x_spectrum,
        &spectrum(&drive_force_n, n),
        df_hz,
        [options.start_hz, options.end_hz],
        options.spectra.water_level,
    );
    let resonance = pick_resonance(&transfer, &options.spectra)?;
    let pilot_correlation = segment_correlation(record, segment, &weighted_sum_force_n)?;
    let signature = match (&segment.pilot, &segment.geophone_m_per_s) {
        (Some(pilot), Some(geophone)) => {
            let correlated = |trace: &[f64]| pilot_wavelet(trace, pilot, segment.sample_rate_hz);
            correlated(&weighted_sum_force_n)
                .zip(correlated(geophone))
                .map(|(weighted_sum, geophone)| LevelSignature {
                    level_pct: segment.label,
                    weighted_sum,
                    geophone,
                })
        }
        _ => None,
    };
    Ok(SweepAnalysis {
        label: segment.label,
        lines: [segment.first_line, segment.last_line],
        sample_rate_hz: segment.sample_rate_hz,
        start_time_s: segment.start_time_s,
        weighted_sum_force_n,
        drive_force_n,
        displacement_m,
        transfer,
        resonance,
        pilot_correlation,
        signature,
    })
}

/// The correlation of a segment's ground force with its pilot, if it has one.
fn segment_correlation(
    record: &Record,
    segment: &Segment,
    weighted_sum_force_n: &[f64],
) -> Result<Option<PilotCorrelation>> {
    let Some(pilot) = &segment.pilot else {
        return Ok(None);
    };
    match pilot_correlation(
        weighted_sum_force_n,
        pilot,
        segment.sample_rate_hz,
        CORRELATION_WINDOW_S,
    ) {
        Some(c) => Ok(Some(c)),
        None => Err(Error::file_at(
            &record.path,
            segment.first_line,
            None,
            format!(
                "{}: the pilot column is constant, it cannot be correlated",
                describe(record.split_by, segment)
            ),
        )),
    }
}

/// F_ws = −(M_rm a_rm + M_bp a_bp), the force on the ground.
pub fn weighted_sum_force_n(
    reaction_mass_accel_m_s2: &[f64],
    base_plate_accel_m_s2: &[f64],
    reaction_mass_kg: f64,
    plate_mass_kg: f64,
) -> Vec<f64> {
    reaction_mass_accel_m_s2
        .iter()
        .zip(base_plate_accel_m_s2)
        .map(|(a_rm, a_bp)| -(reaction_mass_kg * a_rm + plate_mass_kg * a_bp))
        .collect()
}
