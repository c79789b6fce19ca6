//! The chart drawing against its files: PNG, SVG and CSV written, labels and hollow markers as
//! data, bad data refused.

use super::*;

fn figure() -> Figure {
    Figure {
        title: "test".into(),
        x_label: "frequency (Hz)".into(),
        y_label: "|H| (m/N)".into(),
        log_y: true,
        series: vec![
            FigureSeries::line("10 %", vec![(8.0, 1e-9), (50.0, 3e-8), (80.0, 2e-9)], 0),
            FigureSeries::points("resonance", vec![(50.0, 3e-8)], 1)
                .with_emphasis(Emphasis::Highlight),
        ],
        labels: Vec::new(),
    }
}

#[test]
fn hollow_markers_and_labels_are_drawn_and_written_as_data() {
    let dir = tempfile::tempdir().unwrap();
    let mut labelled = figure();
    labelled.series.push(FigureSeries {
        kind: SeriesKind::HollowPoints,
        ..FigureSeries::points("resonance (lost contact)", vec![(44.0, 2e-8)], 7)
    });
    labelled.labels.push(Label {
        at: (44.0, 2e-8),
        text: "off 2.6 s".into(),
        place: LabelPlace::Above,
    });
    labelled
        .write_all(dir.path(), "fig", Overwrite::Refuse)
        .unwrap();
    let svg = std::fs::read_to_string(dir.path().join("fig.svg")).unwrap();
    assert!(svg.contains("off 2.6 s"), "the label is drawn");
    assert!(
        svg.contains(r#"fill="none""#),
        "an open circle is drawn unfilled"
    );
    let csv = std::fs::read_to_string(dir.path().join("fig.csv")).unwrap();
    assert!(
        csv.ends_with("resonance (lost contact),4.4e1,2e-8\nlabel: off 2.6 s,4.4e1,2e-8\n"),
        "{csv}"
    );
    labelled.labels[0].at.1 = -1.0;
    let e = labelled
        .write_csv(&dir.path().join("bad.csv"), Overwrite::Refuse)
        .unwrap_err();
    assert!(e.to_string().contains("label 'off 2.6 s'"), "{e}");
}

#[test]
fn writes_png_svg_and_csv() {
    let dir = tempfile::tempdir().unwrap();
    figure()
        .write_all(dir.path(), "fig", Overwrite::Refuse)
        .unwrap();
    let png = std::fs::read(dir.path().join("fig.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    let svg = std::fs::read_to_string(dir.path().join("fig.svg")).unwrap();
    assert!(svg.contains("<svg") && svg.contains("resonance"));
    let csv = std::fs::read_to_string(dir.path().join("fig.csv")).unwrap();
    assert!(
        csv.starts_with("series,frequency_hz,h_m_per_n\n10 %,8e0,1e-9\n"),
        "{csv}"
    );
    assert!(
        figure()
            .write_png(&dir.path().join("fig.png"), Overwrite::Refuse)
            .is_err()
    );
    // Only the three files: no temporary files are left behind.
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 3);
}

#[test]
fn refuses_non_finite_and_empty_data() {
    let dir = tempfile::tempdir().unwrap();
    let mut bad = figure();
    bad.series[0].points.push((f64::NAN, 1.0));
    let e = bad
        .write_csv(&dir.path().join("bad.csv"), Overwrite::Refuse)
        .unwrap_err();
    assert!(e.to_string().contains("unplottable"), "{e}");
    let mut empty = figure();
    empty.series.clear();
    assert!(
        empty
            .write_png(&dir.path().join("e.png"), Overwrite::Refuse)
            .is_err()
    );
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
}

#[test]
fn log_log_charts_refuse_non_positive_x_and_draw_decades() {
    let dir = tempfile::tempdir().unwrap();
    let log_log = Layout {
        log_x: true,
        legend: LegendPosition::Auto,
    };
    let mut chart = figure();
    chart
        .write_all_with(dir.path(), "ok", Overwrite::Refuse, &log_log)
        .unwrap();
    let svg = std::fs::read_to_string(dir.path().join("ok.svg")).unwrap();
    for label in ["\n1\n", "\n10\n", "\n100\n", "\n1e-9\n", "\n1e-7\n"] {
        assert!(svg.contains(label), "tick label {label:?}");
    }
    chart.series[0].points.push((0.0, 1e-9));
    let e = chart
        .write_all_with(dir.path(), "bad", Overwrite::Refuse, &log_log)
        .unwrap_err();
    assert!(e.to_string().contains("unplottable point (0, "), "{e}");
    chart
        .write_all(dir.path(), "linear", Overwrite::Refuse)
        .unwrap();
}

#[test]
fn one_decade_log_axes_are_labelled_at_both_ends() {
    let ((_, _), (y0, y1)) = figure().ranges(&Layout::default());
    assert!(y0 < 1e-9 && y0 > 0.999e-9 && y1 > 1e-7 && y1 < 1.001e-7);
    assert_eq!(log_tick_label(2e-9), "2e-9");
    assert_eq!(log_tick_label(0.01), "0.01");
    assert_eq!(log_tick_label(100.0), "100");
}

#[test]
fn the_automatic_legend_takes_an_empty_corner_or_makes_room() {
    let rising = Figure {
        series: vec![FigureSeries::line(
            "rising",
            (0..50).map(|k| (k as f64, k as f64)).collect(),
            0,
        )],
        log_y: false,
        ..figure()
    };
    let auto = Layout {
        log_x: false,
        legend: LegendPosition::Auto,
    };
    let ranges = rising.ranges(&auto);
    let (corner, crowded) = rising.legend_position(&auto, ranges);
    assert!(!crowded);
    assert!(
        matches!(corner, SeriesLabelPosition::UpperLeft),
        "{corner:?}"
    );
    assert!(matches!(
        rising.legend_position(&Layout::default(), ranges).0,
        SeriesLabelPosition::MiddleRight
    ));
    let everywhere = Figure {
        series: vec![FigureSeries::line(
            "sine",
            (0..400)
                .map(|k| (k as f64, (k as f64 * 0.3).sin()))
                .collect(),
            0,
        )],
        log_y: false,
        ..figure()
    };
    let ranges = everywhere.ranges(&auto);
    assert!(
        everywhere.legend_position(&auto, ranges).1,
        "no free corner"
    );
    let (y0, y1) = everywhere.with_legend_headroom(ranges.1);
    assert_eq!(y0, ranges.1.0);
    assert!(y1 > ranges.1.1 + 0.1 * (ranges.1.1 - ranges.1.0));
}

#[test]
fn series_take_explicit_colours() {
    let s = FigureSeries::line("x", vec![(0.0, 1.0)], 3).with_rgb([1, 2, 3]);
    assert_eq!((s.colour, s.rgb), (3, Some([1, 2, 3])));
}
