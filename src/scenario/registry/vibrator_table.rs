//! The parameters of the ground impedance and the full vibrator (docs/model.md#ground-impedance,
//! docs/model.md#the-full-vibrator), spliced into the registry's display order: the soil
//! density after the soil's Poisson ratio, the damping choice after the model kind, the bodies
//! after the plate mass. Every range is the physics' own constant.

use super::spec::{ParamKind, ParamSpec};
use crate::dynamics::HoldDown;
use crate::dynamics::REACTION_MASS_RANGE_KG;
use crate::dynamics::forces::STROKE_LIMIT_RANGE_M;
use crate::dynamics::ground::SOIL_DENSITY_RANGE_KG_PER_M3;
use crate::dynamics::vibrator::{
    CENTRING_DAMPING_RATIO_RANGE, CENTRING_FREQUENCY_RANGE_HZ, ISOLATION_DAMPING_RATIO_RANGE,
    VEHICLE_BOUNCE_RANGE_HZ,
};
use crate::scenario::data::{GroundDamping, Scenario, VibratorKind};

const VIBRATOR_KINDS: &[&str] = &["plate only", "full"];
const HOLD_DOWNS: &[&str] = &["air bags", "constant force"];
const GROUND_DAMPINGS: &[&str] = &["calibrated", "radiation", "radiation + cone"];

/// Whether the scenario runs the full vibrator.
pub(super) fn is_full(s: &Scenario) -> bool {
    s.vibrator.kind == VibratorKind::Full
}

fn has_air_bags(s: &Scenario) -> bool {
    is_full(s) && s.vibrator.hold_down == HoldDown::AirBags
}

fn always(_: &Scenario) -> bool {
    true
}

/// Inserted after `soil.poisson_ratio`.
pub(super) static GROUND_PARAMS: &[ParamSpec] = &[ParamSpec {
    key: "ground.density_kg_per_m3",
    group: "Materials",
    label: "soil density",
    unit: "kg/m3",
    scale: 1.0,
    min: SOIL_DENSITY_RANGE_KG_PER_M3[0],
    max: SOIL_DENSITY_RANGE_KG_PER_M3[1],
    step: 50.0,
    kind: ParamKind::Continuous,
    help: "Density of the soil. With the shear modulus it sets the shear-wave speed sqrt(G/rho) and the ground's radiation damping, 3.4 r0^2 sqrt(rho G)/(1 - nu) (Lysmer): a denser soil carries more energy away from the plate. It does not change the contact curve.",
    get: |s| s.ground.density_kg_per_m3,
    set: |s, v| s.ground.density_kg_per_m3 = v,
    applies: always,
}];

/// Inserted after `model.kind`.
pub(super) static DAMPING_CHOICE_PARAMS: &[ParamSpec] = &[ParamSpec {
    key: "ground.damping",
    group: "Model",
    label: "damping from",
    unit: "",
    scale: 1.0,
    min: 0.0,
    max: 2.0,
    step: 1.0,
    kind: ParamKind::Choice(GROUND_DAMPINGS),
    help: "Where the damping comes from. calibrated: the paper's, a value or the automatic rule below (a free knob that decides how far the resonance falls). radiation: the waves the plate sends into the half-space, from the soil alone (Lysmer: dashpot 3.4 r0^2 sqrt(rho G)/(1 - nu) on the ground side). radiation + cone: Wolf's cone, with the soil mass that moves with the plate when nu > 1/3. Watch how much of the resonance's fall survives physical damping.",
    get: |s| match s.ground.damping {
        GroundDamping::Calibrated => 0.0,
        GroundDamping::Radiation => 1.0,
        GroundDamping::RadiationCone => 2.0,
    },
    set: |s, v| {
        s.ground.damping = match v as usize {
            0 => GroundDamping::Calibrated,
            1 => GroundDamping::Radiation,
            _ => GroundDamping::RadiationCone,
        }
    },
    applies: always,
}];

/// Inserted after `vibrator.plate_mass_kg`.
pub(super) static VIBRATOR_PARAMS: &[ParamSpec] = &[
    ParamSpec {
        key: "vibrator.kind",
        group: "Vibrator",
        label: "vibrator",
        unit: "",
        scale: 1.0,
        min: 0.0,
        max: 1.0,
        step: 1.0,
        kind: ParamKind::Choice(VIBRATOR_KINDS),
        help: "plate only: the paper's model, the base plate alone under a constant hold-down force with the drive on it. full: the reaction mass on the actuator (pushed up while the plate is pushed down) and the vehicle on its air bags as well; the weighted-sum ground force -(Mr ar + Mb ab) can then be compared with the true contact force.",
        get: |s| if is_full(s) { 1.0 } else { 0.0 },
        set: |s, v| {
            s.vibrator.kind = if v >= 0.5 {
                VibratorKind::Full
            } else {
                VibratorKind::PlateOnly
            }
        },
        applies: always,
    },
    ParamSpec {
        key: "vibrator.reaction_mass_kg",
        group: "Vibrator",
        label: "reaction mass",
        unit: "kg",
        scale: 1.0,
        min: REACTION_MASS_RANGE_KG[0],
        max: REACTION_MASS_RANGE_KG[1],
        step: 100.0,
        kind: ParamKind::Continuous,
        help: "The heavy mass the actuator pushes against (about 4000 kg on a 60,000 lbf vibrator). A lighter one moves further for the same force: watch the stroke against its limit at low frequency.",
        get: |s| s.vibrator.reaction_mass_kg,
        set: |s, v| s.vibrator.reaction_mass_kg = v,
        applies: always,
    },
    ParamSpec {
        key: "vibrator.hold_down",
        group: "Vibrator",
        label: "hold-down",
        unit: "",
        scale: 1.0,
        min: 0.0,
        max: 1.0,
        step: 1.0,
        kind: ParamKind::Choice(HOLD_DOWNS),
        help: "air bags: the vehicle is a body on isolation springs and dampers pressing on the plate. constant force: its weight acts on the plate as a constant force; then the weighted sum equals the dynamic contact force exactly.",
        get: |s| match s.vibrator.hold_down {
            HoldDown::AirBags => 0.0,
            HoldDown::ConstantForce => 1.0,
        },
        set: |s, v| {
            s.vibrator.hold_down = if v >= 0.5 {
                HoldDown::ConstantForce
            } else {
                HoldDown::AirBags
            }
        },
        applies: is_full,
    },
    ParamSpec {
        key: "vibrator.vehicle_bounce_hz",
        group: "Vibrator",
        label: "vehicle bounce",
        unit: "Hz",
        scale: 1.0,
        min: VEHICLE_BOUNCE_RANGE_HZ[0],
        max: VEHICLE_BOUNCE_RANGE_HZ[1],
        step: 0.1,
        kind: ParamKind::Continuous,
        help: "Frequency at which the vehicle bounces on its air bags (2-3 Hz on a buggy vibrator); it sets their stiffness. The vehicle mass is the static load over g less the plate and reaction mass. Well below the sweep, the vehicle hardly moves and its air bags pass little force.",
        get: |s| s.vibrator.vehicle_bounce_hz,
        set: |s, v| s.vibrator.vehicle_bounce_hz = v,
        applies: has_air_bags,
    },
    ParamSpec {
        key: "vibrator.isolation_damping_ratio",
        group: "Vibrator",
        label: "air-bag damping",
        unit: "",
        scale: 1.0,
        min: ISOLATION_DAMPING_RATIO_RANGE[0],
        max: ISOLATION_DAMPING_RATIO_RANGE[1],
        step: 0.05,
        kind: ParamKind::Continuous,
        help: "Damping ratio of the vehicle on its air bags. The damper's force rises with frequency: it is most of what the weighted sum misses at the top of the sweep.",
        get: |s| s.vibrator.isolation_damping_ratio,
        set: |s, v| s.vibrator.isolation_damping_ratio = v,
        applies: has_air_bags,
    },
    ParamSpec {
        key: "vibrator.centring_frequency_hz",
        group: "Vibrator",
        label: "centring frequency",
        unit: "Hz",
        scale: 1.0,
        min: CENTRING_FREQUENCY_RANGE_HZ[0],
        max: CENTRING_FREQUENCY_RANGE_HZ[1],
        step: 0.1,
        kind: ParamKind::Continuous,
        help: "Frequency of the reaction mass on its centring support (a weak spring, 1-2 Hz), which keeps it mid-stroke. Below it the reaction mass follows the plate; above it the actuator force accelerates it.",
        get: |s| s.vibrator.centring_frequency_hz,
        set: |s, v| s.vibrator.centring_frequency_hz = v,
        applies: is_full,
    },
    ParamSpec {
        key: "vibrator.centring_damping_ratio",
        group: "Vibrator",
        label: "centring damping",
        unit: "",
        scale: 1.0,
        min: CENTRING_DAMPING_RATIO_RANGE[0],
        max: CENTRING_DAMPING_RATIO_RANGE[1],
        step: 0.05,
        kind: ParamKind::Continuous,
        help: "Damping ratio of the reaction mass's centring support.",
        get: |s| s.vibrator.centring_damping_ratio,
        set: |s, v| s.vibrator.centring_damping_ratio = v,
        applies: is_full,
    },
    ParamSpec {
        key: "vibrator.stroke_limit_m",
        group: "Vibrator",
        label: "stroke limit",
        unit: "mm",
        scale: 1e-3,
        min: STROKE_LIMIT_RANGE_M[0] * 1e3,
        max: STROKE_LIMIT_RANGE_M[1] * 1e3,
        step: 5.0,
        kind: ParamKind::Continuous,
        help: "Half the actuator's stroke (about +/-50 mm): the reaction mass's travel relative to the plate beyond it is reported per level. The stroke is largest at the low end of the sweep, where the same force moves the reaction mass furthest.",
        get: |s| s.vibrator.stroke_limit_m,
        set: |s, v| s.vibrator.stroke_limit_m = v,
        applies: is_full,
    },
];
