//! `vibrocontact scan PLAN.ron`: run a scan plan (or one shard of it) into a CSV of one row
//! per scenario and a JSON summary, resuming where an earlier run stopped; and
//! `vibrocontact scan merge`: join the shards' rows, checking every scenario is there
//! (docs/scans.md).

use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use anyhow::{Context, Result, bail};
use clap::{Args, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use vibrocontact::atomic_file::{Overwrite, write_atomically};
use vibrocontact::monitor::Monitor;
use vibrocontact::pipeline::stage;
use vibrocontact::scan::{
    Expanded, PlanFile, RunCounts, Shard, Summary, describe, merge, run_shard, summarise,
    write_sorted,
};

use super::common::{refuse_existing, timing_line};

/// Options of `vibrocontact scan`.
#[derive(Debug, Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct ScanArgs {
    #[command(subcommand)]
    command: Option<ScanCommand>,
    /// The scan plan (RON: base scenario, axes of registry parameters, outputs; see
    /// docs/scans.md)
    #[arg(value_name = "PLAN.ron", required = true)]
    plan: Option<PathBuf>,
    /// Run only shard K of N (1 <= K <= N): the K-th of N blocks of the plan's scenarios, so N
    /// independent jobs cover the plan
    #[arg(long, value_name = "K/N", value_parser = shard)]
    shard: Option<Shard>,
    /// Rows file (CSV); an existing one is resumed, `--force` starts it again [default:
    /// PLAN's stem .csv, or .part-K-of-N.csv for a shard, in the current folder]
    #[arg(long, value_name = "FILE.csv")]
    out: Option<PathBuf>,
    /// JSON summary [default: the rows file with .json]
    #[arg(long, value_name = "FILE.json")]
    summary: Option<PathBuf>,
    /// Only expand the plan: print its scenarios (and the shard's share) without computing
    #[arg(long)]
    list: bool,
    /// Print the time of each stage, summed over the scenarios, to standard error
    #[arg(long)]
    timing: bool,
}

#[derive(Debug, Subcommand)]
enum ScanCommand {
    /// Join the rows files of a plan's shards into one, checking that every scenario of the
    /// plan is there once (identical repeats are kept once, disagreeing ones refused)
    Merge(MergeArgs),
}

/// Options of `vibrocontact scan merge`.
#[derive(Debug, Args)]
struct MergeArgs {
    /// The plan the shards ran (it names the scenarios that must be there)
    #[arg(long, value_name = "PLAN.ron")]
    plan: PathBuf,
    /// The shards' rows files
    #[arg(value_name = "PART.csv", required = true, num_args = 1..)]
    parts: Vec<PathBuf>,
    /// The joined rows (CSV) [default: standard output]
    #[arg(long, value_name = "FILE.csv")]
    out: Option<PathBuf>,
    /// A JSON summary of the joined rows
    #[arg(long, value_name = "FILE.json")]
    summary: Option<PathBuf>,
}

fn shard(text: &str) -> std::result::Result<Shard, String> {
    text.parse::<Shard>().map_err(|e| e.to_string())
}

/// Run `vibrocontact scan`.
pub fn run(args: &ScanArgs, force: bool) -> Result<()> {
    if let Some(ScanCommand::Merge(merge_args)) = &args.command {
        return run_merge(merge_args, force);
    }
    let Some(plan_path) = &args.plan else {
        bail!("a scan plan (PLAN.ron) is needed");
    };
    let plan = PlanFile::load(plan_path)?;
    let expanded = plan.expand()?;
    let shard = args.shard.unwrap_or(Shard::WHOLE);
    if args.list {
        return print_list(&expanded, shard);
    }
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| default_rows_path(plan_path, shard));
    let summary_path = args
        .summary
        .clone()
        .unwrap_or_else(|| out.with_extension("json"));
    if !out.exists() {
        refuse_existing(&[Some(&summary_path)], force)?;
    }
    let total = shard.range(expanded.scenarios.len()).len();
    let bar = progress_bar(total as u64);
    let monitor = if args.timing {
        Monitor::none().with_timings()
    } else {
        Monitor::none()
    };
    let started = Instant::now();
    let summary = run_shard(&expanded, shard, &out, force, &monitor, &|row, done, _| {
        bar.set_position(done as u64);
        let index = row.index;
        let planned = &expanded.scenarios[index];
        bar.set_message(describe(&expanded.axis_names, &planned.axis_cells));
    })
    .with_context(|| format!("scan {} shard {shard}", plan_path.display()))?;
    bar.finish_and_clear();
    write_summary(&summary_path, &summary)?;
    report(&summary, &out, &summary_path);
    if args.timing {
        timing_report(&monitor, &summary, started.elapsed());
    }
    failures(&summary)
}

/// `plan.csv`, or `plan.part-3-of-8.csv` for shard 3/8, in the current folder.
fn default_rows_path(plan: &Path, shard: Shard) -> PathBuf {
    let stem = plan
        .file_stem()
        .map_or_else(|| "scan".into(), |s| s.to_string_lossy().into_owned());
    if shard == Shard::WHOLE {
        PathBuf::from(format!("{stem}.csv"))
    } else {
        PathBuf::from(format!(
            "{stem}.part-{}-of-{}.csv",
            shard.index, shard.count
        ))
    }
}

/// The plan's scenarios, those of `shard` marked, on standard output.
fn print_list(expanded: &Expanded, shard: Shard) -> Result<()> {
    let range = shard.range(expanded.scenarios.len());
    let mut out = std::io::stdout().lock();
    writeln!(
        out,
        "{}: {} scenarios, shard {shard} holds {} ({} to {})",
        expanded.origin,
        expanded.scenarios.len(),
        range.len(),
        range.start,
        range.end.saturating_sub(1)
    )?;
    writeln!(out, "columns: {}", expanded.header().join(","))?;
    for planned in &expanded.scenarios[range] {
        writeln!(
            out,
            "{:>6}  {}  {}",
            planned.index,
            planned.id,
            describe(&expanded.axis_names, &planned.axis_cells)
        )?;
    }
    out.flush().context("writing to standard output")
}

/// The summary as pretty JSON, replacing an earlier one of the same rows.
fn write_summary(path: &Path, summary: &Summary) -> Result<()> {
    let text = serde_json::to_string_pretty(summary)?;
    write_atomically(path, Overwrite::Allow, |w| {
        w.write_all(text.as_bytes())?;
        w.write_all(b"\n")
    })?;
    Ok(())
}

/// One line on standard error: what was done, where it went.
fn report(summary: &Summary, out: &Path, summary_path: &Path) {
    let per = summary
        .per_scenario_s
        .map_or_else(String::new, |s| format!(", {s:.3} s per scenario"));
    eprintln!(
        "shard {}: {} of {} scenarios written ({} resumed, {} computed, {} failed) in {:.1} s{per}: {}, {}",
        summary.shard,
        summary.rows,
        summary.scenarios_in_shard,
        summary.resumed,
        summary.computed,
        summary.failures.len(),
        summary.elapsed_s,
        out.display(),
        summary_path.display()
    );
}

/// An error when a scenario failed (its row holds the error, its outputs are empty).
fn failures(summary: &Summary) -> Result<()> {
    match summary.failures.first() {
        None => Ok(()),
        Some(first) => bail!(
            "{} scenario(s) failed, their rows hold the error; the first, scenario {}: {}",
            summary.failures.len(),
            first.scenario,
            first.error
        ),
    }
}

/// The `--timing` report: each stage's time summed over the scenarios (on every core).
fn timing_report(monitor: &Monitor, summary: &Summary, wall: Duration) {
    eprintln!("timing (stage times summed over the scenarios and cores):");
    for (name, stages) in [
        ("curve", &[stage::SURFACE, stage::CURVE][..]),
        ("fit", &[stage::FIT]),
        ("damping", &[stage::DAMPING]),
        ("levels", &[stage::LEVELS]),
        ("spectra", &[stage::SPECTRA]),
    ] {
        let elapsed: Duration = stages.iter().map(|s| monitor.elapsed_in(s)).sum();
        timing_line(name, "", elapsed);
    }
    let cores = rayon::current_num_threads();
    timing_line(
        "total",
        &format!("{} scenarios on {cores} thread(s)", summary.computed),
        wall,
    );
    if let Some(per) = summary.per_scenario_s {
        timing_line("per scenario", "wall time", Duration::from_secs_f64(per));
    }
}

/// A progress bar on standard error, hidden when that is not a terminal.
fn progress_bar(length: u64) -> ProgressBar {
    if !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(length);
    let style = ProgressStyle::with_template(
        "{elapsed:>4} [{bar:30}] {pos}/{len} scenarios, eta {eta} {wide_msg}",
    )
    .map(|s| s.progress_chars("=> "));
    if let Ok(style) = style {
        bar.set_style(style);
    }
    bar
}

/// Run `vibrocontact scan merge`.
fn run_merge(args: &MergeArgs, force: bool) -> Result<()> {
    let plan = PlanFile::load(&args.plan)?;
    let expanded = plan.expand()?;
    refuse_existing(&[args.out.as_deref(), args.summary.as_deref()], force)?;
    let mut merged = merge(&args.parts, &expanded)?;
    if !merged.missing.is_empty() {
        const SHOWN: usize = 20;
        let names: Vec<String> = merged
            .missing
            .iter()
            .take(SHOWN)
            .map(|&k| {
                let p = &expanded.scenarios[k];
                format!(
                    "  scenario {k} (id {}): {}",
                    p.id,
                    describe(&expanded.axis_names, &p.axis_cells)
                )
            })
            .collect();
        let more = merged.missing.len().saturating_sub(SHOWN);
        bail!(
            "{} of {} scenarios of {} are in none of the {} file(s):\n{}{}",
            merged.missing.len(),
            expanded.scenarios.len(),
            args.plan.display(),
            args.parts.len(),
            names.join("\n"),
            if more > 0 {
                format!("\n  ... and {more} more")
            } else {
                String::new()
            }
        );
    }
    let overwrite = if force {
        Overwrite::Allow
    } else {
        Overwrite::Refuse
    };
    match &args.out {
        Some(path) => write_sorted(path, &expanded, &mut merged.rows, overwrite)?,
        None => write_rows_to_stdout(&expanded, &merged.rows)?,
    }
    let summary = summarise(
        &expanded,
        &merged.rows,
        RunCounts {
            shard: Shard::WHOLE,
            resumed: merged.rows.len(),
            computed: 0,
            elapsed_s: 0.0,
        },
    );
    if let Some(path) = &args.summary {
        write_summary(path, &summary)?;
    }
    eprintln!(
        "merged {} scenarios from {} file(s) ({} identical repeats kept once, {} failed)",
        merged.rows.len(),
        args.parts.len(),
        merged.duplicates,
        summary.failures.len()
    );
    Ok(())
}

/// The joined rows on standard output.
fn write_rows_to_stdout(expanded: &Expanded, rows: &[vibrocontact::scan::Row]) -> Result<()> {
    let mut writer = csv::Writer::from_writer(std::io::stdout().lock());
    writer.write_record(expanded.header())?;
    for row in rows {
        writer.write_record(&row.cells)?;
    }
    writer.flush().context("writing to standard output")?;
    Ok(())
}
