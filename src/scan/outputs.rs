//! The outputs of one scenario: its curve points and, per drive level, its resonance,
//! decoupling and distortion, computed through the staged [`Pipeline`] so that scenarios that
//! share a curve (or a damped model) solve it once.

use crate::dynamics::Decoupling;
use crate::error::Result;
use crate::monitor::Monitor;
use crate::pipeline::{DynamicsRequest, LevelSummary, Pipeline, StagedSummaries};
use crate::scenario::Scenario;
use crate::scenario::registry::format_number;
use crate::spectra::SpectraOptions;

use super::plan::Outputs;
use crate::error::number_text;

/// One output cell.
#[derive(Debug, Clone, PartialEq)]
pub enum Cell {
    /// A number (in the unit its column names), written in full (shortest round trip), with
    /// an exponent where plain digits would run long.
    Number(f64),
    /// A yes/no.
    Flag(bool),
    /// Not applicable to this scenario (e.g. the spring damping of a Winkler model).
    Empty,
}

impl std::fmt::Display for Cell {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Cell::Number(v) => write!(f, "{}", number_text(*v)),
            Cell::Flag(b) => write!(f, "{b}"),
            Cell::Empty => Ok(()),
        }
    }
}

/// The per-level column names of `quantity` (e.g. `resonance_hz_10pct`).
fn level_column(quantity: &str, level_pct: f64) -> String {
    format!("{quantity}_{}pct", format_number(level_pct))
}

/// The quantities written per drive level for `outputs`, in order.
fn level_quantities(outputs: &Outputs) -> Vec<&'static str> {
    let mut q = Vec::new();
    if outputs.resonance {
        q.extend(["resonance_hz", "peak_m_per_n", "resonance_at_band_edge"]);
    }
    if outputs.decoupling {
        q.extend(["decoupled_s", "max_separation_m", "min_contact_force_n"]);
    }
    if outputs.distortion {
        q.push("distortion");
    }
    q
}

/// The output columns of `outputs` at `levels_pct`, in the order [`evaluate`] fills them.
pub fn output_columns(outputs: &Outputs, levels_pct: &[f64]) -> Vec<String> {
    let mut columns: Vec<String> = outputs
        .forces_at_displacements_m
        .iter()
        .map(|d| format!("force_n_at_{}_m", number_text(*d)))
        .chain(
            outputs
                .displacements_at_forces_n
                .iter()
                .map(|f| format!("displacement_m_at_{}_n", number_text(*f))),
        )
        .collect();
    if outputs.model {
        columns.extend(
            [
                "units",
                DAMPING_COLUMNS[0],
                DAMPING_COLUMNS[1],
                DAMPING_COLUMNS[2],
                "system_damping_ratio",
                "damping_automatic",
                "contact_kept",
            ]
            .map(String::from),
        );
    }
    let quantities = level_quantities(outputs);
    for &level in levels_pct {
        columns.extend(quantities.iter().map(|q| level_column(q, level)));
    }
    columns
}

/// The output cells of `scenario`, in the order of [`output_columns`].
pub fn evaluate(
    pipeline: &mut Pipeline,
    scenario: &Scenario,
    outputs: &Outputs,
    monitor: &Monitor,
) -> Result<Vec<Cell>> {
    let curve = pipeline.curve(scenario, monitor)?;
    let c = &curve.run.curve;
    let mut cells: Vec<Cell> = outputs
        .forces_at_displacements_m
        .iter()
        .map(|&d| Cell::Number(c.force_at(d)))
        .chain(
            outputs
                .displacements_at_forces_n
                .iter()
                .map(|&f| Cell::Number(c.displacement_at(f))),
        )
        .collect();
    if !outputs.needs_dynamics() {
        return Ok(cells);
    }
    let request = DynamicsRequest::of(scenario);
    let staged = pipeline.summaries(&request, &SpectraOptions::default(), monitor)?;
    if outputs.model {
        cells.extend(model_cells(&staged));
    }
    for level in &staged.levels {
        cells.extend(level_cells(outputs, level));
    }
    Ok(cells)
}

/// The columns of the damping as run, named as the damping report's `quantity`.
const DAMPING_COLUMNS: [&str; 3] = [
    "ground_damping_ratio",
    "spring_damping_ns_per_m",
    "radiation_dashpot_ns_per_m",
];

/// Unit count, damping as run (in the column of the quantity the damping report names), the
/// system damping ratio and, for an automatic damping, whether contact was kept.
fn model_cells(staged: &StagedSummaries) -> [Cell; 7] {
    let damping = &staged.damped.damping;
    let in_column = |column: &str| {
        if damping.quantity == column {
            Cell::Number(damping.value)
        } else {
            Cell::Empty
        }
    };
    let kept = damping
        .search
        .as_ref()
        .map_or(Cell::Empty, |s| Cell::Flag(s.contact_kept));
    [
        Cell::Number(staged.damped.model.unit_count() as f64),
        in_column(DAMPING_COLUMNS[0]),
        in_column(DAMPING_COLUMNS[1]),
        in_column(DAMPING_COLUMNS[2]),
        Cell::Number(damping.system_damping_ratio),
        Cell::Flag(damping.automatic),
        kept,
    ]
}

/// The per-level cells of one level, in the order of [`level_quantities`].
fn level_cells(outputs: &Outputs, level: &LevelSummary) -> Vec<Cell> {
    let r = &level.spectra.resonance;
    let d: &Decoupling = &level.decoupling;
    let mut cells = Vec::new();
    if outputs.resonance {
        cells.extend([
            Cell::Number(r.frequency_hz),
            Cell::Number(r.peak_amplitude_m_per_n),
            Cell::Flag(r.at_band_edge),
        ]);
    }
    if outputs.decoupling {
        cells.extend([
            Cell::Number(d.decoupled_time_s),
            Cell::Number(d.max_separation_m),
            Cell::Number(d.min_contact_force_n),
        ]);
    }
    if outputs.distortion {
        cells.push(Cell::Number(level.spectra.distortion.overall));
    }
    cells
}
