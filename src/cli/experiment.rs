//! `vibrocontact experiment`: the field experiment in the model (docs/model.md#field-records):
//! every drive level swept `--repeats` times, as in the paper's Devine test (sweeps repeated
//! at drive levels from 5 to 90 %), written as field records with seeded measurement noise, one
//! file per take, each holding every level once, so that `vibrocontact analyze` gives the
//! resonance per level of every take.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result};
use clap::Args;
use rayon::prelude::*;
use vibrocontact::monitor::Monitor;
use vibrocontact::pipeline::{
    DampingRule, DriveSettings, DynamicsRequest, run_dynamics_once, stage,
};
use vibrocontact::records::{
    DEFAULT_NOISE_RMS_M_S2, MeasurementNoise, NOISE_RMS_RANGE_M_S2, SyntheticRecordSpec,
    check_decimation, synthetic_record_with_geophone,
};
use vibrocontact::scenario::{ModelKind, Scenario};
use vibrocontact::spectra::SpectraOptions;

use super::common::{number_in, refuse_existing, timing_line, whole_in, write_output};
use super::sweep::{
    DynamicsArgs, GeophoneArgs, ModelArg, command_line, record_option_names, report_control,
    validated,
};

/// Most takes of one experiment (the Devine test had 200 sweeps over its levels).
const MAX_REPEATS: usize = 1000;

/// Options of `vibrocontact experiment`.
#[derive(Debug, Args)]
#[command(allow_negative_numbers = true)]
pub struct ExperimentArgs {
    #[command(flatten)]
    dynamics: DynamicsArgs,
    /// Dynamic model [default: the preset's]
    #[arg(long, value_enum)]
    model: Option<ModelArg>,
    /// Takes of the whole level sequence: each writes one record with every level once
    #[arg(long, allow_hyphen_values = true, value_name = "N", default_value_t = 1,
          value_parser = whole_in(1usize, MAX_REPEATS))]
    repeats: usize,
    /// Measurement noise on each accelerometer channel: the rms in m/s2 of white Gaussian noise
    /// over the record's band, drawn afresh for every take, level and channel (0: none;
    /// the default, about 1 mg, is an estimate of a vibrator accelerometer's wide-band noise floor)
    #[arg(long, allow_hyphen_values = true, value_name = "A", default_value_t = DEFAULT_NOISE_RMS_M_S2,
          value_parser = number_in(NOISE_RMS_RANGE_M_S2[0], NOISE_RMS_RANGE_M_S2[1], "m/s2"))]
    noise_rms_m_s2: f64,
    /// Seed of the noise (ChaCha8): the same seed writes the same records
    #[arg(long, allow_hyphen_values = true, value_name = "S", default_value_t = 1,
          value_parser = whole_in(0u64, u64::MAX))]
    seed: u64,
    /// Keep every N-th sample in the records, after an anti-alias low-pass
    #[arg(long, allow_hyphen_values = true, value_name = "N", default_value_t = 1,
          value_parser = whole_in(1usize, 1000))]
    record_decimate: usize,
    #[command(flatten)]
    geophone: GeophoneArgs,
    /// Folder for the records take-001.csv, take-002.csv, ... (created when missing)
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// Print each stage's wall time to standard error
    #[arg(long)]
    timing: bool,
}

/// The scenario of an experiment, validated.
fn scenario(args: &ExperimentArgs) -> Result<Scenario> {
    let mut scenario = args.dynamics.scenario()?;
    match args.model {
        Some(ModelArg::Spring) => scenario.model.kind = ModelKind::SingleSpring,
        Some(ModelArg::Winkler) => scenario.model.kind = ModelKind::Winkler,
        None => {}
    }
    validated(scenario)
}

/// The record file of take `k` (from 0) in `dir`.
fn take_path(dir: &Path, k: usize) -> PathBuf {
    dir.join(format!("take-{:03}.csv", k + 1))
}

/// Run `vibrocontact experiment`.
pub fn run(args: &ExperimentArgs, force: bool) -> Result<()> {
    let started = Instant::now();
    let monitor = Monitor::none().with_timings();
    let scenario = scenario(args)?;
    let settings = DriveSettings::of(&scenario)?;
    check_decimation(&settings.sweep, args.record_decimate).map_err(record_option_names)?;
    let geophone = args.geophone.far_field(&scenario)?;
    let noise = MeasurementNoise {
        rms_m_s2: args.noise_rms_m_s2,
        seed: args.seed,
    };
    noise
        .validate()
        .map_err(|e| anyhow::anyhow!(e.to_string().replace("noise rms", "--noise-rms-m-s2")))?;
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;
    let paths: Vec<PathBuf> = (0..args.repeats).map(|k| take_path(&args.out, k)).collect();
    refuse_existing(
        &paths.iter().map(|p| Some(p.as_path())).collect::<Vec<_>>(),
        force,
    )?;
    let request = DynamicsRequest::of(&scenario)
        .on(args.dynamics.basis(&monitor)?)
        .damped_by(DampingRule::of(&scenario));
    let run = run_dynamics_once(&request, &SpectraOptions::default(), &monitor)?;
    let record_started = Instant::now();
    let origin = command_line();
    let spec = SyntheticRecordSpec {
        scenario_name: &scenario.name,
        model_name: run.damped.model.name(),
        origin: &origin,
        sweep: &settings.sweep,
        plate_mass_kg: scenario.vibrator.plate_mass_kg,
        reaction_mass_kg: scenario.vibrator.reaction_mass_kg,
        full_vibrator: run
            .damped
            .model
            .bodies()
            .is_some_and(|b| b.reaction.is_some()),
        decimation: args.record_decimate,
    };
    let mut clean = synthetic_record_with_geophone(&run.runs, &spec, geophone.as_ref())
        .map_err(record_option_names)?;
    clean.comments.push(format!(
        "measurement noise: white Gaussian, rms {} m/s2 on each accelerometer channel, ChaCha8 seed {} (the pilot is clean)",
        noise.rms_m_s2, noise.seed
    ));
    let record_s = record_started.elapsed();
    let write_started = Instant::now();
    paths
        .par_iter()
        .enumerate()
        .try_for_each(|(k, path)| -> Result<()> {
            let mut take = clean.clone();
            take.comments
                .push(format!("take {} of {}", k + 1, args.repeats));
            noise.apply(&mut take, k as u64)?;
            write_output(Some(path), force, |w: &mut dyn Write| take.write_csv(w))
        })?;
    let write_s = write_started.elapsed();
    report(args, &scenario, &run.spectra);
    report_control(&run.runs);
    if args.timing {
        let levels = run.runs.len();
        eprintln!("timing:");
        timing_line(
            "curve",
            "quasistatic contact (or --curve file)",
            monitor.elapsed_in(stage::SURFACE) + monitor.elapsed_in(stage::CURVE),
        );
        timing_line(
            "fit, damping",
            &format!("{} unit(s)", run.damped.model.unit_count()),
            monitor.elapsed_in(stage::FIT)
                + monitor.elapsed_in(stage::FLAT_PUNCH)
                + monitor.elapsed_in(stage::DAMPING),
        );
        timing_line(
            "levels",
            &format!("{levels} level(s), each run once"),
            monitor.elapsed_in(stage::LEVELS) + monitor.elapsed_in(stage::SPECTRA),
        );
        timing_line("record", "anti-alias, decimation", record_s);
        timing_line(
            "takes",
            &format!("{} take(s) x {levels} level(s): noise, CSV", args.repeats),
            write_s,
        );
        timing_line("total", "", started.elapsed());
    }
    Ok(())
}

/// The model's resonance per level, and how to analyse the records, on standard error.
fn report(
    args: &ExperimentArgs,
    scenario: &Scenario,
    spectra: &[vibrocontact::spectra::LevelSpectra],
) {
    for s in spectra {
        eprintln!(
            "  {:>5.1} %  model resonance {:6.2} Hz",
            s.level_pct, s.resonance.frequency_hz
        );
    }
    let sweep = &scenario.sweep;
    eprintln!(
        "wrote {} record(s) to {}; analyse one with: vibrocontact analyze {} --reaction-mass-kg {} --plate-mass-kg {} --start-hz {} --end-hz {} --sweep-s {} --out DIR",
        args.repeats,
        args.out.display(),
        take_path(&args.out, 0).display(),
        scenario.vibrator.reaction_mass_kg,
        scenario.vibrator.plate_mass_kg,
        sweep.start_hz,
        sweep.end_hz,
        sweep.duration_s
    );
}
