//! `vibrocontact figures`: the paper's figures (and those of any preset) as PNG, SVG and the
//! CSV each is drawn from, computed through the library's pipeline.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

use anyhow::{Context, Result, bail};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use vibrocontact::atomic_file::Overwrite;
use vibrocontact::figures::preset::{CurveCache, EXTENSIONS, Plan, compute};
use vibrocontact::monitor::Monitor;
use vibrocontact::presets::{self, SHIPPED};

/// Options of `vibrocontact figures`.
#[derive(Debug, Args)]
pub struct FiguresArgs {
    /// Presets to draw: names of shipped or saved presets, or .ron files [default: every
    /// shipped preset]
    #[arg(long, value_name = "NAME|FILE", num_args = 1..)]
    preset: Vec<String>,
    /// Folder to write the figures into (created if missing)
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
}

/// Progress units per computing step (the bar moves within a step as the solver reports).
const UNITS_PER_STEP: u64 = 1000;

/// Run `vibrocontact figures`.
pub fn run(args: &FiguresArgs, force: bool) -> Result<()> {
    let started = Instant::now();
    let plans = plans(args)?;
    let overwrite = if force {
        Overwrite::Allow
    } else {
        Overwrite::Refuse
    };
    check_targets(&plans, &args.out, overwrite)?;
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;
    let total: usize = plans.iter().map(Plan::steps).sum();
    let bar = progress_bar(total as u64 * UNITS_PER_STEP);
    let step = Arc::new(AtomicU64::new(0));
    let shown = Arc::new(AtomicU64::new(0));
    let monitor = {
        let (bar, step, shown) = (bar.clone(), Arc::clone(&step), Arc::clone(&shown));
        Monitor::none().with_progress(move |p| {
            let within = (p.fraction * (UNITS_PER_STEP - 1) as f64) as u64;
            let at = step.load(Ordering::Relaxed).saturating_sub(1) * UNITS_PER_STEP + within;
            if shown.fetch_max(at, Ordering::Relaxed) < at {
                bar.set_position(at);
            }
        })
    };
    let mut cache = CurveCache::new();
    let mut written = 0;
    for plan in &plans {
        let mut on_step = |what: &str| {
            let done = step.fetch_add(1, Ordering::Relaxed);
            let at = done * UNITS_PER_STEP;
            shown.fetch_max(at, Ordering::Relaxed);
            bar.set_position(at);
            bar.set_message(what.to_string());
        };
        let figures = compute(plan, &mut cache, &monitor, &mut on_step)?;
        for figure in &figures {
            figure.write_all(&args.out, overwrite)?;
            let path = args.out.join(&figure.stem);
            bar.suspend(|| println!("wrote {}.{{png,svg,csv}}", path.display()));
            written += 1;
        }
    }
    bar.finish_and_clear();
    eprintln!(
        "{written} figures ({} files) from {} preset(s) in {} in {:.1} s",
        written * EXTENSIONS.len(),
        plans.len(),
        args.out.display(),
        started.elapsed().as_secs_f64()
    );
    Ok(())
}

/// The plan of every requested preset (every shipped one by default), named by preset name
/// or file stem.
fn plans(args: &FiguresArgs) -> Result<Vec<Plan>> {
    let requested: Vec<String> = if args.preset.is_empty() {
        SHIPPED.iter().map(|(name, _)| name.to_string()).collect()
    } else {
        args.preset.clone()
    };
    let mut plans: Vec<Plan> = Vec::with_capacity(requested.len());
    for name_or_path in &requested {
        let scenario = presets::load(name_or_path)?;
        let name = Path::new(name_or_path).file_stem().map_or_else(
            || name_or_path.clone(),
            |s| s.to_string_lossy().into_owned(),
        );
        if plans.iter().any(|p| p.name == name) {
            bail!("two presets are named '{name}': their figures would overwrite each other");
        }
        plans.push(Plan::new(&name, &scenario).with_context(|| name_or_path.clone())?);
    }
    Ok(plans)
}

/// Refuse before computing anything if a file would be overwritten without `--force`.
fn check_targets(plans: &[Plan], dir: &Path, overwrite: Overwrite) -> Result<()> {
    if overwrite == Overwrite::Allow {
        return Ok(());
    }
    for stem in plans.iter().flat_map(Plan::stems) {
        for extension in EXTENSIONS {
            let path = dir.join(format!("{stem}.{extension}"));
            if path.exists() {
                bail!(
                    "{} already exists; refusing to overwrite it (use --force to replace it)",
                    path.display()
                );
            }
        }
    }
    Ok(())
}

/// A progress bar on standard error, hidden when that is not a terminal.
fn progress_bar(length: u64) -> ProgressBar {
    if !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(length);
    let style = ProgressStyle::with_template("{elapsed:>4} [{bar:30}] {percent:>3} % {wide_msg}")
        .map(|s| s.progress_chars("=> "));
    if let Ok(style) = style {
        bar.set_style(style);
    }
    bar
}
