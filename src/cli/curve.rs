//! `vibrocontact curve`: the quasistatic force–displacement curve as CSV.

use std::io::Write;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

use anyhow::Result;
use clap::Args;
use vibrocontact::contact::{CURVE_STEPS_RANGE, CurveRun};
use vibrocontact::monitor::Monitor;
use vibrocontact::pipeline::{Pipeline, scenario_contact_modulus_pa, stage};
use vibrocontact::scenario::Scenario;

use super::common::{
    ScenarioArgs, registry_value, timing_levels, timing_line, whole_in, write_output,
};

/// Options of `vibrocontact curve`.
#[derive(Debug, Args)]
#[command(allow_negative_numbers = true)]
pub struct CurveArgs {
    #[command(flatten)]
    scenario: ScenarioArgs,
    /// Stop once the force exceeds this, in kN [default: the preset's, 600]
    #[arg(long, allow_hyphen_values = true, value_name = "F", value_parser = registry_value("curve.max_force_n", "kN", 1e3))]
    max_force_kn: Option<f64>,
    /// Base number of displacement steps; more are added where the curve bends [default: the preset's, 25]
    #[arg(long, allow_hyphen_values = true, value_name = "N", value_parser = whole_in(CURVE_STEPS_RANGE[0], CURVE_STEPS_RANGE[1]))]
    steps: Option<usize>,
    /// Write the CSV here instead of standard output
    #[arg(long, value_name = "FILE")]
    out: Option<PathBuf>,
    /// Print each stage's wall time, grid sizes, steps and CG iterations to standard error
    #[arg(long)]
    timing: bool,
}

/// The scenario of a `curve` run.
fn scenario(args: &CurveArgs) -> Result<Scenario> {
    let mut scenario = args.scenario.scenario()?;
    if let Some(f) = args.max_force_kn {
        scenario.curve.max_force_n = f * 1e3;
    }
    if let Some(steps) = args.steps {
        scenario.curve.steps = steps;
    }
    Ok(scenario)
}

/// Surface, curve and, with `timing`, the stage timings the pipeline collected.
fn solve(scenario: &Scenario, timing: bool) -> Result<CurveRun> {
    let monitor = Monitor::none().with_timings();
    let solved = Pipeline::new().curve(scenario, &monitor)?;
    let (surface, run) = (&solved.surface, &solved.run);
    if timing {
        eprintln!("timing:");
        timing_line(
            "surface",
            &format!(
                "{} x {} @ {:.2} mm",
                surface.rows(),
                surface.cols(),
                surface.spacing_m() * 1e3
            ),
            monitor.elapsed_in(stage::SURFACE),
        );
        timing_levels(&run.levels);
        timing_line(
            "total",
            &format!(
                "{} points, {} CG iterations",
                run.curve.len(),
                run.total_iterations()
            ),
            monitor.elapsed_since_start(),
        );
    }
    Ok(Arc::unwrap_or_clone(solved.run))
}

/// Run `vibrocontact curve`.
pub fn run(args: &CurveArgs, force: bool) -> Result<()> {
    let scenario = scenario(args)?;
    let run = solve(&scenario, args.timing)?;
    let curve = &run.curve;
    write_output(args.out.as_deref(), force, |w: &mut dyn Write| {
        writeln!(w, "displacement_m,force_n,contact_fraction")?;
        for k in 0..curve.len() {
            writeln!(
                w,
                "{:e},{:e},{:e}",
                curve.displacement_m()[k],
                curve.force_n()[k],
                curve.contact_fraction()[k]
            )?;
        }
        Ok(())
    })?;
    if let Some(path) = &args.out {
        eprintln!("wrote {} points to {}", curve.len(), path.display());
    }
    Ok(())
}

/// With no subcommand: the default scenario's curve, summarised.
pub fn default_summary() -> Result<()> {
    let scenario = Scenario::paper_reference();
    let started = Instant::now();
    let run = solve(&scenario, false)?;
    let curve = &run.curve;
    let s = &scenario.surface;
    let (rows, cols) = s.grid_shape();
    println!("vibrocontact: {}", scenario.name);
    println!(
        "  surface   {:?}, seed {}, max height {} mm, {rows} x {cols} cells at {} mm",
        s.kind,
        s.seed,
        s.max_height_m * 1e3,
        s.grid_spacing_m * 1e3
    );
    println!(
        "  soil      G = {} MPa, nu = {}; plate G = {} GPa, nu = {}; E* = {:.1} MPa",
        scenario.soil.shear_modulus_pa / 1e6,
        scenario.soil.poisson_ratio,
        scenario.plate.shear_modulus_pa / 1e9,
        scenario.plate.poisson_ratio,
        scenario_contact_modulus_pa(&scenario)? / 1e6
    );
    let last = curve.len() - 1;
    println!(
        "  curve     {} points, {:.1} kN at d = {:.3} mm, contact {:.1} % of the plate",
        curve.len(),
        curve.force_n()[last] / 1e3,
        curve.displacement_m()[last] * 1e3,
        curve.contact_fraction()[last] * 100.0
    );
    let d_static = curve.displacement_at(scenario.loads.static_force_n);
    println!(
        "  static    {:.0} kN at d = {:.3} mm, tangent stiffness {:.0} MN/m",
        scenario.loads.static_force_n / 1e3,
        d_static * 1e3,
        curve.stiffness_at(d_static) / 1e6
    );
    println!(
        "  solved in {:.2} s; `vibrocontact --help` lists the commands",
        started.elapsed().as_secs_f64()
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use clap::CommandFactory;
    use vibrocontact::scenario::Scenario;

    use crate::cli::Cli;

    /// The defaults `curve --help` states are the default preset's (its step count once said
    /// 40 after the presets moved to 25).
    #[test]
    fn the_help_states_the_default_presets_steps_and_force() {
        let reference = Scenario::paper_reference();
        let mut command = Cli::command();
        let help = command
            .find_subcommand_mut("curve")
            .map(|curve| curve.render_long_help().to_string())
            .unwrap_or_default();
        let help = help.split_whitespace().collect::<Vec<_>>().join(" ");
        for stated in [
            format!("[default: the preset's, {}]", reference.curve.steps),
            format!(
                "[default: the preset's, {}]",
                reference.curve.max_force_n / 1e3
            ),
        ] {
            assert!(help.contains(&stated), "{stated} not in: {help}");
        }
    }
}
