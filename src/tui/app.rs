//! The explorer's state (what every key and mouse event does to it is in `input`). Nothing
//! here draws or touches the terminal or the file system (what needs them is returned as an
//! [`Effect`]), so key handling is tested directly.

use std::path::PathBuf;
use std::time::{Duration, Instant};

use vibrocontact::scenario::registry::{ParamSpec, registry};
use vibrocontact::scenario::{Scenario, validate_levels};

use vibrocontact::figures::signature::SignatureTrace;

use super::layout::ScreenLayout;
use super::results::{FieldChannel, Results};

mod input;

/// The lower pane's tabs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Tab {
    /// Transfer spectra (only a tab on narrow terminals, where it shares the lower pane).
    Transfer,
    /// Resonance frequency and peak amplitude against drive level.
    Resonance,
    /// Fig. 5: base-plate acceleration over drive level in a short window.
    TimeWindow,
    /// Surface heights and the contact pressure at the static load.
    ContactMap,
    /// The true contact force, the force into the ground, the weighted sum and the drive of
    /// the selected level against frequency.
    Forces,
    /// Fig. 11: the weighted-sum and geophone wavelets of the selected level against the
    /// lowest.
    Signature,
    /// Fig. 8: one channel's amplitude spectrum per Hz over the level, the selected level
    /// against the others.
    FieldSpectra,
}

impl Tab {
    /// Every tab in the tab bar's order (Tab and BackTab cycle through it; wide terminals show
    /// all but the first, which has a pane of its own there).
    pub const ALL: [Tab; 7] = [
        Tab::Transfer,
        Tab::Resonance,
        Tab::TimeWindow,
        Tab::ContactMap,
        Tab::Forces,
        Tab::Signature,
        Tab::FieldSpectra,
    ];

    /// Short tab title for narrow terminals.
    pub fn short_title(self) -> &'static str {
        match self {
            Tab::Transfer => "Transfer",
            Tab::Resonance => "Resonance",
            Tab::TimeWindow => "Time",
            Tab::ContactMap => "Map",
            Tab::Forces => "Force",
            Tab::Signature => "Sig",
            Tab::FieldSpectra => "Fig8",
        }
    }

    /// Tab title.
    pub fn title(self) -> &'static str {
        match self {
            Tab::Transfer => "Transfer",
            Tab::Resonance => "Resonance vs drive",
            Tab::TimeWindow => "Time window",
            Tab::ContactMap => "Contact map",
            Tab::Forces => "Forces",
            Tab::Signature => "Signature",
            Tab::FieldSpectra => "Field spectra",
        }
    }
}

/// A row of the parameter pane.
#[derive(Debug, Clone, Copy)]
pub enum Row {
    /// A scenario parameter.
    Param(&'static ParamSpec),
    /// The list of drive levels (typed as a comma list).
    DriveLevels,
    /// Which drive level is highlighted (load band, time window, spectra).
    SelectedLevel,
    /// Where the Fig. 5 acceleration window starts, in s.
    WindowStart,
    /// The load the contact map is drawn at, in kN.
    MapLoad,
}

impl Row {
    /// The group heading the row sits under.
    pub fn group(&self) -> &'static str {
        match self {
            Row::Param(p) => p.group,
            Row::DriveLevels | Row::SelectedLevel => "Drive",
            Row::WindowStart | Row::MapLoad => "View",
        }
    }
}

/// Every row, in display order.
pub fn rows() -> Vec<Row> {
    let mut rows: Vec<Row> = registry().iter().map(Row::Param).collect();
    rows.push(Row::DriveLevels);
    rows.push(Row::SelectedLevel);
    rows.push(Row::WindowStart);
    rows.push(Row::MapLoad);
    rows
}

/// Window start nudge step in s, and map-load step in kN.
const WINDOW_STEP_S: f64 = 0.5;
const MAP_LOAD_STEP_KN: f64 = 10.0;
/// Length of the Fig. 5 window in s (the spectra's default), kept inside the record.
const WINDOW_LENGTH_S: f64 = 0.1;

/// What the keyboard is doing.
#[derive(Debug, Clone, PartialEq)]
pub enum Mode {
    /// Moving between and nudging parameters.
    Normal,
    /// Typing an exact value for the selected row.
    Editing {
        /// Text so far.
        buffer: String,
        /// Why the last Enter was refused.
        error: Option<String>,
    },
    /// The help overlay.
    Help,
    /// Every key binding on its own line (`?` pressed again in the help overlay).
    HelpKeys,
    /// The damping and forces report of the results on screen.
    Details,
    /// Choosing a preset.
    PresetPicker {
        /// Highlighted entry.
        selected: usize,
    },
    /// Typing a name to save the scenario under.
    SaveName {
        /// Text so far.
        buffer: String,
        /// Why the last Enter was refused.
        error: Option<String>,
    },
    /// A preset of that name exists: `y` overwrites, anything else goes back.
    ConfirmOverwrite {
        /// The name typed.
        name: String,
    },
}

/// What the main loop must do after a key.
#[derive(Debug, Clone, PartialEq)]
pub enum Effect {
    /// Nothing beyond redrawing.
    None,
    /// The scenario changed: submit it to the worker.
    Recompute,
    /// Leave the explorer.
    Quit,
    /// Export the visible figures and their data.
    Export,
    /// Read the preset list (answered with [`App::set_preset_entries`]).
    ListPresets,
    /// Load the preset at this index of the picker's listing.
    LoadPreset(usize),
    /// Save the scenario as this user preset; `overwrite` after confirmation.
    SavePreset {
        /// Preset name.
        name: String,
        /// Replace an existing user preset.
        overwrite: bool,
    },
}

/// What the worker is doing, for the status line.
#[derive(Debug, Clone, Default)]
pub struct WorkerStatus {
    /// Current stage and detail.
    pub stage: String,
    /// Fraction of the stage done.
    pub fraction: f64,
    /// When the newest request was submitted.
    pub started: Option<Instant>,
    /// Set while the newest request is still running.
    pub busy: bool,
    /// Wall time of the last finished request.
    pub last_elapsed: Option<Duration>,
    /// The last failure, shown until the next change.
    pub error: Option<String>,
    /// A one-off message (export done, preset saved…).
    pub message: Option<String>,
}

/// Pinned results drawn faded for comparison.
#[derive(Debug, Clone)]
pub struct Pinned {
    /// What was pinned (a short description of the scenario then).
    pub label: String,
    /// The results.
    pub results: Results,
}

/// The explorer's whole state.
pub struct App {
    /// The preset as loaded: the reference for "changed" marks and `r`.
    pub preset: Scenario,
    /// Where the preset came from (None: the built-in default).
    pub preset_path: Option<PathBuf>,
    /// The scenario being explored.
    pub scenario: Scenario,
    /// Parameter rows.
    pub rows: Vec<Row>,
    /// Index of the selected row.
    pub selected: usize,
    /// Keyboard mode.
    pub mode: Mode,
    /// Lower-pane tab.
    pub tab: Tab,
    /// Phase instead of amplitude in the transfer pane.
    pub show_phase: bool,
    /// The wavelet the Signature view shows when only one fits (`v` flips it).
    pub signature_trace: SignatureTrace,
    /// The channel the Field spectra view shows (`v` steps through them).
    pub field_channel: FieldChannel,
    /// Index into the drive levels of the highlighted level.
    pub selected_level: usize,
    /// The results on screen.
    pub results: Option<Results>,
    /// Pinned comparisons.
    pub pins: Vec<Pinned>,
    /// Worker status.
    pub status: WorkerStatus,
    /// First line of the parameter list shown in the last frame; the view scrolls on from it
    /// to keep the selection visible (fed back by [`App::after_layout`]).
    pub scroll: usize,
    /// Where the time window sits and at which load the contact map is drawn.
    pub view: super::results::ViewSettings,
    /// The presets listed in the picker, read when it opens.
    pub preset_entries: Vec<vibrocontact::presets::PresetEntry>,
}

/// Comparisons kept; pinning another drops the oldest (each holds a full set of results).
pub const MAX_PINS: usize = 8;

/// Standard drive-level sets that ←/→ cycles through on the "drive levels" row.
const LEVEL_SETS: [&[f64]; 4] = [
    &[10.0, 20.0, 30.0, 40.0, 50.0, 60.0, 70.0, 80.0, 90.0],
    &[10.0, 30.0, 50.0, 70.0, 90.0],
    &[25.0, 50.0, 75.0, 100.0],
    &[10.0, 50.0, 90.0],
];

/// Drive levels as typed or shown: `10, 20, 30`.
pub fn format_levels(levels: &[f64]) -> String {
    levels
        .iter()
        .map(|l| vibrocontact::scenario::registry::format_number(*l))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Drive levels for the parameter pane: an even run of four or more as `10…90 by 10`.
pub fn summarise_levels(levels: &[f64]) -> String {
    let step = levels.get(1).map(|b| b - levels[0]);
    let even = step
        .is_some_and(|st| st > 0.0 && levels.windows(2).all(|w| ((w[1] - w[0]) - st).abs() < 1e-9));
    match (even && levels.len() >= 4, step) {
        (true, Some(st)) => {
            let f = vibrocontact::scenario::registry::format_number;
            format!(
                "{}…{} by {}",
                f(levels[0]),
                f(levels[levels.len() - 1]),
                f(st)
            )
        }
        _ => format_levels(levels),
    }
}

/// Parse a comma-separated list of drive levels.
pub fn parse_levels(text: &str) -> Result<Vec<f64>, String> {
    let levels: Result<Vec<f64>, String> = text
        .split([',', ' '])
        .filter(|t| !t.is_empty())
        .map(|t| {
            t.parse::<f64>()
                .map_err(|_| format!("'{t}' is not a number"))
        })
        .collect();
    let levels = levels?;
    validate_levels(&levels).map_err(|e| e.to_string())?;
    Ok(levels)
}

impl App {
    /// An explorer on `preset`.
    pub fn new(preset: Scenario, preset_path: Option<PathBuf>) -> Self {
        let rows = rows();
        let selected_level = preset.drive_levels_pct.len().saturating_sub(1);
        App {
            scenario: preset.clone(),
            preset,
            preset_path,
            rows,
            selected: 1,
            mode: Mode::Normal,
            tab: Tab::Resonance,
            show_phase: false,
            signature_trace: SignatureTrace::Geophone,
            field_channel: FieldChannel::WeightedSum,
            selected_level,
            results: None,
            pins: Vec::new(),
            status: WorkerStatus::default(),
            scroll: 0,
            preset_entries: Vec::new(),
            view: super::results::ViewSettings::default(),
        }
    }

    /// The selected row.
    pub fn selected_row(&self) -> Row {
        self.rows[self.selected]
    }

    /// The highlighted drive level in %.
    pub fn selected_level_pct(&self) -> f64 {
        let levels = &self.scenario.drive_levels_pct;
        levels[self.selected_level.min(levels.len() - 1)]
    }

    /// Whether a row's value differs from the preset's.
    pub fn changed(&self, row: Row) -> bool {
        match row {
            Row::Param(p) => p.display_value(&self.scenario) != p.display_value(&self.preset),
            Row::DriveLevels => self.scenario.drive_levels_pct != self.preset.drive_levels_pct,
            Row::SelectedLevel => false,
            Row::WindowStart => self.view.window_start_s.is_some(),
            Row::MapLoad => self.view.map_load_n.is_some(),
        }
    }

    /// Where the time window starts, in s.
    pub fn window_start_s(&self) -> f64 {
        self.view
            .window_start_s
            .unwrap_or(super::compute::DEFAULT_WINDOW_FRACTION * self.scenario.sweep.duration_s)
    }

    /// The load of the contact map, in kN.
    pub fn map_load_kn(&self) -> f64 {
        self.view
            .map_load_n
            .unwrap_or(self.scenario.loads.static_force_n)
            * 1e-3
    }

    /// Valid window starts in s: the window must end inside the record.
    fn window_range_s(&self) -> (f64, f64) {
        let sweep = &self.scenario.sweep;
        (
            0.0,
            (sweep.duration_s + sweep.tail_s - WINDOW_LENGTH_S).max(0.0),
        )
    }

    /// Valid map loads in kN: up to the top of the curve.
    fn map_load_range_kn(&self) -> (f64, f64) {
        (1.0, self.scenario.curve.max_force_n * 1e-3)
    }

    /// Set a view value if it lies in its range.
    fn set_view(&mut self, row: Row, value: f64) -> Result<Effect, String> {
        let (range, unit) = match row {
            Row::WindowStart => (self.window_range_s(), "s"),
            _ => (self.map_load_range_kn(), "kN"),
        };
        let fmt = vibrocontact::scenario::registry::format_number;
        if !(value.is_finite() && value >= range.0 && value <= range.1) {
            return Err(format!(
                "{} = {} is not valid: expected {} to {} {unit}",
                self.row_label(row),
                fmt(value),
                fmt(range.0),
                fmt(range.1)
            ));
        }
        match row {
            Row::WindowStart => self.view.window_start_s = Some(value),
            _ => self.view.map_load_n = Some(value * 1e3),
        }
        Ok(Effect::Recompute)
    }

    /// The row's value as shown.
    pub fn row_value(&self, row: Row) -> String {
        match row {
            Row::Param(p) => p.format_value(&self.scenario),
            Row::DriveLevels => format!("{} %", summarise_levels(&self.scenario.drive_levels_pct)),
            Row::SelectedLevel => format!(
                "{} %",
                vibrocontact::scenario::registry::format_number(self.selected_level_pct())
            ),
            Row::WindowStart => format!(
                "{} s",
                vibrocontact::scenario::registry::format_number(self.window_start_s())
            ),
            Row::MapLoad => format!(
                "{} kN",
                vibrocontact::scenario::registry::format_number(self.map_load_kn())
            ),
        }
    }

    /// The row's label.
    pub fn row_label(&self, row: Row) -> &'static str {
        match row {
            Row::Param(p) => p.label,
            Row::DriveLevels => "drive levels",
            Row::SelectedLevel => "selected level",
            Row::WindowStart => "window at",
            Row::MapLoad => "map load",
        }
    }

    /// The row's valid range in words.
    pub fn row_range(&self, row: Row) -> String {
        match row {
            Row::Param(p) => p.range_text(),
            Row::DriveLevels => "comma list, each in (0, 100] %".to_string(),
            Row::SelectedLevel => "one of the drive levels".to_string(),
            Row::WindowStart => {
                let (a, b) = self.window_range_s();
                format!(
                    "0 to {} s",
                    vibrocontact::scenario::registry::format_number(b.max(a))
                )
            }
            Row::MapLoad => {
                let (a, b) = self.map_load_range_kn();
                format!(
                    "{} to {} kN",
                    vibrocontact::scenario::registry::format_number(a),
                    vibrocontact::scenario::registry::format_number(b)
                )
            }
        }
    }

    /// Replace the scenario with a loaded preset (which becomes the new reference).
    pub fn load_preset(&mut self, scenario: Scenario, path: Option<PathBuf>) {
        self.preset = scenario.clone();
        self.preset_path = path;
        self.scenario = scenario;
        self.selected_level = self.scenario.drive_levels_pct.len() - 1;
        self.status.message = Some(format!("loaded preset '{}'", self.scenario.name));
    }

    fn pin(&mut self) -> Effect {
        match &self.results {
            Some(results) => {
                let label = self.describe_changes();
                if self.pins.len() == MAX_PINS {
                    self.pins.remove(0);
                }
                self.pins.push(Pinned {
                    label: label.clone(),
                    results: results.clone(),
                });
                self.status.message = Some(format!(
                    "pinned: {label} ({} of at most {MAX_PINS}; C clears)",
                    self.pins.len()
                ));
            }
            None => self.status.message = Some("nothing to pin yet".to_string()),
        }
        Effect::None
    }

    /// A short description of how the scenario differs from the preset.
    pub fn describe_changes(&self) -> String {
        let changes: Vec<String> = self
            .rows
            .iter()
            .filter(|r| self.changed(**r))
            .map(|r| format!("{} {}", self.row_label(*r), self.row_value(*r)))
            .collect();
        if changes.is_empty() {
            self.scenario.name.clone()
        } else {
            changes.join(", ")
        }
    }

    /// The presets the picker lists, as read by the event loop.
    pub fn set_preset_entries(&mut self, entries: Vec<vibrocontact::presets::PresetEntry>) {
        self.preset_entries = entries;
    }

    /// What the last frame put where: the parameter list's scroll position is kept.
    pub fn after_layout(&mut self, layout: &ScreenLayout) {
        self.scroll = layout.param_first_line;
    }

    /// Take worker results if they answer the newest request; stale ones are dropped.
    pub fn accept_results(&mut self, results: Results, newest_generation: u64) -> bool {
        if results.generation != newest_generation {
            return false;
        }
        self.results = Some(results);
        true
    }
}
