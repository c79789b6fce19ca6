//! The fast paths of the contact curve against a dense, tightly converged, all-f64 reference
//! (docs/model.md#exact-solutions, "the fast curve"): the curve as the pipeline computes it
//! (coarse plan, parallel chains, warm starts, single-precision search directions, the
//! power-law cubic between its points) must stay within 0.1 % of the reference on profiles a,
//! b, c and the flat plate wherever the grid's curve is smooth (enough cells touch), and the
//! single-precision search must not move any force by more than 1e-5.

mod common;

use common::contact::{COLS, E_STAR, ROWS, surfaces, tight_double};
use vibrocontact::contact::{
    CurveOptions, DisplacementRun, ForceDisplacement, Tolerance, compute_curve,
    forces_at_displacements,
};
use vibrocontact::monitor::Monitor;
use vibrocontact::surface::{PaperProfile, Surface, paper_profile};

/// Points of the dense reference curve.
const DENSE_POINTS: usize = 120;
/// The fast curve is held to this share of F(d) at every dense point where at least
/// [`MIN_CONTACT_CELLS`] cells touch.
const RELATIVE_ERROR: f64 = 1e-3;
/// Below this many cells in contact the grid's F(d) is a staircase of single cells coming into
/// contact, each adding a kink of about 1/N of the stiffness, and no smooth interpolant between
/// points spaced for the rest of the curve follows it to 0.1 %: measured on this grid and on
/// the paper-reference 10 and 5 mm grids, up to 1e-1 of F(d) at 8 cells and 1.5e-3 at 100–200
/// cells whether the cubic runs on F or on ln F, with 25 or 40 base steps; from 300 cells on
/// the cubic on ln F stays within 5.5e-4 (docs/physics.md, "How accurate the curve is").
/// Below, the curve is held to [`LOW_LOAD_ERROR`] of its end force.
const MIN_CONTACT_CELLS: f64 = 300.0;
/// Error allowed below [`MIN_CONTACT_CELLS`], as a share of the end force.
const LOW_LOAD_ERROR: f64 = 1e-4;

/// The fast curve of `surface` (`CurveOptions::default()`), `points` evenly spaced
/// displacements up to its end, and the all-f64 solves converged to 1e-9 there.
fn fast_and_dense(
    surface: &Surface,
    points: usize,
) -> (ForceDisplacement, Vec<f64>, DisplacementRun) {
    let run = compute_curve(surface, E_STAR, &CurveOptions::default(), &Monitor::none()).unwrap();
    let d_end = run.curve.displacement_m()[run.curve.len() - 1];
    let dense: Vec<f64> = (1..=points)
        .map(|k| d_end * k as f64 / points as f64)
        .collect();
    let reference = forces_at_displacements(
        surface,
        E_STAR,
        &dense,
        &tight_double(1e-9),
        &Monitor::none(),
    )
    .unwrap();
    (run.curve, dense, reference)
}

#[test]
fn fast_curve_is_within_a_thousandth_of_a_dense_tight_curve() {
    let mut failures = Vec::new();
    for (name, surface) in surfaces() {
        let (curve, dense, reference) = fast_and_dense(&surface, DENSE_POINTS);
        let curve = &curve;
        let f_max = curve.max_force_n();
        let cells = (ROWS * COLS) as f64;
        let (mut worst_relative, mut worst_low) = (0.0f64, 0.0f64);
        for (&d, r) in dense.iter().zip(&reference.reports) {
            let error_n = (curve.force_at(d) - r.force_n).abs();
            if r.contact_fraction * cells >= MIN_CONTACT_CELLS - 0.5 {
                worst_relative = worst_relative.max(error_n / r.force_n);
            } else {
                worst_low = worst_low.max(error_n / f_max);
            }
        }
        eprintln!(
            "profile {name}: {} points, |dF|/F {worst_relative:.2e} where {MIN_CONTACT_CELLS} \
             cells or more touch, |dF|/F_max {worst_low:.2e} below",
            curve.len()
        );
        if worst_relative > RELATIVE_ERROR || worst_low > LOW_LOAD_ERROR {
            failures.push(format!("{name}: {worst_relative:.2e}, {worst_low:.2e}"));
        }
    }
    assert!(failures.is_empty(), "{failures:?}");
}

#[test]
fn single_precision_search_moves_no_force_by_more_than_1e_5() {
    for (name, surface) in surfaces() {
        let run =
            compute_curve(&surface, E_STAR, &CurveOptions::default(), &Monitor::none()).unwrap();
        let d: Vec<f64> = run.curve.displacement_m()[1..].to_vec();
        let solve = |single_precision_search| {
            let tolerance = Tolerance {
                single_precision_search,
                ..Tolerance::default()
            };
            forces_at_displacements(&surface, E_STAR, &d, &tolerance, &Monitor::none())
                .unwrap()
                .reports
        };
        let (single, double) = (solve(true), solve(false));
        for (k, (s, f)) in single.iter().zip(&double).enumerate() {
            let error = (s.force_n / f.force_n - 1.0).abs();
            assert!(error < 1e-5, "profile {name}, point {k}: {error:.2e}");
        }
    }
}

/// The same check on the paper-reference surface (profile c, seed 1, 1 mm, 10 mm low-pass,
/// 1.0 m × 1.8 m) at 10 mm and 5 mm against 150 dense points solved to 1e-9: about 20 s of
/// release time, so run on demand (`cargo test --release --test contact_speed -- --ignored`);
/// its numbers are in docs/physics.md ("How accurate the curve is").
#[test]
#[ignore]
fn paper_reference_curve_is_within_a_thousandth_of_a_dense_tight_curve() {
    let mut failures = Vec::new();
    for spacing_mm in [10.0f64, 5.0] {
        let spacing_m = spacing_mm * 1e-3;
        let (rows, cols) = (
            (1.0 / spacing_m).round() as usize,
            (1.8 / spacing_m).round() as usize,
        );
        let surface = paper_profile(PaperProfile::C, 1, rows, cols, spacing_m, 0.01, 1e-3).unwrap();
        let (curve, dense, reference) = fast_and_dense(&surface, 150);
        let curve = &curve;
        let cells = (rows * cols) as f64;
        let (mut worst_relative, mut worst_all) = (0.0f64, 0.0f64);
        for (&d, r) in dense.iter().zip(&reference.reports) {
            let error = (curve.force_at(d) - r.force_n).abs() / r.force_n;
            worst_all = worst_all.max(error);
            if r.contact_fraction * cells >= MIN_CONTACT_CELLS - 0.5 {
                worst_relative = worst_relative.max(error);
            }
        }
        eprintln!(
            "{spacing_mm} mm: {} points, |dF|/F {worst_relative:.2e} where {MIN_CONTACT_CELLS} \
             cells or more touch, {worst_all:.2e} at every dense point",
            curve.len()
        );
        if worst_relative > RELATIVE_ERROR {
            failures.push(format!("{spacing_mm} mm: {worst_relative:.2e}"));
        }
    }
    assert!(failures.is_empty(), "{failures:?}");
}
