//! `vibrocontact sweep --record-out` and `vibrocontact analyze`, run as a user runs them: the
//! transfer `analyze` recovers from the synthetic record matches the one `sweep` writes, the
//! files and figures appear, nothing is overwritten unless forced, bad input is named.

use std::path::{Path, PathBuf};

mod common;
use common::cli::{fails_with, ok};

struct Scratch {
    dir: tempfile::TempDir,
}

impl Scratch {
    fn new() -> Self {
        Scratch {
            dir: tempfile::tempdir().unwrap(),
        }
    }

    fn path(&self, name: &str) -> PathBuf {
        self.dir.path().join(name)
    }

    fn arg(&self, name: &str) -> String {
        self.path(name).to_string_lossy().into_owned()
    }
}

/// Header and numeric rows of a CSV.
fn rows(path: &Path) -> (String, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let header = text.lines().next().unwrap_or_default().to_string();
    let data = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    (header, data)
}

const MASSES: [&str; 4] = ["--reaction-mass-kg", "4000", "--plate-mass-kg", "2200"];

#[test]
fn analyze_recovers_the_transfer_sweep_wrote_into_its_record() {
    let s = Scratch::new();
    ok(&["curve", "--grid-mm", "20", "--out", &s.arg("curve.csv")]);
    let sweep = [
        "sweep",
        "--curve",
        &s.arg("curve.csv"),
        "--levels",
        "10,90",
        "--out",
        &s.arg("model.csv"),
        "--record-out",
        &s.arg("record.csv"),
    ];
    ok(&sweep);
    let record = std::fs::read_to_string(s.path("record.csv")).unwrap();
    assert!(record.starts_with("# vibrocontact field record"));
    assert!(
        record.contains("SYNTHETIC") && record.contains("# made by: vibrocontact sweep --curve")
    );
    assert!(record.contains(
        "\ntime_s,reaction_mass_accel_m_s2,base_plate_accel_m_s2,pilot,drive_level_pct\n"
    ));
    // An existing record is refused before anything runs or is written.
    std::fs::remove_file(s.path("model.csv")).unwrap();
    fails_with(&sweep, &["record.csv", "already exists", "--force"]);
    assert!(!s.path("model.csv").exists());
    let mut forced = sweep.to_vec();
    forced.push("--force");
    ok(&forced);

    let record_path = s.arg("record.csv");
    let mut analyze = vec!["analyze", &record_path as &str];
    let out_dir = s.arg("out");
    analyze.extend(MASSES);
    analyze.extend(["--out", &out_dir]);
    let out = ok(&analyze);
    let table = String::from_utf8_lossy(&out.stdout);
    assert!(
        table.contains("2 sweep(s), split by drive_level_pct, pilot column 'pilot'"),
        "{table}"
    );
    assert!(
        table.contains("resonance_hz") && table.lines().count() == 4,
        "{table}"
    );

    let (header, model) = rows(&s.path("model.csv"));
    let (analysed_header, analysed) = rows(&s.path("out/transfer.csv"));
    assert_eq!(analysed_header, header);
    assert_eq!(analysed.len(), model.len());
    for (a, m) in analysed.iter().zip(&model) {
        assert_eq!(a[0], m[0]);
        assert!((a[1] - m[1]).abs() < 1e-9);
        assert!((a[2] / m[2] - 1.0).abs() < 0.01, "{a:?} against {m:?}");
    }
    for stem in [
        "transfer-amplitude",
        "transfer-phase",
        "resonance-vs-drive-level",
        "ground-force",
        "pilot-correlation",
    ] {
        for ext in ["png", "svg", "csv"] {
            let file = s.path(&format!("out/{stem}.{ext}"));
            assert!(
                std::fs::metadata(&file).unwrap().len() > 0,
                "{}",
                file.display()
            );
        }
    }
    let (series_header, series) = rows(&s.path("out/timeseries.csv"));
    assert_eq!(
        series_header,
        "level_pct,time_s,weighted_sum_force_n,drive_force_n,displacement_m"
    );
    assert_eq!(series.len(), 2 * 26001);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(s.path("out/summary.json")).unwrap())
            .unwrap();
    let sweeps = summary["sweeps"].as_array().unwrap();
    assert_eq!(sweeps[1]["level_pct"], 90.0);
    let correlation = sweeps[0]["pilot_correlation_peak"].as_f64().unwrap();
    assert!(correlation > 0.5 && correlation <= 1.0, "{correlation}");

    // Nothing is overwritten, and nothing new is written, unless forced.
    std::fs::remove_file(s.path("out/ground-force.svg")).unwrap();
    fails_with(&analyze, &["transfer.csv", "already exist", "--force"]);
    assert!(!s.path("out/ground-force.svg").exists());
    analyze.push("--force");
    ok(&analyze);
    assert!(s.path("out/ground-force.svg").exists());
}

#[test]
fn the_shipped_example_record_is_synthetic_and_analysable() {
    let example = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/example-record.csv");
    let text = std::fs::read_to_string(example).unwrap();
    assert!(text.lines().next().unwrap().contains("SYNTHETIC"));
    assert!(text.len() < 3 << 20, "{} bytes", text.len());
    let s = Scratch::new();
    let mut args = vec!["analyze", example];
    let out_dir = s.arg("out");
    args.extend(MASSES);
    args.extend(["--out", &out_dir]);
    ok(&args);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(s.path("out/summary.json")).unwrap())
            .unwrap();
    let resonance: Vec<f64> = summary["sweeps"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["resonance_hz"].as_f64().unwrap())
        .collect();
    // The paper-reference calibration: about 60 Hz at 10 % and 44 Hz at 90 %.
    assert_eq!(resonance.len(), 3);
    assert!(
        (resonance[0] - 60.3).abs() < 0.5 && (resonance[2] - 44.4).abs() < 0.5,
        "{resonance:?}"
    );
}

#[test]
fn bad_records_and_options_are_named() {
    let s = Scratch::new();
    let bad = s.path("bad.csv");
    std::fs::write(
        &bad,
        "# a record\ntime_s,reaction_mass_accel_m_s2,base_plate_accel_m_s2\n0,1,2\n0.001,x,2\n",
    )
    .unwrap();
    let out_dir = s.arg("out");
    let mut args = vec!["analyze", bad.to_str().unwrap()];
    args.extend(MASSES);
    args.extend(["--out", &out_dir]);
    fails_with(&args, &["bad.csv:4:2", "'x' is not a number"]);
    std::fs::write(
        &bad,
        "time_s,reaction_mass_accel_m_s2,base_plate_accel_m_s2\n0,1,2\n0.001,3,2\n0.002,1,5\n",
    )
    .unwrap();
    fails_with(&args, &["bad.csv:2", "lasts 0.002 s", "(--sweep-s = 12 s)"]);
    assert!(
        !s.path("out").exists(),
        "nothing is written for a bad record"
    );
    let mut wrong_mass = args.clone();
    wrong_mass[5] = "-5";
    fails_with(
        &wrong_mass,
        &["--plate-mass-kg", "-5 is outside 100 to 10000 kg"],
    );
    let mut wrong_band = args.clone();
    wrong_band.extend(["--start-hz", "90"]);
    fails_with(&wrong_band, &["--end-hz = 80", "more than --start-hz = 90"]);
    let mut pilot = args.clone();
    pilot.extend(["--pilot-column", "reference"]);
    fails_with(&pilot, &["bad.csv:1", "missing column(s) 'reference'"]);
    fails_with(
        &[
            "sweep",
            "--levels",
            "10",
            "--record-out",
            &s.arg("r.csv"),
            "--record-decimate",
            "10",
        ],
        &["--record-decimate = 10", "[1, 6]"],
    );
    assert!(!s.path("r.csv").exists());
}
