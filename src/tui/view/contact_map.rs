//! The contact-map pane: the surface heights and the contact pressure at the map load, side
//! by side in half blocks (shade characters without colour), with their ranges and a legend.

use ratatui::Frame;
use ratatui::buffer::Buffer;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Color, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Paragraph, Widget};
use vibrocontact::scenario::registry::format_number;

use super::{pane_block, waiting};
use crate::tui::app::App;
use crate::tui::results::ContactMap;
use crate::tui::theme::Theme;

pub(super) fn draw(frame: &mut Frame, area: Rect, app: &App, theme: &Theme) {
    let block = pane_block("Contact map (Tab: next view)", theme);
    let Some(map) = app.results.as_ref().and_then(|r| r.contact_map.as_ref()) else {
        waiting(
            frame,
            area,
            block,
            "computing the contact pressure...",
            theme,
        );
        return;
    };
    let inner = block.inner(area);
    frame.render_widget(block, area);
    let [maps, legend] = Layout::vertical([Constraint::Min(2), Constraint::Length(2)]).areas(inner);
    let [left, right] =
        Layout::horizontal([Constraint::Percentage(50), Constraint::Percentage(50)]).areas(maps);
    let left_block = Block::bordered().title(Span::styled("surface height", theme.dim()));
    let right_block = Block::bordered().title(Span::styled("contact pressure", theme.dim()));
    let (left_inner, right_inner) = (left_block.inner(left), right_block.inner(right));
    frame.render_widget(left_block, left);
    frame.render_widget(right_block, right);
    let (left, right) = (left_inner, right_inner);
    let h_max = map
        .heights_mm
        .iter()
        .copied()
        .fold(f64::NEG_INFINITY, f64::max);
    let h_min = map.heights_mm.iter().copied().fold(f64::INFINITY, f64::min);
    let p_max = map.pressure_mpa.iter().copied().fold(0.0, f64::max);
    frame.render_widget(
        HalfBlockMap {
            map,
            values: &map.heights_mm,
            low: h_min,
            high: h_max,
            block_max: false,
            theme,
        },
        left,
    );
    frame.render_widget(
        HalfBlockMap {
            map,
            values: &map.pressure_mpa,
            low: 0.0,
            high: p_max,
            block_max: true,
            theme,
        },
        right,
    );
    let mut swatch: Vec<Span> = theme
        .map_legend()
        .into_iter()
        .map(|(c, ch)| {
            Span::styled(
                if ch == '▀' {
                    "█".to_string()
                } else {
                    ch.to_string()
                },
                Style::default().fg(c),
            )
        })
        .collect();
    swatch.insert(0, Span::raw("low "));
    swatch.push(Span::raw(" high"));
    let lines = vec![
        Line::from(vec![
            Span::styled(
                format!(
                    "height {} to {} mm",
                    format_number(h_min),
                    format_number(h_max)
                ),
                theme.dim(),
            ),
            Span::raw("  |  "),
            Span::styled(
                format!(
                    "pressure 0 to {} MPa at {} kN, {:.1} % in contact",
                    format_number(p_max),
                    format_number(map.load_kn),
                    map.contact_fraction * 100.0
                ),
                theme.dim(),
            ),
        ]),
        Line::from(swatch),
    ];
    frame.render_widget(Paragraph::new(lines), legend);
}

/// A grid drawn with half blocks: two pixels per cell, upper in the foreground colour and
/// lower in the background colour; without colour, one shade character per cell.
struct HalfBlockMap<'a> {
    map: &'a ContactMap,
    values: &'a [f64],
    low: f64,
    high: f64,
    /// Sample each pixel's block by its maximum (pressure spots stay visible) or its mean.
    block_max: bool,
    theme: &'a Theme,
}

impl HalfBlockMap<'_> {
    /// The value shown at pixel (px, py) of a `width × height`-pixel image.
    fn sample(&self, px: u16, py: u16, width: u16, height: u16) -> f64 {
        let (rows, cols) = (self.map.rows, self.map.cols);
        let j0 = px as usize * cols / width as usize;
        let j1 = ((px as usize + 1) * cols / width as usize)
            .max(j0 + 1)
            .min(cols);
        let i0 = py as usize * rows / height as usize;
        let i1 = ((py as usize + 1) * rows / height as usize)
            .max(i0 + 1)
            .min(rows);
        let cells = (i0..i1).flat_map(|i| (j0..j1).map(move |j| i * cols + j));
        if self.block_max {
            cells.map(|k| self.values[k]).fold(0.0, f64::max)
        } else {
            let (sum, n) = cells.fold((0.0, 0usize), |(s, n), k| (s + self.values[k], n + 1));
            sum / n.max(1) as f64
        }
    }

    fn level(&self, v: f64) -> f64 {
        if self.high > self.low {
            (v - self.low) / (self.high - self.low)
        } else {
            0.0
        }
    }
}

impl Widget for HalfBlockMap<'_> {
    fn render(self, area: Rect, buf: &mut Buffer) {
        if area.width == 0 || area.height == 0 || self.map.rows == 0 || self.map.cols == 0 {
            return;
        }
        // Keep the plate's aspect ratio: cells are about twice as tall as wide.
        let aspect = self.map.cols as f64 / self.map.rows as f64;
        let width = area
            .width
            .min(((2 * area.height) as f64 * aspect).round().max(1.0) as u16);
        let pixel_rows = if self.theme.colour {
            2 * area.height
        } else {
            area.height
        };
        let pixel_rows = pixel_rows.min(
            ((width as f64 / aspect) * if self.theme.colour { 1.0 } else { 0.5 })
                .round()
                .max(1.0) as u16,
        );
        let x0 = area.x + (area.width - width) / 2;
        for px in 0..width {
            if self.theme.colour {
                for cy in 0..pixel_rows.div_ceil(2) {
                    let top = self.theme.map_level(self.level(self.sample(
                        px,
                        2 * cy,
                        width,
                        pixel_rows,
                    )));
                    let bottom = if 2 * cy + 1 < pixel_rows {
                        self.theme
                            .map_level(self.level(self.sample(px, 2 * cy + 1, width, pixel_rows)))
                            .0
                    } else {
                        Color::Reset
                    };
                    if let Some(cell) = buf.cell_mut((x0 + px, area.y + cy)) {
                        cell.set_char('▀').set_fg(top.0).set_bg(bottom);
                    }
                }
            } else {
                for cy in 0..pixel_rows {
                    let (_, ch) = self
                        .theme
                        .map_level(self.level(self.sample(px, cy, width, pixel_rows)));
                    if let Some(cell) = buf.cell_mut((x0 + px, area.y + cy)) {
                        cell.set_char(ch);
                    }
                }
            }
        }
    }
}
