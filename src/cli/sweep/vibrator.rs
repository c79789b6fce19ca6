//! The full vibrator's and the ground's options of `sweep` and `winkler`
//! (docs/model.md#the-full-vibrator, docs/model.md#ground-impedance), and the `--forces` CSV.

use std::io::Write;
use std::path::Path;

use anyhow::Result;
use clap::{Args, ValueEnum};
use vibrocontact::dynamics::{ControlKind, HoldDown, LevelRun, PhaseReference, Sweep};
use vibrocontact::scenario::{GroundDamping, Scenario, VibratorKind};
use vibrocontact::spectra::force_spectra;

use crate::cli::common::{registry_value, write_output};

/// Which bodies stand on the contact, as the command line names them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum VibratorArg {
    /// The paper's base plate alone under a constant hold-down force.
    Plate,
    /// Plate, reaction mass and hold-down (vehicle on air bags or a constant force).
    Full,
}

/// The hold-down, as the command line names it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum HoldDownArg {
    /// The vehicle on isolation air bags.
    AirBags,
    /// The vehicle's weight as a constant force.
    ConstantForce,
}

/// Where the damping comes from, as the command line names it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum GroundDampingArg {
    /// The paper's: --damping-ratio / --damping-ns-per-m (a value or auto).
    Calibrated,
    /// Radiation into the half-space, Lysmer's analog.
    Radiation,
    /// Radiation by Wolf's cone, with its trapped mass.
    RadiationCone,
}

/// How the actuator force is made, as the command line names it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ControlArg {
    /// The pilot times the level (the paper's drive).
    OpenLoop,
    /// The ground-force controller: the weighted sum held at level x F_max.
    GroundForce,
}

/// The phase loop's reference, as the command line names it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum PhaseReferenceArg {
    /// The reaction mass's total driving force -Mr ar (as at Devine).
    ReactionMass,
    /// The weighted sum -(Mr ar + Mb ab).
    WeightedSum,
}

/// The vibrator's and the ground's options.
#[derive(Debug, Clone, Args)]
pub struct VibratorArgs {
    /// Plate only (the paper's) or the full vibrator [default: the preset's]
    #[arg(long, value_enum)]
    pub vibrator: Option<VibratorArg>,
    /// Full vibrator: the hold-down [default: the preset's, air bags]
    #[arg(long, value_enum)]
    pub hold_down: Option<HoldDownArg>,
    /// Where the damping comes from [default: the preset's, calibrated]
    #[arg(long, value_enum)]
    pub ground_damping: Option<GroundDampingArg>,
    /// Soil density, in kg/m3 (ground impedance)
    #[arg(long, allow_hyphen_values = true, value_name = "RHO", value_parser = registry_value("ground.density_kg_per_m3", "kg/m3", 1.0))]
    pub soil_density_kg_per_m3: Option<f64>,
    /// Reaction mass, in kg
    #[arg(long, allow_hyphen_values = true, value_name = "M", value_parser = registry_value("vibrator.reaction_mass_kg", "kg", 1.0))]
    pub reaction_mass_kg: Option<f64>,
    /// Full vibrator with air bags: the vehicle's bounce frequency, in Hz
    #[arg(long, allow_hyphen_values = true, value_name = "F", value_parser = registry_value("vibrator.vehicle_bounce_hz", "Hz", 1.0))]
    pub vehicle_bounce_hz: Option<f64>,
    /// Full vibrator with air bags: the air bags' damping ratio
    #[arg(long, allow_hyphen_values = true, value_name = "ZETA", value_parser = registry_value("vibrator.isolation_damping_ratio", "", 1.0))]
    pub isolation_damping_ratio: Option<f64>,
    /// Full vibrator: the reaction mass's centring frequency, in Hz
    #[arg(long, allow_hyphen_values = true, value_name = "F", value_parser = registry_value("vibrator.centring_frequency_hz", "Hz", 1.0))]
    pub centring_frequency_hz: Option<f64>,
    /// Full vibrator: the centring support's damping ratio
    #[arg(long, allow_hyphen_values = true, value_name = "ZETA", value_parser = registry_value("vibrator.centring_damping_ratio", "", 1.0))]
    pub centring_damping_ratio: Option<f64>,
    /// Full vibrator: the reaction-mass stroke limit (half the actuator stroke), in mm
    #[arg(long, allow_hyphen_values = true, value_name = "S", value_parser = registry_value("vibrator.stroke_limit_m", "mm", 1e-3))]
    pub stroke_limit_mm: Option<f64>,
    /// Full vibrator: open loop or the ground-force controller [default: the preset's, open
    /// loop]
    #[arg(long, value_enum)]
    pub control: Option<ControlArg>,
    /// Ground-force control: whose phase is locked to the pilot [default: the preset's,
    /// reaction mass]
    #[arg(long, value_enum)]
    pub phase_reference: Option<PhaseReferenceArg>,
    /// Ground-force control: the amplitude loop's time constant, in s
    #[arg(long, allow_hyphen_values = true, value_name = "TAU", value_parser = registry_value("vibrator.amplitude_time_constant_s", "s", 1.0))]
    pub amplitude_time_constant_s: Option<f64>,
    /// Ground-force control: the phase loop's time constant, in s
    #[arg(long, allow_hyphen_values = true, value_name = "TAU", value_parser = registry_value("vibrator.phase_time_constant_s", "s", 1.0))]
    pub phase_time_constant_s: Option<f64>,
    /// Ground-force control: the actuator force limit, in N
    #[arg(long, allow_hyphen_values = true, value_name = "F", value_parser = registry_value("vibrator.actuator_force_limit_n", "N", 1.0))]
    pub actuator_force_limit_n: Option<f64>,
}

impl VibratorArgs {
    /// Apply the options to `scenario`.
    pub fn apply(&self, scenario: &mut Scenario) {
        let v = &mut scenario.vibrator;
        if let Some(kind) = self.vibrator {
            v.kind = match kind {
                VibratorArg::Plate => VibratorKind::PlateOnly,
                VibratorArg::Full => VibratorKind::Full,
            };
        }
        if let Some(h) = self.hold_down {
            v.hold_down = match h {
                HoldDownArg::AirBags => HoldDown::AirBags,
                HoldDownArg::ConstantForce => HoldDown::ConstantForce,
            };
        }
        if let Some(c) = self.control {
            v.control = match c {
                ControlArg::OpenLoop => ControlKind::OpenLoop,
                ControlArg::GroundForce => ControlKind::GroundForce,
            };
        }
        if let Some(r) = self.phase_reference {
            v.phase_reference = match r {
                PhaseReferenceArg::ReactionMass => PhaseReference::ReactionMass,
                PhaseReferenceArg::WeightedSum => PhaseReference::WeightedSum,
            };
        }
        let set = |target: &mut f64, value: Option<f64>| {
            if let Some(value) = value {
                *target = value;
            }
        };
        set(&mut v.reaction_mass_kg, self.reaction_mass_kg);
        set(&mut v.vehicle_bounce_hz, self.vehicle_bounce_hz);
        set(&mut v.isolation_damping_ratio, self.isolation_damping_ratio);
        set(&mut v.centring_frequency_hz, self.centring_frequency_hz);
        set(&mut v.centring_damping_ratio, self.centring_damping_ratio);
        set(
            &mut v.amplitude_time_constant_s,
            self.amplitude_time_constant_s,
        );
        set(&mut v.phase_time_constant_s, self.phase_time_constant_s);
        set(&mut v.actuator_force_limit_n, self.actuator_force_limit_n);
        set(
            &mut v.stroke_limit_m,
            self.stroke_limit_mm.map(|mm| mm * 1e-3),
        );
        set(
            &mut scenario.ground.density_kg_per_m3,
            self.soil_density_kg_per_m3,
        );
        if let Some(d) = self.ground_damping {
            scenario.ground.damping = match d {
                GroundDampingArg::Calibrated => GroundDamping::Calibrated,
                GroundDampingArg::Radiation => GroundDamping::Radiation,
                GroundDampingArg::RadiationCone => GroundDamping::RadiationCone,
            };
        }
    }
}

/// The scenario's parameter names in errors, as the options that set them.
pub const OPTION_NAMES: [(&str, &str); 13] = [
    (
        "vibrator.amplitude_time_constant_s",
        "--amplitude-time-constant-s",
    ),
    ("vibrator.phase_time_constant_s", "--phase-time-constant-s"),
    (
        "vibrator.actuator_force_limit_n",
        "--actuator-force-limit-n",
    ),
    ("vibrator.phase_reference", "--phase-reference"),
    ("vibrator.control", "--control"),
    ("ground.density_kg_per_m3", "--soil-density-kg-per-m3"),
    ("vibrator.reaction_mass_kg", "--reaction-mass-kg"),
    ("vibrator.vehicle_bounce_hz", "--vehicle-bounce-hz"),
    (
        "vibrator.isolation_damping_ratio",
        "--isolation-damping-ratio",
    ),
    ("vibrator.centring_frequency_hz", "--centring-frequency-hz"),
    (
        "vibrator.centring_damping_ratio",
        "--centring-damping-ratio",
    ),
    (
        "vibrator.stroke_limit_m",
        "--stroke-limit-mm (given in m here)",
    ),
    ("vibrator.kind", "--vibrator"),
];

/// The CSV header of `--forces`.
pub const FORCES_HEADER: &str = "level_pct,frequency_hz,contact_n_per_hz,ground_n_per_hz,weighted_sum_n_per_hz,drive_n_per_hz,weighted_sum_error_n_per_hz,ground_minus_contact_n_per_hz";

/// Write `--forces`: per level and frequency bin of the swept band, |spectrum| / f_s in N/Hz of
/// the dynamic contact force F_c − F_s, the force into the ground less F_s, the weighted sum,
/// the drive, and the differences (F_c − F_s) − F_ws and F_ground − F_c.
pub fn write_forces(path: &Path, force: bool, runs: &[LevelRun], sweep: &Sweep) -> Result<()> {
    write_output(Some(path), force, |w: &mut dyn Write| {
        writeln!(w, "{FORCES_HEADER}")?;
        for level in runs {
            let s = force_spectra(level, sweep);
            for k in 0..s.frequency_hz.len() {
                writeln!(
                    w,
                    "{},{:e},{:e},{:e},{:e},{:e},{:e},{:e}",
                    level.level_pct,
                    s.frequency_hz[k],
                    s.contact_n_per_hz[k],
                    s.ground_n_per_hz[k],
                    s.weighted_sum_n_per_hz[k],
                    s.drive_n_per_hz[k],
                    s.weighted_sum_error_n_per_hz[k],
                    s.ground_minus_contact_n_per_hz[k]
                )?;
            }
        }
        Ok(())
    })
}
