//! The anchor of a single-precision solve: the pressure p_a a solve starts from and its
//! deflection u_a = K p_a, an f64 convolution or the extrapolation of the two previous solves'
//! deflections (which carry their own f32 rounding: within 1.5e-7 of d along the
//! paper-reference curves' chains, not growing with the chain's length). K is linear, so
//! u = u_a + K_f32 (p − p_a) is the deflection of p with the f32 rounding of the change since
//! the start (the start lies within about 6e-3 of the solution), not of u itself.

use super::ContactSolver;

/// The start (p_a, u_a) of the current solve.
pub(super) struct Anchor {
    scaled_pressure: Vec<f64>,
    deflection_m: Vec<f64>,
}

impl Anchor {
    /// An anchor for a grid of `cells` cells (set by [`ContactSolver::anchor_here`]).
    pub(super) fn new(cells: usize) -> Self {
        Anchor {
            scaled_pressure: vec![0.0; cells],
            deflection_m: vec![0.0; cells],
        }
    }
}

impl ContactSolver {
    /// Take pressure `p` and the deflection in `self.deflection`, which must be K p (see the
    /// module's note on its rounding), as the anchor.
    pub(super) fn anchor_here(&mut self, p: &[f64]) {
        self.anchor.scaled_pressure.copy_from_slice(p);
        self.anchor.deflection_m.copy_from_slice(&self.deflection);
    }

    /// u = u_a + K_f32 (p − p_a) into `self.deflection`, with `self.response` as the work
    /// array (it holds p − p_a afterwards, so a following gap pass must get no pending step).
    pub(super) fn anchored_deflection(&mut self, p: &[f64]) {
        for ((dp, &p), &pa) in self
            .response
            .iter_mut()
            .zip(p)
            .zip(&self.anchor.scaled_pressure)
        {
            *dp = p - pa;
        }
        self.operator
            .apply_single_precision(&self.response, &mut self.deflection);
        for (u, &ua) in self.deflection.iter_mut().zip(&self.anchor.deflection_m) {
            *u += ua;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::solver::tests::spots;
    use crate::contact::solver::{Extrapolation, Tolerance, WarmStart};
    use crate::contact::{CurveOptions, compute_curve};
    use crate::monitor::Monitor;
    use crate::surface::{PaperProfile, Surface, paper_profile};

    fn largest(values: impl Iterator<Item = f64>) -> f64 {
        values.fold(0.0, |m, v| m.max(v.abs()))
    }

    /// u_a + K_f32 (p − p_a) carries the f32 rounding of the change, not of u: for a change of
    /// 1e-3 of the pressure it is within 1e-9 of the largest |u| of the exact K p, where one
    /// f32 convolution of p is off by about 1e-7.
    #[test]
    fn anchored_deflection_has_the_rounding_of_the_change_only() {
        let (rows, cols) = (40, 72);
        let surface = Surface::flat(rows, cols, 0.025).unwrap();
        let mut solver = ContactSolver::new(&surface);
        let anchor = spots(rows * cols, 1);
        let p: Vec<f64> = anchor
            .iter()
            .zip(spots(rows * cols, 2))
            .map(|(a, b)| a + 1e-3 * b)
            .collect();
        solver.operator.apply(&anchor, &mut solver.deflection);
        solver.anchor_here(&anchor);
        solver.anchored_deflection(&p);
        let anchored = solver.deflection.clone();
        let mut exact = vec![0.0; rows * cols];
        solver.operator.apply(&p, &mut exact);
        let mut single = vec![0.0; rows * cols];
        solver.operator.apply_single_precision(&p, &mut single);
        let scale = largest(exact.iter().copied());
        let error = |u: &[f64]| largest(u.iter().zip(&exact).map(|(a, b)| a - b)) / scale;
        assert!(
            error(&anchored) <= 1e-9,
            "anchored: {:.2e}",
            error(&anchored)
        );
        assert!(
            error(&single) > 1e-9,
            "one f32 convolution: {:.2e}",
            error(&single)
        );
    }

    /// A single-precision solve from a cold start makes one convolution for the start (its
    /// scaled K w is the start's exact deflection) and one per search direction, none to
    /// recheck convergence (about 20 cells touch: no refresh after many truncations).
    #[test]
    fn a_single_precision_solve_convolves_once_per_search_direction() {
        let surface = paper_profile(PaperProfile::C, 1, 32, 58, 1.0 / 32.0, 0.01, 1e-3).unwrap();
        let mut solver = ContactSolver::new(&surface);
        let mut p = vec![0.0; solver.cells()];
        let tolerance = CurveOptions::default().tolerance;
        let report = solver
            .solve(2e-4, &mut p, 363e6, &tolerance, &Monitor::none())
            .unwrap();
        assert!(report.iterations > 3, "{report:?}");
        assert_eq!(report.convolutions, report.iterations + 1, "{report:?}");
        let exact = Tolerance {
            single_precision_search: false,
            ..tolerance
        };
        let mut p = vec![0.0; solver.cells()];
        let report = solver
            .solve(2e-4, &mut p, 363e6, &exact, &Monitor::none())
            .unwrap();
        assert!(report.convolutions > report.iterations + 1, "{report:?}");
    }

    /// A chain of single-precision solves on the paper-reference 10 mm grid, each started from
    /// the extrapolation of the previous two solutions' carried deflections, keeps the
    /// deflection within 3e-7 d of an f64 K p at every step (measured 1.0e-7; refreshed by one
    /// f32 convolution of p instead of from the anchor it drifts to 1.4e-6).
    #[test]
    fn a_chain_of_single_precision_solves_keeps_its_deflection_close_to_k_p() {
        let (rows, cols) = (100, 180);
        let surface = paper_profile(PaperProfile::C, 1, rows, cols, 0.01, 0.01, 1e-3).unwrap();
        let options = CurveOptions::default();
        let run = compute_curve(&surface, 363e6, &options, &Monitor::none()).unwrap();
        let d = &run.curve.displacement_m()[1..];
        let n = rows * cols;
        let mut solver = ContactSolver::new(&surface);
        let mut solutions: Vec<(Vec<f64>, Vec<f64>)> = Vec::new();
        let mut worst = 0.0f64;
        for (k, &d_m) in d.iter().enumerate() {
            let mut p = solutions.last().map_or(vec![0.0; n], |s| s.0.clone());
            let monitor = Monitor::none();
            if let [.., (p0, u0), (p1, u1)] = &solutions[..] {
                let start = Extrapolation {
                    older: (p0, u0),
                    previous: (p1, u1),
                    ratio: (d_m - d[k - 1]) / (d[k - 1] - d[k - 2]),
                };
                solver.solve_from(
                    d_m,
                    WarmStart::Extrapolated(start),
                    &mut p,
                    363e6,
                    &options.tolerance,
                    &monitor,
                )
            } else {
                solver.solve(d_m, &mut p, 363e6, &options.tolerance, &monitor)
            }
            .unwrap();
            let mut exact = vec![0.0; n];
            solver.operator.apply(&p, &mut exact);
            let drift = largest(solver.deflection().iter().zip(&exact).map(|(a, b)| a - b));
            worst = worst.max(drift / d_m);
            solutions.push((p, solver.deflection().to_vec()));
        }
        assert!(d.len() >= 20, "{} points", d.len());
        assert!(worst <= 3e-7, "drift {worst:.2e} of d");
    }
}
