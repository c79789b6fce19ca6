//! The figures `analyze` draws from a record: transfer amplitude and phase, resonance per
//! sweep, the ground force's envelope and the pilot correlation.

use vibrocontact::figures::{Figure, FigureSeries};
use vibrocontact::records::{Record, RecordAnalysis, SplitBy, SweepAnalysis};
use vibrocontact::spectra::wrapped_phase_deg;

use super::{file_name, series_name};

/// Stretches per sweep in the ground-force figure: the minimum and maximum of each.
const ENVELOPE_STRETCHES: usize = 200;

/// The outline of the envelope of `points`: the maximum of each stretch forward in time, then
/// the minimum of each stretch back. A dense oscillation drawn as one thick polyline turns
/// sharply at every sample, and the rasteriser's joins overshoot there; the outline turns
/// gently.
fn envelope(points: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let stretch = points.len().div_ceil(ENVELOPE_STRETCHES).max(1);
    let extreme = |chunk: &[(f64, f64)], highest: bool| {
        let y = chunk.iter().map(|p| p.1);
        let y = if highest {
            y.fold(f64::NEG_INFINITY, f64::max)
        } else {
            y.fold(f64::INFINITY, f64::min)
        };
        (0.5 * (chunk[0].0 + chunk[chunk.len() - 1].0), y)
    };
    let upper = points.chunks(stretch).map(|c| extreme(c, true));
    let lower: Vec<(f64, f64)> = points.chunks(stretch).map(|c| extreme(c, false)).collect();
    upper.chain(lower.into_iter().rev()).collect()
}

/// A line chart.
fn chart(
    title: String,
    x_label: &str,
    y_label: &str,
    log_y: bool,
    series: Vec<FigureSeries>,
) -> Figure {
    Figure {
        title,
        x_label: x_label.to_string(),
        y_label: y_label.to_string(),
        log_y,
        series,
        labels: Vec::new(),
    }
}

/// One line per sweep, named by its label, with the points `points` gives.
fn per_sweep(
    analysis: &RecordAnalysis,
    points: impl Fn(&SweepAnalysis) -> Vec<(f64, f64)>,
) -> Vec<FigureSeries> {
    analysis
        .sweeps
        .iter()
        .enumerate()
        .map(|(k, s)| FigureSeries::line(series_name(analysis.split_by, s.label), points(s), k))
        .collect()
}

/// The figures of the model path, from the record, with their file stems: transfer amplitude
/// (log) and phase, resonance per drive level or sweep, the ground force, and the pilot
/// correlation when there is a pilot.
pub(super) fn figures(record: &Record, analysis: &RecordAnalysis) -> Vec<(String, Figure)> {
    let file = file_name(record);
    let amplitude = per_sweep(analysis, |s| {
        let t = &s.transfer;
        (0..t.frequency_hz.len())
            .filter(|&k| t.amplitude_m_per_n[k] > 0.0)
            .map(|k| (t.frequency_hz[k], t.amplitude_m_per_n[k]))
            .collect()
    });
    let phase = per_sweep(analysis, |s| {
        let t = &s.transfer;
        let wrapped = t.phase_deg.iter().copied().map(wrapped_phase_deg);
        t.frequency_hz.iter().copied().zip(wrapped).collect()
    });
    let mut out = vec![
        (
            "transfer-amplitude".to_string(),
            chart(
                format!("Transfer driving force -> plate displacement ({file})"),
                "frequency (Hz)",
                "|H| (m/N)",
                true,
                amplitude,
            ),
        ),
        (
            "transfer-phase".to_string(),
            chart(
                format!("Transfer phase, wrapped to +-180 deg ({file})"),
                "frequency (Hz)",
                "phase (deg)",
                false,
                phase,
            ),
        ),
        resonance_figure(analysis, &file),
        (
            "ground-force".to_string(),
            chart(
                format!("Weighted-sum ground force, envelope ({file})"),
                "time (s, sweeps in sequence)",
                "ground force (kN)",
                false,
                ground_force_series(analysis),
            ),
        ),
    ];
    if record.pilot_column.is_some() {
        let correlation = per_sweep(analysis, |s| match &s.pilot_correlation {
            Some(c) => c
                .window_lag_s
                .iter()
                .zip(&c.window_coefficient)
                .map(|(t, r)| (t * 1e3, *r))
                .collect(),
            None => Vec::new(),
        });
        out.push((
            "pilot-correlation".to_string(),
            chart(
                format!("Ground force correlated with the pilot ({file})"),
                "lag (ms)",
                "normalised correlation",
                false,
                correlation,
            ),
        ));
    }
    out
}

/// F_ws in kN per sweep, the sweeps one after another in time, as the outline of their
/// envelope.
fn ground_force_series(analysis: &RecordAnalysis) -> Vec<FigureSeries> {
    let mut offset_s = 0.0;
    analysis
        .sweeps
        .iter()
        .enumerate()
        .map(|(k, s)| {
            let points: Vec<(f64, f64)> = s
                .weighted_sum_force_n
                .iter()
                .enumerate()
                .map(|(j, f)| (offset_s + j as f64 / s.sample_rate_hz, f * 1e-3))
                .collect();
            offset_s += s.weighted_sum_force_n.len() as f64 / s.sample_rate_hz;
            FigureSeries::line(
                series_name(analysis.split_by, s.label),
                envelope(&points),
                k,
            )
        })
        .collect()
}

/// Resonance against drive level (or sweep index), picks on the band edge marked apart.
fn resonance_figure(analysis: &RecordAnalysis, file: &str) -> (String, Figure) {
    let by_level = analysis.split_by == SplitBy::DriveLevel;
    let picks = |edge: bool| -> Vec<(f64, f64)> {
        analysis
            .sweeps
            .iter()
            .enumerate()
            .filter(|(_, s)| s.resonance.at_band_edge == edge)
            .map(|(k, s)| {
                let x = if by_level { s.label } else { (k + 1) as f64 };
                (x, s.resonance.frequency_hz)
            })
            .collect()
    };
    let mut series = Vec::new();
    let inside = picks(false);
    if !inside.is_empty() {
        series.push(FigureSeries::line("", inside.clone(), 0));
        series.push(FigureSeries::points("resonance", inside, 0));
    }
    let edge = picks(true);
    if !edge.is_empty() {
        series.push(FigureSeries::points(
            "at the band edge (no peak inside the search band)",
            edge,
            1,
        ));
    }
    let (stem, x_label) = if by_level {
        ("resonance-vs-drive-level", "drive level (%)")
    } else {
        ("resonance-vs-sweep", "sweep (index in the record)")
    };
    (
        stem.to_string(),
        chart(
            format!("Resonance frequency ({file})"),
            x_label,
            "resonance (Hz)",
            false,
            series,
        ),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_envelope_outlines_the_extremes() {
        let points: Vec<(f64, f64)> = (0..40_000)
            .map(|k| {
                (
                    k as f64,
                    ((k as f64) * 0.37).sin() * (1.0 + k as f64 * 1e-4),
                )
            })
            .collect();
        let outline = envelope(&points);
        assert_eq!(outline.len(), 2 * ENVELOPE_STRETCHES);
        let (upper, lower) = outline.split_at(ENVELOPE_STRETCHES);
        assert!(upper.windows(2).all(|w| w[0].0 < w[1].0));
        assert!(lower.windows(2).all(|w| w[0].0 > w[1].0));
        let highest = points.iter().map(|p| p.1).fold(f64::MIN, f64::max);
        let lowest = points.iter().map(|p| p.1).fold(f64::MAX, f64::min);
        assert_eq!(upper.iter().map(|p| p.1).fold(f64::MIN, f64::max), highest);
        assert_eq!(lower.iter().map(|p| p.1).fold(f64::MAX, f64::min), lowest);
        // A stretch of a growing oscillation: its maximum grows along the record.
        assert!(upper[ENVELOPE_STRETCHES - 1].1 > 4.0 * upper[0].1);
    }
}
