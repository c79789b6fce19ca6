//! Scans (docs/scans.md): a plan of registry parameters to vary, expanded into scenarios with
//! stable ids, run shard by shard on any number of hosts, one CSV row per scenario, resumable
//! after a kill, and merged with a check that every scenario is there.
//!
//! Layered, each file using only those above it in this list: [`plan`] (the RON plan),
//! `axis` (an axis's values, checked by the registry), `outputs` (what a scenario's row holds,
//! computed through the pipeline), `expand` (the scenarios and their ids), [`shard`], `rows`
//! (the row file: append, resume, merge), `run` (the scenarios on every core), `summary` (the
//! JSON summary), and this module, which runs one shard of a plan into its row file.

mod axis;
mod expand;
mod outputs;
pub mod plan;
mod rows;
mod run;
pub mod shard;
mod summary;

use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use crate::atomic_file::Overwrite;
use crate::error::Result;
use crate::monitor::Monitor;
use crate::presets;

pub use axis::AxisValue;
pub use expand::{
    ERROR_COLUMN, Expanded, ID_COLUMN, INDEX_COLUMN, MAX_SCENARIOS, PlannedScenario, describe,
    expand, scenario_id,
};
pub use outputs::{Cell, output_columns};
pub use plan::{Axis, Combine, Outputs, PlanFile, ScanPlan};
pub use rows::{Merged, ReadRows, Row, RowFile, merge, read_rows, write_sorted};
pub use run::{compute_rows, run_scenarios};
pub use shard::Shard;
pub use summary::{ColumnStats, Failure, RunCounts, Summary, median_of_sorted, summarise};

impl PlanFile {
    /// The plan expanded on its base scenario (a preset name or a file beside the plan).
    pub fn expand(&self) -> Result<Expanded> {
        let base = presets::load(&self.base_reference())?;
        expand(&self.plan, &base, &self.path.display().to_string())
    }
}

impl Expanded {
    /// The index of column `name` in a row.
    pub fn column(&self, name: &str) -> Option<usize> {
        self.header().iter().position(|c| c == name)
    }
}

impl Row {
    /// The number in cell `column`, if there is one.
    pub fn number(&self, column: usize) -> Option<f64> {
        self.cells.get(column)?.parse().ok()
    }
}

/// Run shard `shard` of `expanded` into the row file `path`: rows already there are kept and
/// skipped, except rows that hold an error (`restart` replaces the file instead), the others
/// computed and appended as each
/// finishes; `on_row` is told of each (for a progress bar). When the shard is complete the file
/// is rewritten in plan order. Returns the summary of the file's rows.
pub fn run_shard(
    expanded: &Expanded,
    shard: Shard,
    path: &Path,
    restart: bool,
    monitor: &Monitor,
    on_row: &(dyn Fn(&Row, usize, usize) + Sync),
) -> Result<Summary> {
    let started = Instant::now();
    let range = shard.range(expanded.scenarios.len());
    let (file, existing) = RowFile::open(path, expanded, restart)?;
    let mut rows: Vec<Row> = Vec::with_capacity(range.len());
    let mut have = vec![false; range.len()];
    // A row that holds an error is computed again (its cause may be gone: a file since
    // written, a node's disk back); the final rewrite keeps only the new row.
    for row in existing.rows.into_iter().filter(|r| r.error().is_none()) {
        let seen = range.contains(&row.index) && have[row.index - range.start];
        if !range.contains(&row.index) || seen {
            return Err(crate::error::Error::file(
                path,
                format!(
                    "holds scenario {} twice or outside shard {shard} ({} to {}): not this shard's rows",
                    row.index,
                    range.start,
                    range.end.saturating_sub(1)
                ),
            ));
        }
        have[row.index - range.start] = true;
        rows.push(row);
    }
    let resumed = rows.len();
    let pending: Vec<usize> = range.clone().filter(|k| !have[k - range.start]).collect();
    let done = AtomicUsize::new(resumed);
    let fresh = std::sync::Mutex::new(Vec::with_capacity(pending.len()));
    run_scenarios(expanded, &pending, monitor, &|row| {
        file.append(&row)?;
        on_row(&row, done.fetch_add(1, Ordering::Relaxed) + 1, range.len());
        fresh
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
            .push(row);
        Ok(())
    })?;
    drop(file);
    let fresh = fresh
        .into_inner()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    let computed = fresh.len();
    rows.extend(fresh);
    write_sorted(path, expanded, &mut rows, Overwrite::Allow)?;
    Ok(summarise(
        expanded,
        &rows,
        RunCounts {
            shard,
            resumed,
            computed,
            elapsed_s: started.elapsed().as_secs_f64(),
        },
    ))
}
