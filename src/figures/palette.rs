//! Colours of the figures: the series palette (Okabe–Ito plus black), the faded grey of
//! pinned comparisons, and the viridis ramp of maps and ordered sequences.

use plotters::style::RGBColor;

/// Distinct, colour-blind-friendly series colours (Okabe–Ito plus black).
pub(super) const PALETTE: [RGBColor; 8] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(240, 228, 66),
    RGBColor(0, 0, 0),
];
/// Grey of faded series (pinned comparisons).
pub(super) const FADED: RGBColor = RGBColor(185, 185, 185);

/// A colour of an ordered sequence (drive levels), `t` in [0, 1] from first to last: the
/// viridis ramp from dark blue to green, stopping short of its pale yellow end.
pub fn sequence_rgb(t: f64) -> [u8; 3] {
    let RGBColor(r, g, b) = ramp(0.85 * t);
    [r, g, b]
}

/// A perceptually ordered colour ramp (viridis at five stops), t in [0, 1].
pub(super) fn ramp(t: f64) -> RGBColor {
    const STOPS: [(f64, f64, f64); 5] = [
        (68.0, 1.0, 84.0),
        (59.0, 82.0, 139.0),
        (33.0, 145.0, 140.0),
        (94.0, 201.0, 98.0),
        (253.0, 231.0, 37.0),
    ];
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    } * (STOPS.len() - 1) as f64;
    let k = (t.floor() as usize).min(STOPS.len() - 2);
    let f = t - k as f64;
    let (a, b) = (STOPS[k], STOPS[k + 1]);
    let mix = |u: f64, v: f64| (u + f * (v - u)).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sequences_run_from_dark_to_light() {
        let [r0, g0, _] = sequence_rgb(0.0);
        let [r1, g1, _] = sequence_rgb(1.0);
        assert!(u16::from(r1) + u16::from(g1) > u16::from(r0) + u16::from(g0) + 200);
    }
}
