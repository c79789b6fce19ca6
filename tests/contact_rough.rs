//! The contact solver on rough surfaces: complementarity, exact scaling laws, monotone curves,
//! the plain reference iteration, cancellation and explicit non-convergence.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use vibrocontact::Error;
use vibrocontact::contact::{
    ContactSolver, CurveOptions, Preconditioner, SolveReport, Tolerance, compute_curve,
};
use vibrocontact::monitor::Monitor;
use vibrocontact::surface::{PaperProfile, Surface, paper_profile};

const E_STAR: f64 = 363e6;

fn rough(rows: usize, cols: usize, spacing: f64) -> Surface {
    paper_profile(PaperProfile::C, 1, rows, cols, spacing, 0.01, 1e-3).unwrap()
}

fn solve(surface: &Surface, d: f64, tolerance: &Tolerance) -> (Vec<f64>, f64, ContactSolver) {
    let (p, report, solver) = solve_reporting(surface, d, tolerance);
    (p, report.force_n, solver)
}

fn solve_reporting(
    surface: &Surface,
    d: f64,
    tolerance: &Tolerance,
) -> (Vec<f64>, SolveReport, ContactSolver) {
    let mut solver = ContactSolver::new(surface);
    let mut p = vec![0.0; surface.rows() * surface.cols()];
    let report = solver
        .solve(d, &mut p, E_STAR, tolerance, &Monitor::none())
        .unwrap();
    (p, report, solver)
}

#[test]
fn rough_solution_satisfies_complementarity() {
    let surface = rough(60, 100, 0.01);
    let d = 6e-4;
    let (p, _, mut solver) = solve(&surface, d, &Tolerance::default());
    let gap = solver.gap_after(d, &p);
    let p_max = p.iter().copied().fold(0.0, f64::max);
    for (pk, gk) in p.iter().zip(&gap) {
        assert!(*pk >= 0.0, "negative pressure {pk}");
        assert!(*gk >= -1e-5 * d, "overlap {gk} m");
        assert!(pk * gk.abs() <= 1e-5 * d * p_max, "p g = {}", pk * gk);
    }
    assert!(p.iter().any(|&v| v > 0.0) && gap.iter().any(|&g| g > 1e-5));
}

#[test]
fn doubling_heights_and_displacement_doubles_the_force() {
    let surface = rough(50, 90, 0.01);
    let tight = Tolerance {
        pressure_change: 1e-10,
        gap: 1e-10,
        ..Tolerance::default()
    };
    let (_, f1, _) = solve(&surface, 5e-4, &tight);
    let (_, f2, _) = solve(&surface.scaled(2.0).unwrap(), 1e-3, &tight);
    assert!(((f2 / f1) - 2.0).abs() < 1e-7, "ratio {}", f2 / f1);
}

#[test]
fn force_is_proportional_to_the_contact_modulus() {
    let surface = rough(50, 90, 0.01);
    let mut solver = ContactSolver::new(&surface);
    let mut p = vec![0.0; 50 * 90];
    let tol = Tolerance::default();
    let f1 = solver
        .solve(5e-4, &mut p, E_STAR, &tol, &Monitor::none())
        .unwrap()
        .force_n;
    p.fill(0.0);
    let f3 = solver
        .solve(5e-4, &mut p, 3.0 * E_STAR, &tol, &Monitor::none())
        .unwrap()
        .force_n;
    assert!((f3 / f1 - 3.0).abs() < 1e-12);
}

#[test]
fn force_and_contact_fraction_never_decrease_along_a_curve() {
    let surface = rough(100, 180, 0.01);
    let run = compute_curve(&surface, E_STAR, &CurveOptions::default(), &Monitor::none()).unwrap();
    let c = &run.curve;
    // Every planned step and first contact; how close the points are is
    // tests/contact_speed.rs's accuracy criterion.
    let steps = CurveOptions::default().steps;
    assert!(c.len() > steps, "{} points for {steps} steps", c.len());
    assert!(
        c.max_force_n() >= 600e3 && c.max_force_n() < 640e3,
        "{}",
        c.max_force_n()
    );
    for k in 1..c.len() {
        assert!(
            c.force_n()[k] > c.force_n()[k - 1],
            "force falls at point {k}"
        );
        assert!(
            c.contact_fraction()[k] >= c.contact_fraction()[k - 1],
            "contact falls at point {k}"
        );
    }
    // Dense where it bends: the first quarter of the displacement range holds more than a quarter of the points.
    let d_end = c.displacement_m()[c.len() - 1];
    let early = c
        .displacement_m()
        .iter()
        .filter(|&&d| d < 0.25 * d_end)
        .count();
    assert!(
        early as f64 > 0.25 * c.len() as f64,
        "{early} of {}",
        c.len()
    );
}

#[test]
fn preconditioned_and_plain_iterations_agree() {
    let surface = rough(60, 100, 0.01);
    let tight = |preconditioner| Tolerance {
        pressure_change: 1e-10,
        gap: 1e-10,
        preconditioner,
        ..Tolerance::default()
    };
    let (p_plain, plain, _) = solve_reporting(&surface, 6e-4, &tight(Preconditioner::None));
    let scale = p_plain.iter().copied().fold(0.0, f64::max);
    let mut iterations = vec![plain.iterations];
    for preconditioner in [
        Preconditioner::InverseStencil,
        Preconditioner::EdgeCorrectedStencil,
        Preconditioner::TwoLevel,
    ] {
        let (p, report, _) = solve_reporting(&surface, 6e-4, &tight(preconditioner));
        assert!((report.force_n - plain.force_n).abs() < 1e-8 * plain.force_n);
        for (a, b) in p.iter().zip(&p_plain) {
            assert!((a - b).abs() < 1e-6 * scale);
        }
        iterations.push(report.iterations);
    }
    // Each preconditioner takes fewer iterations than the one before it.
    assert!(iterations.windows(2).all(|w| w[1] < w[0]), "{iterations:?}");
}

#[test]
fn a_raised_cancel_flag_stops_the_solve() {
    let surface = rough(60, 100, 0.01);
    let flag = Arc::new(AtomicBool::new(true));
    let monitor = Monitor::none().with_cancel(flag.clone());
    let mut solver = ContactSolver::new(&surface);
    let mut p = vec![0.0; 6000];
    let err = solver
        .solve(6e-4, &mut p, E_STAR, &Tolerance::default(), &monitor)
        .unwrap_err();
    assert!(matches!(err, Error::Cancelled));
    flag.store(false, Ordering::Relaxed);
    assert!(
        solver
            .solve(6e-4, &mut p, E_STAR, &Tolerance::default(), &monitor)
            .is_ok()
    );
}

#[test]
fn an_unconverged_solve_is_an_error_with_its_iteration_count() {
    let surface = rough(60, 100, 0.01);
    let mut solver = ContactSolver::new(&surface);
    let mut p = vec![0.0; 6000];
    let tol = Tolerance {
        max_iterations: 3,
        ..Tolerance::default()
    };
    let err = solver
        .solve(6e-4, &mut p, E_STAR, &tol, &Monitor::none())
        .unwrap_err();
    let message = err.to_string();
    assert!(
        matches!(err, Error::NotConverged { iterations: 3, .. }),
        "{message}"
    );
    assert!(
        message.contains("did not converge: 3 iterations"),
        "{message}"
    );
}
