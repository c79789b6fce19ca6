//! The Field spectra view's data (docs/model.md#field-records, the paper's Fig. 8): one level's
//! |A_rm|, |A_bp| and |F_ws| per Hz over the level, thinned for the chart, F_ws in kN/Hz.

use vibrocontact::records::LevelFieldSpectra;

use super::{MAX_SPECTRUM_POINTS, thin};
use crate::tui::results::LevelFieldView;

/// (f, |X(f)|) with |X| scaled by `unit`, zeros left out (a log axis), thinned as the transfer
/// spectra are: means of log10 |X| over groups of bins, i.e. geometric means.
fn log_thinned(frequency_hz: &[f64], amplitude: &[f64], unit: f64) -> Vec<(f64, f64)> {
    let log: Vec<(f64, f64)> = frequency_hz
        .iter()
        .zip(amplitude)
        .filter(|(f, a)| f.is_finite() && a.is_finite() && **a > 0.0)
        .map(|(f, a)| (*f, (a * unit).log10()))
        .collect();
    thin(log, MAX_SPECTRUM_POINTS)
        .into_iter()
        .map(|(f, l)| (f, 10f64.powf(l)))
        .collect()
}

/// One level's Fig. 8 as the view shows it, with the full spectra kept for the export.
pub(super) fn level_field_view(spectra: LevelFieldSpectra) -> LevelFieldView {
    let f = &spectra.frequency_hz;
    let points = [
        log_thinned(f, &spectra.reaction_mass_m_s2_per_hz, 1.0),
        log_thinned(f, &spectra.base_plate_m_s2_per_hz, 1.0),
        log_thinned(f, &spectra.weighted_sum_n_per_hz, 1e-3),
    ];
    LevelFieldView { spectra, points }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_weighted_sum_is_in_kilonewton_per_hertz_and_zeros_are_left_out() {
        let view = level_field_view(LevelFieldSpectra {
            level_pct: 50.0,
            frequency_hz: vec![10.0, 11.0],
            reaction_mass_m_s2_per_hz: vec![0.5, 0.0],
            base_plate_m_s2_per_hz: vec![0.25, 0.125],
            weighted_sum_n_per_hz: vec![2e3, 4e3],
        });
        assert_eq!(view.points[0], vec![(10.0, 0.5)]);
        assert_eq!(view.points[1].len(), 2);
        let ws = &view.points[2];
        assert!((ws[0].1 - 2.0).abs() < 1e-12 && (ws[1].1 - 4.0).abs() < 1e-12);
    }
}
