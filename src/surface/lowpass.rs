//! The 10 mm low-pass of the paper's rough profiles (docs/model.md#surfaces, step 4).
//!
//! The grid is not periodic, so it is extended by mirroring (half-sample symmetric) before an
//! ideal radial filter in the Fourier domain: the extension is continuous across the borders, so
//! the filter does not ring at the plate edges as a periodic one would.
//!
//! The extension's DFT is the grid's DCT-II: with `C[k] = Σₙ x[n] cos(πk(n + ½)/N)` along one
//! axis, the `2N`-point DFT of the mirrored `x` is `Y[k] = 2 e^{iπk/2N} C[k]`, `Y[2N − k]` its
//! conjugate, `Y[N] = 0`. A filter symmetric in `k ↔ 2N − k` keeps that symmetry, so the filtered
//! extension's first `N` values are `x'[n] = (1/N)(C'[0] + 2 Σ_{k≥1} C'[k] cos(πk(n + ½)/N))`, the
//! inverse DCT-II of `C' = H C`. The filter therefore runs on `N × M` real values instead of the
//! `2N × 2M` complex ones of the extension, each DCT by Makhoul's reordering and one real FFT of
//! its own length.

use std::f64::consts::PI;
use std::sync::Arc;

use rayon::prelude::*;
use realfft::num_complex::Complex;
use realfft::{ComplexToReal, RealFftPlanner, RealToComplex};

/// Signed spatial frequency of FFT bin `k` of `n`, in cycles per metre.
fn bin_frequency(k: usize, n: usize, spacing_m: f64) -> f64 {
    let signed = if k <= n / 2 {
        k as f64
    } else {
        k as f64 - n as f64
    };
    signed / (n as f64 * spacing_m)
}

/// The unnormalised DCT-II of one length `N`, `C[k] = Σₙ x[n] cos(πk(n + ½)/N)`, and its inverse,
/// by Makhoul's reordering `v = (x₀, x₂, x₄, …, x₅, x₃, x₁)`: `C[k] = Re(e^{−iπk/2N} V[k])` and
/// `C[N − k] = −Im(e^{−iπk/2N} V[k])` with `V` the real FFT of `v`.
struct Dct {
    len: usize,
    forward: Arc<dyn RealToComplex<f64>>,
    inverse: Arc<dyn ComplexToReal<f64>>,
    /// `e^{−iπk/2N}` for `k = 0 ..= N/2`.
    twiddles: Vec<Complex<f64>>,
}

/// One thread's buffers for a [`Dct`].
struct DctWork {
    reordered: Vec<f64>,
    spectrum: Vec<Complex<f64>>,
    scratch: Vec<Complex<f64>>,
}

impl Dct {
    fn new(planner: &mut RealFftPlanner<f64>, len: usize) -> Dct {
        let twiddles = (0..=len / 2)
            .map(|k| Complex::from_polar(1.0, -PI * k as f64 / (2 * len) as f64))
            .collect();
        Dct {
            len,
            forward: planner.plan_fft_forward(len),
            inverse: planner.plan_fft_inverse(len),
            twiddles,
        }
    }

    fn work(&self) -> DctWork {
        DctWork {
            reordered: vec![0.0; self.len],
            spectrum: self.forward.make_output_vec(),
            scratch: vec![
                Complex::default();
                self.forward
                    .get_scratch_len()
                    .max(self.inverse.get_scratch_len())
            ],
        }
    }

    /// `x ← C`, the DCT-II of `x`.
    fn forward(&self, x: &mut [f64], work: &mut DctWork) {
        let (n, half) = (self.len, self.len / 2);
        let (v, spectrum) = (&mut work.reordered, &mut work.spectrum);
        let (evens, odds) = v.split_at_mut(n - half);
        for (v, x) in evens.iter_mut().zip(x.iter().step_by(2)) {
            *v = *x;
        }
        for (v, x) in odds.iter_mut().rev().zip(x.iter().skip(1).step_by(2)) {
            *v = *x;
        }
        self.forward
            .process_with_scratch(v, spectrum, &mut work.scratch)
            .expect("buffers sized by the FFT plan");
        // C[k] = Re(w V[k]) for k ≤ N/2 and C[N − k] = −Im(w V[k]) above.
        let (low, high) = x.split_at_mut(half + 1);
        low[0] = spectrum[0].re;
        let rotated = self.twiddles[1..]
            .iter()
            .zip(&spectrum[1..])
            .map(|(w, v)| w * v);
        for (c, z) in low[1..].iter_mut().zip(rotated.clone()) {
            *c = z.re;
        }
        for (c, z) in high.iter_mut().rev().zip(rotated) {
            *c = -z.im;
        }
    }

    /// `c ← N x`, where `x` is the sequence whose DCT-II is `c` (the inverse without its `1/N`).
    fn inverse(&self, c: &mut [f64], work: &mut DctWork) {
        let (n, half) = (self.len, self.len / 2);
        let (v, spectrum) = (&mut work.reordered, &mut work.spectrum);
        // V[k] = conj(w) (C[k] − i C[N − k]).
        spectrum[0] = Complex::new(c[0], 0.0);
        let pairs = c[1..=half].iter().zip(c[n - half..].iter().rev());
        for ((v, w), (&ck, &cnk)) in spectrum[1..].iter_mut().zip(&self.twiddles[1..]).zip(pairs) {
            *v = w.conj() * Complex::new(ck, -cnk);
        }
        if n % 2 == 0 {
            // V[N/2] = √2 C[N/2]: real up to rounding, as the real FFT requires.
            spectrum[half].im = 0.0;
        }
        self.inverse
            .process_with_scratch(spectrum, v, &mut work.scratch)
            .expect("buffers sized by the FFT plan");
        let (evens, odds) = v.split_at(n - half);
        for (c, v) in c.iter_mut().step_by(2).zip(evens) {
            *c = *v;
        }
        for (c, v) in c.iter_mut().skip(1).step_by(2).zip(odds.iter().rev()) {
            *c = *v;
        }
    }
}

/// The row and column transforms of a `rows × cols` grid.
struct Dct2d {
    rows: usize,
    cols: usize,
    along_rows: Dct,
    along_cols: Dct,
}

impl Dct2d {
    fn new(rows: usize, cols: usize) -> Dct2d {
        let mut planner = RealFftPlanner::new();
        Dct2d {
            rows,
            cols,
            along_rows: Dct::new(&mut planner, cols),
            along_cols: Dct::new(&mut planner, rows),
        }
    }

    /// DCT-II of every row of the row-major grid, both cores.
    fn forward_rows(&self, values: &mut [f64]) {
        let dct = &self.along_rows;
        values
            .par_chunks_mut(self.cols)
            .for_each_init(|| dct.work(), |work, row| dct.forward(row, work));
    }

    /// Inverse (times `cols`) of [`Dct2d::forward_rows`].
    fn inverse_rows(&self, values: &mut [f64]) {
        let dct = &self.along_rows;
        values
            .par_chunks_mut(self.cols)
            .for_each_init(|| dct.work(), |work, row| dct.inverse(row, work));
    }

    /// The first `count` columns of the row-major grid, column-major (`count × rows`).
    fn gather_columns(&self, values: &[f64], count: usize) -> Vec<f64> {
        let mut columns = vec![0.0; count * self.rows];
        for (i, row) in values.chunks(self.cols).enumerate() {
            for (l, &v) in row[..count].iter().enumerate() {
                columns[l * self.rows + i] = v;
            }
        }
        columns
    }

    /// Write column-major `columns` back as the grid's first columns.
    fn scatter_columns(&self, columns: &[f64], values: &mut [f64]) {
        for (l, column) in columns.chunks(self.rows).enumerate() {
            for (i, &v) in column.iter().enumerate() {
                values[i * self.cols + l] = v;
            }
        }
    }
}

/// Remove every wavelength shorter than `cutoff_m` (radial spatial frequency > 1/cutoff) from
/// the mirror extension of the row-major `rows × cols` grid.
///
/// When the grid cannot carry such wavelengths (2Δ ≥ cutoff) the values are returned as they are.
pub fn lowpass_mirrored(
    values: &mut [f64],
    rows: usize,
    cols: usize,
    spacing_m: f64,
    cutoff_m: f64,
) {
    if 2.0 * spacing_m >= cutoff_m || values.is_empty() {
        return;
    }
    let f_cut = 1.0 / cutoff_m;
    let dct = Dct2d::new(rows, cols);
    dct.forward_rows(values);
    // Column bin l has |fx| = l / (2 M Δ): past the cutoff's column no bin is kept.
    let kept_cols = (0..cols)
        .take_while(|&l| bin_frequency(l, 2 * cols, spacing_m) <= f_cut)
        .count();
    let mut columns = dct.gather_columns(values, kept_cols);
    // The two inverse DCTs return N M times the filtered grid: the kept bins carry 1/(N M).
    let scale = 1.0 / (rows * cols) as f64;
    let along_cols = &dct.along_cols;
    columns.par_chunks_mut(rows).enumerate().for_each_init(
        || along_cols.work(),
        |work, (l, column)| {
            along_cols.forward(column, work);
            // The radial frequency grows with k: the kept bins are the column's first ones.
            let fx = bin_frequency(l, 2 * cols, spacing_m);
            let kept_rows = (0..rows)
                .take_while(|&k| fx.hypot(bin_frequency(k, 2 * rows, spacing_m)) <= f_cut)
                .count();
            column[..kept_rows].iter_mut().for_each(|c| *c *= scale);
            column[kept_rows..].fill(0.0);
            along_cols.inverse(column, work);
        },
    );
    for row in values.chunks_mut(cols) {
        row[kept_cols..].fill(0.0);
    }
    dct.scatter_columns(&columns, values);
    dct.inverse_rows(values);
}

/// Spectral energy of the mirror-extended grid at wavelengths shorter than `cutoff_m`, and the
/// total energy without the mean: `(above, total)`. Used to check the low-pass.
///
/// Each DCT-II bin `(k, l)` stands for the extension's DFT bins `(±k, ±l)`, each of energy
/// `|Y|² = 16 C[k, l]²`.
pub fn mirrored_spectrum_energy_above(
    values: &[f64],
    rows: usize,
    cols: usize,
    spacing_m: f64,
    cutoff_m: f64,
) -> (f64, f64) {
    if values.is_empty() {
        return (0.0, 0.0);
    }
    let dct = Dct2d::new(rows, cols);
    let mut spectrum = values.to_vec();
    dct.forward_rows(&mut spectrum);
    let mut columns = dct.gather_columns(&spectrum, cols);
    let along_cols = &dct.along_cols;
    columns.par_chunks_mut(rows).for_each_init(
        || along_cols.work(),
        |work, column| along_cols.forward(column, work),
    );
    let mirrors = |k: usize| if k == 0 { 1.0 } else { 2.0 };
    let f_cut = 1.0 / cutoff_m;
    let (mut above, mut total) = (0.0, 0.0);
    for (l, column) in columns.chunks(rows).enumerate() {
        let fx = bin_frequency(l, 2 * cols, spacing_m);
        for (k, &c) in column.iter().enumerate() {
            let e = 16.0 * mirrors(k) * mirrors(l) * c * c;
            if k + l != 0 {
                total += e;
            }
            if fx.hypot(bin_frequency(k, 2 * rows, spacing_m)) > f_cut {
                above += e;
            }
        }
    }
    (above, total)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// The plain low-pass: the whole `2N × 2M` mirror extension through complex FFTs.
    mod reference {
        use rustfft::num_complex::Complex;
        use rustfft::{FftDirection, FftPlanner};

        use super::bin_frequency;

        /// 2-D complex FFT in place over a row-major `rows × cols` array (unnormalised).
        fn fft2(data: &mut [Complex<f64>], rows: usize, cols: usize, direction: FftDirection) {
            let mut planner = FftPlanner::new();
            planner.plan_fft(cols, direction).process(data);
            let mut transposed = vec![Complex::default(); rows * cols];
            transpose(data, &mut transposed, rows, cols);
            planner.plan_fft(rows, direction).process(&mut transposed);
            transpose(&transposed, data, cols, rows);
        }

        fn transpose(src: &[Complex<f64>], dst: &mut [Complex<f64>], rows: usize, cols: usize) {
            for i in 0..rows {
                for j in 0..cols {
                    dst[j * rows + i] = src[i * cols + j];
                }
            }
        }

        /// Spectrum of the mirror-extended `2·rows × 2·cols` grid.
        fn mirrored_spectrum(values: &[f64], rows: usize, cols: usize) -> Vec<Complex<f64>> {
            let (er, ec) = (2 * rows, 2 * cols);
            let mut ext = vec![Complex::default(); er * ec];
            for i in 0..er {
                let si = if i < rows { i } else { er - 1 - i };
                for j in 0..ec {
                    let sj = if j < cols { j } else { ec - 1 - j };
                    ext[i * ec + j] = Complex::new(values[si * cols + sj], 0.0);
                }
            }
            fft2(&mut ext, er, ec, FftDirection::Forward);
            ext
        }

        /// Every bin of the extended spectrum with its radial frequency in cycles/m.
        fn for_each_bin(
            rows: usize,
            cols: usize,
            spacing_m: f64,
            mut visit: impl FnMut(usize, f64),
        ) {
            let (er, ec) = (2 * rows, 2 * cols);
            for i in 0..er {
                let fy = bin_frequency(i, er, spacing_m);
                for j in 0..ec {
                    let fx = bin_frequency(j, ec, spacing_m);
                    visit(i * ec + j, fx.hypot(fy));
                }
            }
        }

        pub fn lowpass(
            values: &mut [f64],
            rows: usize,
            cols: usize,
            spacing_m: f64,
            cutoff_m: f64,
        ) {
            if 2.0 * spacing_m >= cutoff_m {
                return;
            }
            let mut spectrum = mirrored_spectrum(values, rows, cols);
            let f_cut = 1.0 / cutoff_m;
            for_each_bin(rows, cols, spacing_m, |k, f| {
                if f > f_cut {
                    spectrum[k] = Complex::default();
                }
            });
            let (er, ec) = (2 * rows, 2 * cols);
            fft2(&mut spectrum, er, ec, FftDirection::Inverse);
            let scale = 1.0 / (er * ec) as f64;
            for i in 0..rows {
                for j in 0..cols {
                    values[i * cols + j] = spectrum[i * ec + j].re * scale;
                }
            }
        }

        pub fn energy_above(
            values: &[f64],
            rows: usize,
            cols: usize,
            spacing_m: f64,
            cutoff_m: f64,
        ) -> (f64, f64) {
            let spectrum = mirrored_spectrum(values, rows, cols);
            let f_cut = 1.0 / cutoff_m;
            let (mut above, mut total) = (0.0, 0.0);
            for_each_bin(rows, cols, spacing_m, |k, f| {
                let e = spectrum[k].norm_sqr();
                if k != 0 {
                    total += e;
                }
                if f > f_cut {
                    above += e;
                }
            });
            (above, total)
        }
    }

    /// Grids of every shape class: single rows and columns, odd, prime, even, square.
    const SHAPES: [(usize, usize); 10] = [
        (1, 1),
        (1, 37),
        (23, 1),
        (2, 2),
        (7, 13),
        (17, 29),
        (31, 31),
        (40, 64),
        (45, 82),
        (64, 41),
    ];

    fn random_grid(rows: usize, cols: usize, seed: u64) -> Vec<f64> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        (0..rows * cols).map(|_| rng.random::<f64>()).collect()
    }

    #[test]
    fn dct_pair_is_the_mirrored_dft_and_its_inverse() {
        let mut planner = RealFftPlanner::new();
        for n in [1, 2, 3, 4, 5, 8, 13, 37, 64] {
            let x = random_grid(1, n, n as u64);
            let dct = Dct::new(&mut planner, n);
            let mut work = dct.work();
            let mut c = x.clone();
            dct.forward(&mut c, &mut work);
            for (k, &ck) in c.iter().enumerate() {
                let direct: f64 = x
                    .iter()
                    .enumerate()
                    .map(|(m, v)| v * (PI * k as f64 * (m as f64 + 0.5) / n as f64).cos())
                    .sum();
                assert!(
                    (ck - direct).abs() < 1e-12 * n as f64,
                    "{n} {k}: {ck} {direct}"
                );
            }
            dct.inverse(&mut c, &mut work);
            for (back, v) in c.iter().zip(&x) {
                assert!((back / n as f64 - v).abs() < 1e-14, "{n}: {back} {v}");
            }
        }
    }

    #[test]
    fn lowpass_matches_the_plain_mirrored_fft_filter() {
        for (seed, &(rows, cols)) in SHAPES.iter().enumerate() {
            // Cutoffs that keep from a few bins up to most of them.
            for cutoff_cells in [2.5, 4.0, 9.0] {
                let (dx, cutoff) = (0.002, 0.002 * cutoff_cells);
                let grid = random_grid(rows, cols, seed as u64);
                let mut fast = grid.clone();
                let mut plain = grid.clone();
                lowpass_mirrored(&mut fast, rows, cols, dx, cutoff);
                reference::lowpass(&mut plain, rows, cols, dx, cutoff);
                let worst = fast
                    .iter()
                    .zip(&plain)
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0, f64::max);
                // The random heights span [0, 1).
                assert!(worst < 1e-12, "{rows} x {cols}, λc {cutoff}: {worst:e}");
            }
        }
    }

    #[test]
    fn energy_matches_the_plain_mirrored_spectrum() {
        for (seed, &(rows, cols)) in SHAPES.iter().enumerate() {
            let grid = random_grid(rows, cols, 100 + seed as u64);
            let (dx, cutoff) = (0.002, 0.009);
            let (above, total) = mirrored_spectrum_energy_above(&grid, rows, cols, dx, cutoff);
            let (plain_above, plain_total) = reference::energy_above(&grid, rows, cols, dx, cutoff);
            let scale = plain_total.max(1e-300);
            assert!(
                (above - plain_above).abs() <= 1e-12 * scale
                    && (total - plain_total).abs() <= 1e-12 * scale,
                "{rows} x {cols}: ({above}, {total}) vs ({plain_above}, {plain_total})"
            );
        }
    }

    #[test]
    fn coarse_grids_are_left_as_they_are() {
        let grid = random_grid(9, 11, 5);
        let mut v = grid.clone();
        lowpass_mirrored(&mut v, 9, 11, 0.005, 0.010);
        assert_eq!(v, grid);
    }

    #[test]
    fn keeps_long_waves_and_removes_short_ones() {
        let (rows, cols, dx) = (40, 64, 0.002);
        // A 32 mm wave plus a 5.33 mm one: both whole periods of the 256 mm mirror extension, so
        // each sits on one Fourier bin.
        let wave = |x: f64, l: f64| (2.0 * std::f64::consts::PI * x / l).cos();
        let mut v: Vec<f64> = (0..rows * cols)
            .map(|k| {
                let x = ((k % cols) as f64 + 0.5) * dx;
                wave(x, 0.032) + 0.5 * wave(x, 0.256 / 48.0)
            })
            .collect();
        let (above, total) = mirrored_spectrum_energy_above(&v, rows, cols, dx, 0.010);
        assert!(above / total > 0.1);
        lowpass_mirrored(&mut v, rows, cols, dx, 0.010);
        for (k, value) in v.iter().enumerate() {
            let x = ((k % cols) as f64 + 0.5) * dx;
            assert!((value - wave(x, 0.032)).abs() < 1e-9, "{k}: {value}");
        }
        let (above, total) = mirrored_spectrum_energy_above(&v, rows, cols, dx, 0.010);
        assert!(above / total < 1e-24, "{above} {total}");
    }
}
