//! SEG-Y field records (docs/field-records.md#seg-y-records): a vibrator's QC and auxiliary
//! traces (reaction-mass and base-plate accelerometers, pilot, a geophone) as a [`Record`] that the
//! analysis treats like a CSV one. The sample interval and the trace lengths come from the
//! headers, the traces of each channel from a [`ChannelMap`], one sweep per field record
//! number (trace header bytes 9-12).
//!
//! Written here rather than with a SEG-Y crate: `giga-segy-in` 0.5 (the maintained rev 2
//! reader) was evaluated and reads rev 2's byte-order constant the wrong way round (a
//! big-endian file carrying it is read as little-endian), decodes IBM floats in big-endian
//! order only, silently drops a truncated last trace and returns samples as f32 only; its
//! writer cannot write IBM floats. A SEG-Y trace sequence is simple enough to read directly,
//! with errors that name the trace and the header field.

mod layout;

use std::io::Read;
use std::path::Path;

use layout::{
    ADDITIONAL_TRACE_HEADERS, BINARY_HEADER_BYTES, CHANNEL, EXTENDED_HEADERS, FIELD_RECORD,
    FIXED_LENGTH, FORMAT_CODE, Field, KNOWN_FORMATS, SAMPLE_INTERVAL, SAMPLES_PER_TRACE,
    TEXT_HEADER_BYTES, TRACE_HEADER_BYTES, TRACE_ID, TRACE_INTERVAL, TRACE_SAMPLES,
};
pub use layout::{ByteOrder, SampleFormat, ibm_to_f64};

use super::channel_map::{Channel, ChannelMap, TraceSelector};
use super::format::{MAX_CHANNEL_MAGNITUDE, Record, Segment, SplitBy};
use super::read::MEMORY_PER_ROW_BYTES;
use crate::error::{Error, Result};
use crate::resources::ensure_fits;

/// What the binary file header says about the traces.
#[derive(Debug, Clone, Copy)]
struct FileLayout {
    order: ByteOrder,
    format: SampleFormat,
    samples_per_trace: usize,
    interval_us: u32,
    /// Every trace has `samples_per_trace` samples (rev 0, or the rev 1 fixed-length flag).
    fixed_length: bool,
    first_trace_byte: usize,
}

/// One trace: its place in the file, the header fields used and its samples as recorded.
#[derive(Debug, Clone)]
struct Trace {
    /// 1-based position in the file.
    number: usize,
    field_record: i32,
    recorder_channel: i32,
    trace_id: i32,
    interval_us: u32,
    samples: Vec<f64>,
}

/// Read a SEG-Y record from `path` with the channels of `map`. A file that would not fit in
/// memory is refused before it is read: the file, its samples decoded to f64, and the analysis
/// of its sweeps (as many rows as the file has samples of one trace per sweep at most).
pub fn read_segy_record(path: &Path, map: &ChannelMap) -> Result<Record> {
    map.check()?;
    let file_bytes = std::fs::metadata(path)
        .map_err(|e| Error::io(path, e))?
        .len();
    let mut headers = Vec::new();
    std::fs::File::open(path)
        .and_then(|f| {
            f.take((TEXT_HEADER_BYTES + BINARY_HEADER_BYTES) as u64)
                .read_to_end(&mut headers)
        })
        .map_err(|e| Error::io(path, e))?;
    // A damaged header is reported when the whole file is parsed.
    let sample_bytes = file_layout(&headers, path).map_or(1, |l| l.format.bytes()) as u64;
    let samples = file_bytes / sample_bytes;
    ensure_fits(
        || {
            format!(
                "the SEG-Y record {} ({} MiB)",
                path.display(),
                file_bytes >> 20
            )
        },
        file_bytes
            .saturating_add(samples.saturating_mul(8))
            .saturating_add((samples / 2).saturating_mul(MEMORY_PER_ROW_BYTES)),
    )?;
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    parse_segy_record(&bytes, path, map)
}

/// Parse a SEG-Y record held in memory; `origin` names it in errors and in the record.
pub fn parse_segy_record(bytes: &[u8], origin: &Path, map: &ChannelMap) -> Result<Record> {
    map.check()?;
    let layout = file_layout(bytes, origin)?;
    let traces = traces(bytes, origin, &layout)?;
    let mut segments = Vec::new();
    let mut ignored = Vec::new();
    for sweep in field_records(&traces, origin)? {
        let (segment, unused) = segment_of(sweep, origin, map, &layout)?;
        segments.push(segment);
        ignored.extend(unused);
    }
    let pilot_column = map
        .traces
        .get(&Channel::Pilot)
        .map(|s| format!("pilot ({s})"));
    Ok(Record {
        path: origin.to_path_buf(),
        split_by: SplitBy::FieldRecord,
        pilot_column,
        ignored_columns: ignored,
        segments,
    })
}

/// An error about `field` of the binary header.
fn binary_error(origin: &Path, field: Field, message: String) -> Error {
    Error::file(origin, format!("{}: {message}", field.name))
}

fn file_layout(bytes: &[u8], origin: &Path) -> Result<FileLayout> {
    let headers = TEXT_HEADER_BYTES + BINARY_HEADER_BYTES;
    if bytes.len() < headers {
        let what = if bytes.len() <= TEXT_HEADER_BYTES {
            "at most the 3200-byte textual header"
        } else {
            "the textual header and part of the binary header"
        };
        return Err(Error::file(
            origin,
            format!(
                "not a complete SEG-Y file: its {} bytes hold {what}; a record needs the \
                 3200-byte textual header, the 400-byte binary header and its traces",
                bytes.len()
            ),
        ));
    }
    let binary = &bytes[TEXT_HEADER_BYTES..headers];
    let order = ByteOrder::of_binary_header(binary);
    let code = order.unsigned(binary, FORMAT_CODE);
    let format = SampleFormat::of_code(code).ok_or_else(|| {
        binary_error(
            origin,
            FORMAT_CODE,
            format!("{code} is not a format this reader decodes: expected {KNOWN_FORMATS}"),
        )
    })?;
    let extended = order.signed(binary, EXTENDED_HEADERS);
    if extended < 0 {
        return Err(binary_error(
            origin,
            EXTENDED_HEADERS,
            format!("{extended} (a variable number) is not supported: give the count"),
        ));
    }
    let additional = order.unsigned(binary, ADDITIONAL_TRACE_HEADERS);
    // Rev 2 only: the field is unassigned (and may hold anything) in earlier revisions.
    if binary[300] >= 2 && additional != 0 {
        return Err(binary_error(
            origin,
            ADDITIONAL_TRACE_HEADERS,
            format!("{additional} additional trace headers per trace are not supported"),
        ));
    }
    let revision_major = binary[300];
    Ok(FileLayout {
        order,
        format,
        samples_per_trace: order.unsigned(binary, SAMPLES_PER_TRACE) as usize,
        interval_us: order.unsigned(binary, SAMPLE_INTERVAL),
        fixed_length: revision_major == 0 || order.unsigned(binary, FIXED_LENGTH) == 1,
        first_trace_byte: headers + extended as usize * TEXT_HEADER_BYTES,
    })
}

/// "trace 5 (field record 2)".
fn trace_name(number: usize, field_record: Option<i32>) -> String {
    match field_record {
        Some(f) => format!("trace {number} (field record {f})"),
        None => format!("trace {number}"),
    }
}

/// Every trace of the file, checked: complete, with the header's sample count.
fn traces(bytes: &[u8], origin: &Path, layout: &FileLayout) -> Result<Vec<Trace>> {
    if bytes.len() < layout.first_trace_byte {
        return Err(binary_error(
            origin,
            EXTENDED_HEADERS,
            format!(
                "the file ends inside the extended textual headers ({} bytes, {} expected)",
                bytes.len(),
                layout.first_trace_byte
            ),
        ));
    }
    let mut traces = Vec::new();
    let mut at = layout.first_trace_byte;
    while at < bytes.len() {
        let number = traces.len() + 1;
        let trace = read_trace(bytes, at, number, origin, layout)?;
        at += TRACE_HEADER_BYTES + trace.samples.len() * layout.format.bytes();
        traces.push(trace);
    }
    if traces.is_empty() {
        return Err(Error::file(
            origin,
            "the file holds its headers but no traces",
        ));
    }
    Ok(traces)
}

fn read_trace(
    bytes: &[u8],
    at: usize,
    number: usize,
    origin: &Path,
    layout: &FileLayout,
) -> Result<Trace> {
    let order = layout.order;
    let rest = &bytes[at..];
    if rest.len() < TRACE_HEADER_BYTES {
        return Err(Error::file(
            origin,
            format!(
                "{}: truncated: the file ends {} bytes into its 240-byte trace header",
                trace_name(number, None),
                rest.len()
            ),
        ));
    }
    let header = &rest[..TRACE_HEADER_BYTES];
    let field_record = order.signed(header, FIELD_RECORD);
    let name = trace_name(number, Some(field_record));
    let in_header = order.unsigned(header, TRACE_SAMPLES) as usize;
    let samples = trace_samples(in_header, layout)
        .map_err(|m| Error::file(origin, format!("{name}: {m}")))?;
    let data = &rest[TRACE_HEADER_BYTES..];
    let needed = samples * layout.format.bytes();
    if data.len() < needed {
        return Err(Error::file(
            origin,
            format!(
                "{name}: truncated: the file ends after {} of its {samples} samples ({} of {needed} \
                 data bytes; {} from the file headers)",
                data.len() / layout.format.bytes(),
                data.len(),
                if layout.fixed_length {
                    SAMPLES_PER_TRACE.name
                } else {
                    TRACE_SAMPLES.name
                }
            ),
        ));
    }
    let interval_us = match order.unsigned(header, TRACE_INTERVAL) {
        0 => layout.interval_us,
        us => us,
    };
    let width = layout.format.bytes();
    let values = data[..needed]
        .chunks_exact(width)
        .map(|sample| layout.format.decode(sample, order))
        .collect();
    Ok(Trace {
        number,
        field_record,
        recorder_channel: order.signed(header, CHANNEL),
        trace_id: order.signed(header, TRACE_ID),
        interval_us,
        samples: values,
    })
}

/// The number of samples of a trace whose header says `in_header`.
fn trace_samples(in_header: usize, layout: &FileLayout) -> std::result::Result<usize, String> {
    let binary = layout.samples_per_trace;
    let samples = match (layout.fixed_length, in_header, binary) {
        (_, 0, 0) => {
            return Err(format!(
                "no sample count: both the {} and the {} are 0",
                TRACE_SAMPLES.name, SAMPLES_PER_TRACE.name
            ));
        }
        (true, n, b) if n != 0 && b != 0 && n != b => {
            return Err(format!(
                "wrong sample count: the {} is {n}, the {} is {b}, and the file's traces all \
                 have the binary header's length ({})",
                TRACE_SAMPLES.name, SAMPLES_PER_TRACE.name, FIXED_LENGTH.name
            ));
        }
        (true, _, b) if b != 0 => b,
        (_, 0, b) => b,
        (_, n, _) => n,
    };
    Ok(samples)
}

/// Consecutive traces with one field record number: the sweeps. A number may start only one.
fn field_records<'a>(traces: &'a [Trace], origin: &Path) -> Result<Vec<&'a [Trace]>> {
    let mut sweeps: Vec<&[Trace]> = Vec::new();
    let mut start = 0;
    for k in 1..=traces.len() {
        if k < traces.len() && traces[k].field_record == traces[start].field_record {
            continue;
        }
        let sweep = &traces[start..k];
        if let Some(earlier) = sweeps
            .iter()
            .find(|s| s[0].field_record == sweep[0].field_record)
        {
            return Err(Error::file(
                origin,
                format!(
                    "{}: {} = {} starts a second sweep; traces {}-{} already had it",
                    trace_name(sweep[0].number, None),
                    FIELD_RECORD.name,
                    sweep[0].field_record,
                    earlier[0].number,
                    earlier[earlier.len() - 1].number
                ),
            ));
        }
        sweeps.push(sweep);
        start = k;
    }
    Ok(sweeps)
}

/// The trace of `selector` in a sweep.
fn find(sweep: &[Trace], selector: TraceSelector) -> Option<&Trace> {
    match selector {
        TraceSelector::Position(n) => sweep.get(n.checked_sub(1)? as usize),
        TraceSelector::TraceId(code) => sweep.iter().find(|t| t.trace_id == code),
        TraceSelector::RecorderChannel(c) => sweep.iter().find(|t| t.recorder_channel == c),
    }
}

/// What a sweep holds, for an error naming a trace it does not have.
fn sweep_contents(sweep: &[Trace], selector: TraceSelector) -> String {
    let values = |f: fn(&Trace) -> i32| {
        let v: Vec<String> = sweep.iter().map(|t| f(t).to_string()).collect();
        v.join(", ")
    };
    match selector {
        TraceSelector::Position(_) => format!("it has {} trace(s)", sweep.len()),
        TraceSelector::TraceId(_) => format!(
            "its traces' {} are {}",
            TRACE_ID.name,
            values(|t| t.trace_id)
        ),
        TraceSelector::RecorderChannel(_) => format!(
            "its traces' {} are {}",
            CHANNEL.name,
            values(|t| t.recorder_channel)
        ),
    }
}

/// The segment of one field record, and the traces it leaves unread.
fn segment_of(
    sweep: &[Trace],
    origin: &Path,
    map: &ChannelMap,
    layout: &FileLayout,
) -> Result<(Segment, Vec<String>)> {
    let field_record = sweep[0].field_record;
    let where_ = format!(
        "field record {field_record} (traces {}-{})",
        sweep[0].number,
        sweep[sweep.len() - 1].number
    );
    let mut picked: Vec<(Channel, &Trace)> = Vec::new();
    for (&channel, &selector) in &map.traces {
        let trace = find(sweep, selector).ok_or_else(|| {
            Error::file(
                origin,
                format!(
                    "{where_}: no {selector} for the {} channel; {}",
                    channel.name(),
                    sweep_contents(sweep, selector)
                ),
            )
        })?;
        picked.push((channel, trace));
    }
    let first = picked[0].1;
    for (channel, trace) in &picked {
        check_like(origin, channel.name(), trace, first, layout)?;
    }
    let samples = |channel: Channel| -> Result<Option<Vec<f64>>> {
        let Some((_, trace)) = picked.iter().find(|(c, _)| *c == channel) else {
            return Ok(None);
        };
        scaled(origin, trace, channel, map.scale(channel)).map(Some)
    };
    let required = |channel: Channel| {
        samples(channel)?.ok_or_else(|| {
            Error::invalid(
                "channel map",
                format!("no {} trace", channel.name()),
                "a mapped trace",
            )
        })
    };
    if first.interval_us == 0 {
        return Err(Error::file(
            origin,
            format!(
                "{}: no sample interval: the {} and the {} are 0",
                trace_name(first.number, Some(field_record)),
                TRACE_INTERVAL.name,
                SAMPLE_INTERVAL.name
            ),
        ));
    }
    let segment = Segment {
        label: f64::from(field_record),
        first_line: sweep[0].number,
        last_line: sweep[sweep.len() - 1].number,
        start_time_s: 0.0,
        sample_rate_hz: 1e6 / f64::from(first.interval_us),
        reaction_mass_accel_m_s2: required(Channel::ReactionMass)?,
        base_plate_accel_m_s2: required(Channel::BasePlate)?,
        pilot: samples(Channel::Pilot)?,
        geophone_m_per_s: samples(Channel::Geophone)?,
    };
    let unused = sweep
        .iter()
        .filter(|t| !picked.iter().any(|(_, p)| p.number == t.number))
        .map(|t| trace_name(t.number, Some(field_record)))
        .collect();
    Ok((segment, unused))
}

/// The channels of a sweep must share their sample count and interval.
fn check_like(
    origin: &Path,
    channel: &str,
    trace: &Trace,
    first: &Trace,
    layout: &FileLayout,
) -> Result<()> {
    let name = trace_name(trace.number, Some(trace.field_record));
    let first_name = trace_name(first.number, None);
    if trace.samples.len() != first.samples.len() {
        return Err(Error::file(
            origin,
            format!(
                "{name} ({channel}): wrong sample count: {} samples ({}), {first_name} has {}",
                trace.samples.len(),
                if layout.fixed_length {
                    SAMPLES_PER_TRACE.name
                } else {
                    TRACE_SAMPLES.name
                },
                first.samples.len()
            ),
        ));
    }
    if trace.interval_us != first.interval_us {
        return Err(Error::file(
            origin,
            format!(
                "{name} ({channel}): {} = {} µs, {first_name} has {} µs",
                TRACE_INTERVAL.name, trace.interval_us, first.interval_us
            ),
        ));
    }
    Ok(())
}

/// The samples of `trace` times `scale`, each finite and within [`MAX_CHANNEL_MAGNITUDE`].
fn scaled(origin: &Path, trace: &Trace, channel: Channel, scale: f64) -> Result<Vec<f64>> {
    let values: Vec<f64> = trace.samples.iter().map(|v| v * scale).collect();
    if let Some(k) = values
        .iter()
        .position(|v| !(v.is_finite() && v.abs() <= MAX_CHANNEL_MAGNITUDE))
    {
        return Err(Error::file(
            origin,
            format!(
                "{} ({}): sample {} = {} (scaled by {scale}) is not a finite number of magnitude \
                 at most {MAX_CHANNEL_MAGNITUDE:e}",
                trace_name(trace.number, Some(trace.field_record)),
                channel.name(),
                k + 1,
                trace.samples[k]
            ),
        ));
    }
    Ok(values)
}
