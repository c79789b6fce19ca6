//! The energy audit of a run (docs/model.md#energy-audit): over a sweep the actuator's work
//! equals the energy dissipated in every dashpot plus the change of the stored energy
//! (kinetic, springs including the contact curve's ∫F dd, and the static load's potential
//! −F_s x_b). The work and the dissipation are integrated as two extra RK4 states, so the
//! balance is checked to the integrator's accuracy rather than a quadrature's.

use super::integrator::{Rk4, System};
use super::run::{ContactModel, RunOptions};
use super::sweep::Drive;
use crate::contact::ForceDisplacement;
use crate::error::Result;

/// The stored energy ∫₀ᵈ F(s) ds of a force–displacement curve by three-point Gauss–Legendre
/// per piece of its interpolant: exact on its polynomial pieces (the cubic up to the first
/// positive point, the line past the last, a whole straight-line curve), to sixth order in the
/// piece length on the log–log cubic pieces between.
#[derive(Debug, Clone, PartialEq)]
pub struct CurveEnergy {
    displacement_m: Vec<f64>,
    cumulative_j: Vec<f64>,
}

/// Nodes and weights of the three-point Gauss–Legendre rule on [−1, 1] (exact to degree 5).
const GAUSS: [(f64, f64); 3] = [
    (-0.774_596_669_241_483_4, 5.0 / 9.0),
    (0.0, 8.0 / 9.0),
    (0.774_596_669_241_483_4, 5.0 / 9.0),
];

fn gauss(curve: &ForceDisplacement, a: f64, b: f64) -> f64 {
    let (mid, half) = (0.5 * (a + b), 0.5 * (b - a));
    GAUSS
        .iter()
        .map(|&(x, w)| w * curve.force_at(mid + half * x))
        .sum::<f64>()
        * half
}

impl CurveEnergy {
    /// The cumulative energy at every point of `curve`.
    pub fn new(curve: &ForceDisplacement) -> Self {
        let d = curve.displacement_m().to_vec();
        let mut cumulative_j = vec![0.0; d.len()];
        for k in 1..d.len() {
            cumulative_j[k] = cumulative_j[k - 1] + gauss(curve, d[k - 1], d[k]);
        }
        CurveEnergy {
            displacement_m: d,
            cumulative_j,
        }
    }

    /// ∫₀ᵈ F ds in J (0 for d ≤ 0: a lifted plate stores nothing).
    pub fn energy_at_j(&self, curve: &ForceDisplacement, d_m: f64) -> f64 {
        if d_m <= 0.0 {
            return 0.0;
        }
        let k = self.displacement_m.partition_point(|&x| x <= d_m).max(1) - 1;
        self.cumulative_j[k] + gauss(curve, self.displacement_m[k], d_m)
    }
}

/// A model whose energy can be audited.
pub trait EnergyModel {
    /// Power the drive puts in, in W: the actuator force times the relative velocity of the
    /// plate and the reaction mass (plate only: F_d ẋ_b).
    fn actuator_power_w(&self, drive_force_n: f64, state: &[f64]) -> f64;
    /// Power dissipated in every dashpot, in W.
    fn dissipated_power_w(&self, state: &[f64]) -> f64;
    /// Stored energy, in J: kinetic, elastic, and the static load's potential −F_s x_b.
    fn stored_energy_j(&self, state: &[f64]) -> f64;
}

/// The energy balance of one sweep.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct EnergyBalance {
    /// Work of the actuator, ∫ P_a dt, in J.
    pub actuator_work_j: f64,
    /// Energy dissipated in all dashpots, in J.
    pub dissipated_j: f64,
    /// Change of stored energy from the start to the end, in J.
    pub stored_change_j: f64,
}

impl EnergyBalance {
    /// work − dissipated − stored change, relative to the work.
    pub fn relative_residual(&self) -> f64 {
        (self.actuator_work_j - self.dissipated_j - self.stored_change_j) / self.actuator_work_j
    }
}

/// The model under a drive with the work and the dissipation as two extra states.
struct Audited<'a, M> {
    model: &'a M,
    drive: &'a Drive,
}

impl<M: ContactModel + EnergyModel> System for Audited<'_, M> {
    fn dimension(&self) -> usize {
        self.model.dimension() + 2
    }

    fn rate(&self, t_s: f64, state: &[f64], rate: &mut [f64]) {
        let n = self.model.dimension();
        let force = self.drive.force_n(t_s);
        self.model.rate(force, &state[..n], &mut rate[..n]);
        rate[n] = self.model.actuator_power_w(force, &state[..n]);
        rate[n + 1] = self.model.dissipated_power_w(&state[..n]);
    }
}

/// Integrate `model` through `drive` from its static state with the step the runs use, and
/// return its energy balance.
pub fn energy_balance<M: ContactModel + EnergyModel>(
    model: &M,
    drive: &Drive,
    options: &RunOptions,
) -> Result<EnergyBalance> {
    let sweep = drive.sweep();
    let steps = options.steps_for(model, sweep)?;
    let h = sweep.sample_interval_s() / steps as f64;
    let system = Audited { model, drive };
    let mut state = model.static_state();
    let n = state.len();
    let start_j = model.stored_energy_j(&state);
    state.extend([0.0, 0.0]);
    let mut rk = Rk4::new(n + 2);
    let total_steps = (sweep.sample_count() - 1) * steps;
    for k in 0..total_steps {
        rk.step(&system, k as f64 * h, &mut state, h);
    }
    Ok(EnergyBalance {
        actuator_work_j: state[n],
        dissipated_j: state[n + 1],
        stored_change_j: model.stored_energy_j(&state[..n]) - start_j,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn curve_energy_is_exact_for_a_line_and_its_continuation() {
        let c = ForceDisplacement::new(vec![0.0, 1e-3, 2e-3], vec![0.0, 1e5, 2e5], vec![]).unwrap();
        let e = CurveEnergy::new(&c);
        for d in [0.3e-3, 1e-3, 1.7e-3, 3e-3] {
            let exact = 0.5 * 1e8 * d * d;
            assert!((e.energy_at_j(&c, d) / exact - 1.0).abs() < 1e-12, "{d}");
        }
        assert_eq!(e.energy_at_j(&c, -1e-3), 0.0);
    }
}
