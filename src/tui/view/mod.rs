//! Drawing: the layout, the panes and the overlays, one file per pane. Drawing reads the app
//! and returns the [`ScreenLayout`] (what went where), which the event loop keeps for mouse
//! hits and hands back to the app; so the screen is a function of the app state, tested with
//! ratatui's `TestBackend`.

mod chart;
mod contact_map;
pub mod curve;
pub mod field_spectra;
pub mod forces;
mod overlays;
mod parameters;
pub mod resonance;
pub mod signature;
mod status;
mod tabs;
pub mod time_window;
pub mod transfer;

use ratatui::Frame;
use ratatui::layout::{Alignment, Constraint, Layout, Rect};
use ratatui::style::Style;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Paragraph, Wrap};

use super::app::App;
pub use super::layout::{ChartPane, ScreenLayout};
use super::theme::Theme;

/// Smallest terminal the explorer draws in.
pub const MIN_WIDTH: u16 = 80;
/// Smallest terminal height.
pub const MIN_HEIGHT: u16 = 24;
/// From this width the transfer spectra get their own pane next to the curve.
const WIDE_RIGHT_WIDTH: u16 = 80;

/// Draw the whole screen; returns what went where.
pub fn draw(frame: &mut Frame, app: &App, theme: &Theme) -> ScreenLayout {
    let area = frame.area();
    let mut layout = ScreenLayout::default();
    if area.width < MIN_WIDTH || area.height < MIN_HEIGHT {
        draw_too_small(frame, area, theme);
        return layout;
    }
    let [main, status] = Layout::vertical([Constraint::Min(0), Constraint::Length(1)]).areas(area);
    let params_width = if area.width >= 110 { 36 } else { 30 };
    let [params, right] =
        Layout::horizontal([Constraint::Length(params_width), Constraint::Min(0)]).areas(main);
    parameters::draw(frame, params, app, theme, &mut layout);
    let [top, bottom] =
        Layout::vertical([Constraint::Percentage(50), Constraint::Percentage(50)]).areas(right);
    let wide = right.width >= WIDE_RIGHT_WIDTH;
    if wide {
        let [curve, transfer] =
            Layout::horizontal([Constraint::Percentage(50), Constraint::Percentage(50)]).areas(top);
        curve::draw(frame, curve, app, theme, &mut layout);
        transfer::draw(frame, transfer, app, theme, &mut layout);
    } else {
        curve::draw(frame, top, app, theme, &mut layout);
    }
    tabs::draw(frame, bottom, app, theme, wide, &mut layout);
    status::draw(frame, status, app, theme);
    overlays::draw(frame, area, app, theme);
    layout
}

fn draw_too_small(frame: &mut Frame, area: Rect, theme: &Theme) {
    let text = vec![
        Line::styled("terminal too small", theme.error()),
        Line::from(format!(
            "need {MIN_WIDTH} x {MIN_HEIGHT}, have {} x {}",
            area.width, area.height
        )),
        Line::from("enlarge the window, or press q to quit"),
    ];
    let height = (text.len() as u16).min(area.height);
    let y = area.y + area.height.saturating_sub(height) / 2;
    let para = Paragraph::new(text)
        .alignment(Alignment::Center)
        .wrap(Wrap { trim: true });
    frame.render_widget(para, Rect { y, height, ..area });
}

/// A bordered pane with a heading.
fn pane_block<'a>(title: impl Into<Line<'a>>, theme: &Theme) -> Block<'a> {
    Block::bordered().title(title.into().style(theme.heading()))
}

/// What a pane that shows the sweep's results says until they come.
const SWEEP_PENDING: &str = "computing the sweep responses...";

/// A pane whose content is not computed yet: its block and a centred line saying so.
fn waiting(frame: &mut Frame, area: Rect, block: Block<'_>, text: &str, theme: &Theme) {
    let inner = block.inner(area);
    frame.render_widget(block, area);
    let y = inner.y + inner.height / 2;
    frame.render_widget(
        Paragraph::new(Line::styled(text.to_string(), theme.dim())).alignment(Alignment::Center),
        Rect {
            y,
            height: 1.min(inner.height),
            ..inner
        },
    );
}

/// `spans`, then of each group of `extras` the first text that still fits in `width` cells
/// (a group none of whose texts fits is left out), in `style`.
fn with_fitting_extras(
    mut spans: Vec<Span<'static>>,
    extras: &[Vec<String>],
    width: usize,
    style: Style,
) -> Line<'static> {
    let mut used: usize = spans.iter().map(|s| s.content.chars().count()).sum();
    for candidates in extras {
        if let Some(extra) = candidates
            .iter()
            .find(|e| used + e.chars().count() <= width)
        {
            used += extra.chars().count();
            spans.push(Span::styled(extra.clone(), style));
        }
    }
    Line::from(spans)
}
