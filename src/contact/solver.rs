//! Displacement-controlled normal contact of a rigid flat plate on an elastic half-space by a
//! bound-constrained conjugate gradient (docs/model.md#quasistatic-contact-solver).
//!
//! Unknown: the pressure p ≥ 0 on every cell. With the plate pressed a depth d past first
//! contact, the gap g = g0 − d + K p / E* must satisfy g ≥ 0, p ≥ 0, p g = 0. This is the
//! minimum of ½ pᵀKp + pᵀ(g0 − d) over p ≥ 0, whose gradient is the gap. The iteration works
//! on the scaled pressure p̃ = p / E*, so the operator K does not depend on E*.
//!
//! The method is Polonsky & Keer's conjugate gradient on the contact set (Wear 231, 1999) in
//! the form of Vollebregt's BCCG (J. Optim. Theory Appl. 162, 2014): the free set is every cell
//! in contact plus every cell that overlaps, cells that would go negative are truncated to zero
//! and the iteration continues with the Polak–Ribière β instead of restarting. It is
//! preconditioned with Vollebregt's FFT-based approximate inverse (J. Comput. Phys. 257, 2014),
//! the reciprocal of the kernel spectrum, truncated to its 3 × 3 core: on this problem the core
//! gives the same iteration counts as the full FFT inverse at a tiny fraction of its cost, and
//! keeps the count almost independent of the grid (measured: 82 → 43 iterations at 2.2 mm).
//! By default a coarse correction with one unknown per 0.1 m block of the free set settles
//! how the load is shared across the plate on top of it (`solver/deflation.rs`: 284 → 169
//! iterations on the 5 mm paper-reference curve).
//!
//! Convergence criterion (both must hold, on an exactly recomputed deflection, or with
//! single-precision search on the deflection carried from an exact start, `solver::anchor`):
//! - the rms of the last pressure update is at most `pressure_change` × rms pressure, and
//! - the rms gap over the contact set, and any overlap outside it, are at most `gap` × d.
//!
//! With the two-level preconditioner the reported force is that of one more preconditioned
//! step from the solution, sized without a convolution (`ContactSolver::force_correction`):
//! it carries a fraction of the solution's force error, so a tolerance may give looser
//! bounds for those solves (`Tolerance::corrected`, the curves' default).

use rayon::prelude::*;

use std::sync::Arc;

use super::convolution::{HalfSpaceKernel, HalfSpaceOperator, Threads};
use crate::error::{Error, Result};
use crate::monitor::Monitor;
use crate::simd::dispatch_avx2;
use crate::surface::Surface;

mod anchor;
mod deflation;
mod precondition;
mod start;

/// Which preconditioner the conjugate gradient uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Preconditioner {
    /// None: Polonsky–Keer's plain iteration (kept as the reference the fast path is checked
    /// against).
    None,
    /// The 3 × 3 core of the FFT-based approximate inverse of the influence kernel.
    InverseStencil,
    /// The same stencil corrected at the edges of the free set by a Schur complement
    /// (`solver/precondition.rs`): 9–13 % fewer iterations on the paper-reference curves.
    EdgeCorrectedStencil,
    /// The edge-corrected stencil plus a coarse correction with one unknown per block of the
    /// free set (`solver/deflation.rs`), on grids at least two blocks across.
    TwoLevel,
}

/// Convergence settings of the contact solver.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerance {
    /// Bound on rms(Δp) / rms(p) of the last update.
    pub pressure_change: f64,
    /// Bound on the rms contact-set gap and the largest overlap, relative to d.
    pub gap: f64,
    /// Iterations allowed per solve before it is reported as not converged.
    pub max_iterations: usize,
    /// Preconditioner.
    pub preconditioner: Preconditioner,
    /// Compute the response K t of each search direction with single-precision transforms
    /// (the curves' default, off for single solves), and the refreshes of the deflection as
    /// u = u_a + K_f32 (p − p_a) from the solve's start p_a, whose deflection u_a is exact;
    /// convergence is then judged on the deflection the iteration carries, with no f64
    /// convolution at the end. Its error is the f32 rounding of the change since the start,
    /// about 1e-7 of d (`solver::anchor`), so forces agree with the all-f64 solve to about
    /// 1e-7 (`tests/contact_speed.rs`), but the f32 rounding is not translation invariant, so
    /// two solves of shifted copies of a problem no longer agree to rounding.
    pub single_precision_search: bool,
    /// Looser bounds for the solves whose force is corrected (`SolveReport::force_n`: the
    /// two-level preconditioner with its coarse space, on grids at least 32 cells across);
    /// None keeps `pressure_change` and `gap` there too.
    pub corrected: Option<StopBounds>,
}

/// The bounds a solve stops at (as in [`Tolerance`]): its own, or `Tolerance::corrected`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StopBounds {
    /// Bound on rms(Δp) / rms(p) of the last update.
    pub pressure_change: f64,
    /// Bound on the rms contact-set gap and the largest overlap, relative to d.
    pub gap: f64,
}

impl Default for Tolerance {
    /// 1e-6 on both criteria: forces then agree with a 1e-8 solve to about 1e-7 relative
    /// (measured on the paper-reference surface), at two thirds of the iterations.
    fn default() -> Self {
        Tolerance {
            pressure_change: 1e-6,
            gap: 1e-6,
            max_iterations: 5000,
            preconditioner: Preconditioner::TwoLevel,
            single_precision_search: false,
            corrected: None,
        }
    }
}

impl Tolerance {
    /// The same settings with every criterion at least `bound` (never tighter than before).
    pub fn loosened_to(&self, bound: f64) -> Tolerance {
        Tolerance {
            pressure_change: self.pressure_change.max(bound),
            gap: self.gap.max(bound),
            corrected: self.corrected.map(|c| StopBounds {
                pressure_change: c.pressure_change.max(bound),
                gap: c.gap.max(bound),
            }),
            ..*self
        }
    }
}

/// How a solve ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolveReport {
    /// Total force in N: F = E* ΔxΔy Σ p, or with the two-level preconditioner
    /// E* ΔxΔy Σ max(0, p − M r), the pressure sum after one more preconditioned step from the
    /// solution p (`ContactSolver::force_correction`), which carries a fraction of the error.
    pub force_n: f64,
    /// Share of cells with p > 0.
    pub contact_fraction: f64,
    /// Conjugate-gradient iterations.
    pub iterations: usize,
    /// Operator applications by FFT on the solver's grid.
    pub convolutions: usize,
    /// Convolutions on the two-level preconditioner's coarse grid (`solver/deflation.rs`),
    /// with a sixteenth of the cells.
    pub coarse_convolutions: usize,
    /// Final rms contact-set gap relative to d.
    pub gap_residual: f64,
    /// Final rms(Δp)/rms(p).
    pub pressure_change: f64,
}

/// Recompute the deflection by FFT at least this often, so rounding in the incremental
/// update u ← u − τ K t cannot accumulate.
const EXACT_DEFLECTION_EVERY: usize = 50;
/// Up to this many truncated cells are corrected by adding their influence columns directly;
/// more cost less as one FFT convolution. Both costs grow with the grid's cells, so the
/// bound holds on every grid. Measured on the paper-reference curves (callgrind, whole
/// process; fine FFT convolutions), 100 against 24: 10 mm 843 → 835 M instructions and
/// 274 → 263 convolutions, 5 mm 3.72 → 3.67 G and 330 → 303, 2.2 mm 481 → 428 convolutions.
const MAX_DIRECT_CORRECTIONS: usize = 100;
/// Grids with at least this many cells spread direct corrections over rayon's threads.
const PARALLEL_CORRECTION_CELLS: usize = 128 * 128;

/// `n` copies of `value`, written now: `vec!` of zeros maps the shared zero page lazily, and
/// the first write after a read of it then copies the page and flushes it from every core's
/// TLB (an interprocessor interrupt per page, costly in a VM).
pub(super) fn written<T: Clone>(value: T, n: usize) -> Vec<T> {
    let mut v = Vec::with_capacity(n);
    v.resize(n, value);
    v
}

/// A contact problem on one grid: the surface's initial gap, the half-space operator and the
/// work buffers of the iteration, allocated once.
pub struct ContactSolver {
    gap0_m: Vec<f64>,
    cell_area_m2: f64,
    operator: HalfSpaceOperator,
    stencil: [f64; 9],
    deflection: Vec<f64>,
    /// Cells in contact or overlapping: the set the iteration works on, the first
    /// `free_cells` entries of `free` (kept at one entry per cell, so the gap pass can append
    /// without a branch). Every per-cell array below except the deflection is zero outside
    /// it, so all passes but the gap pass visit only these cells.
    free: Vec<usize>,
    free_cells: usize,
    previous_free: Vec<usize>,
    previous_free_cells: usize,
    /// 1 where the cell is in the free set, else 0 (bytes, so the gap pass vectorises).
    is_free: Vec<u8>,
    residual: Vec<f64>,
    previous_residual: Vec<f64>,
    preconditioned: Vec<f64>,
    direction: Vec<f64>,
    response: Vec<f64>,
    truncated: Vec<(usize, f64)>,
    /// The edge-corrected stencil's band (`solver/precondition.rs`): cached while the free
    /// set stays the same.
    band: precondition::Band,
    /// The coarse space of the two-level preconditioner: rebuilt when the free set changes.
    deflation: Option<deflation::BlockDeflation>,
    /// The coarse convolutions before the current solve (for its report).
    coarse_convolutions_at_start: usize,
    anchor: anchor::Anchor,
}

impl ContactSolver {
    /// Set up the solver for a surface (the plate covers the whole grid).
    pub fn new(surface: &Surface) -> Self {
        let kernel = HalfSpaceKernel::shared(surface.rows(), surface.cols(), surface.spacing_m());
        Self::with_kernel(surface, kernel, Threads::Auto)
    }

    /// Set up a solver on a kernel already built for this surface's grid (shared between
    /// solvers that run in parallel on the same grid).
    pub fn with_kernel(surface: &Surface, kernel: Arc<HalfSpaceKernel>, threads: Threads) -> Self {
        assert_eq!(
            (kernel.rows(), kernel.cols()),
            (surface.rows(), surface.cols())
        );
        let n = surface.rows() * surface.cols();
        let stencil = kernel.inverse_stencil();
        let deflation = deflation::BlockDeflation::for_grid(&kernel, surface.spacing_m());
        ContactSolver {
            gap0_m: surface.initial_gap_m(),
            cell_area_m2: surface.cell_area_m2(),
            operator: HalfSpaceOperator::new(kernel, threads),
            stencil,
            deflection: written(0.0, n),
            free: written(0, n),
            free_cells: 0,
            previous_free: written(0, n),
            previous_free_cells: 0,
            is_free: written(0, n),
            residual: written(0.0, n),
            previous_residual: written(0.0, n),
            preconditioned: written(0.0, n),
            direction: written(0.0, n),
            response: written(0.0, n),
            truncated: Vec::new(),
            band: precondition::Band::new((surface.rows(), surface.cols()), &stencil),
            deflation,
            coarse_convolutions_at_start: 0,
            anchor: anchor::Anchor::new(n),
        }
    }

    /// Memory the solver needs for a `rows × cols` grid, in bytes.
    pub fn memory_estimate_bytes(rows: usize, cols: usize) -> u64 {
        HalfSpaceKernel::memory_estimate_bytes(rows, cols)
            + (rows * cols) as u64
                * (11 * 8
                    + 1
                    + precondition::Band::BYTES_PER_CELL
                    + deflation::BlockDeflation::BYTES_PER_CELL)
            + deflation::BlockDeflation::coarse_memory_estimate_bytes(rows, cols)
    }

    /// The largest initial gap max(h) − min(h), in m.
    pub fn max_initial_gap_m(&self) -> f64 {
        self.gap0_m.iter().copied().fold(0.0, f64::max)
    }

    /// Number of cells.
    pub fn cells(&self) -> usize {
        self.gap0_m.len()
    }

    /// Grid rows.
    pub fn rows(&self) -> usize {
        self.operator.kernel().rows()
    }

    /// Grid columns.
    pub fn cols(&self) -> usize {
        self.operator.kernel().cols()
    }

    /// The shared kernel of this solver's grid.
    pub fn kernel(&self) -> &Arc<HalfSpaceKernel> {
        self.operator.kernel()
    }

    /// Solve at displacement `d_m`. `scaled_pressure` (p / E*) holds the start on entry
    /// (negative entries are treated as 0; all zero is a cold start) and the solution on exit.
    /// `contact_modulus_pa` only scales the reported force.
    pub fn solve(
        &mut self,
        d_m: f64,
        scaled_pressure: &mut [f64],
        contact_modulus_pa: f64,
        tolerance: &Tolerance,
        monitor: &Monitor,
    ) -> Result<SolveReport> {
        assert_eq!(scaled_pressure.len(), self.cells());
        let p = scaled_pressure;
        p.iter_mut().for_each(|v| *v = v.max(0.0));
        self.coarse_convolutions_at_start = self.coarse_convolutions();
        if d_m <= 0.0 {
            p.fill(0.0);
            self.deflection.fill(0.0);
            return Ok(self.report((p, 0.0), contact_modulus_pa, 0, 0, 0.0, 0.0));
        }
        let mut convolutions = 0;
        let cold = p.iter().all(|&v| v == 0.0);
        if cold {
            convolutions += self.cold_start(d_m, p);
        }
        // The start's deflection is exact (the anchor of a single-precision solve). A cold
        // start's scaled K w is one already; the all-f64 path convolves again so that its
        // results stay those of K p to the bit.
        if !(cold && tolerance.single_precision_search) {
            self.operator.apply(p, &mut self.deflection);
            convolutions += 1;
        }
        self.iterate(d_m, p, convolutions, contact_modulus_pa, tolerance, monitor)
    }

    /// The deflection K p of the last solution (valid after a successful solve): exact to f64
    /// rounding, or with single-precision search to about 1e-7 of d (`solver::anchor`).
    pub fn deflection(&self) -> &[f64] {
        &self.deflection
    }

    /// The bound-constrained CG from pressure `p` with its exact deflection in
    /// `self.deflection` (an f64 convolution, or a sum of exact deflections and influence
    /// columns).
    ///
    /// With single-precision search that start is the anchor (p_a, u_a): the deflection is
    /// updated by f32 responses u ← u − τ K_f32 t and exact truncation columns, refreshed as
    /// u_a + K_f32 (p − p_a), and convergence is declared on it as it is. Both carry the f32
    /// rounding of the change since the start, not of u; the exact recheck an all-f64 solve
    /// makes after incremental updates is not needed (measured on the paper-reference
    /// curves: it never failed, and the carried deflection is as close to K p as the anchored
    /// recomputation, docs/physics.md).
    fn iterate(
        &mut self,
        d_m: f64,
        p: &mut [f64],
        mut convolutions: usize,
        contact_modulus_pa: f64,
        tolerance: &Tolerance,
        monitor: &Monitor,
    ) -> Result<SolveReport> {
        // A previous solve on this solver may have left directions behind (see the gap pass).
        self.direction.fill(0.0);
        self.coarse_convolutions_at_start = self.coarse_convolutions();
        let single = tolerance.single_precision_search;
        if single {
            self.anchor_here(p);
        }
        let mut exact = true;
        let mut since_exact = 0;
        // Step τ of the incremental update u ← u − τ K t still to be applied (by the next gap
        // pass, which reads u anyway).
        let mut pending_step = None;
        let mut rz_old = 0.0;
        let mut change = f64::INFINITY;
        let mut gap_residual = f64::INFINITY;
        let bounds = self.bounds(tolerance);
        for iteration in 0..=tolerance.max_iterations {
            monitor.check()?;
            let state = self.gap_and_residual(d_m, p, pending_step.take());
            gap_residual = state.rms_contact_gap / d_m;
            let converged = change <= bounds.pressure_change
                && gap_residual <= bounds.gap
                && -state.worst_overlap <= bounds.gap * d_m;
            if converged || state.free_cells == 0 {
                if exact || single {
                    let correction = self.force_correction(p, tolerance.preconditioner);
                    return Ok(self.report(
                        (p, correction),
                        contact_modulus_pa,
                        iteration,
                        convolutions,
                        gap_residual,
                        change,
                    ));
                }
                self.operator.apply(p, &mut self.deflection);
                convolutions += 1;
                (exact, since_exact) = (true, 0);
                continue;
            }
            if iteration == tolerance.max_iterations {
                break;
            }
            let rz = self.search_direction(p, &mut rz_old, tolerance.preconditioner);
            if tolerance.single_precision_search {
                self.operator
                    .apply_single_precision(&self.direction, &mut self.response);
            } else {
                self.operator.apply(&self.direction, &mut self.response);
            }
            convolutions += 1;
            let qt: f64 = self.free[..self.free_cells]
                .iter()
                .map(|&k| self.response[k] * self.direction[k])
                .sum();
            let step = if qt > 0.0 { rz / qt } else { 0.0 };
            change = self.update_pressure(p, step);
            since_exact += 1;
            if self.truncated.len() > MAX_DIRECT_CORRECTIONS
                || since_exact >= EXACT_DEFLECTION_EVERY
            {
                self.refresh_deflection(p, single);
                convolutions += 1;
                (exact, since_exact) = (true, 0);
            } else {
                self.add_truncation_corrections();
                pending_step = Some(step);
                exact = false;
            }
        }
        Err(Error::NotConverged {
            solver: "contact solver (bound-constrained CG)",
            iterations: tolerance.max_iterations,
            residual: gap_residual.max(change),
            tolerance: bounds.gap.min(bounds.pressure_change),
            context: format!(" at displacement {d_m:.6e} m"),
        })
    }

    /// u = K p recomputed: u_a + K_f32 (p − p_a) from the anchor if `single` (the search
    /// path), else an f64 convolution.
    fn refresh_deflection(&mut self, p: &[f64], single: bool) {
        if single {
            self.anchored_deflection(p);
        } else {
            self.operator.apply(p, &mut self.deflection);
        }
    }

    /// Gap g = g0 − d + u over the whole grid, after the pending update u ← u − τ K t if
    /// `step` is given; free set = contact or overlap; residual r = g on the free set (and
    /// zero where the previous-but-one free set left values behind).
    ///
    /// The one pass over every cell is written without branches (the free test is
    /// unpredictable on rough surfaces) and without a running minimum (a loop-carried
    /// dependency); everything else is summed over the free set afterwards, where the overlap
    /// outside the contact is exactly the free cells at p = 0.
    fn gap_and_residual(&mut self, d_m: f64, p: &[f64], step: Option<f64>) -> GapState {
        std::mem::swap(&mut self.residual, &mut self.previous_residual);
        std::mem::swap(&mut self.free, &mut self.previous_free);
        std::mem::swap(&mut self.free_cells, &mut self.previous_free_cells);
        for &k in &self.free[..self.free_cells] {
            self.residual[k] = 0.0;
        }
        let step = step.unwrap_or(0.0);
        free_flags(
            &mut self.deflection,
            &self.response,
            &self.gap0_m,
            p,
            &mut self.is_free,
            (d_m, step),
        );
        let count = gather_free(&self.is_free, &mut self.free);
        self.free_cells = count;
        if self.free[..count] != self.previous_free[..self.previous_free_cells] {
            self.band.invalidate();
            if let Some(deflation) = &mut self.deflation {
                deflation.current = false;
            }
        }
        // The search direction is zero outside the free set after every gap pass, including
        // the passes no direction follows (the exact recheck before convergence and a solve's
        // last pass): a cell left with its old direction would move the deflection through
        // K t while its pressure stays (it stalled a solve: `solver::start::tests::a_solve_after_another_on_the_same_solver_converges`).
        for &k in &self.previous_free[..self.previous_free_cells] {
            if self.is_free[k] == 0 {
                self.direction[k] = 0.0;
            }
        }
        let (mut contact_norm, mut contact_cells) = (0.0, 0usize);
        let mut worst_overlap = 0.0f64;
        for &k in &self.free[..count] {
            let g = self.gap0_m[k] - d_m + self.deflection[k];
            self.residual[k] = g;
            if p[k] > 0.0 {
                contact_norm += g * g;
                contact_cells += 1;
            } else {
                worst_overlap = worst_overlap.min(g);
            }
        }
        GapState {
            rms_contact_gap: if contact_cells > 0 {
                (contact_norm / contact_cells as f64).sqrt()
            } else {
                0.0
            },
            worst_overlap,
            free_cells: count,
        }
    }

    /// t = z + β t with the Polak–Ribière β ≥ 0, projected so that no cell at p = 0 is pushed
    /// below zero; falls back to steepest descent if t is not a descent direction. Returns r·t.
    fn search_direction(&mut self, p: &[f64], rz_old: &mut f64, kind: Preconditioner) -> f64 {
        let (rz, z_rold) = self.precondition(kind);
        let beta = if *rz_old > 0.0 {
            ((rz - z_rold) / *rz_old).max(0.0)
        } else {
            0.0
        };
        *rz_old = rz;
        let mut rt = self.combine_direction(p, beta);
        if rt <= 0.0 {
            rt = self.combine_direction(p, 0.0);
        }
        rt
    }

    /// z = M r on the free set, in the same pass as the sums z·r and z·r_old of the
    /// Polak–Ribière β. Returns them.
    fn precondition(&mut self, kind: Preconditioner) -> (f64, f64) {
        match kind {
            Preconditioner::TwoLevel => return self.precondition_two_level(),
            Preconditioner::EdgeCorrectedStencil => return self.precondition_edge_corrected(),
            Preconditioner::None | Preconditioner::InverseStencil => {}
        }
        let (rows, cols) = (self.rows(), self.cols());
        let s = &self.stencil;
        let r = &self.residual;
        let (mut rz, mut z_rold) = (0.0, 0.0);
        for &k in &self.free[..self.free_cells] {
            let z = match kind {
                Preconditioner::None => r[k],
                _ => stencil_at(s, r, (rows, cols), k),
            };
            self.preconditioned[k] = z;
            rz += z * r[k];
            z_rold += z * self.previous_residual[k];
        }
        (rz, z_rold)
    }

    /// t = z + β t on the free set, zero where p = 0 and t > 0. Returns r·t.
    fn combine_direction(&mut self, p: &[f64], beta: f64) -> f64 {
        let mut rt = 0.0;
        for &k in &self.free[..self.free_cells] {
            let t = self.preconditioned[k] + beta * self.direction[k];
            let t = if p[k] == 0.0 && t > 0.0 { 0.0 } else { t };
            self.direction[k] = t;
            rt += self.residual[k] * t;
        }
        rt
    }

    /// p ← max(0, p − τ t), remembering how much each truncated cell was lifted. Returns
    /// rms(Δp)/rms(p).
    fn update_pressure(&mut self, p: &mut [f64], step: f64) -> f64 {
        self.truncated.clear();
        let (mut change2, mut norm2) = (0.0, 0.0);
        for &k in &self.free[..self.free_cells] {
            let target = p[k] - step * self.direction[k];
            if target < 0.0 {
                self.truncated.push((k, -target));
            }
            let new = target.max(0.0);
            change2 += (new - p[k]) * (new - p[k]);
            norm2 += new * new;
            p[k] = new;
        }
        if norm2 > 0.0 {
            (change2 / norm2).sqrt()
        } else {
            0.0
        }
    }

    /// u += K δ for the truncated cells, by adding their influence columns directly.
    fn add_truncation_corrections(&mut self) {
        if self.truncated.is_empty() {
            return;
        }
        let cols = self.cols();
        let kernel = self.operator.kernel();
        let truncated = &self.truncated;
        let add_row = |i: usize, u_row: &mut [f64]| add_influence_rows(kernel, truncated, i, u_row);
        if self.cells() >= PARALLEL_CORRECTION_CELLS {
            self.deflection
                .par_chunks_mut(cols)
                .enumerate()
                .for_each(|(i, u_row)| add_row(i, u_row));
        } else {
            self.deflection
                .chunks_mut(cols)
                .enumerate()
                .for_each(|(i, u_row)| add_row(i, u_row));
        }
    }

    /// Whether a solve with `kind` corrects its force: only the two-level preconditioner with
    /// its coarse space approximates (K_C)⁻¹ well enough (the stencils alone, with or without
    /// the edge correction, make the force worse, `tests::the_corrected_force_carries_a_fraction_of_the_error`).
    fn corrects_force(&self, kind: Preconditioner) -> bool {
        kind == Preconditioner::TwoLevel && self.deflation.is_some()
    }

    /// The bounds this solver stops at under `tolerance`.
    fn bounds(&self, tolerance: &Tolerance) -> StopBounds {
        match tolerance.corrected {
            Some(corrected) if self.corrects_force(tolerance.preconditioner) => corrected,
            _ => StopBounds {
                pressure_change: tolerance.pressure_change,
                gap: tolerance.gap,
            },
        }
    }

    /// The change of Σ p that one more preconditioned step of unit length,
    /// p ← max(0, p − M r) on the free set, would make: M approximates (K_C)⁻¹, so the step
    /// needs no convolution to be sized, and it removes most of the force error the last
    /// iterate still has (docs/model.md, "The corrected force"). Call it on the residual of
    /// the solution's gap pass; 0 where the preconditioner does not correct (`corrects_force`,
    /// or E without a factor, where M is the stencil alone) and on an empty free set.
    fn force_correction(&mut self, p: &[f64], kind: Preconditioner) -> f64 {
        if self.free_cells == 0 || !self.corrects_force(kind) {
            return 0.0;
        }
        self.precondition(kind);
        if !self.deflation.as_ref().is_some_and(|d| d.is_factored()) {
            return 0.0;
        }
        self.free[..self.free_cells]
            .iter()
            .map(|&k| (p[k] - self.preconditioned[k]).max(0.0) - p[k])
            .sum()
    }

    /// The report of a solution `scaled_pressure` whose pressure sum is corrected by
    /// `correction` (`force_correction`) in the force.
    fn report(
        &self,
        (scaled_pressure, correction): (&[f64], f64),
        contact_modulus_pa: f64,
        iterations: usize,
        convolutions: usize,
        gap_residual: f64,
        pressure_change: f64,
    ) -> SolveReport {
        let sum = scaled_pressure.iter().sum::<f64>() + correction;
        let in_contact = scaled_pressure.iter().filter(|&&p| p > 0.0).count();
        SolveReport {
            force_n: sum * contact_modulus_pa * self.cell_area_m2,
            contact_fraction: in_contact as f64 / self.cells() as f64,
            iterations,
            convolutions,
            coarse_convolutions: self.coarse_convolutions() - self.coarse_convolutions_at_start,
            gap_residual,
            pressure_change,
        }
    }

    /// Coarse-grid convolutions of the two-level preconditioner on this solver so far.
    fn coarse_convolutions(&self) -> usize {
        self.deflation.as_ref().map_or(0, |d| d.coarse_convolutions)
    }

    /// The gap g0 − d + K p / E* for a solved scaled pressure (for checks and maps).
    pub fn gap_after(&mut self, d_m: f64, scaled_pressure: &[f64]) -> Vec<f64> {
        let mut u = vec![0.0; self.cells()];
        self.operator.apply(scaled_pressure, &mut u);
        self.gap0_m
            .iter()
            .zip(&u)
            .map(|(g0, u)| g0 - d_m + u)
            .collect()
    }
}

dispatch_avx2! {
    /// Row i of u += Σ lift_k K(·, k) over the truncated cells k = (i0, j0): each adds its
    /// influence row at offset |i − i0|, mirrored left of j0 (four cells per instruction with
    /// AVX2).
    fn add_influence_rows(
        kernel: &HalfSpaceKernel,
        truncated: &[(usize, f64)],
        i: usize,
        u_row: &mut [f64],
    ) {
        let cols = u_row.len();
        for &(k, lift) in truncated {
            let (i0, j0) = (k / cols, k % cols);
            let row = kernel.influence_row(i.abs_diff(i0));
            let (left, right) = u_row.split_at_mut(j0);
            for (u, k) in right.iter_mut().zip(row) {
                *u += lift * k;
            }
            for (u, k) in left.iter_mut().rev().zip(&row[1..]) {
                *u += lift * k;
            }
        }
    }
}

dispatch_avx2! {
    /// The gap pass's whole-grid part: u ← u − τ q and the free flag (p > 0 or g0 − d + u < 0)
    /// of every cell, for `(d, τ) = displacement_and_step`. No cell depends on another, so the
    /// loop vectorises (four cells per instruction with AVX2).
    fn free_flags(
        u: &mut [f64],
        q: &[f64],
        g0: &[f64],
        p: &[f64],
        flags: &mut [u8],
        displacement_and_step: (f64, f64),
    ) {
        let (d_m, step) = displacement_and_step;
        for ((((u, &q), &g0), &p), flag) in u.iter_mut().zip(q).zip(g0).zip(p).zip(flags) {
            *u -= step * q;
            *flag = u8::from((p > 0.0) | (g0 - d_m + *u < 0.0));
        }
    }
}

/// The indices of the flagged cells, in order, into the front of `free`; returns how many.
/// Eight flags are read as one word, so the runs of cells outside the free set (most of the
/// grid) cost one test per eight cells.
fn gather_free(flags: &[u8], free: &mut [usize]) -> usize {
    let mut count = 0;
    let words = flags.chunks_exact(8);
    let tail_start = flags.len() - words.remainder().len();
    for (w, word) in words.enumerate() {
        let mut bits = u64::from_le_bytes(std::array::from_fn(|b| word[b]));
        while bits != 0 {
            free[count] = w * 8 + bits.trailing_zeros() as usize / 8;
            count += 1;
            bits &= bits - 1;
        }
    }
    for (k, &flag) in flags.iter().enumerate().skip(tail_start) {
        free[count] = k;
        count += usize::from(flag);
    }
    count
}

/// (M r)_k: the 3 × 3 stencil `s` at cell k of a `rows × cols` grid, zero outside it.
fn stencil_at(s: &[f64; 9], r: &[f64], (rows, cols): (usize, usize), k: usize) -> f64 {
    let (i, j) = (k / cols, k % cols);
    if i > 0 && j > 0 && i + 1 < rows && j + 1 < cols {
        let (up, down) = (k - cols, k + cols);
        return s[0] * r[up - 1]
            + s[1] * r[up]
            + s[2] * r[up + 1]
            + s[3] * r[k - 1]
            + s[4] * r[k]
            + s[5] * r[k + 1]
            + s[6] * r[down - 1]
            + s[7] * r[down]
            + s[8] * r[down + 1];
    }
    let mut acc = 0.0;
    for (t, w) in s.iter().enumerate() {
        let (ii, jj) = ((i + t / 3).checked_sub(1), (j + t % 3).checked_sub(1));
        if let (Some(ii), Some(jj)) = (ii, jj)
            && ii < rows
            && jj < cols
        {
            acc += w * r[ii * cols + jj];
        }
    }
    acc
}

/// How a warm-started solve begins (`ContactSolver::solve_from`, `solver/start.rs`).
pub enum WarmStart<'a> {
    /// The pressure shape w ≥ 0 given in the solve's pressure (negative entries are treated as
    /// 0), scaled to the energy minimum along it: one convolution for its deflection.
    Shape,
    /// One earlier solution (p₁ ≥ 0, its deflection u₁ = K p₁) at another displacement,
    /// rescaled to the energy minimum at the new one: no convolution.
    Rescaled(&'a [f64], &'a [f64]),
    /// The linear extrapolation of two earlier solutions: no convolution unless many cells
    /// are clipped at p = 0.
    Extrapolated(Extrapolation<'a>),
}

/// Two solutions of a chain to extrapolate from: (scaled pressure, its deflection) at
/// the older and the previous displacement, and r = (d − d₁)/(d₁ − d₀).
pub struct Extrapolation<'a> {
    /// Older solution (p₀, u₀).
    pub older: (&'a [f64], &'a [f64]),
    /// Previous solution (p₁, u₁).
    pub previous: (&'a [f64], &'a [f64]),
    /// Extrapolation ratio r.
    pub ratio: f64,
}

struct GapState {
    rms_contact_gap: f64,
    worst_overlap: f64,
    free_cells: usize,
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Non-negative pressures on a few spots of a grid of `cells` cells, different per seed
    /// (the start and anchor tests' pressures).
    pub(super) fn spots(cells: usize, seed: usize) -> Vec<f64> {
        (0..cells)
            .map(|k| {
                let v = ((k * 7919 + seed * 104_729) % 97) as f64 / 97.0;
                if v > 0.7 { v - 0.7 } else { 0.0 }
            })
            .collect()
    }

    /// The word-at-a-time gather lists exactly the flagged cells, in order, on lengths that
    /// are and are not multiples of eight, with flagged cells in the tail and at word edges.
    #[test]
    fn gathered_free_cells_are_the_flagged_ones_in_order() {
        for len in [0, 1, 7, 8, 9, 63, 64, 65, 203] {
            let flags: Vec<u8> = (0..len)
                .map(|k: usize| u8::from(k % 8 == 0 || k % 8 == 7 || (k * 37) % 11 < 3))
                .collect();
            let mut free = vec![usize::MAX; len];
            let count = gather_free(&flags, &mut free);
            let expected: Vec<usize> = (0..len).filter(|&k| flags[k] == 1).collect();
            assert_eq!(&free[..count], &expected[..], "length {len}");
        }
    }

    /// The vectorised pass gives the scalar loop's deflections and flags bit for bit.
    #[test]
    fn free_flags_match_the_cell_by_cell_definition() {
        let n = 1037;
        let value = |k: usize, a: usize| ((k * a + 13) % 101) as f64 / 101.0 - 0.5;
        let (q, g0): (Vec<f64>, Vec<f64>) =
            (0..n).map(|k| (value(k, 7), value(k, 3).abs())).unzip();
        let p: Vec<f64> = (0..n).map(|k| value(k, 5).max(0.0)).collect();
        let mut u: Vec<f64> = (0..n).map(|k| value(k, 11) * 0.1).collect();
        let mut flags = vec![0; n];
        let (d, step) = (0.2, 0.37);
        let expected: Vec<(f64, u8)> = (0..n)
            .map(|k| {
                let u = u[k] - step * q[k];
                (u, u8::from(p[k] > 0.0 || g0[k] - d + u < 0.0))
            })
            .collect();
        free_flags(&mut u, &q, &g0, &p, &mut flags, (d, step));
        for k in 0..n {
            assert_eq!(
                (u[k].to_bits(), flags[k]),
                (expected[k].0.to_bits(), expected[k].1)
            );
        }
        assert!(flags.contains(&0) && flags.contains(&1));
    }

    /// The force is the pressure sum after one more preconditioned step (`force_correction`).
    /// Stopped early on a rough surface, with the two-level preconditioner that sum is at least
    /// three times closer to the force of a 1e-10 solve than the solution's own pressure sum
    /// (measured: 3.6–57 times); with the edge-corrected stencil alone the same step would make
    /// the force worse at larger loads (measured: up to 8 times), so it reports Σ p.
    #[test]
    fn the_corrected_force_carries_a_fraction_of_the_error() {
        use crate::surface::{PaperProfile, paper_profile};
        let surface = paper_profile(PaperProfile::B, 1, 48, 86, 1.0 / 48.0, 0.01, 1e-3).unwrap();
        let mut solver = ContactSolver::new(&surface);
        let area_m2 = solver.cell_area_m2;
        let mut force = |d_m: f64, tolerance: Tolerance| {
            let mut p = vec![0.0; surface.rows() * surface.cols()];
            let report = solver
                .solve(d_m, &mut p, 1.0, &tolerance, &Monitor::none())
                .unwrap();
            (report.force_n, p.iter().sum::<f64>() * area_m2)
        };
        for preconditioner in [
            Preconditioner::TwoLevel,
            Preconditioner::EdgeCorrectedStencil,
        ] {
            for d_m in [1e-4, 3e-4, 6e-4, 1.2e-3, 2e-3] {
                let bounds = |pressure_change, gap| Tolerance {
                    pressure_change,
                    gap,
                    preconditioner,
                    ..Tolerance::default()
                };
                let (reference, _) = force(d_m, bounds(1e-10, 1e-10));
                let (corrected, plain) = force(d_m, bounds(1.0, 3e-4));
                let error = |f: f64| (f / reference - 1.0).abs();
                let (corrected, plain) = (error(corrected), error(plain));
                if preconditioner == Preconditioner::TwoLevel {
                    assert!(
                        plain > 1e-6,
                        "d {d_m:e}: the loose solve is {plain:.1e} off"
                    );
                    assert!(
                        corrected < plain / 3.0,
                        "d {d_m:e}: corrected {corrected:.2e}, plain {plain:.2e}"
                    );
                } else {
                    assert_eq!(corrected, plain, "d {d_m:e}");
                }
            }
        }
    }
}
