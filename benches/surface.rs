//! The paper profile's generation (three Catmull–Rom lattices, then the 10 mm low-pass), which
//! the curve and the explorer redo whenever a surface parameter changes: profile c on the 5 mm
//! grid (no low-pass: 2Δ = λc) and on the paper's 2.2 mm grid, and the low-pass alone there.
//!
//! Run with `cargo bench --bench surface`.

use criterion::{Criterion, criterion_group, criterion_main};
use vibrocontact::surface::{PaperProfile, lowpass_mirrored, paper_profile};

fn shape(spacing_m: f64) -> (usize, usize) {
    (
        (1.0 / spacing_m).round() as usize,
        (1.8 / spacing_m).round() as usize,
    )
}

fn profiles(c: &mut Criterion) {
    let mut group = c.benchmark_group("paper profile c");
    for (name, spacing) in [("5 mm", 0.005), ("2.2 mm", 0.0022)] {
        let (rows, cols) = shape(spacing);
        group.bench_function(name, |b| {
            b.iter(|| {
                paper_profile(PaperProfile::C, 1, rows, cols, spacing, 0.01, 1e-3)
                    .expect("valid surface")
            })
        });
    }
    group.finish();
}

fn lowpass(c: &mut Criterion) {
    let spacing = 0.0022;
    let (rows, cols) = shape(spacing);
    let surface =
        paper_profile(PaperProfile::C, 1, rows, cols, spacing, 0.01, 1e-3).expect("valid surface");
    let mut heights = surface.heights_m().to_vec();
    c.bench_function("low-pass 455x818", |b| {
        b.iter(|| lowpass_mirrored(&mut heights, rows, cols, spacing, 0.01))
    });
}

criterion_group!(benches, profiles, lowpass);
criterion_main!(benches);
