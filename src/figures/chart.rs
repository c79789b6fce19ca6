//! A chart as data: title, two axes and series that carry their role (the scenario, a drive
//! level, a pinned comparison, a preset variant, a reference line, markers…). The explorer
//! draws a [`Chart`] with ratatui, and the same value is drawn with plotters and written as CSV
//! through [`Chart::to_figure`], so what is exported is what is on screen.

use super::{Emphasis, Figure, FigureSeries, SeriesKind, sequence_rgb};

/// What a series stands for; a front end maps it to a colour, a weight and a marker.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SeriesRole {
    /// The current scenario's own result (drawn on top, emphasised).
    Scenario,
    /// One drive level of several, by its index among the levels; `selected` for the
    /// highlighted level.
    Level {
        /// Index of the level, low to high.
        index: usize,
        /// How many levels there are.
        count: usize,
        /// The highlighted level.
        selected: bool,
    },
    /// A pinned earlier result (faded, no legend entry).
    Pin,
    /// A preset variant, by its index among the variants.
    Variant(usize),
    /// A reference line, e.g. the flat plate.
    Reference,
    /// A model's fit to the scenario's result, e.g. the Winkler static curve.
    Fit,
    /// A band the result visits, e.g. the load band of the selected drive level.
    Band,
    /// Markers at picked points, e.g. the resonance peaks (drawn as points).
    Markers,
}

impl SeriesRole {
    /// Whether the series is drawn as points rather than a line.
    pub fn is_markers(self) -> bool {
        self == SeriesRole::Markers
    }

    /// Whether the series is named in a legend (pins and markers are not).
    pub fn in_legend(self) -> bool {
        !matches!(self, SeriesRole::Pin | SeriesRole::Markers)
    }
}

/// One axis: what it shows, in which unit, on which scale.
#[derive(Debug, Clone, PartialEq)]
pub struct ChartAxis {
    /// The quantity in words, e.g. `displacement`.
    pub quantity: String,
    /// Its symbol for tight spaces, e.g. `d`.
    pub symbol: String,
    /// Unit, e.g. `mm`.
    pub unit: String,
    /// Logarithmic scale (every value > 0).
    pub log: bool,
    /// The range shown, in the axis' values.
    pub range: (f64, f64),
    /// Bounds exactly at `range` (a known band such as the sweep's frequencies) rather than
    /// widened to tidy ticks.
    pub exact: bool,
    /// At most this many tick labels.
    pub max_ticks: usize,
}

impl ChartAxis {
    /// A linear axis over `range`, widened to tidy ticks.
    pub fn linear(quantity: &str, symbol: &str, unit: &str, range: (f64, f64)) -> Self {
        ChartAxis {
            quantity: quantity.to_string(),
            symbol: symbol.to_string(),
            unit: unit.to_string(),
            log: false,
            range,
            exact: false,
            max_ticks: 5,
        }
    }

    /// The same axis with at most `max_ticks` tick labels.
    pub fn with_ticks(self, max_ticks: usize) -> Self {
        ChartAxis { max_ticks, ..self }
    }

    /// The same axis with exact bounds.
    pub fn exactly(self) -> Self {
        ChartAxis {
            exact: true,
            ..self
        }
    }

    /// The same axis on a logarithmic scale.
    pub fn logarithmic(self) -> Self {
        ChartAxis { log: true, ..self }
    }

    /// Label with unit in words: `displacement (mm)`.
    pub fn label(&self) -> String {
        format!("{} ({})", self.quantity, self.unit)
    }

    /// Short label with unit: `d (mm)`.
    pub fn short_label(&self) -> String {
        format!("{} ({})", self.symbol, self.unit)
    }
}

/// One series: its name (legend and CSV), its role and its points in the axes' units.
#[derive(Debug, Clone, PartialEq)]
pub struct ChartSeries {
    /// Name; series repeating an earlier name are one curve drawn in pieces.
    pub name: String,
    /// What the series stands for.
    pub role: SeriesRole,
    /// (x, y) in the axes' units (not their logarithms).
    pub points: Vec<(f64, f64)>,
}

impl ChartSeries {
    /// A series of `role`.
    pub fn new(name: impl Into<String>, role: SeriesRole, points: Vec<(f64, f64)>) -> Self {
        ChartSeries {
            name: name.into(),
            role,
            points,
        }
    }
}

/// A chart: title, axes and series drawn in order (later on top).
#[derive(Debug, Clone, PartialEq)]
pub struct Chart {
    /// Title.
    pub title: String,
    /// Horizontal axis.
    pub x: ChartAxis,
    /// Vertical axis.
    pub y: ChartAxis,
    /// The series, drawn in order.
    pub series: Vec<ChartSeries>,
}

/// Smallest and largest y of some series (ignoring non-finite values).
pub fn y_range<'a>(series: impl IntoIterator<Item = &'a [(f64, f64)]>) -> Option<(f64, f64)> {
    range_of(series, |p| p.1)
}

/// Smallest and largest x of some series.
pub fn x_range<'a>(series: impl IntoIterator<Item = &'a [(f64, f64)]>) -> Option<(f64, f64)> {
    range_of(series, |p| p.0)
}

fn range_of<'a>(
    series: impl IntoIterator<Item = &'a [(f64, f64)]>,
    pick: impl Fn(&(f64, f64)) -> f64,
) -> Option<(f64, f64)> {
    let mut out: Option<(f64, f64)> = None;
    for s in series {
        for p in s {
            let v = pick(p);
            if v.is_finite() {
                out = Some(out.map_or((v, v), |(lo, hi)| (lo.min(v), hi.max(v))));
            }
        }
    }
    out
}

/// Palette index of black (markers over coloured lines).
const BLACK: usize = 7;

impl Chart {
    /// A chart with linear axes over the extent of its data; each axis given as (quantity,
    /// symbol, unit).
    pub fn over_data(
        title: String,
        x: (&str, &str, &str),
        y: (&str, &str, &str),
        series: Vec<ChartSeries>,
    ) -> Chart {
        let points = || series.iter().map(|s| s.points.as_slice());
        let axis = |(quantity, symbol, unit): (&str, &str, &str), range: Option<(f64, f64)>| {
            ChartAxis::linear(quantity, symbol, unit, range.unwrap_or((0.0, 1.0)))
        };
        Chart {
            title,
            x: axis(x, x_range(points())),
            y: axis(y, y_range(points())),
            series,
        }
    }

    /// The chart as a plotters figure: roles become colours (drive levels along the sequence
    /// ramp, the rest from the palette) and weights; the series, their names and points stay
    /// as they are (empty series are not drawn, as on screen).
    pub fn to_figure(&self) -> Figure {
        let series = self
            .series
            .iter()
            .filter(|s| !s.points.is_empty())
            .map(|s| {
                let (colour, emphasis) = match s.role {
                    SeriesRole::Scenario => (0, Emphasis::Highlight),
                    SeriesRole::Level {
                        index, selected, ..
                    } => (
                        index,
                        if selected {
                            Emphasis::Highlight
                        } else {
                            Emphasis::Normal
                        },
                    ),
                    SeriesRole::Pin => (BLACK, Emphasis::Faded),
                    SeriesRole::Variant(k) => (k + 1, Emphasis::Normal),
                    SeriesRole::Reference => (5, Emphasis::Normal),
                    SeriesRole::Fit => (3, Emphasis::Normal),
                    SeriesRole::Band => (2, Emphasis::Normal),
                    SeriesRole::Markers => (BLACK, Emphasis::Normal),
                };
                FigureSeries {
                    name: s.name.clone(),
                    points: s.points.clone(),
                    kind: if s.role.is_markers() {
                        SeriesKind::Points
                    } else {
                        SeriesKind::Line
                    },
                    emphasis,
                    colour,
                    rgb: level_rgb(s.role),
                }
            })
            .collect();
        Figure {
            title: self.title.clone(),
            x_label: self.x.label(),
            y_label: self.y.label(),
            log_y: self.y.log,
            series,
        }
    }
}

/// The colour of a drive level along the sequence ramp (as in the figures of a preset).
fn level_rgb(role: SeriesRole) -> Option<[u8; 3]> {
    match role {
        SeriesRole::Level { index, count, .. } => Some(sequence_rgb(
            index as f64 / count.max(2).saturating_sub(1) as f64,
        )),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn figures_keep_the_series_and_map_roles_to_weights() {
        let chart = Chart {
            title: "t".into(),
            x: ChartAxis::linear("frequency", "f", "Hz", (8.0, 80.0)).exactly(),
            y: ChartAxis::linear("transfer", "|H|", "m/N", (1e-9, 1e-7)).logarithmic(),
            series: vec![
                ChartSeries::new("pinned: a", SeriesRole::Pin, vec![(8.0, 1e-9)]),
                ChartSeries::new("empty", SeriesRole::Reference, vec![]),
                ChartSeries::new(
                    "50 %",
                    SeriesRole::Level {
                        index: 1,
                        count: 3,
                        selected: true,
                    },
                    vec![(8.0, 2e-9)],
                ),
                ChartSeries::new("resonance", SeriesRole::Markers, vec![(50.0, 3e-8)]),
            ],
        };
        let figure = chart.to_figure();
        assert_eq!(figure.x_label, "frequency (Hz)");
        assert_eq!(chart.y.short_label(), "|H| (m/N)");
        assert!(figure.log_y);
        let names: Vec<&str> = figure.series.iter().map(|s| s.name.as_str()).collect();
        assert_eq!(names, ["pinned: a", "50 %", "resonance"]);
        assert_eq!(figure.series[0].emphasis, Emphasis::Faded);
        assert_eq!(figure.series[1].emphasis, Emphasis::Highlight);
        assert_eq!(figure.series[1].rgb, Some(sequence_rgb(0.5)));
        assert_eq!(figure.series[2].kind, SeriesKind::Points);
        assert!(!SeriesRole::Pin.in_legend() && SeriesRole::Variant(0).in_legend());
    }

    #[test]
    fn charts_over_data_span_every_finite_point() {
        let chart = Chart::over_data(
            "t".into(),
            ("time", "t", "s"),
            ("force", "F", "kN"),
            vec![
                ChartSeries::new(
                    "a",
                    SeriesRole::Scenario,
                    vec![(1.0, -2.0), (3.0, f64::NAN)],
                ),
                ChartSeries::new("b", SeriesRole::Fit, vec![(0.5, 4.0)]),
            ],
        );
        assert_eq!((chart.x.range, chart.y.range), ((0.5, 3.0), (-2.0, 4.0)));
        assert_eq!(chart.y.label(), "force (kN)");
    }
}
