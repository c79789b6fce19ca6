//! Records with a geophone at depth (docs/model.md#field-records,
//! docs/model.md#the-signature-at-depth): the geophone column of a synthetic record, read back
//! and correlated with the record's pilot by the analysis, gives the model's own signature;
//! and the pilot is the unit sweep whatever drives the plate.

mod common;

use std::sync::Arc;

use vibrocontact::dynamics::{HoldDown, LevelRun, Sweep};
use vibrocontact::monitor::Monitor;
use vibrocontact::pipeline::{Basis, DynamicsRequest, run_dynamics_once};
use vibrocontact::records::{
    AnalysisOptions, GEOPHONE_COLUMN, PilotColumn, SyntheticRecordSpec, analyze_record,
    parse_record, synthetic_record, synthetic_record_with_geophone,
};
use vibrocontact::scenario::{Damping, GroundDamping, ModelKind, Scenario, VibratorKind};
use vibrocontact::signature::{LevelSignature, far_field_of, level_signature};
use vibrocontact::spectra::SpectraOptions;

/// The full vibrator at 10 and 90 % on `basis`, with its sweep.
fn runs(scenario: &Scenario, basis: Basis) -> (Vec<LevelRun>, Sweep) {
    scenario.validate().unwrap();
    let request = DynamicsRequest::of(scenario).on(basis);
    let run = run_dynamics_once(&request, &SpectraOptions::default(), &Monitor::none()).unwrap();
    (run.runs, Sweep::new(&scenario.sweep).unwrap())
}

/// The full vibrator with a constant hold-down on a stiff straight-line contact (1e10 N/m),
/// whose quiet tail (1.5 s) holds the whole arrival at 850 m (1087 ms).
fn linear_scenario() -> Scenario {
    let mut s = Scenario::paper_reference();
    s.vibrator.kind = VibratorKind::Full;
    s.vibrator.hold_down = HoldDown::ConstantForce;
    s.model.kind = ModelKind::SingleSpring;
    s.model.spring_damping_ns_per_m = Damping::Value(2e5);
    s.drive_levels_pct = vec![10.0, 90.0];
    s.sweep.tail_s = 1.5;
    s
}

/// The reference contact (coarse 50 mm grid) under the full vibrator on a radiating ground,
/// with the paper's 1 s tail: the sweep's last 87 ms reach the geophone after the record ends.
fn reference_scenario() -> Scenario {
    let mut s = Scenario::paper_reference();
    s.surface.grid_spacing_m = 0.05;
    s.vibrator.kind = VibratorKind::Full;
    s.ground.damping = GroundDamping::Radiation;
    s.drive_levels_pct = vec![10.0, 90.0];
    s
}

fn spec<'a>(scenario: &'a Scenario, sweep: &'a Sweep) -> SyntheticRecordSpec<'a> {
    SyntheticRecordSpec {
        scenario_name: &scenario.name,
        model_name: "test",
        origin: "tests/records_geophone.rs",
        sweep,
        plate_mass_kg: scenario.vibrator.plate_mass_kg,
        reaction_mass_kg: scenario.vibrator.reaction_mass_kg,
        full_vibrator: true,
        decimation: 1,
    }
}

/// Write the runs' record with the geophone at the scenario's receiver, read it back and
/// analyse it; compare each level's signature from the record with the model's.
fn check_round_trip(scenario: &Scenario, runs: &[LevelRun], sweep: &Sweep) -> Vec<String> {
    let far = far_field_of(scenario, &scenario.receiver).unwrap();
    let record = synthetic_record_with_geophone(runs, &spec(scenario, sweep), Some(&far)).unwrap();
    let mut bytes = Vec::new();
    record.write_csv(&mut bytes).unwrap();
    let text = String::from_utf8(bytes.clone()).unwrap();
    let read = parse_record(
        &bytes,
        std::path::Path::new("geophone.csv"),
        &PilotColumn::IfPresent("pilot".into()),
    )
    .unwrap();
    assert!(
        read.ignored_columns.is_empty(),
        "{:?}",
        read.ignored_columns
    );
    let mut options = AnalysisOptions::new(
        scenario.vibrator.reaction_mass_kg,
        scenario.vibrator.plate_mass_kg,
    );
    options.sweep_duration_s = sweep.duration_s();
    let analysis = analyze_record(&read, &options).unwrap();
    let fs = sweep.sample_rate_hz();
    for (run, sweep_analysis) in runs.iter().zip(&analysis.sweeps) {
        let model: LevelSignature = level_signature(run, sweep, &far).unwrap();
        let from_record = sweep_analysis.signature.as_ref().expect("a signature");
        assert_eq!(from_record.level_pct, run.level_pct);
        for (what, got, want) in [
            ("geophone", &from_record.geophone.peak, &model.geophone.peak),
            (
                "weighted sum",
                &from_record.weighted_sum.peak,
                &model.weighted_sum.peak,
            ),
        ] {
            let samples = (got.time_s - want.time_s).abs() * fs;
            assert!(
                samples < 1.0,
                "{} %, {what}: record {} s, model {} s",
                run.level_pct,
                got.time_s,
                want.time_s
            );
            assert!(
                (got.envelope / want.envelope - 1.0).abs() < 0.01,
                "{} %, {what}: record {}, model {}",
                run.level_pct,
                got.envelope,
                want.envelope
            );
        }
    }
    text.lines()
        .take_while(|l| l.starts_with('#'))
        .map(str::to_string)
        .collect()
}

#[test]
fn a_linear_contact_s_record_gives_the_model_s_signature_with_the_whole_arrival() {
    let s = linear_scenario();
    let (runs, sweep) = runs(&s, Basis::Curve(Arc::new(common::line(1e10))));
    let header = check_round_trip(&s, &runs, &sweep);
    let geophone = header
        .iter()
        .find(|l| l.contains(GEOPHONE_COLUMN))
        .expect("the geophone's header line");
    assert!(
        geophone.contains("850.0 m below the plate") && !geophone.contains("not recorded"),
        "{geophone}"
    );
}

#[test]
fn the_reference_contact_s_record_gives_the_model_s_signature_though_its_end_is_cut() {
    let s = reference_scenario();
    let (runs, sweep) = runs(&s, Basis::Solved);
    let header = check_round_trip(&s, &runs, &sweep);
    assert!(
        header
            .iter()
            .any(|l| l.contains("the sweep's last 87 ms arrive after the record's end")),
        "{header:?}"
    );
}

/// The pilot is the unit sweep s(t), not the drive divided by its amplitude: a drive shaped by
/// anything else (here the run's drive doubled, as a controller might) leaves it unchanged,
/// and open loop it is F_d / (L F_max) to the last bit the filter keeps.
#[test]
fn the_pilot_is_the_unit_sweep_whatever_shapes_the_drive() {
    let s = linear_scenario();
    let (runs, sweep) = runs(&s, Basis::Curve(Arc::new(common::line(1e10))));
    let open_loop = synthetic_record(&runs, &spec(&s, &sweep)).unwrap();
    let mut shaped = runs.clone();
    for run in &mut shaped {
        for f in &mut run.drive_force_n {
            *f *= 2.0;
        }
    }
    let shaped = synthetic_record(&shaped, &spec(&s, &sweep)).unwrap();
    for (a, b) in open_loop.sweeps.iter().zip(&shaped.sweeps) {
        assert_eq!(a.pilot, b.pilot);
    }
    for run in &runs {
        for (k, f) in run.drive_force_n.iter().enumerate() {
            let unit = sweep.signal(sweep.time_s(k));
            let old = f / run.drive_amplitude_n;
            assert!(
                (old - unit).abs() <= f64::EPSILON * unit.abs(),
                "{} %, sample {k}: {old} against {unit}",
                run.level_pct
            );
        }
    }
    // The recorded pilot of a unit sweep peaks at 1 (the anti-alias filter passes the band).
    let peak = open_loop.sweeps[0]
        .pilot
        .iter()
        .fold(0.0_f64, |m, p| m.max(p.abs()));
    assert!((peak - 1.0).abs() < 1e-3, "{peak}");
}
