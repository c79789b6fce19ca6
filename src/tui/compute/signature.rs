//! The Signature and Field spectra views' data (docs/model.md#the-signature-at-depth,
//! docs/model.md#field-records), made in the worker after the level runs: both need a run's
//! time series (the weighted sum and the force into the ground; both accelerations), which the
//! level summaries drop. So each level's pair is cached by its run and the receiver's far
//! field, and a run is only looked up again (kept by the pipeline for the last passes, or run
//! again) when the pair is missing.

use std::sync::Arc;

use rayon::prelude::*;
use vibrocontact::dynamics::LevelRun;
use vibrocontact::error::Result;
use vibrocontact::monitor::Monitor;
use vibrocontact::pipeline::{DampedModel, DriveSettings, DynamicsRequest, LevelKey, Recent};
use vibrocontact::records::{AnalysisOptions, SyntheticRecordSpec, model_field_spectra};
use vibrocontact::scenario::Scenario;
use vibrocontact::signature::{FarField, LevelSignature, far_field_of, level_signature};
use vibrocontact::spectra::SpectraOptions;

use super::field_spectra::level_field_view;
use crate::tui::results::{LevelFieldView, Signatures};

/// What one level's views depend on: its run and the receiver's response.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct RunViewKey {
    level: LevelKey,
    far_field: FarField,
}

/// One level's signature and Fig. 8.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct RunViews {
    signature: LevelSignature,
    field: LevelFieldView,
}

/// The cache of [`RunViews`].
pub(super) type RunViewCache = Recent<RunViewKey, Arc<RunViews>>;

/// Where the record of the explorer's runs says it comes from.
const ORIGIN: &str = "vibrocontact tui";

impl super::RequestRun<'_> {
    /// The Signature and Field spectra views of the pass at `label` (after its level runs),
    /// sent when ready; timed as `signature (<label>)`.
    pub(super) fn run_views_pass(
        &mut self,
        s: &Scenario,
        levels: &[f64],
        label: &str,
    ) -> Result<()> {
        self.checkpoint()?;
        let (cache, monitor) = (&mut *self.cache, self.monitor);
        let (signatures, fields) = self.phases.timed(&format!("signature ({label})"), || {
            run_views(
                s,
                levels,
                &mut cache.pipeline,
                &mut cache.run_views,
                monitor,
            )
        })?;
        self.results.signatures = Some(signatures);
        self.results.field_spectra = fields;
        self.publish();
        Ok(())
    }
}

/// The signatures and Fig. 8 of `s`'s `levels`: cached pairs reused, the missing ones made (in
/// parallel) from their runs, which `pipeline` keeps from the level stage or runs again.
pub(super) fn run_views(
    s: &Scenario,
    levels: &[f64],
    pipeline: &mut vibrocontact::pipeline::Pipeline,
    cache: &mut RunViewCache,
    monitor: &Monitor,
) -> Result<(Signatures, Vec<LevelFieldView>)> {
    let far_field = far_field_of(s, &s.receiver)?;
    let (_, damped, damp_key) = pipeline.damped(&DynamicsRequest::of(s), monitor)?;
    let keys: Vec<RunViewKey> = levels
        .iter()
        .map(|&level_pct| RunViewKey {
            level: LevelKey {
                damp: damp_key.clone(),
                level_pct,
            },
            far_field,
        })
        .collect();
    let views = cache.get_many_or_try(&keys, |missing| {
        let missing_levels: Vec<f64> = missing.iter().map(|&k| levels[k]).collect();
        let request = DynamicsRequest::of(s).at_levels(&missing_levels);
        let staged = pipeline.dynamics(&request, &SpectraOptions::default(), monitor)?;
        staged
            .runs
            .par_iter()
            .map(|run| views_of(run, s, &damped, &staged.settings, &far_field).map(Arc::new))
            .collect()
    })?;
    let signatures = Signatures {
        far_field,
        levels: views.iter().map(|v| v.signature.clone()).collect(),
    };
    Ok((signatures, views.iter().map(|v| v.field.clone()).collect()))
}

/// One run's signature on the scenario's sweep and its Fig. 8 as its record would show it.
fn views_of(
    run: &LevelRun,
    s: &Scenario,
    damped: &DampedModel,
    settings: &DriveSettings,
    far_field: &FarField,
) -> Result<RunViews> {
    let signature = level_signature(run, &settings.sweep, far_field)?;
    let v = &s.vibrator;
    let spec = SyntheticRecordSpec {
        scenario_name: &s.name,
        model_name: damped.model.name(),
        origin: ORIGIN,
        sweep: &settings.sweep,
        plate_mass_kg: v.plate_mass_kg,
        reaction_mass_kg: v.reaction_mass_kg,
        full_vibrator: damped.model.bodies().is_some_and(|b| b.reaction.is_some()),
        decimation: 1,
    };
    let options = AnalysisOptions {
        start_hz: s.sweep.start_hz,
        end_hz: s.sweep.end_hz,
        sweep_duration_s: s.sweep.duration_s,
        ..AnalysisOptions::new(v.reaction_mass_kg, v.plate_mass_kg)
    };
    let spectra = model_field_spectra(std::slice::from_ref(run), &spec, &options)?;
    let field = spectra
        .into_iter()
        .next()
        .map(level_field_view)
        .ok_or_else(|| {
            vibrocontact::error::Error::invalid("Fig. 8 of a run", 0, "one level's spectra")
        })?;
    Ok(RunViews { signature, field })
}
