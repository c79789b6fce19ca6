//! The SEG-Y side of `vibrocontact analyze`: which traces hold which channel, from a channel
//! map file and the `--channel` / `--scale` options (docs/field-records.md#seg-y-records).

use std::path::{Path, PathBuf};

use anyhow::{Result, bail};
use clap::Args;
use vibrocontact::records::{ChannelMap, DEFAULT_PILOT_COLUMN, PilotColumn, Record};
use vibrocontact::records::{read_record, read_segy_record};

/// The options that read a SEG-Y record.
#[derive(Debug, Args)]
pub struct SegyArgs {
    /// SEG-Y: the trace of a channel in each sweep, NAME=TRACE with NAME reaction-mass,
    /// base-plate, pilot or geophone and TRACE a number (the n-th trace of the sweep),
    /// id:N (trace identification code) or channel:N (trace number within the field record)
    #[arg(long = "channel", value_name = "NAME=TRACE")]
    channels: Vec<String>,
    /// SEG-Y: multiplier from a channel's recorded unit to SI (m/s² for the accelerometers),
    /// NAME=FACTOR, e.g. base-plate=9.81e-3 for a trace in mg
    #[arg(long = "scale", value_name = "NAME=FACTOR", allow_hyphen_values = true)]
    scales: Vec<String>,
    /// SEG-Y: a channel map file (RON) with the channels and scales; --channel and --scale
    /// override it
    #[arg(long, value_name = "FILE.ron")]
    channel_map: Option<PathBuf>,
}

/// Whether `path` names a SEG-Y file (`.sgy`, `.segy`).
fn is_segy(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| matches!(e.to_ascii_lowercase().as_str(), "sgy" | "segy"))
}

impl SegyArgs {
    fn given(&self) -> bool {
        !self.channels.is_empty() || !self.scales.is_empty() || self.channel_map.is_some()
    }

    /// The channel map: the file's, then each option in turn.
    fn channel_map(&self) -> Result<ChannelMap> {
        let mut map = match &self.channel_map {
            Some(path) => ChannelMap::read_ron(path)?,
            None => ChannelMap::default(),
        };
        for option in &self.channels {
            map.apply_channel_option(option)?;
        }
        for option in &self.scales {
            map.apply_scale_option(option)?;
        }
        Ok(map)
    }
}

/// Read the record: SEG-Y by its extension (with the channel map), CSV otherwise (with the
/// pilot column).
pub fn read(path: &Path, segy: &SegyArgs, pilot_column: Option<&str>) -> Result<Record> {
    if is_segy(path) {
        if let Some(name) = pilot_column {
            bail!(
                "--pilot-column {name} applies to CSV records; in a SEG-Y record name the pilot's \
                 trace with --channel pilot=TRACE"
            );
        }
        return Ok(read_segy_record(path, &segy.channel_map()?)?);
    }
    if segy.given() {
        bail!(
            "--channel, --scale and --channel-map apply to SEG-Y records (.sgy, .segy); {} is \
             read as CSV",
            path.display()
        );
    }
    let pilot = match pilot_column {
        Some(name) => PilotColumn::Required(name.to_string()),
        None => PilotColumn::IfPresent(DEFAULT_PILOT_COLUMN.to_string()),
    };
    Ok(read_record(path, &pilot)?)
}
