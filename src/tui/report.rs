//! The damping report and the forces' report as text (docs/model.md#the-damping-report,
//! docs/model.md#forces): a short form for the status line and the model summary, and the
//! full form of the details overlay (`d`).

use vibrocontact::dynamics::{LevelForces, VibratorModel};
use vibrocontact::pipeline::DampingReport;
use vibrocontact::scenario::registry::format_number;

use super::results::{LevelForceSpectra, Results};

/// The damping's value in words and units: `ground damping ratio 0.183`, `dashpot 420 kN s/m`.
fn value_text(d: &DampingReport) -> String {
    match d.quantity {
        "ground_damping_ratio" => format!("ground damping ratio {:.3}", d.value),
        "radiation_dashpot_ns_per_m" => format!("radiation dashpot {:.2} MN s/m", d.value * 1e-6),
        _ => format!("dashpot {:.0} kN s/m", d.value * 1e-3),
    }
}

/// The damping choice and the system damping ratio it implies: `radiation, zeta 0.21`.
pub fn damping_short(d: &DampingReport) -> String {
    let at = d
        .search_level_pct
        .map_or(String::new(), |l| format!(" at {} %", format_number(l)));
    format!("{}{at}, zeta {:.2}", d.choice, d.system_damping_ratio)
}

/// Every line of the damping report: what was chosen, the total dashpot and the damping ratio
/// it implies, the stiffness check and the ground's numbers.
pub fn damping_lines(d: &DampingReport) -> Vec<String> {
    let mut lines = vec![format!("damping: {}, {}", d.choice, value_text(d))];
    if let (Some(level), Some(search)) = (d.search_level_pct, d.search) {
        lines.push(format!(
            "  found automatically at {} % drive in {} runs{}",
            format_number(level),
            search.runs,
            if search.contact_kept {
                ""
            } else {
                " (contact not kept even at the top of the search)"
            }
        ));
    }
    let trapped = if d.trapped_mass_kg > 0.0 {
        format!(", trapped soil mass {:.0} kg", d.trapped_mass_kg)
    } else {
        String::new()
    };
    lines.push(format!(
        "total dashpot {:.2} MN s/m{trapped}: damping ratio zeta {:.3} on the curve's tangent",
        d.dashpot_ns_per_m * 1e-6,
        d.system_damping_ratio
    ));
    let flat = d
        .flat_punch_stiffness_n_per_m
        .map_or(String::new(), |k| format!(", flat punch K_h {k:.2e}"));
    lines.push(format!(
        "stiffness check (N/m): Lysmer K_L {:.2e}, curve tangent k_t {:.2e}{flat}",
        d.lysmer_stiffness_n_per_m, d.tangent_stiffness_n_per_m
    ));
    lines.push(format!(
        "soil: V_s {:.0} m/s, r0 {:.2} m, Lysmer dashpot C_L {:.2} MN s/m",
        d.shear_wave_speed_m_per_s,
        d.equivalent_radius_m,
        d.lysmer_dashpot_ns_per_m * 1e-6
    ));
    lines
}

/// The model summary of the full vibrator (or the plate on the series ground): the bodies,
/// the support and the damping.
pub fn vibrator_summary(m: &VibratorModel, damping: &DampingReport) -> String {
    let bodies = if m.bodies().reaction.is_some() {
        "full vibrator"
    } else {
        "plate"
    };
    let support = match m {
        VibratorModel::Spring(_) => "single spring".to_string(),
        VibratorModel::Series(_) => "single spring + ground".to_string(),
        VibratorModel::Units(_) => format!("Winkler, {} units", m.unit_count()),
    };
    format!("{bodies} on {support}, {}", damping_short(damping))
}

/// A stroke breach in a few words: `stroke 6.1 cm > 5 cm at 90 %`.
fn breach_text(f: &LevelForces) -> String {
    format!(
        "stroke {:.1} cm > {} cm at {} %",
        f.reaction_stroke_peak_m * 1e2,
        format_number(f.stroke_limit_m * 1e2),
        format_number(f.level_pct)
    )
}

/// The worst stroke breach of a run, with how many other levels breached too.
pub fn stroke_short(forces: &[LevelForceSpectra]) -> Option<String> {
    let breaching: Vec<&LevelForces> = forces
        .iter()
        .map(|f| &f.report)
        .filter(|f| f.stroke_breach_s.is_some())
        .collect();
    let worst = breaching.iter().max_by(|a, b| {
        a.reaction_stroke_peak_m
            .total_cmp(&b.reaction_stroke_peak_m)
    })?;
    let more = match breaching.len() {
        1 => String::new(),
        2 => " (+1 level)".to_string(),
        n => format!(" (+{} levels)", n - 1),
    };
    Some(format!("{}{more}", breach_text(worst)))
}

/// The differences of one level in % of the drive: `rms 1.2 %, peak 3.4 %`.
pub fn difference_text(d: &vibrocontact::dynamics::ForceDifferences) -> String {
    format!(
        "rms {:.1} %, peak {:.1} %",
        d.rms_pct_of_drive, d.peak_pct_of_drive
    )
}

/// The forces' report per level: the weighted sum's and the ground's differences from the
/// contact force, and the reaction-mass stroke against its limit.
pub fn forces_lines(results: &Results) -> Vec<String> {
    let mut lines =
        vec!["level  w.sum - contact (% drive)  ground - contact       stroke".to_string()];
    for f in results.forces.iter().map(|f| &f.report) {
        let stroke = if !results.full_vibrator {
            "-".to_string()
        } else if f.stroke_breach_s.is_some() {
            format!(
                "{:.1} cm > {} cm",
                f.reaction_stroke_peak_m * 1e2,
                format_number(f.stroke_limit_m * 1e2)
            )
        } else {
            format!("{:.1} cm", f.reaction_stroke_peak_m * 1e2)
        };
        let pair = |d: &vibrocontact::dynamics::ForceDifferences| {
            format!("{:5.1} / {:5.1}", d.rms_pct_of_drive, d.peak_pct_of_drive)
        };
        lines.push(format!(
            "{:>4} %  {:<25}  {:<21}  {stroke}",
            format_number(f.level_pct),
            pair(&f.weighted_sum_error),
            pair(&f.ground_minus_contact),
        ));
    }
    lines.push("differences as rms / peak over the sweep, in % of the drive amplitude".into());
    lines
}

#[cfg(test)]
mod tests {
    use vibrocontact::dynamics::{ForceDifferences, LevelForces};

    use super::*;

    fn level(level_pct: f64, stroke_m: f64) -> LevelForceSpectra {
        let none = ForceDifferences::of(std::iter::empty(), 1.0);
        LevelForceSpectra {
            level_pct,
            spectra: Default::default(),
            report: LevelForces {
                level_pct,
                weighted_sum_error: none,
                ground_minus_contact: none,
                reaction_stroke_peak_m: stroke_m,
                reaction_stroke_peak_s: 1.0,
                stroke_limit_m: 0.05,
                stroke_breach_s: (stroke_m > 0.05).then_some(0.5),
                vehicle_peak_m: 0.0,
            },
        }
    }

    #[test]
    fn the_worst_stroke_breach_is_named_with_its_level() {
        assert_eq!(stroke_short(&[level(10.0, 0.01)]), None);
        let forces = [level(10.0, 0.01), level(70.0, 0.055), level(90.0, 0.061)];
        assert_eq!(
            stroke_short(&forces).as_deref(),
            Some("stroke 6.1 cm > 5 cm at 90 % (+1 level)")
        );
    }
}
