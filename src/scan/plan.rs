//! A scan plan as written in RON (docs/scans.md): the base scenario, overrides shared by every
//! scenario, the axes of parameters to vary (by registry key), how axes combine and the
//! outputs wanted per scenario.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::scenario::{Variant, VariantValue};

/// A scan plan.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScanPlan {
    /// The scenario every scan scenario starts from: a preset name (shipped or saved) or a
    /// `.ron` file, relative to the plan's folder.
    pub base: String,
    /// What the scan is for, in words (copied into the summary).
    #[serde(default)]
    pub description: String,
    /// Overrides applied to the base before any axis (registry keys, SI, choices by name, and
    /// `drive_levels_pct` as a list in text).
    #[serde(default)]
    pub set: BTreeMap<String, VariantValue>,
    /// The parameters varied, first axis outermost.
    pub axes: Vec<Axis>,
    /// How the axes combine.
    #[serde(default)]
    pub combine: Combine,
    /// What is written per scenario.
    pub outputs: Outputs,
}

/// One varied parameter (or a few varied together, as cases).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Axis {
    /// Values listed one by one (numbers in SI, choices by name).
    List {
        /// Registry key.
        key: String,
        /// The values.
        values: Vec<VariantValue>,
    },
    /// `count` evenly spaced values from `from` to `to`, both included.
    Range {
        /// Registry key.
        key: String,
        /// First value, in SI.
        from: f64,
        /// Last value, in SI.
        to: f64,
        /// Number of values.
        count: usize,
    },
    /// `count` values drawn uniformly from `[low, high]` (whole numbers for a whole-number
    /// parameter such as the surface seed) by a ChaCha8 stream seeded with `seed`.
    Random {
        /// Registry key.
        key: String,
        /// Lowest value, in SI.
        low: f64,
        /// Highest value, in SI.
        high: f64,
        /// Number of draws.
        count: usize,
        /// Seed of the draws.
        seed: u64,
    },
    /// Named sets of overrides, one per value of the axis (several keys changed together,
    /// or a damping given as a value in one case and `auto` in another).
    Cases {
        /// Column name of the axis.
        name: String,
        /// The cases; each label is the axis's value in the rows.
        cases: Vec<Variant>,
    },
}

impl Axis {
    /// The axis's column name: its key, or the name of a case axis.
    pub fn name(&self) -> &str {
        match self {
            Axis::List { key, .. } | Axis::Range { key, .. } | Axis::Random { key, .. } => key,
            Axis::Cases { name, .. } => name,
        }
    }
}

/// How the axes combine into scenarios.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum Combine {
    /// Every combination of the axes' values (the last axis varies fastest).
    #[default]
    Grid,
    /// The k-th value of every axis together (all axes of one length), e.g. joint random draws.
    Zip,
}

/// What is written per scenario; every list may be empty, at least one output is needed.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Outputs {
    /// The curve's force at these displacements from first contact, in m.
    pub forces_at_displacements_m: Vec<f64>,
    /// The curve's displacement from first contact at these forces, in N.
    pub displacements_at_forces_n: Vec<f64>,
    /// The dynamic model: unit count, damping as run, and whether an automatic damping kept
    /// a unit in contact.
    pub model: bool,
    /// Per drive level: the resonance frequency, its peak amplitude and whether it sits at
    /// the edge of the search band.
    pub resonance: bool,
    /// Per drive level: the time without contact, the largest separation and the smallest
    /// contact force.
    pub decoupling: bool,
    /// Per drive level: the overall harmonic distortion.
    pub distortion: bool,
}

impl Outputs {
    /// Whether the dynamics stages are needed.
    pub fn needs_dynamics(&self) -> bool {
        self.model || self.resonance || self.decoupling || self.distortion
    }

    /// Whether nothing at all is asked for.
    pub fn is_empty(&self) -> bool {
        !self.needs_dynamics()
            && self.forces_at_displacements_m.is_empty()
            && self.displacements_at_forces_n.is_empty()
    }
}

/// A plan with the file it came from (the folder relative base files are found in).
#[derive(Debug, Clone, PartialEq)]
pub struct PlanFile {
    /// The plan.
    pub plan: ScanPlan,
    /// Where it was read from (named in every error).
    pub path: PathBuf,
}

impl PlanFile {
    /// Read and parse a plan file; a parse error names the file, line and column.
    pub fn load(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        Self::parse(&text, path)
    }

    /// Parse plan text read from `path`.
    pub fn parse(text: &str, path: &Path) -> Result<Self> {
        let plan: ScanPlan = ron::from_str(text).map_err(|e| {
            Error::file_at(
                path,
                e.span.start.line,
                Some(e.span.start.col),
                e.code.to_string(),
            )
        })?;
        Ok(PlanFile {
            plan,
            path: path.to_path_buf(),
        })
    }

    /// The base as `presets::load` takes it: a relative file path taken from the plan's folder.
    pub fn base_reference(&self) -> String {
        let base = &self.plan.base;
        let is_file = base.contains(std::path::MAIN_SEPARATOR) || base.ends_with(".ron");
        match self.path.parent() {
            Some(dir) if is_file && Path::new(base).is_relative() => {
                dir.join(base).to_string_lossy().into_owned()
            }
            _ => base.clone(),
        }
    }
}
