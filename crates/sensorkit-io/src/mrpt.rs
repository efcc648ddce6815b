//! The MRPT text format of the Intel and Malaga logs: `ODOM` increments and `SCAN` lines.
//!
//! ```text
//! ODOM <step> <t> <dx> <dy> <dphi> <x> <y> <theta>
//! SCAN <step> <t> <sensor_x> <sensor_y> <sensor_z> <sensor_yaw> <aperture> <right_to_left> <max_range> <n> r_1..r_n valid_1..valid_n
//! ```
//!
//! `ODOM` becomes an `odometry` record with the increment `(dx, dy, dphi)` in the previous
//! robot frame (the dead-reckoned pose columns are not needed). `SCAN` becomes a `scan`
//! record: beam i is at `sensor_yaw − aperture/2 + i·aperture/(n−1)` counter-clockwise when
//! `right_to_left = 1` (and clockwise from `sensor_yaw + aperture/2` otherwise); a reading
//! with `valid = 0` becomes NaN; the mounting pose is `(sensor_x, sensor_y, sensor_yaw)`
//! (Malaga's laser is 0.78 m ahead of the robot origin). A time of 0 means "not stored"
//! (all of Intel's `ODOM` lines): such a record takes the time of the next stamped record,
//! which is the scan taken after that motion, and the log's warnings count them.

use super::jsonl::Log;
use super::real_log::{parse_fields, LogBuilder, ReadOptions};
use super::text::numbered_lines;
use sensorkit_core::error::Result;
use sensorkit_core::geometry::Pose2;
use sensorkit_core::log::Record;
use sensorkit_core::scan::LaserScan;
use std::path::Path;

/// Reads an MRPT text log (`.txt` or `.txt.gz`).
pub fn read_mrpt(path: &Path, options: &ReadOptions) -> Result<Log> {
    let mut b = LogBuilder::new(path, options);
    for line in numbered_lines(path)? {
        let (lineno, line) = line?;
        let fields: Vec<&str> = line.split_ascii_whitespace().collect();
        if fields.is_empty() || fields[0].starts_with('#') {
            continue;
        }
        let parsed = match fields[0] {
            "ODOM" => parse_odom(&fields),
            "SCAN" => parse_scan(&fields),
            other => Err(format!("unknown record \"{other}\", expected ODOM or SCAN")),
        };
        match parsed {
            Ok((t, record)) if t > 0.0 => b.push(lineno, t, record)?,
            Ok((_, record)) => b.push_unstamped(record),
            Err(m) => b.malformed(lineno, m)?,
        }
    }
    Ok(b.finish())
}

fn parse_odom(fields: &[&str]) -> std::result::Result<(f64, Record), String> {
    if fields.len() < 6 {
        return Err(format!("ODOM has {} fields, expected at least 6 (ODOM step t dx dy dphi)", fields.len()));
    }
    let v = parse_fields::<f64>(&fields[2..6], 2)?;
    if let Some(x) = v.iter().find(|x| !x.is_finite()) {
        return Err(format!("ODOM value {x} is not finite"));
    }
    Ok((v[0], Record::Odometry { delta: Pose2::new(v[1], v[2], v[3]), cov: None }))
}

fn parse_scan(fields: &[&str]) -> std::result::Result<(f64, Record), String> {
    if fields.len() < 11 {
        return Err(format!("SCAN has {} fields, expected at least 11", fields.len()));
    }
    let h = parse_fields::<f64>(&fields[2..10], 2)?;
    if let Some(x) = h.iter().find(|x| !x.is_finite()) {
        return Err(format!("SCAN header value {x} is not finite"));
    }
    let n: usize = fields[10].parse().map_err(|_| format!("beam count \"{}\" is not an integer", fields[10]))?;
    // `n > fields.len()` first, so that `11 + 2n` cannot overflow.
    if n < 2 || n > fields.len() || fields.len() != 11 + 2 * n {
        let needed = n.checked_mul(2).and_then(|m| m.checked_add(11));
        let needed = needed.map_or_else(|| "more".to_string(), |k| k.to_string());
        return Err(format!("SCAN with n = {n} beams needs {needed} fields, found {}", fields.len()));
    }
    let ranges = parse_fields::<f64>(&fields[11..11 + n], 11)?;
    let valid = parse_fields::<u8>(&fields[11 + n..], 11 + n)?;
    let (t, sx, sy, yaw, aperture, right_to_left, max_range) = (h[0], h[1], h[2], h[4], h[5], h[6], h[7]);
    let step = aperture / (n - 1) as f64;
    let (angle_min, angle_increment) =
        if right_to_left != 0.0 { (-0.5 * aperture, step) } else { (0.5 * aperture, -step) };
    Ok((
        t,
        Record::Scan(LaserScan {
            angle_min,
            angle_increment,
            range_min: 0.0,
            range_max: max_range,
            ranges: ranges.iter().zip(&valid).map(|(&r, &v)| if v != 0 { r } else { f64::NAN }).collect(),
            sensor_pose: Pose2::new(sx, sy, yaw),
            range_sigma: None,
            bearing_sigma: None,
        }),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use sensorkit_core::error::Error;

    #[test]
    fn huge_beam_counts_are_errors_not_panics() {
        for n in ["9223372036854775808", "18446744073709551615", "12"] {
            let line = format!("SCAN 0 1 0 0 0 0 3.14 1 80 {n}");
            let fields: Vec<&str> = line.split_ascii_whitespace().collect();
            let message = parse_scan(&fields).unwrap_err();
            assert!(message.contains("beams needs"), "{message}");
        }
    }

    #[test]
    fn a_huge_beam_count_in_a_file_names_the_line_or_is_skipped_when_lenient() {
        let path = std::env::temp_dir().join(format!("sensorkit-mrpt-huge-{}.txt", std::process::id()));
        let text = "ODOM 0 1 0.1 0 0 0 0 0\nSCAN 0 1 0 0 0 0 3.14 1 80 9223372036854775808\n";
        std::fs::write(&path, text).unwrap();
        let strict = read_mrpt(&path, &ReadOptions::default());
        let lenient = read_mrpt(&path, &ReadOptions { lenient: true, ..ReadOptions::default() });
        std::fs::remove_file(&path).ok();
        match strict {
            Err(Error::Parse { line, .. }) => assert_eq!(line, 2),
            other => panic!("{other:?}"),
        }
        let log = lenient.unwrap();
        assert_eq!((log.records.len(), log.skipped_lines), (1, 1));
    }

    #[test]
    fn a_short_odom_line_says_what_it_needs() {
        let message = parse_odom(&["ODOM", "1", "2"]).unwrap_err();
        assert!(message.contains("at least 6"), "{message}");
        assert!(parse_odom(&["ODOM", "1", "2", "0.1", "0", "0"]).is_ok());
    }
}
