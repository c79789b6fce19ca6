//! The status line: errors, messages or the worker's progress, the grids on screen, the pins.

use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::style::{Modifier, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::Paragraph;

use crate::tui::app::App;
use crate::tui::report::{damping_short, stroke_short};
use crate::tui::results::Results;
use crate::tui::theme::Theme;

fn spinner(app: &App) -> &'static str {
    const FRAMES: [&str; 4] = ["|", "/", "-", "\\"];
    let t = app
        .status
        .started
        .map_or(0, |s| (s.elapsed().as_millis() / 120) as usize);
    FRAMES[t % FRAMES.len()]
}

/// The grids on screen, shorter when the curve and the spectra share one.
fn resolution_text(r: &Results) -> String {
    let curve = r.curve_resolution.label();
    match r.dynamics_resolution.map(|d| d.label()) {
        Some(spectra) if spectra == curve => format!("| curve {curve}, spectra too "),
        spectra => format!(
            "| curve {curve} · spectra {} ",
            spectra.unwrap_or_else(|| "-".to_string())
        ),
    }
}

pub(super) fn draw(frame: &mut Frame, area: Rect, app: &App, theme: &Theme) {
    let st = &app.status;
    let mut spans = Vec::new();
    if let Some(e) = &st.error {
        spans.push(Span::styled(format!(" error: {e} "), theme.error()));
    } else if let Some(m) = &st.message {
        spans.push(Span::styled(format!(" {m} "), theme.changed()));
    } else if st.busy {
        let elapsed = st.started.map_or(0.0, |s| s.elapsed().as_secs_f64());
        spans.push(Span::raw(format!(
            " {} {} ({:.0} %) {:.1} s ",
            spinner(app),
            st.stage,
            st.fraction * 100.0,
            elapsed
        )));
    } else if let Some(t) = st.last_elapsed {
        spans.push(Span::styled(
            format!(" ready, last run {:.2} s ", t.as_secs_f64()),
            theme.dim(),
        ));
    }
    let help = Span::styled(" ? help  q quit ", theme.heading());
    let mut room = (area.width as usize)
        .saturating_sub(help.content.chars().count())
        .saturating_sub(spans.iter().map(|s| s.content.chars().count()).sum());
    let mut extras = Vec::new();
    if let Some(r) = &app.results {
        extras.push(Span::styled(resolution_text(r), theme.dim()));
        if let Some(stroke) = stroke_short(&r.forces) {
            extras.push(Span::styled(format!("| {stroke} "), theme.error()));
        }
        if let Some(d) = &r.damping {
            extras.push(Span::styled(
                format!("| {} ", damping_short(d)),
                theme.dim(),
            ));
        }
    }
    if !app.pins.is_empty() {
        extras.push(Span::styled(
            format!("| {} pinned ", app.pins.len()),
            theme.dim(),
        ));
    }
    // In order of importance, each only if it fits whole.
    for extra in extras {
        let width = extra.content.chars().count();
        if width <= room {
            room -= width;
            spans.push(extra);
        }
    }
    let used: usize = spans.iter().map(|s| s.content.chars().count()).sum();
    let pad = (area.width as usize).saturating_sub(used + help.content.chars().count());
    spans.push(Span::raw(" ".repeat(pad)));
    spans.push(help);
    frame.render_widget(
        Paragraph::new(Line::from(spans)).style(Style::default().add_modifier(Modifier::empty())),
        area,
    );
}
