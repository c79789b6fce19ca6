//! Dynamics performance targets (dynamics issue), on the paper-reference curve (5 mm grid):
//! the Winkler model (50 units) through 9 drive levels of the 12 s sweep plus its 1 s tail,
//! with the preset's given damping and with the automatic damping search, and one of its levels
//! alone (90 %, the hot path without the threads); the single spring with its automatic
//! damping; the full vibrator (reaction mass, vehicle on air bags) on the
//! radiating Winkler units (issue 10: target ≤ 0.4 s on 2 cores); and the spectra and
//! resonance picks of 9 levels.
//!
//! Run with `cargo bench --bench dynamics`.

mod common;

use std::path::Path;

use common::damped_model;
use criterion::{Criterion, criterion_group, criterion_main};
use vibrocontact::contact::ForceDisplacement;
use vibrocontact::monitor::Monitor;
use vibrocontact::pipeline::{
    DriveSettings, run_dynamics, run_level, run_levels, spectra_of_runs, surface_and_curve,
};
use vibrocontact::scenario::{ModelKind, Scenario};
use vibrocontact::spectra::SpectraOptions;

/// Fit, damp and run every level of a scenario: what a change of model parameters costs.
fn model_and_levels(scenario: &Scenario, curve: &ForceDisplacement) {
    let (settings, damped) = damped_model(scenario, curve);
    run_levels(
        &damped.model,
        &settings,
        &scenario.drive_levels_pct,
        &Monitor::none(),
    )
    .expect("runs");
}

fn dynamics(c: &mut Criterion) {
    let reference = Scenario::paper_reference();
    let curve = surface_and_curve(&reference, &Monitor::none())
        .expect("curve")
        .1
        .curve;
    let contact = Scenario::load(Path::new("presets/paper-reference-contact.ron")).expect("preset");
    let mut spring = reference.clone();
    spring.model.kind = ModelKind::SingleSpring;
    let full = Scenario::load(Path::new("presets/full-vibrator-reference.ron")).expect("preset");
    let mut group = c.benchmark_group("dynamics");
    group.sample_size(10);
    group.bench_function("winkler 9 levels, given damping", |b| {
        b.iter(|| model_and_levels(&reference, &curve))
    });
    let (level_settings, damped) = damped_model(&reference, &curve);
    group.bench_function("winkler one level (90 %), given damping", |b| {
        b.iter(|| run_level(&damped.model, &level_settings, 90.0, &Monitor::none()).expect("run"))
    });
    group.bench_function("winkler 9 levels, automatic damping", |b| {
        b.iter(|| model_and_levels(&contact, &curve))
    });
    group.bench_function("single spring 9 levels, automatic damping", |b| {
        b.iter(|| model_and_levels(&spring, &curve))
    });
    group.bench_function("full vibrator, winkler 9 levels, radiation damping", |b| {
        b.iter(|| model_and_levels(&full, &curve))
    });
    let settings = DriveSettings::of(&reference).expect("settings");
    let runs = run_dynamics(&reference, &curve, &Monitor::none())
        .expect("dynamics")
        .runs;
    group.bench_function("spectra and picks of 9 levels", |b| {
        b.iter(|| spectra_of_runs(&runs, &settings, &SpectraOptions::default()).expect("spectra"))
    });
    group.finish();
}

criterion_group!(benches, dynamics);
criterion_main!(benches);
