//! The base plate on one nonlinear contact spring (docs/model.md#single-nonlinear-spring, Fig. 5):
//!
//! ```text
//! M ẍ = F_s + F_d(t) − F_c(x) − c ẋ,   x(0) = x_s with F_c(x_s) = F_s,   ẋ(0) = 0
//! ```
//!
//! F_c is the quasistatic curve (zero when the plate has lifted off, x ≤ 0; linear past its
//! last point). The damping c is given or found by bisection as the smallest for which the
//! plate never fully lifts off at 100 % drive.

use super::energy::CurveEnergy;
use super::force_series::ForceSample;
use super::support::{PlatePush, Support};
use super::{
    AutoDamping, Contact, ContactModel, Drive, RunOptions, decouples, smallest_keeping_contact,
};
use crate::contact::ForceDisplacement;
use crate::error::{Result, require_non_negative, require_positive};
use crate::monitor::Monitor;

/// Relative width of the bisection bracket at which the automatic damping stops.
const DAMPING_RELATIVE_TOLERANCE: f64 = 5e-3;
/// The automatic search starts at this multiple of the critical damping 2√(k_s M) …
const AUTO_START_CRITICAL: f64 = 0.5;
/// … and gives up (reporting that contact could not be kept) beyond this multiple.
const AUTO_LIMIT_CRITICAL: f64 = 64.0;

/// A plate of mass M on the contact curve under a static load, with viscous damping c.
#[derive(Debug, Clone, PartialEq)]
pub struct SingleSpring {
    curve: ForceDisplacement,
    plate_mass_kg: f64,
    static_force_n: f64,
    damping_ns_per_m: f64,
    static_displacement_m: f64,
    energy: CurveEnergy,
}

impl SingleSpring {
    /// The model, with its static equilibrium x_s solved on the curve.
    pub fn new(
        curve: ForceDisplacement,
        plate_mass_kg: f64,
        static_force_n: f64,
        damping_ns_per_m: f64,
    ) -> Result<Self> {
        require_positive("vibrator.plate_mass_kg", plate_mass_kg)?;
        require_positive("loads.static_force_n", static_force_n)?;
        require_non_negative("model.spring_damping_ns_per_m", damping_ns_per_m)?;
        let static_displacement_m =
            curve.displacement_carrying("loads.static_force_n", static_force_n)?;
        let energy = CurveEnergy::new(&curve);
        Ok(SingleSpring {
            curve,
            plate_mass_kg,
            static_force_n,
            damping_ns_per_m,
            static_displacement_m,
            energy,
        })
    }

    /// The same model with another damping c in N s/m.
    pub fn with_damping(&self, damping_ns_per_m: f64) -> Result<Self> {
        require_non_negative("model.spring_damping_ns_per_m", damping_ns_per_m)?;
        Ok(SingleSpring {
            damping_ns_per_m,
            ..self.clone()
        })
    }

    /// The contact curve.
    pub fn curve(&self) -> &ForceDisplacement {
        &self.curve
    }

    /// Plate mass M in kg.
    pub fn plate_mass_kg(&self) -> f64 {
        self.plate_mass_kg
    }

    /// Damping c in N s/m.
    pub fn damping_ns_per_m(&self) -> f64 {
        self.damping_ns_per_m
    }

    /// Static displacement x_s in m.
    pub fn static_displacement_m(&self) -> f64 {
        self.static_displacement_m
    }

    /// Tangent stiffness of the curve at the static point, in N/m.
    pub fn static_stiffness_n_per_m(&self) -> f64 {
        self.curve.stiffness_at(self.static_displacement_m)
    }

    /// Critical damping 2√(k_s M) of the linearised model at the static point, in N s/m.
    pub fn critical_damping_ns_per_m(&self) -> f64 {
        2.0 * (self.static_stiffness_n_per_m() * self.plate_mass_kg).sqrt()
    }

    /// The smallest damping for which the plate never fully lifts off under `full_drive`
    /// (docs/model.md#single-nonlinear-spring: the paper's rule, at 100 % drive), by bisection to
    /// 0.5 %.
    pub fn auto_damping(
        &self,
        full_drive: &Drive,
        options: &RunOptions,
        monitor: &Monitor,
    ) -> Result<AutoDamping> {
        self.auto_damping_under(|spring| spring, full_drive, options, monitor)
    }

    /// The same search with the spring mounted in a larger model by `mount` (the full
    /// vibrator, docs/model.md#the-full-vibrator): the smallest damping c for which that model
    /// never fully lifts off under `drive`.
    pub fn auto_damping_under<M: ContactModel>(
        &self,
        mount: impl Fn(SingleSpring) -> M,
        drive: &Drive,
        options: &RunOptions,
        monitor: &Monitor,
    ) -> Result<AutoDamping> {
        let critical = self.critical_damping_ns_per_m();
        smallest_keeping_contact(
            AUTO_START_CRITICAL * critical,
            AUTO_LIMIT_CRITICAL * critical,
            DAMPING_RELATIVE_TOLERANCE,
            |c| decouples(&mount(self.with_damping(c)?), drive, options, monitor),
        )
    }

    /// The largest secant stiffness between two points of the curve, in N/m.
    fn stiffest_n_per_m(&self) -> f64 {
        let (d, f) = (self.curve.displacement_m(), self.curve.force_n());
        (1..d.len())
            .map(|k| (f[k] - f[k - 1]) / (d[k] - d[k - 1]))
            .fold(0.0, f64::max)
    }
}

impl ContactModel for SingleSpring {
    fn dimension(&self) -> usize {
        2
    }

    fn static_state(&self) -> Vec<f64> {
        vec![self.static_displacement_m, 0.0]
    }

    fn rate(&self, drive_force_n: f64, state: &[f64], rate: &mut [f64]) {
        let (x, v) = (state[0], state[1]);
        rate[0] = v;
        rate[1] = (self.static_force_n + drive_force_n
            - self.curve.force_at(x)
            - self.damping_ns_per_m * v)
            / self.plate_mass_kg;
    }

    fn contact(&self, state: &[f64]) -> Contact {
        Contact {
            force_n: self.curve.force_at(state[0]),
            separation_m: -state[0],
        }
    }

    fn static_force_n(&self) -> f64 {
        self.static_force_n
    }

    fn fastest_rate_per_s(&self) -> f64 {
        let stiffest = self.stiffest_n_per_m();
        (self.damping_ns_per_m + (stiffest * self.plate_mass_kg).sqrt()) / self.plate_mass_kg
    }

    fn force_sample(&self, _drive_force_n: f64, state: &[f64], rate: &[f64]) -> ForceSample {
        ForceSample {
            ground_force_n: self.curve.force_at(state[0]),
            weighted_sum_force_n: -self.plate_mass_kg * rate[1],
            ..ForceSample::default()
        }
    }
}

/// The spring as the full vibrator's support: no states of its own; the contact curve and the
/// paper's dashpot c ẋ push on the plate; the force into the ground is the contact force.
impl Support for SingleSpring {
    fn support_dimension(&self) -> usize {
        0
    }

    fn support_static_force_n(&self) -> f64 {
        self.static_force_n
    }

    fn plate_static_displacement_m(&self) -> f64 {
        self.static_displacement_m
    }

    fn support_static_state(&self) -> Vec<f64> {
        Vec::new()
    }

    fn push_on_plate(
        &self,
        x_m: f64,
        v_m_per_s: f64,
        _own: &[f64],
        _rate: &mut [f64],
    ) -> PlatePush {
        PlatePush {
            contact_n: self.curve.force_at(x_m),
            dashpot_n: self.damping_ns_per_m * v_m_per_s,
        }
    }

    fn support_contact(&self, x_m: f64, _own: &[f64]) -> Contact {
        Contact {
            force_n: self.curve.force_at(x_m),
            separation_m: -x_m,
        }
    }

    fn ground_force_n(&self, x_m: f64, _v_m_per_s: f64, _own: &[f64]) -> f64 {
        self.curve.force_at(x_m)
    }

    fn support_fastest_rate_per_s(&self, mass_kg: f64, stiffness: f64, damping: f64) -> f64 {
        let k = self.stiffest_n_per_m() + stiffness;
        (self.damping_ns_per_m + damping + (k * mass_kg).sqrt()) / mass_kg
    }

    fn support_stored_energy_j(&self, x_m: f64, _own: &[f64]) -> f64 {
        self.energy.energy_at_j(&self.curve, x_m)
    }

    fn support_dissipated_power_w(&self, _x_m: f64, v_m_per_s: f64, _own: &[f64]) -> f64 {
        self.damping_ns_per_m * v_m_per_s * v_m_per_s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line(k: f64) -> ForceDisplacement {
        ForceDisplacement::new(vec![0.0, 1e-3, 2e-3], vec![0.0, k * 1e-3, k * 2e-3], vec![])
            .unwrap()
    }

    #[test]
    fn static_equilibrium_carries_the_static_load() {
        let m = SingleSpring::new(line(4e8), 2000.0, 3.2e5, 0.0).unwrap();
        assert!((m.static_displacement_m() - 8e-4).abs() < 1e-15);
        let c = m.contact(&m.static_state());
        assert!((c.force_n / 3.2e5 - 1.0).abs() < 1e-12);
        let mut rate = [0.0; 2];
        m.rate(0.0, &m.static_state(), &mut rate);
        assert!(rate[1].abs() < 1e-9);
    }

    #[test]
    fn bad_parameters_name_themselves() {
        let err = |r: Result<SingleSpring>| r.unwrap_err().to_string();
        assert!(err(SingleSpring::new(line(1e8), 0.0, 1e5, 0.0)).contains("plate_mass_kg"));
        assert!(err(SingleSpring::new(line(1e8), 1.0, -1e5, 0.0)).contains("static_force_n"));
        assert!(err(SingleSpring::new(line(1e8), 1.0, 1e5, f64::NAN)).contains("spring_damping"));
    }
}
