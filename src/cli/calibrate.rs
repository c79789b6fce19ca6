//! `vibrocontact calibrate`: the calibration scan of docs/model.md#the-paper-reference-scenario
//! (docs/dynamics.md). For every
//! combination of the Winkler model's free choices — plate mass, k_c : k_g, ground damping ratio
//! (a value or `auto`) and unit-stiffness fraction — fit the model to the scenario's curve and
//! print the resonance at each drive level and how far the plate decouples at the highest.
//! This is how the shipped paper-reference presets were calibrated, and how a user calibrates
//! the model to their own vibrator.

use anyhow::Result;
use clap::Args;
use vibrocontact::monitor::Monitor;
use vibrocontact::pipeline::{DynamicsRequest, Pipeline};
use vibrocontact::scenario::ModelKind;
use vibrocontact::spectra::SpectraOptions;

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
}

/// The list given, or the preset's single value.
fn or_preset<T: Clone>(given: &[T], preset: T) -> Vec<T> {
    if given.is_empty() {
        vec![preset]
    } else {
        given.to_vec()
    }
}

/// Run `vibrocontact calibrate`.
pub fn run(args: &CalibrateArgs) -> Result<()> {
    let mut scenario = args.preset.scenario()?;
    scenario.model.kind = ModelKind::Winkler;
    scenario.drive_levels_pct = args.levels_pct.clone();
    let masses = or_preset(&args.masses_kg, scenario.vibrator.plate_mass_kg);
    let ratios = or_preset(
        &args.ratios,
        scenario.model.contact_to_ground_stiffness_ratio,
    );
    let fractions = or_preset(&args.fractions, scenario.model.unit_stiffness_fraction);
    let damping = if args.damping.is_empty() {
        vec![scenario.model.ground_damping_ratio]
    } else {
        args.damping.iter().map(|DampingArg(d)| *d).collect()
    };
    // The curve is solved once: every combination changes only what the model stage keys on.
    let monitor = Monitor::none();
    let mut pipeline = Pipeline::new();
    pipeline.curve(&scenario, &monitor)?;
    let levels: Vec<String> = args
        .levels_pct
        .iter()
        .map(|l| format!("f{l:.0}_hz"))
        .collect();
    println!(
        "mass_kg  kc:kg  fraction  units  zeta   kept  {}  decoupled_s  separation_mm",
        levels.join("  ")
    );
    for &mass in &masses {
        for &ratio in &ratios {
            for &fraction in &fractions {
                for &ground in &damping {
                    let mut s = scenario.clone();
                    s.vibrator.plate_mass_kg = mass;
                    s.model.contact_to_ground_stiffness_ratio = ratio;
                    s.model.unit_stiffness_fraction = fraction;
                    s.model.ground_damping_ratio = ground;
                    s.validate()?;
                    let staged = pipeline.dynamics(
                        &DynamicsRequest::of(&s),
                        &SpectraOptions::default(),
                        &monitor,
                    )?;
                    let (damped, runs) = (&staged.damped, &staged.runs);
                    let picks: Vec<String> = staged
                        .spectra
                        .iter()
                        .map(|p| format!("{:6.2}", p.resonance.frequency_hz))
                        .collect();
                    let top = &runs[runs.len() - 1].decoupling;
                    let kept = damped.damping.search.is_none_or(|a| a.contact_kept);
                    println!(
                        "{mass:7.0}  {ratio:5.2}  {fraction:8.4}  {:5}  {:5.3}  {:4}  {}  {:11.3}  {:13.3}",
                        damped.model.unit_count(),
                        damped.damping.value,
                        if kept { "yes" } else { "no" },
                        picks.join("  "),
                        top.decoupled_time_s,
                        top.max_separation_m * 1e3
                    );
                }
            }
        }
    }
    Ok(())
}
