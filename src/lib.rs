//! vibrocontact: how the contact between a seismic vibrator's base plate and rough soil shapes
//! the vibrator's dynamics (after Noorlandt & Drijkoningen, Geophysics 81(3), 2016).
//!
//! The pipeline: scenario → [`surface`] → quasistatic [`contact`] curve → dynamic model →
//! spectra. This library holds all the physics; the terminal explorer and the command line in
//! the `vibrocontact` binary are thin layers over it.

pub mod atomic_file;
pub mod contact;
pub mod csv_cells;
pub mod dynamics;
pub mod error;
pub mod figures;
pub mod interp;
pub mod material;
pub mod monitor;
pub mod pipeline;
pub mod presets;
pub mod records;
pub mod resources;
pub mod scan;
pub mod scenario;
pub mod signature;
mod simd;
pub mod spectra;
pub mod surface;

pub use error::{Error, Result};
