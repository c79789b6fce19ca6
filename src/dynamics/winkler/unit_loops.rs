//! The Winkler model's per-unit loops, the hot path of every Winkler run
//! (docs/model.md#winkler-multispring): the unit forces and rates, the contact state and the
//! force into the deeper ground.
//!
//! Each loop takes the units [`SUM_LANES`] at a time over slices of equal length, so the
//! compiler drops the bounds checks and vectorises it, and each lane keeps its own partial sum
//! (one running sum would chain every addition on the last). The sums differ from a single
//! sequential pass by rounding only; they are the same at any vector width, the lanes being
//! fixed here (docs/dynamics.md, "Performance").

use super::Winkler;
use crate::dynamics::run::Contact;

/// Units taken side by side (two SSE2 or one AVX vector of f64).
const SUM_LANES: usize = 4;

/// The lanes' partial sums added in lane order.
fn lane_total(partial: [f64; SUM_LANES]) -> f64 {
    partial.iter().sum()
}

impl Winkler {
    /// The unit forces at plate displacement `x` with ground states `y`, `w`; their rates go
    /// into `dy`, `dw`; returns Σ f_i.
    ///
    /// The hot loop of every Winkler run, written so the compiler vectorises it: slices of
    /// equal length (no bounds checks) taken [`SUM_LANES`] units at a time, each lane with its
    /// own partial sum of f_i (one sequential sum would chain every addition on the last). The
    /// total differs from a sequential sum by rounding only.
    pub(super) fn unit_forces(
        &self,
        x: f64,
        y: &[f64],
        w: &[f64],
        dy: &mut [f64],
        dw: &mut [f64],
    ) -> f64 {
        let n = self.unit_count();
        let (y, w, dy, dw) = (&y[..n], &w[..n], &mut dy[..n], &mut dw[..n]);
        let (gap, k_c) = (&self.gap_m[..n], &self.k_contact_n_per_m[..n]);
        let (k_g, c_g) = (&self.k_ground_n_per_m[..n], &self.c_ground_ns_per_m[..n]);
        let inverse_mass = &self.inverse_mass_per_kg[..n];
        dy.copy_from_slice(w);
        let whole = n - n % SUM_LANES;
        let mut partial = [0.0; SUM_LANES];
        for (start, dw) in (0..whole)
            .step_by(SUM_LANES)
            .zip(dw.chunks_exact_mut(SUM_LANES))
        {
            // Slices of known length SUM_LANES: the lanes below index them unchecked.
            let r = start..start + SUM_LANES;
            let (y, w, gap, k_c) = (
                &y[r.clone()],
                &w[r.clone()],
                &gap[r.clone()],
                &k_c[r.clone()],
            );
            let (k_g, c_g, inverse_mass) = (&k_g[r.clone()], &c_g[r.clone()], &inverse_mass[r]);
            for lane in 0..SUM_LANES {
                let f = k_c[lane] * (x - y[lane] - gap[lane]).max(0.0);
                dw[lane] = (f - k_g[lane] * y[lane] - c_g[lane] * w[lane]) * inverse_mass[lane];
                partial[lane] += f;
            }
        }
        let mut rest = 0.0;
        for i in whole..n {
            let f = k_c[i] * (x - y[i] - gap[i]).max(0.0);
            dw[i] = (f - k_g[i] * y[i] - c_g[i] * w[i]) * inverse_mass[i];
            rest += f;
        }
        lane_total(partial) + rest
    }

    /// Σ (k_g y_i + c_g ẏ_i), the force into the deeper ground, in N ([`SUM_LANES`] units side
    /// by side, as in [`Winkler::unit_forces`]).
    pub(super) fn ground_force(&self, y: &[f64], w: &[f64]) -> f64 {
        let n = self.unit_count();
        let (y, w) = (&y[..n], &w[..n]);
        let (k_g, c_g) = (&self.k_ground_n_per_m[..n], &self.c_ground_ns_per_m[..n]);
        let whole = n - n % SUM_LANES;
        let mut partial = [0.0; SUM_LANES];
        for start in (0..whole).step_by(SUM_LANES) {
            let r = start..start + SUM_LANES;
            let (y, w, k_g, c_g) = (&y[r.clone()], &w[r.clone()], &k_g[r.clone()], &c_g[r]);
            for lane in 0..SUM_LANES {
                partial[lane] += k_g[lane] * y[lane] + c_g[lane] * w[lane];
            }
        }
        let rest: f64 = (whole..n).map(|i| k_g[i] * y[i] + c_g[i] * w[i]).sum();
        lane_total(partial) + rest
    }

    /// Total contact force and the separation of the nearest unit at plate displacement `x`
    /// with ground displacements `y`: Σ k_c max(0, o_i) and min(−o_i), o_i = x − y_i − g_i.
    /// [`SUM_LANES`] units side by side, as in [`Winkler::unit_forces`].
    pub(super) fn contact_at(&self, x: f64, y: &[f64]) -> Contact {
        let n = self.unit_count();
        let (y, gap, k_c) = (&y[..n], &self.gap_m[..n], &self.k_contact_n_per_m[..n]);
        let whole = n - n % SUM_LANES;
        let mut force_n = [0.0; SUM_LANES];
        let mut separation_m = [f64::INFINITY; SUM_LANES];
        for start in (0..whole).step_by(SUM_LANES) {
            let r = start..start + SUM_LANES;
            let (y, gap, k_c) = (&y[r.clone()], &gap[r.clone()], &k_c[r]);
            for lane in 0..SUM_LANES {
                let overlap = x - y[lane] - gap[lane];
                force_n[lane] += k_c[lane] * overlap.max(0.0);
                separation_m[lane] = separation_m[lane].min(-overlap);
            }
        }
        let (mut rest_n, mut rest_m) = (0.0, f64::INFINITY);
        for i in whole..n {
            let overlap = x - y[i] - gap[i];
            rest_n += k_c[i] * overlap.max(0.0);
            rest_m = rest_m.min(-overlap);
        }
        Contact {
            force_n: lane_total(force_n) + rest_n,
            separation_m: separation_m.into_iter().fold(rest_m, f64::min),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::winkler::Unit;
    use proptest::prelude::*;

    /// The model equations summed one unit after the other (the loops' reference).
    fn sequential(model: &Winkler, x: f64, y: &[f64], w: &[f64]) -> (f64, Vec<f64>, f64, f64) {
        let units = model.units();
        let mut dw = Vec::new();
        let (mut total, mut ground, mut separation) = (0.0, 0.0, f64::INFINITY);
        for (i, u) in units.iter().enumerate() {
            let overlap = x - y[i] - u.gap_m;
            let f = u.k_contact_n_per_m * overlap.max(0.0);
            total += f;
            dw.push((f - u.k_ground_n_per_m * y[i] - u.c_ground_ns_per_m * w[i]) / u.mass_kg);
            ground += u.k_ground_n_per_m * y[i] + u.c_ground_ns_per_m * w[i];
            separation = separation.min(-overlap);
        }
        (total, dw, ground, separation)
    }

    proptest! {
        /// Any unit count (whole lanes and a remainder): the lane sums equal the sequential
        /// ones and the rates to rounding, the separation exactly.
        #[test]
        fn lane_loops_match_the_sequential_sums(
            n in 1usize..14,
            x in -2e-3..4e-3f64,
            seed in prop::collection::vec((0.0..3e-3f64, -1e-3..1e-3f64, -0.5..0.5f64), 14),
        ) {
            let units: Vec<Unit> = (0..n)
                .map(|i| Unit {
                    gap_m: seed[i].0,
                    k_contact_n_per_m: 4e7 * (1.0 + i as f64 / 7.0),
                    k_ground_n_per_m: 1.4e7,
                    c_ground_ns_per_m: 9e3,
                    mass_kg: 44.0,
                })
                .collect();
            let model = Winkler::new(2200.0, 320e3, &units).unwrap();
            let y: Vec<f64> = seed[..n].iter().map(|s| s.1).collect();
            let w: Vec<f64> = seed[..n].iter().map(|s| s.2).collect();
            let (mut dy, mut dw) = (vec![0.0; n], vec![0.0; n]);
            let total = model.unit_forces(x, &y, &w, &mut dy, &mut dw);
            let (total_ref, dw_ref, ground_ref, separation_ref) = sequential(&model, x, &y, &w);
            let close = |a: f64, b: f64, scale: f64| (a - b).abs() <= 1e-13 * scale;
            let force_scale: f64 = units.iter().map(|u| u.k_contact_n_per_m * 1e-2).sum();
            prop_assert!(close(total, total_ref, force_scale), "{total} vs {total_ref}");
            prop_assert_eq!(&dy, &w);
            for (a, b) in dw.iter().zip(&dw_ref) {
                prop_assert!(close(*a, *b, b.abs().max(1.0)), "{a} vs {b}");
            }
            prop_assert!(close(model.ground_force(&y, &w), ground_ref, force_scale));
            let contact = model.contact_at(x, &y);
            prop_assert!(close(contact.force_n, total_ref, force_scale));
            prop_assert_eq!(contact.separation_m, separation_ref);
        }
    }
}
