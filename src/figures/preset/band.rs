//! The seed band of a seed study (issue 13): the Winkler model run on the curve of every seed,
//! and the resonance against drive level drawn as the lowest and highest pick over the seeds
//! with their median, showing how much of the paper's resonance curve (Fig. 7) belongs to its
//! one random surface.

use std::sync::Arc;

use rayon::prelude::*;

use crate::contact::CurveRun;
use crate::error::Result;
use crate::figures::{Emphasis, Figure, FigureSeries};
use crate::monitor::Monitor;
use crate::pipeline::{Basis, DynamicsRequest, Pipeline};
use crate::scan::median_of_sorted;
use crate::scenario::ModelKind;
use crate::scenario::registry::format_number;
use crate::spectra::SpectraOptions;
use crate::surface::Surface;

use super::plan::Plan;

/// The resonance picks of one seed: (drive level %, frequency Hz), picks at the edge of the
/// search band (no peak found) left out.
type Picks = Vec<(f64, f64)>;

/// The picks of every member of `plan` under the Winkler model, each on its solved curve,
/// the members in parallel.
fn winkler_picks(
    plan: &Plan,
    solved: &[(Surface, CurveRun)],
    monitor: &Monitor,
) -> Result<Vec<Picks>> {
    plan.members
        .par_iter()
        .zip(solved)
        .map(|(member, (_, run))| {
            let mut scenario = member.scenario.clone();
            scenario.model.kind = ModelKind::Winkler;
            let request =
                DynamicsRequest::of(&scenario).on(Basis::Curve(Arc::new(run.curve.clone())));
            let staged =
                Pipeline::new().summaries(&request, &SpectraOptions::default(), monitor)?;
            Ok(staged
                .levels
                .iter()
                .filter(|l| !l.spectra.resonance.at_band_edge)
                .map(|l| (l.level_pct, l.spectra.resonance.frequency_hz))
                .collect())
        })
        .collect()
}

/// Per drive level of `levels_pct`: (level, lowest, median, highest) over the seeds' picks,
/// and how many seeds had a pick there.
pub(super) fn band_of(levels_pct: &[f64], picks: &[Picks]) -> Vec<(f64, f64, f64, f64, usize)> {
    levels_pct
        .iter()
        .filter_map(|&level| {
            let mut at: Vec<f64> = picks
                .iter()
                .flat_map(|p| p.iter().filter(|(l, _)| *l == level).map(|&(_, f)| f))
                .collect();
            if at.is_empty() {
                return None;
            }
            at.sort_by(f64::total_cmp);
            Some((
                level,
                at[0],
                median_of_sorted(&at),
                at[at.len() - 1],
                at.len(),
            ))
        })
        .collect()
}

/// The band figure of a seed study.
pub(super) fn resonance_band_figure(
    plan: &Plan,
    solved: &[(Surface, CurveRun)],
    monitor: &Monitor,
) -> Result<Figure> {
    let seeds = plan.members.len();
    let levels = &plan.members[0].scenario.drive_levels_pct;
    let band = band_of(levels, &winkler_picks(plan, solved, monitor)?);
    let column = |pick: fn(&(f64, f64, f64, f64, usize)) -> f64| -> Vec<(f64, f64)> {
        band.iter().map(|b| (b.0, pick(b))).collect()
    };
    let missing: usize = band.iter().map(|b| seeds - b.4).sum();
    let note = if missing > 0 {
        format!(" ({missing} picks at the band edge left out)")
    } else {
        String::new()
    };
    let series = vec![
        FigureSeries::line(format!("highest of {seeds} seeds"), column(|b| b.3), 0),
        FigureSeries::line(format!("median of {seeds} seeds{note}"), column(|b| b.2), 1)
            .with_emphasis(Emphasis::Highlight),
        FigureSeries::line(format!("lowest of {seeds} seeds"), column(|b| b.1), 2),
    ];
    let spread = band
        .last()
        .map(|b| {
            format!(
                ", {} to {} Hz at {} %",
                format_number(b.1),
                format_number(b.3),
                format_number(b.0)
            )
        })
        .unwrap_or_default();
    Ok(Figure {
        title: format!(
            "Resonance vs drive level, Winkler, {seeds} seeds{spread}: {}",
            plan.name
        ),
        x_label: "drive level (%)".into(),
        y_label: "resonance (Hz)".into(),
        log_y: false,
        series,
        labels: Vec::new(),
    })
}
