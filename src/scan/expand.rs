//! A plan expanded into its scenarios, in plan order, each with a stable id: every value and
//! every combination checked by the parameter registry before anything is computed.

use std::collections::BTreeMap;

use super::axis::{AxisValue, axis_values};
use super::outputs::output_columns;
use super::plan::{Combine, Outputs, ScanPlan};
use crate::error::{Error, Result, number_text};
use crate::scenario::{Scenario, VariantValue};

/// The most scenarios one plan may expand into (each is held in memory while the plan runs).
pub const MAX_SCENARIOS: usize = 200_000;

/// The columns every row starts with: the scenario's index in the plan and its id.
pub const INDEX_COLUMN: &str = "scenario";
/// See [`INDEX_COLUMN`].
pub const ID_COLUMN: &str = "id";
/// The last column: empty, or why the scenario could not be computed.
pub const ERROR_COLUMN: &str = "error";

/// One scenario of a plan.
#[derive(Debug, Clone, PartialEq)]
pub struct PlannedScenario {
    /// Position in the plan, from 0.
    pub index: usize,
    /// Stable id: a hash of the scenario's full content, so the same scenario has the same id
    /// on every host, and a row of another plan or base is recognised as such.
    pub id: String,
    /// The value of each axis, as written in its column.
    pub axis_cells: Vec<String>,
    /// The scenario, validated.
    pub scenario: Scenario,
}

/// A plan's scenarios and the columns of its rows.
#[derive(Debug, Clone, PartialEq)]
pub struct Expanded {
    /// Where the plan came from (named in errors and the summary).
    pub origin: String,
    /// The axes' column names.
    pub axis_names: Vec<String>,
    /// What each scenario's row holds.
    pub outputs: Outputs,
    /// The drive levels of every scenario, in %.
    pub levels_pct: Vec<f64>,
    /// The scenarios in plan order.
    pub scenarios: Vec<PlannedScenario>,
}

impl Expanded {
    /// Every column of a row, in order.
    pub fn header(&self) -> Vec<String> {
        let mut header = vec![INDEX_COLUMN.to_string(), ID_COLUMN.to_string()];
        header.extend(self.axis_names.iter().cloned());
        header.extend(self.output_columns());
        header.push(ERROR_COLUMN.to_string());
        header
    }

    /// The output columns.
    pub fn output_columns(&self) -> Vec<String> {
        output_columns(&self.outputs, &self.levels_pct)
    }
}

/// Expand `plan` on `base` (its variants dropped); `origin` names the plan in errors.
pub fn expand(plan: &ScanPlan, base: &Scenario, origin: &str) -> Result<Expanded> {
    let mut start = base.clone();
    start.variants.clear();
    let start = start.with_overrides(&format!("{origin}: set"), &plan.set)?;
    check_outputs(&plan.outputs, origin)?;
    let axis_names: Vec<String> = plan.axes.iter().map(|a| a.name().to_string()).collect();
    for (k, name) in axis_names.iter().enumerate() {
        if axis_names[..k].contains(name) || plan.set.contains_key(name) {
            return Err(Error::invalid(
                &format!("{origin}: axis"),
                format!("'{name}'"),
                "a key no other axis and no key of `set` names",
            ));
        }
    }
    let values: Vec<Vec<AxisValue>> = plan
        .axes
        .iter()
        .map(|axis| axis_values(axis, &start, origin))
        .collect::<Result<_>>()?;
    let combinations = combinations(&values, plan.combine, &axis_names, origin)?;
    let mut scenarios: Vec<PlannedScenario> = Vec::with_capacity(combinations.len());
    let mut ids: BTreeMap<String, usize> = BTreeMap::new();
    for (index, picks) in combinations.into_iter().enumerate() {
        let chosen: Vec<&AxisValue> = picks
            .iter()
            .enumerate()
            .map(|(a, &v)| &values[a][v])
            .collect();
        let axis_cells: Vec<String> = chosen.iter().map(|v| v.cell.clone()).collect();
        let set = joined_set(&chosen, &axis_names, &axis_cells, origin)?;
        let context = format!(
            "{origin}: scenario {index} ({})",
            describe(&axis_names, &axis_cells)
        );
        let scenario = start.with_overrides(&context, &set)?;
        let id = scenario_id(&scenario);
        if let Some(&earlier) = ids.get(&id) {
            return Err(Error::invalid(
                &context,
                "the same scenario as",
                &format!(
                    "a scenario no other one repeats: scenario {earlier} ({}) is the same",
                    describe(&axis_names, &scenarios[earlier].axis_cells)
                ),
            ));
        }
        ids.insert(id.clone(), index);
        scenarios.push(PlannedScenario {
            index,
            id,
            axis_cells,
            scenario,
        });
    }
    Ok(Expanded {
        origin: origin.to_string(),
        axis_names,
        outputs: plan.outputs.clone(),
        levels_pct: start.drive_levels_pct.clone(),
        scenarios,
    })
}

/// `key = value, key = value`: a scenario as errors name it.
pub fn describe(names: &[String], cells: &[String]) -> String {
    if names.is_empty() {
        return "the base".to_string();
    }
    names
        .iter()
        .zip(cells)
        .map(|(n, c)| format!("{n} = {c}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The overrides of one combination; two axes setting one key are refused.
fn joined_set(
    chosen: &[&AxisValue],
    names: &[String],
    cells: &[String],
    origin: &str,
) -> Result<BTreeMap<String, VariantValue>> {
    let mut set = BTreeMap::new();
    for value in chosen {
        for (key, v) in &value.set {
            if set.insert(key.clone(), v.clone()).is_some() {
                return Err(Error::invalid(
                    &format!("{origin}: {}", describe(names, cells)),
                    format!("'{key}'"),
                    "a key set by one axis only",
                ));
            }
        }
    }
    Ok(set)
}

/// The value index of every axis for every scenario, in plan order.
fn combinations(
    values: &[Vec<AxisValue>],
    combine: Combine,
    names: &[String],
    origin: &str,
) -> Result<Vec<Vec<usize>>> {
    let lengths: Vec<usize> = values.iter().map(Vec::len).collect();
    match combine {
        Combine::Zip => {
            let n = lengths.first().copied().unwrap_or(1);
            if let Some(k) = lengths.iter().position(|&l| l != n) {
                return Err(Error::invalid(
                    &format!("{origin}: axis {}", names[k]),
                    format!("{} values", lengths[k]),
                    &format!("{n} values, as many as the first axis (combine: Zip)"),
                ));
            }
            check_count(n, origin)?;
            Ok((0..n).map(|k| vec![k; lengths.len()]).collect())
        }
        Combine::Grid => {
            let total = lengths
                .iter()
                .try_fold(1usize, |acc, &l| acc.checked_mul(l))
                .unwrap_or(usize::MAX);
            check_count(total, origin)?;
            Ok((0..total)
                .map(|mut k| {
                    let mut picks = vec![0; lengths.len()];
                    for (a, &l) in lengths.iter().enumerate().rev() {
                        picks[a] = k % l;
                        k /= l;
                    }
                    picks
                })
                .collect())
        }
    }
}

fn check_count(count: usize, origin: &str) -> Result<()> {
    if count > MAX_SCENARIOS {
        return Err(Error::invalid(
            &format!("{origin}: scenarios"),
            count,
            &format!("at most {MAX_SCENARIOS} scenarios per plan (split the plan)"),
        ));
    }
    Ok(())
}

/// Refuse an empty output set, and curve points that are not finite, positive and distinct.
fn check_outputs(outputs: &Outputs, origin: &str) -> Result<()> {
    if outputs.is_empty() {
        return Err(Error::invalid(
            &format!("{origin}: outputs"),
            "nothing",
            "at least one output (curve points, model, resonance, decoupling or distortion)",
        ));
    }
    for (name, list) in [
        (
            "forces_at_displacements_m",
            &outputs.forces_at_displacements_m,
        ),
        (
            "displacements_at_forces_n",
            &outputs.displacements_at_forces_n,
        ),
    ] {
        for (k, &v) in list.iter().enumerate() {
            if !(v.is_finite() && v > 0.0) || list[..k].contains(&v) {
                return Err(Error::invalid(
                    &format!("{origin}: outputs.{name}"),
                    number_text(v),
                    "distinct finite numbers > 0",
                ));
            }
        }
    }
    Ok(())
}

/// A stable id of a scenario: the FNV-1a hash of its RON text, as 16 hex digits.
///
/// FNV-1a is written out here (a few lines) rather than taken from a crate, and `std`'s
/// hasher is not used because its algorithm may change between Rust releases: ids must stay
/// the same across hosts and versions for shards and resumed runs to fit together.
pub fn scenario_id(scenario: &Scenario) -> String {
    const OFFSET: u64 = 0xcbf2_9ce4_8422_2325;
    const PRIME: u64 = 0x0000_0100_0000_01b3;
    let hash = scenario
        .to_ron()
        .bytes()
        .fold(OFFSET, |h, b| (h ^ u64::from(b)).wrapping_mul(PRIME));
    format!("{hash:016x}")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scan::plan::Axis;

    fn plan(axes: Vec<Axis>, combine: Combine) -> ScanPlan {
        ScanPlan {
            base: "paper-reference".into(),
            description: String::new(),
            set: BTreeMap::new(),
            axes,
            combine,
            outputs: Outputs {
                resonance: true,
                ..Outputs::default()
            },
        }
    }

    fn list(key: &str, values: &[f64]) -> Axis {
        Axis::List {
            key: key.into(),
            values: values.iter().copied().map(VariantValue::Number).collect(),
        }
    }

    #[test]
    fn a_grid_varies_the_last_axis_fastest_and_a_zip_pairs_the_axes() {
        let base = Scenario::paper_reference();
        let axes = vec![
            list("surface.seed", &[1.0, 2.0, 3.0]),
            list("vibrator.plate_mass_kg", &[2000.0, 2400.0]),
        ];
        let grid = expand(&plan(axes.clone(), Combine::Grid), &base, "p").unwrap();
        let cells: Vec<String> = grid
            .scenarios
            .iter()
            .map(|p| p.axis_cells.join(" "))
            .collect();
        assert_eq!(
            cells,
            ["1 2000", "1 2400", "2 2000", "2 2400", "3 2000", "3 2400"]
        );
        assert_eq!(grid.scenarios[3].scenario.surface.seed, 2);
        assert_eq!(grid.scenarios[3].scenario.vibrator.plate_mass_kg, 2400.0);
        let again = expand(&plan(axes.clone(), Combine::Grid), &base, "p").unwrap();
        assert_eq!(again, grid, "the same plan expands to the same ids");
        let e = expand(&plan(axes, Combine::Zip), &base, "p")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("vibrator.plate_mass_kg") && e.contains("3 values"),
            "{e}"
        );
        let zip = vec![
            list("surface.seed", &[1.0, 2.0]),
            list("vibrator.plate_mass_kg", &[2000.0, 2400.0]),
        ];
        let zipped = expand(&plan(zip, Combine::Zip), &base, "p").unwrap();
        let cells: Vec<String> = zipped
            .scenarios
            .iter()
            .map(|p| p.axis_cells.join(" "))
            .collect();
        assert_eq!(cells, ["1 2000", "2 2400"]);
    }

    #[test]
    fn two_axes_on_one_key_and_an_empty_output_set_are_refused() {
        let base = Scenario::paper_reference();
        let twice = vec![list("surface.seed", &[1.0]), list("surface.seed", &[2.0])];
        let e = expand(&plan(twice, Combine::Grid), &base, "p")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("'surface.seed'") && e.contains("no other axis"),
            "{e}"
        );
        let mut nothing = plan(vec![list("surface.seed", &[1.0])], Combine::Grid);
        nothing.outputs = Outputs::default();
        let e = expand(&nothing, &base, "p").unwrap_err().to_string();
        assert!(e.contains("at least one output"), "{e}");
    }
}
