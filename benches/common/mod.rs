//! Set-up shared by the dynamics benches.

use vibrocontact::contact::ForceDisplacement;
use vibrocontact::monitor::Monitor;
use vibrocontact::pipeline::{DampedModel, DampingRule, DriveSettings, damp_model, fit_model};
use vibrocontact::scenario::Scenario;

/// The scenario's drive settings and its model fitted to `curve` and damped by its rule: the
/// stages before the level runs.
pub fn damped_model(
    scenario: &Scenario,
    curve: &ForceDisplacement,
) -> (DriveSettings, DampedModel) {
    let settings = DriveSettings::of(scenario).expect("settings");
    let fitted = fit_model(scenario, curve).expect("fit");
    let damped = damp_model(
        &fitted,
        DampingRule::of(scenario),
        &settings,
        &Monitor::none(),
    )
    .expect("damping");
    (settings, damped)
}
