//! Every input path, by property tests (issue 6): preset RON text, surface files (CSV and
//! .npy), field-record CSV, typed parameter values and drive-level lists. Arbitrary and
//! mutated-valid inputs never panic; a rejection is an error that names what was wrong; an
//! accepted input is valid and finite. This is the short, bounded form of the fuzzing in
//! `tests/fuzz` (docs/robustness.md), sized to run in a few seconds.

use std::collections::BTreeMap;
use std::path::Path;

use proptest::prelude::*;
use vibrocontact::presets::SHIPPED;
use vibrocontact::records::{AnalysisOptions, PilotColumn, Record, analyze_record, parse_record};
use vibrocontact::scenario::registry::{ParamKind, ParamSpec, registry};
use vibrocontact::scenario::{Scenario, Variant, VariantValue, validate_levels};
use vibrocontact::surface::io::{SurfaceFormat, parse_surface};

/// Text that stands for a number in a file or a text field: ordinary, extreme, special and
/// malformed.
fn number_text() -> impl Strategy<Value = String> {
    prop_oneof![
        any::<f64>().prop_map(|v| v.to_string()),
        any::<f64>().prop_map(|v| format!("{v:e}")),
        (-1e6..1e6f64).prop_map(|v| v.to_string()),
        prop::sample::select(vec![
            "NaN",
            "nan",
            "inf",
            "-inf",
            "infinity",
            "-0",
            "0",
            "1e308",
            "-1e308",
            "1e400",
            "5e-324",
            "1e-320",
            "18446744073709551616",
            "-1",
            "1_000",
            "0x10",
            "",
            " ",
            "1e",
            "--1",
            "+.5",
            "1,5",
            "\"7\"",
        ])
        .prop_map(str::to_string),
    ]
}

/// A random edit of a text.
#[derive(Debug, Clone)]
enum Edit {
    /// Remove `len` characters at a relative position.
    Delete { at: f64, len: usize },
    /// Insert text at a relative position.
    Insert { at: f64, text: String },
    /// Replace the `index`-th number of the text.
    Number { index: usize, with: String },
    /// Repeat the line at a relative position.
    Duplicate { at: f64 },
}

fn edit() -> impl Strategy<Value = Edit> {
    let fraction = 0.0..1.0f64;
    prop_oneof![
        (fraction.clone(), 1..40usize).prop_map(|(at, len)| Edit::Delete { at, len }),
        (
            fraction.clone(),
            prop_oneof![
                "[ -~]{0,12}",
                prop::sample::select(vec![
                    "(", ")", "[", "]", "{", "}", ",", ":", "\"", "//", "/*", "\n", "\u{0}", "é",
                    "\u{feff}", "Some(", "Value(", "Auto",
                ])
                .prop_map(str::to_string),
            ]
        )
            .prop_map(|(at, text)| Edit::Insert { at, text }),
        (0..400usize, number_text()).prop_map(|(index, with)| Edit::Number { index, with }),
        fraction.prop_map(|at| Edit::Duplicate { at }),
    ]
}

/// The byte offset of the character at relative position `at` of `text`.
fn offset(text: &str, at: f64) -> usize {
    let chars = text.chars().count();
    let k = ((at * chars as f64) as usize).min(chars);
    text.char_indices().nth(k).map_or(text.len(), |(i, _)| i)
}

/// Byte ranges of the numbers (digits, signs, dots, exponents) in `text`.
fn numbers(text: &str) -> Vec<(usize, usize)> {
    let bytes = text.as_bytes();
    let is_number = |b: u8| b.is_ascii_digit() || b == b'.' || b == b'e' || b == b'-';
    let mut found = Vec::new();
    let mut k = 0;
    while k < bytes.len() {
        if bytes[k].is_ascii_digit() && (k == 0 || !bytes[k - 1].is_ascii_alphabetic()) {
            let start = if k > 0 && bytes[k - 1] == b'-' {
                k - 1
            } else {
                k
            };
            let mut end = k;
            while end < bytes.len() && is_number(bytes[end]) {
                end += 1;
            }
            found.push((start, end));
            k = end;
        } else {
            k += 1;
        }
    }
    found
}

fn apply(text: &str, edits: &[Edit]) -> String {
    let mut text = text.to_string();
    for edit in edits {
        match edit {
            Edit::Delete { at, len } => {
                let start = offset(&text, *at);
                let end = text[start..]
                    .char_indices()
                    .nth(*len)
                    .map_or(text.len(), |(i, _)| start + i);
                text.replace_range(start..end, "");
            }
            Edit::Insert { at, text: inserted } => {
                let at = offset(&text, *at);
                text.insert_str(at, inserted);
            }
            Edit::Number { index, with } => {
                let found = numbers(&text);
                if let Some(&(start, end)) = found.get(index % found.len().max(1)) {
                    text.replace_range(start..end, with);
                }
            }
            Edit::Duplicate { at } => {
                let at = offset(&text, *at);
                let start = text[..at].rfind('\n').map_or(0, |k| k + 1);
                let end = text[at..].find('\n').map_or(text.len(), |k| at + k + 1);
                let line = text[start..end].to_string();
                text.insert_str(start, &line);
            }
        }
    }
    text
}

/// Whether every number in a RON value is finite.
fn all_numbers_finite(value: &ron::Value) -> bool {
    match value {
        ron::Value::Number(n) => n.into_f64().is_finite(),
        ron::Value::Map(map) => map
            .iter()
            .all(|(k, v)| all_numbers_finite(k) && all_numbers_finite(v)),
        ron::Value::Seq(items) => items.iter().all(all_numbers_finite),
        ron::Value::Option(Some(inner)) => all_numbers_finite(inner),
        _ => true,
    }
}

/// The scenario as saved holds no NaN or infinity; returns the saved text.
fn check_saved(scenario: &Scenario) -> String {
    let ron = scenario.to_ron();
    let value: ron::Value = ron::from_str(&ron).expect("a saved preset is RON");
    assert!(
        all_numbers_finite(&value),
        "a saved preset holds NaN or infinity:\n{ron}"
    );
    ron
}

/// An accepted scenario: valid, every applying registry value in range, and its
/// own RON (as saved) free of NaN and infinity and read back to the same scenario.
fn check_accepted(scenario: &Scenario) {
    scenario.validate().expect("an accepted preset validates");
    // The grid spacing is bounded by the footprint and the memory, not by the explorer's range.
    for spec in registry() {
        if spec.applies(scenario) && spec.key != "surface.grid_spacing_m" {
            let v = spec.display_value(scenario);
            assert!(spec.accepts(v), "{} = {v} accepted", spec.key);
        }
    }
    let ron = check_saved(scenario);
    let again = Scenario::from_ron(&ron, Path::new("again.ron")).expect("a saved preset reads");
    assert_eq!(&again, scenario);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(384))]

    #[test]
    fn edited_presets_are_parsed_or_refused_with_a_located_error(
        preset in 0..SHIPPED.len(),
        edits in prop::collection::vec(edit(), 1..5),
    ) {
        let text = apply(SHIPPED[preset].1, &edits);
        match Scenario::check_ron(&text, Path::new("edited.ron")) {
            Ok(scenario) => check_accepted(&scenario),
            Err(errors) => {
                prop_assert!(!errors.is_empty());
                for e in errors {
                    prop_assert!(e.to_string().starts_with("edited.ron"), "{e}");
                }
            }
        }
    }

    #[test]
    fn arbitrary_text_is_never_a_panic(text in "\\PC{0,300}") {
        if let Ok(scenario) = Scenario::from_ron(&text, Path::new("any.ron")) {
            check_accepted(&scenario);
        }
    }
}

/// A CSV grid of `rows` × `cols` heights.
fn csv_grid(rows: usize, cols: usize, seed: f64) -> String {
    let mut text = String::from("# heights in m\n");
    for r in 0..rows {
        let line: Vec<String> = (0..cols)
            .map(|c| format!("{:e}", 1e-3 * ((seed + (r * cols + c) as f64) * 0.7).sin()))
            .collect();
        text.push_str(&line.join(","));
        text.push('\n');
    }
    text
}

/// A .npy file with a hand-written header (so that its fields can be anything).
fn npy(descr: &str, fortran: bool, shape: &str, data: &[u8]) -> Vec<u8> {
    let mut header = format!(
        "{{'descr': '{descr}', 'fortran_order': {}, 'shape': {shape}, }}",
        if fortran { "True" } else { "False" }
    );
    while (10 + header.len() + 1) % 64 != 0 {
        header.push(' ');
    }
    header.push('\n');
    let mut bytes = b"\x93NUMPY\x01\x00".to_vec();
    bytes.extend_from_slice(&(header.len() as u16).to_le_bytes());
    bytes.extend_from_slice(header.as_bytes());
    bytes.extend_from_slice(data);
    bytes
}

fn npy_descr() -> impl Strategy<Value = String> {
    prop::sample::select(vec![
        "<f8", "<f4", ">f8", ">f4", "<i8", "|u1", "<c16", "|b1", "<U3", "f8", "", "<f16", "O",
    ])
    .prop_map(str::to_string)
}

fn npy_shape() -> impl Strategy<Value = String> {
    prop_oneof![
        (1..6usize, 1..6usize).prop_map(|(r, c)| format!("({r}, {c})")),
        prop::sample::select(vec![
            "()",
            "(3,)",
            "(2, 2, 2)",
            "(0, 4)",
            "(4, 0)",
            "(4294967296, 4294967296)",
            "(18446744073709551615, 2)",
            "(-1, 3)",
            "(3, 3",
            "[3, 3]",
            "(1e3, 2)",
            "(50000000, 2)",
        ])
        .prop_map(str::to_string),
    ]
}

/// A parsed surface is finite and consistent; a refused one names its file.
fn check_surface(bytes: &[u8], format: SurfaceFormat, name: &str) -> Result<(), TestCaseError> {
    match parse_surface(bytes, format, Path::new(name), 0.005) {
        Ok(surface) => {
            prop_assert_eq!(surface.heights_m().len(), surface.rows() * surface.cols());
            prop_assert!(surface.heights_m().iter().all(|h| h.is_finite()));
        }
        Err(e) => prop_assert!(e.to_string().starts_with(name), "{e}"),
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn surface_csv_bytes_are_parsed_or_refused(bytes in prop::collection::vec(any::<u8>(), 0..400)) {
        check_surface(&bytes, SurfaceFormat::Csv, "any.csv")?;
    }

    #[test]
    fn edited_surface_csv_is_parsed_or_refused(
        rows in 1..8usize,
        cols in 1..8usize,
        edits in prop::collection::vec(edit(), 0..4),
    ) {
        let text = apply(&csv_grid(rows, cols, 0.3), &edits);
        check_surface(text.as_bytes(), SurfaceFormat::Csv, "edited.csv")?;
    }

    #[test]
    fn npy_bytes_are_parsed_or_refused(bytes in prop::collection::vec(any::<u8>(), 0..300)) {
        let mut with_magic = b"\x93NUMPY".to_vec();
        with_magic.extend_from_slice(&bytes);
        check_surface(&bytes, SurfaceFormat::Npy, "any.npy")?;
        check_surface(&with_magic, SurfaceFormat::Npy, "magic.npy")?;
    }

    #[test]
    fn npy_files_with_odd_headers_and_data_are_parsed_or_refused(
        descr in npy_descr(),
        fortran in any::<bool>(),
        shape in npy_shape(),
        data in prop::collection::vec(any::<u8>(), 0..260),
        flips in prop::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 0..3),
    ) {
        let mut bytes = npy(&descr, fortran, &shape, &data);
        for (at, byte) in flips {
            let k = at.index(bytes.len());
            bytes[k] = byte;
        }
        check_surface(&bytes, SurfaceFormat::Npy, "odd.npy")?;
    }
}

/// A record of `sweeps` sweeps of `samples` samples at 100 Hz with a split column, and a pilot
/// if asked.
fn record_text(sweeps: usize, samples: usize, with_pilot: bool) -> String {
    let mut text =
        String::from("# a record\ntime_s,reaction_mass_accel_m_s2,base_plate_accel_m_s2,sweep");
    text.push_str(if with_pilot { ",pilot\n" } else { "\n" });
    for s in 0..sweeps {
        for k in 0..samples {
            let t = k as f64 / 100.0;
            let phase = 2.0 * std::f64::consts::PI * (t + 4.0 * t * t);
            text.push_str(&format!(
                "{t},{:e},{:e},{}",
                -10.0 * phase.sin(),
                5.0 * (phase - 0.3).sin(),
                s + 1
            ));
            if with_pilot {
                text.push_str(&format!(",{:e}", phase.sin()));
            }
            text.push('\n');
        }
    }
    text
}

/// A parsed record is consistent and its analysis (on a 1 s sweep, 2 to 20 Hz) is finite or
/// refused; a refused record names its file.
fn check_record(bytes: &[u8], name: &str) -> Result<(), TestCaseError> {
    let pilot = PilotColumn::IfPresent("pilot".to_string());
    match parse_record(bytes, Path::new(name), &pilot) {
        Ok(record) => check_parsed_record(&record)?,
        Err(e) => prop_assert!(e.to_string().starts_with(name), "{e}"),
    }
    Ok(())
}

fn check_parsed_record(record: &Record) -> Result<(), TestCaseError> {
    for s in &record.segments {
        prop_assert!(s.len() >= 2);
        prop_assert!(
            s.sample_rate_hz.is_finite() && s.sample_rate_hz > 0.0,
            "{s:?}"
        );
        prop_assert_eq!(s.reaction_mass_accel_m_s2.len(), s.len());
        if let Some(p) = &s.pilot {
            prop_assert_eq!(p.len(), s.len());
        }
    }
    let mut options = AnalysisOptions::new(4000.0, 2200.0);
    options.start_hz = 2.0;
    options.end_hz = 20.0;
    options.sweep_duration_s = 1.0;
    options.spectra.resonance_band_hz = [2.0, 20.0];
    match analyze_record(record, &options) {
        Ok(analysis) => {
            for s in &analysis.sweeps {
                let t = &s.transfer;
                for (what, values) in [
                    ("force", &s.weighted_sum_force_n),
                    ("displacement", &s.displacement_m),
                    ("frequency", &t.frequency_hz),
                    ("amplitude", &t.amplitude_m_per_n),
                    ("phase", &t.phase_deg),
                ] {
                    prop_assert!(values.iter().all(|v| v.is_finite()), "{what}: {values:?}");
                }
                prop_assert!(s.resonance.frequency_hz.is_finite());
                prop_assert!(s.resonance.peak_amplitude_m_per_n.is_finite());
                if let Some(c) = &s.pilot_correlation {
                    prop_assert!(c.peak.is_finite() && c.lag_s.is_finite());
                }
            }
        }
        Err(e) => prop_assert!(!e.to_string().is_empty()),
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn record_bytes_are_parsed_or_refused(bytes in prop::collection::vec(any::<u8>(), 0..400)) {
        check_record(&bytes, "any.csv")?;
        let mut with_header =
            b"time_s,reaction_mass_accel_m_s2,base_plate_accel_m_s2,pilot\n".to_vec();
        with_header.extend_from_slice(&bytes);
        check_record(&with_header, "headed.csv")?;
    }

    #[test]
    fn edited_records_are_parsed_or_refused(
        sweeps in 1..3usize,
        samples in prop_oneof![2..20usize, 101..130usize],
        with_pilot in any::<bool>(),
        edits in prop::collection::vec(edit(), 0..4),
    ) {
        let text = apply(&record_text(sweeps, samples, with_pilot), &edits);
        check_record(text.as_bytes(), "edited.csv")?;
    }
}

/// Display values to try on a parameter: inside, at and beyond its range, and special.
fn display_value_for(spec: &'static ParamSpec) -> impl Strategy<Value = f64> {
    let span = (spec.max - spec.min).max(1.0);
    prop_oneof![
        (spec.min..=spec.max),
        ((spec.min - span)..(spec.max + span)),
        prop::sample::select(vec![spec.min, spec.max, spec.min.round(), spec.max.round()]),
        any::<f64>(),
        prop::sample::select(vec![f64::NAN, f64::INFINITY, -f64::INFINITY, -0.0, 1e308]),
    ]
}

fn parameter_and_value() -> impl Strategy<Value = (&'static ParamSpec, f64)> {
    prop::sample::select(registry().iter().collect::<Vec<_>>())
        .prop_flat_map(|spec| (Just(spec), display_value_for(spec)))
}

/// A refusal names the parameter and its range.
fn names_range(spec: &ParamSpec, message: &str) -> bool {
    message.contains(spec.label) && message.contains(&spec.range_text())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    #[test]
    fn typed_values_are_accepted_inside_the_range_or_refused_naming_it(
        (spec, value) in parameter_and_value(),
    ) {
        let base = Scenario::paper_reference();
        let mut scenario = base.clone();
        match spec.set_display_value(&mut scenario, value) {
            Ok(()) => {
                prop_assert!(spec.accepts(value), "{} accepted {value}", spec.key);
                let back = spec.display_value(&scenario);
                prop_assert!((back - value).abs() <= 1e-9 * value.abs().max(1.0), "{back}");
                check_saved(&scenario);
            }
            Err(e) => {
                let message = e.to_string();
                prop_assert!(!spec.accepts(value), "{} refused {value}: {message}", spec.key);
                prop_assert!(names_range(spec, &message), "{message}");
                prop_assert_eq!(&scenario, &base);
            }
        }
        let typed = match spec.kind {
            ParamKind::Choice(options) if value >= 0.0 && (value as usize) < options.len() => {
                options[value as usize].to_string()
            }
            _ => format!("{value}"),
        };
        let mut from_text = base.clone();
        if let Err(e) = spec.set_from_text(&mut from_text, &typed) {
            prop_assert!(names_range(spec, &e.to_string()), "{e}");
            prop_assert_eq!(&from_text, &base);
        } else {
            prop_assert!(spec.accepts(spec.display_value(&from_text)));
        }
    }

    #[test]
    fn typed_text_is_accepted_inside_the_range_or_refused_naming_it(
        index in 0..registry().len(),
        text in prop_oneof![number_text(), "\\PC{0,16}"],
    ) {
        let spec = &registry()[index];
        let base = Scenario::paper_reference();
        let mut scenario = base.clone();
        match spec.set_from_text(&mut scenario, &text) {
            Ok(()) => prop_assert!(spec.accepts(spec.display_value(&scenario))),
            Err(e) => {
                prop_assert!(names_range(spec, &e.to_string()), "{e}");
                prop_assert_eq!(&scenario, &base);
            }
        }
    }

    #[test]
    fn variant_values_are_applied_inside_the_range_or_refused_naming_the_key(
        (spec, value) in parameter_and_value(),
        as_text in any::<bool>(),
    ) {
        let mut base = Scenario::paper_reference();
        let si = match spec.kind {
            ParamKind::Choice(_) => value,
            _ => value * spec.scale,
        };
        let given = match spec.kind {
            ParamKind::Choice(options) if as_text && value >= 0.0 && (value as usize) < options.len() => {
                VariantValue::Text(options[value as usize].to_string())
            }
            _ if as_text => VariantValue::Text(format!("{si}")),
            _ => VariantValue::Number(si),
        };
        base.variants = vec![Variant {
            label: "v".to_string(),
            set: BTreeMap::from([(spec.key.to_string(), given)]),
        }];
        match base.variant(0) {
            Ok(variant) => check_accepted(&variant),
            Err(e) => {
                let message = e.to_string();
                prop_assert!(message.contains("variants[0]"), "{message}");
                prop_assert!(message.contains(" is not valid: expected "), "{message}");
            }
        }
    }

    #[test]
    fn drive_level_lists_are_accepted_only_inside_0_to_100(
        levels in prop::collection::vec(
            prop_oneof![0.0..=100.0f64, -50.0..200.0f64, any::<f64>()],
            0..12,
        ),
        separator in prop::sample::select(vec![",", ", ", " , ", ";", ",,"]),
    ) {
        let valid = !levels.is_empty() && levels.iter().all(|l| l.is_finite() && *l > 0.0 && *l <= 100.0);
        match validate_levels(&levels) {
            Ok(()) => prop_assert!(valid, "{levels:?}"),
            Err(e) => {
                prop_assert!(!valid, "{levels:?}: {e}");
                prop_assert!(e.to_string().contains("drive_levels_pct"), "{e}");
            }
        }
        let text: Vec<String> = levels.iter().map(|l| l.to_string()).collect();
        let mut base = Scenario::paper_reference();
        base.variants = vec![Variant {
            label: "levels".to_string(),
            set: BTreeMap::from([(
                "drive_levels_pct".to_string(),
                VariantValue::Text(text.join(separator)),
            )]),
        }];
        match base.variant(0) {
            Ok(variant) => {
                prop_assert!(variant.drive_levels_pct.iter().all(|l| *l > 0.0 && *l <= 100.0));
                check_accepted(&variant);
            }
            Err(e) => prop_assert!(e.to_string().contains("drive_levels_pct"), "{e}"),
        }
    }
}
