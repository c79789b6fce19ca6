//! Variants: named partial overrides of a scenario, drawn as comparison curves (issue 5), and
//! the same overrides given on the command line. The fourth layer of `scenario`: it sets keys
//! through the registry and checks the result with the validation below it.
//!
//! A variant sets parameters by the keys of the registry in [`super::registry`], with numbers
//! in SI (the unit the key names) and choices by name, plus `drive_levels_pct` as a comma
//! separated list. Values go through the registry's setters, so a variant accepts exactly what
//! the terminal explorer's sliders accept, and is refused with the same ranges.

use std::collections::BTreeMap;
use std::path::Path;

use super::data::{Scenario, Variant, VariantValue};
use super::registry::{self, ParamKind, ParamSpec};
use super::validate::base_errors;
use crate::dynamics::validate_levels;
use crate::error::{Error, Result};

/// The special key that sets the drive levels (a list, given as text: `"10, 50, 90"`).
pub const DRIVE_LEVELS_KEY: &str = "drive_levels_pct";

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
    let mut keys: Vec<&str> = registry::registry().iter().map(|p| p.key).collect();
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

/// Set one key on `scenario`; returns the display value set (for the consistency check). A
/// number outside the range is refused with the registry's own message
/// ([`ParamSpec::check_si`]).
fn set_key(scenario: &mut Scenario, key: &str, value: &VariantValue) -> Result<Option<f64>> {
    if key == DRIVE_LEVELS_KEY {
        scenario.drive_levels_pct = parse_levels(value)?;
        return Ok(None);
    }
    let spec = registry::find(key).ok_or_else(|| {
        Error::invalid(
            "key",
            format!("'{key}'"),
            &format!("a parameter key, one of {}", valid_keys()),
        )
    })?;
    let display =
        display_value(spec, value).map_err(|expected| Error::invalid(key, value, &expected))?;
    match value {
        VariantValue::Number(value_si) => spec.set_si(scenario, *value_si)?,
        VariantValue::Text(_) => spec
            .set_display_value(scenario, display)
            .map_err(|_| Error::invalid(key, value, &spec.range_text()))?,
    }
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

/// Set every key of `set` on `scenario`, collecting each refused key with its error; then
/// refuse keys another key of the same set overrode, and keys without effect on the result.
fn set_keys(scenario: &mut Scenario, set: &BTreeMap<String, VariantValue>) -> Vec<(String, Error)> {
    let mut refused = Vec::new();
    let mut applied = Vec::new();
    for (key, value) in set {
        match set_key(scenario, key, value) {
            Ok(Some(display)) => applied.push((key.as_str(), display)),
            Ok(None) => {}
            Err(error) => refused.push((key.clone(), error)),
        }
    }
    for (key, display) in applied {
        let Some(spec) = registry::find(key) else {
            continue;
        };
        let now = spec.display_value(scenario);
        let expected = if (now - display).abs() > 1e-9 * display.abs().max(1.0) {
            "a value that no other key of the same variant changes (two keys set the same parameter)"
        } else if !spec.applies(scenario) {
            "a key that applies to this variant (it has no effect here, e.g. a power-law key on a rough profile or a Winkler key on the single spring)"
        } else {
            continue;
        };
        refused.push((key.to_string(), Error::invalid(key, &set[key], expected)));
    }
    refused
}

/// Variant `index` of `base` applied to a copy of `base` without variants, every refused key
/// as a problem.
fn overridden(base: &Scenario, index: usize) -> std::result::Result<Scenario, Vec<Problem>> {
    let variant = &base.variants[index];
    let name = variant_name(index, variant);
    let mut scenario = base.clone();
    scenario.variants.clear();
    let problems: Vec<Problem> = set_keys(&mut scenario, &variant.set)
        .into_iter()
        .map(|(key, error)| Problem {
            variant: Some(index),
            key: Some(key),
            error: in_variant(&name, error),
        })
        .collect();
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
    match base_errors(&scenario).into_iter().next() {
        Some(error) => Err(in_variant(&variant_name(index, variant), error)),
        None => Ok(scenario),
    }
}

/// `base` with the keys of `set` applied, its variants kept, the first refused key's error
/// named in `context` (see [`Scenario::with_overrides`]).
pub(super) fn with_overrides(
    base: &Scenario,
    context: &str,
    set: &BTreeMap<String, VariantValue>,
) -> Result<Scenario> {
    let mut scenario = base.clone();
    match set_keys(&mut scenario, set).into_iter().next() {
        Some((_, error)) => Err(in_variant(context, error)),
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
                base_errors(&scenario)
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
