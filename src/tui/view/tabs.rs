//! The tab bar of the lower pane and the view it selects (the transfer spectra are a tab only
//! on narrow terminals, where they have no pane of their own).

use ratatui::Frame;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::widgets::Tabs;

use super::{
    ScreenLayout, contact_map, field_spectra, forces, resonance, signature, time_window, transfer,
};
use crate::tui::app::{App, Tab};
use crate::tui::theme::Theme;

pub(super) fn draw(
    frame: &mut Frame,
    area: Rect,
    app: &App,
    theme: &Theme,
    wide: bool,
    layout: &mut ScreenLayout,
) {
    let tabs: &[Tab] = if wide { &Tab::ALL[1..] } else { &Tab::ALL };
    let current = if !wide || app.tab != Tab::Transfer {
        app.tab
    } else {
        Tab::Resonance
    };
    let [bar, body] = Layout::vertical([Constraint::Length(1), Constraint::Min(0)]).areas(area);
    let index = tabs.iter().position(|t| *t == current).unwrap_or(0);
    frame.render_widget(
        tab_bar(tabs, wide, usize::from(bar.width), theme).select(index),
        bar,
    );
    match current {
        Tab::Transfer => transfer::draw(frame, body, app, theme, layout),
        Tab::Resonance => resonance::draw(frame, body, app, theme, layout),
        Tab::TimeWindow => time_window::draw(frame, body, app, theme, layout),
        Tab::ContactMap => contact_map::draw(frame, body, app, theme),
        Tab::Forces => forces::draw(frame, body, app, theme, layout),
        Tab::Signature => signature::draw(frame, body, app, theme, layout),
        Tab::FieldSpectra => field_spectra::draw(frame, body, app, theme, layout),
    }
}

/// The tab bar that fits in `width` cells: the long titles where the lower pane is wide, else
/// the short ones; each padded by a space either side where there is room.
fn tab_bar(tabs: &[Tab], wide: bool, width: usize, theme: &Theme) -> Tabs<'static> {
    let title = |t: Tab, long: bool| if long { t.title() } else { t.short_title() };
    let fits = |long: bool, pad: usize| {
        let titles: usize = tabs
            .iter()
            .map(|t| title(*t, long).chars().count() + 2 * pad)
            .sum();
        titles + tabs.len().saturating_sub(1) <= width
    };
    let choices = [(true, 1), (true, 0), (false, 1), (false, 0)];
    let (long, pad) = choices
        .into_iter()
        .filter(|(long, _)| wide || !long)
        .find(|&(long, pad)| fits(long, pad))
        .unwrap_or((false, 0));
    let padding = if pad == 1 { " " } else { "" };
    Tabs::new(
        tabs.iter()
            .map(|t| title(*t, long).to_string())
            .collect::<Vec<_>>(),
    )
    .padding(padding, padding)
    .highlight_style(theme.selected())
    .divider("|")
}
