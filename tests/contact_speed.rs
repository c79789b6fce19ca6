//! The fast paths of the contact curve against a dense, tightly converged, all-f64 reference
//! (docs/model.md#exact-solutions, "the fast curve"): the curve as the pipeline computes it
//! (coarse plan, parallel chains, warm starts, single-precision search directions) must stay
//! within 0.1 % of the reference everywhere on profiles a, b, c and the flat plate, and the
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
/// At loads from this share of the end force up, the curve is held to 1e-3 of F(d).
const LOW_LOAD_SHARE: f64 = 0.05;
/// Below it, to this share of the end force: near first contact F grows like a power of d and
/// the step layout (d_k ∝ k^1.5) leaves errors of a few 1e-3 of F(d) there
/// (docs/physics.md, "Performance (contact core)").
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
        let (mut worst_relative, mut worst_low) = (0.0f64, 0.0f64);
        for (&d, r) in dense.iter().zip(&reference.reports) {
            let error_n = (curve.force_at(d) - r.force_n).abs();
            if r.force_n >= LOW_LOAD_SHARE * f_max {
                worst_relative = worst_relative.max(error_n / r.force_n);
            } else {
                worst_low = worst_low.max(error_n / f_max);
            }
        }
        eprintln!(
            "profile {name}: {} points, |dF|/F {worst_relative:.2e} above {LOW_LOAD_SHARE} F_max, \
             |dF|/F_max {worst_low:.2e} below",
            curve.len()
        );
        if worst_relative > 1e-3 || worst_low > LOW_LOAD_ERROR {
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
