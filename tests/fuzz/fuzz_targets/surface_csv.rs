//! Any bytes as a CSV height map: a surface or a clear error, never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;
use vibrocontact::surface::io::{SurfaceFormat, parse_surface};

fuzz_target!(|data: &[u8]| {
    if let Ok(surface) = parse_surface(data, SurfaceFormat::Csv, Path::new("fuzz.csv"), 0.005) {
        assert!(surface.heights_m().iter().all(|h| h.is_finite()));
    }
});
