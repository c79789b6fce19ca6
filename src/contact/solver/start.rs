//! The starts of a solve: a cold start from the rigid overlap, and the warm starts
//! (`WarmStart`): a pressure shape scaled to its energy minimum, an earlier solution rescaled
//! the same way, and the linear extrapolation of two earlier solutions whose exact deflections
//! are known.

use super::{
    ContactSolver, Extrapolation, MAX_DIRECT_CORRECTIONS, SolveReport, Tolerance, WarmStart,
};
use crate::error::Result;
use crate::monitor::Monitor;

impl ContactSolver {
    /// Solve at `d_m` from `start` (`WarmStart`); `scaled_pressure` holds the shape of a
    /// `WarmStart::Shape` on entry and receives the solution.
    pub fn solve_from(
        &mut self,
        d_m: f64,
        start: WarmStart<'_>,
        scaled_pressure: &mut [f64],
        contact_modulus_pa: f64,
        tolerance: &Tolerance,
        monitor: &Monitor,
    ) -> Result<SolveReport> {
        let n = self.cells();
        assert_eq!(scaled_pressure.len(), n);
        let p = scaled_pressure;
        let shape_is_empty = || p.iter().all(|&v| v <= 0.0);
        if d_m <= 0.0 || (matches!(start, WarmStart::Shape) && shape_is_empty()) {
            // `solve` zeroes the pressure at d ≤ 0 and starts cold from an empty shape.
            return self.solve(d_m, p, contact_modulus_pa, tolerance, monitor);
        }
        let convolutions = match start {
            WarmStart::Shape => {
                p.iter_mut().for_each(|v| *v = v.max(0.0));
                self.scaled_start(d_m, p)
            }
            WarmStart::Rescaled(p1, u1) => {
                assert!(p1.len() == n && u1.len() == n);
                self.rescaled_start(d_m, (p1, u1), p);
                0
            }
            WarmStart::Extrapolated(extrapolation) => {
                assert!(
                    [extrapolation.older, extrapolation.previous]
                        .iter()
                        .all(|(p, u)| p.len() == n && u.len() == n)
                );
                self.extrapolated_start(&extrapolation, p)
            }
        };
        self.iterate(d_m, p, convolutions, contact_modulus_pa, tolerance, monitor)
    }

    /// p = s p₁ and its deflection s u₁ from one earlier solution (p₁ ≥ 0, u₁ = K p₁) at
    /// another displacement, with s the `energy_scale` at `d_m`: the minimum of
    /// ½ s² p₁ᵀK p₁ + s p₁ᵀ(g0 − d) (0 where no positive scale lowers it, a start from zero
    /// pressure).
    fn rescaled_start(&mut self, d_m: f64, previous: (&[f64], &[f64]), p: &mut [f64]) {
        let (p1, u1) = previous;
        let s = self.energy_scale(d_m, p1, u1);
        for (((p, u), &p1), &u1) in p.iter_mut().zip(&mut self.deflection).zip(p1).zip(u1) {
            *p = s * p1;
            *u = s * u1;
        }
    }

    /// s = −pᵀ(g0 − d) / pᵀu, the scale minimising the energy along p ≥ 0 with u = K p; 0 where
    /// no positive scale lowers the energy (p lies where the gap is open) or p is 0.
    fn energy_scale(&self, d_m: f64, p: &[f64], u: &[f64]) -> f64 {
        let (mut pkp, mut pg) = (0.0, 0.0);
        for ((&p, &u), &g0) in p.iter().zip(u).zip(&self.gap0_m) {
            pkp += p * u;
            pg += p * (g0 - d_m);
        }
        let s = -pg / pkp;
        if s.is_finite() { s.max(0.0) } else { 0.0 }
    }

    /// p = max(0, p₁ + r (p₁ − p₀)) into `p` and its exact deflection into `self.deflection`:
    /// K is linear, so that is u₁ + r (u₁ − u₀) without a convolution, corrected by the
    /// influence columns of the cells where the extrapolation is clipped at p = 0 (by one
    /// convolution if there are many). Returns the convolutions used.
    fn extrapolated_start(&mut self, start: &Extrapolation, p: &mut [f64]) -> usize {
        let r = start.ratio;
        let ((p0, u0), (p1, u1)) = (start.older, start.previous);
        self.truncated.clear();
        for (k, ((out, &a), &b)) in p.iter_mut().zip(p0).zip(p1).enumerate() {
            let extrapolated = b + r * (b - a);
            if extrapolated < 0.0 {
                self.truncated.push((k, -extrapolated));
            }
            *out = extrapolated.max(0.0);
        }
        for ((u, &a), &b) in self.deflection.iter_mut().zip(u0).zip(u1) {
            *u = b + r * (b - a);
        }
        // A sum of exact deflections and influence columns: as exact as a convolution.
        if self.truncated.len() > MAX_DIRECT_CORRECTIONS {
            self.operator.apply(p, &mut self.deflection);
            1
        } else {
            self.add_truncation_corrections();
            0
        }
    }

    /// Start from the rigid overlap w = max(0, d − g0) scaled to its energy minimum
    /// (`scaled_start`, where s = (w·w)/(w·Kw)). Returns the convolutions used.
    pub(super) fn cold_start(&mut self, d_m: f64, scaled_pressure: &mut [f64]) -> usize {
        for (p, g0) in scaled_pressure.iter_mut().zip(&self.gap0_m) {
            *p = (d_m - g0).max(0.0);
        }
        self.scaled_start(d_m, scaled_pressure)
    }

    /// The shape w ≥ 0 in `scaled_pressure` scaled by the `energy_scale` s of w and K w, so that
    /// it minimises the energy along w; `self.deflection` receives its deflection s K w.
    /// Returns the convolutions used.
    fn scaled_start(&mut self, d_m: f64, scaled_pressure: &mut [f64]) -> usize {
        self.operator.apply(scaled_pressure, &mut self.deflection);
        let s = self.energy_scale(d_m, scaled_pressure, &self.deflection);
        scaled_pressure.iter_mut().for_each(|p| *p *= s);
        self.deflection.iter_mut().for_each(|u| *u *= s);
        1
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::solver::tests::spots;
    use crate::surface::Surface;

    /// The extrapolated start's deflection is K of the clipped extrapolated pressure, with a
    /// few clipped cells (influence-column corrections) and with many (one convolution).
    #[test]
    fn extrapolated_deflection_is_the_deflection_of_the_clipped_start() {
        let (rows, cols) = (20, 27);
        let surface = Surface::flat(rows, cols, 0.01).unwrap();
        let mut solver = ContactSolver::new(&surface);
        let deflection = |solver: &mut ContactSolver, p: &[f64]| solver.gap_after(0.0, p);
        let older = spots(rows * cols, 1);
        // Four cells leave contact: the extrapolation goes negative there only.
        let mut previous = older.clone();
        for k in (0..rows * cols)
            .filter(|&k| older[k] > 0.0)
            .step_by(20)
            .take(4)
        {
            previous[k] = 0.0;
        }
        for (name, previous, clipped, convolutions_used) in [
            ("few", previous, 4..5, 0),
            (
                "many",
                spots(rows * cols, 2),
                MAX_DIRECT_CORRECTIONS + 1..usize::MAX,
                1,
            ),
        ] {
            let (u0, u1) = (
                deflection(&mut solver, &older),
                deflection(&mut solver, &previous),
            );
            let start = Extrapolation {
                older: (&older, &u0),
                previous: (&previous, &u1),
                ratio: 1.5,
            };
            let mut p = vec![0.0; rows * cols];
            let convolutions = solver.extrapolated_start(&start, &mut p);
            let truncated = solver.truncated.len();
            assert!(clipped.contains(&truncated), "{name}: {truncated} clipped");
            assert_eq!(convolutions, convolutions_used, "{name}");
            let expected: Vec<f64> = older
                .iter()
                .zip(&previous)
                .map(|(a, b)| (b + 1.5 * (b - a)).max(0.0))
                .collect();
            assert_eq!(p, expected, "{name}");
            let exact = deflection(&mut solver, &expected);
            let scale = exact.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            for (a, b) in solver.deflection().iter().zip(&exact) {
                assert!((a - b).abs() <= 1e-12 * scale, "{name}: {a} vs {b}");
            }
        }
    }

    /// A solve at `d_m` from `previous` (a solution and its deflection) rescaled
    /// (`WarmStart::Rescaled`), E* = 1e8 Pa: its report and pressure.
    fn rescaled_solve(
        solver: &mut ContactSolver,
        d_m: f64,
        (p1, u1): (&[f64], &[f64]),
        tolerance: &Tolerance,
    ) -> (SolveReport, Vec<f64>) {
        let mut p = vec![0.0; p1.len()];
        let report = solver
            .solve_from(
                d_m,
                WarmStart::Rescaled(p1, u1),
                &mut p,
                1e8,
                tolerance,
                &Monitor::none(),
            )
            .unwrap();
        (report, p)
    }

    /// On a flat surface the plate touches every cell and p grows in proportion to d, so the
    /// solution at d₁ rescaled to its energy minimum at d₂ is already the solution there. The
    /// solve then costs what any exact start costs on the all-f64 path (one update finds the
    /// change negligible, one convolution rechecks the gap), where the unscaled start needs
    /// several more.
    #[test]
    fn a_rescaled_start_on_a_flat_plate_is_the_solution() {
        let surface = Surface::flat(24, 30, 0.01).unwrap();
        let mut solver = ContactSolver::new(&surface);
        let tolerance = Tolerance::default();
        let (d1_m, d2_m) = (1e-4, 3e-4);
        let mut p1 = vec![0.0; surface.rows() * surface.cols()];
        let first = solver
            .solve(d1_m, &mut p1, 1e8, &tolerance, &Monitor::none())
            .unwrap();
        let u1 = solver.deflection().to_vec();
        let (rescaled, _) = rescaled_solve(&mut solver, d2_m, (&p1, &u1), &tolerance);
        assert_eq!((rescaled.iterations, rescaled.convolutions), (2, 2));
        let expected_n = first.force_n * d2_m / d1_m;
        assert!(
            (rescaled.force_n / expected_n - 1.0).abs() < 1e-9,
            "{} against {expected_n}",
            rescaled.force_n
        );
        let mut unscaled = p1.clone();
        let plain = solver
            .solve(d2_m, &mut unscaled, 1e8, &tolerance, &Monitor::none())
            .unwrap();
        assert!(plain.iterations > rescaled.iterations + 2, "{plain:?}");
    }

    /// A solution whose pressure lies only where the gap at the new displacement is open has
    /// no positive scale that lowers the energy: the rescaled start is zero pressure, and the
    /// solve finds the contact where the surface is high (here a raised stripe that the
    /// earlier solution, at a depth reaching the low part, also pressed).
    #[test]
    fn a_rescaled_start_with_nothing_to_scale_starts_from_zero() {
        let (rows, cols) = (20, 24);
        // Columns 0..8 stand 1 mm higher than the rest.
        let heights_m = (0..rows * cols)
            .map(|k| if k % cols < 8 { 1e-3 } else { 0.0 })
            .collect();
        let surface = Surface::new(rows, cols, 0.01, heights_m).unwrap();
        let mut solver = ContactSolver::new(&surface);
        let tolerance = Tolerance::default();
        let mut p1 = vec![0.0; rows * cols];
        solver
            .solve(2e-3, &mut p1, 1e8, &tolerance, &Monitor::none())
            .unwrap();
        // Keep only the low part's pressure: at d = 0.5 mm that part is 0.5 mm clear.
        let mut low_only = p1.clone();
        low_only
            .iter_mut()
            .enumerate()
            .filter(|(k, _)| k % cols < 8)
            .for_each(|(_, p)| *p = 0.0);
        let mut u = vec![0.0; rows * cols];
        solver.operator.apply(&low_only, &mut u);
        assert_eq!(solver.energy_scale(5e-4, &low_only, &u), 0.0);
        let (rescaled, p) = rescaled_solve(&mut solver, 5e-4, (&low_only, &u), &tolerance);
        let mut cold = vec![0.0; rows * cols];
        let reference = solver
            .solve(5e-4, &mut cold, 1e8, &tolerance, &Monitor::none())
            .unwrap();
        assert!(p.iter().enumerate().all(|(k, &v)| k % cols < 8 || v == 0.0));
        assert!((rescaled.force_n / reference.force_n - 1.0).abs() < 1e-6);
    }

    /// Little-endian f64 values stored under tests/data.
    fn stored(name: &str) -> Vec<f64> {
        let path = format!("{}/tests/data/{name}", env!("CARGO_MANIFEST_DIR"));
        let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
        bytes
            .chunks_exact(8)
            .map(|b| f64::from_le_bytes(b.try_into().expect("8 bytes")))
            .collect()
    }

    /// A plan on the soft-wet-clay preset at 25 mm once stalled at d = 1.428e-4 m (5000
    /// iterations, the gap residual at 1.1–7e-6 of d): the previous solve on the same solver
    /// had ended with directions left on cells outside its last free set, and K t kept moving
    /// the deflection where the pressure did not. The stored direction is what that solve left
    /// behind, the stored pressure the solve's start (a neighbour's pressure).
    #[test]
    fn a_solve_after_another_on_the_same_solver_converges() {
        let mut scenario = crate::presets::load("soft-wet-clay").unwrap();
        scenario.surface.grid_spacing_m = 0.025;
        let surface = crate::pipeline::build_surface(&scenario.surface).unwrap();
        let contact_modulus_pa = crate::pipeline::scenario_contact_modulus_pa(&scenario).unwrap();
        let mut solver = ContactSolver::new(&surface);
        solver.direction = stored("stall-direction-left-behind.f64le");
        let mut p = stored("stall-start.f64le");
        let tolerance = crate::contact::CurveOptions::default().tolerance;
        let report = solver
            .solve(
                0.00014282921221546024,
                &mut p,
                contact_modulus_pa,
                &tolerance,
                &Monitor::none(),
            )
            .unwrap();
        assert!(report.iterations < 100, "{report:?}");
    }
}
