//! The adjustable parameters of a scenario, described once for every front end: what each is
//! physically, its display unit, valid range and nudge step, and how to read and write it on
//! the plain data ([`super::data`]). The second layer of `scenario`: it knows the data, nothing
//! of validation or presets. `spec` says what a parameter is, `table` lists them.
//!
//! The terminal explorer lists these as sliders; values are shown and typed in display units
//! (mm, MPa, kN, Hz) and stored in SI.

mod control_table;
mod receiver_table;
mod spec;
mod table;
mod vibrator_table;

use std::sync::LazyLock;

use control_table::CONTROL_PARAMS;
use receiver_table::RECEIVER_PARAMS;
pub use spec::{GRID_SPACING_KEY, ParamKind, ParamSpec, format_number};
use table::REGISTRY;
use vibrator_table::{DAMPING_CHOICE_PARAMS, GROUND_PARAMS, VIBRATOR_PARAMS};

/// The whole table: the paper's parameters with the ground's and the full vibrator's spliced
/// in after the parameter each follows, and the receiver's at the end.
static ALL: LazyLock<Vec<ParamSpec>> = LazyLock::new(|| {
    let mut all = Vec::with_capacity(REGISTRY.len() + 16);
    for p in REGISTRY {
        all.push(*p);
        let after: &[ParamSpec] = match p.key {
            "soil.poisson_ratio" => GROUND_PARAMS,
            "model.kind" => DAMPING_CHOICE_PARAMS,
            "vibrator.plate_mass_kg" => VIBRATOR_PARAMS,
            _ => &[],
        };
        all.extend_from_slice(after);
        if p.key == "vibrator.plate_mass_kg" {
            all.extend_from_slice(CONTROL_PARAMS);
        }
    }
    all.extend_from_slice(RECEIVER_PARAMS);
    all
});

/// Every adjustable parameter, in display order.
pub fn registry() -> &'static [ParamSpec] {
    &ALL
}

/// The parameter with this key.
pub fn find(key: &str) -> Option<&'static ParamSpec> {
    ALL.iter().find(|p| p.key == key)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::{ModelKind, Scenario, SurfaceKind};

    #[test]
    fn a_damping_search_level_set_to_the_default_follows_the_model_kind() {
        let level = find("model.damping_search_level_pct").unwrap();
        let kind = find("model.kind").unwrap();
        let mut s = Scenario::paper_reference();
        assert_eq!(s.model.kind, ModelKind::Winkler);
        level.set_display_value(&mut s, 70.0).unwrap();
        assert_eq!(s.model.damping_search_level_pct, Some(70.0));
        level.set_display_value(&mut s, 90.0).unwrap();
        assert_eq!(s.model.damping_search_level_pct, None);
        kind.set_from_text(&mut s, "single spring").unwrap();
        assert_eq!(level.display_value(&s), 100.0);
    }

    #[test]
    fn every_parameter_reads_back_what_it_writes_and_the_preset_is_in_range() {
        let base = Scenario::paper_reference();
        for p in registry() {
            let v = p.display_value(&base);
            assert!(
                v >= p.min && v <= p.max,
                "{}: {v} outside [{}, {}]",
                p.key,
                p.min,
                p.max
            );
            let mut s = base.clone();
            let target = match p.kind {
                ParamKind::Continuous => 0.5 * (p.min + p.max),
                _ => p.max,
            };
            p.set_display_value(&mut s, target).unwrap();
            assert!(
                (p.display_value(&s) - target).abs() <= 1e-9 * target.abs().max(1.0),
                "{}",
                p.key
            );
        }
    }

    #[test]
    fn out_of_range_and_garbage_are_refused_and_leave_the_value() {
        let p = find("surface.max_height_m").unwrap();
        let mut s = Scenario::paper_reference();
        let err = p.set_from_text(&mut s, "60").unwrap_err().to_string();
        assert!(
            err.contains("max height") && err.contains("0.001 to 50 mm"),
            "{err}"
        );
        assert!(p.set_from_text(&mut s, "abc").is_err());
        assert!(p.set_from_text(&mut s, "nan").is_err());
        assert_eq!(s.surface.max_height_m, 1e-3);
        p.set_from_text(&mut s, " 2.5 ").unwrap();
        assert!((s.surface.max_height_m - 2.5e-3).abs() < 1e-15);
    }

    #[test]
    fn nudges_step_and_stop_at_the_range() {
        let p = find("soil.poisson_ratio").unwrap();
        let mut s = Scenario::paper_reference();
        p.nudge(&mut s, 1.0);
        assert!((s.soil.poisson_ratio - 0.46).abs() < 1e-12);
        p.nudge(&mut s, 100.0);
        assert_eq!(s.soil.poisson_ratio, 0.5);
        let kind = find("surface.kind").unwrap();
        kind.nudge(&mut s, 1.0);
        assert_eq!(s.surface.kind, SurfaceKind::Flat);
        kind.nudge(&mut s, -1.0);
        kind.nudge(&mut s, -1.0);
        kind.nudge(&mut s, -1.0);
        assert_eq!(s.surface.kind, SurfaceKind::ProfileA);
        kind.nudge(&mut s, -1.0);
        assert_eq!(s.surface.kind, SurfaceKind::Imported);
    }

    #[test]
    fn choices_accept_names() {
        let p = find("model.kind").unwrap();
        let mut s = Scenario::paper_reference();
        p.set_from_text(&mut s, "single spring").unwrap();
        assert_eq!(s.model.kind, ModelKind::SingleSpring);
        assert_eq!(p.format_value(&s), "single spring");
    }

    #[test]
    fn numbers_are_formatted_tidily() {
        assert_eq!(format_number(1.0), "1");
        assert_eq!(format_number(0.45), "0.45");
        assert_eq!(format_number(320.0), "320");
        assert_eq!(format_number(2.2), "2.2");
        assert_eq!(format_number(100_000.0), "100000");
    }
}
