//! Variants: named partial overrides of a scenario, drawn as comparison curves (issue 5).
//!
//! A variant sets parameters by the keys of the registry in [`crate::params`], with numbers in
//! SI (the unit the key names) and choices by name, plus `drive_levels_pct` as a comma
//! separated list. Values go through the registry's setters, so a variant accepts exactly what
//! the terminal explorer's sliders accept, and is refused with the same ranges.

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};

use super::{Scenario, validate_levels};
use crate::error::{Error, Result};
use crate::params::{self, ParamKind, ParamSpec};

/// The special key that sets the drive levels (a list, given as text: `"10, 50, 90"`).
pub const DRIVE_LEVELS_KEY: &str = "drive_levels_pct";

/// A named partial override of a scenario. In RON:
/// `(label: "G = 50 MPa", set: { "soil.shear_modulus_pa": 50e6 })`.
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

/// One error found in a scenario, and where it belongs.
#[derive(Debug)]
pub struct Problem {
    /// Index of the variant it belongs to; `None` for the base scenario.
    pub variant: Option<usize>,
    /// The variant key it concerns, if any.
    pub key: Option<String>,
    /// What is wrong.
    pub error: Error,
}

impl Problem {
    pub(super) fn base(error: Error) -> Self {
        Problem {
            variant: None,
            key: None,
            error,
        }
    }

    /// The error as a file error of `origin`, at the line and column of its variant (or key)
    /// in `text` where that can be found.
    pub fn located(self, text: &str, origin: &Path, variants: &[Variant]) -> Error {
        let message = self.error.to_string();
        let position = self
            .variant
            .and_then(|index| locate(text, variants, index, self.key.as_deref()));
        match position {
            Some((line, column)) => Error::file_at(origin, line, Some(column), message),
            None => Error::file(origin, message),
        }
    }
}

/// `variants[2] ("G = 50 MPa")`: how errors name a variant.
fn variant_name(index: usize, variant: &Variant) -> String {
    format!("variants[{index}] (\"{}\")", variant.label)
}

/// The valid keys, for the error on an unknown one.
fn valid_keys() -> String {
    let mut keys: Vec<&str> = params::registry().iter().map(|p| p.key).collect();
    keys.push(DRIVE_LEVELS_KEY);
    keys.join(", ")
}

/// The display value `value` stands for under `spec`, or why it cannot be set.
fn display_value(spec: &ParamSpec, value: &VariantValue) -> std::result::Result<f64, String> {
    match (spec.kind, value) {
        (ParamKind::Choice(options), VariantValue::Text(text)) => options
            .iter()
            .position(|o| o.eq_ignore_ascii_case(text.trim()))
            .map(|i| i as f64)
            .ok_or_else(|| spec.range_text()),
        (ParamKind::Choice(_), VariantValue::Number(_)) => {
            Err(format!("a choice name, {}", spec.range_text()))
        }
        (_, VariantValue::Text(_)) => Err(format!("a number in SI, {}", spec.range_with_si())),
        (_, VariantValue::Number(v)) => Ok(v / spec.scale),
    }
}

/// Set one key on `scenario`; returns the display value set (for the consistency check).
fn set_key(scenario: &mut Scenario, key: &str, value: &VariantValue) -> Result<Option<f64>> {
    if key == DRIVE_LEVELS_KEY {
        scenario.drive_levels_pct = parse_levels(value)?;
        return Ok(None);
    }
    let spec = params::find(key).ok_or_else(|| {
        Error::invalid(
            "key",
            format!("'{key}'"),
            &format!("a parameter key, one of {}", valid_keys()),
        )
    })?;
    let refuse = |expected: &str| Error::invalid(key, value, expected);
    let display = display_value(spec, value).map_err(|expected| refuse(&expected))?;
    spec.set_display_value(scenario, display)
        .map_err(|_| refuse(&spec.range_with_si()))?;
    Ok(Some(display))
}

/// Drive levels from a variant value: one number, or a comma separated list.
fn parse_levels(value: &VariantValue) -> Result<Vec<f64>> {
    let levels = match value {
        VariantValue::Number(v) => vec![*v],
        VariantValue::Text(text) => text
            .split(',')
            .map(|t| t.trim().parse::<f64>())
            .collect::<std::result::Result<Vec<_>, _>>()
            .map_err(|_| {
                Error::invalid(
                    DRIVE_LEVELS_KEY,
                    value,
                    "a comma separated list of percentages in (0, 100], e.g. \"10, 50, 90\"",
                )
            })?,
    };
    validate_levels(&levels)?;
    Ok(levels)
}

/// Apply every key of a variant to a copy of `base`, collecting every error as a problem.
fn overridden(base: &Scenario, index: usize) -> std::result::Result<Scenario, Vec<Problem>> {
    let variant = &base.variants[index];
    let name = variant_name(index, variant);
    let problem = |key: &str, error: Error| Problem {
        variant: Some(index),
        key: Some(key.to_string()),
        error: in_variant(&name, error),
    };
    let mut scenario = base.clone();
    scenario.variants.clear();
    let mut problems = Vec::new();
    let mut set = Vec::new();
    for (key, value) in &variant.set {
        match set_key(&mut scenario, key, value) {
            Ok(Some(display)) => set.push((key.as_str(), display)),
            Ok(None) => {}
            Err(error) => problems.push(problem(key, error)),
        }
    }
    for (key, display) in set {
        let Some(spec) = params::find(key) else {
            continue;
        };
        let now = spec.display_value(&scenario);
        if (now - display).abs() > 1e-9 * display.abs().max(1.0) {
            problems.push(problem(
                key,
                Error::invalid(
                    key,
                    &variant.set[key],
                    "a value that no other key of the same variant changes (two keys set the same parameter)",
                ),
            ));
        } else if !spec.applies(&scenario) {
            problems.push(problem(
                key,
                Error::invalid(
                    key,
                    &variant.set[key],
                    "a key that applies to this variant (it has no effect here, e.g. a power-law key on a rough profile or a Winkler key on the single spring)",
                ),
            ));
        }
    }
    if problems.is_empty() {
        Ok(scenario)
    } else {
        Err(problems)
    }
}

/// Variant `index` of `base`, validated (see [`Scenario::variant`]).
pub(super) fn apply(base: &Scenario, index: usize) -> Result<Scenario> {
    let Some(variant) = base.variants.get(index) else {
        return Err(Error::invalid(
            "variant index",
            index,
            &format!(
                "an index below the number of variants, {}",
                base.variants.len()
            ),
        ));
    };
    let scenario = overridden(base, index).map_err(|mut p| p.swap_remove(0).error)?;
    match scenario.base_errors().into_iter().next() {
        Some(error) => Err(in_variant(&variant_name(index, variant), error)),
        None => Ok(scenario),
    }
}

/// Every problem of every variant: labels, keys and values, then the resulting scenario
/// where it fails differently from the base (whose errors are `base_messages`).
pub(super) fn variant_problems(base: &Scenario, base_messages: &[String]) -> Vec<Problem> {
    let mut problems = Vec::new();
    for (index, variant) in base.variants.iter().enumerate() {
        let name = variant_name(index, variant);
        let labelled = |error: Error| Problem {
            variant: Some(index),
            key: None,
            error,
        };
        if variant.label.trim().is_empty() {
            problems.push(labelled(Error::invalid(
                &format!("variants[{index}].label"),
                "\"\"",
                "a non-empty legend label",
            )));
        }
        if base.variants[..index]
            .iter()
            .any(|v| v.label == variant.label)
        {
            problems.push(labelled(Error::invalid(
                &format!("variants[{index}].label"),
                format!("\"{}\"", variant.label),
                "a label no earlier variant has",
            )));
        }
        match overridden(base, index) {
            Err(found) => problems.extend(found),
            Ok(scenario) => problems.extend(
                scenario
                    .base_errors()
                    .into_iter()
                    .filter(|e| !base_messages.contains(&e.to_string()))
                    .map(|e| labelled(in_variant(&name, e))),
            ),
        }
    }
    problems
}

/// `error` with its parameter name prefixed by `context` (the variant's name).
fn in_variant(context: &str, error: Error) -> Error {
    match error {
        Error::InvalidParameter {
            name,
            value,
            expected,
        } => Error::InvalidParameter {
            name: format!("{context}: {name}"),
            value,
            expected,
        },
        other => Error::InvalidParameter {
            name: context.to_string(),
            value: "this variant".to_string(),
            expected: other.to_string(),
        },
    }
}

/// Line and column (1-based) of variant `index`'s label in `text`, or of `key` inside it.
fn locate(
    text: &str,
    variants: &[Variant],
    index: usize,
    key: Option<&str>,
) -> Option<(usize, usize)> {
    let variant = variants.get(index)?;
    let literal = ron::to_string(&variant.label).ok()?;
    let earlier = variants[..index]
        .iter()
        .filter(|v| v.label == variant.label)
        .count();
    let label_at = text
        .match_indices(&literal)
        .map(|(at, _)| at)
        .filter(|&at| text[..at].trim_end().ends_with("label:"))
        .nth(earlier)?;
    let key_at = key.and_then(|key| {
        let quoted = format!("\"{key}\"");
        let next_label = text[label_at + literal.len()..]
            .find("label:")
            .map_or(text.len(), |k| label_at + literal.len() + k);
        text[label_at..next_label]
            .find(&quoted)
            .map(|k| label_at + k)
    });
    let at = key_at.unwrap_or(label_at);
    let before = &text[..at];
    let line = before.matches('\n').count() + 1;
    let column = before[before.rfind('\n').map_or(0, |k| k + 1)..]
        .chars()
        .count()
        + 1;
    Some((line, column))
}
