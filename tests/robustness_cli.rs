//! Command-line options (issue 6): every numeric option of every subcommand, given a bad value
//! (negative, zero where zero is invalid, NaN, infinite, huge, not a number), is refused before
//! any work: a non-zero exit, an error naming the option with the value and the valid range, no
//! panic, and no output file. Outputs never replace an existing file without `--force`.

use std::path::{Path, PathBuf};

mod common;
use common::cli::{stderr, vibrocontact};

/// A folder with the inputs the commands read, and a folder for their outputs.
struct Scratch {
    dir: tempfile::TempDir,
}

impl Scratch {
    fn new() -> Self {
        let scratch = Scratch {
            dir: tempfile::tempdir().unwrap(),
        };
        std::fs::create_dir(scratch.path("out")).unwrap();
        scratch
    }

    fn path(&self, name: &str) -> PathBuf {
        self.dir.path().join(name)
    }

    fn arg(&self, name: &str) -> String {
        self.path(name).to_string_lossy().into_owned()
    }

    /// Names of the files in the output folder.
    fn outputs(&self) -> Vec<String> {
        let mut names: Vec<String> = std::fs::read_dir(self.path("out"))
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    }
}

/// One numeric option: the command line it is tried on, and the range its error must state.
struct NumericOption {
    command: Vec<String>,
    option: &'static str,
    range: &'static str,
    /// Whether zero is a valid value (then it is not tried).
    zero_is_valid: bool,
}

const BAD_VALUES: [&str; 7] = ["-1", "0", "nan", "inf", "1e300", "abc", "-1e-300"];

/// Every numeric option of every subcommand, each with outputs into `out/`.
fn numeric_options(s: &Scratch) -> Vec<NumericOption> {
    let out = |name: &str| s.arg(&format!("out/{name}"));
    let curve = vec!["curve".into(), "--out".into(), out("curve.csv")];
    let imported = vec![
        "curve".into(),
        "--surface".into(),
        s.arg("surface.npy"),
        "--out".into(),
        out("curve.csv"),
    ];
    let surface = vec!["surface".into(), "--out".into(), out("surface.npy")];
    let power_law = vec![
        "power-law".into(),
        "--numeric".into(),
        "--out".into(),
        out("p.csv"),
    ];
    let sweep = vec![
        "sweep".into(),
        "--curve".into(),
        s.arg("curve.csv"),
        "--out".into(),
        out("transfer.csv"),
        "--summary".into(),
        out("summary.json"),
        "--timeseries".into(),
        out("ts.csv"),
    ];
    let mut spring = sweep.clone();
    spring.extend(["--model".into(), "spring".into()]);
    let mut recorded = sweep.clone();
    recorded.extend(["--record-out".into(), out("record.csv")]);
    let winkler = vec![
        "winkler".into(),
        "--curve".into(),
        s.arg("curve.csv"),
        "--out".into(),
        out("units.csv"),
    ];
    let analyze = vec![
        "analyze".into(),
        s.arg("record.csv"),
        "--out".into(),
        out("analysis"),
    ];
    let option = |command: &Vec<String>, option, range, zero_is_valid| NumericOption {
        command: command.clone(),
        option,
        range,
        zero_is_valid,
    };
    let mut options = Vec::new();
    for command in [&curve, &surface] {
        options.extend([
            option(command, "--seed", "0 to 4294967295", true),
            option(command, "--max-height-mm", "0.001 to 50 mm", false),
            option(command, "--grid-mm", "above 0 and at most 50 mm", false),
            option(command, "--lowpass-mm", "2 to 200 mm", false),
            option(command, "--soil-shear-mpa", "1 to 100000 MPa", false),
            option(command, "--soil-poisson", "0 to 0.5", true),
        ]);
    }
    options.extend([
        option(
            &imported,
            "--spacing-mm",
            "above 0 and at most 50 mm",
            false,
        ),
        option(&curve, "--max-force-kn", "10 to 5000 kN", false),
        option(&curve, "--steps", "2 to 10000", false),
        option(&power_law, "--n", "1 to 20", false),
        option(&power_law, "--alpha-mm", "10 to 1000 mm", false),
        option(&power_law, "--grid-mm", "above 0 and at most 50 mm", false),
        option(&power_law, "--shear-mpa", "1 to 100000 MPa", false),
        option(&power_law, "--poisson", "0 to 0.5", true),
        option(&power_law, "--max-force-kn", "10 to 5000 kN", false),
        option(&power_law, "--points", "2 to 1000", false),
        option(&spring, "--damping-ns-per-m", "0 to 10000000 N s/m", true),
        option(&recorded, "--record-decimate", "1 to 1000", false),
    ]);
    for command in [&sweep, &winkler] {
        options.extend([
            option(command, "--levels", "(0, 100]", false),
            option(command, "--plate-mass-kg", "100 to 10000 kg", false),
            option(command, "--static-force-kn", "1 to 2000 kN", false),
            option(command, "--max-drive-kn", "1 to 2000 kN", false),
            option(command, "--damping-ratio", "0 to 2", true),
        ]);
    }
    let calibrate = vec!["calibrate".to_string()];
    options.extend([
        option(&calibrate, "--mass-kg", "100 to 10000 kg", false),
        option(&calibrate, "--ratio", "0.1 to 100", false),
        option(&calibrate, "--damping", "0 to 2", true),
        option(&calibrate, "--fraction", "0.001 to 1", false),
        option(&calibrate, "--levels", "(0, 100]", false),
    ]);
    for (name, range) in [
        ("--reaction-mass-kg", "100 to 100000 kg"),
        ("--plate-mass-kg", "100 to 10000 kg"),
        ("--start-hz", "1 to 200 Hz"),
        ("--end-hz", "2 to 400 Hz"),
        ("--sweep-s", "1 to 60 s"),
    ] {
        // The masses are required: the other one is given.
        let mut command = analyze.clone();
        for (mass, value) in [("--reaction-mass-kg", "4000"), ("--plate-mass-kg", "2200")] {
            if mass != name {
                command.extend([mass.to_string(), value.to_string()]);
            }
        }
        options.push(option(&command, name, range, false));
    }
    options
}

/// Inputs for the commands that read files: a coarse curve, a small surface, a record.
fn write_inputs(s: &Scratch) {
    for args in [
        vec!["curve", "--grid-mm", "25", "--out", &s.arg("curve.csv")],
        vec!["surface", "--grid-mm", "40", "--out", &s.arg("surface.npy")],
    ] {
        let out = vibrocontact(&args);
        assert!(out.status.success(), "{args:?}: {}", stderr(&out));
    }
    std::fs::write(
        s.path("record.csv"),
        "time_s,reaction_mass_accel_m_s2,base_plate_accel_m_s2\n0,1,2\n0.01,2,1\n",
    )
    .unwrap();
}

#[test]
fn every_bad_numeric_option_is_refused_naming_option_value_and_range() {
    let s = Scratch::new();
    write_inputs(&s);
    let mut tried = 0;
    for case in numeric_options(&s) {
        for value in BAD_VALUES {
            if value == "0" && case.zero_is_valid {
                continue;
            }
            let mut args: Vec<&str> = case.command.iter().map(String::as_str).collect();
            args.extend([case.option, value]);
            let out = vibrocontact(&args);
            let err = stderr(&out);
            let what = format!("{} {} {value}", case.command[0], case.option);
            assert!(!out.status.success(), "{what} was accepted");
            assert!(!err.contains("panicked"), "{what}: {err}");
            for needle in [case.option, value, case.range] {
                assert!(err.contains(needle), "{what}: '{needle}' not in: {err}");
            }
            assert!(s.outputs().is_empty(), "{what} wrote {:?}", s.outputs());
            tried += 1;
        }
    }
    assert!(tried > 200, "{tried} cases");
}

/// The value parsers accept what they refuse just beyond: the range boundaries themselves.
#[test]
fn range_boundaries_are_accepted() {
    let s = Scratch::new();
    for args in [
        vec!["surface", "--grid-mm", "40", "--max-height-mm", "0.001"],
        vec!["surface", "--grid-mm", "40", "--max-height-mm", "50"],
        vec!["surface", "--grid-mm", "40", "--soil-poisson", "0.5"],
        vec!["surface", "--grid-mm", "40", "--seed", "4294967295"],
        vec![
            "power-law",
            "--n",
            "1,20",
            "--alpha-mm",
            "1000",
            "--points",
            "2",
        ],
    ] {
        let out = vibrocontact(&args);
        assert!(out.status.success(), "{args:?}: {}", stderr(&out));
    }
    assert!(s.outputs().is_empty());
}

/// Write `old` to every path, run, and check that the run fails and every file is unchanged.
fn refused_over(paths: &[&Path], args: &[&str]) {
    for path in paths {
        std::fs::write(path, "old").unwrap();
    }
    let out = vibrocontact(args);
    let err = stderr(&out);
    assert!(!out.status.success(), "{args:?} overwrote without --force");
    assert!(
        err.contains("already exist") && err.contains("--force"),
        "{args:?}: {err}"
    );
    for path in paths {
        assert_eq!(std::fs::read_to_string(path).unwrap(), "old", "{args:?}");
    }
}

#[test]
fn no_output_replaces_an_existing_file_without_force() {
    let s = Scratch::new();
    write_inputs(&s);
    let out = |name: &str| s.path(&format!("out/{name}"));
    let arg = |name: &str| out(name).to_string_lossy().into_owned();
    refused_over(
        &[&out("c.csv")],
        &["curve", "--grid-mm", "25", "--out", &arg("c.csv")],
    );
    refused_over(
        &[&out("s.csv")],
        &["surface", "--grid-mm", "40", "--out", &arg("s.csv")],
    );
    refused_over(&[&out("p.csv")], &["power-law", "--out", &arg("p.csv")]);
    let curve = s.arg("curve.csv");
    refused_over(
        &[&out("u.csv")],
        &["winkler", "--curve", &curve, "--out", &arg("u.csv")],
    );
    for option in ["--out", "--summary", "--timeseries", "--record-out"] {
        refused_over(
            &[&out("x")],
            &[
                "sweep",
                "--curve",
                &curve,
                "--levels",
                "50",
                option,
                &arg("x"),
            ],
        );
    }
    // With --force every one of them is replaced by a complete file.
    let forced = vibrocontact(&[
        "--force",
        "sweep",
        "--curve",
        &curve,
        "--levels",
        "50",
        "--out",
        &arg("x"),
        "--summary",
        &arg("s.csv"),
    ]);
    assert!(forced.status.success(), "{}", stderr(&forced));
    let transfer = std::fs::read_to_string(out("x")).unwrap();
    assert!(transfer.starts_with("level_pct,frequency_hz"), "{transfer}");
    let summary = std::fs::read_to_string(out("s.csv")).unwrap();
    assert!(summary.trim_end().ends_with('}'), "{summary}");
}
