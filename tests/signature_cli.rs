//! `sweep --signature` (docs/model.md#the-signature-at-depth): the wavelets CSV, the figures,
//! the table on standard error and the summary's signature section on a linear contact; the
//! geophone column of `sweep --record-out` and `experiment`, analysed by `analyze`; and the
//! receiver's inputs refused outside their ranges before anything runs.

mod common;

use common::cli::{fails_with, ok, stderr, stdout};

/// A straight-line curve file of 1e10 N/m in `dir` (resonance far above the sweep).
fn stiff_line(dir: &std::path::Path) -> String {
    let path = dir.join("line.csv");
    std::fs::write(&path, "displacement_m,force_n\n0,0\n0.001,1e7\n0.002,2e7\n").unwrap();
    path.display().to_string()
}

/// After `--curve FILE`: the full vibrator under a constant hold-down on a stiff linear spring,
/// at 10 and 90 % drive.
const LINEAR_FULL_VIBRATOR: [&str; 10] = [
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
];

#[test]
fn sweep_writes_the_signature_of_a_linear_contact() {
    let dir = tempfile::tempdir().unwrap();
    let curve = stiff_line(dir.path());
    let csv = dir.path().join("sig.csv");
    let figures = dir.path().join("fig11");
    let (transfer, summary) = (dir.path().join("t.csv"), dir.path().join("summary.json"));
    let mut args = vec!["sweep", "--curve", &curve];
    args.extend(LINEAR_FULL_VIBRATOR);
    args.extend([
        "--out",
        transfer.to_str().unwrap(),
        "--signature",
        csv.to_str().unwrap(),
        "--signature-figures",
        figures.to_str().unwrap(),
        "--summary",
        summary.to_str().unwrap(),
        "--timing",
    ]);
    let out = ok(&args);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&summary).unwrap()).unwrap();
    let signature = &summary["signature"];
    assert_eq!(signature["receiver_depth_m"], 850.0);
    assert!(signature["quality_factor"].is_null());
    let travel_ms = signature["travel_time_ms"].as_f64().unwrap();
    assert!((travel_ms - 1087.32).abs() < 0.01, "{travel_ms}");
    let levels = signature["levels"].as_array().unwrap();
    assert_eq!(levels.len(), 2);
    for level in levels {
        // A linear contact: the geophone at the travel time to a sample (0.5 ms), no shift.
        let peak_ms = level["geophone_peak_ms"].as_f64().unwrap();
        assert!((peak_ms - travel_ms).abs() < 0.5, "{level}");
        for shift in ["geophone_shift_ms", "weighted_sum_shift_ms"] {
            assert!(level[shift].as_f64().unwrap().abs() < 1e-3, "{level}");
        }
        for width in ["geophone_width_ms", "weighted_sum_width_ms"] {
            assert!(level[width].as_f64().unwrap() > 1.0, "{level}");
        }
    }
    assert_eq!(levels[1]["level_pct"], 90.0);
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

/// The geophone column: `sweep --record-out --record-geophone` and `experiment
/// --record-geophone` at 300 m (384 ms on the reference soil), and `analyze` of the sweep's
/// record reporting the geophone's peak at the travel time with no shift between the levels.
#[test]
fn records_carry_the_geophone_and_analyze_finds_its_arrival() {
    let dir = tempfile::tempdir().unwrap();
    let curve = stiff_line(dir.path());
    let record = dir.path().join("record.csv");
    let mut linear = vec!["--curve", curve.as_str()];
    linear.extend(LINEAR_FULL_VIBRATOR);
    linear.extend(["--receiver-depth-m", "300"]);
    let mut sweep = vec![
        "sweep",
        "--record-out",
        record.to_str().unwrap(),
        "--record-geophone",
    ];
    sweep.extend(linear);
    let transfer = dir.path().join("t.csv");
    sweep.extend(["--out", transfer.to_str().unwrap()]);
    ok(&sweep);
    let text = std::fs::read_to_string(&record).unwrap();
    assert!(
        text.lines().any(|l| l
            == "time_s,reaction_mass_accel_m_s2,base_plate_accel_m_s2,pilot,geophone_m_per_s,drive_level_pct"),
        "no geophone column"
    );
    assert!(text.contains("300.0 m below the plate"));
    let analysis = dir.path().join("analysis");
    let out = ok(&[
        "analyze",
        record.to_str().unwrap(),
        "--reaction-mass-kg",
        "4000",
        "--plate-mass-kg",
        "2200",
        "--out",
        analysis.to_str().unwrap(),
    ]);
    let table = stdout(&out);
    let rows: Vec<Vec<&str>> = table
        .lines()
        .skip_while(|l| !l.starts_with("signature"))
        .skip(2)
        .map(|l| l.split_whitespace().collect())
        .collect();
    assert_eq!(rows.len(), 2, "{table}");
    let travel_ms = 300.0 / 781.7359599705718 * 1e3;
    for row in &rows {
        let peak_ms: f64 = row[4].parse().unwrap();
        assert!((peak_ms - travel_ms).abs() < 0.5, "{table}");
        let shift_ms: f64 = row[5].parse().unwrap();
        assert!(shift_ms.abs() < 1e-2, "{table}");
    }
    for name in [
        "signature.csv",
        "signature-geophone.png",
        "signature-weighted-sum.svg",
    ] {
        assert!(analysis.join(name).is_file(), "{name}");
    }
    let summary = std::fs::read_to_string(analysis.join("summary.json")).unwrap();
    assert!(summary.contains("\"geophone_peak_ms\""), "{summary}");

    let takes = dir.path().join("takes");
    ok(&[
        "experiment",
        "--preset",
        "fig11-signature",
        "--levels",
        "50",
        "--record-geophone",
        "--receiver-depth-m",
        "300",
        "--repeats",
        "1",
        "--out",
        takes.to_str().unwrap(),
    ]);
    let take = std::fs::read_to_string(takes.join("take-001.csv")).unwrap();
    let header = take
        .lines()
        .find(|l| !l.starts_with('#'))
        .unwrap_or_default();
    assert!(header.ends_with(",pilot,geophone_m_per_s"), "{header}");
    fails_with(&["sweep", "--record-geophone"], &["--record-out"]);
    fails_with(
        &["experiment", "--receiver-depth-m", "300", "--out", "x"],
        &["--record-geophone"],
    );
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
