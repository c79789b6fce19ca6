//! `vibrocontact preset list | show | check`, run as a user runs them, with the user preset
//! folder pointed at a scratch folder.

use std::path::Path;
use std::process::{Command, Output};

use vibrocontact::presets::SHIPPED;

/// Run the binary with `VIBROCONTACT_PRESET_DIR` set to `user_dir`.
fn vibrocontact(user_dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_vibrocontact"))
        .args(args)
        .env("VIBROCONTACT_PRESET_DIR", user_dir)
        .output()
        .expect("the binary runs")
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

fn shipped_text(name: &str) -> &'static str {
    SHIPPED.iter().find(|(n, _)| *n == name).unwrap().1
}

#[test]
fn list_shows_shipped_and_user_presets_with_their_origin() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("my-site.ron"),
        shipped_text("paper-reference").replace(
            "description: \"The paper's reference contact:",
            "description: \"Measured at my site:",
        ),
    )
    .unwrap();
    std::fs::write(dir.path().join("broken.ron"), "(version: 1,").unwrap();
    let out = vibrocontact(dir.path(), &["preset", "list"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let listing = text(&out.stdout);
    for (name, _) in SHIPPED {
        let line = listing
            .lines()
            .find(|l| l.split_whitespace().next() == Some(name))
            .unwrap_or_else(|| panic!("{name} not listed:\n{listing}"));
        assert!(line.contains("shipped"), "{line}");
    }
    let mine = listing.lines().find(|l| l.starts_with("my-site")).unwrap();
    assert!(
        mine.contains("user") && mine.contains("Measured at my site"),
        "{mine}"
    );
    let broken = listing.lines().find(|l| l.starts_with("broken")).unwrap();
    assert!(
        broken.contains("INVALID") && broken.contains("broken.ron:1"),
        "{broken}"
    );
    assert!(listing.contains(&dir.path().display().to_string()));
    assert!(
        listing.lines().all(|l| l.chars().count() <= 140),
        "{listing}"
    );
}

#[test]
fn show_prints_the_ron_text_of_a_name_or_a_path() {
    let dir = tempfile::tempdir().unwrap();
    let out = vibrocontact(dir.path(), &["preset", "show", "fig4a-profiles"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert_eq!(text(&out.stdout), shipped_text("fig4a-profiles"));
    let path = dir.path().join("copy.ron");
    std::fs::write(&path, "// my copy\n(version: 1)").unwrap();
    let out = vibrocontact(dir.path(), &["preset", "show", path.to_str().unwrap()]);
    assert_eq!(text(&out.stdout), "// my copy\n(version: 1)");
    let out = vibrocontact(dir.path(), &["preset", "show", "no-such-preset"]);
    assert!(!out.status.success());
    let err = text(&out.stderr);
    assert!(
        err.contains("no such preset") && err.contains("fig7-winkler"),
        "{err}"
    );
}

#[test]
fn check_passes_valid_presets() {
    let dir = tempfile::tempdir().unwrap();
    let out = vibrocontact(
        dir.path(),
        &[
            "preset",
            "check",
            "presets/fig4b-max-height.ron",
            "paper-reference",
        ],
    );
    assert!(out.status.success(), "{}", text(&out.stderr));
    let report = text(&out.stdout);
    assert!(
        report.contains("presets/fig4b-max-height.ron: ok (4 variants)"),
        "{report}"
    );
    assert!(
        report.contains("presets/paper-reference.ron: ok (0 variants)"),
        "{report}"
    );
}

#[test]
fn check_prints_every_error_with_its_position_and_fails() {
    let dir = tempfile::tempdir().unwrap();
    let several = dir.path().join("several.ron");
    let text_with_errors = shipped_text("fig4c-shear-modulus")
        .replace("poisson_ratio: 0.45", "poisson_ratio: 0.65")
        .replace(
            "\"soil.shear_modulus_pa\": 50e6",
            "\"soil.shear_modulus_pa\": 5e3",
        )
        .replace(
            "\"soil.shear_modulus_pa\": 400e6",
            "\"soil.shear_modulus\": 400e6",
        );
    std::fs::write(&several, &text_with_errors).unwrap();
    let syntax = dir.path().join("syntax.ron");
    std::fs::write(
        &syntax,
        "(\n    version: 1,\n    name: \"x\"\n    description: \"\",\n)",
    )
    .unwrap();
    let missing = dir.path().join("missing.ron");
    let good = "presets/fig4d-poisson.ron";
    let out = vibrocontact(
        dir.path(),
        &[
            "preset",
            "check",
            several.to_str().unwrap(),
            syntax.to_str().unwrap(),
            missing.to_str().unwrap(),
            good,
        ],
    );
    assert!(!out.status.success());
    let err = text(&out.stderr);
    assert!(!err.contains("panicked"), "{err}");
    let s = several.display().to_string();
    let line_of = |needle: &str| {
        text_with_errors
            .lines()
            .position(|l| l.contains(needle))
            .unwrap()
            + 1
    };
    for needle in [
        format!("{s}: soil.poisson_ratio = 0.65 is not valid"),
        format!("{s}:{}:", line_of("\"soil.shear_modulus_pa\": 5e3")),
        "variants[0] (\"G = 50 MPa\"): soil.shear_modulus_pa = 5000 is not valid: expected 1 to 100000 MPa".to_string(),
        format!("{s}:{}:", line_of("\"soil.shear_modulus\"")),
        "'soil.shear_modulus'".to_string(),
        format!("{}:4:5:", syntax.display()),
        format!("{}: No such file", missing.display()),
        "3 of 4 preset(s) failed the check".to_string(),
    ] {
        assert!(err.contains(&needle), "'{needle}' not in:\n{err}");
    }
    assert!(text(&out.stdout).contains("presets/fig4d-poisson.ron: ok (4 variants)"));
}

/// The subcommands `vibrocontact --help` lists.
fn subcommands(user_dir: &Path) -> Vec<String> {
    let help = text(&vibrocontact(user_dir, &["--help"]).stdout);
    help.lines()
        .skip_while(|l| !l.starts_with("Commands:"))
        .skip(1)
        .take_while(|l| l.starts_with("  "))
        .filter_map(|l| l.split_whitespace().next())
        .filter(|name| *name != "help")
        .map(str::to_string)
        .collect()
}

/// The extra options that keep a command with a preset fast and its output in `out`; a
/// command that gains `--preset` must be added here.
fn quick_options(command: &str, out: &Path) -> Vec<String> {
    let file = |name: &str| out.join(name).display().to_string();
    let options: Vec<String> = match command {
        "curve" => vec![
            "--grid-mm".into(),
            "20".into(),
            "--out".into(),
            file("c.csv"),
        ],
        "surface" => vec![
            "--grid-mm".into(),
            "20".into(),
            "--out".into(),
            file("s.npy"),
        ],
        "sweep" => vec![
            "--levels".into(),
            "50".into(),
            "--out".into(),
            file("t.csv"),
        ],
        "winkler" => vec!["--out".into(), file("u.csv")],
        "experiment" => vec!["--levels".into(), "50".into(), "--out".into(), file("e")],
        "calibrate" => vec!["--levels".into(), "50".into()],
        "figures" => vec!["--out".into(), out.display().to_string()],
        "tui" => vec![],
        other => panic!("`{other}` takes --preset: add its quick options to this test"),
    };
    options
}

#[test]
fn every_command_with_a_preset_option_takes_a_preset_name() {
    let user_dir = tempfile::tempdir().unwrap();
    let out = tempfile::tempdir().unwrap();
    let mut checked = Vec::new();
    for command in subcommands(user_dir.path()) {
        let help = text(&vibrocontact(user_dir.path(), &[&command, "--help"]).stdout);
        if !help.contains("--preset <NAME|FILE>") {
            assert!(
                !help.contains("--preset"),
                "{command}: --preset is not spelled NAME|FILE:\n{help}"
            );
            continue;
        }
        let mut args = vec![command.clone(), "--preset".into(), "fig7-winkler".into()];
        args.extend(quick_options(&command, out.path()));
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let run = vibrocontact(user_dir.path(), &args);
        let stderr = text(&run.stderr);
        if command == "tui" {
            // Without a terminal the explorer refuses to start, after the option was accepted;
            // opening a preset by name in a terminal is the tmux suite's.
            assert!(stderr.contains("needs a terminal"), "tui: {stderr}");
        } else {
            assert!(run.status.success(), "{args:?} failed:\n{stderr}");
        }
        checked.push(command);
    }
    for expected in [
        "curve",
        "surface",
        "sweep",
        "winkler",
        "calibrate",
        "figures",
        "tui",
    ] {
        assert!(
            checked.iter().any(|c| c == expected),
            "{expected} was not checked: {checked:?}"
        );
    }
}

#[test]
fn a_missing_preset_file_names_its_cause_once() {
    let user_dir = tempfile::tempdir().unwrap();
    let missing = user_dir.path().join("no-such-preset.ron");
    let missing = missing.display().to_string();
    for command in ["curve", "sweep", "calibrate"] {
        let run = vibrocontact(user_dir.path(), &[command, "--preset", &missing]);
        let stderr = text(&run.stderr);
        assert!(!run.status.success(), "{command}: {stderr}");
        assert!(stderr.contains(&missing), "{command}: {stderr}");
        assert_eq!(
            stderr.matches("No such file or directory").count(),
            1,
            "{command}: the cause is not given exactly once:\n{stderr}"
        );
    }
    let run = vibrocontact(user_dir.path(), &["sweep", "--preset", "no-such-name"]);
    let stderr = text(&run.stderr);
    assert!(
        stderr.contains("no such preset") && stderr.contains("fig7-winkler"),
        "{stderr}"
    );
}
