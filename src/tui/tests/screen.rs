//! What the screen shows and what leaves it: the layout the mouse hits and the list scroll
//! use, `e` exporting exactly the series and labels drawn, and decoupled levels marked.

use crossterm::event::{KeyCode, KeyModifiers};

use super::super::app::Effect;
use super::super::results::LevelSpectrum;
use super::{app_with_results, press, render_with_layout, synthetic_results};

/// The fields of one CSV line (double-quoted fields may hold commas and doubled quotes).
fn csv_fields(line: &str) -> Vec<String> {
    let mut fields = vec![String::new()];
    let mut quoted = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                chars.next();
                fields.last_mut().unwrap().push('"');
            }
            ('"', _) => quoted = !quoted,
            (',', false) => fields.push(String::new()),
            _ => fields.last_mut().unwrap().push(c),
        }
    }
    fields
}

/// Series name → points, in drawing order (a name drawn in pieces gathers its pieces); a
/// label is the series `label: <text>` at its point, as the CSV writes it.
type SeriesByName = std::collections::BTreeMap<String, Vec<(f64, f64)>>;

fn drawn_series(chart: &vibrocontact::figures::chart::Chart) -> SeriesByName {
    let mut out = SeriesByName::new();
    for s in chart.series.iter().filter(|s| !s.points.is_empty()) {
        out.entry(s.name.clone())
            .or_default()
            .extend(s.points.iter().copied());
    }
    for label in &chart.labels {
        out.entry(label.csv_name()).or_default().push(label.at);
    }
    out
}

fn exported_series(path: &std::path::Path) -> SeriesByName {
    let text = std::fs::read_to_string(path).unwrap();
    let mut out = SeriesByName::new();
    for line in text.lines().skip(1) {
        let f = csv_fields(line);
        assert_eq!(f.len(), 3, "{line}");
        out.entry(f[0].clone())
            .or_default()
            .push((f[1].parse().unwrap(), f[2].parse().unwrap()));
    }
    out
}

#[test]
fn export_writes_exactly_the_series_drawn_pins_and_variants_included() {
    let mut app = app_with_results();
    let base = synthetic_results(1);
    let results = app.results.as_mut().unwrap();
    results.variants.push(crate::tui::results::VariantResults {
        label: "rougher, 4 mm".to_string(),
        curve: base.curve.iter().map(|&(d, f)| (d * 1.8, f)).collect(),
        spectra: base
            .spectra
            .iter()
            .map(|s| LevelSpectrum {
                resonance_hz: s.resonance_hz.map(|f| f - 5.0),
                ..s.clone()
            })
            .collect(),
    });
    for stretch in [1.2, 1.5] {
        assert_eq!(press(&mut app, KeyCode::Right), Effect::Recompute);
        press(&mut app, KeyCode::Char('c'));
        let results = app.results.as_mut().unwrap();
        results.curve.iter_mut().for_each(|p| p.0 *= stretch);
        results
            .spectra
            .iter_mut()
            .for_each(|s| s.resonance_hz = s.resonance_hz.map(|f| f * stretch));
    }
    assert_eq!(app.pins.len(), 2);
    assert_ne!(app.pins[0].label, app.pins[1].label);
    let (_, wide) = render_with_layout(&mut app, 120, 36);
    press(&mut app, KeyCode::Tab);
    let (_, window) = render_with_layout(&mut app, 120, 36);
    let drawn: Vec<_> = wide.charts.iter().chain(&window.charts).collect();
    assert!(
        drawn.iter().all(|c| c.area.x >= wide.params.right()),
        "the charts sit right of the parameters"
    );
    let panes: Vec<&str> = drawn.iter().map(|c| c.pane.stem()).collect();
    assert_eq!(
        panes,
        [
            "force-displacement",
            "transfer",
            "resonance-vs-drive-level",
            "force-displacement",
            "transfer",
            "time-window"
        ]
    );
    let parent = tempfile::tempdir().unwrap();
    let dir = crate::tui::export::export(&app, parent.path()).unwrap();
    assert!(dir.starts_with(parent.path()));
    for chart in drawn {
        let on_screen = drawn_series(&chart.chart);
        let exported = exported_series(&dir.join(format!("{}.csv", chart.pane.stem())));
        assert_eq!(on_screen, exported, "{}", chart.pane.stem());
        if chart.pane != crate::tui::view::ChartPane::TimeWindow {
            let pins = on_screen.keys().filter(|n| n.starts_with("pinned")).count();
            assert_eq!(pins, 2, "{}: {:?}", chart.pane.stem(), on_screen.keys());
            assert!(on_screen.contains_key("rougher, 4 mm"));
        }
    }
    let transfer = exported_series(&dir.join("transfer.csv"));
    assert_eq!(
        transfer["resonance"].len(),
        2,
        "the levels that kept contact"
    );
    let resonance = exported_series(&dir.join("resonance-vs-drive-level.csv"));
    for (csv, name) in [(transfer, "resonance"), (resonance, "resonance picks")] {
        let open = &csv[&format!("{name} (lost contact)")];
        assert_eq!(open.len(), 1, "the 90 % level's open circle");
        assert_eq!(csv["label: off 0.42 s"], *open, "its label, at its point");
    }
}

/// The chart of `pane` as drawn at `width` x `height` (after `keys`), and the screen's text
/// inside the chart's area, row by row.
fn drawn_chart(
    keys: &[KeyCode],
    pane: crate::tui::view::ChartPane,
    width: u16,
    height: u16,
) -> (vibrocontact::figures::chart::Chart, Vec<String>) {
    let mut app = app_with_results();
    for &k in keys {
        press(&mut app, k);
    }
    let (screen, layout) = render_with_layout(&mut app, width, height);
    let drawn = layout
        .charts
        .into_iter()
        .find(|c| c.pane == pane)
        .expect("the chart is drawn");
    let a = drawn.area;
    let rows = screen
        .lines()
        .skip(usize::from(a.y))
        .take(usize::from(a.height))
        .map(|l| {
            l.chars()
                .skip(usize::from(a.x))
                .take(usize::from(a.width))
                .collect()
        })
        .collect();
    (drawn.chart, rows)
}

#[test]
fn decoupled_levels_are_open_circles_labelled_with_their_time_off_in_both_charts() {
    use crate::tui::view::ChartPane;
    use vibrocontact::figures::chart::SeriesRole;
    let results = synthetic_results(1);
    let top = &results.spectra[2];
    assert_eq!(
        top.decoupled_time_s,
        Some(0.42),
        "the 90 % level lost contact"
    );
    let picks = [
        (
            ChartPane::Resonance,
            &[][..],
            (top.level_pct, top.resonance_hz.unwrap()),
        ),
        (
            ChartPane::Transfer,
            &[KeyCode::Char('4')][..],
            (
                top.resonance_hz.unwrap(),
                top.peak_amplitude_m_per_n.unwrap(),
            ),
        ),
    ];
    for (pane, keys, pick) in picks {
        for (width, height) in [(80, 24), (100, 30)] {
            let (chart, rows) = drawn_chart(keys, pane, width, height);
            let open: Vec<_> = chart
                .series
                .iter()
                .filter(|s| s.role == SeriesRole::DecoupledMarkers)
                .collect();
            assert_eq!(open.len(), 1, "{pane:?}");
            assert_eq!(open[0].points, [pick], "{pane:?}: exactly the 90 % pick");
            let filled: Vec<(f64, f64)> = chart
                .series
                .iter()
                .filter(|s| s.role == SeriesRole::Markers)
                .flat_map(|s| s.points.iter().copied())
                .collect();
            assert_eq!(filled.len(), 2, "{pane:?}: the levels that kept contact");
            assert!(!filled.contains(&pick));
            let labels: Vec<(&str, (f64, f64))> = chart
                .labels
                .iter()
                .map(|l| (l.text.as_str(), l.at))
                .collect();
            assert_eq!(labels, [("off 0.42 s", pick)], "{pane:?}");
            let text = rows.join("\n");
            assert!(
                text.contains("off 0.42 s"),
                "{pane:?} at {width}x{height}, the label in the chart (the table is beside it):\n{text}"
            );
        }
    }
}

#[test]
fn the_mouse_selects_and_nudges_parameter_rows_only_inside_their_pane() {
    let mut app = app_with_results();
    let (_, layout) = render_with_layout(&mut app, 120, 36);
    let (y, row) = layout.param_rows[4];
    let inside = layout.params.x + 2;
    let mouse = |kind, column| crossterm::event::MouseEvent {
        kind,
        column,
        row: y,
        modifiers: KeyModifiers::NONE,
    };
    let down = crossterm::event::MouseEventKind::Down(crossterm::event::MouseButton::Left);
    app.on_mouse(mouse(down, layout.params.right() + 10), &layout);
    assert_ne!(app.selected, row, "a click on a chart selects no parameter");
    app.on_mouse(mouse(down, inside), &layout);
    assert_eq!(app.selected, row);
    assert_eq!(
        app.on_mouse(
            mouse(crossterm::event::MouseEventKind::ScrollUp, inside),
            &layout
        ),
        Effect::Recompute
    );
}

#[test]
fn the_parameter_list_scrolls_with_the_selection_without_drawing_changing_the_app() {
    let mut app = app_with_results();
    press(&mut app, KeyCode::End);
    let (_, layout) = render_with_layout(&mut app, 80, 24);
    let last = app.rows.len() - 1;
    assert!(layout.param_rows.iter().any(|&(_, k)| k == last));
    assert!(app.scroll > 0 && app.scroll == layout.param_first_line);
    // Drawing again from the kept position shows the same window.
    let (_, again) = render_with_layout(&mut app, 80, 24);
    assert_eq!(again.param_rows, layout.param_rows);
    press(&mut app, KeyCode::Home);
    let (_, top) = render_with_layout(&mut app, 80, 24);
    assert_eq!((top.param_first_line, app.scroll), (0, 0));
}
