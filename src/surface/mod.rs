//! Surfaces on a regular square grid (docs/model.md#surfaces): flat, axisymmetric power law,
//! the paper's rough profiles, and imported height maps and point clouds (`import/`: GeoTIFF,
//! XYZ, and their preparation for the contact grid, docs/model.md#measured-surfaces).
//!
//! Heights `h` are measured upward in metres, stored row-major: row `i` runs along y, column
//! `j` along x, and cell `(i, j)` has its centre at `((j + ½) Δ, (i + ½) Δ)`.

mod generator;
mod grid;
pub mod import;
pub mod io;
mod lowpass;

pub use generator::{PaperProfile, lattice_values, paper_profile};
pub use grid::{Surface, SurfaceSummary, normalise_to_range, power_law_coefficient};
pub use lowpass::{lowpass_mirrored, mirrored_spectrum_energy_above};
