//! The signature's performance target (issue 11): one drive level's signature at depth
//! (docs/model.md#the-signature-at-depth) ≤ 50 ms after its run, on the paper's 13 s record at
//! 2 kHz (the full vibrator on a straight-line contact; the signature's cost does not depend on
//! the contact model, only on the record's length).
//!
//! Run with `cargo bench --bench signature`.

use std::sync::Arc;

use criterion::{Criterion, criterion_group, criterion_main};
use vibrocontact::contact::ForceDisplacement;
use vibrocontact::dynamics::Sweep;
use vibrocontact::monitor::Monitor;
use vibrocontact::pipeline::{Basis, DynamicsRequest, run_dynamics_once};
use vibrocontact::scenario::{Damping, ModelKind, Scenario, VibratorKind};
use vibrocontact::signature::{Receiver, far_field_of, level_signature};
use vibrocontact::spectra::SpectraOptions;

fn signature(c: &mut Criterion) {
    let mut s = Scenario::paper_reference();
    s.vibrator.kind = VibratorKind::Full;
    s.model.kind = ModelKind::SingleSpring;
    s.model.spring_damping_ns_per_m = Damping::Value(1e6);
    s.drive_levels_pct = vec![90.0];
    let line = ForceDisplacement::new(vec![0.0, 1e-3, 2e-3], vec![0.0, 5e5, 1e6], vec![])
        .expect("a valid line");
    let request = DynamicsRequest::of(&s).on(Basis::Curve(Arc::new(line)));
    let run =
        run_dynamics_once(&request, &SpectraOptions::default(), &Monitor::none()).expect("the run");
    let sweep = Sweep::new(&s.sweep).expect("the paper's sweep");
    let far = far_field_of(&s, &Receiver::default()).expect("the reference soil");
    c.bench_function("one level's signature, 13 s at 2 kHz, 850 m", |b| {
        b.iter(|| level_signature(&run.runs[0], &sweep, &far).expect("signature"))
    });
}

criterion_group!(benches, signature);
criterion_main!(benches);
