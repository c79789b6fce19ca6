//! Contact-core performance targets (the contact-core issue and issue 12): the paper-reference
//! curve, ≥ 40 points from 0 to 600 kN, on the 10 mm, 5 mm and 2.2 mm grids; and one FFT
//! convolution in f64 and in f32 (the curves' search directions).
//!
//! Run with `cargo bench --bench contact`; the 2.2 mm case takes a few minutes.

use criterion::{Criterion, criterion_group, criterion_main};
use vibrocontact::contact::convolution::{HalfSpaceKernel, HalfSpaceOperator, Threads};
use vibrocontact::contact::{CurveOptions, compute_curve};
use vibrocontact::material::{Material, contact_modulus_pa};
use vibrocontact::monitor::Monitor;
use vibrocontact::surface::{PaperProfile, Surface, paper_profile};

fn reference_surface(spacing_m: f64) -> Surface {
    let (rows, cols) = (
        (1.0 / spacing_m).round() as usize,
        (1.8 / spacing_m).round() as usize,
    );
    paper_profile(PaperProfile::C, 1, rows, cols, spacing_m, 0.01, 1e-3).expect("valid surface")
}

fn curves(c: &mut Criterion) {
    let e_star = contact_modulus_pa(&Material::STEEL, &Material::REFERENCE_SOIL);
    let mut group = c.benchmark_group("paper-reference curve");
    group.sample_size(10);
    for (name, spacing) in [("10 mm", 0.01), ("5 mm", 0.005), ("2.2 mm", 0.0022)] {
        let surface = reference_surface(spacing);
        group.bench_function(name, |b| {
            b.iter(|| {
                compute_curve(&surface, e_star, &CurveOptions::default(), &Monitor::none())
                    .expect("curve")
            })
        });
    }
    group.finish();
}

fn convolution(c: &mut Criterion) {
    let mut group = c.benchmark_group("convolution");
    for (name, rows, cols) in [
        ("100x180", 100, 180),
        ("200x360", 200, 360),
        ("455x818", 455, 818),
    ] {
        let mut op = HalfSpaceOperator::new(HalfSpaceKernel::new(rows, cols, 0.005), Threads::Auto);
        let p: Vec<f64> = (0..rows * cols).map(|k| (k % 7) as f64).collect();
        let mut u = vec![0.0; rows * cols];
        group.bench_function(name, |b| b.iter(|| op.apply(&p, &mut u)));
        group.bench_function(format!("{name} f32"), |b| {
            b.iter(|| op.apply_single_precision(&p, &mut u))
        });
    }
    group.finish();
}

criterion_group!(benches, curves, convolution);
criterion_main!(benches);
