//! Force–displacement curves by stepping the displacement
//! (docs/model.md#quasistatic-contact-solver, "A curve").
//!
//! 1. **Plan on a coarse grid** (spacing ×2 or ×4, at least 32 cells across): a secant search
//!    finds the end displacement with F(d_end) just above the requested maximum, the steps are
//!    laid out denser at low load (d_k = d_end (k/K)^1.5) and halved wherever the curve bends
//!    by more than a few degrees; where its upper part is smooth, every other step is left out
//!    (the interpolant through the others predicts it).
//! 2. **Solve on the requested grid** at the planned displacements, split into one contiguous
//!    chain per core (one chain with its transforms on all cores on large grids). Each chain
//!    starts from the overlap the coarse deflection at its first displacement, prolonged
//!    bilinearly, leaves on the fine surface (the coarse-to-fine path), rescales its first
//!    solution for its second step, and warm-starts every later step by linear extrapolation
//!    in d from its last two solutions, pressure and deflection alike.
//! 3. **Extend**: if the fine grid is softer than the coarse one and the last force is still
//!    below the maximum, keep stepping until it is exceeded.
//!
//! [`plan_curve`] is step 1 (on a grid too small to coarsen, all three), [`solve_planned`]
//! steps 2–3 from a plan that may be kept and solved later; [`compute_curve`] runs both.
//!
//! Measured on the paper-reference surface: starting a fine step from the previous fine
//! solution plus the prolonged coarse increment needs more iterations than plain linear
//! extrapolation (the coarse grid's own extrapolation error does not transfer), so the coarse
//! grid serves the plan and the chain starts, where it replaces cold starts.

use std::time::Instant;

use rayon::prelude::*;

use super::convolution::{CoreShare, HalfSpaceKernel, HalfSpaceOperator, Threads};
use super::force_displacement::ForceDisplacement;
use super::solver::{SolveReport, Tolerance};
use crate::error::{Error, Result, number_text, require_positive};
use crate::monitor::Monitor;
use crate::resources::ensure_fits;
use crate::surface::Surface;

mod chain;
mod plan;
mod split;

use chain::Chain;
pub use chain::{CurveOptions, LevelStats};
use plan::{extend_to_max_force, plan_steps, reaimed_end_displacement};
use split::balanced_ranges;

/// Planning grids keep at least this many cells across their smaller side. Measured on the
/// paper-reference 10 mm grid (100 × 180), planned on 25 × 45 instead of 50 × 90 (32 kept it
/// there): the plan's work on the critical path 16 → 3.6 ms, the fine iterations −1 % to +7 %
/// on profiles a, b, c (seeds 1–3; the coarser plan adds up to three points where its curve
/// bends), the curve 4.4e-4 of the dense reference (5.5e-4 before).
const MIN_PLAN_CELLS: usize = 25;
/// Planning grids coarsened more than four times keep at least this many cells across. On the
/// paper's 2.2 mm grid (planned on 57 × 103 instead of 114 × 205) the curve is as close to a
/// dense reference (80 points solved to 1e-9: 7.08e-4 against 7.07e-4 where 300 cells or more
/// touch) with one point fewer; on the 5 mm grid, planned on 25 × 45 instead of 50 × 90, it
/// moved from 2.4e-4 to 6.3e-4 with one point more.
const MIN_PLAN_CELLS_BEYOND_4: usize = 50;
/// The coarse start of [`forces_at_displacements`] keeps at least this many cells across.
const MIN_START_CELLS: usize = 32;
/// Largest coarsening factor of the coarse start of [`forces_at_displacements`].
const MAX_START_FACTOR: usize = 4;
/// Tolerance of the planning grid when it is coarser than the requested one: its forces only
/// lay out the steps and its pressures only start the fine chains.
const PLAN_TOLERANCE: f64 = 1e-4;
/// From this many cells a curve runs one chain with its transforms on every core instead of one
/// chain per core, which would need more memory than the curve's budget (250 MB at 2.2 mm)
/// allows beyond the paper's grid. Measured on a quiet 2-core machine (paper-reference, wall
/// time): at 5 mm (72,000 cells) two chains 0.40–0.45 s against one 0.57 s — a split transform
/// keeps the second core only partly busy; at 2.2 mm (372,000 cells), with the chains split by
/// predicted cost, two chains 2.93–3.10 s and 204 MB against one 3.34–3.51 s and 110 MB.
const ONE_CHAIN_MIN_CELLS: usize = 400_000;
/// Chains shorter than this are not worth their cold start.
const MIN_STEPS_PER_CHAIN: usize = 10;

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
/// The coarsening factor of a coarse grid: the largest power of two f up to `max_factor` that
/// keeps at least `min_cells(f)` cells across.
fn coarse_factor(
    surface: &Surface,
    max_factor: usize,
    min_cells: impl Fn(usize) -> usize,
) -> usize {
    let across = surface.rows().min(surface.cols());
    let mut factor = 1;
    while factor * 2 <= max_factor && across / (factor * 2) >= min_cells(factor * 2) {
        factor *= 2;
    }
    factor
}

/// The coarsening factor of the planning grid of `surface`'s curve.
fn planning_factor(surface: &Surface, options: &CurveOptions) -> usize {
    coarse_factor(surface, options.max_coarse_factor.max(1), |factor| {
        if factor > 4 {
            MIN_PLAN_CELLS_BEYOND_4
        } else {
            MIN_PLAN_CELLS
        }
    })
}

/// The spacing in m of the grid [`plan_curve`] plans the curve of `surface` on.
pub fn planning_spacing_m(surface: &Surface, options: &CurveOptions) -> f64 {
    surface.spacing_m() * planning_factor(surface, options) as f64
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

/// The start of a fine chain at planned step `k`: the overlap the planning grid's deflection
/// K_c p_c leaves on the fine surface ([`overlap_start`]).
fn planned_start(surface: &Surface, plan: &CurvePlan, k: usize) -> Vec<f64> {
    let coarse = &plan.coarse_surface;
    let kernel = HalfSpaceKernel::shared(coarse.rows(), coarse.cols(), coarse.spacing_m());
    let mut deflection_m = vec![0.0; coarse.rows() * coarse.cols()];
    HalfSpaceOperator::new(kernel, Threads::One)
        .apply(&plan.scaled_pressures[k], &mut deflection_m);
    overlap_start(
        surface,
        &deflection_m,
        coarse.cols(),
        plan.factor,
        plan.displacements_m[k],
    )
}

/// The shape of a fine solve's start from a solution on a grid coarsened by `factor`: the
/// rigid overlap its deflection u_c leaves on the fine surface, w = max(0, d − g0 − P u_c)
/// with P the bilinear prolongation ([`Chain::solve_next`] scales it to its energy minimum).
/// It is zero wherever the rigid plate does not reach the surface (g0 ≥ d) and wherever the
/// coarse deflection already lifts the surface clear. The coarse pressure prolonged instead
/// spreads each coarse cell's load over all its fine cells: on the paper reference the first
/// solve of the upper chain started on 7,105 cells at 10 mm for 1,230 in contact, and took
/// 10 iterations and 15 convolutions against 8 and 10 from the overlap (docs/physics.md,
/// round 12).
fn overlap_start(
    surface: &Surface,
    coarse_deflection_m: &[f64],
    coarse_cols: usize,
    factor: usize,
    d_m: f64,
) -> Vec<f64> {
    let mut start = prolong(
        coarse_deflection_m,
        coarse_cols,
        factor,
        surface.rows(),
        surface.cols(),
    );
    for (w, g0) in start.iter_mut().zip(surface.initial_gap_m()) {
        *w = (d_m - g0 - *w).max(0.0);
    }
    start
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

/// How many chains to run on `points` fine steps of `surface`: one per core, except on grids of
/// [`ONE_CHAIN_MIN_CELLS`] and more, where one chain spreads its transforms over the cores.
fn chain_count(surface: &Surface, points: usize) -> usize {
    if cells(surface) >= ONE_CHAIN_MIN_CELLS {
        return 1;
    }
    rayon::current_num_threads().clamp(1, (points / MIN_STEPS_PER_CHAIN).max(1))
}

/// The force–displacement curve of a rigid flat plate pressed onto `surface`, from first
/// contact until the force exceeds `options.max_force_n`: [`plan_curve`], then
/// [`solve_planned`].
pub fn compute_curve(
    surface: &Surface,
    contact_modulus_pa: f64,
    options: &CurveOptions,
    monitor: &Monitor,
) -> Result<CurveRun> {
    let plan = plan_curve(surface, contact_modulus_pa, options, monitor)?;
    solve_planned(surface, &plan, monitor)
}

/// Step 1 of a curve, the plan: its displacements solved on the planning grid.
#[derive(Debug, Clone)]
pub struct CurvePlan {
    /// The planning grid: the requested surface coarsened by `factor` (itself for 1).
    pub coarse_surface: Surface,
    /// The coarsening factor (1: the plan is solved on the requested grid).
    pub factor: usize,
    /// The planned displacements d_k in m, increasing.
    pub displacements_m: Vec<f64>,
    /// Scaled pressure p / E* on the planning grid at each planned displacement.
    pub scaled_pressures: Vec<Vec<f64>>,
    /// The planning grid's solve at each planned displacement.
    pub reports: Vec<SolveReport>,
    /// The planned points as a curve on the planning grid (for factor 1 the finished curve,
    /// extended to the maximum force).
    pub planned: CurveRun,
    /// What the plan was made for.
    contact_modulus_pa: f64,
    options: CurveOptions,
    fine_grid: (usize, usize, f64),
}

/// Plan the curve of `surface` ([`compute_curve`]'s step 1) on the grid coarsened ×2 or ×4,
/// after checking that the whole curve fits in memory. On a grid too small to coarsen the
/// plan is the whole curve.
pub fn plan_curve(
    surface: &Surface,
    contact_modulus_pa: f64,
    options: &CurveOptions,
    monitor: &Monitor,
) -> Result<CurvePlan> {
    validate(options, contact_modulus_pa)?;
    let factor = planning_factor(surface, options);
    let coarse_surface = surface.coarsened(factor)?;
    let chains = chain_count(surface, 3 * options.steps);
    let history_bytes = (cells(&coarse_surface) * (3 * options.steps + 2)) as u64 * 8;
    ensure_fits(
        || {
            format!(
                "contact curve on a {} x {} grid",
                surface.rows(),
                surface.cols()
            )
        },
        2 * Chain::memory_estimate_bytes(coarse_surface.rows(), coarse_surface.cols())
            + chains as u64 * Chain::memory_estimate_bytes(surface.rows(), surface.cols())
            + history_bytes,
    )?;
    let coarse_kernel = HalfSpaceKernel::shared(
        coarse_surface.rows(),
        coarse_surface.cols(),
        coarse_surface.spacing_m(),
    );
    let mut low = Chain::new(&coarse_surface, coarse_kernel.clone(), Threads::One);
    let mut coarse = Chain::new(&coarse_surface, coarse_kernel, Threads::One);
    let plan_started = Instant::now();
    let plan_tolerance = if factor > 1 {
        options.tolerance.loosened_to(PLAN_TOLERANCE)
    } else {
        options.tolerance
    };
    let plan = plan_steps(
        &mut low,
        &mut coarse,
        factor > 1,
        options,
        &plan_tolerance,
        contact_modulus_pa,
        monitor,
    )?;
    coarse.stats.absorb(&low.stats);
    coarse.stats.elapsed = plan_started.elapsed();
    let mut points = vec![(0.0, 0.0, 0.0)];
    points.extend(
        plan.displacements
            .iter()
            .zip(&plan.reports)
            .map(|(&d, r)| (d, r.force_n, r.contact_fraction)),
    );
    let final_scaled_pressure = plan.pressures.last().cloned().unwrap_or_default();
    let planned = if factor == 1 {
        // The plan is the requested grid's curve: extend it on the same chain, whose
        // warm-start state the extension continues.
        let n = plan.displacements.len();
        coarse.current = final_scaled_pressure;
        coarse.previous = if n > 1 {
            plan.pressures[n - 2].clone()
        } else {
            vec![0.0; coarse.current.len()]
        };
        coarse.history = plan.displacements.clone();
        finished_run(
            coarse,
            points,
            Vec::new(),
            contact_modulus_pa,
            options,
            monitor,
        )?
    } else {
        CurveRun {
            curve: curve_of(points)?,
            levels: vec![coarse.stats],
            final_scaled_pressure,
        }
    };
    Ok(CurvePlan {
        coarse_surface,
        factor,
        displacements_m: plan.displacements,
        scaled_pressures: plan.pressures,
        reports: plan.reports,
        planned,
        contact_modulus_pa,
        options: options.clone(),
        fine_grid: (surface.rows(), surface.cols(), surface.spacing_m()),
    })
}

/// Step 2 of a curve ([`compute_curve`]'s): solve `plan`'s displacements on `surface`, the
/// surface it was planned for (checked), and extend the curve if it ends below the maximum force.
pub fn solve_planned(surface: &Surface, plan: &CurvePlan, monitor: &Monitor) -> Result<CurveRun> {
    let grid = (surface.rows(), surface.cols(), surface.spacing_m());
    let coarse_cells = cells(&plan.coarse_surface);
    let consistent = !plan.displacements_m.is_empty()
        && plan.reports.len() == plan.displacements_m.len()
        && plan.scaled_pressures.len() == plan.displacements_m.len()
        && plan
            .scaled_pressures
            .iter()
            .all(|p| p.len() == coarse_cells);
    if !consistent {
        return Err(Error::invalid(
            "curve plan",
            "displacements, reports and pressures that do not match",
            "one report and one planning-grid pressure per planned displacement",
        ));
    }
    if grid != plan.fine_grid || surface.coarsened(plan.factor)? != plan.coarse_surface {
        let (rows, cols, spacing_m) = plan.fine_grid;
        return Err(Error::invalid(
            "curve plan",
            format!(
                "the plan of another surface ({rows} x {cols} at {} m)",
                number_text(spacing_m)
            ),
            "the plan of this surface (plan_curve)",
        ));
    }
    if plan.factor == 1 {
        return Ok(plan.planned.clone());
    }
    let (chain, solved) = solve_fine_chains(surface, plan, monitor)?;
    let mut points = vec![(0.0, 0.0, 0.0)];
    points.extend(
        solved
            .iter()
            .map(|(d, r)| (*d, r.force_n, r.contact_fraction)),
    );
    finished_run(
        chain,
        points,
        plan.planned.levels.clone(),
        plan.contact_modulus_pa,
        &plan.options,
        monitor,
    )
}

/// Extend `points` on `finest` to the maximum force (step 3) and close the run: `levels` are
/// the statistics of the grids before `finest`.
fn finished_run(
    mut finest: Chain,
    mut points: Vec<(f64, f64, f64)>,
    mut levels: Vec<LevelStats>,
    contact_modulus_pa: f64,
    options: &CurveOptions,
    monitor: &Monitor,
) -> Result<CurveRun> {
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
    Ok(CurveRun {
        curve: curve_of(points)?,
        levels,
        final_scaled_pressure: finest.current,
    })
}

/// The curve through `(d, F, contact fraction)` points.
fn curve_of(points: Vec<(f64, f64, f64)>) -> Result<ForceDisplacement> {
    let (d, rest): (Vec<f64>, Vec<(f64, f64)>) =
        points.into_iter().map(|(d, f, c)| (d, (f, c))).unzip();
    let (f, c) = rest.into_iter().unzip();
    ForceDisplacement::new(d, f, c)
}

/// The requested grid's displacement of planned step `k`: as planned, except the last one,
/// re-aimed ([`reaimed_end_displacement`]) when its chain has `solved` the two steps before.
fn fine_displacement(plan: &CurvePlan, k: usize, solved: &[(f64, SolveReport)]) -> f64 {
    let last = k + 1 == plan.displacements_m.len();
    match solved {
        [.., (_, before), (_, previous)] if last => {
            let planned = |j: usize| (plan.displacements_m[j], plan.reports[j].force_n);
            reaimed_end_displacement(
                [planned(k - 2), planned(k - 1), planned(k)],
                [before.force_n, previous.force_n],
                plan.options.max_force_n,
            )
        }
        _ => plan.displacements_m[k],
    }
}

/// A chain with the displacements it solved and their reports.
type SolvedChain = (Chain, Vec<(f64, SolveReport)>);

/// Solve the planned displacements on the requested grid in parallel chains, the last one
/// re-aimed on this grid ([`reaimed_end_displacement`]). Returns the last chain (to extend the
/// curve from) with the statistics of all chains, and every displacement with its report.
fn solve_fine_chains(
    surface: &Surface,
    plan: &CurvePlan,
    monitor: &Monitor,
) -> Result<SolvedChain> {
    let (contact_modulus_pa, options) = (plan.contact_modulus_pa, &plan.options);
    let started = Instant::now();
    let kernel = HalfSpaceKernel::shared(surface.rows(), surface.cols(), surface.spacing_m());
    let total = plan.displacements_m.len();
    let ranges = balanced_ranges(
        &plan.reports,
        &plan.displacements_m,
        chain_count(surface, total),
    );
    // Every chain is counted before any starts, and leaves the share when it is done: the
    // chains still at work then split the freed cores (the results do not depend on it).
    let share = CoreShare::new();
    let sharers: Vec<_> = ranges.iter().map(|_| share.join()).collect();
    let done = std::sync::atomic::AtomicUsize::new(0);
    let outcomes: Vec<Result<SolvedChain>> = ranges
        .into_par_iter()
        .zip(sharers)
        .map(|(range, _sharer)| {
            let threads = Threads::Shared(share.clone());
            let mut chain = Chain::new(surface, kernel.clone(), threads);
            let start = planned_start(surface, plan, range.start);
            let mut solved: Vec<(f64, SolveReport)> = Vec::with_capacity(range.len());
            for k in range.clone() {
                let first = (k == range.start).then_some(&start[..]);
                let d_m = fine_displacement(plan, k, &solved);
                let report = chain.solve_next(
                    d_m,
                    first,
                    contact_modulus_pa,
                    &options.tolerance,
                    monitor,
                )?;
                solved.push((d_m, report));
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
            Ok((chain, solved))
        })
        .collect();
    let mut stats = LevelStats::new(surface);
    let mut solved = Vec::with_capacity(total);
    let mut last = None;
    for outcome in outcomes {
        let (chain, chain_solved) = outcome?;
        stats.absorb(&chain.stats);
        solved.extend(chain_solved);
        last = Some(chain);
    }
    let mut last = last.ok_or_else(|| Error::invalid("curve steps", 0, "at least one step"))?;
    stats.elapsed = started.elapsed();
    last.stats = stats;
    Ok((last, solved))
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
        2 * Chain::memory_estimate_bytes(surface.rows(), surface.cols()),
    )?;
    let factor = coarse_factor(surface, MAX_START_FACTOR, |_| MIN_START_CELLS);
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
        Some(overlap_start(
            surface,
            coarse.solver.deflection(),
            coarse_surface.cols(),
            factor,
            displacements_m[0],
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::solver::{ContactSolver, WarmStart};
    use crate::surface::{PaperProfile, paper_profile};

    const E_STAR: f64 = 363e6;

    /// A chain starting at the middle planned step of the paper-reference curve at 10 mm
    /// (planned on 40 mm cells): the overlap left by the coarse deflection lies on the cells
    /// the solution touches and at most a quarter more (measured: 353 for 335), where the
    /// coarse pressure prolonged covers at least twice as many (916), and the solve from it
    /// takes fewer convolutions (8 against 11) to the same force.
    #[test]
    fn the_planned_start_lies_on_the_contact_and_saves_convolutions() {
        let surface = paper_profile(PaperProfile::C, 1, 100, 180, 0.01, 0.01, 1e-3).unwrap();
        let options = CurveOptions::default();
        let plan = plan_curve(&surface, E_STAR, &options, &Monitor::none()).unwrap();
        assert_eq!(plan.factor, 4);
        let k = plan.displacements_m.len() / 2;
        let d_m = plan.displacements_m[k];
        let support = |p: &[f64]| p.iter().filter(|&&v| v > 0.0).count();
        let mut solver = ContactSolver::new(&surface);
        let mut overlap = planned_start(&surface, &plan, k);
        let from_overlap = solver
            .solve_from(
                d_m,
                WarmStart::Shape,
                &mut overlap,
                E_STAR,
                &options.tolerance,
                &Monitor::none(),
            )
            .unwrap();
        let mut prolonged = prolong(
            &plan.scaled_pressures[k],
            plan.coarse_surface.cols(),
            plan.factor,
            surface.rows(),
            surface.cols(),
        );
        for (p, g0) in prolonged.iter_mut().zip(surface.initial_gap_m()) {
            if g0 >= d_m {
                *p = 0.0;
            }
        }
        let prolonged_cells = support(&prolonged);
        let from_prolonged = solver
            .solve_from(
                d_m,
                WarmStart::Shape,
                &mut prolonged,
                E_STAR,
                &options.tolerance,
                &Monitor::none(),
            )
            .unwrap();
        let contact_cells = support(&overlap);
        let overlap_cells = support(&planned_start(&surface, &plan, k));
        eprintln!(
            "{contact_cells} cells touch; overlap start {overlap_cells} cells, {from_overlap:?}; \
             prolonged {prolonged_cells} cells, {from_prolonged:?}"
        );
        assert!(
            4 * overlap_cells <= 5 * contact_cells,
            "{overlap_cells} cells"
        );
        assert!(
            prolonged_cells >= 2 * contact_cells,
            "{prolonged_cells} cells"
        );
        assert!(from_overlap.convolutions < from_prolonged.convolutions);
        assert!((from_overlap.force_n / from_prolonged.force_n - 1.0).abs() < 2e-6);
    }
}
