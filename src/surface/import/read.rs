//! Reading a surface file of any format and preparing it for the contact grid
//! (docs/model.md#measured-surfaces).

use std::path::Path;

use super::format::{HeightGrid, ImportOptions, MeasuredFormat};
use super::geotiff::parse_geotiff;
use super::prepare::{self, PreparedSurface};
use super::xyz::parse_xyz;
use crate::error::{Error, Result};
use crate::resources::ensure_fits;
use crate::surface::io::{SurfaceFormat, parse_surface, surface_file_size};

/// Memory per byte of an XYZ file while it is gridded: a point per 25 or so bytes of text, each
/// held as a point (32 B) and a triangulation vertex with its edges (about 200 B), plus the
/// text itself.
const MEMORY_PER_XYZ_BYTE: u64 = 10;

/// Read a surface file of any format and prepare it (docs/model.md#measured-surfaces). Files
/// larger than [`crate::surface::io::MAX_IMPORT_FILE_BYTES`] are refused before they are read.
pub fn import_surface(path: &Path, options: &ImportOptions) -> Result<PreparedSurface> {
    let format = MeasuredFormat::of(path)?;
    let size = surface_file_size(path)?;
    if format == MeasuredFormat::Xyz {
        ensure_fits(
            || format!("the point cloud {} ({} MiB)", path.display(), size >> 20),
            size.saturating_mul(MEMORY_PER_XYZ_BYTE),
        )?;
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
                    grid,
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
                prepare::from_grid(grid, options.footprint_m, options.crop_m, false),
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
