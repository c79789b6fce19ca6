//! What stands under the plate, as the full vibrator sees it (docs/model.md#the-full-vibrator):
//! the contact and the ground below it, with states of its own after the plate's x and ẋ. The
//! bodies above the plate ([`super::vibrator::Bodies`]) are written once and stand on any
//! [`Support`]: the single spring, the single spring in series with the ground impedance, or
//! the Winkler units.

use super::run::Contact;

/// The upward forces of a support on the plate at one instant, in N.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlatePush {
    /// The contact force F_c.
    pub contact_n: f64,
    /// A dashpot acting on the plate itself (the paper's single-spring damping c ẋ; 0 otherwise).
    pub dashpot_n: f64,
}

/// The contact and ground under the plate: its own states, the forces it puts on the plate,
/// and what the force and energy reports need.
pub trait Support: Sync {
    /// Number of the support's own states.
    fn support_dimension(&self) -> usize;
    /// The load the support carries at rest, F_s in N.
    fn support_static_force_n(&self) -> f64;
    /// The plate's static displacement x_s under that load, in m.
    fn plate_static_displacement_m(&self) -> f64;
    /// The support's own states at rest under that load.
    fn support_static_state(&self) -> Vec<f64>;
    /// The forces on the plate at plate displacement `x_m` and velocity `v_m_per_s`, with the
    /// support's states `own`; their derivatives go into `own_rate`.
    fn push_on_plate(
        &self,
        x_m: f64,
        v_m_per_s: f64,
        own: &[f64],
        own_rate: &mut [f64],
    ) -> PlatePush;
    /// The contact force and separation.
    fn support_contact(&self, x_m: f64, own: &[f64]) -> Contact;
    /// [`Support::push_on_plate`] and [`Support::support_contact`] of one state together (a
    /// support may take both from one pass over its contacts, with the same sums).
    fn push_and_contact(
        &self,
        x_m: f64,
        v_m_per_s: f64,
        own: &[f64],
        own_rate: &mut [f64],
    ) -> (PlatePush, Contact) {
        let push = self.push_on_plate(x_m, v_m_per_s, own, own_rate);
        (push, self.support_contact(x_m, own))
    }
    /// The force into the deeper ground, in N (docs/model.md#forces).
    fn ground_force_n(&self, x_m: f64, v_m_per_s: f64, own: &[f64]) -> f64;
    /// An estimate from above of the fastest rate of the linearised support under a plate of
    /// `plate_mass_kg` that is also held by `plate_stiffness_n_per_m` and
    /// `plate_damping_ns_per_m` from the bodies above, in 1/s.
    fn support_fastest_rate_per_s(
        &self,
        plate_mass_kg: f64,
        plate_stiffness_n_per_m: f64,
        plate_damping_ns_per_m: f64,
    ) -> f64;
    /// Elastic energy of the contact and ground springs plus the kinetic energy of the
    /// support's own masses, in J (docs/model.md#energy-audit).
    fn support_stored_energy_j(&self, x_m: f64, own: &[f64]) -> f64;
    /// Power dissipated in the support's dashpots, in W.
    fn support_dissipated_power_w(&self, x_m: f64, v_m_per_s: f64, own: &[f64]) -> f64;
}
