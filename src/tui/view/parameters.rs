//! The parameter pane: grouped rows with values, scrolled to keep the selection in view, and
//! a footer with the selected row's range or the edit error.

use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::style::Style;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Paragraph, Wrap};

use super::{ScreenLayout, pane_block};
use crate::tui::app::{App, Mode, Row};
use crate::tui::theme::Theme;

pub(super) fn draw(
    frame: &mut Frame,
    area: Rect,
    app: &App,
    theme: &Theme,
    layout: &mut ScreenLayout,
) {
    let title = match &app.preset_path {
        Some(path) => format!(
            "Parameters: {}",
            path.file_stem()
                .map(|s| s.to_string_lossy())
                .unwrap_or_default()
        ),
        None => format!("Parameters: {}", app.preset.name),
    };
    let block = pane_block(title, theme);
    let inner = block.inner(area);
    frame.render_widget(block, area);
    let footer = param_footer(app, theme, inner.width);
    let list_height = inner.height.saturating_sub(footer.len() as u16) as usize;
    let (lines, row_lines) = param_lines(app, theme, inner.width as usize);
    let selected_line = row_lines
        .iter()
        .find(|(_, k)| *k == app.selected)
        .map_or(0, |(l, _)| *l);
    let first = first_visible_line(selected_line, app.scroll, list_height);
    layout.params = area;
    layout.param_first_line = first;
    layout.param_rows = row_lines
        .iter()
        .filter(|(l, _)| *l >= first && *l < first + list_height)
        .map(|(l, k)| (inner.y + (l - first) as u16, *k))
        .collect();
    let visible: Vec<Line> = lines.into_iter().skip(first).take(list_height).collect();
    frame.render_widget(
        Paragraph::new(visible),
        Rect {
            height: list_height as u16,
            ..inner
        },
    );
    let footer_area = Rect {
        y: inner.y + list_height as u16,
        height: footer.len() as u16,
        ..inner
    };
    frame.render_widget(
        Paragraph::new(footer).wrap(Wrap { trim: false }),
        footer_area,
    );
}

/// The first line shown of a list `list_height` lines high that showed from `previous` on:
/// unchanged while the selected line and the one above it are in view, else moved just far
/// enough to bring them in.
pub fn first_visible_line(selected_line: usize, previous: usize, list_height: usize) -> usize {
    if selected_line < previous + 1 {
        selected_line.saturating_sub(1)
    } else if selected_line >= previous + list_height {
        selected_line + 1 - list_height
    } else {
        previous
    }
}

/// The parameter list: group headings and rows, with the line index of every row.
fn param_lines(
    app: &App,
    theme: &Theme,
    width: usize,
) -> (Vec<Line<'static>>, Vec<(usize, usize)>) {
    let mut lines = Vec::new();
    let mut row_lines = Vec::new();
    let mut group = "";
    let label_width = width.saturating_sub(2) / 2;
    for (k, row) in app.rows.iter().enumerate() {
        if row.group() != group {
            group = row.group();
            lines.push(Line::styled(group.to_string(), theme.heading()));
        }
        let applies = match row {
            Row::Param(p) => p.applies(&app.scenario),
            _ => true,
        };
        let changed = app.changed(*row);
        let editing = k == app.selected && matches!(app.mode, Mode::Editing { .. });
        let value = match (&app.mode, editing) {
            (Mode::Editing { buffer, .. }, true) => format!("{buffer}_"),
            _ => app.row_value(*row),
        };
        let mark = if changed { "*" } else { " " };
        // The value whole where the row holds it and a space: a long label gives way first.
        let value = shortened(&value, width.saturating_sub(2));
        let label_room = width.saturating_sub(value.chars().count() + 2);
        let name = shortened(app.row_label(*row), label_room);
        let pad = label_width.min(label_room);
        let label = format!("{mark}{name:<pad$}");
        let value_width = width.saturating_sub(label.chars().count());
        let value = format!("{value:>value_width$}");
        let style = if k == app.selected {
            theme.selected()
        } else if !applies {
            theme.dim()
        } else if changed {
            theme.changed()
        } else {
            Style::default()
        };
        row_lines.push((lines.len(), k));
        lines.push(Line::from(vec![
            Span::styled(label, style),
            Span::styled(value, style),
        ]));
    }
    (lines, row_lines)
}

/// `text` in at most `cells` characters, cut with an ellipsis when longer.
fn shortened(text: &str, cells: usize) -> String {
    if cells == 0 {
        String::new()
    } else if text.chars().count() <= cells {
        text.to_string()
    } else {
        let kept: String = text.chars().take(cells.saturating_sub(1)).collect();
        format!("{kept}…")
    }
}

/// Under the list: the selected row's range, or the edit error.
fn param_footer(app: &App, theme: &Theme, width: u16) -> Vec<Line<'static>> {
    let row = app.selected_row();
    let mut lines = vec![Line::styled("─".repeat(width as usize), theme.dim())];
    match &app.mode {
        Mode::Editing { error: Some(e), .. } => {
            lines.push(Line::styled(e.clone(), theme.error()));
            lines.push(Line::styled("Enter applies, Esc cancels", theme.dim()));
        }
        Mode::Editing { .. } => {
            lines.push(Line::styled(
                format!("type a value: {}", app.row_range(row)),
                theme.dim(),
            ));
            lines.push(Line::styled("Enter applies, Esc cancels", theme.dim()));
        }
        _ => {
            lines.push(Line::styled(
                format!("range: {}", app.row_range(row)),
                theme.dim(),
            ));
            lines.push(Line::styled(
                "←/→ nudge  Enter type  r reset  ? help",
                theme.dim(),
            ));
        }
    }
    lines
}

#[cfg(test)]
mod tests {
    use super::{first_visible_line, shortened};

    #[test]
    fn a_long_text_is_cut_with_an_ellipsis() {
        assert_eq!(shortened("damping from", 12), "damping from");
        assert_eq!(shortened("damping from", 8), "damping…");
        assert_eq!(shortened("x", 0), "");
    }

    #[test]
    fn the_list_scrolls_just_enough_to_show_the_selection_and_the_line_above() {
        assert_eq!(first_visible_line(5, 0, 10), 0);
        assert_eq!(first_visible_line(12, 0, 10), 3);
        assert_eq!(first_visible_line(3, 3, 10), 2);
        assert_eq!(first_visible_line(0, 4, 10), 0);
        assert_eq!(first_visible_line(7, 3, 10), 3);
    }
}
