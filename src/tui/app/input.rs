//! What every key and mouse event does to the explorer's state, mode by mode.

use crossterm::event::{KeyCode, KeyEvent, KeyEventKind, KeyModifiers, MouseEvent, MouseEventKind};
use vibrocontact::figures::signature::SignatureTrace;
use vibrocontact::scenario::Scenario;
use vibrocontact::scenario::registry::ParamKind;

use super::{
    App, Effect, LEVEL_SETS, MAP_LOAD_STEP_KN, Mode, Row, Tab, WINDOW_STEP_S, format_levels,
    parse_levels,
};
use crate::tui::layout::ScreenLayout;

impl App {
    /// Handle a key; returns what the main loop must do.
    pub fn on_key(&mut self, key: KeyEvent) -> Effect {
        if key.kind == KeyEventKind::Release {
            return Effect::None;
        }
        if key.code == KeyCode::Char('c') && key.modifiers.contains(KeyModifiers::CONTROL) {
            return Effect::Quit;
        }
        self.status.message = None;
        match self.mode.clone() {
            Mode::Normal => self.on_normal_key(key),
            Mode::Editing { buffer, .. } => self.on_edit_key(key, buffer),
            Mode::Help if matches!(key.code, KeyCode::Char('?') | KeyCode::F(1)) => {
                self.mode = Mode::HelpKeys;
                Effect::None
            }
            Mode::Help | Mode::HelpKeys | Mode::Details => {
                self.mode = Mode::Normal;
                if key.code == KeyCode::Char('q') {
                    Effect::Quit
                } else {
                    Effect::None
                }
            }
            Mode::PresetPicker { selected } => self.on_picker_key(key, selected),
            Mode::SaveName { buffer, .. } => self.on_save_key(key, buffer),
            Mode::ConfirmOverwrite { name } => {
                self.mode = Mode::Normal;
                if matches!(key.code, KeyCode::Char('y') | KeyCode::Char('Y')) {
                    Effect::SavePreset {
                        name,
                        overwrite: true,
                    }
                } else {
                    self.status.message = Some(format!("not saved: '{name}' already exists"));
                    Effect::None
                }
            }
        }
    }

    fn on_normal_key(&mut self, key: KeyEvent) -> Effect {
        let steps = if key.modifiers.contains(KeyModifiers::SHIFT) {
            10.0
        } else if key.modifiers.contains(KeyModifiers::ALT) {
            0.1
        } else {
            1.0
        };
        match key.code {
            KeyCode::Char('q') | KeyCode::Esc => Effect::Quit,
            KeyCode::Up | KeyCode::Char('k') => {
                self.select(self.selected.saturating_sub(1));
                Effect::None
            }
            KeyCode::Down | KeyCode::Char('j') => {
                self.select(self.selected + 1);
                Effect::None
            }
            KeyCode::Home => {
                self.select(0);
                Effect::None
            }
            KeyCode::End => {
                self.select(self.rows.len() - 1);
                Effect::None
            }
            KeyCode::Left | KeyCode::Char('h') => self.nudge(-steps),
            KeyCode::Right | KeyCode::Char('l') => self.nudge(steps),
            KeyCode::Char('H') => self.nudge(-10.0),
            KeyCode::Char('L') => self.nudge(10.0),
            KeyCode::Enter => {
                self.mode = Mode::Editing {
                    buffer: self.edit_text(),
                    error: None,
                };
                Effect::None
            }
            KeyCode::Char('r') => self.reset_selected(),
            KeyCode::Char('R') => {
                self.scenario = self.preset.clone();
                self.selected_level = self.scenario.drive_levels_pct.len() - 1;
                Effect::Recompute
            }
            KeyCode::Char('?') | KeyCode::F(1) => {
                self.mode = Mode::Help;
                Effect::None
            }
            KeyCode::Tab => {
                self.tab = next_tab(self.tab, 1);
                Effect::None
            }
            KeyCode::BackTab => {
                self.tab = next_tab(self.tab, -1);
                Effect::None
            }
            KeyCode::Char(c @ '1'..='7') => {
                self.tab = [
                    Tab::Resonance,
                    Tab::TimeWindow,
                    Tab::ContactMap,
                    Tab::Transfer,
                    Tab::Forces,
                    Tab::Signature,
                    Tab::FieldSpectra,
                ][(c as u8 - b'1') as usize];
                Effect::None
            }
            KeyCode::Char('v') => {
                self.flip_view_trace();
                Effect::None
            }
            KeyCode::Char('d') => {
                self.mode = Mode::Details;
                Effect::None
            }
            KeyCode::Char('[') => self.move_level(-1),
            KeyCode::Char(']') => self.move_level(1),
            KeyCode::Char('t') => {
                self.show_phase = !self.show_phase;
                Effect::None
            }
            KeyCode::Char('c') => self.pin(),
            KeyCode::Char('C') => {
                self.pins.clear();
                self.status.message = Some("comparisons cleared".to_string());
                Effect::None
            }
            KeyCode::Char('p') => {
                self.mode = Mode::PresetPicker { selected: 0 };
                Effect::ListPresets
            }
            KeyCode::Char('s') => {
                self.mode = Mode::SaveName {
                    buffer: self.scenario.name.clone(),
                    error: None,
                };
                Effect::None
            }
            KeyCode::Char('e') => Effect::Export,
            _ => Effect::None,
        }
    }

    /// `v`: the Signature view's other wavelet, the Field spectra view's next channel; the
    /// other views have nothing to flip.
    fn flip_view_trace(&mut self) {
        match self.tab {
            Tab::Signature => {
                self.signature_trace = match self.signature_trace {
                    SignatureTrace::WeightedSum => SignatureTrace::Geophone,
                    SignatureTrace::Geophone => SignatureTrace::WeightedSum,
                }
            }
            Tab::FieldSpectra => self.field_channel = self.field_channel.next(),
            _ => {}
        }
    }

    fn select(&mut self, index: usize) {
        self.selected = index.min(self.rows.len() - 1);
    }

    fn nudge(&mut self, steps: f64) -> Effect {
        match self.selected_row() {
            Row::Param(p) => {
                let mut next = self.scenario.clone();
                p.nudge(&mut next, steps);
                self.commit(next)
            }
            Row::DriveLevels => {
                let current = LEVEL_SETS
                    .iter()
                    .position(|set| *set == self.scenario.drive_levels_pct.as_slice());
                let n = LEVEL_SETS.len() as i64;
                let next_index = match current {
                    Some(k) => (k as i64 + steps.signum() as i64).rem_euclid(n) as usize,
                    None => 0,
                };
                let mut next = self.scenario.clone();
                next.drive_levels_pct = LEVEL_SETS[next_index].to_vec();
                self.selected_level = next.drive_levels_pct.len() - 1;
                self.commit(next)
            }
            Row::SelectedLevel => self.move_level(steps.signum() as i64),
            Row::WindowStart => {
                let (lo, hi) = self.window_range_s();
                let next = (self.window_start_s() + steps * WINDOW_STEP_S).clamp(lo, hi);
                self.set_view(Row::WindowStart, next)
                    .unwrap_or(Effect::None)
            }
            Row::MapLoad => {
                let (lo, hi) = self.map_load_range_kn();
                let next = (self.map_load_kn() + steps * MAP_LOAD_STEP_KN).clamp(lo, hi);
                self.set_view(Row::MapLoad, next).unwrap_or(Effect::None)
            }
        }
    }

    /// Take `next` if it validates; otherwise keep the scenario and show why.
    fn commit(&mut self, next: Scenario) -> Effect {
        if next == self.scenario {
            return Effect::None;
        }
        match next.validate() {
            Ok(()) => {
                self.scenario = next;
                self.selected_level = self
                    .selected_level
                    .min(self.scenario.drive_levels_pct.len() - 1);
                self.status.error = None;
                Effect::Recompute
            }
            Err(e) => {
                self.status.error = Some(e.to_string());
                Effect::None
            }
        }
    }

    fn move_level(&mut self, by: i64) -> Effect {
        let n = self.scenario.drive_levels_pct.len() as i64;
        self.selected_level = (self.selected_level as i64 + by).clamp(0, n - 1) as usize;
        Effect::None
    }

    fn reset_selected(&mut self) -> Effect {
        let mut next = self.scenario.clone();
        match self.selected_row() {
            Row::Param(p) => {
                let value = p.display_value(&self.preset);
                // The preset's own value is in range by construction.
                if p.set_display_value(&mut next, value).is_err() {
                    return Effect::None;
                }
                if p.key.starts_with("model.") && p.key.ends_with("_mode") {
                    next.model = self.preset.model.clone();
                }
            }
            Row::DriveLevels => next.drive_levels_pct = self.preset.drive_levels_pct.clone(),
            Row::SelectedLevel => {
                self.selected_level = self.scenario.drive_levels_pct.len() - 1;
                return Effect::None;
            }
            Row::WindowStart => {
                self.view.window_start_s = None;
                return Effect::Recompute;
            }
            Row::MapLoad => {
                self.view.map_load_n = None;
                return Effect::Recompute;
            }
        }
        self.commit(next)
    }

    fn edit_text(&self) -> String {
        match self.selected_row() {
            Row::Param(p) => match p.kind {
                ParamKind::Choice(_) => p.format_value(&self.scenario),
                _ => {
                    vibrocontact::scenario::registry::format_number(p.display_value(&self.scenario))
                }
            },
            Row::DriveLevels => format_levels(&self.scenario.drive_levels_pct),
            Row::SelectedLevel => {
                vibrocontact::scenario::registry::format_number(self.selected_level_pct())
            }
            Row::WindowStart => {
                vibrocontact::scenario::registry::format_number(self.window_start_s())
            }
            Row::MapLoad => vibrocontact::scenario::registry::format_number(self.map_load_kn()),
        }
    }

    fn on_edit_key(&mut self, key: KeyEvent, mut buffer: String) -> Effect {
        match key.code {
            KeyCode::Esc => {
                self.mode = Mode::Normal;
                Effect::None
            }
            KeyCode::Enter => match self.apply_text(&buffer) {
                Ok(effect) => {
                    self.mode = Mode::Normal;
                    effect
                }
                Err(error) => {
                    self.mode = Mode::Editing {
                        buffer,
                        error: Some(error),
                    };
                    Effect::None
                }
            },
            KeyCode::Backspace => {
                buffer.pop();
                self.mode = Mode::Editing {
                    buffer,
                    error: None,
                };
                Effect::None
            }
            KeyCode::Char(c) if !c.is_control() && buffer.len() < 64 => {
                buffer.push(c);
                self.mode = Mode::Editing {
                    buffer,
                    error: None,
                };
                Effect::None
            }
            _ => Effect::None,
        }
    }

    /// Apply typed text to the selected row; an error leaves the scenario as it was.
    fn apply_text(&mut self, text: &str) -> Result<Effect, String> {
        let mut next = self.scenario.clone();
        match self.selected_row() {
            Row::Param(p) => p
                .set_from_text(&mut next, text)
                .map_err(|e| e.to_string())?,
            Row::DriveLevels => next.drive_levels_pct = parse_levels(text)?,
            Row::SelectedLevel => {
                let wanted: f64 = text
                    .trim()
                    .parse()
                    .map_err(|_| format!("'{}' is not a number", text.trim()))?;
                let k = self
                    .scenario
                    .drive_levels_pct
                    .iter()
                    .position(|&l| (l - wanted).abs() < 1e-9)
                    .ok_or_else(|| format!("{wanted} % is not one of the drive levels"))?;
                self.selected_level = k;
                return Ok(Effect::None);
            }
            row @ (Row::WindowStart | Row::MapLoad) => {
                let value: f64 = text
                    .trim()
                    .parse()
                    .map_err(|_| format!("'{}' is not a number", text.trim()))?;
                return self.set_view(row, value);
            }
        }
        next.validate().map_err(|e| e.to_string())?;
        Ok(self.commit(next))
    }

    fn on_picker_key(&mut self, key: KeyEvent, selected: usize) -> Effect {
        let n = self.preset_entries.len().max(1);
        match key.code {
            KeyCode::Esc | KeyCode::Char('q') => {
                self.mode = Mode::Normal;
                Effect::None
            }
            KeyCode::Up | KeyCode::Char('k') => {
                self.mode = Mode::PresetPicker {
                    selected: selected.saturating_sub(1),
                };
                Effect::None
            }
            KeyCode::Down | KeyCode::Char('j') => {
                self.mode = Mode::PresetPicker {
                    selected: (selected + 1).min(n - 1),
                };
                Effect::None
            }
            KeyCode::Enter => {
                self.mode = Mode::Normal;
                Effect::LoadPreset(selected)
            }
            _ => Effect::None,
        }
    }

    fn on_save_key(&mut self, key: KeyEvent, mut buffer: String) -> Effect {
        match key.code {
            KeyCode::Esc => {
                self.mode = Mode::Normal;
                Effect::None
            }
            KeyCode::Enter => match vibrocontact::presets::validate_name(buffer.trim()) {
                Ok(()) => {
                    self.mode = Mode::Normal;
                    Effect::SavePreset {
                        name: buffer.trim().to_string(),
                        overwrite: false,
                    }
                }
                Err(e) => {
                    self.mode = Mode::SaveName {
                        buffer,
                        error: Some(e.to_string()),
                    };
                    Effect::None
                }
            },
            KeyCode::Backspace => {
                buffer.pop();
                self.mode = Mode::SaveName {
                    buffer,
                    error: None,
                };
                Effect::None
            }
            KeyCode::Char(c) if !c.is_control() && buffer.len() < 64 => {
                buffer.push(c);
                self.mode = Mode::SaveName {
                    buffer,
                    error: None,
                };
                Effect::None
            }
            _ => Effect::None,
        }
    }

    /// A mouse event on the screen of `layout`: a click on a parameter row selects it, the
    /// wheel over it nudges it.
    pub fn on_mouse(&mut self, mouse: MouseEvent, layout: &ScreenLayout) -> Effect {
        if self.mode != Mode::Normal {
            return Effect::None;
        }
        let hit = layout.param_row_at(mouse.column, mouse.row);
        match (mouse.kind, hit) {
            (MouseEventKind::Down(_), Some(k)) => {
                self.select(k);
                Effect::None
            }
            (MouseEventKind::ScrollUp, Some(k)) => {
                self.select(k);
                self.nudge(1.0)
            }
            (MouseEventKind::ScrollDown, Some(k)) => {
                self.select(k);
                self.nudge(-1.0)
            }
            _ => Effect::None,
        }
    }
}

fn next_tab(tab: Tab, by: i64) -> Tab {
    let k = Tab::ALL.iter().position(|t| *t == tab).unwrap_or(0) as i64;
    Tab::ALL[(k + by).rem_euclid(Tab::ALL.len() as i64) as usize]
}
