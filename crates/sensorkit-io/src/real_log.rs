//! What the readers of real logs share: options, line errors, time checks, missing stamps.

use super::jsonl::Log;
use super::plausible::check_physically_possible;
use sensorkit_core::error::{Error, Result};
use sensorkit_core::log::{Record, Stamped};
use std::path::Path;

/// How to read a log of any supported format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ReadOptions {
    /// Stop with an error at a decreasing time stamp instead of warning.
    pub strict: bool,
    /// Skip malformed lines of real logs (counted in [`Log::skipped_lines`]) instead of
    /// stopping at the first one. JSON Lines logs are always read strictly.
    pub lenient: bool,
}

/// Builds a [`Log`] line by line for one file.
pub(crate) struct LogBuilder<'a> {
    path: &'a Path,
    options: ReadOptions,
    log: Log,
    last_t: f64,
    /// Records whose stamp is missing, waiting for the next stamped record.
    unstamped: Vec<usize>,
    missing_stamps: usize,
}

/// At most this many skipped lines are listed one by one in the warnings.
const LISTED_SKIPS: usize = 10;

impl<'a> LogBuilder<'a> {
    pub(crate) fn new(path: &'a Path, options: &ReadOptions) -> Self {
        LogBuilder {
            path,
            options: *options,
            log: Log::default(),
            last_t: f64::NEG_INFINITY,
            unstamped: Vec::new(),
            missing_stamps: 0,
        }
    }

    /// The parse error for `line`.
    pub(crate) fn error(&self, line: usize, message: impl Into<String>) -> Error {
        Error::Parse { path: self.path.to_path_buf(), line, message: message.into() }
    }

    /// A malformed line: an error, or in lenient mode a counted skip.
    pub(crate) fn malformed(&mut self, line: usize, message: impl Into<String>) -> Result<()> {
        let message = message.into();
        if !self.options.lenient {
            return Err(self.error(line, message));
        }
        self.log.skipped_lines += 1;
        if self.log.skipped_lines <= LISTED_SKIPS {
            self.log.warnings.push(format!("{}:{line}: skipped: {message}", self.path.display()));
        }
        Ok(())
    }

    /// Checks that time does not decrease (a warning naming the line, or an error if strict).
    pub(crate) fn check_time(&mut self, line: usize, t: f64) -> Result<()> {
        if t < self.last_t {
            let message = format!("time decreases from {} to {t}", self.last_t);
            if self.options.strict {
                return Err(self.error(line, message));
            }
            self.log.warnings.push(format!("{}:{line}: {message}", self.path.display()));
        }
        self.last_t = self.last_t.max(t);
        Ok(())
    }

    /// Adds a record with a valid stamp; earlier records without one take this time. A record
    /// that no robot can give ([`check_physically_possible`]) is a malformed line.
    pub(crate) fn push(&mut self, line: usize, t: f64, record: Record) -> Result<()> {
        if let Err(m) = check_physically_possible(&record) {
            return self.malformed(line, format!("{m}: no robot gives this; is the file of another kind?"));
        }
        self.check_time(line, t)?;
        for i in self.unstamped.drain(..) {
            self.log.records[i].t = t;
        }
        self.log.records.push(Stamped::new(t, record));
        Ok(())
    }

    /// Adds a record whose stamp is missing: it takes the time of the next stamped record
    /// (or of the last one, at the end of the file).
    pub(crate) fn push_unstamped(&mut self, record: Record) {
        self.missing_stamps += 1;
        self.unstamped.push(self.log.records.len());
        let t = if self.last_t.is_finite() { self.last_t } else { 0.0 };
        self.log.records.push(Stamped::new(t, record));
    }

    /// The log, with a warning that counts the missing stamps.
    pub(crate) fn finish(mut self) -> Log {
        if self.log.skipped_lines > LISTED_SKIPS {
            self.log.warnings.push(format!(
                "{}: {} malformed lines skipped in all",
                self.path.display(),
                self.log.skipped_lines
            ));
        }
        if self.missing_stamps > 0 {
            self.log.warnings.push(format!(
                "{}: {} records had no time stamp and take the time of the next stamped record",
                self.path.display(),
                self.missing_stamps
            ));
        }
        self.log
    }
}

/// Parses whitespace-separated fields as numbers, naming the first bad one.
pub(crate) fn parse_fields<T: std::str::FromStr>(
    fields: &[&str],
    first_index: usize,
) -> std::result::Result<Vec<T>, String> {
    fields
        .iter()
        .enumerate()
        .map(|(i, f)| f.parse::<T>().map_err(|_| format!("field {} \"{f}\" is not a number", first_index + i + 1)))
        .collect()
}
