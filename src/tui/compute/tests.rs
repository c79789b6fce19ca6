//! The explorer's job on real (coarse) scenarios: what each pass sends, and what a change
//! reuses.

use std::cell::RefCell;

use vibrocontact::contact::compute_curve;
use vibrocontact::monitor::Monitor;
use vibrocontact::pipeline::{curve_options, stage};
use vibrocontact::scenario::Scenario;

use super::{Cache, compute, curve_points, preview_level_count, preview_levels};
use crate::tui::results::{Results, ViewSettings};

/// The paper reference on a 10 mm grid: a preview at 20 mm, then the full pass.
fn with_preview() -> Scenario {
    let mut s = Scenario::paper_reference();
    s.surface.grid_spacing_m = 0.01;
    s.drive_levels_pct = vec![10.0, 30.0, 50.0, 70.0, 90.0];
    s
}

/// Every publish of one request of `s`, with the pipeline stages that ran.
fn publishes(s: &Scenario, cache: &mut Cache) -> (Vec<Results>, Vec<String>) {
    let sent = RefCell::new(Vec::new());
    let monitor = Monitor::none().with_timings();
    compute(
        s,
        &ViewSettings::default(),
        1,
        &monitor,
        cache,
        &|| false,
        &|r| sent.borrow_mut().push(r),
    )
    .expect("the scenario computes");
    let stages = monitor.timings().into_iter().map(|t| t.stage).collect();
    (sent.into_inner(), stages)
}

#[test]
fn signatures_and_fig_8_come_with_the_full_pass_only() {
    let s = with_preview();
    let (sent, _) = publishes(&s, &mut Cache::default());
    let previews: Vec<&Results> = sent
        .iter()
        .filter(|r| !r.curve_resolution.is_full())
        .collect();
    assert!(
        previews
            .iter()
            .any(|r| r.spectra.len() == preview_level_count()),
        "the preview's levels were sent"
    );
    for r in &previews {
        assert!(r.signatures.is_none() && r.field_spectra.is_empty());
    }
    let last = sent.last().expect("results");
    assert!(last.curve_resolution.is_full());
    let signatures = last
        .signatures
        .as_ref()
        .expect("the full pass's signatures");
    assert_eq!(signatures.levels.len(), s.drive_levels_pct.len());
    assert_eq!(last.field_spectra.len(), s.drive_levels_pct.len());
    // The full spectra are on screen before the signatures are computed.
    let first_full = sent
        .iter()
        .position(|r| r.dynamics_resolution.is_some_and(|d| d.is_full()))
        .expect("the full spectra");
    assert!(sent[first_full].signatures.is_none());
}

#[test]
fn a_roughness_change_reuses_the_flat_plate_reference() {
    let mut s = Scenario::paper_reference();
    s.surface.grid_spacing_m = 0.02;
    let mut cache = Cache::default();
    let (first, stages) = publishes(&s, &mut cache);
    let punches = |stages: &[String]| stages.iter().filter(|t| *t == stage::FLAT_PUNCH).count();
    assert_eq!(punches(&stages), 1, "solved once: {stages:?}");
    s.surface.max_height_m *= 1.1;
    let (second, stages) = publishes(&s, &mut cache);
    assert!(stages.iter().any(|t| t == stage::CURVE), "a new curve");
    assert_eq!(
        punches(&stages),
        0,
        "the same grid's flat plate: {stages:?}"
    );
    let (a, b) = (&first[0].flat, &second[0].flat);
    // The same stiffness over the new curve's force range: the line's slope is unchanged.
    let slope = |line: &[(f64, f64)]| line[1].1 / line[1].0;
    assert!((slope(a) - slope(b)).abs() <= 1e-12 * slope(a));
}

#[test]
fn the_preview_runs_the_extreme_levels_and_for_three_the_middle_one() {
    let levels = [50.0, 10.0, 90.0, 30.0, 70.0, 20.0, 40.0, 60.0, 80.0];
    assert_eq!(preview_levels(&levels, 2), [10.0, 90.0]);
    assert_eq!(preview_levels(&levels, 3), [10.0, 50.0, 90.0]);
    assert_eq!(preview_levels(&levels[..4], 3), [10.0, 50.0, 90.0]);
    assert_eq!(preview_levels(&levels[..2], 3), [50.0, 10.0]);
    assert!((2..=3).contains(&preview_level_count()));
}

#[test]
fn the_preview_is_the_full_passs_plan_and_the_full_curve_is_solved_from_it() {
    let s = with_preview();
    let mut cache = Cache::default();
    let (sent, _) = publishes(&s, &mut cache);
    let none = Monitor::none();
    // Both are cached now: neither call solves anything.
    let plan = cache
        .pipeline
        .planned_curve(&s, &none)
        .expect("the kept plan");
    let full = cache.pipeline.curve(&s, &none).expect("the cached curve");
    // The preview: the 10 mm surface coarsened x4, its curve the plan's points.
    let preview = sent
        .iter()
        .find(|r| !r.curve_resolution.is_full())
        .expect("a preview");
    assert_eq!(preview.curve_resolution.label(), "preview 40 mm");
    assert_eq!(preview.curve, curve_points(&plan.run));
    let map = sent
        .iter()
        .filter(|r| !r.curve_resolution.is_full())
        .find_map(|r| r.contact_map.as_ref())
        .expect("the preview's contact map");
    assert_eq!(
        (map.rows, map.cols),
        (plan.surface.rows(), plan.surface.cols())
    );
    assert_eq!(
        (plan.surface.rows() * 4, plan.surface.cols() * 4),
        (full.surface.rows(), full.surface.cols())
    );
    // The full pass solved from that plan (its planning grid's statistics, wall time
    // included, are the plan's) and its curve is compute_curve's to the last bit.
    assert_eq!(full.run.levels[0], plan.run.levels[0]);
    let reference = compute_curve(
        &full.surface,
        full.contact_modulus_pa,
        &curve_options(&s),
        &none,
    )
    .expect("the reference curve");
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    let (a, b) = (&full.run.curve, &reference.curve);
    assert_eq!(bits(a.displacement_m()), bits(b.displacement_m()));
    assert_eq!(bits(a.force_n()), bits(b.force_n()));
    let last = sent.last().expect("results");
    assert_eq!(last.curve, curve_points(&full.run));
}
