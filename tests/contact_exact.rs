//! The contact solver against exact solutions (docs/model.md#exact-solutions). Tolerances are the
//! requirements of the contact-core issue; the comments give what was measured.

use vibrocontact::contact::power_law::PowerLawBody;
use vibrocontact::contact::{SolveReport, Tolerance, forces_at_displacements};
use vibrocontact::monitor::Monitor;
use vibrocontact::surface::Surface;

const E_STAR: f64 = 1e8;

/// An axisymmetric body on an odd square grid of `2 half + 1` cells with the tip on the centre
/// cell: heights h = −f(r).
fn axisymmetric(half: usize, spacing: f64, f: impl Fn(f64) -> f64) -> Surface {
    let n = 2 * half + 1;
    let heights = (0..n * n)
        .map(|k| {
            let x = (k % n) as f64 - half as f64;
            let y = (k / n) as f64 - half as f64;
            -f(x.hypot(y) * spacing)
        })
        .collect();
    Surface::new(n, n, spacing, heights).unwrap()
}

fn solve_at(surface: &Surface, d: f64) -> SolveReport {
    solve_with(surface, d, &Tolerance::default())
}

fn solve_with(surface: &Surface, d: f64, tolerance: &Tolerance) -> SolveReport {
    forces_at_displacements(surface, E_STAR, &[d], tolerance, &Monitor::none())
        .unwrap()
        .reports[0]
}

fn relative_error(got: f64, exact: f64) -> f64 {
    ((got - exact) / exact).abs()
}

#[test]
fn flat_circular_punch_force_is_2_e_star_a_d() {
    // Radius 50 cells: measured error 0.28 % (first order in the spacing, from the edge).
    let (a, d) = (0.1, 1e-4);
    let spacing = a / 50.0;
    let punch = axisymmetric(52, spacing, |r| if r <= a { 0.0 } else { 1.0 });
    let report = solve_at(&punch, d);
    let err = relative_error(report.force_n, 2.0 * E_STAR * a * d);
    assert!(err < 5e-3, "flat punch force error {err:.2e}");
}

#[test]
fn hertz_sphere_force_and_contact_radius() {
    // Contact radius 40 cells: measured force error 4e-5, radius error 0.3 %.
    let (radius, d) = (1.0f64, 1e-4f64);
    let a = (radius * d).sqrt();
    let spacing = a / 40.0;
    let sphere = axisymmetric(80, spacing, |r| r * r / (2.0 * radius));
    let report = solve_at(&sphere, d);
    let force = 4.0 / 3.0 * E_STAR * radius.sqrt() * d.powf(1.5);
    assert!(
        relative_error(report.force_n, force) < 5e-3,
        "{}",
        report.force_n / force
    );
    let contact_cells = report.contact_fraction * (sphere.rows() * sphere.cols()) as f64;
    let a_numeric = (contact_cells * spacing * spacing / std::f64::consts::PI).sqrt();
    assert!(
        relative_error(a_numeric, a) < 5e-3,
        "contact radius ratio {}",
        a_numeric / a
    );
}

#[test]
fn power_law_bodies_match_the_dimensionality_reduction_formula() {
    // Contact radius 40 cells: measured errors 3e-5 (n = 1), 5e-5 (n = 3), 6e-5 (n = 4).
    for n in [1.0, 3.0, 4.0] {
        let body = PowerLawBody::from_alpha(n, 0.25).unwrap();
        let a: f64 = 0.05;
        let d = body.kappa() * body.coefficient * a.powf(n);
        let spacing = a / 40.0;
        let surface = axisymmetric(60, spacing, |r| body.coefficient * r.powf(n));
        let report = solve_at(&surface, d);
        let err = relative_error(report.force_n, body.force_n(d, E_STAR));
        assert!(err < 1e-2, "n = {n}: error {err:.2e}");
    }
}

#[test]
fn rectangular_flat_punch_stiffness_after_extrapolation() {
    // K/(E* √A) = 1.17034 on 10 mm and 1.17184 on 5 mm; first-order extrapolation 1.1733.
    let stiffness = |spacing: f64| {
        let plate = Surface::flat(
            (1.0 / spacing).round() as usize,
            (1.8 / spacing).round() as usize,
            spacing,
        )
        .unwrap();
        solve_at(&plate, 1e-4).force_n / 1e-4
    };
    let (coarse, fine) = (stiffness(0.01), stiffness(0.005));
    let extrapolated = 2.0 * fine - coarse;
    let reference = 1.17 * E_STAR * 1.8f64.sqrt();
    assert!(
        relative_error(extrapolated, reference) < 1e-2,
        "K/(E* sqrt A) = {}",
        extrapolated / (E_STAR * 1.8f64.sqrt())
    );
    // The equal-area circle (1.128) is softer, as docs/model.md#exact-solutions says.
    assert!(extrapolated > 1.128 * E_STAR * 1.8f64.sqrt());
}

#[test]
fn a_patch_at_the_edge_carries_the_same_force_as_at_the_centre() {
    // A periodic convolution would couple the edge patch to its image across the border.
    let (rows, cols, spacing) = (60, 80, 0.005);
    let patch = |i0: usize, j0: usize| {
        let heights = (0..rows * cols)
            .map(|k| {
                let (i, j) = (k / cols, k % cols);
                if (i0..i0 + 6).contains(&i) && (j0..j0 + 6).contains(&j) {
                    0.0
                } else {
                    -0.01
                }
            })
            .collect();
        Surface::new(rows, cols, spacing, heights).unwrap()
    };
    // Converged far below 1e-9: the two-level preconditioner's blocks sit differently on
    // the three patches, so their iterations (and a 1e-6 solve's last digits) differ.
    let tight = Tolerance {
        pressure_change: 1e-12,
        gap: 1e-12,
        ..Tolerance::default()
    };
    let solve = |surface: &Surface| solve_with(surface, 1e-4, &tight).force_n;
    let centre = solve(&patch(27, 37));
    let corner = solve(&patch(0, 0));
    let edge = solve(&patch(27, 74));
    assert!(
        relative_error(corner, centre) < 1e-9,
        "{corner} vs {centre}"
    );
    assert!(relative_error(edge, centre) < 1e-9, "{edge} vs {centre}");
}
