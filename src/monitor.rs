//! Cancellation and progress for long computations.
//!
//! The TUI's worker stops stale work by raising a cancel flag; every solver iteration checks
//! it through [`Monitor::check`]. Progress reports let the status line say what is running.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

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

/// A cancel flag plus an optional progress sink, passed by reference into long computations.
#[derive(Clone, Default)]
pub struct Monitor {
    cancel: Option<Arc<AtomicBool>>,
    progress: Option<ProgressSink>,
}

impl std::fmt::Debug for Monitor {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Monitor")
            .field("cancel", &self.cancel)
            .field("progress", &self.progress.is_some())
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
}
