//! Command-line interface: one subcommand per pipeline product, all thin layers over the
//! library's pipeline.

mod analyze;
mod calibrate;
mod common;
mod curve;
mod experiment;
mod figures;
mod power_law;
mod preset;
mod scan;
mod surface;
mod sweep;
mod winkler;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Explore how the contact between a seismic vibrator's base plate and rough soil shapes the
/// vibrator's dynamics (after Noorlandt & Drijkoningen, Geophysics 81(3), 2016).
#[derive(Debug, Parser)]
#[command(name = "vibrocontact", version, about, long_about = None)]
pub struct Cli {
    /// Replace output files that already exist (otherwise they are never overwritten).
    #[arg(long, global = true)]
    force: bool,
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// The interactive terminal explorer (the default when run in a terminal).
    Tui(TuiArgs),
    /// Quasistatic force-displacement curve of the plate on the surface (Fig. 4), as CSV.
    Curve(curve::CurveArgs),
    /// Analytic and numeric force-displacement of power-law bodies (Fig. 2), as CSV.
    PowerLaw(power_law::PowerLawArgs),
    /// Build a surface (Fig. 3), print its statistics and write it as .npy or .csv.
    Surface(surface::SurfaceCommandArgs),
    /// Drive the plate through the sweep at each drive level (Figs 5-7): transfer spectra,
    /// resonance per level, distortion and loss of contact.
    Sweep(sweep::SweepArgs),
    /// Fit the Winkler multispring unit set to the curve (Fig. 6) and write it as CSV.
    Winkler(winkler::WinklerArgs),
    /// Analyse a field record (docs/model.md#field-records, Figs 8-11): ground force, transfer
    /// force -> displacement and resonance per sweep, correlation with the pilot, figures.
    Analyze(analyze::AnalyzeArgs),
    /// The field experiment in the model: every drive level swept --repeats times, written as
    /// field records with seeded measurement noise, one file per take (docs/model.md#field-records).
    Experiment(experiment::ExperimentArgs),
    /// List, show and check presets (shipped, saved in the user folder, or any .ron file).
    Preset(preset::PresetArgs),
    /// Scan the Winkler model's free choices (plate mass, kc:kg, damping, unit fraction) for the
    /// resonance at each drive level: how the presets were calibrated
    /// (docs/model.md#the-paper-reference-scenario)
    Calibrate(calibrate::CalibrateArgs),
    /// Run a scan plan (registry parameters as lists, ranges or random draws) or one shard of
    /// it: one CSV row per scenario, resumable; `scan merge` joins the shards (docs/scans.md)
    Scan(scan::ScanArgs),
    /// Write the paper's figures (2, 3, 4a-d, 5, 7) or any preset's as PNG, SVG and CSV.
    Figures(figures::FiguresArgs),
}

/// Options of `vibrocontact tui`.
#[derive(Debug, clap::Args)]
struct TuiArgs {
    #[command(flatten)]
    preset: common::PresetArg,
    /// Draw with plain characters instead of Braille dots
    #[arg(long)]
    ascii: bool,
    /// On exit, print frame times and result latencies to standard error
    #[arg(long)]
    timing: bool,
}

fn run_tui(args: &TuiArgs) -> anyhow::Result<()> {
    if !crate::tui::has_terminal() {
        anyhow::bail!(
            "the explorer needs a terminal; use the subcommands (see --help) for batch runs"
        );
    }
    crate::tui::run(&crate::tui::Options {
        preset: args.preset.preset.clone(),
        ascii: args.ascii,
        timing: args.timing,
    })
}

/// Parse the command line, run it, and turn any error into a message and exit code 1.
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    let outcome = match cli.command {
        None if crate::tui::has_terminal() => run_tui(&TuiArgs {
            preset: common::PresetArg::default(),
            ascii: false,
            timing: false,
        }),
        None => curve::default_summary(),
        Some(Command::Tui(args)) => run_tui(&args),
        Some(Command::Curve(args)) => curve::run(&args, cli.force),
        Some(Command::PowerLaw(args)) => power_law::run(&args, cli.force),
        Some(Command::Surface(args)) => surface::run(&args, cli.force),
        Some(Command::Sweep(args)) => sweep::run(&args, cli.force),
        Some(Command::Winkler(args)) => winkler::run(&args, cli.force),
        Some(Command::Analyze(args)) => analyze::run(&args, cli.force),
        Some(Command::Experiment(args)) => experiment::run(&args, cli.force),
        Some(Command::Preset(args)) => preset::run(&args),
        Some(Command::Figures(args)) => figures::run(&args, cli.force),
        Some(Command::Calibrate(args)) => calibrate::run(&args),
        Some(Command::Scan(args)) => scan::run(&args, cli.force),
    };
    match outcome {
        Ok(()) => ExitCode::SUCCESS,
        Err(error) => {
            eprintln!("error: {error:#}");
            ExitCode::FAILURE
        }
    }
}

#[cfg(test)]
mod tests {
    use clap::error::ErrorKind;
    use clap::{CommandFactory, Parser};
    use proptest::prelude::*;

    use super::Cli;

    /// Every subcommand with the long names of its options taking a value.
    fn options_with_values() -> Vec<(String, Vec<String>)> {
        Cli::command()
            .get_subcommands()
            .map(|sub| {
                let longs = sub
                    .get_arguments()
                    .filter(|a| a.get_action().takes_values())
                    .filter_map(|a| a.get_long().map(|l| format!("--{l}")))
                    .collect();
                (sub.get_name().to_string(), longs)
            })
            .filter(|(_, longs): &(String, Vec<String>)| !longs.is_empty())
            .collect()
    }

    /// Option values: numbers ordinary and extreme, special words, lists and arbitrary text.
    fn value_text() -> impl Strategy<Value = String> {
        prop_oneof![
            any::<f64>().prop_map(|v| v.to_string()),
            any::<i64>().prop_map(|v| v.to_string()),
            prop::sample::select(vec![
                "nan", "-inf", "inf", "1e309", "-0", "auto", "", ",", "1,,2", "0x10", "1_000",
            ])
            .prop_map(str::to_string),
            "[-+0-9.e,]{0,12}",
            "\\PC{0,16}",
        ]
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

        /// Any value for any option of any subcommand is parsed or refused, never a panic; a
        /// refused value is named in the error together with its option.
        #[test]
        fn every_option_value_is_parsed_or_refused_naming_the_option(
            (sub, option) in prop::sample::select(options_with_values())
                .prop_flat_map(|(sub, options)| (Just(sub), prop::sample::select(options))),
            value in value_text(),
        ) {
            let parsed = Cli::try_parse_from(["vibrocontact", &sub, &option, &value]);
            if let Err(e) = parsed
                && matches!(e.kind(), ErrorKind::ValueValidation | ErrorKind::InvalidValue)
            {
                let message = e.to_string();
                prop_assert!(message.contains(&option), "{sub} {option} {value:?}: {message}");
            }
        }
    }
}
