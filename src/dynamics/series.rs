//! The single spring in series with the ground impedance (docs/model.md#single-spring-and-radiation).
//!
//! The quasistatic curve F_c(d) already contains the half-space's static compliance, so the
//! ground's spring K_h must not be counted twice: the contact element between the plate and a
//! ground node u carries the curve with that compliance removed,
//!
//! ```text
//! d_local(F) = d_curve(F) − F / K_h,      F_local = d_local⁻¹
//! ```
//!
//! and the node sits on K_h ∥ C (with the cone's trapped mass ΔM, or massless):
//!
//! ```text
//! ΔM ü = F_local(x − u) − K_h u − C u̇        (ΔM > 0)
//!    u̇ = (F_local(x − u) − K_h u) / C          (ΔM = 0: a first-order state)
//! ```
//!
//! Statically the two in series give back the curve exactly: 1/k = 1/k_local + 1/K_h = 1/k_curve.
//! K_h is the flat punch of the same footprint on the same grid and kernel: a partial contact
//! is never stiffer than the full one on the same discretisation, so d_local is monotone; where
//! the curve's tangent reaches K_h the model is refused with the numbers.

use super::energy::CurveEnergy;
use super::run::Contact;
use super::support::{PlatePush, Support};
use crate::contact::ForceDisplacement;
use crate::error::{Error, Result, number_text, require_non_negative, require_positive};

/// Points the local curve gets per piece of the original curve (its interpolant is then
/// within a few parts per million of the exact inverse).
const POINTS_PER_PIECE: usize = 8;

/// The contact curve in series with the ground impedance.
#[derive(Debug, Clone, PartialEq)]
pub struct SeriesGround {
    curve: ForceDisplacement,
    local: ForceDisplacement,
    local_energy: CurveEnergy,
    ground_stiffness_n_per_m: f64,
    dashpot_ns_per_m: f64,
    node_mass_kg: f64,
    static_force_n: f64,
    static_node_m: f64,
    static_displacement_m: f64,
}

impl SeriesGround {
    /// The curve on a ground of stiffness `ground_stiffness_n_per_m` (K_h), radiation dashpot
    /// `dashpot_ns_per_m` (C > 0) and node mass `node_mass_kg` (ΔM ≥ 0), at rest under
    /// `static_force_n`.
    pub fn new(
        curve: &ForceDisplacement,
        ground_stiffness_n_per_m: f64,
        dashpot_ns_per_m: f64,
        node_mass_kg: f64,
        static_force_n: f64,
    ) -> Result<Self> {
        let k_h = require_positive("flat-punch stiffness K_h (N/m)", ground_stiffness_n_per_m)?;
        require_positive("radiation dashpot C (N s/m)", dashpot_ns_per_m)?;
        require_non_negative("trapped mass (kg)", node_mass_kg)?;
        require_positive("loads.static_force_n", static_force_n)?;
        let local = local_curve(curve, k_h)?;
        let local_d = local.displacement_carrying("loads.static_force_n", static_force_n)?;
        let static_node_m = static_force_n / k_h;
        Ok(SeriesGround {
            curve: curve.clone(),
            local_energy: CurveEnergy::new(&local),
            local,
            ground_stiffness_n_per_m: k_h,
            dashpot_ns_per_m,
            node_mass_kg,
            static_force_n,
            static_node_m,
            static_displacement_m: local_d + static_node_m,
        })
    }

    /// The full curve F_c(d) the series stands for.
    pub fn curve(&self) -> &ForceDisplacement {
        &self.curve
    }

    /// The contact element's curve, F_local(d_local).
    pub fn local_curve(&self) -> &ForceDisplacement {
        &self.local
    }

    /// K_h in N/m.
    pub fn ground_stiffness_n_per_m(&self) -> f64 {
        self.ground_stiffness_n_per_m
    }

    /// C in N s/m.
    pub fn dashpot_ns_per_m(&self) -> f64 {
        self.dashpot_ns_per_m
    }

    /// ΔM in kg.
    pub fn node_mass_kg(&self) -> f64 {
        self.node_mass_kg
    }

    /// Tangent stiffness of the series at the static point, in N/m (the curve's, up to the
    /// local curve's interpolation).
    pub fn static_stiffness_n_per_m(&self) -> f64 {
        let k_local = self
            .local
            .stiffness_at(self.static_displacement_m - self.static_node_m);
        1.0 / (1.0 / k_local + 1.0 / self.ground_stiffness_n_per_m)
    }

    fn massless(&self) -> bool {
        self.node_mass_kg == 0.0
    }

    /// The node's velocity: its state when it has mass, else from the first-order law.
    fn node_velocity(&self, x_m: f64, own: &[f64]) -> f64 {
        if self.massless() {
            (self.local.force_at(x_m - own[0]) - self.ground_stiffness_n_per_m * own[0])
                / self.dashpot_ns_per_m
        } else {
            own[1]
        }
    }

    /// The stiffest piece of the local curve, in N/m.
    fn stiffest_local_n_per_m(&self) -> f64 {
        let (d, f) = (self.local.displacement_m(), self.local.force_n());
        (1..d.len())
            .map(|k| (f[k] - f[k - 1]) / (d[k] - d[k - 1]))
            .fold(0.0, f64::max)
    }
}

/// The curve with the ground's compliance removed: points (d − F/K_h, F) on a fine
/// subdivision of each piece; refused where d − F/K_h stops increasing (the curve's tangent
/// reaches K_h).
fn local_curve(curve: &ForceDisplacement, k_h: f64) -> Result<ForceDisplacement> {
    let d = curve.displacement_m();
    let mut local_d = vec![0.0];
    let mut local_f = vec![0.0];
    for k in 1..d.len() {
        for j in 1..=POINTS_PER_PIECE {
            let dk = d[k - 1] + (d[k] - d[k - 1]) * j as f64 / POINTS_PER_PIECE as f64;
            let f = curve.force_at(dk);
            let dl = dk - f / k_h;
            let previous = *local_d.last().unwrap_or(&0.0);
            if dl <= previous {
                return Err(Error::invalid(
                    "force-displacement curve",
                    format!(
                        "tangent stiffness {} N/m near {} kN",
                        number_text(curve.stiffness_at(dk)),
                        number_text(f / 1e3)
                    ),
                    &format!(
                        "a tangent below the flat-punch stiffness K_h = {} N/m at every load \
                         (the contact in series with the ground would have a negative \
                         compliance: refine the grid or use the Winkler model)",
                        number_text(k_h)
                    ),
                ));
            }
            local_d.push(dl);
            local_f.push(f);
        }
    }
    ForceDisplacement::new(local_d, local_f, vec![])
}

impl Support for SeriesGround {
    fn support_dimension(&self) -> usize {
        if self.massless() { 1 } else { 2 }
    }

    fn support_static_force_n(&self) -> f64 {
        self.static_force_n
    }

    fn plate_static_displacement_m(&self) -> f64 {
        self.static_displacement_m
    }

    fn support_static_state(&self) -> Vec<f64> {
        if self.massless() {
            vec![self.static_node_m]
        } else {
            vec![self.static_node_m, 0.0]
        }
    }

    fn push_on_plate(&self, x_m: f64, _v: f64, own: &[f64], own_rate: &mut [f64]) -> PlatePush {
        let u = own[0];
        let f = self.local.force_at(x_m - u);
        let spring = self.ground_stiffness_n_per_m * u;
        if self.massless() {
            own_rate[0] = (f - spring) / self.dashpot_ns_per_m;
        } else {
            own_rate[0] = own[1];
            own_rate[1] = (f - spring - self.dashpot_ns_per_m * own[1]) / self.node_mass_kg;
        }
        PlatePush {
            contact_n: f,
            dashpot_n: 0.0,
        }
    }

    fn support_contact(&self, x_m: f64, own: &[f64]) -> Contact {
        let d = x_m - own[0];
        Contact {
            force_n: self.local.force_at(d),
            separation_m: -d,
        }
    }

    fn ground_force_n(&self, x_m: f64, _v: f64, own: &[f64]) -> f64 {
        self.ground_stiffness_n_per_m * own[0]
            + self.dashpot_ns_per_m * self.node_velocity(x_m, own)
    }

    fn support_fastest_rate_per_s(&self, mass_kg: f64, stiffness: f64, damping: f64) -> f64 {
        let k_local = self.stiffest_local_n_per_m();
        let plate = damping / mass_kg + ((k_local + stiffness) / mass_kg).sqrt();
        let node_stiffness = k_local + self.ground_stiffness_n_per_m;
        let node = if self.massless() {
            node_stiffness / self.dashpot_ns_per_m
        } else {
            self.dashpot_ns_per_m / self.node_mass_kg + (node_stiffness / self.node_mass_kg).sqrt()
        };
        plate.max(node)
    }

    fn support_stored_energy_j(&self, x_m: f64, own: &[f64]) -> f64 {
        let u = own[0];
        let kinetic = if self.massless() {
            0.0
        } else {
            0.5 * self.node_mass_kg * own[1] * own[1]
        };
        self.local_energy.energy_at_j(&self.local, x_m - u)
            + 0.5 * self.ground_stiffness_n_per_m * u * u
            + kinetic
    }

    fn support_dissipated_power_w(&self, x_m: f64, _v: f64, own: &[f64]) -> f64 {
        let w = self.node_velocity(x_m, own);
        self.dashpot_ns_per_m * w * w
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn curve() -> ForceDisplacement {
        // F = a d^1.5 up to 2 mm: stiffening, its tangent 3.2e8 N/m at the end.
        let d: Vec<f64> = (0..=40).map(|k| k as f64 * 5e-5).collect();
        let a = 3.2e8 / (1.5 * (2e-3_f64).sqrt());
        let f = d.iter().map(|d| a * d.powf(1.5)).collect();
        ForceDisplacement::new(d, f, vec![]).unwrap()
    }

    #[test]
    fn the_series_carries_the_curve_statically() {
        let c = curve();
        let s = SeriesGround::new(&c, 6e8, 1.5e6, 0.0, 2e5).unwrap();
        let xs = s.plate_static_displacement_m();
        assert!((xs / c.displacement_at(2e5) - 1.0).abs() < 1e-6, "{xs}");
        let k = s.static_stiffness_n_per_m();
        let exact = c.stiffness_at(c.displacement_at(2e5));
        assert!((k / exact - 1.0).abs() < 1e-3, "{k} vs {exact}");
        let mut rate = [0.0];
        let push = s.push_on_plate(xs, 0.0, &s.support_static_state(), &mut rate);
        assert!((push.contact_n / 2e5 - 1.0).abs() < 1e-9);
        assert!(rate[0].abs() < 1e-9);
    }

    #[test]
    fn a_curve_as_stiff_as_the_ground_is_refused_with_the_numbers() {
        let err = SeriesGround::new(&curve(), 2e8, 1.5e6, 0.0, 2e5)
            .unwrap_err()
            .to_string();
        assert!(err.contains("K_h = 200000000"), "{err}");
        assert!(err.contains("tangent stiffness"), "{err}");
    }
}
