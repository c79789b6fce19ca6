//! The level runs of the paper-reference Winkler model hold their numbers: resonances, peaks,
//! distortion, time without contact and transfer-spectrum samples at three drive levels,
//! recorded from the implementation before the hot path was restructured (docs/dynamics.md,
//! "Performance"). The units are the paper-reference fit stored in `tests/data`, so the
//! digest does not depend on the contact solver.

mod common;

use std::path::Path;

use common::paper_sweep;
use vibrocontact::dynamics::files::read_units_csv;
use vibrocontact::dynamics::{Drive, RunOptions, Winkler, run_level};
use vibrocontact::monitor::Monitor;
use vibrocontact::spectra::{SpectraOptions, level_spectra};

/// The numbers one level is held to.
struct Digest {
    level_pct: f64,
    resonance_hz: f64,
    peak_m_per_n: f64,
    distortion: f64,
    decoupled_time_s: f64,
    episodes: usize,
    min_contact_force_n: f64,
    /// |H| at bins 1/8, 3/8, 5/8 and 7/8 of the transfer, in m/N.
    transfer_m_per_n: [f64; 4],
    /// Plate displacement at samples 6000, 12000, 18000 and 24000, in m.
    displacement_m: [f64; 4],
}

fn digest(model: &Winkler, level_pct: f64) -> Digest {
    let sweep = paper_sweep();
    let drive = Drive::new(sweep, level_pct, 275e3).unwrap();
    let run = run_level(model, &drive, &RunOptions::default(), &Monitor::none()).unwrap();
    let spectra = level_spectra(&run, &sweep, &SpectraOptions::default()).unwrap();
    let h = &spectra.transfer.amplitude_m_per_n;
    let bin = |eighths: usize| h[eighths * h.len() / 8];
    Digest {
        level_pct,
        resonance_hz: spectra.resonance.frequency_hz,
        peak_m_per_n: spectra.resonance.peak_amplitude_m_per_n,
        distortion: spectra.distortion.overall,
        decoupled_time_s: run.decoupling.decoupled_time_s,
        episodes: run.decoupling.episodes,
        min_contact_force_n: run.decoupling.min_contact_force_n,
        transfer_m_per_n: [bin(1), bin(3), bin(5), bin(7)],
        displacement_m: [6000, 12000, 18000, 24000].map(|k| run.displacement_m[k]),
    }
}

/// Recorded from the implementation before the hot-path rewrite (Winkler::unit_forces and the
/// RK4 stage loops, docs/dynamics.md "Performance"), printed with `{:e}` (shortest round trip).
const RECORDED: [Digest; 3] = [
    Digest {
        level_pct: 10.0,
        resonance_hz: 6.029266341063444e1,
        peak_m_per_n: 8.508012822660965e-9,
        distortion: 3.586620970070776e-2,
        decoupled_time_s: 0e0,
        episodes: 0,
        min_contact_force_n: 2.344673246679522e5,
        transfer_m_per_n: [
            2.1072420359036e-9,
            2.8266125025164815e-9,
            6.096055593148972e-9,
            4.23042227488517e-9,
        ],
        displacement_m: [
            9.303301022025574e-4,
            9.058769392856131e-4,
            7.067678182540693e-4,
            9.366995847779151e-4,
        ],
    },
    Digest {
        level_pct: 50.0,
        resonance_hz: 5.652742337075656e1,
        peak_m_per_n: 9.51616340526374e-9,
        distortion: 6.10973088062224e-1,
        decoupled_time_s: 4.23999999999981e-1,
        episodes: 135,
        min_contact_force_n: 0e0,
        transfer_m_per_n: [
            2.122046639518268e-9,
            2.903162597848607e-9,
            8.458779926288155e-9,
            4.263778083667571e-9,
        ],
        displacement_m: [
            9.087378406747056e-4,
            7.604693913176732e-4,
            -1.545063559013834e-4,
            9.379590028307502e-4,
        ],
    },
    Digest {
        level_pct: 90.0,
        resonance_hz: 4.437355226868374e1,
        peak_m_per_n: 1.745789909105304e-8,
        distortion: 9.148604165317549e-1,
        decoupled_time_s: 2.6474999999998925e0,
        episodes: 428,
        min_contact_force_n: 0e0,
        transfer_m_per_n: [
            1.8676310928355427e-9,
            5.422174628892832e-9,
            1.1252394499156816e-8,
            4.548623586315034e-9,
        ],
        displacement_m: [
            8.876076797782086e-4,
            -3.6925200989407782e-3,
            -5.67638707972944e-4,
            9.391646884779512e-4,
        ],
    },
];

/// Relative tolerance of every recorded value: rounding, not the model, may move them.
const RELATIVE: f64 = 1e-9;

/// `actual` within [`RELATIVE`] of `recorded`, or within `absolute` where it is near zero.
fn assert_close(what: &str, level_pct: f64, actual: f64, recorded: f64, absolute: f64) {
    let allowed = (RELATIVE * recorded.abs()).max(absolute);
    assert!(
        (actual - recorded).abs() <= allowed,
        "{level_pct} %: {what} {actual:e}, recorded {recorded:e} (allowed {allowed:e})"
    );
}

#[test]
fn the_paper_reference_level_runs_hold_their_recorded_numbers() {
    let units = read_units_csv(Path::new("tests/data/paper-reference-units.csv")).unwrap();
    let model = Winkler::new(2200.0, 320e3, &units).unwrap();
    for recorded in &RECORDED {
        let level = recorded.level_pct;
        let d = digest(&model, level);
        let close =
            |what, actual, value, absolute| assert_close(what, level, actual, value, absolute);
        close("resonance (Hz)", d.resonance_hz, recorded.resonance_hz, 0.0);
        close("peak (m/N)", d.peak_m_per_n, recorded.peak_m_per_n, 0.0);
        close("distortion", d.distortion, recorded.distortion, 1e-12);
        close(
            "time without contact (s)",
            d.decoupled_time_s,
            recorded.decoupled_time_s,
            1e-12,
        );
        close(
            "min contact force (N)",
            d.min_contact_force_n,
            recorded.min_contact_force_n,
            1e-6,
        );
        for (k, (&a, &r)) in d
            .transfer_m_per_n
            .iter()
            .zip(&recorded.transfer_m_per_n)
            .enumerate()
        {
            close(
                ["|H| at 1/8", "|H| at 3/8", "|H| at 5/8", "|H| at 7/8"][k],
                a,
                r,
                0.0,
            );
        }
        for (&a, &r) in d.displacement_m.iter().zip(&recorded.displacement_m) {
            close("displacement (m)", a, r, 1e-15);
        }
        assert_eq!(
            d.episodes, recorded.episodes,
            "{level} %: episodes without contact"
        );
    }
}
