//! The quasistatic figures of a preset's variants: their curves on one chart (Fig. 4a–d), one
//! colour for a seed study, the power-law bodies against their exact curves (Fig. 2), and the
//! height maps of different paper profiles (Fig. 3).

use crate::contact::CurveRun;
use crate::contact::power_law::PowerLawBody;
use crate::error::Result;
use crate::figures::{Figure, FigureSeries, MapFigure, MapStack};
use crate::pipeline::scenario_contact_modulus_pa;
use crate::scenario::registry::format_number;
use crate::surface::Surface;

use super::plan::Plan;

/// Numeric points of a power-law body are drawn only where its analytic contact radius spans
/// at least this many grid cells: below it the grid does not resolve the contact.
pub const MIN_RESOLVED_CELLS: f64 = 4.0;
/// Points of each analytic power-law line.
const ANALYTIC_POINTS: usize = 60;
/// Palette index of black, for markers drawn over coloured lines.
pub(super) const BLACK: usize = 7;

/// (displacement mm, force kN) of a curve.
pub(super) fn curve_points(run: &CurveRun) -> Vec<(f64, f64)> {
    let c = &run.curve;
    c.displacement_m()
        .iter()
        .zip(c.force_n())
        .map(|(&d, &f)| (d * 1e3, f * 1e-3))
        .collect()
}

pub(super) fn curves_chart(title: String, series: Vec<FigureSeries>) -> Figure {
    Figure {
        title,
        x_label: "displacement (mm)".into(),
        y_label: "force (kN)".into(),
        log_y: false,
        series,
        labels: Vec::new(),
    }
}

/// Fig. 4: the curve of every variant.
pub(super) fn curves_figure(plan: &Plan, solved: &[(Surface, CurveRun)]) -> Figure {
    let series = plan
        .members
        .iter()
        .zip(solved)
        .enumerate()
        .map(|(k, (m, (_, run)))| FigureSeries::line(m.label.clone(), curve_points(run), k))
        .collect();
    curves_chart(format!("Force-displacement: {}", plan.name), series)
}

/// Fig. 4, seed study: every seed in one colour, the legend giving the spread of the
/// displacement at the static load.
pub(super) fn seed_figure(plan: &Plan, solved: &[(Surface, CurveRun)]) -> Figure {
    let static_n = plan.members[0].scenario.loads.static_force_n;
    let at_static: Vec<f64> = solved
        .iter()
        .map(|(_, run)| run.curve.displacement_at(static_n) * 1e3)
        .collect();
    let low = at_static.iter().copied().fold(f64::INFINITY, f64::min);
    let high = at_static.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let mean = at_static.iter().sum::<f64>() / at_static.len() as f64;
    let legend = format!(
        "{} seeds: d at {} kN = {:.3} to {:.3} mm ({:.1} %)",
        solved.len(),
        format_number(static_n * 1e-3),
        low,
        high,
        100.0 * (high - low) / mean
    );
    let series = solved
        .iter()
        .enumerate()
        .map(|(k, (_, run))| {
            let name = if k == 0 {
                legend.clone()
            } else {
                String::new()
            };
            FigureSeries::line(name, curve_points(run), 0)
        })
        .collect();
    curves_chart(format!("Force-displacement: {}", plan.name), series)
}

/// Fig. 2: analytic lines and resolved numeric points of every power-law body, log–log.
pub(super) fn power_law_figure(plan: &Plan, solved: &[(Surface, CurveRun)]) -> Result<Figure> {
    let mut series = Vec::new();
    for (k, (member, (surface, run))) in plan.members.iter().zip(solved).enumerate() {
        let s = &member.scenario;
        let e_star = scenario_contact_modulus_pa(s)?;
        let body =
            PowerLawBody::from_alpha(s.surface.power_law_exponent, s.surface.power_law_alpha_m)?;
        let resolved_m = MIN_RESOLVED_CELLS * surface.spacing_m();
        let numeric: Vec<(f64, f64)> = curve_points(run)
            .into_iter()
            .filter(|&(d_mm, f_kn)| {
                d_mm > 0.0 && f_kn > 0.0 && body.contact_radius_m(d_mm * 1e-3) >= resolved_m
            })
            .collect();
        let d = run.curve.displacement_m();
        let first = d
            .iter()
            .copied()
            .find(|&v| v > 0.0)
            .unwrap_or(f64::MIN_POSITIVE);
        let last = d.last().copied().unwrap_or(first).max(first);
        let analytic = (0..ANALYTIC_POINTS)
            .map(|j| {
                let dj = first * (last / first).powf(j as f64 / (ANALYTIC_POINTS - 1) as f64);
                (dj * 1e3, body.force_n(dj, e_star) * 1e-3)
            })
            .collect();
        series.push(FigureSeries::line(
            format!("{} analytic", member.label),
            analytic,
            k,
        ));
        series.push(FigureSeries::points(
            format!("{} numeric", member.label),
            numeric,
            k,
        ));
    }
    Ok(Figure {
        title: format!("Power-law bodies on a half-space: {}", plan.name),
        x_label: "displacement (mm)".into(),
        y_label: "force (kN)".into(),
        log_y: true,
        series,
        labels: Vec::new(),
    })
}

/// Fig. 3: the heights of every variant with a paper profile, on one colour scale.
pub(super) fn height_maps_figure(plan: &Plan, solved: &[(Surface, CurveRun)]) -> MapStack {
    let maps = plan
        .members
        .iter()
        .zip(solved)
        .filter(|(m, _)| m.scenario.surface.kind.paper_profile().is_some())
        .map(|(m, (surface, _))| MapFigure {
            title: m.label.clone(),
            value_label: "height (mm)".into(),
            rows: surface.rows(),
            cols: surface.cols(),
            spacing_mm: surface.spacing_m() * 1e3,
            values: surface.heights_m().iter().map(|h| h * 1e3).collect(),
        })
        .collect();
    MapStack {
        title: format!("Surface heights: {}", plan.name),
        maps,
    }
}
