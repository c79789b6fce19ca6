//! The preview pass: which grid it runs on (the full pass's planning grid where that is
//! coarse enough, else the scenario generated at the preview spacing) and which levels.

use std::sync::Arc;

use vibrocontact::contact::planning_spacing_m;
use vibrocontact::error::Result;
use vibrocontact::monitor::Monitor;
use vibrocontact::pipeline::{Basis, Pipeline, StagedCurve, curve_options};
use vibrocontact::scenario::{Scenario, SurfaceKind};

use crate::tui::results::Resolution;

/// Preview grids are at least this coarse, in m: a 1.8 × 1.0 m plate is then 90 × 50 cells
/// and its curve takes a few tens of milliseconds.
const PREVIEW_SPACING_M: f64 = 0.02;

/// Drive levels of the preview pass at most: the lowest, a middle one and the highest.
const PREVIEW_LEVELS: usize = 3;

/// A planning grid at least this fraction of the preview spacing serves as the preview (the
/// full pass plans on it anyway); a finer one (a 2.2 mm grid plans at 8.8 mm) would slow the
/// preview down, so the preview then generates its own surface at the preview spacing.
const PLAN_AS_PREVIEW_MIN_FRACTION: f64 = 0.65;

/// The scenario at a resolution: the preview coarsens the grid, never refines it.
pub(super) fn at_resolution(scenario: &Scenario, preview: bool) -> (Scenario, Resolution) {
    let mut s = scenario.clone();
    let spacing = s.surface.grid_spacing_m;
    if preview && s.surface.kind != SurfaceKind::Imported {
        s.surface.grid_spacing_m = spacing.max(PREVIEW_SPACING_M);
        if s.surface.kind == SurfaceKind::PowerLaw {
            s.surface.grid_spacing_m = s
                .surface
                .grid_spacing_m
                .min(s.surface.power_law_alpha_m / 8.0);
        }
        (
            s.clone(),
            Resolution::Preview {
                spacing_mm: s.surface.grid_spacing_m * 1e3,
            },
        )
    } else {
        (
            s,
            Resolution::Full {
                spacing_mm: spacing * 1e3,
            },
        )
    }
}

/// The scenario on the full pass's planning grid of `spacing_m`, as the preview.
pub(super) fn planned_resolution(scenario: &Scenario, spacing_m: f64) -> (Scenario, Resolution) {
    let mut s = scenario.clone();
    s.surface.grid_spacing_m = spacing_m;
    let resolution = Resolution::Preview {
        spacing_mm: spacing_m * 1e3,
    };
    (s, resolution)
}

/// What the pass's model stands on: the plan's curve (given whole), or the scenario's own.
pub(super) fn basis_of(curve: &StagedCurve, planned: bool) -> Basis {
    match planned {
        true => Basis::Curve(Arc::new(curve.run.curve.clone())),
        false => Basis::Solved,
    }
}

/// Whether a preview pass is worth running before the full one.
pub(super) fn wants_preview(scenario: &Scenario) -> bool {
    let (preview, _) = at_resolution(scenario, true);
    preview.surface.grid_spacing_m > scenario.surface.grid_spacing_m * 1.5
}

/// The spacing in m of the full pass's planning grid when it is coarse enough to be the
/// preview: generated surfaces only (a power-law body needs its own preview spacing, an
/// imported surface has no preview).
pub(super) fn plan_preview_spacing_m(
    scenario: &Scenario,
    pipeline: &mut Pipeline,
    monitor: &Monitor,
) -> Result<Option<f64>> {
    if matches!(
        scenario.surface.kind,
        SurfaceKind::Imported | SurfaceKind::PowerLaw
    ) {
        return Ok(None);
    }
    let surface = pipeline.surface(scenario, monitor)?;
    let spacing_m = planning_spacing_m(&surface, &curve_options(scenario));
    let coarse_enough = spacing_m >= PLAN_AS_PREVIEW_MIN_FRACTION * PREVIEW_SPACING_M;
    Ok((coarse_enough && spacing_m > surface.spacing_m()).then_some(spacing_m))
}

/// How many levels the preview runs: one round of runs on the worker's threads, so that none
/// waits for a core (on two cores a third level would add a second round, 40 ms of the
/// 5 mm preview, with one core idle), and at least the lowest and the highest.
pub(super) fn preview_level_count() -> usize {
    rayon::current_num_threads().clamp(2, PREVIEW_LEVELS)
}

/// The preview's `count` levels of the scenario's: the lowest, the highest and (for three)
/// the middle one.
pub(super) fn preview_levels(levels: &[f64], count: usize) -> Vec<f64> {
    if levels.len() <= count {
        return levels.to_vec();
    }
    let mut sorted = levels.to_vec();
    sorted.sort_by(f64::total_cmp);
    let last = sorted.len() - 1;
    (0..count)
        .map(|k| sorted[(k as f64 * last as f64 / (count - 1).max(1) as f64).round() as usize])
        .collect()
}
