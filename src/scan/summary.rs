//! The JSON summary of a scan's rows: what was scanned, how much of it is done, what failed,
//! and the range of every output column.

use serde::Serialize;

use super::expand::Expanded;
use super::rows::Row;
use super::shard::Shard;

/// The spread of one numeric output column over the rows that have it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ColumnStats {
    /// The column.
    pub column: String,
    /// Rows with a number in it.
    pub count: usize,
    /// Smallest value.
    pub min: f64,
    /// Median (the mean of the middle two for an even count).
    pub median: f64,
    /// Largest value.
    pub max: f64,
}

/// A scenario that could not be computed.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Failure {
    /// Index in the plan.
    pub scenario: usize,
    /// Its id.
    pub id: String,
    /// Why.
    pub error: String,
}

/// The summary of a shard's (or a merged scan's) rows.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// The plan.
    pub plan: String,
    /// The shard, `K/N`.
    pub shard: String,
    /// Scenarios in the whole plan.
    pub scenarios_in_plan: usize,
    /// Scenarios in this shard.
    pub scenarios_in_shard: usize,
    /// Rows written (this run and earlier ones).
    pub rows: usize,
    /// Rows found from an earlier run and kept.
    pub resumed: usize,
    /// Rows computed by this run.
    pub computed: usize,
    /// Wall time of this run, in s.
    pub elapsed_s: f64,
    /// Wall time per scenario computed, in s.
    pub per_scenario_s: Option<f64>,
    /// Every column of the rows.
    pub columns: Vec<String>,
    /// Scenarios that failed.
    pub failures: Vec<Failure>,
    /// The spread of every numeric output column.
    pub outputs: Vec<ColumnStats>,
}

/// What a run did, besides its rows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunCounts {
    /// The shard.
    pub shard: Shard,
    /// Rows kept from an earlier run.
    pub resumed: usize,
    /// Rows computed now.
    pub computed: usize,
    /// Wall time, in s.
    pub elapsed_s: f64,
}

/// The summary of `rows` of `expanded`.
pub fn summarise(expanded: &Expanded, rows: &[Row], counts: RunCounts) -> Summary {
    let header = expanded.header();
    let first_output = 2 + expanded.axis_names.len();
    let outputs = expanded
        .output_columns()
        .into_iter()
        .enumerate()
        .filter_map(|(k, column)| {
            let mut values: Vec<f64> = rows
                .iter()
                .filter_map(|r| r.cells.get(first_output + k)?.parse::<f64>().ok())
                .filter(|v| v.is_finite())
                .collect();
            column_stats(column, &mut values)
        })
        .collect();
    let failures = rows
        .iter()
        .filter_map(|r| {
            Some(Failure {
                scenario: r.index,
                id: r.cells.get(1)?.clone(),
                error: r.error()?.to_string(),
            })
        })
        .collect();
    Summary {
        plan: expanded.origin.clone(),
        shard: counts.shard.to_string(),
        scenarios_in_plan: expanded.scenarios.len(),
        scenarios_in_shard: counts.shard.range(expanded.scenarios.len()).len(),
        rows: rows.len(),
        resumed: counts.resumed,
        computed: counts.computed,
        elapsed_s: counts.elapsed_s,
        per_scenario_s: (counts.computed > 0).then(|| counts.elapsed_s / counts.computed as f64),
        columns: header,
        failures,
        outputs,
    }
}

/// Count, min, median and max of `values` (none when empty).
fn column_stats(column: String, values: &mut [f64]) -> Option<ColumnStats> {
    if values.is_empty() {
        return None;
    }
    values.sort_by(f64::total_cmp);
    let n = values.len();
    Some(ColumnStats {
        column,
        count: n,
        min: values[0],
        median: median_of_sorted(values),
        max: values[n - 1],
    })
}

/// The median of sorted, non-empty `values`.
pub fn median_of_sorted(values: &[f64]) -> f64 {
    let n = values.len();
    if n % 2 == 1 {
        values[n / 2]
    } else {
        0.5 * (values[n / 2 - 1] + values[n / 2])
    }
}
