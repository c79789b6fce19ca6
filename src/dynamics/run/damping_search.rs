//! The bisection of the automatic dampings (docs/model.md#single-nonlinear-spring,
//! docs/model.md#winkler-multispring): the smallest damping that keeps contact.

use crate::error::Result;

/// The result of an automatic damping search (docs/model.md#single-nonlinear-spring,
/// docs/model.md#winkler-multispring).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct AutoDamping {
    /// The damping found (the model's unit: N s/m or a damping ratio).
    pub value: f64,
    /// False when even the search limit lets the plate decouple; `value` is then that limit
    /// and the runs report the decoupling.
    pub contact_kept: bool,
    /// Sweeps run by the search.
    pub runs: usize,
}

/// The smallest damping in [0, `limit`] for which `decouples(damping)` is false, by doubling
/// from `start` to bracket it and bisecting to `relative_tolerance` of the value. Assumes that
/// more damping never makes the plate lose contact sooner (checked in docs/dynamics.md).
pub fn smallest_keeping_contact(
    start: f64,
    limit: f64,
    relative_tolerance: f64,
    mut decouples: impl FnMut(f64) -> Result<bool>,
) -> Result<AutoDamping> {
    let mut runs = 1;
    if !decouples(0.0)? {
        return Ok(AutoDamping {
            value: 0.0,
            contact_kept: true,
            runs,
        });
    }
    let (mut low, mut high) = (0.0, start.min(limit));
    loop {
        runs += 1;
        if !decouples(high)? {
            break;
        }
        if high >= limit {
            return Ok(AutoDamping {
                value: limit,
                contact_kept: false,
                runs,
            });
        }
        low = high;
        high = (2.0 * high).min(limit);
    }
    while high - low > relative_tolerance * high {
        let mid = 0.5 * (low + high);
        runs += 1;
        if decouples(mid)? {
            low = mid;
        } else {
            high = mid;
        }
    }
    Ok(AutoDamping {
        value: high,
        contact_kept: true,
        runs,
    })
}
