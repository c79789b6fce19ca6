//! The ground-force controller (docs/model.md#the-ground-force-controller): open loop, the
//! actuator force is the pilot times the level; under ground-force control it is
//! F_a = A(t) w(t) sin(2π φ(t) + ψ(t)), with A driven so that the weighted sum's fundamental
//! reaches level × F_max and ψ so that the reference's fundamental is in phase with the pilot.
//! The full vibrator only: the plate-only model has no reaction mass to push against.
//!
//! Its choices and their ranges are [`spec`] ([`ControlSpec`]); the demodulation of the
//! fundamental along the sweep phase is [`demodulate`], the discrete loop [`actuator`].

pub mod actuator;
pub mod demodulate;
mod report;
pub mod spec;

pub use report::{ControlReport, SETTLED_AMPLITUDE_ERROR, SETTLED_PHASE_ERROR_DEG};
pub use spec::{
    ACTUATOR_FORCE_LIMIT_RANGE_N, AMPLITUDE_TIME_CONSTANT_RANGE_S, ControlKind, ControlSpec,
    DEFAULT_ACTUATOR_FORCE_LIMIT_N, DEFAULT_AMPLITUDE_TIME_CONSTANT_S,
    DEFAULT_PHASE_TIME_CONSTANT_S, PHASE_TIME_CONSTANT_RANGE_S, PhaseReference,
};
