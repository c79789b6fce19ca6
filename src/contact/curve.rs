//! Force–displacement curves by stepping the displacement (MODEL.md §4 "A curve").
//!
//! 1. **Plan on a coarse grid** (spacing ×2 or ×4, at least 32 cells across): a secant search
//!    finds the end displacement with F(d_end) just above the requested maximum, the steps are
//!    laid out denser at low load (d_k = d_end (k/K)^1.5) and halved wherever the curve bends
//!    by more than a few degrees.
//! 2. **Solve on the requested grid** at the planned displacements, split into one contiguous
//!    chain per core. Each chain starts from the coarse pressure at its first displacement,
//!    prolonged bilinearly to the fine grid (the coarse-to-fine path), and warm-starts every
//!    later step by linear extrapolation in d from its last two solutions.
//! 3. **Extend**: if the fine grid is softer than the coarse one and the last force is still
//!    below the maximum, keep stepping until it is exceeded.
//!
//! Measured on the paper-reference surface: starting a fine step from the previous fine
//! solution plus the prolonged coarse increment needs more iterations than plain linear
//! extrapolation (the coarse grid's own extrapolation error does not transfer), so the coarse
//! grid serves the plan and the chain starts, where it replaces cold starts.

use std::sync::Arc;
use std::time::{Duration, Instant};

use rayon::prelude::*;

use super::convolution::{HalfSpaceKernel, Threads};
use super::force_displacement::ForceDisplacement;
use super::solver::{ContactSolver, SolveReport, Tolerance};
use crate::error::{Error, Result, number_text, require_positive};
use crate::monitor::Monitor;
use crate::resources::ensure_fits;
use crate::surface::Surface;

/// Coarse grids keep at least this many cells across their smaller side.
const MIN_COARSE_CELLS: usize = 32;
/// Largest coarsening factor of the planning grid.
const MAX_COARSE_FACTOR: usize = 4;
/// Bend angle (degrees, in coordinates normalised by the curve's end point) above which both
/// neighbouring steps are halved.
const BEND_REFINE_DEGREES: f64 = 4.0;
/// Secant search target: the last planned point lies between 1 and this many times the
/// maximum force.
const END_FORCE_MARGIN: f64 = 1.03;
/// Secant iterations of the search for the curve's last displacement.
const END_SEARCH_ITERATIONS: usize = 60;
/// Tolerance of the planning grid when it is coarser than the requested one: its forces only
/// lay out the steps and its pressures only start the fine chains.
const PLAN_TOLERANCE: f64 = 1e-4;
/// Chains shorter than this are not worth their cold start.
const MIN_STEPS_PER_CHAIN: usize = 10;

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
            steps: 40,
            tolerance: Tolerance::default(),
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
    fn new(surface: &Surface) -> Self {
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

    fn record(&mut self, report: &SolveReport) {
        self.solves += 1;
        self.iterations += report.iterations;
        self.convolutions += report.convolutions;
    }

    fn absorb(&mut self, other: &LevelStats) {
        self.solves += other.solves;
        self.iterations += other.iterations;
        self.convolutions += other.convolutions;
    }
}

/// A solved curve with the work it took.
#[derive(Debug, Clone)]
pub struct CurveRun {
    /// The curve on the requested grid.
    pub curve: ForceDisplacement,
    /// Per-grid statistics, planning grid first; the last entry is the requested grid.
    pub levels: Vec<LevelStats>,
    /// Scaled pressure p / E* at the last point of the curve on the requested grid.
    pub final_scaled_pressure: Vec<f64>,
}

impl CurveRun {
    /// Total CG iterations over all grids.
    pub fn total_iterations(&self) -> usize {
        self.levels.iter().map(|l| l.iterations).sum()
    }
}

/// Sequential solves on one grid, each warm-started by linear extrapolation in d.
struct Chain {
    solver: ContactSolver,
    older: Vec<f64>,
    previous: Vec<f64>,
    current: Vec<f64>,
    history: Vec<f64>,
    stats: LevelStats,
}

impl Chain {
    fn new(surface: &Surface, kernel: Arc<HalfSpaceKernel>, threads: Threads) -> Self {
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
    fn solve_next(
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

/// The coarsening factor of the planning grid: the largest power of two up to `max_factor`
/// that keeps at least [`MIN_COARSE_CELLS`] cells across.
fn planning_factor(surface: &Surface, max_factor: usize) -> usize {
    let mut factor = 1;
    while factor * 2 <= max_factor
        && surface.rows().min(surface.cols()) / (factor * 2) >= MIN_COARSE_CELLS
    {
        factor *= 2;
    }
    factor
}

/// Bilinear prolongation from a grid coarsened by `factor` (same footprint, see
/// [`Surface::coarsened`]): fine cell i sits at coarse index (i + ½)/factor − ½.
fn prolong(
    coarse: &[f64],
    coarse_cols: usize,
    factor: usize,
    fine_rows: usize,
    fine_cols: usize,
) -> Vec<f64> {
    let coarse_rows = coarse.len() / coarse_cols;
    let axis = |i: usize, n: usize| -> (usize, usize, f64) {
        let s = ((i as f64 + 0.5) / factor as f64 - 0.5).clamp(0.0, (n - 1) as f64);
        let i0 = s.floor() as usize;
        (i0, (i0 + 1).min(n - 1), s - i0 as f64)
    };
    let col_weights: Vec<_> = (0..fine_cols).map(|j| axis(j, coarse_cols)).collect();
    let mut out = vec![0.0; fine_rows * fine_cols];
    for i in 0..fine_rows {
        let (i0, i1, ty) = axis(i, coarse_rows);
        let (r0, r1) = (&coarse[i0 * coarse_cols..], &coarse[i1 * coarse_cols..]);
        for (j, &(j0, j1, tx)) in col_weights.iter().enumerate() {
            let top = r0[j0] * (1.0 - tx) + r0[j1] * tx;
            let bottom = r1[j0] * (1.0 - tx) + r1[j1] * tx;
            out[i * fine_cols + j] = top * (1.0 - ty) + bottom * ty;
        }
    }
    out
}

/// Valid base numbers of displacement steps of a curve.
pub const CURVE_STEPS_RANGE: [usize; 2] = [2, 10_000];

fn validate(options: &CurveOptions, contact_modulus_pa: f64) -> Result<()> {
    require_positive("max force (N)", options.max_force_n)?;
    require_positive("contact modulus E* (Pa)", contact_modulus_pa)?;
    check_steps("steps", options.steps)
}

/// Check a base number of displacement steps against [`CURVE_STEPS_RANGE`]; `name` names it.
pub fn check_steps(name: &str, steps: usize) -> Result<()> {
    let [low, high] = CURVE_STEPS_RANGE;
    if !(low..=high).contains(&steps) {
        return Err(Error::invalid(
            name,
            steps,
            &format!("an integer in [{low}, {high}]"),
        ));
    }
    Ok(())
}

fn cells(surface: &Surface) -> usize {
    surface.rows() * surface.cols()
}

/// How many chains to run on `points` fine steps.
fn chain_count(points: usize) -> usize {
    rayon::current_num_threads().clamp(1, (points / MIN_STEPS_PER_CHAIN).max(1))
}

/// The force–displacement curve of a rigid flat plate pressed onto `surface`, from first
/// contact until the force exceeds `options.max_force_n`.
pub fn compute_curve(
    surface: &Surface,
    contact_modulus_pa: f64,
    options: &CurveOptions,
    monitor: &Monitor,
) -> Result<CurveRun> {
    validate(options, contact_modulus_pa)?;
    let factor = planning_factor(surface, options.max_coarse_factor.max(1));
    let coarse_surface = surface.coarsened(factor)?;
    let chains = chain_count(3 * options.steps);
    let history_bytes = (cells(&coarse_surface) * (3 * options.steps + 2)) as u64 * 8;
    ensure_fits(
        || {
            format!(
                "contact curve on a {} x {} grid",
                surface.rows(),
                surface.cols()
            )
        },
        ContactSolver::memory_estimate_bytes(coarse_surface.rows(), coarse_surface.cols())
            + chains as u64 * ContactSolver::memory_estimate_bytes(surface.rows(), surface.cols())
            + history_bytes,
    )?;
    let coarse_kernel = HalfSpaceKernel::shared(
        coarse_surface.rows(),
        coarse_surface.cols(),
        coarse_surface.spacing_m(),
    );
    let mut coarse = Chain::new(&coarse_surface, coarse_kernel, Threads::Auto);
    let plan_started = Instant::now();
    let plan_tolerance = if factor > 1 {
        options.tolerance.loosened_to(PLAN_TOLERANCE)
    } else {
        options.tolerance
    };
    let plan = plan_steps(
        &mut coarse,
        options,
        &plan_tolerance,
        contact_modulus_pa,
        monitor,
    )?;
    coarse.stats.elapsed = plan_started.elapsed();
    let mut points = vec![(0.0, 0.0, 0.0)];
    let (mut finest, mut levels) = if factor == 1 {
        points.extend(
            plan.displacements
                .iter()
                .zip(&plan.reports)
                .map(|(&d, r)| (d, r.force_n, r.contact_fraction)),
        );
        coarse.current = plan.pressures.last().cloned().unwrap_or_default();
        coarse.history = plan.displacements.clone();
        (coarse, Vec::new())
    } else {
        let (chain, reports) = solve_fine_chains(
            surface,
            &coarse_surface,
            factor,
            &plan,
            contact_modulus_pa,
            options,
            monitor,
        )?;
        points.extend(
            plan.displacements
                .iter()
                .zip(&reports)
                .map(|(&d, r)| (d, r.force_n, r.contact_fraction)),
        );
        (chain, vec![coarse.stats])
    };
    let extension_started = Instant::now();
    extend_to_max_force(
        &mut finest,
        &mut points,
        contact_modulus_pa,
        options,
        monitor,
    )?;
    finest.stats.elapsed += extension_started.elapsed();
    levels.push(finest.stats.clone());
    let (d, rest): (Vec<f64>, Vec<(f64, f64)>) =
        points.into_iter().map(|(d, f, c)| (d, (f, c))).unzip();
    let (f, c) = rest.into_iter().unzip();
    Ok(CurveRun {
        curve: ForceDisplacement::new(d, f, c)?,
        levels,
        final_scaled_pressure: finest.current,
    })
}

/// Solve the planned displacements on the requested grid in parallel chains. Returns the last
/// chain (to extend the curve from) with the statistics of all chains, and every report.
fn solve_fine_chains(
    surface: &Surface,
    coarse_surface: &Surface,
    factor: usize,
    plan: &Plan,
    contact_modulus_pa: f64,
    options: &CurveOptions,
    monitor: &Monitor,
) -> Result<(Chain, Vec<SolveReport>)> {
    let started = Instant::now();
    let kernel = HalfSpaceKernel::shared(surface.rows(), surface.cols(), surface.spacing_m());
    let total = plan.displacements.len();
    let ranges = balanced_ranges(&plan.reports, chain_count(total));
    let chains = ranges.len();
    let done = std::sync::atomic::AtomicUsize::new(0);
    let outcomes: Vec<Result<(Chain, Vec<SolveReport>)>> = ranges
        .into_par_iter()
        .map(|range| {
            let threads = if chains > 1 {
                Threads::One
            } else {
                Threads::Auto
            };
            let mut chain = Chain::new(surface, kernel.clone(), threads);
            let start = prolong(
                &plan.pressures[range.start],
                coarse_surface.cols(),
                factor,
                surface.rows(),
                surface.cols(),
            );
            let mut reports = Vec::with_capacity(range.len());
            for k in range.clone() {
                let first = (k == range.start).then_some(&start[..]);
                reports.push(chain.solve_next(
                    plan.displacements[k],
                    first,
                    contact_modulus_pa,
                    &options.tolerance,
                    monitor,
                )?);
                let finished = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
                monitor.report(
                    "contact curve",
                    || {
                        format!(
                            "grid {}x{}, step {finished}/{total}",
                            surface.rows(),
                            surface.cols()
                        )
                    },
                    finished as f64 / total as f64,
                );
            }
            Ok((chain, reports))
        })
        .collect();
    let mut stats = LevelStats::new(surface);
    let mut reports = Vec::with_capacity(total);
    let mut last = None;
    for outcome in outcomes {
        let (chain, chain_reports) = outcome?;
        stats.absorb(&chain.stats);
        reports.extend(chain_reports);
        last = Some(chain);
    }
    let mut last = last.ok_or_else(|| Error::invalid("curve steps", 0, "at least one step"))?;
    stats.elapsed = started.elapsed();
    last.stats = stats;
    Ok((last, reports))
}

/// Split the planned steps into `chains` contiguous ranges of about equal work, judged by
/// the planning grid's iteration counts (a fine step costs in proportion to its coarse one).
fn balanced_ranges(plan_reports: &[SolveReport], chains: usize) -> Vec<std::ops::Range<usize>> {
    let weights: Vec<f64> = plan_reports
        .iter()
        .map(|r| r.iterations as f64 + 1.0)
        .collect();
    let total: f64 = weights.iter().sum();
    let mut ranges = Vec::with_capacity(chains);
    let (mut start, mut acc) = (0, 0.0);
    for (k, w) in weights.iter().enumerate() {
        acc += w;
        let boundary = total * (ranges.len() + 1) as f64 / chains as f64;
        if acc >= boundary && ranges.len() + 1 < chains && k + 1 < weights.len() {
            ranges.push(start..k + 1);
            start = k + 1;
        }
    }
    ranges.push(start..weights.len());
    ranges
}

/// Solves at given displacements.
#[derive(Debug, Clone)]
pub struct DisplacementRun {
    /// One report per displacement.
    pub reports: Vec<SolveReport>,
    /// Per-grid statistics, coarse start first.
    pub levels: Vec<LevelStats>,
    /// Scaled pressure p / E* at the last displacement.
    pub final_scaled_pressure: Vec<f64>,
}

/// Forces on `surface` at the given increasing displacements, solved in sequence with warm
/// starts; the first solve starts from a coarse-grid solution when the grid is large enough.
pub fn forces_at_displacements(
    surface: &Surface,
    contact_modulus_pa: f64,
    displacements_m: &[f64],
    tolerance: &Tolerance,
    monitor: &Monitor,
) -> Result<DisplacementRun> {
    require_positive("contact modulus E* (Pa)", contact_modulus_pa)?;
    if displacements_m.is_empty() || displacements_m.windows(2).any(|w| w[1] <= w[0]) {
        return Err(Error::invalid(
            "displacements",
            "not increasing",
            "one or more strictly increasing displacements",
        ));
    }
    ensure_fits(
        || {
            format!(
                "contact solve on a {} x {} grid",
                surface.rows(),
                surface.cols()
            )
        },
        2 * ContactSolver::memory_estimate_bytes(surface.rows(), surface.cols()),
    )?;
    let factor = planning_factor(surface, MAX_COARSE_FACTOR);
    let mut levels = Vec::new();
    let start = if factor > 1 {
        let coarse_surface = surface.coarsened(factor)?;
        let kernel = HalfSpaceKernel::shared(
            coarse_surface.rows(),
            coarse_surface.cols(),
            coarse_surface.spacing_m(),
        );
        let mut coarse = Chain::new(&coarse_surface, kernel, Threads::Auto);
        let started = Instant::now();
        coarse.solve_next(
            displacements_m[0],
            None,
            contact_modulus_pa,
            tolerance,
            monitor,
        )?;
        coarse.stats.elapsed = started.elapsed();
        levels.push(coarse.stats.clone());
        Some(prolong(
            &coarse.current,
            coarse_surface.cols(),
            factor,
            surface.rows(),
            surface.cols(),
        ))
    } else {
        None
    };
    let kernel = HalfSpaceKernel::shared(surface.rows(), surface.cols(), surface.spacing_m());
    let mut chain = Chain::new(surface, kernel, Threads::Auto);
    let started = Instant::now();
    let mut reports = Vec::with_capacity(displacements_m.len());
    for (k, &d) in displacements_m.iter().enumerate() {
        let first = if k == 0 { start.as_deref() } else { None };
        reports.push(chain.solve_next(d, first, contact_modulus_pa, tolerance, monitor)?);
        monitor.report(
            "contact solve",
            || {
                format!(
                    "grid {}x{}, point {}/{}",
                    surface.rows(),
                    surface.cols(),
                    k + 1,
                    displacements_m.len()
                )
            },
            (k + 1) as f64 / displacements_m.len() as f64,
        );
    }
    chain.stats.elapsed = started.elapsed();
    levels.push(chain.stats);
    Ok(DisplacementRun {
        reports,
        levels,
        final_scaled_pressure: chain.current,
    })
}

/// The planning grid's pass: displacements, pressures and reports at every planned step.
struct Plan {
    displacements: Vec<f64>,
    pressures: Vec<Vec<f64>>,
    reports: Vec<SolveReport>,
}

fn plan_steps(
    coarse: &mut Chain,
    options: &CurveOptions,
    tol: &Tolerance,
    contact_modulus_pa: f64,
    monitor: &Monitor,
) -> Result<Plan> {
    let tol = *tol;
    let d_end = find_end_displacement(coarse, options, &tol, contact_modulus_pa, monitor)?;
    coarse.history.clear();
    coarse.current.fill(0.0);
    let k = options.steps;
    let mut displacements: Vec<f64> = (1..=k)
        .map(|i| d_end * (i as f64 / k as f64).powf(1.5))
        .collect();
    let mut pressures = Vec::with_capacity(3 * k);
    let mut reports = Vec::with_capacity(3 * k);
    for &d in &displacements {
        reports.push(coarse.solve_next(d, None, contact_modulus_pa, &tol, monitor)?);
        pressures.push(coarse.current.clone());
    }
    for _pass in 0..2 {
        let inserts = bend_midpoints(&displacements, &reports);
        if inserts.is_empty() || displacements.len() + inserts.len() > 3 * k {
            break;
        }
        for (at, d) in inserts.into_iter().rev() {
            let start: Vec<f64> = if at == 0 {
                pressures[0]
                    .iter()
                    .map(|p| p * d / displacements[0])
                    .collect()
            } else {
                pressures[at - 1].clone()
            };
            coarse.current.copy_from_slice(&start);
            let report =
                coarse
                    .solver
                    .solve(d, &mut coarse.current, contact_modulus_pa, &tol, monitor)?;
            coarse.stats.record(&report);
            displacements.insert(at, d);
            reports.insert(at, report);
            pressures.insert(at, coarse.current.clone());
        }
    }
    Ok(Plan {
        displacements,
        pressures,
        reports,
    })
}

/// Midpoints to insert where the normalised curve turns by more than the bend threshold:
/// `(index to insert at, displacement)`, in increasing order.
fn bend_midpoints(d: &[f64], reports: &[SolveReport]) -> Vec<(usize, f64)> {
    let (d_end, f_end) = (d[d.len() - 1], reports[reports.len() - 1].force_n);
    let point = |i: usize| -> (f64, f64) {
        if i == 0 {
            (0.0, 0.0)
        } else {
            (d[i - 1] / d_end, reports[i - 1].force_n / f_end)
        }
    };
    let n = d.len() + 1;
    let mut refine = vec![false; n - 1];
    for i in 1..n - 1 {
        let (a, b, c) = (point(i - 1), point(i), point(i + 1));
        let turn = ((c.1 - b.1).atan2(c.0 - b.0) - (b.1 - a.1).atan2(b.0 - a.0))
            .abs()
            .to_degrees();
        if turn > BEND_REFINE_DEGREES {
            refine[i - 1] = true;
            refine[i] = true;
        }
    }
    refine
        .iter()
        .enumerate()
        .filter(|(_, r)| **r)
        .map(|(s, _)| {
            let lo = if s == 0 { 0.0 } else { d[s - 1] };
            (s, 0.5 * (lo + d[s]))
        })
        .collect()
}

/// Secant search on the planning grid for d_end with F_max ≤ F(d_end) ≤ 1.03 F_max.
fn find_end_displacement(
    chain: &mut Chain,
    options: &CurveOptions,
    tolerance: &Tolerance,
    contact_modulus_pa: f64,
    monitor: &Monitor,
) -> Result<f64> {
    let target = 0.5 * (1.0 + END_FORCE_MARGIN) * options.max_force_n;
    let area = (chain.stats.rows * chain.stats.cols) as f64 * chain.stats.spacing_m.powi(2);
    let flat_stiffness = 1.13 * contact_modulus_pa * area.sqrt();
    let relief = chain.solver.max_initial_gap_m();
    let mut d = options.max_force_n / flat_stiffness + 0.5 * relief;
    let mut previous: Option<(f64, f64)> = None;
    let not_converged = |iterations: usize, f: f64, d: f64| Error::NotConverged {
        solver: "curve end search (secant)",
        iterations,
        residual: (f / options.max_force_n - 1.0).abs(),
        tolerance: END_FORCE_MARGIN - 1.0,
        context: format!(
            " looking for F = {} N (last: F = {} N at d = {} m)",
            number_text(options.max_force_n),
            number_text(f),
            number_text(d)
        ),
    };
    let mut iteration = 0;
    loop {
        iteration += 1;
        chain.history.clear();
        let f = chain
            .solve_next(d, None, contact_modulus_pa, tolerance, monitor)?
            .force_n;
        if f >= options.max_force_n && f <= END_FORCE_MARGIN * options.max_force_n {
            return Ok(d);
        }
        let slope = match previous {
            Some((dp, fp)) if f != fp && d != dp => (f - fp) / (d - dp),
            _ => flat_stiffness,
        };
        let next = d + (target - f) / slope.max(1e-12 * flat_stiffness);
        if !next.is_finite() || iteration == END_SEARCH_ITERATIONS {
            return Err(not_converged(iteration, f, d));
        }
        previous = Some((d, f));
        // Never step to d ≤ 0 and never more than a factor of 4 at once.
        d = next.clamp(0.25 * d, 4.0 * d);
    }
}

/// Keep stepping with the last step length until the force exceeds the maximum (the fine
/// grid may be softer than the planning grid).
fn extend_to_max_force(
    chain: &mut Chain,
    points: &mut Vec<(f64, f64, f64)>,
    contact_modulus_pa: f64,
    options: &CurveOptions,
    monitor: &Monitor,
) -> Result<()> {
    let mut extra = 0;
    while points[points.len() - 1].1 < options.max_force_n {
        let n = points.len();
        let (d_last, f_last, _) = points[n - 1];
        let (d_prev, f_prev, _) = points[n - 2];
        let slope = (f_last - f_prev) / (d_last - d_prev);
        let to_go = (options.max_force_n * (0.5 + 0.5 * END_FORCE_MARGIN) - f_last)
            / slope.max(f64::MIN_POSITIVE);
        let d = d_last + to_go.clamp(1e-3 * (d_last - d_prev), d_last - d_prev);
        let report = chain.solve_next(d, None, contact_modulus_pa, &options.tolerance, monitor)?;
        points.push((d, report.force_n, report.contact_fraction));
        extra += 1;
        if extra > 2 * options.steps {
            return Err(Error::NotConverged {
                solver: "curve extension",
                iterations: extra,
                residual: report.force_n / options.max_force_n,
                tolerance: 1.0,
                context: " (force did not reach the maximum)".to_string(),
            });
        }
    }
    Ok(())
}
