//! Subcommands and the helpers they share: argument parsing, JSON output, exit codes.

pub mod convert;
pub mod edges;
pub mod eval;
pub mod features;
pub mod image_lines;
pub mod inspect;
pub mod lines;
pub mod localize;
pub mod matching;
pub mod odometry;
pub mod planes;
pub mod pose;
pub mod run;
mod run_data;
pub mod simulate;
pub mod slam;
pub mod slam_output;
pub mod sonar;
pub mod sonar_image;
pub mod stereo;
pub mod triangulate;

use serde_json::Value;
use std::fmt;
use std::path::Path;

/// A command failure, with the exit code of `INTERFACES.md`: 2 for usage, 3 for bad input.
#[derive(Debug)]
pub enum CliError {
    /// The arguments are wrong (exit 2).
    Usage(String),
    /// The input data is wrong, or a file cannot be read or written (exit 3).
    Input(String),
}

impl CliError {
    /// The process exit code.
    pub fn exit_code(&self) -> u8 {
        match self {
            CliError::Usage(_) => 2,
            CliError::Input(_) => 3,
        }
    }
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CliError::Usage(m) => write!(f, "usage error: {m}"),
            CliError::Input(m) => write!(f, "{m}"),
        }
    }
}

impl From<sensorkit::Error> for CliError {
    fn from(e: sensorkit::Error) -> Self {
        CliError::Input(e.to_string())
    }
}

/// The result of a command.
pub type CliResult = Result<(), CliError>;

/// Parses `n` comma-separated finite numbers, e.g. a pose `x,y,theta`.
pub fn parse_numbers(text: &str, n: usize, what: &str) -> Result<Vec<f64>, CliError> {
    let values: Vec<f64> = text
        .split(',')
        .map(|s| s.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| CliError::Input(format!("{what} \"{text}\" must be {n} comma-separated numbers")))?;
    if values.len() != n {
        return Err(CliError::Input(format!("{what} \"{text}\" has {} numbers, expected {n}", values.len())));
    }
    if let Some(v) = values.iter().find(|v| !v.is_finite()) {
        return Err(CliError::Input(format!("{what} \"{text}\" has a non-finite value {v}")));
    }
    Ok(values)
}

/// Prints JSON to stdout, or writes it to `out` when given.
pub fn emit_json(value: &Value, out: Option<&Path>) -> CliResult {
    let text =
        serde_json::to_string_pretty(value).map_err(|e| CliError::Input(format!("cannot serialize output: {e}")))?;
    match out {
        Some(path) => {
            if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
                std::fs::create_dir_all(parent).map_err(|e| CliError::Input(format!("{}: {e}", parent.display())))?;
            }
            std::fs::write(path, text + "\n").map_err(|e| CliError::Input(format!("{}: {e}", path.display())))
        }
        None => {
            // A closed pipe (`sensorkit … | head`) is the reader's choice, not an error.
            use std::io::Write as _;
            match writeln!(std::io::stdout(), "{text}") {
                Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(CliError::Input(format!("stdout: {e}"))),
                _ => Ok(()),
            }
        }
    }
}
