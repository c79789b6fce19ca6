//! `vibrocontact figures`, run as a user runs it: the files it writes for a variant study, a
//! power-law study and a dynamics scenario, and its refusal to overwrite.

use std::path::Path;
use std::process::{Command, Output};

use vibrocontact::presets::SHIPPED;

fn vibrocontact(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_vibrocontact"))
        .args(args)
        .env(
            "VIBROCONTACT_PRESET_DIR",
            concat!(env!("CARGO_TARGET_TMPDIR"), "/no-user-presets"),
        )
        .output()
        .expect("the binary runs")
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

fn ok(args: &[&str]) -> Output {
    let out = vibrocontact(args);
    assert!(
        out.status.success(),
        "{args:?} failed: {}",
        text(&out.stderr)
    );
    out
}

/// Sorted file names in `dir`.
fn files(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

/// Check the three files of `stem`: a PNG, an SVG naming `legend`, a CSV with `header`.
fn check_figure(dir: &Path, stem: &str, header: &str, legend: &str) -> String {
    let png = std::fs::read(dir.join(format!("{stem}.png"))).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "{stem}.png");
    let svg = std::fs::read_to_string(dir.join(format!("{stem}.svg"))).unwrap();
    assert!(
        svg.starts_with("<svg") && svg.contains(legend),
        "{stem}.svg"
    );
    let csv = std::fs::read_to_string(dir.join(format!("{stem}.csv"))).unwrap();
    assert_eq!(csv.lines().next(), Some(header), "{stem}.csv");
    assert!(csv.lines().count() > 2, "{stem}.csv");
    csv
}

fn shipped_text(name: &str) -> &'static str {
    SHIPPED.iter().find(|(n, _)| *n == name).unwrap().1
}

/// Every file in `dir` has the mode a newly created file gets (not a temporary file's 0600).
fn assert_usual_modes(dir: &Path) {
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let mode = |p: &Path| std::fs::metadata(p).unwrap().permissions().mode() & 0o777;
        let created = tempfile::tempdir().unwrap();
        let usual = created.path().join("created");
        std::fs::File::create(&usual).unwrap();
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            assert_eq!(mode(&path), mode(&usual), "{}", path.display());
        }
    }
}

#[test]
fn a_variant_study_writes_its_curves_and_height_maps_and_never_overwrites() {
    let dir = tempfile::tempdir().unwrap();
    let out_dir = dir.path().join("figures");
    let out = ok(&[
        "figures",
        "--preset",
        "fig4a-profiles",
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    let stems = ["fig4a-profiles", "fig4a-profiles-height-maps"];
    let expected: Vec<String> = {
        let mut v: Vec<String> = stems
            .iter()
            .flat_map(|s| ["csv", "png", "svg"].map(|e| format!("{s}.{e}")))
            .collect();
        v.sort();
        v
    };
    assert_eq!(files(&out_dir), expected);
    assert_usual_modes(&out_dir);
    let curves = check_figure(
        &out_dir,
        "fig4a-profiles",
        "series,displacement_mm,force_kn",
        "profile c (reference)",
    );
    for label in ["profile a", "profile b", "profile c (reference)", "flat"] {
        let last = curves
            .lines()
            .rfind(|l| l.starts_with(&format!("{label},")))
            .unwrap_or_else(|| panic!("no {label} rows"));
        let force_kn: f64 = last.split(',').nth(2).unwrap().parse().unwrap();
        assert!(force_kn >= 600.0, "{label} ends at {force_kn} kN");
    }
    let maps = check_figure(
        &out_dir,
        "fig4a-profiles-height-maps",
        "map,x_mm,y_mm,height_mm",
        "profile b",
    );
    assert_eq!(maps.lines().count(), 1 + 3 * 200 * 360, "three 5 mm maps");
    let stdout = text(&out.stdout);
    assert!(
        stdout.contains("fig4a-profiles-height-maps.{png,svg,csv}"),
        "{stdout}"
    );
    let stderr = text(&out.stderr);
    assert!(
        stderr.contains("2 figures (6 files)") && !stderr.contains('\r'),
        "no progress bar when stderr is not a terminal: {stderr}"
    );

    let before = std::fs::read(out_dir.join("fig4a-profiles.csv")).unwrap();
    let again = vibrocontact(&[
        "figures",
        "--preset",
        "fig4a-profiles",
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    assert!(!again.status.success());
    let err = text(&again.stderr);
    assert!(
        err.contains("already exists") && err.contains("--force"),
        "{err}"
    );
    assert_eq!(
        std::fs::read(out_dir.join("fig4a-profiles.csv")).unwrap(),
        before
    );
    assert_eq!(files(&out_dir), expected, "nothing added or left behind");
}

#[test]
fn power_law_and_dynamics_presets_write_their_figures_and_force_replaces_them() {
    let dir = tempfile::tempdir().unwrap();
    let coarse = |name: &str, from: &str, to: &str| {
        let text = shipped_text(name).replacen(from, to, 1);
        assert_ne!(text, shipped_text(name));
        let path = dir.path().join(format!("quick-{name}.ron"));
        std::fs::write(&path, text).unwrap();
        path.to_string_lossy().into_owned()
    };
    let power_law = coarse(
        "fig2-power-law",
        "grid_spacing_m: 0.0025",
        "grid_spacing_m: 0.01",
    );
    let dynamics = coarse(
        "fig7-winkler",
        "drive_levels_pct: [10.0, 20.0, 30.0, 40.0, 50.0, 60.0, 70.0, 80.0, 90.0]",
        "drive_levels_pct: [10.0, 90.0]",
    );
    let out_dir = dir.path().join("out");
    let args = [
        "figures",
        "--preset",
        &power_law,
        &dynamics,
        "--out",
        out_dir.to_str().unwrap(),
    ];
    ok(&args);
    assert_eq!(files(&out_dir).len(), 3 * 6);
    let fig2 = check_figure(
        &out_dir,
        "quick-fig2-power-law",
        "series,displacement_mm,force_kn",
        "n = 8 numeric",
    );
    for n in ["1", "2", "4", "8"] {
        assert!(fig2.contains(&format!("\nn = {n} analytic,")), "n = {n}");
    }
    let d = "quick-fig7-winkler";
    check_figure(
        &out_dir,
        &format!("{d}-force-displacement"),
        "series,displacement_mm,force_kn",
        "Winkler fit, 50 units",
    );
    check_figure(
        &out_dir,
        &format!("{d}-acceleration"),
        "series,time_s,acceleration_per_drive_level_m_per_s2",
        "90 %",
    );
    check_figure(
        &out_dir,
        &format!("{d}-transfer-amplitude"),
        "series,frequency_hz,h_m_per_n",
        "resonance",
    );
    let phase = check_figure(
        &out_dir,
        &format!("{d}-transfer-phase"),
        "series,frequency_hz,phase_deg",
        "10 %",
    );
    assert!(phase.lines().skip(1).all(|l| {
        let p: f64 = l.split(',').nth(2).unwrap().parse().unwrap();
        p > -180.0 && p <= 180.0
    }));
    let resonance = check_figure(
        &out_dir,
        &format!("{d}-resonance"),
        "series,drive_level_pct,resonance_hz",
        "resonance",
    );
    let picks: Vec<f64> = resonance
        .lines()
        .filter(|l| l.starts_with("resonance,") || l.starts_with("resonance (lost contact),"))
        .map(|l| l.split(',').nth(2).unwrap().parse().unwrap())
        .collect();
    assert_eq!(picks.len(), 2);
    assert!(picks[0] > picks[1] + 10.0, "the resonance falls: {picks:?}");

    let refused = vibrocontact(&args);
    assert!(!refused.status.success());
    let mut forced = vec!["--force"];
    forced.extend_from_slice(&args);
    ok(&forced);
    assert_eq!(files(&out_dir).len(), 3 * 6);
}

#[test]
fn unknown_presets_are_refused_before_anything_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let out_dir = dir.path().join("out");
    let out = vibrocontact(&[
        "figures",
        "--preset",
        "fig4a-profiles",
        "fig9-nothing",
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    assert!(!out.status.success());
    let err = text(&out.stderr);
    assert!(
        err.contains("fig9-nothing") && err.contains("no such preset"),
        "{err}"
    );
    assert!(!out_dir.exists());
}

/// The field experiment's presets draw Fig. 8 from the model (one curve per Devine level in
/// each panel) and Fig. 11 at their receiver.
#[test]
fn the_field_presets_draw_fig8_and_fig11_from_the_model() {
    let dir = tempfile::tempdir().unwrap();
    let out_dir = dir.path().join("figures");
    ok(&[
        "figures",
        "--preset",
        "fig8-field-spectra",
        "fig11-signature",
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    let fig8c = check_figure(
        &out_dir,
        "fig8-field-spectra-fig8c-weighted-sum",
        "series,frequency_hz,f_ws_per_l_kn_per_hz",
        "90 %",
    );
    let levels: Vec<&str> = {
        let mut names: Vec<&str> = fig8c
            .lines()
            .skip(1)
            .filter_map(|l| l.split(',').next())
            .collect();
        names.dedup();
        names
    };
    assert_eq!(
        levels,
        [
            "5 %", "10 %", "20 %", "30 %", "40 %", "50 %", "60 %", "70 %", "80 %", "90 %"
        ]
    );
    // Under ground-force control the weighted sum's fundamental is L F_max at every level: a
    // linear sweep of amplitude A over B Hz in T s has the amplitude spectrum |X(f)| / f_s =
    // (A / 2) sqrt(T / B) inside the band (stationary phase), so Fig. 8c is flat at
    // 275 kN / 2 sqrt(12 / 72) = 56.1 kN/Hz; the median over 12-75 Hz within 1 % per level.
    let expected_kn_per_hz = 275.0 / 2.0 * (12.0f64 / 72.0).sqrt();
    for level in &levels {
        let mut values: Vec<f64> = fig8c
            .lines()
            .filter(|l| l.starts_with(&format!("{level},")))
            .filter_map(|l| {
                let mut cells = l.split(',').skip(1).map(|c| c.parse::<f64>().ok());
                let (f, v) = (cells.next()??, cells.next()??);
                (12.0..=75.0).contains(&f).then_some(v)
            })
            .collect();
        values.sort_by(f64::total_cmp);
        let median = values[values.len() / 2];
        assert!(
            (median / expected_kn_per_hz - 1.0).abs() < 0.01,
            "{level}: median {median} kN/Hz, expected {expected_kn_per_hz}"
        );
    }
    for stem in ["fig8a-reaction-mass", "fig8b-base-plate"] {
        check_figure(
            &out_dir,
            &format!("fig8-field-spectra-{stem}"),
            if stem.starts_with("fig8a") {
                "series,frequency_hz,a_r_per_l_m_per_s2_per_hz"
            } else {
                "series,frequency_hz,a_b_per_l_m_per_s2_per_hz"
            },
            "5 %",
        );
    }
    let geophone = check_figure(
        &out_dir,
        "fig11-signature-signature-geophone",
        "series,time_ms,correlation_per_envelope_peak",
        "fig11-signature (850 m)",
    );
    // The geophone's wavelet sits around the 1087 ms travel time.
    let times: Vec<f64> = geophone
        .lines()
        .skip(1)
        .filter_map(|l| l.split(',').nth(1)?.parse().ok())
        .collect();
    let (first, last) = (times[0], times[times.len() - 1]);
    assert!(first < 1087.3 && last > 1087.3, "{first} .. {last}");
    check_figure(
        &out_dir,
        "fig11-signature-signature-weighted-sum",
        "series,lag_ms,correlation_per_envelope_peak",
        "90 %",
    );
}
