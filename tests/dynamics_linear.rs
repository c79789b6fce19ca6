//! The dynamics pipeline against exact linear results: a straight-line curve makes the single
//! spring a damped linear oscillator (docs/model.md#single-nonlinear-spring and #spectra), and
//! both models must sit still at their static equilibrium under zero drive.

mod common;

use vibrocontact::dynamics::winkler::fit_units;
use vibrocontact::dynamics::{
    ContactModel, Drive, RunOptions, SingleSpring, Sweep, Winkler, WinklerFitOptions, run_level,
};
use vibrocontact::monitor::Monitor;
use vibrocontact::scenario::SweepSpec;
use vibrocontact::spectra::{SpectraOptions, level_spectra};

const MASS_KG: f64 = 2000.0;
const STIFFNESS_N_PER_M: f64 = 4e8;
const DAMPING_RATIO: f64 = 0.02;

/// A 2-80 Hz sweep: low enough that the lowest bins are quasistatic.
fn wide_sweep() -> Sweep {
    Sweep::new(&SweepSpec {
        start_hz: 2.0,
        end_hz: 80.0,
        duration_s: 12.0,
        taper_s: 0.25,
        tail_s: 1.0,
        sample_rate_hz: 2000.0,
    })
    .unwrap()
}

fn oscillator() -> SingleSpring {
    let c = DAMPING_RATIO * 2.0 * (STIFFNESS_N_PER_M * MASS_KG).sqrt();
    SingleSpring::new(common::line(STIFFNESS_N_PER_M), MASS_KG, 1e5, c).unwrap()
}

#[test]
fn a_straight_line_curve_is_the_exact_damped_oscillator() {
    let model = oscillator();
    let sweep = wide_sweep();
    let drive = Drive::with_amplitude(sweep, 1.0, 1e3).unwrap();
    let run = run_level(&model, &drive, &RunOptions::default(), &Monitor::none()).unwrap();
    assert!(!run.decoupling.decoupled);
    let spectra = level_spectra(&run, &sweep, &SpectraOptions::default()).unwrap();
    let natural_hz = (STIFFNESS_N_PER_M / MASS_KG).sqrt() / (2.0 * std::f64::consts::PI);
    let pick = spectra.resonance.frequency_hz;
    assert!((pick - natural_hz).abs() < 0.2, "{pick} vs {natural_hz}");
    // Lowest bins of the band: |H| = 1/k (the exact |H| differs from it by 0.2 % at 3 Hz).
    let t = &spectra.transfer;
    let low: Vec<usize> = (0..t.frequency_hz.len())
        .filter(|&k| t.frequency_hz[k] <= 3.0)
        .collect();
    assert!(!low.is_empty());
    for &k in &low {
        let error = t.amplitude_m_per_n[k] * STIFFNESS_N_PER_M - 1.0;
        assert!(error.abs() < 0.01, "{} Hz: {error}", t.frequency_hz[k]);
    }
    // And the whole band against 1 / (k − m ω² + i c ω).
    let c = model.damping_ns_per_m();
    let mut worst: f64 = 0.0;
    for k in 0..t.frequency_hz.len() {
        let w = 2.0 * std::f64::consts::PI * t.frequency_hz[k];
        let re = STIFFNESS_N_PER_M - MASS_KG * w * w;
        let exact = 1.0 / (re * re + (c * w).powi(2)).sqrt();
        worst = worst.max((t.amplitude_m_per_n[k] / exact - 1.0).abs());
    }
    assert!(worst < 0.01, "worst relative error of |H| {worst}");
}

/// Largest |x − x_s| / x_s over a zero-drive run, and the contact force error at t = 0.
fn stillness<M: ContactModel>(model: &M) -> (f64, f64) {
    let drive = Drive::silent(wide_sweep());
    let run = run_level(model, &drive, &RunOptions::default(), &Monitor::none()).unwrap();
    let xs = run.static_displacement_m;
    let drift = run
        .displacement_m
        .iter()
        .fold(0.0_f64, |m, x| m.max((x - xs).abs() / xs));
    let force_error = (run.contact_force_n[0] / model.static_force_n() - 1.0).abs();
    assert!(!run.decoupling.decoupled);
    (drift, force_error)
}

#[test]
fn both_models_start_in_static_equilibrium_and_stay_there() {
    let curve = common::paper_curve();
    let spring = SingleSpring::new(curve.clone(), 2200.0, 320e3, 0.0).unwrap();
    let (drift, force_error) = stillness(&spring);
    assert!(
        force_error < 1e-9,
        "single spring: contact force error {force_error}"
    );
    assert!(drift < 1e-9, "single spring drifts by {drift}");
    let fit = fit_units(
        curve,
        &WinklerFitOptions::new(0.034, 3.0, 2200.0, 320e3, 275e3),
    )
    .unwrap();
    let winkler = Winkler::new(2200.0, 320e3, &fit.units).unwrap();
    assert!(winkler.static_displacement_m() > 0.0);
    let (drift, force_error) = stillness(&winkler.with_damping_ratio(0.0).unwrap());
    assert!(
        force_error < 1e-9,
        "Winkler: contact force error {force_error}"
    );
    assert!(drift < 1e-9, "Winkler drifts by {drift}");
}
