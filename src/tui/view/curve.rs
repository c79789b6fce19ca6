//! The force–displacement pane: the contact curve with the flat plate, the model's fit, the
//! selected level's load band, pinned runs and the preset's variants.

use ratatui::Frame;
use ratatui::layout::Rect;
use vibrocontact::figures::chart::{Chart, ChartAxis, ChartSeries, SeriesRole, x_range, y_range};
use vibrocontact::scenario::registry::format_number;

use super::chart::{Corner, draw_chart_with_variants};
use super::{ChartPane, ScreenLayout, pane_block, waiting};
use crate::tui::app::App;
use crate::tui::results::Results;
use crate::tui::theme::Theme;

/// The chart: pins, variants, flat plate, fit, load band (kN between static ± level × max
/// drive), then the curve on top; axes from 0 to the largest value.
pub fn chart(app: &App, results: &Results) -> Chart {
    let mut series: Vec<ChartSeries> = app
        .pins
        .iter()
        .enumerate()
        .map(|(k, p)| {
            ChartSeries::new(
                format!("pinned {}: {}", k + 1, p.label),
                SeriesRole::Pin,
                p.results.curve.clone(),
            )
        })
        .collect();
    series.extend(
        results.variants.iter().enumerate().map(|(k, v)| {
            ChartSeries::new(v.label.clone(), SeriesRole::Variant(k), v.curve.clone())
        }),
    );
    series.push(ChartSeries::new(
        "flat plate",
        SeriesRole::Reference,
        results.flat.clone(),
    ));
    if let Some(fit) = &results.fit {
        series.push(ChartSeries::new(
            "Winkler fit",
            SeriesRole::Fit,
            fit.clone(),
        ));
    }
    let (x_lo, x_hi) = x_range(
        series
            .iter()
            .map(|s| s.points.as_slice())
            .chain([results.curve.as_slice()]),
    )
    .unwrap_or((0.0, 1.0));
    let level = app.selected_level_pct() / 100.0;
    let (band_lo, band_hi) = (
        (results.static_force_kn - level * results.max_drive_force_kn).max(0.0),
        results.static_force_kn + level * results.max_drive_force_kn,
    );
    let band_name = format!("{} % band", format_number(app.selected_level_pct()));
    for force_kn in [band_lo, band_hi] {
        series.push(ChartSeries::new(
            band_name.clone(),
            SeriesRole::Band,
            vec![(x_lo, force_kn), (x_hi, force_kn)],
        ));
    }
    series.push(ChartSeries::new(
        "contact",
        SeriesRole::Scenario,
        results.curve.clone(),
    ));
    let y_hi = y_range(series.iter().map(|s| s.points.as_slice())).map_or(1.0, |r| r.1);
    Chart {
        title: format!("Force-displacement ({})", results.curve_resolution.label()),
        x: ChartAxis::linear("displacement", "d", "mm", (0.0, x_hi)),
        y: ChartAxis::linear("force", "F", "kN", (0.0, y_hi)),
        series,
        labels: Vec::new(),
    }
}

pub(super) fn draw(
    frame: &mut Frame,
    area: Rect,
    app: &App,
    theme: &Theme,
    layout: &mut ScreenLayout,
) {
    let block = pane_block("Force-displacement", theme);
    let Some(results) = app.results.as_ref().filter(|r| !r.curve.is_empty()) else {
        waiting(frame, area, block, "computing the contact curve...", theme);
        return;
    };
    let chart = chart(app, results);
    draw_chart_with_variants(
        frame,
        area,
        block,
        &chart,
        results,
        theme,
        Corner::BottomRight,
    );
    layout.record(ChartPane::Curve, area, chart);
}
