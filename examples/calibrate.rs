//! Calibration scan of the paper-reference scenario (MODEL.md §10, docs/dynamics.md): for a
//! grid of the unknowns — plate mass, k_c : k_g, ground damping ratio (a value or `auto`) and
//! unit-stiffness fraction — fit the Winkler model to the preset's curve and print the
//! resonance at 10 % and 90 % drive and how far the plate decouples at 90 %.
//!
//!     cargo run --release --example calibrate -- \
//!         --mass 1500,2000,2500 --ratio 1,3,10 --damping 0.1,auto --fraction 0.03
//!
//! Every option takes a comma-separated list; `--preset FILE` starts from another scenario.

use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use vibrocontact::monitor::Monitor;
use vibrocontact::pipeline::{
    DampingRule, DriveSettings, damp_model, fit_model, run_levels, spectra_of_runs,
    surface_and_curve,
};
use vibrocontact::scenario::{Damping, ModelKind, Scenario};
use vibrocontact::spectra::SpectraOptions;

struct Grid {
    preset: Option<PathBuf>,
    masses_kg: Vec<f64>,
    ratios: Vec<f64>,
    damping: Vec<Damping>,
    fractions: Vec<f64>,
    levels_pct: Vec<f64>,
}

fn list(text: &str) -> Result<Vec<f64>> {
    text.split(',')
        .map(|v| {
            v.trim()
                .parse()
                .with_context(|| format!("'{v}' is not a number"))
        })
        .collect()
}

fn parse_args() -> Result<Grid> {
    let reference = Scenario::paper_reference();
    let mut grid = Grid {
        preset: None,
        masses_kg: vec![reference.vibrator.plate_mass_kg],
        ratios: vec![reference.model.contact_to_ground_stiffness_ratio],
        damping: vec![reference.model.ground_damping_ratio],
        fractions: vec![reference.model.unit_stiffness_fraction],
        levels_pct: vec![10.0, 90.0],
    };
    let mut args = std::env::args().skip(1);
    while let Some(flag) = args.next() {
        let value = args
            .next()
            .with_context(|| format!("{flag} needs a value"))?;
        match flag.as_str() {
            "--preset" => grid.preset = Some(PathBuf::from(value)),
            "--mass" => grid.masses_kg = list(&value)?,
            "--ratio" => grid.ratios = list(&value)?,
            "--fraction" => grid.fractions = list(&value)?,
            "--levels" => grid.levels_pct = list(&value)?,
            "--damping" => {
                grid.damping = value
                    .split(',')
                    .map(|v| match v.trim() {
                        "auto" => Ok(Damping::Auto),
                        number => Ok(Damping::Value(number.parse()?)),
                    })
                    .collect::<Result<_>>()?
            }
            other => bail!("unknown option {other}"),
        }
    }
    Ok(grid)
}

fn main() -> Result<()> {
    let grid = parse_args()?;
    let mut scenario = match &grid.preset {
        Some(path) => Scenario::load(path)?,
        None => Scenario::paper_reference(),
    };
    scenario.model.kind = ModelKind::Winkler;
    scenario.drive_levels_pct = grid.levels_pct.clone();
    let (_, curve_run) = surface_and_curve(&scenario, &Monitor::none())?;
    let curve = curve_run.curve;
    let levels: Vec<String> = grid
        .levels_pct
        .iter()
        .map(|l| format!("f{l:.0}_hz"))
        .collect();
    println!(
        "mass_kg  kc:kg  fraction  units  zeta   kept  {}  decoupled_s  separation_mm",
        levels.join("  ")
    );
    for &mass in &grid.masses_kg {
        for &ratio in &grid.ratios {
            for &fraction in &grid.fractions {
                for &damping in &grid.damping {
                    let mut s = scenario.clone();
                    s.vibrator.plate_mass_kg = mass;
                    s.model.contact_to_ground_stiffness_ratio = ratio;
                    s.model.unit_stiffness_fraction = fraction;
                    s.model.ground_damping_ratio = damping;
                    s.validate()?;
                    let settings = DriveSettings::of(&s)?;
                    let fitted = fit_model(&s, &curve)?;
                    let damped = damp_model(
                        &fitted,
                        DampingRule::of(&s),
                        &settings,
                        &s.drive_levels_pct,
                        &Monitor::none(),
                    )?;
                    let runs = run_levels(
                        &damped.model,
                        &settings,
                        &s.drive_levels_pct,
                        &Monitor::none(),
                    )?;
                    let spectra = spectra_of_runs(&runs, &settings, &SpectraOptions::default())?;
                    let picks: Vec<String> = spectra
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
