//! The signature at depth on a linear contact (docs/model.md#the-signature-at-depth): the
//! geophone's wavelet peaks at the exact travel time z / V_p, no level shifts it, and the
//! weighted-sum wavelet is symmetric.

mod common;

use std::sync::Arc;

use vibrocontact::dynamics::{HoldDown, Sweep};
use vibrocontact::monitor::Monitor;
use vibrocontact::pipeline::{Basis, DynamicsRequest, run_dynamics_once};
use vibrocontact::scenario::{Damping, ModelKind, Scenario, VibratorKind};
use vibrocontact::signature::{
    LevelSignature, Receiver, far_field_of, level_signature, signature_shifts,
};
use vibrocontact::spectra::SpectraOptions;

/// The full vibrator with a constant-force hold-down on a stiff straight-line contact
/// (1e10 N/m: the plate's resonance near 340 Hz, far above the sweep, so the force into the
/// ground follows the drive with almost no phase), never lifting off, at 10 and 90 % drive.
fn linear_signatures(
    receiver: &Receiver,
    centring_damping_ratio: f64,
) -> (Vec<LevelSignature>, f64, f64) {
    let mut s = Scenario::paper_reference();
    s.vibrator.centring_damping_ratio = centring_damping_ratio;
    s.vibrator.kind = VibratorKind::Full;
    s.vibrator.hold_down = HoldDown::ConstantForce;
    s.model.kind = ModelKind::SingleSpring;
    s.model.spring_damping_ns_per_m = Damping::Value(2e5);
    s.drive_levels_pct = vec![10.0, 90.0];
    s.validate().unwrap();
    let request = DynamicsRequest::of(&s).on(Basis::Curve(Arc::new(common::line(1e10))));
    let run = run_dynamics_once(&request, &SpectraOptions::default(), &Monitor::none()).unwrap();
    let sweep = Sweep::new(&s.sweep).unwrap();
    let far = far_field_of(&s, receiver).unwrap();
    let levels = run
        .runs
        .iter()
        .map(|r| {
            assert_eq!(r.decoupling.episodes, 0, "the linear contact lifts off");
            level_signature(r, &sweep, &far).unwrap()
        })
        .collect();
    (levels, far.travel_time_s, s.sweep.sample_rate_hz)
}

#[test]
fn a_linear_contact_arrives_at_the_travel_time_with_no_level_shift() {
    for quality_factor in [None, Some(30.0)] {
        let receiver = Receiver {
            depth_m: 850.0,
            quality_factor,
        };
        let (levels, travel_time_s, fs) = linear_signatures(&receiver, 0.3);
        // V_p = 781.7 m/s on the reference soil: 850 m in 1.0874 s.
        assert!((travel_time_s - 1.0874).abs() < 1e-4, "{travel_time_s}");
        for l in &levels {
            let t = l.geophone.peak.time_s;
            assert!(
                (t - travel_time_s).abs() < 1.0 / fs,
                "{} %, Q {quality_factor:?}: peak at {t} s, travel time {travel_time_s} s",
                l.level_pct
            );
        }
        let shifts = signature_shifts(&levels);
        let high = &shifts[1];
        assert_eq!(high.level_pct, 90.0);
        assert!(
            high.geophone_shift_ms.abs() < 1e-3 && high.weighted_sum_shift_ms.abs() < 1e-3,
            "{high:?}"
        );
        // Nine times the drive, nine times the wavelet.
        let ratio = high.geophone.envelope / shifts[0].geophone.envelope;
        assert!((ratio - 9.0).abs() < 1e-6 * 9.0, "{ratio}");
    }
}

/// With an undamped centring support the transfer drive → weighted sum is real (the reaction
/// mass above its 1.5 Hz support is a mass line, the plate on the stiff contact barely moves),
/// so the wavelet is zero phase; the centring dashpot's phase at the sweep's low end (ζ = 0.3:
/// about 6° at 8 Hz) makes it a few % asymmetric, which is measured too.
#[test]
fn the_weighted_sum_wavelet_of_a_linear_system_is_symmetric() {
    let (levels, _, _) = linear_signatures(&Receiver::default(), 0.0);
    for l in &levels {
        let asymmetry = asymmetry(&l.weighted_sum);
        assert!(asymmetry < 1e-3, "{} %: asymmetry {asymmetry}", l.level_pct);
        assert!(
            l.weighted_sum.peak.time_s.abs() < 0.1e-3,
            "{:?}",
            l.weighted_sum.peak
        );
    }
    let (damped, _, _) = linear_signatures(&Receiver::default(), 0.3);
    let asymmetry = asymmetry(&damped[0].weighted_sum);
    assert!((0.02..0.06).contains(&asymmetry), "{asymmetry}");
}

/// The largest difference between a wavelet centred on lag 0 at +τ and −τ over its kept
/// ±0.15 s, relative to its value at lag 0.
fn asymmetry(w: &vibrocontact::signature::Wavelet) -> f64 {
    let centre = w.lag_s.len() / 2;
    assert_eq!(w.lag_s[centre], 0.0);
    let peak = w.value[centre].abs();
    (1..=centre)
        .map(|k| (w.value[centre + k] - w.value[centre - k]).abs())
        .fold(0.0, f64::max)
        / peak
}
