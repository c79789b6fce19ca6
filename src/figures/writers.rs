//! The figure writers, once for everything drawn: PNG and SVG through plotters and the CSV a
//! drawing is made from, each written atomically (never over an existing file unless allowed).

use std::io::Write;
use std::path::Path;
use std::sync::Once;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::atomic_file::{Overwrite, write_atomically, write_atomically_to_path};
use crate::error::{Error, Result};

/// Something drawn as a figure: a chart, a map, a stack of maps. Each is written by the same
/// three writers (PNG, SVG, CSV).
pub trait Drawable {
    /// Check that there is something plottable (before any file is written).
    fn validate(&self, path: &Path) -> Result<()>;
    /// Image size in pixels.
    fn size(&self) -> (u32, u32);
    /// Draw onto `root`.
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> std::result::Result<(), String>;
    /// The data as CSV: a header line, then one row per point.
    fn write_csv_rows(&self, w: &mut dyn Write) -> std::io::Result<()>;

    /// Write as PNG: drawn into a temporary `.png` next to `path`, then moved into place.
    fn write_png(&self, path: &Path, overwrite: Overwrite) -> Result<()> {
        self.validate(path)?;
        ensure_font();
        // The PNG encoder writes by file name (and picks the format by its extension).
        write_atomically_to_path(path, overwrite, ".png", |temp| {
            let root = BitMapBackend::new(temp, self.size()).into_drawing_area();
            self.draw(&root).map_err(|e| plot_error(path, e))?;
            root.present().map_err(|e| plot_error(path, e))
        })
    }

    /// Write as SVG: drawn into a string, then written atomically.
    fn write_svg(&self, path: &Path, overwrite: Overwrite) -> Result<()> {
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

    /// Write the data the drawing is made from as CSV.
    fn write_csv(&self, path: &Path, overwrite: Overwrite) -> Result<()> {
        self.validate(path)?;
        write_atomically(path, overwrite, |w: &mut dyn Write| self.write_csv_rows(w))
    }

    /// Write `<stem>.png`, `<stem>.svg` and `<stem>.csv` into `dir`.
    fn write_all(&self, dir: &Path, stem: &str, overwrite: Overwrite) -> Result<()> {
        self.write_png(&dir.join(format!("{stem}.png")), overwrite)?;
        self.write_svg(&dir.join(format!("{stem}.svg")), overwrite)?;
        self.write_csv(&dir.join(format!("{stem}.csv")), overwrite)
    }
}

static FONT: Once = Once::new();

/// Register the bundled DejaVu Sans as plotters' "sans-serif" (no system fonts needed).
fn ensure_font() {
    FONT.call_once(|| {
        let bytes: &'static [u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");
        // The bundled font is a valid TrueType file; if registration failed, text would be
        // missing from PNGs but the figures would still be written.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, bytes);
    });
}

fn plot_error(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::file(path, format!("could not draw the figure: {e}"))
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

/// A CSV field, quoted when it holds a comma, a quote or a line break.
pub(super) fn csv_field(text: &str) -> String {
    if text.contains([',', '"', '\n']) {
        format!("\"{}\"", text.replace('"', "\"\""))
    } else {
        text.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
