//! The signature charts (docs/model.md#the-signature-at-depth, the paper's Fig. 11): per drive
//! level the weighted-sum wavelet around lag 0 (Fig. 11a) and the geophone's around its travel
//! time (Fig. 11b), each divided by its own envelope peak so that the shapes and the shifts
//! compare across levels; the legend gives each level's shift from the lowest.

use super::chart::{Chart, ChartAxis, ChartSeries, SeriesRole, x_range};
use crate::scenario::registry::format_number;
use crate::signature::{LevelSignature, Wavelet, signature_shifts};

/// Which of the two wavelets a chart shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SignatureTrace {
    /// The weighted-sum ground force (Fig. 11a).
    WeightedSum,
    /// The geophone at depth (Fig. 11b).
    Geophone,
}

/// (lag in ms, value / envelope peak) of a wavelet.
fn normed_points(w: &Wavelet) -> Vec<(f64, f64)> {
    let peak = w.peak.envelope;
    if !(peak.is_finite() && peak > 0.0) {
        return Vec::new();
    }
    w.lag_s
        .iter()
        .zip(&w.value)
        .map(|(&t, &v)| (t * 1e3, v / peak))
        .collect()
}

/// The chart of one trace over every level, the highest level on top, titled with `name`.
pub fn signature_chart(name: &str, levels: &[LevelSignature], trace: SignatureTrace) -> Chart {
    let shifts = signature_shifts(levels);
    let count = levels.len();
    let top = (0..count)
        .max_by(|&a, &b| levels[a].level_pct.total_cmp(&levels[b].level_pct))
        .unwrap_or(0);
    let series: Vec<ChartSeries> = levels
        .iter()
        .zip(&shifts)
        .enumerate()
        .map(|(index, (l, s))| {
            let (wavelet, shift_ms) = match trace {
                SignatureTrace::WeightedSum => (&l.weighted_sum, s.weighted_sum_shift_ms),
                SignatureTrace::Geophone => (&l.geophone, s.geophone_shift_ms),
            };
            ChartSeries::new(
                format!("{} % ({shift_ms:+.2} ms)", format_number(l.level_pct)),
                SeriesRole::Level {
                    index,
                    count,
                    selected: index == top,
                },
                normed_points(wavelet),
            )
        })
        .collect();
    let (title, x_quantity) = match trace {
        SignatureTrace::WeightedSum => (
            format!("Weighted-sum ground force correlated with the pilot (Fig. 11a): {name}"),
            "lag",
        ),
        SignatureTrace::Geophone => (
            format!("Geophone at depth correlated with the pilot (Fig. 11b): {name}"),
            "time",
        ),
    };
    let range = x_range(series.iter().map(|s| s.points.as_slice())).unwrap_or((0.0, 1.0));
    Chart {
        title,
        x: ChartAxis::linear(x_quantity, "t", "ms", range).exactly(),
        y: ChartAxis::linear("correlation", "r", "/ envelope peak", (-1.05, 1.05)),
        series,
        labels: Vec::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::signature::WaveletPeak;

    fn level(level_pct: f64, geophone_time_s: f64) -> LevelSignature {
        let peak = WaveletPeak {
            time_s: 0.0,
            envelope: 2.0,
            extremum: 2.0,
            extremum_time_s: 0.0,
            half_maximum_width_s: 0.01,
        };
        let w = Wavelet {
            lag_s: vec![-0.001, 0.0, 0.001],
            value: vec![1.0, 2.0, 1.0],
            envelope: vec![1.5, 2.0, 1.5],
            peak,
        };
        let mut geophone = w.clone();
        geophone.peak.time_s = geophone_time_s;
        LevelSignature {
            level_pct,
            weighted_sum: w,
            geophone,
        }
    }

    #[test]
    fn each_level_is_normed_to_its_peak_and_named_with_its_shift() {
        let levels = [level(10.0, 1.0), level(90.0, 1.0025)];
        let chart = signature_chart("x", &levels, SignatureTrace::Geophone);
        let names: Vec<&str> = chart.series.iter().map(|s| s.name.as_str()).collect();
        assert_eq!(names, ["10 % (+0.00 ms)", "90 % (+2.50 ms)"]);
        assert_eq!(
            chart.series[1].points,
            [(-1.0, 0.5), (0.0, 1.0), (1.0, 0.5)]
        );
        assert_eq!(chart.x.range, (-1.0, 1.0));
    }
}
