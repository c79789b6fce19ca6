//! The quasistatic contact of a rigid flat plate on a rough elastic half-space
//! (docs/model.md#quasistatic-contact-solver).

pub mod convolution;
mod curve;
mod force_displacement;
pub mod kernel;
pub mod power_law;
mod solver;

pub use curve::{
    CURVE_STEPS_RANGE, CurveOptions, CurvePlan, CurveRun, DisplacementRun, LevelStats, check_steps,
    compute_curve, forces_at_displacements, plan_curve, planning_spacing_m, solve_planned,
};
pub use force_displacement::ForceDisplacement;
pub use solver::{ContactSolver, Preconditioner, SolveReport, StopBounds, Tolerance};
