//! The terminal explorer: linked panes over one scenario, live parameter changes, and a
//! background worker that refines coarse results.

pub mod app;
mod charts;
mod compute;
pub mod fault;
pub mod layout;
mod report;
pub mod results;
pub mod theme;
pub mod view;
pub mod worker;

use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use anyhow::{Context, Result};
use crossbeam_channel::{Receiver, select, unbounded};
use crossterm::event::{DisableMouseCapture, EnableMouseCapture, Event};
use crossterm::execute;
use ratatui::DefaultTerminal;
use vibrocontact::atomic_file::Overwrite;
use vibrocontact::presets;
use vibrocontact::scenario::Scenario;

use app::{App, Effect, Mode};
use compute::{Update, Worker};
use fault::Fault;
use theme::Theme;

/// How the explorer was started.
#[derive(Debug, Clone, Default)]
pub struct Options {
    /// Preset file or name (None: the shipped paper reference).
    pub preset: Option<String>,
    /// Plain characters instead of Braille.
    pub ascii: bool,
    /// Log frame and result timings to standard error on exit.
    pub timing: bool,
}

/// Whether the explorer can run here (a terminal on both ends).
pub fn has_terminal() -> bool {
    std::io::stdin().is_terminal() && std::io::stdout().is_terminal()
}

/// Frame and latency measurements for `--timing`.
#[derive(Debug, Default)]
struct TimingLog {
    busy_intervals: Vec<Duration>,
    draw_times: Vec<Duration>,
    last_draw: Option<Instant>,
    worker_start: Vec<Duration>,
    first_result: Vec<Duration>,
    preview_spectra: Vec<Duration>,
    /// The last generation whose preview spectra were timed (each is timed once).
    preview_generation: u64,
    full_result: Vec<Duration>,
    /// The last generation whose full-resolution spectra were timed (each is timed once).
    full_generation: u64,
    done: Vec<Duration>,
    /// Each finished request's stage times, by stage, in the order stages first finished.
    stages: Vec<(String, Vec<Duration>)>,
    /// The last pass's signature and Fig. 8 stage over its level count, per finished request.
    signature_per_level: Vec<Duration>,
}

impl TimingLog {
    /// A frame was drawn; intervals count only between two frames drawn while busy.
    fn drew(&mut self, started: Instant, busy: bool) {
        self.draw_times.push(started.elapsed());
        if busy && let Some(last) = self.last_draw {
            self.busy_intervals.push(started - last);
        }
        self.last_draw = busy.then_some(started);
    }

    fn report(&self) {
        eprintln!("timing:");
        eprintln!("  {}", summarise("draw time", &self.draw_times));
        eprintln!(
            "  {}",
            summarise("frame interval while busy", &self.busy_intervals)
        );
        eprintln!(
            "  {}",
            summarise(
                "change -> worker free (stale work cancelled)",
                &self.worker_start
            )
        );
        eprintln!(
            "  {}",
            summarise("change -> first result", &self.first_result)
        );
        eprintln!(
            "  {}",
            summarise("change -> preview spectra", &self.preview_spectra)
        );
        eprintln!(
            "  {}",
            summarise("change -> full-resolution spectra", &self.full_result)
        );
        eprintln!("  {}", summarise("change -> all done", &self.done));
        eprintln!(
            "  {}",
            summarise(
                "signature and Fig. 8 per level, after its run",
                &self.signature_per_level
            )
        );
        eprintln!("  stages of the finished requests (wall time each):");
        for (stage, times) in &self.stages {
            eprintln!("    {}", summarise(stage, times));
        }
    }

    /// A request finished with `results` on screen: keep its stage times.
    fn stages_done(&mut self, results: Option<&results::Results>) {
        let Some(r) = results else { return };
        for (stage, elapsed) in &r.timings {
            match self.stages.iter_mut().find(|(s, _)| s == stage) {
                Some((_, times)) => times.push(*elapsed),
                None => self.stages.push((stage.clone(), vec![*elapsed])),
            }
        }
    }

    /// The signature stage of `results`' last pass, per level (none before it ran).
    fn signature_done(&mut self, results: Option<&results::Results>) {
        let Some(r) = results else { return };
        let levels = r.signatures.as_ref().map_or(0, |s| s.levels.len());
        let last = r
            .timings
            .iter()
            .rev()
            .find(|(stage, _)| stage.starts_with("signature ("));
        if let (Some((_, elapsed)), true) = (last, levels > 0) {
            self.signature_per_level.push(*elapsed / levels as u32);
        }
    }
}

fn summarise(what: &str, values: &[Duration]) -> String {
    if values.is_empty() {
        return format!("{what}: none");
    }
    let mut ms: Vec<f64> = values.iter().map(|d| d.as_secs_f64() * 1e3).collect();
    ms.sort_by(f64::total_cmp);
    let at = |q: f64| ms[((ms.len() - 1) as f64 * q).round() as usize];
    format!(
        "{what}: n = {}, median {:.1} ms, 95 % {:.1} ms, max {:.1} ms",
        ms.len(),
        at(0.5),
        at(0.95),
        ms[ms.len() - 1]
    )
}

/// Load the starting scenario.
fn starting_scenario(options: &Options) -> Result<(Scenario, Option<PathBuf>)> {
    match &options.preset {
        None => Ok((Scenario::paper_reference(), None)),
        Some(name) => {
            let scenario = presets::load(name)?;
            let path = PathBuf::from(name);
            Ok((scenario, path.exists().then_some(path)))
        }
    }
}

/// Run the explorer until the user quits or a signal ends it; the terminal is restored in
/// every case.
pub fn run(options: &Options) -> Result<()> {
    let (scenario, path) = starting_scenario(options)?;
    let theme = Theme::from_env(options.ascii);
    let stop = Arc::new(AtomicBool::new(false));
    for signal in [
        signal_hook::consts::SIGTERM,
        signal_hook::consts::SIGHUP,
        signal_hook::consts::SIGINT,
    ] {
        signal_hook::flag::register(signal, stop.clone()).context("installing signal handlers")?;
    }
    let fault = Fault::from_env();
    let mut terminal = ratatui::try_init().context("opening the terminal")?;
    install_panic_report(std::thread::current().id());
    let _ = execute!(std::io::stdout(), EnableMouseCapture);
    let mut log = TimingLog::default();
    let outcome = event_loop(
        &mut terminal,
        App::new(scenario, path),
        &theme,
        (&stop, fault),
        &mut log,
    );
    let _ = execute!(std::io::stdout(), DisableMouseCapture);
    ratatui::restore();
    if options.timing {
        log.report();
    }
    outcome
}

/// On a panic of the UI thread `ui`: release the mouse, restore the screen (ratatui's hook,
/// installed before this one), print the panic and say in a few lines what happened. A panic
/// on any other thread is the worker's (or one of its threads'): it is caught there and shown
/// in the status line, so nothing is printed over the screen and the terminal stays as it is.
fn install_panic_report(ui: std::thread::ThreadId) {
    let previous = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        if std::thread::current().id() != ui {
            return;
        }
        let _ = execute!(std::io::stdout(), DisableMouseCapture);
        previous(info);
        let _ = writeln!(
            std::io::stderr(),
            "vibrocontact stopped on an internal error; the terminal has been restored.\n\
             Please report it with the scenario you were exploring."
        );
    }));
}

/// Forward terminal events to a channel from their own thread (reading blocks).
fn spawn_input() -> Receiver<Event> {
    let (tx, rx) = unbounded();
    let spawned = std::thread::Builder::new()
        .name("vibrocontact-input".into())
        .spawn(move || {
            while let Ok(event) = crossterm::event::read() {
                if tx.send(event).is_err() {
                    break;
                }
            }
        });
    if spawned.is_err() {
        // Without an input thread the explorer can still be stopped by a signal.
        eprintln!("could not start the input thread");
    }
    rx
}

/// The shortest time between two frames (about 30 per second at most).
const MIN_FRAME_INTERVAL: Duration = Duration::from_millis(33);
/// Redraw this often while the worker runs, for the elapsed time and the spinner.
const BUSY_TICK: Duration = Duration::from_millis(40);
/// How often the loop looks at the stop flag while idle.
const IDLE_TICK: Duration = Duration::from_millis(200);

fn event_loop(
    terminal: &mut DefaultTerminal,
    mut app: App,
    theme: &Theme,
    (stop, fault): (&AtomicBool, Fault),
    log: &mut TimingLog,
) -> Result<()> {
    let mut worker = Worker::spawn(fault);
    let input = spawn_input();
    let mut submitted = submit(&mut worker, &mut app);
    let mut layout = view::ScreenLayout::default();
    let mut dirty = true;
    let mut last_draw = Instant::now() - MIN_FRAME_INTERVAL;
    while !stop.load(Ordering::Relaxed) {
        if dirty && last_draw.elapsed() >= MIN_FRAME_INTERVAL {
            let started = Instant::now();
            terminal.draw(|frame| layout = view::draw(frame, &app, theme))?;
            app.after_layout(&layout);
            if fault == Fault::UiPanic {
                panic!("injected fault ({}=ui-panic)", fault::VARIABLE);
            }
            log.drew(started, app.status.busy);
            last_draw = started;
            dirty = false;
        }
        let tick = if dirty {
            MIN_FRAME_INTERVAL.saturating_sub(last_draw.elapsed())
        } else if app.status.busy {
            BUSY_TICK
        } else {
            IDLE_TICK
        };
        select! {
            recv(input) -> event => {
                let Ok(event) = event else { break };
                let effect = match event {
                    Event::Key(key) => app.on_key(key),
                    Event::Mouse(mouse) => app.on_mouse(mouse, &layout),
                    _ => Effect::None,
                };
                dirty = true;
                match apply(effect, &mut app, &mut worker) {
                    Some(Flow::Quit) => break,
                    Some(Flow::Submitted) => submitted = Instant::now(),
                    None => {}
                }
            }
            recv(worker.updates()) -> update => {
                let Ok(update) = update else { break };
                if worker.is_current(&update) {
                    dirty |= on_update(update, &mut app, worker.generation(), submitted, log);
                }
            }
            default(tick) => dirty |= app.status.busy,
        }
    }
    Ok(())
}

enum Flow {
    Quit,
    Submitted,
}

fn submit(worker: &mut Worker, app: &mut App) -> Instant {
    worker.submit(app.scenario.clone(), app.view);
    app.status.busy = true;
    app.status.started = Some(Instant::now());
    app.status.stage = "starting".to_string();
    app.status.fraction = 0.0;
    Instant::now()
}

/// Carry out a key's effect.
fn apply(effect: Effect, app: &mut App, worker: &mut Worker) -> Option<Flow> {
    match effect {
        Effect::None => None,
        Effect::Quit => Some(Flow::Quit),
        Effect::Recompute => {
            submit(worker, app);
            Some(Flow::Submitted)
        }
        Effect::ListPresets => {
            app.set_preset_entries(presets::list());
            None
        }
        Effect::Export => {
            app.status.message = Some(match export::export(app, Path::new(".")) {
                Ok(dir) => format!("exported figures and data to {}", dir.display()),
                Err(e) => format!("export failed: {e:#}"),
            });
            None
        }
        Effect::LoadPreset(index) => {
            let entry = app.preset_entries.get(index)?.clone();
            let loaded = match &entry.origin {
                presets::PresetOrigin::Shipped => presets::shipped(&entry.name)
                    .map(|s| (s, None))
                    .ok_or_else(|| {
                        vibrocontact::Error::invalid("preset", &entry.name, "a shipped preset")
                    }),
                presets::PresetOrigin::User(path) => {
                    Scenario::load(path).map(|s| (s, Some(path.clone())))
                }
            };
            match loaded {
                Ok((scenario, path)) => {
                    app.load_preset(scenario, path);
                    submit(worker, app);
                    Some(Flow::Submitted)
                }
                Err(e) => {
                    app.status.error = Some(e.to_string());
                    None
                }
            }
        }
        Effect::SavePreset { name, overwrite } => {
            let exists = presets::user_preset_path(&name).is_ok_and(|p| p.exists());
            if exists && !overwrite {
                app.mode = Mode::ConfirmOverwrite { name };
                return None;
            }
            let how = if overwrite {
                Overwrite::Allow
            } else {
                Overwrite::Refuse
            };
            match presets::save(&app.scenario, &name, how) {
                Ok(path) => {
                    app.status.message = Some(format!("saved preset to {}", path.display()))
                }
                Err(e) => app.status.error = Some(e.to_string()),
            }
            None
        }
    }
}

/// Take a worker update; returns whether the screen changed.
fn on_update(
    update: Update,
    app: &mut App,
    newest: u64,
    submitted: Instant,
    log: &mut TimingLog,
) -> bool {
    match update {
        Update::Started { generation, waited } => {
            if generation == newest {
                log.worker_start.push(waited);
            }
            false
        }
        Update::Progress {
            generation,
            stage,
            fraction,
        } if generation == newest => {
            app.status.stage = stage;
            app.status.fraction = fraction;
            true
        }
        Update::Results(results) => {
            let full = results.dynamics_resolution.is_some_and(|r| r.is_full())
                && log.full_generation != results.generation;
            let preview = results.dynamics_resolution.is_some_and(|r| !r.is_full())
                && log.preview_generation != results.generation;
            let generation = results.generation;
            let first = app
                .results
                .as_ref()
                .is_none_or(|r| r.generation != results.generation);
            if app.accept_results(*results, newest) {
                if first {
                    log.first_result.push(submitted.elapsed());
                }
                if preview {
                    log.preview_spectra.push(submitted.elapsed());
                    log.preview_generation = generation;
                }
                if full {
                    log.full_result.push(submitted.elapsed());
                    log.full_generation = generation;
                }
                return true;
            }
            false
        }
        Update::Failed {
            generation,
            message,
        } if generation == newest => {
            app.status.error = Some(message);
            app.status.busy = false;
            true
        }
        Update::Done {
            generation,
            elapsed,
        } if generation == newest => {
            app.status.busy = false;
            app.status.last_elapsed = Some(elapsed);
            log.done.push(submitted.elapsed());
            log.signature_done(app.results.as_ref());
            log.stages_done(app.results.as_ref());
            true
        }
        _ => false,
    }
}

mod export;

#[cfg(test)]
mod tests;
