//! Unit tests of the Winkler fit and model.

use super::*;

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
