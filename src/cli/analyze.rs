//! `vibrocontact analyze`: the field-record processing of docs/model.md#field-records applied
//! to a user's own record (or a synthetic one written by `sweep --record-out`): per sweep the
//! transfer force → displacement, its resonance, the correlation of the ground force with the
//! pilot, the derived time series and the figures (`charts.rs`); with a geophone, the
//! signature at depth (`signature.rs`). A record is CSV or SEG-Y (`segy.rs`).

mod charts;
mod segy;
mod signature;

use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use clap::Args;
use serde::Serialize;
use vibrocontact::atomic_file::Overwrite;
use vibrocontact::dynamics::REACTION_MASS_RANGE_KG;
use vibrocontact::figures::field_spectra_figures;
use vibrocontact::records::{
    AnalysisOptions, LevelFieldSpectra, Record, RecordAnalysis, SplitBy, analyze_record,
    field_spectra, write_field_spectra_csv,
};
use vibrocontact::signature::signature_shifts;

use super::common::{number_in, registry_value, write_output};

/// Options of `vibrocontact analyze`.
#[derive(Debug, Args)]
#[command(allow_negative_numbers = true)]
pub struct AnalyzeArgs {
    /// The record: CSV with time_s,reaction_mass_accel_m_s2,base_plate_accel_m_s2, optionally a
    /// pilot column and a sweep or drive_level_pct column splitting several sweeps; or SEG-Y
    /// (.sgy, .segy) with the channels given by --channel or --channel-map, one sweep per
    /// field record number
    #[arg(value_name = "RECORD.csv|RECORD.sgy")]
    record: PathBuf,
    #[command(flatten)]
    segy: segy::SegyArgs,
    /// Reaction mass of the vibrator, in kg
    #[arg(long, allow_hyphen_values = true, value_name = "M",
          value_parser = number_in(REACTION_MASS_RANGE_KG[0], REACTION_MASS_RANGE_KG[1], "kg"))]
    reaction_mass_kg: f64,
    /// Base-plate mass, in kg
    #[arg(long, allow_hyphen_values = true, value_name = "M", value_parser = registry_value("vibrator.plate_mass_kg", "kg", 1.0))]
    plate_mass_kg: f64,
    /// CSV: column holding the pilot sweep [default: `pilot`, when the record has it]
    #[arg(long, value_name = "NAME")]
    pilot_column: Option<String>,
    /// Sweep start frequency, in Hz (the transfer starts here, the low-cut ramp ends here)
    #[arg(long, allow_hyphen_values = true, value_name = "F", default_value_t = 8.0,
          value_parser = registry_value("sweep.start_hz", "Hz", 1.0))]
    start_hz: f64,
    /// Sweep end frequency, in Hz
    #[arg(long, allow_hyphen_values = true, value_name = "F", default_value_t = 80.0,
          value_parser = registry_value("sweep.end_hz", "Hz", 1.0))]
    end_hz: f64,
    /// Sweep length, in s: every sweep of the record must last at least this long
    #[arg(long, allow_hyphen_values = true, value_name = "T", default_value_t = 12.0,
          value_parser = registry_value("sweep.duration_s", "s", 1.0))]
    sweep_s: f64,
    /// Folder for the results (created when missing)
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
}

/// One sweep of the JSON summary.
#[derive(Debug, Serialize)]
struct SweepSummary {
    #[serde(skip_serializing_if = "Option::is_none")]
    level_pct: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    sweep: Option<f64>,
    first_line: usize,
    last_line: usize,
    samples: usize,
    sample_rate_hz: f64,
    duration_s: f64,
    resonance_hz: f64,
    peak_amplitude_m_per_n: f64,
    resonance_at_band_edge: bool,
    peak_weighted_sum_force_n: f64,
    peak_drive_force_n: f64,
    peak_displacement_m: f64,
    pilot_correlation_peak: Option<f64>,
    pilot_correlation_lag_s: Option<f64>,
    /// With a pilot and a geophone: the wavelets' peaks (docs/model.md#the-signature-at-depth).
    #[serde(skip_serializing_if = "Option::is_none")]
    signature: Option<signature::SweepSignature>,
}

/// The JSON summary of an analysis.
#[derive(Debug, Serialize)]
struct Summary<'a> {
    record: String,
    split_by: Option<&'static str>,
    pilot_column: Option<&'a str>,
    ignored_columns: &'a [String],
    reaction_mass_kg: f64,
    plate_mass_kg: f64,
    start_hz: f64,
    end_hz: f64,
    sweep_duration_s: f64,
    low_cut_hz: [f64; 2],
    water_level: f64,
    resonance_band_hz: [f64; 2],
    sweeps: Vec<SweepSummary>,
}

/// Translate the library's parameter names in an error into the options that set them.
fn command_line_names(message: &str) -> String {
    const NAMES: [(&str, &str); 5] = [
        ("reaction_mass_kg", "--reaction-mass-kg"),
        ("plate_mass_kg", "--plate-mass-kg"),
        ("sweep.start_hz", "--start-hz"),
        ("sweep.end_hz", "--end-hz"),
        ("sweep.duration_s", "--sweep-s"),
    ];
    NAMES
        .iter()
        .fold(message.to_string(), |m, (from, to)| m.replace(from, to))
}

fn options(args: &AnalyzeArgs) -> Result<AnalysisOptions> {
    let mut options = AnalysisOptions::new(args.reaction_mass_kg, args.plate_mass_kg);
    options.start_hz = args.start_hz;
    options.end_hz = args.end_hz;
    options.sweep_duration_s = args.sweep_s;
    options
        .validate()
        .map_err(|e| anyhow::anyhow!(command_line_names(&e.to_string())))?;
    Ok(options)
}

/// Run `vibrocontact analyze`.
pub fn run(args: &AnalyzeArgs, force: bool) -> Result<()> {
    let options = options(args)?;
    let record = segy::read(&args.record, &args.segy, args.pilot_column.as_deref())?;
    let analysis = analyze_record(&record, &options)
        .map_err(|e| anyhow::anyhow!(command_line_names(&e.to_string())))?;
    let mut figures = charts::figures(&record, &analysis);
    let mut targets: Vec<String> = ["transfer.csv", "summary.json", "timeseries.csv"]
        .map(String::from)
        .to_vec();
    let signatures = signature::record_signatures(&analysis);
    targets.extend(signature::targets(&signatures));
    let fig8 = fig8(&record, &options)?;
    if let Some(spectra) = &fig8 {
        figures.extend(field_spectra_figures(spectra, &file_name(&record)));
        targets.push(FIG8_CSV.to_string());
    }
    for (stem, _) in &figures {
        targets.extend(["png", "svg", "csv"].map(|ext| format!("{stem}.{ext}")));
    }
    prepare_folder(&args.out, &targets, force)?;
    let path = |name: &str| args.out.join(name);
    write_transfer(&path("transfer.csv"), force, &analysis)?;
    write_timeseries(&path("timeseries.csv"), force, &analysis)?;
    if let Some(spectra) = &fig8 {
        write_output(Some(&path(FIG8_CSV)), force, |w: &mut dyn Write| {
            write_field_spectra_csv(spectra, w)
        })?;
    }
    signature::write(&args.out, force, &file_name(&record), &signatures)?;
    let summary = summary(&record, &analysis, &options);
    write_output(Some(&path("summary.json")), force, |w: &mut dyn Write| {
        serde_json::to_writer_pretty(&mut *w, &summary).map_err(std::io::Error::other)?;
        writeln!(w)
    })?;
    let overwrite = if force {
        Overwrite::Allow
    } else {
        Overwrite::Refuse
    };
    for (stem, figure) in &figures {
        figure.write_all(&args.out, stem, overwrite)?;
    }
    print_table(&record, &analysis);
    signature::print_table(&record, &signatures);
    if !record.ignored_columns.is_empty() {
        let what = if record.split_by == SplitBy::FieldRecord {
            "traces"
        } else {
            "columns"
        };
        eprintln!(
            "note: {what} not read: {}",
            record.ignored_columns.join(", ")
        );
    }
    if fig8.is_none() {
        eprintln!(
            "note: no Fig. 8 spectra: they are divided by the drive level, and the record has no drive_level_pct column"
        );
    }
    eprintln!("wrote {} files to {}", targets.len(), args.out.display());
    Ok(())
}

/// The file of Fig. 8's numbers, beside its three panels.
const FIG8_CSV: &str = "fig8-spectra.csv";

/// Fig. 8 of a record split by drive level (docs/model.md#field-records); None otherwise.
fn fig8(record: &Record, options: &AnalysisOptions) -> Result<Option<Vec<LevelFieldSpectra>>> {
    if record.split_by != SplitBy::DriveLevel {
        return Ok(None);
    }
    let spectra = field_spectra(record, options)
        .map_err(|e| anyhow::anyhow!(command_line_names(&e.to_string())))?;
    Ok(Some(spectra))
}

/// The record's file name, for figure titles.
fn file_name(record: &Record) -> String {
    record.path.file_name().map_or_else(
        || record.path.display().to_string(),
        |f| f.to_string_lossy().into_owned(),
    )
}

/// Create the output folder; unless forced, refuse before writing anything if any output exists.
fn prepare_folder(dir: &Path, names: &[String], force: bool) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    if force {
        return Ok(());
    }
    let existing: Vec<&str> = names
        .iter()
        .filter(|n| dir.join(n).exists())
        .map(String::as_str)
        .collect();
    if !existing.is_empty() {
        bail!(
            "{}: {} already exist(s); refusing to overwrite (use --force to replace them)",
            dir.display(),
            existing.join(", ")
        );
    }
    Ok(())
}

/// "10 %", "sweep 3" or "record": how a sweep is named in legends.
fn series_name(split_by: SplitBy, label: f64) -> String {
    match split_by {
        SplitBy::DriveLevel => format!("{label} %"),
        SplitBy::Sweep => format!("sweep {label}"),
        SplitBy::FieldRecord => format!("field record {label}"),
        SplitBy::Nothing => "record".to_string(),
    }
}

fn write_transfer(path: &Path, force: bool, analysis: &RecordAnalysis) -> Result<()> {
    write_output(Some(path), force, |w: &mut dyn Write| {
        writeln!(
            w,
            "{},frequency_hz,amplitude_m_per_n,phase_deg",
            analysis.split_by.label_column()
        )?;
        for s in &analysis.sweeps {
            let t = &s.transfer;
            for k in 0..t.frequency_hz.len() {
                writeln!(
                    w,
                    "{},{:e},{:e},{:e}",
                    s.label, t.frequency_hz[k], t.amplitude_m_per_n[k], t.phase_deg[k]
                )?;
            }
        }
        Ok(())
    })
}

fn write_timeseries(path: &Path, force: bool, analysis: &RecordAnalysis) -> Result<()> {
    write_output(Some(path), force, |w: &mut dyn Write| {
        writeln!(
            w,
            "{},time_s,weighted_sum_force_n,drive_force_n,displacement_m",
            analysis.split_by.label_column()
        )?;
        for s in &analysis.sweeps {
            for k in 0..s.displacement_m.len() {
                writeln!(
                    w,
                    "{},{},{:e},{:e},{:e}",
                    s.label,
                    s.time_s(k),
                    s.weighted_sum_force_n[k],
                    s.drive_force_n[k],
                    s.displacement_m[k]
                )?;
            }
        }
        Ok(())
    })
}

fn peak(values: &[f64]) -> f64 {
    values.iter().fold(0.0, |m: f64, v| m.max(v.abs()))
}

fn summary<'a>(
    record: &'a Record,
    analysis: &RecordAnalysis,
    options: &AnalysisOptions,
) -> Summary<'a> {
    let by_level = analysis.split_by == SplitBy::DriveLevel;
    let shifts = signature_shifts(&signature::record_signatures(analysis));
    let sweeps = analysis
        .sweeps
        .iter()
        .map(|s| SweepSummary {
            level_pct: by_level.then_some(s.label),
            sweep: (!by_level).then_some(s.label),
            first_line: s.lines[0],
            last_line: s.lines[1],
            samples: s.displacement_m.len(),
            sample_rate_hz: s.sample_rate_hz,
            duration_s: s.displacement_m.len().saturating_sub(1) as f64 / s.sample_rate_hz,
            resonance_hz: s.resonance.frequency_hz,
            peak_amplitude_m_per_n: s.resonance.peak_amplitude_m_per_n,
            resonance_at_band_edge: s.resonance.at_band_edge,
            peak_weighted_sum_force_n: peak(&s.weighted_sum_force_n),
            peak_drive_force_n: peak(&s.drive_force_n),
            peak_displacement_m: peak(&s.displacement_m),
            pilot_correlation_peak: s.pilot_correlation.as_ref().map(|c| c.peak),
            pilot_correlation_lag_s: s.pilot_correlation.as_ref().map(|c| c.lag_s),
            signature: signature::sweep_signature(&shifts, s.label),
        })
        .collect();
    Summary {
        record: record.path.display().to_string(),
        split_by: record.split_by.record_column(),
        pilot_column: record.pilot_column.as_deref(),
        ignored_columns: &record.ignored_columns,
        reaction_mass_kg: options.reaction_mass_kg,
        plate_mass_kg: options.plate_mass_kg,
        start_hz: options.start_hz,
        end_hz: options.end_hz,
        sweep_duration_s: options.sweep_duration_s,
        low_cut_hz: options.low_cut_hz(),
        water_level: options.spectra.water_level,
        resonance_band_hz: options.spectra.resonance_band_hz,
        sweeps,
    }
}

/// The per-sweep table on standard output.
fn print_table(record: &Record, analysis: &RecordAnalysis) {
    let split = match record.split_by.record_column() {
        Some(column) => format!("split by {column}"),
        None => "one sweep".to_string(),
    };
    let pilot = match &record.pilot_column {
        Some(name) => format!("pilot column '{name}'"),
        None => "no pilot".to_string(),
    };
    println!(
        "{}: {} sweep(s), {split}, {pilot}",
        record.path.display(),
        analysis.sweeps.len()
    );
    println!(
        "{:>10}  {:>13}  {:>8}  {:>8}  {:>12}  {:>12}  {:>10}  {:>7}",
        analysis.split_by.label_column(),
        if record.split_by == SplitBy::FieldRecord {
            "traces"
        } else {
            "lines"
        },
        "rate_hz",
        "length_s",
        "resonance_hz",
        "peak_m_per_n",
        "pilot_corr",
        "lag_ms"
    );
    for s in &analysis.sweeps {
        let (correlation, lag) = match &s.pilot_correlation {
            Some(c) => (format!("{:.3}", c.peak), format!("{:.1}", 1e3 * c.lag_s)),
            None => ("-".to_string(), "-".to_string()),
        };
        let edge = if s.resonance.at_band_edge { "*" } else { " " };
        println!(
            "{:>10}  {:>13}  {:>8.1}  {:>8.3}  {:>11.2}{edge}  {:>12.3e}  {:>10}  {:>7}",
            s.label,
            format!("{}-{}", s.lines[0], s.lines[1]),
            s.sample_rate_hz,
            s.displacement_m.len().saturating_sub(1) as f64 / s.sample_rate_hz,
            s.resonance.frequency_hz,
            s.resonance.peak_amplitude_m_per_n,
            correlation,
            lag
        );
    }
    if analysis.sweeps.iter().any(|s| s.resonance.at_band_edge) {
        println!("(* the peak lies on an edge of the resonance search band)");
    }
}
