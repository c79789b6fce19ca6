//! Every parameter of the registry at each end of its range, set three ways: through the
//! registry (`set_display_value`, `check_si`), through a preset file, and through the command
//! line (`vibrocontact preset show FILE --set KEY=VALUE`, which validates without computing).
//! All three accept the ends and refuse a value just outside them with the registry's message
//! (`KEY = VALUE is not valid: expected RANGE`); the command line and the file only add where
//! the error came from.
//!
//! Choices: the ends are the first and the last option, and "outside" is a name that is not
//! an option. Documented exceptions, each asserted as it is:
//! - a choice outside its options cannot be written in a preset file except as an unknown
//!   name, which the RON schema itself refuses (tests/scenario.rs); the file is not tried;
//! - `surface.grid_spacing_m` below the registry's 1 mm (the explorer's finest grid) is
//!   refused by the explorer's setter but accepted by `check_si`, a preset and the command
//!   line, where a finer grid is refused only when it would not fit in memory;
//! - `surface.seed` below 0 cannot be written in a preset (the field is unsigned: a RON
//!   error); the command line refuses it with the registry's message.

mod common;

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use common::cli::{stderr, stdout, vibrocontact};
use vibrocontact::scenario::Scenario;
use vibrocontact::scenario::registry::{GRID_SPACING_KEY, ParamKind, ParamSpec, find, registry};

const SEED_KEY: &str = "surface.seed";

/// One end of a range, or just beyond it.
#[derive(Debug, Clone, Copy)]
enum Probe {
    /// The end itself: must be accepted.
    End(f64),
    /// Just outside the end: must be refused.
    Beyond(f64),
}

/// The ends of `spec`'s range and the values just beyond them, in display units: ±1 for
/// whole numbers, 1e-6 of the end (or of the span) for real numbers.
fn probes(spec: &ParamSpec) -> Vec<Probe> {
    let step = |end: f64| match spec.kind {
        ParamKind::Continuous => 1e-6 * end.abs().max(spec.max - spec.min),
        _ => 1.0,
    };
    vec![
        Probe::End(spec.min),
        Probe::End(spec.max),
        Probe::Beyond(spec.min - step(spec.min)),
        Probe::Beyond(spec.max + step(spec.max)),
    ]
}

/// The paper reference with room for every end: the sweep widened to its ranges (so that
/// f1 < f2 and τ ≤ T/2 hold at every end of each) and a height-map path (so that the last
/// surface kind, imported, is complete; validation does not read the file).
fn wide_reference() -> Scenario {
    let mut s = Scenario::paper_reference();
    s.surface.imported_path = Some(PathBuf::from("height-map.npy"));
    for (key, at_max) in [
        ("sweep.start_hz", false),
        ("sweep.end_hz", true),
        ("sweep.duration_s", true),
        ("sweep.taper_s", false),
    ] {
        let spec = find(key).unwrap();
        let end = if at_max { spec.max } else { spec.min };
        spec.set_display_value(&mut s, end).unwrap();
    }
    s.validate().unwrap();
    s
}

/// A valid scenario in which `spec` applies: the wide reference with at most two choices
/// changed (e.g. the power-law surface, or the single spring with a given damping).
fn base_for(spec: &ParamSpec) -> Scenario {
    let wide = wide_reference();
    let choices: Vec<(&ParamSpec, f64)> = registry()
        .iter()
        .filter_map(|p| match p.kind {
            ParamKind::Choice(options) => Some((p, options.len())),
            _ => None,
        })
        .flat_map(|(p, n)| (0..n).map(move |i| (p, i as f64)))
        .collect();
    let mut candidates = vec![wide.clone()];
    for &(first, a) in &choices {
        for &(second, b) in &choices {
            let mut s = wide.clone();
            first.set_display_value(&mut s, a).unwrap();
            if second.key != first.key {
                second.set_display_value(&mut s, b).unwrap();
            }
            candidates.push(s);
        }
    }
    candidates
        .into_iter()
        .find(|s| spec.applies(s) && s.validate().is_ok())
        .unwrap_or_else(|| panic!("{}: no scenario in which it applies", spec.key))
}

/// The value as the command line and the preset file write it: a choice by its name, a whole
/// number plainly, a real number in SI.
fn value_text(spec: &ParamSpec, display: f64) -> String {
    match spec.kind {
        ParamKind::Choice(options) => options[display as usize].to_string(),
        ParamKind::Integer => format!("{}", (display * spec.scale) as i128),
        ParamKind::Continuous => format!("{:?}", display * spec.scale),
    }
}

/// The registry's message for a value outside the range (a choice: its range in words).
fn registry_message(spec: &ParamSpec, display: f64) -> String {
    match spec.kind {
        ParamKind::Choice(_) => spec.range_text(),
        _ => spec.check_si(display * spec.scale).unwrap_err().to_string(),
    }
}

/// (a) Through the registry: the end is set and reads back; beyond it both setters refuse
/// with the value and the range.
fn through_registry(spec: &ParamSpec, base: &Scenario, probe: Probe) {
    let mut s = base.clone();
    match probe {
        Probe::End(v) => {
            spec.set_display_value(&mut s, v)
                .unwrap_or_else(|e| panic!("{}: end {v} refused: {e}", spec.key));
            assert_eq!(spec.display_value(&s), v, "{}", spec.key);
            if !matches!(spec.kind, ParamKind::Choice(_)) {
                spec.check_si(v * spec.scale).unwrap();
            }
        }
        Probe::Beyond(v) => {
            let err = spec.set_display_value(&mut s, v).unwrap_err().to_string();
            assert!(err.contains(&spec.range_text()), "{}: {err}", spec.key);
            assert_eq!(
                s, *base,
                "{}: a refused value changed the scenario",
                spec.key
            );
            if spec.key == GRID_SPACING_KEY && v < spec.min {
                spec.check_si(v * spec.scale).unwrap();
            } else if !matches!(spec.kind, ParamKind::Choice(_)) {
                let err = spec.check_si(v * spec.scale).unwrap_err().to_string();
                assert!(err.starts_with(spec.key), "{err}");
                let range = match spec.key {
                    GRID_SPACING_KEY => format!("above 0 and at most {} {}", spec.max, spec.unit),
                    _ => spec.range_text(),
                };
                assert!(err.contains(&range), "{}: {err}", spec.key);
            }
        }
    }
}

/// The base written as a preset with this parameter's field set to `text` (the value in SI).
/// The field is found through the data: the one leaf that differs between the base set to the
/// two ends of the range; the base is written with the field at one end, so that an optional
/// field the base leaves out is in the text to be replaced.
fn preset_with(spec: &ParamSpec, base: &Scenario, text: &str) -> String {
    let at = |end: f64| {
        let mut s = base.clone();
        spec.set_display_value(&mut s, end).unwrap();
        s
    };
    let json = |s: &Scenario| serde_json::to_value(s).unwrap();
    let path = differing_leaf(&json(&at(spec.min)), &json(&at(spec.max)), Vec::new())
        .unwrap_or_else(|| panic!("{}: no field differs between its ends", spec.key));
    replace_field(&at(spec.min).to_ron(), &path, text)
}

/// The path of the single leaf where `a` and `b` differ.
fn differing_leaf(
    a: &serde_json::Value,
    b: &serde_json::Value,
    path: Vec<String>,
) -> Option<Vec<String>> {
    match (a, b) {
        (serde_json::Value::Object(x), serde_json::Value::Object(y)) => {
            x.iter().find_map(|(k, v)| {
                let mut deeper = path.clone();
                deeper.push(k.clone());
                match y.get(k) {
                    Some(w) => differing_leaf(v, w, deeper),
                    // An optional field written at one end only (the other end is its default).
                    None => Some(deeper),
                }
            })
        }
        _ if a != b => Some(path),
        _ => None,
    }
}

/// The RON text with the field at `path` (section, field and, for a damping, `Value`)
/// replaced by `text` (inside `Some(…)` for an optional field).
fn replace_field(ron: &str, path: &[String], text: &str) -> String {
    let section = ron
        .find(&format!("\n    {}: (", path[0]))
        .unwrap_or_else(|| panic!("section {} in:\n{ron}", path[0]));
    let field = section
        + ron[section..]
            .find(&format!("\n        {}: ", path[1]))
            .unwrap_or_else(|| panic!("field {path:?} in:\n{ron}"));
    let value_start = ron[field..].find(": ").unwrap() + field + 2;
    let value_end = ron[value_start..].find(",\n").unwrap() + value_start;
    let replacement = match path.get(2).map(String::as_str) {
        Some("Value") => format!("Value({text})"),
        _ if ron[value_start..].starts_with("Some(") => format!("Some({text})"),
        _ => text.to_string(),
    };
    format!("{}{replacement}{}", &ron[..value_start], &ron[value_end..])
}

/// (b) Through a preset file: the end loads and reads back; beyond it the file is refused
/// with the registry's message.
fn through_preset(spec: &ParamSpec, base: &Scenario, probe: Probe, dir: &Path) {
    let file = dir.join(format!("{}.ron", spec.key));
    match probe {
        Probe::End(v) => {
            let mut s = base.clone();
            spec.set_display_value(&mut s, v).unwrap();
            std::fs::write(&file, s.to_ron()).unwrap();
            let loaded = Scenario::load(&file)
                .unwrap_or_else(|e| panic!("{}: end {v} refused in a preset: {e}", spec.key));
            assert_eq!(spec.display_value(&loaded), v, "{}", spec.key);
        }
        Probe::Beyond(_) if matches!(spec.kind, ParamKind::Choice(_)) => {}
        Probe::Beyond(v) => {
            std::fs::write(&file, preset_with(spec, base, &value_text(spec, v))).unwrap();
            let result = Scenario::load(&file);
            if spec.key == GRID_SPACING_KEY && v < spec.min {
                result.unwrap_or_else(|e| panic!("a finer grid is refused: {e}"));
                return;
            }
            let err = result
                .map(|_| ())
                .expect_err(&format!("{}: {v} accepted in a preset", spec.key))
                .to_string();
            assert!(err.contains(&file.display().to_string()), "{err}");
            if !(spec.key == SEED_KEY && v < 0.0) {
                let expected = registry_message(spec, v);
                assert!(
                    err.contains(&expected),
                    "{}:\n{err}\nlacks\n{expected}",
                    spec.key
                );
            }
        }
    }
}

/// (c) Through the command line: `preset show FILE --set KEY=VALUE` prints the end as a
/// preset; beyond it the command fails with the registry's message.
fn through_command_line(spec: &ParamSpec, base: &Scenario, probe: Probe, dir: &Path) {
    let file = dir.join("base.ron");
    std::fs::write(&file, base.to_ron()).unwrap();
    let set = |text: &str| {
        vibrocontact(&[
            "preset",
            "show",
            file.to_str().unwrap(),
            "--set",
            &format!("{}={text}", spec.key),
        ])
    };
    match probe {
        Probe::End(v) => {
            let out = set(&value_text(spec, v));
            assert!(
                out.status.success(),
                "{}: end {v}: {}",
                spec.key,
                stderr(&out)
            );
            let printed = Scenario::from_ron(&stdout(&out), Path::new("printed.ron")).unwrap();
            assert_eq!(spec.display_value(&printed), v, "{}", spec.key);
        }
        Probe::Beyond(v) => {
            let text = match spec.kind {
                ParamKind::Choice(_) => "no-such-option".to_string(),
                _ => value_text(spec, v),
            };
            let out = set(&text);
            let err = stderr(&out);
            if spec.key == GRID_SPACING_KEY && v < spec.min {
                assert!(out.status.success(), "a finer grid is refused: {err}");
                return;
            }
            assert!(!out.status.success(), "{}: {text} accepted", spec.key);
            assert!(err.contains("--set") && !err.contains("panicked"), "{err}");
            let expected = registry_message(spec, v);
            assert!(
                err.contains(&expected),
                "{}:\n{err}\nlacks\n{expected}",
                spec.key
            );
        }
    }
}

#[test]
fn every_parameter_accepts_its_ends_and_refuses_beyond_them_everywhere_alike() {
    let dir = tempfile::tempdir().unwrap();
    let mut checked = BTreeSet::new();
    for spec in registry() {
        let base = base_for(spec);
        for probe in probes(spec) {
            through_registry(spec, &base, probe);
            through_preset(spec, &base, probe, dir.path());
            through_command_line(spec, &base, probe, dir.path());
        }
        checked.insert(spec.key);
    }
    assert_eq!(checked.len(), registry().len());
}

#[test]
fn the_physics_ranges_are_the_registrys() {
    use vibrocontact::dynamics::sweep::{
        DAMPING_SEARCH_LEVEL_RANGE_PCT, DURATION_S_RANGE, END_HZ_RANGE, START_HZ_RANGE,
    };
    use vibrocontact::dynamics::winkler::UNIT_STIFFNESS_FRACTION_RANGE;
    use vibrocontact::dynamics::{PLATE_MASS_RANGE_KG, STEPS_PER_SAMPLE_RANGE};
    use vibrocontact::material::POISSON_RATIO_RANGE;
    let shown = |key: &str| {
        let spec = find(key).unwrap();
        [spec.min * spec.scale, spec.max * spec.scale]
    };
    assert_eq!(shown("sweep.start_hz"), START_HZ_RANGE);
    assert_eq!(shown("sweep.end_hz"), END_HZ_RANGE);
    assert_eq!(shown("sweep.duration_s"), DURATION_S_RANGE);
    assert_eq!(shown("vibrator.plate_mass_kg"), PLATE_MASS_RANGE_KG);
    assert_eq!(
        shown("model.unit_stiffness_fraction"),
        UNIT_STIFFNESS_FRACTION_RANGE
    );
    assert_eq!(shown("soil.poisson_ratio"), POISSON_RATIO_RANGE);
    assert_eq!(
        shown("model.damping_search_level_pct"),
        DAMPING_SEARCH_LEVEL_RANGE_PCT
    );
    assert_eq!(
        shown("model.integration_steps_per_sample"),
        STEPS_PER_SAMPLE_RANGE.map(|n| n as f64)
    );
}

#[test]
fn the_winkler_fit_refuses_the_unit_fractions_the_registry_refuses() {
    let spec = find("model.unit_stiffness_fraction").unwrap();
    let curve = common::line(2e8);
    let fit = |fraction: f64| {
        vibrocontact::dynamics::winkler::fit_units(
            &curve,
            &vibrocontact::dynamics::WinklerFitOptions::new(fraction, 3.0, 2200.0, 320e3, 275e3),
        )
    };
    for beyond in [spec.min * (1.0 - 1e-6), spec.max * (1.0 + 1e-6)] {
        let err = fit(beyond).unwrap_err().to_string();
        assert!(
            err.contains(spec.key) && err.contains(&format!("[{}, {}]", spec.min, spec.max)),
            "{err}"
        );
    }
    fit(spec.max).unwrap();
}

#[test]
fn winkler_checks_the_scenario_it_switches_to() {
    let mut s = Scenario::paper_reference();
    find("model.kind")
        .unwrap()
        .set_from_text(&mut s, "single spring")
        .unwrap();
    // Outside the Winkler range, but valid on the single spring, where it does not apply.
    s.model.contact_to_ground_stiffness_ratio = 500.0;
    s.validate().unwrap();
    let dir = tempfile::tempdir().unwrap();
    let preset = dir.path().join("spring.ron");
    std::fs::write(&preset, s.to_ron()).unwrap();
    let out = vibrocontact(&[
        "winkler",
        "--preset",
        preset.to_str().unwrap(),
        "--out",
        dir.path().join("units.csv").to_str().unwrap(),
    ]);
    let err = stderr(&out);
    assert!(
        !out.status.success(),
        "the Winkler fit ran with kc:kg = 500"
    );
    assert!(
        err.contains("model.contact_to_ground_stiffness_ratio = 500") && err.contains("0.1 to 100"),
        "{err}"
    );
}
