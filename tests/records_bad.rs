//! Reading field records (docs/model.md#field-records): the split into sweeps, the pilot
//! correlation of a record with itself, and every bad record refused with the file and line
//! named.

use std::f64::consts::PI;
use std::path::{Path, PathBuf};

use vibrocontact::records::{
    AnalysisOptions, PilotColumn, SplitBy, analyze_record, read_record, weighted_sum_force_n,
};

const HEADER: &str = "time_s,reaction_mass_accel_m_s2,base_plate_accel_m_s2";
const FS_HZ: f64 = 400.0;

/// A sweep-like pair of accelerations at sample k: a tapered chirp from 8 to 80 Hz over 12 s.
fn accelerations(k: usize) -> (f64, f64) {
    let t = k as f64 / FS_HZ;
    let taper = (PI * t / 13.0).sin().max(0.0);
    let phase = 2.0 * PI * (8.0 * t + 3.0 * t * t);
    (
        -10.0 * taper * phase.sin(),
        5.0 * taper * (phase - 0.4).sin(),
    )
}

/// Rows `time,a_rm,a_bp` of `samples` samples from t = 0.
fn rows(samples: usize) -> Vec<String> {
    (0..samples)
        .map(|k| {
            let (a_rm, a_bp) = accelerations(k);
            format!("{},{a_rm:e},{a_bp:e}", k as f64 / FS_HZ)
        })
        .collect()
}

struct Scratch {
    dir: tempfile::TempDir,
}

impl Scratch {
    fn new() -> Self {
        Scratch {
            dir: tempfile::tempdir().unwrap(),
        }
    }

    fn write(&self, name: &str, text: &str) -> PathBuf {
        let path = self.dir.path().join(name);
        std::fs::write(&path, text).unwrap();
        path
    }
}

fn pilot() -> PilotColumn {
    PilotColumn::IfPresent("pilot".into())
}

/// The error reading `text`, which must name `file:line` and contain every needle.
fn read_error(text: &str, line: usize, needles: &[&str]) -> String {
    let s = Scratch::new();
    let path = s.write("bad.csv", text);
    let message = read_record(&path, &pilot()).unwrap_err().to_string();
    check(&message, &path, line, needles);
    message
}

fn check(message: &str, path: &Path, line: usize, needles: &[&str]) {
    let at = format!("{}:{line}", path.display());
    assert!(message.contains(&at), "'{at}' not in: {message}");
    for needle in needles {
        assert!(message.contains(needle), "'{needle}' not in: {message}");
    }
}

fn text(header: &str, rows: &[String]) -> String {
    format!("{header}\n{}\n", rows.join("\n"))
}

#[test]
fn a_drive_level_column_splits_the_sweeps_and_comments_are_skipped() {
    let mut lines = vec![
        "# a comment".to_string(),
        format!("{HEADER},drive_level_pct"),
    ];
    for level in [10, 50, 90] {
        lines.extend(rows(6).into_iter().map(|r| format!("{r},{level}")));
    }
    let s = Scratch::new();
    let path = s.write("three.csv", &(lines.join("\n") + "\n"));
    let record = read_record(&path, &pilot()).unwrap();
    assert_eq!(record.split_by, SplitBy::DriveLevel);
    assert_eq!(record.split_by.label_column(), "level_pct");
    let labels: Vec<f64> = record.segments.iter().map(|s| s.label).collect();
    assert_eq!(labels, vec![10.0, 50.0, 90.0]);
    let lines: Vec<[usize; 2]> = record
        .segments
        .iter()
        .map(|s| [s.first_line, s.last_line])
        .collect();
    assert_eq!(lines, vec![[3, 8], [9, 14], [15, 20]]);
    for segment in &record.segments {
        assert_eq!(segment.len(), 6);
        assert!((segment.sample_rate_hz - FS_HZ).abs() < 1e-6);
        assert_eq!(segment.base_plate_accel_m_s2[1], accelerations(1).1);
        assert!(segment.pilot.is_none());
    }
}

#[test]
fn a_sweep_column_splits_too_and_unread_columns_are_listed() {
    let mut lines = vec![format!("geophone,{HEADER},sweep,pilot")];
    for sweep in [1, 2] {
        lines.extend(rows(4).into_iter().map(|r| format!("0.5,{r},{sweep},0.1")));
    }
    let s = Scratch::new();
    let path = s.write("two.csv", &(lines.join("\n") + "\n"));
    let record = read_record(&path, &PilotColumn::None).unwrap();
    assert_eq!(record.split_by, SplitBy::Sweep);
    assert_eq!(record.segments.len(), 2);
    assert_eq!(record.pilot_column, None);
    assert_eq!(
        record.ignored_columns,
        vec!["geophone".to_string(), "pilot".to_string()]
    );
    assert_eq!(record.segments[1].reaction_mass_accel_m_s2.len(), 4);
    let with_pilot = read_record(&path, &pilot()).unwrap();
    assert_eq!(with_pilot.pilot_column.as_deref(), Some("pilot"));
    assert_eq!(with_pilot.segments[0].pilot, Some(vec![0.1; 4]));
    let e = read_record(&path, &PilotColumn::Required("sweep".into())).unwrap_err();
    assert!(e.to_string().contains("pilot column = sweep"), "{e}");
}

#[test]
fn a_record_correlates_with_itself_at_one_at_lag_zero() {
    // The pilot column holds the record's own weighted-sum ground force.
    let (m_rm, m_bp) = (4000.0, 2200.0);
    let samples = (13.0 * FS_HZ) as usize + 1;
    let body: Vec<String> = (0..samples)
        .map(|k| {
            let (a_rm, a_bp) = accelerations(k);
            let f_ws = weighted_sum_force_n(&[a_rm], &[a_bp], m_rm, m_bp)[0];
            format!("{},{a_rm:e},{a_bp:e},{f_ws:e}", k as f64 / FS_HZ)
        })
        .collect();
    let s = Scratch::new();
    let path = s.write("self.csv", &text(&format!("{HEADER},ground"), &body));
    let record = read_record(&path, &PilotColumn::Required("ground".into())).unwrap();
    let analysis = analyze_record(&record, &AnalysisOptions::new(m_rm, m_bp)).unwrap();
    let c = analysis.sweeps[0].pilot_correlation.as_ref().unwrap();
    assert!((c.peak - 1.0).abs() < 1e-6, "{}", c.peak);
    assert_eq!(c.lag_s, 0.0);
    // With the plate mass wrong, the pilot is no longer the ground force.
    let wrong = analyze_record(&record, &AnalysisOptions::new(m_rm, 4.0 * m_bp)).unwrap();
    assert!(wrong.sweeps[0].pilot_correlation.as_ref().unwrap().peak < 0.99);
}

#[test]
fn an_empty_file_or_one_without_rows_is_refused() {
    let s = Scratch::new();
    for text in ["", "# only a comment\n"] {
        let path = s.write("empty.csv", text);
        let e = read_record(&path, &pilot()).unwrap_err().to_string();
        assert!(
            e.contains(&path.display().to_string()) && e.contains("empty"),
            "{e}"
        );
    }
    read_error(
        "# c\n# c\ntime_s,reaction_mass_accel_m_s2,base_plate_accel_m_s2\n",
        3,
        &["no data rows"],
    );
}

#[test]
fn missing_columns_are_listed_with_what_was_found_and_required() {
    let e = read_error(
        &text("time_s,reaction_mass_accel_m_s2,plate_accel", &rows(3)),
        1,
        &[
            "missing column(s) 'base_plate_accel_m_s2'",
            "found 'time_s', 'reaction_mass_accel_m_s2', 'plate_accel'",
            "required time_s,reaction_mass_accel_m_s2,base_plate_accel_m_s2",
        ],
    );
    assert!(!e.contains("panicked"));
    let s = Scratch::new();
    let path = s.write("nopilot.csv", &text(HEADER, &rows(3)));
    let e = read_record(&path, &PilotColumn::Required("pilot".into()))
        .unwrap_err()
        .to_string();
    check(&e, &path, 1, &["missing column(s) 'pilot'"]);
    read_error(
        &text(&format!("{HEADER},sweep,drive_level_pct"), &rows(3)),
        1,
        &["both 'sweep' and 'drive_level_pct'"],
    );
    read_error(
        &text(
            "time_s,time_s,reaction_mass_accel_m_s2,base_plate_accel_m_s2",
            &rows(3),
        ),
        1,
        &["appears twice"],
    );
}

#[test]
fn bad_numbers_name_the_line_and_column() {
    let mut body = rows(5);
    body[2] = "0.005,abc,1.0".to_string();
    read_error(
        &text(HEADER, &body),
        4,
        &[":4:2", "reaction_mass_accel_m_s2: 'abc' is not a number"],
    );
    for bad in ["NaN", "inf", "-inf"] {
        let mut body = rows(5);
        body[3] = format!("0.0075,1.0,{bad}");
        read_error(
            &text(HEADER, &body),
            5,
            &[":5:3", "base_plate_accel_m_s2", "is not finite"],
        );
    }
    let mut body = rows(5);
    body[1] = "0.0025,1.0".to_string();
    read_error(
        &text(HEADER, &body),
        3,
        &["2 fields where the header has 3"],
    );
}

#[test]
fn decreasing_or_non_uniform_time_names_the_line() {
    let mut body = rows(6);
    body[3] = body[3].replacen("0.0075", "0.0049", 1);
    read_error(
        &text(HEADER, &body),
        5,
        &[
            ":5:1",
            "time_s = 0.0049 does not increase (previous 0.005 at line 4)",
        ],
    );
    let mut body = rows(6);
    body[4] = body[4].replacen("0.01", "0.0101", 1);
    read_error(
        &text(HEADER, &body),
        6,
        &[":6:1", "non-uniform time", "line 5"],
    );
    // A dropped sample is a doubled step.
    let mut body = rows(6);
    body.remove(3);
    read_error(&text(HEADER, &body), 5, &["non-uniform time"]);
}

#[test]
fn a_split_value_may_start_only_one_sweep_and_a_sweep_needs_two_samples() {
    let mut body: Vec<String> = rows(3).into_iter().map(|r| format!("{r},10")).collect();
    body.extend(rows(3).into_iter().map(|r| format!("{r},50")));
    body.extend(rows(3).into_iter().map(|r| format!("{r},10")));
    read_error(
        &text(&format!("{HEADER},drive_level_pct"), &body),
        8,
        &["drive_level_pct = 10 starts a second sweep", "lines 2-4"],
    );
    let mut body: Vec<String> = rows(3).into_iter().map(|r| format!("{r},1")).collect();
    body.push(format!("{},2", rows(1)[0]));
    read_error(
        &text(&format!("{HEADER},sweep"), &body),
        5,
        &["single sample"],
    );
}

#[test]
fn a_sweep_too_short_or_too_coarse_for_the_analysis_names_its_lines() {
    let s = Scratch::new();
    let options = AnalysisOptions::new(4000.0, 2200.0);
    let short = s.write(
        "short.csv",
        &format!("# note\n{}", text(HEADER, &rows(2000))),
    );
    let record = read_record(&short, &pilot()).unwrap();
    let e = analyze_record(&record, &options).unwrap_err().to_string();
    check(
        &e,
        &short,
        3,
        &[
            "lines 3-2002",
            "lasts 4.99",
            "too short to hold the sweep (sweep.duration_s = 12 s)",
        ],
    );
    let coarse: Vec<String> = (0..1400)
        .map(|k| {
            format!(
                "{},{},{}",
                k as f64 * 0.01,
                (k as f64).sin(),
                (k as f64).cos()
            )
        })
        .collect();
    let path = s.write("coarse.csv", &text(HEADER, &coarse));
    let record = read_record(&path, &pilot()).unwrap();
    let e = analyze_record(&record, &options).unwrap_err().to_string();
    check(
        &e,
        &path,
        2,
        &[
            "sampled at 100.0 Hz",
            "a sweep to sweep.end_hz = 80 Hz needs at least 320 Hz",
        ],
    );
    let quiet: Vec<String> = (0..5201)
        .map(|k| format!("{},0.5,1.0", k as f64 / FS_HZ))
        .collect();
    let path = s.write("quiet.csv", &text(HEADER, &quiet));
    let record = read_record(&path, &pilot()).unwrap();
    let e = analyze_record(&record, &options).unwrap_err().to_string();
    check(&e, &path, 2, &["reaction_mass_accel_m_s2 is constant"]);
}

#[test]
fn bad_analysis_options_are_named() {
    let bad = |change: fn(&mut AnalysisOptions)| {
        let mut o = AnalysisOptions::new(4000.0, 2200.0);
        change(&mut o);
        o.validate().unwrap_err().to_string()
    };
    assert!(bad(|o| o.reaction_mass_kg = -1.0).contains("reaction_mass_kg = -1"));
    assert!(bad(|o| o.plate_mass_kg = f64::NAN).contains("plate_mass_kg = NaN"));
    assert!(bad(|o| o.end_hz = 5.0).contains("sweep.end_hz = 5"));
    assert!(bad(|o| o.sweep_duration_s = 0.0).contains("sweep.duration_s = 0"));
}

#[test]
fn a_record_too_large_for_memory_is_refused_before_reading() {
    let s = Scratch::new();
    let path = s.write("huge.csv", &text(HEADER, &rows(100)));
    // A sparse file of 8 TiB: its first lines set the row length, the size the row count.
    std::fs::OpenOptions::new()
        .write(true)
        .open(&path)
        .unwrap()
        .set_len(1 << 43)
        .unwrap();
    let e = read_record(&path, &pilot()).unwrap_err().to_string();
    assert!(
        e.contains("huge.csv") && e.contains("rows") && e.contains("MiB of memory"),
        "{e}"
    );
}
