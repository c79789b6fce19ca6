//! Measured surfaces (docs/model.md#measured-surfaces): height maps and point clouds as they
//! come from a laser profiler or photogrammetry, read and prepared for the contact grid.
//!
//! Formats, by extension: `.npy` and `.csv` grids (the formats vibrocontact writes, used whole
//! and as they are unless asked otherwise), GeoTIFF height maps (`.tif`, `.tiff`; `geotiff.rs`)
//! and scattered XYZ points (`.xyz`, `.pts`; `xyz.rs`). `prepare.rs` places the plate's
//! footprint on them, removes the least-squares plane, grids point clouds by natural-neighbour
//! interpolation, fills small gaps and refuses a footprint the data do not cover.

mod format;
mod geotiff;
mod prepare;
mod read;
mod xyz;

pub use format::{HeightGrid, ImportOptions, MeasuredFormat};
pub use geotiff::parse_geotiff;
pub use prepare::{MAX_GAP_WIDTH_M, PreparationReport, PreparedSurface, Tilt};
pub use read::{import_surface, prepare_bytes};
pub use xyz::{MIN_POINTS, Point, parse_xyz};
