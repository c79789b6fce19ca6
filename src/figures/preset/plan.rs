//! What a preset is drawn as, decided before anything is computed: its study (Fig. 2, Fig. 4 or
//! Figs 5 and 7), the curves to solve and the files to write.

use crate::error::Result;
use crate::scenario::{Scenario, SurfaceKind, VibratorKind};

use super::forces::FORCE_FIGURES;

/// The figures of a scenario without variants, as file-stem suffixes, in the order the
/// dynamics figures are drawn.
pub(super) const DYNAMICS_FIGURES: [&str; 5] = [
    "force-displacement",
    "acceleration",
    "transfer-amplitude",
    "transfer-phase",
    "resonance",
];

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
            Study::Dynamics => {
                let forces: &[&str] = if self.shows_forces() {
                    &FORCE_FIGURES
                } else {
                    &[]
                };
                DYNAMICS_FIGURES
                    .iter()
                    .chain(forces)
                    .map(|suffix| format!("{n}-{suffix}"))
                    .collect()
            }
        }
    }

    /// Whether the forces figures are drawn: the dynamics of a full vibrator.
    pub fn shows_forces(&self) -> bool {
        self.study == Study::Dynamics
            && self
                .members
                .first()
                .is_some_and(|m| m.scenario.vibrator.kind == VibratorKind::Full)
    }

    /// Number of computing steps (one per curve, one for the dynamics), for progress bars.
    pub fn steps(&self) -> usize {
        self.members.len() + usize::from(self.study == Study::Dynamics)
    }
}
