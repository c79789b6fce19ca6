//! The controller's choices, their ranges and defaults (docs/model.md#the-ground-force-controller).

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result, require_in_range};

/// Valid amplitude-loop time constants τ_A, in s.
pub const AMPLITUDE_TIME_CONSTANT_RANGE_S: [f64; 2] = [0.005, 5.0];
/// Valid phase-loop time constants τ_φ, in s.
pub const PHASE_TIME_CONSTANT_RANGE_S: [f64; 2] = [0.005, 5.0];
/// Valid actuator force limits, in N (a 20,000 lbf mini-vibrator to twice the largest
/// 80,000 lbf class).
pub const ACTUATOR_FORCE_LIMIT_RANGE_N: [f64; 2] = [10e3, 1e6];

/// Default amplitude-loop time constant τ_A, in s (a class estimate:
/// docs/model.md#the-ground-force-controller).
pub const DEFAULT_AMPLITUDE_TIME_CONSTANT_S: f64 = 0.01;
/// Default phase-loop time constant τ_φ, in s (a class estimate).
pub const DEFAULT_PHASE_TIME_CONSTANT_S: f64 = 0.01;
/// Default actuator force limit, in N: 1.2 × the reference drive's F_max of 275 kN, the
/// headroom the amplitude loop has above the open-loop force (a class estimate).
pub const DEFAULT_ACTUATOR_FORCE_LIMIT_N: f64 = 330e3;

/// How the actuator force is made.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum ControlKind {
    /// The pilot times the level, F_a = L F_max w(t) sin(2π φ(t)) (the paper's drive).
    #[default]
    OpenLoop,
    /// The weighted sum's fundamental held at L F_max, the reference's phase locked to the
    /// pilot's.
    GroundForce,
}

/// Whose fundamental the phase loop locks to the pilot.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum PhaseReference {
    /// The reaction mass's: the total driving force −M_r ẍ_r (as at Devine).
    #[default]
    ReactionMass,
    /// The weighted sum's, −(M_r ẍ_r + M_b ẍ_b).
    WeightedSum,
}

/// The controller's choices.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ControlSpec {
    /// Open loop or ground-force control.
    pub kind: ControlKind,
    /// The phase loop's reference.
    pub phase_reference: PhaseReference,
    /// Amplitude-loop time constant τ_A in s.
    pub amplitude_time_constant_s: f64,
    /// Phase-loop time constant τ_φ in s.
    pub phase_time_constant_s: f64,
    /// Largest actuator force |F_a| in N; a larger command is clipped.
    pub actuator_force_limit_n: f64,
}

impl Default for ControlSpec {
    fn default() -> Self {
        ControlSpec::open_loop()
    }
}

impl ControlSpec {
    /// The paper's drive: no loop.
    pub fn open_loop() -> Self {
        ControlSpec {
            kind: ControlKind::OpenLoop,
            ..ControlSpec::ground_force(PhaseReference::ReactionMass)
        }
    }

    /// Ground-force control with the default time constants and limit.
    pub fn ground_force(phase_reference: PhaseReference) -> Self {
        ControlSpec {
            kind: ControlKind::GroundForce,
            phase_reference,
            amplitude_time_constant_s: DEFAULT_AMPLITUDE_TIME_CONSTANT_S,
            phase_time_constant_s: DEFAULT_PHASE_TIME_CONSTANT_S,
            actuator_force_limit_n: DEFAULT_ACTUATOR_FORCE_LIMIT_N,
        }
    }

    /// Whether a loop runs.
    pub fn is_closed(&self) -> bool {
        self.kind == ControlKind::GroundForce
    }

    /// Check the loop's numbers against [`AMPLITUDE_TIME_CONSTANT_RANGE_S`],
    /// [`PHASE_TIME_CONSTANT_RANGE_S`] and [`ACTUATOR_FORCE_LIMIT_RANGE_N`] (open loop uses
    /// none of them and is always valid).
    pub fn validate(&self) -> Result<()> {
        if !self.is_closed() {
            return Ok(());
        }
        for (name, value, [low, high]) in [
            (
                "vibrator.amplitude_time_constant_s",
                self.amplitude_time_constant_s,
                AMPLITUDE_TIME_CONSTANT_RANGE_S,
            ),
            (
                "vibrator.phase_time_constant_s",
                self.phase_time_constant_s,
                PHASE_TIME_CONSTANT_RANGE_S,
            ),
            (
                "vibrator.actuator_force_limit_n",
                self.actuator_force_limit_n,
                ACTUATOR_FORCE_LIMIT_RANGE_N,
            ),
        ] {
            require_in_range(name, value, low, high)?;
        }
        Ok(())
    }

    /// The refusal of a loop on a model without a reaction mass.
    pub fn plate_only_error() -> Error {
        Error::invalid(
            "vibrator.control",
            "GroundForce",
            "OpenLoop for the plate-only model: the ground-force controller needs the full \
             vibrator's reaction mass (vibrator.kind = Full)",
        )
    }
}
