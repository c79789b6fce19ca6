//! The worker's rules on a toy job that counts in cancellable millisecond steps: each test
//! runs in milliseconds and needs no physics.

use std::sync::atomic::AtomicUsize;

use super::*;

/// What the toy job is asked.
#[derive(Debug, Clone, Copy, Default)]
struct Ask {
    /// Echoed back when done.
    value: u64,
    /// Millisecond steps, each after a cancel check.
    steps: usize,
    /// Wait for the gate to open first, without checking for cancellation.
    gated: bool,
    /// Panic instead of counting.
    panic: bool,
    /// Fail instead of counting.
    fail: bool,
}

/// What the toy job sends: once when it starts counting, once when done.
#[derive(Debug, Clone, PartialEq)]
struct Echo {
    generation: u64,
    value: u64,
    finished: bool,
}

impl Stamped for Echo {
    fn stamp(&mut self, generation: u64) {
        self.generation = generation;
    }

    fn generation(&self) -> u64 {
        self.generation
    }
}

/// What the test sees of the toy job while it runs.
#[derive(Default)]
struct Probe {
    /// Checks passed by the request with value 1.
    first_checks: AtomicUsize,
    /// Times the job was reset.
    resets: AtomicUsize,
    /// Closed until the test opens it.
    gate_open: AtomicBool,
}

struct Toy {
    probe: Arc<Probe>,
}

impl Job for Toy {
    type Request = Ask;
    type Output = Echo;

    fn run(&mut self, ask: &Ask, context: &Context<Echo>) -> Result<()> {
        if ask.panic {
            panic!("toy job panicked on purpose");
        }
        if ask.fail {
            return Err(Error::invalid("toy value", ask.value, "a value that works"));
        }
        while ask.gated && !self.probe.gate_open.load(Ordering::SeqCst) {
            std::thread::sleep(Duration::from_millis(1));
        }
        // Sent unstamped: the worker stamps it.
        let echo = |finished| Echo {
            generation: 0,
            value: ask.value,
            finished,
        };
        context.send(echo(false));
        for _ in 0..ask.steps {
            context.check()?;
            if ask.value == 1 {
                self.probe.first_checks.fetch_add(1, Ordering::SeqCst);
            }
            std::thread::sleep(Duration::from_millis(1));
        }
        context.send(echo(true));
        Ok(())
    }

    fn reset(&mut self) {
        self.probe.resets.fetch_add(1, Ordering::SeqCst);
    }
}

fn toy() -> (Worker<Toy>, Arc<Probe>) {
    let probe = Arc::new(Probe::default());
    let worker = Worker::start(Toy {
        probe: probe.clone(),
    });
    (worker, probe)
}

/// Updates until generation `generation` is done or failed (at most 5 s).
fn until_finished(worker: &Worker<Toy>, generation: u64) -> Vec<Update<Echo>> {
    let deadline = Instant::now() + Duration::from_secs(5);
    let mut updates = Vec::new();
    while let Ok(update) = worker.updates().recv_deadline(deadline) {
        let finished = matches!(update, Update::Done { .. } | Update::Failed { .. })
            && update.generation() == generation;
        updates.push(update);
        if finished {
            return updates;
        }
    }
    panic!("generation {generation} did not finish: {updates:?}");
}

fn done(updates: &[Update<Echo>]) -> Vec<u64> {
    updates
        .iter()
        .filter(|u| matches!(u, Update::Done { .. }))
        .map(Update::generation)
        .collect()
}

fn finished_values(updates: &[Update<Echo>]) -> Vec<u64> {
    updates
        .iter()
        .filter_map(|u| match u {
            Update::Results(echo) if echo.finished => Some(echo.value),
            _ => None,
        })
        .collect()
}

#[test]
fn newest_request_wins_a_burst() {
    let (mut worker, _) = toy();
    let long = Ask {
        value: 1,
        steps: 10_000,
        ..Ask::default()
    };
    worker.request(long);
    worker.request(Ask {
        value: 2,
        steps: 5,
        ..Ask::default()
    });
    let third = worker.request(Ask {
        value: 3,
        steps: 5,
        ..Ask::default()
    });
    let updates = until_finished(&worker, third);
    assert_eq!(done(&updates), [3], "only the newest request finished");
    assert_eq!(finished_values(&updates), [3]);
}

#[test]
fn queued_requests_are_drained_to_the_newest_and_stale_updates_are_told_apart() {
    let (mut worker, probe) = toy();
    let first = worker.request(Ask {
        value: 1,
        gated: true,
        ..Ask::default()
    });
    let deadline = Instant::now() + Duration::from_secs(5);
    while !matches!(
        worker.updates().recv_deadline(deadline),
        Ok(Update::Started { .. })
    ) {}
    for value in [2, 3, 4] {
        worker.request(Ask {
            value,
            steps: 2,
            ..Ask::default()
        });
    }
    probe.gate_open.store(true, Ordering::SeqCst);
    let updates = until_finished(&worker, 4);
    let started: Vec<u64> = updates
        .iter()
        .filter(|u| matches!(u, Update::Started { .. }))
        .map(Update::generation)
        .collect();
    assert_eq!(started, [4], "2 and 3 were skipped: {updates:?}");
    let stale: Vec<&Update<Echo>> = updates.iter().filter(|u| !worker.is_current(u)).collect();
    assert!(
        stale.iter().all(|u| u.generation() == first),
        "only the first request's updates are stale"
    );
    assert!(
        stale.iter().any(|u| matches!(u, Update::Results(_))),
        "the gated job's output came and is stale: {updates:?}"
    );
    for update in &updates {
        if let Update::Results(echo) = update {
            assert_eq!(echo.generation, echo.value, "outputs are stamped");
        }
    }
}

#[test]
fn a_running_job_sees_the_cancel_at_its_next_check() {
    let (mut worker, probe) = toy();
    let first = worker.request(Ask {
        value: 1,
        steps: 10_000,
        ..Ask::default()
    });
    let deadline = Instant::now() + Duration::from_secs(5);
    while probe.first_checks.load(Ordering::SeqCst) < 3 {
        assert!(Instant::now() < deadline, "the first job never ran");
        std::thread::sleep(Duration::from_millis(1));
    }
    let cancelled_at = Instant::now();
    let second = worker.request(Ask {
        value: 2,
        steps: 1,
        ..Ask::default()
    });
    let checks_at_cancel = probe.first_checks.load(Ordering::SeqCst);
    let updates = until_finished(&worker, second);
    let checks_after = probe.first_checks.load(Ordering::SeqCst);
    assert!(
        checks_after <= checks_at_cancel + 1,
        "{checks_after} checks passed, {checks_at_cancel} when cancelled"
    );
    assert!(cancelled_at.elapsed() < Duration::from_secs(1));
    assert_eq!(done(&updates), [second]);
    assert!(
        !updates
            .iter()
            .any(|u| u.generation() == first && matches!(u, Update::Failed { .. })),
        "a cancelled job is not a failure"
    );
}

#[test]
fn a_panicking_job_is_reported_and_the_next_request_is_served() {
    let (mut worker, probe) = toy();
    let panicking = worker.request(Ask {
        panic: true,
        ..Ask::default()
    });
    let updates = until_finished(&worker, panicking);
    assert!(
        updates
            .iter()
            .any(|u| matches!(u, Update::Failed { message, .. }
            if message.contains("internal error in the worker")
                && message.contains("toy job panicked on purpose"))),
        "{updates:?}"
    );
    assert_eq!(probe.resets.load(Ordering::SeqCst), 1, "the job was reset");
    let next = worker.request(Ask {
        value: 7,
        steps: 2,
        ..Ask::default()
    });
    let updates = until_finished(&worker, next);
    assert_eq!(done(&updates), [next]);
    assert_eq!(finished_values(&updates), [7]);
}

#[test]
fn an_error_is_reported_and_the_next_request_is_served() {
    let (mut worker, probe) = toy();
    let failing = worker.request(Ask {
        value: 9,
        fail: true,
        ..Ask::default()
    });
    let updates = until_finished(&worker, failing);
    assert!(
        updates
            .iter()
            .any(|u| matches!(u, Update::Failed { message, .. }
            if message.contains("toy value") && message.contains('9'))),
        "{updates:?}"
    );
    assert_eq!(
        probe.resets.load(Ordering::SeqCst),
        0,
        "an error keeps the state"
    );
    let next = worker.request(Ask {
        value: 5,
        steps: 1,
        ..Ask::default()
    });
    assert_eq!(done(&until_finished(&worker, next)), [next]);
}

#[test]
fn dropping_the_worker_cancels_its_job_and_joins() {
    let (mut worker, probe) = toy();
    worker.request(Ask {
        value: 1,
        steps: 10_000,
        ..Ask::default()
    });
    let deadline = Instant::now() + Duration::from_secs(5);
    while probe.first_checks.load(Ordering::SeqCst) == 0 {
        assert!(Instant::now() < deadline, "the job never ran");
        std::thread::sleep(Duration::from_millis(1));
    }
    let dropped_at = Instant::now();
    drop(worker);
    assert!(dropped_at.elapsed() < Duration::from_secs(1));
    assert!(probe.first_checks.load(Ordering::SeqCst) < 10_000);
}
