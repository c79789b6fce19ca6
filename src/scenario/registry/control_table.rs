//! The ground-force controller's parameters (docs/model.md#the-ground-force-controller), shown
//! in the Vibrator group after the full vibrator's bodies; they apply to the full vibrator
//! only, the loop's numbers only under ground-force control. Every range is the controller's
//! own constant.

use super::spec::{ParamKind, ParamSpec};
use super::vibrator_table::is_full;
use crate::dynamics::controller::{
    ACTUATOR_FORCE_LIMIT_RANGE_N, AMPLITUDE_TIME_CONSTANT_RANGE_S, PHASE_TIME_CONSTANT_RANGE_S,
};
use crate::dynamics::{ControlKind, PhaseReference};
use crate::scenario::data::Scenario;

const CONTROL_KINDS: &[&str] = &["open loop", "ground force"];
const PHASE_REFERENCES: &[&str] = &["reaction mass", "weighted sum"];

fn is_controlled(s: &Scenario) -> bool {
    is_full(s) && s.vibrator.control == ControlKind::GroundForce
}

/// Inserted after the full vibrator's parameters.
pub(super) static CONTROL_PARAMS: &[ParamSpec] = &[
    ParamSpec {
        key: "vibrator.control",
        group: "Vibrator",
        label: "control",
        unit: "",
        scale: 1.0,
        min: 0.0,
        max: 1.0,
        step: 1.0,
        kind: ParamKind::Choice(CONTROL_KINDS),
        help: "open loop: the actuator force is the pilot sweep times the level, whatever the ground does (the paper's drive). ground force: a controller demodulates the fundamental along the sweep and adjusts the actuator's amplitude until the weighted-sum ground force reaches level x F_max, and its phase until the reference is in phase with the pilot (as in the field). Watch the resonance peak of the ground force flatten, and the actuator work harder near it.",
        get: |s| match s.vibrator.control {
            ControlKind::OpenLoop => 0.0,
            ControlKind::GroundForce => 1.0,
        },
        set: |s, v| {
            s.vibrator.control = if v >= 0.5 {
                ControlKind::GroundForce
            } else {
                ControlKind::OpenLoop
            }
        },
        applies: is_full,
    },
    ParamSpec {
        key: "vibrator.phase_reference",
        group: "Vibrator",
        label: "phase lock",
        unit: "",
        scale: 1.0,
        min: 0.0,
        max: 1.0,
        step: 1.0,
        kind: ParamKind::Choice(PHASE_REFERENCES),
        help: "Whose fundamental the phase loop locks to the pilot. reaction mass: the total driving force -Mr ar (as at Devine); the ground force's phase then still turns through the plate resonance. weighted sum: the ground-force estimate -(Mr ar + Mb ab) itself, so the force into the ground stays in phase with the pilot.",
        get: |s| match s.vibrator.phase_reference {
            PhaseReference::ReactionMass => 0.0,
            PhaseReference::WeightedSum => 1.0,
        },
        set: |s, v| {
            s.vibrator.phase_reference = if v >= 0.5 {
                PhaseReference::WeightedSum
            } else {
                PhaseReference::ReactionMass
            }
        },
        applies: is_controlled,
    },
    ParamSpec {
        key: "vibrator.amplitude_time_constant_s",
        group: "Vibrator",
        label: "amplitude loop",
        unit: "ms",
        scale: 1e-3,
        min: AMPLITUDE_TIME_CONSTANT_RANGE_S[0] * 1e3,
        max: AMPLITUDE_TIME_CONSTANT_RANGE_S[1] * 1e3,
        step: 10.0,
        kind: ParamKind::Continuous,
        help: "Time constant of the amplitude loop: how fast the actuator amplitude follows the ground force's shortfall (integral action on its logarithm). Shorter follows the sweep through the resonance more closely; longer lags, so the ground-force error grows where the ground's response changes fastest.",
        get: |s| s.vibrator.amplitude_time_constant_s,
        set: |s, v| s.vibrator.amplitude_time_constant_s = v,
        applies: is_controlled,
    },
    ParamSpec {
        key: "vibrator.phase_time_constant_s",
        group: "Vibrator",
        label: "phase loop",
        unit: "ms",
        scale: 1e-3,
        min: PHASE_TIME_CONSTANT_RANGE_S[0] * 1e3,
        max: PHASE_TIME_CONSTANT_RANGE_S[1] * 1e3,
        step: 10.0,
        kind: ParamKind::Continuous,
        help: "Time constant of the phase loop: how fast the phase correction cancels the reference's phase error to the pilot. Through the resonance the ground's phase turns quickly; a slow loop leaves a phase error there.",
        get: |s| s.vibrator.phase_time_constant_s,
        set: |s, v| s.vibrator.phase_time_constant_s = v,
        applies: is_controlled,
    },
    ParamSpec {
        key: "vibrator.actuator_force_limit_n",
        group: "Vibrator",
        label: "actuator limit",
        unit: "kN",
        scale: 1e3,
        min: ACTUATOR_FORCE_LIMIT_RANGE_N[0] * 1e-3,
        max: ACTUATOR_FORCE_LIMIT_RANGE_N[1] * 1e-3,
        step: 10.0,
        kind: ParamKind::Continuous,
        help: "The largest force the actuator can make; the controller's command is clipped there. Where the ground needs more than this to reach the target (off resonance, on soft ground), the target is not reached and the run says so.",
        get: |s| s.vibrator.actuator_force_limit_n,
        set: |s, v| s.vibrator.actuator_force_limit_n = v,
        applies: is_controlled,
    },
];
