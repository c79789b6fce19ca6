//! The paper's Fig. 8 from a record (docs/model.md#field-records): per drive level the
//! amplitude spectra of the reaction-mass acceleration, the base-plate acceleration and the
//! weighted-sum ground force, each divided by the drive level, so that a linear vibrator on a
//! linear ground draws one curve at every level.

use std::io::Write;

use super::analysis::{AnalysisOptions, weighted_sum_force_n};
use super::format::{LEVEL_COLUMN, Record, SplitBy};
use super::synthetic::{SyntheticRecordSpec, synthetic_record};
use crate::dynamics::LevelRun;
use crate::error::{Error, Result};
use crate::spectra::{spectrum, without_mean};

/// |X(f)| / (f_s L) of one drive level's channels, on the bins of the swept band.
#[derive(Debug, Clone, PartialEq)]
pub struct LevelFieldSpectra {
    /// Drive level in %.
    pub level_pct: f64,
    /// Bin frequencies in Hz.
    pub frequency_hz: Vec<f64>,
    /// |A_rm(f)| / (f_s L), in (m/s²)/Hz.
    pub reaction_mass_m_s2_per_hz: Vec<f64>,
    /// |A_bp(f)| / (f_s L), in (m/s²)/Hz.
    pub base_plate_m_s2_per_hz: Vec<f64>,
    /// |F_ws(f)| / (f_s L), in N/Hz, F_ws = −(M_rm a_rm + M_bp a_bp).
    pub weighted_sum_n_per_hz: Vec<f64>,
}

/// Fig. 8 of `record`, one entry per drive level ([`level_field_spectra`] of each segment). A
/// record not split by drive level is refused: Fig. 8 divides by the level.
pub fn field_spectra(record: &Record, options: &AnalysisOptions) -> Result<Vec<LevelFieldSpectra>> {
    options.validate()?;
    if record.split_by != SplitBy::DriveLevel {
        return Err(Error::file_at(
            &record.path,
            1,
            None,
            format!(
                "Fig. 8 divides each sweep's spectra by its drive level: the record needs a \
                 {LEVEL_COLUMN} column"
            ),
        ));
    }
    Ok(record
        .segments
        .iter()
        .map(|segment| {
            level_field_spectra(
                segment.label,
                &segment.reaction_mass_accel_m_s2,
                &segment.base_plate_accel_m_s2,
                segment.sample_rate_hz,
                options,
            )
        })
        .collect())
}

/// Fig. 8 of the model's own runs, as their record would show it ([`synthetic_record`] at
/// full rate, then [`level_field_spectra`] of each level): the explorer's and the figures'
/// counterpart of [`field_spectra`] without a file.
pub fn model_field_spectra(
    runs: &[LevelRun],
    spec: &SyntheticRecordSpec,
    options: &AnalysisOptions,
) -> Result<Vec<LevelFieldSpectra>> {
    options.validate()?;
    let record = synthetic_record(runs, spec)?;
    Ok(record
        .sweeps
        .iter()
        .map(|sweep| {
            level_field_spectra(
                sweep.level_pct,
                &sweep.reaction_mass_accel_m_s2,
                &sweep.base_plate_accel_m_s2,
                record.sample_rate_hz,
                options,
            )
        })
        .collect())
}

/// One drive level's Fig. 8: each channel without its mean, one FFT of the next power-of-two
/// length (the transfer's), |X(f)| / f_s divided by the level as a fraction L = level / 100,
/// over `options`' band; F_ws = −(M_rm a_rm + M_bp a_bp).
pub fn level_field_spectra(
    level_pct: f64,
    reaction_mass_accel_m_s2: &[f64],
    base_plate_accel_m_s2: &[f64],
    sample_rate_hz: f64,
    options: &AnalysisOptions,
) -> LevelFieldSpectra {
    let a_rm = without_mean(reaction_mass_accel_m_s2);
    let a_bp = without_mean(base_plate_accel_m_s2);
    let f_ws = weighted_sum_force_n(
        &a_rm,
        &a_bp,
        options.reaction_mass_kg,
        options.plate_mass_kg,
    );
    let n = a_rm.len().next_power_of_two();
    let df_hz = sample_rate_hz / n as f64;
    let first = (options.start_hz / df_hz).ceil() as usize;
    let last = ((options.end_hz / df_hz).floor() as usize).min(n / 2);
    let scale = 1.0 / (sample_rate_hz * level_pct / 100.0);
    let band = |x: &[f64]| -> Vec<f64> {
        let s = spectrum(x, n);
        (first..=last).map(|k| s[k].norm() * scale).collect()
    };
    LevelFieldSpectra {
        level_pct,
        frequency_hz: (first..=last).map(|k| k as f64 * df_hz).collect(),
        reaction_mass_m_s2_per_hz: band(&a_rm),
        base_plate_m_s2_per_hz: band(&a_bp),
        weighted_sum_n_per_hz: band(&f_ws),
    }
}

/// Header of the Fig. 8 CSV.
pub const FIELD_SPECTRA_HEADER: &str =
    "level_pct,frequency_hz,reaction_mass_m_s2_per_hz,base_plate_m_s2_per_hz,weighted_sum_n_per_hz";

/// Write Fig. 8 as CSV: one row per level and bin, [`FIELD_SPECTRA_HEADER`], 9 significant digits.
pub fn write_field_spectra_csv(
    spectra: &[LevelFieldSpectra],
    w: &mut dyn Write,
) -> std::io::Result<()> {
    writeln!(w, "{FIELD_SPECTRA_HEADER}")?;
    for s in spectra {
        for k in 0..s.frequency_hz.len() {
            writeln!(
                w,
                "{},{:e},{:.8e},{:.8e},{:.8e}",
                s.level_pct,
                s.frequency_hz[k],
                s.reaction_mass_m_s2_per_hz[k],
                s.base_plate_m_s2_per_hz[k],
                s.weighted_sum_n_per_hz[k]
            )?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_record_not_split_by_drive_level_is_refused_naming_the_column() {
        let record = Record {
            path: "r.csv".into(),
            split_by: SplitBy::Sweep,
            pilot_column: None,
            ignored_columns: Vec::new(),
            segments: Vec::new(),
        };
        let e = field_spectra(&record, &AnalysisOptions::new(4000.0, 2200.0))
            .unwrap_err()
            .to_string();
        assert!(e.contains("r.csv") && e.contains(LEVEL_COLUMN), "{e}");
    }
}
