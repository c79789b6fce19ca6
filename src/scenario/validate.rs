//! Validation of a scenario (the third layer of `scenario`, above the data and the registry):
//! every parameter the registry describes against the registry's range, then each section's
//! own rules (finite numbers, relations between fields, fields the registry does not show).
//!
//! A scenario is validated once where it enters (load, or an edit through the face); the
//! pipeline's stages trust it, and re-check cheaply, without the registry, only what a direct
//! library caller could get wrong: the sweep in `Sweep::new`, the surface's own rules in
//! `build_surface`, the materials, the Winkler fit's options and the integrator's steps.

use super::data::{
    CurveSpec, Damping, ModelSpec, SCHEMA_VERSION, Scenario, SurfaceKind, SurfaceSpec, VibratorKind,
};
use super::registry::{self, GRID_SPACING_KEY};
use crate::contact::check_steps;
use crate::dynamics::sweep::DAMPING_SEARCH_LEVEL_RANGE_PCT;
use crate::dynamics::winkler::UNIT_STIFFNESS_FRACTION_RANGE;
use crate::dynamics::{Bodies, ControlSpec, REACTION_MASS_RANGE_KG, validate_levels};
use crate::error::{
    Error, Result, number_text, require_in_range, require_non_negative, require_positive,
};

/// Every error of the scenario itself (not its variants): every parameter outside its registry
/// range, then the first error of each section that names no parameter already reported.
pub(super) fn base_errors(scenario: &Scenario) -> Vec<Error> {
    let mut errors = version_error(scenario.version)
        .into_iter()
        .collect::<Vec<_>>();
    errors.extend(range_errors(scenario));
    let sections = [
        scenario.surface.validate(),
        scenario.soil.validate("soil"),
        scenario.plate.validate("plate"),
        validate_curve(&scenario.curve),
        validate_loads_and_masses(scenario),
        validate_vibrator(scenario),
        validate_model(&scenario.model),
        scenario.sweep.validate(),
        scenario.receiver.validate(),
        validate_levels(&scenario.drive_levels_pct),
    ];
    for error in sections.into_iter().filter_map(Result::err) {
        if !names_reported(&errors, &error) {
            errors.push(error);
        }
    }
    errors
}

fn version_error(version: u32) -> Option<Error> {
    (version != SCHEMA_VERSION).then(|| {
        Error::invalid(
            "version",
            version,
            &format!("{SCHEMA_VERSION} (the schema this build reads)"),
        )
    })
}

/// Whether `error` concerns a parameter one of `reported` already names.
fn names_reported(reported: &[Error], error: &Error) -> bool {
    let Error::InvalidParameter { name, .. } = error else {
        return false;
    };
    reported
        .iter()
        .any(|e| matches!(e, Error::InvalidParameter { name: n, .. } if n == name))
}

/// Every parameter that applies to this scenario and lies outside the range the registry gives
/// it ([`super::registry::ParamSpec::check_si`]): the ranges within which every stage of the
/// pipeline gives finite results.
fn range_errors(scenario: &Scenario) -> Vec<Error> {
    registry::registry()
        .iter()
        .filter(|spec| spec.applies(scenario))
        .filter_map(|spec| spec.check(scenario).err())
        .collect()
}

impl SurfaceSpec {
    /// Check the surface: every number finite (a preset never holds NaN or infinity, even in
    /// a field its kind does not use), those of its kind positive, the grid no coarser than
    /// the footprint or the power-law body, and a height map for an imported surface.
    pub fn validate(&self) -> Result<()> {
        require_positive(GRID_SPACING_KEY, self.grid_spacing_m)?;
        for (name, value) in [
            ("surface.max_height_m", self.max_height_m),
            ("surface.lowpass_cutoff_m", self.lowpass_cutoff_m),
            ("surface.length_x_m", self.length_x_m),
            ("surface.length_y_m", self.length_y_m),
            ("surface.power_law_exponent", self.power_law_exponent),
            ("surface.power_law_alpha_m", self.power_law_alpha_m),
        ] {
            if !value.is_finite() {
                return Err(Error::invalid(name, number_text(value), "a finite number"));
            }
        }
        match self.kind {
            SurfaceKind::ProfileA | SurfaceKind::ProfileB | SurfaceKind::ProfileC => {
                require_positive("surface.max_height_m", self.max_height_m)?;
                require_positive("surface.lowpass_cutoff_m", self.lowpass_cutoff_m)?;
                validate_footprint(self)
            }
            SurfaceKind::Flat => validate_footprint(self),
            SurfaceKind::PowerLaw => validate_power_law(self),
            SurfaceKind::Imported => match &self.imported_path {
                Some(_) => validate_import(self),
                None => Err(Error::invalid(
                    "surface.imported_path",
                    "none",
                    "a .npy or .csv height map for kind Imported",
                )),
            },
        }
    }
}

/// The preparation of an imported surface: a positive pixel size and a finite crop corner.
fn validate_import(spec: &SurfaceSpec) -> Result<()> {
    if let Some(p) = spec.imported_pixel_m {
        require_positive("surface.imported_pixel_m", p)?;
    }
    if let Some(corner) = spec.imported_crop_m
        && corner.iter().any(|v| !v.is_finite())
    {
        return Err(Error::invalid(
            "surface.imported_crop_m",
            format!("{corner:?}"),
            "two finite numbers (x0, y0) in m",
        ));
    }
    Ok(())
}

fn validate_power_law(spec: &SurfaceSpec) -> Result<()> {
    if spec.power_law_exponent < 1.0 {
        return Err(Error::invalid(
            "surface.power_law_exponent",
            number_text(spec.power_law_exponent),
            "a finite number >= 1",
        ));
    }
    require_positive("surface.power_law_alpha_m", spec.power_law_alpha_m)?;
    if spec.grid_spacing_m > spec.power_law_alpha_m {
        return Err(Error::invalid(
            GRID_SPACING_KEY,
            number_text(spec.grid_spacing_m),
            &format!("at most power_law_alpha_m = {} m", spec.power_law_alpha_m),
        ));
    }
    Ok(())
}

fn validate_footprint(spec: &SurfaceSpec) -> Result<()> {
    require_positive("surface.length_x_m", spec.length_x_m)?;
    require_positive("surface.length_y_m", spec.length_y_m)?;
    let smaller = spec.length_x_m.min(spec.length_y_m);
    if spec.grid_spacing_m > smaller {
        return Err(Error::invalid(
            GRID_SPACING_KEY,
            number_text(spec.grid_spacing_m),
            &format!(
                "at most the plate's smaller side, {} m",
                number_text(smaller)
            ),
        ));
    }
    Ok(())
}

fn validate_curve(curve: &CurveSpec) -> Result<()> {
    require_positive("curve.max_force_n", curve.max_force_n)?;
    check_steps("curve.steps", curve.steps)
}

fn validate_loads_and_masses(scenario: &Scenario) -> Result<()> {
    require_positive("loads.static_force_n", scenario.loads.static_force_n)?;
    require_positive("loads.max_drive_force_n", scenario.loads.max_drive_force_n)?;
    require_positive("vibrator.plate_mass_kg", scenario.vibrator.plate_mass_kg)?;
    let [low, high] = REACTION_MASS_RANGE_KG;
    require_in_range(
        "vibrator.reaction_mass_kg",
        scenario.vibrator.reaction_mass_kg,
        low,
        high,
    )?;
    Ok(())
}

/// The full vibrator's bodies: their own ranges, and a static load heavier than the plate and
/// the reaction mass (the vehicle's weight is the rest of it).
fn validate_vibrator(scenario: &Scenario) -> Result<()> {
    let v = &scenario.vibrator;
    for (name, value) in [
        ("vibrator.vehicle_bounce_hz", v.vehicle_bounce_hz),
        (
            "vibrator.isolation_damping_ratio",
            v.isolation_damping_ratio,
        ),
        ("vibrator.centring_frequency_hz", v.centring_frequency_hz),
        ("vibrator.centring_damping_ratio", v.centring_damping_ratio),
        ("vibrator.stroke_limit_m", v.stroke_limit_m),
        (
            "ground.density_kg_per_m3",
            scenario.ground.density_kg_per_m3,
        ),
    ] {
        if !value.is_finite() {
            return Err(Error::invalid(name, number_text(value), "a finite number"));
        }
    }
    if v.kind != VibratorKind::Full && v.control_spec().is_closed() {
        return Err(ControlSpec::plate_only_error());
    }
    if v.kind == VibratorKind::Full {
        v.control_spec().validate()?;
        Bodies::full(
            v.plate_mass_kg,
            scenario.loads.static_force_n,
            &v.full_spec(),
        )?;
    }
    Ok(())
}

fn validate_model(model: &ModelSpec) -> Result<()> {
    let [low, high] = UNIT_STIFFNESS_FRACTION_RANGE;
    require_in_range(
        "model.unit_stiffness_fraction",
        model.unit_stiffness_fraction,
        low,
        high,
    )?;
    require_positive(
        "model.contact_to_ground_stiffness_ratio",
        model.contact_to_ground_stiffness_ratio,
    )?;
    if let Damping::Value(z) = model.ground_damping_ratio {
        require_non_negative("model.ground_damping_ratio", z)?;
    }
    if let Damping::Value(c) = model.spring_damping_ns_per_m {
        require_non_negative("model.spring_damping_ns_per_m", c)?;
    }
    if let Some(level_pct) = model.damping_search_level_pct {
        let [low, high] = DAMPING_SEARCH_LEVEL_RANGE_PCT;
        require_in_range("model.damping_search_level_pct", level_pct, low, high)?;
    }
    model.run_options().validate()
}
