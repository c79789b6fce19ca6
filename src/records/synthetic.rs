//! Model runs written as field records (docs/model.md#field-records): the reaction-mass
//! acceleration (the full vibrator's own reaction mass; for the plate alone a_rm = −F_d / M_rm
//! from the driving force), the plate acceleration, the pilot (the unit sweep s(t), whatever
//! shapes the actuator force) and optionally a vertical geophone at depth
//! (docs/model.md#the-signature-at-depth), each channel anti-aliased and decimated as a
//! recorder keeps it, in the CSV format that [`read_record`](super::read_record) reads.

use std::f64::consts::PI;
use std::io::Write;

use realfft::num_complex::Complex64;

use super::format::{
    BASE_PLATE_COLUMN, DEFAULT_PILOT_COLUMN, GEOPHONE_COLUMN, LEVEL_COLUMN,
    MIN_SAMPLES_PER_END_PERIOD, REACTION_MASS_COLUMN, REQUIRED_COLUMNS, TIME_COLUMN,
};
use crate::dynamics::{LevelRun, Sweep};
use crate::error::{Error, Result, require_positive};
use crate::signature::FarField;
use crate::spectra::{inverse_spectrum, linear_fft_length, low_cut_weight, spectrum};

/// What a synthetic record states about its origin.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SyntheticRecordSpec<'a> {
    /// The scenario that made it.
    pub scenario_name: &'a str,
    /// The dynamic model, as the command line names it.
    pub model_name: &'a str,
    /// How it was made (e.g. the command line), for the header comment.
    pub origin: &'a str,
    /// The sweep of the runs.
    pub sweep: &'a Sweep,
    /// Base-plate mass in kg.
    pub plate_mass_kg: f64,
    /// Reaction mass in kg.
    pub reaction_mass_kg: f64,
    /// The runs are the full vibrator's: a_rm is its reaction mass's acceleration. Otherwise
    /// (the plate alone has no reaction mass) a_rm = −F_d / M_rm.
    pub full_vibrator: bool,
    /// Keep every this-many-th sample, after an anti-alias low-pass (1: every sample).
    pub decimation: usize,
}

/// One drive level of a synthetic record.
#[derive(Debug, Clone, PartialEq)]
pub struct SyntheticSweep {
    /// Drive level in %.
    pub level_pct: f64,
    /// a_rm in m/s²: d²x_r/dt² of the full vibrator, −F_drive / M_rm of the plate alone.
    pub reaction_mass_accel_m_s2: Vec<f64>,
    /// a_bp in m/s².
    pub base_plate_accel_m_s2: Vec<f64>,
    /// The unit sweep s(t) (open loop F_drive / (L F_max); a controller shapes the drive, not
    /// the pilot).
    pub pilot: Vec<f64>,
    /// A vertical geophone at depth, in m/s (down positive), when the record has one: the
    /// far-field response to the force into the deeper ground, cut at the record's end.
    pub geophone_m_per_s: Option<Vec<f64>>,
}

/// A model run as a field record, ready to write.
#[derive(Debug, Clone, PartialEq)]
pub struct SyntheticRecord {
    /// Header comment lines (without the `#`).
    pub comments: Vec<String>,
    /// Sample rate of the record in Hz.
    pub sample_rate_hz: f64,
    /// The levels, written in sequence.
    pub sweeps: Vec<SyntheticSweep>,
}

/// A decimation must keep at least [`MIN_SAMPLES_PER_END_PERIOD`] samples per period of the
/// sweep's end frequency, so that the record can be analysed.
pub fn check_decimation(sweep: &Sweep, decimation: usize) -> Result<()> {
    let highest =
        (sweep.sample_rate_hz() / (MIN_SAMPLES_PER_END_PERIOD * sweep.end_hz())).floor() as usize;
    if (1..=highest.max(1)).contains(&decimation) {
        return Ok(());
    }
    Err(Error::invalid(
        "record decimation",
        decimation,
        &format!(
            "an integer in [1, {}] (the record must keep {MIN_SAMPLES_PER_END_PERIOD} samples \
             per period of the {} Hz sweep end)",
            highest.max(1),
            sweep.end_hz()
        ),
    ))
}

/// The synthetic record of `runs` on one sweep: a_rm (the full vibrator's reaction mass, or
/// −F_drive / M_rm for the plate alone), the plate acceleration, the pilot, each level's time
/// from 0, decimated by `spec.decimation` after a low-pass.
pub fn synthetic_record(runs: &[LevelRun], spec: &SyntheticRecordSpec) -> Result<SyntheticRecord> {
    synthetic_record_with_geophone(runs, spec, None)
}

/// [`synthetic_record`] with, when `geophone` is given, a vertical geophone at its receiver:
/// the velocity that the force into the deeper ground (minus the static load) excites through
/// the far-field response, the same as the signature's (docs/model.md#the-signature-at-depth),
/// recorded for the run's length like the other channels (what arrives after the record's end
/// is not in it; the header says how much of the sweep that is).
pub fn synthetic_record_with_geophone(
    runs: &[LevelRun],
    spec: &SyntheticRecordSpec,
    geophone: Option<&FarField>,
) -> Result<SyntheticRecord> {
    require_positive("reaction_mass_kg", spec.reaction_mass_kg)?;
    require_positive("plate_mass_kg", spec.plate_mass_kg)?;
    let sweep = spec.sweep;
    check_decimation(sweep, spec.decimation)?;
    if runs.is_empty() {
        return Err(Error::invalid("runs", 0, "at least one drive-level run"));
    }
    let mut sweeps: Vec<SyntheticSweep> = Vec::with_capacity(runs.len());
    for run in runs {
        if run.is_empty()
            || run.sample_rate_hz != sweep.sample_rate_hz()
            || !(run.drive_amplitude_n.is_finite() && run.drive_amplitude_n > 0.0)
        {
            return Err(Error::invalid(
                "run",
                format!(
                    "{} % ({} samples at {} Hz, drive {} N)",
                    run.level_pct,
                    run.len(),
                    run.sample_rate_hz,
                    run.drive_amplitude_n
                ),
                &format!("a driven run at the sweep's {} Hz", sweep.sample_rate_hz()),
            ));
        }
        if sweeps.iter().any(|s| s.level_pct == run.level_pct) {
            return Err(Error::invalid(
                "drive level",
                run.level_pct,
                "each level once in a record",
            ));
        }
        let mut recorded_run = recorded_sweep(run, spec)?;
        if let Some(far) = geophone {
            recorded_run.geophone_m_per_s = Some(recorded_geophone(run, far, spec.decimation));
        }
        sweeps.push(recorded_run);
    }
    let sample_rate_hz = sweep.sample_rate_hz() / spec.decimation as f64;
    let mut comments = synthetic_comments(spec, runs.len() > 1, sample_rate_hz);
    if let (Some(far), Some(run)) = (geophone, runs.first()) {
        comments.push(geophone_comment(far, sweep, run.len()));
    }
    Ok(SyntheticRecord {
        comments,
        sample_rate_hz,
        sweeps,
    })
}

/// The geophone of `run` through `far`, for the run's samples, anti-aliased and decimated.
fn recorded_geophone(run: &LevelRun, far: &FarField, decimation: usize) -> Vec<f64> {
    let ground_n: Vec<f64> = run
        .forces
        .ground_force_n
        .iter()
        .map(|f| f - run.static_force_n)
        .collect();
    let mut velocity = far.geophone_velocity_m_per_s(&ground_n, run.sample_rate_hz);
    velocity.truncate(run.len());
    recorded(&velocity, run.sample_rate_hz, decimation, 0)
}

/// The header line of the geophone column: the receiver, and how much of the sweep arrives
/// after the record's end (`samples` long).
fn geophone_comment(far: &FarField, sweep: &Sweep, samples: usize) -> String {
    let record_end_s = (samples.saturating_sub(1)) as f64 / sweep.sample_rate_hz();
    let late_s = (sweep.duration_s() + far.travel_time_s - record_end_s).max(0.0);
    let cut = if late_s > 0.0 {
        format!(
            "; the sweep's last {:.0} ms arrive after the record's end and are not recorded \
             (a quiet tail of at least {:.3} s would hold them)",
            1e3 * late_s.min(sweep.duration_s()),
            far.travel_time_s
        )
    } else {
        String::new()
    };
    format!(
        "{GEOPHONE_COLUMN} = a vertical geophone {:.1} m below the plate (V_p {:.1} m/s, travel \
             time {:.2} ms, t* {:.2} ms): the far-field P wave of the force into the deeper ground \
             (docs/model.md#the-signature-at-depth){cut}",
        far.receiver.depth_m,
        far.p_wave_speed_m_per_s,
        1e3 * far.travel_time_s,
        1e3 * far.attenuation_time_s
    )
}

/// One run as recorded: a_rm, a_bp and the pilot, anti-aliased and decimated.
fn recorded_sweep(run: &LevelRun, spec: &SyntheticRecordSpec) -> Result<SyntheticSweep> {
    let fs = run.sample_rate_hz;
    let dynamic_m: Vec<f64> = run
        .displacement_m
        .iter()
        .map(|x| x - run.static_displacement_m)
        .collect();
    let reaction_mass_accel_m_s2 = if spec.full_vibrator {
        let stroke_m = &run.forces.reaction_stroke_m;
        if stroke_m.len() != run.len() {
            return Err(Error::invalid(
                "run",
                format!(
                    "{} % with {} reaction-mass samples of {}",
                    run.level_pct,
                    stroke_m.len(),
                    run.len()
                ),
                "a full-vibrator run with the reaction mass recorded at every sample",
            ));
        }
        // x_r − x_r,static = (x_r − x_b) + (x_b − x_s): the stroke plus the plate's motion.
        let reaction_m: Vec<f64> = stroke_m
            .iter()
            .zip(&dynamic_m)
            .map(|(s, x)| s + x)
            .collect();
        recorded(&reaction_m, fs, spec.decimation, 2)
    } else {
        let a_rm: Vec<f64> = run
            .drive_force_n
            .iter()
            .map(|f| -f / spec.reaction_mass_kg)
            .collect();
        recorded(&a_rm, fs, spec.decimation, 0)
    };
    Ok(SyntheticSweep {
        level_pct: run.level_pct,
        reaction_mass_accel_m_s2,
        base_plate_accel_m_s2: recorded(&dynamic_m, fs, spec.decimation, 2),
        pilot: recorded(&pilot(spec.sweep, run.len()), fs, spec.decimation, 0),
        geophone_m_per_s: None,
    })
}

/// The pilot s(t_k) of `samples` samples: the unit sweep the controller is given, which under
/// open loop is also F_drive / (L F_max).
fn pilot(sweep: &Sweep, samples: usize) -> Vec<f64> {
    (0..samples)
        .map(|k| sweep.signal(sweep.time_s(k)))
        .collect()
}

fn synthetic_comments(spec: &SyntheticRecordSpec, split: bool, sample_rate_hz: f64) -> Vec<String> {
    let s = spec.sweep;
    let sampling = if spec.decimation > 1 {
        format!(
            "{sample_rate_hz} Hz (every {}th sample of the model's {} Hz)",
            spec.decimation,
            s.sample_rate_hz()
        )
    } else {
        format!("{sample_rate_hz} Hz")
    };
    let pass_hz = ANTI_ALIAS_PASS_FRACTION * 0.5 * sample_rate_hz;
    let mut comments = vec![
        "vibrocontact field record (docs/model.md#field-records). SYNTHETIC: computed by a model \
         run, not measured."
            .to_string(),
        format!(
            "scenario: {} ({} model)",
            spec.scenario_name, spec.model_name
        ),
        format!("made by: {}", spec.origin),
        format!(
            "masses: reaction_mass_kg = {}, plate_mass_kg = {}",
            spec.reaction_mass_kg, spec.plate_mass_kg
        ),
        format!(
            "sweep: {} to {} Hz over {} s, {} s cosine tapers, {} s quiet tail; sampled at {sampling}",
            s.start_hz(),
            s.end_hz(),
            s.duration_s(),
            s.taper_s(),
            s.tail_s()
        ),
        format!(
            "columns: {TIME_COLUMN} from each sweep's start; {REACTION_MASS_COLUMN} = {}; \
             {BASE_PLATE_COLUMN} = d2/dt2 of the model's plate displacement (down positive); \
             {DEFAULT_PILOT_COLUMN} = the normalised sweep s(t)",
            if spec.full_vibrator {
                "d2/dt2 of the full vibrator's reaction-mass displacement (down positive)"
            } else {
                "-F_drive / M_rm (the plate-only model has no reaction mass: tied to the drive)"
            }
        ),
        format!(
            "every channel is low-passed as by a recorder's anti-alias filter: flat to {pass_hz} Hz, \
             zero at {} Hz",
            0.5 * sample_rate_hz
        ),
    ];
    if split {
        comments.push(format!(
            "{LEVEL_COLUMN} splits the drive levels, written in sequence"
        ));
    }
    comments
}

/// Share of the record's Nyquist frequency passed unchanged by the anti-alias filter.
const ANTI_ALIAS_PASS_FRACTION: f64 = 0.8;

/// A channel as an anti-aliased recorder keeps it: `signal` (sampled at `sample_rate_hz`)
/// differentiated `derivative_order` times in time, low-passed with zero phase (1 up to
/// [`ANTI_ALIAS_PASS_FRACTION`] of the record's Nyquist frequency, a raised cosine to 0 at it),
/// and every `factor`-th sample kept. The plate acceleration is recorded as the second
/// derivative of the model's displacement: point samples of the RK4 acceleration alias the
/// kinks of the contact springs into the band (measured in docs/field-records.md).
fn recorded(signal: &[f64], sample_rate_hz: f64, factor: usize, derivative_order: i32) -> Vec<f64> {
    let n = linear_fft_length(signal.len());
    let df_hz = sample_rate_hz / n as f64;
    let nyquist_hz = 0.5 * sample_rate_hz / factor as f64;
    let corners_hz = [ANTI_ALIAS_PASS_FRACTION * nyquist_hz, nyquist_hz];
    let filtered: Vec<Complex64> = spectrum(signal, n)
        .iter()
        .enumerate()
        .map(|(k, a)| {
            let f_hz = k as f64 * df_hz;
            let gain = 1.0 - low_cut_weight(f_hz, corners_hz);
            a * Complex64::new(0.0, 2.0 * PI * f_hz).powi(derivative_order) * gain
        })
        .collect();
    let smooth = inverse_spectrum(&filtered, n);
    smooth[..signal.len()]
        .iter()
        .step_by(factor)
        .copied()
        .collect()
}

impl SyntheticRecord {
    /// Write the record as CSV: the comment lines, the header, then every level in sequence
    /// (with a `drive_level_pct` column when there are several); 9 significant digits.
    pub fn write_csv(&self, w: &mut dyn Write) -> std::io::Result<()> {
        for c in &self.comments {
            writeln!(w, "# {c}")?;
        }
        let split = self.sweeps.len() > 1;
        let geophone = self.sweeps.iter().all(|s| s.geophone_m_per_s.is_some());
        let mut header = REQUIRED_COLUMNS.join(",");
        header.push(',');
        header.push_str(DEFAULT_PILOT_COLUMN);
        if geophone {
            header.push(',');
            header.push_str(GEOPHONE_COLUMN);
        }
        if split {
            header.push(',');
            header.push_str(LEVEL_COLUMN);
        }
        writeln!(w, "{header}")?;
        for s in &self.sweeps {
            for k in 0..s.base_plate_accel_m_s2.len() {
                write!(
                    w,
                    "{},{:.8e},{:.8e},{:.8e}",
                    k as f64 / self.sample_rate_hz,
                    s.reaction_mass_accel_m_s2[k],
                    s.base_plate_accel_m_s2[k],
                    s.pilot[k]
                )?;
                if let (true, Some(g)) = (geophone, &s.geophone_m_per_s) {
                    write!(w, ",{:.8e}", g[k])?;
                }
                if split {
                    write!(w, ",{}", s.level_pct)?;
                }
                writeln!(w)?;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Samples of `f` at `fs` for `n` samples.
    fn sampled(n: usize, fs: f64, f: impl Fn(f64) -> f64) -> Vec<f64> {
        (0..n).map(|k| f(k as f64 / fs)).collect()
    }

    #[test]
    fn a_recorded_channel_keeps_the_band_and_removes_what_would_alias() {
        let fs = 2000.0;
        let taper = |t: f64| (PI * t / 4.0).sin().powi(2);
        let w = 2.0 * PI * 60.0;
        let wanted = |t: f64| taper(t) * (w * t).sin();
        let signal = sampled(8001, fs, |t| {
            wanted(t) + 0.5 * taper(t) * (2.0 * PI * 700.0 * t).sin()
        });
        let out = recorded(&signal, fs, 4, 0);
        assert_eq!(out.len(), 2001);
        let error = out
            .iter()
            .enumerate()
            .map(|(k, v)| (v - wanted(4.0 * k as f64 / fs)).abs())
            .fold(0.0, f64::max);
        assert!(error < 1e-3, "largest error {error}");
        // d/dt of taper · sin(wt), the taper's own slope included.
        let slope =
            |t: f64| PI / 4.0 * (PI * t / 2.0).sin() * (w * t).sin() + taper(t) * w * (w * t).cos();
        let derivative = recorded(&signal, fs, 4, 1);
        let error = derivative
            .iter()
            .enumerate()
            .map(|(k, v)| (v - slope(4.0 * k as f64 / fs)).abs())
            .fold(0.0, f64::max);
        assert!(error < 1e-3 * w, "largest error {error}");
    }
}
