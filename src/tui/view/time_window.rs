//! The time-window pane (Fig. 5): base-plate acceleration over drive level in a short window
//! of the sweep, one line per level, the selected level on top.

use ratatui::Frame;
use ratatui::layout::Rect;
use vibrocontact::figures::chart::{Chart, ChartAxis, ChartSeries, SeriesRole, x_range, y_range};
use vibrocontact::scenario::registry::format_number;

use super::chart::draw_chart;
use super::{ChartPane, SWEEP_PENDING, ScreenLayout, pane_block, waiting};
use crate::tui::app::App;
use crate::tui::results::Results;
use crate::tui::theme::Theme;

/// The chart: a/L in m/s² per 100 % against time, the selected level last.
pub fn chart(app: &App, results: &Results) -> Chart {
    let selected = app.selected_level_pct();
    let is_selected = |k: usize| (results.windows[k].level_pct - selected).abs() < 1e-9;
    let mut order: Vec<usize> = (0..results.windows.len()).collect();
    order.sort_by_key(|&k| is_selected(k));
    let series: Vec<ChartSeries> = order
        .into_iter()
        .map(|k| {
            let w = &results.windows[k];
            ChartSeries::new(
                format!("{} %", format_number(w.level_pct)),
                SeriesRole::Level {
                    index: k,
                    count: results.windows.len(),
                    selected: is_selected(k),
                },
                w.points.clone(),
            )
        })
        .collect();
    let x = x_range(series.iter().map(|s| s.points.as_slice())).unwrap_or((0.0, 1.0));
    let y = y_range(series.iter().map(|s| s.points.as_slice())).unwrap_or((-1.0, 1.0));
    Chart {
        title: format!(
            "Base-plate acceleration / drive level from t = {} s",
            format_number(results.window_start_s)
        ),
        x: ChartAxis::linear("time", "t", "s", x),
        y: ChartAxis::linear("acceleration / level", "a/L", "m/s2", y),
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
    let Some(results) = app.results.as_ref().filter(|r| !r.windows.is_empty()) else {
        let block = pane_block("Time window (Fig. 5)", theme);
        waiting(frame, area, block, SWEEP_PENDING, theme);
        return;
    };
    let title = format!(
        "Plate acceleration / drive level from t = {} s (Fig. 5)",
        format_number(results.window_start_s)
    );
    let chart = chart(app, results);
    draw_chart(frame, area, pane_block(title, theme), &chart, theme, true);
    layout.record(ChartPane::TimeWindow, area, chart);
}
