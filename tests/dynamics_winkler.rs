//! The Winkler fit of docs/model.md#winkler-multispring on the paper-reference curve: accuracy
//! over the visited loads, the unit set's bookkeeping, the file round trip and the automatic damping.

mod common;

use vibrocontact::dynamics::files::{read_units_csv, write_units_csv};
use vibrocontact::dynamics::winkler::{fit_units, static_force_n};
use vibrocontact::dynamics::{RunOptions, Winkler, WinklerFit, WinklerFitOptions, run_level};
use vibrocontact::monitor::Monitor;
use vibrocontact::pipeline::{DampingRule, DriveSettings, damp_model, fit_model};
use vibrocontact::scenario::{Damping, Scenario};

const PLATE_MASS_KG: f64 = 2200.0;

fn paper_fit() -> WinklerFit {
    fit_units(
        common::paper_curve(),
        &WinklerFitOptions::new(0.034, 3.0, PLATE_MASS_KG, 320e3, 275e3),
    )
    .unwrap()
}

#[test]
fn the_fit_reproduces_the_curve_over_the_visited_loads() {
    let curve = common::paper_curve();
    let fit = paper_fit();
    assert_eq!(fit.load_range_n, [45e3, 595e3]);
    let mut worst: f64 = 0.0;
    for k in 0..=200 {
        let load = 45e3 + 550e3 * k as f64 / 200.0;
        let d = curve.displacement_at(load);
        worst = worst.max((static_force_n(&fit.units, d) / curve.force_at(d) - 1.0).abs());
    }
    assert!(worst < 0.02, "worst fit error {worst}");
    assert!(fit.max_relative_error < 0.02 && fit.rms_relative_error <= fit.max_relative_error);
    assert!(
        (worst - fit.max_relative_error).abs() < 0.002,
        "{worst} vs {fit:?}"
    );
}

#[test]
fn units_share_the_plate_mass_and_split_the_unit_stiffness() {
    let fit = paper_fit();
    let n = fit.units.len();
    assert!((45..=55).contains(&n), "{n} units");
    let total_mass: f64 = fit.units.iter().map(|u| u.mass_kg).sum();
    assert!((total_mass / PLATE_MASS_KG - 1.0).abs() < 1e-12);
    assert!(fit.units.windows(2).all(|w| w[1].gap_m >= w[0].gap_m));
    assert_eq!(fit.units[0].gap_m, 0.0);
    let k_e = 0.034 * fit.min_tangent_stiffness_n_per_m;
    for u in &fit.units {
        assert!((u.static_stiffness_n_per_m() / k_e - 1.0).abs() < 1e-12);
        assert!((u.k_contact_n_per_m / u.k_ground_n_per_m - 3.0).abs() < 1e-12);
    }
    // The smallest tangent stiffness over 45-595 kN is at the low end of a stiffening curve.
    let curve = common::paper_curve();
    let at_low_end = curve.stiffness_at(curve.displacement_at(45e3));
    assert!((fit.min_tangent_stiffness_n_per_m / at_low_end - 1.0).abs() < 0.01);
}

#[test]
fn a_unit_set_written_and_read_back_runs_identically() {
    let fit = paper_fit();
    let model = Winkler::new(PLATE_MASS_KG, 320e3, &fit.units)
        .unwrap()
        .with_damping_ratio(0.18)
        .unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("units.csv");
    let mut text = Vec::new();
    write_units_csv(&mut text, &model.units()).unwrap();
    std::fs::write(&path, text).unwrap();
    let back = Winkler::new(PLATE_MASS_KG, 320e3, &read_units_csv(&path).unwrap()).unwrap();
    assert_eq!(back, model);
    let settings = DriveSettings::of(&Scenario::paper_reference()).unwrap();
    let drive = settings.drive(70.0).unwrap();
    let options = RunOptions::default();
    let a = run_level(&model, &drive, &options, &Monitor::none()).unwrap();
    let b = run_level(&back, &drive, &options, &Monitor::none()).unwrap();
    assert_eq!(a, b);
}

#[test]
fn automatic_ground_damping_just_keeps_one_unit_in_contact() {
    let mut scenario = Scenario::paper_reference();
    scenario.model.ground_damping_ratio = Damping::Auto;
    scenario.drive_levels_pct = vec![30.0, 90.0];
    let settings = DriveSettings::of(&scenario).unwrap();
    let fitted = fit_model(&scenario, common::paper_curve()).unwrap();
    let damped = damp_model(
        &fitted,
        DampingRule::of(&scenario),
        &settings,
        &Monitor::none(),
    )
    .unwrap();
    let search = damped.damping.search.unwrap();
    assert!(search.contact_kept && damped.damping.automatic);
    assert_eq!(damped.damping.search_level_pct, Some(90.0));
    let ratio = damped.damping.value;
    assert!((0.3..1.0).contains(&ratio), "{ratio}");
    let vibrocontact::pipeline::DynamicModel::Winkler(model) = &fitted.model else {
        panic!("a Winkler model");
    };
    let drive = settings.drive(90.0).unwrap();
    let run = |z: f64| {
        run_level(
            &model.with_damping_ratio(z).unwrap(),
            &drive,
            &settings.run,
            &Monitor::none(),
        )
        .unwrap()
        .decoupling
    };
    let at = run(ratio);
    assert!(!at.decoupled && at.min_contact_force_n > 0.0, "{at:?}");
    let below = run(0.97 * ratio);
    assert!(below.decoupled && below.decoupled_time_s > 0.0, "{below:?}");
}

#[test]
fn bad_fit_parameters_name_themselves() {
    let curve = common::paper_curve();
    let err = |options: WinklerFitOptions| fit_units(curve, &options).unwrap_err().to_string();
    let e = err(WinklerFitOptions::new(1e-5, 3.0, 2200.0, 320e3, 275e3));
    assert!(
        e.contains("model.unit_stiffness_fraction") && e.contains("[0.001, 1]"),
        "{e}"
    );
    let e = err(WinklerFitOptions::new(0.03, 0.0, 2200.0, 320e3, 275e3));
    assert!(e.contains("model.contact_to_ground_stiffness_ratio"), "{e}");
    let e = err(WinklerFitOptions::new(0.03, 3.0, -1.0, 320e3, 275e3));
    assert!(
        e.contains("vibrator.plate_mass_kg") && e.contains("> 0"),
        "{e}"
    );
    // A drive far above the static load visits loads down to zero, where the rough curve has
    // almost no stiffness: the fraction would need more units than allowed.
    let e = err(WinklerFitOptions::new(1e-3, 3.0, 2200.0, 100e3, 275e3));
    assert!(e.contains("at most 5000 units"), "{e}");
    let e = Winkler::new(2200.0, 0.0, &paper_fit().units)
        .unwrap_err()
        .to_string();
    assert!(e.contains("loads.static_force_n"), "{e}");
}
