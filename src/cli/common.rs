//! Options shared by several subcommands, and output helpers.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Duration;

use anyhow::{Context, Result};
use clap::{Args, ValueEnum};
use vibrocontact::atomic_file::{Overwrite, write_atomically};
use vibrocontact::contact::LevelStats;
use vibrocontact::scenario::{Scenario, SurfaceKind};

/// The paper's profiles and the flat reference, as the command line names them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ProfileArg {
    /// Profile a: the 10 x 10 lattice.
    A,
    /// Profile b: 10 x 10 + 30 x 30.
    B,
    /// Profile c: 10 x 10 + 30 x 30 + 90 x 90 (the reference).
    C,
    /// A flat surface (the flat-punch reference).
    Flat,
}

impl ProfileArg {
    fn kind(self) -> SurfaceKind {
        match self {
            ProfileArg::A => SurfaceKind::ProfileA,
            ProfileArg::B => SurfaceKind::ProfileB,
            ProfileArg::C => SurfaceKind::ProfileC,
            ProfileArg::Flat => SurfaceKind::Flat,
        }
    }
}

/// The scenario and surface options of `curve` and `surface`. Options override the preset;
/// without a preset the paper-reference scenario is used.
#[derive(Debug, Clone, Args)]
pub struct ScenarioArgs {
    /// Scenario preset (RON) to start from [default: the shipped paper-reference]
    #[arg(long, value_name = "FILE")]
    pub preset: Option<PathBuf>,
    /// Surface profile
    #[arg(long, value_enum)]
    pub profile: Option<ProfileArg>,
    /// Seed of the random lattices of the rough profiles
    #[arg(long, value_name = "N")]
    pub seed: Option<u64>,
    /// Maximum height of the rough profile, in mm
    #[arg(long, value_name = "H")]
    pub max_height_mm: Option<f64>,
    /// Grid spacing, in mm
    #[arg(long, value_name = "D")]
    pub grid_mm: Option<f64>,
    /// Low-pass cutoff wavelength of the rough profiles, in mm
    #[arg(long, value_name = "L")]
    pub lowpass_mm: Option<f64>,
    /// Soil shear modulus G, in MPa
    #[arg(long, value_name = "G")]
    pub soil_shear_mpa: Option<f64>,
    /// Soil Poisson ratio, in [0, 0.5]
    #[arg(long, value_name = "NU")]
    pub soil_poisson: Option<f64>,
    /// Import a measured height map (.npy float64/float32, or .csv; heights in m)
    #[arg(long, value_name = "FILE", requires = "spacing_mm", conflicts_with_all = ["profile", "seed", "max_height_mm", "grid_mm", "lowpass_mm"])]
    pub surface: Option<PathBuf>,
    /// Grid spacing of the imported height map, in mm
    #[arg(long, value_name = "D", requires = "surface")]
    pub spacing_mm: Option<f64>,
}

impl ScenarioArgs {
    /// The preset (or the default) with every given option applied, validated.
    pub fn scenario(&self) -> Result<Scenario> {
        let mut scenario = match &self.preset {
            Some(path) => Scenario::load(path)?,
            None => Scenario::paper_reference(),
        };
        let s = &mut scenario.surface;
        if let Some(p) = self.profile {
            s.kind = p.kind();
        }
        if let Some(seed) = self.seed {
            s.seed = seed;
        }
        if let Some(h) = self.max_height_mm {
            s.max_height_m = h * 1e-3;
        }
        if let Some(d) = self.grid_mm {
            s.grid_spacing_m = d * 1e-3;
        }
        if let Some(l) = self.lowpass_mm {
            s.lowpass_cutoff_m = l * 1e-3;
        }
        if let Some(path) = &self.surface {
            s.kind = SurfaceKind::Imported;
            s.imported_path = Some(path.clone());
        }
        if let Some(d) = self.spacing_mm {
            s.grid_spacing_m = d * 1e-3;
        }
        if let Some(g) = self.soil_shear_mpa {
            scenario.soil.shear_modulus_pa = g * 1e6;
        }
        if let Some(nu) = self.soil_poisson {
            scenario.soil.poisson_ratio = nu;
        }
        scenario
            .validate()
            .map_err(|e| anyhow::anyhow!(command_line_names(&e.to_string())))?;
        Ok(scenario)
    }
}

/// Translate the scenario's parameter names in an error into the options that set them.
fn command_line_names(message: &str) -> String {
    const NAMES: [(&str, &str); 6] = [
        ("surface.max_height_m", "--max-height-mm (given in m here)"),
        (
            "surface.grid_spacing_m",
            "--grid-mm / --spacing-mm (given in m here)",
        ),
        ("surface.lowpass_cutoff_m", "--lowpass-mm (given in m here)"),
        (
            "soil.shear_modulus_pa",
            "--soil-shear-mpa (given in Pa here)",
        ),
        ("soil.poisson_ratio", "--soil-poisson"),
        ("curve.max_force_n", "--max-force-kn (given in N here)"),
    ];
    NAMES
        .iter()
        .fold(message.to_string(), |m, (from, to)| m.replace(from, to))
}

/// Write `fill`'s output to `path` atomically (refusing to overwrite unless forced), or to
/// standard output when there is no path.
pub fn write_output(
    path: Option<&Path>,
    force: bool,
    fill: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<()> {
    match path {
        Some(path) => {
            let overwrite = if force {
                Overwrite::Allow
            } else {
                Overwrite::Refuse
            };
            write_atomically(path, overwrite, fill)?;
            Ok(())
        }
        None => {
            let stdout = std::io::stdout();
            let mut lock = stdout.lock();
            fill(&mut lock).context("writing to standard output")?;
            Ok(())
        }
    }
}

/// Refuse, before any work, output files that exist when `--force` was not given.
pub fn refuse_existing(paths: &[Option<&Path>], force: bool) -> Result<()> {
    if force {
        return Ok(());
    }
    let existing: Vec<String> = paths
        .iter()
        .flatten()
        .filter(|p| p.exists() && std::fs::metadata(p).is_ok_and(|m| m.is_file()))
        .map(|p| p.display().to_string())
        .collect();
    if !existing.is_empty() {
        anyhow::bail!(
            "{}: already exists; refusing to overwrite it (use --force to replace it)",
            existing.join(", ")
        );
    }
    Ok(())
}

/// A value > 0 from the command line, in its display unit, or an error naming the option.
pub fn positive_option(name: &str, value: f64, unit: &str) -> Result<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        anyhow::bail!("{name} = {value} is not valid: expected a finite number > 0 ({unit})")
    }
}

/// One line of a `--timing` report.
pub fn timing_line(stage: &str, detail: &str, elapsed: Duration) {
    eprintln!(
        "  {stage:<14} {detail:<44} {:>9.3} s",
        elapsed.as_secs_f64()
    );
}

/// `--timing` lines for the grids of a contact computation.
pub fn timing_levels(levels: &[LevelStats]) {
    let n = levels.len();
    for (k, level) in levels.iter().enumerate() {
        let stage = if k + 1 == n {
            "contact grid"
        } else {
            "planning grid"
        };
        timing_line(
            stage,
            &format!(
                "{} x {} @ {:.2} mm, {} solves, {} CG iterations",
                level.rows,
                level.cols,
                level.spacing_m * 1e3,
                level.solves,
                level.iterations
            ),
            level.elapsed,
        );
    }
}
