//! The Forces view's data from a level summary: the spectra of the true contact force, the
//! force into the ground, the weighted sum and the drive in kN/Hz, thinned for the charts.

use vibrocontact::pipeline::LevelSummary;

use super::{MAX_SPECTRUM_POINTS, thin};
use crate::tui::results::LevelForceSpectra;

/// (f, |F(f)|) in Hz and kN/Hz, zeros left out (a log axis) and thinned as the transfer
/// spectra are: means of log10 |F| over groups of bins, i.e. geometric means.
fn kn_per_hz(frequency_hz: &[f64], n_per_hz: &[f64]) -> Vec<(f64, f64)> {
    let log: Vec<(f64, f64)> = frequency_hz
        .iter()
        .zip(n_per_hz)
        .filter(|(f, a)| f.is_finite() && a.is_finite() && **a > 0.0)
        .map(|(f, a)| (*f, (a * 1e-3).log10()))
        .collect();
    thin(log, MAX_SPECTRUM_POINTS)
        .into_iter()
        .map(|(f, l)| (f, 10f64.powf(l)))
        .collect()
}

/// The forces of one level as the Forces view shows them.
pub(super) fn level_force_spectra(v: &LevelSummary) -> LevelForceSpectra {
    let s = &v.force_spectra;
    let f = &s.frequency_hz;
    LevelForceSpectra {
        level_pct: v.level_pct,
        spectra: [
            &s.contact_n_per_hz,
            &s.ground_n_per_hz,
            &s.weighted_sum_n_per_hz,
            &s.drive_n_per_hz,
        ]
        .map(|a| kn_per_hz(f, a)),
        report: v.forces,
    }
}

#[cfg(test)]
mod tests {
    use super::kn_per_hz;

    #[test]
    fn spectra_are_in_kilonewton_per_hertz_without_zeros() {
        let points = kn_per_hz(&[10.0, 11.0, 12.0], &[2e3, 0.0, 5e3]);
        assert_eq!(points.len(), 2);
        assert!((points[0].1 - 2.0).abs() < 1e-12 && (points[1].1 - 5.0).abs() < 1e-12);
    }
}
