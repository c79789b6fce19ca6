//! Axis helpers for ratatui's `Chart`: tidy 1-2-5 ticks, and a log axis made by plotting
//! log10 of the values and labelling whole decades (the Chart has no log axis of its own).

use ratatui::text::Line;
use vibrocontact::scenario::registry::format_number;

/// Evenly spaced "nice" ticks (steps of 1, 2 or 5 × 10^k) covering `[low, high]`, at most
/// `max_ticks` of them. The first and last enclose the range, so they serve as axis bounds.
pub fn nice_ticks(low: f64, high: f64, max_ticks: usize) -> Vec<f64> {
    let (low, high) = if low.is_finite() && high.is_finite() && high > low {
        (low, high)
    } else if low.is_finite() {
        (low - 0.5, low + 0.5)
    } else {
        (0.0, 1.0)
    };
    let max_ticks = max_ticks.max(2);
    let raw = (high - low) / (max_ticks - 1) as f64;
    let magnitude = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * magnitude)
        .find(|s| (((high / s).ceil() - (low / s).floor()) as usize) < max_ticks)
        .unwrap_or(10.0 * magnitude);
    let first = (low / step).floor() as i64;
    let last = (high / step).ceil() as i64;
    (first..=last).map(|k| k as f64 * step).collect()
}

/// Bounds and labels of a linear axis over the ticks.
pub fn linear_axis(low: f64, high: f64, max_ticks: usize) -> ([f64; 2], Vec<Line<'static>>) {
    let ticks = nice_ticks(low, high, max_ticks);
    let bounds = [ticks[0], ticks[ticks.len() - 1]];
    let labels = ticks
        .iter()
        .map(|t| Line::from(format_number(clean_zero(*t))))
        .collect();
    (bounds, labels)
}

/// Bounds exactly `[low, high]` with `n` evenly spaced labels (for a known band such as the
/// sweep's frequencies, where padding out to tidy ticks would waste the plot).
pub fn exact_axis(low: f64, high: f64, n: usize) -> ([f64; 2], Vec<Line<'static>>) {
    let n = n.max(2);
    let labels = (0..n)
        .map(|k| {
            Line::from(format_number(
                low + (high - low) * k as f64 / (n - 1) as f64,
            ))
        })
        .collect();
    ([low, high], labels)
}

/// Bounds (in log10 units) and decade labels of a log axis covering values in `[low, high]`.
pub fn log_axis(low: f64, high: f64) -> ([f64; 2], Vec<Line<'static>>) {
    let (a, b) = if low > 0.0 && high >= low && low.is_finite() && high.is_finite() {
        (
            low.log10().floor(),
            high.log10().ceil().max(low.log10().floor() + 1.0),
        )
    } else {
        (-1.0, 0.0)
    };
    let decades: Vec<Line<'static>> = (a as i64..=b as i64)
        .map(|e| Line::from(format!("1e{e}")))
        .collect();
    ([a, b], decades)
}

fn clean_zero(v: f64) -> f64 {
    if v.abs() < 1e-12 { 0.0 } else { v }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_tidy_and_enclose_the_range() {
        assert_eq!(
            nice_ticks(0.0, 612.0, 6),
            vec![0.0, 200.0, 400.0, 600.0, 800.0]
        );
        assert_eq!(nice_ticks(0.0, 1.47, 6), vec![0.0, 0.5, 1.0, 1.5]);
        let t = nice_ticks(8.0, 80.0, 5);
        assert!(
            t[0] <= 8.0 && *t.last().unwrap() >= 80.0 && t.len() <= 5,
            "{t:?}"
        );
        assert!(nice_ticks(3.0, 3.0, 4).len() >= 2);
    }

    #[test]
    fn log_axis_labels_whole_decades() {
        let (bounds, labels) = log_axis(3e-10, 2e-8);
        assert_eq!(bounds, [-10.0, -7.0]);
        assert_eq!(labels.len(), 4);
        assert_eq!(labels[0].to_string(), "1e-10");
    }
}
