//! The signature at depth from a record (docs/model.md#the-signature-at-depth, the field's
//! Fig. 11): with a pilot and a geophone column, each sweep's weighted-sum ground force and
//! geophone correlated with the normed pilot; their peak times, shifts from the lowest level
//! (or the first sweep) and widths in the summary and a table, the wavelets as CSV and figures.

use std::io::Write;
use std::path::Path;

use anyhow::Result;
use serde::Serialize;
use vibrocontact::records::{Record, RecordAnalysis};
use vibrocontact::signature::{
    LevelSignature, SignatureShift, signature_shifts, write_signature_csv,
};

use crate::cli::common::write_output;
use crate::cli::sweep::signature::{FIGURES, write_figures};

/// The wavelets' CSV, beside the two figures.
pub const SIGNATURE_CSV: &str = "signature.csv";

/// Every sweep's signature, when the record has a pilot and a geophone (labelled by the
/// sweep's label: the drive level, or the sweep's number).
pub fn record_signatures(analysis: &RecordAnalysis) -> Vec<LevelSignature> {
    analysis
        .sweeps
        .iter()
        .filter_map(|s| s.signature.clone())
        .collect()
}

/// One sweep's peaks in the JSON summary, times in ms.
#[derive(Debug, Serialize)]
pub struct SweepSignature {
    weighted_sum_peak_ms: f64,
    weighted_sum_shift_ms: f64,
    weighted_sum_width_ms: f64,
    geophone_peak_ms: f64,
    geophone_shift_ms: f64,
    geophone_width_ms: f64,
    geophone_peak_m_per_s: f64,
    geophone_after_weighted_sum_ms: f64,
}

impl From<&SignatureShift> for SweepSignature {
    fn from(s: &SignatureShift) -> Self {
        SweepSignature {
            weighted_sum_peak_ms: 1e3 * s.weighted_sum.time_s,
            weighted_sum_shift_ms: s.weighted_sum_shift_ms,
            weighted_sum_width_ms: 1e3 * s.weighted_sum.half_maximum_width_s,
            geophone_peak_ms: 1e3 * s.geophone.time_s,
            geophone_shift_ms: s.geophone_shift_ms,
            geophone_width_ms: 1e3 * s.geophone.half_maximum_width_s,
            geophone_peak_m_per_s: s.geophone.envelope,
            geophone_after_weighted_sum_ms: s.geophone_after_weighted_sum_ms,
        }
    }
}

/// The summary entry of the sweep labelled `label`, if it has a signature.
pub fn sweep_signature(shifts: &[SignatureShift], label: f64) -> Option<SweepSignature> {
    shifts
        .iter()
        .find(|s| s.level_pct == label)
        .map(SweepSignature::from)
}

/// The files the signature adds to the output folder.
pub fn targets(levels: &[LevelSignature]) -> Vec<String> {
    if levels.is_empty() {
        return Vec::new();
    }
    let figures = FIGURES
        .iter()
        .flat_map(|(stem, _)| ["png", "svg", "csv"].map(|ext| format!("{stem}.{ext}")));
    std::iter::once(SIGNATURE_CSV.to_string())
        .chain(figures)
        .collect()
}

/// Write the wavelets' CSV and Fig. 11a, b into `dir`, titled with the record's `file` name.
pub fn write(dir: &Path, force: bool, file: &str, levels: &[LevelSignature]) -> Result<()> {
    if levels.is_empty() {
        return Ok(());
    }
    write_output(
        Some(&dir.join(SIGNATURE_CSV)),
        force,
        |w: &mut dyn Write| write_signature_csv(levels, w),
    )?;
    write_figures(dir, force, file, levels)
}

/// The per-sweep table of the signature on standard output, after the analysis table.
pub fn print_table(record: &Record, levels: &[LevelSignature]) {
    if levels.is_empty() {
        if record.segments.iter().any(|s| s.geophone_m_per_s.is_some()) {
            println!("(the geophone is not correlated: the record has no pilot)");
        }
        return;
    }
    println!(
        "signature (correlated with the normed pilot; peak = envelope maximum, shift from the lowest, width at half maximum):"
    );
    println!(
        "{:>10}  {:>12}  {:>9}  {:>8}  {:>12}  {:>9}  {:>8}  {:>12}",
        record.split_by.label_column(),
        "ws_peak_ms",
        "shift_ms",
        "width_ms",
        "geo_peak_ms",
        "shift_ms",
        "width_ms",
        "geo_m_per_s"
    );
    for s in signature_shifts(levels) {
        println!(
            "{:>10}  {:>12.3}  {:>+9.3}  {:>8.2}  {:>12.3}  {:>+9.3}  {:>8.2}  {:>12.3e}",
            s.level_pct,
            1e3 * s.weighted_sum.time_s,
            s.weighted_sum_shift_ms,
            1e3 * s.weighted_sum.half_maximum_width_s,
            1e3 * s.geophone.time_s,
            s.geophone_shift_ms,
            1e3 * s.geophone.half_maximum_width_s,
            s.geophone.envelope
        );
    }
}
