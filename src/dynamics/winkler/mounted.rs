//! The Winkler units as the full vibrator's support (docs/model.md#the-full-vibrator,
//! docs/model.md#winkler-and-radiation).

use super::Winkler;
use crate::dynamics::run::Contact;
use crate::dynamics::support::{PlatePush, Support};

/// The units as the full vibrator's support: own states y_i then ẏ_i; the force into the
/// ground goes through the ground springs and dampers (docs/model.md#forces).
impl Support for Winkler {
    fn support_dimension(&self) -> usize {
        2 * self.unit_count()
    }

    fn support_static_force_n(&self) -> f64 {
        self.static_force_n
    }

    fn plate_static_displacement_m(&self) -> f64 {
        self.static_state[0]
    }

    fn support_static_state(&self) -> Vec<f64> {
        self.static_state[2..].to_vec()
    }

    fn push_on_plate(&self, x_m: f64, _v: f64, own: &[f64], own_rate: &mut [f64]) -> PlatePush {
        let n = self.unit_count();
        let (y, w) = own.split_at(n);
        let (dy, dw) = own_rate.split_at_mut(n);
        PlatePush {
            contact_n: self.unit_forces(x_m, y, w, dy, dw),
            dashpot_n: 0.0,
        }
    }

    fn support_contact(&self, x_m: f64, own: &[f64]) -> Contact {
        self.contact_at(x_m, &own[..self.unit_count()])
    }

    fn push_and_contact(
        &self,
        x_m: f64,
        _v: f64,
        own: &[f64],
        own_rate: &mut [f64],
    ) -> (PlatePush, Contact) {
        let n = self.unit_count();
        let (y, w) = own.split_at(n);
        let (dy, dw) = own_rate.split_at_mut(n);
        let contact = self.unit_forces_and_contact(x_m, y, w, dy, dw);
        let push = PlatePush {
            contact_n: contact.force_n,
            dashpot_n: 0.0,
        };
        (push, contact)
    }

    fn ground_force_n(&self, _x_m: f64, _v: f64, own: &[f64]) -> f64 {
        let (y, w) = own.split_at(self.unit_count());
        self.ground_force(y, w)
    }

    fn support_fastest_rate_per_s(&self, mass_kg: f64, stiffness: f64, damping: f64) -> f64 {
        self.fastest_rate(mass_kg, stiffness, damping)
    }

    fn support_stored_energy_j(&self, x_m: f64, own: &[f64]) -> f64 {
        let (y, w) = own.split_at(self.unit_count());
        (0..self.unit_count())
            .map(|i| {
                let overlap = (x_m - y[i] - self.gap_m[i]).max(0.0);
                0.5 * (self.k_contact_n_per_m[i] * overlap * overlap
                    + self.k_ground_n_per_m[i] * y[i] * y[i]
                    + self.mass_kg[i] * w[i] * w[i])
            })
            .sum()
    }

    fn support_dissipated_power_w(&self, _x_m: f64, _v: f64, own: &[f64]) -> f64 {
        let w = &own[self.unit_count()..];
        (0..self.unit_count())
            .map(|i| self.c_ground_ns_per_m[i] * w[i] * w[i])
            .sum()
    }
}
