//! The transfer pane: |H| or the phase of force → displacement per drive level, the selected
//! level on top, with pinned runs, the preset's variants and the resonance peaks (open circles
//! labelled "off N s" at levels where the plate lost contact).

use ratatui::Frame;
use ratatui::layout::Rect;
use vibrocontact::figures::LabelPlace;
use vibrocontact::figures::chart::{
    Chart, ChartAxis, ChartSeries, PickMarkers, SeriesRole, x_range, y_range,
};
use vibrocontact::scenario::registry::format_number;

use super::chart::draw_chart;
use super::{ChartPane, SWEEP_PENDING, ScreenLayout, pane_block, waiting};
use crate::tui::app::App;
use crate::tui::results::{LevelSpectrum, Results};
use crate::tui::theme::Theme;

/// Whether a spectrum is of drive level `pct`.
fn is_level(s: &LevelSpectrum, pct: f64) -> bool {
    (s.level_pct - pct).abs() < 1e-9
}

/// The drawing order of the levels: the selected one last (on top).
fn level_order(results: &Results, selected_pct: f64) -> Vec<usize> {
    let mut order: Vec<usize> = (0..results.spectra.len()).collect();
    order.sort_by_key(|&k| is_level(&results.spectra[k], selected_pct));
    order
}

/// The chart: |H| in m/N on a log axis (or the phase in degrees) against frequency.
pub fn chart(app: &App, results: &Results) -> Chart {
    let selected = app.selected_level_pct();
    let pick = |s: &LevelSpectrum| -> Vec<(f64, f64)> {
        if app.show_phase {
            s.phase_deg.clone()
        } else {
            s.log_amplitude
                .iter()
                .map(|&(f, a)| (f, 10f64.powf(a)))
                .collect()
        }
    };
    let mut series: Vec<ChartSeries> = app
        .pins
        .iter()
        .enumerate()
        .filter_map(|(k, p)| {
            let s = p.results.spectra.iter().find(|s| is_level(s, selected))?;
            Some(ChartSeries::new(
                format!("pinned {}: {}", k + 1, p.label),
                SeriesRole::Pin,
                pick(s),
            ))
        })
        .collect();
    for (k, v) in results.variants.iter().enumerate() {
        if let Some(s) = v.spectra.iter().find(|s| is_level(s, selected)) {
            series.push(ChartSeries::new(
                v.label.clone(),
                SeriesRole::Variant(k),
                pick(s),
            ));
        }
    }
    for k in level_order(results, selected) {
        let s = &results.spectra[k];
        series.push(ChartSeries::new(
            format!("{} %", format_number(s.level_pct)),
            SeriesRole::Level {
                index: k,
                count: results.spectra.len(),
                selected: is_level(s, selected),
            },
            pick(s),
        ));
    }
    let (x_lo, x_hi) = x_range(series.iter().map(|s| s.points.as_slice())).unwrap_or((0.0, 1.0));
    let x = ChartAxis::linear("frequency", "f", "Hz", (x_lo.floor(), x_hi.ceil())).exactly();
    let y_extent = y_range(series.iter().map(|s| s.points.as_slice()));
    let (what, y) = if app.show_phase {
        let (lo, hi) = y_extent.unwrap_or((0.0, 1.0));
        (
            "phase",
            ChartAxis::linear("phase", "phase", "deg", (lo.min(-180.0), hi.max(0.0))),
        )
    } else {
        let (lo, hi) = y_extent.unwrap_or((1.0, 10.0));
        (
            "amplitude",
            ChartAxis::linear("|H|", "|H|", "m/N", (lo, hi)).logarithmic(),
        )
    };
    let mut chart = Chart {
        title: format!("Transfer driving force -> plate displacement, {what}"),
        x,
        y,
        series,
        labels: Vec::new(),
    };
    if !app.show_phase {
        let picks = results.spectra.iter().filter_map(|s| {
            Some((
                (s.resonance_hz?, s.peak_amplitude_m_per_n?),
                s.decoupled_time_s,
            ))
        });
        PickMarkers::of(picks, LabelPlace::Above).add_to(&mut chart, "resonance");
    }
    chart
}

pub(super) fn draw(
    frame: &mut Frame,
    area: Rect,
    app: &App,
    theme: &Theme,
    layout: &mut ScreenLayout,
) {
    let what = if app.show_phase { "phase" } else { "amplitude" };
    let block = pane_block(format!("Transfer force -> displacement, {what} (t)"), theme);
    let Some(results) = app.results.as_ref().filter(|r| !r.spectra.is_empty()) else {
        waiting(frame, area, block, SWEEP_PENDING, theme);
        return;
    };
    let chart = chart(app, results);
    draw_chart(frame, area, block, &chart, theme, true);
    layout.record(ChartPane::Transfer, area, chart);
}
