//! Vibrator dynamics (docs/model.md#the-sweep, docs/model.md#single-nonlinear-spring,
//! docs/model.md#winkler-multispring): the drive sweep, the base plate on one nonlinear contact
//! spring or on a fitted Winkler multispring, integrated through the sweep at one drive level.
//!
//! Every model starts from its static equilibrium under the hold-down force, is integrated by
//! the fixed-step RK4 of [`integrator`] with the output on the sweep's sample grid, and reports
//! whether, when, for how long and by how much the plate lost contact ([`Decoupling`]; [`run`] holds the run of any contact model through a sweep).

pub mod files;
pub mod integrator;
mod run;
pub mod single_spring;
pub mod sweep;
pub mod winkler;

pub use run::{
    AutoDamping, Contact, ContactModel, DEFAULT_STEPS_PER_SAMPLE, Decoupling, LevelRun,
    MAX_STEPS_PER_SAMPLE, PLATE_MASS_RANGE_KG, REACTION_MASS_RANGE_KG, RunOptions,
    STEPS_PER_SAMPLE_RANGE, decouples, run_level, smallest_keeping_contact,
};
pub use single_spring::SingleSpring;
pub use sweep::{Drive, Sweep, SweepSpec, validate_levels};
pub use winkler::{Unit, Winkler, WinklerFit, WinklerFitOptions};
