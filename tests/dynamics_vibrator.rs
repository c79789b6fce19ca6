//! The full vibrator and the radiating ground against exact results
//! (docs/model.md#exact-solutions): the linear 3-body frequency response, Lysmer's oscillator,
//! the weighted-sum identity and the energy balance of a whole sweep.

mod common;

use std::f64::consts::PI;

use realfft::num_complex::Complex64;
use vibrocontact::contact::ForceDisplacement;
use vibrocontact::dynamics::winkler::fit_units;
use vibrocontact::dynamics::{
    Bodies, ContactModel, Drive, EnergyModel, FullVibratorSpec, GroundImpedance, HoldDown,
    LevelRun, Radiation, RunOptions, SeriesGround, SingleSpring, Support, Vibrator, Winkler,
    WinklerFitOptions, energy_balance, run_level,
};
use vibrocontact::material::Material;
use vibrocontact::monitor::Monitor;
use vibrocontact::spectra::{SpectraOptions, level_spectra};

use common::paper_sweep;

const PLATE_KG: f64 = 2000.0;
const STATIC_N: f64 = 320e3;

fn full(hold_down: HoldDown) -> Bodies {
    Bodies::full(PLATE_KG, STATIC_N, &FullVibratorSpec::typical(hold_down)).unwrap()
}

/// A stiffening curve F = a d^1.5 to 2.5 mm (tangent 5e8 N/m at 2.5 mm), finely sampled.
fn stiffening_curve() -> ForceDisplacement {
    let a = 5e8 / (1.5 * 2.5e-3_f64.sqrt());
    let d: Vec<f64> = (0..=50).map(|k| k as f64 * 5e-5).collect();
    let f = d.iter().map(|d| a * d.powf(1.5)).collect();
    ForceDisplacement::new(d, f, vec![]).unwrap()
}

fn reference_ground() -> GroundImpedance {
    GroundImpedance::new(&Material::REFERENCE_SOIL, 1800.0, 1.8).unwrap()
}

/// The stiffening curve in series with a flat-punch ground of 6e8 N/m and Lysmer's dashpot.
fn series() -> SeriesGround {
    let z = reference_ground();
    SeriesGround::new(
        &stiffening_curve(),
        6e8,
        z.dashpot_ns_per_m(Radiation::Lysmer),
        0.0,
        STATIC_N,
    )
    .unwrap()
}

/// Winkler units fitted to the stiffening curve, on a ground radiating as Wolf's cone.
fn radiating_units() -> Winkler {
    let options = WinklerFitOptions::new(0.05, 3.0, PLATE_KG, STATIC_N, 275e3);
    let fit = fit_units(&stiffening_curve(), &options).unwrap();
    let z = reference_ground();
    Winkler::new(PLATE_KG, STATIC_N, &fit.units)
        .unwrap()
        .with_radiation(
            z.dashpot_ns_per_m(Radiation::WolfCone),
            z.trapped_mass_kg(Radiation::WolfCone),
        )
        .unwrap()
}

fn sweep_run<M: ContactModel>(model: &M, amplitude_n: f64) -> LevelRun {
    let drive = Drive::with_amplitude(paper_sweep(), 50.0, amplitude_n).unwrap();
    run_level(model, &drive, &RunOptions::default(), &Monitor::none()).unwrap()
}

/// X_b / F_a of the linear 3-body system: plate on k ∥ c, reaction mass on (k_rs, c_rs) to the
/// plate with the actuator force between them, vehicle on (k_iso, c_iso) to the plate.
fn three_body_response(bodies: &Bodies, k: f64, c: f64, f_hz: f64) -> Complex64 {
    let w = 2.0 * PI * f_hz;
    let i = Complex64::new(0.0, 1.0);
    let r = bodies.reaction.unwrap();
    let v = bodies.vehicle.unwrap();
    let link = |s: f64, d: f64| Complex64::new(s, w * d);
    let z_r = link(r.stiffness_n_per_m, r.damping_ns_per_m);
    let z_v = link(v.stiffness_n_per_m, v.damping_ns_per_m);
    let own = |m: f64, z: Complex64| z - m * w * w;
    // Reaction: (z_r − M_r ω²) X_r − z_r X_b = −F; vehicle: (z_v − M_v ω²) X_v − z_v X_b = 0.
    let x_r_of_xb = z_r / own(r.mass_kg, z_r);
    let x_r_of_f = -1.0 / own(r.mass_kg, z_r);
    let x_v_of_xb = z_v / own(v.mass_kg, z_v);
    // Plate: (k + i ω c + z_r + z_v − M_b ω²) X_b − z_r X_r − z_v X_v = F.
    let plate = k + i * w * c + z_r + z_v - bodies.plate_mass_kg * w * w;
    let lhs = plate - z_r * x_r_of_xb - z_v * x_v_of_xb;
    (1.0 + z_r * x_r_of_f) / lhs
}

#[test]
fn a_linear_full_vibrator_has_the_closed_form_three_body_response() {
    let k = 4e8;
    let c = 0.15 * 2.0 * (k * PLATE_KG).sqrt();
    let spring = SingleSpring::new(common::line(k), PLATE_KG, STATIC_N, c).unwrap();
    let bodies = full(HoldDown::AirBags);
    let model = Vibrator::new(bodies, spring).unwrap();
    let run = sweep_run(&model, 10e3);
    assert!(!run.decoupling.decoupled);
    let spectra = level_spectra(&run, &paper_sweep(), &SpectraOptions::default()).unwrap();
    let t = &spectra.transfer;
    let mut worst: f64 = 0.0;
    for (j, &f) in t.frequency_hz.iter().enumerate() {
        if !(10.0..=75.0).contains(&f) {
            continue;
        }
        let exact = three_body_response(&bodies, k, c, f);
        let simulated = Complex64::from_polar(t.amplitude_m_per_n[j], t.phase_deg[j].to_radians());
        worst = worst.max((simulated - exact).norm() / exact.norm());
    }
    assert!(worst < 5e-3, "worst relative error of H {worst}");
}

/// Frequencies of the largest |H| and of its two half-power points, in Hz, by linear
/// interpolation between the bins.
fn peak_and_half_power(f: &[f64], h: &[f64]) -> (f64, f64, f64) {
    let (k, &max) = h
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.total_cmp(b.1))
        .unwrap();
    let level = max / 2.0_f64.sqrt();
    let cross = |j: usize, i: usize| f[j] + (level - h[j]) / (h[i] - h[j]) * (f[i] - f[j]);
    let low = (1..=k).rev().find(|&j| h[j - 1] < level).unwrap();
    let high = (k..h.len() - 1).find(|&j| h[j + 1] < level).unwrap();
    // Parabola through the three bins around the peak.
    let (a, b, cc) = (h[k - 1], h[k], h[k + 1]);
    let shift = 0.5 * (a - cc) / (a - 2.0 * b + cc);
    let peak = f[k] + shift * (f[k + 1] - f[k]);
    (peak, cross(low - 1, low), cross(high + 1, high))
}

#[test]
fn a_rigid_mass_on_lysmers_spring_and_dashpot_has_the_closed_form_peak_and_width() {
    // A mass of a whole vibrator, 30 t, so that the radiation damping leaves a peak (ζ ≈ 0.19).
    let mass_kg = 30e3;
    let z = reference_ground();
    let (k, c) = (z.lysmer_stiffness_n_per_m, z.lysmer_dashpot_ns_per_m);
    let model = SingleSpring::new(common::line(k), mass_kg, 3e5, c).unwrap();
    let run = sweep_run(&model, 1e4);
    let spectra = level_spectra(&run, &paper_sweep(), &SpectraOptions::default()).unwrap();
    let t = &spectra.transfer;
    let (peak, low, high) = peak_and_half_power(&t.frequency_hz, &t.amplitude_m_per_n);
    // |H|² = 1 / ((K − M ω²)² + (C ω)²): the peak at ω_n √(1 − 2ζ²), and the half-power
    // frequencies the roots of M² ω⁴ + (C² − 2KM) ω² + K² − 2 D_min = 0.
    let zeta = c / (2.0 * (k * mass_kg).sqrt());
    let wn = (k / mass_kg).sqrt();
    let wp = wn * (1.0 - 2.0 * zeta * zeta).sqrt();
    let d_min = (k - mass_kg * wp * wp).powi(2) + (c * wp).powi(2);
    let (qa, qb, qc) = (
        mass_kg * mass_kg,
        c * c - 2.0 * k * mass_kg,
        k * k - 2.0 * d_min,
    );
    let root = (qb * qb - 4.0 * qa * qc).sqrt();
    let w_low = ((-qb - root) / (2.0 * qa)).sqrt();
    let w_high = ((-qb + root) / (2.0 * qa)).sqrt();
    let hz = |w: f64| w / (2.0 * PI);
    assert!(
        (peak / hz(wp) - 1.0).abs() < 0.01,
        "peak {peak} vs {}",
        hz(wp)
    );
    let width = high - low;
    let exact_width = hz(w_high) - hz(w_low);
    assert!(
        (width / exact_width - 1.0).abs() < 0.01,
        "half-power width {width} vs {exact_width} Hz"
    );
}

/// max |a| over the run, against the peak of |b|.
fn worst_relative(a: &[f64], b: &[f64]) -> f64 {
    let peak = |v: &[f64]| v.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    peak(a) / peak(b)
}

/// F_c − F_s − F_ws, and the dynamic contact force F_c − F_s, of a run.
fn identity_terms(run: &LevelRun) -> (Vec<f64>, Vec<f64>) {
    let dynamic: Vec<f64> = run
        .contact_force_n
        .iter()
        .map(|c| c - run.static_force_n)
        .collect();
    let missed = dynamic
        .iter()
        .zip(&run.forces.weighted_sum_force_n)
        .map(|(d, ws)| d - ws)
        .collect();
    (missed, dynamic)
}

fn check_identity<G: Support + Clone>(support: G) {
    // Constant-force hold-down: the weighted sum is the dynamic contact force.
    let model = Vibrator::new(full(HoldDown::ConstantForce), support.clone()).unwrap();
    let run = sweep_run(&model, 200e3);
    let (missed, dynamic) = identity_terms(&run);
    let error = worst_relative(&missed, &dynamic);
    assert!(error < 1e-9, "constant force: {error}");
    // Air bags: the difference is the dynamic isolation force.
    let model = Vibrator::new(full(HoldDown::AirBags), support).unwrap();
    let run = sweep_run(&model, 200e3);
    let (missed, dynamic) = identity_terms(&run);
    let isolation = &run.forces.isolation_force_n;
    let gap: Vec<f64> = missed.iter().zip(isolation).map(|(m, i)| m - i).collect();
    let error = worst_relative(&gap, &dynamic);
    assert!(error < 1e-9, "air bags: {error}");
    assert!(
        isolation.iter().any(|i| i.abs() > 1.0),
        "the air bags pass force"
    );
}

#[test]
fn the_weighted_sum_is_the_dynamic_contact_force_less_the_isolation_force() {
    check_identity(series());
    check_identity(radiating_units());
}

fn check_energy<M: ContactModel + EnergyModel>(model: &M, amplitude_n: f64) {
    let drive = Drive::with_amplitude(paper_sweep(), 50.0, amplitude_n).unwrap();
    let balance = energy_balance(model, &drive, &RunOptions::default()).unwrap();
    assert!(balance.actuator_work_j > 0.0 && balance.dissipated_j > 0.0);
    assert!(
        balance.relative_residual().abs() < 1e-3,
        "{balance:?}: residual {}",
        balance.relative_residual()
    );
}

#[test]
fn the_actuators_work_is_dissipated_or_stored() {
    check_energy(
        &Vibrator::new(full(HoldDown::AirBags), series()).unwrap(),
        200e3,
    );
    check_energy(
        &Vibrator::new(full(HoldDown::AirBags), radiating_units()).unwrap(),
        250e3,
    );
    let spring = SingleSpring::new(stiffening_curve(), PLATE_KG, STATIC_N, 2e5).unwrap();
    check_energy(
        &Vibrator::new(Bodies::plate_only(PLATE_KG, STATIC_N).unwrap(), spring).unwrap(),
        250e3,
    );
}

#[test]
fn the_force_into_the_ground_differs_from_the_contact_force_by_the_ground_inertia() {
    let units = radiating_units();
    let model = Vibrator::new(full(HoldDown::AirBags), units).unwrap();
    let run = sweep_run(&model, 100e3);
    let report = vibrocontact::dynamics::level_forces(&run, 0.05).unwrap();
    // The ground masses (Σ m_i = M_b + ΔM) move with the plate: a few % of the drive.
    assert!(report.ground_minus_contact.rms_n > 0.0);
    assert!(report.reaction_stroke_peak_m > 0.0 && report.vehicle_peak_m > 0.0);
}

/// Largest |a − b| over the largest |b|.
fn series_gap(a: &[f64], b: &[f64]) -> f64 {
    let peak = b.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    a.iter()
        .zip(b)
        .fold(0.0_f64, |m, (x, y)| m.max((x - y).abs()))
        / peak
}

#[test]
fn the_plate_alone_on_a_support_is_the_papers_model() {
    // The bodies written once (`Vibrator`) with the plate only reproduce the paper's models.
    let plate = Bodies::plate_only(PLATE_KG, STATIC_N).unwrap();
    let spring = SingleSpring::new(stiffening_curve(), PLATE_KG, STATIC_N, 3e5).unwrap();
    let mounted = sweep_run(&Vibrator::new(plate, spring.clone()).unwrap(), 250e3);
    let alone = sweep_run(&spring, 250e3);
    assert!(series_gap(&mounted.displacement_m, &alone.displacement_m) < 1e-12);
    assert!(series_gap(&mounted.contact_force_n, &alone.contact_force_n) < 1e-12);
    let units = radiating_units();
    let mounted = sweep_run(&Vibrator::new(plate, units.clone()).unwrap(), 250e3);
    let alone = sweep_run(&units, 250e3);
    assert!(series_gap(&mounted.displacement_m, &alone.displacement_m) < 1e-12);
    assert_eq!(mounted.decoupling.episodes, alone.decoupling.episodes);
    assert!(series_gap(&mounted.forces.ground_force_n, &alone.forces.ground_force_n) < 1e-12);
}
