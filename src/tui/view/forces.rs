//! The Forces pane (docs/model.md#forces): for the selected drive level, the amplitude
//! spectra of the true contact force, the force into the deeper ground, the weighted-sum
//! estimate and the drive, in kN/Hz on a log axis against frequency; the weighted sum's and
//! the ground's differences from the contact force in % of the drive in the title, the legend
//! in the bottom border (it never fits inside the plot at 80 × 24).

use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::text::{Line, Span};
use vibrocontact::figures::chart::Chart;
use vibrocontact::figures::forces::{FORCES, forces_chart};
use vibrocontact::scenario::registry::format_number;

use super::chart::draw_chart;
use super::{ChartPane, SWEEP_PENDING, ScreenLayout, pane_block, waiting};
use crate::tui::app::App;
use crate::tui::report::difference_text;
use crate::tui::results::{LevelForceSpectra, Results};
use crate::tui::theme::Theme;

/// The level shown: the selected one, or the nearest the results hold (a preview runs three).
fn shown_level<'a>(app: &App, results: &'a Results) -> Option<&'a LevelForceSpectra> {
    let selected = app.selected_level_pct();
    results.forces.iter().min_by(|a, b| {
        (a.level_pct - selected)
            .abs()
            .total_cmp(&(b.level_pct - selected).abs())
    })
}

/// The title with everything: the level and both differences in % of the drive.
fn full_title(level: &LevelForceSpectra) -> String {
    let r = &level.report;
    format!(
        "Forces at {} %: weighted sum - contact {}, ground - contact {} of the drive",
        format_number(level.level_pct),
        difference_text(&r.weighted_sum_error),
        difference_text(&r.ground_minus_contact),
    )
}

/// The chart of `level` (exported as drawn).
fn chart_of(level: &LevelForceSpectra, results: &Results) -> Option<Chart> {
    forces_chart(full_title(level), &level.spectra, results.full_vibrator)
}

/// The chart of the shown level, as the pane draws it.
pub fn chart(app: &App, results: &Results) -> Option<Chart> {
    chart_of(shown_level(app, results)?, results)
}

/// The pane title that fits in `width` cells: the level and the differences, as much of
/// them as there is room for.
fn pane_title(level: &LevelForceSpectra, width: usize) -> String {
    let l = format_number(level.level_pct);
    let (ws, g) = (
        &level.report.weighted_sum_error,
        &level.report.ground_minus_contact,
    );
    let shorter = [
        format!(
            "Forces {l} %, of drive: w.sum-contact rms {:.1} % pk {:.1} %, ground-contact rms {:.1} % pk {:.1} %",
            ws.rms_pct_of_drive, ws.peak_pct_of_drive, g.rms_pct_of_drive, g.peak_pct_of_drive
        ),
        format!(
            "Forces {l} %: w.sum-contact rms {:.1} % pk {:.1} %",
            ws.rms_pct_of_drive, ws.peak_pct_of_drive
        ),
    ];
    std::iter::once(full_title(level))
        .chain(shorter)
        .find(|t| t.chars().count() <= width)
        .unwrap_or_else(|| format!("Forces {l} %"))
}

/// The legend as one line in the theme's colours of the four forces.
fn legend(theme: &Theme, full_vibrator: bool, width: usize) -> Line<'static> {
    let mark = theme.legend_mark();
    let mut spans = Vec::new();
    for (k, force) in FORCES.iter().enumerate() {
        let name = force.short_name(full_vibrator);
        spans.push(Span::styled(format!("{mark}{name} "), theme.quantity(k)));
    }
    let used: usize = spans.iter().map(|s| s.content.chars().count()).sum();
    // The title's percentages are of the drive amplitude: said here when the title is short.
    let note = " % of drive ";
    if used + note.len() <= width {
        spans.push(Span::styled(note, theme.dim()));
    }
    Line::from(spans)
}

pub(super) fn draw(
    frame: &mut Frame,
    area: Rect,
    app: &App,
    theme: &Theme,
    layout: &mut ScreenLayout,
) {
    let shown = app.results.as_ref().and_then(|r| {
        let level = shown_level(app, r)?;
        Some((r, level, chart_of(level, r)?))
    });
    let Some((results, level, chart)) = shown else {
        let block = pane_block("Forces", theme);
        waiting(frame, area, block, SWEEP_PENDING, theme);
        return;
    };
    let width = usize::from(area.width.saturating_sub(2));
    let block = pane_block(pane_title(level, width), theme).title_bottom(legend(
        theme,
        results.full_vibrator,
        width,
    ));
    draw_chart(frame, area, block, &chart, theme, false);
    layout.record(ChartPane::Forces, area, chart);
}
