//! The full vibrator and the radiating ground through the scenario and the pipeline
//! (docs/model.md#the-full-vibrator, docs/model.md#the-damping-report): presets without the new
//! fields keep the paper's models, an inconsistent static load is refused with the numbers, and
//! the stiffness check on the reference contact.

mod common;

use std::sync::Arc;

use vibrocontact::dynamics::VibratorModel;
use vibrocontact::monitor::Monitor;
use vibrocontact::pipeline::{
    Basis, DampingRule, DynamicModel, DynamicsRequest, Pipeline, fit_model,
};
use vibrocontact::scenario::{GroundDamping, ModelKind, Scenario, VibratorKind};

#[test]
fn presets_without_the_new_fields_keep_the_papers_models_and_write_no_new_fields() {
    let s = Scenario::paper_reference();
    assert_eq!(s.vibrator.kind, VibratorKind::PlateOnly);
    assert_eq!(s.ground.damping, GroundDamping::Calibrated);
    let ron = s.to_ron();
    assert!(
        !ron.contains("ground:") && !ron.contains("hold_down"),
        "{ron}"
    );
    assert!(matches!(DampingRule::of(&s), DampingRule::Value(z) if z == 0.18));
    let line = common::line(5e8);
    assert!(matches!(
        fit_model(&s, &line).unwrap().model,
        DynamicModel::Winkler(_)
    ));
    let mut spring = s.clone();
    spring.model.kind = ModelKind::SingleSpring;
    assert!(matches!(
        fit_model(&spring, &line).unwrap().model,
        DynamicModel::SingleSpring(_)
    ));
}

#[test]
fn a_static_load_lighter_than_plate_and_reaction_mass_is_refused_with_the_numbers() {
    let mut s = Scenario::paper_reference();
    s.vibrator.kind = VibratorKind::Full;
    s.vibrator.plate_mass_kg = 2000.0;
    s.loads.static_force_n = 50e3;
    let err = s.validate().unwrap_err().to_string();
    assert!(err.contains("loads.static_force_n = 50000"), "{err}");
    assert!(err.contains("plate and reaction mass, 58.8 kN"), "{err}");
    s.vibrator.kind = VibratorKind::PlateOnly;
    s.validate().unwrap();
}

#[test]
fn the_stiffness_check_on_the_reference_contact() {
    let mut s = Scenario::paper_reference();
    s.model.kind = ModelKind::SingleSpring;
    s.vibrator.kind = VibratorKind::Full;
    s.ground.damping = GroundDamping::Radiation;
    let curve = Arc::new(common::paper_curve().clone());
    let request = DynamicsRequest::of(&s).on(Basis::Curve(curve));
    let (_, damped, _) = Pipeline::new().damped(&request, &Monitor::none()).unwrap();
    assert!(matches!(
        damped.model,
        DynamicModel::Vibrator(VibratorModel::Series(_))
    ));
    let d = damped.damping;
    let k_h = d.flat_punch_stiffness_n_per_m.unwrap();
    // Lysmer 5.5e8, the curve's tangent at 320 kN 5.1e8, the flat punch on the 5 mm grid 5.7e8.
    assert!((d.lysmer_stiffness_n_per_m / 5.505e8 - 1.0).abs() < 1e-3);
    assert!(
        (d.tangent_stiffness_n_per_m / 5.12e8 - 1.0).abs() < 0.01,
        "{d:?}"
    );
    assert!((k_h / 5.71e8 - 1.0).abs() < 0.01, "{d:?}");
    assert!(d.tangent_stiffness_n_per_m < d.lysmer_stiffness_n_per_m);
    assert!(d.lysmer_stiffness_n_per_m < k_h);
    // ζ = C / (2 √(k_t M_b)) with Lysmer's dashpot.
    let zeta = d.dashpot_ns_per_m / (2.0 * (d.tangent_stiffness_n_per_m * 2200.0).sqrt());
    assert!((d.system_damping_ratio - zeta).abs() < 1e-12);
    assert_eq!(d.choice, "radiation");
}
