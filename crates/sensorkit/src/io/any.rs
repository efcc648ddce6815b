//! Reading any supported log: the format is picked by file name, then by content.
//!
//! | format | recognised by |
//! |---|---|
//! | JSON Lines | `.jsonl` (or `.jsonl.gz`), or a first line starting with `{` |
//! | BreezySLAM | `.dat` (or `.dat.gz`), or a first data line of ≥ 706 numbers |
//! | MRPT text | a first data line starting with `ODOM` or `SCAN` |
//! | Victoria Park | a `# Victoria Park` header, or a name with `dead_reckoning` |
//! | CMU Plaza | a name `<log>_DR.txt(.gz)` (or `_DRp`, `_GT`, `_TD`, `_TL`): the whole set of that log |

use super::breezyslam::read_breezyslam;
use super::jsonl::{read_log, Log, LogReadOptions};
use super::mrpt::read_mrpt;
use super::plaza::{read_plaza, PlazaOptions};
use super::real_log::ReadOptions;
use super::text::open_text;
use super::victoria::read_victoria_dead_reckoning;
use crate::error::{Error, Result};
use std::io::BufRead;
use std::path::Path;

/// The log formats that [`read_any_log`] knows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LogFormat {
    /// sensorkit's JSON Lines.
    JsonLines,
    /// BreezySLAM / CoreSLAM `.dat`.
    BreezySlam,
    /// MRPT text (`ODOM` / `SCAN` lines).
    Mrpt,
    /// Victoria Park dead reckoning (`time_ms speed steering`).
    VictoriaPark,
    /// The CMU Plaza range-only files of one log (`<log>_DR.txt.gz` and its siblings).
    Plaza,
}

/// The log name of a Plaza file name such as `Plaza1_DR.txt.gz` (`"Plaza1"`).
fn plaza_log_name(file_name: &str) -> Option<&str> {
    let stem = file_name.strip_suffix(".gz").unwrap_or(file_name).strip_suffix(".txt")?;
    let (name, part) = stem.rsplit_once('_')?;
    (["DR", "DRp", "GT", "TD", "TL"].contains(&part) && !name.is_empty()).then_some(name)
}

/// Guesses the format of a log from its name, then from its first lines.
pub fn detect_log_format(path: &Path) -> Result<LogFormat> {
    let name = path.file_name().map(|n| n.to_string_lossy().to_lowercase()).unwrap_or_default();
    let stem = name.strip_suffix(".gz").unwrap_or(&name);
    if stem.ends_with(".jsonl") {
        return Ok(LogFormat::JsonLines);
    }
    if stem.ends_with(".dat") {
        return Ok(LogFormat::BreezySlam);
    }
    if stem.contains("dead_reckoning") {
        return Ok(LogFormat::VictoriaPark);
    }
    if path.file_name().and_then(|n| n.to_str()).and_then(plaza_log_name).is_some() {
        return Ok(LogFormat::Plaza);
    }
    let reader = open_text(path)?;
    for (i, line) in reader.lines().take(50).enumerate() {
        let line = line.map_err(|e| Error::Parse {
            path: path.into(),
            line: i + 1,
            message: format!("unreadable line: {e}"),
        })?;
        let l = line.trim_start();
        if l.is_empty() {
            continue;
        }
        if l.starts_with('#') {
            if l.contains("Victoria Park") {
                return Ok(LogFormat::VictoriaPark);
            }
            continue;
        }
        if l.starts_with('{') {
            return Ok(LogFormat::JsonLines);
        }
        if l.starts_with("ODOM ") || l.starts_with("SCAN ") {
            return Ok(LogFormat::Mrpt);
        }
        if l.split_ascii_whitespace().count() >= 706 {
            return Ok(LogFormat::BreezySlam);
        }
        break;
    }
    Err(Error::Parse {
        path: path.into(),
        line: 0,
        message: "unknown log format (expected JSON Lines, BreezySLAM .dat, MRPT text or Victoria Park)".into(),
    })
}

/// Reads a log of any supported format into records.
///
/// ```no_run
/// use sensorkit::io::{read_any_log, ReadOptions};
/// let log = read_any_log(std::path::Path::new("exp1.dat.gz"), &ReadOptions::default())?;
/// println!("{} records", log.records.len());
/// # Ok::<(), sensorkit::Error>(())
/// ```
pub fn read_any_log(path: &Path, options: &ReadOptions) -> Result<Log> {
    match detect_log_format(path)? {
        LogFormat::JsonLines => read_log(path, &LogReadOptions { strict: options.strict }),
        LogFormat::BreezySlam => read_breezyslam(path, options),
        LogFormat::Mrpt => read_mrpt(path, options),
        LogFormat::VictoriaPark => read_victoria_dead_reckoning(path, options),
        LogFormat::Plaza => {
            let file_name = path.file_name().and_then(|n| n.to_str()).unwrap_or_default();
            let name = plaza_log_name(file_name).ok_or_else(|| Error::Parse {
                path: path.into(),
                line: 0,
                message: "not a Plaza file name (<log>_DR.txt.gz)".into(),
            })?;
            let dir = path.parent().unwrap_or_else(|| Path::new("."));
            let plaza = read_plaza(dir, name, &PlazaOptions::default())?;
            Ok(Log { records: plaza.records, ..Log::default() })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plaza_names_are_recognised() {
        assert_eq!(plaza_log_name("Plaza1_DR.txt.gz"), Some("Plaza1"));
        assert_eq!(plaza_log_name("Plaza2_TD.txt"), Some("Plaza2"));
        assert_eq!(plaza_log_name("my_log_GT.txt.gz"), Some("my_log"));
        assert_eq!(plaza_log_name("Plaza1_XX.txt.gz"), None);
        assert_eq!(plaza_log_name("_DR.txt"), None);
        assert_eq!(plaza_log_name("exp1.dat.gz"), None);
    }
}
