//! Publication figures (PNG and SVG, drawn with plotters) and the CSV each is drawn from.
//!
//! A [`Figure`] is a chart of named series with axes in display units, optionally with a log
//! y axis; a [`MapFigure`] is a height or pressure map with a colour bar. Every file is written
//! atomically and never overwrites an existing one unless allowed.

use std::io::Write;
use std::path::Path;
use std::sync::Once;

use plotters::coord::Shift;
use plotters::coord::ranged1d::ValueFormatter;
use plotters::prelude::*;

use crate::atomic_file::{Overwrite, write_atomically, write_atomically_to_path};
use crate::error::{Error, Result};

pub mod preset;

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SeriesKind {
    /// A polyline.
    Line,
    /// Markers only.
    Points,
}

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

/// A colour of an ordered sequence (drive levels), `t` in [0, 1] from first to last: the
/// viridis ramp from dark blue to green, stopping short of its pale yellow end.
pub fn sequence_rgb(t: f64) -> [u8; 3] {
    let RGBColor(r, g, b) = ramp(0.85 * t);
    [r, g, b]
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
}

/// A map of values on a grid (row 0 at the top), with a colour bar.
#[derive(Debug, Clone, PartialEq)]
pub struct MapFigure {
    /// Title.
    pub title: String,
    /// Colour-bar label with unit.
    pub value_label: String,
    /// Rows.
    pub rows: usize,
    /// Columns.
    pub cols: usize,
    /// Cell size in mm (for the axes).
    pub spacing_mm: f64,
    /// Row-major values.
    pub values: Vec<f64>,
}

/// Pixel size of chart images.
const CHART_SIZE: (u32, u32) = (1000, 700);
/// Largest map image side (maps are drawn cell by cell after block-averaging to this).
const MAP_MAX_PIXELS: usize = 720;
/// Distinct, colour-blind-friendly series colours (Okabe–Ito plus black).
const PALETTE: [RGBColor; 8] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(240, 228, 66),
    RGBColor(0, 0, 0),
];
const FADED: RGBColor = RGBColor(185, 185, 185);

static FONT: Once = Once::new();

/// Register the bundled DejaVu Sans as plotters' "sans-serif" (no system fonts needed).
fn ensure_font() {
    FONT.call_once(|| {
        let bytes: &'static [u8] = include_bytes!("../assets/fonts/DejaVuSans.ttf");
        // The bundled font is a valid TrueType file; if registration failed, text would be
        // missing from PNGs but the figures would still be written.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, bytes);
    });
}

fn plot_error(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::file(path, format!("could not draw the figure: {e}"))
}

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
    /// Check that every point is finite (and positive on a log axis) and something is drawn.
    fn validate(&self, path: &Path, layout: &Layout) -> Result<()> {
        let mut any = false;
        for s in &self.series {
            for &(x, y) in &s.points {
                if !x.is_finite()
                    || !y.is_finite()
                    || (self.log_y && y <= 0.0)
                    || (layout.log_x && x <= 0.0)
                {
                    return Err(Error::file(
                        path,
                        format!("series '{}' has an unplottable point ({x}, {y})", s.name),
                    ));
                }
                any = true;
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
                    };
                    marker
                });
            }
        }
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

    /// Write the figure as PNG.
    pub fn write_png(&self, path: &Path, overwrite: Overwrite) -> Result<()> {
        self.write_png_laid_out(path, overwrite, &Layout::default())
    }

    fn write_png_laid_out(&self, path: &Path, overwrite: Overwrite, layout: &Layout) -> Result<()> {
        self.validate(path, layout)?;
        ensure_font();
        write_png_with(path, overwrite, CHART_SIZE, |root| self.draw(root, layout))
    }

    /// Write the figure as SVG.
    pub fn write_svg(&self, path: &Path, overwrite: Overwrite) -> Result<()> {
        self.write_svg_laid_out(path, overwrite, &Layout::default())
    }

    fn write_svg_laid_out(&self, path: &Path, overwrite: Overwrite, layout: &Layout) -> Result<()> {
        self.validate(path, layout)?;
        ensure_font();
        write_svg_with(path, overwrite, CHART_SIZE, |root| self.draw(root, layout))
    }

    /// Write the data as CSV: `series,<x label>,<y label>` with one row per point.
    pub fn write_csv(&self, path: &Path, overwrite: Overwrite) -> Result<()> {
        self.validate(path, &Layout::default())?;
        write_atomically(path, overwrite, |w: &mut dyn Write| {
            writeln!(
                w,
                "series,{},{}",
                csv_header(&self.x_label),
                csv_header(&self.y_label)
            )?;
            for s in &self.series {
                for (x, y) in &s.points {
                    writeln!(w, "{},{x:e},{y:e}", csv_field(&s.name))?;
                }
            }
            Ok(())
        })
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
        self.write_png_laid_out(&dir.join(format!("{stem}.png")), overwrite, layout)?;
        self.write_svg_laid_out(&dir.join(format!("{stem}.svg")), overwrite, layout)?;
        self.write_csv(&dir.join(format!("{stem}.csv")), overwrite)
    }
}

/// `displacement (mm)` → `displacement_mm`: a CSV header from an axis label (`/` reads
/// `per`, `%` reads `pct`).
pub fn csv_header(label: &str) -> String {
    let mut out = String::new();
    for c in label.chars() {
        match c {
            'a'..='z' | 'A'..='Z' | '0'..='9' => out.push(c.to_ascii_lowercase()),
            '/' | '%' => {
                let word = if c == '/' { "per" } else { "pct" };
                out.truncate(out.trim_end_matches('_').len());
                if !out.is_empty() {
                    out.push('_');
                }
                out.push_str(word);
                out.push('_');
            }
            _ => {
                if !out.ends_with('_') && !out.is_empty() {
                    out.push('_');
                }
            }
        }
    }
    out.trim_end_matches('_').to_string()
}

fn csv_field(text: &str) -> String {
    if text.contains([',', '"', '\n']) {
        format!("\"{}\"", text.replace('"', "\"\""))
    } else {
        text.to_string()
    }
}

/// Draw into a temporary `.png` next to `path`, then move it into place.
fn write_png_with(
    path: &Path,
    overwrite: Overwrite,
    size: (u32, u32),
    draw: impl FnOnce(&DrawingArea<BitMapBackend<'_>, Shift>) -> std::result::Result<(), String>,
) -> Result<()> {
    // The PNG encoder writes by file name (and picks the format by its extension).
    write_atomically_to_path(path, overwrite, ".png", |temp| {
        let root = BitMapBackend::new(temp, size).into_drawing_area();
        draw(&root).map_err(|e| plot_error(path, e))?;
        root.present().map_err(|e| plot_error(path, e))
    })
}

/// A perceptually ordered colour ramp (viridis at five stops), t in [0, 1].
fn ramp(t: f64) -> RGBColor {
    const STOPS: [(f64, f64, f64); 5] = [
        (68.0, 1.0, 84.0),
        (59.0, 82.0, 139.0),
        (33.0, 145.0, 140.0),
        (94.0, 201.0, 98.0),
        (253.0, 231.0, 37.0),
    ];
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    } * (STOPS.len() - 1) as f64;
    let k = (t.floor() as usize).min(STOPS.len() - 2);
    let f = t - k as f64;
    let (a, b) = (STOPS[k], STOPS[k + 1]);
    let mix = |u: f64, v: f64| (u + f * (v - u)).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// Value range of maps, widened to a non-empty interval.
fn value_range<'a>(values: impl Iterator<Item = &'a f64>) -> (f64, f64) {
    let (low, high) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
        (lo.min(v), hi.max(v))
    });
    (low, high.max(low + f64::EPSILON))
}

/// Draw one map's cells on `area`, coloured over `[low, high]`, with axes in mm.
fn draw_map_cells<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    map: &MapFigure,
    (low, high): (f64, f64),
    caption_px: u32,
) -> std::result::Result<(), String> {
    let (rows, cols, values) = map.reduced();
    let level = |v: f64| (v - low) / (high - low);
    let length_x = map.cols as f64 * map.spacing_mm;
    let length_y = map.rows as f64 * map.spacing_mm;
    let mut chart = ChartBuilder::on(area)
        .caption(&map.title, ("sans-serif", caption_px))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(65)
        .build_cartesian_2d(0.0..length_x, length_y..0.0)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("x (mm)")
        .y_desc("y (mm)")
        .x_label_formatter(&|v| crate::scenario::registry::format_number(*v))
        .y_label_formatter(&|v| crate::scenario::registry::format_number(*v))
        .label_style(("sans-serif", 16))
        .draw()
        .map_err(|e| e.to_string())?;
    let (cell_x, cell_y) = (length_x / cols as f64, length_y / rows as f64);
    chart
        .draw_series((0..rows * cols).map(|k| {
            let (i, j) = ((k / cols) as f64, (k % cols) as f64);
            Rectangle::new(
                [
                    (j * cell_x, i * cell_y),
                    ((j + 1.0) * cell_x, (i + 1.0) * cell_y),
                ],
                ramp(level(values[k])).filled(),
            )
        }))
        .map_err(|e| e.to_string())?;
    Ok(())
}

/// Draw a vertical colour bar for `[low, high]` on `area`.
fn draw_colour_bar<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    label: &str,
    (low, high): (f64, f64),
    (top, bottom): (u32, u32),
) -> std::result::Result<(), String> {
    let mut bar = ChartBuilder::on(area)
        .margin_top(top)
        .margin_bottom(bottom)
        .margin_right(15)
        .y_label_area_size(75)
        .build_cartesian_2d(0.0..1.0, low..high)
        .map_err(|e| e.to_string())?;
    bar.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_desc(label)
        .label_style(("sans-serif", 15))
        .draw()
        .map_err(|e| e.to_string())?;
    let steps = 100;
    let span = high - low;
    bar.draw_series((0..steps).map(|k| {
        let a = low + span * k as f64 / steps as f64;
        let b = low + span * (k + 1) as f64 / steps as f64;
        Rectangle::new(
            [(0.0, a), (1.0, b)],
            ramp(k as f64 / (steps - 1) as f64).filled(),
        )
    }))
    .map_err(|e| e.to_string())?;
    Ok(())
}

/// Width in pixels of the colour bar's column.
const BAR_WIDTH: u32 = 160;

impl MapFigure {
    fn validate(&self, path: &Path) -> Result<()> {
        if self.rows == 0 || self.cols == 0 || self.values.len() != self.rows * self.cols {
            return Err(Error::file(path, "the map has no data to draw"));
        }
        if let Some(v) = self.values.iter().find(|v| !v.is_finite()) {
            return Err(Error::file(
                path,
                format!("the map holds an unplottable value {v}"),
            ));
        }
        Ok(())
    }

    /// Block-average to at most `MAP_MAX_PIXELS` cells on the longer side.
    fn reduced(&self) -> (usize, usize, Vec<f64>) {
        let factor = self.rows.max(self.cols).div_ceil(MAP_MAX_PIXELS).max(1);
        let (rows, cols) = (self.rows.div_ceil(factor), self.cols.div_ceil(factor));
        let mut out = vec![0.0; rows * cols];
        let mut counts = vec![0usize; rows * cols];
        for i in 0..self.rows {
            for j in 0..self.cols {
                let k = (i / factor) * cols + j / factor;
                out[k] += self.values[i * self.cols + j];
                counts[k] += 1;
            }
        }
        out.iter_mut()
            .zip(counts)
            .for_each(|(v, n)| *v /= n.max(1) as f64);
        (rows, cols, out)
    }

    /// Pixel size of the map (plot `plot_w` wide) plus its axes, caption and bar column.
    fn size_for(&self, plot_w: f64) -> (u32, u32) {
        let aspect = self.cols as f64 / self.rows as f64;
        let plot_h = (plot_w / aspect).clamp(150.0, 900.0);
        (plot_w as u32 + 60 + BAR_WIDTH, plot_h as u32 + 140)
    }

    fn size(&self) -> (u32, u32) {
        self.size_for(900.0)
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> std::result::Result<(), String> {
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let (_, _, values) = self.reduced();
        let range = value_range(values.iter());
        let (width, _) = root.dim_in_pixel();
        let (map_area, bar_area) = root.split_horizontally(width.saturating_sub(BAR_WIDTH));
        draw_map_cells(&map_area, self, range, 24)?;
        draw_colour_bar(&bar_area, &self.value_label, range, (55, 60))
    }

    /// Write the map as PNG.
    pub fn write_png(&self, path: &Path, overwrite: Overwrite) -> Result<()> {
        self.validate(path)?;
        ensure_font();
        write_png_with(path, overwrite, self.size(), |root| self.draw(root))
    }

    /// Write the map as SVG.
    pub fn write_svg(&self, path: &Path, overwrite: Overwrite) -> Result<()> {
        self.validate(path)?;
        ensure_font();
        write_svg_with(path, overwrite, self.size(), |root| self.draw(root))
    }

    /// Write the grid as CSV: `x_mm,y_mm,<value label>` at every cell centre.
    pub fn write_csv(&self, path: &Path, overwrite: Overwrite) -> Result<()> {
        self.validate(path)?;
        write_atomically(path, overwrite, |w: &mut dyn Write| {
            writeln!(w, "x_mm,y_mm,{}", csv_header(&self.value_label))?;
            self.write_rows(w, "")
        })
    }

    /// One CSV row per cell centre, each starting with `prefix`.
    fn write_rows(&self, w: &mut dyn Write, prefix: &str) -> std::io::Result<()> {
        for (k, v) in self.values.iter().enumerate() {
            let (i, j) = (k / self.cols, k % self.cols);
            writeln!(
                w,
                "{prefix}{:e},{:e},{v:e}",
                (j as f64 + 0.5) * self.spacing_mm,
                (i as f64 + 0.5) * self.spacing_mm
            )?;
        }
        Ok(())
    }

    /// Write `<stem>.png`, `<stem>.svg` and `<stem>.csv` into `dir`.
    pub fn write_all(&self, dir: &Path, stem: &str, overwrite: Overwrite) -> Result<()> {
        self.write_png(&dir.join(format!("{stem}.png")), overwrite)?;
        self.write_svg(&dir.join(format!("{stem}.svg")), overwrite)?;
        self.write_csv(&dir.join(format!("{stem}.csv")), overwrite)
    }
}

/// Several maps of one quantity stacked top to bottom on one colour scale (Fig. 3); each
/// map's title is its panel caption, and the first map's value label labels the colour bar.
#[derive(Debug, Clone, PartialEq)]
pub struct MapStack {
    /// Title above all panels.
    pub title: String,
    /// The panels, top first.
    pub maps: Vec<MapFigure>,
}

/// Width of each panel's plot in a [`MapStack`].
const STACK_PLOT_WIDTH: f64 = 760.0;
/// Height of a [`MapStack`]'s title band.
const STACK_TITLE_HEIGHT: u32 = 50;

impl MapStack {
    fn validate(&self, path: &Path) -> Result<()> {
        if self.maps.is_empty() {
            return Err(Error::file(path, "the map stack has no maps to draw"));
        }
        self.maps.iter().try_for_each(|m| m.validate(path))
    }

    /// The colour scale: the range of every map as drawn.
    fn value_range(&self) -> (f64, f64) {
        let reduced: Vec<Vec<f64>> = self.maps.iter().map(|m| m.reduced().2).collect();
        value_range(reduced.iter().flatten())
    }

    fn value_label(&self) -> &str {
        self.maps.first().map_or("", |m| m.value_label.as_str())
    }

    fn size(&self) -> (u32, u32) {
        let panel = |m: &MapFigure| m.size_for(STACK_PLOT_WIDTH);
        let width = self.maps.iter().map(|m| panel(m).0).max().unwrap_or(0);
        let height: u32 = self.maps.iter().map(|m| panel(m).1 - 40).sum();
        (width, height + STACK_TITLE_HEIGHT)
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> std::result::Result<(), String> {
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let range = self.value_range();
        let (title_area, body) = root.split_vertically(STACK_TITLE_HEIGHT);
        title_area
            .margin(12, 0, 0, 0)
            .titled(&self.title, ("sans-serif", 26))
            .map_err(|e| e.to_string())?;
        let (width, height) = body.dim_in_pixel();
        let (maps_area, bar_area) = body.split_horizontally(width.saturating_sub(BAR_WIDTH));
        let heights: Vec<u32> = self
            .maps
            .iter()
            .map(|m| m.size_for(STACK_PLOT_WIDTH).1 - 40)
            .collect();
        let total: u32 = heights.iter().sum::<u32>().max(1);
        let mut breaks = Vec::new();
        let mut at = 0;
        for h in &heights[..heights.len() - 1] {
            at += h * height / total;
            breaks.push(at);
        }
        for (map, area) in self
            .maps
            .iter()
            .zip(maps_area.split_by_breakpoints::<u32, u32, _, _>(Vec::<u32>::new(), breaks))
        {
            draw_map_cells(&area, map, range, 20)?;
        }
        draw_colour_bar(&bar_area, self.value_label(), range, (40, 60))
    }

    /// Write the stack as PNG.
    pub fn write_png(&self, path: &Path, overwrite: Overwrite) -> Result<()> {
        self.validate(path)?;
        ensure_font();
        write_png_with(path, overwrite, self.size(), |root| self.draw(root))
    }

    /// Write the stack as SVG.
    pub fn write_svg(&self, path: &Path, overwrite: Overwrite) -> Result<()> {
        self.validate(path)?;
        ensure_font();
        write_svg_with(path, overwrite, self.size(), |root| self.draw(root))
    }

    /// Write every map as CSV: `map,x_mm,y_mm,<value label>`, the map named by its title.
    pub fn write_csv(&self, path: &Path, overwrite: Overwrite) -> Result<()> {
        self.validate(path)?;
        write_atomically(path, overwrite, |w: &mut dyn Write| {
            writeln!(w, "map,x_mm,y_mm,{}", csv_header(self.value_label()))?;
            for map in &self.maps {
                map.write_rows(w, &format!("{},", csv_field(&map.title)))?;
            }
            Ok(())
        })
    }

    /// Write `<stem>.png`, `<stem>.svg` and `<stem>.csv` into `dir`.
    pub fn write_all(&self, dir: &Path, stem: &str, overwrite: Overwrite) -> Result<()> {
        self.write_png(&dir.join(format!("{stem}.png")), overwrite)?;
        self.write_svg(&dir.join(format!("{stem}.svg")), overwrite)?;
        self.write_csv(&dir.join(format!("{stem}.csv")), overwrite)
    }
}

/// Draw into an SVG string of `size`, then write it atomically to `path`.
fn write_svg_with(
    path: &Path,
    overwrite: Overwrite,
    size: (u32, u32),
    draw: impl FnOnce(&DrawingArea<SVGBackend<'_>, Shift>) -> std::result::Result<(), String>,
) -> Result<()> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        draw(&root).map_err(|e| plot_error(path, e))?;
        root.present().map_err(|e| plot_error(path, e))?;
    }
    write_atomically(path, overwrite, |w| w.write_all(svg.as_bytes()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn figure() -> Figure {
        Figure {
            title: "test".into(),
            x_label: "frequency (Hz)".into(),
            y_label: "|H| (m/N)".into(),
            log_y: true,
            series: vec![
                FigureSeries::line("10 %", vec![(8.0, 1e-9), (50.0, 3e-8), (80.0, 2e-9)], 0),
                FigureSeries::points("resonance", vec![(50.0, 3e-8)], 1)
                    .with_emphasis(Emphasis::Highlight),
            ],
        }
    }

    #[test]
    fn writes_png_svg_and_csv() {
        let dir = tempfile::tempdir().unwrap();
        figure()
            .write_all(dir.path(), "fig", Overwrite::Refuse)
            .unwrap();
        let png = std::fs::read(dir.path().join("fig.png")).unwrap();
        assert_eq!(&png[1..4], b"PNG");
        let svg = std::fs::read_to_string(dir.path().join("fig.svg")).unwrap();
        assert!(svg.contains("<svg") && svg.contains("resonance"));
        let csv = std::fs::read_to_string(dir.path().join("fig.csv")).unwrap();
        assert!(
            csv.starts_with("series,frequency_hz,h_m_per_n\n10 %,8e0,1e-9\n"),
            "{csv}"
        );
        assert!(
            figure()
                .write_png(&dir.path().join("fig.png"), Overwrite::Refuse)
                .is_err()
        );
        // Only the three files: no temporary files are left behind.
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 3);
    }

    #[test]
    fn refuses_non_finite_and_empty_data() {
        let dir = tempfile::tempdir().unwrap();
        let mut bad = figure();
        bad.series[0].points.push((f64::NAN, 1.0));
        let e = bad
            .write_csv(&dir.path().join("bad.csv"), Overwrite::Refuse)
            .unwrap_err();
        assert!(e.to_string().contains("unplottable"), "{e}");
        let mut empty = figure();
        empty.series.clear();
        assert!(
            empty
                .write_png(&dir.path().join("e.png"), Overwrite::Refuse)
                .is_err()
        );
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    }

    #[test]
    fn maps_are_written() {
        let dir = tempfile::tempdir().unwrap();
        let map = MapFigure {
            title: "heights".into(),
            value_label: "height (mm)".into(),
            rows: 20,
            cols: 36,
            spacing_mm: 50.0,
            values: (0..720).map(|k| (k % 36) as f64 * 0.01).collect(),
        };
        map.write_all(dir.path(), "map", Overwrite::Refuse).unwrap();
        let csv = std::fs::read_to_string(dir.path().join("map.csv")).unwrap();
        assert!(
            csv.starts_with("x_mm,y_mm,height_mm\n2.5e1,2.5e1,0e0\n"),
            "{csv}"
        );
    }

    #[test]
    fn log_log_charts_refuse_non_positive_x_and_draw_decades() {
        let dir = tempfile::tempdir().unwrap();
        let log_log = Layout {
            log_x: true,
            legend: LegendPosition::Auto,
        };
        let mut chart = figure();
        chart
            .write_all_with(dir.path(), "ok", Overwrite::Refuse, &log_log)
            .unwrap();
        let svg = std::fs::read_to_string(dir.path().join("ok.svg")).unwrap();
        for label in ["\n1\n", "\n10\n", "\n100\n", "\n1e-9\n", "\n1e-7\n"] {
            assert!(svg.contains(label), "tick label {label:?}");
        }
        chart.series[0].points.push((0.0, 1e-9));
        let e = chart
            .write_all_with(dir.path(), "bad", Overwrite::Refuse, &log_log)
            .unwrap_err();
        assert!(e.to_string().contains("unplottable point (0, "), "{e}");
        chart
            .write_all(dir.path(), "linear", Overwrite::Refuse)
            .unwrap();
    }

    #[test]
    fn one_decade_log_axes_are_labelled_at_both_ends() {
        let ((_, _), (y0, y1)) = figure().ranges(&Layout::default());
        assert!(y0 < 1e-9 && y0 > 0.999e-9 && y1 > 1e-7 && y1 < 1.001e-7);
        assert_eq!(log_tick_label(2e-9), "2e-9");
        assert_eq!(log_tick_label(0.01), "0.01");
        assert_eq!(log_tick_label(100.0), "100");
    }

    #[test]
    fn the_automatic_legend_takes_an_empty_corner_or_makes_room() {
        let rising = Figure {
            series: vec![FigureSeries::line(
                "rising",
                (0..50).map(|k| (k as f64, k as f64)).collect(),
                0,
            )],
            log_y: false,
            ..figure()
        };
        let auto = Layout {
            log_x: false,
            legend: LegendPosition::Auto,
        };
        let ranges = rising.ranges(&auto);
        let (corner, crowded) = rising.legend_position(&auto, ranges);
        assert!(!crowded);
        assert!(
            matches!(corner, SeriesLabelPosition::UpperLeft),
            "{corner:?}"
        );
        assert!(matches!(
            rising.legend_position(&Layout::default(), ranges).0,
            SeriesLabelPosition::MiddleRight
        ));
        let everywhere = Figure {
            series: vec![FigureSeries::line(
                "sine",
                (0..400)
                    .map(|k| (k as f64, (k as f64 * 0.3).sin()))
                    .collect(),
                0,
            )],
            log_y: false,
            ..figure()
        };
        let ranges = everywhere.ranges(&auto);
        assert!(
            everywhere.legend_position(&auto, ranges).1,
            "no free corner"
        );
        let (y0, y1) = everywhere.with_legend_headroom(ranges.1);
        assert_eq!(y0, ranges.1.0);
        assert!(y1 > ranges.1.1 + 0.1 * (ranges.1.1 - ranges.1.0));
    }

    #[test]
    fn sequences_run_from_dark_to_light_and_series_take_explicit_colours() {
        let [r0, g0, _] = sequence_rgb(0.0);
        let [r1, g1, _] = sequence_rgb(1.0);
        assert!(u16::from(r1) + u16::from(g1) > u16::from(r0) + u16::from(g0) + 200);
        let s = FigureSeries::line("x", vec![(0.0, 1.0)], 3).with_rgb([1, 2, 3]);
        assert_eq!((s.colour, s.rgb), (3, Some([1, 2, 3])));
    }

    #[test]
    fn map_stacks_share_one_scale_and_write_every_map() {
        let dir = tempfile::tempdir().unwrap();
        let map = |title: &str, offset: f64| MapFigure {
            title: title.into(),
            value_label: "height (mm)".into(),
            rows: 2,
            cols: 3,
            spacing_mm: 10.0,
            values: (0..6).map(|k| offset + k as f64).collect(),
        };
        let stack = MapStack {
            title: "two".into(),
            maps: vec![map("a", 0.0), map("b, shifted", 10.0)],
        };
        stack
            .write_all(dir.path(), "stack", Overwrite::Refuse)
            .unwrap();
        let csv = std::fs::read_to_string(dir.path().join("stack.csv")).unwrap();
        assert!(
            csv.starts_with("map,x_mm,y_mm,height_mm\na,5e0,5e0,0e0\n"),
            "{csv}"
        );
        assert!(
            csv.contains("\n\"b, shifted\",2.5e1,1.5e1,1.5e1\n"),
            "{csv}"
        );
        assert_eq!(csv.lines().count(), 13);
        let svg = std::fs::read_to_string(dir.path().join("stack.svg")).unwrap();
        assert!(svg.contains("\nb, shifted\n") && svg.contains("\na\n"));
        assert_eq!(stack.value_range(), (0.0, 15.0), "one scale for both maps");
        let png = std::fs::read(dir.path().join("stack.png")).unwrap();
        assert_eq!(&png[1..4], b"PNG");
        let empty = MapStack {
            title: "none".into(),
            maps: vec![],
        };
        assert!(
            empty
                .write_png(&dir.path().join("e.png"), Overwrite::Refuse)
                .is_err()
        );
    }

    #[test]
    fn headers_from_labels() {
        assert_eq!(csv_header("displacement (mm)"), "displacement_mm");
        assert_eq!(csv_header("|H| (m/N)"), "h_m_per_n");
        assert_eq!(csv_header("a/L (m/s2)"), "a_per_l_m_per_s2");
        assert_eq!(
            csv_header("acceleration / drive level (m/s2)"),
            "acceleration_per_drive_level_m_per_s2"
        );
        assert_eq!(csv_header("drive level (%)"), "drive_level_pct");
    }
}
