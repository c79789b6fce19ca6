//! The background worker: heavy work never runs on the UI thread.
//!
//! - **Newest request wins.** `submit` raises the running job's cancel flag before sending;
//!   the worker drains the channel to the newest request, and every stage boundary (and every
//!   solver iteration, through the flag) checks whether a newer one is waiting.
//! - **Generations.** Every request carries a generation number and so does every update; the
//!   UI drops updates older than its newest request.
//! - **Coarse first.** A preview on a coarse grid is sent as soon as it is ready, then the
//!   scenario's own grid refines it.
//! - **Reuse.** Surfaces, curves and models are cached by the parameters they depend on, so a
//!   sweep change reuses the curve and a drive-level change reuses the fitted model.
//! - **Failures stay contained.** An error or a panic in a job becomes an update for the status
//!   line; the worker keeps serving the next request.
//!
//! This file holds the rules that do not depend on what is computed — newest wins,
//! generations, cancel, contained failures — as a [`Worker`] generic over its [`Job`] (like
//! gitui's `AsyncSingleJob`); the explorer's job, with its preview, refinement and caches, is
//! in [`super::compute`].

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use crossbeam_channel::{Receiver, Sender, unbounded};
use vibrocontact::monitor::Monitor;
use vibrocontact::{Error, Result};

/// A job output that carries the generation of the request it answers.
pub trait Stamped {
    /// Set the generation (the worker stamps every output it sends).
    fn stamp(&mut self, generation: u64);
    /// The generation stamped.
    fn generation(&self) -> u64;
}

/// What the worker runs: one request at a time, keeping state (caches) between requests.
pub trait Job: Send + 'static {
    /// What is asked for.
    type Request: Send + 'static;
    /// What the job sends back, any number of times per request.
    type Output: Stamped + Send + 'static;

    /// Answer `request`, sending outputs through `context` and checking it for cancellation;
    /// `Err(Error::Cancelled)` ends the request silently.
    fn run(&mut self, request: &Self::Request, context: &Context<Self::Output>) -> Result<()>;

    /// Forget any state a panic may have left half-written.
    fn reset(&mut self);
}

/// What the worker reports back.
#[derive(Debug, Clone)]
pub enum Update<T> {
    /// The worker picked the request up; `waited` includes cancelling the previous one.
    Started {
        /// Request it belongs to.
        generation: u64,
        /// From submission to start.
        waited: Duration,
    },
    /// A stage is running.
    Progress {
        /// Request it belongs to.
        generation: u64,
        /// Stage and detail, e.g. "contact curve: grid 200x360, step 12/46".
        stage: String,
        /// Fraction of the stage done.
        fraction: f64,
    },
    /// New or refined results (stamped with their generation).
    Results(T),
    /// The request failed (error or panic); the message is for the status line.
    Failed {
        /// Request it belongs to.
        generation: u64,
        /// What went wrong.
        message: String,
    },
    /// Everything for the request is done.
    Done {
        /// Request it belongs to.
        generation: u64,
        /// Wall time from picking the request up.
        elapsed: Duration,
    },
}

/// What a running job sees: its generation, the monitor to pass into long computations
/// (cancel flag and progress), whether a newer request waits, and where to send outputs.
pub struct Context<'a, T> {
    generation: u64,
    monitor: Monitor,
    newer_waiting: &'a dyn Fn() -> bool,
    updates: &'a Sender<Update<T>>,
}

impl<T: Stamped> Context<'_, T> {
    /// The generation of the request being answered.
    pub fn generation(&self) -> u64 {
        self.generation
    }

    /// The monitor for long computations: cancelled once a newer request is submitted, and
    /// reporting progress as [`Update::Progress`].
    pub fn monitor(&self) -> &Monitor {
        &self.monitor
    }

    /// `Err(Cancelled)` once a newer request was submitted.
    pub fn check(&self) -> Result<()> {
        self.monitor.check()?;
        if (self.newer_waiting)() {
            return Err(Error::Cancelled);
        }
        Ok(())
    }

    /// Send an output, stamped with this request's generation.
    pub fn send(&self, mut output: T) {
        output.stamp(self.generation);
        // A send fails only once the UI is gone; nobody is left to tell.
        let _ = self.updates.send(Update::Results(output));
    }
}

/// A request with its generation and submission time.
struct Envelope<R> {
    generation: u64,
    submitted: Instant,
    request: R,
}

/// Handle to the worker thread.
pub struct Worker<J: Job> {
    requests: Option<Sender<Envelope<J::Request>>>,
    updates: Receiver<Update<J::Output>>,
    running: Arc<Mutex<Arc<AtomicBool>>>,
    generation: u64,
    thread: Option<JoinHandle<()>>,
}

impl<J: Job> Worker<J> {
    /// Start the worker thread running `job`.
    pub fn start(job: J) -> Self {
        let (request_tx, request_rx) = unbounded::<Envelope<J::Request>>();
        let (update_tx, update_rx) = unbounded::<Update<J::Output>>();
        let running = Arc::new(Mutex::new(Arc::new(AtomicBool::new(false))));
        let shared = running.clone();
        let thread = std::thread::Builder::new()
            .name("vibrocontact-worker".to_string())
            .spawn(move || serve(job, &request_rx, &update_tx, &shared))
            .ok();
        Worker {
            requests: Some(request_tx),
            updates: update_rx,
            running,
            generation: 0,
            thread,
        }
    }

    /// Ask for `request`, cancelling whatever runs now. Returns its generation.
    pub fn request(&mut self, request: J::Request) -> u64 {
        self.generation += 1;
        self.cancel_running();
        if let Some(tx) = &self.requests {
            // A send fails only if the worker thread is gone; updates will say nothing more.
            let _ = tx.send(Envelope {
                generation: self.generation,
                submitted: Instant::now(),
                request,
            });
        }
        self.generation
    }

    /// The newest generation submitted.
    pub fn generation(&self) -> u64 {
        self.generation
    }

    /// Updates from the worker.
    pub fn updates(&self) -> &Receiver<Update<J::Output>> {
        &self.updates
    }

    /// Whether `update` answers the newest request (older ones are stale: drop them).
    pub fn is_current(&self, update: &Update<J::Output>) -> bool {
        update.generation() == self.generation
    }

    fn cancel_running(&self) {
        if let Ok(flag) = self.running.lock() {
            flag.store(true, Ordering::Relaxed);
        }
    }
}

impl<J: Job> Drop for Worker<J> {
    fn drop(&mut self) {
        self.cancel_running();
        self.requests = None;
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
    }
}

/// The worker thread: take the newest request, run the job on it, repeat until the channel
/// closes.
fn serve<J: Job>(
    mut job: J,
    requests: &Receiver<Envelope<J::Request>>,
    updates: &Sender<Update<J::Output>>,
    running: &Mutex<Arc<AtomicBool>>,
) {
    while let Ok(mut envelope) = requests.recv() {
        while let Ok(newer) = requests.try_recv() {
            envelope = newer;
        }
        let cancel = Arc::new(AtomicBool::new(false));
        if let Ok(mut slot) = running.lock() {
            *slot = cancel.clone();
        }
        if !requests.is_empty() {
            continue;
        }
        run_one(&mut job, &envelope, cancel, requests, updates);
    }
}

fn run_one<J: Job>(
    job: &mut J,
    envelope: &Envelope<J::Request>,
    cancel: Arc<AtomicBool>,
    requests: &Receiver<Envelope<J::Request>>,
    updates: &Sender<Update<J::Output>>,
) {
    let generation = envelope.generation;
    let started = Instant::now();
    let _ = updates.send(Update::Started {
        generation,
        waited: envelope.submitted.elapsed(),
    });
    let progress_tx = updates.clone();
    let monitor = Monitor::none().with_cancel(cancel).with_progress(move |p| {
        let _ = progress_tx.send(Update::Progress {
            generation,
            stage: format!("{}: {}", p.stage, p.detail),
            fraction: p.fraction,
        });
    });
    let newer_waiting = || !requests.is_empty();
    let context = Context {
        generation,
        monitor,
        newer_waiting: &newer_waiting,
        updates,
    };
    let outcome = catch_unwind(AssertUnwindSafe(|| job.run(&envelope.request, &context)));
    let message = match outcome {
        Ok(Ok(())) => {
            let _ = updates.send(Update::Done {
                generation,
                elapsed: started.elapsed(),
            });
            return;
        }
        Ok(Err(Error::Cancelled)) => return,
        Ok(Err(error)) => error.to_string(),
        Err(panic) => {
            job.reset();
            let what = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown".to_string());
            format!("internal error in the worker ({what}); change a parameter to retry")
        }
    };
    let _ = updates.send(Update::Failed {
        generation,
        message,
    });
}

impl<T: Stamped> Update<T> {
    /// The generation of the request the update belongs to.
    pub fn generation(&self) -> u64 {
        match self {
            Update::Started { generation, .. }
            | Update::Progress { generation, .. }
            | Update::Failed { generation, .. }
            | Update::Done { generation, .. } => *generation,
            Update::Results(output) => output.generation(),
        }
    }
}

#[cfg(test)]
mod tests;
