//! `sweep` with the full vibrator and a radiating ground (docs/model.md#the-full-vibrator,
//! docs/model.md#forces): the options, the `--forces` CSV, the summary's damping report, forces
//! and bodies, a stroke breach reported as a result, and an inconsistent static load refused.

mod common;

use common::cli::{fails_with, ok, stderr};

/// A straight-line curve file of 4e8 N/m in `dir`.
fn line_curve(dir: &std::path::Path) -> String {
    let path = dir.join("line.csv");
    std::fs::write(
        &path,
        "displacement_m,force_n\n0,0\n0.001,400000\n0.002,800000\n0.003,1200000\n",
    )
    .unwrap();
    path.display().to_string()
}

#[test]
fn sweep_runs_the_full_vibrator_and_writes_the_forces() {
    let dir = tempfile::tempdir().unwrap();
    let curve = line_curve(dir.path());
    let forces = dir.path().join("forces.csv");
    let summary = dir.path().join("summary.json");
    let out = ok(&[
        "sweep",
        "--curve",
        &curve,
        "--levels",
        "30",
        "--vibrator",
        "full",
        "--ground-damping",
        "radiation",
        "--soil-density-kg-per-m3",
        "2000",
        "--stroke-limit-mm",
        "5",
        "--out",
        &dir.path().join("t.csv").display().to_string(),
        "--forces",
        &forces.display().to_string(),
        "--summary",
        &summary.display().to_string(),
    ]);
    let text = std::fs::read_to_string(&forces).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "level_pct,frequency_hz,contact_n_per_hz,ground_n_per_hz,weighted_sum_n_per_hz,drive_n_per_hz,weighted_sum_error_n_per_hz,ground_minus_contact_n_per_hz"
    );
    assert!(lines.count() > 1000);
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&summary).unwrap()).unwrap();
    let damping = &json["damping"];
    assert_eq!(damping["choice"], "radiation");
    // Lysmer's dashpot with ρ = 2000: 3.4 r0² √(ρ G) / (1 − ν), A = 1.8 m².
    let c = 3.4 * (1.8 / std::f64::consts::PI) * (2000.0_f64 * 100e6).sqrt() / 0.55;
    let dashpot = damping["dashpot_ns_per_m"].as_f64().unwrap();
    assert!((dashpot / c - 1.0).abs() < 1e-9, "{dashpot} vs {c}");
    let vehicle = json["vibrator"]["vehicle_weight_n"].as_f64().unwrap();
    assert!(
        (vehicle - (320e3 - 6200.0 * 9.80665)).abs() < 1e-6,
        "{vehicle}"
    );
    let level = &json["levels"][0]["forces"];
    assert!(level["reaction_stroke_peak_m"].as_f64().unwrap() > 0.005);
    assert!(level["stroke_breach_s"].as_f64().is_some());
    assert!(
        level["weighted_sum_error"]["rms_pct_of_drive"]
            .as_f64()
            .unwrap()
            > 0.0
    );
    assert!(
        stderr(&out).contains("BEYOND the 5 mm limit"),
        "{}",
        stderr(&out)
    );
    // The damping line names where the damping comes from (it said "given" for radiation).
    assert!(
        stderr(&out).contains("radiation_dashpot_ns_per_m = ")
            && stderr(&out).contains(" (radiation)"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn an_inconsistent_static_load_and_out_of_range_options_are_refused() {
    fails_with(
        &["sweep", "--vibrator", "full", "--static-force-kn", "50"],
        &["static", "50000", "plate and reaction mass, 60.8 kN"],
    );
    fails_with(
        &["sweep", "--soil-density-kg-per-m3", "900"],
        &["--soil-density-kg-per-m3", "900", "1000 to 2500"],
    );
    fails_with(
        &["sweep", "--vehicle-bounce-hz", "20"],
        &["--vehicle-bounce-hz", "20", "0.5 to 10"],
    );
}
