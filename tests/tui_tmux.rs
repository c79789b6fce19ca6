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
