//! One error type for the whole pipeline. Every variant names what was wrong, its value and,
//! where one exists, the valid range, so a user can fix the input without reading the code.

use std::path::PathBuf;

/// Errors produced by the physics library.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A scalar parameter outside its valid range (or not finite).
    #[error("{name} = {value} is not valid: expected {expected}")]
    InvalidParameter {
        /// Parameter name as the user sees it (e.g. `soil.poisson_ratio`).
        name: String,
        /// The offending value, formatted.
        value: String,
        /// The valid range or form, in words.
        expected: String,
    },
    /// A file that could not be read or parsed.
    #[error("{}{}: {message}", path.display(), location_suffix(*line, *column))]
    File {
        /// The file.
        path: PathBuf,
        /// 1-based line, when known.
        line: Option<usize>,
        /// 1-based column, when known.
        column: Option<usize>,
        /// What was wrong.
        message: String,
    },
    /// Work refused up front because it would not fit in memory.
    #[error(
        "{what} would need about {} MiB of memory, more than the {} MiB available",
        needed_bytes / (1 << 20),
        available_bytes / (1 << 20)
    )]
    TooLarge {
        /// What would be too large (e.g. `contact grid 20000 x 20000`).
        what: String,
        /// Estimated requirement.
        needed_bytes: u64,
        /// What the machine offers.
        available_bytes: u64,
    },
    /// An iterative solver stopped before meeting its convergence criterion.
    #[error(
        "{solver} did not converge: {iterations} iterations, relative residual {residual:.3e} \
         (tolerance {tolerance:.1e}){context}"
    )]
    NotConverged {
        /// Which solver.
        solver: &'static str,
        /// Iterations performed.
        iterations: usize,
        /// Residual reached.
        residual: f64,
        /// Residual required.
        tolerance: f64,
        /// Extra context such as the displacement being solved.
        context: String,
    },
    /// The work was cancelled through its cancel flag.
    #[error("cancelled")]
    Cancelled,
    /// An I/O error on a named file. Its message already ends with the I/O error's text, so
    /// the I/O error is not also given as this error's source: a report that prints the chain
    /// of causes (`{:#}`) would print it twice.
    #[error("{}: {cause}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        cause: std::io::Error,
    },
}

fn location_suffix(line: Option<usize>, column: Option<usize>) -> String {
    match (line, column) {
        (Some(l), Some(c)) => format!(":{l}:{c}"),
        (Some(l), None) => format!(":{l}"),
        _ => String::new(),
    }
}

/// Result alias for the library.
pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    /// An [`Error::InvalidParameter`] from any displayable value.
    pub fn invalid(name: &str, value: impl std::fmt::Display, expected: &str) -> Self {
        Error::InvalidParameter {
            name: name.to_string(),
            value: value.to_string(),
            expected: expected.to_string(),
        }
    }

    /// An [`Error::File`] without a position.
    pub fn file(path: impl Into<PathBuf>, message: impl Into<String>) -> Self {
        Error::File {
            path: path.into(),
            line: None,
            column: None,
            message: message.into(),
        }
    }

    /// An [`Error::File`] at a 1-based line and optional column.
    pub fn file_at(
        path: impl Into<PathBuf>,
        line: usize,
        column: Option<usize>,
        message: impl Into<String>,
    ) -> Self {
        Error::File {
            path: path.into(),
            line: Some(line),
            column,
            message: message.into(),
        }
    }

    /// An [`Error::Io`] on a file.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io {
            path: path.into(),
            cause: source,
        }
    }
}

/// A number as errors show it: plainly (`0.25`, `320000`), or with an exponent when plain
/// digits would run long (`1e300`, `-5e-324`); `NaN`, `inf` and `-inf` as such.
pub fn number_text(value: f64) -> String {
    let magnitude = value.abs();
    if value == 0.0 || !value.is_finite() || (1e-4..1e16).contains(&magnitude) {
        value.to_string()
    } else {
        format!("{value:e}")
    }
}

/// Require a finite value strictly greater than zero.
pub fn require_positive(name: &str, value: f64) -> Result<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(Error::invalid(
            name,
            number_text(value),
            "a finite number > 0",
        ))
    }
}

/// Require a finite value in the closed interval `[low, high]`.
pub fn require_in_range(name: &str, value: f64, low: f64, high: f64) -> Result<f64> {
    if value.is_finite() && (low..=high).contains(&value) {
        Ok(value)
    } else {
        Err(Error::invalid(
            name,
            number_text(value),
            &format!("a finite number in [{low}, {high}]"),
        ))
    }
}

/// Require a finite value that is zero or more.
pub fn require_non_negative(name: &str, value: f64) -> Result<f64> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(Error::invalid(
            name,
            number_text(value),
            "a finite number >= 0",
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::Error;

    #[test]
    fn an_io_error_reports_its_cause_once_in_a_chain() {
        let missing = std::io::Error::new(std::io::ErrorKind::NotFound, "no such thing here");
        let error = anyhow::Error::from(Error::io("presets/missing.ron", missing));
        let chain = format!("{error:#}");
        assert_eq!(chain, "presets/missing.ron: no such thing here");
        assert_eq!(chain.matches("no such thing here").count(), 1);
    }
}
