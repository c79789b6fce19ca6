//! The field experiment's performance target (issue 11): 10 drive levels × 10 takes of the
//! 13 s record on the full vibrator, Winkler units, under ground-force control, ≤ 10 s on 2
//! cores. Measured here from the solved curve on: the fit, the 10 controlled runs (each run
//! once; the takes differ only in their noise), the synthetic record and the 10 noisy takes
//! written as CSV in memory. The curve solve (about 1 s) is the `contact` bench's. The open-loop
//! runs are measured beside it, for the loop's own cost.
//!
//! Run with `cargo bench --bench experiment`.

mod common;

use std::path::Path;

use common::damped_model;
use criterion::{Criterion, criterion_group, criterion_main};
use rayon::prelude::*;
use vibrocontact::contact::ForceDisplacement;
use vibrocontact::dynamics::ControlKind;
use vibrocontact::monitor::Monitor;
use vibrocontact::pipeline::run_levels;
use vibrocontact::records::{MeasurementNoise, SyntheticRecordSpec, synthetic_record};
use vibrocontact::scenario::Scenario;

const LEVELS_PCT: [f64; 10] = [5.0, 10.0, 20.0, 30.0, 40.0, 50.0, 60.0, 70.0, 80.0, 90.0];
const TAKES: u64 = 10;

/// Fit, damp and run the levels, then write every take: the experiment after its curve.
fn experiment(scenario: &Scenario, curve: &ForceDisplacement, write: bool) -> usize {
    let (settings, damped) = damped_model(scenario, curve);
    let runs = run_levels(&damped.model, &settings, &LEVELS_PCT, &Monitor::none()).expect("runs");
    if !write {
        return runs.len();
    }
    let spec = SyntheticRecordSpec {
        scenario_name: &scenario.name,
        model_name: damped.model.name(),
        origin: "bench",
        sweep: &settings.sweep,
        plate_mass_kg: scenario.vibrator.plate_mass_kg,
        reaction_mass_kg: scenario.vibrator.reaction_mass_kg,
        full_vibrator: true,
        decimation: 1,
    };
    let clean = synthetic_record(&runs, &spec).expect("record");
    let noise = MeasurementNoise {
        rms_m_s2: 0.01,
        seed: 1,
    };
    (0..TAKES)
        .into_par_iter()
        .map(|k| {
            let mut take = clean.clone();
            noise.apply(&mut take, k).expect("noise");
            let mut bytes = Vec::new();
            take.write_csv(&mut bytes).expect("csv");
            bytes.len()
        })
        .sum()
}

fn bench(c: &mut Criterion) {
    let mut controlled =
        Scenario::load(Path::new("presets/full-vibrator-reference.ron")).expect("preset");
    let curve = vibrocontact::pipeline::surface_and_curve(&controlled, &Monitor::none())
        .expect("curve")
        .1
        .curve;
    let open = controlled.clone();
    controlled.vibrator.control = ControlKind::GroundForce;
    let mut group = c.benchmark_group("experiment");
    group.sample_size(10);
    group.bench_function("10 levels x 10 takes, ground-force control", |b| {
        b.iter(|| experiment(&controlled, &curve, true))
    });
    group.bench_function("10 levels, ground-force control, runs only", |b| {
        b.iter(|| experiment(&controlled, &curve, false))
    });
    group.bench_function("10 levels, open loop, runs only", |b| {
        b.iter(|| experiment(&open, &curve, false))
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
