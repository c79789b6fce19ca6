//! The field-record path (docs/model.md#field-records) against the model it was written from:
//! a synthetic record of the paper-reference Winkler runs, read back and analysed, must give
//! the model's own transfer within 1 % in the swept band, and its weighted-sum ground force
//! must be the model's dynamic contact force.

mod common;

use std::sync::OnceLock;

use vibrocontact::dynamics::LevelRun;
use vibrocontact::monitor::Monitor;
use vibrocontact::pipeline::{DampingRule, DriveSettings, damp_model, fit_model, run_levels};
use vibrocontact::records::{
    AnalysisOptions, PilotColumn, Record, RecordAnalysis, SyntheticRecordSpec, analyze_record,
    field_spectra, model_field_spectra, read_record, synthetic_record,
};
use vibrocontact::scenario::Scenario;
use vibrocontact::spectra::{
    SpectraOptions, Transfer, inverse_spectrum, level_spectra, low_cut_weight, spectrum, transfer,
};

const LEVELS_PCT: [f64; 3] = [10.0, 50.0, 90.0];

/// The paper-reference runs at 10, 50 and 90 % (the 90 % run bounces), made once.
fn runs() -> &'static (Scenario, DriveSettings, Vec<LevelRun>) {
    static RUNS: OnceLock<(Scenario, DriveSettings, Vec<LevelRun>)> = OnceLock::new();
    RUNS.get_or_init(|| {
        let scenario = Scenario::paper_reference();
        let settings = DriveSettings::of(&scenario).unwrap();
        let fitted = fit_model(&scenario, common::paper_curve()).unwrap();
        let damped = damp_model(
            &fitted,
            DampingRule::of(&scenario),
            &settings,
            &Monitor::none(),
        )
        .unwrap();
        let runs = run_levels(&damped.model, &settings, &LEVELS_PCT, &Monitor::none()).unwrap();
        (scenario, settings, runs)
    })
}

/// The record spec of the runs, with `decimation`.
fn record_spec<'a>(
    scenario: &'a Scenario,
    settings: &'a DriveSettings,
    decimation: usize,
) -> SyntheticRecordSpec<'a> {
    SyntheticRecordSpec {
        scenario_name: &scenario.name,
        model_name: "winkler",
        origin: "tests/records_model.rs",
        sweep: &settings.sweep,
        plate_mass_kg: scenario.vibrator.plate_mass_kg,
        reaction_mass_kg: scenario.vibrator.reaction_mass_kg,
        full_vibrator: false,
        decimation,
    }
}

fn analysis_options(scenario: &Scenario) -> AnalysisOptions {
    AnalysisOptions::new(
        scenario.vibrator.reaction_mass_kg,
        scenario.vibrator.plate_mass_kg,
    )
}

/// Write the synthetic record with `decimation` and read it back.
fn written_and_read(decimation: usize) -> Record {
    let (scenario, settings, runs) = runs();
    let record = synthetic_record(runs, &record_spec(scenario, settings, decimation)).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("record.csv");
    let mut bytes = Vec::new();
    record.write_csv(&mut bytes).unwrap();
    std::fs::write(&path, bytes).unwrap();
    read_record(&path, &PilotColumn::IfPresent("pilot".into())).unwrap()
}

/// Write the synthetic record with `decimation`, read it back and analyse it.
fn round_trip(decimation: usize) -> RecordAnalysis {
    analyze_record(&written_and_read(decimation), &analysis_options(&runs().0)).unwrap()
}

#[test]
fn fig8_of_the_model_runs_is_fig8_of_their_written_record() {
    let (scenario, settings, runs) = runs();
    let options = analysis_options(scenario);
    let from_record = field_spectra(&written_and_read(1), &options).unwrap();
    let from_runs =
        model_field_spectra(runs, &record_spec(scenario, settings, 1), &options).unwrap();
    assert_eq!(from_runs.len(), LEVELS_PCT.len());
    for (got, want) in from_runs.iter().zip(&from_record) {
        assert_eq!(got.level_pct, want.level_pct);
        assert_eq!(got.frequency_hz, want.frequency_hz);
        // The written record keeps 9 significant digits per sample.
        for (g, w) in [
            (
                &got.reaction_mass_m_s2_per_hz,
                &want.reaction_mass_m_s2_per_hz,
            ),
            (&got.base_plate_m_s2_per_hz, &want.base_plate_m_s2_per_hz),
            (&got.weighted_sum_n_per_hz, &want.weighted_sum_n_per_hz),
        ] {
            assert!(
                relative_rms(g, w) < 1e-6,
                "{}: {}",
                got.level_pct,
                relative_rms(g, w)
            );
        }
    }
}

/// Largest relative amplitude error and phase error (degrees, modulo whole turns) of `got`
/// against `want`, bin by bin (the bins must coincide).
fn transfer_errors(got: &Transfer, want: &Transfer) -> (f64, f64) {
    assert_eq!(got.frequency_hz.len(), want.frequency_hz.len());
    let mut worst = (0.0_f64, 0.0_f64);
    for k in 0..got.frequency_hz.len() {
        assert!((got.frequency_hz[k] - want.frequency_hz[k]).abs() < 1e-9);
        let amplitude = (got.amplitude_m_per_n[k] / want.amplitude_m_per_n[k] - 1.0).abs();
        let turns = (got.phase_deg[k] - want.phase_deg[k]) / 360.0;
        let phase = 360.0 * (turns - turns.round()).abs();
        worst = (worst.0.max(amplitude), worst.1.max(phase));
    }
    worst
}

/// Root-mean-square of `a − b` relative to that of `b`.
fn relative_rms(a: &[f64], b: &[f64]) -> f64 {
    let difference: f64 = a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum();
    let reference: f64 = b.iter().map(|y| y * y).sum();
    (difference / reference).sqrt()
}

fn check_against_model(decimation: usize) {
    let (_, settings, runs) = runs();
    let analysis = round_trip(decimation);
    assert_eq!(analysis.sweeps.len(), LEVELS_PCT.len());
    for (sweep, run) in analysis.sweeps.iter().zip(runs) {
        assert_eq!(sweep.label, run.level_pct);
        let model = transfer(run, &settings.sweep, &SpectraOptions::default());
        let (amplitude, phase) = transfer_errors(&sweep.transfer, &model);
        // Measured: 2.4e-5 and 0.002 deg at every level and both rates (the DC removal).
        assert!(
            amplitude < 0.01 && phase < 0.57,
            "{} %, decimation {decimation}: amplitude error {amplitude}, phase error {phase} deg",
            run.level_pct
        );
        let picked = level_spectra(run, &settings.sweep, &SpectraOptions::default()).unwrap();
        assert!(
            (sweep.resonance.frequency_hz - picked.resonance.frequency_hz).abs() < 0.01,
            "{} %: {} against {} Hz",
            run.level_pct,
            sweep.resonance.frequency_hz,
            picked.resonance.frequency_hz
        );
    }
}

#[test]
fn the_record_path_recovers_the_model_transfer_at_full_rate() {
    check_against_model(1);
}

#[test]
fn the_record_path_recovers_the_model_transfer_from_a_decimated_record() {
    check_against_model(4);
}

#[test]
fn the_weighted_sum_force_is_the_dynamic_contact_force_and_the_displacement_the_model_s() {
    let (_, _, runs) = runs();
    let analysis = round_trip(1);
    for (sweep, run) in analysis.sweeps.iter().zip(runs) {
        // The plate: M a = F_s + F_d − F_c, so F_ws = F_d − M a = F_c − F_s (no plate damper).
        let dynamic_contact_n: Vec<f64> = run
            .contact_force_n
            .iter()
            .map(|c| c - run.static_force_n)
            .collect();
        let force_error = relative_rms(&sweep.weighted_sum_force_n, &dynamic_contact_n);
        // Measured 4.5e-4, 3.8e-3, 1.7e-2: the record is band-limited below 800 Hz, the
        // model's contact force is not (impacts when the plate bounces).
        let allowed = if run.level_pct < 20.0 { 1e-3 } else { 3e-2 };
        assert!(force_error < allowed, "{} %: {force_error}", run.level_pct);
        // The double integration cannot see below the low-cut ramp: compare with the model's
        // displacement through the same ramp.
        let x: Vec<f64> = run
            .displacement_m
            .iter()
            .map(|x| x - run.static_displacement_m)
            .collect();
        let n = x.len().next_power_of_two();
        let df_hz = run.sample_rate_hz / n as f64;
        let cut: Vec<_> = spectrum(&x, n)
            .iter()
            .enumerate()
            .map(|(k, v)| v * low_cut_weight(k as f64 * df_hz, [4.0, 8.0]))
            .collect();
        let mut band_limited = inverse_spectrum(&cut, n);
        band_limited.truncate(x.len());
        let displacement_error = relative_rms(&sweep.displacement_m, &band_limited);
        assert!(
            displacement_error < 1e-3,
            "{} %: {displacement_error}",
            run.level_pct
        );
        let correlation = sweep.pilot_correlation.as_ref().unwrap();
        assert!(correlation.peak > 0.3 && correlation.peak < 1.0);
        assert!(correlation.lag_s.abs() < 0.02, "{}", correlation.lag_s);
    }
}
