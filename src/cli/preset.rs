//! `vibrocontact preset list | show NAME [--set KEY=VALUE…] | check FILE…`: the shipped and
//! user presets.

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::{Result, bail};
use clap::{Args, Subcommand};
use vibrocontact::presets::{self, PresetOrigin};
use vibrocontact::scenario::{Scenario, VariantValue};

/// Options of `vibrocontact preset`.
#[derive(Debug, Args)]
pub struct PresetArgs {
    #[command(subcommand)]
    command: PresetCommand,
}

#[derive(Debug, Subcommand)]
enum PresetCommand {
    /// List the shipped presets and those in the user preset folder (or VIBROCONTACT_PRESET_DIR)
    List,
    /// Print a preset's RON text, or with --set a new preset derived from it
    Show {
        /// A shipped or saved preset's name, or a .ron file
        #[arg(value_name = "NAME|FILE")]
        name: String,
        /// Set a parameter as a preset's variant does: a parameter key (an unknown one lists
        /// them all), a number in the SI unit the key names or a choice name, or
        /// drive_levels_pct=10,50,90; repeatable. The result is validated and printed as RON
        #[arg(long = "set", value_name = "KEY=VALUE", value_parser = key_value)]
        set: Vec<(String, VariantValue)>,
    },
    /// Validate preset files (or names) and print every error found; fails if any does
    Check {
        /// .ron files, or names of shipped or saved presets
        #[arg(value_name = "FILE", required = true)]
        files: Vec<String>,
    },
}

/// Longest description shown by `list`, in characters.
const LIST_DESCRIPTION_CHARS: usize = 96;

/// Run `vibrocontact preset`.
pub fn run(args: &PresetArgs) -> Result<()> {
    match &args.command {
        PresetCommand::List => list(),
        PresetCommand::Show { name, set } if set.is_empty() => {
            print!("{}", presets::source(name)?.text);
            Ok(())
        }
        PresetCommand::Show { name, set } => show_derived(name, set),
        PresetCommand::Check { files } => check(files),
    }
}

/// A `KEY=VALUE` override: the value a number where it reads as one, else text.
fn key_value(text: &str) -> std::result::Result<(String, VariantValue), String> {
    let (key, value) = text
        .split_once('=')
        .ok_or_else(|| format!("'{text}' is not KEY=VALUE"))?;
    let value = value.trim();
    let value = match value.parse::<f64>() {
        Ok(number) => VariantValue::Number(number),
        Err(_) => VariantValue::Text(value.to_string()),
    };
    Ok((key.trim().to_string(), value))
}

/// Print the preset `name` with the overrides `set` applied, validated, as RON.
fn show_derived(name: &str, set: &[(String, VariantValue)]) -> Result<()> {
    let source = presets::source(name)?;
    let base = Scenario::from_file_text(&source.text, &source.path)?;
    let set: BTreeMap<String, VariantValue> = set.iter().cloned().collect();
    print!("{}", base.with_overrides("--set", &set)?.to_ron());
    Ok(())
}

/// The first line of `text`, cut at a word boundary to at most `max` characters.
fn first_line(text: &str, max: usize) -> String {
    let line = text.lines().next().unwrap_or("").trim();
    if line.chars().count() <= max {
        return line.to_string();
    }
    let cut: String = line.chars().take(max - 3).collect();
    let at_word = cut.rfind(' ').map_or(cut.as_str(), |k| &cut[..k]);
    format!("{}...", at_word.trim_end_matches([',', ';', ':']))
}

fn list() -> Result<()> {
    let entries = presets::list();
    let width = entries
        .iter()
        .map(|e| e.name.len())
        .max()
        .unwrap_or(4)
        .max(4);
    println!("{:<width$}  {:<7}  DESCRIPTION", "NAME", "ORIGIN");
    for entry in &entries {
        let origin = match entry.origin {
            PresetOrigin::Shipped => "shipped",
            PresetOrigin::User(_) => "user",
        };
        let description = match &entry.description {
            Ok(text) => first_line(text, LIST_DESCRIPTION_CHARS),
            Err(e) => format!("INVALID: {}", first_line(e, LIST_DESCRIPTION_CHARS)),
        };
        println!("{:<width$}  {origin:<7}  {description}", entry.name);
    }
    match presets::user_preset_dir() {
        Some(dir) => println!("\nuser presets are read from {}", dir.display()),
        None => println!("\nno user preset folder (no home or configuration folder)"),
    }
    Ok(())
}

/// Check one preset; prints its result and returns whether it is valid.
fn check_one(name_or_path: &str) -> bool {
    let source = match presets::source(name_or_path) {
        Ok(source) => source,
        Err(e) => {
            eprintln!("{e}");
            return false;
        }
    };
    match Scenario::check_ron(&source.text, Path::new(&source.path)) {
        Ok(scenario) => {
            println!(
                "{}: ok ({} variant{})",
                source.path.display(),
                scenario.variants.len(),
                if scenario.variants.len() == 1 {
                    ""
                } else {
                    "s"
                }
            );
            true
        }
        Err(errors) => {
            for e in errors {
                eprintln!("{e}");
            }
            false
        }
    }
}

fn check(files: &[String]) -> Result<()> {
    let failed = files.iter().filter(|f| !check_one(f)).count();
    if failed > 0 {
        bail!("{failed} of {} preset(s) failed the check", files.len());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::first_line;

    #[test]
    fn descriptions_are_cut_at_a_word() {
        assert_eq!(first_line("short\nsecond", 20), "short");
        assert_eq!(first_line("one two three four", 12), "one two...");
        assert_eq!(first_line("alpha, beta gamma", 14), "alpha...");
    }
}
