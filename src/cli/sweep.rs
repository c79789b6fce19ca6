//! `vibrocontact sweep`: drive the plate through the sweep at each drive level on the single
//! spring or the Winkler model, and write the transfer spectra, a JSON summary, the time series
//! and the runs as a synthetic field record (docs/model.md#field-records).

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use anyhow::{Result, bail};
use clap::{Args, ValueEnum};
use serde::Serialize;
use vibrocontact::dynamics::controller::ControlReport;
use vibrocontact::dynamics::files::{read_curve_csv, read_units_csv};
use vibrocontact::dynamics::{Bodies, Decoupling, LevelForces, LevelRun, level_forces};
use vibrocontact::monitor::Monitor;
use vibrocontact::pipeline::{
    Basis, DampedModel, DampingReport, DampingRule, DriveSettings, DynamicsRequest, DynamicsRun,
    FittedModel, run_dynamics_once, stage,
};
use vibrocontact::records::{
    SyntheticRecord, SyntheticRecordSpec, check_decimation, synthetic_record_with_geophone,
};
use vibrocontact::scenario::{GroundDamping, ModelKind, Scenario};
use vibrocontact::signature::FarField;
use vibrocontact::spectra::{LevelSpectra, SpectraOptions};

use super::common::{
    DampingArg, PresetArg, damping, drive_level, refuse_existing, registry_value, whole_in,
    write_output,
};

mod control;
mod report;
pub(super) mod signature;
mod vibrator;

pub(super) use control::report_control;
use report::{Timings, report_forces, report_levels, report_timing};
pub(super) use signature::GeophoneArgs;
use signature::{SignatureArgs, SignatureSummary};
use vibrator::{OPTION_NAMES, VibratorArgs, write_forces};

/// The dynamic models, as the command line names them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ModelArg {
    /// One nonlinear contact spring under the plate (Fig. 5).
    Spring,
    /// The fitted Winkler multispring model (Figs 6-7).
    Winkler,
}

/// Options shared by `sweep` and `winkler`: the scenario, the curve and the loads.
#[derive(Debug, Clone, Args)]
pub struct DynamicsArgs {
    #[command(flatten)]
    pub preset: PresetArg,
    /// Use this force-displacement curve (CSV: displacement_m,force_n[,contact_fraction])
    /// instead of solving the contact
    #[arg(long, value_name = "FILE.csv")]
    pub curve: Option<PathBuf>,
    /// Drive levels in % of the maximum drive force, each in (0, 100], comma separated
    #[arg(long, allow_hyphen_values = true, value_name = "PCT,...", value_delimiter = ',', value_parser = drive_level)]
    pub levels: Option<Vec<f64>>,
    /// Base-plate mass, in kg
    #[arg(long, allow_hyphen_values = true, value_name = "M", value_parser = registry_value("vibrator.plate_mass_kg", "kg", 1.0))]
    pub plate_mass_kg: Option<f64>,
    /// Static hold-down force on the plate, in kN
    #[arg(long, allow_hyphen_values = true, value_name = "F", value_parser = registry_value("loads.static_force_n", "kN", 1e3))]
    pub static_force_kn: Option<f64>,
    /// Peak driving force at 100 % drive, in kN
    #[arg(long, allow_hyphen_values = true, value_name = "F", value_parser = registry_value("loads.max_drive_force_n", "kN", 1e3))]
    pub max_drive_kn: Option<f64>,
    /// Damping ratio of the Winkler ground units (a number in [0, 2], or auto)
    #[arg(long, allow_hyphen_values = true, value_name = "ZETA|auto", value_parser = damping("model.ground_damping_ratio", "", 1.0))]
    pub damping_ratio: Option<DampingArg>,
    /// Drive level at which an automatic damping is searched, in % [default: the preset's, or
    /// 100 for the single spring and 90 for Winkler]; the damping does not depend on --levels
    #[arg(long, allow_hyphen_values = true, value_name = "PCT", value_parser = registry_value("model.damping_search_level_pct", "%", 1.0))]
    pub damping_search_level: Option<f64>,
    #[command(flatten)]
    pub vibrator: VibratorArgs,
}

impl DynamicsArgs {
    /// The preset (or the default) with these options applied, not yet validated: each
    /// command applies its own options, then validates once ([`validated`]).
    pub fn scenario(&self) -> Result<Scenario> {
        let mut scenario = self.preset.scenario()?;
        if let Some(levels) = &self.levels {
            scenario.drive_levels_pct = levels.clone();
        }
        if let Some(m) = self.plate_mass_kg {
            scenario.vibrator.plate_mass_kg = m;
        }
        if let Some(f) = self.static_force_kn {
            scenario.loads.static_force_n = f * 1e3;
        }
        if let Some(f) = self.max_drive_kn {
            scenario.loads.max_drive_force_n = f * 1e3;
        }
        if let Some(DampingArg(d)) = self.damping_ratio {
            scenario.model.ground_damping_ratio = d;
        }
        if let Some(level_pct) = self.damping_search_level {
            scenario.model.damping_search_level_pct = Some(level_pct);
        }
        self.vibrator.apply(&mut scenario);
        Ok(scenario)
    }

    /// What the model stands on: the `--curve` file (read as the monitor's curve stage), or
    /// the scenario's own curve, solved by the pipeline.
    pub fn basis(&self, monitor: &Monitor) -> Result<Basis> {
        match &self.curve {
            Some(path) => {
                let curve = monitor.timed(stage::CURVE, || read_curve_csv(path))?;
                Ok(Basis::Curve(Arc::new(curve)))
            }
            None => Ok(Basis::Solved),
        }
    }
}

/// `scenario` validated, an error naming the options that set the parameters.
pub fn validated(scenario: Scenario) -> Result<Scenario> {
    scenario
        .validate()
        .map_err(|e| anyhow::anyhow!(command_line_names(&e.to_string())))?;
    Ok(scenario)
}

/// Translate the scenario's parameter names in an error into the options that set them.
fn command_line_names(message: &str) -> String {
    const NAMES: [(&str, &str); 6] = [
        ("drive_levels_pct", "--levels"),
        ("model.damping_search_level_pct", "--damping-search-level"),
        ("model.ground_damping_ratio", "--damping-ratio"),
        ("model.spring_damping_ns_per_m", "--damping-ns-per-m"),
        ("vibrator.plate_mass_kg", "--plate-mass-kg"),
        (
            "loads.static_force_n",
            "--static-force-kn (given in N here)",
        ),
    ];
    NAMES
        .iter()
        .chain(&OPTION_NAMES)
        .fold(message.to_string(), |m, (from, to)| m.replace(from, to))
}

/// Options of `vibrocontact sweep`.
#[derive(Debug, Args)]
#[command(allow_negative_numbers = true)]
pub struct SweepArgs {
    #[command(flatten)]
    dynamics: DynamicsArgs,
    /// Dynamic model [default: the preset's]
    #[arg(long, value_enum)]
    model: Option<ModelArg>,
    /// Use this Winkler unit set (CSV as written by `vibrocontact winkler`) instead of
    /// fitting one; its dampers are kept unless --damping-ratio or a radiating
    /// --ground-damping is given
    #[arg(long, value_name = "FILE.csv", conflicts_with = "curve")]
    springs: Option<PathBuf>,
    /// Viscous damping of the single spring, in N s/m (a number in [0, 1e7], or auto)
    #[arg(long, allow_hyphen_values = true, value_name = "C|auto", value_parser = damping("model.spring_damping_ns_per_m", "N s/m", 1.0))]
    damping_ns_per_m: Option<DampingArg>,
    /// Write the transfer spectra here (CSV) instead of standard output
    #[arg(long, value_name = "FILE.csv")]
    out: Option<PathBuf>,
    /// Write a JSON summary of every level here
    #[arg(long, value_name = "FILE.json")]
    summary: Option<PathBuf>,
    /// Write the time series of every level here (CSV)
    #[arg(long, value_name = "FILE.csv")]
    timeseries: Option<PathBuf>,
    /// Write the spectra of the forces of every level here (CSV, N/Hz): true contact force,
    /// force into the ground, weighted sum, drive and their differences
    #[arg(long, value_name = "FILE.csv")]
    forces: Option<PathBuf>,
    /// Write the runs as a synthetic field record (CSV, every level in sequence), the format
    /// `vibrocontact analyze` reads
    #[arg(long, value_name = "FILE.csv")]
    record_out: Option<PathBuf>,
    /// Keep every N-th sample in --record-out, after an anti-alias low-pass
    #[arg(long, allow_hyphen_values = true, value_name = "N", default_value_t = 1, requires = "record_out",
          value_parser = whole_in(1usize, 1000))]
    record_decimate: usize,
    // Boxed so that `sweep`'s options do not make the command enum's largest variant.
    #[command(flatten)]
    signature: Box<SignatureArgs>,
    /// Print each stage's wall time to standard error
    #[arg(long)]
    timing: bool,
}

/// How well the Winkler units reproduce the curve.
#[derive(Debug, Serialize)]
struct FitSummary {
    unit_static_stiffness_n_per_m: f64,
    min_tangent_stiffness_n_per_m: f64,
    load_range_n: [f64; 2],
    rms_relative_error: f64,
    max_relative_error: f64,
}

/// One level of the JSON summary.
#[derive(Debug, Serialize)]
struct LevelSummary {
    level_pct: f64,
    resonance_hz: f64,
    peak_amplitude_m_per_n: f64,
    resonance_at_band_edge: bool,
    harmonic_distortion: f64,
    acceleration_asymmetry: f64,
    min_contact_force_n: f64,
    decoupling: Decoupling,
    forces: LevelForces,
    /// The ground-force controller's report (left out open loop).
    #[serde(skip_serializing_if = "Option::is_none")]
    control: Option<ControlReport>,
}

/// The JSON summary of a run.
#[derive(Debug, Serialize)]
struct Summary<'a> {
    scenario: &'a str,
    model: &'static str,
    units: usize,
    plate_mass_kg: f64,
    static_force_n: f64,
    max_drive_force_n: f64,
    static_displacement_m: f64,
    integration_step_s: f64,
    damping: DampingReport,
    /// The full vibrator's bodies (left out for the paper's plate only).
    #[serde(skip_serializing_if = "Option::is_none")]
    vibrator: Option<Bodies>,
    fit: Option<FitSummary>,
    levels: Vec<LevelSummary>,
    /// With `--signature`: the receiver and each level's wavelet peaks.
    #[serde(skip_serializing_if = "Option::is_none")]
    signature: Option<SignatureSummary>,
    timings: Timings,
}

/// The scenario of a `sweep` run, checking that the options fit the model.
fn scenario(args: &SweepArgs) -> Result<Scenario> {
    let mut scenario = args.dynamics.scenario()?;
    match args.model {
        Some(ModelArg::Spring) => scenario.model.kind = ModelKind::SingleSpring,
        Some(ModelArg::Winkler) => scenario.model.kind = ModelKind::Winkler,
        None if args.springs.is_some() => scenario.model.kind = ModelKind::Winkler,
        None => {}
    }
    let spring = scenario.model.kind == ModelKind::SingleSpring;
    if spring && args.springs.is_some() {
        bail!("--springs gives a Winkler unit set; it cannot be used with --model spring");
    }
    if spring && args.dynamics.damping_ratio.is_some() {
        bail!(
            "--damping-ratio damps the Winkler ground units; for --model spring use --damping-ns-per-m"
        );
    }
    if !spring && args.damping_ns_per_m.is_some() {
        bail!(
            "--damping-ns-per-m damps the single spring (--model spring); for the Winkler model use --damping-ratio"
        );
    }
    if let Some(DampingArg(d)) = args.damping_ns_per_m {
        scenario.model.spring_damping_ns_per_m = d;
    }
    validated(scenario)
}

/// What the model stands on and how it is damped: a `--springs` unit set (read as the
/// monitor's fit stage; its dampers kept unless `--damping-ratio` is given), or the curve.
fn basis_and_rule(
    args: &SweepArgs,
    scenario: &Scenario,
    monitor: &Monitor,
) -> Result<(Basis, DampingRule)> {
    if let Some(path) = &args.springs {
        let units = monitor.timed(stage::FIT, || read_units_csv(path))?;
        // A radiating ground replaces the file's dampers; so does --damping-ratio.
        let radiating = scenario.ground.damping != GroundDamping::Calibrated;
        let rule = if args.dynamics.damping_ratio.is_some() || radiating {
            DampingRule::of(scenario)
        } else {
            DampingRule::Keep
        };
        return Ok((Basis::Units(Arc::new(units)), rule));
    }
    Ok((args.dynamics.basis(monitor)?, DampingRule::of(scenario)))
}

/// Run `vibrocontact sweep`.
pub fn run(args: &SweepArgs, force: bool) -> Result<()> {
    let monitor = Monitor::none().with_timings();
    let scenario = scenario(args)?;
    let settings = DriveSettings::of(&scenario)?;
    check_decimation(&settings.sweep, args.record_decimate).map_err(record_option_names)?;
    // Every output is checked before anything runs, so a refused later file cannot leave the
    // earlier ones written.
    refuse_existing(
        &[
            args.out.as_deref(),
            args.summary.as_deref(),
            args.timeseries.as_deref(),
            args.forces.as_deref(),
            args.record_out.as_deref(),
        ],
        force,
    )?;
    args.signature.refuse_existing(force)?;
    let far_field = args.signature.far_field(&scenario)?;
    let (basis, rule) = basis_and_rule(args, &scenario, &monitor)?;
    let request = DynamicsRequest::of(&scenario).on(basis).damped_by(rule);
    let DynamicsRun {
        fitted,
        damped,
        runs,
        spectra,
    } = run_dynamics_once(&request, &SpectraOptions::default(), &monitor)?;
    let record = match &args.record_out {
        Some(path) => Some((
            path,
            field_record(args, &scenario, &damped, &settings, &runs, &far_field)?,
        )),
        None => None,
    };
    let signatures = match args.signature.for_signature(&far_field) {
        Some(far) => Some(signature::signatures(&runs, &settings.sweep, far)?),
        None => None,
    };
    write_transfer(args.out.as_deref(), force, &spectra)?;
    if let Some(path) = &args.timeseries {
        write_timeseries(path, force, &runs)?;
    }
    if let Some(path) = &args.forces {
        write_forces(path, force, &runs, &settings.sweep)?;
    }
    if let Some((path, record)) = &record {
        write_output(Some(path), force, |w: &mut dyn Write| record.write_csv(w))?;
    }
    if let (Some(path), Some((levels, _))) = (&args.signature.signature, &signatures) {
        signature::write_signature(path, force, levels)?;
        if let Some(dir) = &args.signature.signature_figures {
            signature::write_figures(dir, force, &scenario.name, levels)?;
        }
    }
    let timings = Timings::of(&monitor);
    report_levels(&damped, &runs, &spectra);
    let forces = runs
        .iter()
        .map(|run| level_forces(run, scenario.vibrator.stroke_limit_m))
        .collect::<vibrocontact::Result<Vec<_>>>()?;
    report_forces(&damped, &forces);
    report_control(&runs);
    if let (Some(far), Some((levels, _))) = (&far_field, &signatures) {
        signature::report_signature(levels, far);
    }
    if args.timing {
        report_timing(&timings, &damped, &settings, runs.len());
        if let Some((_, elapsed)) = &signatures {
            signature::timing_signature(*elapsed, runs.len());
        }
    }
    if let Some(path) = &args.summary {
        let mut summary = summary(
            &scenario,
            &fitted,
            &damped,
            &settings,
            (&runs, &spectra, &forces),
            timings,
        );
        if let (Some(far), Some((levels, _))) = (&far_field, &signatures) {
            summary.signature = Some(SignatureSummary::of(levels, far));
        }
        write_output(Some(path), force, |w: &mut dyn Write| {
            serde_json::to_writer_pretty(&mut *w, &summary).map_err(std::io::Error::other)?;
            writeln!(w)
        })?;
    }
    Ok(())
}

fn summary<'a>(
    scenario: &'a Scenario,
    fitted: &FittedModel,
    damped: &DampedModel,
    settings: &DriveSettings,
    (runs, spectra, forces): (&[LevelRun], &[LevelSpectra], &[LevelForces]),
    timings: Timings,
) -> Summary<'a> {
    let fit = fitted.fit.as_ref().map(|f| FitSummary {
        unit_static_stiffness_n_per_m: f.unit_static_stiffness_n_per_m,
        min_tangent_stiffness_n_per_m: f.min_tangent_stiffness_n_per_m,
        load_range_n: f.load_range_n,
        rms_relative_error: f.rms_relative_error,
        max_relative_error: f.max_relative_error,
    });
    let levels = runs
        .iter()
        .zip(spectra)
        .zip(forces)
        .map(|((run, s), forces)| LevelSummary {
            level_pct: run.level_pct,
            resonance_hz: s.resonance.frequency_hz,
            peak_amplitude_m_per_n: s.resonance.peak_amplitude_m_per_n,
            resonance_at_band_edge: s.resonance.at_band_edge,
            harmonic_distortion: s.distortion.overall,
            acceleration_asymmetry: s.window.asymmetry,
            min_contact_force_n: run.decoupling.min_contact_force_n,
            decoupling: run.decoupling,
            forces: *forces,
            control: run.control.clone(),
        })
        .collect();
    Summary {
        scenario: &scenario.name,
        model: damped.model.name(),
        units: damped.model.unit_count(),
        plate_mass_kg: scenario.vibrator.plate_mass_kg,
        static_force_n: scenario.loads.static_force_n,
        max_drive_force_n: settings.max_drive_force_n,
        static_displacement_m: damped.model.static_displacement_m(),
        integration_step_s: settings.run.step_s(&settings.sweep),
        damping: damped.damping,
        vibrator: damped.model.bodies().copied(),
        fit,
        levels,
        signature: None,
        timings,
    }
}

/// The runs as a synthetic field record (docs/model.md#field-records), labelled with this command line.
fn field_record(
    args: &SweepArgs,
    scenario: &Scenario,
    damped: &DampedModel,
    settings: &DriveSettings,
    runs: &[LevelRun],
    far_field: &Option<FarField>,
) -> Result<SyntheticRecord> {
    let origin = command_line();
    let spec = SyntheticRecordSpec {
        scenario_name: &scenario.name,
        model_name: damped.model.name(),
        origin: &origin,
        sweep: &settings.sweep,
        plate_mass_kg: scenario.vibrator.plate_mass_kg,
        reaction_mass_kg: scenario.vibrator.reaction_mass_kg,
        full_vibrator: damped.model.bodies().is_some_and(|b| b.reaction.is_some()),
        decimation: args.record_decimate,
    };
    synthetic_record_with_geophone(runs, &spec, args.signature.for_record(far_field))
        .map_err(record_option_names)
}

/// A record error with the option that sets the decimation named.
pub(super) fn record_option_names(e: vibrocontact::Error) -> anyhow::Error {
    anyhow::anyhow!(
        e.to_string()
            .replace("record decimation", "--record-decimate")
    )
}

/// This process's command line, as `vibrocontact ARGS…` with arguments quoted where needed.
pub(super) fn command_line() -> String {
    let args: Vec<String> = std::env::args()
        .skip(1)
        .map(|a| {
            if a.is_empty() || a.contains(char::is_whitespace) {
                format!("'{a}'")
            } else {
                a
            }
        })
        .collect();
    format!("vibrocontact {}", args.join(" "))
}

fn write_transfer(path: Option<&Path>, force: bool, spectra: &[LevelSpectra]) -> Result<()> {
    write_output(path, force, |w: &mut dyn Write| {
        writeln!(w, "level_pct,frequency_hz,amplitude_m_per_n,phase_deg")?;
        for s in spectra {
            let t = &s.transfer;
            for k in 0..t.frequency_hz.len() {
                writeln!(
                    w,
                    "{},{:e},{:e},{:e}",
                    s.level_pct, t.frequency_hz[k], t.amplitude_m_per_n[k], t.phase_deg[k]
                )?;
            }
        }
        Ok(())
    })
}

fn write_timeseries(path: &Path, force: bool, runs: &[LevelRun]) -> Result<()> {
    write_output(Some(path), force, |w: &mut dyn Write| {
        writeln!(
            w,
            "time_s,level_pct,drive_force_n,displacement_m,velocity_m_per_s,acceleration_m_per_s2,contact_force_n"
        )?;
        for run in runs {
            for k in 0..run.len() {
                writeln!(
                    w,
                    "{:e},{},{:e},{:e},{:e},{:e},{:e}",
                    run.time_s(k),
                    run.level_pct,
                    run.drive_force_n[k],
                    run.displacement_m[k],
                    run.velocity_m_per_s[k],
                    run.acceleration_m_per_s2[k],
                    run.contact_force_n[k]
                )?;
            }
        }
        Ok(())
    })
}
