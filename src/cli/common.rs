//! Options shared by several subcommands, and output helpers.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Duration;

use anyhow::{Context, Result, bail};
use clap::{Args, ValueEnum};
use vibrocontact::atomic_file::{Overwrite, write_atomically};
use vibrocontact::contact::LevelStats;
use vibrocontact::error::number_text;
use vibrocontact::presets;
use vibrocontact::scenario::registry::{self, ParamKind, format_number};
use vibrocontact::scenario::{Damping, Scenario, SurfaceKind, SurfaceSpec};
use vibrocontact::surface::import::MeasuredFormat;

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

/// The `--preset` option of every command that starts from a scenario, read the same way
/// everywhere: a preset's name (shipped or saved) or a .ron file.
#[derive(Debug, Clone, Default, Args)]
pub struct PresetArg {
    /// Scenario preset to start from: the name of a shipped or saved preset (see `vibrocontact preset list`) or a .ron file [default: paper-reference]
    #[arg(long, value_name = "NAME|FILE")]
    pub preset: Option<String>,
}

impl PresetArg {
    /// The preset's scenario, or the paper-reference scenario without one.
    pub fn scenario(&self) -> Result<Scenario> {
        Ok(presets::load_or_default(self.preset.as_deref())?)
    }
}

/// The scenario and surface options of `curve` and `surface`. Options override the preset;
/// without a preset the paper-reference scenario is used.
#[derive(Debug, Clone, Args)]
pub struct ScenarioArgs {
    #[command(flatten)]
    pub preset: PresetArg,
    /// Surface profile
    #[arg(long, value_enum)]
    pub profile: Option<ProfileArg>,
    /// Seed of the random lattices of the rough profiles
    #[arg(long, allow_hyphen_values = true, value_name = "N", value_parser = registry_whole("surface.seed"))]
    pub seed: Option<u64>,
    /// Maximum height of the rough profile, in mm
    #[arg(long, allow_hyphen_values = true, value_name = "H", value_parser = registry_value("surface.max_height_m", "mm", 1e-3))]
    pub max_height_mm: Option<f64>,
    /// Grid spacing, in mm
    #[arg(long, allow_hyphen_values = true, value_name = "D", value_parser = grid_spacing_mm)]
    pub grid_mm: Option<f64>,
    /// Low-pass cutoff wavelength of the rough profiles, in mm
    #[arg(long, allow_hyphen_values = true, value_name = "L", value_parser = registry_value("surface.lowpass_cutoff_m", "mm", 1e-3))]
    pub lowpass_mm: Option<f64>,
    /// Soil shear modulus G, in MPa
    #[arg(long, allow_hyphen_values = true, value_name = "G", value_parser = registry_value("soil.shear_modulus_pa", "MPa", 1e6))]
    pub soil_shear_mpa: Option<f64>,
    /// Soil Poisson ratio, in [0, 0.5]
    #[arg(long, allow_hyphen_values = true, value_name = "NU", value_parser = registry_value("soil.poisson_ratio", "", 1.0))]
    pub soil_poisson: Option<f64>,
    /// Import a measured surface (heights in m): a .npy (float64/float32) or .csv grid, a
    /// GeoTIFF height map (.tif) or an XYZ point cloud (.xyz)
    #[arg(long, value_name = "FILE", conflicts_with_all = ["profile", "seed", "max_height_mm", "grid_mm", "lowpass_mm"])]
    pub surface: Option<PathBuf>,
    /// Grid spacing of the imported surface, in mm: a .npy/.csv grid's pixel size (required),
    /// a GeoTIFF's (overriding its pixel-scale tag), the gridding step of an XYZ cloud
    #[arg(long, allow_hyphen_values = true, value_name = "D", value_parser = grid_spacing_mm)]
    pub spacing_mm: Option<f64>,
}

impl ScenarioArgs {
    /// The preset (or the default) with every given option applied, validated.
    pub fn scenario(&self) -> Result<Scenario> {
        self.scenario_importing(self.surface.as_deref())
    }

    /// [`Self::scenario`] with the surface imported from `import` (with `--spacing-mm`).
    pub fn scenario_importing(&self, import: Option<&Path>) -> Result<Scenario> {
        let mut scenario = self.preset.scenario()?;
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
        match (import, self.spacing_mm) {
            (Some(path), spacing_mm) => import_spacing(s, path, spacing_mm)?,
            (None, Some(_)) => {
                bail!("--spacing-mm applies to an imported surface (--surface FILE)")
            }
            (None, None) => {}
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

/// Import `path` with `--spacing-mm`: the pixel size a .npy/.csv grid needs, a GeoTIFF's
/// pixel size, an XYZ cloud's gridding step (the preset's grid spacing when not given).
fn import_spacing(s: &mut SurfaceSpec, path: &Path, spacing_mm: Option<f64>) -> Result<()> {
    let format = MeasuredFormat::of(path)?;
    s.kind = SurfaceKind::Imported;
    s.imported_path = Some(path.to_path_buf());
    match spacing_mm {
        Some(d) => {
            s.grid_spacing_m = d * 1e-3;
            if format == MeasuredFormat::GeoTiff {
                s.imported_pixel_m = Some(d * 1e-3);
            }
        }
        None if format.needs_spacing() => bail!(
            "--spacing-mm is required for the {} {}: its pixel size",
            format.name(),
            path.display()
        ),
        None => {}
    }
    Ok(())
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

// Value parsers: every numeric option is checked as it is parsed, so that a bad value is
// refused before any work with an error naming the option, the value as given and the range.

/// A number from option text, or why it is not one (with the range expected).
fn parse_number(text: &str, range: &str) -> std::result::Result<f64, String> {
    text.trim()
        .parse::<f64>()
        .map_err(|_| format!("'{text}' is not a number: expected {range}"))
}

/// A value parser for an option in `unit` (`si_per_unit` SI units each) that sets the registry
/// parameter `key` ([`vibrocontact::scenario::registry`]): the value as given, refused outside the
/// parameter's range (stated in the option's unit).
pub fn registry_value(
    key: &'static str,
    unit: &'static str,
    si_per_unit: f64,
) -> impl Fn(&str) -> std::result::Result<f64, String> + Clone + Send + Sync + 'static {
    move |text: &str| {
        let spec = registry::find(key).ok_or_else(|| format!("{key} is not a parameter"))?;
        let per_display_unit = spec.scale / si_per_unit;
        let range = match spec.kind {
            ParamKind::Continuous => format!(
                "{} to {} {unit}",
                format_number(spec.min * per_display_unit),
                format_number(spec.max * per_display_unit)
            )
            .trim_end()
            .to_string(),
            _ => spec.range_text(),
        };
        let value = parse_number(text, &range)?;
        if spec.accepts(value / per_display_unit) {
            Ok(value)
        } else {
            Err(format!("{} is outside {range}", number_text(value)))
        }
    }
}

/// A value parser for a number in `[low, high]` of `unit`.
pub fn number_in(
    low: f64,
    high: f64,
    unit: &'static str,
) -> impl Fn(&str) -> std::result::Result<f64, String> + Clone + Send + Sync + 'static {
    move |text: &str| {
        let range = format!("{} to {} {unit}", number_text(low), number_text(high))
            .trim_end()
            .to_string();
        let value = parse_number(text, &range)?;
        if value.is_finite() && (low..=high).contains(&value) {
            Ok(value)
        } else {
            Err(format!("{} is outside {range}", number_text(value)))
        }
    }
}

/// A value parser for a grid spacing in mm: above 0 and at most the explorer's coarsest grid
/// (a finer grid than the explorer's is refused only when it would not fit in memory).
pub fn grid_spacing_mm(text: &str) -> std::result::Result<f64, String> {
    let coarsest = registry::find("surface.grid_spacing_m").map_or(50.0, |spec| spec.max);
    let range = format!("a number above 0 and at most {coarsest} mm");
    let value = parse_number(text, &range)?;
    if value.is_finite() && value > 0.0 && value <= coarsest {
        Ok(value)
    } else {
        Err(format!("{} is not {range}", number_text(value)))
    }
}

/// A value parser for a whole number in `[low, high]`.
pub fn whole_in<T>(
    low: T,
    high: T,
) -> impl Fn(&str) -> std::result::Result<T, String> + Clone + Send + Sync + 'static
where
    T: std::str::FromStr + PartialOrd + std::fmt::Display + Copy + Send + Sync + 'static,
{
    move |text: &str| {
        let range = format!("a whole number from {low} to {high}");
        match text.trim().parse::<T>() {
            Ok(value) if (low..=high).contains(&value) => Ok(value),
            Ok(value) => Err(format!("{value} is not {range}")),
            Err(_) => Err(format!("'{text}' is not {range}")),
        }
    }
}

/// A value parser for a whole-number option that sets the registry parameter `key`: refused
/// outside the parameter's range.
pub fn registry_whole(
    key: &'static str,
) -> impl Fn(&str) -> std::result::Result<u64, String> + Clone + Send + Sync + 'static {
    move |text: &str| {
        let spec = registry::find(key).ok_or_else(|| format!("{key} is not a parameter"))?;
        whole_in(spec.min as u64, spec.max as u64)(text)
    }
}

/// A damping given as a number or `auto`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DampingArg(pub Damping);

/// A value parser for a damping in `unit` (`si_per_unit` SI units each) of the registry
/// parameter `key`: `auto`, or a number in the parameter's range.
pub fn damping(
    key: &'static str,
    unit: &'static str,
    si_per_unit: f64,
) -> impl Fn(&str) -> std::result::Result<DampingArg, String> + Clone + Send + Sync + 'static {
    let number = registry_value(key, unit, si_per_unit);
    move |text: &str| {
        if text.trim().eq_ignore_ascii_case("auto") {
            return Ok(DampingArg(Damping::Auto));
        }
        number(text)
            .map(|v| DampingArg(Damping::Value(v * si_per_unit)))
            .map_err(|e| format!("expected 'auto' or a number: {e}"))
    }
}

/// A value parser for one drive level, in (0, 100] %.
pub fn drive_level(text: &str) -> std::result::Result<f64, String> {
    const RANGE: &str = "a percentage in (0, 100]";
    match text.trim().parse::<f64>() {
        Ok(level) if level.is_finite() && level > 0.0 && level <= 100.0 => Ok(level),
        Ok(level) => Err(format!("{} is not {RANGE}", number_text(level))),
        Err(_) => Err(format!("'{text}' is not a number: expected {RANGE}")),
    }
}

/// One line of a `--timing` report.
pub fn timing_line(stage: &str, detail: &str, elapsed: Duration) {
    eprintln!(
        "  {stage:<14} {detail:<44} {:>9.3} s",
        elapsed.as_secs_f64()
    );
}

/// "1 solve", "2 solves": a count with its noun.
fn counted(count: usize, noun: &str) -> String {
    if count == 1 {
        format!("1 {noun}")
    } else {
        format!("{count} {noun}s")
    }
}

/// `--timing` lines for the grids of a contact computation: each grid's size and time, and
/// under it the work done there (two lines, so the report fits 80 columns).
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
                "{} x {} @ {:.2} mm",
                level.rows,
                level.cols,
                level.spacing_m * 1e3
            ),
            level.elapsed,
        );
        let convolutions = if level.coarse_convolutions > 0 {
            format!(
                "{} + {} coarse convolutions",
                level.convolutions, level.coarse_convolutions
            )
        } else {
            counted(level.convolutions, "FFT convolution")
        };
        eprintln!(
            "  {:<14} {}, {}, {convolutions}",
            "",
            counted(level.solves, "solve"),
            counted(level.iterations, "CG iteration"),
        );
    }
}
