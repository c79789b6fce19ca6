//! The explorer's target (issue 12): a parameter change → the full 5 mm curve and the 9-level
//! spectra on screen in ≤ 0.5 s, on the paper-reference preset. The explorer's job lives in
//! the binary; these are the library stages it calls, in its order, each after the roughness
//! height was nudged (so nothing but the grid-only flat punch is cached):
//!
//! - `preview pass`: the 20 mm surface and curve, the preview levels' summaries (one round on
//!   the threads: 10 and 90 % on two cores, 10, 50 and 90 % from three);
//! - `full curve`: the 5 mm surface and curve (planning grid and fine chains);
//! - `flat punch`: one solve of the flat plate on the 5 mm grid (the Quasistatic tab's
//!   reference line; cached by grid, so a roughness change skips it and the row below leaves
//!   it out);
//! - `9 levels`: the Winkler fit, the damping and the 9 level runs with their spectra and
//!   forces;
//! - `contact map`: one solve at the static load on the 5 mm grid;
//! - `change to full result`: the preview pass, the full curve and the 9 levels in a row.
//!
//! The explorer's own breakdown, publish by publish, is its latency harness:
//! `cargo test --release --bin vibrocontact explorer_latency -- --ignored --nocapture`.
//! Run with `cargo bench --bench explorer` (about two minutes).

use std::sync::Arc;

use criterion::{Criterion, criterion_group, criterion_main};
use vibrocontact::contact::{Tolerance, forces_at_displacements};
use vibrocontact::monitor::Monitor;
use vibrocontact::pipeline::{
    Basis, DynamicsRequest, FlatPunchKey, Pipeline, StagedSummaries, flat_punch_stiffness_n_per_m,
};
use vibrocontact::scenario::Scenario;
use vibrocontact::spectra::SpectraOptions;

/// The explorer's preview grid spacing, in m.
const PREVIEW_SPACING_M: f64 = 0.02;
/// The explorer's preview levels on the paper-reference preset: one round of runs on the
/// threads, the lowest and the highest and from three threads the middle one.
fn preview_levels_pct() -> Vec<f64> {
    if rayon::current_num_threads() >= 3 {
        vec![10.0, 50.0, 90.0]
    } else {
        vec![10.0, 90.0]
    }
}

/// The paper-reference preset with its roughness height nudged by `k` %.
fn nudged(k: u32) -> Scenario {
    let mut s = Scenario::paper_reference();
    s.surface.max_height_m *= 1.0 + 0.01 * f64::from(k % 10 + 1);
    s
}

/// The scenario on the preview grid.
fn preview_of(s: &Scenario) -> Scenario {
    let mut p = s.clone();
    p.surface.grid_spacing_m = PREVIEW_SPACING_M;
    p
}

/// The summaries of `levels` of `s` on its solved curve, in a fresh pipeline.
fn levels_of(pipeline: &mut Pipeline, s: &Scenario, levels: &[f64]) -> StagedSummaries {
    let request = DynamicsRequest::of(s).at_levels(levels);
    pipeline
        .summaries(&request, &SpectraOptions::default(), &Monitor::none())
        .expect("the levels run")
}

/// The preview pass: its curve and its three levels.
fn preview_pass(s: &Scenario) -> StagedSummaries {
    let preview = preview_of(s);
    let mut pipeline = Pipeline::new();
    pipeline
        .curve(&preview, &Monitor::none())
        .expect("the preview curve");
    levels_of(&mut pipeline, &preview, &preview_levels_pct())
}

fn explorer(c: &mut Criterion) {
    let mut group = c.benchmark_group("explorer, paper reference");
    group.sample_size(10);
    let mut k = 0;
    group.bench_function("preview pass (20 mm)", |b| {
        b.iter(|| {
            k += 1;
            preview_pass(&nudged(k))
        })
    });
    group.bench_function("full curve (5 mm)", |b| {
        b.iter(|| {
            k += 1;
            Pipeline::new()
                .curve(&nudged(k), &Monitor::none())
                .expect("the full curve")
        })
    });
    let s = Scenario::paper_reference();
    let key = FlatPunchKey::of(&s);
    group.bench_function("flat punch (5 mm)", |b| {
        b.iter(|| flat_punch_stiffness_n_per_m(&key, &Monitor::none()).expect("flat punch"))
    });
    let staged = Pipeline::new()
        .curve(&s, &Monitor::none())
        .expect("the full curve");
    let curve = Arc::new(staged.run.curve.clone());
    group.bench_function("9 levels (fit, runs, spectra, forces)", |b| {
        b.iter(|| {
            let request = DynamicsRequest::of(&s).on(Basis::Curve(curve.clone()));
            Pipeline::new()
                .summaries(&request, &SpectraOptions::default(), &Monitor::none())
                .expect("the levels run")
        })
    });
    let d = curve
        .displacement_carrying("static load", s.loads.static_force_n)
        .expect("the static load is on the curve");
    group.bench_function("contact map (5 mm)", |b| {
        b.iter(|| {
            forces_at_displacements(
                &staged.surface,
                staged.contact_modulus_pa,
                &[d],
                &Tolerance::default(),
                &Monitor::none(),
            )
            .expect("the map's solve")
        })
    });
    group.bench_function("change to full result", |b| {
        b.iter(|| {
            k += 1;
            let s = nudged(k);
            preview_pass(&s);
            let mut pipeline = Pipeline::new();
            pipeline
                .curve(&s, &Monitor::none())
                .expect("the full curve");
            levels_of(&mut pipeline, &s, &s.drive_levels_pct)
        })
    });
    group.finish();
}

criterion_group!(benches, explorer);
criterion_main!(benches);
