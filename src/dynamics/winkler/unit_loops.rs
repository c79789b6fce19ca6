//! The Winkler model's per-unit loops, the hot path of every Winkler run
//! (docs/model.md#winkler-multispring): the unit forces and rates, the contact state and the
//! force into the deeper ground.
//!
//! Each loop takes the units [`SUM_LANES`] at a time over slices of equal length, so the
//! compiler drops the bounds checks and vectorises it, and each lane keeps its own partial sum
//! (one running sum would chain every addition on the last). The sums differ from a single
//! sequential pass by rounding only; they are the same at any vector width, the lanes being
//! fixed here, so the loops are compiled a second time for AVX2 (the four lanes in one vector)
//! and chosen at run time with the same results (docs/dynamics.md, "Performance", round 2).

use super::Winkler;
use crate::dynamics::run::Contact;

/// Units taken side by side (two SSE2 or one AVX vector of f64).
const SUM_LANES: usize = 4;

/// The lanes' partial sums added in lane order.
fn lane_total(partial: [f64; SUM_LANES]) -> f64 {
    partial.iter().sum()
}

/// The first `whole` values in chunks of [`SUM_LANES`].
fn lane_chunks(values: &[f64], whole: usize) -> std::slice::ChunksExact<'_, f64> {
    values[..whole].chunks_exact(SUM_LANES)
}

/// The units from `whole` to `n` (fewer than [`SUM_LANES`]).
fn tail_units(values: &[f64], whole: usize, n: usize) -> &[f64] {
    &values[whole..n]
}

/// The unit states a pass reads: the ground displacements y and velocities w, or, in an RK4
/// stage, y + a k_y and w + a k_w formed unit by unit (`a`, `k_y`, `k_w` are read only then).
#[derive(Clone, Copy)]
struct UnitStates<'a> {
    y: &'a [f64],
    w: &'a [f64],
    a: f64,
    k_y: &'a [f64],
    k_w: &'a [f64],
}

impl<'a> UnitStates<'a> {
    /// The states y, w themselves.
    fn at(y: &'a [f64], w: &'a [f64]) -> Self {
        UnitStates {
            y,
            w,
            a: 0.0,
            k_y: y,
            k_w: w,
        }
    }
}

/// What a pass adds up: the force of each lane's units and the smallest separation.
struct LaneSums {
    force_n: [f64; SUM_LANES],
    separation_m: [f64; SUM_LANES],
}

impl LaneSums {
    fn new() -> Self {
        LaneSums {
            force_n: [0.0; SUM_LANES],
            separation_m: [f64::INFINITY; SUM_LANES],
        }
    }
}

impl LaneSums {
    /// Add a unit's force (and with `SEPARATION` its separation −overlap) to `lane`.
    #[inline(always)]
    fn add<const SEPARATION: bool>(&mut self, lane: usize, force_n: f64, overlap_m: f64) {
        self.force_n[lane] += force_n;
        if SEPARATION {
            self.separation_m[lane] = self.separation_m[lane].min(-overlap_m);
        }
    }
}

/// One unit's gap (m), contact and ground springs (N/m), ground damper (N s/m) and 1 / mass
/// (1/kg).
struct UnitParameters {
    gap_m: f64,
    k_contact: f64,
    k_ground: f64,
    c_ground: f64,
    inverse_mass: f64,
}

impl UnitParameters {
    /// The unit at plate displacement `x` with states `[y, w, k_y, k_w]` (with `STAGE` its
    /// stage state is y + a k_y, w + a k_w): writes ẏ and ẇ, returns its force f and overlap o.
    #[inline(always)]
    fn rates<const STAGE: bool>(
        &self,
        x: f64,
        a: f64,
        [y, w, k_y, k_w]: [f64; 4],
        dy: &mut f64,
        dw: &mut f64,
    ) -> (f64, f64) {
        let (y, w) = if STAGE {
            (y + a * k_y, w + a * k_w)
        } else {
            (y, w)
        };
        let overlap = x - y - self.gap_m;
        let f = self.k_contact * overlap.max(0.0);
        *dy = w;
        *dw = (f - self.k_ground * y - self.c_ground * w) * self.inverse_mass;
        (f, overlap)
    }
}

impl Winkler {
    /// The unit forces at plate displacement `x` with ground states `y`, `w`; their rates go
    /// into `dy`, `dw`; returns Σ f_i.
    pub(super) fn unit_forces(
        &self,
        x: f64,
        y: &[f64],
        w: &[f64],
        dy: &mut [f64],
        dw: &mut [f64],
    ) -> f64 {
        self.unit_pass::<false, false>(x, UnitStates::at(y, w), dy, dw)
            .force_n
    }

    /// [`Winkler::unit_forces`] with the contact state of the same overlaps: Σ f_i and the
    /// nearest unit's separation min(−o_i), as [`Winkler::contact_at`] gives them.
    pub(super) fn unit_forces_and_contact(
        &self,
        x: f64,
        y: &[f64],
        w: &[f64],
        dy: &mut [f64],
        dw: &mut [f64],
    ) -> Contact {
        self.unit_pass::<false, true>(x, UnitStates::at(y, w), dy, dw)
    }

    /// The model's rates at the RK4 stage state y + a k (`ContactModel::stage_rate`), the
    /// units' stage states formed inside the unit loop.
    pub(super) fn stage_rates(
        &self,
        drive_force_n: f64,
        state: &[f64],
        a: f64,
        k: &[f64],
        rate: &mut [f64],
    ) {
        let n = self.unit_count();
        let (y, w) = state[2..].split_at(n);
        let (k_y, k_w) = k[2..].split_at(n);
        let (dy, dw) = rate[2..].split_at_mut(n);
        let states = UnitStates { y, w, a, k_y, k_w };
        let total = self.stage_unit_forces(state[0] + a * k[0], states, dy, dw);
        rate[0] = state[1] + a * k[1];
        rate[1] = (self.static_force_n + drive_force_n - total) / self.plate_mass_kg;
    }

    /// [`Winkler::unit_forces`] at an RK4 stage state: plate displacement `x`, the units'
    /// states y + a k_y, w + a k_w formed inside the loop (one pass instead of two).
    fn stage_unit_forces(&self, x: f64, states: UnitStates, dy: &mut [f64], dw: &mut [f64]) -> f64 {
        self.unit_pass::<true, false>(x, states, dy, dw).force_n
    }

    /// The hot loop of every Winkler run: the unit forces f_i = k_c max(0, o_i),
    /// o_i = x − y_i − g_i, their rates ẏ_i = w_i and ẇ_i = (f_i − k_g y_i − c_g w_i) / m_i, Σ f_i
    /// and (with `SEPARATION`) min(−o_i); with `STAGE` the unit states are those of an RK4
    /// stage.
    ///
    /// Written so the compiler vectorises it: every slice cut into chunks of [`SUM_LANES`]
    /// units (no bounds checks), each lane with its own partial sum of f_i (one sequential sum
    /// would chain every addition on the last), the last `n mod SUM_LANES` units summed after.
    /// The total differs from a sequential sum by rounding only, and is the same at any vector
    /// width.
    fn unit_pass<const STAGE: bool, const SEPARATION: bool>(
        &self,
        x: f64,
        states: UnitStates,
        dy: &mut [f64],
        dw: &mut [f64],
    ) -> Contact {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the processor has AVX2, checked just above.
            return unsafe { self.unit_pass_avx2::<STAGE, SEPARATION>(x, states, dy, dw) };
        }
        self.unit_pass_lanes::<STAGE, SEPARATION>(x, states, dy, dw)
    }

    /// [`Winkler::unit_pass`] compiled for AVX2: the four lanes in one vector (the same
    /// operations in the same order, so the same sums).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn unit_pass_avx2<const STAGE: bool, const SEPARATION: bool>(
        &self,
        x: f64,
        states: UnitStates,
        dy: &mut [f64],
        dw: &mut [f64],
    ) -> Contact {
        self.unit_pass_lanes::<STAGE, SEPARATION>(x, states, dy, dw)
    }

    /// The body of [`Winkler::unit_pass`].
    #[inline(always)]
    fn unit_pass_lanes<const STAGE: bool, const SEPARATION: bool>(
        &self,
        x: f64,
        states: UnitStates,
        dy: &mut [f64],
        dw: &mut [f64],
    ) -> Contact {
        let n = self.unit_count();
        let whole = n - n % SUM_LANES;
        let lanes = |values| lane_chunks(values, whole);
        let parameters = lanes(&self.gap_m)
            .zip(lanes(&self.k_contact_n_per_m))
            .zip(lanes(&self.k_ground_n_per_m))
            .zip(lanes(&self.c_ground_ns_per_m))
            .zip(lanes(&self.inverse_mass_per_kg));
        let unit_states = lanes(states.y)
            .zip(lanes(states.w))
            .zip(lanes(states.k_y))
            .zip(lanes(states.k_w));
        let rates = dy[..whole]
            .chunks_exact_mut(SUM_LANES)
            .zip(dw[..whole].chunks_exact_mut(SUM_LANES));
        let mut sums = LaneSums::new();
        for ((((((gap, k_c), k_g), c_g), inverse_mass), (((y, w), k_y), k_w)), (dy, dw)) in
            parameters.zip(unit_states).zip(rates)
        {
            for lane in 0..SUM_LANES {
                let unit = UnitParameters {
                    gap_m: gap[lane],
                    k_contact: k_c[lane],
                    k_ground: k_g[lane],
                    c_ground: c_g[lane],
                    inverse_mass: inverse_mass[lane],
                };
                let at = [y[lane], w[lane], k_y[lane], k_w[lane]];
                let (f, overlap) =
                    unit.rates::<STAGE>(x, states.a, at, &mut dy[lane], &mut dw[lane]);
                sums.add::<SEPARATION>(lane, f, overlap);
            }
        }
        let tail = |values| tail_units(values, whole, n);
        let parameters = tail(&self.gap_m)
            .iter()
            .zip(tail(&self.k_contact_n_per_m))
            .zip(tail(&self.k_ground_n_per_m))
            .zip(tail(&self.c_ground_ns_per_m))
            .zip(tail(&self.inverse_mass_per_kg));
        let unit_states = tail(states.y)
            .iter()
            .zip(tail(states.w))
            .zip(tail(states.k_y))
            .zip(tail(states.k_w));
        let rates = dy[whole..n].iter_mut().zip(&mut dw[whole..n]);
        let mut rest = LaneSums::new();
        for (
            lane,
            ((((((&gap_m, &k_contact), &k_ground), &c_ground), &inverse_mass), at), (dy, dw)),
        ) in parameters.zip(unit_states).zip(rates).enumerate()
        {
            let (((&y, &w), &k_y), &k_w) = at;
            let unit = UnitParameters {
                gap_m,
                k_contact,
                k_ground,
                c_ground,
                inverse_mass,
            };
            let (f, overlap) = unit.rates::<STAGE>(x, states.a, [y, w, k_y, k_w], dy, dw);
            rest.add::<SEPARATION>(lane, f, overlap);
        }
        Contact {
            force_n: lane_total(sums.force_n) + lane_total(rest.force_n),
            separation_m: sums
                .separation_m
                .into_iter()
                .chain(rest.separation_m)
                .fold(f64::INFINITY, f64::min),
        }
    }

    /// Σ (k_g y_i + c_g ẏ_i), the force into the deeper ground, in N ([`SUM_LANES`] units side
    /// by side, as in [`Winkler::unit_forces`], with AVX2 where the processor has it).
    pub(super) fn ground_force(&self, y: &[f64], w: &[f64]) -> f64 {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the processor has AVX2, checked just above.
            return unsafe { self.ground_force_avx2(y, w) };
        }
        self.ground_force_lanes(y, w)
    }

    /// [`Winkler::ground_force`] compiled for AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn ground_force_avx2(&self, y: &[f64], w: &[f64]) -> f64 {
        self.ground_force_lanes(y, w)
    }

    /// The body of [`Winkler::ground_force`].
    #[inline(always)]
    fn ground_force_lanes(&self, y: &[f64], w: &[f64]) -> f64 {
        let n = self.unit_count();
        let whole = n - n % SUM_LANES;
        let lanes = |values| lane_chunks(values, whole);
        let mut partial = [0.0; SUM_LANES];
        let units = lanes(y)
            .zip(lanes(w))
            .zip(lanes(&self.k_ground_n_per_m))
            .zip(lanes(&self.c_ground_ns_per_m));
        for (((y, w), k_g), c_g) in units {
            for lane in 0..SUM_LANES {
                partial[lane] += k_g[lane] * y[lane] + c_g[lane] * w[lane];
            }
        }
        let tail = |values| tail_units(values, whole, n);
        let rest: f64 = tail(y)
            .iter()
            .zip(tail(w))
            .zip(tail(&self.k_ground_n_per_m))
            .zip(tail(&self.c_ground_ns_per_m))
            .map(|(((y, w), k_g), c_g)| k_g * y + c_g * w)
            .sum();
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

    /// Units with the given gaps and growing contact stiffness, on the paper's plate.
    fn test_model(gaps_m: impl Iterator<Item = f64>) -> (Vec<Unit>, Winkler) {
        let units: Vec<Unit> = gaps_m
            .enumerate()
            .map(|(i, gap_m)| Unit {
                gap_m,
                k_contact_n_per_m: 4e7 * (1.0 + i as f64 / 7.0),
                k_ground_n_per_m: 1.4e7,
                c_ground_ns_per_m: 9e3,
                mass_kg: 44.0,
            })
            .collect();
        let model = Winkler::new(2200.0, 320e3, &units).unwrap();
        (units, model)
    }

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
            let (units, model) = test_model(seed[..n].iter().map(|s| s.0));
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

        /// The fused passes give the bits of the separate ones: the rates with the contact
        /// state are those of `unit_forces` and `contact_at`; a stage pass is `unit_forces` at
        /// y + a k_y, w + a k_w formed beforehand; the vector path is the portable one.
        #[test]
        fn fused_passes_repeat_the_separate_ones_bit_for_bit(
            n in 1usize..14,
            x in -2e-3..4e-3f64,
            a in 0.0..1e-3f64,
            seed in prop::collection::vec(
                (0.0..3e-3f64, -1e-3..1e-3f64, -0.5..0.5f64, -1.0..1.0f64, -1e3..1e3f64),
                14,
            ),
        ) {
            let (_, model) = test_model(seed[..n].iter().map(|s| s.0));
            let column = |f: fn(&(f64, f64, f64, f64, f64)) -> f64| -> Vec<f64> {
                seed[..n].iter().map(f).collect()
            };
            let (y, w, k_y, k_w) = (column(|s| s.1), column(|s| s.2), column(|s| s.3), column(|s| s.4));
            let rates = |pass: &dyn Fn(&mut [f64], &mut [f64]) -> f64| {
                let (mut dy, mut dw) = (vec![0.0; n], vec![0.0; n]);
                let total = pass(&mut dy, &mut dw);
                (total.to_bits(), dy, dw)
            };
            let separate = rates(&|dy, dw| model.unit_forces(x, &y, &w, dy, dw));
            let (mut dy, mut dw) = (vec![0.0; n], vec![0.0; n]);
            let with_rates = model.unit_forces_and_contact(x, &y, &w, &mut dy, &mut dw);
            let alone = model.contact_at(x, &y);
            prop_assert_eq!(&separate, &(with_rates.force_n.to_bits(), dy, dw));
            prop_assert_eq!(with_rates.force_n.to_bits(), alone.force_n.to_bits());
            prop_assert_eq!(with_rates.separation_m.to_bits(), alone.separation_m.to_bits());

            let y_stage: Vec<f64> = y.iter().zip(&k_y).map(|(y, k)| y + a * k).collect();
            let w_stage: Vec<f64> = w.iter().zip(&k_w).map(|(w, k)| w + a * k).collect();
            let formed = rates(&|dy, dw| model.unit_forces(x, &y_stage, &w_stage, dy, dw));
            let states = UnitStates { y: &y, w: &w, a, k_y: &k_y, k_w: &k_w };
            let staged = rates(&|dy, dw| model.stage_unit_forces(x, states, dy, dw));
            prop_assert_eq!(&formed, &staged);
            let portable = rates(&|dy, dw| {
                model
                    .unit_pass_lanes::<true, false>(x, states, dy, dw)
                    .force_n
            });
            prop_assert_eq!(&staged, &portable);
            prop_assert_eq!(
                model.ground_force(&y, &w).to_bits(),
                model.ground_force_lanes(&y, &w).to_bits()
            );
        }
    }
}
