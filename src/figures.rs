//! Publication figures (PNG and SVG, drawn with plotters) and the CSV each is drawn from.
//!
//! A [`Figure`] is a chart of named series with axes in display units, optionally with a log
//! y axis; a [`MapFigure`] is a height or pressure map with a colour bar. Every file is written
//! atomically and never overwrites an existing one unless allowed.

use std::io::Write;
use std::path::Path;
use std::sync::Once;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::atomic_file::{Overwrite, write_atomically};
use crate::error::{Error, Result};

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
    /// Legend name (also the `series` column of the CSV).
    pub name: String,
    /// (x, y) in the axes' display units.
    pub points: Vec<(f64, f64)>,
    /// Line or points.
    pub kind: SeriesKind,
    /// Weight.
    pub emphasis: Emphasis,
    /// Index into the palette.
    pub colour: usize,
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

impl Figure {
    /// Check that every point is finite (and positive on a log axis) and something is drawn.
    fn validate(&self, path: &Path) -> Result<()> {
        let mut any = false;
        for s in &self.series {
            for &(x, y) in &s.points {
                if !x.is_finite() || !y.is_finite() || (self.log_y && y <= 0.0) {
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

    fn ranges(&self) -> ((f64, f64), (f64, f64)) {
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
        let pad = |a: f64, b: f64| {
            if b > a {
                (a, b)
            } else {
                (a - 0.5 * a.abs().max(1.0), b + 0.5 * b.abs().max(1.0))
            }
        };
        let (x0, x1) = pad(x0, x1);
        let (y0, y1) = if self.log_y {
            let (a, b) = (
                y0.log10().floor(),
                y1.log10().ceil().max(y0.log10().floor() + 1.0),
            );
            (10f64.powf(a), 10f64.powf(b))
        } else {
            let (a, b) = pad(y0, y1);
            let margin = 0.05 * (b - a);
            (
                if a >= 0.0 {
                    (a - margin).max(0.0)
                } else {
                    a - margin
                },
                b + margin,
            )
        };
        ((x0, x1), (y0, y1))
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> std::result::Result<(), String> {
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let ((x0, x1), (y0, y1)) = self.ranges();
        let mut builder = ChartBuilder::on(root);
        builder
            .caption(&self.title, ("sans-serif", 26))
            .margin(18)
            .x_label_area_size(55)
            .y_label_area_size(85);
        if self.log_y {
            let mut chart = builder
                .build_cartesian_2d(x0..x1, (y0..y1).log_scale())
                .map_err(|e| e.to_string())?;
            chart
                .configure_mesh()
                .x_desc(&self.x_label)
                .y_desc(&self.y_label)
                .y_label_formatter(&|v| format!("{v:.0e}"))
                .label_style(("sans-serif", 18))
                .draw()
                .map_err(|e| e.to_string())?;
            self.draw_series(&mut chart)
        } else {
            let mut chart = builder
                .build_cartesian_2d(x0..x1, y0..y1)
                .map_err(|e| e.to_string())?;
            chart
                .configure_mesh()
                .x_desc(&self.x_label)
                .y_desc(&self.y_label)
                .label_style(("sans-serif", 18))
                .draw()
                .map_err(|e| e.to_string())?;
            self.draw_series(&mut chart)
        }
    }

    fn draw_series<'a, DB, X, Y>(
        &self,
        chart: &mut ChartContext<'a, DB, Cartesian2d<X, Y>>,
    ) -> std::result::Result<(), String>
    where
        DB: DrawingBackend + 'a,
        X: Ranged<ValueType = f64>,
        Y: Ranged<ValueType = f64>,
    {
        let mut any_legend = false;
        for s in &self.series {
            let colour = match s.emphasis {
                Emphasis::Faded => FADED,
                _ => PALETTE[s.colour % PALETTE.len()],
            };
            let width = match s.emphasis {
                Emphasis::Highlight => 4,
                Emphasis::Faded => 1,
                Emphasis::Normal => 2,
            };
            let style = ShapeStyle::from(&colour).stroke_width(width);
            let drawn = match s.kind {
                SeriesKind::Line => chart
                    .draw_series(LineSeries::new(s.points.iter().copied(), style))
                    .map_err(|e| e.to_string())?,
                SeriesKind::Points => chart
                    .draw_series(s.points.iter().map(|&p| Circle::new(p, 5, style.filled())))
                    .map_err(|e| e.to_string())?,
            };
            if !s.name.is_empty() && s.emphasis != Emphasis::Faded {
                any_legend = true;
                drawn
                    .label(s.name.clone())
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], style));
            }
        }
        if any_legend {
            chart
                .configure_series_labels()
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
        self.validate(path)?;
        ensure_font();
        write_png_with(path, overwrite, CHART_SIZE, |root| self.draw(root))
    }

    /// Write the figure as SVG.
    pub fn write_svg(&self, path: &Path, overwrite: Overwrite) -> Result<()> {
        self.validate(path)?;
        ensure_font();
        let mut svg = String::new();
        {
            let root = SVGBackend::with_string(&mut svg, CHART_SIZE).into_drawing_area();
            self.draw(&root).map_err(|e| plot_error(path, e))?;
            root.present().map_err(|e| plot_error(path, e))?;
        }
        write_atomically(path, overwrite, |w| w.write_all(svg.as_bytes()))
    }

    /// Write the data as CSV: `series,<x label>,<y label>` with one row per point.
    pub fn write_csv(&self, path: &Path, overwrite: Overwrite) -> Result<()> {
        self.validate(path)?;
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
        self.write_png(&dir.join(format!("{stem}.png")), overwrite)?;
        self.write_svg(&dir.join(format!("{stem}.svg")), overwrite)?;
        self.write_csv(&dir.join(format!("{stem}.csv")), overwrite)
    }
}

/// `displacement (mm)` → `displacement_mm`: a CSV header from an axis label.
pub fn csv_header(label: &str) -> String {
    let mut out = String::new();
    for c in label.chars() {
        match c {
            'a'..='z' | 'A'..='Z' | '0'..='9' => out.push(c.to_ascii_lowercase()),
            '/' => out.push_str("_per_"),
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
    if overwrite == Overwrite::Refuse && path.exists() {
        return Err(Error::file(
            path,
            "already exists; refusing to overwrite it (use --force to replace it)",
        ));
    }
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let temp = tempfile::Builder::new()
        .prefix(".vibrocontact-")
        .suffix(".png")
        .tempfile_in(dir)
        .map_err(|e| Error::io(path, e))?;
    {
        let root = BitMapBackend::new(temp.path(), size).into_drawing_area();
        draw(&root).map_err(|e| plot_error(path, e))?;
        root.present().map_err(|e| plot_error(path, e))?;
    }
    temp.as_file().sync_all().map_err(|e| Error::io(path, e))?;
    temp.persist(path).map_err(|e| Error::io(path, e.error))?;
    Ok(())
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

    fn size(&self) -> (u32, u32) {
        let aspect = self.cols as f64 / self.rows as f64;
        let plot_w = 900.0f64;
        let plot_h = (plot_w / aspect).clamp(150.0, 900.0);
        (plot_w as u32 + 220, plot_h as u32 + 140)
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> std::result::Result<(), String> {
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let (rows, cols, values) = self.reduced();
        let low = values.iter().copied().fold(f64::INFINITY, f64::min);
        let high = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let level = |v: f64| {
            if high > low {
                (v - low) / (high - low)
            } else {
                0.0
            }
        };
        let (width, _) = root.dim_in_pixel();
        let (map_area, bar_area) = root.split_horizontally(width.saturating_sub(160));
        let length_x = self.cols as f64 * self.spacing_mm;
        let length_y = self.rows as f64 * self.spacing_mm;
        let mut chart = ChartBuilder::on(&map_area)
            .caption(&self.title, ("sans-serif", 24))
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
        let mut bar = ChartBuilder::on(&bar_area)
            .margin_top(55)
            .margin_bottom(60)
            .margin_right(15)
            .y_label_area_size(75)
            .build_cartesian_2d(0.0..1.0, low..high.max(low + f64::EPSILON))
            .map_err(|e| e.to_string())?;
        bar.configure_mesh()
            .disable_mesh()
            .disable_x_axis()
            .y_desc(&self.value_label)
            .label_style(("sans-serif", 15))
            .draw()
            .map_err(|e| e.to_string())?;
        let steps = 100;
        let span = (high - low).max(f64::EPSILON);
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
        let mut svg = String::new();
        {
            let root = SVGBackend::with_string(&mut svg, self.size()).into_drawing_area();
            self.draw(&root).map_err(|e| plot_error(path, e))?;
            root.present().map_err(|e| plot_error(path, e))?;
        }
        write_atomically(path, overwrite, |w| w.write_all(svg.as_bytes()))
    }

    /// Write the grid as CSV: `x_mm,y_mm,<value label>` at every cell centre.
    pub fn write_csv(&self, path: &Path, overwrite: Overwrite) -> Result<()> {
        self.validate(path)?;
        write_atomically(path, overwrite, |w: &mut dyn Write| {
            writeln!(w, "x_mm,y_mm,{}", csv_header(&self.value_label))?;
            for (k, v) in self.values.iter().enumerate() {
                let (i, j) = (k / self.cols, k % self.cols);
                writeln!(
                    w,
                    "{:e},{:e},{v:e}",
                    (j as f64 + 0.5) * self.spacing_mm,
                    (i as f64 + 0.5) * self.spacing_mm
                )?;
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
    fn headers_from_labels() {
        assert_eq!(csv_header("displacement (mm)"), "displacement_mm");
        assert_eq!(csv_header("|H| (m/N)"), "h_m_per_n");
        assert_eq!(csv_header("a/L (m/s2)"), "a_per_l_m_per_s2");
    }
}
