//! Overlays over the panes: the help, the preset picker, the save prompt and the overwrite
//! question.

use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Clear, Paragraph, Wrap};

use super::pane_block;
use crate::tui::app::{App, Mode, Row, Tab};
use crate::tui::report::{damping_lines, forces_lines};
use crate::tui::theme::Theme;

fn centered(area: Rect, width: u16, height: u16) -> Rect {
    let w = width.min(area.width);
    let h = height.min(area.height);
    Rect {
        x: area.x + (area.width - w) / 2,
        y: area.y + (area.height - h) / 2,
        width: w,
        height: h,
    }
}

pub(super) fn draw(frame: &mut Frame, area: Rect, app: &App, theme: &Theme) {
    match &app.mode {
        Mode::Help => draw_help(frame, area, app, theme),
        Mode::HelpKeys => draw_key_list(frame, area, theme),
        Mode::Details => draw_details(frame, area, app, theme),
        Mode::PresetPicker { selected } => draw_preset_picker(frame, area, app, *selected, theme),
        Mode::SaveName { buffer, error } => {
            let rect = centered(area, 60, 6);
            let mut lines = vec![Line::from(format!("name: {buffer}_"))];
            lines.push(match error {
                Some(e) => Line::styled(e.clone(), theme.error()),
                None => Line::styled(
                    "letters, digits, - _ . ; Enter saves, Esc cancels",
                    theme.dim(),
                ),
            });
            frame.render_widget(Clear, rect);
            frame.render_widget(
                Paragraph::new(lines)
                    .wrap(Wrap { trim: true })
                    .block(pane_block("Save the scenario as a preset", theme)),
                rect,
            );
        }
        Mode::ConfirmOverwrite { name } => {
            let rect = centered(area, 60, 5);
            frame.render_widget(Clear, rect);
            frame.render_widget(
                Paragraph::new(vec![
                    Line::from(format!("A preset named '{name}' already exists.")),
                    Line::styled("y replaces it; any other key keeps it", theme.heading()),
                ])
                .block(pane_block("Overwrite?", theme)),
                rect,
            );
        }
        Mode::Normal | Mode::Editing { .. } => {}
    }
}

/// The preset list, with the highlighted preset's description under it.
fn draw_preset_picker(frame: &mut Frame, area: Rect, app: &App, selected: usize, theme: &Theme) {
    let entries = &app.preset_entries;
    let rect = centered(area, 76, (entries.len() as u16 + 9).min(area.height));
    let mut lines: Vec<Line> = entries
        .iter()
        .enumerate()
        .map(|(k, e)| {
            let origin = match &e.origin {
                vibrocontact::presets::PresetOrigin::Shipped => "shipped",
                vibrocontact::presets::PresetOrigin::User(_) => "yours",
            };
            let text = format!(
                "{} {:<28} {origin}",
                if k == selected { ">" } else { " " },
                e.name
            );
            if k == selected {
                Line::styled(text, theme.selected())
            } else {
                Line::from(text)
            }
        })
        .collect();
    lines.push(Line::raw(""));
    match entries.get(selected).map(|e| &e.description) {
        Some(Ok(description)) => lines.push(Line::styled(description.clone(), theme.dim())),
        Some(Err(error)) => lines.push(Line::styled(
            format!("does not load: {error}"),
            theme.error(),
        )),
        None => lines.push(Line::styled("no presets found", theme.dim())),
    }
    frame.render_widget(Clear, rect);
    frame.render_widget(
        Paragraph::new(lines)
            .wrap(Wrap { trim: false })
            .block(pane_block("Load a preset (Enter loads, Esc closes)", theme)),
        rect,
    );
}

/// The damping report and the forces' report of the results on screen.
fn draw_details(frame: &mut Frame, area: Rect, app: &App, theme: &Theme) {
    let mut lines = Vec::new();
    match app.results.as_ref() {
        Some(r) if r.damping.is_some() => {
            lines.push(Line::styled(r.model_summary.clone(), theme.heading()));
            lines.extend(r.damping.iter().flat_map(damping_lines).map(Line::from));
            lines.push(Line::raw(""));
            lines.extend(forces_lines(r).into_iter().enumerate().map(|(k, l)| {
                if k == 0 {
                    Line::styled(l, theme.heading())
                } else {
                    Line::from(l)
                }
            }));
        }
        _ => lines.push(Line::styled(super::SWEEP_PENDING, theme.dim())),
    }
    let rect = centered(area, 78, (lines.len() as u16 + 2).min(area.height));
    frame.render_widget(Clear, rect);
    frame.render_widget(
        Paragraph::new(lines)
            .wrap(Wrap { trim: false })
            .block(pane_block("Damping and forces (any key closes)", theme)),
        rect,
    );
}

/// Key bindings shown in the help overlay: the keys, what they do, and the short form the
/// overlay falls back to on a short terminal.
const KEYS: &[(&str, &str, &str)] = &[
    ("↑/↓ j/k", "select a parameter", "select"),
    ("←/→ h/l", "nudge it (Shift x10, Alt x0.1)", "nudge"),
    ("Enter", "type an exact value (Esc cancels)", "type a value"),
    ("r / R", "reset this parameter / all to the preset", "reset"),
    ("[ / ]", "select the previous / next drive level", "level"),
    (
        "Tab, 1-7",
        "lower view (5 Forces, 6 Signature, 7 Fig. 8)",
        "view",
    ),
    (
        "v",
        "Signature: other wavelet; Fig. 8: next channel",
        "wavelet/channel",
    ),
    ("d", "damping and forces report of this run", "report"),
    ("t", "transfer amplitude / phase", "amplitude/phase"),
    (
        "c / C",
        "pin results for comparison / clear pins",
        "pin/clear",
    ),
    (
        "p / s",
        "load a preset / save as a preset",
        "load/save preset",
    ),
    ("e", "export figures (PNG, SVG) and data (CSV)", "export"),
    ("? Esc", "this help / close it", "help"),
    ("q Ctrl-C", "quit", "quit"),
];

/// What the lower view shows and what to look at, for the views that need it said.
fn view_help(tab: Tab) -> Option<(&'static str, &'static str)> {
    match tab {
        Tab::Signature => Some((
            "Signature view (Fig. 11)",
            "The weighted sum -(Mr ar + Mb ab) and a geophone at the receiver's depth (Receiver group), each correlated with the pilot; the selected level bright, the lowest faded and scaled to its peak. The weighted sum peaks near lag 0, the geophone near z/V_p, its amplitude falling as 1/z; the titles give each shift from the lowest level. In the paper's field test the borehole arrival moved by a few ms between 5 and 90 % drive while the ground-force wavelet did not. Below 100 x 30 one chart shows: v flips it.",
        )),
        Tab::FieldSpectra => Some((
            "Field spectra view (Fig. 8)",
            "Spectra per Hz over the drive level, as the run's field record gives them: the reaction-mass or base-plate acceleration or the weighted sum (v steps), the selected level bright. A linear vibrator on a linear ground draws one curve at every level; where they part, the contact is nonlinear. The full vibrator's reaction mass moves by itself; the plate alone records a_rm = -F_d / M_rm.",
        )),
        _ => None,
    }
}

/// Lines `text` takes wrapped at word boundaries into `width` cells, as the paragraph wraps
/// it (ratatui tells a paragraph's line count only behind an unstable feature).
fn wrapped_lines(text: &str, width: usize) -> usize {
    let (mut lines, mut used) = (1, 0);
    for word in text.split_whitespace() {
        let n = word.chars().count();
        if used > 0 && used + 1 + n > width {
            lines += 1 + n.saturating_sub(1) / width.max(1);
            used = n % width.max(1);
        } else {
            used += n + usize::from(used > 0);
        }
    }
    lines
}

/// All keys on one wrapped line, each with its short form: `↑/↓ j/k select · ←/→ h/l nudge · …`.
fn compact_keys(theme: &Theme) -> Vec<Span<'static>> {
    let mut spans = Vec::with_capacity(3 * KEYS.len());
    for (i, (k, _, short)) in KEYS.iter().enumerate() {
        if i > 0 {
            spans.push(Span::styled(" · ", theme.dim()));
        }
        spans.push(Span::styled(*k, theme.heading()));
        spans.push(Span::raw(format!(" {short}")));
    }
    spans
}

/// The text of [`compact_keys`], to count its wrapped lines.
fn compact_keys_text() -> String {
    let entries: Vec<String> = KEYS.iter().map(|(k, _, s)| format!("{k} {s}")).collect();
    entries.join(" · ")
}

fn draw_help(frame: &mut Frame, area: Rect, app: &App, theme: &Theme) {
    let rect = centered(area, 76, area.height.saturating_sub(2));
    let mut texts: Vec<Line> = Vec::new();
    let width = usize::from(rect.width.saturating_sub(2));
    let mut text_lines = 0;
    if let Some((title, text)) = view_help(app.tab) {
        texts.push(Line::styled(title, theme.heading()));
        texts.push(Line::from(text));
        texts.push(Line::raw(""));
        text_lines += 2 + wrapped_lines(text, width);
    }
    let row = app.selected_row();
    let (title, help) = match row {
        Row::Param(p) => (
            format!("{} ({})", p.label, if p.unit.is_empty() { "no unit" } else { p.unit }),
            p.help.to_string(),
        ),
        Row::DriveLevels => (
            "drive levels (%)".to_string(),
            "The drive levels the sweep is run at, as percentages of the maximum drive force. The headline of the paper: the resonance falls as the level rises. ←/→ cycles through standard sets; Enter types a list.".to_string(),
        ),
        Row::SelectedLevel => (
            "selected level (%)".to_string(),
            "The level highlighted in every view: its load band on the curve, its spectrum drawn on top, its time window.".to_string(),
        ),
        Row::WindowStart => (
            "window at (s)".to_string(),
            "Where the 0.1 s window of the Time window view (Fig. 5) starts in the sweep. The sweep frequency rises with time: early windows show slow, near-sinusoidal motion; late, high-drive windows the asymmetric, sawtooth-like acceleration of a plate that loses contact.".to_string(),
        ),
        Row::MapLoad => (
            "map load (kN)".to_string(),
            "The total force the Contact map view shows the pressure at (the static load until changed). Raise it and watch the contact spots grow and merge; lower it and only the highest asperities carry the plate.".to_string(),
        ),
    };
    let range = format!("range: {}", app.row_range(row));
    text_lines += 1 + wrapped_lines(&range, width) + wrapped_lines(&help, width);
    texts.push(Line::styled(title, theme.heading()));
    texts.push(Line::from(range));
    texts.push(Line::from(help));
    // Every key on a line of its own when they fit above the texts (a blank line between);
    // on a short terminal all of them in short form, wrapped.
    let room = usize::from(rect.height.saturating_sub(2)).saturating_sub(text_lines + 1);
    let mut lines: Vec<Line> = if room >= KEYS.len() {
        key_lines(theme)
    } else if room >= wrapped_lines(&compact_keys_text(), width) {
        vec![Line::from(compact_keys(theme))]
    } else {
        vec![Line::styled("? again shows every key", theme.dim())]
    };
    lines.push(Line::raw(""));
    lines.extend(texts);
    frame.render_widget(Clear, rect);
    frame.render_widget(
        Paragraph::new(lines)
            .wrap(Wrap { trim: true })
            .block(pane_block(
                "Help (? every key, any other key closes)",
                theme,
            )),
        rect,
    );
}

/// Every key binding on a line of its own.
fn key_lines(theme: &Theme) -> Vec<Line<'static>> {
    KEYS.iter()
        .map(|(k, what, _)| {
            Line::from(vec![
                Span::styled(format!("{k:>10}  "), theme.heading()),
                Span::raw(*what),
            ])
        })
        .collect()
}

/// The keys page of the help: every binding, whatever the terminal's height.
fn draw_key_list(frame: &mut Frame, area: Rect, theme: &Theme) {
    let height = u16::try_from(KEYS.len() + 2).unwrap_or(u16::MAX);
    let rect = centered(area, 76, height.min(area.height));
    frame.render_widget(Clear, rect);
    frame.render_widget(
        Paragraph::new(key_lines(theme))
            .wrap(Wrap { trim: true })
            .block(pane_block("Keys (any key closes)", theme)),
        rect,
    );
}
