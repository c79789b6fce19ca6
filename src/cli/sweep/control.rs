//! The ground-force controller's report of `sweep`, `winkler` and `experiment`
//! (docs/model.md#the-ground-force-controller): one line per level on standard error.

use vibrocontact::dynamics::controller::ControlReport;
use vibrocontact::dynamics::{LevelRun, PhaseReference};

/// Per level on standard error, under ground-force control: when the loop settled, its errors,
/// the time at the actuator limit, and a target it did not reach.
pub fn report_control(runs: &[LevelRun]) {
    let reports: Vec<(f64, &ControlReport)> = runs
        .iter()
        .filter_map(|r| r.control.as_ref().map(|c| (r.level_pct, c)))
        .collect();
    let Some((_, first)) = reports.first() else {
        return;
    };
    let s = &first.spec;
    eprintln!(
        "ground-force control: weighted sum held at level x F_max, phase of the {} locked to the pilot; tau_A {:.0} ms, tau_phi {:.0} ms, actuator limit {:.0} kN; judged over {:.2}-{:.2} s",
        match s.phase_reference {
            PhaseReference::ReactionMass => "reaction mass",
            PhaseReference::WeightedSum => "weighted sum",
        },
        s.amplitude_time_constant_s * 1e3,
        s.phase_time_constant_s * 1e3,
        s.actuator_force_limit_n / 1e3,
        first.judged_from_s,
        first.judged_to_s
    );
    for (level_pct, c) in &reports {
        eprintln!(
            "  {level_pct:>5.1} %  {}; peak actuator amplitude {:.0} kN",
            c.verdict(),
            c.peak_actuator_amplitude_n / 1e3
        );
    }
}
