//! `vibrocontact surface`: build a surface, summarise it and write it to a file.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::Result;
use clap::Args;
use vibrocontact::atomic_file::Overwrite;
use vibrocontact::pipeline::build_surface;
use vibrocontact::surface::io::write_surface;

use super::common::{ScenarioArgs, timing_line};

/// Options of `vibrocontact surface`.
#[derive(Debug, Args)]
#[command(allow_negative_numbers = true)]
pub struct SurfaceCommandArgs {
    #[command(flatten)]
    scenario: ScenarioArgs,
    /// Write the height map (m) here: .npy (float64, C order) or .csv
    #[arg(long, value_name = "FILE")]
    out: Option<PathBuf>,
    /// Print the wall time of building the surface to standard error
    #[arg(long)]
    timing: bool,
}

/// Run `vibrocontact surface`.
pub fn run(args: &SurfaceCommandArgs, force: bool) -> Result<()> {
    let scenario = args.scenario.scenario()?;
    let started = Instant::now();
    let surface = build_surface(&scenario.surface)?;
    let built = started.elapsed();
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
    println!("rms height  {:.6} mm", s.rms_height_m * 1e3);
    println!("rms slope   {:.6e}", s.rms_slope);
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
        timing_line("surface", &format!("{} x {}", s.rows, s.cols), built);
    }
    Ok(())
}
