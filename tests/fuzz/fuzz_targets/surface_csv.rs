//! Any bytes as a CSV height map: a surface or a clear error, never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;
use vibrocontact::surface::io::SurfaceFormat;

// Each target uses one of the shared checks.
#[allow(dead_code)]
#[path = "../checks.rs"]
mod checks;

fuzz_target!(|data: &[u8]| checks::surface(data, SurfaceFormat::Csv));
