//! The adjustable parameters of a scenario, in display order: the table every front end shows.
//! Where the physics checks a range itself (the sweep, the materials' Poisson ratio, the plate
//! mass, the Winkler unit fraction, the integration steps) or the pipeline does (the damping
//! search level), the range here is that constant; the others live only here.

use super::spec::{GRID_SPACING_KEY, ParamKind, ParamSpec};
use crate::dynamics::sweep::{
    DAMPING_SEARCH_LEVEL_RANGE_PCT, DURATION_S_RANGE, END_HZ_RANGE, START_HZ_RANGE, TAPER_S_RANGE,
};
use crate::dynamics::winkler::UNIT_STIFFNESS_FRACTION_RANGE;
use crate::dynamics::{PLATE_MASS_RANGE_KG, STEPS_PER_SAMPLE_RANGE};
use crate::material::{
    PLATE_SHEAR_MODULUS_RANGE_PA, POISSON_RATIO_RANGE, SOIL_SHEAR_MODULUS_RANGE_PA,
};
use crate::scenario::data::{Damping, GroundDamping, ModelKind, Scenario, SurfaceKind};

const SURFACE_KINDS: &[&str] = &["a", "b", "c", "flat", "power-law", "imported"];
const MODEL_KINDS: &[&str] = &["single spring", "Winkler"];
const DAMPING_MODES: &[&str] = &["auto", "value"];

fn surface_kind_index(kind: SurfaceKind) -> f64 {
    match kind {
        SurfaceKind::ProfileA => 0.0,
        SurfaceKind::ProfileB => 1.0,
        SurfaceKind::ProfileC => 2.0,
        SurfaceKind::Flat => 3.0,
        SurfaceKind::PowerLaw => 4.0,
        SurfaceKind::Imported => 5.0,
    }
}

fn surface_kind_from_index(s: &mut Scenario, v: f64) {
    let kind = match v as usize {
        0 => SurfaceKind::ProfileA,
        1 => SurfaceKind::ProfileB,
        2 => SurfaceKind::ProfileC,
        3 => SurfaceKind::Flat,
        4 => SurfaceKind::PowerLaw,
        _ => SurfaceKind::Imported,
    };
    s.surface.kind = kind;
}

fn is_paper_profile(s: &Scenario) -> bool {
    s.surface.kind.paper_profile().is_some()
}

fn is_power_law(s: &Scenario) -> bool {
    s.surface.kind == SurfaceKind::PowerLaw
}

fn is_footprint(s: &Scenario) -> bool {
    matches!(s.surface.kind, SurfaceKind::Flat) || is_paper_profile(s)
}

fn always(_: &Scenario) -> bool {
    true
}

fn is_winkler(s: &Scenario) -> bool {
    s.model.kind == ModelKind::Winkler
}

fn is_single_spring(s: &Scenario) -> bool {
    s.model.kind == ModelKind::SingleSpring
}

/// Whether the damping is the paper's calibrated one (not the ground's radiation).
fn is_calibrated(s: &Scenario) -> bool {
    s.ground.damping == GroundDamping::Calibrated
}

/// Whether the damping of the scenario's model is found automatically.
fn has_automatic_damping(s: &Scenario) -> bool {
    if !is_calibrated(s) {
        return false;
    }
    let damping = match s.model.kind {
        ModelKind::SingleSpring => s.model.spring_damping_ns_per_m,
        ModelKind::Winkler => s.model.ground_damping_ratio,
    };
    matches!(damping, Damping::Auto)
}

/// The index of a damping's mode among [`DAMPING_MODES`]: 0 automatic, 1 a value.
fn damping_mode(damping: Damping) -> f64 {
    if matches!(damping, Damping::Auto) {
        0.0
    } else {
        1.0
    }
}

/// A damping switched to the mode with index `mode` (see [`damping_mode`]); a value keeps the
/// one it had, or starts from `auto_shown`.
fn with_damping_mode(damping: Damping, mode: f64, auto_shown: f64) -> Damping {
    if mode < 0.5 {
        Damping::Auto
    } else {
        Damping::Value(damping_value(damping, auto_shown))
    }
}

fn damping_value(d: Damping, fallback: f64) -> f64 {
    match d {
        Damping::Value(v) => v,
        Damping::Auto => fallback,
    }
}

/// Pascals per megapascal, the display unit of the shear moduli.
const MPA: f64 = 1e6;

/// Ground damping ratio shown while in auto mode (the paper-reference calibration's value).
const AUTO_RATIO_SHOWN: f64 = 0.18;
/// Single-spring damping shown while in auto mode, in N s/m.
const AUTO_SPRING_DAMPING_SHOWN: f64 = 5e4;

pub(super) static REGISTRY: &[ParamSpec] = &[
    ParamSpec {
        key: "surface.kind",
        group: "Surface",
        label: "surface",
        unit: "",
        scale: 1.0,
        min: 0.0,
        max: 5.0,
        step: 1.0,
        kind: ParamKind::Choice(SURFACE_KINDS),
        help: "What the plate is pressed onto: the paper's rough profiles a, b, c (more lateral detail from a to c), a flat surface (the flat-punch reference), a power-law body (Fig. 2) or an imported height map. Flat is stiffest; rough profiles are soft at low load and stiffen as contact spots multiply.",
        get: |s| surface_kind_index(s.surface.kind),
        set: surface_kind_from_index,
        applies: always,
    },
    ParamSpec {
        key: "surface.max_height_m",
        group: "Surface",
        label: "max height",
        unit: "mm",
        scale: 1e-3,
        min: 0.001,
        max: 50.0,
        step: 0.1,
        kind: ParamKind::Continuous,
        help: "Peak-to-valley height of the rough profile. Raise it: the low-load part of the force-displacement curve softens and stretches, the resonance at low drive falls and at high drive drops further. It matters far more than which profile (a, b, c) is used.",
        get: |s| s.surface.max_height_m,
        set: |s, v| s.surface.max_height_m = v,
        applies: is_paper_profile,
    },
    ParamSpec {
        key: "surface.seed",
        group: "Surface",
        label: "seed",
        unit: "",
        scale: 1.0,
        min: 0.0,
        max: 4_294_967_295.0,
        step: 1.0,
        kind: ParamKind::Integer,
        help: "Seed of the random lattices. Another seed is another field of the same statistics: the curve barely changes (the paper's 20 seeds give nearly one curve), while the contact map shows entirely different spots.",
        get: |s| s.surface.seed as f64,
        set: |s, v| s.surface.seed = v as u64,
        applies: is_paper_profile,
    },
    ParamSpec {
        key: GRID_SPACING_KEY,
        group: "Surface",
        label: "grid spacing",
        unit: "mm",
        scale: 1e-3,
        min: 1.0,
        max: 50.0,
        step: 0.5,
        kind: ParamKind::Continuous,
        help: "Cell size of the contact grid (the paper uses 2.2 mm). Finer grids resolve the contact spots better but cost more; because of the 10 mm low-pass a 5 mm grid already carries almost all of the surface.",
        get: |s| s.surface.grid_spacing_m,
        set: |s, v| s.surface.grid_spacing_m = v,
        applies: always,
    },
    ParamSpec {
        key: "surface.lowpass_cutoff_m",
        group: "Surface",
        label: "low-pass cutoff",
        unit: "mm",
        scale: 1e-3,
        min: 2.0,
        max: 200.0,
        step: 1.0,
        kind: ParamKind::Continuous,
        help: "Wavelengths shorter than this are removed from the rough profile. A longer cutoff smooths the asperities: contact spots become broader and fewer, and the curve stiffens earlier.",
        get: |s| s.surface.lowpass_cutoff_m,
        set: |s, v| s.surface.lowpass_cutoff_m = v,
        applies: is_paper_profile,
    },
    ParamSpec {
        key: "surface.length_x_m",
        group: "Surface",
        label: "plate length",
        unit: "m",
        scale: 1.0,
        min: 0.1,
        max: 5.0,
        step: 0.1,
        kind: ParamKind::Continuous,
        help: "Length of the base plate (the paper's is 1.8 m). A larger plate is stiffer in proportion to the square root of its area once in full contact.",
        get: |s| s.surface.length_x_m,
        set: |s, v| s.surface.length_x_m = v,
        applies: is_footprint,
    },
    ParamSpec {
        key: "surface.length_y_m",
        group: "Surface",
        label: "plate width",
        unit: "m",
        scale: 1.0,
        min: 0.1,
        max: 5.0,
        step: 0.1,
        kind: ParamKind::Continuous,
        help: "Width of the base plate (the paper's is 1.0 m).",
        get: |s| s.surface.length_y_m,
        set: |s, v| s.surface.length_y_m = v,
        applies: is_footprint,
    },
    ParamSpec {
        key: "surface.power_law_exponent",
        group: "Surface",
        label: "power-law n",
        unit: "",
        scale: 1.0,
        min: 1.0,
        max: 20.0,
        step: 0.5,
        kind: ParamKind::Continuous,
        help: "Exponent of the body h(r) = alpha^(1-n) r^n: 1 is a cone, 2 a paraboloid (Hertz), large n approaches a flat punch. Flatter bodies are stiffer; force grows as displacement^((n+1)/n).",
        get: |s| s.surface.power_law_exponent,
        set: |s, v| s.surface.power_law_exponent = v,
        applies: is_power_law,
    },
    ParamSpec {
        key: "surface.power_law_alpha_m",
        group: "Surface",
        label: "power-law alpha",
        unit: "mm",
        scale: 1e-3,
        min: 10.0,
        max: 1000.0,
        step: 10.0,
        kind: ParamKind::Continuous,
        help: "Radius of the power-law body, and its height at that radius (the paper uses 250 mm).",
        get: |s| s.surface.power_law_alpha_m,
        set: |s, v| s.surface.power_law_alpha_m = v,
        applies: is_power_law,
    },
    ParamSpec {
        key: "soil.shear_modulus_pa",
        group: "Materials",
        label: "soil G",
        unit: "MPa",
        scale: MPA,
        min: SOIL_SHEAR_MODULUS_RANGE_PA[0] / MPA,
        max: SOIL_SHEAR_MODULUS_RANGE_PA[1] / MPA,
        step: 10.0,
        kind: ParamKind::Continuous,
        help: "Shear modulus of the soil. The soil dominates the contact modulus E*: doubling G nearly doubles every force on the curve and raises the resonance by about the square root of two.",
        get: |s| s.soil.shear_modulus_pa,
        set: |s, v| s.soil.shear_modulus_pa = v,
        applies: always,
    },
    ParamSpec {
        key: "soil.poisson_ratio",
        group: "Materials",
        label: "soil nu",
        unit: "",
        scale: 1.0,
        min: POISSON_RATIO_RANGE[0],
        max: POISSON_RATIO_RANGE[1],
        step: 0.01,
        kind: ParamKind::Continuous,
        help: "Poisson ratio of the soil (0.5 is incompressible). It enters E* through (1 - nu)/(2G) and matters little: the curves for 0.3 and 0.45 nearly coincide.",
        get: |s| s.soil.poisson_ratio,
        set: |s, v| s.soil.poisson_ratio = v,
        applies: always,
    },
    ParamSpec {
        key: "plate.shear_modulus_pa",
        group: "Materials",
        label: "plate G",
        unit: "MPa",
        scale: MPA,
        min: PLATE_SHEAR_MODULUS_RANGE_PA[0] / MPA,
        max: PLATE_SHEAR_MODULUS_RANGE_PA[1] / MPA,
        step: 1000.0,
        kind: ParamKind::Continuous,
        help: "Shear modulus of the base plate (steel: 80 GPa). Far stiffer than soil, so it hardly changes anything unless you make it soil-like.",
        get: |s| s.plate.shear_modulus_pa,
        set: |s, v| s.plate.shear_modulus_pa = v,
        applies: always,
    },
    ParamSpec {
        key: "plate.poisson_ratio",
        group: "Materials",
        label: "plate nu",
        unit: "",
        scale: 1.0,
        min: POISSON_RATIO_RANGE[0],
        max: POISSON_RATIO_RANGE[1],
        step: 0.01,
        kind: ParamKind::Continuous,
        help: "Poisson ratio of the base plate (steel: 0.3).",
        get: |s| s.plate.poisson_ratio,
        set: |s, v| s.plate.poisson_ratio = v,
        applies: always,
    },
    ParamSpec {
        key: "loads.static_force_n",
        group: "Loads",
        label: "static force",
        unit: "kN",
        scale: 1e3,
        min: 1.0,
        max: 2000.0,
        step: 10.0,
        kind: ParamKind::Continuous,
        help: "Hold-down weight on the base plate. It sets the working point on the curve: more static force sits on a stiffer part of the curve, raising the resonance and keeping the plate in contact at higher drive.",
        get: |s| s.loads.static_force_n,
        set: |s, v| s.loads.static_force_n = v,
        applies: always,
    },
    ParamSpec {
        key: "loads.max_drive_force_n",
        group: "Loads",
        label: "max drive force",
        unit: "kN",
        scale: 1e3,
        min: 1.0,
        max: 2000.0,
        step: 10.0,
        kind: ParamKind::Continuous,
        help: "Peak driving force at 100 % drive (the paper's vibrator: 275 kN). The sweep visits static force +/- drive level x this; watch the band on the force-displacement curve.",
        get: |s| s.loads.max_drive_force_n,
        set: |s, v| s.loads.max_drive_force_n = v,
        applies: always,
    },
    ParamSpec {
        key: "curve.max_force_n",
        group: "Loads",
        label: "curve max force",
        unit: "kN",
        scale: 1e3,
        min: 10.0,
        max: 5000.0,
        step: 50.0,
        kind: ParamKind::Continuous,
        help: "How far the quasistatic curve is computed. It should exceed static force + max drive force; beyond the last point the curve continues linearly.",
        get: |s| s.curve.max_force_n,
        set: |s, v| s.curve.max_force_n = v,
        applies: always,
    },
    ParamSpec {
        key: "vibrator.plate_mass_kg",
        group: "Vibrator",
        label: "plate mass",
        unit: "kg",
        scale: 1.0,
        min: PLATE_MASS_RANGE_KG[0],
        max: PLATE_MASS_RANGE_KG[1],
        step: 100.0,
        kind: ParamKind::Continuous,
        help: "Mass of the base plate. The resonance scales as 1/sqrt(mass): a heavier plate rings lower at every drive level.",
        get: |s| s.vibrator.plate_mass_kg,
        set: |s, v| s.vibrator.plate_mass_kg = v,
        applies: always,
    },
    ParamSpec {
        key: "model.kind",
        group: "Model",
        label: "model",
        unit: "",
        scale: 1.0,
        min: 0.0,
        max: 1.0,
        step: 1.0,
        kind: ParamKind::Choice(MODEL_KINDS),
        help: "Single spring: the plate on one nonlinear contact spring (Fig. 5). Winkler: about 50 unilateral contact units, each on its own ground mass (Figs 6-7); its resonance falls much more with drive level, as in the field.",
        get: |s| {
            if s.model.kind == ModelKind::Winkler {
                1.0
            } else {
                0.0
            }
        },
        set: |s, v| {
            s.model.kind = if v >= 0.5 {
                ModelKind::Winkler
            } else {
                ModelKind::SingleSpring
            }
        },
        applies: always,
    },
    ParamSpec {
        key: "model.unit_stiffness_fraction",
        group: "Model",
        label: "unit stiffness",
        unit: "",
        scale: 1.0,
        min: UNIT_STIFFNESS_FRACTION_RANGE[0],
        max: UNIT_STIFFNESS_FRACTION_RANGE[1],
        step: 0.005,
        kind: ParamKind::Continuous,
        help: "Static stiffness of one Winkler unit as a fraction of the curve's smallest tangent stiffness over the visited loads. Smaller means more units and a finer fit of the curve.",
        get: |s| s.model.unit_stiffness_fraction,
        set: |s, v| s.model.unit_stiffness_fraction = v,
        applies: is_winkler,
    },
    ParamSpec {
        key: "model.contact_to_ground_stiffness_ratio",
        group: "Model",
        label: "kc : kg",
        unit: "",
        scale: 1.0,
        min: 0.1,
        max: 100.0,
        step: 0.5,
        kind: ParamKind::Continuous,
        help: "Split of each unit's stiffness between its contact spring and its ground spring. A stiffer contact spring makes detachment sharper and the harmonics stronger.",
        get: |s| s.model.contact_to_ground_stiffness_ratio,
        set: |s, v| s.model.contact_to_ground_stiffness_ratio = v,
        applies: is_winkler,
    },
    ParamSpec {
        key: "model.ground_damping_mode",
        group: "Model",
        label: "ground damping",
        unit: "",
        scale: 1.0,
        min: 0.0,
        max: 1.0,
        step: 1.0,
        kind: ParamKind::Choice(DAMPING_MODES),
        help: "auto: just enough damping that at least one unit stays in contact at the damping search level (default 90 %, the paper's highest drive level: the paper's rule). value: the damping ratio below.",
        get: |s| damping_mode(s.model.ground_damping_ratio),
        set: |s, v| {
            s.model.ground_damping_ratio =
                with_damping_mode(s.model.ground_damping_ratio, v, AUTO_RATIO_SHOWN)
        },
        applies: |s| is_winkler(s) && is_calibrated(s),
    },
    ParamSpec {
        key: "model.ground_damping_ratio",
        group: "Model",
        label: "damping ratio",
        unit: "",
        scale: 1.0,
        min: 0.0,
        max: 2.0,
        step: 0.01,
        kind: ParamKind::Continuous,
        help: "Damping ratio of each ground unit. More damping widens and lowers the resonance peak and keeps units in contact longer.",
        get: |s| damping_value(s.model.ground_damping_ratio, AUTO_RATIO_SHOWN),
        set: |s, v| s.model.ground_damping_ratio = Damping::Value(v),
        applies: |s| {
            is_winkler(s)
                && is_calibrated(s)
                && matches!(s.model.ground_damping_ratio, Damping::Value(_))
        },
    },
    ParamSpec {
        key: "model.spring_damping_mode",
        group: "Model",
        label: "spring damping",
        unit: "",
        scale: 1.0,
        min: 0.0,
        max: 1.0,
        step: 1.0,
        kind: ParamKind::Choice(DAMPING_MODES),
        help: "auto: the smallest damping for which the plate never fully lifts off at the damping search level (default 100 % drive: the paper's rule), found by bisection. value: the damping below.",
        get: |s| damping_mode(s.model.spring_damping_ns_per_m),
        set: |s, v| {
            s.model.spring_damping_ns_per_m = with_damping_mode(
                s.model.spring_damping_ns_per_m,
                v,
                AUTO_SPRING_DAMPING_SHOWN,
            )
        },
        applies: |s| is_single_spring(s) && is_calibrated(s),
    },
    ParamSpec {
        key: "model.spring_damping_ns_per_m",
        group: "Model",
        label: "damping",
        unit: "kN s/m",
        scale: 1e3,
        min: 0.0,
        max: 10_000.0,
        step: 5.0,
        kind: ParamKind::Continuous,
        help: "Viscous damping of the single contact spring. Less damping: a sharper, higher resonance peak and earlier lift-off at high drive.",
        get: |s| damping_value(s.model.spring_damping_ns_per_m, AUTO_SPRING_DAMPING_SHOWN),
        set: |s, v| s.model.spring_damping_ns_per_m = Damping::Value(v),
        applies: |s| {
            is_single_spring(s)
                && is_calibrated(s)
                && matches!(s.model.spring_damping_ns_per_m, Damping::Value(_))
        },
    },
    ParamSpec {
        key: "model.damping_search_level_pct",
        group: "Model",
        label: "damping search level",
        unit: "%",
        scale: 1.0,
        min: DAMPING_SEARCH_LEVEL_RANGE_PCT[0],
        max: DAMPING_SEARCH_LEVEL_RANGE_PCT[1],
        step: 10.0,
        kind: ParamKind::Continuous,
        help: "Drive level at which the automatic damping is searched (the paper's rule: 100 % for the single spring, 90 % for Winkler). The damping found there is used at every level, so a level's result does not depend on which other levels are run. Search at a higher level: more damping, a lower and broader resonance at every level, and contact kept up to that level.",
        get: |s| s.model.damping_search_level_pct(),
        set: |s, v| s.model.set_damping_search_level_pct(v),
        applies: has_automatic_damping,
    },
    ParamSpec {
        key: "model.integration_steps_per_sample",
        group: "Model",
        label: "RK4 steps/sample",
        unit: "",
        scale: 1.0,
        min: STEPS_PER_SAMPLE_RANGE[0] as f64,
        max: STEPS_PER_SAMPLE_RANGE[1] as f64,
        step: 1.0,
        kind: ParamKind::Integer,
        help: "Integration steps per output sample: the RK4 step is 1 / (sample rate x this). The default 2 (0.25 ms at 2 kHz) moves no resonance by more than 0.01 Hz when halved; raise it only to check convergence.",
        get: |s| s.model.integration_steps_per_sample as f64,
        set: |s, v| s.model.integration_steps_per_sample = v as usize,
        applies: always,
    },
    ParamSpec {
        key: "sweep.start_hz",
        group: "Sweep",
        label: "start frequency",
        unit: "Hz",
        scale: 1.0,
        min: START_HZ_RANGE[0],
        max: START_HZ_RANGE[1],
        step: 1.0,
        kind: ParamKind::Continuous,
        help: "Frequency at the start of the linear up-sweep (the paper: 8 Hz). The transfer spectra are shown only inside the swept band.",
        get: |s| s.sweep.start_hz,
        set: |s, v| s.sweep.start_hz = v,
        applies: always,
    },
    ParamSpec {
        key: "sweep.end_hz",
        group: "Sweep",
        label: "end frequency",
        unit: "Hz",
        scale: 1.0,
        min: END_HZ_RANGE[0],
        max: END_HZ_RANGE[1],
        step: 1.0,
        kind: ParamKind::Continuous,
        help: "Frequency at the end of the sweep (the paper: 80 Hz). It must stay above the resonance for the peak to be seen.",
        get: |s| s.sweep.end_hz,
        set: |s, v| s.sweep.end_hz = v,
        applies: always,
    },
    ParamSpec {
        key: "sweep.duration_s",
        group: "Sweep",
        label: "sweep length",
        unit: "s",
        scale: 1.0,
        min: DURATION_S_RANGE[0],
        max: DURATION_S_RANGE[1],
        step: 1.0,
        kind: ParamKind::Continuous,
        help: "Length of the sweep (the paper: 12 s). A slower sweep gives the response more time at each frequency: sharper, slightly higher peaks.",
        get: |s| s.sweep.duration_s,
        set: |s, v| s.sweep.duration_s = v,
        applies: always,
    },
    ParamSpec {
        key: "sweep.taper_s",
        group: "Sweep",
        label: "taper",
        unit: "s",
        scale: 1.0,
        min: TAPER_S_RANGE[0],
        max: TAPER_S_RANGE[1],
        step: 0.05,
        kind: ParamKind::Continuous,
        help: "Length of the cosine taper at each end of the sweep (the paper: 0.25 s). At most half the sweep.",
        get: |s| s.sweep.taper_s,
        set: |s, v| s.sweep.taper_s = v,
        applies: always,
    },
];
