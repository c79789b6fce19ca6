//! The padded FFT convolution pipeline, generic over the sample type: f64 for every exact
//! deflection, f32 for the search directions and guide deflections of the contact iteration
//! (half the memory traffic and twice the SIMD width; see `Tolerance::single_precision_search`
//! for why that keeps the f64 accuracy).
//!
//! Rows are transformed (real to complex, `convolution/real_rows.rs`) skipping the padding rows
//! and the rows that are all zero; columns (complex) are gathered in tiles and each is transformed, multiplied by the
//! kernel's real spectrum and transformed back while it is in L1; the inverse row
//! transforms skip the rows that are not needed. Rows and column groups are split across
//! rayon's threads, one scratch set per thread, allocated once. Every row and column is
//! transformed alone, so the result does not depend on how many threads share the work.

use std::sync::Arc;

use rayon::prelude::*;
use rustfft::num_complex::Complex;
use rustfft::{Fft, FftNum, FftPlanner};

use super::real_rows::RealRowTransform;
use crate::simd::{dispatch_avx2, prefetch_read};

/// Rows or columns moved together in the transposes, to keep reads and writes in cache lines.
const TILE: usize = 8;
/// How many rows (or columns) ahead the transposes ask for the cache lines they will read.
/// Each reads one tile's bins from every row (column), a page or more apart at 2.2 mm, a
/// stride the hardware prefetchers do not follow: asked 24 ahead, the two transposes take
/// about half the time (docs/physics.md, round 8); 3, 6 and 12 gain less, 40 and 64 no more.
const PREFETCH_AHEAD: usize = 24;

/// A floating-point sample the pipeline runs in, converted from and to f64 at its ends.
pub(crate) trait Sample: FftNum + Default {
    /// The nearest value of this type.
    fn from_double(v: f64) -> Self;
    /// The exact f64 value.
    fn to_double(self) -> f64;
}

impl Sample for f64 {
    fn from_double(v: f64) -> Self {
        v
    }
    fn to_double(self) -> f64 {
        self
    }
}

impl Sample for f32 {
    fn from_double(v: f64) -> Self {
        v as f32
    }
    fn to_double(self) -> f64 {
        f64::from(self)
    }
}

/// Smallest even number ≥ `n` whose only prime factors are 2, 3, 5 and 7: the real row
/// transforms' length.
fn row_fft_length(n: usize) -> usize {
    smallest_even_length(n, |m| smooth_part(m, &[2, 3, 5, 7]) == 1)
}

/// Smallest even number ≥ `n` of the form 2^a 3^b with b ≤ 3: the complex column transforms'
/// length. rustfft's AVX f32 column transforms take a quarter to a third fewer instructions at
/// 216, 432 and 1024 than at the 7-smooth 200, 400 and 960 of the 10, 5 and 2.2 mm grids
/// (factors of 5 go through a slower mixed radix), more than the longer columns add.
fn column_fft_length(n: usize) -> usize {
    smallest_even_length(n, |m| {
        let odd = smooth_part(m, &[2]);
        [1, 3, 9, 27].contains(&odd)
    })
}

/// What is left of `m` after dividing out every factor in `primes`.
fn smooth_part(mut m: usize, primes: &[usize]) -> usize {
    for &p in primes {
        while m % p == 0 {
            m /= p;
        }
    }
    m
}

fn smallest_even_length(n: usize, fast: impl Fn(usize) -> bool) -> usize {
    (n.max(2)..)
        .find(|&m| m % 2 == 0 && fast(m))
        .unwrap_or(usize::MAX)
}

/// Grid sizes of one padded convolution.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Layout {
    pub rows: usize,
    pub cols: usize,
    pub padded_rows: usize,
    pub padded_cols: usize,
}

impl Layout {
    /// The padded layout of a `rows × cols` grid: at least twice each side, so that the
    /// circular convolution is the linear one (DC-FFT), at lengths the transforms are fast at
    /// ([`column_fft_length`], [`row_fft_length`]).
    pub fn padded(rows: usize, cols: usize) -> Self {
        Layout {
            rows,
            cols,
            padded_rows: column_fft_length(2 * rows),
            padded_cols: row_fft_length(2 * cols),
        }
    }

    /// Bins of a real row transform.
    pub fn spectrum_cols(&self) -> usize {
        self.padded_cols / 2 + 1
    }
}

/// The FFT plans of one layout in one sample type.
pub(crate) struct Plans<T: Sample> {
    pub row: RealRowTransform<T>,
    pub column_forward: Arc<dyn Fft<T>>,
    pub column_inverse: Arc<dyn Fft<T>>,
}

impl<T: Sample> Plans<T> {
    pub fn new(layout: Layout) -> Self {
        let mut planner = FftPlanner::<T>::new();
        Plans {
            row: RealRowTransform::new(layout.padded_cols, &mut planner),
            column_forward: planner.plan_fft_forward(layout.padded_rows),
            column_inverse: planner.plan_fft_inverse(layout.padded_rows),
        }
    }
}

/// Per-thread scratch: a padded real row (packed two samples to a complex value), a tile of
/// spectrum rows and the FFT scratch.
pub(crate) struct Scratch<T: Sample> {
    pub packed_row: Vec<Complex<T>>,
    pub spectrum_rows: Vec<Complex<T>>,
    pub fft: Vec<Complex<T>>,
}

impl<T: Sample> Scratch<T> {
    pub fn new(layout: Layout, plans: &Plans<T>) -> Self {
        let fft_len = [
            plans.row.scratch_len(),
            plans.column_forward.get_inplace_scratch_len(),
            plans.column_inverse.get_inplace_scratch_len(),
        ]
        .into_iter()
        .max()
        .unwrap_or(0);
        Scratch {
            packed_row: vec![Complex::default(); layout.padded_cols / 2],
            spectrum_rows: vec![Complex::default(); TILE * layout.spectrum_cols()],
            fft: vec![Complex::default(); fft_len],
        }
    }
}

/// The work arrays of one convolution pipeline.
pub(crate) struct ConvolutionBuffers<T: Sample> {
    row_spectra: Vec<Complex<T>>,
    column_spectra: Vec<Complex<T>>,
    scratch: Vec<Scratch<T>>,
}

impl<T: Sample> ConvolutionBuffers<T> {
    pub fn new(layout: Layout, plans: &Plans<T>, threads: usize) -> Self {
        let sc = layout.spectrum_cols();
        ConvolutionBuffers {
            row_spectra: vec![Complex::default(); layout.rows * sc],
            column_spectra: vec![Complex::default(); sc * layout.padded_rows],
            scratch: (0..threads.max(1))
                .map(|_| Scratch::new(layout, plans))
                .collect(),
        }
    }

    /// Bytes held for a layout, per thread count.
    pub fn memory_estimate_bytes(layout: Layout) -> u64 {
        let sample = std::mem::size_of::<T>() as u64;
        let sc = layout.spectrum_cols() as u64;
        2 * sample * (layout.padded_rows as u64 * sc + layout.rows as u64 * sc)
    }

    /// out = IFFT(FFT(input) · spectrum) on the padded grid, first rows × cols kept, spread
    /// over `threads` (clamped to 1 and the threads the arrays were allocated for).
    pub fn convolve(
        &mut self,
        layout: Layout,
        plans: &Plans<T>,
        spectrum: &[T],
        (input, out): (&[f64], &mut [f64]),
        threads: usize,
    ) {
        assert_eq!(input.len(), layout.rows * layout.cols);
        assert_eq!(out.len(), layout.rows * layout.cols);
        let threads = threads.clamp(1, self.scratch.len());
        self.forward_rows(layout, plans, input, threads);
        self.columns_multiply(layout, plans, spectrum, threads);
        self.inverse_rows(layout, plans, out, threads);
    }

    fn rows_per_chunk(layout: Layout, threads: usize) -> usize {
        layout.rows.div_ceil(threads).div_ceil(TILE) * TILE
    }

    fn forward_rows(&mut self, layout: Layout, plans: &Plans<T>, input: &[f64], threads: usize) {
        let (cols, sc, rpc) = (
            layout.cols,
            layout.spectrum_cols(),
            Self::rows_per_chunk(layout, threads),
        );
        let transform = &plans.row;
        self.row_spectra
            .par_chunks_mut(sc * rpc)
            .zip(input.par_chunks(cols * rpc))
            .zip(self.scratch[..threads].par_iter_mut())
            .for_each(|((spectra, rows_in), s)| {
                for (spectrum, row) in spectra.chunks_mut(sc).zip(rows_in.chunks(cols)) {
                    if row.iter().all(|&v| v == 0.0) {
                        spectrum.fill(Complex::default());
                        continue;
                    }
                    let used = cols.div_ceil(2);
                    narrow(&mut s.packed_row[..used], row);
                    s.packed_row[used..].fill(Complex::default());
                    transform.forward(&mut s.packed_row, spectrum, &mut s.fft);
                }
            });
    }

    fn columns_multiply(
        &mut self,
        layout: Layout,
        plans: &Plans<T>,
        spectrum: &[T],
        threads: usize,
    ) {
        let (rows, pr, sc) = (layout.rows, layout.padded_rows, layout.spectrum_cols());
        let cols_per_chunk = sc.div_ceil(threads);
        let row_spectra = &self.row_spectra;
        let (fwd, inv) = (&plans.column_forward, &plans.column_inverse);
        self.column_spectra
            .par_chunks_mut(pr * cols_per_chunk)
            .enumerate()
            .zip(self.scratch[..threads].par_iter_mut())
            .for_each(|((chunk_index, columns), s)| {
                let c0 = chunk_index * cols_per_chunk;
                // TILE columns at a time: each row's TILE bins are one cache line, read once;
                // then each column is transformed, multiplied and transformed back in L1.
                for (tile_index, tile) in columns.chunks_mut(pr * TILE).enumerate() {
                    let c = c0 + tile_index * TILE;
                    let width = tile.len() / pr;
                    transpose(row_spectra, (sc, c), tile, (pr, 0), (rows, width));
                    for (column, kernel) in tile.chunks_mut(pr).zip(spectrum[c * pr..].chunks(pr)) {
                        column[rows..].fill(Complex::default());
                        fwd.process_with_scratch(column, &mut s.fft);
                        scale(column, kernel);
                        inv.process_with_scratch(column, &mut s.fft);
                    }
                }
            });
    }

    fn inverse_rows(&mut self, layout: Layout, plans: &Plans<T>, out: &mut [f64], threads: usize) {
        let (cols, pr, sc) = (layout.cols, layout.padded_rows, layout.spectrum_cols());
        let rpc = Self::rows_per_chunk(layout, threads);
        let nyquist_is_real = layout.padded_cols % 2 == 0;
        let transform = &plans.row;
        let columns = &self.column_spectra;
        out.par_chunks_mut(cols * rpc)
            .enumerate()
            .zip(self.scratch[..threads].par_iter_mut())
            .for_each(|((chunk_index, out_rows), s)| {
                for (tile_index, out_tile) in out_rows.chunks_mut(cols * TILE).enumerate() {
                    let r0 = chunk_index * rpc + tile_index * TILE;
                    let tile_rows = out_tile.len() / cols;
                    transpose(
                        columns,
                        (pr, r0),
                        &mut s.spectrum_rows,
                        (sc, 0),
                        (sc, tile_rows),
                    );
                    for (t, out_row) in out_tile.chunks_mut(cols).enumerate() {
                        let spectrum = &mut s.spectrum_rows[t * sc..(t + 1) * sc];
                        // The kernel and input are real: these bins are real up to rounding.
                        spectrum[0].im = T::default();
                        if nyquist_is_real {
                            spectrum[sc - 1].im = T::default();
                        }
                        transform.inverse(spectrum, &mut s.packed_row, &mut s.fft);
                        widen(out_row, &s.packed_row);
                    }
                }
            });
    }
}

/// Source lines moved together by [`transpose`].
const BLOCK: usize = 4;

dispatch_avx2! {
    /// dst[k · dst_stride + dst_at + i] = src[i · src_stride + src_at + k] for `shape` =
    /// (`lines`, `run`): source lines i and elements k of each, with the strides and offsets of
    /// `src_layout` and `dst_layout`: one tile's gather between row-major and
    /// column-major spectra. [`BLOCK`] source lines at a time, so each destination line gets
    /// whole runs of BLOCK elements (one 32-byte store of f32 bins, where the element-by-element
    /// copy made four scattered ones), each source line asked for [`PREFETCH_AHEAD`] lines
    /// ahead.
    fn transpose<E: Copy>(
        src: &[E],
        src_layout: (usize, usize),
        dst: &mut [E],
        dst_layout: (usize, usize),
        shape: (usize, usize),
    ) {
        let ((src_stride, src_at), (dst_stride, dst_at)) = (src_layout, dst_layout);
        let (lines, run) = shape;
        let line = |i: usize| &src[i * src_stride + src_at..i * src_stride + src_at + run];
        let blocked = lines / BLOCK * BLOCK;
        for i0 in (0..blocked).step_by(BLOCK) {
            for i in i0..i0 + BLOCK {
                let ahead = (i + PREFETCH_AHEAD) * src_stride + src_at;
                prefetch_read(src, ahead..ahead + run);
            }
            let block: [&[E]; BLOCK] = std::array::from_fn(|b| line(i0 + b));
            for k in 0..run {
                let at = k * dst_stride + dst_at + i0;
                for (d, source) in dst[at..at + BLOCK].iter_mut().zip(block) {
                    *d = source[k];
                }
            }
        }
        for i in blocked..lines {
            let ahead = (i + PREFETCH_AHEAD) * src_stride + src_at;
            prefetch_read(src, ahead..ahead + run);
            for (k, &v) in line(i).iter().enumerate() {
                dst[k * dst_stride + dst_at + i] = v;
            }
        }
    }
}

dispatch_avx2! {
    /// dst = src in the pipeline's sample type, packed two samples to a complex value (the
    /// last one's imaginary part zero if `src` is odd).
    fn narrow<T: Sample>(dst: &mut [Complex<T>], src: &[f64]) {
        let pairs = src.chunks_exact(2);
        let odd = pairs.remainder();
        for (d, pair) in dst.iter_mut().zip(pairs) {
            *d = Complex::new(T::from_double(pair[0]), T::from_double(pair[1]));
        }
        if let [last] = odd {
            dst[src.len() / 2] = Complex::new(T::from_double(*last), T::default());
        }
    }
}

dispatch_avx2! {
    /// column ·= kernel, bin by bin (the kernel's spectrum is real).
    fn scale<T: Sample>(column: &mut [Complex<T>], kernel: &[T]) {
        for (v, &k) in column.iter_mut().zip(kernel) {
            *v = *v * k;
        }
    }
}

dispatch_avx2! {
    /// dst = the samples packed two to a complex value in `src`, in f64 (as many as `dst`
    /// holds).
    fn widen<T: Sample>(dst: &mut [f64], src: &[Complex<T>]) {
        let last_pair = dst.len() / 2;
        let mut pairs = dst.chunks_exact_mut(2);
        for (d, v) in (&mut pairs).zip(src) {
            d[0] = v.re.to_double();
            d[1] = v.im.to_double();
        }
        if let [last] = pairs.into_remainder() {
            *last = src[last_pair].re.to_double();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The blocked transpose against its definition, on shapes with lines left over after
    /// the blocks and offsets inside longer lines.
    #[test]
    fn transpose_moves_every_element_where_its_definition_says() {
        for (lines, run) in [(1, 1), (3, 8), (4, 8), (9, 5), (13, 8)] {
            let (src_stride, src_at, dst_stride, dst_at) = (run + 3, 2, lines + 5, 1);
            let src: Vec<usize> = (0..lines * src_stride).collect();
            let mut dst = vec![usize::MAX; run * dst_stride];
            transpose(
                &src,
                (src_stride, src_at),
                &mut dst,
                (dst_stride, dst_at),
                (lines, run),
            );
            for (j, &v) in dst.iter().enumerate() {
                let (k, i) = (j / dst_stride, (j % dst_stride).wrapping_sub(dst_at));
                let expected = if i < lines {
                    src[i * src_stride + src_at + k]
                } else {
                    usize::MAX
                };
                assert_eq!(v, expected, "{lines} x {run}, destination {j}");
            }
        }
    }

    /// out for a pseudo-random input and spectrum, spread over `threads`.
    fn convolved_on<T: Sample>(layout: Layout, threads: usize) -> Vec<f64> {
        let plans = Plans::<T>::new(layout);
        let spectrum: Vec<T> = (0..layout.spectrum_cols() * layout.padded_rows)
            .map(|k| T::from_double(((k * 31) % 17) as f64 / 17.0))
            .collect();
        let input: Vec<f64> = (0..layout.rows * layout.cols)
            .map(|k| ((k * 7919) % 101) as f64 / 101.0)
            .collect();
        let mut out = vec![0.0; input.len()];
        ConvolutionBuffers::new(layout, &plans, 3).convolve(
            layout,
            &plans,
            &spectrum,
            (&input, &mut out),
            threads,
        );
        out
    }

    /// Every row and column is transformed alone, so the convolution is the same to the bit
    /// on one, two or three threads (a `CoreShare` changes the count between convolutions).
    #[test]
    fn a_convolution_is_the_same_to_the_bit_on_any_number_of_threads() {
        let layout = Layout::padded(37, 29);
        for threads in [2, 3] {
            assert_eq!(
                convolved_on::<f64>(layout, threads),
                convolved_on::<f64>(layout, 1)
            );
            assert_eq!(
                convolved_on::<f32>(layout, threads),
                convolved_on::<f32>(layout, 1)
            );
        }
    }

    #[test]
    fn fast_lengths_are_smooth_and_even() {
        assert_eq!(row_fft_length(1636), 1680);
        assert_eq!(row_fft_length(720), 720);
        assert_eq!(row_fft_length(2), 2);
        assert_eq!(row_fft_length(11), 12);
        assert_eq!(column_fft_length(200), 216);
        assert_eq!(column_fft_length(400), 432);
        assert_eq!(column_fft_length(910), 1024);
        assert_eq!(column_fft_length(2), 2);
        assert_eq!(column_fft_length(11), 12);
        assert_eq!(column_fft_length(55), 64);
    }
}
