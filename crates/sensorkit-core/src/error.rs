//! The library's one error type.
//!
//! Few variants, each one a caller can act on: fix the input, fix the covariance, fix the file.
//! "No answer" outcomes (no RANSAC consensus, no Hough peak) are `Option`, not errors.

use std::path::PathBuf;

/// Everything that can go wrong in sensorkit.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A value the result depends on is out of its domain: NaN, infinite, negative where it must
    /// be positive, an empty input where one is needed.
    #[error("invalid input: {what}")]
    InvalidInput {
        /// What was wrong, naming the quantity.
        what: String,
    },
    /// A covariance (or innovation covariance) that must be symmetric positive definite is not.
    #[error("matrix is not symmetric positive definite: {what}")]
    NotPositiveDefinite {
        /// Which matrix, and why.
        what: String,
    },
    /// A file has a malformed line (shown as `file:line: message`, or `file: message` for a
    /// whole-file error, line 0).
    #[error("{}{}: {message}", path.display(), if *line > 0 { format!(":{line}") } else { String::new() })]
    Parse {
        /// The file.
        path: PathBuf,
        /// One-based line number (0 when the error is not tied to a line, e.g. a binary header).
        line: usize,
        /// What was wrong.
        message: String,
    },
    /// The operating system refused a read or a write.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
}

/// The library's result type.
pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    /// Shorthand for [`Error::InvalidInput`].
    pub fn invalid(what: impl Into<String>) -> Self {
        Error::InvalidInput { what: what.into() }
    }

    /// Shorthand for [`Error::NotPositiveDefinite`].
    pub fn not_pd(what: impl Into<String>) -> Self {
        Error::NotPositiveDefinite { what: what.into() }
    }

    /// The same error with `place` (e.g. `record 12 (t = 3.5)`) put in front of its message, so
    /// that an error that stops a run names where it happened. The variant is kept.
    pub fn at(self, place: &str) -> Self {
        match self {
            Error::InvalidInput { what } => Error::InvalidInput { what: format!("{place}: {what}") },
            Error::NotPositiveDefinite { what } => Error::NotPositiveDefinite { what: format!("{place}: {what}") },
            Error::Parse { path, line, message } => Error::Parse { path, line, message: format!("{place}: {message}") },
            e @ Error::Io { .. } => e,
        }
    }
}

/// Returns `Err(InvalidInput)` unless `value` is finite.
pub fn ensure_finite(value: f64, name: &str) -> Result<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(Error::invalid(format!("{name} is {value}, expected a finite number")))
    }
}

/// Returns `Err(InvalidInput)` unless `value` is finite and strictly positive.
pub fn ensure_positive(value: f64, name: &str) -> Result<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(Error::invalid(format!("{name} is {value}, expected a finite number > 0")))
    }
}
