//! CSV files of the dynamics stage: an external force–displacement curve
//! (`displacement_m,force_n[,contact_fraction]`) and a Winkler unit set
//! (`gap_m,k_contact_n_per_m,k_ground_n_per_m,c_ground_ns_per_m,mass_kg`). Errors name the
//! file, the line and the column.

use std::io::Write;
use std::path::Path;

use super::winkler::Unit;
use crate::contact::ForceDisplacement;
use crate::csv_cells::{csv_error, header_line, parse_number_cell, reader_builder};
use crate::error::{Error, Result};

/// Header of a curve file (the third column is optional).
pub const CURVE_COLUMNS: [&str; 3] = ["displacement_m", "force_n", "contact_fraction"];
/// Header of a unit-set file, in the order written.
pub const UNIT_COLUMNS: [&str; 5] = [
    "gap_m",
    "k_contact_n_per_m",
    "k_ground_n_per_m",
    "c_ground_ns_per_m",
    "mass_kg",
];

/// Numbers of a CSV file by named column, with the file line of every row.
struct Table {
    columns: Vec<Option<Vec<f64>>>,
    lines: Vec<usize>,
}

impl Table {
    fn column(&self, k: usize) -> &[f64] {
        self.columns[k].as_deref().unwrap_or(&[])
    }
}

/// Read a CSV with a header naming `required` columns (any order) and perhaps some of
/// `optional`; every other column, blank field or non-finite number is an error.
fn read_table(path: &Path, required: &[&str], optional: &[&str]) -> Result<Table> {
    let csv_error = |e| csv_error(path, e);
    let mut reader = reader_builder().from_path(path).map_err(csv_error)?;
    let header = reader.headers().map_err(csv_error)?.clone();
    let header_line = std::fs::File::open(path).map_or(1, header_line);
    let known: Vec<&str> = required.iter().chain(optional).copied().collect();
    let mut slot = Vec::with_capacity(header.len());
    for (k, name) in header.iter().enumerate() {
        match known.iter().position(|&c| c == name) {
            Some(c) if !slot.contains(&c) => slot.push(c),
            _ => {
                return Err(Error::file_at(
                    path,
                    header_line,
                    Some(k + 1),
                    format!(
                        "unexpected column '{name}'; the header must be {}",
                        header_form(required, optional)
                    ),
                ));
            }
        }
    }
    for (c, name) in required.iter().enumerate() {
        if !slot.contains(&c) {
            return Err(Error::file_at(
                path,
                header_line,
                None,
                format!(
                    "missing column '{name}'; the header must be {}",
                    header_form(required, optional)
                ),
            ));
        }
    }
    let mut columns: Vec<Option<Vec<f64>>> = (0..known.len())
        .map(|c| slot.contains(&c).then(Vec::new))
        .collect();
    let mut lines = Vec::new();
    for record in reader.records() {
        let record = record.map_err(csv_error)?;
        let line = record.position().map_or(0, |p| p.line() as usize);
        for (k, field) in record.iter().enumerate() {
            let value = parse_number_cell(field, path, line, k + 1, known[slot[k]])?;
            if let Some(values) = &mut columns[slot[k]] {
                values.push(value);
            }
        }
        lines.push(line);
    }
    Ok(Table { columns, lines })
}

fn header_form(required: &[&str], optional: &[&str]) -> String {
    let mut form = required.join(",");
    for name in optional {
        form.push_str(&format!("[,{name}]"));
    }
    form
}

/// Read an external force–displacement curve: at least 3 points, displacement ≥ 0 strictly
/// increasing, force ≥ 0 never falling, contact fraction (if given) in [0, 1].
pub fn read_curve_csv(path: &Path) -> Result<ForceDisplacement> {
    let table = read_table(path, &CURVE_COLUMNS[..2], &CURVE_COLUMNS[2..])?;
    let (d, f, c) = (table.column(0), table.column(1), table.column(2));
    if d.len() < 3 {
        return Err(Error::file(
            path,
            format!("{} points; a curve needs at least 3", d.len()),
        ));
    }
    for k in 0..d.len() {
        let at = |column: usize, message: String| {
            Error::file_at(path, table.lines[k], Some(column), message)
        };
        if d[k] < 0.0 {
            return Err(at(1, format!("displacement_m = {} is negative", d[k])));
        }
        if f[k] < 0.0 {
            return Err(at(2, format!("force_n = {} is negative", f[k])));
        }
        if k > 0 && d[k] <= d[k - 1] {
            return Err(at(
                1,
                format!(
                    "displacement_m = {} does not increase (previous {}); the curve must be monotone",
                    d[k],
                    d[k - 1]
                ),
            ));
        }
        if k > 0 && f[k] < f[k - 1] {
            return Err(at(
                2,
                format!(
                    "force_n = {} falls (previous {}); the curve must be monotone",
                    f[k],
                    f[k - 1]
                ),
            ));
        }
        if let Some(&ck) = c.get(k)
            && !(0.0..=1.0).contains(&ck)
        {
            return Err(at(3, format!("contact_fraction = {ck} is outside [0, 1]")));
        }
    }
    ForceDisplacement::new(d.to_vec(), f.to_vec(), c.to_vec())
        .map_err(|e| Error::file(path, e.to_string()))
}

/// Read a unit set: every column of [`UNIT_COLUMNS`], gaps and damping ≥ 0, stiffnesses and
/// masses > 0, at least one unit.
pub fn read_units_csv(path: &Path) -> Result<Vec<Unit>> {
    let table = read_table(path, &UNIT_COLUMNS, &[])?;
    let units: Vec<Unit> = (0..table.lines.len())
        .map(|k| Unit {
            gap_m: table.column(0)[k],
            k_contact_n_per_m: table.column(1)[k],
            k_ground_n_per_m: table.column(2)[k],
            c_ground_ns_per_m: table.column(3)[k],
            mass_kg: table.column(4)[k],
        })
        .collect();
    if units.is_empty() {
        return Err(Error::file(path, "no units; a unit set needs at least one"));
    }
    for (k, unit) in units.iter().enumerate() {
        unit.validate("unit")
            .map_err(|e| Error::file_at(path, table.lines[k], None, e.to_string()))?;
    }
    Ok(units)
}

/// Write a unit set with the [`UNIT_COLUMNS`] header; numbers in the shortest form that reads
/// back to the same f64, so a written set reproduces a run exactly.
pub fn write_units_csv(w: &mut dyn Write, units: &[Unit]) -> std::io::Result<()> {
    writeln!(w, "{}", UNIT_COLUMNS.join(","))?;
    for u in units {
        writeln!(
            w,
            "{:e},{:e},{:e},{:e},{:e}",
            u.gap_m, u.k_contact_n_per_m, u.k_ground_n_per_m, u.c_ground_ns_per_m, u.mass_kg
        )?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn file(text: &str) -> (tempfile::TempDir, std::path::PathBuf) {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("f.csv");
        std::fs::write(&path, text).unwrap();
        (dir, path)
    }

    #[test]
    fn units_round_trip_exactly() {
        let units = vec![Unit {
            gap_m: 1.0 / 3.0 * 1e-4,
            k_contact_n_per_m: 4.1e7 + 0.1,
            k_ground_n_per_m: std::f64::consts::PI * 1e7,
            c_ground_ns_per_m: 1234.5678901234,
            mass_kg: 2200.0 / 49.0,
        }];
        let mut text = Vec::new();
        write_units_csv(&mut text, &units).unwrap();
        let (_dir, path) = file(std::str::from_utf8(&text).unwrap());
        assert_eq!(read_units_csv(&path).unwrap(), units);
    }

    #[test]
    fn curve_errors_name_line_and_column() {
        let (_d, p) = file("displacement_m,force_n\n0,0\n1e-3,5e4\n0.5e-3,6e4\n");
        let err = read_curve_csv(&p).unwrap_err().to_string();
        assert!(
            err.contains("f.csv:4:1") && err.contains("monotone"),
            "{err}"
        );
        let (_d, p) = file("displacement_m,force\n0,0\n");
        let err = read_curve_csv(&p).unwrap_err().to_string();
        assert!(
            err.contains(":1:2") && err.contains("unexpected column 'force'"),
            "{err}"
        );
        let (_d, p) = file("# measured 2026-12-14\n\n# plate 3\ndisplacement_m,force\n0,0\n");
        let err = read_curve_csv(&p).unwrap_err().to_string();
        assert!(
            err.contains("f.csv:4:2"),
            "the header follows comments: {err}"
        );
        let (_d, p) = file("displacement_m,force_n\n0,0\n1e-3,1e5\n");
        assert!(
            read_curve_csv(&p)
                .unwrap_err()
                .to_string()
                .contains("at least 3")
        );
        let (_d, p) =
            file("displacement_m,force_n,contact_fraction\n0,0,0\n1e-3,1e5,0.5\n2e-3,3e5,1.5\n");
        assert!(
            read_curve_csv(&p)
                .unwrap_err()
                .to_string()
                .contains("f.csv:4:3")
        );
    }

    #[test]
    fn a_header_after_an_indented_comment_is_named_at_its_own_line() {
        // Only a line that starts with '#' is a comment: the csv crate reads "  # note" as the
        // header, so the error is at line 1 (a header finder that trimmed first said line 2).
        let (_d, p) = file("  # note\ndisplacement_m,force_n\n0,0\n");
        let err = read_curve_csv(&p).unwrap_err().to_string();
        assert!(
            err.contains("f.csv:1:1: unexpected column '# note'"),
            "{err}"
        );
    }

    #[test]
    fn a_short_row_and_a_bad_cell_are_named_as_in_every_table() {
        let (_d, p) = file("displacement_m,force_n\n0,0\n1e-3\n");
        let err = read_curve_csv(&p).unwrap_err().to_string();
        assert!(
            err.contains("f.csv:3: 1 fields where the header has 2"),
            "{err}"
        );
        let (_d, p) = file("displacement_m,force_n\n0,0\n1e-3,lots\n");
        let err = read_curve_csv(&p).unwrap_err().to_string();
        assert_eq!(
            err,
            format!(
                "{}:3:2: force_n: 'lots' is not a number; expected a finite number",
                p.display()
            )
        );
    }

    #[test]
    fn unit_errors_name_line_and_field() {
        let header = UNIT_COLUMNS.join(",");
        let (_d, p) = file(&format!("{header}\n0,1e7,1e7,0,40\n1e-4,1e7,-1e7,0,40\n"));
        let err = read_units_csv(&p).unwrap_err().to_string();
        assert!(
            err.contains("f.csv:3") && err.contains("k_ground_n_per_m"),
            "{err}"
        );
        let (_d, p) = file("gap_m,k_contact_n_per_m,k_ground_n_per_m,mass_kg\n0,1,1,1\n");
        let err = read_units_csv(&p).unwrap_err().to_string();
        assert!(err.contains("missing column 'c_ground_ns_per_m'"), "{err}");
        let (_d, p) = file(&format!("{header}\n0,1e7,1e7,0,inf\n"));
        assert!(
            read_units_csv(&p)
                .unwrap_err()
                .to_string()
                .contains("not finite")
        );
    }
}
