//! `vibrocontact winkler`: fit the Winkler unit set to the curve
//! (docs/model.md#winkler-multispring) and write it in
//! the format `sweep --springs` reads, with a summary of the fit on standard error.

use std::io::Write;
use std::path::PathBuf;

use anyhow::{Result, bail};
use clap::Args;
use vibrocontact::dynamics::VibratorModel;
use vibrocontact::dynamics::files::write_units_csv;
use vibrocontact::dynamics::winkler::static_force_n;
use vibrocontact::monitor::Monitor;
use vibrocontact::pipeline::{Basis, DynamicModel, DynamicsRequest, Pipeline};
use vibrocontact::scenario::ModelKind;

use super::common::write_output;
use super::sweep::{DynamicsArgs, validated};

/// Options of `vibrocontact winkler`.
#[derive(Debug, Args)]
#[command(allow_negative_numbers = true)]
pub struct WinklerArgs {
    #[command(flatten)]
    dynamics: DynamicsArgs,
    /// Write the unit set here (CSV: gap_m,k_contact_n_per_m,k_ground_n_per_m,c_ground_ns_per_m,mass_kg)
    #[arg(long, value_name = "FILE.csv")]
    out: PathBuf,
}

/// Loads, as fractions of the visited range, at which the fit is shown.
const SHOWN_LOAD_FRACTIONS: [f64; 5] = [0.0, 0.25, 0.5, 0.75, 1.0];

/// Run `vibrocontact winkler`.
pub fn run(args: &WinklerArgs, force: bool) -> Result<()> {
    let mut scenario = args.dynamics.scenario()?;
    scenario.model.kind = ModelKind::Winkler;
    let scenario = validated(scenario)?;
    let monitor = Monitor::none();
    let mut pipeline = Pipeline::new();
    let basis = args.dynamics.basis(&monitor)?;
    let curve = match &basis {
        Basis::Curve(curve) => curve.as_ref().clone(),
        Basis::Solved | Basis::Units(_) => pipeline.curve(&scenario, &monitor)?.run.curve.clone(),
    };
    let request = DynamicsRequest::of(&scenario).on(basis);
    let (fitted, damped, _) = pipeline.damped(&request, &monitor)?;
    let model = match &damped.model {
        DynamicModel::Winkler(model) => model,
        DynamicModel::Vibrator(VibratorModel::Units(v)) => v.support(),
        _ => bail!("the Winkler fit produced no unit set"),
    };
    let Some(fit) = &fitted.fit else {
        bail!("the Winkler fit produced no unit set");
    };
    let units = model.units();
    write_output(Some(&args.out), force, |w: &mut dyn Write| {
        write_units_csv(w, &units)
    })?;
    let [lo, hi] = fit.load_range_n;
    eprintln!(
        "{} units fitted over {:.1} - {:.1} kN: k_e = {:.4e} N/m ({} x the smallest tangent stiffness {:.4e} N/m), k_c : k_g = {}",
        units.len(),
        lo / 1e3,
        hi / 1e3,
        fit.unit_static_stiffness_n_per_m,
        scenario.model.unit_stiffness_fraction,
        fit.min_tangent_stiffness_n_per_m,
        scenario.model.contact_to_ground_stiffness_ratio
    );
    eprintln!(
        "static fit error over the visited loads: rms {:.3} %, max {:.3} %",
        100.0 * fit.rms_relative_error,
        100.0 * fit.max_relative_error
    );
    let d = &damped.damping;
    let how = match d.search {
        Some(s) if s.contact_kept => format!(
            "automatic: just keeps a unit in contact at {} %",
            d.search_level_pct.unwrap_or(100.0)
        ),
        Some(_) => format!(
            "automatic, but the plate decouples at {} % even at this limit",
            d.search_level_pct.unwrap_or(100.0)
        ),
        None => d.choice.to_string(),
    };
    let under = if d.search.is_some() && scenario.vibrator.control_spec().is_closed() {
        ", searched under ground-force control"
    } else {
        ""
    };
    eprintln!("ground damping ratio {:.4} ({how}{under})", d.value);
    eprintln!("  load_kn  displacement_mm  fitted_kn  error_pct");
    for fraction in SHOWN_LOAD_FRACTIONS {
        let load = lo + fraction * (hi - lo);
        let d_m = curve.displacement_at(load);
        let target = curve.force_at(d_m);
        let fitted_n = static_force_n(&units, d_m);
        let error = if target > 0.0 {
            format!("{:9.3}", 100.0 * (fitted_n - target) / target)
        } else {
            "        -".to_string()
        };
        eprintln!(
            "  {:7.1}  {:15.4}  {:9.1}  {error}",
            target / 1e3,
            d_m * 1e3,
            fitted_n / 1e3
        );
    }
    eprintln!("wrote {} units to {}", units.len(), args.out.display());
    Ok(())
}
