//! `sweep --signature` (docs/model.md#the-signature-at-depth): the wavelets CSV, the figures and
//! the table on standard error on a linear contact, and the receiver's inputs refused outside
//! their ranges before anything runs.

mod common;

use common::cli::{fails_with, ok, stderr};

/// A straight-line curve file of 1e10 N/m in `dir` (resonance far above the sweep).
fn stiff_line(dir: &std::path::Path) -> String {
    let path = dir.join("line.csv");
    std::fs::write(&path, "displacement_m,force_n\n0,0\n0.001,1e7\n0.002,2e7\n").unwrap();
    path.display().to_string()
}

#[test]
fn sweep_writes_the_signature_of_a_linear_contact() {
    let dir = tempfile::tempdir().unwrap();
    let curve = stiff_line(dir.path());
    let csv = dir.path().join("sig.csv");
    let figures = dir.path().join("fig11");
    let out = ok(&[
        "sweep",
        "--curve",
        &curve,
        "--model",
        "spring",
        "--damping-ns-per-m",
        "2e5",
        "--vibrator",
        "full",
        "--hold-down",
        "constant-force",
        "--levels",
        "10,90",
        "--out",
        dir.path().join("t.csv").to_str().unwrap(),
        "--signature",
        csv.to_str().unwrap(),
        "--signature-figures",
        figures.to_str().unwrap(),
        "--timing",
    ]);
    let err = stderr(&out);
    assert!(err.contains("travel time 1087.32 ms"), "{err}");
    assert!(err.contains("shift +0.000 ms"), "{err}");
    assert!(err.contains("signature      2 level(s)"), "{err}");
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some(
            "level_pct,weighted_sum_lag_ms,weighted_sum_n,weighted_sum_envelope_n,geophone_lag_ms,geophone_m_per_s,geophone_envelope_m_per_s"
        )
    );
    // ±0.15 s at 2 kHz: 601 lags per level.
    assert_eq!(lines.count(), 2 * 601);
    for stem in ["signature-weighted-sum", "signature-geophone"] {
        for ext in ["png", "svg", "csv"] {
            assert!(
                figures.join(format!("{stem}.{ext}")).is_file(),
                "{stem}.{ext}"
            );
        }
    }
}

#[test]
fn receiver_inputs_outside_their_ranges_are_refused() {
    fails_with(
        &["sweep", "--signature", "s.csv", "--receiver-depth-m", "5"],
        &["--receiver-depth-m", "5 is outside 10 to 10000 m"],
    );
    fails_with(
        &["sweep", "--signature", "s.csv", "--quality-factor", "2"],
        &["--quality-factor", "2 is outside 5 to 1000"],
    );
    fails_with(
        &["sweep", "--signature", "s.csv", "--quality-factor", "nan"],
        &["--quality-factor"],
    );
    fails_with(&["sweep", "--receiver-depth-m", "850"], &["--signature"]);
}
