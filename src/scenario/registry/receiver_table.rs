//! The geophone of the signature at depth (docs/model.md#the-signature-at-depth): its depth
//! below the plate and the P wave's attenuation, appended after the sweep. The ranges are the
//! far-field response's own constants.

use super::spec::{ParamKind, ParamSpec};
use crate::scenario::data::Scenario;
use crate::signature::{QUALITY_FACTOR_RANGE, RECEIVER_DEPTH_RANGE_M};

const ATTENUATIONS: &[&str] = &["elastic", "constant Q"];

/// The quality factor a switch to "constant Q" starts from: a moderately lossy sedimentary
/// column (near-surface soils run 10–50, consolidated sediments 50–200).
const STARTING_QUALITY_FACTOR: f64 = 50.0;

fn has_quality_factor(s: &Scenario) -> bool {
    s.receiver.quality_factor.is_some()
}

/// Appended after the last sweep parameter.
pub(super) static RECEIVER_PARAMS: &[ParamSpec] = &[
    ParamSpec {
        key: "receiver.depth_m",
        group: "Receiver",
        label: "geophone depth",
        unit: "m",
        scale: 1.0,
        min: RECEIVER_DEPTH_RANGE_M[0],
        max: RECEIVER_DEPTH_RANGE_M[1],
        step: 50.0,
        kind: ParamKind::Continuous,
        help: "Depth of a vertical geophone below the plate's centre (the paper's borehole geophone sat at 850 m). The P wave the plate's force sends down arrives after z / Vp and falls off as 1/z (Miller & Pursey's far field): the signature view correlates its trace with the pilot and shows how the arrival moves with the drive level.",
        get: |s| s.receiver.depth_m,
        set: |s, v| s.receiver.depth_m = v,
        applies: |_| true,
    },
    ParamSpec {
        key: "receiver.attenuation",
        group: "Receiver",
        label: "attenuation",
        unit: "",
        scale: 1.0,
        min: 0.0,
        max: 1.0,
        step: 1.0,
        kind: ParamKind::Choice(ATTENUATIONS),
        help: "elastic: the ground loses no energy on the way down, the geophone sees the force's time derivative delayed by z / Vp. constant Q: each cycle loses a fixed fraction of its energy, so high frequencies fade over the path (t* = z / (Vp Q)) and the correlated wavelet widens; its peak does not move.",
        get: |s| if has_quality_factor(s) { 1.0 } else { 0.0 },
        set: |s, v| {
            s.receiver.quality_factor = match v as usize {
                0 => None,
                _ => Some(s.receiver.quality_factor.unwrap_or(STARTING_QUALITY_FACTOR)),
            }
        },
        applies: |_| true,
    },
    ParamSpec {
        key: "receiver.quality_factor",
        group: "Receiver",
        label: "quality factor Q",
        unit: "",
        scale: 1.0,
        min: QUALITY_FACTOR_RANGE[0],
        max: QUALITY_FACTOR_RANGE[1],
        step: 5.0,
        kind: ParamKind::Continuous,
        help: "The P wave's quality factor: 2 pi times the energy of a cycle over the energy it loses. Lower Q damps the high frequencies of the sweep more on the way to the geophone.",
        get: |s| s.receiver.quality_factor.unwrap_or(STARTING_QUALITY_FACTOR),
        set: |s, v| s.receiver.quality_factor = Some(v),
        applies: has_quality_factor,
    },
];
