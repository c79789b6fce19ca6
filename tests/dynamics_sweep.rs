//! The drive sweep of docs/model.md#the-sweep: instantaneous frequency, tapers, exact length,
//! bad input.

use std::f64::consts::PI;

use vibrocontact::dynamics::{Drive, Sweep};
use vibrocontact::scenario::{Scenario, SweepSpec};

fn paper_sweep() -> Sweep {
    Sweep::new(&Scenario::paper_reference().sweep).unwrap()
}

/// Zero crossings of sin(2π φ) (the taper does not move them) in [t0, t1], refined by
/// bisection; sweep start and end count when the phase is a whole half-cycle there.
fn crossings(sweep: &Sweep, t0: f64, t1: f64) -> Vec<f64> {
    let carrier = |t: f64| (2.0 * PI * sweep.phase_cycles(t)).sin();
    let dt = 1e-4;
    let mut out = Vec::new();
    let steps = ((t1 - t0) / dt).round() as usize;
    for k in 0..=steps {
        let (a, b) = (t0 + k as f64 * dt, t0 + (k + 1) as f64 * dt);
        if carrier(a).abs() < 1e-12 {
            out.push(a);
        } else if k < steps && carrier(a) * carrier(b) < 0.0 {
            let (mut lo, mut hi) = (a, b);
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                if carrier(lo) * carrier(mid) <= 0.0 {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            out.push(0.5 * (lo + hi));
        }
    }
    out
}

/// (midpoint, 1 / (2 × half-period)) of consecutive crossings: the measured frequency.
fn measured_frequencies(sweep: &Sweep, t0: f64, t1: f64) -> Vec<(f64, f64)> {
    crossings(sweep, t0, t1)
        .windows(2)
        .map(|w| (0.5 * (w[0] + w[1]), 0.5 / (w[1] - w[0])))
        .collect()
}

#[test]
fn starts_at_8_hz_and_ends_at_80_hz() {
    let s = paper_sweep();
    assert_eq!(s.frequency_hz(0.0), 8.0);
    assert_eq!(s.frequency_hz(12.0), 80.0);
    let start = measured_frequencies(&s, 0.0, 0.3);
    let end = measured_frequencies(&s, 11.9, 12.0);
    let (first, last) = (start[0], end[end.len() - 1]);
    // The first half-cycle starts at t = 0 and the last ends at t = T.
    assert!(first.0 < 0.04 && last.0 > 11.99, "{first:?} {last:?}");
    assert!(
        (first.1 - 8.0).abs() < 0.2,
        "first half-cycle at {} Hz",
        first.1
    );
    assert!(
        (last.1 - 80.0).abs() < 0.05,
        "last half-cycle at {} Hz",
        last.1
    );
    for (t, f) in start.iter().chain(&end) {
        assert!((f - s.frequency_hz(*t)).abs() < 1e-3, "{t} s: {f} Hz");
    }
    // The phase advance over the sweep is the mean frequency times the length.
    assert!((s.phase_cycles(12.0) - 44.0 * 12.0).abs() < 1e-9);
}

#[test]
fn tapers_are_raised_cosines_of_a_quarter_second() {
    let s = paper_sweep();
    for t in [0.0, 0.05, 0.125, 0.2, 0.25] {
        let expected = 0.5 * (1.0 - (PI * t / 0.25).cos());
        assert!((s.taper(t) - expected).abs() < 1e-15, "{t}");
        assert!((s.taper(12.0 - t) - expected).abs() < 1e-12, "{t}");
    }
    assert_eq!(s.taper(0.26), 1.0);
    assert_eq!(s.taper(6.0), 1.0);
    assert_eq!(s.taper(12.5), 0.0);
    assert_eq!(s.signal(12.5), 0.0);
    assert_eq!(s.signal(0.0), 0.0);
}

#[test]
fn the_record_is_the_sweep_plus_its_tail_exactly() {
    let s = paper_sweep();
    assert_eq!(s.sample_count(), 13 * 2000 + 1);
    assert_eq!(s.time_s(s.sample_count() - 1), 13.0);
    let odd = Sweep::new(&SweepSpec {
        start_hz: 5.0,
        end_hz: 50.0,
        duration_s: 3.3,
        taper_s: 0.1,
        tail_s: 0.7,
        sample_rate_hz: 1000.0,
    })
    .unwrap();
    assert_eq!(odd.sample_count(), 4001);
    // The sweep stops exactly at T: the last nonzero sample is before 3.3 s.
    let last_nonzero = (0..odd.sample_count())
        .rev()
        .find(|&k| odd.signal(odd.time_s(k)) != 0.0)
        .unwrap();
    assert!(odd.time_s(last_nonzero) < 3.3 && odd.time_s(last_nonzero) > 3.29);
}

#[test]
fn bad_sweeps_and_levels_name_the_parameter_and_range() {
    let base = Scenario::paper_reference().sweep;
    let err = |spec: SweepSpec| Sweep::new(&spec).unwrap_err().to_string();
    let e = err(SweepSpec {
        end_hz: 8.0,
        ..base.clone()
    });
    assert!(
        e.contains("sweep.end_hz") && e.contains("more than sweep.start_hz"),
        "{e}"
    );
    let e = err(SweepSpec {
        taper_s: 6.5,
        ..base.clone()
    });
    assert!(
        e.contains("sweep.taper_s") && e.contains("at most half the sweep, 6 s"),
        "{e}"
    );
    let e = err(SweepSpec {
        duration_s: -1.0,
        ..base.clone()
    });
    assert!(e.contains("sweep.duration_s"), "{e}");
    for level in [0.0, -10.0, 100.1, f64::NAN] {
        let e = Drive::new(paper_sweep(), level, 275e3)
            .unwrap_err()
            .to_string();
        assert!(e.contains("drive level") && e.contains("(0, 100]"), "{e}");
    }
    let e = Drive::new(paper_sweep(), 50.0, 0.0)
        .unwrap_err()
        .to_string();
    assert!(e.contains("loads.max_drive_force_n"), "{e}");
}
