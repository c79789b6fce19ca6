//! The resonance pane: resonance frequency against drive level (the paper's headline), with
//! pinned runs and the preset's variants, and a table of the picks beside it.

use ratatui::Frame;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::text::Line;
use ratatui::widgets::{Block, Paragraph, Wrap};
use vibrocontact::figures::LabelPlace;
use vibrocontact::figures::chart::{
    Chart, ChartAxis, ChartSeries, PickMarkers, SeriesRole, y_range,
};
use vibrocontact::scenario::registry::format_number;

use super::chart::{Corner, draw_chart_with_variants};
use super::{ChartPane, SWEEP_PENDING, ScreenLayout, pane_block, waiting};
use crate::tui::app::App;
use crate::tui::results::{LevelSpectrum, Results};
use crate::tui::theme::Theme;

/// (drive level %, resonance Hz) of every level with a peak.
fn resonances(spectra: &[LevelSpectrum]) -> Vec<(f64, f64)> {
    spectra
        .iter()
        .filter_map(|s| Some((s.level_pct, s.resonance_hz?)))
        .collect()
}

/// The chart: pins, variants, then the scenario's line with its picks marked (open circles
/// labelled "off N s" where the plate lost contact); the frequency axis 2 Hz beyond the picks.
pub fn chart(app: &App, results: &Results) -> Chart {
    let mut series: Vec<ChartSeries> = app
        .pins
        .iter()
        .enumerate()
        .map(|(k, p)| {
            ChartSeries::new(
                format!("pinned {}: {}", k + 1, p.label),
                SeriesRole::Pin,
                resonances(&p.results.spectra),
            )
        })
        .collect();
    series.extend(results.variants.iter().enumerate().map(|(k, v)| {
        ChartSeries::new(
            v.label.clone(),
            SeriesRole::Variant(k),
            resonances(&v.spectra),
        )
    }));
    series.push(ChartSeries::new(
        "resonance",
        SeriesRole::Scenario,
        resonances(&results.spectra),
    ));
    let (y_lo, y_hi) = y_range(series.iter().map(|s| s.points.as_slice())).unwrap_or((0.0, 1.0));
    let mut chart = Chart {
        title: "Resonance frequency vs drive level".to_string(),
        x: ChartAxis::linear("drive level", "drive level", "%", (0.0, 100.0)).with_ticks(6),
        y: ChartAxis::linear("resonance", "f", "Hz", ((y_lo - 2.0).max(0.0), y_hi + 2.0)),
        series,
        labels: Vec::new(),
    };
    let picks = results
        .spectra
        .iter()
        .filter_map(|s| Some(((s.level_pct, s.resonance_hz?), s.decoupled_time_s)));
    PickMarkers::of(picks, LabelPlace::BelowLeft).add_to(&mut chart, "resonance picks");
    chart
}

pub(super) fn draw(
    frame: &mut Frame,
    area: Rect,
    app: &App,
    theme: &Theme,
    layout: &mut ScreenLayout,
) {
    let block = pane_block("Resonance vs drive level (Tab: next view)", theme);
    let Some(results) = app.results.as_ref().filter(|r| !r.spectra.is_empty()) else {
        waiting(frame, area, block, SWEEP_PENDING, theme);
        return;
    };
    let table_width = if area.width >= 70 { 34 } else { 22 };
    let [chart_area, table_area] =
        Layout::horizontal([Constraint::Min(30), Constraint::Length(table_width)]).areas(area);
    let chart = chart(app, results);
    draw_chart_with_variants(
        frame,
        chart_area,
        block,
        &chart,
        results,
        theme,
        Corner::BottomLeft,
    );
    layout.record(ChartPane::Resonance, chart_area, chart);
    draw_table(frame, table_area, app, results, theme, table_width < 34);
}

/// Resonance and peak amplitude per level, with the lift-off summaries.
fn draw_table(
    frame: &mut Frame,
    area: Rect,
    app: &App,
    results: &Results,
    theme: &Theme,
    compact: bool,
) {
    let selected = app.selected_level_pct();
    let header = if compact {
        "level  f res"
    } else {
        " level  f res   |H| peak"
    };
    let mut lines = vec![Line::styled(header, theme.heading())];
    for (k, s) in results.spectra.iter().enumerate() {
        let f = s
            .resonance_hz
            .map_or("   -  ".to_string(), |f| format!("{f:5.1} Hz"));
        let a = s
            .peak_amplitude_m_per_n
            .map_or("-".to_string(), |a| format!("{a:.2e}"));
        let style = theme.series(k, (s.level_pct - selected).abs() < 1e-9);
        let row = if compact {
            format!("{:>3} % {f}", format_number(s.level_pct))
        } else {
            format!(" {:>4} % {f} {a}", format_number(s.level_pct))
        };
        lines.push(Line::styled(row, style));
        if !s.decoupling.is_empty() {
            lines.push(Line::styled(format!("   {}", s.decoupling), theme.dim()));
        }
    }
    if !results.model_summary.is_empty() {
        lines.push(Line::styled(results.model_summary.clone(), theme.dim()));
    }
    frame.render_widget(
        Paragraph::new(lines)
            .wrap(Wrap { trim: false })
            .block(Block::bordered()),
        area,
    );
}
