//! The figures of a preset (issue 5; docs/presets-and-figures.md): what a scenario and its
//! variants are drawn as, computed through [`crate::pipeline`].
//!
//! - variants that are all power-law bodies: Fig. 2, analytic and numeric force–displacement
//!   on log–log axes;
//! - other variants: their quasistatic curves on one chart (Fig. 4a–d), one colour for a seed
//!   study (variants that set only `surface.seed`), and the height maps (Fig. 3) when the
//!   variants are different paper profiles, and for a seed study the band of the Winkler
//!   resonance against drive level over the seeds;
//! - no variants: the dynamics of the scenario (Figs 5 and 7): the curve with the model's static
//!   curve, the acceleration window, the transfer amplitude and phase per drive level and the
//!   resonance against drive level; for the full vibrator also its forces (docs/model.md#forces)
//!   and the field experiment's Fig. 8 (spectra per level / level) and Fig. 11 (the signature
//!   at the scenario's receiver) from its runs;
//! - variants that change only the dynamics (all on the scenario's curve, e.g. the damping
//!   choices): the dynamics figures of the scenario and the resonance against drive level of
//!   every variant.

//!
//! The plan is in `plan.rs`, the quasistatic figures in `curves.rs`, the dynamics figures in
//! `dynamics.rs`, the forces figures in `forces.rs`, Figs 8 and 11 in `field.rs`; this file
//! computes a plan through the pipeline and names the figures.

mod band;
mod curves;
mod dynamics;
mod field;
mod forces;
mod plan;
mod variant_dynamics;

use std::path::Path;
use std::sync::Arc;

use crate::atomic_file::Overwrite;
use crate::contact::CurveRun;
use crate::error::Result;
use crate::monitor::Monitor;
use crate::pipeline::{Capacity, DynamicsRequest, Pipeline};
use crate::scenario::Scenario;
use crate::spectra::SpectraOptions;
use crate::surface::Surface;

use super::{Drawable, Figure, Layout, LegendPosition, MapStack};
use band::resonance_band_figure;
pub use curves::MIN_RESOLVED_CELLS;
use curves::{curves_figure, height_maps_figure, power_law_figure, seed_figure};
use dynamics::dynamics_figures;
use field::field_figures;
use forces::forces_figures;
pub use plan::{Member, Plan, Study};
use variant_dynamics::variant_resonance_figure;

/// The file types every figure is written as.
pub const EXTENSIONS: [&str; 3] = ["png", "svg", "csv"];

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
            if seeds {
                on_step(&format!("{}: Winkler resonance of every seed", plan.name));
                let band = resonance_band_figure(plan, &solved, monitor)?;
                out.push(named(
                    stems[out.len()].clone(),
                    Drawing::Chart(band, auto_legend(false)),
                ));
            }
            Ok(out)
        }
        Study::Dynamics | Study::DynamicsVariants => {
            on_step(&format!("{}: dynamics", plan.name));
            let member = &plan.members[0];
            let run = &solved[0].1;
            let request = DynamicsRequest::of(&member.scenario);
            let options = SpectraOptions::default();
            let staged = cache.pipeline.dynamics(&request, &options, monitor)?;
            let sweep = staged.settings.sweep;
            let dynamics = staged.into_run();
            let mut charts = dynamics_figures(plan, run, &dynamics);
            if plan.shows_forces() {
                charts.extend(forces_figures(plan, &dynamics.runs, &sweep)?);
                charts.extend(field_figures(plan, &dynamics, &sweep)?);
            }
            if plan.study == Study::DynamicsVariants {
                let mut runs = Vec::with_capacity(plan.members.len() - 1);
                for m in &plan.members[1..] {
                    on_step(&format!("{}: dynamics of {}", plan.name, m.label));
                    let request = DynamicsRequest::of(&m.scenario);
                    let run = cache.pipeline.dynamics(&request, &options, monitor)?;
                    runs.push((m.label.clone(), run.into_run()));
                }
                charts.push(variant_resonance_figure(plan, &runs));
            }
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

#[cfg(test)]
mod tests {
    use super::dynamics::split_at_wraps;
    use super::plan::DYNAMICS_FIGURES;
    use super::*;
    use crate::figures::chart::{ChartSeries, SeriesRole};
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
        assert_eq!(seeds.members.len(), 20, "the paper's 20 seeds");
        assert_eq!(seeds.stems(), ["fig4-seeds", "fig4-seeds-resonance-band"]);
        assert_eq!(seeds.steps(), 21);
        let fig7 = plan("fig7-winkler");
        assert_eq!(fig7.study, Study::Dynamics);
        assert_eq!(fig7.steps(), 2);
        assert_eq!(fig7.stems().len(), DYNAMICS_FIGURES.len());
        assert_eq!(fig7.stems()[4], "fig7-winkler-resonance");
        // Variants that change only the damping share the curve: the dynamics of each.
        let full = plan("full-vibrator-reference");
        assert_eq!(full.study, Study::DynamicsVariants);
        let labels: Vec<&str> = full.members.iter().map(|m| m.label.as_str()).collect();
        assert_eq!(labels[0], "full-vibrator-reference");
        assert_eq!(labels.len(), 5);
        assert_eq!(full.steps(), 10);
        let stems = full.stems();
        assert_eq!(stems.len(), DYNAMICS_FIGURES.len() + 8);
        assert_eq!(
            stems[DYNAMICS_FIGURES.len()..],
            [
                "full-vibrator-reference-forces",
                "full-vibrator-reference-forces-differences",
                "full-vibrator-reference-fig8a-reaction-mass",
                "full-vibrator-reference-fig8b-base-plate",
                "full-vibrator-reference-fig8c-weighted-sum",
                "full-vibrator-reference-signature-weighted-sum",
                "full-vibrator-reference-signature-geophone",
                "full-vibrator-reference-resonance-variants"
            ]
        );
        // The field experiment's presets: Fig. 8 from a run of the Devine levels, Fig. 11 at
        // the preset's receiver beside the resonance of its damping variants.
        let fig8 = plan("fig8-field-spectra");
        assert_eq!(fig8.study, Study::Dynamics);
        assert_eq!(
            fig8.members[0].scenario.drive_levels_pct,
            [5.0, 10.0, 20.0, 30.0, 40.0, 50.0, 60.0, 70.0, 80.0, 90.0]
        );
        assert!(
            fig8.stems()
                .contains(&"fig8-field-spectra-fig8c-weighted-sum".to_string())
        );
        let fig11 = plan("fig11-signature");
        assert_eq!(fig11.study, Study::DynamicsVariants);
        assert!(
            fig11
                .stems()
                .contains(&"fig11-signature-signature-geophone".to_string())
        );
        // A plate-only dynamics preset has no reaction mass: no Fig. 8 or 11 of the model.
        assert!(
            !fig7
                .stems()
                .iter()
                .any(|s| s.contains("fig8") || s.contains("signature"))
        );
    }

    /// The field figures are drawn in the order of their stems: Fig. 8a-c named by their
    /// channels, then Fig. 11a and 11b, each with one series per drive level.
    #[test]
    fn the_field_figures_of_a_full_vibrator_follow_their_stems() {
        use crate::scenario::{GroundDamping, VibratorKind};
        let mut s = Scenario::paper_reference();
        s.surface.grid_spacing_m = 0.05;
        s.drive_levels_pct = vec![10.0, 90.0];
        s.vibrator.kind = VibratorKind::Full;
        s.ground.damping = GroundDamping::Radiation;
        let plan = Plan::new("field", &s).unwrap();
        let figures =
            compute(&plan, &mut CurveCache::new(), &Monitor::none(), &mut |_| {}).unwrap();
        let titles: Vec<(&str, &str, usize)> = figures
            .iter()
            .filter(|f| f.stem.contains("fig8") || f.stem.contains("signature"))
            .filter_map(|f| match &f.drawing {
                Drawing::Chart(figure, _) => {
                    Some((f.stem.as_str(), figure.title.as_str(), figure.series.len()))
                }
                Drawing::Maps(_) => None,
            })
            .collect();
        let expected = [
            ("field-fig8a-reaction-mass", "Fig. 8a reaction-mass"),
            ("field-fig8b-base-plate", "Fig. 8b base-plate"),
            ("field-fig8c-weighted-sum", "Fig. 8c weighted sum"),
            ("field-signature-weighted-sum", "Weighted-sum ground force"),
            ("field-signature-geophone", "Geophone at depth"),
        ];
        assert_eq!(titles.len(), expected.len());
        for ((stem, title, series), (want_stem, want_title)) in titles.iter().zip(expected) {
            assert_eq!(*stem, want_stem);
            assert!(title.starts_with(want_title), "{stem}: {title}");
            assert_eq!(*series, 2, "{stem}: one series per level");
        }
        assert!(titles[4].1.ends_with("field (850 m)"), "{}", titles[4].1);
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

    /// The transfer-amplitude and resonance figures of a run that lifts off at 90 % mark that
    /// level's pick with an open circle labelled with its time off the ground, and only it.
    #[test]
    fn decoupled_levels_are_open_circles_labelled_in_the_dynamics_figures() {
        use crate::figures::{LabelPlace, SeriesKind};
        let mut s = Scenario::paper_reference();
        s.surface.grid_spacing_m = 0.05;
        s.drive_levels_pct = vec![10.0, 90.0];
        let plan = Plan::new("lifting", &s).unwrap();
        let mut cache = CurveCache::new();
        let figures = compute(&plan, &mut cache, &Monitor::none(), &mut |_| {}).unwrap();
        let request = DynamicsRequest::of(&s);
        let dynamics = cache
            .pipeline
            .dynamics(&request, &SpectraOptions::default(), &Monitor::none())
            .unwrap()
            .into_run();
        let off: Vec<Option<f64>> = dynamics
            .runs
            .iter()
            .map(|r| {
                r.decoupling
                    .decoupled
                    .then_some(r.decoupling.decoupled_time_s)
            })
            .collect();
        assert!(off[0].is_none(), "10 % keeps contact");
        let time_off = off[1].expect("90 % lifts off on the reference contact");
        let top = &dynamics.spectra[1].resonance;
        let expected = [
            (
                "lifting-transfer-amplitude",
                (top.frequency_hz, top.peak_amplitude_m_per_n),
                LabelPlace::Above,
            ),
            (
                "lifting-resonance",
                (90.0, top.frequency_hz),
                LabelPlace::BelowLeft,
            ),
        ];
        for (stem, pick, place) in expected {
            let figure = figures
                .iter()
                .find(|f| f.stem == stem)
                .and_then(|f| match &f.drawing {
                    Drawing::Chart(figure, _) => Some(figure),
                    Drawing::Maps(_) => None,
                })
                .expect(stem);
            let kinds = |kind: SeriesKind| -> Vec<(f64, f64)> {
                figure
                    .series
                    .iter()
                    .filter(|s| s.kind == kind)
                    .flat_map(|s| s.points.iter().copied())
                    .collect()
            };
            assert_eq!(kinds(SeriesKind::HollowPoints), [pick], "{stem}");
            assert_eq!(kinds(SeriesKind::Points).len(), 1, "{stem}: 10 % filled");
            assert_eq!(figure.labels.len(), 1, "{stem}");
            let label = &figure.labels[0];
            assert_eq!((label.at, label.place), (pick, place), "{stem}");
            assert_eq!(label.text, crate::figures::chart::decoupled_label(time_off));
        }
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
