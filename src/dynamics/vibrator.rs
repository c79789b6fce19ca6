//! The vibrator in full (docs/model.md#the-full-vibrator): the base plate x_b, the reaction
//! mass x_r on its centring support and the vehicle x_v on its air bags, down positive, on any
//! [`Support`]:
//!
//! ```text
//! M_b ẍ_b = W_b + F_a + S_rs + S_iso − F_c
//! M_r ẍ_r = W_r − F_a − S_rs          S_rs  = k_rs (x_r − x_b − δ_rs) + c_rs (ẋ_r − ẋ_b)
//! M_v ẍ_v = W_v − S_iso               S_iso = k_iso (x_v − x_b − δ_iso) + c_iso (ẋ_v − ẋ_b)
//! ```
//!
//! The preloads δ follow from statics (S_rs = W_r, S_iso = W_v at rest) and the weights add up
//! to the static load F_s = W_b + W_r + W_v, so with every displacement measured from first
//! contact and the bodies at rest at x_s the plate's equation reads
//! M_b ẍ_b = F_s + F_a + k_rs Δ_r + c_rs Δ̇_r + k_iso Δ_v + c_iso Δ̇_v − F_c (Δ = x − x_b).
//! The constant-force hold-down replaces the vehicle by its weight; the plate-only model (the
//! paper's) has neither body, and its actuator force is the drive.

use std::f64::consts::PI;

use serde::{Deserialize, Serialize};

use super::energy::EnergyModel;
use super::force_series::ForceSample;
use super::run::{Contact, ContactModel};
use super::support::{PlatePush, Support};
use crate::error::{Error, Result, number_text, require_in_range, require_positive};

/// Standard gravity g in m/s² (the weights W = M g).
pub const STANDARD_GRAVITY_M_PER_S2: f64 = 9.80665;
/// Valid vehicle bounce frequencies on the air bags, in Hz.
pub const VEHICLE_BOUNCE_RANGE_HZ: [f64; 2] = [0.5, 10.0];
/// Valid isolation damping ratios.
pub const ISOLATION_DAMPING_RATIO_RANGE: [f64; 2] = [0.0, 1.0];
/// Valid centring frequencies of the reaction mass, in Hz.
pub const CENTRING_FREQUENCY_RANGE_HZ: [f64; 2] = [0.1, 5.0];
/// Valid centring damping ratios.
pub const CENTRING_DAMPING_RATIO_RANGE: [f64; 2] = [0.0, 1.0];

/// How the vehicle holds the plate down.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum HoldDown {
    /// The vehicle's weight acts on the plate as a constant force (no vehicle body).
    ConstantForce,
    /// The vehicle is a body on isolation air bags (spring and damper) pressing on the plate.
    AirBags,
}

/// A typical 60,000 lbf buggy vibrator, the full vibrator's defaults
/// (docs/model.md#the-full-vibrator lists each with its source).
pub mod typical {
    /// Reaction mass, in kg.
    pub const REACTION_MASS_KG: f64 = 4000.0;
    /// Vehicle bounce frequency on its air bags, in Hz.
    pub const VEHICLE_BOUNCE_HZ: f64 = 2.5;
    /// Damping ratio of the air bags.
    pub const ISOLATION_DAMPING_RATIO: f64 = 0.15;
    /// Centring frequency of the reaction mass, in Hz.
    pub const CENTRING_FREQUENCY_HZ: f64 = 1.5;
    /// Damping ratio of the centring support.
    pub const CENTRING_DAMPING_RATIO: f64 = 0.3;
}

/// The free choices of the full vibrator's bodies (docs/model.md#the-full-vibrator).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FullVibratorSpec {
    /// Reaction mass M_r in kg.
    pub reaction_mass_kg: f64,
    /// Hold-down.
    pub hold_down: HoldDown,
    /// Vehicle bounce frequency on the air bags, √(k_iso / M_v) / 2π, in Hz.
    pub vehicle_bounce_hz: f64,
    /// Isolation damping ratio c_iso / (2 √(k_iso M_v)).
    pub isolation_damping_ratio: f64,
    /// Centring frequency of the reaction mass on its support, √(k_rs / M_r) / 2π, in Hz.
    pub centring_frequency_hz: f64,
    /// Centring damping ratio c_rs / (2 √(k_rs M_r)).
    pub centring_damping_ratio: f64,
}

impl FullVibratorSpec {
    /// The [`typical`] vibrator with the given hold-down.
    pub fn typical(hold_down: HoldDown) -> Self {
        FullVibratorSpec {
            reaction_mass_kg: typical::REACTION_MASS_KG,
            hold_down,
            vehicle_bounce_hz: typical::VEHICLE_BOUNCE_HZ,
            isolation_damping_ratio: typical::ISOLATION_DAMPING_RATIO,
            centring_frequency_hz: typical::CENTRING_FREQUENCY_HZ,
            centring_damping_ratio: typical::CENTRING_DAMPING_RATIO,
        }
    }
}

/// A body hung on the plate by a spring and a damper.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Attached {
    /// Mass in kg.
    pub mass_kg: f64,
    /// Spring to the plate, in N/m.
    pub stiffness_n_per_m: f64,
    /// Damper to the plate, in N s/m.
    pub damping_ns_per_m: f64,
}

impl Attached {
    fn tuned(mass_kg: f64, frequency_hz: f64, damping_ratio: f64) -> Self {
        let k = mass_kg * (2.0 * PI * frequency_hz).powi(2);
        Attached {
            mass_kg,
            stiffness_n_per_m: k,
            damping_ns_per_m: 2.0 * damping_ratio * (k * mass_kg).sqrt(),
        }
    }

    /// c/m + √(k/m): the body's own fastest rate on a fixed plate, in 1/s.
    fn rate_per_s(&self) -> f64 {
        self.damping_ns_per_m / self.mass_kg + (self.stiffness_n_per_m / self.mass_kg).sqrt()
    }
}

/// The bodies above the ground: the plate, and for the full vibrator the reaction mass and
/// the vehicle.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Bodies {
    /// Base-plate mass M_b in kg.
    pub plate_mass_kg: f64,
    /// Static load on the ground F_s in N.
    pub static_force_n: f64,
    /// The reaction mass on its centring support (full vibrator).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reaction: Option<Attached>,
    /// The vehicle on its air bags (full vibrator with air bags).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub vehicle: Option<Attached>,
    /// The vehicle's weight W_v = F_s − W_b − W_r in N (0 for the plate only).
    pub vehicle_weight_n: f64,
}

impl Bodies {
    /// The paper's plate only: the hold-down a constant force, the drive on the plate.
    pub fn plate_only(plate_mass_kg: f64, static_force_n: f64) -> Result<Self> {
        Ok(Bodies {
            plate_mass_kg: require_positive("vibrator.plate_mass_kg", plate_mass_kg)?,
            static_force_n: require_positive("loads.static_force_n", static_force_n)?,
            reaction: None,
            vehicle: None,
            vehicle_weight_n: 0.0,
        })
    }

    /// The full vibrator; the vehicle mass follows from the static load,
    /// M_v = F_s / g − M_b − M_r, refused when that is not positive.
    pub fn full(plate_mass_kg: f64, static_force_n: f64, spec: &FullVibratorSpec) -> Result<Self> {
        let plate = Self::plate_only(plate_mass_kg, static_force_n)?;
        let m_r = require_positive("vibrator.reaction_mass_kg", spec.reaction_mass_kg)?;
        for (name, value, [low, high]) in [
            (
                "vibrator.vehicle_bounce_hz",
                spec.vehicle_bounce_hz,
                VEHICLE_BOUNCE_RANGE_HZ,
            ),
            (
                "vibrator.isolation_damping_ratio",
                spec.isolation_damping_ratio,
                ISOLATION_DAMPING_RATIO_RANGE,
            ),
            (
                "vibrator.centring_frequency_hz",
                spec.centring_frequency_hz,
                CENTRING_FREQUENCY_RANGE_HZ,
            ),
            (
                "vibrator.centring_damping_ratio",
                spec.centring_damping_ratio,
                CENTRING_DAMPING_RATIO_RANGE,
            ),
        ] {
            require_in_range(name, value, low, high)?;
        }
        let g = STANDARD_GRAVITY_M_PER_S2;
        let carried_n = (plate_mass_kg + m_r) * g;
        if static_force_n <= carried_n {
            return Err(Error::invalid(
                "loads.static_force_n",
                number_text(static_force_n),
                &format!(
                    "more than the weights of the plate and reaction mass, {:.1} kN (the \
                     static load is the vibrator's whole weight on the plate; the vehicle's \
                     is what remains of it)",
                    carried_n / 1e3
                ),
            ));
        }
        let vehicle_weight_n = static_force_n - carried_n;
        let vehicle = (spec.hold_down == HoldDown::AirBags).then(|| {
            Attached::tuned(
                vehicle_weight_n / g,
                spec.vehicle_bounce_hz,
                spec.isolation_damping_ratio,
            )
        });
        Ok(Bodies {
            reaction: Some(Attached::tuned(
                m_r,
                spec.centring_frequency_hz,
                spec.centring_damping_ratio,
            )),
            vehicle,
            vehicle_weight_n,
            ..plate
        })
    }

    /// The vehicle mass M_v = W_v / g in kg (0 for the plate only).
    pub fn vehicle_mass_kg(&self) -> f64 {
        self.vehicle_weight_n / STANDARD_GRAVITY_M_PER_S2
    }

    /// Number of the bodies' states beyond the plate's.
    fn dimension(&self) -> usize {
        2 * (self.reaction.is_some() as usize + self.vehicle.is_some() as usize)
    }

    /// The bodies' springs and dampers on the plate, Σ k and Σ c.
    fn on_plate(&self) -> (f64, f64) {
        [self.reaction, self.vehicle]
            .iter()
            .flatten()
            .fold((0.0, 0.0), |(k, c), a| {
                (k + a.stiffness_n_per_m, c + a.damping_ns_per_m)
            })
    }
}

/// The bodies standing on a support: the model the integrator runs.
#[derive(Debug, Clone, PartialEq)]
pub struct Vibrator<G> {
    pub(super) bodies: Bodies,
    pub(super) support: G,
}

/// Where the bodies' states sit: after the plate's two and the support's own.
#[derive(Debug, Clone, Copy)]
struct Layout {
    reaction: Option<usize>,
    vehicle: Option<usize>,
}

impl<G: Support> Vibrator<G> {
    /// `bodies` on `support`; the support must carry the bodies' static load.
    pub fn new(bodies: Bodies, support: G) -> Result<Self> {
        let carried = support.support_static_force_n();
        if (carried - bodies.static_force_n).abs() > 1e-9 * bodies.static_force_n {
            return Err(Error::invalid(
                "support static load",
                number_text(carried),
                &format!(
                    "the bodies' static load {} N",
                    number_text(bodies.static_force_n)
                ),
            ));
        }
        Ok(Vibrator { bodies, support })
    }

    /// The bodies.
    pub fn bodies(&self) -> &Bodies {
        &self.bodies
    }

    /// The support.
    pub fn support(&self) -> &G {
        &self.support
    }

    /// The same bodies on another support (e.g. with another damping).
    pub fn with_support<H: Support>(&self, support: H) -> Result<Vibrator<H>> {
        Vibrator::new(self.bodies, support)
    }

    fn layout(&self) -> Layout {
        let first = 2 + self.support.support_dimension();
        let reaction = self.bodies.reaction.map(|_| first);
        let vehicle = self
            .bodies
            .vehicle
            .map(|_| first + 2 * reaction.is_some() as usize);
        Layout { reaction, vehicle }
    }

    fn own<'s>(&self, state: &'s [f64]) -> &'s [f64] {
        &state[2..2 + self.support.support_dimension()]
    }

    /// The rates of the plate and the bodies above it under the drive F_d (N) and the
    /// support's `push` (the support's own rates are written by the support).
    fn plate_and_body_rates(
        &self,
        drive_force_n: f64,
        push: PlatePush,
        state: &[f64],
        rate: &mut [f64],
    ) {
        let mut plate =
            self.bodies.static_force_n + drive_force_n - push.contact_n - push.dashpot_n;
        let layout = self.layout();
        if let (Some(body), Some(at)) = (self.bodies.reaction, layout.reaction) {
            let s = Self::body_force(&body, at, state);
            plate += s;
            rate[at] = state[at + 1];
            rate[at + 1] = (-drive_force_n - s) / body.mass_kg;
        }
        if let (Some(body), Some(at)) = (self.bodies.vehicle, layout.vehicle) {
            let s = Self::body_force(&body, at, state);
            plate += s;
            rate[at] = state[at + 1];
            rate[at + 1] = -s / body.mass_kg;
        }
        rate[0] = state[1];
        rate[1] = plate / self.bodies.plate_mass_kg;
    }

    /// The force of `body` at state index `at` on the plate (spring and damper), in N.
    fn body_force(body: &Attached, at: usize, state: &[f64]) -> f64 {
        body.stiffness_n_per_m * (state[at] - state[0])
            + body.damping_ns_per_m * (state[at + 1] - state[1])
    }
}

impl<G: Support> ContactModel for Vibrator<G> {
    fn dimension(&self) -> usize {
        2 + self.support.support_dimension() + self.bodies.dimension()
    }

    fn static_state(&self) -> Vec<f64> {
        let xs = self.support.plate_static_displacement_m();
        let mut state = vec![xs, 0.0];
        state.extend(self.support.support_static_state());
        for _ in 0..self.bodies.dimension() / 2 {
            state.extend([xs, 0.0]);
        }
        state
    }

    fn rate(&self, drive_force_n: f64, state: &[f64], rate: &mut [f64]) {
        let n = self.support.support_dimension();
        let push =
            self.support
                .push_on_plate(state[0], state[1], &state[2..2 + n], &mut rate[2..2 + n]);
        self.plate_and_body_rates(drive_force_n, push, state, rate);
    }

    fn rate_and_contact(&self, drive_force_n: f64, state: &[f64], rate: &mut [f64]) -> Contact {
        let n = self.support.support_dimension();
        let (push, contact) = self.support.push_and_contact(
            state[0],
            state[1],
            &state[2..2 + n],
            &mut rate[2..2 + n],
        );
        self.plate_and_body_rates(drive_force_n, push, state, rate);
        contact
    }

    fn contact(&self, state: &[f64]) -> Contact {
        self.support.support_contact(state[0], self.own(state))
    }

    fn static_force_n(&self) -> f64 {
        self.bodies.static_force_n
    }

    fn fastest_rate_per_s(&self) -> f64 {
        let (k, c) = self.bodies.on_plate();
        [self.bodies.reaction, self.bodies.vehicle]
            .iter()
            .flatten()
            .map(Attached::rate_per_s)
            .fold(
                self.support
                    .support_fastest_rate_per_s(self.bodies.plate_mass_kg, k, c),
                f64::max,
            )
    }

    fn force_sample(&self, _drive_force_n: f64, state: &[f64], rate: &[f64]) -> ForceSample {
        let layout = self.layout();
        let xs = self.support.plate_static_displacement_m();
        let mut sample = ForceSample {
            ground_force_n: self
                .support
                .ground_force_n(state[0], state[1], self.own(state)),
            weighted_sum_force_n: -self.bodies.plate_mass_kg * rate[1],
            ..ForceSample::default()
        };
        if let (Some(body), Some(at)) = (self.bodies.reaction, layout.reaction) {
            sample.weighted_sum_force_n -= body.mass_kg * rate[at + 1];
            sample.reaction_stroke_m = state[at] - state[0];
        }
        if let (Some(body), Some(at)) = (self.bodies.vehicle, layout.vehicle) {
            sample.vehicle_displacement_m = state[at] - xs;
            sample.isolation_force_n = Self::body_force(&body, at, state);
        }
        sample
    }

    fn reaction_force_n(&self, _state: &[f64], rate: &[f64]) -> Option<f64> {
        let (body, at) = (self.bodies.reaction?, self.layout().reaction?);
        Some(-body.mass_kg * rate[at + 1])
    }
}

impl<G: Support> EnergyModel for Vibrator<G> {
    fn actuator_power_w(&self, drive_force_n: f64, state: &[f64]) -> f64 {
        let reaction_velocity = self.layout().reaction.map_or(0.0, |at| state[at + 1]);
        drive_force_n * (state[1] - reaction_velocity)
    }

    fn dissipated_power_w(&self, state: &[f64]) -> f64 {
        let layout = self.layout();
        let mut power =
            self.support
                .support_dissipated_power_w(state[0], state[1], self.own(state));
        for (body, at) in [
            (self.bodies.reaction, layout.reaction),
            (self.bodies.vehicle, layout.vehicle),
        ] {
            if let (Some(body), Some(at)) = (body, at) {
                let dv = state[at + 1] - state[1];
                power += body.damping_ns_per_m * dv * dv;
            }
        }
        power
    }

    fn stored_energy_j(&self, state: &[f64]) -> f64 {
        let layout = self.layout();
        let (x, v) = (state[0], state[1]);
        let mut energy = 0.5 * self.bodies.plate_mass_kg * v * v
            + self.support.support_stored_energy_j(x, self.own(state))
            - self.bodies.static_force_n * x;
        for (body, at) in [
            (self.bodies.reaction, layout.reaction),
            (self.bodies.vehicle, layout.vehicle),
        ] {
            if let (Some(body), Some(at)) = (body, at) {
                let dx = state[at] - x;
                energy += 0.5 * body.mass_kg * state[at + 1] * state[at + 1]
                    + 0.5 * body.stiffness_n_per_m * dx * dx;
            }
        }
        energy
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::ForceDisplacement;
    use crate::dynamics::SingleSpring;

    fn spring(static_force_n: f64) -> SingleSpring {
        let line =
            ForceDisplacement::new(vec![0.0, 1e-3, 4e-3], vec![0.0, 4e5, 1.6e6], vec![]).unwrap();
        SingleSpring::new(line, 2000.0, static_force_n, 1e5).unwrap()
    }

    #[test]
    fn the_vehicle_mass_makes_up_the_static_load_and_the_bodies_rest() {
        let bodies =
            Bodies::full(2000.0, 320e3, &FullVibratorSpec::typical(HoldDown::AirBags)).unwrap();
        let expected = 320e3 / STANDARD_GRAVITY_M_PER_S2 - 6000.0;
        assert!((bodies.vehicle_mass_kg() - expected).abs() < 1e-9);
        let vehicle = bodies.vehicle.unwrap();
        let bounce = (vehicle.stiffness_n_per_m / vehicle.mass_kg).sqrt() / (2.0 * PI);
        assert!((bounce - 2.5).abs() < 1e-12);
        let model = Vibrator::new(bodies, spring(320e3)).unwrap();
        let state = model.static_state();
        assert_eq!(state.len(), 6);
        let mut rate = vec![1.0; 6];
        model.rate(0.0, &state, &mut rate);
        assert!(rate.iter().all(|r| r.abs() < 1e-9), "{rate:?}");
        let sample = model.force_sample(0.0, &state, &rate);
        assert_eq!(
            (sample.reaction_stroke_m, sample.isolation_force_n),
            (0.0, 0.0)
        );
    }

    #[test]
    fn a_static_load_lighter_than_plate_and_reaction_mass_is_refused_with_the_numbers() {
        let err = Bodies::full(2000.0, 50e3, &FullVibratorSpec::typical(HoldDown::AirBags))
            .unwrap_err()
            .to_string();
        assert!(err.contains("loads.static_force_n = 50000"), "{err}");
        assert!(err.contains("58.8 kN"), "{err}");
        assert!(Vibrator::new(Bodies::plate_only(2000.0, 1e5).unwrap(), spring(2e5)).is_err());
    }

    #[test]
    fn the_constant_force_hold_down_has_no_vehicle_body() {
        let bodies = Bodies::full(
            2000.0,
            320e3,
            &FullVibratorSpec::typical(HoldDown::ConstantForce),
        )
        .unwrap();
        let model = Vibrator::new(bodies, spring(320e3)).unwrap();
        assert_eq!(model.dimension(), 4);
        assert!(bodies.vehicle.is_none() && bodies.vehicle_weight_n > 0.0);
    }
}
