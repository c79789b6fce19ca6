//! What one curve computation is asked for, what its solves cost, and the chain of warm-started
//! solves on one grid that every stage of the curve steps through.

use std::sync::Arc;
use std::time::{Duration, Instant};

use crate::contact::convolution::{HalfSpaceKernel, Threads};
use crate::contact::solver::{
    ContactSolver, Extrapolation, SolveReport, StopBounds, Tolerance, WarmStart,
};
use crate::error::Result;
use crate::monitor::Monitor;
use crate::surface::Surface;

/// The curves' bound on rms(Δp)/rms(p) where the force is not corrected. With the two-level
/// preconditioner at 1e-5 it, not the gap criterion, decided the last iteration of most
/// solves; at 2e-5 the forces of the paper-reference curves stayed within 9.1e-7, 7.7e-7 and
/// 1.34e-6 of a 1e-10 solve at 10, 5 and 2.2 mm (1.4e-7, 4.5e-7 and 9.2e-7 at 1e-5),
/// docs/physics.md, round 12.
const CURVE_PRESSURE_CHANGE: f64 = 2e-5;
/// The curves' bound on the contact-set gap and the overlap, relative to d, where the force is
/// not corrected: it sets the force error, about 1.3 × this against a 1e-10 solve
/// (docs/physics.md, "Convergence").
const CURVE_GAP: f64 = 1e-6;

/// The curves' bounds where the solver corrects the force (the two-level preconditioner with
/// its coarse space, `SolveReport::force_n`). The correction leaves a fraction of the error,
/// so the gap may be looser, and the pressure change is then only a guard against stopping
/// while the pressure still moves (at 2e-5 it decided most solves' last iteration). The
/// paper-reference forces stay within 5.0e-7, 7.6e-7 and 1.52e-6 of a 1e-10 solve at 10, 5 and
/// 2.2 mm, against 9.1e-7, 7.7e-7 and 1.33e-6 uncorrected at the bounds above, with 18, 18
/// and 15 % fewer fine iterations (docs/physics.md, round 13).
const CORRECTED_BOUNDS: StopBounds = StopBounds {
    pressure_change: 1e-3,
    gap: 4e-6,
};

/// Largest coarsening factor of the planning grid (beyond 4 only on grids fine enough,
/// `planning_factor` in curve.rs).
const MAX_COARSE_FACTOR: usize = 8;

/// What to compute.
#[derive(Debug, Clone, PartialEq)]
pub struct CurveOptions {
    /// Stop once the force exceeds this, in N.
    pub max_force_n: f64,
    /// Base number of steps (more are added where the curve bends).
    pub steps: usize,
    /// Solver tolerance (by default the gap criterion 1e-6 d with single-precision search:
    /// every force within 2e-6 of a 1e-10 solve, `tests/contact_tolerance.rs`).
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
                pressure_change: CURVE_PRESSURE_CHANGE,
                gap: CURVE_GAP,
                single_precision_search: true,
                corrected: Some(CORRECTED_BOUNDS),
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
    /// Convolutions on the two-level preconditioner's coarse grid, summed over the solves.
    pub coarse_convolutions: usize,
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
            coarse_convolutions: 0,
            elapsed: Duration::ZERO,
        }
    }

    pub(super) fn record(&mut self, report: &SolveReport) {
        self.solves += 1;
        self.iterations += report.iterations;
        self.convolutions += report.convolutions;
        self.coarse_convolutions += report.coarse_convolutions;
    }

    pub(super) fn absorb(&mut self, other: &LevelStats) {
        self.solves += other.solves;
        self.iterations += other.iterations;
        self.convolutions += other.convolutions;
        self.coarse_convolutions += other.coarse_convolutions;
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
    /// Deflections of `older`, `previous` and `current` (exact, or with single-precision search
    /// within about 1.5e-7 d of K p: `ContactSolver::deflection`).
    deflections: [Deflection; 3],
}

/// The deflection K p of one of a chain's solutions, tagged with the displacement it was
/// solved at and the sum of its pressure (None: not known), so a pressure replaced from outside
/// the chain is never paired with a stale deflection.
struct Deflection {
    solved: Option<(f64, f64)>,
    deflection_m: Vec<f64>,
}

impl Deflection {
    /// Whether this is the deflection of pressure `p` solved at `d_m`.
    fn belongs_to(&self, d_m: f64, p: &[f64]) -> bool {
        self.solved == Some((d_m, p.iter().sum()))
    }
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
            deflections: std::array::from_fn(|_| Deflection {
                solved: None,
                deflection_m: vec![0.0; n],
            }),
        }
    }

    /// Memory a chain on a `rows × cols` grid needs, in bytes: its solver and its three
    /// pressures and three deflections.
    pub(super) fn memory_estimate_bytes(rows: usize, cols: usize) -> u64 {
        ContactSolver::memory_estimate_bytes(rows, cols) + (rows * cols) as u64 * 6 * 8
    }

    /// Solve at `d_m`, starting from the pressure shape `start` if given (scaled to its energy
    /// minimum, `WarmStart::Shape`), else from the extrapolation
    /// p(k) ≈ p(k−1) + r [p(k−1) − p(k−2)], r = (d_k − d_{k−1}) / (d_{k−1} − d_{k−2}), whose
    /// deflection is extrapolated the same way when both solutions' deflections are known
    /// (one convolution fewer per step). After a single solution the start is that solution
    /// rescaled to its energy minimum at `d_m` (`WarmStart::Rescaled`), again without
    /// a convolution when its deflection is known.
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
        self.deflections.rotate_left(1);
        self.deflections[2].solved = None;
        let started = Instant::now();
        let report = match (start, &self.history[..]) {
            (Some(start), _) => {
                self.current.copy_from_slice(start);
                self.solver.solve_from(
                    d_m,
                    WarmStart::Shape,
                    &mut self.current,
                    contact_modulus_pa,
                    tolerance,
                    monitor,
                )?
            }
            (None, [.., a, b]) => {
                let ratio = (d_m - b) / (b - a);
                let [older, previous, _] = &self.deflections;
                if older.belongs_to(*a, &self.older) && previous.belongs_to(*b, &self.previous) {
                    let extrapolation = Extrapolation {
                        older: (&self.older, &older.deflection_m),
                        previous: (&self.previous, &previous.deflection_m),
                        ratio,
                    };
                    self.solver.solve_from(
                        d_m,
                        WarmStart::Extrapolated(extrapolation),
                        &mut self.current,
                        contact_modulus_pa,
                        tolerance,
                        monitor,
                    )?
                } else {
                    for ((c, p), o) in self.current.iter_mut().zip(&self.previous).zip(&self.older)
                    {
                        *c = (p + ratio * (p - o)).max(0.0);
                    }
                    self.solve_from_current(d_m, contact_modulus_pa, tolerance, monitor)?
                }
            }
            (None, [.., b]) if self.deflections[1].belongs_to(*b, &self.previous) => {
                self.solver.solve_from(
                    d_m,
                    WarmStart::Rescaled(&self.previous, &self.deflections[1].deflection_m),
                    &mut self.current,
                    contact_modulus_pa,
                    tolerance,
                    monitor,
                )?
            }
            (None, _) => {
                self.current.copy_from_slice(&self.previous);
                self.solve_from_current(d_m, contact_modulus_pa, tolerance, monitor)?
            }
        };
        let solved = &mut self.deflections[2];
        solved.solved = Some((d_m, self.current.iter().sum()));
        solved
            .deflection_m
            .copy_from_slice(self.solver.deflection());
        self.stats.elapsed += started.elapsed();
        self.stats.record(&report);
        self.history.push(d_m);
        Ok(report)
    }

    /// Solve at `d_m` from the pressure in `current`.
    fn solve_from_current(
        &mut self,
        d_m: f64,
        contact_modulus_pa: f64,
        tolerance: &Tolerance,
        monitor: &Monitor,
    ) -> Result<SolveReport> {
        self.solver.solve(
            d_m,
            &mut self.current,
            contact_modulus_pa,
            tolerance,
            monitor,
        )
    }
}
