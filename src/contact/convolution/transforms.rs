//! The padded FFT convolution pipeline, generic over the sample type: f64 for every exact
//! deflection, f32 for the search directions and guide deflections of the contact iteration
//! (half the memory traffic and twice the SIMD width; see `Tolerance::single_precision_search`
//! for why that keeps the f64 accuracy).
//!
//! Rows are transformed (real to complex, `convolution/real_rows.rs`) skipping the padding
//! rows and the rows that are all zero; columns (complex) are gathered in tiles and each is
//! transformed, multiplied by the kernel's real spectrum and transformed back while it is in
//! L1, and written back over the row spectra; the inverse row transforms read those in place
//! and skip the rows that are not needed. Rows and column ranges are split across rayon's
//! threads, one scratch set per thread, allocated once. Every row and column is transformed
//! alone, so the result does not depend on how many threads share the work.

use std::sync::Arc;

use rayon::prelude::*;
use rustfft::num_complex::Complex;
use rustfft::{Fft, FftNum, FftPlanner};

use super::real_rows::RealRowTransform;
use crate::simd::{dispatch_avx2, prefetch_read};

/// Columns moved together in a tile, to keep the reads of each row spectrum in cache lines.
const TILE: usize = 8;
/// How many rows ahead the tile gather asks for the cache lines it will read. It reads one
/// tile's bins from every row spectrum, a page or more apart at 2.2 mm, a stride the hardware
/// prefetchers do not follow: asked 24 ahead, the transposes took about half the time
/// (docs/physics.md, round 8); 3, 6 and 12 gained less, 40 and 64 no more.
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
/// TILE padded columns and the FFT scratch.
pub(crate) struct Scratch<T: Sample> {
    pub packed_row: Vec<Complex<T>>,
    pub tile: Vec<Complex<T>>,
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
            tile: vec![Complex::default(); TILE * layout.padded_rows],
            fft: vec![Complex::default(); fft_len],
        }
    }
}

/// The work arrays of one convolution pipeline: the spectra of the grid's rows, which the
/// column stage overwrites with the convolved spectra, and each thread's scratch.
pub(crate) struct ConvolutionBuffers<T: Sample> {
    row_spectra: Vec<Complex<T>>,
    scratch: Vec<Scratch<T>>,
}

impl<T: Sample> ConvolutionBuffers<T> {
    pub fn new(layout: Layout, plans: &Plans<T>, threads: usize) -> Self {
        let sc = layout.spectrum_cols();
        ConvolutionBuffers {
            row_spectra: vec![Complex::default(); layout.rows * sc],
            scratch: (0..threads.max(1))
                .map(|_| Scratch::new(layout, plans))
                .collect(),
        }
    }

    /// Bytes held for a layout (the row spectra; the scratch per thread is a few rows).
    pub fn memory_estimate_bytes(layout: Layout) -> u64 {
        let sample = std::mem::size_of::<T>() as u64;
        2 * sample * layout.rows as u64 * layout.spectrum_cols() as u64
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
        layout.rows.div_ceil(threads)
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

    /// Each thread takes a range of bins of every row spectrum, TILE at a time: gathered into
    /// its tile (each row's TILE bins are one cache line, read once), each column transformed,
    /// multiplied and transformed back in L1, and the first `rows` values scattered back over
    /// the lines the gather just read, which are still in cache.
    fn columns_multiply(
        &mut self,
        layout: Layout,
        plans: &Plans<T>,
        spectrum: &[T],
        threads: usize,
    ) {
        let (rows, pr, sc) = (layout.rows, layout.padded_rows, layout.spectrum_cols());
        let cols_per_chunk = sc.div_ceil(threads);
        let mut ranges: Vec<Vec<&mut [Complex<T>]>> =
            (0..threads).map(|_| Vec::with_capacity(rows)).collect();
        for row in self.row_spectra.chunks_mut(sc) {
            let mut rest = row;
            for range in ranges.iter_mut() {
                let (head, tail) = rest.split_at_mut(cols_per_chunk.min(rest.len()));
                range.push(head);
                rest = tail;
            }
        }
        let (fwd, inv) = (&plans.column_forward, &plans.column_inverse);
        ranges
            .into_par_iter()
            .enumerate()
            .zip(self.scratch[..threads].par_iter_mut())
            .for_each(|((chunk_index, mut lines), s)| {
                let c0 = chunk_index * cols_per_chunk;
                let width_here = lines.first().map_or(0, |line| line.len());
                for t0 in (0..width_here).step_by(TILE) {
                    let width = TILE.min(width_here - t0);
                    let tile = &mut s.tile[..width * pr];
                    gather_tile(&lines, t0, tile, pr);
                    let c = c0 + t0;
                    for (column, kernel) in tile.chunks_mut(pr).zip(spectrum[c * pr..].chunks(pr)) {
                        column[rows..].fill(Complex::default());
                        fwd.process_with_scratch(column, &mut s.fft);
                        scale(column, kernel);
                        inv.process_with_scratch(column, &mut s.fft);
                    }
                    scatter_tile(tile, pr, &mut lines, t0);
                }
            });
    }

    fn inverse_rows(&mut self, layout: Layout, plans: &Plans<T>, out: &mut [f64], threads: usize) {
        let (cols, sc) = (layout.cols, layout.spectrum_cols());
        let rpc = Self::rows_per_chunk(layout, threads);
        let transform = &plans.row;
        self.row_spectra
            .par_chunks_mut(sc * rpc)
            .zip(out.par_chunks_mut(cols * rpc))
            .zip(self.scratch[..threads].par_iter_mut())
            .for_each(|((spectra, out_rows), s)| {
                for (spectrum, out_row) in spectra.chunks_mut(sc).zip(out_rows.chunks_mut(cols)) {
                    // The kernel and input are real, and the rows even: these bins are real up to
                    // rounding.
                    spectrum[0].im = T::default();
                    spectrum[sc - 1].im = T::default();
                    transform.inverse(spectrum, &mut s.packed_row, &mut s.fft);
                    widen(out_row, &s.packed_row);
                }
            });
    }
}

/// Lines moved together by [`gather_tile`].
const BLOCK: usize = 4;

dispatch_avx2! {
    /// tile[k · pr + i] = lines[i][t0 + k] for every line i and the tile's tile.len() / pr
    /// columns k: one tile's gather from the row spectra. [`BLOCK`] lines at a time, so each
    /// tile column gets whole runs of BLOCK values (one 32-byte store of f32 bins, where the
    /// value-by-value copy made four scattered ones), each line asked for [`PREFETCH_AHEAD`]
    /// lines ahead.
    fn gather_tile<E: Copy>(lines: &[&mut [E]], t0: usize, tile: &mut [E], pr: usize) {
        let width = tile.len() / pr;
        let prefetch = |i: usize| {
            if let Some(line) = lines.get(i + PREFETCH_AHEAD) {
                prefetch_read(line, t0..t0 + width);
            }
        };
        let blocked = lines.len() / BLOCK * BLOCK;
        for i0 in (0..blocked).step_by(BLOCK) {
            (i0..i0 + BLOCK).for_each(prefetch);
            let block: [&[E]; BLOCK] = std::array::from_fn(|b| &lines[i0 + b][t0..t0 + width]);
            for k in 0..width {
                let at = k * pr + i0;
                for (d, line) in tile[at..at + BLOCK].iter_mut().zip(block) {
                    *d = line[k];
                }
            }
        }
        for (i, line) in lines.iter().enumerate().skip(blocked) {
            prefetch(i);
            for (k, &v) in line[t0..t0 + width].iter().enumerate() {
                tile[k * pr + i] = v;
            }
        }
    }
}

dispatch_avx2! {
    /// lines[i][t0 + k] = tile[k · pr + i]: the tile's first lines.len() values of each column
    /// back into the row spectra, one line's run at a time (its lines are in cache from the
    /// gather).
    fn scatter_tile<E: Copy>(tile: &[E], pr: usize, lines: &mut [&mut [E]], t0: usize) {
        let width = tile.len() / pr;
        for (i, line) in lines.iter_mut().enumerate() {
            for (k, d) in line[t0..t0 + width].iter_mut().enumerate() {
                *d = tile[k * pr + i];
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

    /// The blocked gather against its definition, on line counts with lines left over after
    /// the blocks and tiles inside longer lines, and the scatter putting every value back.
    #[test]
    fn a_tile_is_gathered_and_scattered_where_its_definition_says() {
        for (count, width) in [(1, 1), (3, 8), (4, 8), (9, 5), (13, 8)] {
            let (len, t0, pr) = (width + 3, 2, count + 5);
            let mut rows: Vec<Vec<usize>> = (0..count)
                .map(|i| (0..len).map(|j| i * len + j).collect())
                .collect();
            let mut lines: Vec<&mut [usize]> = rows.iter_mut().map(|r| &mut r[..]).collect();
            let mut tile = vec![usize::MAX; width * pr];
            gather_tile(&lines, t0, &mut tile, pr);
            for (j, &v) in tile.iter().enumerate() {
                let (k, i) = (j / pr, j % pr);
                let expected = if i < count {
                    i * len + t0 + k
                } else {
                    usize::MAX
                };
                assert_eq!(v, expected, "{count} x {width}, tile value {j}");
            }
            for line in lines.iter_mut() {
                line[t0..t0 + width].fill(0);
            }
            scatter_tile(&tile, pr, &mut lines, t0);
            for (i, row) in rows.iter().enumerate() {
                assert!(row.iter().enumerate().all(|(j, &v)| v == i * len + j));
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
