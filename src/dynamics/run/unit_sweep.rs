//! The unit sweep s(t) at every time a run's integrator asks for the drive, computed once and
//! shared by every drive level on the same sweep and step: without a ground-force controller
//! the levels differ only in the amplitude L · F_max, and the sine of s(t) was about a tenth of
//! the `sweep` command's time. The paper reference's sweep (13 s at 2 kHz, two steps per
//! sample) takes 130,000–156,000 entries, at most 2.5 MB; its 9 levels took 0.085–0.089 s at
//! best over 8 runs before, 0.076–0.079 s with the table (two sets of alternating runs, the
//! outputs identical).

use std::sync::{Arc, Mutex};

use crate::dynamics::sweep::Sweep;

/// Entries of the largest table kept (16 bytes each: 64 MiB); longer runs compute the sine.
const MAX_ENTRIES: usize = 1 << 22;

/// The last table built, for the levels that follow on the same sweep and step.
static LAST: Mutex<Option<Arc<UnitSweep>>> = Mutex::new(None);

/// (t, s(t)) in the order `run::integrate` asks for the drive: at each sample time t_k, then at
/// every step from it (t_k + j h for j ≥ 1) and at each step's midpoint and end, written with
/// the integrator's own expressions so that the times match it to the bit.
#[derive(Debug, PartialEq)]
pub(super) struct UnitSweep {
    sweep: Sweep,
    steps_per_sample: usize,
    values: Vec<(f64, f64)>,
}

impl UnitSweep {
    /// The table of `sweep` with `steps_per_sample` RK4 steps per sample: the last one built if
    /// it is the same, else a new one (None if it would hold more than [`MAX_ENTRIES`]).
    pub(super) fn shared(sweep: &Sweep, steps_per_sample: usize) -> Option<Arc<UnitSweep>> {
        let entries = sweep.sample_count().checked_mul(3 * steps_per_sample + 1)?;
        if entries > MAX_ENTRIES {
            return None;
        }
        let same = |table: &&Arc<UnitSweep>| {
            table.sweep == *sweep && table.steps_per_sample == steps_per_sample
        };
        if let Some(table) = LAST.lock().ok()?.as_ref().filter(same) {
            return Some(table.clone());
        }
        // Built outside the lock: runs on other sweeps (a scan) do not wait for each other.
        let table = Arc::new(Self::new(sweep, steps_per_sample, entries));
        if let Ok(mut last) = LAST.lock() {
            *last = Some(table.clone());
        }
        Some(table)
    }

    fn new(sweep: &Sweep, steps_per_sample: usize, entries: usize) -> Self {
        let step_s = sweep.sample_interval_s() / steps_per_sample as f64;
        let half_s = 0.5 * step_s;
        let mut values: Vec<(f64, f64)> = Vec::with_capacity(entries);
        let mut push = |t_s: f64| {
            if values.last().is_none_or(|&(last, _)| last != t_s) {
                values.push((t_s, sweep.signal(t_s)));
            }
        };
        let samples = sweep.sample_count();
        for k in 0..samples {
            let t_s = sweep.time_s(k);
            push(t_s);
            if k + 1 == samples {
                break;
            }
            // t_s + 0 · h is t_s itself, the first step's start, as the integrator takes it.
            for j in 0..steps_per_sample {
                let start_s = t_s + j as f64 * step_s;
                push(start_s);
                push(start_s + half_s);
                push(start_s + step_s);
            }
        }
        UnitSweep {
            sweep: *sweep,
            steps_per_sample,
            values,
        }
    }

    /// The entry at `cursor` if it is for time `t_s`.
    pub(super) fn at(&self, cursor: usize, t_s: f64) -> Option<f64> {
        self.values
            .get(cursor)
            .filter(|&&(t, _)| t == t_s)
            .map(|&(_, s)| s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::sweep::SweepSpec;

    fn sweep(duration_s: f64) -> Sweep {
        Sweep::new(&SweepSpec {
            start_hz: 8.0,
            end_hz: 80.0,
            duration_s,
            taper_s: 0.25,
            tail_s: 0.5,
            sample_rate_hz: 1000.0,
        })
        .unwrap()
    }

    /// Every entry is the unit sweep at its time, the times run forward (a step's end can
    /// round past the next sample's time) without repeats, and each sample interval has its
    /// start, its steps' midpoints and their ends.
    #[test]
    fn entries_are_the_unit_sweep_at_the_integrators_times() {
        let s = sweep(2.0);
        let table = UnitSweep::new(&s, 4, s.sample_count() * 13);
        assert!(table.values.iter().all(|&(t, v)| v == s.signal(t)));
        assert!(
            table
                .values
                .windows(2)
                .all(|w| w[0].0 != w[1].0 && w[1].0 > w[0].0 - 1e-12)
        );
        let samples = s.sample_count();
        // Per sample interval: its start, 4 midpoints and 4 step ends; the starts of steps 2
        // and 3 (t + j h) and the next sample may differ in the last bit from the step end
        // before them, and then count on their own.
        let intervals = samples - 1;
        assert!((8 * intervals + 1..=12 * intervals + 1).contains(&table.values.len()));
        assert_eq!(table.at(0, 0.0), Some(s.signal(0.0)));
        assert_eq!(table.at(0, 1e-9), None);
    }

    /// Levels on the same sweep and step share one table; another sweep or step gets its own,
    /// and a table past the bound is not built.
    #[test]
    fn tables_are_shared_per_sweep_and_step_and_bounded() {
        let s = sweep(2.0);
        let a = UnitSweep::shared(&s, 4).unwrap();
        let b = UnitSweep::shared(&s, 4).unwrap();
        assert!(Arc::ptr_eq(&a, &b) || *a == *b);
        let c = UnitSweep::shared(&s, 8).unwrap();
        assert_eq!(c.steps_per_sample, 8);
        let d = UnitSweep::shared(&sweep(3.0), 4).unwrap();
        assert_eq!(d.sweep, sweep(3.0));
        let too_many_steps = MAX_ENTRIES / (3 * s.sample_count()) + 1;
        assert!(UnitSweep::shared(&s, too_many_steps).is_none());
    }
}
