//! The staged pipeline redoes exactly the stages a change invalidates: each stage that runs
//! records its timing, so the monitor's log says which ones ran.

use std::sync::Arc;

use super::*;
use crate::scenario::Damping;

/// A cheap scenario: a coarse grid and two drive levels.
fn coarse() -> Scenario {
    let mut s = Scenario::paper_reference();
    s.surface.grid_spacing_m = 0.05;
    s.drive_levels_pct = vec![10.0, 90.0];
    s.model.ground_damping_ratio = Damping::Value(0.2);
    s
}

/// The stages that ran for `request`, in order.
fn stages_run(pipeline: &mut Pipeline, request: &DynamicsRequest) -> Vec<String> {
    let monitor = Monitor::none().with_timings();
    pipeline
        .dynamics(request, &SpectraOptions::default(), &monitor)
        .unwrap();
    monitor.timings().into_iter().map(|t| t.stage).collect()
}

#[test]
fn a_first_request_runs_every_stage_and_a_repeat_none() {
    let s = coarse();
    let mut pipeline = Pipeline::new();
    let request = DynamicsRequest::of(&s);
    assert_eq!(
        stages_run(&mut pipeline, &request),
        ["surface", "curve", "fit", "damping", "levels", "spectra"]
    );
    assert!(stages_run(&mut pipeline, &request).is_empty());
}

#[test]
fn a_sweep_change_reuses_the_curve_and_the_fit() {
    let s = coarse();
    let mut pipeline = Pipeline::new();
    stages_run(&mut pipeline, &DynamicsRequest::of(&s));
    let mut longer = s.clone();
    longer.sweep.duration_s += 1.0;
    assert_eq!(
        stages_run(&mut pipeline, &DynamicsRequest::of(&longer)),
        ["damping", "levels", "spectra"]
    );
}

#[test]
fn a_new_level_runs_only_that_level_on_the_damped_model() {
    let s = coarse();
    let mut pipeline = Pipeline::new();
    let monitor = Monitor::none();
    let options = SpectraOptions::default();
    let first = pipeline
        .dynamics(&DynamicsRequest::of(&s), &options, &monitor)
        .unwrap();
    let levels = [10.0, 50.0];
    let request = DynamicsRequest::of(&s).at_levels(&levels);
    let logged = Monitor::none().with_timings();
    let second = pipeline.dynamics(&request, &options, &logged).unwrap();
    let ran: Vec<String> = logged.timings().into_iter().map(|t| t.stage).collect();
    assert_eq!(ran, ["levels", "spectra"]);
    assert!(Arc::ptr_eq(&first.damped, &second.damped));
    assert!(Arc::ptr_eq(&first.runs[0], &second.runs[0]), "10 % reused");
    assert_eq!(second.runs[1].level_pct, 50.0);
    assert!(Arc::ptr_eq(&first.spectra[0], &second.spectra[0]));
}

#[test]
fn the_staged_chain_gives_what_the_stage_functions_give() {
    let s = coarse();
    let monitor = Monitor::none();
    let (_, curve) = surface_and_curve(&s, &monitor).unwrap();
    let settings = DriveSettings::of(&s).unwrap();
    let fitted = fit_model(&s, &curve.curve).unwrap();
    let damped = damp_model(&fitted, DampingRule::of(&s), &settings, &monitor).unwrap();
    let runs = run_levels(&damped.model, &settings, &s.drive_levels_pct, &monitor).unwrap();
    let spectra = spectra_of_runs(&runs, &settings, &SpectraOptions::default()).unwrap();
    let staged = run_dynamics_once(
        &DynamicsRequest::of(&s),
        &SpectraOptions::default(),
        &monitor,
    )
    .unwrap();
    assert_eq!(staged.fitted, fitted);
    assert_eq!(staged.damped, damped);
    assert_eq!(staged.runs, runs);
    assert_eq!(staged.spectra, spectra);
}

#[test]
fn a_given_curve_is_its_own_basis_and_skips_the_contact_stages() {
    let s = coarse();
    let (_, curve) = surface_and_curve(&s, &Monitor::none()).unwrap();
    let mut pipeline = Pipeline::new();
    let given = DynamicsRequest::of(&s).on(Basis::Curve(Arc::new(curve.curve)));
    assert_eq!(
        stages_run(&mut pipeline, &given),
        ["fit", "damping", "levels", "spectra"]
    );
    assert_eq!(
        stages_run(&mut pipeline, &DynamicsRequest::of(&s))[..2],
        ["surface", "curve"],
        "a solved curve is another basis"
    );
}

#[test]
fn summaries_keep_what_the_runs_give_and_run_only_new_levels() {
    let s = coarse();
    let options = SpectraOptions::default();
    let full = run_dynamics_once(&DynamicsRequest::of(&s), &options, &Monitor::none()).unwrap();
    // Full runs are not kept: every summary must come from its own summary cache.
    let mut pipeline = Pipeline::with_capacity(Capacity {
        runs: 1,
        ..Capacity::default()
    });
    let first = pipeline
        .summaries(&DynamicsRequest::of(&s), &options, &Monitor::none())
        .unwrap();
    for ((summary, run), spectra) in first.levels.iter().zip(&full.runs).zip(&full.spectra) {
        assert_eq!(summary.level_pct, run.level_pct);
        assert_eq!(summary.decoupling, run.decoupling);
        assert_eq!(summary.acceleration_m_per_s2, run.acceleration_m_per_s2);
        assert_eq!(*summary.spectra, *spectra);
    }
    let levels = [90.0, 30.0];
    let logged = Monitor::none().with_timings();
    let request = DynamicsRequest::of(&s).at_levels(&levels);
    let second = pipeline.summaries(&request, &options, &logged).unwrap();
    let ran: Vec<String> = logged.timings().into_iter().map(|t| t.stage).collect();
    assert_eq!(ran, ["levels", "spectra"], "only 30 % ran");
    assert!(
        Arc::ptr_eq(&first.levels[1], &second.levels[0]),
        "90 % reused"
    );
    assert_eq!(second.levels[1].level_pct, 30.0);
}

/// The cheap scenario with its ground damping found automatically.
fn coarse_auto() -> Scenario {
    let mut s = coarse();
    s.model.ground_damping_ratio = Damping::Auto;
    s
}

#[test]
fn another_level_list_reuses_the_automatic_damping() {
    let s = coarse_auto();
    let mut pipeline = Pipeline::new();
    let monitor = Monitor::none();
    let options = SpectraOptions::default();
    let first = pipeline
        .dynamics(&DynamicsRequest::of(&s), &options, &monitor)
        .unwrap();
    let mut fewer = s.clone();
    fewer.drive_levels_pct = vec![10.0, 50.0];
    let logged = Monitor::none().with_timings();
    let second = pipeline
        .dynamics(&DynamicsRequest::of(&fewer), &options, &logged)
        .unwrap();
    let ran: Vec<String> = logged.timings().into_iter().map(|t| t.stage).collect();
    assert_eq!(
        ran,
        ["levels", "spectra"],
        "the damping is not searched again"
    );
    assert!(Arc::ptr_eq(&first.damped, &second.damped));
    assert!(Arc::ptr_eq(&first.runs[0], &second.runs[0]), "10 % reused");
    assert_eq!(second.damped.damping.search_level_pct, Some(90.0));
}

#[test]
fn the_search_level_redoes_an_automatic_damping_only() {
    let mut pipeline = Pipeline::new();
    let given = coarse();
    stages_run(&mut pipeline, &DynamicsRequest::of(&given));
    let mut given_elsewhere = given.clone();
    given_elsewhere.model.damping_search_level_pct = Some(50.0);
    assert!(
        stages_run(&mut pipeline, &DynamicsRequest::of(&given_elsewhere)).is_empty(),
        "a given damping does not depend on the search level"
    );
    let auto = coarse_auto();
    stages_run(&mut pipeline, &DynamicsRequest::of(&auto));
    let mut auto_elsewhere = auto.clone();
    auto_elsewhere.model.damping_search_level_pct = Some(50.0);
    assert_eq!(
        stages_run(&mut pipeline, &DynamicsRequest::of(&auto_elsewhere)),
        ["damping", "levels", "spectra"]
    );
}
