//! The Field spectra pane (docs/model.md#field-records, the paper's Fig. 8): one channel's
//! amplitude spectrum per Hz divided by the drive level — the reaction-mass acceleration
//! |A_rm|, the base-plate acceleration |A_bp| or the weighted-sum ground force |F_ws| — on a
//! log axis over the swept band, the selected level bright over the others faded; `v` steps
//! through the channels. The bottom border says how the run's reaction mass moves: its own
//! motion in the full vibrator, a_rm = −F_d / M_rm for the plate alone.

use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::text::{Line, Span};
use vibrocontact::figures::chart::{Chart, ChartAxis, ChartSeries, SeriesRole, x_range, y_range};
use vibrocontact::figures::forces::cut_below_decades;
use vibrocontact::scenario::registry::format_number;

use super::chart::draw_chart;
use super::{ChartPane, SWEEP_PENDING, ScreenLayout, pane_block, waiting, with_fitting_extras};
use crate::tui::app::App;
use crate::tui::results::{FieldChannel, LevelFieldView, Results};
use crate::tui::theme::Theme;

/// A channel's panel letter, symbol and unit on screen.
fn channel_text(channel: FieldChannel) -> (&'static str, &'static str, &'static str) {
    match channel {
        FieldChannel::ReactionMass => ("8a", "|A_rm|/L", "(m/s2)/Hz"),
        FieldChannel::BasePlate => ("8b", "|A_bp|/L", "(m/s2)/Hz"),
        FieldChannel::WeightedSum => ("8c", "|F_ws|/L", "kN/Hz"),
    }
}

/// A channel's name in words.
fn channel_name(channel: FieldChannel) -> &'static str {
    match channel {
        FieldChannel::ReactionMass => "reaction-mass acceleration",
        FieldChannel::BasePlate => "base-plate acceleration",
        FieldChannel::WeightedSum => "weighted sum -(Mr ar + Mb ab)",
    }
}

/// The level nearest the selected one (a preview runs three).
fn selected_index(app: &App, levels: &[LevelFieldView]) -> Option<usize> {
    let target = app.selected_level_pct();
    (0..levels.len()).min_by(|&a, &b| {
        (levels[a].spectra.level_pct - target)
            .abs()
            .total_cmp(&(levels[b].spectra.level_pct - target).abs())
    })
}

/// The chart of the app's channel: every level faded, the selected one bright on top, the
/// axis over the data but at most four decades deep; None before the spectra are computed.
pub fn chart(app: &App, results: &Results) -> Option<Chart> {
    let levels = &results.field_spectra;
    let selected = selected_index(app, levels)?;
    let channel = app.field_channel;
    let mut order: Vec<usize> = (0..levels.len()).filter(|&k| k != selected).collect();
    order.push(selected);
    let mut series: Vec<ChartSeries> = order
        .into_iter()
        .map(|k| {
            let l = &levels[k];
            let role = if k == selected {
                SeriesRole::Scenario
            } else {
                SeriesRole::Pin
            };
            ChartSeries::new(
                format!("{} %", format_number(l.spectra.level_pct)),
                role,
                l.points[channel.index()].clone(),
            )
        })
        .collect();
    let (bottom, top) = y_range(series.iter().map(|s| s.points.as_slice()))?;
    if top <= 0.0 {
        return None;
    }
    let floor = cut_below_decades(&mut series, (bottom, top));
    let (low, high) = x_range(series.iter().map(|s| s.points.as_slice()))?;
    let (panel, symbol, unit) = channel_text(channel);
    let model = if results.full_vibrator {
        "a_rm is the reaction mass's own motion"
    } else {
        "plate only: a_rm = -F_d / M_rm"
    };
    Some(Chart {
        title: format!(
            "Fig. {panel}: {} / drive level, {} % bright ({model})",
            channel_name(channel),
            format_number(levels[selected].spectra.level_pct)
        ),
        x: ChartAxis::linear("frequency", "f", "Hz", (low.floor(), high.ceil())).exactly(),
        y: ChartAxis::linear("amplitude / level", symbol, unit, (floor, top)).logarithmic(),
        series,
        labels: Vec::new(),
    })
}

/// The pane title that fits in `width`.
fn pane_title(app: &App, level_pct: f64, width: usize) -> String {
    let (panel, symbol, unit) = channel_text(app.field_channel);
    let l = format_number(level_pct);
    let name = channel_name(app.field_channel);
    [
        format!("Field spectra (Fig. {panel}): {name} {symbol}, {unit}, {l} % against the others"),
        format!("Field spectra (Fig. {panel}) {symbol}, {unit}: {l} % against the others"),
        format!("Fig. {panel} {symbol} {unit}, {l} %"),
    ]
    .into_iter()
    .find(|t| t.chars().count() <= width)
    .unwrap_or_else(|| format!("Fig. {panel} {l} %"))
}

/// The bottom border: the selected level and the others in their styles, the reaction mass's
/// model and the key, as far as `width` allows.
fn bottom_line(
    app: &App,
    results: &Results,
    level_pct: f64,
    theme: &Theme,
    width: usize,
) -> Line<'static> {
    let mark = theme.legend_mark();
    let spans = vec![
        Span::styled(
            format!("{mark}{} % ", format_number(level_pct)),
            theme.primary(),
        ),
        Span::styled(format!("{mark}others "), theme.pinned()),
    ];
    let model = if results.full_vibrator {
        [
            " a_rm: the reaction mass's own motion ",
            " a_rm: own motion ",
        ]
    } else {
        [" plate only: a_rm = -F_d/M_rm ", " a_rm = -F_d/M_rm "]
    };
    let key = format!(" v: {} ", channel_text(app.field_channel.next()).1);
    let extras = [model.map(str::to_string).to_vec(), vec![key]];
    with_fitting_extras(spans, &extras, width, theme.dim())
}

pub(super) fn draw(
    frame: &mut Frame,
    area: Rect,
    app: &App,
    theme: &Theme,
    layout: &mut ScreenLayout,
) {
    let shown = app.results.as_ref().and_then(|r| {
        let selected = selected_index(app, &r.field_spectra)?;
        Some((
            r,
            r.field_spectra[selected].spectra.level_pct,
            chart(app, r)?,
        ))
    });
    let Some((results, level_pct, chart)) = shown else {
        let block = pane_block("Field spectra (Fig. 8)", theme);
        waiting(frame, area, block, SWEEP_PENDING, theme);
        return;
    };
    let width = usize::from(area.width.saturating_sub(2));
    let block = pane_block(pane_title(app, level_pct, width), theme)
        .title_bottom(bottom_line(app, results, level_pct, theme, width));
    draw_chart(frame, area, block, &chart, theme, false);
    layout.record(ChartPane::FieldSpectra, area, chart);
}
