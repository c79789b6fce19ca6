//! The multispring Winkler model (docs/model.md#winkler-multispring, Figs 6–7): N unilateral
//! contact springs k_c with initial gaps g_i, each on its own ground mass m_i held by a spring k_g
//! and a damper c_g:
//!
//! ```text
//! f_i = k_c · max(0, x − y_i − g_i)
//! M ẍ   = F_s + F_d(t) − Σ f_i
//! m_i ÿ_i = f_i − k_g y_i − c_g ẏ_i
//! ```
//!
//! The units are fitted to a quasistatic curve (docs/model.md#winkler-multispring, steps 1–3), the
//! integration starts from the nonlinear static equilibrium, and the ground damping is given or
//! found automatically as just enough to keep at least one unit in contact at the highest drive
//! level.

use super::force_series::ForceSample;
use super::{
    AutoDamping, Contact, ContactModel, Drive, RunOptions, decouples, smallest_keeping_contact,
};
use crate::contact::ForceDisplacement;
use crate::error::{Error, Result, require_in_range, require_non_negative, require_positive};
use crate::monitor::Monitor;

/// Valid static stiffnesses of one unit, as a fraction of the curve's smallest tangent
/// stiffness over the visited loads (below 0.001 a fit needs thousands of units).
pub const UNIT_STIFFNESS_FRACTION_RANGE: [f64; 2] = [0.001, 1.0];
/// More units than this means the unit stiffness fraction is far too small for the curve.
pub const MAX_UNITS: usize = 5000;
/// Points of the walk along the curve (the crossings are then refined by bisection).
const WALK_POINTS: usize = 4000;
/// Points at which the tangent stiffness and the fit error are sampled.
const SAMPLE_POINTS: usize = 512;
/// Fit errors are measured where the load is at least this share of the top of the range
/// (relative errors at vanishing load say nothing).
const MIN_RELATIVE_LOAD: f64 = 0.01;
/// Automatic ground damping: start of the bracket search, its limit, and the relative
/// tolerance of the bisection.
const AUTO_START_RATIO: f64 = 0.5;
const AUTO_LIMIT_RATIO: f64 = 2.0;
const AUTO_RELATIVE_TOLERANCE: f64 = 5e-3;

/// One contact unit: spring, gap, ground mass, ground spring and damper.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Unit {
    /// Initial gap g_i between the plate at first contact and the contact spring, in m.
    pub gap_m: f64,
    /// Contact spring k_c in N/m.
    pub k_contact_n_per_m: f64,
    /// Ground spring k_g in N/m.
    pub k_ground_n_per_m: f64,
    /// Ground damper c_g in N s/m.
    pub c_ground_ns_per_m: f64,
    /// Ground mass m_i in kg.
    pub mass_kg: f64,
}

impl Unit {
    /// Static stiffness of the unit, k_e = k_c k_g / (k_c + k_g), in N/m
    /// (docs/model.md#winkler-multispring, step 1).
    pub fn static_stiffness_n_per_m(&self) -> f64 {
        self.k_contact_n_per_m * self.k_ground_n_per_m
            / (self.k_contact_n_per_m + self.k_ground_n_per_m)
    }

    /// Damping ratio of the ground oscillator, ζ = c_g / (2 √(k_g m)).
    pub fn damping_ratio(&self) -> f64 {
        self.c_ground_ns_per_m / (2.0 * (self.k_ground_n_per_m * self.mass_kg).sqrt())
    }

    /// Check every field; `label` names the unit in errors (e.g. `unit 7`).
    pub fn validate(&self, label: &str) -> Result<()> {
        let name = |field: &str| format!("{label} {field}");
        require_non_negative(&name("gap_m"), self.gap_m)?;
        require_positive(&name("k_contact_n_per_m"), self.k_contact_n_per_m)?;
        require_positive(&name("k_ground_n_per_m"), self.k_ground_n_per_m)?;
        require_non_negative(&name("c_ground_ns_per_m"), self.c_ground_ns_per_m)?;
        require_positive(&name("mass_kg"), self.mass_kg)?;
        Ok(())
    }
}

/// The static force Σ k_e max(0, d − g_i) of a unit set at plate displacement d, in N: the
/// fitted curve (docs/model.md#winkler-multispring, step 2).
pub fn static_force_n(units: &[Unit], d_m: f64) -> f64 {
    units
        .iter()
        .map(|u| u.static_stiffness_n_per_m() * (d_m - u.gap_m).max(0.0))
        .sum()
}

/// The free choices of a fit (docs/model.md#winkler-multispring).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WinklerFitOptions {
    /// Static stiffness of one unit as a fraction of the curve's smallest tangent stiffness
    /// over the visited loads.
    pub unit_stiffness_fraction: f64,
    /// k_c : k_g.
    pub contact_to_ground_stiffness_ratio: f64,
    /// Base-plate mass M in kg; the ground masses share it equally.
    pub plate_mass_kg: f64,
    /// Smallest load the sweep visits, F_s − F_max (at least 0), in N.
    pub min_load_n: f64,
    /// Largest load the sweep visits, F_s + F_max, in N.
    pub max_load_n: f64,
}

impl WinklerFitOptions {
    /// Options for a plate under `static_force_n` driven up to `max_drive_force_n` (100 %).
    pub fn new(
        unit_stiffness_fraction: f64,
        contact_to_ground_stiffness_ratio: f64,
        plate_mass_kg: f64,
        static_force_n: f64,
        max_drive_force_n: f64,
    ) -> Self {
        WinklerFitOptions {
            unit_stiffness_fraction,
            contact_to_ground_stiffness_ratio,
            plate_mass_kg,
            min_load_n: (static_force_n - max_drive_force_n).max(0.0),
            max_load_n: static_force_n + max_drive_force_n,
        }
    }

    fn validate(&self) -> Result<()> {
        let [low, high] = UNIT_STIFFNESS_FRACTION_RANGE;
        require_in_range(
            "model.unit_stiffness_fraction",
            self.unit_stiffness_fraction,
            low,
            high,
        )?;
        require_positive(
            "model.contact_to_ground_stiffness_ratio",
            self.contact_to_ground_stiffness_ratio,
        )?;
        require_positive("vibrator.plate_mass_kg", self.plate_mass_kg)?;
        require_non_negative("visited minimum load", self.min_load_n)?;
        require_positive("visited maximum load", self.max_load_n)?;
        if self.max_load_n <= self.min_load_n {
            return Err(Error::invalid(
                "visited maximum load",
                self.max_load_n,
                &format!("more than the minimum load {} N", self.min_load_n),
            ));
        }
        Ok(())
    }
}

/// A unit set fitted to a curve, without damping, with the quality of the fit.
#[derive(Debug, Clone, PartialEq)]
pub struct WinklerFit {
    /// The units in order of increasing gap (c_g = 0; damping is added by the model).
    pub units: Vec<Unit>,
    /// Static stiffness k_e of each unit, in N/m.
    pub unit_static_stiffness_n_per_m: f64,
    /// The curve's smallest tangent stiffness over the visited loads, in N/m.
    pub min_tangent_stiffness_n_per_m: f64,
    /// The visited loads [F_s − F_max, F_s + F_max] (lower end at least 0), in N.
    pub load_range_n: [f64; 2],
    /// The displacements of those loads on the curve, in m.
    pub displacement_range_m: [f64; 2],
    /// RMS of (fitted − target) / target over the visited loads.
    pub rms_relative_error: f64,
    /// Largest |fitted − target| / target over the visited loads.
    pub max_relative_error: f64,
}

/// Fit units to a quasistatic curve (docs/model.md#winkler-multispring): k_e = fraction × the
/// smallest tangent stiffness over the visited loads; walk along the curve from first contact to
/// the top of the visited loads and add a unit with gap g = d wherever the units so far stop
/// carrying F(d); split k_e by the ratio k_c : k_g; give each ground mass an equal share of the
/// plate mass.
pub fn fit_units(curve: &ForceDisplacement, options: &WinklerFitOptions) -> Result<WinklerFit> {
    options.validate()?;
    let d_lo = curve.displacement_at(options.min_load_n);
    let d_hi = curve.displacement_carrying("visited maximum load", options.max_load_n)?;
    let min_tangent = min_tangent_stiffness(curve, d_lo, d_hi);
    if min_tangent <= 0.0 {
        return Err(Error::invalid(
            "force-displacement curve",
            format!("tangent stiffness 0 between {d_lo:e} m and {d_hi:e} m"),
            "a curve that stiffens under every load the sweep visits",
        ));
    }
    let k_e = options.unit_stiffness_fraction * min_tangent;
    let gaps = walk_gaps(curve, k_e, d_hi, options.unit_stiffness_fraction)?;
    let r = options.contact_to_ground_stiffness_ratio;
    let mass_kg = options.plate_mass_kg / gaps.len() as f64;
    let units: Vec<Unit> = gaps
        .iter()
        .map(|&gap_m| Unit {
            gap_m,
            k_contact_n_per_m: k_e * (1.0 + r),
            k_ground_n_per_m: k_e * (1.0 + 1.0 / r),
            c_ground_ns_per_m: 0.0,
            mass_kg,
        })
        .collect();
    let (rms, max) = fit_errors(curve, &units, options.min_load_n, options.max_load_n);
    Ok(WinklerFit {
        units,
        unit_static_stiffness_n_per_m: k_e,
        min_tangent_stiffness_n_per_m: min_tangent,
        load_range_n: [options.min_load_n, options.max_load_n],
        displacement_range_m: [d_lo, d_hi],
        rms_relative_error: rms,
        max_relative_error: max,
    })
}

/// The smallest dF/dd over [d_lo, d_hi], sampled at the curve's points and on a fine grid.
fn min_tangent_stiffness(curve: &ForceDisplacement, d_lo: f64, d_hi: f64) -> f64 {
    let start = d_lo.max(1e-9 * d_hi);
    let grid =
        (0..=SAMPLE_POINTS).map(|k| start + (d_hi - start) * k as f64 / SAMPLE_POINTS as f64);
    let nodes = curve
        .displacement_m()
        .iter()
        .copied()
        .filter(|&d| d > start && d < d_hi);
    grid.chain(nodes)
        .map(|d| curve.stiffness_at(d))
        .fold(f64::INFINITY, f64::min)
}

/// Gaps of units of static stiffness `k_e` such that Σ k_e (d − g_i)+ carries F(d) from first
/// contact to `d_hi` (docs/model.md#winkler-multispring, step 2). Between two gaps the fitted
/// line lies on or above the curve; each new gap sits where the units so far would fall below
/// it (found by bisection).
fn walk_gaps(curve: &ForceDisplacement, k_e: f64, d_hi: f64, fraction: f64) -> Result<Vec<f64>> {
    let shortfall = |gaps: &[f64], d: f64| {
        curve.force_at(d) - k_e * gaps.iter().map(|g| (d - g).max(0.0)).sum::<f64>()
    };
    // Rounding of the force sums; a shortfall below this is no shortfall.
    let tolerance_n = 1e-12 * curve.max_force_n();
    let mut gaps = vec![0.0];
    let mut previous = 0.0_f64;
    for j in 1..=WALK_POINTS {
        let d = d_hi * j as f64 / WALK_POINTS as f64;
        while shortfall(&gaps, d) > tolerance_n {
            let mut low = previous.max(*gaps.last().unwrap_or(&0.0));
            let mut high = d;
            for _ in 0..100 {
                let mid = 0.5 * (low + high);
                if shortfall(&gaps, mid) > 0.0 {
                    high = mid;
                } else {
                    low = mid;
                }
                if high - low <= 1e-14 * d_hi {
                    break;
                }
            }
            gaps.push(low);
            if gaps.len() > MAX_UNITS {
                return Err(Error::invalid(
                    "model.unit_stiffness_fraction",
                    fraction,
                    &format!("a fraction large enough for at most {MAX_UNITS} units on this curve"),
                ));
            }
        }
        previous = d;
    }
    Ok(gaps)
}

/// RMS and largest relative error of the fitted static curve over the loads
/// [max(min_load, 1 % of max_load), max_load].
fn fit_errors(
    curve: &ForceDisplacement,
    units: &[Unit],
    min_load_n: f64,
    max_load_n: f64,
) -> (f64, f64) {
    let d_lo = curve.displacement_at(min_load_n.max(MIN_RELATIVE_LOAD * max_load_n));
    let d_hi = curve.displacement_at(max_load_n);
    let errors: Vec<f64> = (0..=SAMPLE_POINTS)
        .map(|k| {
            let d = d_lo + (d_hi - d_lo) * k as f64 / SAMPLE_POINTS as f64;
            let target = curve.force_at(d);
            (static_force_n(units, d) - target) / target
        })
        .collect();
    let rms = (errors.iter().map(|e| e * e).sum::<f64>() / errors.len() as f64).sqrt();
    let max = errors.iter().fold(0.0_f64, |m, e| m.max(e.abs()));
    (rms, max)
}

/// The Winkler model ready to integrate: plate, static load and units (stored by field for a
/// tight inner loop), with the static equilibrium solved.
#[derive(Debug, Clone, PartialEq)]
pub struct Winkler {
    plate_mass_kg: f64,
    static_force_n: f64,
    gap_m: Vec<f64>,
    k_contact_n_per_m: Vec<f64>,
    k_ground_n_per_m: Vec<f64>,
    c_ground_ns_per_m: Vec<f64>,
    inverse_mass_per_kg: Vec<f64>,
    mass_kg: Vec<f64>,
    static_state: Vec<f64>,
}

impl Winkler {
    /// The model of a plate of `plate_mass_kg` under `static_force_n` on `units`.
    pub fn new(plate_mass_kg: f64, static_force_n: f64, units: &[Unit]) -> Result<Self> {
        require_positive("vibrator.plate_mass_kg", plate_mass_kg)?;
        require_positive("loads.static_force_n", static_force_n)?;
        if units.is_empty() {
            return Err(Error::invalid("Winkler units", 0, "at least one unit"));
        }
        for (i, u) in units.iter().enumerate() {
            u.validate(&format!("unit {}", i + 1))?;
        }
        let field = |f: fn(&Unit) -> f64| units.iter().map(f).collect::<Vec<f64>>();
        let mut model = Winkler {
            plate_mass_kg,
            static_force_n,
            gap_m: field(|u| u.gap_m),
            k_contact_n_per_m: field(|u| u.k_contact_n_per_m),
            k_ground_n_per_m: field(|u| u.k_ground_n_per_m),
            c_ground_ns_per_m: field(|u| u.c_ground_ns_per_m),
            inverse_mass_per_kg: field(|u| 1.0 / u.mass_kg),
            mass_kg: field(|u| u.mass_kg),
            static_state: Vec::new(),
        };
        model.static_state = model.solve_static(units);
        Ok(model)
    }

    /// The static equilibrium: in contact, f_i = k_g y_i = k_e (x − g_i), so x solves the
    /// piecewise-linear Σ k_e max(0, x − g_i) = F_s exactly; then y_i = f_i / k_g.
    fn solve_static(&self, units: &[Unit]) -> Vec<f64> {
        let mut order: Vec<usize> = (0..units.len()).collect();
        order.sort_by(|&a, &b| units[a].gap_m.total_cmp(&units[b].gap_m));
        let (mut slope, mut offset, mut x) = (0.0, 0.0, 0.0);
        for (rank, &i) in order.iter().enumerate() {
            let k_e = units[i].static_stiffness_n_per_m();
            slope += k_e;
            offset += k_e * units[i].gap_m;
            x = (self.static_force_n + offset) / slope;
            let next_gap = order.get(rank + 1).map(|&j| units[j].gap_m);
            if next_gap.is_none_or(|g| x <= g) {
                break;
            }
        }
        let n = units.len();
        let mut state = vec![0.0; 2 * n + 2];
        state[0] = x;
        for (i, u) in units.iter().enumerate() {
            state[2 + i] =
                u.static_stiffness_n_per_m() * (x - u.gap_m).max(0.0) / u.k_ground_n_per_m;
        }
        state
    }

    /// Plate mass M in kg.
    pub fn plate_mass_kg(&self) -> f64 {
        self.plate_mass_kg
    }

    /// Number of units N.
    pub fn unit_count(&self) -> usize {
        self.gap_m.len()
    }

    /// The units, in the order given.
    pub fn units(&self) -> Vec<Unit> {
        (0..self.unit_count())
            .map(|i| Unit {
                gap_m: self.gap_m[i],
                k_contact_n_per_m: self.k_contact_n_per_m[i],
                k_ground_n_per_m: self.k_ground_n_per_m[i],
                c_ground_ns_per_m: self.c_ground_ns_per_m[i],
                mass_kg: self.mass_kg[i],
            })
            .collect()
    }

    /// Static displacement x_s in m.
    pub fn static_displacement_m(&self) -> f64 {
        self.static_state[0]
    }

    /// The same model with c_g = 2 ζ √(k_g m_i) on every unit.
    pub fn with_damping_ratio(&self, ratio: f64) -> Result<Self> {
        require_non_negative("model.ground_damping_ratio", ratio)?;
        let c_ground_ns_per_m = (0..self.unit_count())
            .map(|i| 2.0 * ratio * (self.k_ground_n_per_m[i] * self.mass_kg[i]).sqrt())
            .collect();
        Ok(Winkler {
            c_ground_ns_per_m,
            ..self.clone()
        })
    }

    /// The smallest ground damping ratio for which at least one unit stays in contact throughout
    /// `drive` (the scenario's damping search level, 90 % by default; the paper's rule,
    /// docs/model.md#winkler-multispring), by bisection to 0.5 %.
    pub fn auto_damping_ratio(
        &self,
        drive: &Drive,
        options: &RunOptions,
        monitor: &Monitor,
    ) -> Result<AutoDamping> {
        self.auto_damping_ratio_under(|units| units, drive, options, monitor)
    }

    /// The same search with the units mounted in a larger model by `mount` (the full
    /// vibrator, docs/model.md#the-full-vibrator).
    pub fn auto_damping_ratio_under<M: ContactModel>(
        &self,
        mount: impl Fn(Winkler) -> M,
        drive: &Drive,
        options: &RunOptions,
        monitor: &Monitor,
    ) -> Result<AutoDamping> {
        smallest_keeping_contact(
            AUTO_START_RATIO,
            AUTO_LIMIT_RATIO,
            AUTO_RELATIVE_TOLERANCE,
            |ratio| {
                decouples(
                    &mount(self.with_damping_ratio(ratio)?),
                    drive,
                    options,
                    monitor,
                )
            },
        )
    }

    /// The same model with radiation damping (docs/model.md#winkler-and-radiation): each
    /// unit's ground damper its share C/N of the dashpot, each ground mass its share ΔM/N of
    /// the trapped mass added; the ground springs stay those of the fit.
    pub fn with_radiation(&self, dashpot_ns_per_m: f64, trapped_mass_kg: f64) -> Result<Self> {
        require_non_negative("radiation dashpot (N s/m)", dashpot_ns_per_m)?;
        require_non_negative("trapped mass (kg)", trapped_mass_kg)?;
        let n = self.unit_count() as f64;
        let mass_kg: Vec<f64> = self
            .mass_kg
            .iter()
            .map(|m| m + trapped_mass_kg / n)
            .collect();
        Ok(Winkler {
            c_ground_ns_per_m: vec![dashpot_ns_per_m / n; self.unit_count()],
            inverse_mass_per_kg: mass_kg.iter().map(|m| 1.0 / m).collect(),
            mass_kg,
            ..self.clone()
        })
    }

    /// Total ground dashpot Σ c_g, in N s/m.
    pub fn total_dashpot_ns_per_m(&self) -> f64 {
        self.c_ground_ns_per_m.iter().sum()
    }

    /// Total ground mass Σ m_i, in kg.
    pub fn total_ground_mass_kg(&self) -> f64 {
        self.mass_kg.iter().sum()
    }

    /// Tangent stiffness of the fitted units at the static point, Σ k_e over the units in
    /// contact there, in N/m.
    pub fn static_stiffness_n_per_m(&self) -> f64 {
        let x = self.static_displacement_m();
        (0..self.unit_count())
            .filter(|&i| x > self.gap_m[i])
            .map(|i| {
                let (kc, kg) = (self.k_contact_n_per_m[i], self.k_ground_n_per_m[i]);
                kc * kg / (kc + kg)
            })
            .sum()
    }

    /// The fastest unit rate and the plate's under the units' contact springs plus
    /// `stiffness` and `damping` on a plate of `mass_kg`.
    fn fastest_rate(&self, mass_kg: f64, stiffness: f64, damping: f64) -> f64 {
        let contact: f64 = self.k_contact_n_per_m.iter().sum();
        let plate = damping / mass_kg + ((2.0 * contact + stiffness) / mass_kg).sqrt();
        (0..self.unit_count())
            .map(|i| {
                let m = self.inverse_mass_per_kg[i];
                let stiffness = 2.0 * self.k_contact_n_per_m[i] + self.k_ground_n_per_m[i];
                self.c_ground_ns_per_m[i] * m + (stiffness * m).sqrt()
            })
            .fold(plate, f64::max)
    }
}

impl ContactModel for Winkler {
    fn dimension(&self) -> usize {
        2 * self.unit_count() + 2
    }

    fn static_state(&self) -> Vec<f64> {
        self.static_state.clone()
    }

    fn rate(&self, drive_force_n: f64, state: &[f64], rate: &mut [f64]) {
        let n = self.unit_count();
        let x = state[0];
        let (y, w) = state[2..].split_at(n);
        let (dy, dw) = rate[2..].split_at_mut(n);
        let total = self.unit_forces(x, y, w, dy, dw);
        rate[0] = state[1];
        rate[1] = (self.static_force_n + drive_force_n - total) / self.plate_mass_kg;
    }

    fn contact(&self, state: &[f64]) -> Contact {
        let n = self.unit_count();
        self.contact_at(state[0], &state[2..2 + n])
    }

    fn rate_and_contact(&self, drive_force_n: f64, state: &[f64], rate: &mut [f64]) -> Contact {
        let n = self.unit_count();
        let x = state[0];
        let (y, w) = state[2..].split_at(n);
        let (dy, dw) = rate[2..].split_at_mut(n);
        let contact = self.unit_forces_and_contact(x, y, w, dy, dw);
        rate[0] = state[1];
        rate[1] = (self.static_force_n + drive_force_n - contact.force_n) / self.plate_mass_kg;
        contact
    }

    fn stage_rate(
        &self,
        drive_force_n: f64,
        state: &[f64],
        a: f64,
        k: &[f64],
        _stage: &mut [f64],
        rate: &mut [f64],
    ) {
        self.stage_rates(drive_force_n, state, a, k, rate);
    }

    fn static_force_n(&self) -> f64 {
        self.static_force_n
    }

    fn fastest_rate_per_s(&self) -> f64 {
        self.fastest_rate(self.plate_mass_kg, 0.0, 0.0)
    }

    fn force_sample(&self, _drive_force_n: f64, state: &[f64], rate: &[f64]) -> ForceSample {
        let n = self.unit_count();
        let (y, w) = state[2..].split_at(n);
        ForceSample {
            ground_force_n: self.ground_force(y, w),
            weighted_sum_force_n: -self.plate_mass_kg * rate[1],
            ..ForceSample::default()
        }
    }
}

mod mounted;
#[cfg(test)]
mod tests;
mod unit_loops;
