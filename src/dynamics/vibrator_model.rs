//! The full vibrator (or the plate alone on the series ground) on each kind of support, as
//! one type the pipeline stores and runs (docs/model.md#the-full-vibrator).

use super::energy::{EnergyBalance, energy_balance};
use super::series::SeriesGround;
use super::support::Support;
use super::vibrator::{Bodies, Vibrator};
use super::{AutoDamping, Drive, LevelRun, RunOptions, SingleSpring, Winkler, run_level};
use crate::error::Result;
use crate::monitor::Monitor;

/// The bodies on one of the supports.
#[derive(Debug, Clone, PartialEq)]
pub enum VibratorModel {
    /// On the single spring (with the paper's dashpot c ẋ on the plate).
    Spring(Vibrator<SingleSpring>),
    /// On the single spring in series with the ground impedance (radiation damping).
    Series(Vibrator<SeriesGround>),
    /// On the Winkler units.
    Units(Vibrator<Winkler>),
}

impl VibratorModel {
    /// The bodies.
    pub fn bodies(&self) -> &Bodies {
        match self {
            VibratorModel::Spring(m) => m.bodies(),
            VibratorModel::Series(m) => m.bodies(),
            VibratorModel::Units(m) => m.bodies(),
        }
    }

    /// Static plate displacement x_s in m.
    pub fn static_displacement_m(&self) -> f64 {
        match self {
            VibratorModel::Spring(m) => m.support().plate_static_displacement_m(),
            VibratorModel::Series(m) => m.support().plate_static_displacement_m(),
            VibratorModel::Units(m) => m.support().plate_static_displacement_m(),
        }
    }

    /// Number of contact units (1 for a single spring).
    pub fn unit_count(&self) -> usize {
        match self {
            VibratorModel::Units(m) => m.support().unit_count(),
            _ => 1,
        }
    }

    /// Run one drive level.
    pub fn run_level(
        &self,
        drive: &Drive,
        options: &RunOptions,
        monitor: &Monitor,
    ) -> Result<LevelRun> {
        match self {
            VibratorModel::Spring(m) => run_level(m, drive, options, monitor),
            VibratorModel::Series(m) => run_level(m, drive, options, monitor),
            VibratorModel::Units(m) => run_level(m, drive, options, monitor),
        }
    }

    /// The energy balance of one drive level (docs/model.md#energy-audit).
    pub fn energy_balance(&self, drive: &Drive, options: &RunOptions) -> Result<EnergyBalance> {
        match self {
            VibratorModel::Spring(m) => energy_balance(m, drive, options),
            VibratorModel::Series(m) => energy_balance(m, drive, options),
            VibratorModel::Units(m) => energy_balance(m, drive, options),
        }
    }

    /// The model with the paper's damping given: c in N s/m on a single spring, a ground
    /// damping ratio on the Winkler units (the series ground keeps its radiation dashpot).
    pub fn with_damping(&self, value: f64) -> Result<Self> {
        Ok(match self {
            VibratorModel::Spring(m) => {
                VibratorModel::Spring(m.with_support(m.support().with_damping(value)?)?)
            }
            VibratorModel::Series(m) => VibratorModel::Series(m.clone()),
            VibratorModel::Units(m) => {
                VibratorModel::Units(m.with_support(m.support().with_damping_ratio(value)?)?)
            }
        })
    }

    /// The paper's automatic damping found on the whole model under `drive`: the smallest c
    /// (single spring) or ground damping ratio (Winkler) that keeps contact; `None` for the
    /// series ground, whose damping is the radiation dashpot.
    pub fn auto_damping(
        &self,
        drive: &Drive,
        options: &RunOptions,
        monitor: &Monitor,
    ) -> Result<Option<AutoDamping>> {
        match self {
            VibratorModel::Spring(m) => {
                let mount = |s: SingleSpring| Vibrator {
                    bodies: *m.bodies(),
                    support: s,
                };
                m.support()
                    .auto_damping_under(mount, drive, options, monitor)
                    .map(Some)
            }
            VibratorModel::Units(m) => {
                let mount = |w: Winkler| Vibrator {
                    bodies: *m.bodies(),
                    support: w,
                };
                m.support()
                    .auto_damping_ratio_under(mount, drive, options, monitor)
                    .map(Some)
            }
            VibratorModel::Series(_) => Ok(None),
        }
    }
}
