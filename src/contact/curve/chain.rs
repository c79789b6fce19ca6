//! What one curve computation is asked for, what its solves cost, and the chain of warm-started
//! solves on one grid that every stage of the curve steps through.

use std::sync::Arc;
use std::time::{Duration, Instant};

use crate::contact::convolution::{HalfSpaceKernel, Threads};
use crate::contact::solver::{ContactSolver, SolveReport, Tolerance};
use crate::error::Result;
use crate::monitor::Monitor;
use crate::surface::Surface;

/// Largest coarsening factor of the planning grid.
pub(super) const MAX_COARSE_FACTOR: usize = 4;

/// What to compute.
#[derive(Debug, Clone, PartialEq)]
pub struct CurveOptions {
    /// Stop once the force exceeds this, in N.
    pub max_force_n: f64,
    /// Base number of steps (more are added where the curve bends).
    pub steps: usize,
    /// Solver tolerance.
    pub tolerance: Tolerance,
    /// Largest coarsening factor of the planning grid (1 plans on the requested grid).
    pub max_coarse_factor: usize,
}

impl Default for CurveOptions {
    fn default() -> Self {
        CurveOptions {
            max_force_n: 600e3,
            steps: 25,
            tolerance: Tolerance {
                single_precision_search: true,
                ..Tolerance::default()
            },
            max_coarse_factor: MAX_COARSE_FACTOR,
        }
    }
}

/// Work done on one grid.
#[derive(Debug, Clone, PartialEq)]
pub struct LevelStats {
    /// Grid rows.
    pub rows: usize,
    /// Grid columns.
    pub cols: usize,
    /// Grid spacing in m.
    pub spacing_m: f64,
    /// Solves performed.
    pub solves: usize,
    /// Conjugate-gradient iterations summed over the solves.
    pub iterations: usize,
    /// FFT convolutions summed over the solves.
    pub convolutions: usize,
    /// Wall time spent on this grid.
    pub elapsed: Duration,
}

impl LevelStats {
    pub(super) fn new(surface: &Surface) -> Self {
        LevelStats {
            rows: surface.rows(),
            cols: surface.cols(),
            spacing_m: surface.spacing_m(),
            solves: 0,
            iterations: 0,
            convolutions: 0,
            elapsed: Duration::ZERO,
        }
    }

    pub(super) fn record(&mut self, report: &SolveReport) {
        self.solves += 1;
        self.iterations += report.iterations;
        self.convolutions += report.convolutions;
    }

    pub(super) fn absorb(&mut self, other: &LevelStats) {
        self.solves += other.solves;
        self.iterations += other.iterations;
        self.convolutions += other.convolutions;
    }
}

/// Sequential solves on one grid, each warm-started by linear extrapolation in d.
pub(super) struct Chain {
    pub(super) solver: ContactSolver,
    pub(super) older: Vec<f64>,
    pub(super) previous: Vec<f64>,
    pub(super) current: Vec<f64>,
    pub(super) history: Vec<f64>,
    pub(super) stats: LevelStats,
}

impl Chain {
    pub(super) fn new(surface: &Surface, kernel: Arc<HalfSpaceKernel>, threads: Threads) -> Self {
        let n = surface.rows() * surface.cols();
        Chain {
            solver: ContactSolver::with_kernel(surface, kernel, threads),
            older: vec![0.0; n],
            previous: vec![0.0; n],
            current: vec![0.0; n],
            history: Vec::new(),
            stats: LevelStats::new(surface),
        }
    }

    /// Solve at `d_m`, starting from `start` if given, else from the extrapolation
    /// p(k) ≈ p(k−1) + r [p(k−1) − p(k−2)], r = (d_k − d_{k−1}) / (d_{k−1} − d_{k−2}).
    pub(super) fn solve_next(
        &mut self,
        d_m: f64,
        start: Option<&[f64]>,
        contact_modulus_pa: f64,
        tolerance: &Tolerance,
        monitor: &Monitor,
    ) -> Result<SolveReport> {
        std::mem::swap(&mut self.older, &mut self.previous);
        std::mem::swap(&mut self.previous, &mut self.current);
        match (start, &self.history[..]) {
            (Some(start), _) => self.current.copy_from_slice(start),
            (None, [.., a, b]) => {
                let r = (d_m - b) / (b - a);
                for ((c, p), o) in self.current.iter_mut().zip(&self.previous).zip(&self.older) {
                    *c = (p + r * (p - o)).max(0.0);
                }
            }
            (None, _) => self.current.copy_from_slice(&self.previous),
        }
        let started = Instant::now();
        let report = self.solver.solve(
            d_m,
            &mut self.current,
            contact_modulus_pa,
            tolerance,
            monitor,
        )?;
        self.stats.elapsed += started.elapsed();
        self.stats.record(&report);
        self.history.push(d_m);
        Ok(report)
    }
}
