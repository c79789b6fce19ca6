//! The curve's plan on the coarse grid: the end displacement (a secant search for F just above
//! the maximum), the step layout d_k = d_end (k/K)^1.5 refined where the curve bends and
//! thinned where its upper part is smooth, and the extension of a fine curve that ends below
//! the maximum force.

use super::chain::{Chain, CurveOptions};
use crate::contact::force_displacement::ForceDisplacement;
use crate::contact::solver::{SolveReport, Tolerance};
use crate::error::{Error, Result, number_text};
use crate::monitor::Monitor;

/// Bend angle (degrees, in coordinates normalised by the curve's end point) above which both
/// neighbouring steps are halved. Measured with 25 base steps against dense 1e-9 curves
/// (profiles a, b, c with seeds 1–3 at 64 × 115 and the paper reference at 10 and 5 mm, the
/// upper part thinned): 5° leaves 315 of the 345 points and moves the worst |ΔF|/F where 300
/// cells or more touch from 6.5e-4 to 7.0e-4; 8° (before thinning) 262 of 331 points, and the
/// error below 300 cells on profile b, seed 1, from 4.8e-5 to 1.6e-4 of F_max (the test's
/// bound is 1e-4). The turn measured in (ln d, ln F) instead, at 4°: 297 of 331 points, the
/// same 1.6e-4.
const BEND_REFINE_DEGREES: f64 = 4.0;
/// Planned steps at or above this share of the end force may be left out where the curve is
/// smooth ([`thin_smooth_steps`]); below it the grid's F(d) bends at every few cells that come
/// into contact and the planning grid's bends are not the requested grid's.
const THIN_FROM_FORCE_SHARE: f64 = 0.4;
/// A step is left out where the curve without it predicts its planning-grid force to this
/// share.
const THIN_ERROR: f64 = 3e-4;
/// Secant search target: the last planned point lies between 1 and this many times the
/// maximum force.
const END_FORCE_MARGIN: f64 = 1.03;
/// The requested grid's force at the planned end displacement predicted below this many times
/// the maximum force: the end is re-aimed ([`reaimed_end_displacement`]).
const REAIM_BELOW: f64 = 1.003;
/// Secant iterations of the search for the curve's last displacement.
const END_SEARCH_ITERATIONS: usize = 60;

/// The planning grid's pass: displacements, pressures and reports at every planned step.
pub(super) struct Plan {
    pub(super) displacements: Vec<f64>,
    pub(super) pressures: Vec<Vec<f64>>,
    pub(super) reports: Vec<SolveReport>,
}

/// One solve of the plan: its report and the pressure it found.
type Solved = (SolveReport, Vec<f64>);

/// The plan on two chains of the planning grid, so that both cores work on it: the secant
/// search for d_end on `high`, then the base steps below d_end split between `low` (upward from
/// first contact) and `high` (downward from the search's solution at d_end, which is the last
/// step), then the bend midpoints shared between the two. The split is fixed, so the plan is
/// the same on any number of threads. Unless `parallel`, `low` solves every base step itself,
/// the search's solve at d_end included, and no step is left out (the plan is the curve, its
/// steps already solved); if `parallel`, the smooth upper part is thinned
/// ([`thin_smooth_steps`]), so the requested grid solves fewer steps.
pub(super) fn plan_steps(
    low: &mut Chain,
    high: &mut Chain,
    parallel: bool,
    options: &CurveOptions,
    tol: &Tolerance,
    contact_modulus_pa: f64,
    monitor: &Monitor,
) -> Result<Plan> {
    let tol = *tol;
    let (d_end, end_report) =
        find_end_displacement(high, options, &tol, contact_modulus_pa, monitor)?;
    let end = (end_report, high.current.clone());
    let k = options.steps;
    let mut displacements: Vec<f64> = (1..=k)
        .map(|i| d_end * (i as f64 / k as f64).powf(1.5))
        .collect();
    // The high chain's share (none when the plan is the curve itself, see [`low_chain_steps`]).
    let split = if parallel { low_chain_steps(k) } else { k };
    low.history.clear();
    low.current.fill(0.0);
    let solve_all = |chain: &mut Chain, ds: &mut dyn Iterator<Item = f64>| -> Result<Vec<Solved>> {
        ds.map(|d| {
            let report = chain.solve_next(d, None, contact_modulus_pa, &tol, monitor)?;
            Ok((report, chain.current.clone()))
        })
        .collect()
    };
    let (low_part, high_part) = rayon::join(
        || solve_all(low, &mut displacements[..split].iter().copied()),
        || {
            let high_steps = &displacements[split.min(k - 1)..k - 1];
            solve_all(high, &mut high_steps.iter().rev().copied())
        },
    );
    let end = parallel.then_some(end);
    let solved: Vec<Solved> = low_part?
        .into_iter()
        .chain(high_part?.into_iter().rev())
        .chain(end)
        .collect();
    let (mut reports, mut pressures): (Vec<SolveReport>, Vec<Vec<f64>>) =
        solved.into_iter().unzip();
    for _pass in 0..2 {
        let inserts = bend_midpoints(&displacements, &reports);
        if inserts.is_empty() || displacements.len() + inserts.len() > 3 * k {
            break;
        }
        let starts: Vec<(f64, Vec<f64>)> = inserts
            .iter()
            .map(|&(at, d)| {
                let start = if at == 0 {
                    pressures[0]
                        .iter()
                        .map(|p| p * d / displacements[0])
                        .collect()
                } else {
                    pressures[at - 1].clone()
                };
                (d, start)
            })
            .collect();
        let half = starts.len().div_ceil(2);
        let solve_from = |chain: &mut Chain, starts: &[(f64, Vec<f64>)]| -> Result<Vec<Solved>> {
            starts
                .iter()
                .map(|(d, start)| {
                    chain.current.copy_from_slice(start);
                    let report = chain.solver.solve(
                        *d,
                        &mut chain.current,
                        contact_modulus_pa,
                        &tol,
                        monitor,
                    )?;
                    chain.stats.record(&report);
                    Ok((report, chain.current.clone()))
                })
                .collect()
        };
        let (first, second) = rayon::join(
            || solve_from(low, &starts[..half]),
            || solve_from(high, &starts[half..]),
        );
        let midpoints: Vec<Solved> = first?.into_iter().chain(second?).collect();
        for ((at, d), (report, pressure)) in inserts.into_iter().zip(midpoints).rev() {
            displacements.insert(at, d);
            reports.insert(at, report);
            pressures.insert(at, pressure);
        }
    }
    if parallel {
        thin_smooth_steps(&mut displacements, &mut reports, &mut pressures);
    }
    Ok(Plan {
        displacements,
        pressures,
        reports,
    })
}

/// How many of the `steps` base steps the low chain solves: the low steps start closer to
/// their solution (fewer cells in contact) and the high chain's first step is the secant
/// search's, so the low chain takes a little over half of the rest. A plan that is the curve
/// itself (a grid too small to coarsen, solved to the curve's tolerance) keeps them all on one
/// chain, in the order it always had, so the curves of such grids are what they were. (The
/// two-chain plan once stalled there, on the soft-wet-clay preset at 25 mm; the cause was the
/// solver's, search directions left on cells outside the free set, and is fixed in the
/// solver.)
fn low_chain_steps(steps: usize) -> usize {
    ((steps - 1) * 11).div_ceil(20).clamp(1, steps - 1)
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

/// Leave out every other step where the curve's upper part is smooth: from the step below the
/// last down to [`THIN_FROM_FORCE_SHARE`] of the end force, step i is left out when the
/// curve's interpolant through the other points ([`ForceDisplacement`], from (0, 0)) predicts
/// its force F_i within [`THIN_ERROR`] F_i, and the step below a left-out one is kept. The
/// prediction's error is the error at d_i of the curve without step i: it estimates what
/// leaving the step out costs. Measured against dense 1e-9 curves (profiles a, b, c, seeds
/// 1–3 at 64 × 115 and the paper reference at 10 and 5 mm), the requested grid's curve above
/// 0.4 F_max moved from at most 8e-5 to at most 2.4e-4 of F; a second pass over the kept
/// steps at the same bound let it reach 7.4e-4 (an interval twice as long errs most away
/// from its old middle point), so there is one.
fn thin_smooth_steps(
    displacements: &mut Vec<f64>,
    reports: &mut Vec<SolveReport>,
    pressures: &mut Vec<Vec<f64>>,
) {
    let Some(f_end) = reports.last().map(|r| r.force_n) else {
        return;
    };
    let mut i = displacements.len().saturating_sub(2);
    while i >= 1 && reports[i].force_n >= THIN_FROM_FORCE_SHARE * f_end {
        let (d, f): (Vec<f64>, Vec<f64>) = displacements
            .iter()
            .zip(reports.iter())
            .enumerate()
            .filter(|&(j, _)| j != i)
            .map(|(_, (&d, r))| (d, r.force_n))
            .unzip();
        let predicted =
            ForceDisplacement::new(d, f, Vec::new()).map(|curve| curve.force_at(displacements[i]));
        let smooth = matches!(predicted,
            Ok(f) if (f - reports[i].force_n).abs() <= THIN_ERROR * reports[i].force_n);
        if smooth {
            displacements.remove(i);
            reports.remove(i);
            pressures.remove(i);
            if i < 2 {
                break;
            }
            i -= 2;
        } else {
            i -= 1;
        }
    }
}

/// Secant search on the planning grid for d_end with F_max ≤ F(d_end) ≤ 1.03 F_max: d_end and
/// its solve, whose pressure is left in `chain.current`.
fn find_end_displacement(
    chain: &mut Chain,
    options: &CurveOptions,
    tolerance: &Tolerance,
    contact_modulus_pa: f64,
    monitor: &Monitor,
) -> Result<(f64, SolveReport)> {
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
        let report = chain.solve_next(d, None, contact_modulus_pa, tolerance, monitor)?;
        let f = report.force_n;
        if f >= options.max_force_n && f <= END_FORCE_MARGIN * options.max_force_n {
            return Ok((d, report));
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

/// The last displacement re-aimed on the requested grid, which is softer than the planning
/// grid by a share that changes slowly along the curve (1–3.5 % at the end of the paper
/// reference's 10, 5 and 2.2 mm curves). The ratio of the requested grid's force to the plan's,
/// extrapolated linearly in d from the two steps before the last, predicts F at the planned
/// end; if that falls below [`REAIM_BELOW`] F_max the end moves to where the local power law
/// F ∝ d^m through the step before puts the prediction at the end search's target, so the
/// curve needs no extension. `plan`: (d, F) at the last three planned steps; `forces_n`: the
/// requested grid's forces at the first two of them.
pub(super) fn reaimed_end_displacement(
    plan: [(f64, f64); 3],
    forces_n: [f64; 2],
    max_force_n: f64,
) -> f64 {
    let [(d0, planned0), (d1, planned1), (d2, planned2)] = plan;
    let (ratio0, ratio1) = (forces_n[0] / planned0, forces_n[1] / planned1);
    let predicted = (ratio1 + (ratio1 - ratio0) * (d2 - d1) / (d1 - d0)) * planned2;
    if predicted.is_nan() || predicted >= REAIM_BELOW * max_force_n {
        return d2;
    }
    let exponent = (predicted / forces_n[1]).ln() / (d2 / d1).ln();
    let target = 0.5 * (1.0 + END_FORCE_MARGIN) * max_force_n;
    let reaimed = d2 * (target / predicted).powf(1.0 / exponent);
    if exponent > 0.0 && reaimed.is_finite() && reaimed > d1 {
        reaimed
    } else {
        d2
    }
}

/// Keep stepping with the last step length until the force exceeds the maximum (the fine
/// grid may be softer than the planning grid).
pub(super) fn extend_to_max_force(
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

#[cfg(test)]
mod tests {
    use super::*;

    /// Reports with the given forces.
    fn reports(forces: &[f64]) -> Vec<SolveReport> {
        forces
            .iter()
            .map(|&force_n| SolveReport {
                force_n,
                contact_fraction: 0.5,
                iterations: 9,
                convolutions: 10,
                coarse_convolutions: 0,
                gap_residual: 0.0,
                pressure_change: 0.0,
            })
            .collect()
    }

    /// 25 base steps d_k = (k/25)^1.5 with forces F(d), thinned: the kept displacements and
    /// the pressures that went with them (each pressure holds its step's displacement).
    fn thinned(force: impl Fn(f64) -> f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let mut d: Vec<f64> = (1..=25).map(|k| (k as f64 / 25.0).powf(1.5)).collect();
        let forces: Vec<f64> = d.iter().map(|&d| force(d)).collect();
        let mut r = reports(&forces);
        let mut p: Vec<Vec<f64>> = d.iter().map(|&d| vec![d]).collect();
        thin_smooth_steps(&mut d, &mut r, &mut p);
        let kept_pressures = p.iter().map(|p| p[0]).collect();
        (d, r.iter().map(|r| r.force_n).collect(), kept_pressures)
    }

    /// A requested grid 2 % softer than the plan on F = a d^1.3: the end moves to where its
    /// force is the end search's target, exactly (the ratio and the power law are exact here).
    #[test]
    fn an_end_short_of_the_maximum_force_is_reaimed_to_the_target() {
        let planned = |d: f64| 600e3 * (d / 1.45e-3).powf(1.3);
        let fine = |d: f64| 0.98 * planned(d);
        let d = [1.12e-3, 1.29e-3, 1.46e-3];
        let plan = d.map(|d| (d, planned(d)));
        let reaimed = reaimed_end_displacement(plan, [fine(d[0]), fine(d[1])], 600e3);
        assert!(reaimed > d[2]);
        let target = 0.5 * (1.0 + END_FORCE_MARGIN) * 600e3;
        assert!((fine(reaimed) / target - 1.0).abs() < 1e-12);
        // A softness that grows towards the end is extrapolated: 3 %, 2 %, then 1 %.
        let softness = [0.97, 0.98, 0.99];
        let forces = [softness[0] * planned(d[0]), softness[1] * planned(d[1])];
        let reaimed = reaimed_end_displacement(plan, forces, 600e3);
        let force = softness[2] * planned(d[2]) * (reaimed / d[2]).powf(1.3);
        assert!((force / target - 1.0).abs() < 1e-3, "{force}");
    }

    /// Predicted at or above 1.003 F_max (or not predictable), the planned end stays.
    #[test]
    fn an_end_predicted_in_the_band_is_kept() {
        let d = [1.12e-3, 1.29e-3, 1.46e-3];
        let plan = [(d[0], 420e3), (d[1], 510e3), (d[2], 610e3)];
        for forces in [[415e3, 504e3], [420e3, 510e3], [f64::NAN, 510e3]] {
            assert_eq!(reaimed_end_displacement(plan, forces, 600e3), d[2]);
        }
    }

    #[test]
    fn a_power_law_loses_every_other_step_of_its_upper_part() {
        let force = |d: f64| 2e5 * d.powf(1.4);
        let (d, f, p) = thinned(force);
        let all: Vec<f64> = (1..=25).map(|k| (k as f64 / 25.0).powf(1.5)).collect();
        let f_end = force(1.0);
        let upper: Vec<usize> = (0..25)
            .filter(|&k| force(all[k]) >= THIN_FROM_FORCE_SHARE * f_end)
            .collect();
        let kept: Vec<bool> = all.iter().map(|x| d.contains(x)).collect();
        for (k, &step_kept) in kept.iter().enumerate() {
            let upper_and_dropped = upper.contains(&k) && k != 24 && (24 - k) % 2 == 1;
            assert_eq!(step_kept, !upper_and_dropped, "step {k}");
        }
        // Steps 17–25 (1-based) carry 0.4 F_end or more: 24, 22, 20 and 18 are left out.
        assert_eq!(d.len(), 21);
        assert_eq!(p, d);
        assert_eq!(f, d.iter().map(|&d| force(d)).collect::<Vec<_>>());
    }

    #[test]
    fn a_bend_in_the_upper_part_keeps_its_steps() {
        // The stiffness doubles at d = 0.8 (between steps 21 and 22, at 0.78 and 0.83).
        let force = |d: f64| 2e5 * (d.powf(1.4) + 1.4 * (d - 0.8).max(0.0));
        let (d, _, _) = thinned(force);
        let all: Vec<f64> = (1..=25).map(|k| (k as f64 / 25.0).powf(1.5)).collect();
        let bracket = all.partition_point(|&x| x < 0.8);
        for k in [bracket - 1, bracket] {
            assert!(d.contains(&all[k]), "step {k} at {} left out", all[k]);
        }
        // Every step left out is where the curve through the kept ones predicts it.
        let (f, _): (Vec<f64>, Vec<f64>) = d.iter().map(|&x| (force(x), 0.0)).unzip();
        let curve = ForceDisplacement::new(d.clone(), f, Vec::new()).unwrap();
        for x in all.iter().filter(|x| !d.contains(x)) {
            let error = (curve.force_at(*x) / force(*x) - 1.0).abs();
            assert!(error <= THIN_ERROR, "d = {x}: {error:.1e}");
        }
    }
}
