//! Drawing: the layout, the panes and the overlays. Pure functions of the app state, so the
//! screen is tested with ratatui's `TestBackend`.

use ratatui::Frame;
use ratatui::buffer::Buffer;
use ratatui::layout::{Alignment, Constraint, Layout, Rect};
use ratatui::style::{Color, Modifier, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{
    Axis, Block, Chart, Clear, Dataset, GraphType, Paragraph, Tabs, Widget, Wrap,
};
use vibrocontact::scenario::registry::format_number;

use super::app::{App, Mode, Row, Tab};
use super::charts::{exact_axis, linear_axis, log_axis, x_range, y_range};
use super::results::{ContactMap, Results};
use super::theme::Theme;

/// Smallest terminal the explorer draws in.
pub const MIN_WIDTH: u16 = 80;
/// Smallest terminal height.
pub const MIN_HEIGHT: u16 = 24;
/// From this width the transfer spectra get their own pane next to the curve.
const WIDE_RIGHT_WIDTH: u16 = 80;

/// Draw the whole screen.
pub fn draw(frame: &mut Frame, app: &mut App, theme: &Theme) {
    let area = frame.area();
    if area.width < MIN_WIDTH || area.height < MIN_HEIGHT {
        draw_too_small(frame, area, theme);
        return;
    }
    let [main, status] = Layout::vertical([Constraint::Min(0), Constraint::Length(1)]).areas(area);
    let params_width = if area.width >= 110 { 36 } else { 30 };
    let [params, right] =
        Layout::horizontal([Constraint::Length(params_width), Constraint::Min(0)]).areas(main);
    draw_params(frame, params, app, theme);
    let [top, bottom] =
        Layout::vertical([Constraint::Percentage(50), Constraint::Percentage(50)]).areas(right);
    let wide = right.width >= WIDE_RIGHT_WIDTH;
    if wide {
        let [curve, transfer] =
            Layout::horizontal([Constraint::Percentage(50), Constraint::Percentage(50)]).areas(top);
        draw_force_displacement(frame, curve, app, theme);
        draw_transfer(frame, transfer, app, theme);
    } else {
        draw_force_displacement(frame, top, app, theme);
    }
    draw_tabs(frame, bottom, app, theme, wide);
    draw_status(frame, status, app, theme);
    draw_overlay(frame, area, app, theme);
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

fn pane_block<'a>(title: impl Into<Line<'a>>, theme: &Theme) -> Block<'a> {
    Block::bordered().title(title.into().style(theme.heading()))
}

fn draw_params(frame: &mut Frame, area: Rect, app: &mut App, theme: &Theme) {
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
    if selected_line < app.scroll + 1 {
        app.scroll = selected_line.saturating_sub(1);
    } else if selected_line >= app.scroll + list_height {
        app.scroll = selected_line + 1 - list_height;
    }
    app.row_positions = row_lines
        .iter()
        .filter(|(l, _)| *l >= app.scroll && *l < app.scroll + list_height)
        .map(|(l, k)| (inner.y + (l - app.scroll) as u16, *k))
        .collect();
    let visible: Vec<Line> = lines
        .into_iter()
        .skip(app.scroll)
        .take(list_height)
        .collect();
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
        let label = format!("{mark}{:<label_width$}", app.row_label(*row));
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

/// A series to plot: owned points, style, legend name, line or scatter.
struct Series {
    points: Vec<(f64, f64)>,
    style: Style,
    name: Option<String>,
    scatter: bool,
}

impl Series {
    fn line(points: Vec<(f64, f64)>, style: Style, name: Option<String>) -> Self {
        Series {
            points,
            style,
            name,
            scatter: false,
        }
    }

    fn dots(points: Vec<(f64, f64)>, style: Style, name: Option<String>) -> Self {
        Series {
            points,
            style,
            name,
            scatter: true,
        }
    }
}

/// Draw a chart of owned series with the given axes, or a placeholder line when empty.
#[allow(clippy::too_many_arguments)]
fn draw_chart(
    frame: &mut Frame,
    area: Rect,
    block: Block<'_>,
    series: &[Series],
    x: ([f64; 2], Vec<Line<'static>>, &str),
    y: ([f64; 2], Vec<Line<'static>>, &str),
    theme: &Theme,
) {
    // Ratatui draws the legend over the plot without clearing it: names padded to one width
    // cover the whole box, so no plotted dot shows through beside a short name.
    let legend_width = series
        .iter()
        .filter(|s| !s.points.is_empty())
        .filter_map(|s| s.name.as_deref().map(|n| Line::from(n).width()))
        .max()
        .unwrap_or(0);
    let datasets: Vec<Dataset> = series
        .iter()
        .filter(|s| !s.points.is_empty())
        .map(|s| {
            let d = Dataset::default()
                .data(&s.points)
                .style(s.style)
                .marker(if s.scatter {
                    ratatui::symbols::Marker::Dot
                } else {
                    theme.marker()
                })
                .graph_type(if s.scatter {
                    GraphType::Scatter
                } else {
                    GraphType::Line
                });
            match &s.name {
                Some(n) => d.name(format!("{n:<legend_width$}")),
                None => d,
            }
        })
        .collect();
    let chart = Chart::new(datasets)
        .block(block)
        .x_axis(
            Axis::default()
                .title(Span::styled(x.2.to_string(), theme.dim()))
                .bounds(x.0)
                .labels(x.1),
        )
        .y_axis(
            Axis::default()
                .title(Span::styled(y.2.to_string(), theme.dim()))
                .bounds(y.0)
                .labels(y.1),
        )
        .hidden_legend_constraints((Constraint::Ratio(1, 2), Constraint::Ratio(1, 2)));
    frame.render_widget(chart, area);
}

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

fn draw_force_displacement(frame: &mut Frame, area: Rect, app: &App, theme: &Theme) {
    let block = pane_block("Force-displacement", theme);
    let Some(results) = app.results.as_ref().filter(|r| !r.curve.is_empty()) else {
        waiting(frame, area, block, "computing the contact curve...", theme);
        return;
    };
    // With variants the chart's own legend would not fit; a list of the curves replaces it.
    let named = results.variants.is_empty();
    let name = |n: &str| named.then(|| n.to_string());
    let mut series: Vec<Series> = app
        .pins
        .iter()
        .map(|p| Series::line(p.results.curve.clone(), theme.pinned(), None))
        .collect();
    series.extend(
        results
            .variants
            .iter()
            .enumerate()
            .map(|(k, v)| Series::line(v.curve.clone(), theme.variant(k), None)),
    );
    series.push(Series::line(
        results.flat.clone(),
        theme.reference(),
        name("flat plate"),
    ));
    if let Some(fit) = &results.fit {
        series.push(Series::line(fit.clone(), theme.fit(), name("Winkler fit")));
    }
    let (x_lo, x_hi) = x_range(
        series
            .iter()
            .map(|s| s.points.as_slice())
            .chain([results.curve.as_slice()]),
    )
    .unwrap_or((0.0, 1.0));
    let level = app.selected_level_pct() / 100.0;
    let (band_lo, band_hi) = (
        (results.static_force_kn - level * results.max_drive_force_kn).max(0.0),
        results.static_force_kn + level * results.max_drive_force_kn,
    );
    let band_name = format!("{} % band", format_number(app.selected_level_pct()));
    series.push(Series::line(
        vec![(x_lo, band_lo), (x_hi, band_lo)],
        theme.band(),
        name(&band_name),
    ));
    series.push(Series::line(
        vec![(x_lo, band_hi), (x_hi, band_hi)],
        theme.band(),
        None,
    ));
    series.push(Series::line(
        results.curve.clone(),
        theme.primary(),
        name("contact"),
    ));
    let y_hi = y_range(series.iter().map(|s| s.points.as_slice())).map_or(1.0, |r| r.1);
    let x_axis = linear_axis(0.0, x_hi, 5);
    let y_axis = linear_axis(0.0, y_hi, 5);
    let inner = block.inner(area);
    draw_chart(
        frame,
        area,
        block,
        &series,
        (x_axis.0, x_axis.1, "d (mm)"),
        (y_axis.0, y_axis.1, "F (kN)"),
        theme,
    );
    draw_variant_list(frame, inner, results, theme, Corner::BottomRight);
}

/// Where a list box sits in a chart: where the curves leave room.
#[derive(Clone, Copy)]
enum Corner {
    /// Bottom right (rising curves).
    BottomRight,
    /// Bottom left (falling curves).
    BottomLeft,
}

/// The variants' labels in their colours, in a box in a corner of a chart's plot.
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

fn level_index_order(results: &Results, selected_pct: f64) -> Vec<usize> {
    let mut order: Vec<usize> = (0..results.spectra.len()).collect();
    order.sort_by_key(|&k| (results.spectra[k].level_pct - selected_pct).abs() < 1e-9);
    order
}

fn draw_transfer(frame: &mut Frame, area: Rect, app: &App, theme: &Theme) {
    let what = if app.show_phase { "phase" } else { "amplitude" };
    let block = pane_block(format!("Transfer force -> displacement, {what} (t)"), theme);
    let Some(results) = app.results.as_ref().filter(|r| !r.spectra.is_empty()) else {
        waiting(
            frame,
            area,
            block,
            "computing the sweep responses...",
            theme,
        );
        return;
    };
    let selected = app.selected_level_pct();
    let pick = |s: &super::results::LevelSpectrum| {
        if app.show_phase {
            s.phase_deg.clone()
        } else {
            s.log_amplitude.clone()
        }
    };
    let mut series: Vec<Series> = app
        .pins
        .iter()
        .filter_map(|p| {
            p.results
                .spectra
                .iter()
                .find(|s| (s.level_pct - selected).abs() < 1e-9)
        })
        .map(|s| Series::line(pick(s), theme.pinned(), None))
        .collect();
    for (k, v) in results.variants.iter().enumerate() {
        if let Some(s) = v
            .spectra
            .iter()
            .find(|s| (s.level_pct - selected).abs() < 1e-9)
        {
            series.push(Series::line(pick(s), theme.variant(k), None));
        }
    }
    for k in level_index_order(results, selected) {
        let s = &results.spectra[k];
        let is_selected = (s.level_pct - selected).abs() < 1e-9;
        let name = format!("{} %", format_number(s.level_pct));
        series.push(Series::line(
            pick(s),
            theme.series(k, is_selected),
            Some(name),
        ));
    }
    if !app.show_phase {
        let markers: Vec<(f64, f64)> = results
            .spectra
            .iter()
            .filter_map(|s| Some((s.resonance_hz?, s.peak_amplitude_m_per_n?.log10())))
            .collect();
        series.push(Series::dots(markers, theme.primary(), None));
    }
    let (x_lo, x_hi) = x_range(series.iter().map(|s| s.points.as_slice())).unwrap_or((0.0, 1.0));
    let x_axis = exact_axis(x_lo.floor(), x_hi.ceil(), 5);
    let (y_lo, y_hi) = y_range(series.iter().map(|s| s.points.as_slice())).unwrap_or((0.0, 1.0));
    let y_axis = if app.show_phase {
        let a = linear_axis(y_lo.min(-180.0), y_hi.max(0.0), 5);
        (a.0, a.1, "phase (deg)")
    } else {
        let a = log_axis(10f64.powf(y_lo), 10f64.powf(y_hi));
        (a.0, a.1, "|H| (m/N)")
    };
    draw_chart(
        frame,
        area,
        block,
        &series,
        (x_axis.0, x_axis.1, "f (Hz)"),
        y_axis,
        theme,
    );
}

fn draw_tabs(frame: &mut Frame, area: Rect, app: &App, theme: &Theme, wide: bool) {
    let tabs: Vec<Tab> = if wide {
        vec![Tab::Resonance, Tab::TimeWindow, Tab::ContactMap]
    } else {
        vec![
            Tab::Transfer,
            Tab::Resonance,
            Tab::TimeWindow,
            Tab::ContactMap,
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
        Tab::Transfer => draw_transfer(frame, body, app, theme),
        Tab::Resonance => draw_resonance(frame, body, app, theme),
        Tab::TimeWindow => draw_time_window(frame, body, app, theme),
        Tab::ContactMap => draw_contact_map(frame, body, app, theme),
    }
}

fn spectra_resonances(spectra: &[super::results::LevelSpectrum]) -> Vec<(f64, f64)> {
    spectra
        .iter()
        .filter_map(|s| Some((s.level_pct, s.resonance_hz?)))
        .collect()
}

fn resonance_points(results: &Results) -> Vec<(f64, f64)> {
    spectra_resonances(&results.spectra)
}

fn draw_resonance(frame: &mut Frame, area: Rect, app: &App, theme: &Theme) {
    let block = pane_block("Resonance vs drive level (Tab: next view)", theme);
    let Some(results) = app.results.as_ref().filter(|r| !r.spectra.is_empty()) else {
        waiting(
            frame,
            area,
            block,
            "computing the sweep responses...",
            theme,
        );
        return;
    };
    let table_width = if area.width >= 70 { 34 } else { 22 };
    let [chart_area, table_area] =
        Layout::horizontal([Constraint::Min(30), Constraint::Length(table_width)]).areas(area);
    let compact = table_width < 34;
    let mut series: Vec<Series> = app
        .pins
        .iter()
        .map(|p| Series::line(resonance_points(&p.results), theme.pinned(), None))
        .collect();
    series.extend(
        results
            .variants
            .iter()
            .enumerate()
            .map(|(k, v)| Series::line(spectra_resonances(&v.spectra), theme.variant(k), None)),
    );
    let points = resonance_points(results);
    let name = results.variants.is_empty().then(|| "resonance".to_string());
    series.push(Series::line(points.clone(), theme.primary(), name));
    series.push(Series::dots(points, theme.primary(), None));
    let (y_lo, y_hi) = y_range(series.iter().map(|s| s.points.as_slice())).unwrap_or((0.0, 1.0));
    let x_axis = linear_axis(0.0, 100.0, 6);
    let y_axis = linear_axis((y_lo - 2.0).max(0.0), y_hi + 2.0, 5);
    let plot = block.inner(chart_area);
    draw_chart(
        frame,
        chart_area,
        block,
        &series,
        (x_axis.0, x_axis.1, "drive level (%)"),
        (y_axis.0, y_axis.1, "f (Hz)"),
        theme,
    );
    draw_variant_list(frame, plot, results, theme, Corner::BottomLeft);
    let selected = app.selected_level_pct();
    let header = if compact {
        "level  f res"
    } else {
        " level  f res   |H| peak"
    };
    let mut lines = vec![Line::styled(header, theme.heading())];
    for (k, s) in results.spectra.iter().enumerate() {
        let f = s
            .resonance_hz
            .map_or("   -  ".to_string(), |f| format!("{f:5.1} Hz"));
        let a = s
            .peak_amplitude_m_per_n
            .map_or("-".to_string(), |a| format!("{a:.2e}"));
        let style = theme.series(k, (s.level_pct - selected).abs() < 1e-9);
        let row = if compact {
            format!("{:>3} % {f}", format_number(s.level_pct))
        } else {
            format!(" {:>4} % {f} {a}", format_number(s.level_pct))
        };
        lines.push(Line::styled(row, style));
        if !s.decoupling.is_empty() {
            lines.push(Line::styled(format!("   {}", s.decoupling), theme.dim()));
        }
    }
    if !results.model_summary.is_empty() {
        lines.push(Line::styled(results.model_summary.clone(), theme.dim()));
    }
    frame.render_widget(
        Paragraph::new(lines)
            .wrap(Wrap { trim: false })
            .block(Block::bordered()),
        table_area,
    );
}

fn draw_time_window(frame: &mut Frame, area: Rect, app: &App, theme: &Theme) {
    let Some(results) = app.results.as_ref().filter(|r| !r.windows.is_empty()) else {
        let block = pane_block("Time window (Fig. 5)", theme);
        waiting(
            frame,
            area,
            block,
            "computing the sweep responses...",
            theme,
        );
        return;
    };
    let title = format!(
        "Plate acceleration / drive level from t = {} s (Fig. 5)",
        format_number(results.window_start_s)
    );
    let block = pane_block(title, theme);
    let selected = app.selected_level_pct();
    let mut series = Vec::new();
    let mut order: Vec<usize> = (0..results.windows.len()).collect();
    order.sort_by_key(|&k| (results.windows[k].level_pct - selected).abs() < 1e-9);
    for k in order {
        let w = &results.windows[k];
        let is_selected = (w.level_pct - selected).abs() < 1e-9;
        series.push(Series::line(
            w.points.clone(),
            theme.series(k, is_selected),
            Some(format!("{} %", format_number(w.level_pct))),
        ));
    }
    let (x_lo, x_hi) = x_range(series.iter().map(|s| s.points.as_slice())).unwrap_or((0.0, 1.0));
    let (y_lo, y_hi) = y_range(series.iter().map(|s| s.points.as_slice())).unwrap_or((-1.0, 1.0));
    let x_axis = linear_axis(x_lo, x_hi, 5);
    let y_axis = linear_axis(y_lo, y_hi, 5);
    draw_chart(
        frame,
        area,
        block,
        &series,
        (x_axis.0, x_axis.1, "t (s)"),
        (y_axis.0, y_axis.1, "a/L (m/s2)"),
        theme,
    );
}

fn draw_contact_map(frame: &mut Frame, area: Rect, app: &App, theme: &Theme) {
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

fn spinner(app: &App) -> &'static str {
    const FRAMES: [&str; 4] = ["|", "/", "-", "\\"];
    let t = app
        .status
        .started
        .map_or(0, |s| (s.elapsed().as_millis() / 120) as usize);
    FRAMES[t % FRAMES.len()]
}

fn draw_status(frame: &mut Frame, area: Rect, app: &App, theme: &Theme) {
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
    if let Some(r) = &app.results {
        let dyn_res = r.dynamics_resolution.map_or("-".to_string(), |d| d.label());
        spans.push(Span::styled(
            format!(
                "| curve {} · spectra {} ",
                r.curve_resolution.label(),
                dyn_res
            ),
            theme.dim(),
        ));
    }
    if !app.pins.is_empty() {
        spans.push(Span::styled(
            format!("| {} pinned ", app.pins.len()),
            theme.dim(),
        ));
    }
    let help = Span::styled(" ? help  q quit ", theme.heading());
    let used: usize = spans.iter().map(|s| s.content.chars().count()).sum();
    let pad = (area.width as usize).saturating_sub(used + help.content.chars().count());
    spans.push(Span::raw(" ".repeat(pad)));
    spans.push(help);
    frame.render_widget(
        Paragraph::new(Line::from(spans)).style(Style::default().add_modifier(Modifier::empty())),
        area,
    );
}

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

fn draw_overlay(frame: &mut Frame, area: Rect, app: &App, theme: &Theme) {
    match &app.mode {
        Mode::Help => draw_help(frame, area, app, theme),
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

/// Key bindings shown in the help overlay.
const KEYS: &[(&str, &str)] = &[
    ("↑/↓ j/k", "select a parameter"),
    ("←/→ h/l", "nudge it (Shift x10, Alt x0.1)"),
    ("Enter", "type an exact value (Esc cancels)"),
    ("r / R", "reset this parameter / all to the preset"),
    ("[ / ]", "select the previous / next drive level"),
    ("Tab, 1-4", "switch the lower view"),
    ("t", "transfer amplitude / phase"),
    ("c / C", "pin results for comparison / clear pins"),
    ("p / s", "load a preset / save as a preset"),
    ("e", "export figures (PNG, SVG) and data (CSV)"),
    ("? Esc", "this help / close it"),
    ("q Ctrl-C", "quit"),
];

fn draw_help(frame: &mut Frame, area: Rect, app: &App, theme: &Theme) {
    let rect = centered(area, 76, area.height.saturating_sub(2));
    let mut lines: Vec<Line> = KEYS
        .iter()
        .map(|(k, what)| {
            Line::from(vec![
                Span::styled(format!("{k:>10}  "), theme.heading()),
                Span::raw(*what),
            ])
        })
        .collect();
    lines.push(Line::raw(""));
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
    lines.push(Line::styled(title, theme.heading()));
    lines.push(Line::from(format!("range: {}", app.row_range(row))));
    lines.push(Line::from(help));
    frame.render_widget(Clear, rect);
    frame.render_widget(
        Paragraph::new(lines)
            .wrap(Wrap { trim: true })
            .block(pane_block("Help (any key closes)", theme)),
        rect,
    );
}

#[cfg(test)]
mod tests {
    use ratatui::Terminal;
    use ratatui::backend::TestBackend;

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
        let series = [
            Series::line(dense.clone(), Style::default(), Some("short".into())),
            Series::line(dense, Style::default(), Some("a much longer name".into())),
        ];
        let mut terminal = Terminal::new(TestBackend::new(60, 12)).unwrap();
        terminal
            .draw(|frame| {
                draw_chart(
                    frame,
                    frame.area(),
                    Block::bordered(),
                    &series,
                    ([0.0, 1.0], vec![], "x"),
                    ([0.0, 1.0], vec![], "y"),
                    &theme,
                );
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
}
