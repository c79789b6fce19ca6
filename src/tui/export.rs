//! `e`: the visible figures (PNG and SVG) and their data (CSV), written into a new folder.

use std::path::{Path, PathBuf};
use std::time::{SystemTime, UNIX_EPOCH};

use anyhow::{Context, Result, bail};
use vibrocontact::atomic_file::Overwrite;
use vibrocontact::figures::chart::Chart;
use vibrocontact::figures::signature::{SignatureTrace, signature_chart};
use vibrocontact::figures::{Drawable, MapFigure, field_spectra_figures};
use vibrocontact::records::LevelFieldSpectra;
use vibrocontact::scenario::registry::format_number;

use super::app::App;
use super::results::Results;
use super::view::{self, ChartPane};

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

/// A folder for this export inside `parent` that does not exist yet.
fn new_folder(parent: &Path) -> Result<PathBuf> {
    let now = SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    let base = format!("vibrocontact-export-{}", timestamp(now));
    for k in 0..100 {
        let dir = if k == 0 {
            parent.join(&base)
        } else {
            parent.join(format!("{base}-{k}"))
        };
        match std::fs::create_dir(&dir) {
            Ok(()) => return Ok(dir),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
            Err(e) => return Err(e).with_context(|| format!("creating {}", dir.display())),
        }
    }
    bail!(
        "could not find a free folder name next to {}",
        parent.join(base).display()
    )
}

/// The charts the explorer draws, each as its pane draws it (pins, variants and markers
/// included), with the pane it belongs to; panes without results yet are left out.
pub fn charts(app: &App, r: &Results) -> Vec<(ChartPane, Chart)> {
    let mut charts = vec![(ChartPane::Curve, view::curve::chart(app, r))];
    if !r.spectra.is_empty() {
        charts.push((ChartPane::Transfer, view::transfer::chart(app, r)));
        charts.push((ChartPane::Resonance, view::resonance::chart(app, r)));
    }
    if !r.windows.is_empty() {
        charts.push((ChartPane::TimeWindow, view::time_window::chart(app, r)));
    }
    if let Some(chart) = view::forces::chart(app, r) {
        charts.push((ChartPane::Forces, chart));
    }
    charts.extend(view::signature::charts(app, r));
    if let Some(chart) = view::field_spectra::chart(app, r) {
        charts.push((ChartPane::FieldSpectra, chart));
    }
    charts
}

/// Write every figure the results hold into a new folder inside `parent`; returns the folder.
pub fn export(app: &App, parent: &Path) -> Result<PathBuf> {
    let Some(r) = &app.results else {
        bail!("nothing to export yet: wait for the first result");
    };
    let dir = new_folder(parent)?;
    let o = Overwrite::Refuse;
    for (pane, chart) in charts(app, r) {
        chart.to_figure().write_all(&dir, pane.stem(), o)?;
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
    field_figures(app, r, &dir)?;
    std::fs::write(dir.join("scenario.ron"), app.scenario.to_ron())
        .with_context(|| format!("writing {}", dir.display()))?;
    Ok(dir)
}

/// Fig. 11a, 11b and Fig. 8 over every level, as `vibrocontact sweep --signature-figures` and
/// `analyze` draw them, when the results hold them.
fn field_figures(app: &App, r: &Results, dir: &Path) -> Result<()> {
    let o = Overwrite::Refuse;
    let name = &app.scenario.name;
    if let Some(s) = &r.signatures {
        for (stem, trace) in [
            ("fig11a-signature-weighted-sum", SignatureTrace::WeightedSum),
            ("fig11b-signature-geophone", SignatureTrace::Geophone),
        ] {
            signature_chart(name, &s.levels, trace)
                .to_figure()
                .write_all(dir, stem, o)?;
        }
    }
    if !r.field_spectra.is_empty() {
        let spectra: Vec<LevelFieldSpectra> =
            r.field_spectra.iter().map(|l| l.spectra.clone()).collect();
        for (stem, figure) in field_spectra_figures(&spectra, &format!("model, {name}")) {
            figure.write_all(dir, &stem, o)?;
        }
    }
    Ok(())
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
