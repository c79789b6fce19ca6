//! Cancellation and progress for long computations.
//!
//! The TUI's worker stops stale work by raising a cancel flag; every solver iteration checks
//! it through [`Monitor::check`]. Progress reports let the status line say what is running.
//! Stage timings are collected here too: each stage of the pipeline reports its name and
//! wall time through [`Monitor::timed`], and the `--timing` reports are built from
//! [`Monitor::timings`].

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use crate::error::{Error, Result};

/// A progress report: which stage, and how far through it (0..=1).
#[derive(Debug, Clone, PartialEq)]
pub struct Progress {
    /// Stage name, e.g. `contact curve`.
    pub stage: &'static str,
    /// Free-form detail, e.g. `grid 455x818, step 12/48`.
    pub detail: String,
    /// Fraction of the stage done, in [0, 1].
    pub fraction: f64,
}

type ProgressSink = Arc<dyn Fn(Progress) + Send + Sync>;

/// The wall time of one stage that ran.
#[derive(Debug, Clone, PartialEq)]
pub struct StageTiming {
    /// Stage name, e.g. `curve` or `levels`.
    pub stage: String,
    /// Wall time of the stage.
    pub elapsed: Duration,
}

/// The timings collected since [`Monitor::with_timings`], shared by every clone of a monitor.
#[derive(Debug)]
struct TimingLog {
    started: Instant,
    stages: Mutex<Vec<StageTiming>>,
}

/// A cancel flag, an optional progress sink and an optional timing log, passed by reference
/// into long computations.
#[derive(Clone, Default)]
pub struct Monitor {
    cancel: Option<Arc<AtomicBool>>,
    progress: Option<ProgressSink>,
    timings: Option<Arc<TimingLog>>,
}

impl std::fmt::Debug for Monitor {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Monitor")
            .field("cancel", &self.cancel)
            .field("progress", &self.progress.is_some())
            .field("timings", &self.timings)
            .finish()
    }
}

impl Monitor {
    /// A monitor that never cancels and reports nowhere.
    pub fn none() -> Self {
        Self::default()
    }

    /// Attach a cancel flag: once it is set, [`Monitor::check`] returns [`Error::Cancelled`].
    pub fn with_cancel(mut self, flag: Arc<AtomicBool>) -> Self {
        self.cancel = Some(flag);
        self
    }

    /// Attach a progress sink.
    pub fn with_progress(mut self, sink: impl Fn(Progress) + Send + Sync + 'static) -> Self {
        self.progress = Some(Arc::new(sink));
        self
    }

    /// `Err(Cancelled)` once the cancel flag is raised.
    pub fn check(&self) -> Result<()> {
        match &self.cancel {
            Some(flag) if flag.load(Ordering::Relaxed) => Err(Error::Cancelled),
            _ => Ok(()),
        }
    }

    /// Send a progress report (no-op without a sink).
    pub fn report(&self, stage: &'static str, detail: impl FnOnce() -> String, fraction: f64) {
        if let Some(sink) = &self.progress {
            sink(Progress {
                stage,
                detail: detail(),
                fraction: fraction.clamp(0.0, 1.0),
            });
        }
    }

    /// Start a timing log: from now on [`Monitor::timed`] records each stage's wall time.
    pub fn with_timings(mut self) -> Self {
        self.timings = Some(Arc::new(TimingLog {
            started: Instant::now(),
            stages: Mutex::new(Vec::new()),
        }));
        self
    }

    /// Run `stage` and record its wall time (just run it without a timing log).
    pub fn timed<T>(&self, stage: &str, run: impl FnOnce() -> T) -> T {
        let started = Instant::now();
        let value = run();
        if let Some(log) = &self.timings {
            let timing = StageTiming {
                stage: stage.to_string(),
                elapsed: started.elapsed(),
            };
            if let Ok(mut stages) = log.stages.lock() {
                stages.push(timing);
            }
        }
        value
    }

    /// Every stage recorded so far, in the order they finished.
    pub fn timings(&self) -> Vec<StageTiming> {
        self.timings
            .as_ref()
            .and_then(|log| log.stages.lock().ok().map(|stages| stages.clone()))
            .unwrap_or_default()
    }

    /// Total wall time of the stages named `stage` (zero if none ran).
    pub fn elapsed_in(&self, stage: &str) -> Duration {
        self.timings()
            .iter()
            .filter(|t| t.stage == stage)
            .map(|t| t.elapsed)
            .sum()
    }

    /// Wall time since the timing log started (zero without one).
    pub fn elapsed_since_start(&self) -> Duration {
        self.timings
            .as_ref()
            .map_or(Duration::ZERO, |log| log.started.elapsed())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn timed_stages_are_collected_by_every_clone() {
        let monitor = Monitor::none().with_timings();
        let clone = monitor.clone();
        let value = monitor.timed("fit", || 7);
        clone.timed("fit", || std::thread::sleep(Duration::from_millis(2)));
        clone.timed("levels", || ());
        assert_eq!(value, 7);
        let names: Vec<String> = monitor.timings().into_iter().map(|t| t.stage).collect();
        assert_eq!(names, ["fit", "fit", "levels"]);
        assert!(monitor.elapsed_in("fit") >= Duration::from_millis(2));
        assert_eq!(monitor.elapsed_in("spectra"), Duration::ZERO);
        assert!(monitor.elapsed_since_start() >= monitor.elapsed_in("fit"));
    }

    #[test]
    fn without_a_log_nothing_is_recorded() {
        let monitor = Monitor::none();
        assert_eq!(monitor.timed("fit", || 3), 3);
        assert!(monitor.timings().is_empty());
        assert_eq!(monitor.elapsed_since_start(), Duration::ZERO);
    }
}
