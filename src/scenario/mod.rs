//! A scenario: every parameter of one run of the pipeline, as stored in a RON preset, and the
//! face the front ends use: load, check, save as RON, variants and overrides.
//!
//! Layered, each layer using only those below it:
//! [`data`] (plain serde structs) ← [`registry`] (every adjustable parameter described once:
//! label, unit, range, getter and setter on the data) ← `validate` (registry ranges, then each
//! section's own rules) ← `variant` (partial overrides by registry key) ← this module. The
//! physics below (`dynamics`, `material`, …) owns its own specifications and ranges and knows
//! nothing of scenarios; the registry shows the physics' ranges rather than restating them.

use std::collections::BTreeMap;
use std::path::Path;

use crate::error::{Error, Result};

pub mod data;
pub mod registry;
mod validate;
mod variant;

pub use crate::dynamics::{SweepSpec, validate_levels};
pub use data::{
    CurveSpec, Damping, GroundDamping, GroundSpec, Loads, ModelKind, ModelSpec, SCHEMA_VERSION,
    Scenario, SurfaceKind, SurfaceSpec, Variant, VariantValue, Vibrator, VibratorKind,
};
pub use variant::Problem;

/// The shipped default preset, compiled in so the binary works from any folder.
pub const PAPER_REFERENCE_RON: &str = include_str!("../../presets/paper-reference.ron");

impl Scenario {
    /// The paper-reference scenario (docs/model.md#the-paper-reference-scenario), the built-in
    /// default: the shipped `presets/paper-reference.ron`, compiled into the binary.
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

    /// Every error found: every error of the base (each parameter outside its registry range,
    /// then the first of each section), then every error of every variant (a variant's
    /// resulting scenario is reported only where it fails differently from the base).
    pub fn problems(&self) -> Vec<Problem> {
        let base = validate::base_errors(self);
        let base_messages: Vec<String> = base.iter().map(ToString::to_string).collect();
        let mut problems: Vec<Problem> = base.into_iter().map(Problem::base).collect();
        problems.extend(variant::variant_problems(self, &base_messages));
        problems
    }

    /// Variant `index`: this scenario with the variant's overrides applied through the
    /// parameter registry ([`registry`]), without variants of its own, validated.
    pub fn variant(&self, index: usize) -> Result<Scenario> {
        variant::apply(self, index)
    }

    /// This scenario with the keys of `set` applied as a variant applies them (registry keys,
    /// numbers in SI, choices by name), its variants kept, validated; an error names `context`
    /// (where the overrides came from, e.g. `--set`) and, for a key refused, the registry's
    /// message for it.
    pub fn with_overrides(
        &self,
        context: &str,
        set: &BTreeMap<String, VariantValue>,
    ) -> Result<Scenario> {
        let scenario = variant::with_overrides(self, context, set)?;
        scenario.validate()?;
        Ok(scenario)
    }
}
