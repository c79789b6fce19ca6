//! Which traces of a SEG-Y record hold which channel, and the scale of each to SI
//! (docs/field-records.md#seg-y-records): from command-line options, a small RON channel map
//! file, or both (the options win).

use std::collections::BTreeMap;
use std::fmt;
use std::path::Path;

use serde::Deserialize;

use crate::error::{Error, Result};

/// A channel of a vibrator record.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Channel {
    /// Reaction-mass acceleration (m/s² after scaling).
    ReactionMass,
    /// Base-plate acceleration (m/s² after scaling).
    BasePlate,
    /// The pilot sweep (its own unit).
    Pilot,
    /// A vertical geophone (m/s after scaling), e.g. in a borehole below the plate: correlated
    /// with the pilot like the weighted sum (docs/model.md#the-signature-at-depth).
    Geophone,
}

impl Channel {
    /// Every channel, in the order listed in messages.
    pub const ALL: [Channel; 4] = [
        Channel::ReactionMass,
        Channel::BasePlate,
        Channel::Pilot,
        Channel::Geophone,
    ];

    /// The name the options and the channel map file use.
    pub fn name(self) -> &'static str {
        match self {
            Channel::ReactionMass => "reaction-mass",
            Channel::BasePlate => "base-plate",
            Channel::Pilot => "pilot",
            Channel::Geophone => "geophone",
        }
    }

    /// The channel of a name.
    pub fn from_name(name: &str) -> Result<Channel> {
        Channel::ALL
            .into_iter()
            .find(|c| c.name() == name.trim())
            .ok_or_else(|| Error::invalid("channel", name, &channel_names()))
    }
}

fn channel_names() -> String {
    let names: Vec<&str> = Channel::ALL.iter().map(|c| c.name()).collect();
    format!("one of {}", names.join(", "))
}

/// How a channel's trace is found within each sweep (field record) of a file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TraceSelector {
    /// The n-th trace of the sweep in file order (1-based).
    Position(u32),
    /// The trace whose trace identification code (trace header bytes 29-30) is this.
    TraceId(i32),
    /// The trace whose trace number within the field record (bytes 13-16) is this.
    RecorderChannel(i32),
}

impl TraceSelector {
    /// Parse `3` (the third trace), `id:N` (trace identification code N) or `channel:N`
    /// (trace number N within the field record).
    pub fn parse(text: &str) -> Result<TraceSelector> {
        let bad = || {
            Error::invalid(
                "trace",
                text,
                "a trace number (1, 2, ...), id:N (trace identification code, header bytes \
                 29-30) or channel:N (trace number within the field record, bytes 13-16)",
            )
        };
        let text = text.trim();
        if let Some(code) = text.strip_prefix("id:") {
            return code
                .trim()
                .parse()
                .map(TraceSelector::TraceId)
                .map_err(|_| bad());
        }
        if let Some(n) = text.strip_prefix("channel:") {
            return n
                .trim()
                .parse()
                .map(TraceSelector::RecorderChannel)
                .map_err(|_| bad());
        }
        match text.parse::<u32>() {
            Ok(n) if n >= 1 => Ok(TraceSelector::Position(n)),
            _ => Err(bad()),
        }
    }
}

impl fmt::Display for TraceSelector {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            TraceSelector::Position(n) => write!(f, "trace {n} of the sweep"),
            TraceSelector::TraceId(code) => write!(f, "trace identification code {code}"),
            TraceSelector::RecorderChannel(n) => write!(f, "trace number {n} in the field record"),
        }
    }
}

/// The channels of a SEG-Y record and their scales to SI.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ChannelMap {
    /// The trace of each mapped channel.
    pub traces: BTreeMap<Channel, TraceSelector>,
    /// Multiplier from the recorded unit to SI (1 when not given).
    pub scales: BTreeMap<Channel, f64>,
}

/// A channel map file as written (RON):
/// `(channels: {"reaction-mass": "3", "base-plate": "id:12"}, scales: {"base-plate": 9.81e-3})`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ChannelMapFile {
    channels: BTreeMap<String, SelectorText>,
    #[serde(default)]
    scales: BTreeMap<String, f64>,
}

/// A trace selector as a file may write it: a number or a text.
#[derive(Debug, Deserialize)]
#[serde(untagged)]
enum SelectorText {
    Number(u32),
    Text(String),
}

impl ChannelMap {
    /// Read a channel map file (RON); errors name the file and, for syntax, the line.
    pub fn read_ron(path: &Path) -> Result<ChannelMap> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        let file: ChannelMapFile = ron::from_str(&text).map_err(|e| {
            Error::file_at(
                path,
                e.span.start.line,
                Some(e.span.start.col),
                e.code.to_string(),
            )
        })?;
        let in_file = |e: Error| Error::file(path, e.to_string());
        let mut map = ChannelMap::default();
        for (name, selector) in &file.channels {
            let selector = match selector {
                SelectorText::Number(n) => TraceSelector::parse(&n.to_string()),
                SelectorText::Text(t) => TraceSelector::parse(t),
            };
            map.set_trace(
                Channel::from_name(name).map_err(in_file)?,
                selector.map_err(in_file)?,
            );
        }
        for (name, scale) in &file.scales {
            let channel = Channel::from_name(name).map_err(in_file)?;
            map.set_scale(channel, *scale).map_err(in_file)?;
        }
        Ok(map)
    }

    /// Map `channel` to `selector`, replacing an earlier mapping.
    pub fn set_trace(&mut self, channel: Channel, selector: TraceSelector) {
        self.traces.insert(channel, selector);
    }

    /// Set the scale of `channel`: finite and non-zero.
    pub fn set_scale(&mut self, channel: Channel, scale: f64) -> Result<()> {
        if !scale.is_finite() || scale == 0.0 {
            return Err(Error::invalid(
                &format!("scale of {}", channel.name()),
                scale,
                "a finite, non-zero multiplier to SI (m/s² for the accelerometers)",
            ));
        }
        self.scales.insert(channel, scale);
        Ok(())
    }

    /// The scale of `channel` (1 when not given).
    pub fn scale(&self, channel: Channel) -> f64 {
        self.scales.get(&channel).copied().unwrap_or(1.0)
    }

    /// Apply `NAME=TRACE` (a `--channel` option).
    pub fn apply_channel_option(&mut self, option: &str) -> Result<()> {
        let (name, value) = split_option("--channel", option)?;
        self.set_trace(Channel::from_name(name)?, TraceSelector::parse(value)?);
        Ok(())
    }

    /// Apply `NAME=FACTOR` (a `--scale` option).
    pub fn apply_scale_option(&mut self, option: &str) -> Result<()> {
        let (name, value) = split_option("--scale", option)?;
        let scale = value.trim().parse::<f64>().map_err(|_| {
            Error::invalid("--scale", option, "NAME=FACTOR, e.g. base-plate=9.81e-3")
        })?;
        self.set_scale(Channel::from_name(name)?, scale)
    }

    /// The reaction-mass and base-plate traces must be mapped, each channel to its own trace.
    pub fn check(&self) -> Result<()> {
        for required in [Channel::ReactionMass, Channel::BasePlate] {
            if !self.traces.contains_key(&required) {
                return Err(Error::invalid(
                    "channel map",
                    format!("no {} trace", required.name()),
                    &format!(
                        "--channel {}=N (or the channel map file) naming its trace",
                        required.name()
                    ),
                ));
            }
        }
        let mapped: Vec<(&Channel, &TraceSelector)> = self.traces.iter().collect();
        for (k, (channel, selector)) in mapped.iter().enumerate() {
            if let Some((other, _)) = mapped[..k].iter().find(|(_, s)| s == selector) {
                return Err(Error::invalid(
                    "channel map",
                    format!("{} and {} both on {selector}", other.name(), channel.name()),
                    "one trace per channel",
                ));
            }
        }
        Ok(())
    }
}

fn split_option<'a>(option_name: &str, option: &'a str) -> Result<(&'a str, &'a str)> {
    option.split_once('=').ok_or_else(|| {
        Error::invalid(
            option_name,
            option,
            &format!("NAME=VALUE with NAME {}", channel_names()),
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn selectors_parse_and_bad_ones_say_what_is_expected() {
        assert_eq!(
            TraceSelector::parse("3").unwrap(),
            TraceSelector::Position(3)
        );
        assert_eq!(
            TraceSelector::parse("id:12").unwrap(),
            TraceSelector::TraceId(12)
        );
        assert_eq!(
            TraceSelector::parse("channel:4").unwrap(),
            TraceSelector::RecorderChannel(4)
        );
        for bad in ["0", "x", "id:", "channel:y"] {
            let e = TraceSelector::parse(bad).unwrap_err().to_string();
            assert!(e.contains("id:N") && e.contains(bad), "{e}");
        }
    }

    #[test]
    fn options_override_and_the_map_is_checked() {
        let mut map = ChannelMap::default();
        map.apply_channel_option("reaction-mass=3").unwrap();
        map.apply_channel_option("base-plate=3").unwrap();
        let e = map.check().unwrap_err().to_string();
        assert!(
            e.contains("reaction-mass and base-plate both on trace 3"),
            "{e}"
        );
        map.apply_channel_option("base-plate=id:12").unwrap();
        map.check().unwrap();
        map.apply_scale_option("base-plate=9.81e-3").unwrap();
        assert_eq!(map.scale(Channel::BasePlate), 9.81e-3);
        assert_eq!(map.scale(Channel::ReactionMass), 1.0);
        assert!(map.apply_scale_option("pilot=0").is_err());
        assert!(map.apply_channel_option("mass=1").is_err());
    }
}
