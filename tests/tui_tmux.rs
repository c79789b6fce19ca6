//! End to end: the real binary in a real terminal (tmux, 100 × 30), driven by keys the way a
//! user drives it. Skipped with a message when tmux is not installed.

use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

fn tmux(args: &[&str]) -> String {
    let out = Command::new("tmux").args(args).output().expect("tmux runs");
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn screen(session: &str) -> String {
    tmux(&["capture-pane", "-p", "-t", session])
}

/// Poll the screen until `accept` holds, or panic with the last screen after `limit`.
/// Kills its tmux session when dropped, so that a failed assertion leaves no explorer running.
struct SessionGuard(String);

impl Drop for SessionGuard {
    fn drop(&mut self) {
        let _ = Command::new("tmux")
            .args(["kill-session", "-t", &self.0])
            .stderr(std::process::Stdio::null())
            .status();
    }
}

fn wait_for(session: &str, limit: Duration, what: &str, accept: impl Fn(&str) -> bool) -> String {
    let deadline = Instant::now() + limit;
    loop {
        let text = screen(session);
        if accept(&text) {
            return text;
        }
        if Instant::now() > deadline {
            let _ = Command::new("tmux")
                .args(["kill-session", "-t", session])
                .status();
            panic!("timed out waiting for {what}; screen was:\n{text}");
        }
        std::thread::sleep(Duration::from_millis(100));
    }
}

fn keys(session: &str, keys: &[&str]) {
    let mut args = vec!["send-keys", "-t", session];
    args.extend_from_slice(keys);
    tmux(&args);
}

/// The value shown on the "max height" row of the parameter pane.
fn max_height_row(text: &str) -> String {
    text.lines()
        .find(|l| l.contains("max height"))
        .map(|l| l.split('│').nth(1).unwrap_or("").trim().to_string())
        .unwrap_or_default()
}

/// The x-axis tick labels of the force-displacement chart (the line under its plot).
fn curve_axis_labels(text: &str) -> String {
    let lines: Vec<&str> = text.lines().collect();
    let k = lines
        .iter()
        .position(|l| l.contains("d (mm)"))
        .expect("the curve's axis title");
    lines
        .get(k + 2)
        .map(|l| l.chars().skip(30).collect())
        .unwrap_or_default()
}

/// The shell has printed the explorer's exit and both terminal modes `stty` was asked for
/// (the screen can be captured between the two).
fn exited_and_stty_reported(text: &str) -> bool {
    let line = |a: &str, b: &str| text.lines().any(|l| l.trim() == a || l.trim() == b);
    text.contains("EXITED") && line("icanon", "-icanon") && line("echo", "-echo")
}

#[test]
fn a_user_session_in_tmux() {
    if !has_tmux() {
        return;
    }
    let session = format!("vibrocontact-e2e-{}", std::process::id());
    let _guard = SessionGuard(session.clone());
    let binary = env!("CARGO_BIN_EXE_vibrocontact");
    let script = format!(
        "{binary} tui; echo EXITED $?; stty -a | tr ' ;' '\\n\\n' | grep -x -e icanon -e -icanon -e echo -e -echo; sleep 60"
    );
    let started = Command::new("tmux")
        .args([
            "new-session",
            "-d",
            "-s",
            &session,
            "-x",
            "100",
            "-y",
            "30",
            &script,
        ])
        .status()
        .expect("tmux starts");
    assert!(started.success());

    let first = wait_for(
        &session,
        Duration::from_secs(90),
        "the first full result",
        |t| t.contains("curve full 5 mm") && t.contains("ready"),
    );
    assert!(first.contains("Parameters: paper-reference"), "{first}");
    assert_eq!(
        max_height_row(&first)
            .split_whitespace()
            .collect::<Vec<_>>(),
        ["max", "height", "1", "mm"]
    );
    let axis_before = curve_axis_labels(&first);

    // Shift+Right nudges the selected parameter (max height) by ten steps: 1 -> 2 mm.
    keys(&session, &["S-Right"]);
    let changed = wait_for(
        &session,
        Duration::from_secs(90),
        "the refined result after the nudge",
        |t| {
            max_height_row(t).contains("2 mm")
                && t.contains("ready")
                && curve_axis_labels(t) != axis_before
        },
    );
    assert!(
        max_height_row(&changed).starts_with('*'),
        "changed values are marked: {changed}"
    );

    keys(&session, &["?"]);
    // Wait for the whole overlay: a capture can fall between the title and the body.
    wait_for(
        &session,
        Duration::from_secs(10),
        "the help overlay with the selected parameter's explanation",
        |t| t.contains("Help (? every key, any other key closes)") && t.contains("Raise it"),
    );
    keys(&session, &["Escape"]);
    wait_for(
        &session,
        Duration::from_secs(10),
        "the help to close",
        |t| !t.contains("Help (? every key, any other key closes)"),
    );

    keys(&session, &["q"]);
    let (after, alternate) = finished(&session);
    assert!(after.contains("EXITED 0"), "{after}");
    assert_restored("after q", &after, alternate);
}

/// Resident memory of a process in MiB (Linux /proc), if readable.
fn rss_mib(pid: u32) -> Option<f64> {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).ok()?;
    let kb: f64 = status
        .lines()
        .find(|l| l.starts_with("VmRSS:"))?
        .split_whitespace()
        .nth(1)?
        .parse()
        .ok()?;
    Some(kb / 1024.0)
}

/// A scripted session of many parameter changes: memory stays bounded and the UI keeps its
/// frame rate. `VIBROCONTACT_SESSION_S` sets the length (20 s here; the 10-minute run is in
/// docs/robustness.md).
#[test]
fn a_long_session_keeps_memory_and_frame_rate_bounded() {
    if !has_tmux() {
        return;
    }
    let seconds: u64 = std::env::var("VIBROCONTACT_SESSION_S")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(20);
    let session = format!("vibrocontact-long-{}", std::process::id());
    let _guard = SessionGuard(session.clone());
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("timing.log");
    let pid_file = dir.path().join("pid");
    let binary = env!("CARGO_BIN_EXE_vibrocontact");
    let script = format!(
        "echo $$ > {pid}; exec {binary} tui --timing 2> {log}",
        pid = pid_file.display(),
        log = log.display()
    );
    assert!(
        Command::new("tmux")
            .args([
                "new-session",
                "-d",
                "-s",
                &session,
                "-x",
                "120",
                "-y",
                "36",
                &script
            ])
            .status()
            .expect("tmux starts")
            .success()
    );
    wait_for(&session, Duration::from_secs(90), "the first result", |t| {
        t.contains("curve full 5 mm")
    });
    let pid: u32 = std::fs::read_to_string(&pid_file)
        .unwrap()
        .trim()
        .parse()
        .unwrap();
    // Rows 1..13 of the parameter pane (surface to loads; never the grid spacing, which is row 3)
    // nudged at random, levels and views switched, results pinned and cleared.
    let moves: [&[&str]; 12] = [
        &["Right"],
        &["Left"],
        &["S-Right"],
        &["S-Left"],
        &["M-Right"],
        &["Down"],
        &["Up"],
        &["Tab"],
        &["]"],
        &["["],
        &["t"],
        &["c"],
    ];
    let mut state: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    let (started, mut samples, mut changes, mut row) = (Instant::now(), Vec::new(), 0usize, 1usize);
    while started.elapsed() < Duration::from_secs(seconds) {
        let k = (next() % moves.len() as u64) as usize;
        let keys_now: &[&str] = match moves[k] {
            ["Down"] if row < 13 => {
                row += 1;
                if row == 3 {
                    row += 1;
                    keys(&session, &["Down"]);
                }
                &["Down"]
            }
            ["Up"] if row > 1 => {
                row -= 1;
                if row == 3 {
                    row -= 1;
                    keys(&session, &["Up"]);
                }
                &["Up"]
            }
            ["Down"] | ["Up"] => &["Right"],
            other => other,
        };
        keys(&session, keys_now);
        changes += 1;
        // Every 25 changes all parameters go back to the preset and the pins are cleared, so
        // that the walk measures what the session keeps, not a drift to a 5 m plate.
        if changes % 25 == 0 {
            keys(&session, &["R", "C"]);
            if let Some(m) = rss_mib(pid) {
                samples.push(m);
            }
        }
        std::thread::sleep(Duration::from_millis(40));
    }
    keys(&session, &["q"]);
    std::thread::sleep(Duration::from_millis(800));
    let report = std::fs::read_to_string(&log).unwrap_or_default();
    eprintln!("{changes} changes in {seconds} s; RSS samples (MiB): {samples:.0?}\n{report}");
    assert!(samples.len() >= 4, "too few memory samples: {samples:?}");
    // Growth, not transients: a bigger plate or a finer setting briefly needs more memory.
    let median = |v: &[f64]| {
        let mut v = v.to_vec();
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let third = samples.len() / 3;
    let (early, late) = (
        median(&samples[..third]),
        median(&samples[samples.len() - third..]),
    );
    assert!(
        late <= early * 1.5 + 30.0,
        "memory grew from {early:.0} to {late:.0} MiB"
    );
    let peak = samples.iter().copied().fold(0.0, f64::max);
    assert!(peak < 500.0, "resident memory {peak:.0} MiB");
    let interval = report
        .lines()
        .find(|l| l.contains("frame interval while busy"))
        .expect("the timing report");
    let median: f64 = interval
        .split("median ")
        .nth(1)
        .and_then(|s| s.split(" ms").next())
        .and_then(|s| s.parse().ok())
        .expect("a median");
    assert!(median <= 50.0, "frames slowed down: {interval}");
}

/// An explorer running in its own tmux session, killed when dropped.
struct Explorer {
    session: String,
    pid: u32,
    _guard: SessionGuard,
    _dir: tempfile::TempDir,
}

/// A session running the explorer under a shell that reports, once it exits, its exit code and
/// the terminal modes; `env` is prefixed to the explorer's command line. Returns it once its
/// first frame is on the screen; None (the test is skipped) without tmux.
fn explorer_session(name: &str, (width, height): (u16, u16), env: &str) -> Option<Explorer> {
    if !has_tmux() {
        return None;
    }
    let dir = tempfile::tempdir().unwrap();
    let session = format!("vibrocontact-{name}-{}", std::process::id());
    let pid_file = dir.path().join(format!("{name}.pid"));
    let binary = env!("CARGO_BIN_EXE_vibrocontact");
    let script = format!(
        "sh -c 'echo $$ > {pid}; {env} exec {binary} tui'; echo EXITED $?; \
         stty -a | tr ' ;' '\\n\\n' | grep -x -e icanon -e -icanon -e echo -e -echo; sleep 60",
        pid = pid_file.display()
    );
    let (w, h) = (width.to_string(), height.to_string());
    let started = Command::new("tmux")
        .args([
            "new-session",
            "-d",
            "-s",
            &session,
            "-x",
            &w,
            "-y",
            &h,
            &script,
        ])
        .status()
        .expect("tmux starts");
    assert!(started.success());
    let guard = SessionGuard(session.clone());
    wait_for(&session, Duration::from_secs(30), "the first frame", |t| {
        t.contains("Parameters:") || t.contains("EXITED")
    });
    let pid = std::fs::read_to_string(&pid_file)
        .ok()
        .and_then(|p| p.trim().parse().ok())
        .expect("the explorer's pid");
    Some(Explorer {
        session,
        pid,
        _guard: guard,
        _dir: dir,
    })
}

/// Wait for the explorer to exit; return the screen and whether the alternate screen was still
/// on (the session goes with its [`Explorer`]).
fn finished(session: &str) -> (String, bool) {
    let after = wait_for(
        session,
        Duration::from_secs(20),
        "the explorer to exit and stty to report",
        exited_and_stty_reported,
    );
    let alternate = tmux(&["display-message", "-p", "-t", session, "#{alternate_on}"]);
    (after, alternate.trim() == "1")
}

/// The terminal is back as the shell left it: main screen, line editing and echo on.
fn assert_restored(what: &str, after: &str, alternate: bool) {
    assert!(
        !alternate,
        "{what}: the alternate screen was left on:\n{after}"
    );
    let modes: Vec<&str> = after.lines().map(str::trim).collect();
    assert!(
        modes.contains(&"icanon") && modes.contains(&"echo"),
        "{what}: the terminal is not back in cooked mode:\n{after}"
    );
}

fn has_tmux() -> bool {
    let found = Command::new("tmux").arg("-V").output().is_ok();
    if !found {
        eprintln!("skipping a tmux test: tmux is not installed");
    }
    found
}

#[test]
fn sigterm_sighup_and_sigint_restore_the_terminal() {
    for signal in ["TERM", "HUP", "INT"] {
        let Some(explorer) = explorer_session(&signal.to_lowercase(), (100, 30), "") else {
            return;
        };
        let (session, pid) = (explorer.session.clone(), explorer.pid);
        let sent = Command::new("kill")
            .args(["-s", signal, &pid.to_string()])
            .status()
            .expect("kill runs");
        assert!(sent.success());
        let (after, alternate) = finished(&session);
        assert!(after.contains("EXITED 0"), "SIG{signal}:\n{after}");
        assert_restored(&format!("SIG{signal}"), &after, alternate);
    }
}

#[test]
fn a_resize_storm_down_to_one_cell_never_kills_the_explorer() {
    let Some(explorer) = explorer_session("resize", (100, 30), "") else {
        return;
    };
    let (session, pid) = (explorer.session.clone(), explorer.pid);
    let sizes = [
        (1, 1),
        (2, 1),
        (1, 2),
        (7, 3),
        (30, 10),
        (80, 24),
        (200, 60),
        (3, 40),
        (160, 2),
        (100, 30),
    ];
    let alive = || Path::new(&format!("/proc/{pid}")).exists();
    // Resize while the worker computes the first result, then again while it refines.
    for round in 0..6 {
        for (w, h) in sizes {
            tmux(&[
                "resize-window",
                "-t",
                &session,
                "-x",
                &w.to_string(),
                "-y",
                &h.to_string(),
            ]);
            std::thread::sleep(Duration::from_millis(15));
        }
        assert!(alive(), "the explorer died in round {round}");
    }
    wait_for(
        &session,
        Duration::from_secs(90),
        "a result after the storm",
        |t| t.contains("curve full 5 mm") && t.contains("ready"),
    );
    keys(&session, &["q"]);
    let (after, alternate) = finished(&session);
    assert!(after.contains("EXITED 0"), "{after}");
    assert_restored("after the resize storm", &after, alternate);
}

#[test]
fn a_ui_panic_restores_the_terminal_and_prints_a_short_report() {
    let env = "VIBROCONTACT_FAULT=ui-panic RUST_BACKTRACE=0";
    let Some(explorer) = explorer_session("ui-panic", (100, 30), env) else {
        return;
    };
    let session = explorer.session.clone();
    let (after, alternate) = finished(&session);
    assert!(after.contains("EXITED 101"), "{after}");
    assert_restored("after a UI panic", &after, alternate);
    assert!(
        after.contains("injected fault (VIBROCONTACT_FAULT=ui-panic)")
            && after.contains("vibrocontact stopped on an internal error"),
        "{after}"
    );
    let report = after
        .lines()
        .take_while(|l| !l.starts_with("EXITED"))
        .filter(|l| !l.trim().is_empty())
        .count();
    assert!(report <= 8, "a report of {report} lines:\n{after}");
}

#[test]
fn a_worker_panic_leaves_the_explorer_running_with_the_error_shown() {
    let env = "VIBROCONTACT_FAULT=worker-panic";
    let Some(explorer) = explorer_session("worker-panic", (180, 36), env) else {
        return;
    };
    let session = explorer.session.clone();
    let failed = wait_for(
        &session,
        Duration::from_secs(30),
        "the worker's error in the status line",
        |t| t.contains("error: internal error in the worker"),
    );
    assert!(failed.contains("Parameters:"), "the UI is gone:\n{failed}");
    // The panic was the worker's: the screen was neither restored nor written over.
    let alternate = tmux(&["display-message", "-p", "-t", &session, "#{alternate_on}"]);
    assert_eq!(alternate.trim(), "1", "the explorer lost its screen");
    assert!(
        !failed.contains("panicked") && !failed.contains("stopped"),
        "{failed}"
    );
    // A change retries, and the worker computes it.
    keys(&session, &["S-Right"]);
    wait_for(
        &session,
        Duration::from_secs(90),
        "the result after the retry",
        |t| t.contains("curve full 5 mm") && t.contains("ready") && !t.contains("internal error"),
    );
    keys(&session, &["q"]);
    let (after, alternate) = finished(&session);
    assert!(after.contains("EXITED 0"), "{after}");
    assert_restored("after a worker panic", &after, alternate);
}
