//! The quasistatic contact of a rigid flat plate on a rough elastic half-space
//! (docs/model.md#quasistatic-contact-solver).

pub mod convolution;
mod curve;
mod force_displacement;
pub mod kernel;
pub mod power_law;
mod solver;

pub use curve::{
    CURVE_STEPS_RANGE, CurveOptions, CurveRun, DisplacementRun, LevelStats, check_steps,
    compute_curve, forces_at_displacements,
};
pub use force_displacement::ForceDisplacement;
pub use solver::{ContactSolver, Preconditioner, SolveReport, Tolerance};
