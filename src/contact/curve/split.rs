//! How the planned steps are shared between the fine chains: contiguous ranges of about equal
//! predicted work, decided from the plan alone so that the curve does not depend on timing.

use std::ops::Range;

use crate::contact::solver::SolveReport;

/// The predicted cost of each planned step on the requested grid, from the planning grid's
/// contact fraction c there and the step's relative length ρ = (d_k − d_{k−1}) / d_k:
/// (1 + 6.75 √(c / c_last)) (ρ / 0.06)^0.2. Fitted to the wall time of every fine step of the
/// paper-reference curve on one chain at 10, 5 and 2.2 mm after the upper steps were thinned
/// (each grid's time scale free): within 16–18 % on every step, where the earlier
/// 1 + 1.5 √(c / c_last) missed by 71–78 % (a step at full load costs 4–5 times one near first
/// contact, a thinned step of twice the length about 1.4 times its neighbour) and split the
/// 2.2 mm curve into chains of 1.8 and 3.0 s. The planning grid's iteration counts (near 9
/// throughout) do not show it.
fn predicted_step_costs(plan_reports: &[SolveReport], displacements_m: &[f64]) -> Vec<f64> {
    let last_fraction = plan_reports
        .last()
        .map_or(0.0, |r| r.contact_fraction)
        .max(f64::MIN_POSITIVE);
    let lower = std::iter::once(0.0).chain(displacements_m.iter().copied());
    plan_reports
        .iter()
        .zip(displacements_m.iter().zip(lower))
        .map(|(r, (&d, below))| {
            let relative_step = if d > 0.0 { (d - below) / d } else { 1.0 };
            (1.0 + 6.75 * (r.contact_fraction / last_fraction).sqrt())
                * (relative_step / 0.06).powf(0.2)
        })
        .collect()
}

/// Split the planned steps into at most `chains` contiguous ranges whose largest predicted
/// cost is smallest ([`predicted_step_costs`]), each chain after the first paying its first
/// step twice (a start from the planning grid takes about twice the work of
/// an extrapolated one). The split depends on the plan only, not on timing.
pub(super) fn balanced_ranges(
    plan_reports: &[SolveReport],
    displacements_m: &[f64],
    chains: usize,
) -> Vec<Range<usize>> {
    let costs = predicted_step_costs(plan_reports, displacements_m);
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
            coarse_convolutions: 0,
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

    /// Equal relative steps (ρ = 0.06 throughout is the layout's step at k = 25): the cost
    /// grows with the root of the contact fraction; a step twice as long costs 2^0.2 more.
    #[test]
    fn a_step_costs_more_the_more_of_the_last_contact_it_has_and_the_longer_it_is() {
        let displacements: Vec<f64> = (0..4).map(|k| 0.94f64.powi(-k)).collect();
        let reports = [report(0.0), report(0.0), report(0.25), report(1.0)];
        let costs = predicted_step_costs(&reports, &displacements);
        let expected = [1.0, 1.0 + 6.75 * 0.5, 1.0 + 6.75];
        for (c, e) in costs[1..].iter().zip(expected) {
            assert!((c - e).abs() < 1e-12 * e, "{c} {e}");
        }
        let longer = predicted_step_costs(&reports[..2], &[1.0, 1.12 / 1.0]);
        let short = predicted_step_costs(&reports[..2], &[1.0, 1.06 / 1.0]);
        assert!(longer[1] > short[1]);
    }

    /// Two chains on a curve whose steps get dearer: the split is contiguous, covers every
    /// step and is the best of all two-way splits, the second chain's start counted twice.
    #[test]
    fn two_chains_get_the_best_contiguous_split_of_the_predicted_work() {
        let reports: Vec<SolveReport> = (1..=34)
            .map(|k| report(0.3 * (k as f64 / 34.0).powi(2)))
            .collect();
        let displacements: Vec<f64> = (1..=34).map(|k| (k as f64 / 34.0).powf(1.5)).collect();
        let costs = predicted_step_costs(&reports, &displacements);
        let ranges = balanced_ranges(&reports, &displacements, 2);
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
        let displacements: Vec<f64> = (1..=5).map(f64::from).collect();
        assert_eq!(balanced_ranges(&reports, &displacements, 1), vec![0..5]);
        let ranges = balanced_ranges(&reports, &displacements, 8);
        assert!(ranges.iter().all(|r| !r.is_empty()));
        assert_eq!(ranges.last().map(|r| r.end), Some(5));
        assert!(ranges.windows(2).all(|w| w[0].end == w[1].start));
    }
}
