//! The curve in its two steps (docs/model.md#quasistatic-contact-solver, "A curve"): a plan
//! made once and solved from later gives `compute_curve`'s curve to the last bit, and the
//! plan's own curve is its planned points on the planning grid.

use vibrocontact::contact::{
    CurveOptions, CurveRun, compute_curve, plan_curve, planning_spacing_m, solve_planned,
};
use vibrocontact::error::Error;
use vibrocontact::monitor::Monitor;
use vibrocontact::surface::{PaperProfile, Surface, paper_profile};

const E_STAR: f64 = 363e6;

/// Profile b of the paper's 1.0 m × 1.8 m plate on `rows` cells across.
fn plate(rows: usize, seed: u64) -> Surface {
    let cols = rows * 9 / 5;
    paper_profile(
        PaperProfile::B,
        seed,
        rows,
        cols,
        1.0 / rows as f64,
        0.01,
        1e-3,
    )
    .unwrap()
}

fn bits(values: &[f64]) -> Vec<u64> {
    values.iter().map(|v| v.to_bits()).collect()
}

/// Same displacements, forces, contact fractions and final pressure, bit for bit.
fn assert_same_curve(a: &CurveRun, b: &CurveRun) {
    assert_eq!(
        bits(a.curve.displacement_m()),
        bits(b.curve.displacement_m())
    );
    assert_eq!(bits(a.curve.force_n()), bits(b.curve.force_n()));
    assert_eq!(
        bits(a.curve.contact_fraction()),
        bits(b.curve.contact_fraction())
    );
    assert_eq!(
        bits(&a.final_scaled_pressure),
        bits(&b.final_scaled_pressure)
    );
}

#[test]
fn a_plan_solved_later_gives_compute_curves_curve_to_the_last_bit() {
    let options = CurveOptions::default();
    let monitor = Monitor::none();
    // 64 rows plan on 32 × 58 cells (factor 2); 40 rows plan on the requested grid itself.
    for (rows, factor) in [(64, 2), (40, 1)] {
        let surface = plate(rows, 3);
        let plan = plan_curve(&surface, E_STAR, &options, &monitor).unwrap();
        assert_eq!(plan.factor, factor);
        let other = plate(rows, 4);
        let other_run = compute_curve(&other, E_STAR, &options, &monitor).unwrap();
        let reference = compute_curve(&surface, E_STAR, &options, &monitor).unwrap();
        // Solved twice from the one plan, with another curve in between: no state carries over.
        for _ in 0..2 {
            let run = solve_planned(&surface, &plan, &monitor).unwrap();
            assert_same_curve(&run, &reference);
            // The plan's grid statistics are the plan's own: it was not planned again.
            assert_eq!(run.levels[0], plan.planned.levels[0]);
            assert_eq!(run.levels.len(), reference.levels.len());
        }
        assert!(other_run.curve.force_n() != reference.curve.force_n());
    }
}

#[test]
fn the_plans_curve_is_its_planned_points_on_the_planning_grid() {
    let options = CurveOptions::default();
    let surface = plate(64, 5);
    let plan = plan_curve(&surface, E_STAR, &options, &Monitor::none()).unwrap();
    assert_eq!(plan.coarse_surface, surface.coarsened(2).unwrap());
    assert_eq!(
        planning_spacing_m(&surface, &options).to_bits(),
        plan.coarse_surface.spacing_m().to_bits()
    );
    let curve = &plan.planned.curve;
    assert_eq!(curve.displacement_m()[0], 0.0);
    assert_eq!(
        bits(&curve.displacement_m()[1..]),
        bits(&plan.displacements_m)
    );
    let forces: Vec<f64> = plan.reports.iter().map(|r| r.force_n).collect();
    assert_eq!(bits(&curve.force_n()[1..]), bits(&forces));
    assert!(curve.max_force_n() >= options.max_force_n);
    assert_eq!(plan.scaled_pressures.len(), plan.displacements_m.len());
    assert_eq!(
        bits(&plan.planned.final_scaled_pressure),
        bits(&plan.scaled_pressures[plan.scaled_pressures.len() - 1])
    );
    assert_eq!(plan.planned.levels.len(), 1);
    assert_eq!(plan.planned.levels[0].rows, plan.coarse_surface.rows());
}

/// The paper-reference grids plan on 40 mm (10 mm, ×4), 20 mm (5 mm, ×4) and 17.6 mm
/// (2.2 mm, ×8: 57 × 103 keeps 50 cells across); a grid under 50 cells across plans on itself.
#[test]
fn each_grid_plans_on_the_coarsest_grid_that_keeps_enough_cells() {
    let options = CurveOptions::default();
    for (spacing_mm, factor) in [(10.0f64, 4.0), (5.0, 4.0), (2.2, 8.0), (25.0, 1.0)] {
        let spacing_m = spacing_mm * 1e-3;
        let rows = (1.0 / spacing_m).round() as usize;
        let cols = (1.8 / spacing_m).round() as usize;
        let surface = Surface::flat(rows, cols, spacing_m).unwrap();
        let planned = planning_spacing_m(&surface, &options);
        assert!(
            (planned / (factor * spacing_m) - 1.0).abs() < 1e-12,
            "{spacing_mm} mm plans on {planned} m"
        );
    }
}

#[test]
fn a_plan_is_refused_for_another_surface() {
    let options = CurveOptions::default();
    let plan = plan_curve(&plate(64, 6), E_STAR, &options, &Monitor::none()).unwrap();
    for other in [plate(64, 7), plate(80, 6)] {
        match solve_planned(&other, &plan, &Monitor::none()) {
            Err(Error::InvalidParameter { name, .. }) => assert_eq!(name, "curve plan"),
            other => panic!("expected a refusal, got {other:?}"),
        }
    }
    let mut truncated = plan.clone();
    truncated.scaled_pressures.pop();
    assert!(matches!(
        solve_planned(&plate(64, 6), &truncated, &Monitor::none()),
        Err(Error::InvalidParameter { .. })
    ));
}

/// The plan runs on two chains of the planning grid whatever the thread count, so one thread
/// and two give the same plan to the last bit; the curve solves the same displacements, its
/// forces within the solver's tolerance of each other (one chain per core warm-starts
/// differently).
#[test]
fn the_plan_is_the_same_on_one_thread_and_on_two() {
    let options = CurveOptions::default();
    let monitor = Monitor::none();
    let surface = plate(64, 8);
    let on_threads = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| {
                let plan = plan_curve(&surface, E_STAR, &options, &monitor).unwrap();
                let run = solve_planned(&surface, &plan, &monitor).unwrap();
                (plan, run)
            })
    };
    let ((plan_1, run_1), (plan_2, run_2)) = (on_threads(1), on_threads(2));
    assert_eq!(bits(&plan_1.displacements_m), bits(&plan_2.displacements_m));
    for (a, b) in plan_1.scaled_pressures.iter().zip(&plan_2.scaled_pressures) {
        assert_eq!(bits(a), bits(b));
    }
    assert_eq!(plan_1.reports, plan_2.reports);
    assert_eq!(
        bits(run_1.curve.displacement_m()),
        bits(run_2.curve.displacement_m())
    );
    for (a, b) in run_1.curve.force_n().iter().zip(run_2.curve.force_n()) {
        assert!((a - b).abs() <= 1e-5 * b.abs(), "{a} vs {b}");
    }
}

/// The requested grid is softer than the planning grid, and the plan's end force (1 to 1.03
/// F_max there) fell below F_max on it in 6 of these 12 curves, each of which then needed an
/// extension solve. The end re-aimed on the requested grid lands it in the band without one.
#[test]
fn the_curve_ends_in_the_force_band_without_an_extension() {
    let options = CurveOptions::default();
    let monitor = Monitor::none();
    for profile in [PaperProfile::B, PaperProfile::C] {
        for seed in 1..=3 {
            for rows in [64, 100] {
                let surface = paper_profile(
                    profile,
                    seed,
                    rows,
                    rows * 9 / 5,
                    1.0 / rows as f64,
                    0.01,
                    1e-3,
                )
                .unwrap();
                let plan = plan_curve(&surface, E_STAR, &options, &monitor).unwrap();
                let run = solve_planned(&surface, &plan, &monitor).unwrap();
                let forces = run.curve.force_n();
                let case = format!("profile {profile:?}, seed {seed}, {rows} rows");
                assert_eq!(forces.len(), plan.displacements_m.len() + 1, "{case}");
                let end = forces[forces.len() - 1] / options.max_force_n;
                assert!((1.0..=1.03).contains(&end), "{case}: F_end / F_max = {end}");
            }
        }
    }
}
