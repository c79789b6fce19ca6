//! Field records (MODEL.md §9): a vibrator record of reaction-mass and base-plate accelerations
//! (and optionally the pilot) is read, split into its sweeps, and each sweep gives the
//! weighted-sum ground force, the driving force, the plate displacement by frequency-domain
//! double integration, the transfer force → displacement with the resonance pick of §8, and
//! the correlation of the ground force with the pilot. A model run is written as a synthetic
//! record in the same format, so the two paths can be checked against each other.
//!
//! Sign convention (as the model's, MODEL.md conventions): both accelerations are positive
//! downward, into the soil; forces on the plate and on the ground are positive downward.

use std::f64::consts::PI;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};

use rayon::prelude::*;
use realfft::RealFftPlanner;
use realfft::num_complex::Complex64;

use crate::dynamics::{LevelRun, PLATE_MASS_RANGE_KG, REACTION_MASS_RANGE_KG, Sweep, SweepSpec};
use crate::error::{Error, Result, number_text, require_in_range, require_positive};
use crate::resources::ensure_fits;
use crate::spectra::{
    Resonance, SpectraOptions, Transfer, pick_resonance, spectrum, transfer_of_spectra,
};

/// Column of the sample times, in s.
pub const TIME_COLUMN: &str = "time_s";
/// Column of the reaction-mass acceleration a_rm, in m/s² (down positive).
pub const REACTION_MASS_COLUMN: &str = "reaction_mass_accel_m_s2";
/// Column of the base-plate acceleration a_bp, in m/s² (down positive).
pub const BASE_PLATE_COLUMN: &str = "base_plate_accel_m_s2";
/// Split column numbering the sweeps of a file.
pub const SWEEP_COLUMN: &str = "sweep";
/// Split column giving each sweep's drive level, in %.
pub const LEVEL_COLUMN: &str = "drive_level_pct";
/// The pilot column a synthetic record has, and the one read when the caller names none.
pub const DEFAULT_PILOT_COLUMN: &str = "pilot";
/// The required columns, in the order written.
pub const REQUIRED_COLUMNS: [&str; 3] = [TIME_COLUMN, REACTION_MASS_COLUMN, BASE_PLATE_COLUMN];

/// Largest magnitude of a recorded channel (accelerations in m/s², the pilot in its own unit):
/// far beyond any sensor, and small enough that the sums of squares of the analysis stay finite.
pub const MAX_CHANNEL_MAGNITUDE: f64 = 1e12;
/// Largest magnitude of a sample time, in s.
pub const MAX_TIME_S: f64 = 1e9;
/// Largest relative difference between a time step and a segment's first step.
pub const TIME_STEP_TOLERANCE: f64 = 1e-3;
/// The low-cut ramp of the double integration rises from this fraction of the sweep start
/// frequency (weight 0) to the sweep start (weight 1).
pub const LOW_CUT_START_FRACTION: f64 = 0.5;
/// Half-width of the lag window kept of the pilot correlation, in s.
pub const CORRELATION_WINDOW_S: f64 = 0.25;
/// The sample rate must be at least this multiple of the sweep end (as for a model sweep).
pub const MIN_SAMPLES_PER_END_PERIOD: f64 = 4.0;
/// Memory per record row while reading and analysing: three stored channels (24 B), three
/// derived series (24 B), and FFT buffers padded up to twice (transfer) and four times
/// (correlation) the segment length (about 270 B).
const MEMORY_PER_ROW_BYTES: u64 = 320;
/// Bytes read from the start of a file to estimate its row count.
const ROW_SAMPLE_BYTES: u64 = 64 * 1024;

/// Which pilot column to read.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum PilotColumn {
    /// None: no pilot correlation.
    None,
    /// This column when the header has it.
    IfPresent(String),
    /// This column; a record without it is an error.
    Required(String),
}

/// What splits a file into sweeps.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum SplitBy {
    /// Nothing: the whole file is one sweep.
    Nothing,
    /// The `sweep` column.
    Sweep,
    /// The `drive_level_pct` column.
    DriveLevel,
}

impl SplitBy {
    /// The name of the label column of the outputs: `level_pct` or `sweep`.
    pub fn label_column(self) -> &'static str {
        match self {
            SplitBy::DriveLevel => "level_pct",
            SplitBy::Sweep | SplitBy::Nothing => "sweep",
        }
    }

    /// The split column of the record, if any.
    pub fn record_column(self) -> Option<&'static str> {
        match self {
            SplitBy::Nothing => None,
            SplitBy::Sweep => Some(SWEEP_COLUMN),
            SplitBy::DriveLevel => Some(LEVEL_COLUMN),
        }
    }
}

/// One sweep of a record: uniform samples between two file lines.
#[derive(Debug, Clone, PartialEq)]
pub struct Segment {
    /// Value of the split column (drive level in % or sweep number); 1 for an unsplit file.
    pub label: f64,
    /// File line of the first sample (1-based).
    pub first_line: usize,
    /// File line of the last sample.
    pub last_line: usize,
    /// Time of the first sample, in s.
    pub start_time_s: f64,
    /// Sample rate, from the segment's mean time step, in Hz.
    pub sample_rate_hz: f64,
    /// a_rm in m/s².
    pub reaction_mass_accel_m_s2: Vec<f64>,
    /// a_bp in m/s².
    pub base_plate_accel_m_s2: Vec<f64>,
    /// The pilot, when the record has one.
    pub pilot: Option<Vec<f64>>,
}

impl Segment {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.base_plate_accel_m_s2.len()
    }

    /// True without samples (never produced by [`read_record`]).
    pub fn is_empty(&self) -> bool {
        self.base_plate_accel_m_s2.is_empty()
    }

    /// Time from the first to the last sample, in s.
    pub fn duration_s(&self) -> f64 {
        self.len().saturating_sub(1) as f64 / self.sample_rate_hz
    }
}

/// A field record read from CSV.
#[derive(Debug, Clone, PartialEq)]
pub struct Record {
    /// The file.
    pub path: PathBuf,
    /// What split it into sweeps.
    pub split_by: SplitBy,
    /// The pilot column read, if any.
    pub pilot_column: Option<String>,
    /// Header columns that were not read.
    pub ignored_columns: Vec<String>,
    /// The sweeps, in file order.
    pub segments: Vec<Segment>,
}

/// Column positions of a record's header.
struct Columns {
    time: usize,
    reaction_mass: usize,
    base_plate: usize,
    pilot: Option<(usize, String)>,
    split: Option<usize>,
    split_by: SplitBy,
    ignored: Vec<String>,
}

/// Estimated memory to read and analyse a file of `file_bytes` whose first `sample_bytes`
/// hold `sample_lines` lines.
pub fn record_memory_estimate_bytes(file_bytes: u64, sample_bytes: u64, sample_lines: u64) -> u64 {
    let bytes_per_row = (sample_bytes / sample_lines.max(1)).max(1);
    (file_bytes / bytes_per_row + 1).saturating_mul(MEMORY_PER_ROW_BYTES)
}

/// Refuse a record that would not fit in memory, estimated from the length of its first lines.
fn ensure_record_fits(path: &Path) -> Result<()> {
    let file_bytes = std::fs::metadata(path)
        .map_err(|e| Error::io(path, e))?
        .len();
    let mut sample = Vec::new();
    std::fs::File::open(path)
        .and_then(|f| f.take(ROW_SAMPLE_BYTES).read_to_end(&mut sample))
        .map_err(|e| Error::io(path, e))?;
    let lines = sample.iter().filter(|&&b| b == b'\n').count() as u64;
    let analysis = record_memory_estimate_bytes(file_bytes, sample.len() as u64, lines);
    ensure_fits(
        || {
            format!(
                "the record {} ({} MiB, about {} rows)",
                path.display(),
                file_bytes >> 20,
                analysis / MEMORY_PER_ROW_BYTES
            )
        },
        // The file is read whole before it is parsed.
        analysis.saturating_add(file_bytes),
    )
}

fn header_form() -> String {
    format!(
        "{} [,pilot column] [,{SWEEP_COLUMN} or {LEVEL_COLUMN}]",
        REQUIRED_COLUMNS.join(",")
    )
}

/// Locate the columns in the header at `line`.
fn columns(
    path: &Path,
    header: &csv::StringRecord,
    line: usize,
    pilot: &PilotColumn,
) -> Result<Columns> {
    let names: Vec<&str> = header.iter().collect();
    check_unique(path, &names, line)?;
    let pilot_name = pilot_name(pilot)?;
    let [time, reaction_mass, base_plate] = required_positions(path, &names, line, pilot)?;
    let (split, split_by) = split_column(path, &names, line)?;
    let pilot = pilot_name.and_then(|name| {
        let k = names.iter().position(|&n| n == name)?;
        Some((k, name.to_string()))
    });
    let used = [
        Some(time),
        Some(reaction_mass),
        Some(base_plate),
        split,
        pilot.as_ref().map(|p| p.0),
    ];
    let ignored = (0..names.len())
        .filter(|k| !used.contains(&Some(*k)))
        .map(|k| names[k].to_string())
        .collect();
    Ok(Columns {
        time,
        reaction_mass,
        base_plate,
        pilot,
        split,
        split_by,
        ignored,
    })
}

fn check_unique(path: &Path, names: &[&str], line: usize) -> Result<()> {
    match (0..names.len()).find(|&k| names[..k].contains(&names[k])) {
        Some(k) => Err(Error::file_at(
            path,
            line,
            Some(k + 1),
            format!("column '{}' appears twice in the header", names[k]),
        )),
        None => Ok(()),
    }
}

/// The pilot column's name, which must not be one of the record's own columns.
fn pilot_name(pilot: &PilotColumn) -> Result<Option<&str>> {
    let name = match pilot {
        PilotColumn::None => return Ok(None),
        PilotColumn::IfPresent(name) | PilotColumn::Required(name) => name.as_str(),
    };
    if REQUIRED_COLUMNS.contains(&name) || name == SWEEP_COLUMN || name == LEVEL_COLUMN {
        return Err(Error::invalid(
            "pilot column",
            name,
            "a column other than the record's time, acceleration and split columns",
        ));
    }
    Ok(Some(name))
}

/// Positions of the [`REQUIRED_COLUMNS`]; an error listing what is missing (a required pilot
/// included), what was found and what is required.
fn required_positions(
    path: &Path,
    names: &[&str],
    line: usize,
    pilot: &PilotColumn,
) -> Result<[usize; 3]> {
    let find = |name: &str| names.iter().position(|&n| n == name);
    let mut missing: Vec<&str> = REQUIRED_COLUMNS
        .into_iter()
        .filter(|c| find(c).is_none())
        .collect();
    if let PilotColumn::Required(name) = pilot
        && find(name).is_none()
    {
        missing.push(name);
    }
    match REQUIRED_COLUMNS.map(find) {
        [Some(time), Some(reaction_mass), Some(base_plate)] if missing.is_empty() => {
            Ok([time, reaction_mass, base_plate])
        }
        _ => Err(Error::file_at(
            path,
            line,
            None,
            format!(
                "missing column(s) {}; found {}; required {}",
                quoted(&missing),
                quoted(names),
                header_form()
            ),
        )),
    }
}

/// The split column, if any: `sweep` or `drive_level_pct`, not both.
fn split_column(path: &Path, names: &[&str], line: usize) -> Result<(Option<usize>, SplitBy)> {
    let find = |name: &str| names.iter().position(|&n| n == name);
    match (find(SWEEP_COLUMN), find(LEVEL_COLUMN)) {
        (Some(_), Some(k)) => Err(Error::file_at(
            path,
            line,
            Some(k + 1),
            format!(
                "both '{SWEEP_COLUMN}' and '{LEVEL_COLUMN}' split the record; keep one of them"
            ),
        )),
        (Some(k), None) => Ok((Some(k), SplitBy::Sweep)),
        (None, Some(k)) => Ok((Some(k), SplitBy::DriveLevel)),
        (None, None) => Ok((None, SplitBy::Nothing)),
    }
}

fn quoted(names: &[&str]) -> String {
    if names.is_empty() {
        return "no columns".to_string();
    }
    names
        .iter()
        .map(|n| format!("'{n}'"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The number in column `k` of a row at `line`, finite and of magnitude at most `largest`.
fn number(
    path: &Path,
    row: &csv::StringRecord,
    (k, name): (usize, &str),
    line: usize,
    largest: f64,
) -> Result<f64> {
    let field = row.get(k).unwrap_or_default();
    let value: f64 = field.parse().map_err(|_| {
        Error::file_at(
            path,
            line,
            Some(k + 1),
            format!("{name}: '{field}' is not a number"),
        )
    })?;
    if !value.is_finite() {
        return Err(Error::file_at(
            path,
            line,
            Some(k + 1),
            format!("{name} = {field} is not a finite number"),
        ));
    }
    if value.abs() > largest {
        return Err(Error::file_at(
            path,
            line,
            Some(k + 1),
            format!(
                "{name} = {field} is out of range: expected a magnitude of at most {}",
                number_text(largest)
            ),
        ));
    }
    Ok(value)
}

/// A segment being read.
struct SegmentBuilder {
    segment: Segment,
    first_time_s: f64,
    last_time_s: f64,
    first_step_s: Option<f64>,
}

impl SegmentBuilder {
    fn new(label: f64, line: usize, time_s: f64, with_pilot: bool) -> Self {
        SegmentBuilder {
            segment: Segment {
                label,
                first_line: line,
                last_line: line,
                start_time_s: time_s,
                sample_rate_hz: 0.0,
                reaction_mass_accel_m_s2: Vec::new(),
                base_plate_accel_m_s2: Vec::new(),
                pilot: with_pilot.then(Vec::new),
            },
            first_time_s: time_s,
            last_time_s: time_s,
            first_step_s: None,
        }
    }

    /// Check the time of the next sample at `line` (column `column`): increasing, with a step
    /// within [`TIME_STEP_TOLERANCE`] of the segment's first step.
    fn check_time(&mut self, path: &Path, time_s: f64, line: usize, column: usize) -> Result<()> {
        let previous_line = self.segment.last_line;
        let step = time_s - self.last_time_s;
        if step <= 0.0 {
            return Err(Error::file_at(
                path,
                line,
                Some(column),
                format!(
                    "{TIME_COLUMN} = {time_s} does not increase (previous {} at line {previous_line})",
                    self.last_time_s
                ),
            ));
        }
        match self.first_step_s {
            None => self.first_step_s = Some(step),
            Some(first) if (step - first).abs() > TIME_STEP_TOLERANCE * first => {
                return Err(Error::file_at(
                    path,
                    line,
                    Some(column),
                    format!(
                        "non-uniform time: the step {:.4} ms from line {previous_line} differs by \
                         more than {} % from the step {:.4} ms at the segment's start (line {})",
                        1e3 * step,
                        100.0 * TIME_STEP_TOLERANCE,
                        1e3 * first,
                        self.segment.first_line
                    ),
                ));
            }
            Some(_) => {}
        }
        self.last_time_s = time_s;
        Ok(())
    }

    fn push(&mut self, line: usize, a_rm: f64, a_bp: f64, pilot: Option<f64>) {
        let s = &mut self.segment;
        s.last_line = line;
        s.reaction_mass_accel_m_s2.push(a_rm);
        s.base_plate_accel_m_s2.push(a_bp);
        if let (Some(p), Some(values)) = (pilot, s.pilot.as_mut()) {
            values.push(p);
        }
    }

    fn finish(mut self, path: &Path, split_by: SplitBy) -> Result<Segment> {
        let n = self.segment.len();
        if n < 2 {
            return Err(Error::file_at(
                path,
                self.segment.first_line,
                None,
                format!(
                    "{} holds a single sample; a sweep needs a time series",
                    describe(split_by, &self.segment)
                ),
            ));
        }
        let rate = (n - 1) as f64 / (self.last_time_s - self.first_time_s);
        if !rate.is_finite() {
            return Err(Error::file_at(
                path,
                self.segment.first_line,
                None,
                format!(
                    "{}: its times span {} s, too short for a sample rate",
                    describe(split_by, &self.segment),
                    number_text(self.last_time_s - self.first_time_s)
                ),
            ));
        }
        self.segment.sample_rate_hz = rate;
        Ok(self.segment)
    }
}

/// "drive_level_pct = 50 (lines 8-6508)" or "the record (lines 3-26003)".
fn describe(split_by: SplitBy, segment: &Segment) -> String {
    let lines = format!("lines {}-{}", segment.first_line, segment.last_line);
    match split_by.record_column() {
        Some(column) => format!("the sweep {column} = {} ({lines})", segment.label),
        None => format!("the record ({lines})"),
    }
}

fn csv_error(path: &Path, e: csv::Error) -> Error {
    match (e.kind(), e.position()) {
        (
            csv::ErrorKind::UnequalLengths {
                expected_len, len, ..
            },
            Some(p),
        ) => Error::file_at(
            path,
            p.line() as usize,
            None,
            format!("{len} fields where the header has {expected_len}"),
        ),
        (_, Some(p)) => Error::file_at(path, p.line() as usize, None, e.to_string()),
        _ => Error::file(path, e.to_string()),
    }
}

/// Read a field record (MODEL.md §9): a CSV with the header [`REQUIRED_COLUMNS`], perhaps the
/// pilot column and one split column (`sweep` or `drive_level_pct`: consecutive rows with one
/// value are one sweep); `#` lines are comments, other columns are ignored. Every sweep must
/// have uniform, increasing times; errors name the file, the line and the column. A record
/// that would not fit in memory is refused before it is read.
pub fn read_record(path: &Path, pilot: &PilotColumn) -> Result<Record> {
    ensure_record_fits(path)?;
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    parse_record(&bytes, path, pilot)
}

/// Parse a field record held in memory (the format of [`read_record`]); `origin` names it in
/// errors and in the record.
pub fn parse_record(bytes: &[u8], origin: &Path, pilot: &PilotColumn) -> Result<Record> {
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .comment(Some(b'#'))
        .from_reader(bytes);
    let header = reader.headers().map_err(|e| csv_error(origin, e))?.clone();
    if header.iter().all(str::is_empty) {
        return Err(Error::file(
            origin,
            format!("the file is empty: expected a header {}", header_form()),
        ));
    }
    let header_line = header_line(bytes);
    let cols = columns(origin, &header, header_line, pilot)?;
    let mut splitter = Splitter {
        split_by: cols.split_by,
        with_pilot: cols.pilot.is_some(),
        done: Vec::new(),
        current: None,
    };
    for row in reader.records() {
        let row = row.map_err(|e| csv_error(origin, e))?;
        splitter.push(origin, cols.row(origin, &row)?, cols.time + 1)?;
    }
    Ok(Record {
        path: origin.to_path_buf(),
        split_by: cols.split_by,
        segments: splitter.finish(origin, header_line)?,
        pilot_column: cols.pilot.map(|(_, name)| name),
        ignored_columns: cols.ignored,
    })
}

/// One data row of a record.
struct Row {
    line: usize,
    time_s: f64,
    reaction_mass_accel_m_s2: f64,
    base_plate_accel_m_s2: f64,
    pilot: Option<f64>,
    label: f64,
}

impl Columns {
    /// The numbers of a data row.
    fn row(&self, path: &Path, row: &csv::StringRecord) -> Result<Row> {
        let line = row.position().map_or(0, |p| p.line() as usize);
        let channel = |column| number(path, row, column, line, MAX_CHANNEL_MAGNITUDE);
        let pilot = match &self.pilot {
            Some((k, name)) => Some(channel((*k, name))?),
            None => None,
        };
        let label = match (self.split, self.split_by.record_column()) {
            (Some(k), Some(name)) => number(path, row, (k, name), line, f64::MAX)?,
            _ => 1.0,
        };
        Ok(Row {
            line,
            time_s: number(path, row, (self.time, TIME_COLUMN), line, MAX_TIME_S)?,
            reaction_mass_accel_m_s2: channel((self.reaction_mass, REACTION_MASS_COLUMN))?,
            base_plate_accel_m_s2: channel((self.base_plate, BASE_PLATE_COLUMN))?,
            pilot,
            label,
        })
    }
}

/// Rows into sweeps: consecutive rows with one split value are one sweep.
struct Splitter {
    split_by: SplitBy,
    with_pilot: bool,
    done: Vec<Segment>,
    current: Option<SegmentBuilder>,
}

impl Splitter {
    /// Add a row; `time_column` (1-based) is named in time errors.
    fn push(&mut self, path: &Path, row: Row, time_column: usize) -> Result<()> {
        let mut builder = match self.current.take() {
            Some(mut b) if b.segment.label == row.label => {
                b.check_time(path, row.time_s, row.line, time_column)?;
                b
            }
            previous => {
                if let Some(b) = previous {
                    self.done.push(b.finish(path, self.split_by)?);
                }
                check_new_label(path, &self.done, self.split_by, row.label, row.line)?;
                SegmentBuilder::new(row.label, row.line, row.time_s, self.with_pilot)
            }
        };
        builder.push(
            row.line,
            row.reaction_mass_accel_m_s2,
            row.base_plate_accel_m_s2,
            row.pilot,
        );
        self.current = Some(builder);
        Ok(())
    }

    /// The sweeps; an error when there were no rows after the header at `header_line`.
    fn finish(mut self, path: &Path, header_line: usize) -> Result<Vec<Segment>> {
        match self.current.take() {
            Some(b) => {
                self.done.push(b.finish(path, self.split_by)?);
                Ok(self.done)
            }
            None => Err(Error::file_at(
                path,
                header_line,
                None,
                "no data rows after the header",
            )),
        }
    }
}

/// The 1-based line of the header: the first line that is neither blank nor a `#` comment
/// (the CSV reader reports line 1 for a header that follows comments).
fn header_line(bytes: &[u8]) -> usize {
    bytes
        .split(|&b| b == b'\n')
        .position(|line| !line.iter().all(u8::is_ascii_whitespace) && line.first() != Some(&b'#'))
        .map_or(1, |k| k + 1)
}

/// A split value may start only one segment.
fn check_new_label(
    path: &Path,
    done: &[Segment],
    split_by: SplitBy,
    label: f64,
    line: usize,
) -> Result<()> {
    match done.iter().find(|s| s.label == label) {
        Some(earlier) => Err(Error::file_at(
            path,
            line,
            None,
            format!(
                "{} = {label} starts a second sweep; {} already had this value",
                split_by.record_column().unwrap_or_default(),
                describe(split_by, earlier)
            ),
        )),
        None => Ok(()),
    }
}

/// What the analysis of a record needs besides the record (MODEL.md §9).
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
    /// Water level and resonance pick, as for the model (§8).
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

/// The normalised cross-correlation of the ground force with the pilot.
#[derive(Debug, Clone, PartialEq)]
pub struct PilotCorrelation {
    /// The coefficient of largest magnitude (signed), in [-1, 1].
    pub peak: f64,
    /// Its lag in s: positive when the ground force lags the pilot.
    pub lag_s: f64,
    /// Lags within ±[`CORRELATION_WINDOW_S`], in s.
    pub window_lag_s: Vec<f64>,
    /// The coefficients at those lags.
    pub window_coefficient: Vec<f64>,
}

/// Everything §9 derives from one sweep of a record.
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
    /// The resonance pick of §8.
    pub resonance: Resonance,
    /// Correlation of F_ws with the pilot, when the record has one.
    pub pilot_correlation: Option<PilotCorrelation>,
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

/// Analyse every sweep of `record` (MODEL.md §9), in parallel.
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
    match pilot_correlation(weighted_sum_force_n, pilot, segment.sample_rate_hz) {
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

/// F_ws = −(M_rm a_rm + M_bp a_bp), the force on the ground (§9).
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

/// The values minus their mean (DC removed).
fn without_mean(values: &[f64]) -> Vec<f64> {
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
/// zero (§9).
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
    let mut planner = RealFftPlanner::<f64>::new();
    let fft = planner.plan_fft_inverse(n);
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
/// `pilot` (both with their means removed), over every lag; `None` when either is constant.
pub fn pilot_correlation(
    signal: &[f64],
    pilot: &[f64],
    sample_rate_hz: f64,
) -> Option<PilotCorrelation> {
    let len = signal.len().min(pilot.len());
    let s = without_mean(&signal[..len]);
    let p = without_mean(&pilot[..len]);
    let energy =
        (s.iter().map(|v| v * v).sum::<f64>() * p.iter().map(|v| v * v).sum::<f64>()).sqrt();
    if !(energy.is_finite() && energy > 0.0) {
        return None;
    }
    let m = (2 * len).next_power_of_two();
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
    let half = ((CORRELATION_WINDOW_S * sample_rate_hz).round() as i64).min(longest);
    Some(PilotCorrelation {
        peak: coefficient(peak_lag),
        lag_s: peak_lag as f64 / sample_rate_hz,
        window_lag_s: (-half..=half).map(|k| k as f64 / sample_rate_hz).collect(),
        window_coefficient: (-half..=half).map(coefficient).collect(),
    })
}

/// What a synthetic record states about its origin.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SyntheticRecordSpec<'a> {
    /// The scenario that made it.
    pub scenario_name: &'a str,
    /// The dynamic model, as the command line names it.
    pub model_name: &'a str,
    /// How it was made (e.g. the command line), for the header comment.
    pub origin: &'a str,
    /// The sweep of the runs.
    pub sweep: &'a Sweep,
    /// Base-plate mass in kg.
    pub plate_mass_kg: f64,
    /// Reaction mass in kg.
    pub reaction_mass_kg: f64,
    /// Keep every this-many-th sample, after an anti-alias low-pass (1: every sample).
    pub decimation: usize,
}

/// One drive level of a synthetic record.
#[derive(Debug, Clone, PartialEq)]
pub struct SyntheticSweep {
    /// Drive level in %.
    pub level_pct: f64,
    /// a_rm = −F_drive / M_rm in m/s².
    pub reaction_mass_accel_m_s2: Vec<f64>,
    /// a_bp in m/s².
    pub base_plate_accel_m_s2: Vec<f64>,
    /// The normalised sweep s(t) = F_drive / (L F_max).
    pub pilot: Vec<f64>,
}

/// A model run as a field record (MODEL.md §9), ready to write.
#[derive(Debug, Clone, PartialEq)]
pub struct SyntheticRecord {
    /// Header comment lines (without the `#`).
    pub comments: Vec<String>,
    /// Sample rate of the record in Hz.
    pub sample_rate_hz: f64,
    /// The levels, written in sequence.
    pub sweeps: Vec<SyntheticSweep>,
}

/// A decimation must keep at least [`MIN_SAMPLES_PER_END_PERIOD`] samples per period of the
/// sweep's end frequency, so that the record can be analysed.
pub fn check_decimation(sweep: &Sweep, decimation: usize) -> Result<()> {
    let highest =
        (sweep.sample_rate_hz() / (MIN_SAMPLES_PER_END_PERIOD * sweep.end_hz())).floor() as usize;
    if (1..=highest.max(1)).contains(&decimation) {
        return Ok(());
    }
    Err(Error::invalid(
        "record decimation",
        decimation,
        &format!(
            "an integer in [1, {}] (the record must keep {MIN_SAMPLES_PER_END_PERIOD} samples \
             per period of the {} Hz sweep end)",
            highest.max(1),
            sweep.end_hz()
        ),
    ))
}

/// The synthetic record of `runs` on one sweep: a_rm = −F_drive / M_rm, the plate acceleration,
/// the pilot, each level's time from 0, decimated by `spec.decimation` after a low-pass.
pub fn synthetic_record(runs: &[LevelRun], spec: &SyntheticRecordSpec) -> Result<SyntheticRecord> {
    require_positive("reaction_mass_kg", spec.reaction_mass_kg)?;
    require_positive("plate_mass_kg", spec.plate_mass_kg)?;
    let sweep = spec.sweep;
    check_decimation(sweep, spec.decimation)?;
    if runs.is_empty() {
        return Err(Error::invalid("runs", 0, "at least one drive-level run"));
    }
    let mut sweeps: Vec<SyntheticSweep> = Vec::with_capacity(runs.len());
    for run in runs {
        if run.is_empty()
            || run.sample_rate_hz != sweep.sample_rate_hz()
            || !(run.drive_amplitude_n.is_finite() && run.drive_amplitude_n > 0.0)
        {
            return Err(Error::invalid(
                "run",
                format!(
                    "{} % ({} samples at {} Hz, drive {} N)",
                    run.level_pct,
                    run.len(),
                    run.sample_rate_hz,
                    run.drive_amplitude_n
                ),
                &format!("a driven run at the sweep's {} Hz", sweep.sample_rate_hz()),
            ));
        }
        if sweeps.iter().any(|s| s.level_pct == run.level_pct) {
            return Err(Error::invalid(
                "drive level",
                run.level_pct,
                "each level once in a record",
            ));
        }
        let fs = run.sample_rate_hz;
        let drive_force_n = &run.drive_force_n;
        let a_rm: Vec<f64> = drive_force_n
            .iter()
            .map(|f| -f / spec.reaction_mass_kg)
            .collect();
        let pilot: Vec<f64> = drive_force_n
            .iter()
            .map(|f| f / run.drive_amplitude_n)
            .collect();
        let dynamic_m: Vec<f64> = run
            .displacement_m
            .iter()
            .map(|x| x - run.static_displacement_m)
            .collect();
        sweeps.push(SyntheticSweep {
            level_pct: run.level_pct,
            reaction_mass_accel_m_s2: recorded(&a_rm, fs, spec.decimation, 0),
            base_plate_accel_m_s2: recorded(&dynamic_m, fs, spec.decimation, 2),
            pilot: recorded(&pilot, fs, spec.decimation, 0),
        });
    }
    let sample_rate_hz = sweep.sample_rate_hz() / spec.decimation as f64;
    Ok(SyntheticRecord {
        comments: synthetic_comments(spec, runs.len() > 1, sample_rate_hz),
        sample_rate_hz,
        sweeps,
    })
}

fn synthetic_comments(spec: &SyntheticRecordSpec, split: bool, sample_rate_hz: f64) -> Vec<String> {
    let s = spec.sweep;
    let sampling = if spec.decimation > 1 {
        format!(
            "{sample_rate_hz} Hz (every {}th sample of the model's {} Hz)",
            spec.decimation,
            s.sample_rate_hz()
        )
    } else {
        format!("{sample_rate_hz} Hz")
    };
    let pass_hz = ANTI_ALIAS_PASS_FRACTION * 0.5 * sample_rate_hz;
    let mut comments = vec![
        "vibrocontact field record (MODEL.md section 9). SYNTHETIC: computed by a model run, not measured.".to_string(),
        format!("scenario: {} ({} model)", spec.scenario_name, spec.model_name),
        format!("made by: {}", spec.origin),
        format!(
            "masses: reaction_mass_kg = {}, plate_mass_kg = {}",
            spec.reaction_mass_kg, spec.plate_mass_kg
        ),
        format!(
            "sweep: {} to {} Hz over {} s, {} s cosine tapers, {} s quiet tail; sampled at {sampling}",
            s.start_hz(),
            s.end_hz(),
            s.duration_s(),
            s.taper_s(),
            s.tail_s()
        ),
        format!(
            "columns: {TIME_COLUMN} from each sweep's start; {REACTION_MASS_COLUMN} = -F_drive / M_rm; \
             {BASE_PLATE_COLUMN} = d2/dt2 of the model's plate displacement (down positive); \
             {DEFAULT_PILOT_COLUMN} = the normalised sweep s(t)"
        ),
        format!(
            "every channel is low-passed as by a recorder's anti-alias filter: flat to {pass_hz} Hz, \
             zero at {} Hz",
            0.5 * sample_rate_hz
        ),
    ];
    if split {
        comments.push(format!(
            "{LEVEL_COLUMN} splits the drive levels, written in sequence"
        ));
    }
    comments
}

/// Share of the record's Nyquist frequency passed unchanged by the anti-alias filter.
const ANTI_ALIAS_PASS_FRACTION: f64 = 0.8;

/// A channel as an anti-aliased recorder keeps it: `signal` (sampled at `sample_rate_hz`)
/// differentiated `derivative_order` times in time, low-passed with zero phase (1 up to
/// [`ANTI_ALIAS_PASS_FRACTION`] of the record's Nyquist frequency, a raised cosine to 0 at it),
/// and every `factor`-th sample kept. The plate acceleration is recorded as the second
/// derivative of the model's displacement: point samples of the RK4 acceleration alias the
/// kinks of the contact springs into the band (measured in docs/field-records.md).
fn recorded(signal: &[f64], sample_rate_hz: f64, factor: usize, derivative_order: i32) -> Vec<f64> {
    let n = (2 * signal.len()).next_power_of_two();
    let df_hz = sample_rate_hz / n as f64;
    let nyquist_hz = 0.5 * sample_rate_hz / factor as f64;
    let corners_hz = [ANTI_ALIAS_PASS_FRACTION * nyquist_hz, nyquist_hz];
    let filtered: Vec<Complex64> = spectrum(signal, n)
        .iter()
        .enumerate()
        .map(|(k, a)| {
            let f_hz = k as f64 * df_hz;
            let gain = 1.0 - low_cut_weight(f_hz, corners_hz);
            a * Complex64::new(0.0, 2.0 * PI * f_hz).powi(derivative_order) * gain
        })
        .collect();
    let smooth = inverse_spectrum(&filtered, n);
    smooth[..signal.len()]
        .iter()
        .step_by(factor)
        .copied()
        .collect()
}

impl SyntheticRecord {
    /// Write the record as CSV: the comment lines, the header, then every level in sequence
    /// (with a `drive_level_pct` column when there are several); 9 significant digits.
    pub fn write_csv(&self, w: &mut dyn Write) -> std::io::Result<()> {
        for c in &self.comments {
            writeln!(w, "# {c}")?;
        }
        let split = self.sweeps.len() > 1;
        let mut header = REQUIRED_COLUMNS.join(",");
        header.push(',');
        header.push_str(DEFAULT_PILOT_COLUMN);
        if split {
            header.push(',');
            header.push_str(LEVEL_COLUMN);
        }
        writeln!(w, "{header}")?;
        for s in &self.sweeps {
            for k in 0..s.base_plate_accel_m_s2.len() {
                write!(
                    w,
                    "{},{:.8e},{:.8e},{:.8e}",
                    k as f64 / self.sample_rate_hz,
                    s.reaction_mass_accel_m_s2[k],
                    s.base_plate_accel_m_s2[k],
                    s.pilot[k]
                )?;
                if split {
                    write!(w, ",{}", s.level_pct)?;
                }
                writeln!(w)?;
            }
        }
        Ok(())
    }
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
        let own = pilot_correlation(&chirp, &chirp, fs).unwrap();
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
        let found = pilot_correlation(&inverted, &chirp, fs).unwrap();
        assert!(
            (found.lag_s - delay as f64 / fs).abs() < 1e-12,
            "{}",
            found.lag_s
        );
        assert!(found.peak < -0.95, "{}", found.peak);
        assert!(pilot_correlation(&chirp, &vec![2.0; 3000], fs).is_none());
    }

    #[test]
    fn a_recorded_channel_keeps_the_band_and_removes_what_would_alias() {
        let fs = 2000.0;
        let taper = |t: f64| (PI * t / 4.0).sin().powi(2);
        let w = 2.0 * PI * 60.0;
        let wanted = |t: f64| taper(t) * (w * t).sin();
        let signal = sampled(8001, fs, |t| {
            wanted(t) + 0.5 * taper(t) * (2.0 * PI * 700.0 * t).sin()
        });
        let out = recorded(&signal, fs, 4, 0);
        assert_eq!(out.len(), 2001);
        let error = out
            .iter()
            .enumerate()
            .map(|(k, v)| (v - wanted(4.0 * k as f64 / fs)).abs())
            .fold(0.0, f64::max);
        assert!(error < 1e-3, "largest error {error}");
        // d/dt of taper · sin(wt), the taper's own slope included.
        let slope =
            |t: f64| PI / 4.0 * (PI * t / 2.0).sin() * (w * t).sin() + taper(t) * w * (w * t).cos();
        let derivative = recorded(&signal, fs, 4, 1);
        let error = derivative
            .iter()
            .enumerate()
            .map(|(k, v)| (v - slope(4.0 * k as f64 / fs)).abs())
            .fold(0.0, f64::max);
        assert!(error < 1e-3 * w, "largest error {error}");
    }

    #[test]
    fn the_memory_estimate_scales_with_the_file() {
        let per_row = record_memory_estimate_bytes(60_000, 6_000, 100);
        assert_eq!(per_row, 1001 * MEMORY_PER_ROW_BYTES);
        assert!(record_memory_estimate_bytes(1 << 40, 6_000, 100) > 1 << 40);
    }
}
