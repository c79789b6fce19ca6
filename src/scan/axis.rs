//! The values of one axis: listed, evenly spaced or drawn at random, each turned into the
//! overrides it stands for and checked by the parameter registry before anything runs.

use std::collections::BTreeMap;

use rand::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::plan::Axis;
use crate::error::{Error, Result, number_text};
use crate::scenario::registry::{self, ParamKind, ParamSpec};
use crate::scenario::{Scenario, VariantValue};

/// The special key that sets the drive levels: they are the columns of the per-level
/// outputs, so they may be set for the whole plan but not varied along an axis.
const DRIVE_LEVELS_KEY: &str = "drive_levels_pct";

/// One value of an axis: its cell in the rows and the overrides it applies.
#[derive(Debug, Clone, PartialEq)]
pub struct AxisValue {
    /// The value as written in the axis's column.
    pub cell: String,
    /// The registry keys it sets.
    pub set: BTreeMap<String, VariantValue>,
}

/// Every value of `axis`, each checked on `base` through the registry; an error names
/// `origin` (the plan), the axis and the value with the parameter's range.
pub fn axis_values(axis: &Axis, base: &Scenario, origin: &str) -> Result<Vec<AxisValue>> {
    let context = |what: &str| format!("{origin}: axis {what}");
    let values = match axis {
        Axis::List { key, values } => {
            let spec = spec_of(key, origin)?;
            nonempty(values.len(), &context(key))?;
            values
                .iter()
                .map(|v| single(spec, v.clone()))
                .collect::<Vec<_>>()
        }
        Axis::Range {
            key,
            from,
            to,
            count,
        } => {
            let spec = numeric_spec(key, origin, "Range")?;
            nonempty(*count, &context(key))?;
            evenly_spaced(*from, *to, *count)
                .into_iter()
                .map(|v| single(spec, VariantValue::Number(v)))
                .collect()
        }
        Axis::Random {
            key,
            low,
            high,
            count,
            seed,
        } => {
            let spec = numeric_spec(key, origin, "Random")?;
            nonempty(*count, &context(key))?;
            if !(low.is_finite() && high.is_finite() && low <= high) {
                return Err(Error::invalid(
                    &context(key),
                    format!("low {} high {}", number_text(*low), number_text(*high)),
                    "finite bounds with low <= high",
                ));
            }
            if matches!(spec.kind, ParamKind::Integer) && low.ceil() > high.floor() {
                return Err(Error::invalid(
                    &context(key),
                    format!("low {} high {}", number_text(*low), number_text(*high)),
                    "bounds with a whole number between them (the parameter is a whole number)",
                ));
            }
            random_draws(spec, *low, *high, *count, *seed)
                .into_iter()
                .map(|v| single(spec, VariantValue::Number(v)))
                .collect()
        }
        Axis::Cases { name, cases } => {
            nonempty(cases.len(), &context(name))?;
            cases
                .iter()
                .map(|case| AxisValue {
                    cell: case.label.clone(),
                    set: case.set.clone(),
                })
                .collect()
        }
    };
    for value in &values {
        if value.set.contains_key(DRIVE_LEVELS_KEY) {
            return Err(Error::invalid(
                &context(axis.name()),
                DRIVE_LEVELS_KEY,
                "a registry key other than drive_levels_pct (the drive levels are the columns of the per-level outputs: set them in the plan's `set`)",
            ));
        }
        base.with_overrides(
            &context(&format!("{} = {}", axis.name(), value.cell)),
            &value.set,
        )?;
    }
    Ok(values)
}

/// The single override `key = value` of a value axis.
fn single(spec: &ParamSpec, value: VariantValue) -> AxisValue {
    let cell = match &value {
        VariantValue::Number(v) => number_text(*v),
        VariantValue::Text(t) => t.clone(),
    };
    AxisValue {
        cell,
        set: BTreeMap::from([(spec.key.to_string(), value)]),
    }
}

/// The registry's parameter `key`, or an error listing the keys.
fn spec_of(key: &str, origin: &str) -> Result<&'static ParamSpec> {
    registry::find(key).ok_or_else(|| {
        let keys: Vec<&str> = registry::registry().iter().map(|p| p.key).collect();
        Error::invalid(
            &format!("{origin}: axis key"),
            format!("'{key}'"),
            &format!("a parameter key, one of {}", keys.join(", ")),
        )
    })
}

/// A numeric parameter for a `Range` or `Random` axis (a choice is only listed).
fn numeric_spec(key: &str, origin: &str, axis: &str) -> Result<&'static ParamSpec> {
    let spec = spec_of(key, origin)?;
    if let ParamKind::Choice(options) = spec.kind {
        return Err(Error::invalid(
            &format!("{origin}: axis {key}"),
            axis,
            &format!(
                "a List of choice names for a choice ({})",
                options.join(", ")
            ),
        ));
    }
    Ok(spec)
}

fn nonempty(count: usize, context: &str) -> Result<()> {
    if count == 0 {
        return Err(Error::invalid(context, 0, "at least one value"));
    }
    Ok(())
}

/// `count` values from `from` to `to`, both ends exact.
fn evenly_spaced(from: f64, to: f64, count: usize) -> Vec<f64> {
    if count == 1 {
        return vec![from];
    }
    (0..count)
        .map(|k| match k {
            0 => from,
            k if k + 1 == count => to,
            k => from + (to - from) * k as f64 / (count - 1) as f64,
        })
        .collect()
}

/// `count` uniform draws from `[low, high]` (whole numbers for a whole-number parameter).
///
/// The draws are made here from the raw 64-bit ChaCha8 stream rather than with `rand`'s
/// distributions, whose algorithms may change between releases: a plan must expand into the
/// same scenarios on every host of a cluster and in every later version, or the shards of one
/// scan would not fit together.
fn random_draws(spec: &ParamSpec, low: f64, high: f64, count: usize, seed: u64) -> Vec<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let whole = matches!(spec.kind, ParamKind::Integer);
    (0..count)
        .map(|_| {
            let bits = rng.next_u64();
            if whole {
                let (first, last) = (low.ceil(), high.floor());
                let span = (last - first + 1.0).max(1.0) as u128;
                first + ((u128::from(bits) * span) >> 64) as f64
            } else {
                let unit = (bits >> 11) as f64 / (1u64 << 53) as f64;
                low + (high - low) * unit
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_include_both_ends_and_draws_repeat_for_a_seed() {
        assert_eq!(evenly_spaced(1.0, 20.0, 20)[19], 20.0);
        assert_eq!(evenly_spaced(0.1, 0.3, 3), [0.1, 0.2, 0.3]);
        let seed = registry::find("surface.seed").unwrap();
        let a = random_draws(seed, 1.0, 6.0, 50, 7);
        assert_eq!(a, random_draws(seed, 1.0, 6.0, 50, 7));
        assert!(
            a.iter()
                .all(|v| v.fract() == 0.0 && (1.0..=6.0).contains(v))
        );
        for face in 1..=6 {
            assert!(a.contains(&f64::from(face)), "{face} drawn in 50 throws");
        }
        let mass = registry::find("vibrator.plate_mass_kg").unwrap();
        let m = random_draws(mass, 2000.0, 2400.0, 100, 1);
        assert!(
            m.iter()
                .all(|v| (2000.0..=2400.0).contains(v) && v.fract() != 0.0)
        );
        assert_ne!(m, random_draws(mass, 2000.0, 2400.0, 100, 2));
    }

    #[test]
    fn values_outside_the_range_name_the_plan_the_axis_and_the_range() {
        let base = Scenario::paper_reference();
        let axis = Axis::List {
            key: "vibrator.plate_mass_kg".into(),
            values: vec![VariantValue::Number(2000.0), VariantValue::Number(-5.0)],
        };
        let e = axis_values(&axis, &base, "plan.ron")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("plan.ron") && e.contains("vibrator.plate_mass_kg") && e.contains("-5"),
            "{e}"
        );
        assert!(e.contains("100 to 10000 kg"), "{e}");
        let choice = Axis::Range {
            key: "model.kind".into(),
            from: 0.0,
            to: 1.0,
            count: 2,
        };
        let e = axis_values(&choice, &base, "plan.ron")
            .unwrap_err()
            .to_string();
        assert!(e.contains("a List of choice names"), "{e}");
        let unknown = Axis::List {
            key: "soil.colour".into(),
            values: vec![VariantValue::Number(1.0)],
        };
        let e = axis_values(&unknown, &base, "plan.ron")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("'soil.colour'") && e.contains("surface.seed"),
            "{e}"
        );
    }
}
