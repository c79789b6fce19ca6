//! The CSV dialect of every table the project reads (force–displacement curves, Winkler unit
//! sets, field records, height maps): fields trimmed, `#` lines are comments. One parser turns a
//! cell into a number, with one form of error for all of them:
//! `file:line:column: what: 'text' is not a number; expected a finite number`.

use std::io::{BufRead, BufReader, Read};
use std::path::Path;

use crate::error::{Error, Result, number_text};

/// A CSV reader of the project's dialect: fields trimmed, `#` lines skipped as comments.
pub fn reader_builder() -> csv::ReaderBuilder {
    let mut builder = csv::ReaderBuilder::new();
    builder.trim(csv::Trim::All).comment(Some(b'#'));
    builder
}

/// The finite number in the cell `text` at 1-based `line` and `column` of `file`; `what` names
/// the quantity in the error.
pub fn parse_number_cell(
    text: &str,
    file: &Path,
    line: usize,
    column: usize,
    what: &str,
) -> Result<f64> {
    parse_number_cell_within(text, file, line, column, what, f64::MAX)
}

/// As [`parse_number_cell`], with a magnitude of at most `largest`.
pub fn parse_number_cell_within(
    text: &str,
    file: &Path,
    line: usize,
    column: usize,
    what: &str,
    largest: f64,
) -> Result<f64> {
    let refuse = |fault: &str| {
        let expected = if largest < f64::MAX {
            format!(
                "a finite number of magnitude at most {}",
                number_text(largest)
            )
        } else {
            "a finite number".to_string()
        };
        Err(Error::file_at(
            file,
            line,
            Some(column),
            format!("{what}: '{text}' is {fault}; expected {expected}"),
        ))
    };
    match text.parse::<f64>() {
        Err(_) => refuse("not a number"),
        Ok(value) if !value.is_finite() => refuse("not finite"),
        Ok(value) if value.abs() > largest => refuse("out of range"),
        Ok(value) => Ok(value),
    }
}

/// The 1-based line of a table's header: its first line that is neither blank nor a `#`
/// comment (the csv crate counts a header that follows comments as line 1).
pub fn header_line(text: impl Read) -> usize {
    BufReader::new(text)
        .split(b'\n')
        .map_while(std::io::Result::ok)
        .position(|line| !(line.iter().all(u8::is_ascii_whitespace) || line.first() == Some(&b'#')))
        .map_or(1, |k| k + 1)
}

/// A csv crate error on `path`, at its line when the crate knows it; a row of the wrong length
/// says how many fields it has and how many the header has.
pub fn csv_error(path: &Path, e: csv::Error) -> Error {
    match (e.kind(), e.position()) {
        (
            csv::ErrorKind::UnequalLengths {
                expected_len, len, ..
            },
            Some(p),
        ) => Error::file_at(
            path,
            p.line() as usize,
            None,
            format!("{len} fields where the header has {expected_len}"),
        ),
        (_, Some(p)) => Error::file_at(path, p.line() as usize, None, e.to_string()),
        _ => Error::file(path, e.to_string()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn message(text: &str, largest: f64) -> String {
        parse_number_cell_within(text, Path::new("t.csv"), 7, 3, "force_n", largest)
            .unwrap_err()
            .to_string()
    }

    #[test]
    fn a_cell_error_names_file_line_column_text_and_expectation() {
        assert_eq!(
            message("abc", f64::MAX),
            "t.csv:7:3: force_n: 'abc' is not a number; expected a finite number"
        );
        assert_eq!(
            message("-inf", f64::MAX),
            "t.csv:7:3: force_n: '-inf' is not finite; expected a finite number"
        );
        assert_eq!(
            message("NaN", f64::MAX),
            "t.csv:7:3: force_n: 'NaN' is not finite; expected a finite number"
        );
        assert_eq!(
            message("-2e12", 1e12),
            "t.csv:7:3: force_n: '-2e12' is out of range; expected a finite number of \
             magnitude at most 1000000000000"
        );
        assert!(message("", f64::MAX).contains("'' is not a number"));
    }

    #[test]
    fn cells_in_range_are_read_exactly() {
        let at = Path::new("t.csv");
        assert_eq!(parse_number_cell("1e-3", at, 1, 1, "x").unwrap(), 1e-3);
        assert_eq!(
            parse_number_cell_within("-1e12", at, 1, 1, "x", 1e12).unwrap(),
            -1e12
        );
        assert_eq!(
            parse_number_cell("1.7976931348623157e308", at, 1, 1, "x").unwrap(),
            f64::MAX
        );
    }

    #[test]
    fn the_header_is_the_first_line_neither_blank_nor_a_comment() {
        assert_eq!(header_line(&b"a,b\n1,2\n"[..]), 1);
        assert_eq!(
            header_line(&b"# made 2026\n\n  \t\n# plate 3\na,b\n"[..]),
            5
        );
        assert_eq!(header_line(&b"\r\n#x\r\na,b\r\n"[..]), 3);
        assert_eq!(header_line(&b""[..]), 1);
    }
}
