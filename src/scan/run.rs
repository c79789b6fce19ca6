//! Running scenarios of a plan on every core: scenarios that share a contact curve go to one
//! worker with one [`Pipeline`], which solves the curve once and serves it from its cache;
//! workers run in parallel (rayon), and each level run inside a scenario is parallel too.

use std::sync::{Mutex, PoisonError};

use rayon::prelude::*;

use super::expand::Expanded;
use super::outputs::evaluate;
use super::rows::Row;
use crate::error::{Error, Result};
use crate::monitor::Monitor;
use crate::pipeline::{CurveKey, Pipeline};

/// Compute the rows of the scenarios `indices` of `expanded`, handing each to `on_row` (from a
/// worker thread) as soon as it is done. A scenario that fails is a row with its error; an
/// error of `on_row` or a cancel stops the run.
pub fn run_scenarios(
    expanded: &Expanded,
    indices: &[usize],
    monitor: &Monitor,
    on_row: &(dyn Fn(Row) -> Result<()> + Sync),
) -> Result<()> {
    let columns = expanded.output_columns().len();
    let work = split_for_workers(
        curve_groups(expanded, indices),
        rayon::current_num_threads(),
    );
    work.par_iter().try_for_each(|group| {
        let mut pipeline = Pipeline::new();
        for &index in group {
            monitor.check()?;
            let planned = &expanded.scenarios[index];
            let outputs =
                match evaluate(&mut pipeline, &planned.scenario, &expanded.outputs, monitor) {
                    Err(Error::Cancelled) => return Err(Error::Cancelled),
                    other => other.map_err(|e| e.to_string()),
                };
            on_row(Row::of(planned, outputs, columns))?;
        }
        Ok(())
    })
}

/// Every row of `expanded`, in plan order (for scans whose rows are used, not written).
pub fn compute_rows(expanded: &Expanded, monitor: &Monitor) -> Result<Vec<Row>> {
    let rows = Mutex::new(Vec::with_capacity(expanded.scenarios.len()));
    let all: Vec<usize> = (0..expanded.scenarios.len()).collect();
    run_scenarios(expanded, &all, monitor, &|row| {
        rows.lock()
            .unwrap_or_else(PoisonError::into_inner)
            .push(row);
        Ok(())
    })?;
    let mut rows = rows.into_inner().unwrap_or_else(PoisonError::into_inner);
    rows.sort_by_key(|r| r.index);
    Ok(rows)
}

/// `indices` grouped by contact curve, groups and their members in plan order.
fn curve_groups(expanded: &Expanded, indices: &[usize]) -> Vec<Vec<usize>> {
    let mut keys: Vec<CurveKey> = Vec::new();
    let mut groups: Vec<Vec<usize>> = Vec::new();
    for &index in indices {
        let key = CurveKey::of(&expanded.scenarios[index].scenario);
        match keys.iter().position(|k| *k == key) {
            Some(g) => groups[g].push(index),
            None => {
                keys.push(key);
                groups.push(vec![index]);
            }
        }
    }
    groups
}

/// Split the largest groups in halves until there is work for every worker (each half then
/// solves its curve once: a curve is cheap beside a group's dynamics).
fn split_for_workers(mut groups: Vec<Vec<usize>>, workers: usize) -> Vec<Vec<usize>> {
    while groups.len() < workers {
        let Some((largest, _)) = groups
            .iter()
            .enumerate()
            .filter(|(_, g)| g.len() > 1)
            .max_by_key(|(_, g)| g.len())
        else {
            break;
        };
        let group = groups.remove(largest);
        let (first, second) = group.split_at(group.len() / 2);
        groups.insert(largest, second.to_vec());
        groups.insert(largest, first.to_vec());
    }
    groups
}

#[cfg(test)]
mod tests {
    use super::split_for_workers;

    #[test]
    fn groups_are_split_until_every_worker_has_work_and_nothing_is_lost() {
        let split = split_for_workers(vec![(0..10).collect(), vec![10]], 4);
        assert_eq!(split.len(), 4);
        let mut all: Vec<usize> = split.concat();
        all.sort();
        assert_eq!(all, (0..11).collect::<Vec<_>>());
        assert_eq!(split_for_workers(vec![vec![0], vec![1]], 8).len(), 2);
    }
}
