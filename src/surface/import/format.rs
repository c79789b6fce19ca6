//! The surface file formats, the grid a height map is read into, and the options of the
//! preparation (docs/model.md#measured-surfaces).

use std::path::Path;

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
