//! The figure of a preset whose variants change only the dynamics (the damping choices of
//! `full-vibrator-reference`): the resonance against drive level of every variant, levels at
//! which the plate lost contact as open circles labelled with their time off the ground.

use crate::figures::chart::PickMarkers;
use crate::figures::{Figure, FigureSeries, LabelPlace, SeriesKind};
use crate::pipeline::DynamicsRun;

use super::plan::Plan;

/// Resonance frequency against drive level, one line per variant (`runs`: label and run).
pub(super) fn variant_resonance_figure(plan: &Plan, runs: &[(String, DynamicsRun)]) -> Figure {
    let mut series = Vec::new();
    let mut labels = Vec::new();
    for (colour, (label, run)) in runs.iter().enumerate() {
        let picks: Vec<((f64, f64), Option<f64>)> = run
            .spectra
            .iter()
            .zip(&run.runs)
            .filter(|(s, _)| !s.resonance.at_band_edge)
            .map(|(s, r)| {
                (
                    (s.level_pct, s.resonance.frequency_hz),
                    r.decoupling.time_off_s(),
                )
            })
            .collect();
        series.push(FigureSeries::line(
            label.clone(),
            picks.iter().map(|p| p.0).collect(),
            colour,
        ));
        let marked = PickMarkers::of(picks, LabelPlace::BelowLeft);
        if !marked.kept.is_empty() {
            series.push(FigureSeries::points("", marked.kept, colour));
        }
        if !marked.decoupled.is_empty() {
            series.push(FigureSeries {
                kind: SeriesKind::HollowPoints,
                ..FigureSeries::points(PickMarkers::decoupled_name(label), marked.decoupled, colour)
            });
        }
        labels.extend(marked.labels);
    }
    Figure {
        title: format!("Resonance vs drive level per variant: {}", plan.name),
        x_label: "drive level (%)".into(),
        y_label: "resonance (Hz)".into(),
        log_y: false,
        series,
        labels,
    }
}
