//! Vibrator dynamics (docs/model.md#the-sweep, docs/model.md#single-nonlinear-spring,
//! docs/model.md#winkler-multispring): the drive sweep, the base plate on one nonlinear contact
//! spring or on a fitted Winkler multispring, integrated through the sweep at one drive level.
//!
//! Every model starts from its static equilibrium under the hold-down force, is integrated by
//! the fixed-step RK4 of [`integrator`] with the output on the sweep's sample grid, and reports
//! whether, when, for how long and by how much the plate lost contact ([`Decoupling`]; [`run`] holds the run of any contact model through a sweep).
//!
//! Beyond the paper (docs/model.md#ground-impedance, docs/model.md#the-full-vibrator): the
//! ground impedance from the soil ([`ground`]), the single spring in series with it
//! ([`series`]), the reaction mass and the vehicle above the plate on any [`Support`]
//! ([`vibrator`]), the recorded forces and their differences ([`forces`]) and the energy
//! audit ([`energy`]).

pub mod controller;
pub mod energy;
pub mod files;
pub mod force_series;
pub mod forces;
pub mod ground;
pub mod integrator;
mod run;
pub mod series;
pub mod single_spring;
pub mod support;
pub mod sweep;
pub mod vibrator;
mod vibrator_model;
pub mod winkler;

pub use controller::{ControlKind, ControlSpec, PhaseReference};
pub use energy::{EnergyBalance, EnergyModel, energy_balance};
pub use force_series::{ForceSample, ForceSeries};
pub use forces::{ForceDifferences, LevelForces, STROKE_LIMIT_RANGE_M, level_forces};
pub use ground::{GroundImpedance, Radiation};
pub use run::{
    AutoDamping, Contact, ContactModel, DEFAULT_STEPS_PER_SAMPLE, Decoupling, LevelRun,
    MAX_STEPS_PER_SAMPLE, PLATE_MASS_RANGE_KG, REACTION_MASS_RANGE_KG, RunOptions,
    STEPS_PER_SAMPLE_RANGE, decouples, run_level, smallest_keeping_contact,
};
pub use series::SeriesGround;
pub use single_spring::SingleSpring;
pub use support::{PlatePush, Support};
pub use sweep::{Drive, Sweep, SweepSpec, validate_levels};
pub use vibrator::{Attached, Bodies, FullVibratorSpec, HoldDown, Vibrator};
pub use vibrator_model::VibratorModel;
pub use winkler::{Unit, Winkler, WinklerFit, WinklerFitOptions};
