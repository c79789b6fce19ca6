//! The Signature and Field spectra views: their screens at 80 × 24 and 100 × 30 on a
//! deterministic result, the keys that flip them, their export; and the worker moving the
//! geophone's arrival when a key changes the receiver's depth.

use std::f64::consts::PI;

use vibrocontact::figures::signature::SignatureTrace;
use vibrocontact::records::LevelFieldSpectra;
use vibrocontact::signature::{FarField, LevelSignature, Receiver, Wavelet, WaveletPeak};

use super::worker::until_done;
use super::*;
use crate::tui::results::{FieldChannel, LevelFieldView, Signatures};

/// Sample rate of the synthetic wavelets, in Hz.
const FS_HZ: f64 = 2000.0;
/// The synthetic ground's P speed, in m/s, and the receiver's depth, in m.
const V_P_M_PER_S: f64 = 781.7;
const DEPTH_M: f64 = 850.0;

/// A Gaussian-modulated 45 Hz cosine of amplitude `a` peaking at `t0_s`, kept ±0.15 s around
/// `reference_s`: the shape of a correlated sweep.
fn wavelet(a: f64, t0_s: f64, reference_s: f64) -> Wavelet {
    let sigma_s = 0.008;
    let centre = (reference_s * FS_HZ).round() as i64;
    let lag_s: Vec<f64> = (centre - 300..=centre + 300)
        .map(|k| k as f64 / FS_HZ)
        .collect();
    let envelope: Vec<f64> = lag_s
        .iter()
        .map(|t| a * (-(t - t0_s).powi(2) / (2.0 * sigma_s * sigma_s)).exp())
        .collect();
    let value = lag_s
        .iter()
        .zip(&envelope)
        .map(|(t, e)| e * (2.0 * PI * 45.0 * (t - t0_s)).cos())
        .collect();
    Wavelet {
        lag_s,
        value,
        envelope,
        peak: WaveletPeak {
            time_s: t0_s,
            envelope: a,
            extremum: a,
            extremum_time_s: t0_s,
            half_maximum_width_s: 2.0 * sigma_s * (2.0 * 2f64.ln()).sqrt(),
        },
    }
}

/// Signatures of `levels`: the weighted sum at lag 0, the geophone 2 ms after the travel time
/// and 0.55 ms later per level above the lowest.
pub(super) fn synthetic_signatures(levels: &[f64]) -> Signatures {
    let travel_time_s = DEPTH_M / V_P_M_PER_S;
    Signatures {
        far_field: FarField {
            receiver: Receiver {
                depth_m: DEPTH_M,
                quality_factor: None,
            },
            p_wave_speed_m_per_s: V_P_M_PER_S,
            travel_time_s,
            displacement_per_force_m_per_n: 1.0 / (2.0 * PI * 4.4e9 * DEPTH_M),
            attenuation_time_s: 0.0,
        },
        levels: levels
            .iter()
            .enumerate()
            .map(|(k, &level)| LevelSignature {
                level_pct: level,
                weighted_sum: wavelet(2.75e5 * level / 100.0, 0.0, 0.0),
                geophone: wavelet(
                    4.0e-6 * level / 100.0,
                    travel_time_s + 0.002 + 0.00055 * k as f64,
                    travel_time_s,
                ),
            })
            .collect(),
    }
}

/// Fig. 8 of a level shaped like a full vibrator's: resonant accelerations whose resonance
/// falls by 6 Hz per level, the weighted sum flat.
pub(super) fn synthetic_field_view(level_pct: f64, k: usize) -> LevelFieldView {
    let f0 = 55.0 - 6.0 * k as f64;
    let frequency_hz: Vec<f64> = (0..=144).map(|i| 8.0 + 0.5 * i as f64).collect();
    let peak = |f: &f64| 1.0 / ((1.0 - (f / f0).powi(2)).powi(2) + (0.4 * f / f0).powi(2)).sqrt();
    let spectra = LevelFieldSpectra {
        level_pct,
        reaction_mass_m_s2_per_hz: frequency_hz.iter().map(|f| 0.02 * peak(f)).collect(),
        base_plate_m_s2_per_hz: frequency_hz
            .iter()
            .map(|f| 0.05 * f / 40.0 * peak(f))
            .collect(),
        weighted_sum_n_per_hz: frequency_hz
            .iter()
            .map(|f| 120.0 * (1.0 + 0.02 * k as f64 + f / 80.0))
            .collect(),
        frequency_hz,
    };
    let points = |a: &[f64], unit: f64| {
        spectra
            .frequency_hz
            .iter()
            .zip(a)
            .map(|(f, a)| (*f, a * unit))
            .collect::<Vec<_>>()
    };
    LevelFieldView {
        points: [
            points(&spectra.reaction_mass_m_s2_per_hz, 1.0),
            points(&spectra.base_plate_m_s2_per_hz, 1.0),
            points(&spectra.weighted_sum_n_per_hz, 1e-3),
        ],
        spectra,
    }
}

#[test]
fn signature_tab_at_100_by_30_shows_both_wavelets_side_by_side() {
    let mut app = app_with_results();
    press(&mut app, KeyCode::Char('6'));
    assert_eq!(app.tab, Tab::Signature);
    let (screen, layout) = render_with_layout(&mut app, 100, 30);
    for text in [
        "Sig",
        "W. sum, kN: shift +0.00 ms",
        "Geophone, µm/s: shift +1.10 ms",
        "peak 1090.47 ms",
        "10 % lowest",
        "depth 850 m, V_p 782 m/s, z/V_p 1087.4 ms, Q none",
    ] {
        assert!(screen.contains(text), "{text} missing:\n{screen}");
    }
    let panes: Vec<view::ChartPane> = layout.charts.iter().map(|c| c.pane).collect();
    assert!(
        panes.contains(&view::ChartPane::SignatureWeightedSum)
            && panes.contains(&view::ChartPane::SignatureGeophone),
        "{panes:?}"
    );
    insta::assert_snapshot!(screen);
}

#[test]
fn signature_tab_at_80_by_24_shows_one_wavelet_that_v_flips() {
    let mut app = app_with_results();
    press(&mut app, KeyCode::Char('6'));
    press(&mut app, KeyCode::Char('['));
    let screen = render(&mut app, 80, 24);
    for text in [
        "Geophone 50 % µm/s: peak 1089.92, shift +0.55 ms",
        "v: w. sum",
        "z/V_p 1087.4 ms, Q none",
    ] {
        assert!(screen.contains(text), "{text} missing:\n{screen}");
    }
    insta::assert_snapshot!("signature_tab_at_80_by_24", screen);
    press(&mut app, KeyCode::Char('v'));
    assert_eq!(app.signature_trace, SignatureTrace::WeightedSum);
    let flipped = render(&mut app, 80, 24);
    assert!(
        flipped.contains("W. sum 50 %") && flipped.contains("v: geophone"),
        "{flipped}"
    );
    assert!(!flipped.contains("Geophone 50 %"), "{flipped}");
}

#[test]
fn field_spectra_tab_at_80_by_24_and_100_by_30() {
    let mut app = app_with_results();
    press(&mut app, KeyCode::Char('7'));
    assert_eq!(app.tab, Tab::FieldSpectra);
    let small = render(&mut app, 80, 24);
    for text in [
        "Fig8",
        "Fig. 8c |F_ws|/L kN/Hz, 90 %",
        "others",
        "a_rm: own motion",
        "v: |A_rm|/L",
    ] {
        assert!(small.contains(text), "{text} missing:\n{small}");
    }
    insta::assert_snapshot!("field_spectra_tab_at_80_by_24", small);
    press(&mut app, KeyCode::Char('v'));
    assert_eq!(app.field_channel, FieldChannel::ReactionMass);
    press(&mut app, KeyCode::Char('['));
    let large = render(&mut app, 100, 30);
    for text in [
        "Field spectra (Fig. 8a) |A_rm|/L, (m/s2)/Hz: 50 % against the others",
        "a_rm: the reaction mass's own motion",
    ] {
        assert!(large.contains(text), "{text} missing:\n{large}");
    }
    insta::assert_snapshot!("field_spectra_tab_at_100_by_30", large);
    // The plate alone: the record's reaction mass is the drive's reaction.
    app.results.as_mut().unwrap().full_vibrator = false;
    let plate = render(&mut app, 100, 30);
    assert!(plate.contains("plate only: a_rm = -F_d/M_rm"), "{plate}");
}

#[test]
fn the_help_says_what_the_signature_view_shows() {
    let mut app = app_with_results();
    press(&mut app, KeyCode::Char('6'));
    press(&mut app, KeyCode::Char('?'));
    let screen = render(&mut app, 100, 30);
    for text in ["Signature view (Fig. 11)", "5 and 90 % drive"] {
        assert!(screen.contains(text), "{text} missing:\n{screen}");
    }
}

#[test]
fn a_long_choice_value_and_a_long_help_fit_at_80_by_24() {
    let mut app = app_with_results();
    app.selected = app
        .rows
        .iter()
        .position(|r| matches!(r, Row::Param(p) if p.key == "ground.damping"))
        .expect("ground.damping");
    press(&mut app, KeyCode::Right);
    press(&mut app, KeyCode::Right);
    assert_eq!(app.row_value(app.selected_row()), "radiation + cone");
    let screen = render(&mut app, 80, 24);
    let row = screen
        .lines()
        .find(|l| l.contains("*damping"))
        .unwrap_or_else(|| panic!("the row is shown:\n{screen}"));
    assert!(row.contains("radiation + cone│"), "the value whole: {row}");
    // On the Signature tab the help says what the view shows and the whole parameter help,
    // the keys giving way.
    press(&mut app, KeyCode::Char('6'));
    press(&mut app, KeyCode::Char('?'));
    let help = render(&mut app, 80, 24);
    let last_word = match app.selected_row() {
        Row::Param(p) => p
            .help
            .split_whitespace()
            .last()
            .unwrap_or_default()
            .to_string(),
        _ => unreachable!("a parameter is selected"),
    };
    for text in [
        "Signature view (Fig. 11)",
        "? again shows every key",
        last_word.as_str(),
    ] {
        assert!(help.contains(text), "{text} missing:\n{help}");
    }
}

#[test]
fn export_writes_both_views_and_the_figures_over_every_level() {
    let mut app = app_with_results();
    let parent = tempfile::tempdir().unwrap();
    let dir = crate::tui::export::export(&app, parent.path()).unwrap();
    for stem in [
        "signature-weighted-sum",
        "signature-geophone",
        "field-spectra",
        "fig11a-signature-weighted-sum",
        "fig11b-signature-geophone",
        "fig8a-reaction-mass",
        "fig8b-base-plate",
        "fig8c-weighted-sum",
    ] {
        for ext in ["png", "svg", "csv"] {
            let file = dir.join(format!("{stem}.{ext}"));
            assert!(file.exists(), "{} missing", file.display());
        }
    }
    // The geophone as on screen: the selected level and the lowest, in µm/s around z/V_p.
    let csv = std::fs::read_to_string(dir.join("signature-geophone.csv")).unwrap();
    let rows: Vec<&str> = csv.lines().skip(1).collect();
    assert!(rows.iter().any(|r| r.contains("90 %")) && rows.iter().any(|r| r.contains("10 %")));
    let chart = view::signature::charts(&app, app.results.as_ref().unwrap())
        .into_iter()
        .find(|(pane, _)| *pane == view::ChartPane::SignatureGeophone)
        .map(|(_, c)| c)
        .unwrap();
    assert_eq!(chart.y.unit, "µm/s");
    let points: usize = chart.series.iter().map(|s| s.points.len()).sum();
    assert_eq!(rows.len(), points);
    // Fig. 8 over every level, one line each.
    let fig8 = std::fs::read_to_string(dir.join("fig8c-weighted-sum.csv")).unwrap();
    assert_eq!(fig8.lines().count() - 1, 3 * 145);
    app.results = None;
    assert!(crate::tui::export::export(&app, parent.path()).is_err());
}

/// A cheap full vibrator: a coarse grid, two levels, a receiver at 850 m.
fn coarse_full_vibrator() -> Scenario {
    let mut s = Scenario::paper_reference();
    s.surface.grid_spacing_m = 0.05;
    s.drive_levels_pct = vec![10.0, 90.0];
    s.vibrator.kind = vibrocontact::scenario::VibratorKind::Full;
    s
}

/// Submit the app's scenario, take every result of it until done.
fn run_to_done(worker: &mut Worker, app: &mut App) {
    let generation = worker.submit(app.scenario.clone(), app.view);
    for update in until_done(worker, Duration::from_secs(60)) {
        if let Update::Results(r) = update {
            app.accept_results(*r, generation);
        }
    }
}

/// The geophone's peak time of the selected level on screen, in ms, and the travel time.
fn geophone_peak_ms(app: &App) -> (f64, f64) {
    let results = app.results.as_ref().expect("results");
    let shown = view::signature::shown(app, results).expect("signatures");
    (
        shown.selected.geophone.peak.time_s * 1e3,
        shown.signatures.far_field.travel_time_s * 1e3,
    )
}

#[test]
fn changing_the_receiver_depth_moves_the_geophone_arrival() {
    let mut worker = Worker::spawn(Fault::None);
    let mut app = App::new(coarse_full_vibrator(), None);
    run_to_done(&mut worker, &mut app);
    press(&mut app, KeyCode::Char('6'));
    let (deep_peak_ms, deep_travel_ms) = geophone_peak_ms(&app);
    let results = app.results.as_ref().unwrap();
    let v_p = results
        .signatures
        .as_ref()
        .unwrap()
        .far_field
        .p_wave_speed_m_per_s;
    assert!(
        (deep_travel_ms - 850e3 / v_p).abs() < 1e-9,
        "{deep_travel_ms}"
    );
    assert_eq!(results.field_spectra.len(), 2);
    let before = render(&mut app, 100, 30);
    assert!(before.contains("depth 850 m"), "{before}");
    app.selected = app
        .rows
        .iter()
        .position(|r| matches!(r, Row::Param(p) if p.key == "receiver.depth_m"))
        .expect("receiver.depth_m");
    press(&mut app, KeyCode::Enter);
    for _ in 0..8 {
        press(&mut app, KeyCode::Backspace);
    }
    type_text(&mut app, "300");
    assert_eq!(press(&mut app, KeyCode::Enter), Effect::Recompute);
    run_to_done(&mut worker, &mut app);
    let (shallow_peak_ms, shallow_travel_ms) = geophone_peak_ms(&app);
    assert!((shallow_travel_ms - 300e3 / v_p).abs() < 1e-9);
    // The arrival moves with the travel time, to a sample (0.5 ms at 2 kHz): the wavelet's
    // own delay after z/V_p is the ground force's, which the depth does not change.
    let moved_ms = deep_peak_ms - shallow_peak_ms;
    assert!(
        (moved_ms - (deep_travel_ms - shallow_travel_ms)).abs() < 0.5,
        "{moved_ms} ms"
    );
    let after = render(&mut app, 100, 30);
    assert!(after.contains("depth 300 m"), "{after}");
    assert_ne!(before, after);
}

#[test]
fn at_80_by_24_a_second_question_mark_shows_every_key() {
    let mut app = app_with_results();
    press(&mut app, KeyCode::Char('6'));
    press(&mut app, KeyCode::Char('?'));
    press(&mut app, KeyCode::Char('?'));
    let keys = render(&mut app, 80, 24);
    for text in [
        "select a parameter",
        "export figures",
        "q Ctrl-C",
        "Keys (any key closes)",
    ] {
        assert!(keys.contains(text), "{text} missing:\n{keys}");
    }
    press(&mut app, KeyCode::Char('x'));
    assert!(matches!(app.mode, Mode::Normal));
}
