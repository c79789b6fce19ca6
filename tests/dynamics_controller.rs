//! The ground-force controller against a linear contact (docs/model.md#the-ground-force-controller):
//! the weighted sum's fundamental held within 1 % of its target and the reference's phase within
//! 2° of the pilot's, judged by a least-squares fit of each cycle independent of the
//! controller's own demodulation; open loop the drive is the pilot times the level, bit for
//! bit; an actuator limit below the need is reported; the loop's numbers out of range and the
//! loop on the plate-only model are refused.

mod common;

use std::f64::consts::PI;

use vibrocontact::dynamics::{
    Bodies, ControlSpec, Drive, FullVibratorSpec, HoldDown, LevelRun, PhaseReference, RunOptions,
    SingleSpring, Sweep, SweepSpec, Vibrator, run_level,
};
use vibrocontact::monitor::Monitor;

const PLATE_KG: f64 = 2000.0;
const STATIC_N: f64 = 320e3;
const F_MAX_N: f64 = 275e3;

fn sweep() -> Sweep {
    Sweep::new(&SweepSpec {
        start_hz: 8.0,
        end_hz: 80.0,
        duration_s: 12.0,
        taper_s: 0.25,
        tail_s: 0.2,
        sample_rate_hz: 2000.0,
    })
    .unwrap()
}

fn spring() -> SingleSpring {
    let k = 4e8;
    let c = 0.15 * 2.0 * (k * PLATE_KG).sqrt();
    SingleSpring::new(common::line(k), PLATE_KG, STATIC_N, c).unwrap()
}

/// The typical vibrator on air bags on a linear spring k = 4e8 N/m with 15 % damping: the
/// plate resonance near 70 Hz lies inside the sweep, so the loop has to follow the ground's
/// response as it rises by a factor of three.
fn linear_vibrator() -> Vibrator<SingleSpring> {
    let bodies = Bodies::full(
        PLATE_KG,
        STATIC_N,
        &FullVibratorSpec::typical(HoldDown::AirBags),
    )
    .unwrap();
    Vibrator::new(bodies, spring()).unwrap()
}

fn drive(control: ControlSpec) -> Drive {
    Drive::new(sweep(), 50.0, F_MAX_N)
        .unwrap()
        .with_control(control)
        .unwrap()
}

fn run(control: ControlSpec) -> LevelRun {
    let model = linear_vibrator();
    run_level(
        &model,
        &drive(control),
        &RunOptions::default(),
        &Monitor::none(),
    )
    .unwrap()
}

/// Amplitude and phase (rad) of s ≈ a sin 2πφ + b cos 2πφ + c, least squares over the samples
/// within half a cycle of φ either side of sample `centre`.
fn fundamental(run: &LevelRun, sweep: &Sweep, s: &[f64], centre: usize) -> (f64, f64) {
    let phi_c = sweep.phase_cycles(run.time_s(centre));
    let rows: Vec<[f64; 4]> = (0..run.len())
        .filter_map(|k| {
            let phi = sweep.phase_cycles(run.time_s(k));
            ((phi - phi_c).abs() <= 0.5).then(|| {
                let x = 2.0 * PI * phi;
                [x.sin(), x.cos(), 1.0, s[k]]
            })
        })
        .collect();
    // Normal equations of the 3-parameter fit, solved by Cramer's rule.
    let mut m = [[0.0; 3]; 3];
    let mut y = [0.0; 3];
    for r in &rows {
        for i in 0..3 {
            for j in 0..3 {
                m[i][j] += r[i] * r[j];
            }
            y[i] += r[i] * r[3];
        }
    }
    let det = |m: &[[f64; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let d = det(&m);
    let solve = |col: usize| {
        let mut mc = m;
        for i in 0..3 {
            mc[i][col] = y[i];
        }
        det(&mc) / d
    };
    let (a, b) = (solve(0), solve(1));
    (a.hypot(b), b.atan2(a))
}

/// The controller's claim checked from the record: from the settle time to the end taper,
/// every 50 ms, the weighted sum's fundamental against L F_max and the reference's phase
/// against the pilot's.
fn check_locked(reference: PhaseReference) {
    let r = run(ControlSpec::ground_force(reference));
    let report = r.control.as_ref().unwrap();
    assert!(report.target_reached, "{}", report.verdict());
    let settle = report.settle_time_s.unwrap();
    // The loop starts at the open-loop values and settles within the start taper and the
    // first whole cycle after it.
    assert!(settle <= 0.4, "{reference:?} settled at {settle} s");
    let sweep = sweep();
    let target = 0.5 * F_MAX_N;
    let ws = &r.forces.weighted_sum_force_n;
    let reaction: Vec<f64> = ws
        .iter()
        .zip(&r.acceleration_m_per_s2)
        .map(|(w, a)| w + PLATE_KG * a)
        .collect();
    let locked = match reference {
        PhaseReference::ReactionMass => &reaction,
        PhaseReference::WeightedSum => ws,
    };
    let first = (report.judged_from_s.max(settle) * 2000.0).ceil() as usize;
    let last = (report.judged_to_s * 2000.0) as usize - 40;
    let (mut worst_amplitude, mut worst_phase): (f64, f64) = (0.0, 0.0);
    for centre in (first..last).step_by(100) {
        let (amplitude, _) = fundamental(&r, &sweep, ws, centre);
        let (_, phase) = fundamental(&r, &sweep, locked, centre);
        worst_amplitude = worst_amplitude.max((amplitude / target - 1.0).abs());
        worst_phase = worst_phase.max(phase.to_degrees().abs());
    }
    assert!(
        worst_amplitude < 0.01,
        "{reference:?}: weighted-sum amplitude off by {:.3} %",
        100.0 * worst_amplitude
    );
    assert!(
        worst_phase < 2.0,
        "{reference:?}: phase off by {worst_phase:.3} deg"
    );
    assert!(report.amplitude_error_max < 0.01 && report.phase_error_max_deg < 2.0);
    assert_eq!(report.limit_fraction, 0.0);
}

#[test]
fn the_weighted_sum_is_held_at_its_target_and_the_reaction_mass_locked_to_the_pilot() {
    check_locked(PhaseReference::ReactionMass);
}

#[test]
fn the_weighted_sum_is_held_at_its_target_and_locked_to_the_pilot() {
    check_locked(PhaseReference::WeightedSum);
}

#[test]
fn open_loop_drives_the_pilot_times_the_level_bit_for_bit() {
    let plain = Drive::new(sweep(), 50.0, F_MAX_N).unwrap();
    let model = linear_vibrator();
    let a = run_level(&model, &plain, &RunOptions::default(), &Monitor::none()).unwrap();
    let b = run(ControlSpec::open_loop());
    assert_eq!(a, b);
    assert!(a.control.is_none());
    for (k, &f) in a.drive_force_n.iter().enumerate() {
        assert_eq!(
            f.to_bits(),
            plain.force_n(a.time_s(k)).to_bits(),
            "sample {k}"
        );
    }
    // Under control the force differs: the loop did something.
    let controlled = run(ControlSpec::ground_force(PhaseReference::WeightedSum));
    assert_ne!(controlled.drive_force_n, a.drive_force_n);
}

#[test]
fn an_actuator_limit_below_the_need_is_reported_as_a_target_not_reached() {
    let limited = ControlSpec {
        actuator_force_limit_n: 60e3,
        ..ControlSpec::ground_force(PhaseReference::ReactionMass)
    };
    let r = run(limited);
    let report = r.control.unwrap();
    assert!(!report.target_reached);
    assert!(report.limit_fraction > 0.2, "{}", report.limit_fraction);
    let verdict = report.verdict();
    assert!(
        verdict.contains("target NOT reached") && verdict.contains("actuator limit of 60 kN"),
        "{verdict}"
    );
    let peak = r.drive_force_n.iter().fold(0.0_f64, |m, f| m.max(f.abs()));
    assert!(peak <= 60e3, "{peak}");
}

#[test]
fn the_loops_numbers_out_of_range_and_the_loop_on_the_plate_alone_are_refused() {
    let base = ControlSpec::ground_force(PhaseReference::ReactionMass);
    for (spec, needle) in [
        (
            ControlSpec {
                amplitude_time_constant_s: 0.001,
                ..base
            },
            "vibrator.amplitude_time_constant_s = 0.001",
        ),
        (
            ControlSpec {
                phase_time_constant_s: 6.0,
                ..base
            },
            "vibrator.phase_time_constant_s = 6",
        ),
        (
            ControlSpec {
                actuator_force_limit_n: f64::NAN,
                ..base
            },
            "vibrator.actuator_force_limit_n = NaN",
        ),
    ] {
        let err = Drive::new(sweep(), 50.0, F_MAX_N)
            .unwrap()
            .with_control(spec)
            .unwrap_err()
            .to_string();
        assert!(err.contains(needle), "{err}");
    }
    let err = run_level(
        &spring(),
        &drive(base),
        &RunOptions::default(),
        &Monitor::none(),
    )
    .unwrap_err()
    .to_string();
    assert!(
        err.contains("vibrator.control") && err.contains("reaction mass"),
        "{err}"
    );
}
