//! The worker's latest-wins behaviour on real (coarse) scenarios, through the physics job.

use super::*;

/// A cheap scenario: the preview and full grids are both coarse.
fn coarse_scenario(max_height_mm: f64) -> Scenario {
    let mut s = Scenario::paper_reference();
    s.surface.grid_spacing_m = 0.02;
    s.surface.max_height_m = max_height_mm * 1e-3;
    s
}

/// Collect updates until the newest generation is done (or failed), at most `limit`.
pub(super) fn until_done(worker: &Worker, limit: Duration) -> Vec<Update> {
    let deadline = Instant::now() + limit;
    let mut updates = Vec::new();
    while let Ok(update) = worker.updates().recv_deadline(deadline) {
        let finished = matches!(update, Update::Done { generation, .. } | Update::Failed { generation, .. } if generation == worker.generation());
        updates.push(update);
        if finished {
            break;
        }
    }
    updates
}

#[test]
fn a_burst_of_changes_gives_one_final_result_for_the_last() {
    let mut worker = Worker::spawn(Fault::None);
    for k in 0..20 {
        worker.submit(
            coarse_scenario(1.0 + 0.05 * k as f64),
            ViewSettings::default(),
        );
    }
    assert_eq!(worker.generation(), 20);
    let updates = until_done(&worker, Duration::from_secs(60));
    let done: Vec<u64> = updates
        .iter()
        .filter_map(|u| match u {
            Update::Done { generation, .. } => Some(*generation),
            _ => None,
        })
        .collect();
    assert_eq!(done, vec![20], "exactly one request finished, the last");
    let last = updates
        .iter()
        .rev()
        .find_map(|u| match u {
            Update::Results(r) => Some(r),
            _ => None,
        })
        .expect("results");
    assert_eq!(last.generation, 20);
    assert!(last.curve_resolution.is_full());
    // The app shows only generation 20's results.
    let mut app = App::new(coarse_scenario(1.95), None);
    for u in updates {
        if let Update::Results(r) = u {
            app.accept_results(*r, 20);
        }
    }
    assert_eq!(app.results.map(|r| r.generation), Some(20));
}

#[test]
fn a_new_request_cancels_a_full_resolution_solve_quickly() {
    let mut worker = Worker::spawn(Fault::None);
    let mut heavy = Scenario::paper_reference();
    heavy.surface.grid_spacing_m = 0.0022;
    let first = worker.submit(heavy, ViewSettings::default());
    // Wait until the full-resolution curve is being solved.
    let deadline = Instant::now() + Duration::from_secs(60);
    loop {
        match worker.updates().recv_deadline(deadline) {
            Ok(Update::Progress {
                generation, stage, ..
            }) if generation == first && stage.contains("455x818") => break,
            Ok(_) => {}
            Err(e) => panic!("no full-resolution progress: {e}"),
        }
    }
    let cancelled_at = Instant::now();
    let second = worker.submit(coarse_scenario(1.0), ViewSettings::default());
    let updates = until_done(&worker, Duration::from_secs(60));
    let elapsed = cancelled_at.elapsed();
    assert!(
        updates
            .iter()
            .any(|u| matches!(u, Update::Done { generation, .. } if *generation == second))
    );
    assert!(
        !updates
            .iter()
            .any(|u| matches!(u, Update::Done { generation, .. } if *generation == first))
    );
    // The uncancelled 2.2 mm curve takes about 10 s; the cheap request finishes in well under 2.
    assert!(elapsed < Duration::from_secs(3), "took {elapsed:?}");
}

#[test]
fn worker_errors_are_reported_and_the_next_request_works() {
    let mut worker = Worker::spawn(Fault::None);
    let mut bad = coarse_scenario(1.0);
    bad.surface.kind = vibrocontact::scenario::SurfaceKind::Imported;
    bad.surface.imported_path = Some("no-such-surface.npy".into());
    worker.submit(bad, ViewSettings::default());
    let updates = until_done(&worker, Duration::from_secs(30));
    assert!(updates.iter().any(
        |u| matches!(u, Update::Failed { message, .. } if message.contains("no-such-surface.npy"))
    ));
    worker.submit(coarse_scenario(1.0), ViewSettings::default());
    let updates = until_done(&worker, Duration::from_secs(30));
    assert!(updates.iter().any(|u| matches!(u, Update::Done { .. })));
}

#[test]
fn a_worker_panic_is_reported_and_the_next_request_works() {
    let mut worker = Worker::spawn(Fault::WorkerPanic);
    worker.submit(coarse_scenario(1.0), ViewSettings::default());
    let updates = until_done(&worker, Duration::from_secs(30));
    assert!(
        updates.iter().any(|u| matches!(u, Update::Failed { message, .. }
            if message.contains("internal error in the worker") && message.contains("injected fault"))),
        "{updates:?}"
    );
    worker.submit(coarse_scenario(1.0), ViewSettings::default());
    let updates = until_done(&worker, Duration::from_secs(30));
    assert!(updates.iter().any(|u| matches!(u, Update::Done { .. })));
}
