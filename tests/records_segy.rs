//! SEG-Y field records (docs/field-records.md#seg-y-records): model runs written as SEG-Y by
//! the small writer below and read back give the model's transfer; hand-made files in every
//! sample format and both byte orders decode to their values; damaged files get errors naming
//! the file, the trace and the header field.

mod common;

use std::path::Path;
use std::sync::OnceLock;

use vibrocontact::dynamics::LevelRun;
use vibrocontact::monitor::Monitor;
use vibrocontact::pipeline::{DampingRule, DriveSettings, damp_model, fit_model, run_levels};
use vibrocontact::records::{
    AnalysisOptions, Channel, ChannelMap, Record, SplitBy, SyntheticRecord, SyntheticRecordSpec,
    TraceSelector, analyze_record, parse_segy_record, synthetic_record,
};
use vibrocontact::scenario::Scenario;
use vibrocontact::spectra::{SpectraOptions, transfer};

use common::cli::{fails_with, ok, stderr, stdout};

/// Sample formats the writer writes (their SEG-Y codes).
#[derive(Debug, Clone, Copy, PartialEq)]
enum Format {
    Ibm = 1,
    Int32 = 2,
    Int16 = 3,
    Ieee = 5,
}

/// One trace to write.
struct TraceOut {
    field_record: i32,
    recorder_channel: i32,
    trace_id: i16,
    values: Vec<f64>,
}

/// How to write a file.
#[derive(Debug, Clone, Copy)]
struct Writer {
    format: Format,
    little_endian: bool,
    /// Rev 2 writes the byte-order constant; rev 1 does not (and is big-endian).
    revision: u8,
    interval_us: u16,
}

/// The IBM single-precision float of `value`, its fraction truncated as IBM hardware does.
fn f64_to_ibm(value: f64) -> u32 {
    if value == 0.0 {
        return 0;
    }
    let sign = if value < 0.0 { 1u32 << 31 } else { 0 };
    let (mut magnitude, mut exponent) = (value.abs(), 64u32);
    while magnitude >= 1.0 {
        magnitude /= 16.0;
        exponent += 1;
    }
    while magnitude < 1.0 / 16.0 {
        magnitude *= 16.0;
        exponent -= 1;
    }
    sign | (exponent << 24) | ((magnitude * f64::from(1u32 << 24)) as u32)
}

impl Writer {
    fn put(&self, out: &mut [u8], at: usize, bytes: &[u8]) {
        let mut b = bytes.to_vec();
        if self.little_endian {
            b.reverse();
        }
        out[at..at + b.len()].copy_from_slice(&b);
    }

    /// A SEG-Y file: textual header, binary header, then each trace (header and samples).
    fn write(&self, traces: &[TraceOut]) -> Vec<u8> {
        let samples = traces[0].values.len();
        let mut out = vec![b' '; 3200];
        out[..40].copy_from_slice(b"C 1 vibrocontact test record, SYNTHETIC ");
        out.extend([0u8; 400]);
        let h = 3200;
        self.put(&mut out, h + 16, &self.interval_us.to_be_bytes());
        self.put(&mut out, h + 20, &(samples as u16).to_be_bytes());
        self.put(&mut out, h + 24, &(self.format as u16).to_be_bytes());
        if self.revision >= 2 {
            self.put(&mut out, h + 96, &0x0102_0304u32.to_be_bytes());
        }
        out[h + 300] = self.revision;
        self.put(&mut out, h + 302, &1u16.to_be_bytes());
        for (k, t) in traces.iter().enumerate() {
            let at = out.len();
            out.extend([0u8; 240]);
            self.put(&mut out, at + 4, &(k as i32 + 1).to_be_bytes());
            self.put(&mut out, at + 8, &t.field_record.to_be_bytes());
            self.put(&mut out, at + 12, &t.recorder_channel.to_be_bytes());
            self.put(&mut out, at + 28, &t.trace_id.to_be_bytes());
            self.put(&mut out, at + 114, &(t.values.len() as u16).to_be_bytes());
            self.put(&mut out, at + 116, &self.interval_us.to_be_bytes());
            for v in &t.values {
                let bytes = match self.format {
                    Format::Ibm => f64_to_ibm(*v).to_be_bytes().to_vec(),
                    Format::Int32 => (v.round() as i32).to_be_bytes().to_vec(),
                    Format::Int16 => (v.round() as i16).to_be_bytes().to_vec(),
                    Format::Ieee => (*v as f32).to_be_bytes().to_vec(),
                };
                let mut b = bytes;
                if self.little_endian {
                    b.reverse();
                }
                out.extend(b);
            }
        }
        out
    }
}

const LEVELS_PCT: [f64; 2] = [10.0, 90.0];
const DECIMATION: usize = 4;

/// The paper-reference Winkler runs at 10 and 90 % and their synthetic record, made once.
fn model() -> &'static (Scenario, DriveSettings, Vec<LevelRun>, SyntheticRecord) {
    static MODEL: OnceLock<(Scenario, DriveSettings, Vec<LevelRun>, SyntheticRecord)> =
        OnceLock::new();
    MODEL.get_or_init(|| {
        let scenario = Scenario::paper_reference();
        let settings = DriveSettings::of(&scenario).unwrap();
        let fitted = fit_model(&scenario, common::paper_curve()).unwrap();
        let rule = DampingRule::of(&scenario);
        let damped = damp_model(&fitted, rule, &settings, &Monitor::none()).unwrap();
        let runs = run_levels(&damped.model, &settings, &LEVELS_PCT, &Monitor::none()).unwrap();
        let spec = SyntheticRecordSpec {
            scenario_name: &scenario.name,
            model_name: "winkler",
            origin: "tests/records_segy.rs",
            sweep: &settings.sweep,
            plate_mass_kg: scenario.vibrator.plate_mass_kg,
            reaction_mass_kg: scenario.vibrator.reaction_mass_kg,
            full_vibrator: false,
            decimation: DECIMATION,
        };
        let record = synthetic_record(&runs, &spec).unwrap();
        (scenario, settings, runs, record)
    })
}

/// Trace identification codes of the model record: pilot, reaction mass, base plate.
const IDS: [i16; 3] = [40, 41, 42];

/// The model record as SEG-Y traces: per level (field record 101, 102, ...) the pilot, the
/// reaction mass in m/s² and the base plate in mg (scale 9.81e-3 back to m/s²), in this order
/// for the first field record and reversed for the others, so that only the headers find them.
fn model_traces() -> Vec<TraceOut> {
    let (.., record) = model();
    let mut traces = Vec::new();
    for (k, sweep) in record.sweeps.iter().enumerate() {
        let in_mg: Vec<f64> = sweep
            .base_plate_accel_m_s2
            .iter()
            .map(|a| a / 9.81e-3)
            .collect();
        let mut these = vec![
            (IDS[0], sweep.pilot.clone()),
            (IDS[1], sweep.reaction_mass_accel_m_s2.clone()),
            (IDS[2], in_mg),
        ];
        if k > 0 {
            these.reverse();
        }
        for (n, (id, values)) in these.into_iter().enumerate() {
            traces.push(TraceOut {
                field_record: 101 + k as i32,
                recorder_channel: n as i32 + 1,
                trace_id: id,
                values,
            });
        }
    }
    traces
}

fn model_map() -> ChannelMap {
    let mut map = ChannelMap::default();
    map.set_trace(Channel::Pilot, TraceSelector::TraceId(IDS[0].into()));
    map.set_trace(Channel::ReactionMass, TraceSelector::TraceId(IDS[1].into()));
    map.set_trace(Channel::BasePlate, TraceSelector::TraceId(IDS[2].into()));
    map.set_scale(Channel::BasePlate, 9.81e-3).unwrap();
    map
}

fn model_writer(little_endian: bool) -> Writer {
    let (.., record) = model();
    Writer {
        format: Format::Ieee,
        little_endian,
        revision: 2,
        interval_us: (1e6 / record.sample_rate_hz).round() as u16,
    }
}

#[test]
fn a_segy_record_of_model_runs_gives_the_model_transfer_within_1e_4() {
    let (scenario, settings, runs, _) = model();
    for little_endian in [false, true] {
        let bytes = model_writer(little_endian).write(&model_traces());
        let record = parse_segy_record(&bytes, Path::new("model.sgy"), &model_map()).unwrap();
        assert_eq!(record.split_by, SplitBy::FieldRecord);
        assert_eq!(record.segments.len(), LEVELS_PCT.len());
        let options = AnalysisOptions::new(
            scenario.vibrator.reaction_mass_kg,
            scenario.vibrator.plate_mass_kg,
        );
        let analysis = analyze_record(&record, &options).unwrap();
        for (k, (sweep, run)) in analysis.sweeps.iter().zip(runs).enumerate() {
            assert_eq!(sweep.label, 101.0 + k as f64);
            let model = transfer(run, &settings.sweep, &SpectraOptions::default());
            let got = &sweep.transfer;
            assert_eq!(got.frequency_hz.len(), model.frequency_hz.len());
            let mut worst = (0.0f64, 0.0f64);
            for j in 0..got.frequency_hz.len() {
                let amplitude = (got.amplitude_m_per_n[j] / model.amplitude_m_per_n[j] - 1.0).abs();
                let turns = (got.phase_deg[j] - model.phase_deg[j]) / 360.0;
                let phase_rad = std::f64::consts::TAU * (turns - turns.round()).abs();
                worst = (worst.0.max(amplitude), worst.1.max(phase_rad));
            }
            // Measured, both byte orders: amplitude 2.2e-5 and 2.9e-5, phase 3.7e-5 and 3.1e-5
            // rad at 10 and 90 %: the CSV record's 2.4e-5 (the DC removal); the f32 samples add
            // nothing visible.
            assert!(
                worst.0 < 1e-4 && worst.1 < 1e-4,
                "{} %, little endian {little_endian}: amplitude error {}, phase error {} rad",
                run.level_pct,
                worst.0,
                worst.1
            );
        }
    }
}

/// A hand-made record: two field records of three traces, a ramp of values in each.
fn hand_made(scale: f64) -> (Vec<TraceOut>, Vec<Vec<f64>>) {
    let values: Vec<Vec<f64>> = (0..6)
        .map(|t| {
            (0..50)
                .map(|k| scale * ((k as f64 - 20.0) * (t as f64 + 1.5)).round())
                .collect()
        })
        .collect();
    let traces = values
        .iter()
        .enumerate()
        .map(|(k, v)| TraceOut {
            field_record: 7 + (k / 3) as i32,
            recorder_channel: (k % 3) as i32 + 1,
            trace_id: 11,
            values: v.clone(),
        })
        .collect();
    (traces, values)
}

fn positional_map() -> ChannelMap {
    let mut map = ChannelMap::default();
    map.apply_channel_option("pilot=1").unwrap();
    map.apply_channel_option("reaction-mass=channel:2").unwrap();
    map.apply_channel_option("base-plate=3").unwrap();
    map
}

#[test]
fn every_sample_format_in_both_byte_orders_decodes_to_its_values() {
    for format in [Format::Ibm, Format::Int32, Format::Int16, Format::Ieee] {
        // The IBM and IEEE samples hold fractions; the integers whole numbers.
        let scale = match format {
            Format::Ibm | Format::Ieee => 0.125,
            Format::Int32 | Format::Int16 => 1.0,
        };
        let (traces, values) = hand_made(scale);
        for (little_endian, revision) in [(false, 1), (false, 2), (true, 2)] {
            let writer = Writer {
                format,
                little_endian,
                revision,
                interval_us: 2000,
            };
            let record = parse_segy_record(
                &writer.write(&traces),
                Path::new("h.sgy"),
                &positional_map(),
            )
            .unwrap_or_else(|e| panic!("{format:?} {little_endian}: {e}"));
            let labels: Vec<f64> = record.segments.iter().map(|s| s.label).collect();
            assert_eq!(labels, [7.0, 8.0]);
            for (k, s) in record.segments.iter().enumerate() {
                assert_eq!(s.sample_rate_hz, 500.0);
                assert_eq!((s.first_line, s.last_line), (3 * k + 1, 3 * k + 3));
                assert_eq!(s.pilot.as_deref(), Some(&values[3 * k][..]), "{format:?}");
                assert_eq!(s.reaction_mass_accel_m_s2, values[3 * k + 1], "{format:?}");
                assert_eq!(s.base_plate_accel_m_s2, values[3 * k + 2], "{format:?}");
            }
        }
    }
}

#[test]
fn scales_apply_and_the_channel_is_named_where_it_is_missing() {
    let (traces, values) = hand_made(1.0);
    let writer = Writer {
        format: Format::Int16,
        little_endian: false,
        revision: 1,
        interval_us: 1000,
    };
    let bytes = writer.write(&traces);
    let mut map = positional_map();
    map.apply_scale_option("base-plate=9.81e-3").unwrap();
    let record: Record = parse_segy_record(&bytes, Path::new("s.sgy"), &map).unwrap();
    let scaled: Vec<f64> = values[2].iter().map(|v| v * 9.81e-3).collect();
    assert_eq!(record.segments[0].base_plate_accel_m_s2, scaled);
    map.apply_channel_option("base-plate=id:12").unwrap();
    let e = parse_segy_record(&bytes, Path::new("s.sgy"), &map)
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with(
            "s.sgy: field record 7 (traces 1-3): no trace identification code 12 for \
             the base-plate channel"
        ) && e.contains("bytes 29-30) are 11, 11, 11"),
        "{e}"
    );
    map.apply_channel_option("base-plate=4").unwrap();
    let e = parse_segy_record(&bytes, Path::new("s.sgy"), &map)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("no trace 4 of the sweep") && e.contains("it has 3 trace(s)"),
        "{e}"
    );
}

fn error(bytes: &[u8]) -> String {
    parse_segy_record(bytes, Path::new("bad.sgy"), &positional_map())
        .unwrap_err()
        .to_string()
}

#[test]
fn damaged_segy_files_get_errors_naming_the_trace_and_the_header_field() {
    let (traces, _) = hand_made(1.0);
    let writer = Writer {
        format: Format::Int32,
        little_endian: false,
        revision: 1,
        interval_us: 1000,
    };
    let good = writer.write(&traces);
    // Truncated: the last trace loses 10 samples.
    let e = error(&good[..good.len() - 40]);
    assert!(
        e.starts_with(
            "bad.sgy: trace 6 (field record 8): truncated: the file ends after 40 of \
             its 50 samples"
        ),
        "{e}"
    );
    let e = error(&good[..good.len() - 50 * 4 - 100]);
    assert!(
        e.contains("trace 6: truncated") && e.contains("140 bytes into"),
        "{e}"
    );
    // Wrong sample count: trace 2's header says 49.
    let mut wrong = good.clone();
    let trace_2 = 3600 + 240 + 50 * 4;
    wrong[trace_2 + 114..trace_2 + 116].copy_from_slice(&49u16.to_be_bytes());
    let e = error(&wrong);
    assert!(
        e.contains("trace 2 (field record 7): wrong sample count")
            && e.contains("number of samples in this trace (trace header bytes 115-116) is 49")
            && e.contains("samples per data trace (binary header bytes 3221-3222) is 50"),
        "{e}"
    );
    // Unknown format code 4 (fixed point with gain, withdrawn in rev 2).
    let mut unknown = good.clone();
    unknown[3224..3226].copy_from_slice(&4u16.to_be_bytes());
    let e = error(&unknown);
    assert!(
        e.contains("data sample format code (binary header bytes 3225-3226): 4 is not a format")
            && e.contains("1 (IBM float)"),
        "{e}"
    );
    // The textual header alone.
    let e = error(&good[..3200]);
    assert!(
        e.starts_with(
            "bad.sgy: not a complete SEG-Y file: its 3200 bytes hold at most the \
             3200-byte textual header"
        ),
        "{e}"
    );
    // Headers, no traces.
    let e = error(&good[..3600]);
    assert!(e.contains("no traces"), "{e}");
    // A field record number that comes back.
    let mut again = traces;
    again[5].field_record = 7;
    let e = error(&writer.write(&again));
    assert!(
        e.contains(
            "trace 6: field record number (trace header bytes 9-12) = 7 starts a second \
             sweep; traces 1-3 already had it"
        ),
        "{e}"
    );
}

#[test]
fn analyze_reads_a_segy_record_with_a_channel_map_file_and_options_over_it() {
    let dir = tempfile::tempdir().unwrap();
    let record = dir.path().join("run.sgy");
    std::fs::write(&record, model_writer(false).write(&model_traces())).unwrap();
    // The file maps the base plate to the pilot's trace and a wrong scale; the options fix both.
    let map = dir.path().join("channels.ron");
    std::fs::write(
        &map,
        r#"(
            channels: { "reaction-mass": "id:41", "base-plate": "id:40", "pilot": "id:40" },
            scales: { "base-plate": 1.0 },
        )"#,
    )
    .unwrap();
    let out = dir.path().join("analysis");
    let (scenario, ..) = model();
    let masses = [
        "--reaction-mass-kg".to_string(),
        scenario.vibrator.reaction_mass_kg.to_string(),
        "--plate-mass-kg".to_string(),
        scenario.vibrator.plate_mass_kg.to_string(),
    ];
    let mut args: Vec<&str> = vec!["analyze", record.to_str().unwrap()];
    args.extend(masses.iter().map(String::as_str));
    args.extend([
        "--channel-map",
        map.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    // As the file says, the base plate and the pilot share a trace.
    fails_with(
        &args,
        &["base-plate and pilot both on trace identification code 40"],
    );
    args.extend([
        "--channel",
        "base-plate=id:42",
        "--scale",
        "base-plate=9.81e-3",
    ]);
    let run = ok(&args);
    let table = stdout(&run);
    assert!(
        table.contains("2 sweep(s), split by field_record"),
        "{table}"
    );
    assert!(
        table.contains("pilot column 'pilot (trace identification code 40)'"),
        "{table}"
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let sweeps = summary["sweeps"].as_array().unwrap();
    assert_eq!(sweeps[1]["sweep"], 102.0);
    assert_eq!(sweeps[1]["first_line"], 4);
    assert!(stderr(&run).contains("wrote"));
    // SEG-Y options on a CSV record are refused.
    fails_with(
        &[
            "analyze",
            "r.csv",
            "--reaction-mass-kg",
            "4000",
            "--plate-mass-kg",
            "2200",
            "--out",
            "x",
            "--channel",
            "pilot=1",
        ],
        &["apply to SEG-Y records"],
    );
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(200))]

    /// Any damage to a record (bytes overwritten, the file cut anywhere) gives a record of
    /// finite samples at a positive rate, or an error naming the file: never a panic.
    #[test]
    fn a_damaged_record_is_read_or_refused_by_name(
        cut in 0usize..5000,
        hits in proptest::collection::vec((0usize..5000, proptest::prelude::any::<u8>()), 0..8),
    ) {
        let (traces, _) = hand_made(1.0);
        let writer = Writer { format: Format::Ibm, little_endian: false, revision: 2, interval_us: 500 };
        let mut bytes = writer.write(&traces);
        for (at, value) in hits {
            let n = bytes.len();
            bytes[at % n] = value;
        }
        bytes.truncate(bytes.len() - cut.min(bytes.len()));
        match parse_segy_record(&bytes, Path::new("bad.sgy"), &positional_map()) {
            Ok(record) => {
                for s in &record.segments {
                    proptest::prop_assert!(s.sample_rate_hz.is_finite() && s.sample_rate_hz > 0.0);
                    proptest::prop_assert!(s.base_plate_accel_m_s2.iter().all(|v| v.is_finite()));
                }
            }
            Err(e) => proptest::prop_assert!(e.to_string().starts_with("bad.sgy"), "{}", e),
        }
    }
}

/// A `geophone` trace is read with its scale into each sweep (m/s), like a CSV record's
/// `geophone_m_per_s` column, and is no longer listed as unread.
#[test]
fn a_geophone_trace_is_read_with_its_scale() {
    let (traces, values) = hand_made(1.0);
    let writer = Writer {
        format: Format::Int16,
        little_endian: false,
        revision: 1,
        interval_us: 1000,
    };
    let mut map = ChannelMap::default();
    map.apply_channel_option("reaction-mass=2").unwrap();
    map.apply_channel_option("base-plate=3").unwrap();
    map.apply_channel_option("geophone=1").unwrap();
    map.apply_scale_option("geophone=1e-6").unwrap();
    let record = parse_segy_record(&writer.write(&traces), Path::new("g.sgy"), &map).unwrap();
    assert!(
        record.ignored_columns.is_empty(),
        "{:?}",
        record.ignored_columns
    );
    for (k, s) in record.segments.iter().enumerate() {
        let expected: Vec<f64> = values[3 * k].iter().map(|v| v * 1e-6).collect();
        assert_eq!(s.geophone_m_per_s.as_deref(), Some(&expected[..]));
        assert_eq!(s.pilot, None);
    }
}
