//! The shared chart helper: draws a [`Chart`] with ratatui's `Chart` widget (roles to styles
//! through the theme, log axes as log10 of the values with decade labels), the open circles
//! and text labels the widget cannot draw over it, and the box that lists a preset's variants
//! in their colours.

use ratatui::Frame;
use ratatui::buffer::Buffer;
use ratatui::layout::{Constraint, Rect};
use ratatui::style::Style;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Axis, Block, Chart as ChartWidget, Clear, Dataset, GraphType, Paragraph};
use vibrocontact::figures::chart::{Chart, ChartAxis, SeriesRole};
use vibrocontact::figures::{Label, LabelPlace};

use crate::tui::charts::{exact_axis, linear_axis, log_axis};
use crate::tui::results::Results;
use crate::tui::theme::Theme;

/// Whether a series gets a legend entry on screen: pins, markers and variants do not (the
/// variants have their own list box); a name repeated is one curve drawn in pieces.
fn legend_name(chart: &Chart, k: usize) -> Option<&str> {
    let s = &chart.series[k];
    let listed = |r: SeriesRole| r.in_legend() && !matches!(r, SeriesRole::Variant(_));
    let repeated = chart.series[..k]
        .iter()
        .any(|e| !e.points.is_empty() && listed(e.role) && e.name == s.name);
    (listed(s.role) && !s.points.is_empty() && !repeated).then_some(s.name.as_str())
}

/// Bounds and labels of one axis (in log10 units on a log axis).
fn screen_axis(axis: &ChartAxis) -> ([f64; 2], Vec<Line<'static>>) {
    let (low, high) = axis.range;
    if axis.log {
        log_axis(low, high)
    } else if axis.exact {
        exact_axis(low, high, axis.max_ticks)
    } else {
        linear_axis(low, high, axis.max_ticks)
    }
}

/// A value as plotted on an axis.
fn plotted(v: f64, log: bool) -> f64 {
    if log { v.log10() } else { v }
}

/// Draw `chart` in `area` inside `block`; with `legend` its named series get a legend.
pub fn draw_chart(
    frame: &mut Frame,
    area: Rect,
    block: Block<'_>,
    chart: &Chart,
    theme: &Theme,
    legend: bool,
) {
    let names: Vec<Option<&str>> = (0..chart.series.len())
        .map(|k| legend.then(|| legend_name(chart, k)).flatten())
        .collect();
    // Ratatui draws the legend over the plot without clearing it: names padded to one width
    // cover the whole box, so no plotted dot shows through beside a short name.
    let legend_width = names
        .iter()
        .flatten()
        .map(|n| Line::from(*n).width())
        .max()
        .unwrap_or(0);
    let points: Vec<Vec<(f64, f64)>> = chart
        .series
        .iter()
        .map(|s| {
            s.points
                .iter()
                .map(|&(x, y)| (plotted(x, chart.x.log), plotted(y, chart.y.log)))
                .collect()
        })
        .collect();
    let datasets: Vec<Dataset> = chart
        .series
        .iter()
        .zip(&points)
        .zip(&names)
        .filter(|((s, p), _)| !p.is_empty() && s.role != SeriesRole::DecoupledMarkers)
        .map(|((s, p), name)| {
            let markers = s.role.is_markers();
            let d = Dataset::default()
                .data(p)
                .style(theme.role(s.role))
                .marker(if markers {
                    ratatui::symbols::Marker::Dot
                } else {
                    theme.marker()
                })
                .graph_type(if markers {
                    GraphType::Scatter
                } else {
                    GraphType::Line
                });
            match name {
                Some(n) => d.name(format!("{n:<legend_width$}")),
                None => d,
            }
        })
        .collect();
    let (x_bounds, x_labels) = screen_axis(&chart.x);
    let (y_bounds, y_labels) = screen_axis(&chart.y);
    let graph = graph_area(block.inner(area), &x_labels, &y_labels);
    let legend = graph.and_then(|g| legend_area(g, &names));
    let widget = ChartWidget::new(datasets)
        .block(block)
        .x_axis(
            Axis::default()
                .title(Span::styled(chart.x.short_label(), theme.dim()))
                .bounds(x_bounds)
                .labels(x_labels),
        )
        .y_axis(
            Axis::default()
                .title(Span::styled(chart.y.short_label(), theme.dim()))
                .bounds(y_bounds)
                .labels(y_labels),
        )
        .hidden_legend_constraints((Constraint::Ratio(1, 2), Constraint::Ratio(1, 2)));
    frame.render_widget(widget, area);
    let Some(graph) = graph else {
        return;
    };
    let plot = Plot {
        graph,
        x_bounds,
        y_bounds,
        covers: legend
            .into_iter()
            .chain(axis_titles(graph, &chart.x, &chart.y))
            .collect(),
        x_log: chart.x.log,
        y_log: chart.y.log,
    };
    let buffer = frame.buffer_mut();
    for s in chart
        .series
        .iter()
        .filter(|s| s.role == SeriesRole::DecoupledMarkers)
    {
        for &p in &s.points {
            plot.put(buffer, p, theme.hollow_marker(), theme.role(s.role));
        }
    }
    let mut placed = Vec::new();
    for label in &chart.labels {
        plot.label(buffer, label, theme.primary(), &mut placed);
    }
}

/// The plot inside ratatui's Chart drawn in `inner` (its block's inner area), laid out as
/// ratatui 0.30 does: the x labels on the bottom row and the x axis above them, the y labels
/// (as wide as the widest, or as the first x label overhangs, at most a third of the width)
/// and the y axis on the left. None when nothing is plotted.
fn graph_area(inner: Rect, x_labels: &[Line], y_labels: &[Line]) -> Option<Rect> {
    if inner.width == 0 || inner.height == 0 {
        return None;
    }
    let mut bottom = inner.bottom() - 1;
    for _ in 0..2 {
        if !x_labels.is_empty() && bottom > inner.top() {
            bottom -= 1;
        }
    }
    let widest_y = y_labels.iter().map(Line::width).max().unwrap_or(0) as u16;
    let first_x = x_labels.first().map_or(0, |l| {
        (l.width() as u16).saturating_sub(u16::from(!y_labels.is_empty()))
    });
    let mut left = inner.left() + widest_y.max(first_x).min(inner.width / 3);
    if !y_labels.is_empty() && left + 1 < inner.right() {
        left += 1;
    }
    let width = inner.right().saturating_sub(left);
    let height = bottom.saturating_sub(inner.top()) + 1;
    (width > 0).then(|| Rect::new(left, inner.top(), width, height))
}

/// The legend box ratatui draws in the top right corner of `graph` for the named series (it
/// is left out when wider or taller than half the plot); one more row below it is kept free
/// (ratatui moves the box down a row when the y title is wide).
fn legend_area(graph: Rect, names: &[Option<&str>]) -> Option<Rect> {
    let named: Vec<u16> = names
        .iter()
        .flatten()
        .map(|n| Line::from(*n).width() as u16)
        .collect();
    let width = named.iter().max()? + 2;
    let height = named.len() as u16 + 2;
    (width <= graph.width / 2 && height <= graph.height / 2).then(|| {
        Rect::new(
            graph.right() - width,
            graph.top(),
            width,
            (height + 1).min(graph.height),
        )
    })
}

/// Where ratatui writes the axis titles over `graph` (the x title at the right of its last
/// row, the y title at the left of its first, each only when it fits).
fn axis_titles(graph: Rect, x: &ChartAxis, y: &ChartAxis) -> Vec<Rect> {
    let width = |a: &ChartAxis| Line::from(a.short_label()).width() as u16;
    let (wx, wy) = (width(x), width(y));
    let mut titles = Vec::new();
    if graph.height > 2 && wx < graph.width {
        titles.push(Rect::new(graph.right() - wx, graph.bottom() - 1, wx, 1));
    }
    if graph.height > 2 && wy + 1 < graph.width {
        titles.push(Rect::new(graph.x, graph.y, wy, 1));
    }
    titles
}

/// The plot of a drawn chart, to put what ratatui's Chart cannot draw: open circles and text.
struct Plot {
    graph: Rect,
    x_bounds: [f64; 2],
    y_bounds: [f64; 2],
    /// What ratatui draws over the plot: the legend and the axis titles.
    covers: Vec<Rect>,
    x_log: bool,
    y_log: bool,
}

impl Plot {
    /// The cell of a point, as ratatui's canvas places a dot (rounded to the nearest cell).
    fn cell(&self, (x, y): (f64, f64)) -> Option<(u16, u16)> {
        let (x, y) = (plotted(x, self.x_log), plotted(y, self.y_log));
        let [left, right] = self.x_bounds;
        let [bottom, top] = self.y_bounds;
        if !(left..=right).contains(&x) || !(bottom..=top).contains(&y) {
            return None;
        }
        let column = (x - left) * f64::from(self.graph.width - 1) / (right - left);
        let row = (top - y) * f64::from(self.graph.height - 1) / (top - bottom);
        Some((
            self.graph.x + column.round() as u16,
            self.graph.y + row.round() as u16,
        ))
    }

    /// Whether a cell is free to draw on: in the plot and not under the legend or a title.
    fn free(&self, x: u16, y: u16) -> bool {
        let inside = |r: Rect| x >= r.x && x < r.right() && y >= r.y && y < r.bottom();
        inside(self.graph) && !self.covers.iter().any(|&r| inside(r))
    }

    /// `symbol` at point `p`, unless it falls outside the plot or under the legend or a title.
    fn put(&self, buffer: &mut Buffer, p: (f64, f64), symbol: &str, style: Style) {
        if let Some((x, y)) = self.cell(p).filter(|&(x, y)| self.free(x, y)) {
            buffer[(x, y)].set_symbol(symbol).set_style(style);
        }
    }

    /// A label near its point: on the row above it (centred) or below it (ending at it) as
    /// asked, else on the other of those rows (centred), else beside the point on its row;
    /// of these the first over no drawn cell, or the one over fewest. Never over the legend
    /// or the axis titles, never on or next to a label in `placed` (to which it is added),
    /// never outside the plot: left out if nowhere fits, and left out when its point itself is
    /// hidden under the legend or a title (it would stand beside nothing).
    fn label(&self, buffer: &mut Buffer, label: &Label, style: Style, placed: &mut Vec<Rect>) {
        let Some((x, y)) = self.cell(label.at).filter(|&(x, y)| self.free(x, y)) else {
            return;
        };
        let width = Line::from(label.text.as_str()).width() as u16;
        if width + 2 > self.graph.width {
            return;
        }
        let centred = x
            .saturating_sub(width / 2)
            .clamp(self.graph.x, self.graph.right() - width);
        let above = y.checked_sub(1).map(|row| (centred, row));
        let below = Some((centred, y + 1));
        let below_left = Some((x.saturating_sub(width).max(self.graph.x), y + 1));
        let right = Some((x + 2, y));
        let left = x.checked_sub(width + 1).map(|start| (start, y));
        let candidates = match label.place {
            LabelPlace::Above => [above, below, right, left],
            LabelPlace::BelowLeft => [below_left, above, right, left],
        };
        // A label's cells with one blank cell either side, so two labels never run together.
        let padded =
            |(start, row): (u16, u16)| Rect::new(start.saturating_sub(1), row, width + 2, 1);
        let covered = |&(start, row): &(u16, u16)| -> Option<usize> {
            let span = start..start + width;
            let apart = placed.iter().all(|r| !r.intersects(padded((start, row))));
            (apart && span.clone().all(|c| self.free(c, row)))
                .then(|| span.filter(|&c| buffer[(c, row)].symbol() != " ").count())
        };
        let best = candidates
            .into_iter()
            .flatten()
            .filter_map(|c| Some((covered(&c)?, c)))
            .min_by_key(|&(count, _)| count);
        if let Some((_, (start, row))) = best {
            buffer.set_string(start, row, &label.text, style);
            placed.push(padded((start, row)));
        }
    }
}

/// Where a list box sits in a chart: where the curves leave room.
#[derive(Clone, Copy)]
pub enum Corner {
    /// Bottom right (rising curves).
    BottomRight,
    /// Bottom left (falling curves).
    BottomLeft,
}

/// The variants' labels in their colours, in a box in a corner of a chart's plot.
/// A chart that may have preset variants: without them it draws its own legend; with them
/// the legend would not fit, and a list of the curves in `corner` replaces it.
pub fn draw_chart_with_variants(
    frame: &mut Frame,
    area: Rect,
    block: Block<'_>,
    chart: &Chart,
    results: &Results,
    theme: &Theme,
    corner: Corner,
) {
    let inner = block.inner(area);
    draw_chart(
        frame,
        area,
        block,
        chart,
        theme,
        results.variants.is_empty(),
    );
    draw_variant_list(frame, inner, results, theme, corner);
}

fn draw_variant_list(
    frame: &mut Frame,
    chart: Rect,
    results: &Results,
    theme: &Theme,
    corner: Corner,
) {
    if results.variants.is_empty() {
        return;
    }
    let mut lines = vec![Line::styled("this scenario", theme.primary())];
    lines.extend(
        results
            .variants
            .iter()
            .enumerate()
            .map(|(k, v)| Line::styled(v.label.clone(), theme.variant(k))),
    );
    let width = lines.iter().map(|l| l.width()).max().unwrap_or(0) as u16 + 2;
    let height = lines.len() as u16 + 2;
    // Inside the plot: clear of the y-axis labels and of the x axis with its labels.
    let Some(y) = chart.bottom().checked_sub(height + 3) else {
        return;
    };
    let x = match corner {
        Corner::BottomRight => chart.right().saturating_sub(width + 1),
        Corner::BottomLeft => chart.x + 7,
    };
    if x < chart.x + 7 || x + width > chart.right() || y < chart.y + 1 {
        return;
    }
    let rect = Rect {
        x,
        y,
        width,
        height,
    };
    frame.render_widget(Clear, rect);
    frame.render_widget(Paragraph::new(lines).block(Block::bordered()), rect);
}

#[cfg(test)]
mod tests {
    use ratatui::Terminal;
    use ratatui::backend::TestBackend;
    use vibrocontact::figures::chart::ChartSeries;

    use super::*;

    /// Lines drawn right through the legend box do not show beside the shorter names.
    #[test]
    fn the_legend_box_is_covered_whole() {
        let theme = Theme {
            colour: false,
            ascii: false,
        };
        // A zigzag that fills the whole plot, legend corner included.
        let dense: Vec<(f64, f64)> = (0..=400)
            .map(|i| (f64::from(i) / 400.0, f64::from(i % 2)))
            .collect();
        let chart = Chart {
            title: String::new(),
            x: ChartAxis::linear("x", "x", "-", (0.0, 1.0)),
            y: ChartAxis::linear("y", "y", "-", (0.0, 1.0)),
            series: vec![
                ChartSeries::new("short", SeriesRole::Scenario, dense.clone()),
                ChartSeries::new("a much longer name", SeriesRole::Reference, dense),
            ],
            labels: Vec::new(),
        };
        let mut terminal = Terminal::new(TestBackend::new(60, 12)).unwrap();
        terminal
            .draw(|frame| {
                draw_chart(frame, frame.area(), Block::bordered(), &chart, &theme, true);
            })
            .unwrap();
        let screen = terminal.backend().to_string();
        let row = screen
            .lines()
            .find(|l| l.contains("short"))
            .expect("the legend");
        let after = row.split("short").nth(1).unwrap();
        let inside = after.split('│').next().unwrap();
        assert!(
            inside.chars().all(|c| c == ' '),
            "plotted cells show in the legend: {row}"
        );
    }

    /// The open circles and labels land where ratatui draws a dot for the same point, on
    /// linear and log axes and with a legend, with the label on the row asked for.
    #[test]
    fn open_circles_sit_where_ratatui_draws_the_point_and_labels_beside_them() {
        let theme = Theme {
            colour: false,
            ascii: true,
        };
        let point = (44.0, 3e-8);
        for (log, legend) in [(false, false), (true, true)] {
            let y = ChartAxis::linear("|H|", "|H|", "m/N", (1e-9, 1e-7));
            let chart = |role: SeriesRole, labels: Vec<Label>| Chart {
                title: String::new(),
                x: ChartAxis::linear("frequency", "f", "Hz", (8.0, 80.0)).exactly(),
                y: if log {
                    y.clone().logarithmic()
                } else {
                    y.clone()
                },
                series: vec![
                    ChartSeries::new("10 %", SeriesRole::Scenario, vec![(8.0, 1e-9)]),
                    ChartSeries::new("peak", role, vec![point]),
                ],
                labels,
            };
            let draw = |chart: &Chart| {
                let mut terminal = Terminal::new(TestBackend::new(70, 18)).unwrap();
                terminal
                    .draw(|frame| {
                        draw_chart(
                            frame,
                            frame.area(),
                            Block::bordered(),
                            chart,
                            &theme,
                            legend,
                        );
                    })
                    .unwrap();
                terminal.backend().buffer().clone()
            };
            let dots = draw(&chart(SeriesRole::Markers, Vec::new()));
            let label = Label {
                at: point,
                text: "off 0.42 s".into(),
                place: LabelPlace::BelowLeft,
            };
            let open = draw(&chart(SeriesRole::DecoupledMarkers, vec![label]));
            let cells = |b: &Buffer, symbol: &str| -> Vec<(u16, u16)> {
                let area = b.area;
                (area.top()..area.bottom())
                    .flat_map(|y| (area.left()..area.right()).map(move |x| (x, y)))
                    .filter(|&(x, y)| b[(x, y)].symbol() == symbol)
                    .collect()
            };
            let dot = cells(&dots, "•");
            assert_eq!(dot.len(), 2, "the line's point and the marker");
            let (x, y) = *dot.iter().find(|&&(x, _)| x > 20).unwrap();
            assert_eq!(open[(x, y)].symbol(), "o", "log {log}");
            assert_eq!(cells(&open, "•").len(), 1, "only the line's point is a dot");
            let below: String = (x - 10..x).map(|c| open[(c, y + 1)].symbol()).collect();
            assert_eq!(below, "off 0.42 s");
        }
    }

    #[test]
    fn labels_of_neighbouring_points_never_run_together() {
        // One plot cell per unit in x and y: a label centred on a point 9 cells right of
        // another's would start where the other ends.
        let plot = Plot {
            graph: Rect::new(0, 0, 60, 10),
            x_bounds: [0.0, 59.0],
            y_bounds: [0.0, 9.0],
            covers: Vec::new(),
            x_log: false,
            y_log: false,
        };
        let mut buffer = Buffer::empty(Rect::new(0, 0, 60, 10));
        let mut placed = Vec::new();
        for (k, x) in [20.0, 29.0, 38.0].into_iter().enumerate() {
            let label = Label {
                at: (x, 5.0),
                text: format!("off {k}.5 s"),
                place: LabelPlace::Above,
            };
            plot.label(&mut buffer, &label, Style::default(), &mut placed);
        }
        let rows: Vec<String> = (0..10)
            .map(|y| (0..60).map(|x| buffer[(x, y)].symbol()).collect())
            .collect();
        let text = rows.join("\n");
        assert!(!text.contains("soff"), "labels ran together:\n{text}");
        for k in 0..3 {
            assert!(
                text.contains(&format!("off {k}.5 s")),
                "label {k} missing:\n{text}"
            );
        }
    }

    /// At 80 × 24 the legend can cover a decoupled point: its label is left out rather than
    /// written beside the legend, where it would name another point.
    #[test]
    fn the_label_of_a_point_under_the_legend_is_left_out() {
        let plot = Plot {
            graph: Rect::new(0, 0, 60, 10),
            x_bounds: [0.0, 59.0],
            y_bounds: [0.0, 9.0],
            covers: vec![Rect::new(39, 2, 10, 3)],
            x_log: false,
            y_log: false,
        };
        let mut buffer = Buffer::empty(Rect::new(0, 0, 60, 10));
        let mut placed = Vec::new();
        for (x, text) in [(40.0, "off 0.88 s"), (10.0, "off 0.42 s")] {
            let label = Label {
                at: (x, 6.0),
                text: text.into(),
                place: LabelPlace::Above,
            };
            plot.label(&mut buffer, &label, Style::default(), &mut placed);
        }
        let text: String = (0..10)
            .map(|y| (0..60).map(|x| buffer[(x, y)].symbol()).collect::<String>() + "\n")
            .collect();
        assert!(text.contains("off 0.42 s"), "{text}");
        assert!(!text.contains("off 0.88 s"), "{text}");
    }

    #[test]
    fn pins_markers_and_repeated_names_have_no_legend_entry() {
        let one = vec![(0.0, 1.0)];
        let chart = Chart {
            title: String::new(),
            x: ChartAxis::linear("x", "x", "-", (0.0, 1.0)),
            y: ChartAxis::linear("y", "y", "-", (0.0, 1.0)),
            series: vec![
                ChartSeries::new("pinned: a", SeriesRole::Pin, one.clone()),
                ChartSeries::new("v", SeriesRole::Variant(0), one.clone()),
                ChartSeries::new("band", SeriesRole::Band, one.clone()),
                ChartSeries::new("band", SeriesRole::Band, one.clone()),
                ChartSeries::new("peaks", SeriesRole::Markers, one),
            ],
            labels: Vec::new(),
        };
        let names: Vec<Option<&str>> = (0..5).map(|k| legend_name(&chart, k)).collect();
        assert_eq!(names, [None, None, Some("band"), None, None]);
    }
}
