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

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use crossbeam_channel::{Receiver, Sender, unbounded};
use vibrocontact::Error;
use vibrocontact::monitor::Monitor;
use vibrocontact::scenario::Scenario;

use super::compute::{Cache, compute};
use super::fault::Fault;
use super::results::{Results, ViewSettings};

/// A request for the results of one scenario.
#[derive(Debug, Clone)]
pub struct Request {
    /// Increasing per submission.
    pub generation: u64,
    /// What to compute.
    pub scenario: Scenario,
    /// How to look at it.
    pub view: ViewSettings,
    /// When it was submitted (to measure how fast stale work gives way).
    pub submitted: Instant,
}

/// What the worker reports back.
#[derive(Debug, Clone)]
pub enum Update {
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
    /// New or refined results.
    Results(Box<Results>),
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

/// Handle to the worker thread.
pub struct Worker {
    requests: Option<Sender<Request>>,
    updates: Receiver<Update>,
    running: Arc<Mutex<Arc<AtomicBool>>>,
    generation: u64,
    thread: Option<JoinHandle<()>>,
}

impl Worker {
    /// Start the worker thread; `fault` may make it panic on its first request
    /// ([`Fault::WorkerPanic`]).
    pub fn spawn(fault: Fault) -> Self {
        let (request_tx, request_rx) = unbounded::<Request>();
        let (update_tx, update_rx) = unbounded::<Update>();
        let running = Arc::new(Mutex::new(Arc::new(AtomicBool::new(false))));
        let shared = running.clone();
        let thread = std::thread::Builder::new()
            .name("vibrocontact-worker".to_string())
            .spawn(move || serve(&request_rx, &update_tx, &shared, fault))
            .ok();
        Worker {
            requests: Some(request_tx),
            updates: update_rx,
            running,
            generation: 0,
            thread,
        }
    }

    /// Ask for `scenario`'s results, cancelling whatever runs now. Returns the generation.
    pub fn submit(&mut self, scenario: Scenario, view: ViewSettings) -> u64 {
        self.generation += 1;
        if let Ok(flag) = self.running.lock() {
            flag.store(true, Ordering::Relaxed);
        }
        if let Some(tx) = &self.requests {
            // A send fails only if the worker thread is gone; updates will say nothing more.
            let _ = tx.send(Request {
                generation: self.generation,
                scenario,
                view,
                submitted: Instant::now(),
            });
        }
        self.generation
    }

    /// The newest generation submitted.
    pub fn generation(&self) -> u64 {
        self.generation
    }

    /// Updates from the worker.
    pub fn updates(&self) -> &Receiver<Update> {
        &self.updates
    }
}

impl Drop for Worker {
    fn drop(&mut self) {
        if let Ok(flag) = self.running.lock() {
            flag.store(true, Ordering::Relaxed);
        }
        self.requests = None;
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
    }
}

/// The worker thread: take the newest request, compute it, repeat until the channel closes.
fn serve(
    requests: &Receiver<Request>,
    updates: &Sender<Update>,
    running: &Mutex<Arc<AtomicBool>>,
    fault: Fault,
) {
    let mut cache = Cache::default();
    let mut panic_next = fault == Fault::WorkerPanic;
    while let Ok(mut request) = requests.recv() {
        while let Ok(newer) = requests.try_recv() {
            request = newer;
        }
        let cancel = Arc::new(AtomicBool::new(false));
        if let Ok(mut slot) = running.lock() {
            *slot = cancel.clone();
        }
        if !requests.is_empty() {
            continue;
        }
        let inject_panic = std::mem::take(&mut panic_next);
        run_one(
            &request,
            cancel,
            requests,
            updates,
            &mut cache,
            inject_panic,
        );
    }
}

fn run_one(
    request: &Request,
    cancel: Arc<AtomicBool>,
    requests: &Receiver<Request>,
    updates: &Sender<Update>,
    cache: &mut Cache,
    inject_panic: bool,
) {
    let generation = request.generation;
    let started = Instant::now();
    let _ = updates.send(Update::Started {
        generation,
        waited: request.submitted.elapsed(),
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
    let send = |results: Results| {
        let _ = updates.send(Update::Results(Box::new(results)));
    };
    let outcome = catch_unwind(AssertUnwindSafe(|| {
        if inject_panic {
            panic!("injected fault ({}=worker-panic)", super::fault::VARIABLE);
        }
        compute(
            &request.scenario,
            &request.view,
            generation,
            &monitor,
            cache,
            &newer_waiting,
            &send,
        )
    }));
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
            *cache = Cache::default();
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
