//! The drive sweep (docs/model.md#the-sweep): a linear up-sweep with cosine tapers, a quiet
//! tail, and the driving force at a drive level. The sweep's specification and its valid ranges
//! live here; the scenario's parameter registry shows these ranges, it does not restate them.

use std::f64::consts::PI;

use serde::{Deserialize, Serialize};

use super::controller::spec::ControlSpec;
use crate::error::{Error, Result, number_text, require_in_range, require_positive};

/// Valid start frequencies f1, in Hz.
pub const START_HZ_RANGE: [f64; 2] = [1.0, 200.0];
/// Valid end frequencies f2, in Hz.
pub const END_HZ_RANGE: [f64; 2] = [2.0, 400.0];
/// Valid sweep lengths T, in s.
pub const DURATION_S_RANGE: [f64; 2] = [1.0, 60.0];
/// Valid taper lengths τ, in s (at most half the longest sweep; each sweep also requires
/// τ ≤ T/2).
pub const TAPER_S_RANGE: [f64; 2] = [0.0, 30.0];
/// Longest quiet tail after a sweep, in s.
pub const MAX_TAIL_S: f64 = 60.0;
/// Highest sample rate of a sweep, in Hz.
pub const MAX_SAMPLE_RATE_HZ: f64 = 100_000.0;

/// The drive sweep as a preset states it (docs/model.md#the-sweep).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepSpec {
    /// Start frequency f1 in Hz.
    pub start_hz: f64,
    /// End frequency f2 in Hz.
    pub end_hz: f64,
    /// Sweep length T in s.
    pub duration_s: f64,
    /// Cosine taper at each end, in s.
    pub taper_s: f64,
    /// Quiet time recorded after the sweep, in s.
    pub tail_s: f64,
    /// Output sample rate in Hz.
    pub sample_rate_hz: f64,
}

impl SweepSpec {
    /// Check the sweep: f1, f2, T and τ inside [`START_HZ_RANGE`], [`END_HZ_RANGE`],
    /// [`DURATION_S_RANGE`] and [`TAPER_S_RANGE`]; f2 > f1; τ ≤ T/2; 0 ≤ tail ≤ [`MAX_TAIL_S`];
    /// 4 f2 ≤ f_s ≤ [`MAX_SAMPLE_RATE_HZ`].
    pub fn validate(&self) -> Result<()> {
        for (name, value, [low, high]) in [
            ("sweep.start_hz", self.start_hz, START_HZ_RANGE),
            ("sweep.end_hz", self.end_hz, END_HZ_RANGE),
            ("sweep.duration_s", self.duration_s, DURATION_S_RANGE),
            ("sweep.taper_s", self.taper_s, TAPER_S_RANGE),
        ] {
            require_in_range(name, value, low, high)?;
        }
        if self.end_hz <= self.start_hz {
            return Err(Error::invalid(
                "sweep.end_hz",
                number_text(self.end_hz),
                &format!("more than sweep.start_hz = {} Hz", self.start_hz),
            ));
        }
        if self.taper_s > 0.5 * self.duration_s {
            return Err(Error::invalid(
                "sweep.taper_s",
                number_text(self.taper_s),
                &format!("at most half the sweep, {} s", 0.5 * self.duration_s),
            ));
        }
        require_in_range("sweep.tail_s", self.tail_s, 0.0, MAX_TAIL_S)?;
        require_positive("sweep.sample_rate_hz", self.sample_rate_hz)?;
        if self.sample_rate_hz < 4.0 * self.end_hz || self.sample_rate_hz > MAX_SAMPLE_RATE_HZ {
            return Err(Error::invalid(
                "sweep.sample_rate_hz",
                number_text(self.sample_rate_hz),
                &format!(
                    "at least 4 x sweep.end_hz = {} Hz and at most {MAX_SAMPLE_RATE_HZ} Hz",
                    4.0 * self.end_hz
                ),
            ));
        }
        Ok(())
    }
}

/// Valid drive levels at which an automatic damping is searched, in %: a drive level, from 1 %
/// so that the range has a closed lower end that an editor can show and stop at.
pub const DAMPING_SEARCH_LEVEL_RANGE_PCT: [f64; 2] = [1.0, 100.0];

/// Whether a drive level in % is valid: finite, in (0, 100].
fn is_drive_level(level_pct: f64) -> bool {
    level_pct.is_finite() && level_pct > 0.0 && level_pct <= 100.0
}

/// Drive levels: at least one, each in (0, 100] % of the maximum drive force.
pub fn validate_levels(levels_pct: &[f64]) -> Result<()> {
    if levels_pct.is_empty() {
        return Err(Error::invalid(
            "drive_levels_pct",
            "[]",
            "at least one level in (0, 100]",
        ));
    }
    for (k, &level) in levels_pct.iter().enumerate() {
        if !is_drive_level(level) {
            return Err(Error::invalid(
                &format!("drive_levels_pct[{k}]"),
                number_text(level),
                "a percentage in (0, 100]",
            ));
        }
    }
    Ok(())
}

/// A validated linear up-sweep f1 → f2 over T seconds with cosine tapers of τ at both ends,
/// recorded at a fixed sample rate for T plus a quiet tail.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sweep {
    start_hz: f64,
    end_hz: f64,
    duration_s: f64,
    taper_s: f64,
    tail_s: f64,
    sample_rate_hz: f64,
}

impl Sweep {
    /// Validate a sweep specification (see [`SweepSpec::validate`]).
    pub fn new(spec: &SweepSpec) -> Result<Self> {
        spec.validate()?;
        Ok(Sweep {
            start_hz: spec.start_hz,
            end_hz: spec.end_hz,
            duration_s: spec.duration_s,
            taper_s: spec.taper_s,
            tail_s: spec.tail_s,
            sample_rate_hz: spec.sample_rate_hz,
        })
    }

    /// Start frequency f1 in Hz.
    pub fn start_hz(&self) -> f64 {
        self.start_hz
    }

    /// End frequency f2 in Hz.
    pub fn end_hz(&self) -> f64 {
        self.end_hz
    }

    /// Sweep length T in s.
    pub fn duration_s(&self) -> f64 {
        self.duration_s
    }

    /// Taper length τ in s.
    pub fn taper_s(&self) -> f64 {
        self.taper_s
    }

    /// Quiet tail after the sweep, in s.
    pub fn tail_s(&self) -> f64 {
        self.tail_s
    }

    /// Sample rate of the record in Hz.
    pub fn sample_rate_hz(&self) -> f64 {
        self.sample_rate_hz
    }

    /// Sample interval in s.
    pub fn sample_interval_s(&self) -> f64 {
        1.0 / self.sample_rate_hz
    }

    /// Number of samples of the record: t_k = k / f_s for k = 0 … up to T + tail inclusive.
    pub fn sample_count(&self) -> usize {
        ((self.duration_s + self.tail_s) * self.sample_rate_hz + 1e-9).floor() as usize + 1
    }

    /// Time of sample k in s.
    pub fn time_s(&self, k: usize) -> f64 {
        k as f64 / self.sample_rate_hz
    }

    /// Sweep phase in cycles, φ(t) = f1 t + (f2 − f1) t² / (2T), for 0 ≤ t ≤ T
    /// (docs/model.md#the-sweep).
    pub fn phase_cycles(&self, t_s: f64) -> f64 {
        let t = t_s.clamp(0.0, self.duration_s);
        self.start_hz * t + (self.end_hz - self.start_hz) * t * t / (2.0 * self.duration_s)
    }

    /// Instantaneous frequency dφ/dt = f1 + (f2 − f1) t / T in Hz (held at the ends outside
    /// the sweep).
    pub fn frequency_hz(&self, t_s: f64) -> f64 {
        let t = t_s.clamp(0.0, self.duration_s);
        self.start_hz + (self.end_hz - self.start_hz) * t / self.duration_s
    }

    /// Cosine taper w(t): ½(1 − cos(π t/τ)) in the first τ, mirrored in the last τ, 1 in
    /// between, 0 outside the sweep (docs/model.md#the-sweep).
    pub fn taper(&self, t_s: f64) -> f64 {
        if !(0.0..=self.duration_s).contains(&t_s) {
            return 0.0;
        }
        let edge = t_s.min(self.duration_s - t_s);
        if edge < self.taper_s {
            0.5 * (1.0 - (PI * edge / self.taper_s).cos())
        } else {
            1.0
        }
    }

    /// The unit sweep s(t) = w(t) sin(2π φ(t)), zero outside [0, T] (docs/model.md#the-sweep).
    pub fn signal(&self, t_s: f64) -> f64 {
        let w = self.taper(t_s);
        if w == 0.0 {
            0.0
        } else {
            w * (2.0 * PI * self.phase_cycles(t_s)).sin()
        }
    }
}

/// The driving force F_d(t) = L · F_max · s(t) at one drive level (docs/model.md#the-sweep),
/// or under ground-force control the controller's actuator force with L · F_max its target
/// (docs/model.md#the-ground-force-controller).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Drive {
    sweep: Sweep,
    level_pct: f64,
    amplitude_n: f64,
    control: ControlSpec,
}

impl Drive {
    /// The drive at `level_pct` in (0, 100] % of `max_drive_force_n`.
    pub fn new(sweep: Sweep, level_pct: f64, max_drive_force_n: f64) -> Result<Self> {
        require_positive("loads.max_drive_force_n", max_drive_force_n)?;
        if !is_drive_level(level_pct) {
            return Err(Error::invalid(
                "drive level",
                level_pct,
                "a percentage in (0, 100]",
            ));
        }
        Ok(Drive {
            sweep,
            level_pct,
            amplitude_n: level_pct / 100.0 * max_drive_force_n,
            control: ControlSpec::open_loop(),
        })
    }

    /// A drive of zero amplitude on `sweep`: the plate must stay at its static equilibrium.
    pub fn silent(sweep: Sweep) -> Self {
        Drive {
            sweep,
            level_pct: 0.0,
            amplitude_n: 0.0,
            control: ControlSpec::open_loop(),
        }
    }

    /// A drive with an explicit amplitude in N (tests and calibration); `level_pct` is only a
    /// label, in [0, 100].
    pub fn with_amplitude(sweep: Sweep, level_pct: f64, amplitude_n: f64) -> Result<Self> {
        require_in_range("drive level", level_pct, 0.0, 100.0)?;
        if !(amplitude_n.is_finite() && amplitude_n >= 0.0) {
            return Err(Error::invalid(
                "drive amplitude",
                amplitude_n,
                "a finite force >= 0 N",
            ));
        }
        Ok(Drive {
            sweep,
            level_pct,
            amplitude_n,
            control: ControlSpec::open_loop(),
        })
    }

    /// The same drive made by `control` (checked: [`ControlSpec::validate`]).
    pub fn with_control(self, control: ControlSpec) -> Result<Self> {
        control.validate()?;
        Ok(Drive { control, ..self })
    }

    /// How the actuator force is made.
    pub fn control(&self) -> &ControlSpec {
        &self.control
    }

    /// The sweep.
    pub fn sweep(&self) -> &Sweep {
        &self.sweep
    }

    /// Drive level in %.
    pub fn level_pct(&self) -> f64 {
        self.level_pct
    }

    /// Peak driving force L · F_max in N.
    pub fn amplitude_n(&self) -> f64 {
        self.amplitude_n
    }

    /// The open-loop F_d(t) in N (under ground-force control the run's controller makes the
    /// force).
    pub fn force_n(&self, t_s: f64) -> f64 {
        self.force_of_unit_n(self.sweep.signal(t_s))
    }

    /// The open-loop force L · F_max · s in N for a value s of the unit sweep.
    pub fn force_of_unit_n(&self, unit: f64) -> f64 {
        self.amplitude_n * unit
    }
}

/// The paper's sweep (docs/model.md#the-sweep): 8 → 80 Hz in 12 s, 0.25 s tapers, 1 s tail, 2 kHz;
/// the fixture of the unit tests here and in the spectra.
#[cfg(test)]
pub(crate) fn paper_sweep() -> Sweep {
    Sweep::new(&SweepSpec {
        start_hz: 8.0,
        end_hz: 80.0,
        duration_s: 12.0,
        taper_s: 0.25,
        tail_s: 1.0,
        sample_rate_hz: 2000.0,
    })
    .expect("the paper's sweep is valid")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sweep() -> Sweep {
        paper_sweep()
    }

    #[test]
    fn phase_derivative_is_the_instantaneous_frequency() {
        let s = sweep();
        for t in [0.5, 3.0, 7.7, 11.5] {
            let h = 1e-5;
            let numeric = (s.phase_cycles(t + h) - s.phase_cycles(t - h)) / (2.0 * h);
            assert!((numeric - s.frequency_hz(t)).abs() < 1e-6);
        }
    }

    #[test]
    fn drive_scales_with_level() {
        let d = Drive::new(sweep(), 50.0, 275e3).unwrap();
        assert_eq!(d.amplitude_n(), 137.5e3);
        assert!((d.force_n(3.3) - 137.5e3 * sweep().signal(3.3)).abs() < 1e-9);
        assert!(Drive::new(sweep(), 0.0, 275e3).is_err());
        assert!(Drive::new(sweep(), 100.5, 275e3).is_err());
        assert_eq!(Drive::silent(sweep()).force_n(5.0), 0.0);
    }
}
