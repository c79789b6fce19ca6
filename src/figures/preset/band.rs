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

/// The spread of the seeds' picks at one drive level.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct LevelBand {
    /// Drive level in %.
    pub level_pct: f64,
    /// Lowest pick, in Hz.
    pub lowest_hz: f64,
    /// Median pick, in Hz.
    pub median_hz: f64,
    /// Highest pick, in Hz.
    pub highest_hz: f64,
    /// Seeds with a pick at this level.
    pub seeds: usize,
}

/// The band at every drive level of `levels_pct` where at least one seed has a pick.
pub(super) fn band_of(levels_pct: &[f64], picks: &[Picks]) -> Vec<LevelBand> {
    levels_pct
        .iter()
        .filter_map(|&level_pct| {
            let mut at: Vec<f64> = picks
                .iter()
                .flat_map(|p| p.iter().filter(|(l, _)| *l == level_pct).map(|&(_, f)| f))
                .collect();
            at.sort_by(f64::total_cmp);
            Some(LevelBand {
                level_pct,
                lowest_hz: *at.first()?,
                median_hz: median_of_sorted(&at),
                highest_hz: *at.last()?,
                seeds: at.len(),
            })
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
    let column = |pick: fn(&LevelBand) -> f64| -> Vec<(f64, f64)> {
        band.iter().map(|b| (b.level_pct, pick(b))).collect()
    };
    let missing = seeds * levels.len() - band.iter().map(|b| b.seeds).sum::<usize>();
    let note = if missing > 0 {
        format!(" ({missing} picks at the band edge left out)")
    } else {
        String::new()
    };
    let series = vec![
        FigureSeries::line(
            format!("highest of {seeds} seeds"),
            column(|b| b.highest_hz),
            0,
        ),
        FigureSeries::line(
            format!("median of {seeds} seeds{note}"),
            column(|b| b.median_hz),
            1,
        )
        .with_emphasis(Emphasis::Highlight),
        FigureSeries::line(
            format!("lowest of {seeds} seeds"),
            column(|b| b.lowest_hz),
            2,
        ),
    ];
    let spread = band
        .last()
        .map(|b| {
            format!(
                ", {} to {} Hz at {} %",
                format_number(b.lowest_hz),
                format_number(b.highest_hz),
                format_number(b.level_pct)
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_band_is_the_lowest_median_and_highest_pick_of_the_seeds_at_each_level() {
        let picks = vec![
            vec![(10.0, 60.0), (90.0, 44.0)],
            vec![(10.0, 61.0)],
            vec![(10.0, 59.0), (90.0, 45.0)],
        ];
        let band = band_of(&[10.0, 50.0, 90.0], &picks);
        assert_eq!(
            band,
            [
                LevelBand {
                    level_pct: 10.0,
                    lowest_hz: 59.0,
                    median_hz: 60.0,
                    highest_hz: 61.0,
                    seeds: 3
                },
                LevelBand {
                    level_pct: 90.0,
                    lowest_hz: 44.0,
                    median_hz: 44.5,
                    highest_hz: 45.0,
                    seeds: 2
                },
            ]
        );
    }
}
