//! How the planned steps are shared between the fine chains: contiguous ranges of about equal
//! predicted work, decided from the plan alone so that the curve does not depend on timing.

use std::ops::Range;

use crate::contact::solver::SolveReport;

/// The predicted cost of each planned step on the requested grid, from the planning grid's
/// contact fraction c there: 1 + 1.5 √(c / c_last). Measured on the paper-reference curve
/// (CPU time per fine step, 10 and 5 mm): a step at full load costs 1.9–2.4 times one near
/// first contact, a step at a tenth of the last contact fraction about 1.3–1.4 times; the
/// planning grid's iteration counts (near 9 throughout) do not show it.
fn predicted_step_costs(plan_reports: &[SolveReport]) -> Vec<f64> {
    let last_fraction = plan_reports
        .last()
        .map_or(0.0, |r| r.contact_fraction)
        .max(f64::MIN_POSITIVE);
    plan_reports
        .iter()
        .map(|r| 1.0 + 1.5 * (r.contact_fraction / last_fraction).sqrt())
        .collect()
}

/// Split the planned steps into at most `chains` contiguous ranges whose largest predicted
/// cost is smallest ([`predicted_step_costs`]), each chain after the first paying its first
/// step twice (a start from the prolonged planning-grid pressure takes about twice the work of
/// an extrapolated one). The split depends on the plan only, not on timing.
pub(super) fn balanced_ranges(plan_reports: &[SolveReport], chains: usize) -> Vec<Range<usize>> {
    let costs = predicted_step_costs(plan_reports);
    let fill = |capacity: f64| -> Vec<Range<usize>> {
        let mut ranges = Vec::with_capacity(chains);
        let (mut start, mut load) = (0, 0.0);
        for (k, &c) in costs.iter().enumerate() {
            if k > start && load + c > capacity && ranges.len() + 1 < chains {
                ranges.push(start..k);
                (start, load) = (k, c);
            }
            load += c;
        }
        ranges.push(start..costs.len());
        ranges
    };
    let load = |range: &Range<usize>| -> f64 {
        let own: f64 = costs[range.clone()].iter().sum();
        own + if range.start > 0 {
            costs[range.start]
        } else {
            0.0
        }
    };
    let (mut low, mut high) = (0.0, 2.0 * costs.iter().sum::<f64>());
    for _ in 0..60 {
        let capacity = 0.5 * (low + high);
        let ranges = fill(capacity);
        if ranges.iter().all(|r| load(r) <= capacity) {
            high = capacity;
        } else {
            low = capacity;
        }
    }
    fill(high)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn report(contact_fraction: f64) -> SolveReport {
        SolveReport {
            force_n: 1.0,
            contact_fraction,
            iterations: 9,
            convolutions: 10,
            gap_residual: 0.0,
            pressure_change: 0.0,
        }
    }

    /// The largest load of a split, each range after the first paying its first step twice.
    fn worst_load(costs: &[f64], ranges: &[Range<usize>]) -> f64 {
        ranges
            .iter()
            .map(|r| {
                costs[r.clone()].iter().sum::<f64>()
                    + if r.start > 0 { costs[r.start] } else { 0.0 }
            })
            .fold(0.0, f64::max)
    }

    #[test]
    fn a_step_costs_more_the_more_of_the_last_contact_it_has() {
        let costs = predicted_step_costs(&[report(0.0), report(0.25), report(1.0)]);
        assert_eq!(costs, vec![1.0, 1.75, 2.5]);
    }

    /// Two chains on a curve whose steps get dearer: the split is contiguous, covers every
    /// step and is the best of all two-way splits, the second chain's start counted twice.
    #[test]
    fn two_chains_get_the_best_contiguous_split_of_the_predicted_work() {
        let reports: Vec<SolveReport> = (1..=34)
            .map(|k| report(0.3 * (k as f64 / 34.0).powi(2)))
            .collect();
        let costs = predicted_step_costs(&reports);
        let ranges = balanced_ranges(&reports, 2);
        assert_eq!(ranges.len(), 2);
        assert_eq!((ranges[0].start, ranges[0].end), (0, ranges[1].start));
        assert_eq!(ranges[1].end, reports.len());
        let best = (1..reports.len())
            .map(|s| worst_load(&costs, &[0..s, s..reports.len()]))
            .fold(f64::INFINITY, f64::min);
        assert!((worst_load(&costs, &ranges) - best).abs() <= 1e-9 * best);
        // Dearer steps at the end: the second chain takes fewer of them.
        assert!(ranges[1].len() < ranges[0].len());
    }

    #[test]
    fn one_chain_takes_every_step_and_more_chains_than_steps_leave_none_empty() {
        let reports: Vec<SolveReport> = (1..=5).map(|k| report(k as f64)).collect();
        assert_eq!(balanced_ranges(&reports, 1), vec![0..5]);
        let ranges = balanced_ranges(&reports, 8);
        assert!(ranges.iter().all(|r| !r.is_empty()));
        assert_eq!(ranges.last().map(|r| r.end), Some(5));
        assert!(ranges.windows(2).all(|w| w[0].end == w[1].start));
    }
}
