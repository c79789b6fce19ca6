//! Records from the full vibrator (docs/model.md#field-records): a synthetic record whose
//! reaction-mass channel comes from the model's own reaction mass, read back and analysed,
//! must give the model's transfer from the total driving force −M_r a_r to the plate
//! displacement; with the default measurement noise the resonance must hold; the Fig. 8 CSV
//! of `analyze` must hold the spectra computed directly; `experiment` writes its takes and
//! refuses bad options.

mod common;

use std::f64::consts::PI;
use std::path::Path;
use std::sync::OnceLock;

use common::cli::{fails_with, ok, stderr};
use vibrocontact::dynamics::LevelRun;
use vibrocontact::monitor::Monitor;
use vibrocontact::pipeline::{DampingRule, DriveSettings, damp_model, fit_model, run_levels};
use vibrocontact::presets;
use vibrocontact::records::{
    AnalysisOptions, DEFAULT_NOISE_RMS_M_S2, FIELD_SPECTRA_HEADER, MeasurementNoise, PilotColumn,
    RecordAnalysis, SyntheticRecord, SyntheticRecordSpec, analyze_record, read_record,
    synthetic_record,
};
use vibrocontact::scenario::{Damping, GroundDamping, Scenario};
use vibrocontact::spectra::{
    SpectraOptions, Transfer, pick_resonance, spectrum, transfer_of_spectra, without_mean,
};

const LEVELS_PCT: [f64; 3] = [10.0, 50.0, 90.0];

type Runs = (Scenario, DriveSettings, Vec<LevelRun>);

/// The full-vibrator-reference runs (Winkler, air bags, radiation damping) at 10, 50, 90 %.
fn runs() -> &'static Runs {
    static RUNS: OnceLock<Runs> = OnceLock::new();
    RUNS.get_or_init(|| runs_of(presets::shipped("full-vibrator-reference").unwrap()))
}

/// The same with the calibrated ground damping ratio 0.18 (the preset's first variant): a
/// system damping ratio of 0.21, so a resonance peak a pick can find to a tenth of a hertz (the
/// radiation's 0.71 leaves a top flat to 0.5 % over about ±1 Hz).
fn calibrated_runs() -> &'static Runs {
    static RUNS: OnceLock<Runs> = OnceLock::new();
    RUNS.get_or_init(|| {
        let mut scenario = presets::shipped("full-vibrator-reference").unwrap();
        scenario.ground.damping = GroundDamping::Calibrated;
        scenario.model.ground_damping_ratio = Damping::Value(0.18);
        runs_of(scenario)
    })
}

fn runs_of(scenario: Scenario) -> Runs {
    {
        let settings = DriveSettings::of(&scenario).unwrap();
        let fitted = fit_model(&scenario, common::paper_curve()).unwrap();
        let rule = DampingRule::of(&scenario);
        let damped = damp_model(&fitted, rule, &settings, &Monitor::none()).unwrap();
        let runs = run_levels(&damped.model, &settings, &LEVELS_PCT, &Monitor::none()).unwrap();
        (scenario, settings, runs)
    }
}

fn record() -> SyntheticRecord {
    record_of(runs())
}

fn record_of((scenario, settings, runs): &Runs) -> SyntheticRecord {
    let spec = SyntheticRecordSpec {
        scenario_name: &scenario.name,
        model_name: "winkler",
        origin: "tests/records_experiment.rs",
        sweep: &settings.sweep,
        plate_mass_kg: scenario.vibrator.plate_mass_kg,
        reaction_mass_kg: scenario.vibrator.reaction_mass_kg,
        full_vibrator: true,
        decimation: 1,
    };
    synthetic_record(runs, &spec).unwrap()
}

fn write(record: &SyntheticRecord, path: &Path) {
    let mut bytes = Vec::new();
    record.write_csv(&mut bytes).unwrap();
    std::fs::write(path, bytes).unwrap();
}

fn options() -> AnalysisOptions {
    let (scenario, _, _) = runs();
    AnalysisOptions::new(
        scenario.vibrator.reaction_mass_kg,
        scenario.vibrator.plate_mass_kg,
    )
}

/// Write `record`, read it back and analyse it.
fn analysed(record: &SyntheticRecord) -> RecordAnalysis {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("record.csv");
    write(record, &path);
    let read = read_record(&path, &PilotColumn::IfPresent("pilot".into())).unwrap();
    analyze_record(&read, &options()).unwrap()
}

/// The model's own transfer from the total driving force −M_r ẍ_r to the plate displacement,
/// from the run's series: x_r − x_r,static = stroke + (x_b − x_s), and in the frequency domain
/// −M_r ẍ_r ↔ M_r (2πf)² X_r.
fn model_transfer(run: &LevelRun) -> Transfer {
    let (scenario, settings, _) = runs();
    let n = run.len().next_power_of_two();
    let df_hz = run.sample_rate_hz / n as f64;
    let x_b: Vec<f64> = run
        .displacement_m
        .iter()
        .map(|x| x - run.static_displacement_m)
        .collect();
    let x_r: Vec<f64> = run
        .forces
        .reaction_stroke_m
        .iter()
        .zip(&x_b)
        .map(|(s, x)| s + x)
        .collect();
    let m_r = scenario.vibrator.reaction_mass_kg;
    let driving: Vec<_> = spectrum(&x_r, n)
        .iter()
        .enumerate()
        .map(|(k, x)| x * m_r * (2.0 * PI * k as f64 * df_hz).powi(2))
        .collect();
    transfer_of_spectra(
        &spectrum(&x_b, n),
        &driving,
        df_hz,
        [settings.sweep.start_hz(), settings.sweep.end_hz()],
        SpectraOptions::default().water_level,
    )
}

/// Largest relative amplitude error of `got` against `want` over the bins within `band_hz`.
fn amplitude_error(got: &Transfer, want: &Transfer, band_hz: [f64; 2]) -> f64 {
    assert_eq!(got.frequency_hz.len(), want.frequency_hz.len());
    (0..got.frequency_hz.len())
        .filter(|&k| (band_hz[0]..=band_hz[1]).contains(&got.frequency_hz[k]))
        .map(|k| (got.amplitude_m_per_n[k] / want.amplitude_m_per_n[k] - 1.0).abs())
        .fold(0.0, f64::max)
}

#[test]
fn the_record_recovers_the_transfer_from_the_total_driving_force_through_the_moving_reaction_mass()
{
    let (_, _, runs) = runs();
    let analysis = analysed(&record());
    for (sweep, run) in analysis.sweeps.iter().zip(runs) {
        assert_eq!(sweep.label, run.level_pct);
        let model = model_transfer(run);
        // Measured: 1.2e-5, 1.2e-5, 3.0e-5 and resonances within 5e-5 Hz of the model's.
        let error = amplitude_error(&sweep.transfer, &model, [12.0, 75.0]);
        assert!(error < 0.01, "{} %: |H| error {error}", run.level_pct);
        let picked = pick_resonance(&model, &SpectraOptions::default()).unwrap();
        let shift_hz = (sweep.resonance.frequency_hz - picked.frequency_hz).abs();
        assert!(
            shift_hz < 0.3,
            "{} %: {} against the model's {} Hz",
            run.level_pct,
            sweep.resonance.frequency_hz,
            picked.frequency_hz
        );
    }
}

#[test]
fn the_reaction_mass_channel_moves_with_the_model_s_reaction_mass_not_the_drive() {
    let (scenario, _, runs) = runs();
    let record = record();
    for (sweep, run) in record.sweeps.iter().zip(runs) {
        let tied: Vec<f64> = run
            .drive_force_n
            .iter()
            .map(|f| -f / scenario.vibrator.reaction_mass_kg)
            .collect();
        let a_r = &sweep.reaction_mass_accel_m_s2;
        let difference: f64 = a_r.iter().zip(&tied).map(|(a, t)| (a - t).powi(2)).sum();
        let reference: f64 = tied.iter().map(|t| t * t).sum();
        let relative = (difference / reference).sqrt();
        // The centring spring and damper act on the reaction mass besides the actuator:
        // measured 3.3 % at every level (the tie would shift |H| by 1.6 % at 12 Hz).
        assert!(relative > 1e-3, "{} %: {relative}", run.level_pct);
    }
}

#[test]
fn with_the_default_noise_the_resonance_stays_within_half_a_hertz() {
    let clean_record = record_of(calibrated_runs());
    let clean = analysed(&clean_record);
    for seed in [1, 2] {
        let mut noisy = clean_record.clone();
        MeasurementNoise {
            rms_m_s2: DEFAULT_NOISE_RMS_M_S2,
            seed,
        }
        .apply(&mut noisy, 0)
        .unwrap();
        assert_ne!(noisy, clean_record);
        let analysis = analysed(&noisy);
        for (n, c) in analysis.sweeps.iter().zip(&clean.sweeps) {
            // Measured: at most 0.027 Hz (10 %, seed 2).
            let shift_hz = (n.resonance.frequency_hz - c.resonance.frequency_hz).abs();
            assert!(
                shift_hz < 0.5,
                "seed {seed}, {} %: {} against {} Hz",
                c.label,
                n.resonance.frequency_hz,
                c.resonance.frequency_hz
            );
        }
    }
}

/// Rows of a CSV after its header, as numbers.
fn csv_rows(text: &str) -> Vec<Vec<f64>> {
    text.lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect()
}

#[test]
fn analyze_writes_fig8_and_its_csv_holds_the_spectra_computed_directly() {
    let (scenario, _, _) = runs();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("record.csv");
    let record = record();
    write(&record, &path);
    let out = dir.path().join("out");
    let (m_r, m_b) = (
        scenario.vibrator.reaction_mass_kg,
        scenario.vibrator.plate_mass_kg,
    );
    ok(&[
        "analyze",
        path.to_str().unwrap(),
        "--reaction-mass-kg",
        &m_r.to_string(),
        "--plate-mass-kg",
        &m_b.to_string(),
        "--out",
        out.to_str().unwrap(),
    ]);
    for stem in [
        "fig8a-reaction-mass",
        "fig8b-base-plate",
        "fig8c-weighted-sum",
    ] {
        let png = std::fs::read(out.join(format!("{stem}.png"))).unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "{stem}.png");
        assert!(out.join(format!("{stem}.svg")).exists());
    }
    let text = std::fs::read_to_string(out.join("fig8-spectra.csv")).unwrap();
    assert_eq!(text.lines().next(), Some(FIELD_SPECTRA_HEADER));
    let rows = csv_rows(&text);
    let fs = record.sample_rate_hz;
    let mut checked = 0;
    for sweep in &record.sweeps {
        let a_r = without_mean(&sweep.reaction_mass_accel_m_s2);
        let a_b = without_mean(&sweep.base_plate_accel_m_s2);
        let f_ws: Vec<f64> = a_r
            .iter()
            .zip(&a_b)
            .map(|(r, b)| -(m_r * r + m_b * b))
            .collect();
        let n = a_r.len().next_power_of_two();
        let [s_r, s_b, s_ws] = [&a_r, &a_b, &f_ws].map(|x| spectrum(x, n));
        let level = sweep.level_pct / 100.0;
        let mine: Vec<&Vec<f64>> = rows.iter().filter(|r| r[0] == sweep.level_pct).collect();
        assert!(
            mine.len() > 1000,
            "{} %: {} rows",
            sweep.level_pct,
            mine.len()
        );
        for row in mine {
            let k = (row[1] * n as f64 / fs).round() as usize;
            assert!((k as f64 * fs / n as f64 - row[1]).abs() < 1e-9);
            assert!((8.0..=80.0).contains(&row[1]));
            for (got, s) in row[2..].iter().zip([&s_r, &s_b, &s_ws]) {
                let want = s[k].norm() / (fs * level);
                assert!(
                    (got - want).abs() <= 1e-7 * want.abs() + 1e-300,
                    "{} % at {} Hz: {got} against {want}",
                    sweep.level_pct,
                    row[1]
                );
            }
            checked += 1;
        }
    }
    assert!(checked > 3000);
}

#[test]
fn experiment_writes_one_reproducible_record_per_take_that_analyze_reads_per_level() {
    let dir = tempfile::tempdir().unwrap();
    let curve = dir.path().join("curve.csv");
    ok(&["curve", "--grid-mm", "20", "--out", curve.to_str().unwrap()]);
    let run = |out: &str, seed: &str| {
        let out = dir.path().join(out);
        let args = [
            "experiment",
            "--preset",
            "full-vibrator-reference",
            "--curve",
            curve.to_str().unwrap(),
            "--levels",
            "10,90",
            "--repeats",
            "2",
            "--seed",
            seed,
            "--record-decimate",
            "4",
            "--out",
            out.to_str().unwrap(),
        ];
        let output = ok(&args);
        let err = stderr(&output);
        assert!(err.contains("wrote 2 record(s)") && err.contains("vibrocontact analyze"));
        fails_with(&args, &["take-001.csv", "already exists", "--force"]);
        let read = |k: usize| {
            let text = std::fs::read_to_string(out.join(format!("take-00{k}.csv"))).unwrap();
            // The data without the header comments (they name the folder).
            text.lines()
                .filter(|l| !l.starts_with('#'))
                .collect::<Vec<_>>()
                .join("\n")
        };
        let (first, second) = (read(1), read(2));
        (out, first, second)
    };
    let (out, first, second) = run("a", "5");
    let (_, again, _) = run("b", "5");
    let (_, other, _) = run("c", "6");
    assert_eq!(first, again, "one seed, one record");
    assert_ne!(first, second, "each take draws its own noise");
    assert_ne!(first, other);
    let text = std::fs::read_to_string(out.join("take-001.csv")).unwrap();
    assert!(
        text.contains("reaction_mass_accel_m_s2 = d2/dt2 of the full vibrator's reaction-mass")
    );
    assert!(text.contains("measurement noise: white Gaussian, rms 0.01 m/s2"));
    let read = read_record(
        &out.join("take-002.csv"),
        &PilotColumn::IfPresent("pilot".into()),
    )
    .unwrap();
    let analysis = analyze_record(&read, &options()).unwrap();
    let labels: Vec<f64> = analysis.sweeps.iter().map(|s| s.label).collect();
    assert_eq!(labels, [10.0, 90.0]);
    assert!(
        analysis
            .sweeps
            .iter()
            .all(|s| (45.0..56.0).contains(&s.resonance.frequency_hz))
    );
}

#[test]
fn experiment_refuses_bad_options_naming_them() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("x");
    let out = out.to_str().unwrap();
    for (option, value, needle) in [
        ("--repeats", "0", "from 1 to 1000"),
        ("--repeats", "2.5", "from 1 to 1000"),
        ("--noise-rms-m-s2", "-0.1", "0 to 10 m/s2"),
        ("--noise-rms-m-s2", "11", "0 to 10 m/s2"),
        ("--noise-rms-m-s2", "nan", "0 to 10 m/s2"),
        ("--seed", "-1", "whole number from 0"),
        ("--record-decimate", "0", "from 1 to 1000"),
    ] {
        fails_with(
            &["experiment", option, value, "--out", out],
            &[option, needle],
        );
    }
    // A decimation the sweep's end frequency cannot take, refused before any run.
    fails_with(
        &["experiment", "--record-decimate", "999", "--out", out],
        &["--record-decimate", "999"],
    );
    assert!(!dir.path().join("x").join("take-001.csv").exists());
}
