//! The drive sweep (MODEL.md §5): a linear up-sweep with cosine tapers, a quiet tail, and the
//! driving force at a drive level.

use std::f64::consts::PI;

use crate::error::{Error, Result, require_in_range, require_positive};
use crate::scenario::SweepSpec;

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
    /// Validate a sweep specification (MODEL.md §5; the same ranges as the scenario's).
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

    /// Sweep phase in cycles, φ(t) = f1 t + (f2 − f1) t² / (2T), for 0 ≤ t ≤ T (§5).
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
    /// between, 0 outside the sweep (§5).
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

    /// The unit sweep s(t) = w(t) sin(2π φ(t)), zero outside [0, T] (§5).
    pub fn signal(&self, t_s: f64) -> f64 {
        let w = self.taper(t_s);
        if w == 0.0 {
            0.0
        } else {
            w * (2.0 * PI * self.phase_cycles(t_s)).sin()
        }
    }
}

/// The driving force F_d(t) = L · F_max · s(t) at one drive level (§5).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Drive {
    sweep: Sweep,
    level_pct: f64,
    amplitude_n: f64,
}

impl Drive {
    /// The drive at `level_pct` in (0, 100] % of `max_drive_force_n`.
    pub fn new(sweep: Sweep, level_pct: f64, max_drive_force_n: f64) -> Result<Self> {
        require_positive("loads.max_drive_force_n", max_drive_force_n)?;
        if !(level_pct.is_finite() && level_pct > 0.0 && level_pct <= 100.0) {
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
        })
    }

    /// A drive of zero amplitude on `sweep`: the plate must stay at its static equilibrium.
    pub fn silent(sweep: Sweep) -> Self {
        Drive {
            sweep,
            level_pct: 0.0,
            amplitude_n: 0.0,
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
        })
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

    /// F_d(t) in N.
    pub fn force_n(&self, t_s: f64) -> f64 {
        self.amplitude_n * self.sweep.signal(t_s)
    }
}

/// The paper's sweep (MODEL.md §5): 8 → 80 Hz in 12 s, 0.25 s tapers, 1 s tail, 2 kHz; the
/// fixture of the unit tests here and in the spectra.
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
