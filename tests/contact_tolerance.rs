//! The curves' convergence criterion against the forces it has to deliver
//! (docs/model.md#exact-solutions, "the curve's criterion"): every force of a curve as the
//! pipeline computes it (coarse plan, parallel chains, extrapolated starts, single-precision
//! search directions, `CurveOptions::default()`'s tolerance) must lie within 2e-6 of the force
//! of an all-f64 solve converged to 1e-10 at the same displacement, on profiles a, b, c and the
//! flat plate.

mod common;

use common::contact::{E_STAR, surfaces, tight_double};
use vibrocontact::contact::{CurveOptions, compute_curve, forces_at_displacements};
use vibrocontact::monitor::Monitor;

/// Largest relative force error a curve point may have against the tight solve.
const FORCE_BAR: f64 = 2e-6;

#[test]
fn every_curve_force_is_within_2e_6_of_a_1e_10_solve() {
    let mut failures = Vec::new();
    for (name, surface) in surfaces() {
        let run =
            compute_curve(&surface, E_STAR, &CurveOptions::default(), &Monitor::none()).unwrap();
        let d = &run.curve.displacement_m()[1..];
        let f = &run.curve.force_n()[1..];
        let reference =
            forces_at_displacements(&surface, E_STAR, d, &tight_double(1e-10), &Monitor::none())
                .unwrap();
        let worst = f
            .iter()
            .zip(&reference.reports)
            .map(|(f, r)| (f / r.force_n - 1.0).abs())
            .fold(0.0f64, f64::max);
        eprintln!(
            "profile {name}: {} points, {} fine iterations, worst |dF|/F {worst:.2e}",
            d.len(),
            run.levels[run.levels.len() - 1].iterations
        );
        if worst > FORCE_BAR {
            failures.push(format!("{name}: {worst:.2e}"));
        }
    }
    assert!(failures.is_empty(), "above {FORCE_BAR:e}: {failures:?}");
}
