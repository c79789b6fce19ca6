//! The `--timing` report's latencies: each request's full-resolution spectra are timed once,
//! and its stage times are kept once it is done.

use super::*;
use crate::tui::{TimingLog, on_update};

#[test]
fn full_spectra_are_timed_once_per_request_and_its_stages_when_done() {
    let mut app = App::new(Scenario::paper_reference(), None);
    let mut log = TimingLog::default();
    let submitted = Instant::now();
    let mut with_stages = synthetic_results(1);
    with_stages.timings = vec![
        ("curve (full 5 mm)".to_string(), Duration::from_millis(800)),
        (
            "dynamics (full 5 mm)".to_string(),
            Duration::from_millis(300),
        ),
    ];
    // The spectra, then the contact map and the signatures of the same pass.
    for _ in 0..3 {
        let update = Update::Results(Box::new(with_stages.clone()));
        assert!(on_update(update, &mut app, 1, submitted, &mut log));
    }
    assert_eq!(log.full_result.len(), 1, "one request, one latency");
    assert!(
        log.stages.is_empty(),
        "stages are kept when the request is done"
    );
    let done = Update::Done {
        generation: 1,
        elapsed: Duration::from_millis(1200),
    };
    assert!(on_update(done, &mut app, 1, submitted, &mut log));
    let stages: Vec<(&str, usize)> = log
        .stages
        .iter()
        .map(|(stage, times)| (stage.as_str(), times.len()))
        .collect();
    assert_eq!(
        stages,
        [("curve (full 5 mm)", 1), ("dynamics (full 5 mm)", 1)]
    );
}
