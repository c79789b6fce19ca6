//! What one adjustable parameter is: its key, label, unit, range and step, and how it is read,
//! set, checked and shown on the plain data ([`crate::scenario::data`]).

use crate::error::{Error, Result, number_text};
use crate::scenario::data::Scenario;

/// The key of the grid spacing, whose smallest value is the explorer's finest grid only: in a
/// preset, a variant or on the command line any spacing above 0 is valid, and a finer grid is
/// refused only when it would not fit in memory.
pub const GRID_SPACING_KEY: &str = "surface.grid_spacing_m";

/// How a parameter's value is edited.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ParamKind {
    /// A real number in `[min, max]` (display units).
    Continuous,
    /// A whole number in `[min, max]`.
    Integer,
    /// One of a few named options; the value is the option's index.
    Choice(&'static [&'static str]),
}

/// One adjustable parameter.
#[derive(Clone, Copy)]
pub struct ParamSpec {
    /// Stable key, e.g. `surface.max_height_m`.
    pub key: &'static str,
    /// Group heading in the parameter pane.
    pub group: &'static str,
    /// Short label.
    pub label: &'static str,
    /// Display unit (empty for dimensionless).
    pub unit: &'static str,
    /// SI value = display value × scale.
    pub scale: f64,
    /// Smallest valid display value.
    pub min: f64,
    /// Largest valid display value.
    pub max: f64,
    /// Nudge step in display units (Shift ×10, Alt ×0.1).
    pub step: f64,
    /// How it is edited.
    pub kind: ParamKind,
    /// What it means physically and what to watch when it changes.
    pub help: &'static str,
    /// Reads the value in SI.
    pub(super) get: fn(&Scenario) -> f64,
    /// Writes a value in SI (unchecked: every public setter checks first).
    pub(super) set: fn(&mut Scenario, f64),
    /// Whether the parameter matters for a scenario.
    pub(super) applies: fn(&Scenario) -> bool,
}

impl std::fmt::Debug for ParamSpec {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ParamSpec").field("key", &self.key).finish()
    }
}

impl ParamSpec {
    /// The value in display units.
    pub fn display_value(&self, scenario: &Scenario) -> f64 {
        (self.get)(scenario) / self.scale
    }

    /// Whether the parameter matters for this scenario (e.g. the power-law exponent only for a
    /// power-law surface); others are shown dimmed.
    pub fn applies(&self, scenario: &Scenario) -> bool {
        (self.applies)(scenario)
    }

    /// Whether a display value is inside the range (and whole, for integers and choices).
    pub fn accepts(&self, value: f64) -> bool {
        value.is_finite()
            && value >= self.min
            && value <= self.max
            && (!matches!(self.kind, ParamKind::Integer | ParamKind::Choice(_))
                || value.fract() == 0.0)
    }

    /// Set from a display value, refusing values outside the range (never clamping).
    pub fn set_display_value(&self, scenario: &mut Scenario, value: f64) -> Result<()> {
        if !self.accepts(value) {
            return Err(Error::invalid(
                self.label,
                number_text(value),
                &self.range_text(),
            ));
        }
        (self.set)(scenario, value * self.scale);
        Ok(())
    }

    /// Set from a value in SI (the unit the key names), refusing values [`ParamSpec::check_si`]
    /// refuses: the setter of presets, variants and the command line.
    pub fn set_si(&self, scenario: &mut Scenario, value_si: f64) -> Result<()> {
        self.check_si(value_si)?;
        (self.set)(scenario, value_si);
        Ok(())
    }

    /// Check this parameter's value in `scenario` against the range (see [`ParamSpec::check_si`]).
    pub fn check(&self, scenario: &Scenario) -> Result<()> {
        self.check_si((self.get)(scenario))
    }

    /// Check a value in SI (the unit the key names) against the range; the error names the
    /// key, the value and the range in display units and in SI. The grid spacing is checked
    /// against its coarsest end only (see [`GRID_SPACING_KEY`]).
    pub fn check_si(&self, value_si: f64) -> Result<()> {
        if self.key == GRID_SPACING_KEY {
            return self.check_above_zero_si(value_si);
        }
        if self.accepts(value_si / self.scale) {
            Ok(())
        } else {
            Err(Error::invalid(
                self.key,
                number_text(value_si),
                &self.range_with_si(),
            ))
        }
    }

    /// Check a value in SI: above 0 and at most the range's end.
    fn check_above_zero_si(&self, value_si: f64) -> Result<()> {
        let max_si = self.max * self.scale;
        if value_si.is_finite() && value_si > 0.0 && value_si <= max_si {
            Ok(())
        } else {
            Err(Error::invalid(
                self.key,
                number_text(value_si),
                &format!(
                    "a number above 0 and at most {} {} (in SI: {})",
                    self.max,
                    self.unit,
                    number_text(max_si)
                ),
            ))
        }
    }

    /// The range in words, in display units and, where they differ, in SI too.
    pub fn range_with_si(&self) -> String {
        match self.kind {
            ParamKind::Continuous if self.scale != 1.0 => format!(
                "{} (in SI: {} to {})",
                self.range_text(),
                format_number(self.min * self.scale),
                format_number(self.max * self.scale)
            ),
            _ => self.range_text(),
        }
    }

    /// The valid range in words, e.g. `0.001 to 50 mm`.
    pub fn range_text(&self) -> String {
        match self.kind {
            ParamKind::Choice(options) => format!("one of {}", options.join(", ")),
            ParamKind::Integer => format!("a whole number from {} to {}", self.min, self.max),
            ParamKind::Continuous => format!("{} to {} {}", self.min, self.max, self.unit)
                .trim_end()
                .to_string(),
        }
    }

    /// Parse typed text (display units; for a choice, its name or index) and set it.
    pub fn set_from_text(&self, scenario: &mut Scenario, text: &str) -> Result<()> {
        let text = text.trim();
        let value = match self.kind {
            ParamKind::Choice(options) => options
                .iter()
                .position(|o| o.eq_ignore_ascii_case(text))
                .map(|i| i as f64)
                .or_else(|| text.parse::<f64>().ok()),
            _ => text.parse::<f64>().ok(),
        };
        match value {
            Some(v) => self.set_display_value(scenario, v),
            None => Err(Error::invalid(
                self.label,
                format!("'{text}'"),
                &self.range_text(),
            )),
        }
    }

    /// Nudge by `steps` steps (negative: down); a step beyond the range stops at the end of
    /// the range, and choices wrap around.
    pub fn nudge(&self, scenario: &mut Scenario, steps: f64) {
        let current = self.display_value(scenario);
        let next = match self.kind {
            ParamKind::Choice(options) => {
                let n = options.len() as f64;
                (current + steps.signum()).rem_euclid(n)
            }
            ParamKind::Integer => (current + (steps * self.step).round()).clamp(self.min, self.max),
            ParamKind::Continuous => {
                let raw = current + steps * self.step;
                // Keep values on a tidy grid of the step so repeated nudges do not drift.
                let tidy = (raw / (self.step * 0.1)).round() * self.step * 0.1;
                tidy.clamp(self.min, self.max)
            }
        };
        (self.set)(scenario, next * self.scale);
    }

    /// The value as shown, e.g. `1.00 mm`, `Winkler`.
    pub fn format_value(&self, scenario: &Scenario) -> String {
        let v = self.display_value(scenario);
        match self.kind {
            ParamKind::Choice(options) => {
                options.get(v as usize).copied().unwrap_or("?").to_string()
            }
            ParamKind::Integer => format!("{v:.0}"),
            ParamKind::Continuous => format!("{} {}", format_number(v), self.unit)
                .trim_end()
                .to_string(),
        }
    }
}

/// A number with about four significant digits, without a trailing zero run.
pub fn format_number(v: f64) -> String {
    if v == 0.0 {
        return "0".to_string();
    }
    let digits = (3 - v.abs().log10().floor() as i32).clamp(0, 6) as usize;
    let s = format!("{v:.digits$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}
