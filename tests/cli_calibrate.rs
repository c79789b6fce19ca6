//! `vibrocontact calibrate`: the calibration scan the presets were made with.

mod common;
use common::cli::vibrocontact;

#[test]
fn the_scan_reproduces_the_paper_reference_calibration() {
    let out = vibrocontact(&[
        "calibrate",
        "--preset",
        "presets/paper-reference.ron",
        "--mass-kg",
        "2200",
        "--ratio",
        "3",
        "--damping",
        "0.18,auto",
        "--fraction",
        "0.034",
        "--levels",
        "10,90",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    let rows: Vec<Vec<&str>> = text
        .lines()
        .skip(1)
        .map(|l| l.split_whitespace().collect())
        .collect();
    assert_eq!(rows.len(), 2, "{text}");
    // mass, ratio, fraction, units, zeta, kept, f10, f90, decoupled, separation
    let f = |row: &[&str], k: usize| row[k].parse::<f64>().unwrap();
    assert_eq!(rows[0][3], "50");
    assert!(
        (f(&rows[0], 6) - 60.0).abs() < 3.0 && (f(&rows[0], 7) - 44.0).abs() < 3.0,
        "{text}"
    );
    assert!(
        f(&rows[0], 8) > 0.0,
        "the frequency target comes with decoupling: {text}"
    );
    assert!(
        f(&rows[1], 4) > 0.18 && f(&rows[1], 8) == 0.0,
        "auto damping keeps contact: {text}"
    );
}

#[test]
fn bad_scan_values_are_refused() {
    for (args, needle) in [
        (
            vec!["calibrate", "--damping", "lots"],
            "'lots' is not a number: expected 0 to 2",
        ),
        (vec!["calibrate", "--levels", "0,50"], "--levels"),
        (
            vec!["calibrate", "--mass-kg", "-5"],
            "-5 is outside 100 to 10000 kg",
        ),
    ] {
        let out = vibrocontact(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            !out.status.success() && err.contains(needle),
            "{args:?}: {err}"
        );
        assert!(!err.contains("panicked"), "{err}");
    }
}
