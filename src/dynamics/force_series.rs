//! The forces a run records beside the plate's motion (docs/model.md#forces): the force into
//! the deeper ground, the weighted-sum estimate of the ground force, and the motion of the
//! reaction mass and the vehicle.

/// The forces and body motions of one instant, as a model reports them.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ForceSample {
    /// Force into the deeper ground, in N: through the Winkler ground springs and dampers,
    /// Σ (k_g y_i + c_g ẏ_i); through the series ground K_h u + C u̇; the contact force where
    /// the model has no ground of its own.
    pub ground_force_n: f64,
    /// The weighted sum −(M_r ẍ_r + M_b ẍ_b), in N (plate only: −M_b ẍ_b).
    pub weighted_sum_force_n: f64,
    /// Reaction-mass stroke x_r − x_b from its static position, in m (0 without one).
    pub reaction_stroke_m: f64,
    /// Vehicle displacement from its static position, in m (0 without one).
    pub vehicle_displacement_m: f64,
    /// Dynamic part of the isolation force S_iso − W_v on the plate, in N (0 without air bags).
    pub isolation_force_n: f64,
}

/// The recorded [`ForceSample`]s of a run, one series per field, on the run's sample grid.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ForceSeries {
    /// Force into the deeper ground, in N.
    pub ground_force_n: Vec<f64>,
    /// Weighted-sum ground force, in N.
    pub weighted_sum_force_n: Vec<f64>,
    /// Reaction-mass stroke from its static position, in m.
    pub reaction_stroke_m: Vec<f64>,
    /// Vehicle displacement from its static position, in m.
    pub vehicle_displacement_m: Vec<f64>,
    /// Dynamic isolation force on the plate, in N.
    pub isolation_force_n: Vec<f64>,
}

impl ForceSeries {
    /// Empty series with room for `samples`.
    pub fn with_capacity(samples: usize) -> Self {
        let v = || Vec::with_capacity(samples);
        ForceSeries {
            ground_force_n: v(),
            weighted_sum_force_n: v(),
            reaction_stroke_m: v(),
            vehicle_displacement_m: v(),
            isolation_force_n: v(),
        }
    }

    /// Append one sample.
    pub fn push(&mut self, s: ForceSample) {
        self.ground_force_n.push(s.ground_force_n);
        self.weighted_sum_force_n.push(s.weighted_sum_force_n);
        self.reaction_stroke_m.push(s.reaction_stroke_m);
        self.vehicle_displacement_m.push(s.vehicle_displacement_m);
        self.isolation_force_n.push(s.isolation_force_n);
    }
}
