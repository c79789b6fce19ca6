//! `vibrocontact scan`, run as a cluster runs it: shards that cover the plan once, a merge that
//! finds a missing shard and refuses disagreeing repeats, a run killed with SIGKILL and
//! resumed, and plans with errors refused before anything is computed.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use common::cli::{fails_with, ok, stderr};

/// Seven scenarios of quasistatic curve points on a 50 mm grid: milliseconds each.
const CURVE_PLAN: &str = r#"(
    base: "paper-reference",
    set: { "surface.grid_spacing_m": 0.05 },
    axes: [
        Range(key: "surface.seed", from: 1, to: 7, count: 7),
    ],
    outputs: (forces_at_displacements_m: [0.0005, 0.001], displacements_at_forces_n: [320e3]),
)"#;

/// Eight Winkler scenarios on a coarse grid with a short sweep and two levels: a run long
/// enough to be killed in the middle.
const DYNAMICS_PLAN: &str = r#"(
    base: "paper-reference",
    set: {
        "surface.grid_spacing_m": 0.02,
        "sweep.duration_s": 3.0,
        "drive_levels_pct": "10, 90",
    },
    axes: [
        List(key: "vibrator.plate_mass_kg", values: [2000, 2100, 2200, 2300]),
        Cases(name: "damping", cases: [
            (label: "0.18", set: { "model.ground_damping_ratio": 0.18 }),
            (label: "0.3", set: { "model.ground_damping_ratio": 0.3 }),
        ]),
    ],
    outputs: (model: true, resonance: true, decoupling: true, distortion: true),
)"#;

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

fn s(path: &Path) -> &str {
    path.to_str().unwrap()
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap()
}

#[test]
fn shards_cover_the_plan_once_and_merge_into_the_whole_run() {
    let dir = tempfile::tempdir().unwrap();
    let plan = write(dir.path(), "seeds.ron", CURVE_PLAN);
    let whole = dir.path().join("whole.csv");
    ok(&["scan", s(&plan), "--out", s(&whole)]);
    let whole_text = read(&whole);
    assert_eq!(whole_text.lines().count(), 1 + 7, "{whole_text}");
    assert!(whole_text.starts_with(
        "scenario,id,surface.seed,force_n_at_0.0005_m,force_n_at_0.001_m,displacement_m_at_320000_n,error\n"
    ));
    let summary = read(&whole.with_extension("json"));
    assert!(summary.contains("\"computed\": 7"), "{summary}");
    for count in 1..=7 {
        let parts: Vec<PathBuf> = (1..=count)
            .map(|k| {
                let part = dir.path().join(format!("part-{k}-of-{count}.csv"));
                let shard = format!("{k}/{count}");
                ok(&["scan", s(&plan), "--shard", &shard, "--out", s(&part)]);
                part
            })
            .collect();
        let rows: usize = parts.iter().map(|p| read(p).lines().count() - 1).sum();
        assert_eq!(rows, 7, "{count} shards hold every scenario once");
        let merged = dir.path().join(format!("merged-{count}.csv"));
        let mut args = vec!["scan", "merge", "--plan", s(&plan), "--out", s(&merged)];
        args.extend(parts.iter().map(|p| s(p)));
        ok(&args);
        assert_eq!(read(&merged), whole_text, "{count} shards");
    }
}

#[test]
fn merge_names_the_scenarios_of_a_missing_shard_and_refuses_disagreeing_repeats() {
    let dir = tempfile::tempdir().unwrap();
    let plan = write(dir.path(), "seeds.ron", CURVE_PLAN);
    let parts: Vec<PathBuf> = (1..=3)
        .map(|k| {
            let part = dir.path().join(format!("part-{k}.csv"));
            ok(&[
                "scan",
                s(&plan),
                "--shard",
                &format!("{k}/3"),
                "--out",
                s(&part),
            ]);
            part
        })
        .collect();
    // Shard 2/3 of 7 scenarios holds scenarios 2 and 3 (seeds 3 and 4).
    fails_with(
        &[
            "scan",
            "merge",
            "--plan",
            s(&plan),
            s(&parts[0]),
            s(&parts[2]),
        ],
        &[
            "2 of 7 scenarios",
            "scenario 2 (id ",
            "surface.seed = 3",
            "scenario 3 (id ",
            "surface.seed = 4",
        ],
    );
    let out = ok(&[
        "scan",
        "merge",
        "--plan",
        s(&plan),
        s(&parts[0]),
        s(&parts[1]),
        s(&parts[2]),
        s(&parts[1]),
    ]);
    assert!(
        stderr(&out).contains("2 identical repeats kept once"),
        "{}",
        stderr(&out)
    );
    let text = read(&parts[1]);
    let header_end = text.find('\n').unwrap() + 1;
    let row_end = header_end + text[header_end..].find('\n').unwrap();
    let row = &text[header_end..row_end];
    let mut cells: Vec<String> = row.split(',').map(str::to_string).collect();
    cells[3] = format!("{}1", cells[3]);
    let other = write(
        dir.path(),
        "other.csv",
        &format!(
            "{}{}{}",
            &text[..header_end],
            cells.join(","),
            &text[row_end..]
        ),
    );
    fails_with(
        &[
            "scan",
            "merge",
            "--plan",
            s(&plan),
            s(&parts[0]),
            s(&parts[1]),
            s(&parts[2]),
            s(&other),
        ],
        &["other.csv", "scenario 2", "with other values", "part-2.csv"],
    );
    let foreign = write(
        dir.path(),
        "foreign.ron",
        &CURVE_PLAN.replace("0.05 }", "0.04 }"),
    );
    fails_with(
        &["scan", "merge", "--plan", s(&foreign), s(&parts[0])],
        &["part-1.csv:2", "is not a scenario of", "foreign.ron"],
    );
}

/// Run the dynamics plan into `out` and kill it with SIGKILL once `rows` rows are written.
fn kill_after_rows(plan: &Path, out: &Path, rows: usize) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_vibrocontact"))
        .args(["scan", s(plan), "--out", s(out)])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let started = Instant::now();
    loop {
        let written =
            std::fs::read_to_string(out).map_or(0, |t| t.lines().count().saturating_sub(1));
        if written >= rows {
            break;
        }
        assert!(
            child.try_wait().unwrap().is_none(),
            "the scan ended before it was killed"
        );
        assert!(
            started.elapsed() < Duration::from_secs(120),
            "no rows written"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().unwrap();
    child.wait().unwrap();
}

/// Every row has a number in every per-level output column (resonance, decoupling, distortion).
fn assert_level_outputs_filled(rows_csv: &str) {
    let mut lines = rows_csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let level_columns: Vec<usize> = (0..header.len())
        .filter(|&k| header[k].ends_with("pct"))
        .collect();
    assert!(level_columns.len() >= 2, "{header:?}");
    for line in lines {
        let cells: Vec<&str> = line.split(',').collect();
        for &k in &level_columns {
            assert!(!cells[k].is_empty(), "{} empty in {line}", header[k]);
        }
    }
}

#[test]
fn a_scan_killed_mid_run_resumes_to_the_rows_of_an_uninterrupted_run() {
    let dir = tempfile::tempdir().unwrap();
    let plan = write(dir.path(), "masses.ron", DYNAMICS_PLAN);
    let whole = dir.path().join("whole.csv");
    ok(&["scan", s(&plan), "--out", s(&whole)]);
    let whole_text = read(&whole);
    assert_eq!(whole_text.lines().count(), 1 + 8);
    assert_level_outputs_filled(&whole_text);

    let killed = dir.path().join("killed.csv");
    kill_after_rows(&plan, &killed, 2);
    let left = std::fs::read(&killed).unwrap();
    let text = String::from_utf8_lossy(&left);
    let rows = text.lines().count() - 1;
    assert!((2..8).contains(&rows), "killed mid-run with {rows} rows");
    let complete_lines: Vec<&str> = text
        .split_inclusive('\n')
        .filter(|l| l.ends_with('\n'))
        .collect();
    for line in complete_lines.iter().skip(1) {
        assert!(
            whole_text.contains(*line),
            "every complete row is a row of the uninterrupted run: {line}"
        );
    }
    // As if the kill had come in the middle of writing a row.
    let mut cut = left.clone();
    cut.extend_from_slice(b"7,3f0a9,2300,0.3,50,0.3,,false,,61.2");
    std::fs::write(&killed, &cut).unwrap();
    let out = ok(&["scan", s(&plan), "--out", s(&killed)]);
    let report = stderr(&out);
    assert!(
        report.contains(&format!("({rows} resumed, {} computed", 8 - rows)),
        "{report}"
    );
    assert_eq!(
        read(&killed),
        whole_text,
        "resumed rows equal the uninterrupted run's"
    );
    let again = ok(&["scan", s(&plan), "--out", s(&killed)]);
    assert!(
        stderr(&again).contains("(8 resumed, 0 computed"),
        "{}",
        stderr(&again)
    );
}

#[test]
fn plans_with_errors_are_refused_naming_the_plan_the_axis_and_the_value() {
    let dir = tempfile::tempdir().unwrap();
    let bad = |name: &str, text: &str, needles: &[&str]| {
        let plan = write(dir.path(), name, text);
        let out_path = dir.path().join(format!("{name}.csv"));
        fails_with(&["scan", s(&plan), "--out", s(&out_path)], needles);
        assert!(!out_path.exists(), "{name}: nothing written");
    };
    bad(
        "mass.ron",
        &CURVE_PLAN.replace(
            "Range(key: \"surface.seed\", from: 1, to: 7, count: 7)",
            "List(key: \"vibrator.plate_mass_kg\", values: [2000, 50])",
        ),
        &[
            "mass.ron",
            "vibrator.plate_mass_kg",
            "50",
            "100 to 10000 kg",
        ],
    );
    bad(
        "key.ron",
        &CURVE_PLAN.replace("\"surface.seed\", from", "\"surface.sead\", from"),
        &["key.ron", "'surface.sead'", "surface.seed"],
    );
    bad(
        "syntax.ron",
        &CURVE_PLAN.replace("count: 7)", "count: 7"),
        &["syntax.ron:6:5", "Expected identifier"],
    );
    bad(
        "field.ron",
        &CURVE_PLAN.replace("outputs: (", "outputs: (resonanse: true, "),
        &["field.ron:", "resonanse"],
    );
    bad(
        "levels.ron",
        &CURVE_PLAN.replace(
            "Range(key: \"surface.seed\", from: 1, to: 7, count: 7)",
            "Cases(name: \"levels\", cases: [(label: \"a\", set: { \"drive_levels_pct\": \"10\" })])",
        ),
        &["levels.ron", "drive_levels_pct", "set them in the plan's `set`"],
    );
    bad(
        "repeat.ron",
        &CURVE_PLAN.replace(
            "Range(key: \"surface.seed\", from: 1, to: 7, count: 7)",
            "List(key: \"surface.seed\", values: [1, 2, 1])",
        ),
        &[
            "scenario 2 (surface.seed = 1)",
            "scenario 0 (surface.seed = 1) is the same",
        ],
    );
    bad(
        "base.ron",
        &CURVE_PLAN.replace("\"paper-reference\"", "\"fig9-nothing\""),
        &["fig9-nothing", "no such preset"],
    );
    let plan = write(dir.path(), "ok.ron", CURVE_PLAN);
    for shard in ["0/3", "4/3", "2"] {
        fails_with(&["scan", s(&plan), "--shard", shard], &["--shard", "K/N"]);
    }
    let foreign = write(dir.path(), "foreign.csv", "a,b\n1,2\n");
    fails_with(
        &["scan", s(&plan), "--out", s(&foreign)],
        &["foreign.csv:1", "columns are not this plan's"],
    );
}

#[test]
fn calibrate_is_the_scan_of_its_printed_plan() {
    let dir = tempfile::tempdir().unwrap();
    let args = [
        "calibrate",
        "--preset",
        "fig4-seeds",
        "--mass-kg",
        "2100,2300",
        "--damping",
        "0.2,auto",
        "--levels",
        "30,90",
    ];
    let printed = ok(&[&args[..], &["--print-plan"]].concat());
    let plan = write(
        dir.path(),
        "calibration.ron",
        &String::from_utf8_lossy(&printed.stdout),
    );
    let rows = dir.path().join("calibration.csv");
    ok(&["scan", s(&plan), "--out", s(&rows)]);
    let table = String::from_utf8_lossy(&ok(&args).stdout).into_owned();
    let csv = read(&rows);
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let f90 = header
        .iter()
        .position(|c| *c == "resonance_hz_90pct")
        .unwrap();
    let table_rows: Vec<Vec<&str>> = table
        .lines()
        .skip(1)
        .map(|l| l.split_whitespace().collect())
        .collect();
    let csv_rows: Vec<Vec<&str>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(table_rows.len(), 4, "{table}");
    for (t, c) in table_rows.iter().zip(&csv_rows) {
        let scanned: f64 = c[f90].parse().unwrap();
        assert_eq!(t[7], format!("{scanned:.2}"), "{table}\n{csv}");
        assert_eq!(t[0], c[2], "mass");
    }
}

#[test]
fn a_failed_scenario_is_a_row_with_its_error_and_a_rerun_computes_it_again() {
    let dir = tempfile::tempdir().unwrap();
    let shipped = vibrocontact::scenario::PAPER_REFERENCE_RON;
    let imported = shipped.replacen(
        "kind: ProfileC,",
        "kind: Imported, imported_path: Some(\"site.csv\"),",
        1,
    );
    assert_ne!(imported, shipped);
    write(dir.path(), "site.ron", &imported);
    let plan = write(
        dir.path(),
        "site-plan.ron",
        r#"(
            base: "site.ron",
            set: { "surface.grid_spacing_m": 0.05 },
            axes: [List(key: "soil.poisson_ratio", values: [0.4, 0.45])],
            outputs: (displacements_at_forces_n: [320e3]),
        )"#,
    );
    let rows = dir.path().join("site-plan.csv");
    fails_with(
        &["scan", s(&plan), "--out", s(&rows)],
        &["2 scenario(s) failed", "site.csv"],
    );
    let text = read(&rows);
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 3, "{text}");
    assert!(
        lines[1].starts_with("0,") && lines[1].contains(",0.4,,") && lines[1].contains("site.csv")
    );
    let summary = read(&rows.with_extension("json"));
    assert!(
        summary.contains("\"failures\": [") && summary.contains("site.csv"),
        "{summary}"
    );
    // The measured surface arrives: a gently tilted plane under the 1.8 m x 1.0 m plate.
    let grid: String = (0..21)
        .map(|r| {
            let row: Vec<String> = (0..37)
                .map(|c| format!("{}", 1e-5 * f64::from(r + c)))
                .collect();
            row.join(",") + "\n"
        })
        .collect();
    write(dir.path(), "site.csv", &grid);
    let out = ok(&["scan", s(&plan), "--out", s(&rows)]);
    assert!(
        stderr(&out).contains("(0 resumed, 2 computed, 0 failed)"),
        "{}",
        stderr(&out)
    );
    let text = read(&rows);
    assert_eq!(
        text.lines().count(),
        3,
        "the error rows are replaced: {text}"
    );
    assert!(
        text.lines().skip(1).all(|l| l.ends_with(',')),
        "no error left: {text}"
    );
}
