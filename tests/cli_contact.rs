//! The `curve`, `power-law` and `surface` commands, run as a user runs them: every option, the
//! CSV they write and the errors bad input gets.

use std::path::Path;

mod common;
use common::cli::{fails_with, ok, stderr, stdout};

/// Rows of a CSV body as numbers.
fn rows(csv: &str) -> Vec<Vec<f64>> {
    csv.lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect()
}

#[test]
fn curve_writes_the_documented_csv_to_stdout() {
    let out = ok(&["curve", "--grid-mm", "20"]);
    let text = stdout(&out);
    assert_eq!(
        text.lines().next(),
        Some("displacement_m,force_n,contact_fraction")
    );
    let data = rows(&text);
    // The preset's 25 steps and first contact (more where the curve bends).
    assert!(data.len() >= 26, "{} rows", data.len());
    assert_eq!(data[0], vec![0.0, 0.0, 0.0]);
    assert!(data.last().unwrap()[1] >= 600e3);
}

#[test]
fn curve_options_change_the_curve() {
    let end_force_at = |args: &[&str]| -> (f64, f64, usize) {
        let mut all = vec!["curve", "--grid-mm", "20"];
        all.extend_from_slice(args);
        let data = rows(&stdout(&ok(&all)));
        let last = data.last().unwrap();
        (last[0], last[1], data.len())
    };
    let (d_ref, _, _) = end_force_at(&[]);
    // A stiffer soil reaches 600 kN at a smaller displacement; a softer ν barely matters.
    assert!(end_force_at(&["--soil-shear-mpa", "200"]).0 < d_ref);
    assert!(end_force_at(&["--soil-poisson", "0.3"]).0 > 0.8 * d_ref);
    // A taller surface needs more displacement; another seed or profile moves it a little.
    assert!(end_force_at(&["--max-height-mm", "2"]).0 > d_ref);
    assert!((end_force_at(&["--seed", "5"]).0 / d_ref - 1.0).abs() < 0.2);
    assert!(end_force_at(&["--profile", "flat"]).0 < 0.8 * d_ref);
    assert!(end_force_at(&["--profile", "a"]).0 > 0.0);
    assert!(end_force_at(&["--profile", "b", "--lowpass-mm", "30"]).0 > 0.0);
    let (_, f, _) = end_force_at(&["--max-force-kn", "200"]);
    assert!((200e3..220e3).contains(&f), "{f}");
    assert!(end_force_at(&["--steps", "10"]).2 < end_force_at(&[]).2);
}

#[test]
fn curve_out_preset_surface_and_timing() {
    let dir = tempfile::tempdir().unwrap();
    let surface = dir.path().join("measured.npy");
    ok(&[
        "surface",
        "--grid-mm",
        "20",
        "--profile",
        "b",
        "--out",
        surface.to_str().unwrap(),
    ]);
    let out_csv = dir.path().join("curve.csv");
    let out = ok(&[
        "curve",
        "--preset",
        "presets/paper-reference.ron",
        "--surface",
        surface.to_str().unwrap(),
        "--spacing-mm",
        "20",
        "--out",
        out_csv.to_str().unwrap(),
        "--timing",
    ]);
    let err = stderr(&out);
    for needle in [
        "timing:",
        "surface",
        "contact grid",
        "CG iterations",
        "FFT convolutions",
        "total",
        "wrote",
    ] {
        assert!(err.contains(needle), "'{needle}' not in {err}");
    }
    // The report fits an 80-column terminal (the grid lines were 100 characters wide).
    for line in err.lines() {
        assert!(
            line.chars().count() <= 80,
            "wider than 80 columns: '{line}'"
        );
    }
    assert!(stdout(&out).is_empty());
    let written = std::fs::read_to_string(&out_csv).unwrap();
    assert!(written.starts_with("displacement_m,force_n,contact_fraction\n"));
    // The imported surface is the profile-b surface: the same curve as generating it.
    let generated = stdout(&ok(&["curve", "--grid-mm", "20", "--profile", "b"]));
    assert_eq!(rows(&written), rows(&generated));
    // Never overwrite without --force.
    fails_with(
        &[
            "curve",
            "--grid-mm",
            "20",
            "--out",
            out_csv.to_str().unwrap(),
        ],
        &["already exists", "--force"],
    );
    ok(&[
        "curve",
        "--grid-mm",
        "20",
        "--out",
        out_csv.to_str().unwrap(),
        "--force",
    ]);
}

#[test]
fn power_law_analytic_and_numeric() {
    let out = ok(&[
        "power-law",
        "--n",
        "1,2",
        "--alpha-mm",
        "200",
        "--points",
        "5",
    ]);
    let text = stdout(&out);
    assert_eq!(text.lines().next(), Some("n,displacement_m,force_n"));
    assert_eq!(rows(&text).len(), 10);
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("fig2.csv");
    let out = ok(&[
        "power-law",
        "--n",
        "2,4",
        "--numeric",
        "--grid-mm",
        "5",
        "--shear-mpa",
        "150",
        "--poisson",
        "0.4",
        "--max-force-kn",
        "300",
        "--points",
        "4",
        "--timing",
        "--out",
        file.to_str().unwrap(),
    ]);
    assert!(stderr(&out).contains("contact grid"));
    let text = std::fs::read_to_string(&file).unwrap();
    assert_eq!(
        text.lines().next(),
        Some("n,displacement_m,force_n,force_numeric_n")
    );
    let data = rows(&text);
    assert_eq!(data.len(), 8);
    for row in &data {
        assert!((row[3] / row[2] - 1.0).abs() < 0.02, "{row:?}");
    }
    assert!((data[3][2] - 300e3).abs() < 1.0);
    // Log-log slope (n+1)/n between the first and last point of n = 4.
    let slope = (data[7][2] / data[4][2]).ln() / (data[7][1] / data[4][1]).ln();
    assert!((slope - 1.25).abs() < 1e-9, "{slope}");
}

#[test]
fn surface_summary_and_files() {
    let dir = tempfile::tempdir().unwrap();
    for name in ["s.npy", "s.csv"] {
        let path = dir.path().join(name);
        let out = ok(&[
            "surface",
            "--grid-mm",
            "20",
            "--seed",
            "3",
            "--max-height-mm",
            "2",
            "--timing",
            "--out",
            path.to_str().unwrap(),
        ]);
        let text = stdout(&out);
        for needle in [
            "grid        50 rows x 90 columns",
            "spacing     20 mm",
            "max height  2.000000 mm",
            "min height  0.000000 mm",
            "rms height",
            "rms slope",
        ] {
            assert!(text.contains(needle), "'{needle}' not in {text}");
        }
        assert!(Path::new(&path).exists());
        assert!(stderr(&out).contains("timing:"));
    }
    let text = stdout(&ok(&["surface", "--profile", "flat", "--grid-mm", "50"]));
    assert!(text.contains("max height  0.000000 mm"));
}

#[test]
fn bad_input_is_refused_with_name_value_and_range() {
    fails_with(
        &["curve", "--max-height-mm", "-1"],
        &["--max-height-mm", "-1 is outside 0.001 to 50 mm"],
    );
    fails_with(
        &["curve", "--soil-poisson", "0.6"],
        &["--soil-poisson", "0.6 is outside 0 to 0.5"],
    );
    fails_with(
        &["curve", "--soil-shear-mpa", "0"],
        &["--soil-shear-mpa", "0 is outside 1 to 100000 MPa"],
    );
    fails_with(&["curve", "--grid-mm", "nan"], &["--grid-mm", "NaN"]);
    fails_with(
        &["curve", "--steps", "0"],
        &["--steps", "0 is not a whole number from 2 to 10000"],
    );
    fails_with(
        &["curve", "--max-force-kn", "-5"],
        &["--max-force-kn", "-5 is outside 10 to 5000 kN"],
    );
    fails_with(
        &["curve", "--grid-mm", "0.001"],
        &["would need about", "MiB", "available"],
    );
    fails_with(
        &["power-law", "--n", "0.5"],
        &["--n", "0.5 is outside 1 to 20"],
    );
    fails_with(&["power-law", "--poisson", "0.7"], &["--poisson", "0.7"]);
    fails_with(
        &["curve", "--surface", "missing.npy", "--spacing-mm", "5"],
        &["missing.npy"],
    );
    fails_with(
        &["curve", "--preset", "no-such-preset.ron"],
        &["no-such-preset.ron"],
    );
    let dir = tempfile::tempdir().unwrap();
    let empty = dir.path().join("empty.csv");
    std::fs::write(&empty, "").unwrap();
    fails_with(
        &[
            "curve",
            "--surface",
            empty.to_str().unwrap(),
            "--spacing-mm",
            "5",
        ],
        &["empty.csv", "no numbers"],
    );
    let bad_preset = dir.path().join("bad.ron");
    std::fs::write(&bad_preset, "(version: 1, nmae: \"x\")").unwrap();
    fails_with(
        &["curve", "--preset", bad_preset.to_str().unwrap()],
        &["bad.ron:1:", "nmae"],
    );
}

#[test]
fn no_subcommand_summarises_the_default_scenario() {
    let out = ok(&[]);
    let text = stdout(&out);
    for needle in [
        "paper-reference",
        "ProfileC",
        "E* = 363.1 MPa",
        "curve",
        "static    320 kN",
    ] {
        assert!(text.contains(needle), "'{needle}' not in {text}");
    }
}
