//! The Forces view, the Vibrator rows, the damping report and the forces' export; and the
//! worker updating the Forces view when a key switches to the full vibrator.

use super::worker::until_done;
use super::*;

/// The parameter row of registry key `key`.
fn select_param(app: &mut App, key: &str) {
    app.selected = app
        .rows
        .iter()
        .position(|r| matches!(r, Row::Param(p) if p.key == key))
        .expect(key);
}

#[test]
fn forces_tab_at_80_by_24() {
    let mut app = app_with_results();
    press(&mut app, KeyCode::Char('5'));
    assert_eq!(app.tab, Tab::Forces);
    let screen = render(&mut app, 80, 24);
    for text in [
        "Force",
        "Forces 90 %",
        "contact",
        "ground",
        "drive",
        "kN/Hz",
    ] {
        assert!(screen.contains(text), "{text} missing:\n{screen}");
    }
    insta::assert_snapshot!(screen);
}

#[test]
fn forces_tab_at_100_by_30() {
    let mut app = app_with_results();
    press(&mut app, KeyCode::Char('5'));
    press(&mut app, KeyCode::Char('['));
    let screen = render(&mut app, 100, 30);
    assert!(
        screen.contains("Forces 50 %") && screen.contains("rms 2.5 %"),
        "the selected level and its differences:\n{screen}"
    );
    insta::assert_snapshot!(screen);
}

#[test]
fn vibrator_rows_at_80_by_24_and_100_by_30() {
    let mut app = app_with_results();
    select_param(&mut app, "vibrator.kind");
    assert_eq!(app.row_value(app.selected_row()), "plate only");
    assert_eq!(press(&mut app, KeyCode::Right), Effect::Recompute);
    assert_eq!(
        app.scenario.vibrator.kind,
        vibrocontact::scenario::VibratorKind::Full
    );
    for _ in 0..3 {
        press(&mut app, KeyCode::Down);
    }
    let small = render(&mut app, 80, 24);
    for text in [
        "Vibrator",
        "*vibrator",
        "full",
        "reaction mass",
        "vehicle bounce",
        "2.5 Hz",
    ] {
        assert!(small.contains(text), "{text} missing:\n{small}");
    }
    insta::assert_snapshot!("vibrator_rows_at_80_by_24", small);
    select_param(&mut app, "vibrator.stroke_limit_m");
    let large = render(&mut app, 100, 30);
    for text in [
        "hold-down",
        "air bags",
        "vehicle bounce",
        "stroke limit",
        "50 mm",
    ] {
        assert!(large.contains(text), "{text} missing:\n{large}");
    }
    insta::assert_snapshot!("vibrator_rows_at_100_by_30", large);
    select_param(&mut app, "ground.damping");
    press(&mut app, KeyCode::Right);
    assert_eq!(app.row_value(app.selected_row()), "radiation");
    press(&mut app, KeyCode::Char('r'));
    assert_eq!(app.row_value(app.selected_row()), "calibrated");
}

#[test]
fn the_status_line_carries_the_damping_and_the_stroke_breach() {
    let mut app = app_with_results();
    let screen = render(&mut app, 140, 36);
    let status = screen.lines().nth(35).unwrap();
    assert!(
        status.contains("stroke 6.2 cm > 5 cm at 90 %") && status.contains("radiation, zeta 0.58"),
        "{status}"
    );
    // Narrower, what does not fit whole is left out, never cut.
    let screen = render(&mut app, 100, 30);
    let status = screen.lines().nth(29).unwrap();
    assert!(
        status.contains("curve full 5 mm, spectra too")
            && status.contains("radiation, zeta 0.58")
            && status.contains("? help"),
        "{status}"
    );
    assert!(!status.contains("stroke"), "{status}");
}

#[test]
fn details_overlay() {
    let mut app = app_with_results();
    press(&mut app, KeyCode::Char('d'));
    assert_eq!(app.mode, Mode::Details);
    let screen = render(&mut app, 80, 24);
    for text in [
        "damping: radiation, radiation dashpot 2.45 MN s/m",
        "Lysmer K_L 5.50e8",
        "curve tangent k_t 5.10e8",
        "6.2 cm > 5 cm",
    ] {
        assert!(screen.contains(text), "{text} missing:\n{screen}");
    }
    insta::assert_snapshot!(screen);
    press(&mut app, KeyCode::Char('x'));
    assert_eq!(app.mode, Mode::Normal);
}

#[test]
fn export_writes_the_forces_chart_with_its_four_series() {
    let mut app = app_with_results();
    press(&mut app, KeyCode::Char('5'));
    let (_, layout) = render_with_layout(&mut app, 100, 30);
    let drawn = layout
        .charts
        .iter()
        .find(|c| c.pane == view::ChartPane::Forces)
        .expect("the forces chart is drawn");
    let parent = tempfile::tempdir().unwrap();
    let dir = crate::tui::export::export(&app, parent.path()).unwrap();
    let csv = std::fs::read_to_string(dir.join("forces.csv")).unwrap();
    let mut names: Vec<&str> = csv
        .lines()
        .skip(1)
        .filter_map(|l| l.split(',').next())
        .map(|name| name.trim_matches('"'))
        .collect();
    names.dedup();
    assert_eq!(
        names,
        [
            "drive Fd",
            "weighted sum -(Mr ar + Mb ab)",
            "force into the ground",
            "contact force Fc - Fs"
        ]
    );
    let rows: usize = drawn.chart.series.iter().map(|s| s.points.len()).sum();
    assert_eq!(csv.lines().count() - 1, rows);
    assert!(dir.join("forces.png").exists() && dir.join("forces.svg").exists());
}

/// A cheap scenario: a coarse grid, two levels.
fn coarse_reference() -> Scenario {
    let mut s = Scenario::paper_reference();
    s.surface.grid_spacing_m = 0.05;
    s.drive_levels_pct = vec![10.0, 90.0];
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

#[test]
fn switching_to_the_full_vibrator_updates_the_forces_view() {
    let mut worker = Worker::spawn(Fault::None);
    let mut app = App::new(coarse_reference(), None);
    run_to_done(&mut worker, &mut app);
    press(&mut app, KeyCode::Char('5'));
    let plate = app.results.clone().expect("plate-only results");
    assert!(!plate.full_vibrator);
    assert_eq!(plate.forces.len(), 2);
    let before = render(&mut app, 100, 30);
    assert!(before.contains("-Mb ab"), "{before}");
    // The plate alone: -Mb ab = (Fc - Fs) - Fd, so the weighted sum misses the whole drive.
    let plate_error = plate.forces[1].report.weighted_sum_error.rms_pct_of_drive;
    assert!(plate_error > 50.0, "{plate_error}");
    select_param(&mut app, "vibrator.kind");
    assert_eq!(press(&mut app, KeyCode::Right), Effect::Recompute);
    run_to_done(&mut worker, &mut app);
    let full = app.results.clone().expect("full-vibrator results");
    assert!(full.full_vibrator);
    assert!(
        full.model_summary.starts_with("full vibrator on Winkler"),
        "{}",
        full.model_summary
    );
    let full_error = full.forces[1].report.weighted_sum_error.rms_pct_of_drive;
    assert!(
        full_error < 0.2 * plate_error,
        "the weighted sum estimates the contact force: {full_error} % vs {plate_error} %"
    );
    assert!(full.forces[1].report.reaction_stroke_peak_m > 0.0);
    let after = render(&mut app, 100, 30);
    assert!(
        after.contains("weighted sum") && !after.contains("-Mb ab"),
        "{after}"
    );
    assert_ne!(before, after);
}
