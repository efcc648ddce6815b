//! CARMEN log files (`.log`, `.clf`, and `.gz`): laser scans, odometry and parameters.
//!
//! One message per line, fields separated by spaces. Read here:
//! - `FLASER n r₁ … rₙ x y θ odom_x odom_y odom_θ ipc_timestamp host logger_timestamp`: a
//!   front laser scan. It carries no angles: the field of view and the first bearing come from
//!   [`CarmenOptions`], else from `PARAM laser_front_laser_fov`, else the CARMEN convention of
//!   180° counter-clockwise from −90°, with a step of fov/n for even n (180, 360 beams) and
//!   fov/(n − 1) for odd n (181, 361).
//! - `ROBOTLASER1 type start_angle fov resolution max_range accuracy remission_mode n r₁ … rₙ
//!   m e₁ … eₘ laser_x laser_y laser_θ robot_x robot_y robot_θ tv rv fwd side turn_axis
//!   ipc_timestamp host logger_timestamp`: a scan with its own geometry and mounting pose.
//! - `ODOM x y θ tv rv accel ipc_timestamp host logger_timestamp`: the odometry pose.
//! - `PARAM name value host timestamp`: parameters; `robot_front_laser_max` gives the default
//!   `range_max`, `robot_frontlaser_offset` the laser's forward offset.
//!
//! Records, in file order: `start` at the first `ODOM` pose, then one `odometry` increment
//! (`pose₍ₖ₋₁₎ ⊖ poseₖ`) per further `ODOM` line; per laser line a `scan` and a `truth` with the
//! pose stored in the laser line. In the SLAM-*corrected* logs of Radish that pose is the
//! corrected robot pose (a reference, not surveyed truth), and the odometry increments include
//! the correction jump at each scan; in raw logs it is the odometry pose.
//!
//! Time stamps: the `ipc_timestamp`. A stamp that is not finite, not positive, or smaller than
//! the last good one is bad: the record keeps the file order with the last good time, and
//! [`CarmenLog::bad_stamps`] counts it.

use super::text::numbered_lines;
use super::text::open_text;
use crate::plausible::check_physically_possible;
use sensorkit_core::error::{Error, Result};
use sensorkit_core::geometry::Pose2;
use sensorkit_core::log::{Record, Stamped};
use sensorkit_core::scan::LaserScan;
use std::f64::consts::PI;
use std::io::BufRead;
use std::path::Path;

/// How to read a CARMEN log.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CarmenOptions {
    /// Field of view of `FLASER` scans (rad); `None`: `PARAM laser_front_laser_fov`, else π.
    pub fov: Option<f64>,
    /// Bearing of the first `FLASER` beam (rad); `None`: −fov/2.
    pub start_angle: Option<f64>,
    /// Maximum valid range (m); `None`: `PARAM robot_front_laser_max`, else 32 m, below the
    /// no-return codes of SICK scanners in these logs (32.77, 50–51.2, 81.9 m).
    pub range_max: Option<f64>,
    /// Range noise σ (m) to attach to the scans; `None` leaves it unknown.
    pub range_sigma: Option<f64>,
}

/// Default maximum range (m) of a log without `PARAM robot_front_laser_max`.
pub const DEFAULT_RANGE_MAX: f64 = 32.0;

/// At most this many lines with a bad stamp are listed in [`CarmenLog::bad_stamp_lines`].
pub const LISTED_BAD_STAMPS: usize = 5;

/// A CARMEN log read into memory.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct CarmenLog {
    /// Records in file order.
    pub records: Vec<Stamped>,
    /// Laser scans read (`FLASER` and `ROBOTLASER1`).
    pub scans: usize,
    /// `ODOM` lines read.
    pub odometry: usize,
    /// Parameters, in file order.
    pub params: Vec<(String, String)>,
    /// Records whose time stamp was bad (see the module docs).
    pub bad_stamps: usize,
    /// The line numbers of the first [`LISTED_BAD_STAMPS`] of them.
    pub bad_stamp_lines: Vec<usize>,
    /// Lines of other message types, comments and blank lines.
    pub skipped_lines: usize,
}

struct Reader<'a> {
    path: &'a Path,
    options: CarmenOptions,
    log: CarmenLog,
    last_t: Option<f64>,
    last_odom: Option<Pose2>,
    /// The line being read.
    line: usize,
    fov_param: Option<f64>,
    range_max_param: Option<f64>,
    laser_offset: f64,
}

/// True when `path` looks like a CARMEN log: a `.clf` name, or a line starting with `FLASER`,
/// `ROBOTLASER1` or `PARAM` among its first 500 lines.
pub fn is_carmen_log(path: &Path) -> Result<bool> {
    let name = path.file_name().map(|n| n.to_string_lossy().to_lowercase()).unwrap_or_default();
    if name.strip_suffix(".gz").unwrap_or(&name).ends_with(".clf") {
        return Ok(true);
    }
    for line in open_text(path)?.lines().take(500) {
        let Ok(line) = line else { return Ok(false) };
        let first = line.split_whitespace().next().unwrap_or("");
        if matches!(first, "FLASER" | "ROBOTLASER1" | "PARAM") {
            return Ok(true);
        }
    }
    Ok(false)
}

/// Reads a CARMEN log (`.gz` is decompressed).
pub fn read_carmen(path: &Path, options: &CarmenOptions) -> Result<CarmenLog> {
    let mut r = Reader {
        path,
        options: *options,
        log: CarmenLog::default(),
        last_t: None,
        last_odom: None,
        line: 0,
        fov_param: None,
        range_max_param: None,
        laser_offset: 0.0,
    };
    for line in numbered_lines(path)? {
        let (lineno, line) = line?;
        r.line = lineno;
        r.line(lineno, &line)?;
    }
    Ok(r.log)
}

impl Reader<'_> {
    fn err(&self, line: usize, message: String) -> Error {
        Error::Parse { path: self.path.to_path_buf(), line, message }
    }

    fn stamp(&mut self, raw: Option<f64>) -> f64 {
        match (raw, self.last_t) {
            (Some(t), last) if t.is_finite() && t > 0.0 && last.is_none_or(|l| t >= l) => {
                self.last_t = Some(t);
                t
            }
            (_, last) => {
                self.log.bad_stamps += 1;
                if self.log.bad_stamp_lines.len() < LISTED_BAD_STAMPS {
                    self.log.bad_stamp_lines.push(self.line);
                }
                last.unwrap_or(0.0)
            }
        }
    }

    fn line(&mut self, lineno: usize, line: &str) -> Result<()> {
        let tokens: Vec<&str> = line.split_whitespace().collect();
        match tokens.first().copied() {
            Some("FLASER") => self.flaser(lineno, &tokens),
            Some("ROBOTLASER1") => self.robotlaser(lineno, &tokens),
            Some("ODOM") => self.odom(lineno, &tokens),
            Some("PARAM") => {
                self.param(&tokens);
                Ok(())
            }
            _ => {
                self.log.skipped_lines += 1;
                Ok(())
            }
        }
    }

    fn numbers(&self, lineno: usize, tokens: &[&str], what: &str) -> Result<Vec<f64>> {
        tokens
            .iter()
            .map(|t| t.parse::<f64>().map_err(|_| self.err(lineno, format!("{what}: \"{t}\" is not a number"))))
            .collect()
    }

    /// A count read from the line; it cannot exceed the number of tokens of the line, so
    /// that index arithmetic with it cannot overflow.
    fn count(&self, lineno: usize, tokens: &[&str], index: usize, what: &str) -> Result<usize> {
        let n = tokens
            .get(index)
            .and_then(|t| t.parse::<usize>().ok())
            .ok_or_else(|| self.err(lineno, format!("{what}: missing or bad beam count")))?;
        if n > tokens.len() {
            return Err(self.err(lineno, format!("{what}: count {n} exceeds the {} fields of the line", tokens.len())));
        }
        Ok(n)
    }

    fn range_max(&self) -> f64 {
        self.options.range_max.or(self.range_max_param).unwrap_or(DEFAULT_RANGE_MAX)
    }

    fn flaser(&mut self, lineno: usize, tokens: &[&str]) -> Result<()> {
        let n = self.count(lineno, tokens, 1, "FLASER")?;
        if n.checked_add(8).is_none_or(|needed| tokens.len() < needed) {
            return Err(self.err(
                lineno,
                format!("FLASER with {n} beams needs {} fields, has {}", n.saturating_add(8), tokens.len()),
            ));
        }
        let ranges = self.numbers(lineno, &tokens[2..2 + n], "FLASER range")?;
        let pose = self.numbers(lineno, &tokens[2 + n..2 + n + 3], "FLASER pose")?;
        let t = tokens.get(2 + n + 6).and_then(|s| s.parse::<f64>().ok());
        let fov = self.options.fov.or(self.fov_param).unwrap_or(PI);
        let step = if n % 2 == 1 && n > 1 { fov / (n - 1) as f64 } else { fov / n.max(1) as f64 };
        let scan = LaserScan {
            angle_min: self.options.start_angle.unwrap_or(-0.5 * fov),
            angle_increment: step,
            range_min: 0.0,
            range_max: self.range_max(),
            ranges,
            sensor_pose: Pose2::new(self.laser_offset, 0.0, 0.0),
            range_sigma: self.options.range_sigma,
            bearing_sigma: None,
        };
        self.push_scan(lineno, t, scan, Pose2::new(pose[0], pose[1], pose[2]))
    }

    fn robotlaser(&mut self, lineno: usize, tokens: &[&str]) -> Result<()> {
        let head = self.numbers(lineno, tokens.get(2..6).unwrap_or(&[]), "ROBOTLASER1 header")?;
        if head.len() < 4 {
            return Err(self.err(lineno, "ROBOTLASER1 header is truncated".into()));
        }
        let n = self.count(lineno, tokens, 8, "ROBOTLASER1")?;
        let m = self.count(lineno, tokens, 9 + n, "ROBOTLASER1 remissions")?;
        let tail = 10 + n + m;
        if tail.checked_add(6).is_none_or(|needed| tokens.len() < needed) {
            return Err(self.err(lineno, "ROBOTLASER1 is truncated".into()));
        }
        let ranges = self.numbers(lineno, &tokens[9..9 + n], "ROBOTLASER1 range")?;
        let poses = self.numbers(lineno, &tokens[tail..tail + 6], "ROBOTLASER1 pose")?;
        let t = tokens.get(tail + 11).and_then(|s| s.parse::<f64>().ok());
        let (laser, robot) = (Pose2::new(poses[0], poses[1], poses[2]), Pose2::new(poses[3], poses[4], poses[5]));
        let step = if head[2] > 0.0 { head[2] } else { head[1] / (n.max(2) - 1) as f64 };
        let scan = LaserScan {
            angle_min: head[0],
            angle_increment: step,
            range_min: 0.0,
            range_max: self.options.range_max.unwrap_or(head[3]),
            ranges,
            sensor_pose: robot.between(&laser),
            range_sigma: self.options.range_sigma,
            bearing_sigma: None,
        };
        self.push_scan(lineno, t, scan, robot)
    }

    /// Adds a scan and its pose; a scan no laser gives ([`check_physically_possible`]) is an error.
    fn push_scan(&mut self, lineno: usize, t: Option<f64>, scan: LaserScan, pose: Pose2) -> Result<()> {
        let record = Record::Scan(scan);
        if let Err(m) = check_physically_possible(&record) {
            return Err(self.err(lineno, format!("{m}: no laser gives this; is the file of another kind?")));
        }
        let Record::Scan(scan) = record else { return Ok(()) };
        let t = self.stamp(t);
        self.log.scans += 1;
        self.log.records.push(Stamped::new(t, Record::Scan(scan)));
        self.log.records.push(Stamped::new(t, Record::Truth { pose }));
        Ok(())
    }

    fn odom(&mut self, lineno: usize, tokens: &[&str]) -> Result<()> {
        if tokens.len() < 4 {
            return Err(self.err(lineno, "ODOM needs x y theta".into()));
        }
        let v = self.numbers(lineno, &tokens[1..4], "ODOM pose")?;
        let pose = Pose2::new(v[0], v[1], v[2]);
        if !pose.is_finite() {
            return Err(self.err(lineno, "ODOM pose is not finite".into()));
        }
        let t = self.stamp(tokens.get(7).and_then(|s| s.parse::<f64>().ok()));
        let record = match self.last_odom {
            None => Record::Start { pose, cov: None },
            Some(prev) => Record::Odometry { delta: prev.between(&pose), cov: None },
        };
        self.last_odom = Some(pose);
        self.log.odometry += 1;
        self.log.records.push(Stamped::new(t, record));
        Ok(())
    }

    fn param(&mut self, tokens: &[&str]) {
        let (Some(name), Some(value)) = (tokens.get(1), tokens.get(2)) else { return };
        let num = value.parse::<f64>().ok().filter(|v| v.is_finite());
        match *name {
            "robot_front_laser_max" => self.range_max_param = num.filter(|v| *v > 0.0).or(self.range_max_param),
            "laser_front_laser_fov" => self.fov_param = num.filter(|v| *v > 0.0).or(self.fov_param),
            "robot_frontlaser_offset" => self.laser_offset = num.unwrap_or(self.laser_offset),
            _ => {}
        }
        self.log.params.push((name.to_string(), value.to_string()));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read(text: &str) -> Result<CarmenLog> {
        let dir = std::env::temp_dir().join(format!("sensorkit-carmen-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        // One file per call: tests run in parallel.
        static CALLS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
        let call = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let path = dir.join(format!("t{call}-{}.log", text.len()));
        std::fs::write(&path, text).unwrap();
        let r = read_carmen(&path, &CarmenOptions::default());
        std::fs::remove_file(&path).ok();
        r
    }

    #[test]
    fn flaser_odom_and_param_lines_become_records() {
        let log = read(
            "# comment\nPARAM robot_front_laser_max 10 host 0\nPARAM robot_frontlaser_offset 0.1 host 0\n\
             ODOM 1 2 0 0 0 0 5.0 host 5.0\nFLASER 3 1.0 12.0 2.0 1 2 0.5 1 2 0.5 5.5 host 5.5\n\
             ODOM 2 2 0 0 0 0 0 host 0\nNEFF 3\n",
        )
        .unwrap();
        assert_eq!((log.scans, log.odometry, log.skipped_lines, log.bad_stamps), (1, 2, 2, 1));
        assert_eq!(log.bad_stamp_lines.len(), 1);
        let Record::Scan(scan) = &log.records[1].record else { panic!("{:?}", log.records[1]) };
        // Odd n: 3 beams over 180° are −90°, 0°, 90°.
        assert!((scan.angle_min + PI / 2.0).abs() < 1e-12 && (scan.angle_increment - PI / 2.0).abs() < 1e-12);
        assert_eq!(scan.range_max, 10.0);
        assert_eq!(scan.counts().valid, 2, "12 m is above the PARAM maximum");
        assert_eq!(scan.sensor_pose, Pose2::new(0.1, 0.0, 0.0));
        assert_eq!(log.records[1].t, 5.5);
        assert_eq!(log.records[2].record, Record::Truth { pose: Pose2::new(1.0, 2.0, 0.5) });
        assert_eq!(log.records[0].record, Record::Start { pose: Pose2::new(1.0, 2.0, 0.0), cov: None });
        // The ODOM with stamp 0 keeps the last good time.
        assert_eq!(log.records[3].t, 5.5);
        let Record::Odometry { delta, .. } = log.records[3].record else { panic!() };
        assert!((delta.x - 1.0).abs() < 1e-12);
    }

    #[test]
    fn robotlaser1_lines_carry_their_geometry_and_mounting_pose() {
        let log = read(
            "ROBOTLASER1 0 -1.0 2.0 1.0 20.0 0.01 0 3 1.0 2.0 25.0 0 1.2 0.0 0.0 1.0 0.0 0.0 0 0 0 0 0 7.0 host 7.0\n",
        )
        .unwrap();
        let Record::Scan(scan) = &log.records[0].record else { panic!() };
        assert_eq!((scan.angle_min, scan.angle_increment, scan.range_max), (-1.0, 1.0, 20.0));
        assert_eq!(scan.counts().no_return, 1);
        assert!((scan.sensor_pose.x - 0.2).abs() < 1e-12);
        assert_eq!(log.records[0].t, 7.0);
    }

    #[test]
    fn a_scan_no_laser_gives_is_refused_with_its_line() {
        // A field of view of 100 rad over 3 beams, and a range limit of 1e9 m.
        for bad in [
            "ROBOTLASER1 0 -1.0 100.0 50.0 20.0 0.01 0 3 1.0 2.0 25.0 0 1.2 0.0 0.0 1.0 0.0 0.0 0 0 0 0 0 7.0 host 7.0\n",
            "ROBOTLASER1 0 -1.0 2.0 1.0 1e9 0.01 0 3 1.0 2.0 25.0 0 1.2 0.0 0.0 1.0 0.0 0.0 0 0 0 0 0 7.0 host 7.0\n",
        ] {
            match read(&format!("PARAM a b c 0\n{bad}")) {
                Err(Error::Parse { line, message, .. }) => {
                    assert_eq!(line, 2, "{message}");
                    assert!(message.contains("no laser gives this"), "{message}");
                }
                other => panic!("{bad}: {other:?}"),
            }
        }
    }

    #[test]
    fn malformed_lines_name_the_file_and_line() {
        for bad in ["ODOM 1 x 0 0 0 0 1 h 1\n", "FLASER 5 1 2 3\n", "FLASER x\n", "ROBOTLASER1 0 1\n"] {
            match read(&format!("PARAM a b c 0\n{bad}")) {
                Err(Error::Parse { line, message, .. }) => assert_eq!(line, 2, "{message}"),
                other => panic!("{bad}: {other:?}"),
            }
        }
    }

    #[test]
    fn huge_beam_counts_are_parse_errors_not_panics() {
        let bad = [
            "FLASER 18446744073709551612 1 2 3 4 5 6 7 8 9 10\n",
            "FLASER 18446744073709551615 1 2 3 4 5 6 7 8 9 10\n",
            "FLASER 12 1 2 3 4 5 6 7 8 9 10\n",
            // n = usize::MAX, then m = usize::MAX at the wrapped index.
            "ROBOTLASER1 0 -1.0 2.0 1.0 20.0 0.01 0 18446744073709551615 1.0 2.0 25.0 0 1 0 0 1 0 0 0 0 0 0 0 7 h 7\n",
            "ROBOTLASER1 0 -1.0 2.0 1.0 20.0 0.01 0 3 1.0 2.0 25.0 18446744073709551615 1 0 0 1 0 0 0 0 0 0 0 7 h 7\n",
            "ROBOTLASER1 0 -1.0 2.0 1.0 20.0 0.01 0 3 1.0 2.0 25.0 9223372036854775807 1 0 0 1 0 0 0 0 0 0 0 7 h 7\n",
            "ROBOTLASER1 0 -1.0 2.0 1.0 20.0 0.01 0 3 1.0 2.0 25.0 15 1 0 0 1 0 0 0 0 0 0 0 7 h 7\n",
        ];
        for bad in bad {
            match read(&format!("PARAM a b c 0\n{bad}")) {
                Err(Error::Parse { line, message, .. }) => assert_eq!(line, 2, "{message}"),
                other => panic!("{bad}: {other:?}"),
            }
        }
    }
}
