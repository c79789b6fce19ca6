//! `vibrocontact calibrate`: the calibration scan of docs/model.md#the-paper-reference-scenario
//! (docs/dynamics.md). For every
//! combination of the Winkler model's free choices — plate mass, k_c : k_g, ground damping ratio
//! (a value or `auto`) and unit-stiffness fraction — fit the model to the scenario's curve and
//! print the resonance at each drive level and how far the plate decouples at the highest.
//! This is how the shipped paper-reference presets were calibrated, and how a user calibrates
//! the model to their own vibrator. The calibration is a scan plan (docs/scans.md) with one
//! axis per free choice, run through the same code as `vibrocontact scan`.

use std::collections::BTreeMap;

use anyhow::{Context, Result, bail};
use clap::Args;
use vibrocontact::error::number_text;
use vibrocontact::monitor::Monitor;
use vibrocontact::scan::{Axis, Combine, Outputs, Row, ScanPlan, compute_rows, expand};
use vibrocontact::scenario::registry::format_number;
use vibrocontact::scenario::{Damping, Scenario, Variant, VariantValue};

use super::common::{DampingArg, PresetArg, damping, drive_level, registry_value};

/// Options of `vibrocontact calibrate`; every list is comma separated.
#[derive(Debug, Args)]
#[command(allow_negative_numbers = true)]
pub struct CalibrateArgs {
    #[command(flatten)]
    preset: PresetArg,
    /// Plate masses to try, in kg [default: the preset's]
    #[arg(long = "mass-kg", allow_hyphen_values = true, value_name = "M,...", value_delimiter = ',',
          value_parser = registry_value("vibrator.plate_mass_kg", "kg", 1.0))]
    masses_kg: Vec<f64>,
    /// k_c : k_g ratios to try [default: the preset's]
    #[arg(long = "ratio", allow_hyphen_values = true, value_name = "R,...", value_delimiter = ',',
          value_parser = registry_value("model.contact_to_ground_stiffness_ratio", "", 1.0))]
    ratios: Vec<f64>,
    /// Ground damping ratios to try, each a number or `auto` [default: the preset's]
    #[arg(long = "damping", allow_hyphen_values = true, value_name = "Z,...", value_delimiter = ',',
          value_parser = damping("model.ground_damping_ratio", "", 1.0))]
    damping: Vec<DampingArg>,
    /// Unit-stiffness fractions to try [default: the preset's]
    #[arg(long = "fraction", allow_hyphen_values = true, value_name = "F,...", value_delimiter = ',',
          value_parser = registry_value("model.unit_stiffness_fraction", "", 1.0))]
    fractions: Vec<f64>,
    /// Drive levels to run, in % [default: 10,90]
    #[arg(
        long = "levels",
        allow_hyphen_values = true,
        value_name = "L,...",
        value_delimiter = ',',
        default_value = "10,90",
        value_parser = drive_level
    )]
    levels_pct: Vec<f64>,
    /// Print the calibration as a scan plan (RON) instead of running it: run it on a cluster
    /// with `vibrocontact scan PLAN.ron --shard K/N` (docs/scans.md)
    #[arg(long)]
    print_plan: bool,
}

/// A registry-key axis of the values given, or of the preset's single value.
fn list_axis(key: &str, given: &[f64], preset: f64) -> Axis {
    let values = if given.is_empty() {
        vec![preset]
    } else {
        given.to_vec()
    };
    Axis::List {
        key: key.to_string(),
        values: values.into_iter().map(VariantValue::Number).collect(),
    }
}

/// The damping axis: each case a ground damping ratio, or `auto`.
fn damping_axis(given: &[DampingArg], preset: Damping) -> Axis {
    let values: Vec<Damping> = if given.is_empty() {
        vec![preset]
    } else {
        given.iter().map(|DampingArg(d)| *d).collect()
    };
    let cases = values
        .into_iter()
        .map(|d| match d {
            Damping::Auto => Variant {
                label: "auto".into(),
                set: BTreeMap::from([(
                    "model.ground_damping_mode".to_string(),
                    VariantValue::Text("auto".into()),
                )]),
            },
            Damping::Value(zeta) => Variant {
                label: number_text(zeta),
                set: BTreeMap::from([(
                    "model.ground_damping_ratio".to_string(),
                    VariantValue::Number(zeta),
                )]),
            },
        })
        .collect();
    Axis::Cases {
        name: "damping".into(),
        cases,
    }
}

/// The calibration as a scan plan on `preset` (whose values fill the axes not given).
fn plan(args: &CalibrateArgs, preset: &Scenario) -> ScanPlan {
    let levels: Vec<String> = args.levels_pct.iter().map(|l| number_text(*l)).collect();
    ScanPlan {
        base: args
            .preset
            .preset
            .clone()
            .unwrap_or_else(|| "paper-reference".into()),
        description: "vibrocontact calibrate: the resonance per level for every combination of the free choices of the Winkler model".into(),
        set: BTreeMap::from([
            ("model.kind".to_string(), VariantValue::Text("Winkler".into())),
            (
                "drive_levels_pct".to_string(),
                VariantValue::Text(levels.join(", ")),
            ),
        ]),
        axes: vec![
            list_axis(
                "vibrator.plate_mass_kg",
                &args.masses_kg,
                preset.vibrator.plate_mass_kg,
            ),
            list_axis(
                "model.contact_to_ground_stiffness_ratio",
                &args.ratios,
                preset.model.contact_to_ground_stiffness_ratio,
            ),
            list_axis(
                "model.unit_stiffness_fraction",
                &args.fractions,
                preset.model.unit_stiffness_fraction,
            ),
            damping_axis(&args.damping, preset.model.ground_damping_ratio),
        ],
        combine: Combine::Grid,
        outputs: Outputs {
            model: true,
            resonance: true,
            decoupling: true,
            ..Outputs::default()
        },
    }
}

/// Run `vibrocontact calibrate`: the plan's rows, computed on every core, as a table.
pub fn run(args: &CalibrateArgs) -> Result<()> {
    let preset = args.preset.scenario()?;
    let plan = plan(args, &preset);
    if args.print_plan {
        let config = ron::ser::PrettyConfig::new().struct_names(false);
        println!("{}", ron::ser::to_string_pretty(&plan, config)?);
        return Ok(());
    }
    let expanded = expand(&plan, &preset, "calibrate")?;
    let rows = compute_rows(&expanded, &Monitor::none())?;
    if let Some(failed) = rows.iter().find_map(|r| r.error().map(str::to_string)) {
        bail!("{failed}");
    }
    let column = |name: &str| {
        expanded
            .column(name)
            .with_context(|| format!("the calibration plan has no column {name}"))
    };
    let top = format_number(args.levels_pct[args.levels_pct.len() - 1]);
    let resonance: Vec<usize> = args
        .levels_pct
        .iter()
        .map(|l| column(&format!("resonance_hz_{}pct", format_number(*l))))
        .collect::<Result<_>>()?;
    let [units, zeta, kept, decoupled, separation] = [
        "units".to_string(),
        "ground_damping_ratio".into(),
        "contact_kept".into(),
        format!("decoupled_s_{top}pct"),
        format!("max_separation_m_{top}pct"),
    ]
    .map(|name| column(&name));
    let (units, zeta, kept, decoupled, separation) =
        (units?, zeta?, kept?, decoupled?, separation?);
    let headings: Vec<String> = args
        .levels_pct
        .iter()
        .map(|l| format!("f{l:.0}_hz"))
        .collect();
    println!(
        "mass_kg  kc:kg  fraction  units  zeta   kept  {}  decoupled_s  separation_mm",
        headings.join("  ")
    );
    let number = |row: &Row, k: usize| row.number(k).unwrap_or(f64::NAN);
    for (row, planned) in rows.iter().zip(&expanded.scenarios) {
        let s = &planned.scenario;
        let picks: Vec<String> = resonance
            .iter()
            .map(|&k| format!("{:6.2}", number(row, k)))
            .collect();
        let contact_kept = row.cells[kept] != "false";
        println!(
            "{:7.0}  {:5.2}  {:8.4}  {:5}  {:5.3}  {:4}  {}  {:11.3}  {:13.3}",
            s.vibrator.plate_mass_kg,
            s.model.contact_to_ground_stiffness_ratio,
            s.model.unit_stiffness_fraction,
            row.cells[units],
            number(row, zeta),
            if contact_kept { "yes" } else { "no" },
            picks.join("  "),
            number(row, decoupled),
            number(row, separation) * 1e3
        );
    }
    Ok(())
}
