//! Variants in the scenario schema, and the shipped presets that use them: every preset and
//! every variant loads, validates and runs; every kind of bad variant is refused with an error
//! naming the variant, the key, the value and the valid range.

use std::path::Path;

use vibrocontact::monitor::Monitor;
use vibrocontact::pipeline::{run_dynamics, surface_and_curve};
use vibrocontact::presets::SHIPPED;
use vibrocontact::scenario::{
    Damping, ModelKind, PAPER_REFERENCE_RON, Scenario, SurfaceKind, VariantValue,
};

/// The paper-reference preset with `variants` spliced in before its closing parenthesis.
fn with_variants(variants: &str) -> String {
    let end = PAPER_REFERENCE_RON.rfind(')').unwrap();
    format!(
        "{}    variants: [\n{variants}\n    ],\n)\n",
        &PAPER_REFERENCE_RON[..end]
    )
}

fn parse(variants: &str) -> Scenario {
    Scenario::from_ron(&with_variants(variants), Path::new("v.ron")).unwrap()
}

/// Every error `check_ron` finds, as text.
fn errors(variants: &str) -> Vec<String> {
    match Scenario::check_ron(&with_variants(variants), Path::new("v.ron")) {
        Ok(_) => panic!("{variants} should be refused"),
        Err(errors) => errors.iter().map(ToString::to_string).collect(),
    }
}

fn one_error(variants: &str) -> String {
    let all = errors(variants);
    assert_eq!(all.len(), 1, "{all:#?}");
    all.into_iter().next().unwrap()
}

#[test]
fn variants_apply_numbers_in_si_and_choices_by_name() {
    let s = parse(
        r#"        (label: "soft", set: { "soil.shear_modulus_pa": 50e6, "surface.max_height_m": 0.002 }),
        (label: "profile a, seed 7", set: { "surface.kind": "a", "surface.seed": 7 }),
        (label: "spring", set: { "model.kind": "single spring", "model.spring_damping_mode": "auto" }),
        (label: "levels", set: { "drive_levels_pct": "10, 50, 90" }),
        (label: "as is", set: {}),"#,
    );
    assert_eq!(s.variants.len(), 5);
    assert_eq!(
        s.variants[1].set["surface.seed"],
        VariantValue::Number(7.0),
        "an integer in RON is a number"
    );
    let soft = s.variant(0).unwrap();
    assert_eq!(soft.soil.shear_modulus_pa, 50e6);
    assert!((soft.surface.max_height_m - 0.002).abs() < 1e-18);
    assert!(soft.variants.is_empty());
    let mut unchanged = soft.clone();
    unchanged.soil = s.soil;
    unchanged.surface.max_height_m = s.surface.max_height_m;
    unchanged.variants = s.variants.clone();
    assert_eq!(unchanged, s, "nothing else changes");
    let a = s.variant(1).unwrap();
    assert_eq!((a.surface.kind, a.surface.seed), (SurfaceKind::ProfileA, 7));
    let spring = s.variant(2).unwrap();
    assert_eq!(spring.model.kind, ModelKind::SingleSpring);
    assert_eq!(spring.model.spring_damping_ns_per_m, Damping::Auto);
    assert_eq!(
        s.variant(3).unwrap().drive_levels_pct,
        vec![10.0, 50.0, 90.0]
    );
    let mut same = s.variant(4).unwrap();
    same.variants = s.variants.clone();
    assert_eq!(same, s, "an empty set is the base itself");
    let e = s.variant(5).unwrap_err().to_string();
    assert!(e.contains("variant index = 5") && e.contains("5"), "{e}");
}

#[test]
fn variants_survive_a_round_trip_and_old_presets_stay_valid() {
    let s = parse(
        r#"        (label: "G = 50 MPa", set: { "soil.shear_modulus_pa": 50e6 }),
        (label: "flat", set: { "surface.kind": "flat" }),"#,
    );
    let back = Scenario::from_ron(&s.to_ron(), Path::new("round-trip.ron")).unwrap();
    assert_eq!(back, s);
    let old = Scenario::paper_reference();
    assert!(old.variants.is_empty());
    assert!(
        !old.to_ron().contains("variants"),
        "no empty list is written"
    );
}

#[test]
fn an_unknown_key_lists_the_valid_keys() {
    let e = one_error(r#"        (label: "typo", set: { "soil.shear_modulus": 50e6 }),"#);
    for needle in [
        "variants[0] (\"typo\")",
        "'soil.shear_modulus'",
        "soil.shear_modulus_pa",
        "surface.kind",
        "drive_levels_pct",
    ] {
        assert!(e.contains(needle), "'{needle}' not in {e}");
    }
}

#[test]
fn out_of_range_and_mistyped_values_name_variant_key_value_and_range() {
    let cases = [
        (
            r#"(label: "tall", set: { "surface.max_height_m": 0.06 })"#,
            &[
                "variants[0] (\"tall\")",
                "surface.max_height_m = 0.06",
                "0.001 to 50 mm",
                "0.05",
            ][..],
        ),
        (
            r#"(label: "mm", set: { "surface.max_height_m": "2 mm" })"#,
            &["surface.max_height_m = \"2 mm\"", "a number in SI"][..],
        ),
        (
            r#"(label: "index", set: { "surface.kind": 2 })"#,
            &["surface.kind = 2", "a choice name", "one of a, b, c, flat"][..],
        ),
        (
            r#"(label: "d", set: { "surface.kind": "d" })"#,
            &[
                "surface.kind = \"d\"",
                "one of a, b, c, flat, power-law, imported",
            ][..],
        ),
        (
            r#"(label: "half seed", set: { "surface.seed": 1.5 })"#,
            &["surface.seed = 1.5", "a whole number"][..],
        ),
        (
            r#"(label: "levels", set: { "drive_levels_pct": "10, fifty" })"#,
            &["drive_levels_pct = \"10, fifty\"", "comma separated"][..],
        ),
        (
            r#"(label: "loud", set: { "drive_levels_pct": "50, 120" })"#,
            &[
                "variants[0] (\"loud\")",
                "drive_levels_pct[1] = 120",
                "(0, 100]",
            ][..],
        ),
        (
            r#"(label: "nan", set: { "soil.poisson_ratio": 0.7 })"#,
            &["soil.poisson_ratio = 0.7", "0 to 0.5"][..],
        ),
    ];
    for (variant, needles) in cases {
        let e = one_error(&format!("        {variant},"));
        for needle in needles {
            assert!(e.contains(needle), "{variant}: '{needle}' not in {e}");
        }
    }
}

#[test]
fn conflicting_keys_and_keys_that_do_not_apply_are_refused() {
    let e = one_error(
        r#"        (label: "both", set: { "model.ground_damping_mode": "auto", "model.ground_damping_ratio": 0.3 }),"#,
    );
    assert!(
        e.contains("model.ground_damping_mode") && e.contains("two keys set the same parameter"),
        "{e}"
    );
    let e = one_error(
        r#"        (label: "flat cone", set: { "surface.kind": "flat", "surface.power_law_exponent": 3.0 }),"#,
    );
    assert!(
        e.contains("surface.power_law_exponent = 3") && e.contains("applies to this variant"),
        "{e}"
    );
}

#[test]
fn labels_must_be_unique_and_not_empty() {
    let all = errors(
        r#"        (label: "", set: {}),
        (label: "x", set: {}),
        (label: "x", set: {}),"#,
    );
    assert_eq!(all.len(), 2, "{all:#?}");
    assert!(all[0].contains("variants[0].label"), "{}", all[0]);
    assert!(
        all[1].contains("variants[2].label") && all[1].contains("no earlier variant"),
        "{}",
        all[1]
    );
}

#[test]
fn a_variant_that_breaks_the_scenario_names_itself_and_the_parameter() {
    let e = one_error(r#"        (label: "mine", set: { "surface.kind": "imported" }),"#);
    assert!(
        e.contains("variants[0] (\"mine\")") && e.contains("surface.imported_path"),
        "{e}"
    );
    let e = one_error(r#"        (label: "short", set: { "sweep.end_hz": 6.0 }),"#);
    assert!(
        e.contains("variants[0] (\"short\"): sweep.end_hz = 6")
            && e.contains("more than sweep.start_hz = 8 Hz"),
        "{e}"
    );
}

#[test]
fn every_error_is_found_and_variant_errors_point_at_their_line() {
    let text = with_variants(
        r#"        (label: "ok", set: { "soil.shear_modulus_pa": 50e6 }),
        (label: "bad key", set: {
            "soil.poisson_ratio": 0.3,
            "plate.colour": "red",
        }),
        (label: "bad value", set: { "loads.static_force_n": -5.0 }),"#,
    )
    .replace("poisson_ratio: 0.45", "poisson_ratio: 0.55");
    let errors: Vec<String> = Scenario::check_ron(&text, Path::new("v.ron"))
        .unwrap_err()
        .iter()
        .map(ToString::to_string)
        .collect();
    assert_eq!(errors.len(), 3, "{errors:#?}");
    assert!(
        errors[0].starts_with("v.ron: soil.poisson_ratio = 0.55"),
        "the base error comes first, once: {}",
        errors[0]
    );
    let line_of = |needle: &str| text.lines().position(|l| l.contains(needle)).unwrap() + 1;
    let key_line = line_of("\"plate.colour\"");
    let key_column = text.lines().nth(key_line - 1).unwrap().find('"').unwrap() + 1;
    assert!(
        errors[1].starts_with(&format!("v.ron:{key_line}:{key_column}: variants[1]")),
        "{}",
        errors[1]
    );
    assert!(
        errors[2].starts_with(&format!("v.ron:{}:", line_of("\"bad value\""))),
        "{}",
        errors[2]
    );
    assert!(
        errors[2].contains("loads.static_force_n = -5 ") && errors[2].contains("1000 to 2000000"),
        "{}",
        errors[2]
    );
    let first = Scenario::from_ron(&text, Path::new("v.ron")).unwrap_err();
    assert_eq!(first.to_string(), errors[0], "from_ron gives the first");
}

#[test]
fn every_shipped_preset_and_variant_loads_and_validates() {
    assert!(SHIPPED.len() >= 12);
    for (name, text) in SHIPPED {
        let path = format!("presets/{name}.ron");
        assert_eq!(
            &std::fs::read_to_string(&path).unwrap(),
            text,
            "{name}: SHIPPED holds the file"
        );
        let s = Scenario::load(Path::new(&path)).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(&s.name, name);
        assert!(s.description.len() > 80, "{name}: describe what to look at");
        for k in 0..s.variants.len() {
            s.variant(k).unwrap_or_else(|e| panic!("{name}: {e}"));
        }
    }
}

#[test]
fn every_shipped_preset_and_variant_runs() {
    for (name, text) in SHIPPED {
        let s = Scenario::from_ron(text, Path::new(name)).unwrap();
        let members: Vec<Scenario> = if s.variants.is_empty() {
            vec![s.clone()]
        } else {
            (0..s.variants.len())
                .map(|k| s.variant(k).unwrap())
                .collect()
        };
        for mut member in members {
            // A coarse grid: this test checks that the pipeline takes every member; the
            // figures tests run the shipped grids.
            member.surface.grid_spacing_m = member.surface.grid_spacing_m.max(0.025);
            let (_, run) = surface_and_curve(&member, &Monitor::none())
                .unwrap_or_else(|e| panic!("{name}: {e}"));
            assert!(
                run.curve.max_force_n() >= member.curve.max_force_n,
                "{name}"
            );
            if s.variants.is_empty() {
                let dynamics = run_dynamics(&member, &run.curve, &Monitor::none())
                    .unwrap_or_else(|e| panic!("{name}: {e}"));
                assert_eq!(dynamics.spectra.len(), member.drive_levels_pct.len());
            }
        }
    }
}

#[test]
fn overrides_keep_the_variants_and_are_refused_as_a_variant_key_is() {
    let base = parse(r#"(label: "G = 50 MPa", set: { "soil.shear_modulus_pa": 50e6 })"#);
    let set = |key: &str, value: VariantValue| {
        std::collections::BTreeMap::from([(key.to_string(), value)])
    };
    let derived = base
        .with_overrides(
            "--set",
            &set("soil.poisson_ratio", VariantValue::Number(0.3)),
        )
        .unwrap();
    assert_eq!(derived.soil.poisson_ratio, 0.3);
    assert_eq!(derived.variants, base.variants);
    assert_eq!(derived.variant(0).unwrap().soil.poisson_ratio, 0.3);
    let refused = |key: &str, value: VariantValue| {
        base.with_overrides("--set", &set(key, value))
            .unwrap_err()
            .to_string()
    };
    let e = refused("surface.power_law_exponent", VariantValue::Number(3.0));
    assert!(
        e.starts_with("--set: surface.power_law_exponent") && e.contains("no effect"),
        "{e}"
    );
    let e = refused("soil.shear_modulus_pa", VariantValue::Number(0.5e6));
    assert!(
        e.contains("soil.shear_modulus_pa = 500000 is not valid: expected 1 to 100000 MPa"),
        "{e}"
    );
    let e = refused("model.kind", VariantValue::Text("rigid".into()));
    assert!(e.contains("one of single spring, Winkler"), "{e}");
}
