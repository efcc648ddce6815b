//! Reading any supported log: the format is picked by file name, then by content.
//!
//! | format | recognised by |
//! |---|---|
//! | JSON Lines | `.jsonl` (or `.jsonl.gz`), or a first line starting with `{` |
//! | BreezySLAM | `.dat` (or `.dat.gz`), or a first data line of ≥ 706 numbers |
//! | MRPT text | a first data line starting with `ODOM` or `SCAN` |
//! | Victoria Park | a `# Victoria Park` header, or a name with `dead_reckoning` |
//! | Victoria Park graph (GTSAM) | a first data line starting with `ODOMETRY` or `LANDMARK` |
//! | CARMEN | a `.clf` name, or a `FLASER`, `ROBOTLASER1` or `PARAM` line among the first 500 |
//! | CMU Plaza | a name `<log>_DR.txt(.gz)` (or `_DRp`, `_GT`, `_TD`, `_TL`), or the prefix `<log>` itself when `<log>_DR.txt(.gz)` exists: the whole set of that log |
//!
//! A log whose first data line is `ODOM` is MRPT text unless it has CARMEN lines (a CARMEN log
//! may begin with `ODOM` too). The CARMEN reader takes no [`ReadOptions`]: it has no lenient
//! mode (a malformed line is an error), and a bad or decreasing time stamp keeps the last good
//! time with a warning, never an error.

use super::breezyslam::read_breezyslam;
use super::carmen::{is_carmen_log, read_carmen, CarmenLog, CarmenOptions};
use super::jsonl::{read_log, Log, LogReadOptions};
use super::mrpt::read_mrpt;
use super::plaza::{read_plaza, PlazaOptions};
use super::real_log::ReadOptions;
use super::text::open_text;
use super::victoria::read_victoria_dead_reckoning;
use super::victoria_graph::read_victoria_graph;
use sensorkit_core::error::{Error, Result};
use sensorkit_core::map::LandmarkMap;
use std::io::BufRead;
use std::path::{Path, PathBuf};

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
    /// The GTSAM Victoria Park pose graph (`ODOMETRY` / `LANDMARK` lines), as records.
    VictoriaGraph,
    /// The CMU Plaza range-only files of one log (`<log>_DR.txt.gz` and its siblings).
    Plaza,
    /// CARMEN (`.clf`, `.log`, and `.gz`).
    Carmen,
}

/// The log name of a Plaza file name such as `Plaza1_DR.txt.gz` (`"Plaza1"`).
fn plaza_log_name(file_name: &str) -> Option<&str> {
    let stem = file_name.strip_suffix(".gz").unwrap_or(file_name).strip_suffix(".txt")?;
    let (name, part) = stem.rsplit_once('_')?;
    (["DR", "DRp", "GT", "TD", "TL"].contains(&part) && !name.is_empty()).then_some(name)
}

/// The folder and log name of a CMU Plaza log given by one of its file names
/// (`.../Plaza1_DR.txt.gz`) or by its prefix (`.../Plaza1`, when `Plaza1_DR.txt(.gz)` exists).
pub fn plaza_parts(path: &Path) -> Option<(PathBuf, String)> {
    let file_name = path.file_name()?.to_str()?;
    let dir = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new(".")).to_path_buf();
    if let Some(name) = plaza_log_name(file_name) {
        return Some((dir, name.to_string()));
    }
    let prefix = ["_DR.txt.gz", "_DR.txt"].iter().any(|ext| dir.join(format!("{file_name}{ext}")).is_file());
    (prefix && !path.is_file()).then(|| (dir, file_name.to_string()))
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
    if plaza_parts(path).is_some() {
        return Ok(LogFormat::Plaza);
    }
    if stem.ends_with(".clf") {
        return Ok(LogFormat::Carmen);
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
            if l.contains("Victoria Park") && l.contains("GPS") {
                return Err(Error::Parse {
                    path: path.into(),
                    line: i + 1,
                    message: "a Victoria Park GPS file: no sensorkit log record holds GPS fixes (the dead \
                              reckoning is dead_reckoning_speed_steering.txt.gz)"
                        .into(),
                });
            }
            if l.contains("Victoria Park") {
                return Ok(LogFormat::VictoriaPark);
            }
            continue;
        }
        if l.starts_with('{') {
            return Ok(LogFormat::JsonLines);
        }
        let first = l.split_ascii_whitespace().next().unwrap_or("");
        if matches!(first, "FLASER" | "ROBOTLASER1" | "PARAM") {
            return Ok(LogFormat::Carmen);
        }
        if first == "ODOMETRY" || first == "LANDMARK" {
            return Ok(LogFormat::VictoriaGraph);
        }
        if first == "ODOM" || first == "SCAN" {
            return Ok(if is_carmen_log(path)? { LogFormat::Carmen } else { LogFormat::Mrpt });
        }
        if l.split_ascii_whitespace().count() >= 706 {
            return Ok(LogFormat::BreezySlam);
        }
        break;
    }
    if is_carmen_log(path)? {
        return Ok(LogFormat::Carmen);
    }
    Err(Error::Parse {
        path: path.into(),
        line: 0,
        message: "unknown log format (expected JSON Lines, BreezySLAM .dat, MRPT text, Victoria Park or CARMEN)".into(),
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
        LogFormat::VictoriaGraph => Ok(Log { records: read_victoria_graph(path)?.to_records()?, ..Log::default() }),
        LogFormat::Plaza => {
            let (dir, name) = plaza_parts(path).ok_or_else(|| Error::Parse {
                path: path.into(),
                line: 0,
                message: "not a Plaza file name (<log>_DR.txt.gz)".into(),
            })?;
            let plaza = read_plaza(&dir, &name, &PlazaOptions::default())?;
            Ok(Log { records: plaza.records, ..Log::default() })
        }
        LogFormat::Carmen => Ok(carmen_to_log(path, read_carmen(path, &CarmenOptions::default())?)),
    }
}

/// Reads a log of any supported format ([`read_any_log`]) with the map that comes with it: a
/// CMU Plaza log's surveyed beacons, `None` for every other format.
pub fn read_any_log_with_map(path: &Path, options: &ReadOptions) -> Result<(Log, Option<LandmarkMap>)> {
    if let Some((dir, name)) = plaza_parts(path) {
        let plaza = read_plaza(&dir, &name, &PlazaOptions::default())?;
        return Ok((Log { records: plaza.records, ..Log::default() }, Some(plaza.map)));
    }
    Ok((read_any_log(path, options)?, None))
}

/// A CARMEN log as a [`Log`]: its bad stamps become a warning; its lines of other message
/// types (and comments) are counted as unknown records, not as skipped malformed lines.
fn carmen_to_log(path: &Path, carmen: CarmenLog) -> Log {
    let mut warnings = Vec::new();
    if carmen.bad_stamps > 0 {
        warnings.push(format!(
            "{}: {} records had a bad or decreasing time stamp and keep the last good time (line{} {}{})",
            path.display(),
            carmen.bad_stamps,
            if carmen.bad_stamps > 1 { "s" } else { "" },
            carmen.bad_stamp_lines.iter().map(|l| l.to_string()).collect::<Vec<_>>().join(", "),
            if carmen.bad_stamps > carmen.bad_stamp_lines.len() { ", …" } else { "" }
        ));
    }
    Log { records: carmen.records, warnings, unknown_records: carmen.skipped_lines, skipped_lines: 0 }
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

    #[test]
    fn carmen_and_mrpt_logs_that_begin_with_odom_are_told_apart() {
        let dir = std::env::temp_dir().join(format!("sensorkit-any-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let cases = [
            ("a.log", "# c\nODOM 0 0 0 0 0 0 1 h 1\nFLASER 2 1 1 0 0 0 0 0 0 1 h 1\n", LogFormat::Carmen),
            ("b.txt", "ODOM 0 0 0.1 0 0 0 0 0\nSCAN 0 5 0 0 0 0 3.1 1 30 2 1 2 1 1\n", LogFormat::Mrpt),
            ("c.log", "PARAM robot_front_laser_max 10 h 0\n", LogFormat::Carmen),
            ("d.log", "SYNC 1\nTRUEPOS 1 2 3\nFLASER 2 1 1 0 0 0 0 0 0 1 h 1\n", LogFormat::Carmen),
            ("e.clf", "", LogFormat::Carmen),
        ];
        for (name, text, format) in cases {
            let path = dir.join(name);
            std::fs::write(&path, text).unwrap();
            assert_eq!(detect_log_format(&path).unwrap(), format, "{name}");
        }
        let log = read_any_log(&dir.join("a.log"), &ReadOptions::default()).unwrap();
        // start, scan, truth; the comment is an unknown line; stamp 1 of FLASER is good.
        assert_eq!((log.records.len(), log.unknown_records, log.warnings.len()), (3, 1, 0));
        std::fs::remove_dir_all(&dir).ok();
    }
}
