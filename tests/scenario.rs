//! The scenario schema and the shipped presets.

use std::path::Path;

use vibrocontact::scenario::{PAPER_REFERENCE_RON, Scenario, SurfaceKind};

#[test]
fn the_shipped_default_is_the_paper_reference() {
    let from_file = Scenario::load(Path::new("presets/paper-reference.ron")).unwrap();
    assert_eq!(from_file, Scenario::paper_reference());
    assert_eq!(
        std::fs::read_to_string("presets/paper-reference.ron").unwrap(),
        PAPER_REFERENCE_RON
    );
    let s = &from_file;
    assert_eq!(s.version, 1);
    assert_eq!(s.surface.kind, SurfaceKind::ProfileC);
    assert_eq!((s.surface.seed, s.surface.max_height_m), (1, 1e-3));
    assert_eq!((s.surface.length_x_m, s.surface.length_y_m), (1.8, 1.0));
    assert_eq!(
        (s.soil.shear_modulus_pa, s.soil.poisson_ratio),
        (100e6, 0.45)
    );
    assert_eq!(
        (s.plate.shear_modulus_pa, s.plate.poisson_ratio),
        (80e9, 0.3)
    );
    assert_eq!(s.curve.max_force_n, 600e3);
}

#[test]
fn a_scenario_survives_a_ron_round_trip() {
    let s = Scenario::paper_reference();
    let back = Scenario::from_ron(&s.to_ron(), Path::new("round-trip.ron")).unwrap();
    assert_eq!(back, s);
}

#[test]
fn parse_errors_name_file_line_and_column() {
    let text = PAPER_REFERENCE_RON.replace("seed: 1,", "seed: 1,\n        colour: 3,");
    let err = Scenario::from_ron(&text, Path::new("my.ron"))
        .unwrap_err()
        .to_string();
    assert!(err.starts_with("my.ron:"), "{err}");
    assert!(err.contains("colour"), "{err}");
    let line: usize = err.split(':').nth(1).unwrap().parse().unwrap();
    assert_eq!(
        text.lines().nth(line - 1).map(str::trim),
        Some("colour: 3,")
    );
}

#[test]
fn out_of_range_values_name_the_parameter() {
    let cases = [
        (
            "poisson_ratio: 0.45",
            "poisson_ratio: 0.55",
            "soil.poisson_ratio",
        ),
        (
            "max_height_m: 0.001",
            "max_height_m: -0.001",
            "surface.max_height_m",
        ),
        ("end_hz: 80.0", "end_hz: 6.0", "sweep.end_hz"),
        ("taper_s: 0.25", "taper_s: 7.0", "sweep.taper_s"),
        ("version: 1", "version: 2", "version"),
        ("[10.0, 20.0,", "[0.0, 20.0,", "drive_levels_pct[0]"),
        (
            "plate_mass_kg: 2200.0",
            "plate_mass_kg: 0.0",
            "vibrator.plate_mass_kg",
        ),
    ];
    for (from, to, name) in cases {
        let text = PAPER_REFERENCE_RON.replacen(from, to, 1);
        assert_ne!(text, PAPER_REFERENCE_RON, "{from}");
        let err = Scenario::from_ron(&text, Path::new("p.ron"))
            .unwrap_err()
            .to_string();
        assert!(err.contains(name), "{name}: {err}");
    }
}

#[test]
fn the_contact_preset_differs_from_the_reference_only_in_its_calibration() {
    let reference = Scenario::paper_reference();
    let contact = Scenario::load(Path::new("presets/paper-reference-contact.ron")).unwrap();
    assert_eq!(contact.name, "paper-reference-contact");
    assert_eq!(
        (
            contact.vibrator.plate_mass_kg,
            contact.model.contact_to_ground_stiffness_ratio
        ),
        (1600.0, 10.0)
    );
    assert_eq!(
        contact.model.ground_damping_ratio,
        vibrocontact::scenario::Damping::Auto
    );
    let mut aligned = contact.clone();
    aligned.name = reference.name.clone();
    aligned.description = reference.description.clone();
    aligned.calibration = reference.calibration.clone();
    aligned.vibrator = reference.vibrator.clone();
    aligned.model = reference.model.clone();
    assert_eq!(aligned, reference);
    for s in [&reference, &contact] {
        assert!(s.calibration.contains("docs/dynamics.md"), "{}", s.name);
        assert_eq!(s.model.integration_steps_per_sample, 2);
    }
}

#[test]
fn the_integration_step_is_optional_and_checked() {
    let without = PAPER_REFERENCE_RON.replace("        integration_steps_per_sample: 2,\n", "");
    assert_ne!(without, PAPER_REFERENCE_RON);
    let s = Scenario::from_ron(&without, Path::new("old.ron")).unwrap();
    assert_eq!(
        s.model.integration_steps_per_sample,
        vibrocontact::dynamics::DEFAULT_STEPS_PER_SAMPLE
    );
    let bad = PAPER_REFERENCE_RON.replace(
        "integration_steps_per_sample: 2",
        "integration_steps_per_sample: 100",
    );
    let err = Scenario::from_ron(&bad, Path::new("p.ron"))
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("model.integration_steps_per_sample")
            && err.contains("a whole number from 1 to 64"),
        "{err}"
    );
}

#[test]
fn the_damping_search_level_is_optional_defaults_by_model_and_is_checked() {
    use vibrocontact::scenario::{Damping, ModelKind};
    let mut s = Scenario::paper_reference();
    assert_eq!(s.model.damping_search_level_pct, None);
    assert!(
        !s.to_ron().contains("damping_search_level_pct"),
        "not written when unset"
    );
    assert_eq!(s.model.damping_search_level_pct(), 90.0);
    s.model.kind = ModelKind::SingleSpring;
    assert_eq!(s.model.damping_search_level_pct(), 100.0);
    let declared = PAPER_REFERENCE_RON.replace(
        "integration_steps_per_sample: 2,",
        "integration_steps_per_sample: 2,\n        damping_search_level_pct: Some(50.0),",
    );
    let s = Scenario::from_ron(&declared, Path::new("declared.ron")).unwrap();
    assert_eq!(s.model.damping_search_level_pct(), 50.0);
    let back = Scenario::from_ron(&s.to_ron(), Path::new("round-trip.ron")).unwrap();
    assert_eq!(back, s);
    // Refused even where no damping is automatic (the paper reference's is given).
    assert!(matches!(s.model.ground_damping_ratio, Damping::Value(_)));
    for bad in ["0.0", "150.0", "-10.0"] {
        let text = declared.replace("Some(50.0)", &format!("Some({bad})"));
        let err = Scenario::from_ron(&text, Path::new("p.ron"))
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("model.damping_search_level_pct")
                && err.contains(bad.trim_end_matches(".0")),
            "{err}"
        );
        assert!(err.contains("[1, 100]"), "{err}");
    }
}

#[test]
fn the_receiver_is_optional_round_trips_and_is_checked() {
    use vibrocontact::signature::Receiver;
    let s = Scenario::paper_reference();
    assert_eq!(s.receiver, Receiver::default());
    assert!(!s.to_ron().contains("receiver"), "not written when default");
    let declared = PAPER_REFERENCE_RON.replace(
        "    model: (",
        "    receiver: (depth_m: 400.0, quality_factor: Some(60.0)),\n    model: (",
    );
    assert_ne!(declared, PAPER_REFERENCE_RON);
    let s = Scenario::from_ron(&declared, Path::new("declared.ron")).unwrap();
    assert_eq!(
        (s.receiver.depth_m, s.receiver.quality_factor),
        (400.0, Some(60.0))
    );
    let back = Scenario::from_ron(&s.to_ron(), Path::new("round-trip.ron")).unwrap();
    assert_eq!(back, s);
    for (bad, key, range) in [
        ("depth_m: 5.0", "receiver.depth_m", "10"),
        (
            "quality_factor: Some(2.0)",
            "receiver.quality_factor",
            "1000",
        ),
    ] {
        let text = declared
            .replace(
                "depth_m: 400.0",
                if key.ends_with("depth_m") {
                    bad
                } else {
                    "depth_m: 400.0"
                },
            )
            .replace(
                "quality_factor: Some(60.0)",
                if key.ends_with("factor") {
                    bad
                } else {
                    "quality_factor: Some(60.0)"
                },
            );
        let err = Scenario::from_ron(&text, Path::new("p.ron"))
            .unwrap_err()
            .to_string();
        assert!(err.contains(key) && err.contains(range), "{err}");
    }
}
