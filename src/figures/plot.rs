//! Charts drawn with plotters: a [`Figure`] is named series on axes in display units (log
//! axes optional), with a legend placed where the data leave room.

use std::io::Write;
use std::path::Path;

use plotters::coord::Shift;
use plotters::coord::ranged1d::ValueFormatter;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::palette::{FADED, PALETTE};
use super::writers::{Drawable, csv_field, csv_header};
use crate::atomic_file::Overwrite;
use crate::error::{Error, Result};

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SeriesKind {
    /// A polyline.
    Line,
    /// Markers only.
    Points,
    /// Open circles: points that stand apart from the filled ones (e.g. the resonance of a
    /// drive level at which the plate lost contact).
    HollowPoints,
}

/// Where a label sits relative to its point.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LabelPlace {
    /// Centred above the point.
    Above,
    /// Below the point, ending at it (clear of a line falling to the right).
    BelowLeft,
}

/// A text annotation at a point of a chart, e.g. "off 2.6 s" beside a decoupled level's
/// resonance; written to the CSV as a row whose series is `label: <text>`.
#[derive(Debug, Clone, PartialEq)]
pub struct Label {
    /// The point annotated, in the axes' units.
    pub at: (f64, f64),
    /// The text.
    pub text: String,
    /// Above or below the point.
    pub place: LabelPlace,
}

impl Label {
    /// The CSV series name of the label: `label: <text>`.
    pub fn csv_name(&self) -> String {
        format!("{LABEL_PREFIX}{}", self.text)
    }
}

/// What the `series` column of a label's CSV row starts with.
pub const LABEL_PREFIX: &str = "label: ";

/// How prominent a series is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Emphasis {
    /// Normal weight.
    Normal,
    /// Drawn thicker (the selected drive level).
    Highlight,
    /// Grey and thin (pinned comparisons).
    Faded,
}

/// One named series of a chart.
#[derive(Debug, Clone, PartialEq)]
pub struct FigureSeries {
    /// Legend name (also the `series` column of the CSV); series repeating an earlier name
    /// add no legend entry (one curve drawn in pieces).
    pub name: String,
    /// (x, y) in the axes' display units.
    pub points: Vec<(f64, f64)>,
    /// Line or points.
    pub kind: SeriesKind,
    /// Weight.
    pub emphasis: Emphasis,
    /// Index into the palette.
    pub colour: usize,
    /// An explicit colour that replaces the palette entry (e.g. a ramp over drive levels).
    pub rgb: Option<[u8; 3]>,
}

impl FigureSeries {
    /// A line series.
    pub fn line(name: impl Into<String>, points: Vec<(f64, f64)>, colour: usize) -> Self {
        FigureSeries {
            name: name.into(),
            points,
            kind: SeriesKind::Line,
            emphasis: Emphasis::Normal,
            colour,
            rgb: None,
        }
    }

    /// A point series.
    pub fn points(name: impl Into<String>, points: Vec<(f64, f64)>, colour: usize) -> Self {
        FigureSeries {
            kind: SeriesKind::Points,
            ..Self::line(name, points, colour)
        }
    }

    /// The same series with another emphasis.
    pub fn with_emphasis(mut self, emphasis: Emphasis) -> Self {
        self.emphasis = emphasis;
        self
    }

    /// The same series in an explicit colour.
    pub fn with_rgb(mut self, rgb: [u8; 3]) -> Self {
        self.rgb = Some(rgb);
        self
    }
}

/// Where a chart's legend goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LegendPosition {
    /// Middle of the right edge (plotters' default).
    #[default]
    MiddleRight,
    /// The corner of the plot that the data leave emptiest.
    Auto,
}

/// How a chart is laid out beyond its data.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Layout {
    /// Logarithmic x axis (values must be > 0), e.g. the log–log axes of Fig. 2.
    pub log_x: bool,
    /// Legend position.
    pub legend: LegendPosition,
}

/// A chart.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// Title drawn above the plot.
    pub title: String,
    /// x-axis label with unit, e.g. `displacement (mm)`.
    pub x_label: String,
    /// y-axis label with unit.
    pub y_label: String,
    /// Logarithmic y axis (values must be > 0).
    pub log_y: bool,
    /// The series, drawn in order (later on top).
    pub series: Vec<FigureSeries>,
    /// Text annotations, drawn over the series.
    pub labels: Vec<Label>,
}

/// Pixel size of chart images.
const CHART_SIZE: (u32, u32) = (1000, 700);

/// Radius of an open circle in pixels (a filled marker's is 5).
const HOLLOW_RADIUS: i32 = 7;

/// Size of label text in pixels.
const LABEL_FONT_PX: u32 = 17;

/// Plot-space position of a value on a linear or logarithmic axis.
fn axis_position(v: f64, log: bool) -> f64 {
    if log { v.log10() } else { v }
}

/// The range of an axis: decades on a log axis; on a linear axis the data range, widened
/// when it is a single value, with a 5 % margin when `margin` (never below 0 for data ≥ 0).
fn axis_range(low: f64, high: f64, log: bool, margin: bool) -> (f64, f64) {
    if log {
        let a = low.log10().floor();
        let b = high.log10().ceil().max(a + 1.0);
        // Just beyond the decades: plotters finds its first tick by rounding log10 of the range
        // start up, and 10^a computes to slightly below the decade for some a.
        return (10f64.powf(a) * (1.0 - 1e-9), 10f64.powf(b) * (1.0 + 1e-9));
    }
    let (a, b) = if high > low {
        (low, high)
    } else {
        (
            low - 0.5 * low.abs().max(1.0),
            high + 0.5 * high.abs().max(1.0),
        )
    };
    if !margin {
        return (a, b);
    }
    let m = 0.05 * (b - a);
    (if a >= 0.0 { (a - m).max(0.0) } else { a - m }, b + m)
}

/// Tick labels of a log axis: plain numbers within 10⁻³…10⁴, powers of ten beyond.
fn log_tick_label(v: f64) -> String {
    if (1e-3..1e4).contains(&v.abs()) {
        crate::scenario::registry::format_number(v)
    } else {
        format!("{v:.0e}")
    }
}

impl Figure {
    /// Whether a point can be drawn: finite, and positive on a log axis.
    fn plottable(&self, layout: &Layout, (x, y): (f64, f64)) -> bool {
        x.is_finite() && y.is_finite() && (!self.log_y || y > 0.0) && (!layout.log_x || x > 0.0)
    }

    /// Check that every point is finite (and positive on a log axis) and something is drawn.
    fn validate(&self, path: &Path, layout: &Layout) -> Result<()> {
        let mut any = false;
        for s in &self.series {
            for &(x, y) in &s.points {
                if !self.plottable(layout, (x, y)) {
                    return Err(Error::file(
                        path,
                        format!("series '{}' has an unplottable point ({x}, {y})", s.name),
                    ));
                }
                any = true;
            }
        }
        for label in &self.labels {
            let (x, y) = label.at;
            if !self.plottable(layout, (x, y)) {
                return Err(Error::file(
                    path,
                    format!(
                        "label '{}' is at an unplottable point ({x}, {y})",
                        label.text
                    ),
                ));
            }
        }
        if any {
            Ok(())
        } else {
            Err(Error::file(path, "the figure has no data to draw"))
        }
    }

    fn ranges(&self, layout: &Layout) -> ((f64, f64), (f64, f64)) {
        let pts = self.series.iter().flat_map(|s| s.points.iter());
        let (mut x0, mut x1, mut y0, mut y1) = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        for &(x, y) in pts {
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
        (
            axis_range(x0, x1, layout.log_x, false),
            axis_range(y0, y1, self.log_y, true),
        )
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        layout: &Layout,
    ) -> std::result::Result<(), String> {
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let ((x0, x1), (mut y0, mut y1)) = self.ranges(layout);
        let (legend, crowded) = self.legend_position(layout, ((x0, x1), (y0, y1)));
        if crowded {
            (y0, y1) = self.with_legend_headroom((y0, y1));
        }
        let mut builder = ChartBuilder::on(root);
        builder
            .caption(&self.title, ("sans-serif", 26))
            .margin(18)
            .x_label_area_size(55)
            .y_label_area_size(85);
        let e = |e: plotters::drawing::DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        match (layout.log_x, self.log_y) {
            (false, false) => {
                let mut chart = builder.build_cartesian_2d(x0..x1, y0..y1).map_err(e)?;
                self.draw_mesh(&mut chart, false, false)?;
                self.draw_series(&mut chart, legend)
            }
            (false, true) => {
                let mut chart = builder
                    .build_cartesian_2d(x0..x1, (y0..y1).log_scale())
                    .map_err(e)?;
                self.draw_mesh(&mut chart, false, true)?;
                self.draw_series(&mut chart, legend)
            }
            (true, false) => {
                let mut chart = builder
                    .build_cartesian_2d((x0..x1).log_scale(), y0..y1)
                    .map_err(e)?;
                self.draw_mesh(&mut chart, true, false)?;
                self.draw_series(&mut chart, legend)
            }
            (true, true) => {
                let mut chart = builder
                    .build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())
                    .map_err(e)?;
                self.draw_mesh(&mut chart, true, true)?;
                self.draw_series(&mut chart, legend)
            }
        }
    }

    fn draw_mesh<'a, DB, X, Y>(
        &self,
        chart: &mut ChartContext<'a, DB, Cartesian2d<X, Y>>,
        log_x: bool,
        log_y: bool,
    ) -> std::result::Result<(), String>
    where
        DB: DrawingBackend + 'a,
        X: Ranged<ValueType = f64> + ValueFormatter<f64>,
        Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
    {
        let log_label = |v: &f64| log_tick_label(*v);
        let mut mesh = chart.configure_mesh();
        mesh.x_desc(&self.x_label)
            .y_desc(&self.y_label)
            .label_style(("sans-serif", 18));
        if log_x {
            mesh.x_label_formatter(&log_label);
        }
        if log_y {
            mesh.y_label_formatter(&log_label);
        }
        mesh.draw().map_err(|e| e.to_string())
    }

    /// The legend's size as fractions of the plot's width and height (a 1000 x 700 chart
    /// plots on about 880 x 570 pixels; legend labels are 17 px).
    fn legend_size(&self) -> (f64, f64) {
        let mut labelled: Vec<&str> = Vec::new();
        for s in &self.series {
            if !s.name.is_empty()
                && s.emphasis != Emphasis::Faded
                && !labelled.contains(&s.name.as_str())
            {
                labelled.push(&s.name);
            }
        }
        let longest = labelled
            .iter()
            .map(|name| name.chars().count())
            .max()
            .unwrap_or(0);
        (
            ((longest as f64 * 9.5 + 50.0) / 880.0).min(0.9),
            ((labelled.len() as f64 * 22.0 + 12.0) / 570.0).min(0.9),
        )
    }

    /// The y range raised so that the data stay below a legend in an upper corner.
    fn with_legend_headroom(&self, (y0, y1): (f64, f64)) -> (f64, f64) {
        let (_, height) = self.legend_size();
        let keep = (1.0 - height - 0.04).max(0.1);
        if self.log_y {
            let (a, b) = (y0.log10(), y1.log10());
            (y0, 10f64.powf(a + (b - a) / keep))
        } else {
            (y0, y0 + (y1 - y0) / keep)
        }
    }

    /// The legend position: fixed, or the plot corner with the fewest data under a box the
    /// size of the legend (positions measured along the lines, on the plotted scales); and
    /// whether that corner still holds data (then the caller makes headroom for it).
    fn legend_position(
        &self,
        layout: &Layout,
        ((x0, x1), (y0, y1)): ((f64, f64), (f64, f64)),
    ) -> (SeriesLabelPosition, bool) {
        if layout.legend == LegendPosition::MiddleRight {
            return (SeriesLabelPosition::MiddleRight, false);
        }
        let (px0, px1) = (
            axis_position(x0, layout.log_x),
            axis_position(x1, layout.log_x),
        );
        let (py0, py1) = (axis_position(y0, self.log_y), axis_position(y1, self.log_y));
        let unit = |(x, y): (f64, f64)| {
            (
                (axis_position(x, layout.log_x) - px0) / (px1 - px0),
                (axis_position(y, self.log_y) - py0) / (py1 - py0),
            )
        };
        let (width, height) = self.legend_size();
        let mut samples = Vec::new();
        for s in &self.series {
            let pts: Vec<(f64, f64)> = s.points.iter().map(|&p| unit(p)).collect();
            samples.extend(pts.iter().copied());
            for pair in pts.windows(2) {
                for k in 1..16 {
                    let f = k as f64 / 16.0;
                    samples.push((
                        pair[0].0 + f * (pair[1].0 - pair[0].0),
                        pair[0].1 + f * (pair[1].1 - pair[0].1),
                    ));
                }
            }
        }
        let corners = [
            (SeriesLabelPosition::UpperRight, 1.0 - width, 1.0 - height),
            (SeriesLabelPosition::UpperLeft, 0.0, 1.0 - height),
            (SeriesLabelPosition::LowerRight, 1.0 - width, 0.0),
            (SeriesLabelPosition::LowerLeft, 0.0, 0.0),
        ];
        let crowding = |&(_, left, bottom): &(SeriesLabelPosition, f64, f64)| {
            samples
                .iter()
                .filter(|&&(x, y)| {
                    x >= left - 0.02
                        && x <= left + width + 0.02
                        && y >= bottom - 0.02
                        && y <= bottom + height + 0.02
                })
                .count()
        };
        let mut best = (SeriesLabelPosition::UpperRight, usize::MAX);
        for corner in &corners {
            let count = crowding(corner);
            if count < best.1 {
                best = (corner.0.clone(), count);
            }
        }
        if best.1 > 0 {
            // No free corner: the caller raises the y range; the upper right is then free.
            return (SeriesLabelPosition::UpperRight, true);
        }
        (best.0, false)
    }

    fn draw_series<'a, DB, X, Y>(
        &self,
        chart: &mut ChartContext<'a, DB, Cartesian2d<X, Y>>,
        legend: SeriesLabelPosition,
    ) -> std::result::Result<(), String>
    where
        DB: DrawingBackend + 'a,
        X: Ranged<ValueType = f64>,
        Y: Ranged<ValueType = f64>,
    {
        let mut labelled: Vec<&str> = Vec::new();
        for s in &self.series {
            let colour = match (s.emphasis, s.rgb) {
                (Emphasis::Faded, _) => FADED,
                (_, Some([r, g, b])) => RGBColor(r, g, b),
                _ => PALETTE[s.colour % PALETTE.len()],
            };
            let width = match s.emphasis {
                Emphasis::Highlight => 4,
                Emphasis::Faded => 1,
                Emphasis::Normal => 2,
            };
            let style = ShapeStyle::from(&colour).stroke_width(width);
            let drawn = match s.kind {
                SeriesKind::Line if width == 1 => chart
                    .draw_series(LineSeries::new(s.points.iter().copied(), style))
                    .map_err(|e| e.to_string())?,
                // Thick polylines are drawn segment by segment: plotters joins the segments of
                // one thick path with mitres, which shoot far past sharp turns of noisy data.
                SeriesKind::Line => chart
                    .draw_series(
                        s.points
                            .windows(2)
                            .map(|pair| PathElement::new(vec![pair[0], pair[1]], style)),
                    )
                    .map_err(|e| e.to_string())?,
                SeriesKind::Points => chart
                    .draw_series(s.points.iter().map(|&p| Circle::new(p, 5, style.filled())))
                    .map_err(|e| e.to_string())?,
                SeriesKind::HollowPoints => chart
                    .draw_series(
                        s.points
                            .iter()
                            .map(|&p| Circle::new(p, HOLLOW_RADIUS, style)),
                    )
                    .map_err(|e| e.to_string())?,
            };
            if !s.name.is_empty()
                && s.emphasis != Emphasis::Faded
                && !labelled.contains(&s.name.as_str())
            {
                labelled.push(&s.name);
                let kind = s.kind;
                drawn.label(s.name.clone()).legend(move |(x, y)| {
                    let marker: DynElement<'static, DB, (i32, i32)> = match kind {
                        SeriesKind::Line => {
                            PathElement::new(vec![(x, y), (x + 22, y)], style).into_dyn()
                        }
                        SeriesKind::Points => {
                            Circle::new((x + 11, y), 5, style.filled()).into_dyn()
                        }
                        SeriesKind::HollowPoints => {
                            Circle::new((x + 11, y), HOLLOW_RADIUS, style).into_dyn()
                        }
                    };
                    marker
                });
            }
        }
        self.draw_labels(chart)?;
        if !labelled.is_empty() {
            chart
                .configure_series_labels()
                .position(legend)
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .label_font(("sans-serif", 17))
                .draw()
                .map_err(|e| e.to_string())?;
        }
        Ok(())
    }

    /// The text labels on a light box, clear of a hollow marker at their point: centred above
    /// it, or below it ending at it (away from a falling line); kept inside the plot, and
    /// stacked away from the point where they would overlap an earlier label.
    fn draw_labels<'a, DB, X, Y>(
        &self,
        chart: &mut ChartContext<'a, DB, Cartesian2d<X, Y>>,
    ) -> std::result::Result<(), String>
    where
        DB: DrawingBackend + 'a,
        X: Ranged<ValueType = f64>,
        Y: Ranged<ValueType = f64>,
    {
        let font = ("sans-serif", LABEL_FONT_PX)
            .into_font()
            .color(&BLACK)
            .pos(Pos::new(HPos::Left, VPos::Top));
        let (plot_x, plot_y) = chart.plotting_area().get_pixel_range();
        let mut placed: Vec<[i32; 4]> = Vec::new();
        for label in &self.labels {
            let (px, py) = chart.backend_coord(&label.at);
            let (w, h) = chart
                .plotting_area()
                .estimate_text_size(&label.text, &font)
                .map_err(|e| e.to_string())?;
            let (w, h) = (w as i32, h as i32);
            let (left, mut top, step) = match label.place {
                LabelPlace::Above => (px - w / 2, py - HOLLOW_RADIUS - 4 - h, -(h + 3)),
                LabelPlace::BelowLeft => (px - w, py + HOLLOW_RADIUS + 2, h + 3),
            };
            let left = left.clamp(plot_x.start + 4, (plot_x.end - w - 4).max(plot_x.start));
            let overlaps = |top: i32, r: &[i32; 4]| {
                left < r[2] && r[0] < left + w && top < r[3] && r[1] < top + h
            };
            for _ in 0..self.labels.len() {
                if !placed.iter().any(|r| overlaps(top, r)) {
                    break;
                }
                top += step;
            }
            let top = top.clamp(plot_y.start + 2, (plot_y.end - h - 2).max(plot_y.start));
            placed.push([left, top, left + w, top + h]);
            let (dx, dy) = (left - px, top - py);
            let backdrop = WHITE.mix(0.8).filled();
            chart
                .draw_series(std::iter::once(
                    EmptyElement::at(label.at)
                        + Rectangle::new([(dx - 2, dy - 1), (dx + w + 2, dy + h + 1)], backdrop)
                        + Text::new(label.text.clone(), (dx, dy), font.clone()),
                ))
                .map_err(|e| e.to_string())?;
        }
        Ok(())
    }

    /// Write the figure as PNG.
    pub fn write_png(&self, path: &Path, overwrite: Overwrite) -> Result<()> {
        self.laid_out(&Layout::default()).write_png(path, overwrite)
    }

    /// Write the figure as SVG.
    pub fn write_svg(&self, path: &Path, overwrite: Overwrite) -> Result<()> {
        self.laid_out(&Layout::default()).write_svg(path, overwrite)
    }

    /// Write the data as CSV: `series,<x label>,<y label>` with one row per point, then one
    /// row per label (series `label: <text>`, at its point).
    pub fn write_csv(&self, path: &Path, overwrite: Overwrite) -> Result<()> {
        self.laid_out(&Layout::default()).write_csv(path, overwrite)
    }

    /// Write `<stem>.png`, `<stem>.svg` and `<stem>.csv` into `dir`.
    pub fn write_all(&self, dir: &Path, stem: &str, overwrite: Overwrite) -> Result<()> {
        self.write_all_with(dir, stem, overwrite, &Layout::default())
    }

    /// [`Figure::write_all`] with a layout (log x axis, legend position).
    pub fn write_all_with(
        &self,
        dir: &Path,
        stem: &str,
        overwrite: Overwrite,
        layout: &Layout,
    ) -> Result<()> {
        self.laid_out(layout).write_all(dir, stem, overwrite)
    }

    fn laid_out<'a>(&'a self, layout: &'a Layout) -> LaidOut<'a> {
        LaidOut {
            figure: self,
            layout,
        }
    }
}

/// A figure with its layout: what the writers draw.
struct LaidOut<'a> {
    figure: &'a Figure,
    layout: &'a Layout,
}

impl Drawable for LaidOut<'_> {
    fn validate(&self, path: &Path) -> Result<()> {
        self.figure.validate(path, self.layout)
    }

    fn size(&self) -> (u32, u32) {
        CHART_SIZE
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> std::result::Result<(), String> {
        self.figure.draw(root, self.layout)
    }

    fn write_csv_rows(&self, w: &mut dyn Write) -> std::io::Result<()> {
        let f = self.figure;
        writeln!(
            w,
            "series,{},{}",
            csv_header(&f.x_label),
            csv_header(&f.y_label)
        )?;
        for s in &f.series {
            for (x, y) in &s.points {
                writeln!(w, "{},{x:e},{y:e}", csv_field(&s.name))?;
            }
        }
        for label in &f.labels {
            let (x, y) = label.at;
            writeln!(w, "{},{x:e},{y:e}", csv_field(&label.csv_name()))?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests;
