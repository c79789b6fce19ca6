//! Numerical faults (issue 6), on coarse grids: extreme but valid parameters give finite
//! results for both dynamic models; a solver that does not converge says so with its iteration
//! count; a stiff model is integrated with a shorter step instead of blowing up; a plate that
//! lifts off is reported with the time and the drive level; and no NaN or infinity reaches a
//! CSV, a JSON summary or a preset.

use std::path::Path;

use vibrocontact::contact::{ForceDisplacement, Tolerance, forces_at_displacements};
use vibrocontact::dynamics::{RunOptions, Unit, Winkler};
use vibrocontact::error::Error;
use vibrocontact::monitor::Monitor;
use vibrocontact::pipeline::{
    DriveSettings, DynamicsRun, build_surface, run_dynamics, surface_and_curve,
};
use vibrocontact::scenario::{Damping, ModelKind, Scenario};

mod common;
use common::cli::vibrocontact;

/// The paper reference on a 25 mm grid with three drive levels up to 100 %.
fn coarse(model: ModelKind) -> Scenario {
    let mut s = Scenario::paper_reference();
    s.surface.grid_spacing_m = 0.025;
    s.drive_levels_pct = vec![10.0, 50.0, 100.0];
    s.model.kind = model;
    s
}

fn finite(what: &str, values: &[f64]) -> Result<(), String> {
    match values.iter().position(|v| !v.is_finite()) {
        Some(k) => Err(format!("{what}[{k}] = {}", values[k])),
        None => Ok(()),
    }
}

/// Every number the pipeline hands to a chart, a CSV or a summary is finite.
fn all_finite(curve: &ForceDisplacement, run: &DynamicsRun) -> Result<(), String> {
    finite("curve displacement", curve.displacement_m())?;
    finite("curve force", curve.force_n())?;
    finite("curve contact", curve.contact_fraction())?;
    finite(
        "model",
        &[
            run.damped.model.static_displacement_m(),
            run.damped.damping.value,
        ],
    )?;
    for (r, s) in run.runs.iter().zip(&run.spectra) {
        let level = r.level_pct;
        for (name, series) in [
            ("drive", &r.drive_force_n),
            ("displacement", &r.displacement_m),
            ("velocity", &r.velocity_m_per_s),
            ("acceleration", &r.acceleration_m_per_s2),
            ("contact force", &r.contact_force_n),
            ("transfer frequency", &s.transfer.frequency_hz),
            ("transfer amplitude", &s.transfer.amplitude_m_per_n),
            ("transfer phase", &s.transfer.phase_deg),
            ("window time", &s.window.time_s),
            (
                "window acceleration",
                &s.window.acceleration_per_level_m_per_s2,
            ),
            ("distortion", &s.distortion.total),
        ] {
            finite(&format!("{level} %: {name}"), series)?;
        }
        let d = &r.decoupling;
        finite(
            &format!("{level} %: summary"),
            &[
                s.resonance.frequency_hz,
                s.resonance.peak_amplitude_m_per_n,
                s.distortion.overall,
                s.window.asymmetry,
                d.decoupled_time_s,
                d.max_separation_m,
                d.min_contact_force_n,
                d.first_decoupled_s.unwrap_or(0.0),
                d.first_decoupled_frequency_hz.unwrap_or(0.0),
            ],
        )?;
    }
    Ok(())
}

/// The whole pipeline of `s`, every output checked finite.
fn run_finite(s: &Scenario) -> Result<DynamicsRun, String> {
    s.validate().map_err(|e| format!("invalid: {e}"))?;
    let (_, curve) = surface_and_curve(s, &Monitor::none()).map_err(|e| e.to_string())?;
    let run = run_dynamics(s, &curve.curve, &Monitor::none()).map_err(|e| e.to_string())?;
    all_finite(&curve.curve, &run)?;
    Ok(run)
}

type Edit = fn(&mut Scenario);

/// The extremes of issue 6, each the end of the parameter's range.
const EXTREMES: [(&str, Edit); 9] = [
    ("max height 1 um", |s| s.surface.max_height_m = 1e-6),
    ("max height 50 mm", |s| s.surface.max_height_m = 0.05),
    ("soil G 1 MPa", |s| s.soil.shear_modulus_pa = 1e6),
    ("soil G 100 GPa", |s| s.soil.shear_modulus_pa = 1e11),
    ("soil nu 0", |s| s.soil.poisson_ratio = 0.0),
    ("soil nu 0.5", |s| s.soil.poisson_ratio = 0.5),
    ("static force 1 kN", |s| s.loads.static_force_n = 1e3),
    ("softest: G 1 MPa, 50 mm", |s| {
        s.soil.shear_modulus_pa = 1e6;
        s.surface.max_height_m = 0.05;
    }),
    ("stiffest: G 100 GPa, 1 um", |s| {
        s.soil.shear_modulus_pa = 1e11;
        s.surface.max_height_m = 1e-6;
    }),
];

#[test]
fn extreme_valid_parameters_give_finite_results_for_both_models() {
    for model in [ModelKind::Winkler, ModelKind::SingleSpring] {
        for (name, edit) in EXTREMES {
            let mut s = coarse(model);
            edit(&mut s);
            if let Err(e) = run_finite(&s) {
                panic!("{model:?}, {name}: {e}");
            }
        }
    }
}

#[test]
fn a_stiff_model_is_integrated_with_a_shorter_step() {
    // G = 100 GPa under a nearly flat plate: the Winkler units ring at kilohertz, beyond what
    // the default 0.25 ms step follows (the run went to -inf before the step adapted).
    let mut s = coarse(ModelKind::Winkler);
    s.soil.shear_modulus_pa = 1e11;
    s.surface.max_height_m = 1e-6;
    let run = run_finite(&s).unwrap();
    let requested = DriveSettings::of(&s)
        .unwrap()
        .run
        .step_s(&DriveSettings::of(&s).unwrap().sweep);
    assert!(
        run.runs[0].step_s < 0.5 * requested,
        "{} s",
        run.runs[0].step_s
    );
    // The strong damper the single spring gets when contact cannot be kept does the same.
    let mut spring = coarse(ModelKind::SingleSpring);
    spring.loads.static_force_n = 1e3;
    let run = run_finite(&spring).unwrap();
    assert!(!run.damped.damping.search.unwrap().contact_kept);
    assert!(run.runs[0].step_s < requested);
    // The reference keeps its step.
    let reference = run_finite(&coarse(ModelKind::Winkler)).unwrap();
    assert_eq!(reference.runs[0].step_s, requested);
}

#[test]
fn a_model_too_stiff_for_the_integrator_is_refused_with_an_explanation() {
    let unit = Unit {
        gap_m: 0.0,
        k_contact_n_per_m: 1e16,
        k_ground_n_per_m: 1e16,
        c_ground_ns_per_m: 0.0,
        mass_kg: 1e-3,
    };
    let model = Winkler::new(2200.0, 3e5, &[unit]).unwrap();
    let sweep = DriveSettings::of(&Scenario::paper_reference())
        .unwrap()
        .sweep;
    let message = RunOptions::default()
        .steps_for(&model, &sweep)
        .unwrap_err()
        .to_string();
    assert!(
        message.contains("dynamic model") && message.contains("at most 1024 steps per sample"),
        "{message}"
    );
}

#[test]
fn a_solver_that_does_not_converge_says_so_with_its_iteration_count() {
    let s = coarse(ModelKind::Winkler);
    let surface = build_surface(&s.surface).unwrap();
    let tight = Tolerance {
        max_iterations: 3,
        ..Tolerance::default()
    };
    let Err(error) = forces_at_displacements(&surface, 1e8, &[1e-3], &tight, &Monitor::none())
    else {
        panic!("three iterations are not enough");
    };
    assert!(
        matches!(error, Error::NotConverged { iterations: 3, .. }),
        "{error:?}"
    );
    let message = error.to_string();
    assert!(
        message.contains("did not converge") && message.contains("3 iterations"),
        "{message}"
    );
}

/// Every field of every data row of a CSV is a finite number.
fn csv_all_finite(path: &Path) {
    let text = std::fs::read_to_string(path).unwrap();
    let rows = text.lines().filter(|l| !l.starts_with('#')).skip(1);
    for (k, row) in rows.enumerate() {
        for field in row.split(',') {
            let v: f64 = field
                .parse()
                .unwrap_or_else(|_| panic!("{}: row {k}: '{field}'", path.display()));
            assert!(v.is_finite(), "{}: row {k}: {field}", path.display());
        }
    }
}

/// No number of a JSON summary is missing: serde writes NaN and infinity as null, which is
/// allowed only where a value is optional by design.
fn json_has_no_lost_number(value: &serde_json::Value, key: &str) {
    const OPTIONAL: [&str; 5] = [
        "first_decoupled_s",
        "first_decoupled_frequency_hz",
        "search_level_pct",
        "search",
        "fit",
    ];
    match value {
        serde_json::Value::Null => assert!(OPTIONAL.contains(&key), "{key} is null"),
        serde_json::Value::Array(items) => {
            items.iter().for_each(|v| json_has_no_lost_number(v, key))
        }
        serde_json::Value::Object(map) => {
            map.iter().for_each(|(k, v)| json_has_no_lost_number(v, k))
        }
        _ => {}
    }
}

#[test]
fn lift_off_is_reported_and_no_output_holds_nan_or_infinity() {
    let dir = tempfile::tempdir().unwrap();
    let path = |name: &str| dir.path().join(name);
    let arg = |name: &str| path(name).to_string_lossy().into_owned();
    for (name, edit) in [EXTREMES[6], EXTREMES[8]] {
        for model in ["spring", "winkler"] {
            let mut s = coarse(ModelKind::Winkler);
            edit(&mut s);
            s.model.spring_damping_ns_per_m = Damping::Value(0.0);
            std::fs::write(path("p.ron"), s.to_ron()).unwrap();
            let out = vibrocontact(&[
                "--force",
                "sweep",
                "--preset",
                &arg("p.ron"),
                "--model",
                model,
                "--out",
                &arg("transfer.csv"),
                "--summary",
                &arg("summary.json"),
                "--timeseries",
                &arg("ts.csv"),
                "--record-out",
                &arg("record.csv"),
            ]);
            let err = String::from_utf8_lossy(&out.stderr);
            assert!(out.status.success(), "{name}, {model}: {err}");
            for csv in ["transfer.csv", "ts.csv", "record.csv"] {
                csv_all_finite(&path(csv));
            }
            let summary: serde_json::Value =
                serde_json::from_str(&std::fs::read_to_string(path("summary.json")).unwrap())
                    .unwrap();
            json_has_no_lost_number(&summary, "");
            if name == "static force 1 kN" && model == "spring" {
                // Undamped on a 1 kN hold-down the plate flies at every level: each level's
                // line says when it first lost contact, and the summary too.
                let lines: Vec<&str> = err.lines().filter(|l| l.contains(" %  ")).collect();
                assert_eq!(lines.len(), 3, "{err}");
                for (line, level) in lines.iter().zip(["10.0 %", "50.0 %", "100.0 %"]) {
                    assert!(
                        line.contains(level)
                            && line.contains("decoupled")
                            && line.contains("from t = "),
                        "{line}"
                    );
                }
                let first = &summary["levels"][2]["decoupling"]["first_decoupled_s"];
                assert!(first.as_f64().is_some_and(f64::is_finite), "{summary}");
            }
        }
    }
}
