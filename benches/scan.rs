//! Scan performance target (issue 13): a 200-scenario scan of the reference curve with 9-level
//! Winkler dynamics on the 10 mm grid within 60 s on two cores, i.e. at most 0.3 s of wall
//! time per scenario. Benchmarked here through the same runner as `vibrocontact scan`: 8
//! scenarios on one curve (plate mass x damping; divide by 8 for the cost per scenario) and 4
//! seeds, each with its own curve (divide by 4).
//!
//! Run with `cargo bench --bench scan`.

use criterion::{Criterion, criterion_group, criterion_main};
use vibrocontact::monitor::Monitor;
use vibrocontact::scan::{Axis, Combine, Outputs, ScanPlan, compute_rows, expand};
use vibrocontact::scenario::{Scenario, VariantValue};

/// The reference scenario on the 10 mm grid with `axes`, every dynamics output.
fn plan(axes: Vec<Axis>) -> ScanPlan {
    ScanPlan {
        base: "paper-reference".into(),
        description: String::new(),
        set: [(
            "surface.grid_spacing_m".to_string(),
            VariantValue::Number(0.01),
        )]
        .into(),
        axes,
        combine: Combine::Grid,
        outputs: Outputs {
            displacements_at_forces_n: vec![320e3],
            model: true,
            resonance: true,
            decoupling: true,
            distortion: true,
            ..Outputs::default()
        },
    }
}

fn list(key: &str, values: &[f64]) -> Axis {
    Axis::List {
        key: key.into(),
        values: values.iter().copied().map(VariantValue::Number).collect(),
    }
}

fn scan(c: &mut Criterion) {
    let base = Scenario::paper_reference();
    let dynamics_only = expand(
        &plan(vec![
            list("vibrator.plate_mass_kg", &[2000.0, 2200.0, 2400.0, 2600.0]),
            list("model.ground_damping_ratio", &[0.18, 0.3]),
        ]),
        &base,
        "bench",
    )
    .expect("plan");
    let seeds = expand(
        &plan(vec![list("surface.seed", &[1.0, 2.0, 3.0, 4.0])]),
        &base,
        "bench",
    )
    .expect("plan");
    let mut group = c.benchmark_group("scan");
    group.sample_size(10);
    group.bench_function("8 scenarios on one curve, 9 Winkler levels each", |b| {
        b.iter(|| compute_rows(&dynamics_only, &Monitor::none()).expect("rows"))
    });
    group.bench_function("4 seeds, a curve and 9 Winkler levels each", |b| {
        b.iter(|| compute_rows(&seeds, &Monitor::none()).expect("rows"))
    });
    group.finish();
}

criterion_group!(benches, scan);
criterion_main!(benches);
