//! The fast paths of the contact curve against a dense, tightly converged, all-f64 reference
//! (docs/model.md#exact-solutions, "the fast curve"): the curve as the pipeline computes it
//! (coarse plan, parallel chains, warm starts, single-precision search directions, the
//! power-law cubic between its points) must stay within 0.1 % of the reference on profiles a,
//! b, c and the flat plate wherever the grid's curve is smooth (enough cells touch), and the
//! single-precision search must not move any force by more than 1e-5.

use vibrocontact::contact::{CurveOptions, Tolerance, compute_curve, forces_at_displacements};
use vibrocontact::monitor::Monitor;
use vibrocontact::surface::{PaperProfile, Surface, paper_profile};

const E_STAR: f64 = 363e6;
/// The paper's 1.0 m × 1.8 m plate on 64 × 115 cells: large enough that the curve is planned
/// on a coarser grid (32 × 58) and solved in parallel chains, small enough for CI.
const ROWS: usize = 64;
const COLS: usize = 115;
const SPACING_M: f64 = 1.0 / 64.0;
/// Points of the dense reference curve.
const DENSE_POINTS: usize = 120;
/// The fast curve is held to this share of F(d) at every dense point where at least
/// [`MIN_CONTACT_CELLS`] cells touch.
const RELATIVE_ERROR: f64 = 1e-3;
/// Below this many cells in contact the grid's F(d) is a staircase of single cells coming into
/// contact, each adding a kink of about 1/N of the stiffness: no smooth interpolant between
/// points spaced for the rest of the curve follows it to 0.1 % (measured with 45 points: up to
/// 1e-1 of F(d) at 8 cells, 2.5e-3 at 44–131 cells, whether the cubic runs on F or on ln F),
/// and a finer grid would move those forces by more than that (docs/physics.md, "How accurate
/// the curve is"). There the curve is held to [`LOW_LOAD_ERROR`] of its end force.
const MIN_CONTACT_CELLS: f64 = 200.0;
/// Error allowed below [`MIN_CONTACT_CELLS`], as a share of the end force.
const LOW_LOAD_ERROR: f64 = 1e-4;

fn surfaces() -> Vec<(&'static str, Surface)> {
    let rough = |profile| paper_profile(profile, 1, ROWS, COLS, SPACING_M, 0.01, 1e-3).unwrap();
    vec![
        ("a", rough(PaperProfile::A)),
        ("b", rough(PaperProfile::B)),
        ("c", rough(PaperProfile::C)),
        ("flat", Surface::flat(ROWS, COLS, SPACING_M).unwrap()),
    ]
}

fn tight_double() -> Tolerance {
    Tolerance {
        pressure_change: 1e-9,
        gap: 1e-9,
        single_precision_search: false,
        ..Tolerance::default()
    }
}

#[test]
fn fast_curve_is_within_a_thousandth_of_a_dense_tight_curve() {
    let mut failures = Vec::new();
    for (name, surface) in surfaces() {
        let run =
            compute_curve(&surface, E_STAR, &CurveOptions::default(), &Monitor::none()).unwrap();
        let curve = &run.curve;
        let d_end = curve.displacement_m()[curve.len() - 1];
        let dense: Vec<f64> = (1..=DENSE_POINTS)
            .map(|k| d_end * k as f64 / DENSE_POINTS as f64)
            .collect();
        let reference =
            forces_at_displacements(&surface, E_STAR, &dense, &tight_double(), &Monitor::none())
                .unwrap();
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
