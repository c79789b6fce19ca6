//! The ground-force controller through the scenario and the command line
//! (docs/model.md#the-ground-force-controller): open loop writes what it wrote before the
//! controller existed, byte for byte; `sweep` and `experiment` report the loop per level and in
//! the summary; every new option and RON field is refused outside its range, and the loop on
//! the plate-only model is refused.

mod common;

use std::path::Path;

use common::cli::{fails_with, ok, stderr};
use vibrocontact::scenario::{Scenario, VibratorKind};

/// A straight-line curve file of 4e8 N/m in `dir`.
fn line_curve(dir: &Path) -> String {
    let path = dir.join("line.csv");
    std::fs::write(
        &path,
        "displacement_m,force_n\n0,0\n0.001,400000\n0.002,800000\n0.003,1200000\n",
    )
    .unwrap();
    path.display().to_string()
}

/// FNV-1a, 64 bit: a fixed hash of a file's bytes.
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

fn full_spring_args(curve: &str) -> Vec<&str> {
    vec![
        "sweep",
        "--curve",
        curve,
        "--vibrator",
        "full",
        "--model",
        "spring",
        "--damping-ns-per-m",
        "200000",
        "--levels",
        "50",
    ]
}

#[test]
fn open_loop_writes_the_series_it_wrote_before_the_controller() {
    let dir = tempfile::tempdir().unwrap();
    let curve = line_curve(dir.path());
    let [series, forces, transfer] =
        ["ts.csv", "forces.csv", "transfer.csv"].map(|f| dir.path().join(f));
    let mut args = full_spring_args(&curve);
    let paths = [&series, &forces, &transfer].map(|p| p.display().to_string());
    args.extend([
        "--timeseries",
        &paths[0],
        "--forces",
        &paths[1],
        "--out",
        &paths[2],
    ]);
    ok(&args);
    // The hashes of these files as the build before the controller wrote them (commit
    // a46442f, the same command line): open loop is the paper's drive, bit for bit. Re-taken
    // when the curve's interpolant became the cubic of ln F over ln d, which evaluates the
    // line F = 4e8 d through exp and ln: every column moved by rounding only (at most 5.5e-15
    // of its peak against the build before).
    for (path, hash) in [
        (&series, 0x283d_9b72_cb46_7b8f_u64),
        (&forces, 0x6393_6c66_7802_9ae7),
        (&transfer, 0x7df3_593d_1bb1_0e9f),
    ] {
        let bytes = std::fs::read(path).unwrap();
        assert_eq!(fnv1a(&bytes), hash, "{} changed", path.display());
    }
}

#[test]
fn sweep_and_experiment_report_the_loop_per_level() {
    let dir = tempfile::tempdir().unwrap();
    let curve = line_curve(dir.path());
    let summary = dir.path().join("summary.json");
    let summary_text = summary.display().to_string();
    let transfer = dir.path().join("transfer.csv").display().to_string();
    let mut args = full_spring_args(&curve);
    args.extend([
        "--control",
        "ground-force",
        "--phase-reference",
        "weighted-sum",
        "--amplitude-time-constant-s",
        "0.02",
        "--out",
        &transfer,
        "--summary",
        &summary_text,
    ]);
    let out = ok(&args);
    let err = stderr(&out);
    assert!(
        err.contains("phase of the weighted sum locked to the pilot; tau_A 20 ms")
            && err.contains("target reached: settled at"),
        "{err}"
    );
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&summary).unwrap()).unwrap();
    let control = &json["levels"][0]["control"];
    assert_eq!(control["target_reached"], true, "{control}");
    assert!(control["amplitude_error_max"].as_f64().unwrap() < 0.01);
    assert_eq!(control["spec"]["phase_reference"], "WeightedSum");

    let records = dir.path().join("takes").display().to_string();
    let out = ok(&[
        "experiment",
        "--curve",
        &curve,
        "--vibrator",
        "full",
        "--levels",
        "10,60",
        "--control",
        "ground-force",
        "--actuator-force-limit-n",
        "100000",
        "--out",
        &records,
    ]);
    let err = stderr(&out);
    assert!(err.contains("actuator limit 100 kN"), "{err}");
    // Above the plate resonance (52 Hz) the ground force per actuator force falls, to about
    // 1/2.2 at 80 Hz: 10 % (27.5 kN) stays within the limit, 60 % (165 kN) does not.
    assert!(err.contains("   10.0 %  target reached"), "{err}");
    assert!(
        err.contains("   60.0 %  target NOT reached: the actuator limit of 100 kN"),
        "{err}"
    );
}

#[test]
fn the_new_options_are_refused_outside_their_ranges() {
    fails_with(
        &["sweep", "--amplitude-time-constant-s", "0.001"],
        &["--amplitude-time-constant-s", "0.001", "0.005 to 5 s"],
    );
    fails_with(
        &["sweep", "--phase-time-constant-s", "9"],
        &["--phase-time-constant-s", "9", "0.005 to 5 s"],
    );
    fails_with(
        &[
            "winkler",
            "--actuator-force-limit-n",
            "100",
            "--out",
            "x.csv",
        ],
        &["--actuator-force-limit-n", "100", "10000 to 1000000 N"],
    );
    fails_with(
        &["sweep", "--control", "closed"],
        &["--control", "open-loop", "ground-force"],
    );
    fails_with(
        &["sweep", "--phase-reference", "plate"],
        &["--phase-reference", "reaction-mass", "weighted-sum"],
    );
    fails_with(
        &["sweep", "--control", "ground-force"],
        &["--control", "plate-only", "reaction mass"],
    );
}

#[test]
fn the_ron_fields_are_optional_and_refused_outside_their_ranges() {
    let base = Scenario::paper_reference();
    assert!(!base.to_ron().contains("control"));
    let origin = Path::new("test.ron");
    let with = |fields: &str, kind: &str| {
        let ron = base
            .to_ron()
            .replacen("vibrator: (", &format!("vibrator: ({kind}{fields}"), 1);
        Scenario::from_ron(&ron, origin)
    };
    let full = "kind: Full, ";
    let s = with("control: GroundForce, phase_reference: WeightedSum, ", full).unwrap();
    assert_eq!(s.vibrator.kind, VibratorKind::Full);
    assert!(s.vibrator.control_spec().is_closed());
    for (fields, needle) in [
        (
            "control: GroundForce, amplitude_time_constant_s: 0, ",
            "vibrator.amplitude_time_constant_s",
        ),
        (
            "control: GroundForce, phase_time_constant_s: 10, ",
            "vibrator.phase_time_constant_s",
        ),
        (
            "control: GroundForce, actuator_force_limit_n: 2e6, ",
            "vibrator.actuator_force_limit_n",
        ),
    ] {
        let err = with(fields, full).unwrap_err().to_string();
        assert!(err.contains(needle) && err.contains(" to "), "{err}");
    }
    let err = with("control: GroundForce, ", "").unwrap_err().to_string();
    assert!(
        err.contains("vibrator.control") && err.contains("plate-only"),
        "{err}"
    );
}
