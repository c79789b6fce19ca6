//! The seed band of `fig4-seeds` (issue 13, point 4): the figure's lowest, median and highest
//! resonance per drive level are exactly those of a scan of the same seeds.

mod common;

use std::collections::BTreeMap;
use std::path::Path;

use common::cli::ok;
use vibrocontact::presets::SHIPPED;

/// `fig4-seeds` with its first three seeds, a 50 mm grid, a 3 s sweep and three levels.
fn quick_seeds(dir: &Path) -> std::path::PathBuf {
    let shipped = SHIPPED.iter().find(|(n, _)| *n == "fig4-seeds").unwrap().1;
    let cut = shipped.find("        (label: \"seed 4\"").unwrap();
    let end = shipped.rfind("    ],").unwrap();
    let mut text = format!("{}{}", &shipped[..cut], &shipped[end..]);
    for (from, to) in [
        ("grid_spacing_m: 0.010", "grid_spacing_m: 0.05"),
        ("duration_s: 12.0", "duration_s: 3.0"),
        (
            "drive_levels_pct: [10.0, 20.0, 30.0, 40.0, 50.0, 60.0, 70.0, 80.0, 90.0]",
            "drive_levels_pct: [10.0, 50.0, 90.0]",
        ),
    ] {
        assert!(text.contains(from), "{from}");
        text = text.replacen(from, to, 1);
    }
    let path = dir.join("quick-seeds.ron");
    std::fs::write(&path, text).unwrap();
    path
}

/// `series -> [(x, y)]` of a figure CSV.
fn figure_series(csv: &str) -> BTreeMap<String, Vec<(f64, f64)>> {
    let mut series: BTreeMap<String, Vec<(f64, f64)>> = BTreeMap::new();
    for line in csv.lines().skip(1) {
        let cells: Vec<&str> = line.rsplitn(3, ',').collect();
        let (y, x, name) = (cells[0], cells[1], cells[2]);
        series
            .entry(name.trim_matches('"').to_string())
            .or_default()
            .push((x.parse().unwrap(), y.parse().unwrap()));
    }
    series
}

#[test]
fn the_seed_band_is_the_spread_of_a_scan_of_the_seeds() {
    let dir = tempfile::tempdir().unwrap();
    let preset = quick_seeds(dir.path());
    let out = dir.path().join("figures");
    ok(&[
        "figures",
        "--preset",
        preset.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    let band = std::fs::read_to_string(out.join("quick-seeds-resonance-band.csv")).unwrap();
    assert!(out.join("quick-seeds-resonance-band.png").exists());
    assert!(
        out.join("quick-seeds.png").exists(),
        "the curves figure stays"
    );
    let series = figure_series(&band);
    let plan = dir.path().join("seeds.ron");
    std::fs::write(
        &plan,
        r#"(
            base: "quick-seeds.ron",
            axes: [Range(key: "surface.seed", from: 1, to: 3, count: 3)],
            outputs: (resonance: true),
        )"#,
    )
    .unwrap();
    let rows_path = dir.path().join("seeds.csv");
    ok(&[
        "scan",
        plan.to_str().unwrap(),
        "--out",
        rows_path.to_str().unwrap(),
    ]);
    let rows = std::fs::read_to_string(&rows_path).unwrap();
    let header: Vec<&str> = rows.lines().next().unwrap().split(',').collect();
    let rows: Vec<Vec<&str>> = rows
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    for (k, level) in [10, 50, 90].into_iter().enumerate() {
        let col = |name: &str| header.iter().position(|c| *c == name).unwrap();
        let f = col(&format!("resonance_hz_{level}pct"));
        let edge = col(&format!("resonance_at_band_edge_{level}pct"));
        let mut picks: Vec<f64> = rows
            .iter()
            .filter(|r| r[edge] == "false")
            .map(|r| r[f].parse().unwrap())
            .collect();
        assert_eq!(picks.len(), 3, "every seed has a peak at {level} %");
        picks.sort_by(f64::total_cmp);
        let drawn = |name: &str| {
            let points = series
                .iter()
                .find(|(n, _)| n.starts_with(name))
                .unwrap_or_else(|| panic!("no '{name}' in {band}"))
                .1;
            assert_eq!(points[k].0, f64::from(level));
            points[k].1
        };
        assert_eq!(drawn("lowest of 3 seeds"), picks[0], "{level} %");
        assert_eq!(drawn("median of 3 seeds"), picks[1], "{level} %");
        assert_eq!(drawn("highest of 3 seeds"), picks[2], "{level} %");
    }
}
