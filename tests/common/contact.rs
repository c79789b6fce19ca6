//! The contact-curve fixtures shared by the fast-path tests: the paper's plate on a small grid
//! with profiles a, b, c and the flat plate, and all-f64 solves converged far past any curve's
//! criterion.

use vibrocontact::contact::Tolerance;
use vibrocontact::surface::{PaperProfile, Surface, paper_profile};

/// Contact modulus E* of the paper's soil, in Pa.
pub const E_STAR: f64 = 363e6;
/// The paper's 1.0 m × 1.8 m plate on 64 × 115 cells: large enough that the curve is planned
/// on a coarser grid (32 × 58) and solved in parallel chains, small enough for CI.
pub const ROWS: usize = 64;
pub const COLS: usize = 115;
pub const SPACING_M: f64 = 1.0 / 64.0;

/// Profiles a, b, c (seed 1, 10 mm low-pass, 1 mm high) and the flat plate, by name.
pub fn surfaces() -> Vec<(&'static str, Surface)> {
    let rough = |profile| paper_profile(profile, 1, ROWS, COLS, SPACING_M, 0.01, 1e-3).unwrap();
    vec![
        ("a", rough(PaperProfile::A)),
        ("b", rough(PaperProfile::B)),
        ("c", rough(PaperProfile::C)),
        ("flat", Surface::flat(ROWS, COLS, SPACING_M).unwrap()),
    ]
}

/// All-f64 solves converged to `bound` on both criteria.
pub fn tight_double(bound: f64) -> Tolerance {
    Tolerance {
        pressure_change: bound,
        gap: bound,
        single_precision_search: false,
        ..Tolerance::default()
    }
}
