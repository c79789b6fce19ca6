//! The scenario as plain data: the serde structs of a RON preset, with no validation and no
//! knowledge of the parameter registry (the bottom layer of `scenario`).
//!
//! The schema is versioned (`version: 1`), every field carries its unit in its name, and unknown
//! fields are rejected so that a typo in a preset is an error rather than a silently ignored
//! line. Later issues extend it with optional fields only, so version-1 presets stay valid.

use std::collections::BTreeMap;
use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use crate::dynamics::controller::{
    DEFAULT_ACTUATOR_FORCE_LIMIT_N, DEFAULT_AMPLITUDE_TIME_CONSTANT_S,
    DEFAULT_PHASE_TIME_CONSTANT_S,
};
use crate::dynamics::forces::DEFAULT_STROKE_LIMIT_M;
use crate::dynamics::ground::DEFAULT_SOIL_DENSITY_KG_PER_M3;
use crate::dynamics::{
    ControlKind, ControlSpec, DEFAULT_STEPS_PER_SAMPLE, FullVibratorSpec, HoldDown, PhaseReference,
    RunOptions, SweepSpec,
};
use crate::material::Material;
use crate::signature::Receiver;
use crate::surface::PaperProfile;

/// The schema version this build reads and writes.
pub const SCHEMA_VERSION: u32 = 1;

/// What the plate is pressed onto.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum SurfaceKind {
    /// The paper's profile a (10 × 10 lattice).
    ProfileA,
    /// The paper's profile b (10 × 10 + 30 × 30).
    ProfileB,
    /// The paper's profile c (10 × 10 + 30 × 30 + 90 × 90), the reference.
    ProfileC,
    /// A flat surface: the flat-punch reference.
    Flat,
    /// An axisymmetric power-law body h(r) = α^(1−n) rⁿ (Fig. 2).
    PowerLaw,
    /// A height map read from `imported_path`.
    Imported,
}

impl SurfaceKind {
    /// The paper profile this kind stands for, if any.
    pub fn paper_profile(self) -> Option<PaperProfile> {
        match self {
            SurfaceKind::ProfileA => Some(PaperProfile::A),
            SurfaceKind::ProfileB => Some(PaperProfile::B),
            SurfaceKind::ProfileC => Some(PaperProfile::C),
            _ => None,
        }
    }
}

/// The surface under the plate.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SurfaceSpec {
    /// Which surface.
    pub kind: SurfaceKind,
    /// Seed of the random lattices (paper profiles).
    pub seed: u64,
    /// Heights are normalised to run from 0 to this (paper profiles), in m.
    pub max_height_m: f64,
    /// Grid spacing Δ in m (also the spacing of an imported height map).
    pub grid_spacing_m: f64,
    /// Wavelengths shorter than this are removed (paper profiles), in m.
    pub lowpass_cutoff_m: f64,
    /// Plate length along x (columns), in m.
    pub length_x_m: f64,
    /// Plate width along y (rows), in m.
    pub length_y_m: f64,
    /// Exponent n of the power-law body.
    pub power_law_exponent: f64,
    /// α of the power-law body (its radius, and its height at that radius), in m.
    pub power_law_alpha_m: f64,
    /// Surface file for `Imported` (.npy or .csv grid, GeoTIFF, XYZ points; metres); relative
    /// paths are taken from the preset's folder.
    #[serde(default)]
    pub imported_path: Option<PathBuf>,
    /// Pixel size of an imported GeoTIFF in m, overriding its model-pixel-scale tag.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub imported_pixel_m: Option<f64>,
    /// Lower corner (x0, y0) of the plate footprint on an imported surface, in m in the file's
    /// coordinates; centred when absent (docs/model.md#measured-surfaces).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub imported_crop_m: Option<[f64; 2]>,
    /// Remove an imported surface's least-squares plane (by default for GeoTIFF and XYZ only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub imported_remove_tilt: Option<bool>,
}

impl SurfaceSpec {
    /// Grid rows and columns of the footprint (not for power-law or imported surfaces).
    pub fn grid_shape(&self) -> (usize, usize) {
        let cells = |length: f64| ((length / self.grid_spacing_m).round() as usize).max(1);
        (cells(self.length_y_m), cells(self.length_x_m))
    }
}

/// How far the quasistatic curve goes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CurveSpec {
    /// Stop once the force exceeds this, in N.
    pub max_force_n: f64,
    /// Base number of displacement steps (more are added where the curve bends).
    pub steps: usize,
}

/// Forces on the base plate.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Loads {
    /// Static hold-down force on the plate, in N.
    pub static_force_n: f64,
    /// Peak driving force at 100 % drive, in N.
    pub max_drive_force_n: f64,
}

/// Which bodies stand on the contact (docs/model.md#the-full-vibrator).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum VibratorKind {
    /// The paper's base plate alone, the hold-down a constant force, the drive on the plate.
    #[default]
    PlateOnly,
    /// Plate, reaction mass on its centring support and the hold-down (vehicle on air bags
    /// or a constant force); the actuator force drives plate and reaction mass apart.
    Full,
}

use crate::dynamics::vibrator::typical as fv;

/// The vibrator's bodies and their supports.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Vibrator {
    /// Base-plate mass M in kg.
    pub plate_mass_kg: f64,
    /// Reaction mass in kg (the full vibrator's, and the synthetic field records').
    pub reaction_mass_kg: f64,
    /// Plate only (the paper's) or the full vibrator.
    #[serde(default, skip_serializing_if = "is_default")]
    pub kind: VibratorKind,
    /// Full vibrator: how the vehicle holds the plate down.
    #[serde(default = "default_hold_down", skip_serializing_if = "is_air_bags")]
    pub hold_down: HoldDown,
    /// Full vibrator with air bags: the vehicle's bounce frequency √(k_iso/M_v)/2π, in Hz.
    #[serde(default = "default_bounce", skip_serializing_if = "is_default_bounce")]
    pub vehicle_bounce_hz: f64,
    /// Full vibrator with air bags: the air bags' damping ratio.
    #[serde(
        default = "default_isolation_ratio",
        skip_serializing_if = "is_default_isolation_ratio"
    )]
    pub isolation_damping_ratio: f64,
    /// Full vibrator: the reaction mass's centring frequency √(k_rs/M_r)/2π, in Hz.
    #[serde(
        default = "default_centring_hz",
        skip_serializing_if = "is_default_centring_hz"
    )]
    pub centring_frequency_hz: f64,
    /// Full vibrator: the centring support's damping ratio.
    #[serde(
        default = "default_centring_ratio",
        skip_serializing_if = "is_default_centring_ratio"
    )]
    pub centring_damping_ratio: f64,
    /// Reaction-mass stroke limit (half the actuator stroke), in m: a breach is reported.
    #[serde(default = "default_stroke", skip_serializing_if = "is_default_stroke")]
    pub stroke_limit_m: f64,
    /// Full vibrator: open loop (the paper's drive) or ground-force control
    /// (docs/model.md#the-ground-force-controller).
    #[serde(default, skip_serializing_if = "is_default")]
    pub control: ControlKind,
    /// Ground-force control: whose fundamental phase is locked to the pilot's.
    #[serde(default, skip_serializing_if = "is_default")]
    pub phase_reference: PhaseReference,
    /// Ground-force control: the amplitude loop's time constant τ_A, in s.
    #[serde(
        default = "default_amplitude_tau",
        skip_serializing_if = "is_default_amplitude_tau"
    )]
    pub amplitude_time_constant_s: f64,
    /// Ground-force control: the phase loop's time constant τ_φ, in s.
    #[serde(
        default = "default_phase_tau",
        skip_serializing_if = "is_default_phase_tau"
    )]
    pub phase_time_constant_s: f64,
    /// Ground-force control: the largest actuator force |F_a|, in N.
    #[serde(
        default = "default_actuator_limit",
        skip_serializing_if = "is_default_actuator_limit"
    )]
    pub actuator_force_limit_n: f64,
}

fn is_default<T: Default + PartialEq>(value: &T) -> bool {
    *value == T::default()
}
fn default_hold_down() -> HoldDown {
    HoldDown::AirBags
}
fn is_air_bags(h: &HoldDown) -> bool {
    *h == HoldDown::AirBags
}
fn default_bounce() -> f64 {
    fv::VEHICLE_BOUNCE_HZ
}
fn is_default_bounce(v: &f64) -> bool {
    *v == fv::VEHICLE_BOUNCE_HZ
}
fn default_isolation_ratio() -> f64 {
    fv::ISOLATION_DAMPING_RATIO
}
fn is_default_isolation_ratio(v: &f64) -> bool {
    *v == fv::ISOLATION_DAMPING_RATIO
}
fn default_centring_hz() -> f64 {
    fv::CENTRING_FREQUENCY_HZ
}
fn is_default_centring_hz(v: &f64) -> bool {
    *v == fv::CENTRING_FREQUENCY_HZ
}
fn default_centring_ratio() -> f64 {
    fv::CENTRING_DAMPING_RATIO
}
fn is_default_centring_ratio(v: &f64) -> bool {
    *v == fv::CENTRING_DAMPING_RATIO
}
fn default_stroke() -> f64 {
    DEFAULT_STROKE_LIMIT_M
}
fn is_default_stroke(v: &f64) -> bool {
    *v == DEFAULT_STROKE_LIMIT_M
}
fn default_amplitude_tau() -> f64 {
    DEFAULT_AMPLITUDE_TIME_CONSTANT_S
}
fn is_default_amplitude_tau(v: &f64) -> bool {
    *v == DEFAULT_AMPLITUDE_TIME_CONSTANT_S
}
fn default_phase_tau() -> f64 {
    DEFAULT_PHASE_TIME_CONSTANT_S
}
fn is_default_phase_tau(v: &f64) -> bool {
    *v == DEFAULT_PHASE_TIME_CONSTANT_S
}
fn default_actuator_limit() -> f64 {
    DEFAULT_ACTUATOR_FORCE_LIMIT_N
}
fn is_default_actuator_limit(v: &f64) -> bool {
    *v == DEFAULT_ACTUATOR_FORCE_LIMIT_N
}

impl Vibrator {
    /// The full vibrator's free choices.
    pub fn full_spec(&self) -> FullVibratorSpec {
        FullVibratorSpec {
            reaction_mass_kg: self.reaction_mass_kg,
            hold_down: self.hold_down,
            vehicle_bounce_hz: self.vehicle_bounce_hz,
            isolation_damping_ratio: self.isolation_damping_ratio,
            centring_frequency_hz: self.centring_frequency_hz,
            centring_damping_ratio: self.centring_damping_ratio,
        }
    }

    /// The controller's choices (docs/model.md#the-ground-force-controller).
    pub fn control_spec(&self) -> ControlSpec {
        ControlSpec {
            kind: self.control,
            phase_reference: self.phase_reference,
            amplitude_time_constant_s: self.amplitude_time_constant_s,
            phase_time_constant_s: self.phase_time_constant_s,
            actuator_force_limit_n: self.actuator_force_limit_n,
        }
    }
}

/// Where the ground's damping comes from (docs/model.md#the-damping-choice).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum GroundDamping {
    /// The paper's: the model's own damping fields, a calibrated value or the automatic rule
    /// (`model.ground_damping_ratio`, `model.spring_damping_ns_per_m`).
    #[default]
    Calibrated,
    /// Radiation into the half-space, Lysmer's analog (Lysmer & Richart 1966).
    Radiation,
    /// Radiation by Wolf's cone (Wolf 1994), with its trapped mass for ν > 1/3.
    RadiationCone,
}

/// The soil as a ground under the plate: what the quasistatic curve does not need.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GroundSpec {
    /// Soil density ρ in kg/m³.
    #[serde(default = "default_density")]
    pub density_kg_per_m3: f64,
    /// Where the damping comes from.
    #[serde(default)]
    pub damping: GroundDamping,
}

fn default_density() -> f64 {
    DEFAULT_SOIL_DENSITY_KG_PER_M3
}

impl Default for GroundSpec {
    fn default() -> Self {
        GroundSpec {
            density_kg_per_m3: DEFAULT_SOIL_DENSITY_KG_PER_M3,
            damping: GroundDamping::Calibrated,
        }
    }
}

/// A damping that is either found automatically or given.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Damping {
    /// Found by the model's rule (docs/model.md#single-nonlinear-spring,
    /// docs/model.md#winkler-multispring).
    Auto,
    /// This value, in the unit the field name states.
    Value(f64),
}

/// Which dynamic model stands on the curve.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum ModelKind {
    /// One nonlinear contact spring under the plate (docs/model.md#single-nonlinear-spring,
    /// Fig. 5).
    SingleSpring,
    /// The multispring Winkler model (docs/model.md#winkler-multispring, Figs 6–7).
    Winkler,
}

/// The dynamic model and its free choices.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelSpec {
    /// Which model.
    pub kind: ModelKind,
    /// Winkler: static stiffness of one unit as a fraction of the curve's smallest tangent
    /// stiffness over the loads the sweep visits.
    pub unit_stiffness_fraction: f64,
    /// Winkler: k_c : k_g, the contact spring's stiffness over the ground spring's.
    pub contact_to_ground_stiffness_ratio: f64,
    /// Winkler: damping ratio of each ground unit, ζ = c_g / (2 √(k_g m_i)).
    pub ground_damping_ratio: Damping,
    /// Single spring: viscous damping c in N s/m.
    pub spring_damping_ns_per_m: Damping,
    /// RK4 steps per output sample: the integration step is 1 / (sample rate × this)
    /// (docs/model.md#winkler-multispring "Numerics"; docs/dynamics.md has the step study).
    #[serde(default = "default_steps_per_sample")]
    pub integration_steps_per_sample: usize,
    /// Drive level in % at which an automatic damping is searched; `None` is the model's
    /// default ([`ModelSpec::damping_search_level_pct`]). Optional, and `None` rather than a
    /// number, because the default depends on `kind` (100 % for the single spring, 90 % for
    /// Winkler: the paper's rule, and the highest level of every shipped Winkler preset), so
    /// version-1 presets without it keep their meaning and switching the model keeps its rule.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damping_search_level_pct: Option<f64>,
}

fn is_default_ground(g: &GroundSpec) -> bool {
    *g == GroundSpec::default()
}

fn is_default_receiver(r: &Receiver) -> bool {
    *r == Receiver::default()
}

fn default_steps_per_sample() -> usize {
    DEFAULT_STEPS_PER_SAMPLE
}

/// The single spring's default damping search level, in %: full drive
/// (docs/model.md#single-nonlinear-spring).
pub const SINGLE_SPRING_DAMPING_SEARCH_LEVEL_PCT: f64 = 100.0;
/// The Winkler model's default damping search level, in %: the paper's highest drive level
/// (docs/model.md#winkler-multispring).
pub const WINKLER_DAMPING_SEARCH_LEVEL_PCT: f64 = 90.0;

impl ModelSpec {
    /// The drive level in % at which an automatic damping is searched: the declared one, or
    /// the model's default ([`SINGLE_SPRING_DAMPING_SEARCH_LEVEL_PCT`],
    /// [`WINKLER_DAMPING_SEARCH_LEVEL_PCT`]). It never depends on the levels that are run.
    pub fn damping_search_level_pct(&self) -> f64 {
        self.damping_search_level_pct
            .unwrap_or(self.default_damping_search_level_pct())
    }

    /// The model's own damping search level, in %, used when none is declared.
    pub fn default_damping_search_level_pct(&self) -> f64 {
        match self.kind {
            ModelKind::SingleSpring => SINGLE_SPRING_DAMPING_SEARCH_LEVEL_PCT,
            ModelKind::Winkler => WINKLER_DAMPING_SEARCH_LEVEL_PCT,
        }
    }

    /// Declare the damping search level; the model's own default is stored as "none declared",
    /// so that a reset to it follows the model when the model kind changes.
    pub fn set_damping_search_level_pct(&mut self, level_pct: f64) {
        self.damping_search_level_pct =
            (level_pct != self.default_damping_search_level_pct()).then_some(level_pct);
    }

    /// The integrator settings of this model.
    pub fn run_options(&self) -> RunOptions {
        RunOptions {
            steps_per_sample: self.integration_steps_per_sample,
        }
    }
}

/// Every parameter of one run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Schema version; must be 1.
    pub version: u32,
    /// Short name.
    pub name: String,
    /// What the scenario shows and what to look at.
    pub description: String,
    /// Surface.
    pub surface: SurfaceSpec,
    /// The soil (the half-space).
    pub soil: Material,
    /// The base plate.
    pub plate: Material,
    /// The quasistatic curve.
    pub curve: CurveSpec,
    /// Static and driving forces.
    pub loads: Loads,
    /// Masses.
    pub vibrator: Vibrator,
    /// The ground's density and damping choice (optional: the paper's calibrated damping).
    #[serde(default, skip_serializing_if = "is_default_ground")]
    pub ground: GroundSpec,
    /// The geophone below the plate that the signature at depth is computed for (optional:
    /// the paper's borehole geophone at 850 m in an elastic ground).
    #[serde(default, skip_serializing_if = "is_default_receiver")]
    pub receiver: Receiver,
    /// Dynamic model.
    pub model: ModelSpec,
    /// Sweep.
    pub sweep: SweepSpec,
    /// Drive levels in % of the maximum drive force, each in (0, 100].
    pub drive_levels_pct: Vec<f64>,
    /// Which values were calibrated, how and why (free text).
    #[serde(default)]
    pub calibration: String,
    /// Named partial overrides of this scenario, drawn as comparison curves (one figure with
    /// several curves is one preset); see [`Variant`].
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub variants: Vec<Variant>,
}

/// A named partial override of a scenario. In RON:
/// `(label: "G = 50 MPa", set: { "soil.shear_modulus_pa": 50e6 })`.
///
/// A variant sets parameters by the keys of the parameter registry
/// ([`crate::scenario::registry`]), with numbers in SI (the unit the key names) and choices by
/// name, plus `drive_levels_pct` as a comma separated list.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Variant {
    /// Legend label of the curve.
    pub label: String,
    /// Parameter key → value; an empty set is the base scenario itself.
    pub set: BTreeMap<String, VariantValue>,
}

/// A value in a variant: a number in SI, or a choice name (or a list of drive levels).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum VariantValue {
    /// A number in the SI unit the key names (`surface.max_height_m: 0.002`).
    Number(f64),
    /// A choice name (`"a"`, `"flat"`, `"single spring"`, `"auto"`), or for
    /// `drive_levels_pct` a comma separated list of percentages.
    Text(String),
}

impl std::fmt::Display for VariantValue {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            VariantValue::Number(v) => write!(f, "{v}"),
            VariantValue::Text(t) => write!(f, "\"{t}\""),
        }
    }
}
