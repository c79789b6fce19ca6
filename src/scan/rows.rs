//! The rows of a scan as CSV: one row per scenario, appended whole and flushed as each
//! scenario finishes, so that a run killed at any moment leaves complete rows and at most one
//! unterminated last line, which a rerun drops before it resumes.

use std::collections::BTreeMap;
use std::fs::{File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use super::expand::{Expanded, PlannedScenario};
use super::outputs::Cell;
use crate::atomic_file::{Overwrite, write_atomically};
use crate::error::{Error, Result};

/// One row: a scenario and its outputs, or why it could not be computed.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// The scenario's index in the plan.
    pub index: usize,
    /// Every cell of the row, as written (index, id, axes, outputs, error).
    pub cells: Vec<String>,
}

impl Row {
    /// The row of `planned` with its output cells, or the error that stopped it (its output
    /// cells then empty, never a made-up number).
    pub fn of(
        planned: &PlannedScenario,
        outputs: std::result::Result<Vec<Cell>, String>,
        columns: usize,
    ) -> Self {
        let mut cells = vec![planned.index.to_string(), planned.id.clone()];
        cells.extend(planned.axis_cells.iter().cloned());
        match outputs {
            Ok(values) => {
                cells.extend(values.iter().map(ToString::to_string));
                cells.push(String::new());
            }
            Err(message) => {
                cells.extend(std::iter::repeat_n(String::new(), columns));
                cells.push(message.replace(['\n', '\r'], " "));
            }
        }
        Row {
            index: planned.index,
            cells,
        }
    }

    /// The error cell, when the scenario failed.
    pub fn error(&self) -> Option<&str> {
        self.cells
            .last()
            .map(String::as_str)
            .filter(|e| !e.is_empty())
    }
}

/// One CSV line of `cells`, ending in a newline.
fn csv_line(cells: &[String]) -> Vec<u8> {
    let mut writer = csv::WriterBuilder::new().from_writer(Vec::new());
    // Writing into memory cannot fail; a failure would leave the line empty and be refused
    // when read back.
    let _ = writer.write_record(cells);
    writer.into_inner().unwrap_or_default()
}

/// The rows read back from a file, with what was dropped.
#[derive(Debug, Clone, PartialEq)]
pub struct ReadRows {
    /// The complete rows, in file order.
    pub rows: Vec<Row>,
    /// Bytes of an unterminated last line (a row cut by a kill), 0 if none.
    pub partial_bytes: usize,
}

/// Read the rows of `path`, checking its header is `header` and every row belongs to
/// `expanded` (its id at its index); an unterminated last line is not a row.
pub fn read_rows(path: &Path, expanded: &Expanded) -> Result<ReadRows> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    let complete = bytes.iter().rposition(|&b| b == b'\n').map_or(0, |k| k + 1);
    let partial_bytes = bytes.len() - complete;
    if complete == 0 {
        return Err(Error::file(
            path,
            "no complete header line: not the rows of a scan (use --force to replace it)",
        ));
    }
    let header = expanded.header();
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .from_reader(&bytes[..complete]);
    let mut rows = Vec::new();
    for (k, record) in reader.records().enumerate() {
        let line = k + 1;
        let record = record.map_err(|e| Error::file_at(path, line, None, e.to_string()))?;
        let cells: Vec<String> = record.iter().map(str::to_string).collect();
        if k == 0 {
            if cells != header {
                return Err(Error::file_at(
                    path,
                    1,
                    None,
                    format!(
                        "its columns are not this plan's ({} columns here, {} in {}): rows of another plan or outputs",
                        cells.len(),
                        header.len(),
                        expanded.origin
                    ),
                ));
            }
            continue;
        }
        rows.push(check_row(path, line, cells, expanded, header.len())?);
    }
    Ok(ReadRows {
        rows,
        partial_bytes,
    })
}

/// A row of the file checked against the plan: as many cells as columns, an id of the plan
/// at its index.
fn check_row(
    path: &Path,
    line: usize,
    cells: Vec<String>,
    expanded: &Expanded,
    columns: usize,
) -> Result<Row> {
    if cells.len() != columns {
        return Err(Error::file_at(
            path,
            line,
            None,
            format!("{} cells, expected {columns}", cells.len()),
        ));
    }
    let index = cells[0].parse::<usize>().ok();
    let planned = index.and_then(|i| expanded.scenarios.get(i));
    match planned {
        Some(p) if p.id == cells[1] => Ok(Row {
            index: p.index,
            cells,
        }),
        _ => Err(Error::file_at(
            path,
            line,
            None,
            format!(
                "scenario {} with id {} is not a scenario of {} (rows of another plan or base scenario)",
                cells[0], cells[1], expanded.origin
            ),
        )),
    }
}

/// A row file being appended to by the scan's workers.
#[derive(Debug)]
pub struct RowFile {
    path: PathBuf,
    file: Mutex<File>,
}

impl RowFile {
    /// Open `path` to add rows of `expanded`: a new file gets the header (written
    /// atomically); an existing one is checked, its cut last line dropped, and its rows
    /// returned so the scan skips them. `restart` replaces an existing file instead.
    pub fn open(path: &Path, expanded: &Expanded, restart: bool) -> Result<(Self, ReadRows)> {
        let resume =
            !restart && path.exists() && std::fs::metadata(path).is_ok_and(|m| m.len() > 0);
        let fresh = ReadRows {
            rows: Vec::new(),
            partial_bytes: 0,
        };
        let read = if resume {
            read_rows(path, expanded)?
        } else {
            let overwrite = if restart {
                Overwrite::Allow
            } else {
                Overwrite::Refuse
            };
            write_header(path, expanded, overwrite)?;
            fresh
        };
        let file = OpenOptions::new()
            .append(true)
            .open(path)
            .map_err(|e| Error::io(path, e))?;
        if read.partial_bytes > 0 {
            let len = file.metadata().map_err(|e| Error::io(path, e))?.len();
            file.set_len(len.saturating_sub(read.partial_bytes as u64))
                .map_err(|e| Error::io(path, e))?;
        }
        Ok((
            RowFile {
                path: path.to_path_buf(),
                file: Mutex::new(file),
            },
            read,
        ))
    }

    /// Append one row as a single write of a whole line, then flush.
    pub fn append(&self, row: &Row) -> Result<()> {
        let line = csv_line(&row.cells);
        let mut file = self
            .file
            .lock()
            .map_err(|_| Error::file(&self.path, "a writer panicked while appending a row"))?;
        file.write_all(&line)
            .and_then(|()| file.flush())
            .map_err(|e| Error::io(&self.path, e))
    }
}

fn write_header(path: &Path, expanded: &Expanded, overwrite: Overwrite) -> Result<()> {
    let header = csv_line(&expanded.header());
    write_atomically(path, overwrite, |w| w.write_all(&header))
}

/// Write `rows` (sorted by scenario index) with the header to `path`, atomically.
pub fn write_sorted(
    path: &Path,
    expanded: &Expanded,
    rows: &mut [Row],
    overwrite: Overwrite,
) -> Result<()> {
    rows.sort_by_key(|r| r.index);
    let header = csv_line(&expanded.header());
    write_atomically(path, overwrite, |w| {
        w.write_all(&header)?;
        for row in rows.iter() {
            w.write_all(&csv_line(&row.cells))?;
        }
        Ok(())
    })
}

/// What merging shard files found.
#[derive(Debug, Clone, PartialEq)]
pub struct Merged {
    /// One row per scenario found, in plan order.
    pub rows: Vec<Row>,
    /// Indices of the plan's scenarios no file holds.
    pub missing: Vec<usize>,
    /// Rows found in more than one file (identical, so kept once).
    pub duplicates: usize,
}

/// Join the rows of `parts`, checking each belongs to `expanded`; a scenario in two files
/// with different rows is refused, naming both files.
pub fn merge(parts: &[PathBuf], expanded: &Expanded) -> Result<Merged> {
    let mut found: BTreeMap<usize, (Row, &Path)> = BTreeMap::new();
    let mut duplicates = 0;
    for path in parts {
        for row in read_rows(path, expanded)?.rows {
            match found.get(&row.index) {
                Some((earlier, from)) if earlier.cells != row.cells => {
                    return Err(Error::file(
                        path,
                        format!(
                            "scenario {} (id {}) is also in {} with other values: two runs of one scenario disagree",
                            row.index,
                            row.cells[1],
                            from.display()
                        ),
                    ));
                }
                Some(_) => duplicates += 1,
                None => {
                    found.insert(row.index, (row, path.as_path()));
                }
            }
        }
    }
    let missing = (0..expanded.scenarios.len())
        .filter(|k| !found.contains_key(k))
        .collect();
    Ok(Merged {
        rows: found.into_values().map(|(row, _)| row).collect(),
        missing,
        duplicates,
    })
}
