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
mod run_extras;
pub mod simulate;
pub mod slam;
pub mod sonar;
pub mod sonar_image;
pub mod stereo;
pub mod triangulate;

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

/// A clap value parser into a library enum by its names (`NAMES` and `from_name` of the enum),
/// so that the command line has no mirror of the library's enums.
pub fn named<T: Clone + Send + Sync + 'static>(
    names: &'static [&'static str],
    from_name: fn(&str) -> Option<T>,
) -> impl clap::builder::TypedValueParser<Value = T> {
    use clap::builder::TypedValueParser;
    clap::builder::PossibleValuesParser::new(names)
        .try_map(move |name: String| from_name(&name).ok_or_else(|| format!("unknown value {name}")))
}

/// Parses `n` comma-separated finite numbers of a command-line argument, e.g. a pose
/// `x,y,theta`; anything else is a usage error (exit 2).
pub fn parse_numbers(text: &str, n: usize, what: &str) -> Result<Vec<f64>, CliError> {
    let values: Vec<f64> = text
        .split(',')
        .map(|s| s.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| CliError::Usage(format!("{what} \"{text}\" must be {n} comma-separated numbers")))?;
    if values.len() != n {
        return Err(CliError::Usage(format!("{what} \"{text}\" has {} numbers, expected {n}", values.len())));
    }
    if let Some(v) = values.iter().find(|v| !v.is_finite()) {
        return Err(CliError::Usage(format!("{what} \"{text}\" has a non-finite value {v}")));
    }
    Ok(values)
}

/// Prints JSON to stdout, or writes it to `out` when given.
/// Keys come out in alphabetical order ([`sensorkit::io::json::to_sorted_string_pretty`]).
pub fn emit_json<T: serde::Serialize>(value: &T, out: Option<&Path>) -> CliResult {
    let text = sensorkit::io::json::to_sorted_string_pretty(value);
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

/// A buffered writer to `path`, or to stdout when `None`; a file that cannot be created is bad
/// input naming it.
pub fn output_writer(path: Option<&Path>) -> Result<Box<dyn std::io::Write>, CliError> {
    Ok(match path {
        Some(p) => Box::new(std::io::BufWriter::new(
            std::fs::File::create(p).map_err(|e| CliError::Input(format!("{}: {e}", p.display())))?,
        )),
        None => Box::new(std::io::BufWriter::new(std::io::stdout().lock())),
    })
}

/// At most this many warnings are printed one by one; the rest are counted.
pub const WARNINGS_SHOWN: usize = 5;

/// The lines `print_warnings` writes: the first [`WARNINGS_SHOWN`] warnings, then how many more.
pub fn warning_lines(warnings: &[String]) -> Vec<String> {
    let mut lines: Vec<String> = warnings.iter().take(WARNINGS_SHOWN).map(|w| format!("warning: {w}")).collect();
    if warnings.len() > WARNINGS_SHOWN {
        lines.push(format!(
            "warning: … and {} more warnings ({} in all)",
            warnings.len() - WARNINGS_SHOWN,
            warnings.len()
        ));
    }
    lines
}

/// Prints warnings to stderr, summarized past the first few.
pub fn print_warnings(warnings: &[String]) {
    if quiet() {
        return;
    }
    for line in warning_lines(warnings) {
        eprintln!("{line}");
    }
}

static QUIET: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// Sets the global `--quiet` flag (once, from `main`).
pub fn set_quiet(quiet: bool) {
    QUIET.store(quiet, std::sync::atomic::Ordering::Relaxed);
}

/// Whether `--quiet` was given: no progress, warnings or notes on stderr.
pub fn quiet() -> bool {
    QUIET.load(std::sync::atomic::Ordering::Relaxed)
}

/// A note or warning line on stderr, unless `--quiet`.
pub fn note(line: &str) {
    if !quiet() {
        eprintln!("{line}");
    }
}

pub use sensorkit::io::output::consistency_json;

/// A usage error unless `path` ends in one of `endings` (e.g. `[".svg"]`): a file is written in
/// the format its name says, or refused, never silently in another one.
pub fn require_ending(path: &Path, endings: &[&str], option: &str) -> CliResult {
    let name = path.to_string_lossy().to_lowercase();
    if endings.iter().any(|e| name.ends_with(e)) {
        return Ok(());
    }
    Err(CliError::Usage(format!("{option} \"{}\" must end in {}", path.display(), endings.join(", "))))
}

/// File endings of trajectories: JSON Lines or TUM text.
pub const TRAJECTORY_ENDINGS: [&str; 4] = [".jsonl", ".jsonl.gz", ".tum", ".txt"];

/// The one empty-log rule of every command: a log without a record is bad input (exit 3), never
/// an empty success.
pub fn require_records(records: &[sensorkit::log::Stamped], path: &Path) -> CliResult {
    if records.is_empty() {
        return Err(CliError::Input(format!("{}: the log has no records", path.display())));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn many_warnings_are_summarized_by_their_count() {
        let warnings: Vec<String> = (1..=293).map(|i| format!("line {i}: t decreases")).collect();
        let lines = warning_lines(&warnings);
        assert_eq!(lines.len(), WARNINGS_SHOWN + 1);
        assert!(lines[0].contains("line 1:") && lines.last().unwrap().contains("288 more warnings (293 in all)"));
        assert_eq!(warning_lines(&warnings[..3]).len(), 3);
    }
}
