//! The explorer's latency report (issue 12): the job itself, on the paper-reference preset,
//! after a nudge of the roughness height — when each publish reaches the screen, what it
//! carries, and the wall time of every stage inside. A harness, not a timed test: it asserts
//! only that every stage arrived. Run it with
//! `cargo test --release --bin vibrocontact explorer_latency -- --ignored --nocapture`.

use std::cell::RefCell;
use std::time::{Duration, Instant};

use vibrocontact::monitor::Monitor;
use vibrocontact::scenario::Scenario;

use super::{Cache, compute};
use crate::tui::results::{Results, ViewSettings};

/// Nudges of the roughness height measured after the warm-up (each a new curve).
const NUDGES: usize = 4;

/// What one publish carried, in a few words.
fn carried(r: &Results) -> String {
    let spectra = match r.dynamics_resolution {
        Some(d) => format!("{} spectra {}", r.spectra.len(), d.label()),
        None => "no spectra".to_string(),
    };
    format!(
        "curve {}, {spectra}, map {}, signatures {}",
        r.curve_resolution.label(),
        if r.contact_map.is_some() { "yes" } else { "no" },
        r.signatures.as_ref().map_or(0, |s| s.levels.len()),
    )
}

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

/// CPU time of this process so far (every thread), from /proc/self/stat's utime + stime in
/// ticks of 10 ms (Linux's USER_HZ); zero where that file is missing. CPU time shows the work
/// whatever the machine's load, which the wall times do not.
fn cpu_time() -> Duration {
    let ticks = std::fs::read_to_string("/proc/self/stat")
        .ok()
        .and_then(|stat| {
            let fields: Vec<u64> = stat
                .rsplit(')')
                .next()?
                .split_whitespace()
                .skip(11)
                .take(2)
                .map(|f| f.parse().ok())
                .collect::<Option<_>>()?;
            Some(fields.iter().sum::<u64>())
        })
        .unwrap_or(0);
    Duration::from_millis(ticks * 10)
}

#[test]
#[ignore = "a latency report to run by hand in release mode"]
fn explorer_latency() {
    let base = Scenario::paper_reference();
    let view = ViewSettings::default();
    let mut cache = Cache::default();
    compute(
        &base,
        &view,
        1,
        &Monitor::none(),
        &mut cache,
        &|| false,
        &|_| {},
    )
    .expect("the preset computes");
    let mut full_ms = Vec::new();
    for k in 1..=NUDGES {
        let mut s = base.clone();
        let sign = if k % 2 == 0 { -1.0 } else { 1.0 };
        s.surface.max_height_m *= 1.0 + sign * 0.02 * k as f64;
        let monitor = Monitor::none().with_timings();
        let published = RefCell::new(Vec::new());
        let last = RefCell::new(None);
        let started = Instant::now();
        let cpu_started = cpu_time();
        compute(
            &s,
            &view,
            1 + k as u64,
            &monitor,
            &mut cache,
            &|| false,
            &|r| {
                let what = carried(&r);
                let cpu = cpu_time() - cpu_started;
                published.borrow_mut().push((started.elapsed(), cpu, what));
                *last.borrow_mut() = Some(r);
            },
        )
        .expect("the nudged scenario computes");
        let (total, total_cpu) = (started.elapsed(), cpu_time() - cpu_started);
        let last = last.into_inner().expect("results");
        let full_spectra = format!("{} spectra full", s.drive_levels_pct.len());
        let (full, full_cpu) = published
            .borrow()
            .iter()
            .find(|(_, _, what)| what.contains(&full_spectra))
            .map(|(t, cpu, _)| (*t, *cpu))
            .expect("the full-resolution spectra were published");
        full_ms.push(ms(full));
        println!(
            "nudge {k}: max height {:.3} mm; full curve and spectra at {:.0} ms ({:.0} ms CPU), \
             all done at {:.0} ms ({:.0} ms CPU)",
            s.surface.max_height_m * 1e3,
            ms(full),
            ms(full_cpu),
            ms(total),
            ms(total_cpu)
        );
        for (t, cpu, what) in published.borrow().iter() {
            println!(
                "  {:7.0} ms  ({:5.0} ms CPU) published: {what}",
                ms(*t),
                ms(*cpu)
            );
        }
        for (stage, t) in &last.timings {
            println!("  {:7.0} ms  pass stage {stage}", ms(*t));
        }
        for t in monitor.timings() {
            println!("  {:7.0} ms    pipeline stage {}", ms(t.elapsed), t.stage);
        }
        let curve = cache
            .pipeline
            .curve(&s, &Monitor::none())
            .expect("cached curve");
        for grid in &curve.run.levels {
            println!(
                "  {:7.0} ms    curve on {} x {}: {} solves, {} iterations",
                ms(grid.elapsed),
                grid.rows,
                grid.cols,
                grid.solves,
                grid.iterations
            );
        }
        assert!(last.curve_resolution.is_full());
        assert_eq!(last.spectra.len(), s.drive_levels_pct.len());
        assert!(last.contact_map.is_some() && last.signatures.is_some());
    }
    full_ms.sort_by(f64::total_cmp);
    println!(
        "change -> full curve and spectra: median {:.0} ms over {NUDGES} nudges (min {:.0}, max {:.0})",
        full_ms[full_ms.len() / 2],
        full_ms[0],
        full_ms[full_ms.len() - 1]
    );
}
