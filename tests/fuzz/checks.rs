//! What every fuzz target checks of one input, shared by the targets (`fuzz_targets/`) and by
//! the replay of the inputs they found faults with (`tests/fuzz_regressions.rs`), so that a
//! regression runs through exactly the entry points and assertions that found it.

use std::path::Path;
use std::sync::OnceLock;

use vibrocontact::records::{
    AnalysisOptions, DEFAULT_PILOT_COLUMN, PilotColumn, analyze_record, parse_record,
};
use vibrocontact::scenario::Scenario;
use vibrocontact::scenario::registry::registry;
use vibrocontact::surface::io::{SurfaceFormat, parse_surface};

/// Any text as a preset: parsed and validated, or refused; a valid one survives its own round
/// trip.
pub fn preset(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(scenario) = Scenario::from_ron(text, Path::new("fuzz.ron")) {
        let again = Scenario::from_ron(&scenario.to_ron(), Path::new("again.ron"));
        assert!(again.is_ok(), "{again:?}");
    }
}

/// Any bytes as a height map: a surface of finite heights, or an error naming the file.
pub fn surface(data: &[u8], format: SurfaceFormat) {
    match parse_surface(data, format, Path::new("fuzz.map"), 0.005) {
        Ok(surface) => {
            assert_eq!(surface.heights_m().len(), surface.rows() * surface.cols());
            assert!(surface.heights_m().iter().all(|h| h.is_finite()));
        }
        Err(e) => assert!(e.to_string().starts_with("fuzz.map"), "{e}"),
    }
}

/// Any bytes as a field record: sweeps of at least two samples at a finite rate, whose
/// analysis (on a 1 s sweep from 2 to 20 Hz) is finite or refused; or an error naming the file.
pub fn record(data: &[u8]) {
    let pilot = PilotColumn::IfPresent(DEFAULT_PILOT_COLUMN.to_string());
    let record = match parse_record(data, Path::new("fuzz.csv"), &pilot) {
        Ok(record) => record,
        Err(e) => {
            assert!(e.to_string().starts_with("fuzz.csv"), "{e}");
            return;
        }
    };
    for segment in &record.segments {
        assert!(segment.len() >= 2, "{segment:?}");
        assert!(
            segment.sample_rate_hz.is_finite() && segment.sample_rate_hz > 0.0,
            "{segment:?}"
        );
    }
    let mut options = AnalysisOptions::new(4000.0, 2200.0);
    options.start_hz = 2.0;
    options.end_hz = 20.0;
    options.sweep_duration_s = 1.0;
    options.spectra.resonance_band_hz = [2.0, 20.0];
    if let Ok(analysis) = analyze_record(&record, &options) {
        for sweep in &analysis.sweeps {
            let t = &sweep.transfer;
            for values in [
                &sweep.weighted_sum_force_n,
                &sweep.displacement_m,
                &t.amplitude_m_per_n,
                &t.phase_deg,
            ] {
                assert!(values.iter().all(|v| v.is_finite()), "{values:?}");
            }
            assert!(sweep.resonance.frequency_hz.is_finite());
            assert!(sweep.resonance.peak_amplitude_m_per_n.is_finite());
        }
    }
}

/// The scenario text is typed into, parsed once rather than for every input.
fn base() -> &'static Scenario {
    static BASE: OnceLock<Scenario> = OnceLock::new();
    BASE.get_or_init(Scenario::paper_reference)
}

/// A byte choosing a parameter, then any text typed into it: refused, or accepted and in
/// range.
pub fn parameter_text(data: &[u8]) {
    let Some((&selector, rest)) = data.split_first() else {
        return;
    };
    let Ok(text) = std::str::from_utf8(rest) else {
        return;
    };
    let spec = &registry()[selector as usize % registry().len()];
    let mut scenario = base().clone();
    if spec.set_from_text(&mut scenario, text).is_ok() {
        let v = spec.display_value(&scenario);
        assert!(spec.accepts(v), "{}: {v}", spec.key);
    }
}
