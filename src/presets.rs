//! Shipped presets (compiled in) and the user's preset folder.
//!
//! Shipped presets are never overwritten; user presets live in the platform's configuration
//! folder (`$XDG_CONFIG_HOME/vibrocontact/presets` on Linux), or in `VIBROCONTACT_PRESET_DIR`
//! when that is set. Saving is atomic: an interrupted save leaves the old file or the new one.

use std::io::Write;
use std::path::{Path, PathBuf};

use crate::atomic_file::{Overwrite, write_atomically};
use crate::error::{Error, Result};
use crate::scenario::Scenario;

/// The presets shipped in `presets/`, compiled into the binary: `(name, RON text)`.
pub const SHIPPED: &[(&str, &str)] = &[
    (
        "paper-reference",
        include_str!("../presets/paper-reference.ron"),
    ),
    (
        "paper-reference-contact",
        include_str!("../presets/paper-reference-contact.ron"),
    ),
    (
        "fig2-power-law",
        include_str!("../presets/fig2-power-law.ron"),
    ),
    (
        "fig4a-profiles",
        include_str!("../presets/fig4a-profiles.ron"),
    ),
    (
        "fig4b-max-height",
        include_str!("../presets/fig4b-max-height.ron"),
    ),
    (
        "fig4c-shear-modulus",
        include_str!("../presets/fig4c-shear-modulus.ron"),
    ),
    (
        "fig4d-poisson",
        include_str!("../presets/fig4d-poisson.ron"),
    ),
    ("fig4-seeds", include_str!("../presets/fig4-seeds.ron")),
    (
        "fig5-single-spring",
        include_str!("../presets/fig5-single-spring.ron"),
    ),
    ("fig7-winkler", include_str!("../presets/fig7-winkler.ron")),
    (
        "stiff-gravel-road",
        include_str!("../presets/stiff-gravel-road.ron"),
    ),
    (
        "soft-wet-clay",
        include_str!("../presets/soft-wet-clay.ron"),
    ),
    (
        "full-vibrator-reference",
        include_str!("../presets/full-vibrator-reference.ron"),
    ),
    (
        "fig8-field-spectra",
        include_str!("../presets/fig8-field-spectra.ron"),
    ),
    (
        "fig11-signature",
        include_str!("../presets/fig11-signature.ron"),
    ),
];

/// Where a preset comes from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum PresetOrigin {
    /// Shipped with vibrocontact (read-only).
    Shipped,
    /// A file in the user's preset folder.
    User(PathBuf),
}

/// A preset in a listing.
#[derive(Debug, Clone, PartialEq)]
pub struct PresetEntry {
    /// Name (file stem).
    pub name: String,
    /// Shipped or user.
    pub origin: PresetOrigin,
    /// The description, or the error if the file does not load.
    pub description: std::result::Result<String, String>,
}

/// The user's preset folder (not created until a preset is saved).
pub fn user_preset_dir() -> Option<PathBuf> {
    if let Some(dir) = std::env::var_os("VIBROCONTACT_PRESET_DIR") {
        return Some(PathBuf::from(dir));
    }
    directories::ProjectDirs::from("", "", "vibrocontact").map(|d| d.config_dir().join("presets"))
}

/// A shipped preset by name.
pub fn shipped(name: &str) -> Option<Scenario> {
    SHIPPED
        .iter()
        .find(|(n, _)| *n == name)
        .and_then(|(n, text)| Scenario::from_ron(text, Path::new(&format!("presets/{n}.ron"))).ok())
}

/// Every shipped and user preset, shipped first, each group sorted by name.
pub fn list() -> Vec<PresetEntry> {
    let mut entries: Vec<PresetEntry> = SHIPPED
        .iter()
        .map(|(name, text)| PresetEntry {
            name: name.to_string(),
            origin: PresetOrigin::Shipped,
            description: Scenario::from_ron(text, Path::new(&format!("presets/{name}.ron")))
                .map(|s| s.description)
                .map_err(|e| e.to_string()),
        })
        .collect();
    if let Some(dir) = user_preset_dir()
        && let Ok(read) = std::fs::read_dir(&dir)
    {
        let mut user: Vec<PresetEntry> = read
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().and_then(|e| e.to_str()) == Some("ron"))
            .map(|path| PresetEntry {
                name: path
                    .file_stem()
                    .map(|s| s.to_string_lossy().into_owned())
                    .unwrap_or_default(),
                description: Scenario::load(&path)
                    .map(|s| s.description)
                    .map_err(|e| e.to_string()),
                origin: PresetOrigin::User(path),
            })
            .collect();
        user.sort_by(|a, b| a.name.cmp(&b.name));
        entries.extend(user);
    }
    entries
}

/// A preset's RON text and where it was found.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PresetSource {
    /// The RON text.
    pub text: String,
    /// The file (for a shipped preset, its path in the source tree: `presets/NAME.ron`).
    pub path: PathBuf,
    /// Whether it is a shipped preset (compiled in).
    pub shipped: bool,
}

/// Whether `name_or_path` names a file rather than a preset: it has a `/` or ends in `.ron`.
fn is_path(name_or_path: &str) -> bool {
    name_or_path.contains(std::path::MAIN_SEPARATOR) || name_or_path.ends_with(".ron")
}

/// The text of a preset given as a path (anything with a `/` or ending in `.ron`) or as a
/// name: a user preset first, then a shipped one.
pub fn source(name_or_path: &str) -> Result<PresetSource> {
    let as_path = Path::new(name_or_path);
    let from_file = |path: PathBuf| {
        let text = std::fs::read_to_string(&path).map_err(|e| Error::io(&path, e))?;
        Ok(PresetSource {
            text,
            path,
            shipped: false,
        })
    };
    if is_path(name_or_path) {
        return from_file(as_path.to_path_buf());
    }
    if let Some(dir) = user_preset_dir() {
        let path = dir.join(format!("{name_or_path}.ron"));
        if path.exists() {
            return from_file(path);
        }
    }
    match SHIPPED.iter().find(|(n, _)| *n == name_or_path) {
        Some((n, text)) => Ok(PresetSource {
            text: text.to_string(),
            path: PathBuf::from(format!("presets/{n}.ron")),
            shipped: true,
        }),
        None => Err(Error::file(
            as_path,
            format!(
                "no such preset; shipped presets are {}",
                SHIPPED
                    .iter()
                    .map(|(n, _)| *n)
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        )),
    }
}

/// Load a preset given as a path (anything with a `/` or ending in `.ron`) or as a name: a
/// user preset first, then a shipped one.
pub fn load(name_or_path: &str) -> Result<Scenario> {
    let source = source(name_or_path)?;
    if source.shipped {
        Scenario::from_ron(&source.text, &source.path)
    } else {
        Scenario::from_file_text(&source.text, &source.path)
    }
}

/// The scenario a command starts from: the preset given (name or path, as [`load`]) or, without
/// one, the shipped paper-reference scenario.
pub fn load_or_default(name_or_path: Option<&str>) -> Result<Scenario> {
    match name_or_path {
        Some(name_or_path) => load(name_or_path),
        None => Ok(Scenario::paper_reference()),
    }
}

/// A preset name a user may save under: letters, digits, `-`, `_`, `.`, not empty.
pub fn validate_name(name: &str) -> Result<()> {
    let ok = !name.is_empty()
        && name.len() <= 64
        && !name.starts_with('.')
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_.".contains(c));
    if ok {
        Ok(())
    } else {
        Err(Error::invalid(
            "preset name",
            format!("'{name}'"),
            "1 to 64 letters, digits, '-', '_' or '.', not starting with '.'",
        ))
    }
}

/// The path a user preset of this name is saved to.
pub fn user_preset_path(name: &str) -> Result<PathBuf> {
    validate_name(name)?;
    let dir = user_preset_dir()
        .ok_or_else(|| Error::invalid("preset folder", "none", "a home or configuration folder"))?;
    Ok(dir.join(format!("{name}.ron")))
}

/// Save `scenario` as user preset `name`, atomically. Shipped names are refused; an existing
/// user preset is replaced only with `overwrite`.
pub fn save(scenario: &Scenario, name: &str, overwrite: Overwrite) -> Result<PathBuf> {
    scenario.validate()?;
    if SHIPPED.iter().any(|(n, _)| *n == name) {
        return Err(Error::invalid(
            "preset name",
            format!("'{name}'"),
            "a name that is not a shipped preset (shipped presets are never overwritten)",
        ));
    }
    let path = user_preset_path(name)?;
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    }
    let mut named = scenario.clone();
    named.name = name.to_string();
    let text = named.to_ron();
    write_atomically(&path, overwrite, |w: &mut dyn Write| {
        w.write_all(text.as_bytes())
    })?;
    Ok(path)
}
