//! Explorer tests: rendering snapshots with a deterministic result, key handling, and the
//! worker's latest-wins behaviour on real (coarse) scenarios.

use std::time::{Duration, Instant};

use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
use ratatui::Terminal;
use ratatui::backend::TestBackend;
use vibrocontact::scenario::Scenario;

use super::app::{App, Effect, Mode, Row, Tab};
use super::compute::{Update, Worker};
use super::fault::Fault;
use super::results::{
    ContactMap, LevelForceSpectra, LevelSpectrum, LevelWindow, Resolution, Results, ViewSettings,
};
use super::theme::Theme;
use super::view;
use vibrocontact::dynamics::{ForceDifferences, LevelForces};
use vibrocontact::pipeline::DampingReport;

mod forces;
mod screen;
mod screenshot;
mod signature;
mod timing;
mod worker;

fn key(code: KeyCode) -> KeyEvent {
    KeyEvent::new(code, KeyModifiers::NONE)
}

fn press(app: &mut App, code: KeyCode) -> Effect {
    app.on_key(key(code))
}

fn type_text(app: &mut App, text: &str) {
    for c in text.chars() {
        press(app, KeyCode::Char(c));
    }
}

/// A deterministic result shaped like the paper reference.
fn synthetic_results(generation: u64) -> Results {
    let curve: Vec<(f64, f64)> = (0..=40)
        .map(|k| {
            let d = 1.5 * k as f64 / 40.0;
            (d, 600.0 * (d / 1.5).powf(1.6))
        })
        .collect();
    let levels = [10.0, 50.0, 90.0];
    let spectra = levels
        .iter()
        .enumerate()
        .map(|(k, &level)| {
            let f0 = 60.0 - 16.0 * k as f64 / 2.0;
            let amp = |f: f64| {
                1e-9 / (((1.0 - (f / f0).powi(2)).powi(2) + (0.3 * f / f0).powi(2)).sqrt())
            };
            let freqs: Vec<f64> = (0..=72).map(|i| 8.0 + i as f64).collect();
            LevelSpectrum {
                level_pct: level,
                log_amplitude: freqs.iter().map(|&f| (f, amp(f).log10())).collect(),
                phase_deg: freqs.iter().map(|&f| (f, -180.0 * f / 80.0)).collect(),
                resonance_hz: Some(f0),
                peak_amplitude_m_per_n: Some(amp(f0)),
                harmonic_distortion: 0.01 * (k + 1) as f64,
                decoupling: if k == 2 {
                    "off 0.42 s, 0.71 mm clear".to_string()
                } else {
                    String::new()
                },
                decoupled_time_s: (k == 2).then_some(0.42),
            }
        })
        .collect();
    let windows = levels
        .iter()
        .map(|&level| LevelWindow {
            level_pct: level,
            points: (0..100)
                .map(|i| {
                    let t = 10.0 + i as f64 * 0.001;
                    (
                        t,
                        (2.0 * std::f64::consts::PI * 60.0 * t).sin() * (1.0 + level / 100.0),
                    )
                })
                .collect(),
        })
        .collect();
    let forces = levels
        .iter()
        .enumerate()
        .map(|(k, &level)| synthetic_forces(level, k))
        .collect();
    let (rows, cols) = (20, 36);
    Results {
        generation,
        curve_resolution: Resolution::Full { spacing_mm: 5.0 },
        dynamics_resolution: Some(Resolution::Full { spacing_mm: 5.0 }),
        curve,
        flat: vec![(0.0, 0.0), (1.0, 600.0)],
        fit: None,
        static_force_kn: 320.0,
        max_drive_force_kn: 275.0,
        levels_pct: levels.to_vec(),
        spectra,
        windows,
        window_start_s: 10.0,
        contact_map: Some(ContactMap {
            rows,
            cols,
            heights_mm: (0..rows * cols)
                .map(|k| (k % cols) as f64 / cols as f64)
                .collect(),
            pressure_mpa: (0..rows * cols)
                .map(|k| if k % 7 == 0 { 5.0 } else { 0.0 })
                .collect(),
            load_kn: 320.0,
            contact_fraction: 0.14,
        }),
        variants: Vec::new(),
        model_summary: "49 units".to_string(),
        forces,
        full_vibrator: true,
        signatures: Some(signature::synthetic_signatures(&levels)),
        field_spectra: levels
            .iter()
            .enumerate()
            .map(|(k, &level)| signature::synthetic_field_view(level, k))
            .collect(),
        damping: Some(synthetic_damping()),
        timings: Vec::new(),
    }
}

/// Forces of a level shaped like a full vibrator's: the drive flat, the contact force
/// amplified near the resonance, the weighted sum a little off it, the ground below it.
fn synthetic_forces(level_pct: f64, k: usize) -> LevelForceSpectra {
    let f0 = 60.0 - 8.0 * k as f64;
    let drive = 2.0 * level_pct / 100.0;
    let contact =
        |f: f64| drive / ((1.0 - (f / f0).powi(2)).powi(2) + (0.3 * f / f0).powi(2)).sqrt();
    let freqs: Vec<f64> = (0..=72).map(|i| 8.0 + i as f64).collect();
    let series = |g: &dyn Fn(f64) -> f64| freqs.iter().map(|&f| (f, g(f))).collect::<Vec<_>>();
    let differences = |pct: f64| ForceDifferences::of([pct, -pct].into_iter(), 100.0);
    LevelForceSpectra {
        level_pct,
        spectra: [
            series(&contact),
            series(&|f| 0.8 * contact(f)),
            series(&|f| contact(f) * (1.0 + 0.002 * f)),
            series(&|_| drive),
        ],
        report: LevelForces {
            level_pct,
            weighted_sum_error: differences(1.5 + k as f64),
            ground_minus_contact: differences(12.0),
            reaction_stroke_peak_m: 0.02 + 0.021 * k as f64,
            reaction_stroke_peak_s: 0.4,
            stroke_limit_m: 0.05,
            stroke_breach_s: (k == 2).then_some(0.3),
            vehicle_peak_m: 1e-4,
        },
    }
}

/// The damping report of a radiating ground under the reference contact.
fn synthetic_damping() -> DampingReport {
    DampingReport {
        choice: "radiation",
        quantity: "radiation_dashpot_ns_per_m",
        value: 2.45e6,
        automatic: false,
        search_level_pct: None,
        search: None,
        dashpot_ns_per_m: 2.45e6,
        trapped_mass_kg: 0.0,
        system_damping_ratio: 0.58,
        tangent_stiffness_n_per_m: 5.1e8,
        lysmer_stiffness_n_per_m: 5.5e8,
        lysmer_dashpot_ns_per_m: 2.45e6,
        flat_punch_stiffness_n_per_m: None,
        shear_wave_speed_m_per_s: 235.7,
        equivalent_radius_m: 0.757,
    }
}

fn app_with_results() -> App {
    let mut scenario = Scenario::paper_reference();
    scenario.drive_levels_pct = vec![10.0, 50.0, 90.0];
    let mut app = App::new(scenario, None);
    app.results = Some(synthetic_results(1));
    app.status.last_elapsed = Some(Duration::from_millis(1234));
    app
}

/// Draw a frame as the event loop does (the layout fed back to the app); the screen and the
/// layout.
fn render_with_layout(app: &mut App, width: u16, height: u16) -> (String, view::ScreenLayout) {
    let theme = Theme {
        colour: false,
        ascii: true,
    };
    let mut terminal = Terminal::new(TestBackend::new(width, height)).unwrap();
    let mut layout = view::ScreenLayout::default();
    terminal
        .draw(|f| layout = view::draw(f, app, &theme))
        .unwrap();
    app.after_layout(&layout);
    (terminal.backend().to_string(), layout)
}

fn render(app: &mut App, width: u16, height: u16) -> String {
    render_with_layout(app, width, height).0
}

#[test]
fn main_screen_at_120_by_36() {
    let mut app = app_with_results();
    insta::assert_snapshot!(render(&mut app, 120, 36));
}

#[test]
fn main_screen_at_80_by_24() {
    let mut app = app_with_results();
    insta::assert_snapshot!(render(&mut app, 80, 24));
}

#[test]
fn preset_variants_are_listed_with_their_curves() {
    let mut app = app_with_results();
    let base = synthetic_results(1);
    let results = app.results.as_mut().unwrap();
    for (k, label) in ["0.5 mm", "4 mm"].iter().enumerate() {
        let stretch = 0.6 + 1.2 * k as f64;
        results.variants.push(super::results::VariantResults {
            label: label.to_string(),
            curve: base.curve.iter().map(|&(d, f)| (d * stretch, f)).collect(),
            spectra: base.spectra.clone(),
        });
    }
    let screen = render(&mut app, 120, 36);
    assert!(
        screen.contains("this scenario") && screen.contains("0.5 mm") && screen.contains("4 mm"),
        "{screen}"
    );
    insta::assert_snapshot!(screen);
}

#[test]
fn help_overlay() {
    let mut app = app_with_results();
    press(&mut app, KeyCode::Char('?'));
    insta::assert_snapshot!(render(&mut app, 100, 30));
}

#[test]
fn contact_map_tab() {
    let mut app = app_with_results();
    press(&mut app, KeyCode::Char('3'));
    insta::assert_snapshot!(render(&mut app, 100, 30));
}

#[test]
fn too_small_screen_and_tiny_terminals_never_panic() {
    let mut app = app_with_results();
    insta::assert_snapshot!(render(&mut app, 60, 20));
    for (w, h) in [(1, 30), (300, 90), (1000, 2), (2, 1000)] {
        render(&mut app, w, h);
    }
    // Every size up to 81 x 25, in each lower view and with each overlay open.
    let screens: [&[KeyCode]; 9] = [
        &[],
        &[KeyCode::Char('2')],
        &[KeyCode::Char('3')],
        &[KeyCode::Char('4')],
        &[KeyCode::Char('5')],
        &[KeyCode::Char('d')],
        &[KeyCode::Char('?')],
        &[KeyCode::Char('p')],
        &[KeyCode::Enter],
    ];
    for keys in screens {
        let mut app = app_with_results();
        for &code in keys {
            press(&mut app, code);
        }
        for w in 1..=81 {
            for h in 1..=25 {
                render(&mut app, w, h);
            }
        }
    }
}

#[test]
fn arrows_select_and_nudge_with_modifiers() {
    let mut app = app_with_results();
    assert!(matches!(app.selected_row(), Row::Param(p) if p.key == "surface.max_height_m"));
    assert_eq!(press(&mut app, KeyCode::Right), Effect::Recompute);
    assert!((app.scenario.surface.max_height_m - 1.1e-3).abs() < 1e-12);
    app.on_key(KeyEvent::new(KeyCode::Right, KeyModifiers::SHIFT));
    assert!((app.scenario.surface.max_height_m - 2.1e-3).abs() < 1e-12);
    app.on_key(KeyEvent::new(KeyCode::Left, KeyModifiers::ALT));
    assert!((app.scenario.surface.max_height_m - 2.09e-3).abs() < 1e-12);
    assert!(app.changed(app.selected_row()));
    press(&mut app, KeyCode::Down);
    assert!(matches!(app.selected_row(), Row::Param(p) if p.key == "surface.seed"));
    press(&mut app, KeyCode::Up);
    assert_eq!(press(&mut app, KeyCode::Char('r')), Effect::Recompute);
    assert_eq!(app.scenario.surface.max_height_m, 1e-3);
    assert!(!app.changed(app.selected_row()));
}

#[test]
fn enter_types_exact_values_and_a_bad_value_keeps_the_old_one() {
    let mut app = app_with_results();
    press(&mut app, KeyCode::Enter);
    assert!(matches!(app.mode, Mode::Editing { .. }));
    for _ in 0..5 {
        press(&mut app, KeyCode::Backspace);
    }
    type_text(&mut app, "99");
    assert_eq!(press(&mut app, KeyCode::Enter), Effect::None);
    match &app.mode {
        Mode::Editing { error: Some(e), .. } => assert!(e.contains("0.001 to 50 mm"), "{e}"),
        other => panic!("expected an inline error, got {other:?}"),
    }
    assert_eq!(app.scenario.surface.max_height_m, 1e-3);
    let screen = render(&mut app, 120, 36);
    assert!(screen.contains("0.001 to 50 mm"), "{screen}");
    press(&mut app, KeyCode::Backspace);
    press(&mut app, KeyCode::Backspace);
    type_text(&mut app, "2.5");
    assert_eq!(press(&mut app, KeyCode::Enter), Effect::Recompute);
    assert_eq!(app.mode, Mode::Normal);
    assert!((app.scenario.surface.max_height_m - 2.5e-3).abs() < 1e-15);
    press(&mut app, KeyCode::Enter);
    assert_eq!(press(&mut app, KeyCode::Esc), Effect::None);
    assert_eq!(app.mode, Mode::Normal);
}

#[test]
fn drive_levels_are_typed_as_a_list_and_levels_are_selected_with_brackets() {
    let mut app = app_with_results();
    app.selected = app
        .rows
        .iter()
        .position(|r| matches!(r, Row::DriveLevels))
        .unwrap();
    press(&mut app, KeyCode::Enter);
    for _ in 0..20 {
        press(&mut app, KeyCode::Backspace);
    }
    type_text(&mut app, "20, 40, 120");
    press(&mut app, KeyCode::Enter);
    assert!(matches!(&app.mode, Mode::Editing { error: Some(e), .. } if e.contains("(0, 100]")));
    for _ in 0..3 {
        press(&mut app, KeyCode::Backspace);
    }
    type_text(&mut app, "60");
    assert_eq!(press(&mut app, KeyCode::Enter), Effect::Recompute);
    assert_eq!(app.scenario.drive_levels_pct, vec![20.0, 40.0, 60.0]);
    assert_eq!(app.selected_level_pct(), 60.0);
    press(&mut app, KeyCode::Char('['));
    assert_eq!(app.selected_level_pct(), 40.0);
    press(&mut app, KeyCode::Char(']'));
    press(&mut app, KeyCode::Char(']'));
    assert_eq!(app.selected_level_pct(), 60.0);
}

#[test]
fn every_binding_does_what_the_help_says() {
    let mut app = app_with_results();
    assert_eq!(app.tab, Tab::Resonance);
    press(&mut app, KeyCode::Tab);
    assert_eq!(app.tab, Tab::TimeWindow);
    press(&mut app, KeyCode::BackTab);
    assert_eq!(app.tab, Tab::Resonance);
    press(&mut app, KeyCode::Char('4'));
    assert_eq!(app.tab, Tab::Transfer);
    press(&mut app, KeyCode::Char('t'));
    assert!(app.show_phase);
    press(&mut app, KeyCode::Char('c'));
    press(&mut app, KeyCode::Char('c'));
    assert_eq!(app.pins.len(), 2);
    press(&mut app, KeyCode::Char('C'));
    assert!(app.pins.is_empty());
    for _ in 0..3 * super::app::MAX_PINS {
        press(&mut app, KeyCode::Char('c'));
    }
    assert_eq!(app.pins.len(), super::app::MAX_PINS, "pins are bounded");
    press(&mut app, KeyCode::Char('C'));
    press(&mut app, KeyCode::Char('?'));
    assert_eq!(app.mode, Mode::Help);
    press(&mut app, KeyCode::Esc);
    assert_eq!(app.mode, Mode::Normal);
    press(&mut app, KeyCode::Char('p'));
    assert!(matches!(app.mode, Mode::PresetPicker { .. }));
    press(&mut app, KeyCode::Esc);
    press(&mut app, KeyCode::Char('s'));
    assert!(matches!(app.mode, Mode::SaveName { .. }));
    press(&mut app, KeyCode::Esc);
    assert_eq!(press(&mut app, KeyCode::Char('e')), Effect::Export);
    press(&mut app, KeyCode::Right);
    assert_eq!(press(&mut app, KeyCode::Char('R')), Effect::Recompute);
    assert_eq!(app.scenario, app.preset);
    assert_eq!(press(&mut app, KeyCode::Char('q')), Effect::Quit);
    assert_eq!(
        app.on_key(KeyEvent::new(KeyCode::Char('c'), KeyModifiers::CONTROL)),
        Effect::Quit
    );
}

#[test]
fn the_preset_picker_lists_the_shipped_presets_and_loads_one() {
    let mut app = app_with_results();
    assert_eq!(press(&mut app, KeyCode::Char('p')), Effect::ListPresets);
    assert!(app.preset_entries.is_empty(), "the app reads no files");
    app.set_preset_entries(vibrocontact::presets::list());
    let names: Vec<&str> = app.preset_entries.iter().map(|e| e.name.as_str()).collect();
    assert!(
        names.contains(&"paper-reference") && names.contains(&"fig4b-max-height"),
        "{names:?}"
    );
    let screen = render(&mut app, 120, 36);
    assert!(
        screen.contains("paper-reference") && screen.contains("shipped"),
        "{screen}"
    );
    press(&mut app, KeyCode::Down);
    assert_eq!(press(&mut app, KeyCode::Enter), Effect::LoadPreset(1));
    assert_eq!(app.mode, Mode::Normal);
}

#[test]
fn the_time_window_and_the_map_load_are_chosen_and_checked() {
    let mut app = app_with_results();
    app.selected = app
        .rows
        .iter()
        .position(|r| matches!(r, Row::WindowStart))
        .unwrap();
    assert_eq!(app.window_start_s(), 9.0);
    assert_eq!(press(&mut app, KeyCode::Right), Effect::Recompute);
    assert_eq!(app.view.window_start_s, Some(9.5));
    press(&mut app, KeyCode::Enter);
    for _ in 0..10 {
        press(&mut app, KeyCode::Backspace);
    }
    type_text(&mut app, "14");
    assert_eq!(press(&mut app, KeyCode::Enter), Effect::None);
    assert!(
        matches!(&app.mode, Mode::Editing { error: Some(e), .. } if e.contains("0 to 12.9 s")),
        "{:?}",
        app.mode
    );
    press(&mut app, KeyCode::Esc);
    assert_eq!(press(&mut app, KeyCode::Char('r')), Effect::Recompute);
    assert_eq!(app.view.window_start_s, None);
    press(&mut app, KeyCode::Down);
    assert!(matches!(app.selected_row(), Row::MapLoad));
    assert_eq!(app.map_load_kn(), 320.0);
    app.on_key(KeyEvent::new(KeyCode::Right, KeyModifiers::SHIFT));
    assert_eq!(app.view.map_load_n, Some(420e3));
    assert!(app.changed(Row::MapLoad));
}

#[test]
fn long_level_lists_are_summarised() {
    use super::app::summarise_levels;
    assert_eq!(
        summarise_levels(&[10.0, 20.0, 30.0, 40.0, 50.0]),
        "10…50 by 10"
    );
    assert_eq!(summarise_levels(&[10.0, 50.0, 90.0]), "10, 50, 90");
    assert_eq!(
        summarise_levels(&[10.0, 20.0, 40.0, 80.0]),
        "10, 20, 40, 80"
    );
}

#[test]
fn save_asks_for_a_valid_name() {
    let mut app = app_with_results();
    press(&mut app, KeyCode::Char('s'));
    for _ in 0..40 {
        press(&mut app, KeyCode::Backspace);
    }
    type_text(&mut app, "bad/name");
    assert_eq!(press(&mut app, KeyCode::Enter), Effect::None);
    assert!(matches!(&app.mode, Mode::SaveName { error: Some(_), .. }));
    for _ in 0..5 {
        press(&mut app, KeyCode::Backspace);
    }
    type_text(&mut app, "-clay");
    assert_eq!(
        press(&mut app, KeyCode::Enter),
        Effect::SavePreset {
            name: "bad-clay".to_string(),
            overwrite: false
        }
    );
}

#[test]
fn stale_generations_are_never_displayed() {
    let mut app = app_with_results();
    assert!(!app.accept_results(synthetic_results(3), 4));
    assert_eq!(app.results.as_ref().map(|r| r.generation), Some(1));
    assert!(app.accept_results(synthetic_results(4), 4));
    assert_eq!(app.results.as_ref().map(|r| r.generation), Some(4));
}
