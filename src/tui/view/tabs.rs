//! The tab bar of the lower pane and the view it selects (the transfer spectra are a tab only
//! on narrow terminals, where they have no pane of their own).

use ratatui::Frame;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::widgets::Tabs;

use super::{ScreenLayout, contact_map, forces, resonance, time_window, transfer};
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
    let tabs: Vec<Tab> = if wide {
        vec![
            Tab::Resonance,
            Tab::TimeWindow,
            Tab::ContactMap,
            Tab::Forces,
        ]
    } else {
        vec![
            Tab::Transfer,
            Tab::Resonance,
            Tab::TimeWindow,
            Tab::ContactMap,
            Tab::Forces,
        ]
    };
    let current = if !wide || app.tab != Tab::Transfer {
        app.tab
    } else {
        Tab::Resonance
    };
    let [bar, body] = Layout::vertical([Constraint::Length(1), Constraint::Min(0)]).areas(area);
    let titles: Vec<String> = tabs
        .iter()
        .map(|t| if wide { t.title() } else { t.short_title() }.to_string())
        .collect();
    let index = tabs.iter().position(|t| *t == current).unwrap_or(0);
    frame.render_widget(
        Tabs::new(titles)
            .select(index)
            .highlight_style(theme.selected())
            .divider("|"),
        bar,
    );
    match current {
        Tab::Transfer => transfer::draw(frame, body, app, theme, layout),
        Tab::Resonance => resonance::draw(frame, body, app, theme, layout),
        Tab::TimeWindow => time_window::draw(frame, body, app, theme, layout),
        Tab::ContactMap => contact_map::draw(frame, body, app, theme),
        Tab::Forces => forces::draw(frame, body, app, theme, layout),
    }
}
