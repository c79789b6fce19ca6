//! The field experiment's figures of a preset that runs the full vibrator: the paper's Fig. 8
//! from the model (docs/model.md#field-records: the amplitude spectra of a_r, a_b and the
//! weighted sum per drive level, divided by the level, as the runs' own record shows them) and
//! Fig. 11a, b (docs/model.md#the-signature-at-depth: the weighted sum and the geophone at the
//! scenario's receiver, each correlated with the pilot).

use crate::dynamics::Sweep;
use crate::error::Result;
use crate::figures::Figure;
use crate::figures::field_spectra_figures;
use crate::figures::signature::{SignatureTrace, signature_chart};
use crate::pipeline::DynamicsRun;
use crate::records::{AnalysisOptions, SyntheticRecordSpec, model_field_spectra};
use crate::scenario::registry::format_number;
use crate::signature::{LevelSignature, far_field_of, level_signature};

use super::plan::Plan;

/// Fig. 8a–c and Fig. 11a, b of the scenario's runs, in the order of the plan's
/// `FIELD_FIGURES`.
pub(super) fn field_figures(
    plan: &Plan,
    dynamics: &DynamicsRun,
    sweep: &Sweep,
) -> Result<Vec<Figure>> {
    let scenario = &plan.members[0].scenario;
    let origin = format!("vibrocontact figures --preset {}", plan.name);
    let spec = SyntheticRecordSpec {
        scenario_name: &scenario.name,
        model_name: dynamics.damped.model.name(),
        origin: &origin,
        sweep,
        plate_mass_kg: scenario.vibrator.plate_mass_kg,
        reaction_mass_kg: scenario.vibrator.reaction_mass_kg,
        full_vibrator: dynamics
            .damped
            .model
            .bodies()
            .is_some_and(|b| b.reaction.is_some()),
        decimation: 1,
    };
    let mut options = AnalysisOptions::new(
        scenario.vibrator.reaction_mass_kg,
        scenario.vibrator.plate_mass_kg,
    );
    options.start_hz = sweep.start_hz();
    options.end_hz = sweep.end_hz();
    options.sweep_duration_s = sweep.duration_s();
    let spectra = model_field_spectra(&dynamics.runs, &spec, &options)?;
    let mut figures: Vec<Figure> = field_spectra_figures(&spectra, &plan.name)
        .into_iter()
        .map(|(_, figure)| figure)
        .collect();
    let far = far_field_of(scenario, &scenario.receiver)?;
    let levels = dynamics
        .runs
        .iter()
        .map(|run| level_signature(run, sweep, &far))
        .collect::<Result<Vec<LevelSignature>>>()?;
    // The geophone's title names its depth; the weighted sum's does not depend on it.
    let at_depth = format!(
        "{} ({} m)",
        plan.name,
        format_number(scenario.receiver.depth_m)
    );
    for (name, trace) in [
        (&plan.name, SignatureTrace::WeightedSum),
        (&at_depth, SignatureTrace::Geophone),
    ] {
        figures.push(signature_chart(name, &levels, trace).to_figure());
    }
    Ok(figures)
}
