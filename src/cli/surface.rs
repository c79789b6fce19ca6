//! `vibrocontact surface`: build a surface, summarise it and write it to a file; with
//! `--describe FILE`, prepare a measured surface (docs/model.md#measured-surfaces) and report
//! what the preparation found and did.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Result, bail};
use clap::Args;
use vibrocontact::atomic_file::Overwrite;
use vibrocontact::pipeline::{build_surface, import_options};
use vibrocontact::scenario::SurfaceKind;
use vibrocontact::surface::Surface;
use vibrocontact::surface::import::{PreparationReport, import_surface};
use vibrocontact::surface::io::write_surface;

use super::common::{ScenarioArgs, timing_line};

/// Options of `vibrocontact surface`.
#[derive(Debug, Args)]
#[command(allow_negative_numbers = true)]
pub struct SurfaceCommandArgs {
    #[command(flatten)]
    scenario: ScenarioArgs,
    /// Prepare this measured surface (.tif GeoTIFF, .xyz points, .npy or .csv grid) for the
    /// preset's plate and report it: rms, peak-to-valley, tilt removed, coverage, spacing
    #[arg(long, value_name = "FILE", conflicts_with = "surface")]
    describe: Option<PathBuf>,
    /// Lower corner of the plate footprint on an imported surface, X0,Y0 in m in the file's
    /// coordinates (a grid's from its first pixel's corner) [default: centred on the data]
    #[arg(long, value_name = "X0,Y0", value_parser = corner_m, allow_hyphen_values = true)]
    crop: Option<[f64; 2]>,
    /// Remove the least-squares plane of an imported grid (.npy, .csv); GeoTIFF and XYZ
    /// surfaces are levelled by default
    #[arg(long, conflicts_with = "keep_tilt")]
    remove_tilt: bool,
    /// Keep the tilt of an imported GeoTIFF or XYZ surface
    #[arg(long)]
    keep_tilt: bool,
    /// Write the height map (m) here: .npy (float64, C order) or .csv
    #[arg(long, value_name = "FILE")]
    out: Option<PathBuf>,
    /// Print the wall time of building the surface to standard error
    #[arg(long)]
    timing: bool,
}

/// "X0,Y0" in m.
fn corner_m(text: &str) -> std::result::Result<[f64; 2], String> {
    let values: Vec<f64> = text
        .split(',')
        .map(|v| v.trim().parse::<f64>())
        .collect::<std::result::Result<_, _>>()
        .map_err(|_| format!("'{text}' is not X0,Y0: two numbers in m, e.g. 0.25,0.1"))?;
    match values[..] {
        [x, y] if x.is_finite() && y.is_finite() => Ok([x, y]),
        _ => Err(format!(
            "'{text}' is not X0,Y0: two finite numbers in m, e.g. 0.25,0.1"
        )),
    }
}

/// Run `vibrocontact surface`.
pub fn run(args: &SurfaceCommandArgs, force: bool) -> Result<()> {
    let mut scenario = args.scenario.scenario_importing(
        args.describe
            .as_deref()
            .or(args.scenario.surface.as_deref()),
    )?;
    let spec = &mut scenario.surface;
    let preparing = args.crop.is_some() || args.remove_tilt || args.keep_tilt;
    if preparing && spec.kind != SurfaceKind::Imported {
        bail!(
            "--crop, --remove-tilt and --keep-tilt apply to an imported surface (--describe or --surface FILE)"
        );
    }
    if args.crop.is_some() {
        spec.imported_crop_m = args.crop;
    }
    if args.remove_tilt || args.keep_tilt {
        spec.imported_remove_tilt = Some(args.remove_tilt);
    }
    let started = Instant::now();
    let surface = match (&args.describe, &spec.imported_path) {
        (Some(_), Some(path)) => {
            let prepared = import_surface(path, &import_options(spec))?;
            print_preparation(&prepared.report);
            prepared.surface
        }
        _ => build_surface(spec)?,
    };
    let built = started.elapsed();
    print_statistics(&surface);
    if let Some(path) = &args.out {
        let overwrite = if force {
            Overwrite::Allow
        } else {
            Overwrite::Refuse
        };
        write_surface(&surface, path, overwrite)?;
        println!("wrote       {}", path.display());
    }
    if args.timing {
        eprintln!("timing:");
        let grid = format!("{} x {}", surface.rows(), surface.cols());
        timing_line("surface", &grid, built);
    }
    Ok(())
}

fn print_preparation(r: &PreparationReport) {
    println!("source      {}", r.source);
    if r.whole_grid {
        println!("footprint   the whole grid");
    } else {
        println!(
            "origin      ({:.4}, {:.4}) m: the footprint's lower corner in the file's coordinates",
            r.origin_m[0], r.origin_m[1]
        );
    }
    let state = if r.tilt_removed { "removed" } else { "kept" };
    println!(
        "tilt        {state}: {:.4} mrad (dh/dx {:.4} mm/m, dh/dy {:.4} mm/m)",
        r.tilt.magnitude() * 1e3,
        r.tilt.slope_x * 1e3,
        r.tilt.slope_y * 1e3
    );
    println!(
        "coverage    {:.2} % of the footprint's cells; {} cell(s) in {} gap(s) filled",
        100.0 * r.covered_fraction,
        r.filled_cells,
        r.filled_gaps
    );
}

fn print_statistics(surface: &Surface) {
    let s = surface.summary();
    println!("grid        {} rows x {} columns", s.rows, s.cols);
    println!("spacing     {} mm", s.spacing_m * 1e3);
    println!(
        "footprint   {:.4} m x {:.4} m",
        s.cols as f64 * s.spacing_m,
        s.rows as f64 * s.spacing_m
    );
    println!("min height  {:.6} mm", s.min_height_m * 1e3);
    println!("max height  {:.6} mm", s.max_height_m * 1e3);
    println!(
        "peak-valley {:.6} mm",
        (s.max_height_m - s.min_height_m) * 1e3
    );
    println!("rms height  {:.6} mm", s.rms_height_m * 1e3);
    println!("rms slope   {:.6e}", s.rms_slope);
}
