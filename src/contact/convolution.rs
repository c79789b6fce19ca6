//! Deflection u = K * p of the half-space under the plate by FFT convolution, laid out for a
//! finite plate ("DC-FFT"): the grid is zero-padded to at least 2N × 2M, the kernel is stored at
//! wrapped offsets and the pressure is zero in the padding, so no periodic images take part.
//!
//! The kernel is even in both axes, so its transform is real; it is computed once per grid and
//! shared (read-only) by every solver on that grid. The transforms themselves, in f64 or f32,
//! are in `convolution/transforms.rs`.

use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};

use rayon::prelude::*;
use rustfft::num_complex::Complex;

use super::kernel::square_cell_influence_m;

mod real_rows;
mod transforms;

use transforms::{ConvolutionBuffers, Layout, Plans, Scratch};

/// Grids with fewer cells than this are convolved on one thread: below it rayon's overhead
/// costs more than the second core gives (measured: 100 × 180 runs no faster on two threads).
const PARALLEL_MIN_CELLS: usize = 40_000;

/// Kernels kept by [`HalfSpaceKernel::shared`].
const CACHED_KERNELS: usize = 6;
/// Larger kernels (grids finer than about 1.5 mm on the paper's plate) are not kept.
const MAX_CACHED_KERNEL_BYTES: u64 = 48 << 20;

type KernelKey = (usize, usize, u64);
static KERNELS: std::sync::Mutex<Vec<(KernelKey, Arc<HalfSpaceKernel>)>> =
    std::sync::Mutex::new(Vec::new());

/// The influence kernel of one grid and its transforms, shared by all solvers on that grid.
pub struct HalfSpaceKernel {
    layout: Layout,
    /// Real transform of the wrapped kernel, scaled by 1/(padded size), `[column][padded row]`.
    spectrum: Vec<f64>,
    /// The same spectrum rounded to f32, for the single-precision pipeline.
    spectrum_single: Vec<f32>,
    /// Deflection per unit scaled pressure at offset (|Δi|, |Δj|), `[|Δi|][|Δj|]`, covering
    /// every offset of the padded grid (so at least rows × cols).
    quarter: Vec<f64>,
    quarter_cols: usize,
    stencil: [f64; 9],
    plans: Plans<f64>,
    plans_single: Plans<f32>,
}

impl HalfSpaceKernel {
    /// Kernel of a `rows × cols` grid of square cells of side `spacing_m`.
    pub fn new(rows: usize, cols: usize, spacing_m: f64) -> Arc<Self> {
        let layout = Layout::padded(rows, cols);
        let (quarter_rows, quarter_cols) = (layout.padded_rows / 2 + 1, layout.padded_cols / 2 + 1);
        // Each coefficient is a few logarithms: a twentieth of a 10 mm curve on one core.
        let quarter = (0..quarter_rows * quarter_cols)
            .into_par_iter()
            .map(|k| {
                let (a, b) = ((k / quarter_cols) as f64, (k % quarter_cols) as f64);
                square_cell_influence_m(b * spacing_m, a * spacing_m, spacing_m)
            })
            .collect();
        let mut kernel = HalfSpaceKernel {
            layout,
            spectrum: Vec::new(),
            spectrum_single: Vec::new(),
            quarter,
            quarter_cols,
            stencil: [0.0; 9],
            plans: Plans::new(layout),
            plans_single: Plans::new(layout),
        };
        kernel.spectrum = kernel.wrapped_spectrum();
        kernel.spectrum_single = kernel.spectrum.iter().map(|&v| v as f32).collect();
        kernel.stencil = kernel.inverse_stencil_3x3();
        Arc::new(kernel)
    }

    /// The kernel of a grid, built once and then shared: the last few kernels are kept, so
    /// the planning grid, the curve, the flat reference and the contact map of one scenario,
    /// and a changed scenario on the same grid, do not rebuild it.
    pub fn shared(rows: usize, cols: usize, spacing_m: f64) -> Arc<Self> {
        let key = (rows, cols, spacing_m.to_bits());
        let found = KERNELS.lock().ok().and_then(|mut cache| {
            let k = cache.iter().position(|(k, _)| *k == key)?;
            let entry = cache.remove(k);
            let kernel = entry.1.clone();
            cache.push(entry);
            Some(kernel)
        });
        if let Some(kernel) = found {
            return kernel;
        }
        let kernel = Self::new(rows, cols, spacing_m);
        if Self::memory_estimate_bytes(rows, cols) <= MAX_CACHED_KERNEL_BYTES
            && let Ok(mut cache) = KERNELS.lock()
        {
            if cache.len() >= CACHED_KERNELS {
                cache.remove(0);
            }
            cache.push((key, kernel.clone()));
        }
        kernel
    }

    /// Bytes a kernel and one operator hold for a `rows × cols` grid.
    pub fn memory_estimate_bytes(rows: usize, cols: usize) -> u64 {
        let layout = Layout::padded(rows, cols);
        let (pr, sc) = (layout.padded_rows as u64, layout.spectrum_cols() as u64);
        // Spectra (f64 + f32) + quarter table (f64) + the f64 and f32 work arrays.
        pr * sc * 12
            + (pr / 2 + 1) * sc * 8
            + ConvolutionBuffers::<f64>::memory_estimate_bytes(layout)
            + ConvolutionBuffers::<f32>::memory_estimate_bytes(layout)
    }

    /// Grid rows.
    pub fn rows(&self) -> usize {
        self.layout.rows
    }

    /// Grid columns.
    pub fn cols(&self) -> usize {
        self.layout.cols
    }

    /// Influence coefficient (deflection per unit scaled pressure) at offset (di, dj) cells.
    pub fn influence(&self, di: usize, dj: usize) -> f64 {
        self.quarter[di * self.quarter_cols + dj]
    }

    /// The row of influence coefficients at row offset `di`, for column offsets 0..cols.
    pub fn influence_row(&self, di: usize) -> &[f64] {
        &self.quarter[di * self.quarter_cols..di * self.quarter_cols + self.layout.cols]
    }

    /// The 3 × 3 core of the approximate inverse K⁻¹, row-major (see [`Self::inverse_stencil_3x3`]).
    pub fn inverse_stencil(&self) -> [f64; 9] {
        self.stencil
    }

    fn wrapped_spectrum(&self) -> Vec<f64> {
        let layout = self.layout;
        let (pr, pc, sc) = (
            layout.padded_rows,
            layout.padded_cols,
            layout.spectrum_cols(),
        );
        let wrapped = |k: usize, n: usize| k.min(n - k);
        let mut scratch = Scratch::new(layout, &self.plans);
        let mut transposed = vec![Complex::default(); sc * pr];
        let mut bins = vec![Complex::default(); sc];
        for i in 0..pr {
            let a = wrapped(i, pr);
            let at = |j: usize| self.quarter[a * self.quarter_cols + wrapped(j, pc)];
            for (j, v) in scratch.packed_row.iter_mut().enumerate() {
                *v = Complex::new(at(2 * j), at(2 * j + 1));
            }
            self.plans
                .row
                .forward(&mut scratch.packed_row, &mut bins, &mut scratch.fft);
            for (c, v) in bins.iter().enumerate() {
                transposed[c * pr + i] = *v;
            }
        }
        self.plans
            .column_forward
            .process_with_scratch(&mut transposed, &mut scratch.fft);
        let scale = 1.0 / (pr * pc) as f64;
        transposed.iter().map(|z| z.re * scale).collect()
    }

    /// The 3 × 3 core of the inverse operator K⁻¹ around the grid centre, row-major: the
    /// response of the reciprocal kernel spectrum (Vollebregt's FFT-based approximate inverse)
    /// to a unit value at the centre cell. Offsets outside a tiny grid are zero.
    fn inverse_stencil_3x3(&self) -> [f64; 9] {
        let layout = self.layout;
        let size2 = ((layout.padded_rows * layout.padded_cols) as f64).powi(2);
        let floor = self.spectrum.iter().copied().fold(0.0, f64::max) * 1e-9;
        let reciprocal: Vec<f64> = self
            .spectrum
            .iter()
            .map(|k| 1.0 / (k.max(floor) * size2))
            .collect();
        let (rows, cols) = (layout.rows, layout.cols);
        let (ci, cj) = (rows / 2, cols / 2);
        let mut delta = vec![0.0; rows * cols];
        delta[ci * cols + cj] = 1.0;
        let mut response = vec![0.0; rows * cols];
        let threads = self.max_threads(&Threads::Auto);
        ConvolutionBuffers::new(layout, &self.plans, threads).convolve(
            layout,
            &self.plans,
            &reciprocal,
            (&delta, &mut response),
            threads,
        );
        let mut stencil = [0.0; 9];
        for (k, v) in stencil.iter_mut().enumerate() {
            let (i, j) = ((ci + k / 3).checked_sub(1), (cj + k % 3).checked_sub(1));
            if let (Some(i), Some(j)) = (i, j)
                && i < rows
                && j < cols
            {
                *v = response[i * cols + j];
            }
        }
        stencil
    }

    /// The most threads one operator on this grid uses.
    fn max_threads(&self, threads: &Threads) -> usize {
        match threads {
            Threads::One => 1,
            _ if self.layout.rows * self.layout.cols < PARALLEL_MIN_CELLS => 1,
            Threads::Auto | Threads::Shared(_) => rayon::current_num_threads().max(1),
        }
    }
}

/// How many threads one operator spreads its transforms over.
#[derive(Debug, Clone)]
pub enum Threads {
    /// All of rayon's threads on grids large enough to pay for it, one below.
    Auto,
    /// One thread (when the caller already runs several operators in parallel).
    One,
    /// On grids large enough, rayon's threads divided among the operators of a [`CoreShare`]
    /// still at work, read at every convolution: the last chain of a curve still running gets
    /// the cores the others have freed.
    Shared(Arc<CoreShare>),
}

/// Rayon's threads shared by operators that run at the same time (the fine chains of one
/// curve), each taking its part of them while its holder is [`CoreShare::join`]ed.
#[derive(Debug, Default)]
pub struct CoreShare {
    sharers: AtomicUsize,
}

impl CoreShare {
    /// A share with no sharers yet.
    pub fn new() -> Arc<Self> {
        Arc::new(CoreShare::default())
    }

    /// Counts one more sharer until the returned guard is dropped.
    pub fn join(self: &Arc<Self>) -> CoreShareGuard {
        self.sharers.fetch_add(1, Ordering::Relaxed);
        CoreShareGuard(self.clone())
    }

    /// Each sharer's part of `threads`: at least one.
    fn part_of(&self, threads: usize) -> usize {
        (threads / self.sharers.load(Ordering::Relaxed).max(1)).max(1)
    }
}

/// One sharer of a [`CoreShare`], counted until dropped.
#[derive(Debug)]
pub struct CoreShareGuard(Arc<CoreShare>);

impl Drop for CoreShareGuard {
    fn drop(&mut self) {
        self.0.sharers.fetch_sub(1, Ordering::Relaxed);
    }
}

/// The influence operator of the half-space on one grid, for a unit contact modulus: apply it
/// to a pressure p (Pa) and divide by E* to get the deflection in m.
pub struct HalfSpaceOperator {
    kernel: Arc<HalfSpaceKernel>,
    threads: Threads,
    max_threads: usize,
    buffers: ConvolutionBuffers<f64>,
    /// Work arrays of the single-precision pipeline, allocated on first use.
    buffers_single: Option<ConvolutionBuffers<f32>>,
}

impl HalfSpaceOperator {
    /// An operator with its own work arrays on a shared kernel.
    pub fn new(kernel: Arc<HalfSpaceKernel>, threads: Threads) -> Self {
        let max_threads = kernel.max_threads(&threads);
        let buffers = ConvolutionBuffers::new(kernel.layout, &kernel.plans, max_threads);
        HalfSpaceOperator {
            kernel,
            threads,
            max_threads,
            buffers,
            buffers_single: None,
        }
    }

    /// The shared kernel.
    pub fn kernel(&self) -> &Arc<HalfSpaceKernel> {
        &self.kernel
    }

    /// Threads the next convolution spreads over.
    fn threads_now(&self) -> usize {
        match &self.threads {
            Threads::Shared(share) => share.part_of(self.max_threads),
            Threads::Auto | Threads::One => self.max_threads,
        }
    }

    /// u = K * p for a unit contact modulus: `pressure` and `deflection` are row-major
    /// `rows × cols`; `deflection` is overwritten.
    pub fn apply(&mut self, pressure: &[f64], deflection: &mut [f64]) {
        let (kernel, threads) = (&self.kernel, self.threads_now());
        self.buffers.convolve(
            kernel.layout,
            &kernel.plans,
            &kernel.spectrum,
            (pressure, deflection),
            threads,
        );
    }

    /// u ≈ K * p with the transforms in single precision (relative error about 1e-7 of the
    /// largest |u|): for search directions, never for a deflection convergence is judged on.
    pub fn apply_single_precision(&mut self, pressure: &[f64], deflection: &mut [f64]) {
        let (kernel, threads, max_threads) = (&self.kernel, self.threads_now(), self.max_threads);
        self.buffers_single
            .get_or_insert_with(|| {
                ConvolutionBuffers::new(kernel.layout, &kernel.plans_single, max_threads)
            })
            .convolve(
                kernel.layout,
                &kernel.plans_single,
                &kernel.spectrum_single,
                (pressure, deflection),
                threads,
            );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Direct O(N) sum of the same influence coefficients at cell (i, j): the reference for
    /// the FFT path.
    fn direct_at(
        pressure: &[f64],
        (rows, cols): (usize, usize),
        spacing: f64,
        (i, j): (usize, usize),
    ) -> f64 {
        let mut sum = 0.0;
        for k in 0..rows {
            for l in 0..cols {
                let dx = (j as f64 - l as f64) * spacing;
                let dy = (i as f64 - k as f64) * spacing;
                sum += square_cell_influence_m(dx, dy, spacing) * pressure[k * cols + l];
            }
        }
        sum
    }

    /// The direct sum at every cell.
    fn direct(pressure: &[f64], rows: usize, cols: usize, spacing: f64) -> Vec<f64> {
        (0..rows * cols)
            .map(|c| direct_at(pressure, (rows, cols), spacing, (c / cols, c % cols)))
            .collect()
    }

    fn pseudo_random_pressure(rows: usize, cols: usize) -> Vec<f64> {
        (0..rows * cols)
            .map(|k| ((k * 7919) % 101 + 1) as f64 / 101.0)
            .collect()
    }

    fn check_against_direct(rows: usize, cols: usize) {
        let spacing = 0.003;
        let pressure = pseudo_random_pressure(rows, cols);
        let mut op =
            HalfSpaceOperator::new(HalfSpaceKernel::new(rows, cols, spacing), Threads::Auto);
        let mut u = vec![0.0; rows * cols];
        op.apply(&pressure, &mut u);
        let reference = direct(&pressure, rows, cols, spacing);
        let scale = reference.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for (a, b) in u.iter().zip(&reference) {
            assert!((a - b).abs() < 1e-12 * scale, "{a} vs {b}");
        }
    }

    #[test]
    fn fft_convolution_equals_direct_sum() {
        check_against_direct(1, 1);
        check_against_direct(7, 11);
        check_against_direct(16, 9);
        check_against_direct(33, 40);
    }

    #[test]
    fn multithreaded_path_equals_direct_sum_at_sampled_cells() {
        let (rows, cols, spacing) = (201, 203, 0.002);
        assert!(rows * cols >= PARALLEL_MIN_CELLS);
        let pressure = pseudo_random_pressure(rows, cols);
        let mut op =
            HalfSpaceOperator::new(HalfSpaceKernel::new(rows, cols, spacing), Threads::Auto);
        let mut u = vec![0.0; rows * cols];
        op.apply(&pressure, &mut u);
        for &(i, j) in &[(0, 0), (200, 202), (100, 3), (7, 150), (199, 1)] {
            let sum = direct_at(&pressure, (rows, cols), spacing, (i, j));
            assert!(
                (u[i * cols + j] - sum).abs() < 1e-12 * sum,
                "({i},{j}): {} {sum}",
                u[i * cols + j]
            );
        }
    }

    #[test]
    fn single_precision_path_is_within_1e_6_of_the_direct_sum() {
        let (rows, cols, spacing) = (33, 40, 0.003);
        let pressure = pseudo_random_pressure(rows, cols);
        let mut op =
            HalfSpaceOperator::new(HalfSpaceKernel::new(rows, cols, spacing), Threads::Auto);
        let mut u = vec![0.0; rows * cols];
        op.apply_single_precision(&pressure, &mut u);
        let reference = direct(&pressure, rows, cols, spacing);
        let scale = reference.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let worst = u
            .iter()
            .zip(&reference)
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        assert!(worst < 1e-6 * scale, "{worst:e} of {scale:e}");
        assert!(
            worst > 0.0,
            "the single-precision path must not be the f64 one"
        );
    }

    /// Pressure on a few small spots, most rows empty (the start of a curve), applied after a
    /// dense one on the same operator: the skipped empty rows must not keep the dense
    /// pressure's spectra.
    #[test]
    fn sparse_rows_after_a_dense_pressure_equal_the_direct_sum() {
        let (rows, cols, spacing) = (30, 41, 0.003);
        let mut op =
            HalfSpaceOperator::new(HalfSpaceKernel::new(rows, cols, spacing), Threads::Auto);
        let mut sparse = vec![0.0; rows * cols];
        for (i, j, p) in [(3, 5, 1.0), (3, 6, 0.5), (17, 40, 2.0), (29, 0, 0.25)] {
            sparse[i * cols + j] = p;
        }
        let reference = direct(&sparse, rows, cols, spacing);
        let scale = reference.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let mut u = vec![0.0; rows * cols];
        for (tolerance, single) in [(1e-12, false), (1e-6, true)] {
            let dense = pseudo_random_pressure(rows, cols);
            if single {
                op.apply_single_precision(&dense, &mut u);
                op.apply_single_precision(&sparse, &mut u);
            } else {
                op.apply(&dense, &mut u);
                op.apply(&sparse, &mut u);
            }
            for (a, b) in u.iter().zip(&reference) {
                assert!(
                    (a - b).abs() < tolerance * scale,
                    "{a} vs {b} (f32: {single})"
                );
            }
        }
    }

    /// Each sharer's part of the threads: all of them with none or one at work, at least one
    /// each, and back to all once the others are done.
    #[test]
    fn a_core_share_splits_the_threads_among_the_sharers_still_at_work() {
        let share = CoreShare::new();
        assert_eq!(share.part_of(2), 2);
        let first = share.join();
        let second = share.join();
        assert_eq!((share.part_of(2), share.part_of(4)), (1, 2));
        let third = share.join();
        assert_eq!(share.part_of(2), 1);
        drop((first, third));
        assert_eq!(share.part_of(2), 2);
        drop(second);
        assert_eq!(share.part_of(2), 2);
    }

    /// The paper's plate (1.0 m × 1.8 m): kernels are kept down to 1.5 mm, not at 1.4 mm.
    #[test]
    fn kernels_are_kept_down_to_about_a_1_5_mm_grid() {
        let fits = |rows, cols| {
            HalfSpaceKernel::memory_estimate_bytes(rows, cols) <= MAX_CACHED_KERNEL_BYTES
        };
        assert!(fits(455, 818) && fits(667, 1200));
        assert!(!fits(714, 1286));
    }

    #[test]
    fn shared_kernels_are_reused_per_grid() {
        let a = HalfSpaceKernel::shared(12, 13, 0.004);
        let b = HalfSpaceKernel::shared(12, 13, 0.004);
        assert!(Arc::ptr_eq(&a, &b));
        let c = HalfSpaceKernel::shared(12, 13, 0.005);
        assert!(!Arc::ptr_eq(&a, &c));
    }

    #[test]
    fn inverse_stencil_is_a_positive_high_pass() {
        let kernel = HalfSpaceKernel::new(64, 64, 0.01);
        let s = kernel.inverse_stencil();
        assert!(s[4] > 0.0);
        assert!(s[1] < 0.0 && s[3] < 0.0);
        // Symbol at zero frequency positive and smaller than at the highest frequency.
        let low: f64 = s.iter().sum();
        let high = s[4] - s[1] - s[3] - s[5] - s[7] + s[0] + s[2] + s[6] + s[8];
        assert!(low > 0.0 && high > low, "{low} {high}");
    }
}
