//! Reading a field record: the header's columns, the numbers of each row, and the split of the
//! rows into uniform sweeps (docs/model.md#field-records).

use std::io::Read;
use std::path::Path;

use super::format::{
    BASE_PLATE_COLUMN, GEOPHONE_COLUMN, LEVEL_COLUMN, MAX_CHANNEL_MAGNITUDE, MAX_TIME_S,
    PilotColumn, REACTION_MASS_COLUMN, REQUIRED_COLUMNS, Record, SWEEP_COLUMN, Segment, SplitBy,
    TIME_COLUMN, TIME_STEP_TOLERANCE, describe,
};
use crate::csv_cells::{csv_error, header_line, parse_number_cell_within, reader_builder};
use crate::error::{Error, Result, number_text};
use crate::resources::ensure_fits;

/// Memory per record row while reading and analysing: three stored channels (24 B), three
/// derived series (24 B), and FFT buffers padded up to twice (transfer) and four times
/// (correlation) the segment length (about 270 B).
pub(super) const MEMORY_PER_ROW_BYTES: u64 = 320;
/// Bytes read from the start of a file to estimate its row count.
const ROW_SAMPLE_BYTES: u64 = 64 * 1024;

/// Column positions of a record's header.
struct Columns {
    time: usize,
    reaction_mass: usize,
    base_plate: usize,
    pilot: Option<(usize, String)>,
    geophone: Option<usize>,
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
        "{} [,pilot column] [,{GEOPHONE_COLUMN}] [,{SWEEP_COLUMN} or {LEVEL_COLUMN}]",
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
    let geophone = names.iter().position(|&n| n == GEOPHONE_COLUMN);
    let used = [
        Some(time),
        Some(reaction_mass),
        Some(base_plate),
        split,
        pilot.as_ref().map(|p| p.0),
        geophone,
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
        geophone,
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
    if REQUIRED_COLUMNS.contains(&name)
        || [SWEEP_COLUMN, LEVEL_COLUMN, GEOPHONE_COLUMN].contains(&name)
    {
        return Err(Error::invalid(
            "pilot column",
            name,
            "a column other than the record's time, acceleration, geophone and split columns",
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

/// The number in column `k` (0-based) of a row at `line`, finite and of magnitude at most
/// `largest`.
fn number(
    path: &Path,
    row: &csv::StringRecord,
    (k, name): (usize, &str),
    line: usize,
    largest: f64,
) -> Result<f64> {
    let text = row.get(k).unwrap_or_default();
    parse_number_cell_within(text, path, line, k + 1, name, largest)
}

/// A segment being read.
struct SegmentBuilder {
    segment: Segment,
    first_time_s: f64,
    last_time_s: f64,
    first_step_s: Option<f64>,
}

impl SegmentBuilder {
    fn new(label: f64, line: usize, time_s: f64, [with_pilot, with_geophone]: [bool; 2]) -> Self {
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
                geophone_m_per_s: with_geophone.then(Vec::new),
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

    fn push(&mut self, row: &Row) {
        let s = &mut self.segment;
        s.last_line = row.line;
        s.reaction_mass_accel_m_s2
            .push(row.reaction_mass_accel_m_s2);
        s.base_plate_accel_m_s2.push(row.base_plate_accel_m_s2);
        for (value, values) in [
            (row.pilot, s.pilot.as_mut()),
            (row.geophone_m_per_s, s.geophone_m_per_s.as_mut()),
        ] {
            if let (Some(v), Some(values)) = (value, values) {
                values.push(v);
            }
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

/// Read a field record (docs/model.md#field-records): a CSV with the header [`REQUIRED_COLUMNS`], perhaps the
/// pilot column, a [`GEOPHONE_COLUMN`] and one split column (`sweep` or `drive_level_pct`: consecutive rows with one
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
    let mut reader = reader_builder().from_reader(bytes);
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
        channels: [cols.pilot.is_some(), cols.geophone.is_some()],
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
    geophone_m_per_s: Option<f64>,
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
        let geophone_m_per_s = match self.geophone {
            Some(k) => Some(channel((k, GEOPHONE_COLUMN))?),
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
            geophone_m_per_s,
            label,
        })
    }
}

/// Rows into sweeps: consecutive rows with one split value are one sweep.
struct Splitter {
    split_by: SplitBy,
    /// Whether the rows hold a pilot and a geophone.
    channels: [bool; 2],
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
                SegmentBuilder::new(row.label, row.line, row.time_s, self.channels)
            }
        };
        builder.push(&row);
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_geophone_column_is_read_into_each_sweep_and_is_no_pilot() {
        let text = "time_s,reaction_mass_accel_m_s2,base_plate_accel_m_s2,pilot,geophone_m_per_s\n\
                    0,1,2,3,4e-6\n0.001,5,6,7,8e-6\n";
        let pilot = PilotColumn::IfPresent("pilot".into());
        let record = parse_record(text.as_bytes(), Path::new("g.csv"), &pilot).unwrap();
        assert!(record.ignored_columns.is_empty());
        assert_eq!(
            record.segments[0].geophone_m_per_s.as_deref(),
            Some(&[4e-6, 8e-6][..])
        );
        let no_geophone =
            "time_s,reaction_mass_accel_m_s2,base_plate_accel_m_s2\n0,1,2\n0.001,5,6\n";
        let record = parse_record(no_geophone.as_bytes(), Path::new("g.csv"), &pilot).unwrap();
        assert_eq!(record.segments[0].geophone_m_per_s, None);
        let as_pilot = PilotColumn::Required("geophone_m_per_s".into());
        let e = parse_record(text.as_bytes(), Path::new("g.csv"), &as_pilot)
            .unwrap_err()
            .to_string();
        assert!(e.contains("pilot column") && e.contains("geophone"), "{e}");
    }

    #[test]
    fn the_memory_estimate_scales_with_the_file() {
        let per_row = record_memory_estimate_bytes(60_000, 6_000, 100);
        assert_eq!(per_row, 1001 * MEMORY_PER_ROW_BYTES);
        assert!(record_memory_estimate_bytes(1 << 40, 6_000, 100) > 1 << 40);
    }
}
