//! What `sweep` says on standard error: per level the resonance, distortion and contact, the
//! full vibrator's forces and stroke, and the `--timing` table of the stages.

use std::time::Duration;

use serde::Serialize;
use vibrocontact::dynamics::{LevelForces, LevelRun};
use vibrocontact::monitor::Monitor;
use vibrocontact::pipeline::{DampedModel, DriveSettings, stage};
use vibrocontact::spectra::LevelSpectra;

use crate::cli::common::timing_line;

/// Wall time of each stage.
#[derive(Debug, Default, Serialize)]
pub struct Timings {
    curve_s: f64,
    flat_punch_s: f64,
    fit_s: f64,
    damping_s: f64,
    runs_s: f64,
    spectra_s: f64,
    total_s: f64,
}

impl Timings {
    /// The stage timings `monitor` collected, and its time since it started.
    pub fn of(monitor: &Monitor) -> Self {
        let secs = |stages: &[&str]| {
            stages
                .iter()
                .map(|stage| monitor.elapsed_in(stage))
                .sum::<Duration>()
                .as_secs_f64()
        };
        Timings {
            curve_s: secs(&[stage::SURFACE, stage::CURVE]),
            flat_punch_s: secs(&[stage::FLAT_PUNCH]),
            fit_s: secs(&[stage::FIT]),
            damping_s: secs(&[stage::DAMPING]),
            runs_s: secs(&[stage::LEVELS]),
            spectra_s: secs(&[stage::SPECTRA]),
            total_s: monitor.elapsed_since_start().as_secs_f64(),
        }
    }
}

/// One line per level on standard error: resonance, distortion and loss of contact.
pub fn report_levels(damped: &DampedModel, runs: &[LevelRun], spectra: &[LevelSpectra]) {
    let d = &damped.damping;
    let how = match (d.search, d.search_level_pct) {
        (Some(s), Some(level)) if !s.contact_kept => format!(
            "automatic damping searched at {level} % drive, but contact is lost there even at the search's limit"
        ),
        (Some(s), Some(level)) => format!(
            "automatic damping searched at {level} % drive: just keeps contact there ({} sweeps)",
            s.runs
        ),
        _ => d.choice.to_string(),
    };
    eprintln!(
        "{} model, {} unit(s), {} = {:.4} ({how})",
        damped.model.name(),
        damped.model.unit_count(),
        d.quantity,
        d.value
    );
    for (run, s) in runs.iter().zip(spectra) {
        let c = &run.decoupling;
        let contact = match (c.first_decoupled_s, c.first_decoupled_frequency_hz) {
            (Some(t), Some(f)) => format!(
                "decoupled for {:.3} s in {} episodes from t = {:.2} s ({:.1} Hz), up to {:.3} mm clear",
                c.decoupled_time_s,
                c.episodes,
                t,
                f,
                c.max_separation_m * 1e3
            ),
            _ => format!(
                "always in contact (min contact force {:.1} kN)",
                c.min_contact_force_n / 1e3
            ),
        };
        eprintln!(
            "  {:>5.1} %  resonance {:6.2} Hz  peak {:.3e} m/N  distortion {:5.1} %  {contact}",
            run.level_pct,
            s.resonance.frequency_hz,
            s.resonance.peak_amplitude_m_per_n,
            100.0 * s.distortion.overall
        );
    }
}

/// Per level on standard error, for the full vibrator: the weighted sum's error, the ground
/// force's difference, and the stroke against its limit (a breach is a result, not an error).
pub fn report_forces(damped: &DampedModel, forces: &[LevelForces]) {
    let d = &damped.damping;
    eprintln!(
        "damping {}: total dashpot {:.3e} N s/m, trapped mass {:.0} kg, system damping ratio {:.3}; stiffness check: Lysmer K_L {:.3e}, curve tangent at the static load {:.3e}{} N/m",
        d.choice,
        d.dashpot_ns_per_m,
        d.trapped_mass_kg,
        d.system_damping_ratio,
        d.lysmer_stiffness_n_per_m,
        d.tangent_stiffness_n_per_m,
        d.flat_punch_stiffness_n_per_m
            .map_or(String::new(), |k| format!(", flat punch K_h {k:.3e}"))
    );
    let Some(bodies) = damped.model.bodies() else {
        return;
    };
    eprintln!(
        "full vibrator: reaction mass {:.0} kg, vehicle {:.0} kg{}",
        bodies.reaction.map_or(0.0, |r| r.mass_kg),
        bodies.vehicle_mass_kg(),
        if bodies.vehicle.is_some() {
            " on air bags"
        } else {
            " as a constant force"
        }
    );
    for f in forces {
        let breach = match f.stroke_breach_s {
            Some(t) => format!(
                "BEYOND the {:.0} mm limit from t = {t:.2} s",
                f.stroke_limit_m * 1e3
            ),
            None => format!("within the {:.0} mm limit", f.stroke_limit_m * 1e3),
        };
        eprintln!(
            "  {:>5.1} %  weighted sum - (Fc - Fs): rms {:.2} %, peak {:.2} % of drive; ground - contact: rms {:.2} %; stroke {:.1} mm {breach}; vehicle {:.2} mm",
            f.level_pct,
            f.weighted_sum_error.rms_pct_of_drive,
            f.weighted_sum_error.peak_pct_of_drive,
            f.ground_minus_contact.rms_pct_of_drive,
            f.reaction_stroke_peak_m * 1e3,
            f.vehicle_peak_m * 1e3
        );
    }
}

pub fn report_timing(t: &Timings, damped: &DampedModel, settings: &DriveSettings, levels: usize) {
    let secs = Duration::from_secs_f64;
    eprintln!("timing:");
    timing_line(
        "curve",
        "quasistatic contact (or --curve file)",
        secs(t.curve_s),
    );
    if t.flat_punch_s > 0.0 {
        timing_line(
            "flat punch",
            "K_h of the footprint, one solve",
            secs(t.flat_punch_s),
        );
    }
    timing_line(
        "fit",
        &format!("{} unit(s)", damped.model.unit_count()),
        secs(t.fit_s),
    );
    let searches = damped.damping.search.map_or(0, |s| s.runs);
    timing_line(
        "damping",
        &format!("{searches} search sweep(s)"),
        secs(t.damping_s),
    );
    timing_line(
        "levels",
        &format!(
            "{levels} level(s), RK4 step {:.3} ms",
            settings.run.step_s(&settings.sweep) * 1e3
        ),
        secs(t.runs_s),
    );
    timing_line(
        "spectra",
        "transfer, resonance, distortion",
        secs(t.spectra_s),
    );
    timing_line("total", "", secs(t.total_s));
}
