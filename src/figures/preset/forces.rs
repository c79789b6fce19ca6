//! The forces figures of a preset that runs the full vibrator (docs/model.md#forces): the
//! four forces of the highest drive level against frequency, and at every level the weighted
//! sum's difference from the true contact force in % of the drive against frequency (with
//! the ground's difference from it at the highest level).

use crate::dynamics::{LevelRun, Sweep};
use crate::error::{Error, Result};
use crate::figures::Figure;
use crate::figures::chart::{Chart, ChartAxis, ChartSeries, SeriesRole, x_range, y_range};
use crate::figures::forces::{cut_below_decades, forces_chart};
use crate::scenario::registry::format_number;
use crate::spectra::{ForceSpectra, force_spectra};

use super::plan::Plan;

/// (f, v) pairs of a spectrum, v scaled by `scale`.
fn points(frequency_hz: &[f64], values: &[f64], scale: f64) -> Vec<(f64, f64)> {
    frequency_hz
        .iter()
        .zip(values)
        .map(|(&f, &v)| (f, v * scale))
        .filter(|(f, v)| f.is_finite() && v.is_finite() && *v > 0.0)
        .collect()
}

/// |ΔF(f)| / |F_d(f)| in % on the bins where the drive is not zero.
fn percent_of_drive(s: &ForceSpectra, difference_n_per_hz: &[f64]) -> Vec<(f64, f64)> {
    let ratio: Vec<f64> = difference_n_per_hz
        .iter()
        .zip(&s.drive_n_per_hz)
        .map(|(d, drive)| if *drive > 0.0 { 100.0 * d / drive } else { 0.0 })
        .collect();
    points(&s.frequency_hz, &ratio, 1.0)
}

/// The forces figures of `runs` on `sweep`, in the order of the plan's `FORCE_FIGURES` (the
/// plan's stems name them by position, so both are always drawn); empty without runs, an
/// error when the highest level has no force to draw.
pub(super) fn forces_figures(plan: &Plan, runs: &[LevelRun], sweep: &Sweep) -> Result<Vec<Figure>> {
    let spectra: Vec<ForceSpectra> = runs.iter().map(|r| force_spectra(r, sweep)).collect();
    let Some(top) =
        (0..runs.len()).max_by(|&a, &b| runs[a].level_pct.total_cmp(&runs[b].level_pct))
    else {
        return Ok(Vec::new());
    };
    let full = plan.members[0].scenario.vibrator.kind == crate::scenario::VibratorKind::Full;
    let s = &spectra[top];
    let level = format_number(runs[top].level_pct);
    let forces = [
        &s.contact_n_per_hz,
        &s.ground_n_per_hz,
        &s.weighted_sum_n_per_hz,
        &s.drive_n_per_hz,
    ]
    .map(|values| points(&s.frequency_hz, values, 1e-3));
    let title = format!("Forces at {level} % drive: {}", plan.name);
    let Some(chart) = forces_chart(title, &forces, full) else {
        return Err(Error::invalid(
            &format!("forces of {} at {level} % drive", plan.name),
            "no force above zero",
            "a run whose drive moves the plate",
        ));
    };
    Ok(vec![
        chart.to_figure(),
        differences_chart(plan, runs, &spectra, top).to_figure(),
    ])
}

/// At every level, the weighted sum minus the contact force in % of the drive; at the
/// highest, the force into the ground minus the contact force too.
fn differences_chart(
    plan: &Plan,
    runs: &[LevelRun],
    spectra: &[ForceSpectra],
    top: usize,
) -> Chart {
    let count = runs.len();
    let mut series: Vec<ChartSeries> = runs
        .iter()
        .zip(spectra)
        .enumerate()
        .map(|(index, (run, s))| {
            ChartSeries::new(
                format!("weighted sum - contact, {} %", format_number(run.level_pct)),
                SeriesRole::Level {
                    index,
                    count,
                    selected: false,
                },
                percent_of_drive(s, &s.weighted_sum_error_n_per_hz),
            )
        })
        .collect();
    let s = &spectra[top];
    series.push(ChartSeries::new(
        format!("ground - contact, {} %", format_number(runs[top].level_pct)),
        SeriesRole::Reference,
        percent_of_drive(s, &s.ground_minus_contact_n_per_hz),
    ));
    let y_data = y_range(series.iter().map(|s| s.points.as_slice())).unwrap_or((1e-3, 1.0));
    let y_low = cut_below_decades(&mut series, y_data);
    let y_high = y_data.1;
    let (x_low, x_high) = x_range(series.iter().map(|s| s.points.as_slice())).unwrap_or((0.0, 1.0));
    Chart {
        title: format!("Force differences in % of the drive: {}", plan.name),
        x: ChartAxis::linear("frequency", "f", "Hz", (x_low.floor(), x_high.ceil())).exactly(),
        y: ChartAxis::linear("|difference| / |drive|", "dF/Fd", "%", (y_low, y_high)).logarithmic(),
        series,
        labels: Vec::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::super::{CurveCache, Drawing, compute};
    use super::*;
    use crate::dynamics::HoldDown;
    use crate::figures::FigureSeries;
    use crate::monitor::Monitor;
    use crate::pipeline::DynamicsRequest;
    use crate::scenario::{GroundDamping, Scenario, VibratorKind};
    use crate::spectra::{SpectraOptions, spectrum};

    fn full_vibrator(hold_down: HoldDown) -> Scenario {
        let mut s = Scenario::paper_reference();
        s.surface.grid_spacing_m = 0.05;
        s.drive_levels_pct = vec![30.0, 90.0];
        s.vibrator.kind = VibratorKind::Full;
        s.vibrator.hold_down = hold_down;
        s.ground.damping = GroundDamping::Radiation;
        s
    }

    fn chart<'a>(figures: &'a [super::super::NamedFigure], stem: &str) -> &'a [FigureSeries] {
        figures
            .iter()
            .find(|f| f.stem == stem)
            .and_then(|f| match &f.drawing {
                Drawing::Chart(figure, _) => Some(figure.series.as_slice()),
                Drawing::Maps(_) => None,
            })
            .unwrap_or_else(|| panic!("{stem} is drawn"))
    }

    /// A run without force draws no forces chart: an error naming the plan and the level,
    /// not a shorter list that would shift the later figures onto the wrong stems.
    #[test]
    fn a_run_without_force_is_an_error_not_a_missing_figure() {
        let s = full_vibrator(HoldDown::ConstantForce);
        let plan = Plan::new("full", &s).unwrap();
        let staged = CurveCache::new()
            .pipeline
            .dynamics(
                &DynamicsRequest::of(&s),
                &SpectraOptions::default(),
                &Monitor::none(),
            )
            .unwrap();
        let sweep = staged.settings.sweep;
        let mut runs = staged.into_run().runs;
        assert_eq!(forces_figures(&plan, &runs, &sweep).unwrap().len(), 2);
        for run in &mut runs {
            run.static_force_n = 0.0;
            let f = &mut run.forces;
            for series in [
                &mut run.contact_force_n,
                &mut run.drive_force_n,
                &mut f.ground_force_n,
                &mut f.weighted_sum_force_n,
            ] {
                series.fill(0.0);
            }
        }
        let error = forces_figures(&plan, &runs, &sweep)
            .unwrap_err()
            .to_string();
        assert!(error.contains("forces of full at 90 % drive"), "{error}");
    }

    /// The forces figure holds the four forces of the highest level; its weighted sum equals
    /// the contact force under a constant hold-down, and under air bags misses it by exactly
    /// the isolation force (docs/model.md#forces), as the differences figure shows.
    #[test]
    fn the_weighted_sum_misses_the_contact_force_by_the_isolation_force_alone() {
        let mut cache = CurveCache::new();
        for hold_down in [HoldDown::ConstantForce, HoldDown::AirBags] {
            let s = full_vibrator(hold_down);
            let plan = Plan::new("full", &s).unwrap();
            let stems = plan.stems();
            assert!(
                stems
                    .windows(2)
                    .any(|w| w == ["full-forces", "full-forces-differences"]),
                "{stems:?}"
            );
            let figures = compute(&plan, &mut cache, &Monitor::none(), &mut |_| {}).unwrap();
            assert_eq!(figures.len(), stems.len());
            let forces = chart(&figures, "full-forces");
            let names: Vec<&str> = forces.iter().map(|s| s.name.as_str()).collect();
            assert_eq!(
                names,
                [
                    "drive Fd",
                    "weighted sum -(Mr ar + Mb ab)",
                    "force into the ground",
                    "contact force Fc - Fs"
                ]
            );
            let (weighted, contact) = (&forces[1].points, &forces[3].points);
            let peak = contact.iter().fold(0.0_f64, |m, p| m.max(p.1));
            let run = cache
                .pipeline
                .dynamics(
                    &DynamicsRequest::of(&s),
                    &SpectraOptions::default(),
                    &Monitor::none(),
                )
                .unwrap()
                .into_run()
                .runs
                .remove(1);
            match hold_down {
                HoldDown::ConstantForce => {
                    assert_eq!(weighted.len(), contact.len());
                    for (w, c) in weighted.iter().zip(contact) {
                        assert!((w.1 - c.1).abs() <= 1e-9 * peak, "{w:?} vs {c:?}");
                    }
                }
                HoldDown::AirBags => {
                    // |FFT((Fc - Fs) - Fws)| = |FFT(isolation force)| bin by bin.
                    let n = run.len().next_power_of_two();
                    let df = run.sample_rate_hz / n as f64;
                    let isolation = spectrum(&run.forces.isolation_force_n, n);
                    let drive = spectrum(&run.drive_force_n, n);
                    let differences = chart(&figures, "full-forces-differences");
                    let at_90 = differences
                        .iter()
                        .find(|s| s.name == "weighted sum - contact, 90 %")
                        .expect("the 90 % difference");
                    assert!(at_90.points.len() > 100, "{}", at_90.points.len());
                    let largest = at_90.points.iter().fold(0.0_f64, |m, p| m.max(p.1));
                    for &(f, pct) in &at_90.points {
                        let k = (f / df).round() as usize;
                        let expected = 100.0 * isolation[k].norm() / drive[k].norm();
                        assert!(
                            (pct - expected).abs() <= 1e-6 * largest,
                            "{f} Hz: {pct} vs {expected}"
                        );
                    }
                    assert!(largest > 0.01, "the air bags pass a force: {largest} %");
                }
            }
        }
    }
}
