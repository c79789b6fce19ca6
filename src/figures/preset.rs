//! The figures of a preset (issue 5; docs/presets-and-figures.md): what a scenario and its
//! variants are drawn as, computed through [`crate::pipeline`].
//!
//! - variants that are all power-law bodies: Fig. 2, analytic and numeric force–displacement
//!   on log–log axes;
//! - other variants: their quasistatic curves on one chart (Fig. 4a–d), one colour for a seed
//!   study (variants that set only `surface.seed`), and the height maps (Fig. 3) when the
//!   variants are different paper profiles;
//! - no variants: the dynamics of the scenario (Figs 5 and 7): the curve with the model's static
//!   curve, the acceleration window, the transfer amplitude and phase per drive level and the
//!   resonance against drive level.

use std::path::Path;
use std::sync::Arc;

use crate::atomic_file::Overwrite;
use crate::contact::CurveRun;
use crate::contact::power_law::PowerLawBody;
use crate::dynamics::winkler::static_force_n;
use crate::error::Result;
use crate::monitor::Monitor;
use crate::pipeline::{
    Capacity, DynamicModel, DynamicsRequest, DynamicsRun, Pipeline, scenario_contact_modulus_pa,
};
use crate::scenario::registry::format_number;
use crate::scenario::{Scenario, SurfaceKind};
use crate::spectra::{SpectraOptions, wrapped_phase_deg};
use crate::surface::Surface;

use super::chart::{Chart, ChartSeries, SeriesRole};
use super::{
    Drawable, Emphasis, Figure, FigureSeries, Layout, LegendPosition, MapFigure, MapStack,
};

/// Numeric points of a power-law body are drawn only where its analytic contact radius spans
/// at least this many grid cells: below it the grid does not resolve the contact.
pub const MIN_RESOLVED_CELLS: f64 = 4.0;
/// Points of each analytic power-law line.
const ANALYTIC_POINTS: usize = 60;
/// Palette index of black, for markers drawn over coloured lines.
const BLACK: usize = 7;
/// The figures of a scenario without variants, as file-stem suffixes, in the order
/// [`dynamics_figures`] draws them.
const DYNAMICS_FIGURES: [&str; 5] = [
    "force-displacement",
    "acceleration",
    "transfer-amplitude",
    "transfer-phase",
    "resonance",
];
/// The file types every figure is written as.
pub const EXTENSIONS: [&str; 3] = ["png", "svg", "csv"];

/// What a preset is drawn as.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Study {
    /// Power-law bodies: Fig. 2.
    PowerLaw,
    /// Quasistatic curves of the variants: Fig. 4; `seeds` when they differ only in the seed,
    /// `height_maps` when they are different paper profiles (Fig. 3).
    Curves {
        /// The variants set only `surface.seed`.
        seeds: bool,
        /// At least two different paper profiles among the variants.
        height_maps: bool,
    },
    /// The dynamics of the scenario itself: Figs 5 and 7.
    Dynamics,
}

/// One curve to solve: a variant, or the scenario itself.
#[derive(Debug, Clone, PartialEq)]
pub struct Member {
    /// Legend label.
    pub label: String,
    /// The scenario.
    pub scenario: Scenario,
}

/// A preset's figures before anything is computed: what to solve and which files to write.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// Preset name (the stem of every file).
    pub name: String,
    /// What it is drawn as.
    pub study: Study,
    /// The curves to solve, in legend order.
    pub members: Vec<Member>,
}

impl Plan {
    /// The plan of preset `name`: its variants, or the scenario itself when it has none.
    pub fn new(name: &str, scenario: &Scenario) -> Result<Self> {
        scenario.validate()?;
        if scenario.variants.is_empty() {
            return Ok(Plan {
                name: name.to_string(),
                study: Study::Dynamics,
                members: vec![Member {
                    label: scenario.name.clone(),
                    scenario: scenario.clone(),
                }],
            });
        }
        let members = (0..scenario.variants.len())
            .map(|k| {
                Ok(Member {
                    label: scenario.variants[k].label.clone(),
                    scenario: scenario.variant(k)?,
                })
            })
            .collect::<Result<Vec<_>>>()?;
        let kind = |m: &Member| m.scenario.surface.kind;
        let study = if members.iter().all(|m| kind(m) == SurfaceKind::PowerLaw) {
            Study::PowerLaw
        } else {
            let mut profiles: Vec<SurfaceKind> = Vec::new();
            for k in members.iter().map(kind) {
                if k.paper_profile().is_some() && !profiles.contains(&k) {
                    profiles.push(k);
                }
            }
            let only_seeds = scenario
                .variants
                .iter()
                .all(|v| v.set.keys().eq(["surface.seed"]));
            Study::Curves {
                seeds: members.len() > 1 && only_seeds,
                height_maps: profiles.len() > 1,
            }
        };
        Ok(Plan {
            name: name.to_string(),
            study,
            members,
        })
    }

    /// The file stems this plan writes (each as `.png`, `.svg` and `.csv`).
    pub fn stems(&self) -> Vec<String> {
        let n = &self.name;
        match self.study {
            Study::PowerLaw => vec![n.clone()],
            Study::Curves { height_maps, .. } => {
                let mut stems = vec![n.clone()];
                if height_maps {
                    stems.push(format!("{n}-height-maps"));
                }
                stems
            }
            Study::Dynamics => DYNAMICS_FIGURES
                .iter()
                .map(|suffix| format!("{n}-{suffix}"))
                .collect(),
        }
    }

    /// Number of computing steps (one per curve, one for the dynamics), for progress bars.
    pub fn steps(&self) -> usize {
        self.members.len() + usize::from(self.study == Study::Dynamics)
    }
}

/// A figure and the stem of its files.
#[derive(Debug, Clone, PartialEq)]
pub struct NamedFigure {
    /// File stem.
    pub stem: String,
    /// What is drawn.
    pub drawing: Drawing,
}

/// A chart with its layout, or a stack of maps.
#[derive(Debug, Clone, PartialEq)]
pub enum Drawing {
    /// A chart.
    Chart(Figure, Layout),
    /// Maps on one colour scale.
    Maps(MapStack),
}

impl NamedFigure {
    /// Write `<stem>.png`, `.svg` and `.csv` into `dir`.
    pub fn write_all(&self, dir: &Path, overwrite: Overwrite) -> Result<()> {
        match &self.drawing {
            Drawing::Chart(figure, layout) => {
                figure.write_all_with(dir, &self.stem, overwrite, layout)
            }
            Drawing::Maps(stack) => stack.write_all(dir, &self.stem, overwrite),
        }
    }
}

/// Solved surfaces, curves and models, through the staged pipeline's caches, so that presets
/// sharing a curve (the reference contact appears in most of them) solve it once.
pub struct CurveCache {
    pipeline: Pipeline,
}

/// Surfaces and curves kept: more than every shipped preset's distinct contacts together.
const KEPT_CURVES: usize = 64;

impl Default for CurveCache {
    fn default() -> Self {
        CurveCache {
            pipeline: Pipeline::with_capacity(Capacity {
                models: KEPT_CURVES,
                ..Capacity::default()
            }),
        }
    }
}

impl CurveCache {
    /// An empty cache.
    pub fn new() -> Self {
        Self::default()
    }

    /// The surface and curve of `scenario`, solved through the pipeline unless cached.
    pub fn get_or_solve(
        &mut self,
        scenario: &Scenario,
        monitor: &Monitor,
    ) -> Result<(Arc<Surface>, Arc<CurveRun>)> {
        let curve = self.pipeline.curve(scenario, monitor)?;
        Ok((curve.surface, curve.run))
    }
}

/// Compute and draw the figures of `plan`; `on_step` is called before each computing step
/// with what it solves.
pub fn compute(
    plan: &Plan,
    cache: &mut CurveCache,
    monitor: &Monitor,
    on_step: &mut dyn FnMut(&str),
) -> Result<Vec<NamedFigure>> {
    let mut solved = Vec::with_capacity(plan.members.len());
    for member in &plan.members {
        on_step(&format!("{}: {}", plan.name, member.label));
        let (surface, run) = cache.get_or_solve(&member.scenario, monitor)?;
        solved.push((Surface::clone(&surface), CurveRun::clone(&run)));
    }
    let named = |stem: String, drawing: Drawing| NamedFigure { stem, drawing };
    let stems = plan.stems();
    match plan.study {
        Study::PowerLaw => Ok(vec![named(
            stems[0].clone(),
            Drawing::Chart(power_law_figure(plan, &solved)?, auto_legend(true)),
        )]),
        Study::Curves { seeds, height_maps } => {
            let chart = if seeds {
                seed_figure(plan, &solved)
            } else {
                curves_figure(plan, &solved)
            };
            let mut out = vec![named(
                stems[0].clone(),
                Drawing::Chart(chart, auto_legend(false)),
            )];
            if height_maps {
                out.push(named(
                    stems[1].clone(),
                    Drawing::Maps(height_maps_figure(plan, &solved)),
                ));
            }
            Ok(out)
        }
        Study::Dynamics => {
            on_step(&format!("{}: dynamics", plan.name));
            let member = &plan.members[0];
            let run = &solved[0].1;
            let request = DynamicsRequest::of(&member.scenario);
            let options = SpectraOptions::default();
            let dynamics = cache.pipeline.dynamics(&request, &options, monitor)?;
            let dynamics = dynamics.into_run();
            let charts = dynamics_figures(plan, run, &dynamics);
            Ok(stems
                .into_iter()
                .zip(charts)
                .map(|(stem, chart)| named(stem, Drawing::Chart(chart, auto_legend(false))))
                .collect())
        }
    }
}

fn auto_legend(log_x: bool) -> Layout {
    Layout {
        log_x,
        legend: LegendPosition::Auto,
    }
}

/// (displacement mm, force kN) of a curve.
fn curve_points(run: &CurveRun) -> Vec<(f64, f64)> {
    let c = &run.curve;
    c.displacement_m()
        .iter()
        .zip(c.force_n())
        .map(|(&d, &f)| (d * 1e3, f * 1e-3))
        .collect()
}

fn curves_chart(title: String, series: Vec<FigureSeries>) -> Figure {
    Figure {
        title,
        x_label: "displacement (mm)".into(),
        y_label: "force (kN)".into(),
        log_y: false,
        series,
    }
}

/// Fig. 4: the curve of every variant.
fn curves_figure(plan: &Plan, solved: &[(Surface, CurveRun)]) -> Figure {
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
fn seed_figure(plan: &Plan, solved: &[(Surface, CurveRun)]) -> Figure {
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
fn power_law_figure(plan: &Plan, solved: &[(Surface, CurveRun)]) -> Result<Figure> {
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
    })
}

/// Fig. 3: the heights of every variant with a paper profile, on one colour scale.
fn height_maps_figure(plan: &Plan, solved: &[(Surface, CurveRun)]) -> MapStack {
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

/// Figs 5 and 7, in the order of [`Plan::stems`].
fn dynamics_figures(plan: &Plan, run: &CurveRun, dynamics: &DynamicsRun) -> Vec<Figure> {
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
    let picks: Vec<(f64, f64)> = spectra
        .iter()
        .filter(|s| !s.resonance.at_band_edge)
        .map(|s| (s.resonance.frequency_hz, s.resonance.peak_amplitude_m_per_n))
        .collect();
    let mut amplitude_series = per_level(&|k| transfer(k, true));
    if !picks.is_empty() {
        amplitude_series.push(ChartSeries::new("resonance", SeriesRole::Markers, picks));
    }
    let mut amplitude = Chart::over_data(
        format!("Transfer force -> displacement, amplitude: {}", plan.name),
        ("frequency", "f", "Hz"),
        ("|H|", "|H|", "m/N"),
        amplitude_series,
    );
    amplitude.y = amplitude.y.logarithmic();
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
fn split_at_wraps(series: ChartSeries) -> Vec<ChartSeries> {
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

/// Resonance frequency against drive level: the headline of Fig. 7.
fn resonance_figure(plan: &Plan, dynamics: &DynamicsRun) -> Figure {
    let [low, high] = SpectraOptions::default().resonance_band_hz;
    let (inside, edge): (Vec<_>, Vec<_>) = dynamics
        .spectra
        .iter()
        .partition(|s| !s.resonance.at_band_edge);
    let points = |v: &[&crate::spectra::LevelSpectra]| -> Vec<(f64, f64)> {
        v.iter()
            .map(|s| (s.level_pct, s.resonance.frequency_hz))
            .collect()
    };
    let mut series = Vec::new();
    if !inside.is_empty() {
        series.push(FigureSeries::line("", points(&inside), 0));
        series.push(FigureSeries::points("resonance", points(&inside), 0));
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
    };
    Figure {
        title: format!("Resonance vs drive level, {model}: {}", plan.name),
        x_label: "drive level (%)".into(),
        y_label: "resonance (Hz)".into(),
        log_y: false,
        series,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::presets;

    fn plan(name: &str) -> Plan {
        Plan::new(name, &presets::shipped(name).unwrap()).unwrap()
    }

    #[test]
    fn shipped_presets_are_drawn_as_their_paper_figures() {
        let fig2 = plan("fig2-power-law");
        assert_eq!(fig2.study, Study::PowerLaw);
        assert_eq!(fig2.stems(), ["fig2-power-law"]);
        let fig4a = plan("fig4a-profiles");
        assert_eq!(
            fig4a.study,
            Study::Curves {
                seeds: false,
                height_maps: true
            }
        );
        assert_eq!(
            fig4a.stems(),
            ["fig4a-profiles", "fig4a-profiles-height-maps"]
        );
        assert_eq!(fig4a.steps(), 4);
        let labels: Vec<&str> = fig4a.members.iter().map(|m| m.label.as_str()).collect();
        assert_eq!(
            labels,
            ["profile a", "profile b", "profile c (reference)", "flat"]
        );
        for name in ["fig4b-max-height", "fig4c-shear-modulus", "fig4d-poisson"] {
            assert_eq!(
                plan(name).study,
                Study::Curves {
                    seeds: false,
                    height_maps: false
                },
                "{name}"
            );
        }
        let seeds = plan("fig4-seeds");
        assert!(matches!(seeds.study, Study::Curves { seeds: true, .. }));
        assert!(seeds.members.len() >= 5);
        let fig7 = plan("fig7-winkler");
        assert_eq!(fig7.study, Study::Dynamics);
        assert_eq!(fig7.steps(), 2);
        assert_eq!(fig7.stems().len(), DYNAMICS_FIGURES.len());
        assert_eq!(fig7.stems()[4], "fig7-winkler-resonance");
    }

    #[test]
    fn an_invalid_scenario_has_no_plan() {
        let mut s = Scenario::paper_reference();
        s.soil.poisson_ratio = 0.7;
        let e = Plan::new("bad", &s).unwrap_err().to_string();
        assert!(e.contains("soil.poisson_ratio = 0.7"), "{e}");
    }

    #[test]
    fn wrapped_phases_are_cut_at_their_jumps() {
        let series = ChartSeries::new(
            "90 %",
            SeriesRole::Level {
                index: 0,
                count: 1,
                selected: false,
            },
            vec![
                (1.0, 170.0),
                (2.0, 179.0),
                (3.0, -178.0),
                (4.0, -170.0),
                (5.0, 175.0),
            ],
        );
        let pieces = split_at_wraps(series);
        let lengths: Vec<usize> = pieces.iter().map(|p| p.points.len()).collect();
        assert_eq!(lengths, [2, 2, 1]);
        assert!(pieces.iter().all(|p| p.name == "90 %"));
    }

    #[test]
    fn curves_are_solved_once_for_equal_contact_parameters() {
        let mut s = Scenario::paper_reference();
        s.surface.grid_spacing_m = 0.05;
        let mut cache = CurveCache::new();
        let first = cache
            .get_or_solve(&s, &Monitor::none())
            .unwrap()
            .1
            .curve
            .clone();
        let mut dynamics_only = s.clone();
        dynamics_only.vibrator.plate_mass_kg = 1000.0;
        let cancelled = Monitor::none().with_cancel(std::sync::Arc::new(true.into()));
        let again = cache.get_or_solve(&dynamics_only, &cancelled).unwrap();
        assert_eq!(
            again.1.curve, first,
            "served from the cache, nothing solved"
        );
        s.soil.shear_modulus_pa *= 2.0;
        assert!(
            cache.get_or_solve(&s, &cancelled).is_err(),
            "a new curve is solved"
        );
    }
}
