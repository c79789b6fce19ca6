//! Spectra of a run's force series over the swept band (docs/model.md#forces): the true
//! contact force, the force into the deeper ground, the weighted sum, the drive, and the two
//! differences the forces' report measures.

use serde::Serialize;

use super::signal::spectrum;
use crate::dynamics::{LevelRun, Sweep};

/// |X(f)| / f_s of the force series' dynamic parts, in N/Hz, on the bins of the swept band.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct ForceSpectra {
    /// Bin frequencies in Hz.
    pub frequency_hz: Vec<f64>,
    /// True contact force F_c − F_s.
    pub contact_n_per_hz: Vec<f64>,
    /// Force into the deeper ground, F_ground − F_s.
    pub ground_n_per_hz: Vec<f64>,
    /// Weighted sum −(M_r ẍ_r + M_b ẍ_b).
    pub weighted_sum_n_per_hz: Vec<f64>,
    /// Drive F_d.
    pub drive_n_per_hz: Vec<f64>,
    /// (F_c − F_s) − F_ws.
    pub weighted_sum_error_n_per_hz: Vec<f64>,
    /// F_ground − F_c.
    pub ground_minus_contact_n_per_hz: Vec<f64>,
}

/// The force spectra of `run` on `sweep`'s band (one power-of-two FFT length for all).
pub fn force_spectra(run: &LevelRun, sweep: &Sweep) -> ForceSpectra {
    let n = run.len().next_power_of_two().max(2);
    let fs = run.sample_rate_hz;
    let df = fs / n as f64;
    let first = (sweep.start_hz() / df).ceil() as usize;
    let last = ((sweep.end_hz() / df).floor() as usize).min(n / 2);
    let f = &run.forces;
    let s = run.static_force_n;
    let series: [Vec<f64>; 6] = [
        run.contact_force_n.iter().map(|c| c - s).collect(),
        f.ground_force_n.iter().map(|g| g - s).collect(),
        f.weighted_sum_force_n.clone(),
        run.drive_force_n.clone(),
        run.contact_force_n
            .iter()
            .zip(&f.weighted_sum_force_n)
            .map(|(c, ws)| c - s - ws)
            .collect(),
        f.ground_force_n
            .iter()
            .zip(&run.contact_force_n)
            .map(|(g, c)| g - c)
            .collect(),
    ];
    let [contact, ground, weighted, drive, ws_error, ground_minus] = series.map(|x| {
        let spec = spectrum(&x[..x.len().min(n)], n);
        (first..=last)
            .map(|k| spec[k].norm() / fs)
            .collect::<Vec<f64>>()
    });
    ForceSpectra {
        frequency_hz: (first..=last).map(|k| k as f64 * df).collect(),
        contact_n_per_hz: contact,
        ground_n_per_hz: ground,
        weighted_sum_n_per_hz: weighted,
        drive_n_per_hz: drive,
        weighted_sum_error_n_per_hz: ws_error,
        ground_minus_contact_n_per_hz: ground_minus,
    }
}
