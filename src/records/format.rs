//! The record format: its columns, the limits a record is checked against, and the record, its
//! sweeps and how they are told apart.

use std::path::PathBuf;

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
/// The optional column of a vertical geophone (at depth, or wherever it stands), in m/s.
pub const GEOPHONE_COLUMN: &str = "geophone_m_per_s";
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
    /// A SEG-Y record's field record number (trace header bytes 9-12); segments span traces.
    FieldRecord,
}

impl SplitBy {
    /// The name of the label column of the outputs: `level_pct` or `sweep`.
    pub fn label_column(self) -> &'static str {
        match self {
            SplitBy::DriveLevel => "level_pct",
            SplitBy::FieldRecord => "field_record",
            SplitBy::Sweep | SplitBy::Nothing => "sweep",
        }
    }

    /// The split column of the record, if any.
    pub fn record_column(self) -> Option<&'static str> {
        match self {
            SplitBy::Nothing => None,
            SplitBy::Sweep => Some(SWEEP_COLUMN),
            SplitBy::DriveLevel => Some(LEVEL_COLUMN),
            SplitBy::FieldRecord => Some("field_record"),
        }
    }
}

/// One sweep of a record: uniform samples between two file lines (of a CSV record) or two
/// traces (1-based, of a SEG-Y record).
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
    /// A vertical geophone's velocity in m/s, when the record has one.
    pub geophone_m_per_s: Option<Vec<f64>>,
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

/// A field record read from CSV or SEG-Y.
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

/// "drive_level_pct = 50 (lines 8-6508)", "the record (lines 3-26003)" or "the field record 3
/// (traces 4-6)".
pub(super) fn describe(split_by: SplitBy, segment: &Segment) -> String {
    let lines = format!("lines {}-{}", segment.first_line, segment.last_line);
    if split_by == SplitBy::FieldRecord {
        return format!(
            "the field record {} (traces {}-{})",
            segment.label, segment.first_line, segment.last_line
        );
    }
    match split_by.record_column() {
        Some(column) => format!("the sweep {column} = {} ({lines})", segment.label),
        None => format!("the record ({lines})"),
    }
}
