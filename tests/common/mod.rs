//! Shared fixtures of the integration tests.

#![allow(dead_code)]

pub mod cli;
pub mod contact;

use std::sync::OnceLock;

use vibrocontact::contact::ForceDisplacement;
use vibrocontact::dynamics::Sweep;
use vibrocontact::monitor::Monitor;
use vibrocontact::pipeline::surface_and_curve;
use vibrocontact::scenario::Scenario;

/// The quasistatic curve of the shipped paper-reference preset (5 mm grid), solved once per
/// test binary.
pub fn paper_curve() -> &'static ForceDisplacement {
    static CURVE: OnceLock<ForceDisplacement> = OnceLock::new();
    CURVE.get_or_init(|| {
        surface_and_curve(&Scenario::paper_reference(), &Monitor::none())
            .expect("the paper-reference curve solves")
            .1
            .curve
    })
}

/// A straight-line curve F = k d through three points.
pub fn line(stiffness_n_per_m: f64) -> ForceDisplacement {
    ForceDisplacement::new(
        vec![0.0, 1e-3, 2e-3],
        vec![0.0, stiffness_n_per_m * 1e-3, stiffness_n_per_m * 2e-3],
        vec![],
    )
    .expect("a valid line")
}

/// The paper's sweep, as the paper-reference scenario sets it: 8-80 Hz in 12 s, 0.25 s tapers,
/// 1 s tail, 2 kHz.
pub fn paper_sweep() -> Sweep {
    Sweep::new(&Scenario::paper_reference().sweep).unwrap()
}
