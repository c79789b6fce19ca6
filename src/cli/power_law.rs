//! `vibrocontact power-law`: force–displacement of axisymmetric power-law bodies (Fig. 2),
//! analytic and, with `--numeric`, from the contact solver.

use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;

use anyhow::Result;
use clap::Args;
use vibrocontact::contact::power_law::PowerLawBody;
use vibrocontact::contact::{Tolerance, forces_at_displacements};
use vibrocontact::material::{Material, contact_modulus_pa};
use vibrocontact::monitor::Monitor;
use vibrocontact::surface::Surface;

use super::common::{
    grid_spacing_mm, registry_value, timing_levels, timing_line, whole_in, write_output,
};

/// Options of `vibrocontact power-law`.
#[derive(Debug, Args)]
#[command(allow_negative_numbers = true)]
pub struct PowerLawArgs {
    /// Exponents n >= 1 of the bodies h(r) = alpha^(1-n) r^n, comma separated
    #[arg(
        long = "n", allow_hyphen_values = true,
        value_name = "N,...",
        value_delimiter = ',',
        default_value = "1,2,4,8",
        value_parser = registry_value("surface.power_law_exponent", "", 1.0)
    )]
    exponents: Vec<f64>,
    /// alpha, the bodies' radius (and their height at that radius), in mm
    #[arg(long, allow_hyphen_values = true, value_name = "A", default_value_t = 250.0,
          value_parser = registry_value("surface.power_law_alpha_m", "mm", 1e-3))]
    alpha_mm: f64,
    /// Also solve each body numerically with the contact solver
    #[arg(long)]
    numeric: bool,
    /// Grid spacing of the numeric solution, in mm
    #[arg(long, allow_hyphen_values = true, value_name = "D", default_value_t = 2.5, value_parser = grid_spacing_mm)]
    grid_mm: f64,
    /// Shear modulus of body and half-space (the same material, as in the paper), in MPa
    #[arg(long, allow_hyphen_values = true, value_name = "G", default_value_t = 200.0,
          value_parser = registry_value("soil.shear_modulus_pa", "MPa", 1e6))]
    shear_mpa: f64,
    /// Poisson ratio of body and half-space, in [0, 0.5]
    #[arg(long, allow_hyphen_values = true, value_name = "NU", default_value_t = 0.45,
          value_parser = registry_value("soil.poisson_ratio", "", 1.0))]
    poisson: f64,
    /// Largest force of each curve, in kN
    #[arg(long, allow_hyphen_values = true, value_name = "F", default_value_t = 600.0,
          value_parser = registry_value("curve.max_force_n", "kN", 1e3))]
    max_force_kn: f64,
    /// Points per curve, spaced evenly in log(displacement) over two decades (less with
    /// --numeric where the smallest contact radius would span fewer than 6 cells)
    #[arg(long, allow_hyphen_values = true, value_name = "N", default_value_t = 12, value_parser = whole_in(2usize, 1000))]
    points: usize,
    /// Write the CSV here instead of standard output
    #[arg(long, value_name = "FILE")]
    out: Option<PathBuf>,
    /// Print each body's solve time, grid and CG iterations to standard error
    #[arg(long)]
    timing: bool,
}

/// Smallest contact radius, in grid cells, at which numeric points are computed.
const MIN_RESOLVED_CELLS: f64 = 6.0;

struct Curve {
    exponent: f64,
    displacement_m: Vec<f64>,
    force_n: Vec<f64>,
    numeric_n: Option<Vec<f64>>,
}

/// Run `vibrocontact power-law`.
pub fn run(args: &PowerLawArgs, force: bool) -> Result<()> {
    let material = Material {
        shear_modulus_pa: args.shear_mpa * 1e6,
        poisson_ratio: args.poisson,
    };
    let e_star = contact_modulus_pa(&material, &material);
    let alpha_m = args.alpha_mm * 1e-3;
    let max_force_n = args.max_force_kn * 1e3;
    let spacing_m = args.grid_mm * 1e-3;
    if args.exponents.is_empty() {
        anyhow::bail!("--n needs at least one exponent >= 1");
    }
    let started = Instant::now();
    if args.timing {
        eprintln!("timing:");
    }
    let curves = args
        .exponents
        .iter()
        .map(|&n| {
            let body = PowerLawBody::from_alpha(n, alpha_m).map_err(|e| {
                anyhow::anyhow!(e.to_string().replace("power-law exponent n", "--n"))
            })?;
            let d_max = body.displacement_m(max_force_n, e_star);
            // A numeric solution needs the contact radius resolved by a few cells.
            let resolved = if args.numeric {
                body.kappa() * body.coefficient * (MIN_RESOLVED_CELLS * spacing_m).powf(n)
            } else {
                0.0
            };
            let d_min = (d_max / 100.0).max(resolved).min(d_max / 1.5);
            let ratio = d_max / d_min;
            let displacement_m: Vec<f64> = (0..args.points)
                .map(|k| d_min * ratio.powf(k as f64 / (args.points - 1) as f64))
                .collect();
            let force_n = displacement_m
                .iter()
                .map(|&d| body.force_n(d, e_star))
                .collect();
            let numeric_n = if args.numeric {
                let t = Instant::now();
                let surface = Surface::power_law(n, alpha_m, spacing_m)?;
                let run = forces_at_displacements(
                    &surface,
                    e_star,
                    &displacement_m,
                    &Tolerance::default(),
                    &Monitor::none(),
                )?;
                if args.timing {
                    timing_line(
                        &format!("n = {n}"),
                        &format!("{} displacements", displacement_m.len()),
                        t.elapsed(),
                    );
                    timing_levels(&run.levels);
                }
                Some(run.reports.iter().map(|r| r.force_n).collect())
            } else {
                None
            };
            Ok(Curve {
                exponent: n,
                displacement_m,
                force_n,
                numeric_n,
            })
        })
        .collect::<Result<Vec<_>>>()?;
    write_output(args.out.as_deref(), force, |w: &mut dyn Write| {
        write!(w, "n,displacement_m,force_n")?;
        if args.numeric {
            write!(w, ",force_numeric_n")?;
        }
        writeln!(w)?;
        for c in &curves {
            for k in 0..c.displacement_m.len() {
                write!(
                    w,
                    "{},{:e},{:e}",
                    c.exponent, c.displacement_m[k], c.force_n[k]
                )?;
                if let Some(numeric) = &c.numeric_n {
                    write!(w, ",{:e}", numeric[k])?;
                }
                writeln!(w)?;
            }
        }
        Ok(())
    })?;
    if args.timing {
        timing_line(
            "total",
            &format!("{} bodies", curves.len()),
            started.elapsed(),
        );
    }
    Ok(())
}
