//! The runs' and the damping bisection's unit tests.

mod bisection {
    use super::super::*;

    #[test]
    fn bisection_finds_the_threshold_and_reports_an_unreachable_one() {
        let found = smallest_keeping_contact(0.5, 4.0, 1e-3, |z| Ok(z < 1.37)).unwrap();
        assert!(found.contact_kept);
        assert!(
            found.value >= 1.37 && found.value < 1.37 * 1.001,
            "{found:?}"
        );
        let none = smallest_keeping_contact(0.5, 4.0, 1e-3, |_| Ok(true)).unwrap();
        assert_eq!((none.value, none.contact_kept), (4.0, false));
        let zero = smallest_keeping_contact(0.5, 4.0, 1e-3, |_| Ok(false)).unwrap();
        assert_eq!((zero.value, zero.runs), (0.0, 1));
    }
}

mod runs {
    use std::sync::Arc;
    use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

    use super::super::*;
    use crate::contact::ForceDisplacement;
    use crate::dynamics::{SingleSpring, SweepSpec};

    fn model() -> SingleSpring {
        let curve =
            ForceDisplacement::new(vec![0.0, 1e-3, 2e-3], vec![0.0, 4e5, 8e5], vec![]).unwrap();
        SingleSpring::new(curve, 2000.0, 3e5, 1e5).unwrap()
    }

    fn drive() -> Drive {
        let sweep = Sweep::new(&SweepSpec {
            start_hz: 8.0,
            end_hz: 80.0,
            duration_s: 2.0,
            taper_s: 0.1,
            tail_s: 0.2,
            sample_rate_hz: 1000.0,
        })
        .unwrap();
        Drive::new(sweep, 50.0, 2e5).unwrap()
    }

    #[test]
    fn a_raised_flag_cancels_a_run_and_progress_is_reported() {
        let flag = Arc::new(AtomicBool::new(true));
        let cancelled = Monitor::none().with_cancel(flag.clone());
        let err = run_level(&model(), &drive(), &RunOptions::default(), &cancelled).unwrap_err();
        assert!(matches!(err, Error::Cancelled));
        flag.store(false, Ordering::Relaxed);
        let reports = Arc::new(AtomicUsize::new(0));
        let counter = reports.clone();
        let watched = Monitor::none().with_cancel(flag).with_progress(move |p| {
            assert_eq!(p.stage, "dynamics");
            counter.fetch_add(1, Ordering::Relaxed);
        });
        let run = run_level(&model(), &drive(), &RunOptions::default(), &watched).unwrap();
        assert_eq!(run.len(), 2201);
        assert!(reports.load(Ordering::Relaxed) >= 8);
    }

    #[test]
    fn series_are_sampled_from_the_static_state() {
        let m = model();
        let run = run_level(&m, &drive(), &RunOptions::default(), &Monitor::none()).unwrap();
        assert_eq!(run.displacement_m[0], m.static_displacement_m());
        assert_eq!(run.velocity_m_per_s[0], 0.0);
        assert_eq!(run.drive_force_n[0], 0.0);
        assert!(run.acceleration_m_per_s2[0].abs() < 1e-9);
        assert!((run.contact_force_n[0] / 3e5 - 1.0).abs() < 1e-12);
        assert!(
            RunOptions {
                steps_per_sample: 0
            }
            .validate()
            .is_err()
        );
    }
}
