//! The `sweep` and `winkler` commands, run as a user runs them: every option, the files they
//! write, and the errors bad input gets.

use std::path::{Path, PathBuf};

use vibrocontact::scenario::PAPER_REFERENCE_RON;

mod common;
use common::cli::{fails_with, ok, stderr};

/// A scratch folder with a quick (20 mm grid) paper-reference curve in it.
struct Scratch {
    dir: tempfile::TempDir,
}

impl Scratch {
    fn new() -> Self {
        let dir = tempfile::tempdir().unwrap();
        let curve = dir.path().join("curve.csv");
        ok(&["curve", "--grid-mm", "20", "--out", curve.to_str().unwrap()]);
        Scratch { dir }
    }

    fn path(&self, name: &str) -> PathBuf {
        self.dir.path().join(name)
    }

    fn arg(&self, name: &str) -> String {
        self.path(name).to_string_lossy().into_owned()
    }

    fn write(&self, name: &str, text: &str) -> String {
        std::fs::write(self.path(name), text).unwrap();
        self.arg(name)
    }
}

/// CSV rows (after the header) as numbers.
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

fn summary(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn resonances(summary: &serde_json::Value) -> Vec<f64> {
    summary["levels"]
        .as_array()
        .unwrap()
        .iter()
        .map(|l| l["resonance_hz"].as_f64().unwrap())
        .collect()
}

#[test]
fn sweep_writes_transfer_summary_and_time_series() {
    let s = Scratch::new();
    let out = ok(&[
        "sweep",
        "--curve",
        &s.arg("curve.csv"),
        "--levels",
        "10,90",
        "--out",
        &s.arg("transfer.csv"),
        "--summary",
        &s.arg("summary.json"),
        "--timeseries",
        &s.arg("series.csv"),
        "--timing",
    ]);
    let err = stderr(&out);
    assert!(
        err.contains("timing:") && err.contains("RK4 step 0.250 ms"),
        "{err}"
    );
    assert!(err.contains("decoupled for"), "{err}");
    let (header, transfer) = rows(&s.path("transfer.csv"));
    assert_eq!(header, "level_pct,frequency_hz,amplitude_m_per_n,phase_deg");
    assert!(
        transfer
            .iter()
            .all(|r| r[1] >= 8.0 && r[1] <= 80.0 && r[2] > 0.0)
    );
    assert_eq!(
        transfer.iter().filter(|r| r[0] == 10.0).count() * 2,
        transfer.len()
    );
    let (header, series) = rows(&s.path("series.csv"));
    assert_eq!(
        header,
        "time_s,level_pct,drive_force_n,displacement_m,velocity_m_per_s,acceleration_m_per_s2,contact_force_n"
    );
    assert_eq!(series.len(), 2 * 26001);
    assert!(
        (series[0][6] / 320e3 - 1.0).abs() < 1e-9,
        "{}",
        series[0][6]
    );
    let j = summary(&s.path("summary.json"));
    assert_eq!(j["model"], "winkler");
    assert!((45..=55).contains(&j["units"].as_u64().unwrap()));
    assert_eq!(j["damping"]["quantity"], "ground_damping_ratio");
    assert_eq!(j["damping"]["value"].as_f64(), Some(0.18));
    let levels = j["levels"].as_array().unwrap();
    for key in [
        "level_pct",
        "resonance_hz",
        "peak_amplitude_m_per_n",
        "harmonic_distortion",
        "min_contact_force_n",
    ] {
        assert!(levels.iter().all(|l| l[key].is_number()), "{key}");
    }
    assert_eq!(levels[0]["decoupling"]["decoupled"], false);
    assert_eq!(levels[1]["decoupling"]["decoupled"], true);
    assert!(
        levels[1]["decoupling"]["decoupled_time_s"]
            .as_f64()
            .unwrap()
            > 0.5
    );
    assert!(j["timings"]["total_s"].as_f64().unwrap() > 0.0);
    assert!(j["fit"]["max_relative_error"].as_f64().unwrap() < 0.02);
    let f = resonances(&j);
    assert!(f[0] > f[1] + 8.0, "{f:?}");
}

#[test]
fn transfer_goes_to_stdout_without_out_and_files_are_not_overwritten() {
    let s = Scratch::new();
    let args = ["sweep", "--curve", &s.arg("curve.csv"), "--levels", "50"];
    let out = ok(&args);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.starts_with("level_pct,frequency_hz,amplitude_m_per_n,phase_deg\n50,"));
    let target = s.arg("t.csv");
    let mut with_out = args.to_vec();
    with_out.extend(["--out", &target]);
    ok(&with_out);
    fails_with(&with_out, &["already exists", "--force"]);
    with_out.push("--force");
    ok(&with_out);
    // A refused later output must not leave the earlier ones written.
    let (fresh, summary) = (s.arg("fresh.csv"), s.arg("summary.json"));
    std::fs::write(&summary, "{}").unwrap();
    let mut both = args.to_vec();
    both.extend(["--out", &fresh, "--summary", &summary]);
    fails_with(&both, &["summary.json", "already exists"]);
    assert!(
        !Path::new(&fresh).exists(),
        "nothing is written when an output is refused"
    );
}

#[test]
fn model_mass_loads_and_damping_options_change_the_run() {
    let s = Scratch::new();
    let curve = s.arg("curve.csv");
    let run = |extra: &[&str]| {
        let name = format!("s{}.json", extra.join("_").replace(['-', ','], ""));
        let mut args = vec!["sweep", "--curve", &curve, "--levels", "10,60"];
        let target = s.arg(&name);
        args.extend_from_slice(extra);
        args.extend(["--summary", &target, "--out", "/dev/null", "--force"]);
        ok(&args);
        summary(&s.path(&name))
    };
    let base = run(&[]);
    let f0 = resonances(&base);
    // A heavier plate resonates lower; a stiffer static load (further up the curve) higher.
    assert!(resonances(&run(&["--plate-mass-kg", "3000"]))[0] < f0[0] - 3.0);
    let heavy_load = run(&["--static-force-kn", "400"]);
    assert!(resonances(&heavy_load)[0] > f0[0]);
    assert_eq!(heavy_load["static_force_n"].as_f64(), Some(400e3));
    // A weaker drive shakes less: at 60 % of 150 kN the plate keeps contact.
    let weak = run(&["--max-drive-kn", "150"]);
    assert_eq!(weak["max_drive_force_n"].as_f64(), Some(150e3));
    assert_eq!(weak["levels"][1]["decoupling"]["decoupled"], false);
    let damped = run(&["--damping-ratio", "0.4"]);
    assert_eq!(damped["damping"]["value"].as_f64(), Some(0.4));
    let auto = run(&["--damping-ratio", "auto"]);
    assert_eq!(auto["damping"]["automatic"], true);
    assert_eq!(auto["damping"]["search_level_pct"].as_f64(), Some(90.0));
    assert_eq!(auto["levels"][1]["decoupling"]["decoupled"], false);
    let auto_at_60 = run(&["--damping-ratio", "auto", "--damping-search-level", "60"]);
    assert_eq!(
        auto_at_60["damping"]["search_level_pct"].as_f64(),
        Some(60.0)
    );
    assert_eq!(auto_at_60["levels"][1]["decoupling"]["decoupled"], false);
    assert!(
        auto_at_60["damping"]["value"].as_f64().unwrap()
            < auto["damping"]["value"].as_f64().unwrap(),
        "less damping keeps contact at 60 % than at 90 %"
    );
    let spring = run(&["--model", "spring"]);
    assert_eq!(
        (spring["model"].as_str(), spring["units"].as_u64()),
        (Some("spring"), Some(1))
    );
    assert_eq!(spring["damping"]["quantity"], "spring_damping_ns_per_m");
    assert_eq!(spring["damping"]["automatic"], true);
    let given = run(&["--model", "spring", "--damping-ns-per-m", "5e5"]);
    assert_eq!(given["damping"]["value"].as_f64(), Some(5e5));
    let auto_spring = run(&["--model", "spring", "--damping-ns-per-m", "auto"]);
    assert_eq!(
        auto_spring["damping"]["search_level_pct"].as_f64(),
        Some(100.0)
    );
    let winkler = run(&["--model", "winkler"]);
    assert_eq!(resonances(&winkler), f0);
}

#[test]
fn a_fitted_unit_set_read_back_with_springs_gives_identical_results() {
    let s = Scratch::new();
    let out = ok(&[
        "winkler",
        "--curve",
        &s.arg("curve.csv"),
        "--levels",
        "20,80",
        "--damping-ratio",
        "auto",
        "--plate-mass-kg",
        "2000",
        "--static-force-kn",
        "300",
        "--max-drive-kn",
        "250",
        "--out",
        &s.arg("units.csv"),
    ]);
    let err = stderr(&out);
    assert!(err.contains("units fitted over 50.0 - 550.0 kN"), "{err}");
    assert!(
        err.contains("static fit error") && err.contains("automatic"),
        "{err}"
    );
    let (header, units) = rows(&s.path("units.csv"));
    assert_eq!(
        header,
        "gap_m,k_contact_n_per_m,k_ground_n_per_m,c_ground_ns_per_m,mass_kg"
    );
    let mass: f64 = units.iter().map(|u| u[4]).sum();
    assert!((mass / 2000.0 - 1.0).abs() < 1e-12);
    assert!(units.iter().all(|u| u[3] > 0.0));
    let common = [
        "--levels",
        "20,80",
        "--plate-mass-kg",
        "2000",
        "--static-force-kn",
        "300",
        "--max-drive-kn",
        "250",
    ];
    let (curve, units_file) = (s.arg("curve.csv"), s.arg("units.csv"));
    let mut fitted = vec!["sweep", "--curve", &curve, "--damping-ratio", "auto"];
    let fitted_out = s.arg("fitted.csv");
    fitted.extend(common);
    fitted.extend(["--out", &fitted_out]);
    ok(&fitted);
    let mut read = vec!["sweep", "--springs", &units_file];
    let read_out = s.arg("read.csv");
    read.extend(common);
    read.extend(["--out", &read_out]);
    ok(&read);
    assert_eq!(
        std::fs::read_to_string(s.path("fitted.csv")).unwrap(),
        std::fs::read_to_string(s.path("read.csv")).unwrap()
    );
    // --damping-ratio replaces the file's dampers.
    let redamped = s.arg("redamped.json");
    let mut args = vec!["sweep", "--springs", &units_file, "--damping-ratio", "0.3"];
    args.extend(common);
    args.extend(["--summary", &redamped, "--out", "/dev/null", "--force"]);
    ok(&args);
    let j = summary(&s.path("redamped.json"));
    assert_eq!(j["damping"]["value"].as_f64(), Some(0.3));
    assert!(j["fit"].is_null());
}

#[test]
fn presets_and_the_solved_curve_are_used_without_curve() {
    let s = Scratch::new();
    let coarse = PAPER_REFERENCE_RON.replace("grid_spacing_m: 0.005", "grid_spacing_m: 0.02");
    let preset = s.write("coarse.ron", &coarse);
    let out = ok(&[
        "sweep",
        "--preset",
        &preset,
        "--levels",
        "10",
        "--out",
        &s.arg("t.csv"),
        "--timing",
    ]);
    assert!(stderr(&out).contains("curve"), "{}", stderr(&out));
    ok(&["winkler", "--preset", &preset, "--out", &s.arg("u.csv")]);
    assert!(s.path("u.csv").exists());
}

#[test]
fn bad_curve_and_unit_files_name_the_file_and_line() {
    let s = Scratch::new();
    let bad_curve = s.write(
        "bad-curve.csv",
        "displacement_m,force_n\n0,0\n2e-4,1e4\n1e-4,2e4\n3e-4,3e4\n",
    );
    fails_with(
        &["sweep", "--curve", &bad_curve],
        &["bad-curve.csv:4:1", "monotone"],
    );
    let short = s.write("short.csv", "displacement_m,force_n\n0,0\n1e-3,1e5\n");
    fails_with(&["sweep", "--curve", &short], &["short.csv", "at least 3"]);
    fails_with(
        &["winkler", "--curve", &short, "--out", &s.arg("x.csv")],
        &["at least 3"],
    );
    let header = "gap_m,k_contact_n_per_m,k_ground_n_per_m,c_ground_ns_per_m,mass_kg";
    let negative = s.write(
        "neg.csv",
        &format!("{header}\n0,4e7,1e7,0,40\n1e-4,4e7,1e7,-5,40\n"),
    );
    fails_with(
        &["sweep", "--springs", &negative],
        &["neg.csv:3", "c_ground_ns_per_m", ">= 0"],
    );
    let infinite = s.write("inf.csv", &format!("{header}\n0,4e7,NaN,0,40\n"));
    fails_with(
        &["sweep", "--springs", &infinite],
        &["inf.csv:2:3", "not finite"],
    );
    let missing = s.write(
        "missing.csv",
        "gap_m,k_contact_n_per_m,k_ground_n_per_m,mass_kg\n0,1,1,1\n",
    );
    fails_with(
        &["sweep", "--springs", &missing],
        &["missing.csv:1", "missing column 'c_ground_ns_per_m'"],
    );
    fails_with(
        &["sweep", "--curve", &s.arg("nowhere.csv")],
        &["nowhere.csv"],
    );
}

#[test]
fn bad_options_and_presets_name_the_parameter_and_range() {
    let s = Scratch::new();
    let curve = s.arg("curve.csv");
    let sweep = |extra: &[&str], needles: &[&str]| {
        let mut args = vec!["sweep", "--curve", &curve];
        args.extend_from_slice(extra);
        fails_with(&args, needles);
    };
    sweep(
        &["--levels", "0,50"],
        &["--levels", "0 is not a percentage in (0, 100]"],
    );
    sweep(
        &["--levels", "50,120"],
        &["--levels", "120 is not a percentage in (0, 100]"],
    );
    sweep(
        &["--plate-mass-kg", "0"],
        &["--plate-mass-kg", "0 is outside 100 to 10000 kg"],
    );
    sweep(
        &["--static-force-kn", "-5"],
        &["--static-force-kn", "-5 is outside 1 to 2000 kN"],
    );
    sweep(
        &["--max-drive-kn", "0"],
        &["--max-drive-kn", "0 is outside 1 to 2000 kN"],
    );
    sweep(
        &["--damping-ratio", "-0.1"],
        &["--damping-ratio", "-0.1 is outside 0 to 2"],
    );
    sweep(
        &["--damping-ratio", "lots"],
        &["expected 'auto' or a number", "'lots' is not a number"],
    );
    sweep(
        &["--model", "spring", "--damping-ns-per-m", "-1"],
        &["--damping-ns-per-m", "-1 is outside 0 to 10000000 N s/m"],
    );
    sweep(
        &["--model", "spring", "--damping-ratio", "0.2"],
        &["--damping-ns-per-m"],
    );
    sweep(&["--damping-ns-per-m", "1e5"], &["--model spring"]);
    fails_with(
        &["sweep", "--model", "spring", "--springs", &curve],
        &["--springs", "--model spring"],
    );
    sweep(&["--springs", &curve], &["cannot be used with"]);
    let cases = [
        ("end_hz: 80.0", "end_hz: 8.0", "sweep.end_hz"),
        ("taper_s: 0.25", "taper_s: 6.5", "sweep.taper_s"),
        (
            "plate_mass_kg: 2200.0",
            "plate_mass_kg: -1.0",
            "vibrator.plate_mass_kg",
        ),
        (
            "static_force_n: 320e3",
            "static_force_n: 0.0",
            "loads.static_force_n",
        ),
        (
            "integration_steps_per_sample: 2",
            "integration_steps_per_sample: 0",
            "integration_steps_per_sample",
        ),
    ];
    for (from, to, name) in cases {
        let text = PAPER_REFERENCE_RON.replacen(from, to, 1);
        assert_ne!(text, PAPER_REFERENCE_RON, "{from}");
        let preset = s.write("bad.ron", &text);
        sweep(&["--preset", &preset], &["bad.ron", name]);
    }
}

#[test]
fn the_automatic_damping_does_not_depend_on_the_levels_asked_for() {
    let s = Scratch::new();
    let curve = s.arg("curve.csv");
    let run = |levels: &str, name: &str| {
        let target = s.arg(name);
        let args = [
            "sweep",
            "--preset",
            "paper-reference-contact",
            "--curve",
            &curve,
            "--levels",
            levels,
            "--summary",
            &target,
            "--out",
            "/dev/null",
        ];
        let out = ok(&args);
        assert!(
            stderr(&out).contains("automatic damping searched at 90 % drive"),
            "{}",
            stderr(&out)
        );
        summary(&s.path(name))
    };
    let few = run("10,50", "few.json");
    let all = run("10,20,30,40,50,60,70,80,90", "all.json");
    let same = |a: f64, b: f64| (a - b).abs() <= 1e-9 * a.abs().max(b.abs());
    let value = |s: &serde_json::Value| s["damping"]["value"].as_f64().unwrap();
    assert!(
        same(value(&few), value(&all)),
        "{} vs {}",
        value(&few),
        value(&all)
    );
    assert_eq!(few["damping"]["search_level_pct"].as_f64(), Some(90.0));
    let (f_few, f_all) = (resonances(&few), resonances(&all));
    assert!(same(f_few[0], f_all[0]), "10 %: {f_few:?} vs {f_all:?}");
    assert!(same(f_few[1], f_all[4]), "50 %: {f_few:?} vs {f_all:?}");
}

#[test]
fn a_damping_search_level_outside_its_range_is_refused() {
    for bad in ["0", "0.5", "101", "nan", "ninety"] {
        fails_with(
            &["sweep", "--damping-search-level", bad],
            &["--damping-search-level", "1 to 100 %"],
        );
    }
}
