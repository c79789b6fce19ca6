//! A scenario: every parameter of one run of the pipeline, as stored in a RON preset.
//!
//! The schema is versioned (`version: 1`), every field carries its unit in its name, and unknown
//! fields are rejected so that a typo in a preset is an error rather than a silently ignored
//! line. Later issues extend it with optional fields only, so version-1 presets stay valid.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::error::{
    Error, Result, number_text, require_in_range, require_non_negative, require_positive,
};
use crate::material::Material;
use crate::surface::PaperProfile;

mod variant;

pub use variant::{Problem, Variant, VariantValue};

/// The shipped default preset, compiled in so the binary works from any folder.
pub const PAPER_REFERENCE_RON: &str = include_str!("../presets/paper-reference.ron");

/// The schema version this build reads and writes.
pub const SCHEMA_VERSION: u32 = 1;

/// The registry key of the grid spacing, checked against the footprint and the memory rather
/// than against the explorer's range.
const GRID_SPACING_KEY: &str = "surface.grid_spacing_m";

/// Valid reaction masses, in kg (a vibrator's reaction mass is a few tonnes).
pub const REACTION_MASS_RANGE_KG: [f64; 2] = [100.0, 100_000.0];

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
    /// Height map file (.npy or .csv, metres) for `Imported`; relative paths are taken from
    /// the preset's folder.
    #[serde(default)]
    pub imported_path: Option<PathBuf>,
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

/// The vibrator's masses.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Vibrator {
    /// Base-plate mass M in kg.
    pub plate_mass_kg: f64,
    /// Reaction mass in kg (for synthetic field records).
    pub reaction_mass_kg: f64,
}

/// A damping that is either found automatically or given.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Damping {
    /// Found by the model's rule (MODEL.md §6, §7).
    Auto,
    /// This value, in the unit the field name states.
    Value(f64),
}

/// Which dynamic model stands on the curve.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum ModelKind {
    /// One nonlinear contact spring under the plate (MODEL.md §6, Fig. 5).
    SingleSpring,
    /// The multispring Winkler model (MODEL.md §7, Figs 6–7).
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
    /// (MODEL.md §7 "Numerics"; docs/dynamics.md has the step study).
    #[serde(default = "default_steps_per_sample")]
    pub integration_steps_per_sample: usize,
}

fn default_steps_per_sample() -> usize {
    crate::dynamics::DEFAULT_STEPS_PER_SAMPLE
}

/// The drive sweep (MODEL.md §5).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepSpec {
    /// Start frequency f1 in Hz.
    pub start_hz: f64,
    /// End frequency f2 in Hz.
    pub end_hz: f64,
    /// Sweep length T in s.
    pub duration_s: f64,
    /// Cosine taper at each end, in s.
    pub taper_s: f64,
    /// Quiet time recorded after the sweep, in s.
    pub tail_s: f64,
    /// Output sample rate in Hz.
    pub sample_rate_hz: f64,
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

impl Scenario {
    /// The paper-reference scenario (MODEL.md §10), the built-in default: the shipped
    /// `presets/paper-reference.ron`, compiled into the binary.
    pub fn paper_reference() -> Self {
        Self::from_ron(
            PAPER_REFERENCE_RON,
            Path::new("presets/paper-reference.ron"),
        )
        .expect("the shipped paper-reference preset is valid (checked by a test)")
    }

    /// Parse a scenario from RON text; `origin` names the file in errors (the first one found;
    /// [`Scenario::check_ron`] gives them all).
    pub fn from_ron(text: &str, origin: &Path) -> Result<Self> {
        Self::check_ron(text, origin).map_err(|mut errors| errors.swap_remove(0))
    }

    /// Parse and validate RON text, returning every error found: the parse error with its line
    /// and column, or every invalid section of the base and every invalid variant, each variant
    /// error at the line and column of its variant (or of the key) in `text`.
    pub fn check_ron(text: &str, origin: &Path) -> std::result::Result<Self, Vec<Error>> {
        let scenario: Scenario = ron::from_str(text).map_err(|e| {
            vec![Error::file_at(
                origin,
                e.span.start.line,
                Some(e.span.start.col),
                e.code.to_string(),
            )]
        })?;
        let problems = scenario.problems();
        if problems.is_empty() {
            return Ok(scenario);
        }
        Err(problems
            .into_iter()
            .map(|p| p.located(text, origin, &scenario.variants))
            .collect())
    }

    /// Read and validate a preset file.
    pub fn load(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        Self::from_file_text(&text, path)
    }

    /// Parse and validate `text` read from the file `path`: a relative `imported_path` is taken
    /// from the file's folder.
    pub fn from_file_text(text: &str, path: &Path) -> Result<Self> {
        let mut scenario = Self::from_ron(text, path)?;
        if let (Some(rel), Some(dir)) = (&scenario.surface.imported_path, path.parent())
            && rel.is_relative()
        {
            scenario.surface.imported_path = Some(dir.join(rel));
        }
        Ok(scenario)
    }

    /// The scenario as pretty RON.
    pub fn to_ron(&self) -> String {
        let config = ron::ser::PrettyConfig::new()
            .depth_limit(3)
            .struct_names(false)
            .separate_tuple_members(false);
        ron::ser::to_string_pretty(self, config).unwrap_or_default()
    }

    /// Check every parameter against its valid range, and every variant; the first error found.
    pub fn validate(&self) -> Result<()> {
        match self.problems().into_iter().next() {
            Some(problem) => Err(problem.error),
            None => Ok(()),
        }
    }

    /// Every error found: the first of each section of the base, then every error of every
    /// variant (a variant's resulting scenario is reported only where it fails differently
    /// from the base).
    pub fn problems(&self) -> Vec<Problem> {
        let base = self.base_errors();
        let base_messages: Vec<String> = base.iter().map(ToString::to_string).collect();
        let mut problems: Vec<Problem> = base.into_iter().map(Problem::base).collect();
        problems.extend(variant::variant_problems(self, &base_messages));
        problems
    }

    /// The first error of each section of the scenario itself (not its variants).
    fn base_errors(&self) -> Vec<Error> {
        let version = if self.version == SCHEMA_VERSION {
            Ok(())
        } else {
            Err(Error::invalid(
                "version",
                self.version,
                &format!("{SCHEMA_VERSION} (the schema this build reads)"),
            ))
        };
        let checks = [
            version,
            self.surface.validate(),
            self.soil.validate("soil"),
            self.plate.validate("plate"),
            self.validate_curve(),
            self.validate_loads_and_masses(),
            self.model.validate(),
            self.sweep.validate(),
            validate_levels(&self.drive_levels_pct),
        ];
        let mut errors: Vec<Error> = checks.into_iter().filter_map(|c| c.err()).collect();
        if let Some(error) = self.range_error(&errors) {
            errors.push(error);
        }
        errors
    }

    /// The first parameter outside the range the parameter registry ([`crate::params`]) gives
    /// it, among those that apply to this scenario and that no error in `reported` names: the
    /// ranges within which every stage of the pipeline gives finite results. The grid spacing
    /// is exempt: its lower limit is the explorer's, and a finer grid is refused only when it
    /// would not fit in memory.
    fn range_error(&self, reported: &[Error]) -> Option<Error> {
        let named = |key: &str| {
            reported
                .iter()
                .any(|e| matches!(e, Error::InvalidParameter { name, .. } if name == key))
        };
        crate::params::registry()
            .iter()
            .filter(|spec| spec.key != GRID_SPACING_KEY && spec.applies(self) && !named(spec.key))
            .find_map(|spec| spec.check_si(spec.display_value(self) * spec.scale).err())
    }

    fn validate_curve(&self) -> Result<()> {
        require_positive("curve.max_force_n", self.curve.max_force_n)?;
        if !(2..=10_000).contains(&self.curve.steps) {
            return Err(Error::invalid(
                "curve.steps",
                self.curve.steps,
                "an integer in [2, 10000]",
            ));
        }
        Ok(())
    }

    fn validate_loads_and_masses(&self) -> Result<()> {
        require_positive("loads.static_force_n", self.loads.static_force_n)?;
        require_positive("loads.max_drive_force_n", self.loads.max_drive_force_n)?;
        require_positive("vibrator.plate_mass_kg", self.vibrator.plate_mass_kg)?;
        let [low, high] = REACTION_MASS_RANGE_KG;
        require_in_range(
            "vibrator.reaction_mass_kg",
            self.vibrator.reaction_mass_kg,
            low,
            high,
        )?;
        Ok(())
    }

    /// Variant `index`: this scenario with the variant's overrides applied through the
    /// parameter registry ([`crate::params`]), without variants of its own, validated.
    pub fn variant(&self, index: usize) -> Result<Scenario> {
        variant::apply(self, index)
    }
}

impl SurfaceSpec {
    /// Check the surface parameters: those of its kind against their ranges, and every number
    /// finite (a preset never holds NaN or infinity, even in a field its kind does not use).
    pub fn validate(&self) -> Result<()> {
        require_positive("surface.grid_spacing_m", self.grid_spacing_m)?;
        for (name, value) in [
            ("surface.max_height_m", self.max_height_m),
            ("surface.lowpass_cutoff_m", self.lowpass_cutoff_m),
            ("surface.length_x_m", self.length_x_m),
            ("surface.length_y_m", self.length_y_m),
            ("surface.power_law_exponent", self.power_law_exponent),
            ("surface.power_law_alpha_m", self.power_law_alpha_m),
        ] {
            if !value.is_finite() {
                return Err(Error::invalid(name, number_text(value), "a finite number"));
            }
        }
        match self.kind {
            SurfaceKind::ProfileA | SurfaceKind::ProfileB | SurfaceKind::ProfileC => {
                require_positive("surface.max_height_m", self.max_height_m)?;
                require_positive("surface.lowpass_cutoff_m", self.lowpass_cutoff_m)?;
                self.validate_footprint()
            }
            SurfaceKind::Flat => self.validate_footprint(),
            SurfaceKind::PowerLaw => {
                if !(self.power_law_exponent.is_finite() && self.power_law_exponent >= 1.0) {
                    return Err(Error::invalid(
                        "surface.power_law_exponent",
                        number_text(self.power_law_exponent),
                        "a finite number >= 1",
                    ));
                }
                require_positive("surface.power_law_alpha_m", self.power_law_alpha_m)?;
                if self.grid_spacing_m > self.power_law_alpha_m {
                    return Err(Error::invalid(
                        "surface.grid_spacing_m",
                        number_text(self.grid_spacing_m),
                        &format!("at most power_law_alpha_m = {} m", self.power_law_alpha_m),
                    ));
                }
                Ok(())
            }
            SurfaceKind::Imported => match &self.imported_path {
                Some(_) => Ok(()),
                None => Err(Error::invalid(
                    "surface.imported_path",
                    "none",
                    "a .npy or .csv height map for kind Imported",
                )),
            },
        }
    }

    fn validate_footprint(&self) -> Result<()> {
        require_positive("surface.length_x_m", self.length_x_m)?;
        require_positive("surface.length_y_m", self.length_y_m)?;
        let smaller = self.length_x_m.min(self.length_y_m);
        if self.grid_spacing_m > smaller {
            return Err(Error::invalid(
                GRID_SPACING_KEY,
                number_text(self.grid_spacing_m),
                &format!(
                    "at most the plate's smaller side, {} m",
                    number_text(smaller)
                ),
            ));
        }
        Ok(())
    }

    /// Grid rows and columns of the footprint (not for power-law or imported surfaces).
    pub fn grid_shape(&self) -> (usize, usize) {
        let cells = |length: f64| ((length / self.grid_spacing_m).round() as usize).max(1);
        (cells(self.length_y_m), cells(self.length_x_m))
    }
}

impl ModelSpec {
    fn validate(&self) -> Result<()> {
        require_in_range(
            "model.unit_stiffness_fraction",
            self.unit_stiffness_fraction,
            1e-4,
            1.0,
        )?;
        require_positive(
            "model.contact_to_ground_stiffness_ratio",
            self.contact_to_ground_stiffness_ratio,
        )?;
        if let Damping::Value(z) = self.ground_damping_ratio {
            require_non_negative("model.ground_damping_ratio", z)?;
        }
        if let Damping::Value(c) = self.spring_damping_ns_per_m {
            require_non_negative("model.spring_damping_ns_per_m", c)?;
        }
        self.run_options().validate()
    }

    /// The integrator settings of this model.
    pub fn run_options(&self) -> crate::dynamics::RunOptions {
        crate::dynamics::RunOptions {
            steps_per_sample: self.integration_steps_per_sample,
        }
    }
}

/// Longest quiet tail after a sweep, in s.
pub const MAX_TAIL_S: f64 = 60.0;
/// Highest sample rate of a sweep, in Hz.
pub const MAX_SAMPLE_RATE_HZ: f64 = 100_000.0;

impl SweepSpec {
    /// Check the sweep: f2 > f1 > 0, T > 0, 0 ≤ τ ≤ T/2, 0 ≤ tail ≤ [`MAX_TAIL_S`],
    /// 4 f2 ≤ f_s ≤ [`MAX_SAMPLE_RATE_HZ`], and f1, f2, T and τ inside the ranges of the
    /// parameter registry ([`crate::params`]).
    pub fn validate(&self) -> Result<()> {
        self.validate_relations()?;
        for (key, value) in [
            ("sweep.start_hz", self.start_hz),
            ("sweep.end_hz", self.end_hz),
            ("sweep.duration_s", self.duration_s),
            ("sweep.taper_s", self.taper_s),
        ] {
            if let Some(spec) = crate::params::find(key) {
                spec.check_si(value)?;
            }
        }
        Ok(())
    }

    fn validate_relations(&self) -> Result<()> {
        require_positive("sweep.start_hz", self.start_hz)?;
        require_positive("sweep.end_hz", self.end_hz)?;
        if self.end_hz <= self.start_hz {
            return Err(Error::invalid(
                "sweep.end_hz",
                number_text(self.end_hz),
                &format!("more than sweep.start_hz = {} Hz", self.start_hz),
            ));
        }
        require_positive("sweep.duration_s", self.duration_s)?;
        require_non_negative("sweep.taper_s", self.taper_s)?;
        if self.taper_s > 0.5 * self.duration_s {
            return Err(Error::invalid(
                "sweep.taper_s",
                number_text(self.taper_s),
                &format!("at most half the sweep, {} s", 0.5 * self.duration_s),
            ));
        }
        require_in_range("sweep.tail_s", self.tail_s, 0.0, MAX_TAIL_S)?;
        require_positive("sweep.sample_rate_hz", self.sample_rate_hz)?;
        if self.sample_rate_hz < 4.0 * self.end_hz || self.sample_rate_hz > MAX_SAMPLE_RATE_HZ {
            return Err(Error::invalid(
                "sweep.sample_rate_hz",
                number_text(self.sample_rate_hz),
                &format!(
                    "at least 4 x sweep.end_hz = {} Hz and at most {MAX_SAMPLE_RATE_HZ} Hz",
                    4.0 * self.end_hz
                ),
            ));
        }
        Ok(())
    }
}

/// Drive levels: at least one, each in (0, 100] %.
pub fn validate_levels(levels_pct: &[f64]) -> Result<()> {
    if levels_pct.is_empty() {
        return Err(Error::invalid(
            "drive_levels_pct",
            "[]",
            "at least one level in (0, 100]",
        ));
    }
    for (k, &level) in levels_pct.iter().enumerate() {
        if !(level.is_finite() && level > 0.0 && level <= 100.0) {
            return Err(Error::invalid(
                &format!("drive_levels_pct[{k}]"),
                number_text(level),
                "a percentage in (0, 100]",
            ));
        }
    }
    Ok(())
}
