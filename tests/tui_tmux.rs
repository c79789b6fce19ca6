//! End to end: the real binary in a real terminal (tmux, 100 × 30), driven by keys the way a
//! user drives it. Skipped with a message when tmux is not installed.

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

#[test]
fn a_user_session_in_tmux() {
    if Command::new("tmux").arg("-V").output().is_err() {
        eprintln!("skipping the tmux end-to-end test: tmux is not installed");
        return;
    }
    let session = format!("vibrocontact-e2e-{}", std::process::id());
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
    let help = wait_for(&session, Duration::from_secs(10), "the help overlay", |t| {
        t.contains("Help (any key closes)")
    });
    assert!(
        help.contains("raise it") || help.contains("Raise it"),
        "{help}"
    );
    keys(&session, &["Escape"]);
    wait_for(
        &session,
        Duration::from_secs(10),
        "the help to close",
        |t| !t.contains("Help (any key closes)"),
    );

    keys(&session, &["q"]);
    let after = wait_for(
        &session,
        Duration::from_secs(10),
        "the explorer to exit",
        |t| t.contains("EXITED"),
    );
    let alternate = tmux(&["display-message", "-p", "-t", &session, "#{alternate_on}"]);
    let _ = Command::new("tmux")
        .args(["kill-session", "-t", &session])
        .status();
    assert!(after.contains("EXITED 0"), "{after}");
    assert_eq!(alternate.trim(), "0", "the alternate screen was left");
    let modes: Vec<&str> = after.lines().map(str::trim).collect();
    assert!(
        modes.contains(&"icanon") && modes.contains(&"echo"),
        "the terminal is back in cooked mode: {after}"
    );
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
    if Command::new("tmux").arg("-V").output().is_err() {
        eprintln!("skipping the long-session test: tmux is not installed");
        return;
    }
    let seconds: u64 = std::env::var("VIBROCONTACT_SESSION_S")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(20);
    let session = format!("vibrocontact-long-{}", std::process::id());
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
        if changes % 25 == 0 {
            keys(&session, &["C"]);
            if let Some(m) = rss_mib(pid) {
                samples.push(m);
            }
        }
        std::thread::sleep(Duration::from_millis(40));
    }
    keys(&session, &["q"]);
    std::thread::sleep(Duration::from_millis(800));
    let _ = Command::new("tmux")
        .args(["kill-session", "-t", &session])
        .status();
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
