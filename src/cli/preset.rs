//! `vibrocontact preset list | show NAME | check FILE…`: the shipped and user presets.

use std::path::Path;

use anyhow::{Result, bail};
use clap::{Args, Subcommand};
use vibrocontact::presets::{self, PresetOrigin};
use vibrocontact::scenario::Scenario;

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
    /// Print a preset's RON text
    Show {
        /// A shipped or saved preset's name, or a .ron file
        #[arg(value_name = "NAME|FILE")]
        name: String,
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
        PresetCommand::Show { name } => {
            print!("{}", presets::source(name)?.text);
            Ok(())
        }
        PresetCommand::Check { files } => check(files),
    }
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
