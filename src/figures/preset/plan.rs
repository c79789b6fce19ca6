//! What a preset is drawn as, decided before anything is computed: its study (Fig. 2, Fig. 4,
//! Figs 5 and 7, or the dynamics of variants on one curve), the curves to solve and the files
//! to write.

use crate::error::Result;
use crate::pipeline::CurveKey;
use crate::scenario::{Scenario, SurfaceKind, VibratorKind};

/// The figures of a scenario without variants, as file-stem suffixes, in the order the
/// dynamics figures are drawn.
pub(super) const DYNAMICS_FIGURES: [&str; 5] = [
    "force-displacement",
    "acceleration",
    "transfer-amplitude",
    "transfer-phase",
    "resonance",
];

/// The forces figures of a full vibrator as file-stem suffixes, drawn after the dynamics
/// figures.
pub(super) const FORCE_FIGURES: [&str; 2] = ["forces", "forces-differences"];

/// The field experiment's figures of a full vibrator as file-stem suffixes, drawn after the
/// forces figures: Fig. 8a–c from the model's runs and Fig. 11a, b at the scenario's receiver.
pub(super) const FIELD_FIGURES: [&str; 5] = [
    "fig8a-reaction-mass",
    "fig8b-base-plate",
    "fig8c-weighted-sum",
    "signature-weighted-sum",
    "signature-geophone",
];

/// The figure of variants that change only the dynamics, drawn last.
pub(super) const VARIANT_FIGURE: &str = "resonance-variants";

/// What a preset is drawn as.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Study {
    /// Power-law bodies: Fig. 2.
    PowerLaw,
    /// Quasistatic curves of the variants: Fig. 4; `seeds` when they differ only in the seed
    /// (with the band of the Winkler resonance over the seeds), `height_maps` when they are
    /// different paper profiles (Fig. 3).
    Curves {
        /// The variants set only `surface.seed`.
        seeds: bool,
        /// At least two different paper profiles among the variants.
        height_maps: bool,
    },
    /// The dynamics of the scenario itself: Figs 5 and 7.
    Dynamics,
    /// Variants that change only the dynamics (e.g. the damping choice), all on the
    /// scenario's own contact curve: the dynamics of the scenario, and the resonance against
    /// drive level of every variant.
    DynamicsVariants,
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
        if members
            .iter()
            .all(|m| CurveKey::of(&m.scenario) == CurveKey::of(scenario))
        {
            let base = Member {
                label: scenario.name.clone(),
                scenario: Scenario {
                    variants: Vec::new(),
                    ..scenario.clone()
                },
            };
            return Ok(Plan {
                name: name.to_string(),
                study: Study::DynamicsVariants,
                members: std::iter::once(base).chain(members).collect(),
            });
        }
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
            Study::Curves { seeds, height_maps } => {
                let mut stems = vec![n.clone()];
                if height_maps {
                    stems.push(format!("{n}-height-maps"));
                }
                if seeds {
                    stems.push(format!("{n}-resonance-band"));
                }
                stems
            }
            Study::Dynamics | Study::DynamicsVariants => {
                let (forces, field): (&[&str], &[&str]) = if self.shows_forces() {
                    (&FORCE_FIGURES, &FIELD_FIGURES)
                } else {
                    (&[], &[])
                };
                let variants: &[&str] = if self.study == Study::DynamicsVariants {
                    &[VARIANT_FIGURE]
                } else {
                    &[]
                };
                DYNAMICS_FIGURES
                    .iter()
                    .chain(forces)
                    .chain(field)
                    .chain(variants)
                    .map(|suffix| format!("{n}-{suffix}"))
                    .collect()
            }
        }
    }

    /// Whether the forces figures and the field experiment's figures (Figs 8 and 11 from the
    /// model) are drawn: the dynamics of a full vibrator.
    pub fn shows_forces(&self) -> bool {
        matches!(self.study, Study::Dynamics | Study::DynamicsVariants)
            && self
                .members
                .first()
                .is_some_and(|m| m.scenario.vibrator.kind == VibratorKind::Full)
    }

    /// Number of computing steps (one per curve, one per dynamics run, one for the seed band),
    /// for progress bars.
    pub fn steps(&self) -> usize {
        self.members.len()
            + match self.study {
                Study::Dynamics | Study::Curves { seeds: true, .. } => 1,
                Study::DynamicsVariants => self.members.len(),
                _ => 0,
            }
    }
}
