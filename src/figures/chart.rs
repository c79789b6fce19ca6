//! A chart as data: title, two axes and series that carry their role (the scenario, a drive
//! level, a pinned comparison, a preset variant, a reference line, markers…). The explorer
//! draws a [`Chart`] with ratatui, and the same value is drawn with plotters and written as CSV
//! through [`Chart::to_figure`], so what is exported is what is on screen.

use super::{Emphasis, Figure, FigureSeries, Label, LabelPlace, SeriesKind, sequence_rgb};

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
    /// Picked points of runs in which the plate lost all contact (drawn as open circles).
    DecoupledMarkers,
    /// One of several different quantities on one chart (e.g. the forces of one drive
    /// level), by its index: each gets its own colour and a legend entry.
    Quantity(usize),
}

impl SeriesRole {
    /// Whether the series is drawn as points rather than a line.
    pub fn is_markers(self) -> bool {
        matches!(self, SeriesRole::Markers | SeriesRole::DecoupledMarkers)
    }

    /// Whether the series is named in a legend (pins and markers are not).
    pub fn in_legend(self) -> bool {
        !matches!(self, SeriesRole::Pin) && !self.is_markers()
    }
}

/// The label beside a decoupled level's pick: its time without contact to two significant
/// digits, e.g. `off 2.6 s`, `off 0.42 s`.
pub fn decoupled_label(decoupled_time_s: f64) -> String {
    let decimals = if decoupled_time_s > 0.0 && decoupled_time_s.is_finite() {
        (1.0 - decoupled_time_s.log10().floor()).clamp(0.0, 4.0) as usize
    } else {
        1
    };
    format!("off {decoupled_time_s:.decimals$} s")
}

/// Resonance picks marked by whether the plate kept contact: filled markers for the levels
/// that did, open circles labelled with their time off the ground for those that did not.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PickMarkers {
    /// Picks of levels that kept contact.
    pub kept: Vec<(f64, f64)>,
    /// Picks of levels that lost all contact.
    pub decoupled: Vec<(f64, f64)>,
    /// "off N s" at each decoupled pick.
    pub labels: Vec<Label>,
}

impl PickMarkers {
    /// Sort `picks` (a point, and the time without contact if the level decoupled); labels
    /// go `place` of their points.
    pub fn of(
        picks: impl IntoIterator<Item = ((f64, f64), Option<f64>)>,
        place: LabelPlace,
    ) -> Self {
        let mut out = PickMarkers::default();
        for (at, decoupled_time_s) in picks {
            match decoupled_time_s {
                Some(t) => {
                    out.decoupled.push(at);
                    out.labels.push(Label {
                        at,
                        text: decoupled_label(t),
                        place,
                    });
                }
                None => out.kept.push(at),
            }
        }
        out
    }

    /// The name of the open circles beside `name`, the filled markers' name.
    pub fn decoupled_name(name: &str) -> String {
        format!("{name} (lost contact)")
    }

    /// The marker series (filled `name`, open `name (lost contact)`; empty ones left out)
    /// added to `chart`, with the labels.
    pub fn add_to(self, chart: &mut Chart, name: &str) {
        if !self.kept.is_empty() {
            chart
                .series
                .push(ChartSeries::new(name, SeriesRole::Markers, self.kept));
        }
        if !self.decoupled.is_empty() {
            chart.series.push(ChartSeries::new(
                Self::decoupled_name(name),
                SeriesRole::DecoupledMarkers,
                self.decoupled,
            ));
        }
        chart.labels.extend(self.labels);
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
    /// Text annotations, drawn over the series.
    pub labels: Vec<Label>,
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
            labels: Vec::new(),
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
                    SeriesRole::Markers | SeriesRole::DecoupledMarkers => (BLACK, Emphasis::Normal),
                    SeriesRole::Quantity(k) => (k % BLACK, Emphasis::Normal),
                };
                FigureSeries {
                    name: s.name.clone(),
                    points: s.points.clone(),
                    kind: match s.role {
                        SeriesRole::DecoupledMarkers => SeriesKind::HollowPoints,
                        SeriesRole::Markers => SeriesKind::Points,
                        _ => SeriesKind::Line,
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
            labels: self.labels.clone(),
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
            labels: Vec::new(),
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
    fn decoupled_picks_are_open_circles_labelled_with_their_time_off() {
        let picks = [((10.0, 60.0), None), ((90.0, 44.0), Some(2.65))];
        let mut chart = Chart::over_data(
            "t".into(),
            ("drive level", "L", "%"),
            ("resonance", "f", "Hz"),
            Vec::new(),
        );
        PickMarkers::of(picks, LabelPlace::BelowLeft).add_to(&mut chart, "resonance");
        assert_eq!(
            chart.series,
            [
                ChartSeries::new("resonance", SeriesRole::Markers, vec![(10.0, 60.0)]),
                ChartSeries::new(
                    "resonance (lost contact)",
                    SeriesRole::DecoupledMarkers,
                    vec![(90.0, 44.0)]
                ),
            ]
        );
        assert_eq!(
            chart.labels,
            [Label {
                at: (90.0, 44.0),
                text: "off 2.6 s".into(),
                place: LabelPlace::BelowLeft
            }]
        );
        let figure = chart.to_figure();
        assert_eq!(figure.series[1].kind, SeriesKind::HollowPoints);
        assert_eq!(figure.labels, chart.labels);
        assert!(!SeriesRole::DecoupledMarkers.in_legend());
        let mut kept = Chart {
            labels: Vec::new(),
            series: Vec::new(),
            ..chart
        };
        PickMarkers::of([((10.0, 60.0), None)], LabelPlace::BelowLeft)
            .add_to(&mut kept, "resonance");
        assert!(kept.labels.is_empty());
        assert!(kept.series.iter().all(|s| s.role == SeriesRole::Markers));
    }

    #[test]
    fn times_off_the_ground_read_to_two_significant_digits() {
        assert_eq!(decoupled_label(2.65), "off 2.6 s");
        assert_eq!(decoupled_label(0.4249), "off 0.42 s");
        assert_eq!(decoupled_label(12.3), "off 12 s");
        assert_eq!(decoupled_label(0.0031), "off 0.0031 s");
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
