//! The paper's Fig. 8 as figures (docs/model.md#field-records): per channel, the amplitude
//! spectrum of every drive level divided by the level, one line per level on a log axis.

use super::palette::sequence_rgb;
use super::plot::{Figure, FigureSeries};
use crate::records::LevelFieldSpectra;

/// The three panels of Fig. 8 with their file stems: (a) the reaction-mass acceleration, (b)
/// the base-plate acceleration, (c) the weighted-sum ground force (kN/Hz), titled with `source`;
/// the levels coloured along the drive-level ramp.
pub fn field_spectra_figures(spectra: &[LevelFieldSpectra], source: &str) -> Vec<(String, Figure)> {
    type Pick = fn(&LevelFieldSpectra) -> &[f64];
    let panels: [(&str, &str, &str, f64, Pick); 3] = [
        (
            "fig8a-reaction-mass",
            "8a reaction-mass acceleration",
            "|A_r| / L ((m/s2)/Hz)",
            1.0,
            |s| &s.reaction_mass_m_s2_per_hz,
        ),
        (
            "fig8b-base-plate",
            "8b base-plate acceleration",
            "|A_b| / L ((m/s2)/Hz)",
            1.0,
            |s| &s.base_plate_m_s2_per_hz,
        ),
        (
            "fig8c-weighted-sum",
            "8c weighted sum -(Mr ar + Mb ab)",
            "|F_ws| / L (kN/Hz)",
            1e-3,
            |s| &s.weighted_sum_n_per_hz,
        ),
    ];
    panels
        .into_iter()
        .map(|(stem, what, y_label, unit, pick)| {
            let series = spectra
                .iter()
                .enumerate()
                .map(|(k, s)| {
                    let points = s
                        .frequency_hz
                        .iter()
                        .zip(pick(s))
                        .filter(|(_, a)| **a > 0.0)
                        .map(|(f, a)| (*f, a * unit))
                        .collect();
                    let t = k as f64 / (spectra.len().max(2) - 1) as f64;
                    FigureSeries::line(format!("{} %", s.level_pct), points, k)
                        .with_rgb(sequence_rgb(t))
                })
                .collect();
            let figure = Figure {
                title: format!("Fig. {what} / drive level ({source})"),
                x_label: "frequency (Hz)".to_string(),
                y_label: y_label.to_string(),
                log_y: true,
                series,
                labels: Vec::new(),
            };
            (stem.to_string(), figure)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn three_panels_one_line_per_level_the_force_in_kilonewtons() {
        let level = |level_pct: f64| LevelFieldSpectra {
            level_pct,
            frequency_hz: vec![10.0, 20.0],
            reaction_mass_m_s2_per_hz: vec![1.0, 2.0],
            base_plate_m_s2_per_hz: vec![0.5, 0.0],
            weighted_sum_n_per_hz: vec![3000.0, 4000.0],
        };
        let figures = field_spectra_figures(&[level(10.0), level(90.0)], "r.csv");
        let stems: Vec<&str> = figures.iter().map(|(s, _)| s.as_str()).collect();
        assert_eq!(
            stems,
            [
                "fig8a-reaction-mass",
                "fig8b-base-plate",
                "fig8c-weighted-sum"
            ]
        );
        let (_, c) = &figures[2];
        assert_eq!(c.series.len(), 2);
        assert_eq!(c.series[1].name, "90 %");
        assert_eq!(c.series[0].points, vec![(10.0, 3.0), (20.0, 4.0)]);
        // A zero cannot be drawn on the log axis.
        assert_eq!(figures[1].1.series[0].points, vec![(10.0, 0.5)]);
    }
}
