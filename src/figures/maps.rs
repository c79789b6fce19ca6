//! Maps drawn with plotters: a [`MapFigure`] is a height or pressure grid with a colour bar,
//! a [`MapStack`] several of one quantity on one colour scale (Fig. 3).

use std::io::Write;
use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::palette::ramp;
use super::writers::{Drawable, csv_field, csv_header};
use crate::error::{Error, Result};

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

/// Largest map image side (maps are drawn cell by cell after block-averaging to this).
const MAP_MAX_PIXELS: usize = 720;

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
}

impl Drawable for MapFigure {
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

    /// The grid: `x_mm,y_mm,<value label>` at every cell centre.
    fn write_csv_rows(&self, w: &mut dyn Write) -> std::io::Result<()> {
        writeln!(w, "x_mm,y_mm,{}", csv_header(&self.value_label))?;
        self.write_rows(w, "")
    }
}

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
    /// The colour scale: the range of every map as drawn.
    fn value_range(&self) -> (f64, f64) {
        let reduced: Vec<Vec<f64>> = self.maps.iter().map(|m| m.reduced().2).collect();
        value_range(reduced.iter().flatten())
    }

    fn value_label(&self) -> &str {
        self.maps.first().map_or("", |m| m.value_label.as_str())
    }
}

impl Drawable for MapStack {
    fn validate(&self, path: &Path) -> Result<()> {
        if self.maps.is_empty() {
            return Err(Error::file(path, "the map stack has no maps to draw"));
        }
        self.maps.iter().try_for_each(|m| m.validate(path))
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

    /// Every map: `map,x_mm,y_mm,<value label>`, the map named by its title.
    fn write_csv_rows(&self, w: &mut dyn Write) -> std::io::Result<()> {
        writeln!(w, "map,x_mm,y_mm,{}", csv_header(self.value_label()))?;
        for map in &self.maps {
            map.write_rows(w, &format!("{},", csv_field(&map.title)))?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::atomic_file::Overwrite;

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
}
