//! The Signature pane (docs/model.md#the-signature-at-depth, the paper's Fig. 11): for the
//! selected drive level against the lowest, the weighted-sum ground force correlated with the
//! pilot around lag 0, in kN, and the geophone at depth correlated with the pilot around the
//! travel time z/V_p, in a velocity unit chosen to its amplitude (it falls as 1/z); each
//! wavelet's shift from the lowest level in its title and its peak time in its bottom border,
//! the depth, V_p, travel time and Q beside the levels' legend. Both charts side by side where
//! the pane is wide enough, else one, which `v` flips.

use ratatui::Frame;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::text::{Line, Span};
use ratatui::widgets::Paragraph;
use vibrocontact::figures::chart::{Chart, ChartAxis, ChartSeries, SeriesRole};
use vibrocontact::figures::signature::SignatureTrace;
use vibrocontact::scenario::registry::format_number;
use vibrocontact::signature::{LevelSignature, SignatureShift, Wavelet, signature_shifts};

use super::chart::draw_chart;
use super::{ChartPane, SWEEP_PENDING, ScreenLayout, pane_block, waiting, with_fitting_extras};
use crate::tui::app::App;
use crate::tui::results::{Results, Signatures};
use crate::tui::theme::Theme;

/// Lags shown either side of a wavelet's reference time, in ms: the main lobe and its first
/// side lobes (the ±150 ms the signature keeps would squeeze a 60 Hz cycle into two columns).
pub const SHOWN_HALF_SPAN_MS: f64 = 50.0;
/// From this pane size both wavelets are drawn, side by side under a line naming the levels
/// and the receiver (100 × 30 and up): one above the other, each would keep two rows of plot.
const SIDE_BY_SIDE_MIN_WIDTH: u16 = 64;
const SIDE_BY_SIDE_MIN_HEIGHT: u16 = 10;

/// What the pane shows: the selected level's signature, the lowest level's and their shifts.
pub struct Shown<'a> {
    /// The receiver and every level's signature.
    pub signatures: &'a Signatures,
    /// The level nearest the selected one (a preview runs three).
    pub selected: &'a LevelSignature,
    /// The lowest level, the reference of the shifts.
    pub lowest: &'a LevelSignature,
    /// The selected level's peaks and shifts from the lowest.
    pub shift: SignatureShift,
}

/// The signatures on screen for the selected level, if computed.
pub fn shown<'a>(app: &App, results: &'a Results) -> Option<Shown<'a>> {
    let signatures = results.signatures.as_ref()?;
    let target = app.selected_level_pct();
    let selected = signatures.levels.iter().min_by(|a, b| {
        (a.level_pct - target)
            .abs()
            .total_cmp(&(b.level_pct - target).abs())
    })?;
    let lowest = signatures
        .levels
        .iter()
        .min_by(|a, b| a.level_pct.total_cmp(&b.level_pct))?;
    let shift = signature_shifts(&signatures.levels)
        .into_iter()
        .find(|s| s.level_pct == selected.level_pct)?;
    Some(Shown {
        signatures,
        selected,
        lowest,
        shift,
    })
}

/// A velocity unit for amplitudes up to `peak_m_per_s`: its name and its factor from m/s, the
/// largest unit in which the peak is at least 1.
fn velocity_unit(peak_m_per_s: f64) -> (&'static str, f64) {
    const UNITS: [(&str, f64); 4] = [("m/s", 1.0), ("mm/s", 1e3), ("µm/s", 1e6), ("nm/s", 1e9)];
    UNITS
        .into_iter()
        .find(|(_, factor)| peak_m_per_s * factor >= 1.0)
        .unwrap_or(UNITS[3])
}

/// The wavelet of `trace` in a level's signature.
fn wavelet_of(level: &LevelSignature, trace: SignatureTrace) -> &Wavelet {
    match trace {
        SignatureTrace::WeightedSum => &level.weighted_sum,
        SignatureTrace::Geophone => &level.geophone,
    }
}

/// How a trace is drawn: its unit, the factor from SI, the time in ms the shown lags centre on.
struct Scale {
    unit: &'static str,
    factor: f64,
    reference_ms: f64,
}

fn scale_of(shown: &Shown, trace: SignatureTrace) -> Scale {
    match trace {
        SignatureTrace::WeightedSum => Scale {
            unit: "kN",
            factor: 1e-3,
            reference_ms: 0.0,
        },
        SignatureTrace::Geophone => {
            let peak = [shown.selected, shown.lowest]
                .iter()
                .map(|l| l.geophone.peak.envelope)
                .fold(0.0, f64::max);
            let (unit, factor) = velocity_unit(peak);
            Scale {
                unit,
                factor,
                // Whole milliseconds, so that the axis labels are.
                reference_ms: (shown.signatures.far_field.travel_time_s * 1e3).round(),
            }
        }
    }
}

/// (time in ms, value in the scale's unit × `gain`) within [`SHOWN_HALF_SPAN_MS`] of the
/// reference.
fn points(w: &Wavelet, scale: &Scale, gain: f64) -> Vec<(f64, f64)> {
    w.lag_s
        .iter()
        .zip(&w.value)
        .map(|(t, v)| (t * 1e3, v * scale.factor * gain))
        .filter(|(t, v)| (t - scale.reference_ms).abs() <= SHOWN_HALF_SPAN_MS && v.is_finite())
        .collect()
}

/// The gain that brings the lowest level's wavelet to the selected one's envelope peak, so
/// that their shapes and peak times compare (the lowest level's wavelet is a fraction of the
/// selected one's size; 1 where either peak is not positive).
fn lowest_gain(shown: &Shown, trace: SignatureTrace) -> f64 {
    let selected = wavelet_of(shown.selected, trace).peak.envelope;
    let lowest = wavelet_of(shown.lowest, trace).peak.envelope;
    if selected > 0.0 && lowest > 0.0 {
        selected / lowest
    } else {
        1.0
    }
}

/// The chart of one wavelet: the lowest level faded and scaled to the selected one's peak,
/// the selected one bright on top (one line when the lowest is selected).
pub fn trace_chart(shown: &Shown, trace: SignatureTrace) -> Chart {
    let scale = scale_of(shown, trace);
    let (sel, low) = (
        format_number(shown.selected.level_pct),
        format_number(shown.lowest.level_pct),
    );
    let mut series = Vec::new();
    if shown.lowest.level_pct != shown.selected.level_pct {
        series.push(ChartSeries::new(
            format!("{low} % (lowest, scaled to the peak)"),
            SeriesRole::Pin,
            points(
                wavelet_of(shown.lowest, trace),
                &scale,
                lowest_gain(shown, trace),
            ),
        ));
    }
    series.push(ChartSeries::new(
        format!("{sel} %"),
        SeriesRole::Scenario,
        points(wavelet_of(shown.selected, trace), &scale, 1.0),
    ));
    let top = series
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.1.abs()))
        .fold(0.0, f64::max);
    let top = if top > 0.0 { 1.05 * top } else { 1.0 };
    let r = scale.reference_ms;
    let (title, x_quantity) = match trace {
        SignatureTrace::WeightedSum => (
            format!(
                "Weighted-sum ground force correlated with the pilot (Fig. 11a), {sel} % against {low} %: peak {:+.2} ms, shift {:+.2} ms",
                shown.shift.weighted_sum.time_s * 1e3,
                shown.shift.weighted_sum_shift_ms
            ),
            "lag",
        ),
        SignatureTrace::Geophone => (
            format!(
                "Geophone at {} m correlated with the pilot (Fig. 11b), {sel} % against {low} %: peak {:.2} ms, shift {:+.2} ms",
                format_number(shown.signatures.far_field.receiver.depth_m),
                shown.shift.geophone.time_s * 1e3,
                shown.shift.geophone_shift_ms
            ),
            "time",
        ),
    };
    Chart {
        title,
        x: ChartAxis::linear(
            x_quantity,
            "t",
            "ms",
            (r - SHOWN_HALF_SPAN_MS, r + SHOWN_HALF_SPAN_MS),
        )
        .exactly(),
        y: ChartAxis::linear("correlation with the pilot", "r", scale.unit, (-top, top)),
        series,
        labels: Vec::new(),
    }
}

/// Both charts, as exported.
pub fn charts(app: &App, results: &Results) -> Vec<(ChartPane, Chart)> {
    shown(app, results).map_or_else(Vec::new, |s| {
        vec![
            (
                ChartPane::SignatureWeightedSum,
                trace_chart(&s, SignatureTrace::WeightedSum),
            ),
            (
                ChartPane::SignatureGeophone,
                trace_chart(&s, SignatureTrace::Geophone),
            ),
        ]
    })
}

/// The first of `candidates` that fits in `width` cells (the last one otherwise).
fn fitting(candidates: Vec<String>, width: usize) -> String {
    let last = candidates.last().cloned().unwrap_or_default();
    candidates
        .into_iter()
        .find(|t| t.chars().count() <= width)
        .unwrap_or(last)
}

/// The chart title of one wavelet that fits in `width`: with `level`, the selected level
/// and its peak time too (one chart alone), else the unit and the shift.
fn chart_title(
    shown: &Shown,
    trace: SignatureTrace,
    unit: &str,
    level: bool,
    width: usize,
) -> String {
    let sel = format_number(shown.selected.level_pct);
    let s = &shown.shift;
    let (name, short, peak, shift) = match trace {
        SignatureTrace::WeightedSum => (
            "Weighted sum x pilot",
            "W. sum",
            format!("{:+.2}", s.weighted_sum.time_s * 1e3),
            s.weighted_sum_shift_ms,
        ),
        SignatureTrace::Geophone => (
            "Geophone x pilot",
            "Geophone",
            format!("{:.2}", s.geophone.time_s * 1e3),
            s.geophone_shift_ms,
        ),
    };
    let candidates = if level {
        vec![
            format!("{name} {sel} %, {unit}: peak {peak} ms, shift {shift:+.2} ms"),
            format!("{short} {sel} %, {unit}: peak {peak} ms, shift {shift:+.2} ms"),
            format!("{short} {sel} % {unit}: peak {peak}, shift {shift:+.2} ms"),
            format!("{short} {sel} %: shift {shift:+.2} ms"),
        ]
    } else {
        vec![
            format!("{name}, {unit}: shift {shift:+.2} ms"),
            format!("{short}, {unit}: shift {shift:+.2} ms"),
            format!("{short}: {shift:+.2} ms"),
        ]
    };
    fitting(candidates, width)
}

/// The selected level's peak time and width of one wavelet, for its bottom border.
fn peak_text(shown: &Shown, trace: SignatureTrace, width: usize) -> String {
    let p = match trace {
        SignatureTrace::WeightedSum => shown.shift.weighted_sum,
        SignatureTrace::Geophone => shown.shift.geophone,
    };
    let w = p.half_maximum_width_s * 1e3;
    let t = match trace {
        SignatureTrace::WeightedSum => format!("{:+.2}", p.time_s * 1e3),
        SignatureTrace::Geophone => format!("{:.2}", p.time_s * 1e3),
    };
    fitting(
        vec![
            format!(" peak {t} ms, width {w:.1} ms "),
            format!(" peak {t} ms "),
        ],
        width,
    )
}

/// The receiver: its depth, V_p, the travel time z/V_p and Q, from the longest text to the
/// shortest.
fn receiver_texts(shown: &Shown) -> Vec<String> {
    let sig = shown.signatures;
    let z = format_number(sig.far_field.receiver.depth_m);
    let t = sig.far_field.travel_time_s * 1e3;
    let v_p = sig.far_field.p_wave_speed_m_per_s;
    let q = sig
        .far_field
        .receiver
        .quality_factor
        .map_or_else(|| "none".to_string(), format_number);
    vec![
        format!(" depth {z} m, V_p {v_p:.0} m/s, z/V_p {t:.1} ms, Q {q}"),
        format!(" z {z} m, z/V_p {t:.1} ms, Q {q}"),
        format!(" z/V_p {t:.1} ms, Q {q}"),
    ]
}

/// The two levels in their styles (the lowest called so where `named`), then the first of
/// each of `extras` that still fits in `width`.
fn legend_line(
    shown: &Shown,
    theme: &Theme,
    (width, named): (usize, bool),
    extras: &[Vec<String>],
) -> Line<'static> {
    let mark = theme.legend_mark();
    let mut spans = vec![Span::styled(
        format!("{mark}{} % ", format_number(shown.selected.level_pct)),
        theme.primary(),
    )];
    if shown.lowest.level_pct != shown.selected.level_pct {
        spans.push(Span::styled(
            format!(
                "{mark}{} %{} ",
                format_number(shown.lowest.level_pct),
                if named { " lowest" } else { "" }
            ),
            theme.pinned(),
        ));
    }
    with_fitting_extras(spans, extras, width, theme.dim())
}

/// Draw one wavelet's chart in `area` with `title_level` as [`chart_title`] takes it and
/// `bottom` in its bottom border.
fn draw_trace(
    frame: &mut Frame,
    area: Rect,
    (shown, trace, title_level): (&Shown, SignatureTrace, bool),
    bottom: Line<'static>,
    theme: &Theme,
    layout: &mut ScreenLayout,
) {
    let chart = trace_chart(shown, trace);
    let width = usize::from(area.width.saturating_sub(2));
    let title = chart_title(shown, trace, &chart.y.unit, title_level, width);
    let block = pane_block(title, theme).title_bottom(bottom);
    draw_chart(frame, area, block, &chart, theme, false);
    let pane = match trace {
        SignatureTrace::WeightedSum => ChartPane::SignatureWeightedSum,
        SignatureTrace::Geophone => ChartPane::SignatureGeophone,
    };
    layout.record(pane, area, chart);
}

/// Both wavelets side by side under a line with the levels and the receiver.
fn draw_both(
    frame: &mut Frame,
    area: Rect,
    shown: &Shown,
    theme: &Theme,
    layout: &mut ScreenLayout,
) {
    let [header, charts] =
        Layout::vertical([Constraint::Length(1), Constraint::Min(0)]).areas(area);
    let extras = [receiver_texts(shown)];
    let line = legend_line(shown, theme, (usize::from(header.width), true), &extras);
    frame.render_widget(Paragraph::new(line), header);
    let [left, right] =
        Layout::horizontal([Constraint::Percentage(50), Constraint::Percentage(50)]).areas(charts);
    for (half, trace) in [
        (left, SignatureTrace::WeightedSum),
        (right, SignatureTrace::Geophone),
    ] {
        let width = usize::from(half.width.saturating_sub(2));
        let bottom = Line::styled(peak_text(shown, trace, width), theme.dim());
        draw_trace(frame, half, (shown, trace, false), bottom, theme, layout);
    }
}

pub(super) fn draw(
    frame: &mut Frame,
    area: Rect,
    app: &App,
    theme: &Theme,
    layout: &mut ScreenLayout,
) {
    let Some(shown) = app.results.as_ref().and_then(|r| shown(app, r)) else {
        let block = pane_block("Signature (Fig. 11)", theme);
        waiting(frame, area, block, SWEEP_PENDING, theme);
        return;
    };
    if area.width >= SIDE_BY_SIDE_MIN_WIDTH && area.height >= SIDE_BY_SIDE_MIN_HEIGHT {
        draw_both(frame, area, &shown, theme, layout);
        return;
    }
    let flip = match app.signature_trace {
        SignatureTrace::WeightedSum => " v: geophone",
        SignatureTrace::Geophone => " v: w. sum",
    };
    let width = usize::from(area.width.saturating_sub(2));
    let extras = [vec![flip.to_string()], receiver_texts(&shown)];
    let line = legend_line(&shown, theme, (width, false), &extras);
    draw_trace(
        frame,
        area,
        (&shown, app.signature_trace, true),
        line,
        theme,
        layout,
    );
}

#[cfg(test)]
mod tests {
    use super::velocity_unit;

    #[test]
    fn the_velocity_unit_keeps_the_peak_at_one_or_more() {
        assert_eq!(velocity_unit(2.5e-6), ("µm/s", 1e6));
        assert_eq!(velocity_unit(0.9e-6), ("nm/s", 1e9));
        assert_eq!(velocity_unit(3e-3), ("mm/s", 1e3));
        assert_eq!(velocity_unit(0.0), ("nm/s", 1e9));
    }
}
