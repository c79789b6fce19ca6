//! The forces chart (docs/model.md#forces), shared by the explorer's Forces view and the
//! preset figures: the amplitude spectra of the true contact force, the force into the deeper
//! ground, the weighted-sum estimate and the drive of one drive level, in kN/Hz on a log axis.

use super::chart::{Chart, ChartAxis, ChartSeries, SeriesRole, x_range, y_range};

/// Decades shown below the largest amplitude: deeper notches are cut at the axis.
pub const DECADES_SHOWN: f64 = 4.0;

/// The four forces, in the order the chart takes them.
pub const FORCES: [Force; 4] = [
    Force::Contact,
    Force::Ground,
    Force::WeightedSum,
    Force::Drive,
];

/// One of the forces the chart shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Force {
    /// The true contact force F_c − F_s (the sum over the contact).
    Contact,
    /// The force into the deeper ground, through the ground springs and dashpots.
    Ground,
    /// The weighted sum −(M_r a_r + M_b a_b).
    WeightedSum,
    /// The drive F_d.
    Drive,
}

impl Force {
    /// Its name in a legend and a CSV; the weighted sum of the plate alone is −M_b a_b.
    pub fn name(self, full_vibrator: bool) -> &'static str {
        match (self, full_vibrator) {
            (Force::Contact, _) => "contact force Fc - Fs",
            (Force::Ground, _) => "force into the ground",
            (Force::WeightedSum, true) => "weighted sum -(Mr ar + Mb ab)",
            (Force::WeightedSum, false) => "weighted sum -Mb ab (plate only)",
            (Force::Drive, _) => "drive Fd",
        }
    }

    /// Its short name, for a legend in one line.
    pub fn short_name(self, full_vibrator: bool) -> &'static str {
        match (self, full_vibrator) {
            (Force::Contact, _) => "contact",
            (Force::Ground, _) => "ground",
            (Force::WeightedSum, true) => "weighted sum",
            (Force::WeightedSum, false) => "-Mb ab",
            (Force::Drive, _) => "drive",
        }
    }
}

/// The chart of one level's forces, (f in Hz, |F(f)| in kN/Hz) in [`FORCES`] order, the
/// contact force drawn on top, the axis over the data but at most [`DECADES_SHOWN`] deep;
/// None when nothing is positive.
pub fn forces_chart(
    title: String,
    points_kn_per_hz: &[Vec<(f64, f64)>; 4],
    full_vibrator: bool,
) -> Option<Chart> {
    let (bottom, top) = y_range(points_kn_per_hz.iter().map(Vec::as_slice))?;
    if top <= 0.0 {
        return None;
    }
    let mut series: Vec<ChartSeries> = FORCES
        .iter()
        .zip(points_kn_per_hz)
        .enumerate()
        .map(|(k, (force, points))| {
            ChartSeries::new(
                force.name(full_vibrator),
                SeriesRole::Quantity(k),
                points.clone(),
            )
        })
        .rev()
        .collect();
    let floor = cut_below_decades(&mut series, (bottom, top));
    let (low, high) = x_range(points_kn_per_hz.iter().map(Vec::as_slice))?;
    Some(Chart {
        title,
        x: ChartAxis::linear("frequency", "f", "Hz", (low.floor(), high.ceil())).exactly(),
        y: ChartAxis::linear("amplitude", "|F|", "kN/Hz", (floor, top)).logarithmic(),
        series,
        labels: Vec::new(),
    })
}

/// Drop the points more than [`DECADES_SHOWN`] below the top of `y_range` (low, high) from
/// every series of a log-amplitude chart; returns the axis floor, the larger of `low` and that
/// cut.
pub fn cut_below_decades(series: &mut [ChartSeries], (low, high): (f64, f64)) -> f64 {
    let floor = low.max(high * 10f64.powf(-DECADES_SHOWN));
    for s in series {
        s.points.retain(|p| p.1 >= floor);
    }
    floor
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn four_named_forces_on_a_log_axis_cut_four_decades_down() {
        let line = |a: f64| vec![(8.0, a), (80.0, a * 1e-6)];
        let chart = forces_chart(
            "t".into(),
            &[line(10.0), line(5.0), line(2.0), line(1.0)],
            true,
        )
        .expect("a chart");
        let names: Vec<&str> = chart.series.iter().map(|s| s.name.as_str()).collect();
        assert_eq!(
            names,
            [
                "drive Fd",
                "weighted sum -(Mr ar + Mb ab)",
                "force into the ground",
                "contact force Fc - Fs"
            ]
        );
        assert!(chart.y.log && (chart.y.range.0 - 1e-3).abs() < 1e-15);
        assert!(
            chart.series.iter().all(|s| s.points.len() == 1),
            "the 1e-6 points are cut"
        );
        assert_eq!(chart.x.range, (8.0, 80.0));
        assert!(forces_chart("t".into(), &Default::default(), false).is_none());
    }
}
