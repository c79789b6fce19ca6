//! The one pipeline the TUI and the CLI both drive: scenario → surface → quasistatic curve
//! (→ dynamic model → spectra, in the dynamics modules).

use crate::contact::{ContactSolver, CurveOptions, CurveRun, Tolerance, compute_curve};
use crate::error::{Error, Result};
use crate::material::contact_modulus_pa;
use crate::monitor::Monitor;
use crate::resources::ensure_fits;
use crate::scenario::{Scenario, SurfaceKind, SurfaceSpec};
use crate::surface::{Surface, io::read_surface, paper_profile};

/// Refuse a grid whose surface and solver would not fit in memory, before building it.
fn ensure_grid_fits(rows: usize, cols: usize) -> Result<()> {
    let cells = (rows as u64).saturating_mul(cols as u64);
    let needed = cells.saturating_mul(8) + ContactSolver::memory_estimate_bytes(rows, cols);
    ensure_fits(
        || format!("a contact grid of {rows} x {cols} cells"),
        needed,
    )
}

/// Build the surface a scenario describes.
pub fn build_surface(spec: &SurfaceSpec) -> Result<Surface> {
    spec.validate()?;
    match spec.kind {
        SurfaceKind::ProfileA | SurfaceKind::ProfileB | SurfaceKind::ProfileC => {
            let (rows, cols) = spec.grid_shape();
            ensure_grid_fits(rows, cols)?;
            let profile = spec.kind.paper_profile().ok_or_else(|| {
                Error::invalid(
                    "surface.kind",
                    format!("{:?}", spec.kind),
                    "a paper profile",
                )
            })?;
            paper_profile(
                profile,
                spec.seed,
                rows,
                cols,
                spec.grid_spacing_m,
                spec.lowpass_cutoff_m,
                spec.max_height_m,
            )
        }
        SurfaceKind::Flat => {
            let (rows, cols) = spec.grid_shape();
            ensure_grid_fits(rows, cols)?;
            Surface::flat(rows, cols, spec.grid_spacing_m)
        }
        SurfaceKind::PowerLaw => {
            let side = 2 * (spec.power_law_alpha_m / spec.grid_spacing_m).round() as usize + 1;
            ensure_grid_fits(side, side)?;
            Surface::power_law(
                spec.power_law_exponent,
                spec.power_law_alpha_m,
                spec.grid_spacing_m,
            )
        }
        SurfaceKind::Imported => {
            let path = spec.imported_path.as_deref().ok_or_else(|| {
                Error::invalid("surface.imported_path", "none", "a .npy or .csv height map")
            })?;
            let surface = read_surface(path, spec.grid_spacing_m)?;
            ensure_grid_fits(surface.rows(), surface.cols())?;
            Ok(surface)
        }
    }
}

/// The contact modulus E* of the scenario's soil and plate, in Pa.
pub fn scenario_contact_modulus_pa(scenario: &Scenario) -> Result<f64> {
    scenario.soil.validate("soil")?;
    scenario.plate.validate("plate")?;
    Ok(contact_modulus_pa(&scenario.soil, &scenario.plate))
}

/// Curve options from a scenario.
pub fn curve_options(scenario: &Scenario) -> CurveOptions {
    CurveOptions {
        max_force_n: scenario.curve.max_force_n,
        steps: scenario.curve.steps,
        tolerance: Tolerance::default(),
        max_coarse_factor: 4,
    }
}

/// Surface and force–displacement curve of a scenario.
pub fn surface_and_curve(scenario: &Scenario, monitor: &Monitor) -> Result<(Surface, CurveRun)> {
    let e_star = scenario_contact_modulus_pa(scenario)?;
    let surface = build_surface(&scenario.surface)?;
    let run = compute_curve(&surface, e_star, &curve_options(scenario), monitor)?;
    Ok((surface, run))
}
