//! Measured surfaces (docs/model.md#measured-surfaces): height maps and point clouds as they
//! come from a laser profiler or photogrammetry, read and prepared for the contact grid.
//!
//! Formats, by extension: `.npy` and `.csv` grids (the formats vibrocontact writes, used whole
//! and as they are unless asked otherwise), GeoTIFF height maps (`.tif`, `.tiff`; `geotiff.rs`)
//! and scattered XYZ points (`.xyz`, `.pts`; `xyz.rs`). `prepare.rs` places the plate's
//! footprint on them, removes the least-squares plane, grids point clouds by natural-neighbour
//! interpolation, fills small gaps and refuses a footprint the data do not cover.

mod geotiff;
mod prepare;
mod xyz;

use std::path::Path;

pub use geotiff::parse_geotiff;
pub use prepare::{MAX_GAP_WIDTH_M, Tilt};
pub use xyz::{MIN_POINTS, Point, parse_xyz};

use super::Surface;
use super::io::{MAX_IMPORT_FILE_BYTES, SurfaceFormat, parse_surface};
use crate::error::{Error, Result};

/// A grid of heights in m on square pixels, NaN where a pixel holds no data.
#[derive(Debug, Clone, PartialEq)]
pub struct HeightGrid {
    /// Rows (along y).
    pub rows: usize,
    /// Columns (along x).
    pub cols: usize,
    /// Pixel size in m.
    pub spacing_m: f64,
    /// Row-major heights, NaN for missing data.
    pub heights_m: Vec<f64>,
}

/// The surface file formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MeasuredFormat {
    /// A `.npy` grid.
    Npy,
    /// A CSV grid.
    Csv,
    /// A GeoTIFF height map.
    GeoTiff,
    /// An XYZ point cloud.
    Xyz,
}

impl MeasuredFormat {
    /// The format of a file name, by extension.
    pub fn of(path: &Path) -> Result<MeasuredFormat> {
        let extension = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match extension.as_deref() {
            Some("npy") => Ok(MeasuredFormat::Npy),
            Some("csv") | Some("txt") => Ok(MeasuredFormat::Csv),
            Some("tif") | Some("tiff") => Ok(MeasuredFormat::GeoTiff),
            Some("xyz") | Some("pts") => Ok(MeasuredFormat::Xyz),
            _ => Err(Error::file(
                path,
                "unknown surface format: expected a .npy or .csv height map, a GeoTIFF (.tif) or \
                 an XYZ point cloud (.xyz)",
            )),
        }
    }

    /// Name in reports.
    pub fn name(self) -> &'static str {
        match self {
            MeasuredFormat::Npy => ".npy height map",
            MeasuredFormat::Csv => "CSV height map",
            MeasuredFormat::GeoTiff => "GeoTIFF height map",
            MeasuredFormat::Xyz => "XYZ point cloud",
        }
    }

    /// A measurement (GeoTIFF, XYZ) is levelled and cropped to the plate by default; a grid in
    /// vibrocontact's own formats is taken as it is.
    pub fn is_measurement(self) -> bool {
        matches!(self, MeasuredFormat::GeoTiff | MeasuredFormat::Xyz)
    }

    /// Whether the grid spacing must be given (the pixel size of a .npy or CSV grid).
    pub fn needs_spacing(self) -> bool {
        matches!(self, MeasuredFormat::Npy | MeasuredFormat::Csv)
    }
}

/// How a surface file becomes the contact grid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImportOptions {
    /// The contact grid spacing in m: the pixel size of a .npy or CSV grid, the gridding step
    /// of a point cloud (a GeoTIFF keeps its own pixels).
    pub grid_spacing_m: f64,
    /// Pixel size of a GeoTIFF in m, overriding its model-pixel-scale tag.
    pub pixel_m: Option<f64>,
    /// The plate footprint [along x, along y] in m.
    pub footprint_m: [f64; 2],
    /// The footprint's lower corner (x0, y0) in the file's coordinates in m (a grid's from its
    /// first pixel's corner); centred on the data when not given.
    pub crop_m: Option<[f64; 2]>,
    /// Remove the least-squares plane; by default for measurements only.
    pub remove_tilt: Option<bool>,
}

/// What the preparation did.
#[derive(Debug, Clone, PartialEq)]
pub struct PreparationReport {
    /// The file's format.
    pub format: MeasuredFormat,
    /// What the file held, in words ("GeoTIFF height map, 1200 x 800 pixels of 2 mm").
    pub source: String,
    /// The footprint's lower corner in the file's coordinates, in m (a grid's from its corner).
    pub origin_m: [f64; 2],
    /// Whether the footprint is the whole grid (a .npy or CSV map without a crop).
    pub whole_grid: bool,
    /// The least-squares plane of the heights over the footprint.
    pub tilt: Tilt,
    /// Whether that plane was removed.
    pub tilt_removed: bool,
    /// Share of the footprint's cells with data before gaps were filled.
    pub covered_fraction: f64,
    /// Cells filled from their neighbours.
    pub filled_cells: usize,
    /// Gaps (connected sets of missing cells) filled.
    pub filled_gaps: usize,
}

/// A surface ready for the contact solver, and how it was made.
#[derive(Debug, Clone, PartialEq)]
pub struct PreparedSurface {
    /// The heights on the contact grid.
    pub surface: Surface,
    /// What was done to them.
    pub report: PreparationReport,
}

/// Read a surface file of any format and prepare it (docs/model.md#measured-surfaces). Files
/// larger than [`MAX_IMPORT_FILE_BYTES`] are refused before they are read.
pub fn import_surface(path: &Path, options: &ImportOptions) -> Result<PreparedSurface> {
    let format = MeasuredFormat::of(path)?;
    let size = std::fs::metadata(path)
        .map_err(|e| Error::io(path, e))?
        .len();
    if size > MAX_IMPORT_FILE_BYTES {
        return Err(Error::file(
            path,
            format!(
                "the file holds {} MiB, more than the {} MiB a surface file may",
                size >> 20,
                MAX_IMPORT_FILE_BYTES >> 20
            ),
        ));
    }
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    prepare_bytes(&bytes, format, path, options)
}

/// Prepare a surface file held in memory; `origin` names it in errors.
pub fn prepare_bytes(
    bytes: &[u8],
    format: MeasuredFormat,
    origin: &Path,
    options: &ImportOptions,
) -> Result<PreparedSurface> {
    let remove_tilt = options.remove_tilt.unwrap_or(format.is_measurement());
    let in_file = |e: Error| match e {
        Error::File { .. } => e,
        other => Error::file(origin, other.to_string()),
    };
    let (sampled, source) = match format {
        MeasuredFormat::Npy | MeasuredFormat::Csv => {
            let grid_format = if format == MeasuredFormat::Npy {
                SurfaceFormat::Npy
            } else {
                SurfaceFormat::Csv
            };
            let s = parse_surface(bytes, grid_format, origin, options.grid_spacing_m)?;
            let source = grid_source(format, s.rows(), s.cols(), s.spacing_m());
            let grid = HeightGrid {
                rows: s.rows(),
                cols: s.cols(),
                spacing_m: s.spacing_m(),
                heights_m: s.heights_m().to_vec(),
            };
            (
                prepare::from_grid(
                    &grid,
                    options.footprint_m,
                    options.crop_m,
                    options.crop_m.is_none(),
                ),
                source,
            )
        }
        MeasuredFormat::GeoTiff => {
            let grid = parse_geotiff(bytes, origin, options.pixel_m)?;
            let source = grid_source(format, grid.rows, grid.cols, grid.spacing_m);
            (
                prepare::from_grid(&grid, options.footprint_m, options.crop_m, false),
                source,
            )
        }
        MeasuredFormat::Xyz => {
            let points = parse_xyz(bytes, origin)?;
            let source = format!("{}, {} points", format.name(), points.len());
            let sampled = prepare::from_points(
                &points,
                options.footprint_m,
                options.crop_m,
                options.grid_spacing_m,
            )
            .map_err(in_file)?;
            (sampled, source)
        }
    };
    prepare::finish(sampled, origin, format, source, remove_tilt)
}

fn grid_source(format: MeasuredFormat, rows: usize, cols: usize, spacing_m: f64) -> String {
    format!(
        "{}, {rows} x {cols} pixels of {} mm",
        format.name(),
        spacing_m * 1e3
    )
}
