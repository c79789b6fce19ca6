//! Unit tests of the Winkler fit and model.

use super::*;
use crate::dynamics::run_level;

fn unit(gap_m: f64) -> Unit {
    Unit {
        gap_m,
        k_contact_n_per_m: 3e7,
        k_ground_n_per_m: 1e7,
        c_ground_ns_per_m: 0.0,
        mass_kg: 40.0,
    }
}

#[test]
fn static_equilibrium_is_exact_and_at_rest() {
    let units: Vec<Unit> = (0..20).map(|i| unit(i as f64 * 5e-5)).collect();
    let m = Winkler::new(2000.0, 1e5, &units).unwrap();
    let s = m.static_state();
    assert!((m.contact(&s).force_n / 1e5 - 1.0).abs() < 1e-12);
    let mut rate = vec![0.0; m.dimension()];
    m.rate(0.0, &s, &mut rate);
    assert!(rate.iter().all(|r| r.abs() < 1e-6), "{rate:?}");
    assert!((static_force_n(&units, m.static_displacement_m()) / 1e5 - 1.0).abs() < 1e-12);
}

#[test]
fn unit_split_keeps_the_static_stiffness() {
    let curve = ForceDisplacement::new(
        vec![0.0, 1e-3, 2e-3, 3e-3],
        vec![0.0, 1e5, 3e5, 6e5],
        vec![],
    )
    .unwrap();
    let fit = fit_units(&curve, &WinklerFitOptions::new(0.05, 4.0, 2000.0, 3e5, 2e5)).unwrap();
    let u = fit.units[0];
    assert!((u.static_stiffness_n_per_m() / fit.unit_static_stiffness_n_per_m - 1.0).abs() < 1e-12);
    assert!((u.k_contact_n_per_m / u.k_ground_n_per_m - 4.0).abs() < 1e-12);
    assert!(fit.max_relative_error < 0.02, "{fit:?}");
}

#[test]
fn bad_units_name_the_unit_and_field() {
    let mut bad = unit(0.0);
    bad.mass_kg = -1.0;
    let err = Winkler::new(2000.0, 1e5, &[unit(0.0), bad])
        .unwrap_err()
        .to_string();
    assert!(err.contains("unit 2 mass_kg"), "{err}");
    assert!(Winkler::new(2000.0, 1e5, &[]).is_err());
}

/// The same units seen only through the required model methods: the integrator's generic
/// path (stage states formed beforehand, the contact state taken by its own pass).
struct Unfused(Winkler);

impl ContactModel for Unfused {
    fn dimension(&self) -> usize {
        self.0.dimension()
    }
    fn static_state(&self) -> Vec<f64> {
        self.0.static_state()
    }
    fn rate(&self, drive_force_n: f64, state: &[f64], rate: &mut [f64]) {
        self.0.rate(drive_force_n, state, rate);
    }
    fn contact(&self, state: &[f64]) -> Contact {
        self.0.contact(state)
    }
    fn static_force_n(&self) -> f64 {
        self.0.static_force_n()
    }
    fn fastest_rate_per_s(&self) -> f64 {
        self.0.fastest_rate_per_s()
    }
    fn force_sample(&self, drive_force_n: f64, state: &[f64], rate: &[f64]) -> ForceSample {
        self.0.force_sample(drive_force_n, state, rate)
    }
}

/// Taking each step's contact state from its first RK4 stage and forming the stage states
/// inside the unit loop leave a run that loses contact bit for bit as it was (two steps per
/// sample, 22 units: whole lanes and a remainder).
#[test]
fn fused_run_repeats_the_generic_one_bit_for_bit() {
    let units: Vec<Unit> = (0..22)
        .map(|i| Unit {
            c_ground_ns_per_m: 2e4,
            ..unit(i as f64 * 4e-5)
        })
        .collect();
    let model = Winkler::new(2000.0, 1e5, &units).unwrap();
    let sweep = crate::dynamics::sweep::paper_sweep();
    let drive = Drive::new(sweep, 90.0, 2e5).unwrap();
    let options = RunOptions::default();
    let fused = run_level(&model, &drive, &options, &Monitor::none()).unwrap();
    let generic = run_level(&Unfused(model), &drive, &options, &Monitor::none()).unwrap();
    assert!(fused.decoupling.decoupled, "{:?}", fused.decoupling);
    assert_eq!(fused.decoupling, generic.decoupling);
    let bits = |series: &[f64]| series.iter().map(|v| v.to_bits()).collect::<Vec<u64>>();
    assert_eq!(bits(&fused.displacement_m), bits(&generic.displacement_m));
    assert_eq!(bits(&fused.contact_force_n), bits(&generic.contact_force_n));
    assert_eq!(
        bits(&fused.acceleration_m_per_s2),
        bits(&generic.acceleration_m_per_s2)
    );
    assert_eq!(
        bits(&fused.forces.ground_force_n),
        bits(&generic.forces.ground_force_n)
    );
}
