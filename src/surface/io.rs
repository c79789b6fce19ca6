//! Height maps from and to files: `.npy` (float64 or float32, C or Fortran order, metres, shape
//! rows × cols) and CSV (a grid of comma-separated numbers, `#` starts a comment line).

use std::io::Write;
use std::path::Path;

use super::Surface;
use crate::atomic_file::{Overwrite, write_atomically};
use crate::csv_cells::{csv_error, parse_number_cell, reader_builder};
use crate::error::{Error, Result};

/// The largest surface accepted from a file, in cells (about 50 million: 400 MB of heights).
pub const MAX_IMPORT_CELLS: usize = 50_000_000;

/// The two height-map formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SurfaceFormat {
    /// NumPy `.npy`: float64 or float32, 2-D, C or Fortran order.
    Npy,
    /// Comma-separated grid of numbers, `#` comment lines.
    Csv,
}

/// Largest surface file read, in bytes: room for [`MAX_IMPORT_CELLS`] values as CSV text.
pub const MAX_IMPORT_FILE_BYTES: u64 = MAX_IMPORT_CELLS as u64 * 32;

/// The format a file name asks for, by extension (`.npy`, `.csv` or `.txt`).
pub fn format_of(path: &Path) -> Result<SurfaceFormat> {
    match extension(path).as_deref() {
        Some("npy") => Ok(SurfaceFormat::Npy),
        Some("csv") | Some("txt") => Ok(SurfaceFormat::Csv),
        _ => Err(Error::file(
            path,
            "unknown surface format: expected a .npy or .csv file",
        )),
    }
}

/// The size of a surface file in bytes, refused beyond [`MAX_IMPORT_FILE_BYTES`] before it is
/// read.
pub fn surface_file_size(path: &Path) -> Result<u64> {
    let size = std::fs::metadata(path)
        .map_err(|e| Error::io(path, e))?
        .len();
    if size > MAX_IMPORT_FILE_BYTES {
        return Err(Error::file(
            path,
            format!(
                "the file holds {} MiB, more than the {} MiB a surface of at most {MAX_IMPORT_CELLS} cells can take",
                size >> 20,
                MAX_IMPORT_FILE_BYTES >> 20
            ),
        ));
    }
    Ok(size)
}

/// Read a surface from `.npy` or `.csv` (chosen by extension) with the given spacing. Files
/// larger than [`MAX_IMPORT_FILE_BYTES`] are refused before they are read.
pub fn read_surface(path: &Path, spacing_m: f64) -> Result<Surface> {
    let format = format_of(path)?;
    surface_file_size(path)?;
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    parse_surface(&bytes, format, path, spacing_m)
}

/// Parse a height map held in memory; `origin` names it in errors.
pub fn parse_surface(
    bytes: &[u8],
    format: SurfaceFormat,
    origin: &Path,
    spacing_m: f64,
) -> Result<Surface> {
    let (rows, cols, heights) = match format {
        SurfaceFormat::Npy => parse_npy(bytes, origin)?,
        SurfaceFormat::Csv => parse_csv_grid(bytes, origin)?,
    };
    Surface::new(rows, cols, spacing_m, heights).map_err(|e| Error::file(origin, e.to_string()))
}

/// Write a surface to `.npy` (float64, C order) or `.csv`, chosen by extension.
pub fn write_surface(surface: &Surface, path: &Path, overwrite: Overwrite) -> Result<()> {
    match extension(path).as_deref() {
        Some("npy") => write_npy(surface, path, overwrite),
        Some("csv") => write_csv_grid(surface, path, overwrite),
        _ => Err(Error::file(
            path,
            "unknown surface format: expected a .npy or .csv file name",
        )),
    }
}

fn extension(path: &Path) -> Option<String> {
    path.extension()
        .and_then(|e| e.to_str())
        .map(|e| e.to_ascii_lowercase())
}

fn parse_npy(bytes: &[u8], path: &Path) -> Result<(usize, usize, Vec<f64>)> {
    if bytes.is_empty() {
        return Err(Error::file(path, "the file is empty"));
    }
    // The reader allocates the header's stated length before reading it: a damaged length
    // field would ask for up to 4 GiB.
    if bytes.starts_with(NPY_MAGIC) && header_length(bytes) > bytes.len() {
        return Err(Error::file(
            path,
            format!(
                "not a valid .npy file: its header claims {} bytes, the file holds {}",
                header_length(bytes),
                bytes.len()
            ),
        ));
    }
    check_header_nesting(bytes, path)?;
    let npy = npyz::NpyFile::new(bytes)
        .map_err(|e| Error::file(path, format!("not a valid .npy file: {e}")))?;
    let shape = npy.shape().to_vec();
    let (rows, cols) = match shape[..] {
        [r, c] => (r as usize, c as usize),
        _ => {
            return Err(Error::file(
                path,
                format!("array has shape {shape:?}; expected two dimensions (rows, cols)"),
            ));
        }
    };
    check_cell_count(path, rows, cols)?;
    let type_str = match npy.dtype() {
        npyz::DType::Plain(t) => t.to_string(),
        other => {
            return Err(Error::file(
                path,
                format!(
                    "dtype {} is not supported; expected float64 or float32",
                    other.descr()
                ),
            ));
        }
    };
    let item_bytes = match &type_str[1..] {
        "f8" => 8,
        "f4" => 4,
        _ => {
            return Err(Error::file(
                path,
                format!("dtype {type_str} is not supported; expected float64 or float32"),
            ));
        }
    };
    let expected = rows * cols * item_bytes;
    let available = bytes.len().saturating_sub(header_length(bytes));
    if available < expected {
        return Err(Error::file(
            path,
            format!(
                "truncated: shape {rows} x {cols} needs {expected} data bytes, the file holds {available}"
            ),
        ));
    }
    let fortran = npy.order() == npyz::Order::Fortran;
    let values: Vec<f64> = if item_bytes == 8 {
        npy.into_vec::<f64>()
    } else {
        npy.into_vec::<f32>()
            .map(|v| v.into_iter().map(f64::from).collect())
    }
    .map_err(|e| Error::file(path, format!("could not read the data: {e}")))?;
    let values = if fortran {
        (0..rows * cols)
            .map(|k| values[(k % cols) * rows + k / cols])
            .collect()
    } else {
        values
    };
    Ok((rows, cols, values))
}

/// The first bytes of every .npy file.
const NPY_MAGIC: &[u8] = b"\x93NUMPY";

/// Deepest bracket nesting of a .npy header this reader accepts: a header is a dictionary
/// holding a tuple (a structured dtype, refused anyway, nests a little deeper).
const MAX_HEADER_NESTING: usize = 4;

/// Refuse a header whose brackets nest deeper than [`MAX_HEADER_NESTING`]: the header parser
/// backtracks exponentially in the depth (20 levels took 20 s).
fn check_header_nesting(bytes: &[u8], path: &Path) -> Result<()> {
    let start = if bytes.get(6) == Some(&1) { 10 } else { 12 };
    let header = bytes.get(start..header_length(bytes)).unwrap_or_default();
    let (mut depth, mut deepest, mut quote) = (0usize, 0usize, None);
    for &b in header {
        match (quote, b) {
            (Some(q), _) if b == q => quote = None,
            (Some(_), _) => {}
            (None, b'\'' | b'"') => quote = Some(b),
            (None, b'(' | b'[' | b'{') => {
                depth += 1;
                deepest = deepest.max(depth);
            }
            (None, b')' | b']' | b'}') => depth = depth.saturating_sub(1),
            _ => {}
        }
    }
    if deepest > MAX_HEADER_NESTING {
        return Err(Error::file(
            path,
            format!(
                "not a valid .npy file: its header nests {deepest} brackets deep (at most \
                 {MAX_HEADER_NESTING} expected)"
            ),
        ));
    }
    Ok(())
}

/// Length of the .npy magic + header, from the version and header-length fields.
fn header_length(bytes: &[u8]) -> usize {
    match bytes.get(6) {
        Some(1) if bytes.len() >= 10 => 10 + u16::from_le_bytes([bytes[8], bytes[9]]) as usize,
        Some(_) if bytes.len() >= 12 => {
            12 + u32::from_le_bytes([bytes[8], bytes[9], bytes[10], bytes[11]]) as usize
        }
        _ => bytes.len(),
    }
}

fn check_cell_count(path: &Path, rows: usize, cols: usize) -> Result<()> {
    match rows.checked_mul(cols) {
        Some(0) => Err(Error::file(
            path,
            format!("the grid is empty ({rows} x {cols})"),
        )),
        Some(n) if n <= MAX_IMPORT_CELLS => Ok(()),
        _ => Err(Error::file(
            path,
            format!("grid {rows} x {cols} is larger than the {MAX_IMPORT_CELLS} cells accepted"),
        )),
    }
}

fn parse_csv_grid(bytes: &[u8], path: &Path) -> Result<(usize, usize, Vec<f64>)> {
    let mut reader = reader_builder()
        .has_headers(false)
        .flexible(true)
        .from_reader(bytes);
    let mut values = Vec::new();
    let mut cols = 0;
    let mut rows = 0;
    for record in reader.records() {
        let record = record.map_err(|e| csv_error(path, e))?;
        let line = record.position().map_or(rows + 1, |p| p.line() as usize);
        if record.len() == 1 && record[0].is_empty() {
            continue;
        }
        if rows == 0 {
            cols = record.len();
        } else if record.len() != cols {
            return Err(Error::file_at(
                path,
                line,
                None,
                format!("row has {} values; the first row has {cols}", record.len()),
            ));
        }
        for (k, field) in record.iter().enumerate() {
            values.push(parse_number_cell(field, path, line, k + 1, "height_m")?);
        }
        rows += 1;
        check_cell_count_growing(path, rows, cols)?;
    }
    if rows == 0 {
        return Err(Error::file(path, "the file holds no numbers"));
    }
    Ok((rows, cols, values))
}

fn check_cell_count_growing(path: &Path, rows: usize, cols: usize) -> Result<()> {
    if rows.saturating_mul(cols) > MAX_IMPORT_CELLS {
        return Err(Error::file(
            path,
            format!("grid is larger than the {MAX_IMPORT_CELLS} cells accepted"),
        ));
    }
    Ok(())
}

fn write_npy(surface: &Surface, path: &Path, overwrite: Overwrite) -> Result<()> {
    use npyz::WriterBuilder;
    write_atomically(path, overwrite, |w| {
        let mut writer = npyz::WriteOptions::new()
            .default_dtype()
            .shape(&[surface.rows() as u64, surface.cols() as u64])
            .writer(w)
            .begin_nd()?;
        writer.extend(surface.heights_m().iter().copied())?;
        writer.finish()
    })
}

fn write_csv_grid(surface: &Surface, path: &Path, overwrite: Overwrite) -> Result<()> {
    write_atomically(path, overwrite, |w: &mut dyn Write| {
        writeln!(
            w,
            "# heights in m, {} rows x {} columns, spacing {} m",
            surface.rows(),
            surface.cols(),
            surface.spacing_m()
        )?;
        for row in surface.heights_m().chunks(surface.cols()) {
            let line: Vec<String> = row.iter().map(|h| format!("{h:e}")).collect();
            writeln!(w, "{}", line.join(","))?;
        }
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_bad_height_is_named_as_in_every_table() {
        let error = |text: &[u8]| {
            parse_surface(text, SurfaceFormat::Csv, Path::new("h.csv"), 1e-3)
                .unwrap_err()
                .to_string()
        };
        assert_eq!(
            error(b"1,2\n3,inf\n"),
            "h.csv:2:2: height_m: 'inf' is not finite; expected a finite number"
        );
        assert_eq!(
            error(b"# heights\n1,2\n3, x \n"),
            "h.csv:3:2: height_m: 'x' is not a number; expected a finite number"
        );
    }
}
