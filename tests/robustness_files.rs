//! No data lost (issue 6): a `vibrocontact` process killed (SIGKILL) at any moment while it
//! replaces a large output leaves either the old complete file or the new complete one, never
//! a partial one.

use std::process::{Command, Stdio};
use std::time::Instant;

use vibrocontact::atomic_file::Overwrite;
use vibrocontact::pipeline::build_surface;
use vibrocontact::scenario::Scenario;
use vibrocontact::surface::io::read_surface;

/// The grid of the surfaces written: 450 x 900 cells, a 9 MB CSV.
const GRID_MM: &str = "2";

/// Heights of the paper-reference surface with `seed` on the test grid, as the command writes it.
fn heights(seed: u64) -> Vec<f64> {
    let mut s = Scenario::paper_reference().surface;
    s.grid_spacing_m = 2e-3;
    s.seed = seed;
    build_surface(&s).unwrap().heights_m().to_vec()
}

fn write_surface(seed: u64, path: &str) -> std::process::Child {
    Command::new(env!("CARGO_BIN_EXE_vibrocontact"))
        .args([
            "--force",
            "surface",
            "--grid-mm",
            GRID_MM,
            "--seed",
            &seed.to_string(),
            "--out",
            path,
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("the binary runs")
}

#[cfg(unix)]
#[test]
fn a_process_killed_while_replacing_a_file_leaves_the_old_or_the_new_one_whole() {
    let dir = tempfile::tempdir().unwrap();
    let target = dir.path().join("surface.csv");
    let path = target.to_string_lossy().into_owned();
    let (old, new) = (heights(1), heights(2));
    // The old file, complete; and how long a whole run takes.
    let started = Instant::now();
    assert!(write_surface(1, &path).wait().unwrap().success());
    let whole_run = started.elapsed();
    // Kill moments spread over the whole run and a little beyond (seeded, so reproducible; any
    // moment must be safe).
    let mut state: u64 = 0x2545_f491_4f6c_dd1d;
    let (mut old_seen, mut new_seen) = (0, 0);
    for attempt in 0..24 {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        let fraction = (state % 1000) as f64 / 1000.0 * 1.3;
        let mut child = write_surface(if attempt % 2 == 0 { 2 } else { 1 }, &path);
        std::thread::sleep(whole_run.mul_f64(fraction));
        // SIGKILL: no handler, no unwinding, no cleanup.
        let _ = child.kill();
        let _ = child.wait();
        let found = read_surface(&target, 2e-3)
            .unwrap_or_else(|e| panic!("attempt {attempt}: a partial file: {e}"))
            .heights_m()
            .to_vec();
        if found == old {
            old_seen += 1;
        } else if found == new {
            new_seen += 1;
        } else {
            panic!("attempt {attempt}: the file is neither the old nor the new surface");
        }
        // Whatever was left behind is a temporary file, never the target's name.
        for entry in std::fs::read_dir(dir.path()).unwrap() {
            let name = entry.unwrap().file_name().to_string_lossy().into_owned();
            assert!(name == "surface.csv" || name.starts_with(".tmp"), "{name}");
        }
    }
    eprintln!(
        "a whole run took {:.2} s; after the kills: {old_seen} x seed 1, {new_seen} x seed 2",
        whole_run.as_secs_f64()
    );
}

/// The environment variable that turns this test binary into the saving child of the test below.
const SAVER: &str = "VIBROCONTACT_TEST_SAVER";

/// Two scenarios that differ in a value a reload shows: the old and the new preset.
fn preset_versions() -> [Scenario; 2] {
    let old = Scenario::paper_reference();
    let mut new = old.clone();
    new.surface.seed = 2;
    new.description = "the new version of the preset".repeat(40);
    [old, new]
}

/// Not a test: the child process of the test below, run with `VIBROCONTACT_TEST_SAVER` set. It
/// saves the two versions of preset `killed` in turn, forever, until it is killed; without the
/// variable it does nothing.
#[test]
#[ignore = "the child process of a_process_killed_while_saving_a_preset_leaves_the_old_or_the_new_one_whole"]
fn preset_saver_child() {
    if std::env::var_os(SAVER).is_none() {
        return;
    }
    let versions = preset_versions();
    for i in 0.. {
        vibrocontact::presets::save(&versions[i % 2], "killed", Overwrite::Allow)
            .expect("the child saves");
    }
}

#[cfg(unix)]
#[test]
fn a_process_killed_while_saving_a_preset_leaves_the_old_or_the_new_one_whole() {
    let dir = tempfile::tempdir().unwrap();
    let [old, new] = preset_versions();
    let path = dir.path().join("killed.ron");
    std::fs::write(&path, old.to_ron()).unwrap();
    let (mut old_seen, mut new_seen) = (0, 0);
    let mut state: u64 = 0x9e37_79b9_7f4a_7c15;
    for attempt in 0..30 {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        let mut child = Command::new(std::env::current_exe().unwrap())
            .args(["--exact", "preset_saver_child", "--ignored", "--nocapture"])
            .env(SAVER, "1")
            .env("VIBROCONTACT_PRESET_DIR", dir.path())
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("the test binary runs");
        std::thread::sleep(std::time::Duration::from_millis(20 + state % 80));
        // SIGKILL in the middle of the saving loop: no handler, no unwinding, no cleanup.
        let _ = child.kill();
        let _ = child.wait();
        let found = Scenario::load(&path)
            .unwrap_or_else(|e| panic!("attempt {attempt}: a broken preset: {e}"));
        if found.surface.seed == new.surface.seed && found.description == new.description {
            new_seen += 1;
        } else if found.surface.seed == old.surface.seed && found.description == old.description {
            old_seen += 1;
        } else {
            panic!("attempt {attempt}: the preset is neither the old nor the new version");
        }
    }
    eprintln!("after the kills: {old_seen} x old, {new_seen} x new");
    assert!(new_seen > 0, "the child never saved the new version");
}
