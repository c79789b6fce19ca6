//! The paper-reference calibration (docs/model.md#the-paper-reference-scenario, Fig. 7) and the
//! drive-level trends of Figs 5 and 7: the resonance falls with drive level, distortion and asymmetry grow, and a
//! decoupling run still finishes with finite numbers.

mod common;

use std::path::Path;

use vibrocontact::monitor::Monitor;
use vibrocontact::pipeline::{DynamicsRun, run_dynamics};
use vibrocontact::scenario::{Damping, ModelKind, Scenario};

fn run(scenario: &Scenario) -> DynamicsRun {
    run_dynamics(scenario, common::paper_curve(), &Monitor::none()).unwrap()
}

fn resonances(run: &DynamicsRun) -> Vec<f64> {
    run.spectra
        .iter()
        .map(|s| s.resonance.frequency_hz)
        .collect()
}

fn contact_preset() -> Scenario {
    Scenario::load(Path::new("presets/paper-reference-contact.ron")).unwrap()
}

#[test]
fn the_paper_reference_resonance_falls_from_60_to_44_hz() {
    let scenario = Scenario::paper_reference();
    assert_eq!(scenario.model.kind, ModelKind::Winkler);
    let result = run(&scenario);
    let f = resonances(&result);
    assert_eq!(scenario.drive_levels_pct[0], 10.0);
    assert_eq!(scenario.drive_levels_pct[8], 90.0);
    assert!((f[0] - 60.0).abs() <= 3.0, "10 %: {f:?}");
    assert!((f[8] - 44.0).abs() <= 3.0, "90 %: {f:?}");
    for w in f.windows(2) {
        assert!(w[1] <= w[0] + 0.5, "not falling: {f:?}");
    }
    let units = result.damped.model.unit_count();
    assert!((45..=55).contains(&units), "{units} units");
    // As the preset says: in contact at 10 %, decoupled for part of the sweep at 90 %.
    let low = &result.runs[0].decoupling;
    let high = &result.runs[8].decoupling;
    assert!(!low.decoupled && low.min_contact_force_n > 100e3, "{low:?}");
    assert!(
        high.decoupled && high.decoupled_time_s > 1.0 && high.max_separation_m > 1e-3,
        "{high:?}"
    );
    assert!(high.first_decoupled_frequency_hz.unwrap() < f[8]);
}

#[test]
fn halving_the_step_moves_the_resonance_by_less_than_a_tenth_of_a_hertz() {
    let mut scenario = Scenario::paper_reference();
    scenario.drive_levels_pct = vec![10.0, 90.0];
    let coarse = resonances(&run(&scenario));
    scenario.model.integration_steps_per_sample *= 2;
    let fine = resonances(&run(&scenario));
    for (a, b) in coarse.iter().zip(&fine) {
        assert!((a - b).abs() < 0.1, "{coarse:?} vs {fine:?}");
    }
}

#[test]
fn the_contact_preset_keeps_a_unit_in_contact_at_every_level() {
    let scenario = contact_preset();
    assert_eq!(scenario.model.ground_damping_ratio, Damping::Auto);
    let result = run(&scenario);
    let damping = result.damped.damping;
    assert!(damping.search.unwrap().contact_kept);
    assert!((0.05..=0.5).contains(&damping.value), "{damping:?}");
    for r in &result.runs {
        assert!(
            !r.decoupling.decoupled,
            "{} %: {:?}",
            r.level_pct, r.decoupling
        );
    }
    let f = resonances(&result);
    assert!((f[0] - 60.0).abs() <= 3.0, "{f:?}");
    // Kept in contact, the resonance falls by a few hertz only (58.0 Hz at 90 %).
    assert!(f[8] < f[0] && f[0] - f[8] < 5.0, "{f:?}");
    for w in f.windows(2) {
        assert!(w[1] <= w[0] + 0.5, "not falling: {f:?}");
    }
}

#[test]
fn the_single_spring_falls_much_less_than_the_winkler_model() {
    let mut scenario = Scenario::paper_reference();
    scenario.model.kind = ModelKind::SingleSpring;
    scenario.drive_levels_pct = vec![10.0, 50.0, 90.0];
    let result = run(&scenario);
    let damping = result.damped.damping;
    assert!(damping.automatic && damping.search.unwrap().contact_kept);
    assert_eq!(damping.search_level_pct, Some(100.0));
    let f = resonances(&result);
    assert!(f[0] - f[2] > 0.5 && f[0] - f[2] < 5.0, "{f:?}");
    assert!(result.runs.iter().all(|r| !r.decoupling.decoupled));
    // Fig. 5: distortion and the asymmetry of ẍ / L grow with drive level.
    let distortion: Vec<f64> = result
        .spectra
        .iter()
        .map(|s| s.distortion.overall)
        .collect();
    let asymmetry: Vec<f64> = result
        .spectra
        .iter()
        .map(|s| s.window.asymmetry.abs())
        .collect();
    assert!(
        distortion.windows(2).all(|w| w[1] > 1.5 * w[0]),
        "{distortion:?}"
    );
    assert!(
        asymmetry.windows(2).all(|w| w[1] > 1.5 * w[0]),
        "{asymmetry:?}"
    );
    assert!(
        distortion[0] < 0.02 && distortion[2] > 0.05,
        "{distortion:?}"
    );
}

#[test]
fn winkler_distortion_and_asymmetry_grow_with_drive_level() {
    let mut scenario = Scenario::paper_reference();
    scenario.drive_levels_pct = vec![10.0, 30.0, 90.0];
    let result = run(&scenario);
    let distortion: Vec<f64> = result
        .spectra
        .iter()
        .map(|s| s.distortion.overall)
        .collect();
    let asymmetry: Vec<f64> = result
        .spectra
        .iter()
        .map(|s| s.window.asymmetry.abs())
        .collect();
    assert!(
        distortion.windows(2).all(|w| w[1] > 1.5 * w[0]),
        "{distortion:?}"
    );
    assert!(
        asymmetry.windows(2).all(|w| w[1] > 1.5 * w[0]),
        "{asymmetry:?}"
    );
    // The distortion follows the sweep: at 90 % it is largest where the plate decouples.
    let d = &result.spectra[2].distortion;
    let peak = (0..d.total.len())
        .max_by(|&a, &b| d.total[a].total_cmp(&d.total[b]))
        .unwrap();
    assert!(
        (35.0..60.0).contains(&d.frequency_hz[peak]),
        "{}",
        d.frequency_hz[peak]
    );
    assert_eq!(d.orders, vec![2, 3, 4, 5]);
}

#[test]
fn a_fully_decoupling_run_finishes_and_says_when() {
    let mut scenario = Scenario::paper_reference();
    scenario.model.kind = ModelKind::SingleSpring;
    scenario.model.spring_damping_ns_per_m = Damping::Value(0.0);
    scenario.drive_levels_pct = vec![90.0];
    let result = run(&scenario);
    let r = &result.runs[0];
    let c = &r.decoupling;
    assert!(
        c.decoupled && c.episodes > 0 && c.decoupled_time_s > 0.0,
        "{c:?}"
    );
    assert!(c.first_decoupled_s.is_some_and(|t| t > 0.25 && t < 12.0));
    assert!(c.max_separation_m.is_finite() && c.max_separation_m > 0.0);
    assert_eq!(c.min_contact_force_n, 0.0);
    let series = [
        &r.drive_force_n,
        &r.displacement_m,
        &r.velocity_m_per_s,
        &r.acceleration_m_per_s2,
        &r.contact_force_n,
    ];
    assert!(series.iter().all(|s| s.iter().all(|v| v.is_finite())));
    let s = &result.spectra[0];
    assert!(s.transfer.amplitude_m_per_n.iter().all(|v| v.is_finite()));
    assert!(s.transfer.phase_deg.iter().all(|v| v.is_finite()));
    assert!(s.resonance.frequency_hz.is_finite() && s.distortion.overall.is_finite());
    assert!(s.window.asymmetry.is_finite());
}

/// Whether `a` and `b` agree to 1e-9 of their size.
fn same(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * a.abs().max(b.abs())
}

#[test]
fn a_levels_result_does_not_depend_on_the_other_levels_run() {
    let mut few = contact_preset();
    few.drive_levels_pct = vec![10.0, 50.0];
    let all = contact_preset();
    assert_eq!(all.drive_levels_pct.len(), 9);
    let (few_run, all_run) = (run(&few), run(&all));
    let (a, b) = (few_run.damped.damping, all_run.damped.damping);
    assert!(same(a.value, b.value), "{a:?} vs {b:?}");
    assert_eq!(
        (a.search_level_pct, b.search_level_pct),
        (Some(90.0), Some(90.0))
    );
    let (f_few, f_all) = (resonances(&few_run), resonances(&all_run));
    assert!(same(f_few[0], f_all[0]), "10 %: {f_few:?} vs {f_all:?}");
    assert!(same(f_few[1], f_all[4]), "50 %: {f_few:?} vs {f_all:?}");
}

#[test]
fn the_declared_search_level_moves_the_automatic_damping() {
    let mut scenario = contact_preset();
    scenario.drive_levels_pct = vec![10.0];
    let at_90 = run(&scenario).damped.damping;
    scenario.model.damping_search_level_pct = Some(50.0);
    let at_50 = run(&scenario).damped.damping;
    assert_eq!(at_50.search_level_pct, Some(50.0));
    assert!(at_50.search.unwrap().contact_kept);
    // Less drive needs less damping to keep a unit in contact (0.18 at 50 %, 0.47 at 90 %).
    assert!(at_50.value < 0.6 * at_90.value, "{at_50:?} vs {at_90:?}");
}
