//! The signature at depth of `sweep` (docs/model.md#the-signature-at-depth, Fig. 11): the
//! receiver's options, the `--signature` CSV, the per-level table on standard error and the
//! summary's `signature` section; and the geophone column of the records of `sweep
//! --record-out` and `experiment` (`--record-geophone`).

use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use anyhow::Result;
use clap::{ArgGroup, Args};
use serde::Serialize;
use vibrocontact::dynamics::{LevelRun, Sweep};
use vibrocontact::scenario::Scenario;
use vibrocontact::signature::{
    FarField, LevelSignature, QUALITY_FACTOR_RANGE, RECEIVER_DEPTH_RANGE_M, Receiver, far_field_of,
    level_signature, signature_shifts, write_signature_csv,
};

use vibrocontact::atomic_file::Overwrite;
use vibrocontact::figures::signature::{SignatureTrace, signature_chart};

use crate::cli::common::{number_in, refuse_existing, timing_line, write_output};

/// The signature's options.
#[derive(Debug, Clone, Args)]
#[command(group(ArgGroup::new("receiver_use").args(["signature", "record_geophone"]).multiple(true)))]
pub struct SignatureArgs {
    /// Write the signature at depth here (CSV, Fig. 11): per level the weighted sum and a
    /// vertical geophone below the plate, each correlated with the normed pilot, lags in ms
    #[arg(long, value_name = "FILE.csv")]
    pub signature: Option<PathBuf>,
    /// --record-out: add a column geophone_m_per_s, the vertical geophone at the receiver
    /// (the signature's; --receiver-depth-m, --quality-factor)
    #[arg(long, requires = "record_out")]
    pub record_geophone: bool,
    /// --signature, --record-geophone: the geophone's depth below the plate, in m (10 to
    /// 10000) [default: the scenario's receiver.depth_m, 850 m unless the preset says otherwise]
    #[arg(long, allow_hyphen_values = true, value_name = "Z", requires = "receiver_use",
          value_parser = number_in(RECEIVER_DEPTH_RANGE_M[0], RECEIVER_DEPTH_RANGE_M[1], "m"))]
    pub receiver_depth_m: Option<f64>,
    /// --signature, --record-geophone: a constant quality factor Q of the P wave (5 to 1000)
    /// [default: the scenario's receiver.quality_factor, elastic unless the preset gives one]
    #[arg(long, allow_hyphen_values = true, value_name = "Q", requires = "receiver_use",
          value_parser = number_in(QUALITY_FACTOR_RANGE[0], QUALITY_FACTOR_RANGE[1], ""))]
    pub quality_factor: Option<f64>,
    /// --signature: also draw Fig. 11a and 11b into this folder (signature-weighted-sum and
    /// signature-geophone, each as PNG, SVG and CSV)
    #[arg(long, value_name = "DIR", requires = "signature")]
    pub signature_figures: Option<PathBuf>,
}

/// The file stems of `--signature-figures` and of `analyze`'s signature, with the trace each
/// draws.
pub const FIGURES: [(&str, SignatureTrace); 2] = [
    ("signature-weighted-sum", SignatureTrace::WeightedSum),
    ("signature-geophone", SignatureTrace::Geophone),
];

impl SignatureArgs {
    /// Every file the options would write.
    fn outputs(&self) -> Vec<PathBuf> {
        let figures = self.signature_figures.iter().flat_map(|dir| {
            FIGURES.iter().flat_map(move |(stem, _)| {
                ["png", "svg", "csv"].map(|ext| dir.join(format!("{stem}.{ext}")))
            })
        });
        self.signature.iter().cloned().chain(figures).collect()
    }

    /// Refuse, before any work, outputs that exist when `--force` was not given.
    pub fn refuse_existing(&self, force: bool) -> Result<()> {
        let outputs = self.outputs();
        let paths: Vec<Option<&Path>> = outputs.iter().map(|p| Some(p.as_path())).collect();
        refuse_existing(&paths, force)
    }

    /// The receiver's far-field response on the scenario's soil, when a signature or a
    /// geophone column is asked for (checked before anything runs).
    pub fn far_field(&self, scenario: &Scenario) -> Result<Option<FarField>> {
        if self.signature.is_none() && !self.record_geophone {
            return Ok(None);
        }
        receiver_far_field(scenario, self.receiver_depth_m, self.quality_factor).map(Some)
    }

    /// `far`, if `--signature` asks for the signature.
    pub fn for_signature<'a>(&self, far: &'a Option<FarField>) -> Option<&'a FarField> {
        far.as_ref().filter(|_| self.signature.is_some())
    }

    /// `far`, if `--record-geophone` asks for the geophone column.
    pub fn for_record<'a>(&self, far: &'a Option<FarField>) -> Option<&'a FarField> {
        far.as_ref().filter(|_| self.record_geophone)
    }
}

/// The scenario's receiver with the options' depth and Q over it, and its far-field response
/// on the scenario's soil.
fn receiver_far_field(
    scenario: &Scenario,
    depth_m: Option<f64>,
    quality_factor: Option<f64>,
) -> Result<FarField> {
    let receiver = Receiver {
        depth_m: depth_m.unwrap_or(scenario.receiver.depth_m),
        quality_factor: quality_factor.or(scenario.receiver.quality_factor),
    };
    Ok(far_field_of(scenario, &receiver)?)
}

/// The geophone options of `experiment`.
#[derive(Debug, Clone, Args)]
pub struct GeophoneArgs {
    /// Add a column geophone_m_per_s to every record: a vertical geophone at the receiver,
    /// the far-field P wave of the force into the deeper ground
    /// (docs/model.md#the-signature-at-depth), without noise
    #[arg(long)]
    pub record_geophone: bool,
    /// --record-geophone: the geophone's depth below the plate, in m (10 to 10000) [default:
    /// the scenario's receiver.depth_m, 850 m unless the preset says otherwise]
    #[arg(long, allow_hyphen_values = true, value_name = "Z", requires = "record_geophone",
          value_parser = number_in(RECEIVER_DEPTH_RANGE_M[0], RECEIVER_DEPTH_RANGE_M[1], "m"))]
    pub receiver_depth_m: Option<f64>,
    /// --record-geophone: a constant quality factor Q of the P wave (5 to 1000) [default: the
    /// scenario's receiver.quality_factor, elastic unless the preset gives one]
    #[arg(long, allow_hyphen_values = true, value_name = "Q", requires = "record_geophone",
          value_parser = number_in(QUALITY_FACTOR_RANGE[0], QUALITY_FACTOR_RANGE[1], ""))]
    pub quality_factor: Option<f64>,
}

impl GeophoneArgs {
    /// The receiver's far-field response, when the records get a geophone column.
    pub fn far_field(&self, scenario: &Scenario) -> Result<Option<FarField>> {
        if !self.record_geophone {
            return Ok(None);
        }
        receiver_far_field(scenario, self.receiver_depth_m, self.quality_factor).map(Some)
    }
}

/// The `signature` section of `sweep --summary`: the receiver and, per level, the two
/// wavelets' peak times, shifts from the lowest level and widths.
#[derive(Debug, Serialize)]
pub struct SignatureSummary {
    receiver_depth_m: f64,
    quality_factor: Option<f64>,
    p_wave_speed_m_per_s: f64,
    travel_time_ms: f64,
    attenuation_time_ms: f64,
    levels: Vec<LevelSignatureSummary>,
}

/// One level of [`SignatureSummary`], times in ms.
#[derive(Debug, Serialize)]
struct LevelSignatureSummary {
    level_pct: f64,
    weighted_sum_peak_ms: f64,
    weighted_sum_shift_ms: f64,
    weighted_sum_width_ms: f64,
    weighted_sum_peak_n: f64,
    geophone_peak_ms: f64,
    geophone_shift_ms: f64,
    geophone_width_ms: f64,
    geophone_peak_m_per_s: f64,
    geophone_after_weighted_sum_ms: f64,
}

impl SignatureSummary {
    /// The summary of `levels` at `far`'s receiver.
    pub fn of(levels: &[LevelSignature], far: &FarField) -> Self {
        let levels = signature_shifts(levels)
            .iter()
            .map(|s| LevelSignatureSummary {
                level_pct: s.level_pct,
                weighted_sum_peak_ms: 1e3 * s.weighted_sum.time_s,
                weighted_sum_shift_ms: s.weighted_sum_shift_ms,
                weighted_sum_width_ms: 1e3 * s.weighted_sum.half_maximum_width_s,
                weighted_sum_peak_n: s.weighted_sum.envelope,
                geophone_peak_ms: 1e3 * s.geophone.time_s,
                geophone_shift_ms: s.geophone_shift_ms,
                geophone_width_ms: 1e3 * s.geophone.half_maximum_width_s,
                geophone_peak_m_per_s: s.geophone.envelope,
                geophone_after_weighted_sum_ms: s.geophone_after_weighted_sum_ms,
            })
            .collect();
        SignatureSummary {
            receiver_depth_m: far.receiver.depth_m,
            quality_factor: far.receiver.quality_factor,
            p_wave_speed_m_per_s: far.p_wave_speed_m_per_s,
            travel_time_ms: 1e3 * far.travel_time_s,
            attenuation_time_ms: 1e3 * far.attenuation_time_s,
            levels,
        }
    }
}

/// Every level's signature and the time it took.
pub fn signatures(
    runs: &[LevelRun],
    sweep: &Sweep,
    far: &FarField,
) -> Result<(Vec<LevelSignature>, Duration)> {
    let start = Instant::now();
    let levels = runs
        .iter()
        .map(|run| level_signature(run, sweep, far))
        .collect::<vibrocontact::Result<Vec<_>>>()?;
    Ok((levels, start.elapsed()))
}

/// Write `--signature`: per level, the weighted-sum wavelet around lag 0 and the geophone's
/// around the travel time, sample by sample, with their envelopes.
pub fn write_signature(path: &Path, force: bool, levels: &[LevelSignature]) -> Result<()> {
    write_output(Some(path), force, |w: &mut dyn Write| {
        write_signature_csv(levels, w)
    })
}

/// Draw Fig. 11a and 11b of `levels` into `dir` (created if missing), titled with `name`.
pub fn write_figures(dir: &Path, force: bool, name: &str, levels: &[LevelSignature]) -> Result<()> {
    std::fs::create_dir_all(dir)
        .map_err(|e| anyhow::anyhow!("{}: cannot create the folder: {e}", dir.display()))?;
    let overwrite = if force {
        Overwrite::Allow
    } else {
        Overwrite::Refuse
    };
    for (stem, trace) in FIGURES {
        signature_chart(name, levels, trace)
            .to_figure()
            .write_all(dir, stem, overwrite)?;
    }
    Ok(())
}

/// One line per level on standard error: the two wavelets' peak times, their shifts from the
/// lowest level and their widths.
pub fn report_signature(levels: &[LevelSignature], far: &FarField) {
    eprintln!(
        "signature at depth: V_p {:.1} m/s, travel time {:.2} ms, t* {:.2} ms; peak = envelope maximum, width = its full width at half maximum",
        far.p_wave_speed_m_per_s,
        far.travel_time_s * 1e3,
        far.attenuation_time_s * 1e3
    );
    for s in signature_shifts(levels) {
        eprintln!(
            "  {:>5.1} %  weighted sum: peak {:+7.3} ms (shift {:+6.3} ms) width {:5.2} ms  geophone: peak {:8.3} ms (shift {:+6.3} ms) width {:5.2} ms, {:+.3e} m/s; geophone - weighted sum {:.3} ms",
            s.level_pct,
            s.weighted_sum.time_s * 1e3,
            s.weighted_sum_shift_ms,
            s.weighted_sum.half_maximum_width_s * 1e3,
            s.geophone.time_s * 1e3,
            s.geophone_shift_ms,
            s.geophone.half_maximum_width_s * 1e3,
            s.geophone.extremum,
            s.geophone_after_weighted_sum_ms
        );
    }
}

/// The `--timing` line of the signatures.
pub fn timing_signature(elapsed: Duration, levels: usize) {
    timing_line(
        "signature",
        &format!(
            "{levels} level(s), {:.1} ms per level",
            elapsed.as_secs_f64() * 1e3 / levels.max(1) as f64
        ),
        elapsed,
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args(depth_m: Option<f64>, quality_factor: Option<f64>) -> SignatureArgs {
        SignatureArgs {
            signature: Some(PathBuf::from("sig.csv")),
            record_geophone: false,
            receiver_depth_m: depth_m,
            quality_factor,
            signature_figures: None,
        }
    }

    #[test]
    fn the_receiver_comes_from_the_scenario_unless_an_option_overrides_it() {
        let mut scenario = Scenario::paper_reference();
        scenario.receiver = Receiver {
            depth_m: 425.0,
            quality_factor: Some(40.0),
        };
        let from_scenario = args(None, None).far_field(&scenario).unwrap().unwrap();
        let v_p = from_scenario.p_wave_speed_m_per_s;
        assert!((from_scenario.travel_time_s - 425.0 / v_p).abs() < 1e-12);
        assert!((from_scenario.attenuation_time_s - 425.0 / (v_p * 40.0)).abs() < 1e-12);
        let overridden = args(Some(850.0), Some(80.0))
            .far_field(&scenario)
            .unwrap()
            .unwrap();
        assert!((overridden.travel_time_s - 850.0 / v_p).abs() < 1e-12);
        assert!((overridden.attenuation_time_s - 850.0 / (v_p * 80.0)).abs() < 1e-12);
    }
}
