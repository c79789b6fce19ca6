//! The shared chart helper: draws a [`Chart`] with ratatui's `Chart` widget (roles to styles
//! through the theme, log axes as log10 of the values with decade labels), and the box that
//! lists a preset's variants in their colours.

use ratatui::Frame;
use ratatui::layout::{Constraint, Rect};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Axis, Block, Chart as ChartWidget, Clear, Dataset, GraphType, Paragraph};
use vibrocontact::figures::chart::{Chart, ChartAxis, SeriesRole};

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
        .filter(|((_, p), _)| !p.is_empty())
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
pub fn draw_variant_list(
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
        };
        let names: Vec<Option<&str>> = (0..5).map(|k| legend_name(&chart, k)).collect();
        assert_eq!(names, [None, None, Some("band"), None, None]);
    }
}
