//! The dynamics figures of a preset without variants (Figs 5 and 7): the curve with the model's
//! static curve, the acceleration window, the transfer amplitude and phase per drive level, and
//! the resonance against drive level.

use crate::contact::CurveRun;
use crate::dynamics::LevelRun;
use crate::dynamics::winkler::static_force_n;
use crate::figures::chart::{Chart, ChartSeries, PickMarkers, SeriesRole};
use crate::figures::{Emphasis, Figure, FigureSeries, LabelPlace, SeriesKind};
use crate::pipeline::{DynamicModel, DynamicsRun};
use crate::scenario::registry::format_number;
use crate::spectra::{LevelSpectra, SpectraOptions, wrapped_phase_deg};

use super::curves::{BLACK, curve_points, curves_chart};
use super::plan::Plan;

/// Figs 5 and 7, in the order of [`Plan::stems`].
pub(super) fn dynamics_figures(plan: &Plan, run: &CurveRun, dynamics: &DynamicsRun) -> Vec<Figure> {
    let count = dynamics.spectra.len();
    let per_level = |points: &dyn Fn(usize) -> Vec<(f64, f64)>| -> Vec<ChartSeries> {
        dynamics
            .spectra
            .iter()
            .enumerate()
            .map(|(index, s)| {
                let role = SeriesRole::Level {
                    index,
                    count,
                    selected: false,
                };
                ChartSeries::new(
                    format!("{} %", format_number(s.level_pct)),
                    role,
                    points(index),
                )
            })
            .collect()
    };
    let spectra = &dynamics.spectra;
    let window = &spectra[0].window.time_s;
    let (t0, t1) = (
        window.first().copied().unwrap_or(0.0),
        window.last().copied().unwrap_or(0.0),
    );
    let acceleration = Chart::over_data(
        format!(
            "Plate acceleration / drive level, {}-{} s: {}",
            format_number(t0),
            format_number(t1),
            plan.name
        ),
        ("time", "t", "s"),
        ("acceleration / drive level", "a/L", "m/s2"),
        per_level(&|k| {
            let w = &spectra[k].window;
            w.time_s
                .iter()
                .copied()
                .zip(w.acceleration_per_level_m_per_s2.iter().copied())
                .collect()
        }),
    );
    let transfer = |k: usize, amplitude: bool| -> Vec<(f64, f64)> {
        let t = &spectra[k].transfer;
        let y = t
            .amplitude_m_per_n
            .iter()
            .zip(&t.phase_deg)
            .map(|(&a, &p)| if amplitude { a } else { wrapped_phase_deg(p) });
        t.frequency_hz.iter().copied().zip(y).collect()
    };
    let picks = spectra
        .iter()
        .zip(&dynamics.runs)
        .filter(|(s, _)| !s.resonance.at_band_edge)
        .map(|(s, run)| {
            (
                (s.resonance.frequency_hz, s.resonance.peak_amplitude_m_per_n),
                run.decoupling.time_off_s(),
            )
        });
    let mut amplitude = Chart::over_data(
        format!("Transfer force -> displacement, amplitude: {}", plan.name),
        ("frequency", "f", "Hz"),
        ("|H|", "|H|", "m/N"),
        per_level(&|k| transfer(k, true)),
    );
    amplitude.y = amplitude.y.logarithmic();
    PickMarkers::of(picks, LabelPlace::Above).add_to(&mut amplitude, "resonance");
    let phase = Chart::over_data(
        format!("Transfer force -> displacement, phase: {}", plan.name),
        ("frequency", "f", "Hz"),
        ("phase", "phase", "deg"),
        per_level(&|k| transfer(k, false))
            .into_iter()
            .flat_map(split_at_wraps)
            .collect(),
    );
    vec![
        model_curve_figure(plan, run, dynamics),
        acceleration.to_figure(),
        amplitude.to_figure(),
        phase.to_figure(),
        resonance_figure(plan, dynamics),
    ]
}

/// A wrapped phase series cut into pieces where it jumps by more than half a turn (the wrap),
/// so that no line is drawn across the chart; the pieces share the series' name.
pub(super) fn split_at_wraps(series: ChartSeries) -> Vec<ChartSeries> {
    let mut pieces: Vec<ChartSeries> = Vec::new();
    let mut current: Vec<(f64, f64)> = Vec::new();
    for &(f, p) in &series.points {
        if current.last().is_some_and(|&(_, q)| (p - q).abs() > 180.0) {
            pieces.push(ChartSeries {
                points: std::mem::take(&mut current),
                ..series.clone()
            });
        }
        current.push((f, p));
    }
    pieces.push(ChartSeries {
        points: current,
        ..series
    });
    pieces
}

/// The quasistatic curve, the model's static curve (Winkler) and the static load.
fn model_curve_figure(plan: &Plan, run: &CurveRun, dynamics: &DynamicsRun) -> Figure {
    let s = &plan.members[0].scenario;
    let mut series = vec![
        FigureSeries::line("contact curve", curve_points(run), 0)
            .with_emphasis(Emphasis::Highlight),
    ];
    if let Some(fit) = &dynamics.fitted.fit {
        let top = fit.displacement_range_m[1];
        let fitted = run
            .curve
            .displacement_m()
            .iter()
            .copied()
            .filter(|&d| d <= top)
            .map(|d| (d * 1e3, static_force_n(&fit.units, d) * 1e-3))
            .collect();
        series.push(FigureSeries::line(
            format!("Winkler fit, {} units", fit.units.len()),
            fitted,
            1,
        ));
    }
    let static_n = s.loads.static_force_n;
    series.push(FigureSeries::points(
        format!("static load {} kN", format_number(static_n * 1e-3)),
        vec![(run.curve.displacement_at(static_n) * 1e3, static_n * 1e-3)],
        BLACK,
    ));
    curves_chart(
        format!("Force-displacement and model: {}", plan.name),
        series,
    )
}

/// Resonance frequency against drive level: the headline of Fig. 7; levels at which the
/// plate lost contact are open circles labelled with their time off the ground.
fn resonance_figure(plan: &Plan, dynamics: &DynamicsRun) -> Figure {
    let [low, high] = SpectraOptions::default().resonance_band_hz;
    let (inside, edge): (Vec<_>, Vec<_>) = dynamics
        .spectra
        .iter()
        .zip(&dynamics.runs)
        .partition(|(s, _)| !s.resonance.at_band_edge);
    let points = |v: &[(&LevelSpectra, &LevelRun)]| {
        v.iter()
            .map(|(s, _)| (s.level_pct, s.resonance.frequency_hz))
            .collect::<Vec<_>>()
    };
    let mut series = Vec::new();
    let mut labels = Vec::new();
    if !inside.is_empty() {
        series.push(FigureSeries::line("", points(&inside), 0));
        let picks = PickMarkers::of(
            inside.iter().map(|(s, run)| {
                (
                    (s.level_pct, s.resonance.frequency_hz),
                    run.decoupling.time_off_s(),
                )
            }),
            LabelPlace::BelowLeft,
        );
        if !picks.kept.is_empty() {
            series.push(FigureSeries::points("resonance", picks.kept, 0));
        }
        if !picks.decoupled.is_empty() {
            series.push(FigureSeries {
                kind: SeriesKind::HollowPoints,
                ..FigureSeries::points(PickMarkers::decoupled_name("resonance"), picks.decoupled, 0)
            });
        }
        labels = picks.labels;
    }
    if !edge.is_empty() {
        series.push(FigureSeries::points(
            format!(
                "at the band edge (no peak in {}-{} Hz)",
                format_number(low),
                format_number(high)
            ),
            points(&edge),
            1,
        ));
    }
    let model = match dynamics.damped.model {
        DynamicModel::SingleSpring(_) => "single spring",
        DynamicModel::Winkler(_) => "Winkler",
        DynamicModel::Vibrator(_) => "full vibrator",
    };
    Figure {
        title: format!("Resonance vs drive level, {model}: {}", plan.name),
        x_label: "drive level (%)".into(),
        y_label: "resonance (Hz)".into(),
        log_y: false,
        series,
        labels,
    }
}
