//! `e`: the visible figures (PNG and SVG) and their data (CSV), written into a new folder.

use std::path::PathBuf;
use std::time::{SystemTime, UNIX_EPOCH};

use anyhow::{Context, Result, bail};
use vibrocontact::atomic_file::Overwrite;
use vibrocontact::figures::{Emphasis, Figure, FigureSeries, MapFigure};
use vibrocontact::scenario::registry::format_number;

use super::app::App;
use super::results::Results;

/// UTC date and time `YYYYMMDD-HHMMSS` of a Unix time (civil-from-days, H. Hinnant).
fn timestamp(unix_s: u64) -> String {
    let days = (unix_s / 86_400) as i64;
    let secs = unix_s % 86_400;
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!(
        "{year:04}{month:02}{day:02}-{:02}{:02}{:02}",
        secs / 3600,
        secs / 60 % 60,
        secs % 60
    )
}

/// A folder for this export that does not exist yet.
fn new_folder() -> Result<PathBuf> {
    let now = SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    let base = PathBuf::from(format!("vibrocontact-export-{}", timestamp(now)));
    for k in 0..100 {
        let dir = if k == 0 {
            base.clone()
        } else {
            PathBuf::from(format!("{}-{k}", base.display()))
        };
        match std::fs::create_dir(&dir) {
            Ok(()) => return Ok(dir),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
            Err(e) => return Err(e).with_context(|| format!("creating {}", dir.display())),
        }
    }
    bail!(
        "could not find a free folder name next to {}",
        base.display()
    )
}

fn curve_figure(app: &App, r: &Results) -> Figure {
    let mut series: Vec<FigureSeries> = app
        .pins
        .iter()
        .map(|p| {
            FigureSeries::line(format!("pinned: {}", p.label), p.results.curve.clone(), 7)
                .with_emphasis(Emphasis::Faded)
        })
        .collect();
    series.push(FigureSeries::line("flat plate", r.flat.clone(), 5));
    if let Some(fit) = &r.fit {
        series.push(FigureSeries::line("Winkler fit", fit.clone(), 3));
    }
    series.push(
        FigureSeries::line("contact curve", r.curve.clone(), 0).with_emphasis(Emphasis::Highlight),
    );
    Figure {
        title: format!("Force-displacement ({})", r.curve_resolution.label()),
        x_label: "displacement (mm)".into(),
        y_label: "force (kN)".into(),
        log_y: false,
        series,
    }
}

fn transfer_figure(app: &App, r: &Results) -> Figure {
    let selected = app.selected_level_pct();
    let series = r
        .spectra
        .iter()
        .enumerate()
        .map(|(k, s)| {
            let points = if app.show_phase {
                s.phase_deg.clone()
            } else {
                s.log_amplitude
                    .iter()
                    .map(|&(f, a)| (f, 10f64.powf(a)))
                    .collect()
            };
            let line = FigureSeries::line(format!("{} %", format_number(s.level_pct)), points, k);
            if (s.level_pct - selected).abs() < 1e-9 {
                line.with_emphasis(Emphasis::Highlight)
            } else {
                line
            }
        })
        .collect();
    Figure {
        title: "Transfer driving force -> plate displacement".into(),
        x_label: "frequency (Hz)".into(),
        y_label: if app.show_phase {
            "phase (deg)".into()
        } else {
            "|H| (m/N)".into()
        },
        log_y: !app.show_phase,
        series,
    }
}

fn resonance_figure(r: &Results) -> Figure {
    let points: Vec<(f64, f64)> = r
        .spectra
        .iter()
        .filter_map(|s| Some((s.level_pct, s.resonance_hz?)))
        .collect();
    Figure {
        title: "Resonance frequency vs drive level".into(),
        x_label: "drive level (%)".into(),
        y_label: "resonance (Hz)".into(),
        log_y: false,
        series: vec![
            FigureSeries::line("resonance", points.clone(), 0),
            FigureSeries::points("", points, 0),
        ],
    }
}

fn window_figure(r: &Results) -> Figure {
    Figure {
        title: format!(
            "Base-plate acceleration / drive level from t = {} s",
            format_number(r.window_start_s)
        ),
        x_label: "time (s)".into(),
        y_label: "acceleration / level (m/s2)".into(),
        log_y: false,
        series: r
            .windows
            .iter()
            .enumerate()
            .map(|(k, w)| {
                FigureSeries::line(
                    format!("{} %", format_number(w.level_pct)),
                    w.points.clone(),
                    k,
                )
            })
            .collect(),
    }
}

/// Write every figure the results hold; returns the folder.
pub fn export(app: &App) -> Result<PathBuf> {
    let Some(r) = &app.results else {
        bail!("nothing to export yet: wait for the first result");
    };
    let dir = new_folder()?;
    let o = Overwrite::Refuse;
    curve_figure(app, r).write_all(&dir, "force-displacement", o)?;
    if !r.spectra.is_empty() {
        transfer_figure(app, r).write_all(&dir, "transfer", o)?;
        resonance_figure(r).write_all(&dir, "resonance-vs-drive-level", o)?;
    }
    if !r.windows.is_empty() {
        window_figure(r).write_all(&dir, "time-window", o)?;
    }
    if let Some(map) = &r.contact_map {
        let spacing_mm = match r.curve_resolution {
            super::results::Resolution::Preview { spacing_mm }
            | super::results::Resolution::Full { spacing_mm } => spacing_mm,
        };
        let figure = |title: String, label: &str, values: &Vec<f64>| MapFigure {
            title,
            value_label: label.to_string(),
            rows: map.rows,
            cols: map.cols,
            spacing_mm,
            values: values.clone(),
        };
        figure("Surface heights".into(), "height (mm)", &map.heights_mm).write_all(
            &dir,
            "surface-heights",
            o,
        )?;
        figure(
            format!("Contact pressure at {} kN", format_number(map.load_kn)),
            "pressure (MPa)",
            &map.pressure_mpa,
        )
        .write_all(&dir, "contact-pressure", o)?;
    }
    std::fs::write(dir.join("scenario.ron"), app.scenario.to_ron())
        .with_context(|| format!("writing {}", dir.display()))?;
    Ok(dir)
}

#[cfg(test)]
mod tests {
    use super::timestamp;

    #[test]
    fn timestamps_are_utc_calendar_dates() {
        assert_eq!(timestamp(0), "19700101-000000");
        assert_eq!(timestamp(1_797_206_400 + 3_723), "20261214-010203");
    }
}
