//! Running the `vibrocontact` binary from the command-line tests.

use std::process::{Command, Output};

/// Run the binary with `args`.
pub fn vibrocontact(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_vibrocontact"))
        .args(args)
        .output()
        .expect("the binary runs")
}

pub fn stdout(out: &Output) -> String {
    String::from_utf8_lossy(&out.stdout).into_owned()
}

pub fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// Run the binary and require success.
pub fn ok(args: &[&str]) -> Output {
    let out = vibrocontact(args);
    assert!(out.status.success(), "{args:?} failed: {}", stderr(&out));
    out
}

/// Run the binary and require a failure whose message holds every needle, without a panic.
pub fn fails_with(args: &[&str], needles: &[&str]) {
    let out = vibrocontact(args);
    assert!(!out.status.success(), "{args:?} should fail");
    let err = stderr(&out);
    for needle in needles {
        assert!(err.contains(needle), "{args:?}: '{needle}' not in: {err}");
    }
    assert!(!err.contains("panicked"), "{err}");
}
