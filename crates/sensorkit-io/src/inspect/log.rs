//! The summary of a sensor log: record types, time span, scan grids, observations.

use sensorkit_core::log::{Record, Stamped};
use serde_json::{json, Map, Value};
use std::collections::BTreeMap;

/// One angle grid of the scans: the same first angle, step, beam count and range limits.
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd)]
struct Grid {
    angle_min: f64,
    angle_increment: f64,
    beams: usize,
    range_min: f64,
    range_max: f64,
}

/// The summary fields of `records`: `records`, `record_types` (count per type), `time`
/// (`start`, `end`, `span` in s, and `decreasing` stamps), `scans` (count, each distinct angle
/// grid with its count and last-ray angle, and the reading classes over every beam),
/// `landmark_observations`, `range_observations`, `sonar_readings`.
pub fn log_fields(records: &[Stamped]) -> Map<String, Value> {
    let mut types: BTreeMap<&str, usize> = BTreeMap::new();
    let mut grids: Vec<(Grid, usize)> = Vec::new();
    let (mut valid, mut invalid, mut no_return, mut too_close) = (0usize, 0usize, 0usize, 0usize);
    let (mut landmarks, mut with_id, mut ranges, mut sonar) = (0usize, 0usize, 0usize, 0usize);
    let mut decreasing = 0usize;
    for (i, s) in records.iter().enumerate() {
        *types.entry(s.record.type_name()).or_insert(0) += 1;
        if i > 0 && s.t < records[i - 1].t {
            decreasing += 1;
        }
        match &s.record {
            Record::Scan(scan) => {
                let g = Grid {
                    angle_min: scan.angle_min,
                    angle_increment: scan.angle_increment,
                    beams: scan.ranges.len(),
                    range_min: scan.range_min,
                    range_max: scan.range_max,
                };
                match grids.iter_mut().find(|(h, _)| *h == g) {
                    Some((_, n)) => *n += 1,
                    None => grids.push((g, 1)),
                }
                let c = scan.counts();
                (valid, invalid, no_return, too_close) =
                    (valid + c.valid, invalid + c.invalid, no_return + c.no_return, too_close + c.too_close);
            }
            Record::Landmarks { observations, .. } => {
                landmarks += observations.len();
                with_id += observations.iter().filter(|o| o.id.is_some()).count();
            }
            Record::Ranges { observations, .. } => ranges += observations.len(),
            Record::Sonar { readings, .. } => sonar += readings.len(),
            _ => {}
        }
    }
    let mut m = Map::new();
    m.insert("records".into(), json!(records.len()));
    m.insert("record_types".into(), json!(types));
    let finite: Vec<f64> = records.iter().map(|s| s.t).filter(|t| t.is_finite()).collect();
    let start = finite.iter().copied().fold(f64::INFINITY, f64::min);
    let end = finite.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    m.insert(
        "time".into(),
        if finite.is_empty() {
            Value::Null
        } else {
            json!({"start": start, "end": end, "span": end - start, "decreasing": decreasing})
        },
    );
    if !grids.is_empty() {
        let count: usize = grids.iter().map(|g| g.1).sum();
        let grids: Vec<Value> = grids
            .iter()
            .map(|(g, n)| {
                json!({"scans": n, "beams": g.beams, "angle_min": g.angle_min, "angle_increment": g.angle_increment,
                       "angle_max": g.angle_min + g.angle_increment * g.beams.saturating_sub(1) as f64,
                       "range_min": g.range_min, "range_max": json_number(g.range_max)})
            })
            .collect();
        m.insert(
            "scans".into(),
            json!({"count": count, "grids": grids,
                   "readings": {"valid": valid, "invalid": invalid, "no_return": no_return, "too_close": too_close}}),
        );
    }
    if landmarks > 0 {
        m.insert("landmark_observations".into(), json!({"count": landmarks, "with_id": with_id}));
    }
    if ranges > 0 {
        m.insert("range_observations".into(), json!(ranges));
    }
    if sonar > 0 {
        m.insert("sonar_readings".into(), json!(sonar));
    }
    m
}

/// A number, or its name (`"inf"`, `"nan"`) when JSON has no number for it.
pub(super) fn json_number(x: f64) -> Value {
    if x.is_finite() {
        json!(x)
    } else if x.is_nan() {
        json!("nan")
    } else if x > 0.0 {
        json!("inf")
    } else {
        json!("-inf")
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use sensorkit_core::geometry::Pose2;
    use sensorkit_core::scan::LaserScan;

    #[test]
    fn a_log_summary_counts_types_grids_readings_and_decreasing_stamps() {
        let scan = |n: usize| {
            Record::Scan(LaserScan {
                angle_min: -1.0,
                angle_increment: 0.5,
                range_min: 0.1,
                range_max: 5.0,
                ranges: [vec![1.0, f64::INFINITY, f64::NAN], vec![2.0; n.saturating_sub(3)]].concat(),
                sensor_pose: Pose2::identity(),
                range_sigma: None,
                bearing_sigma: None,
            })
        };
        let records = vec![
            Stamped::new(1.0, scan(5)),
            Stamped::new(0.5, scan(5)),
            Stamped::new(2.0, scan(4)),
            Stamped::new(3.0, Record::Truth { pose: Pose2::identity() }),
        ];
        let m = log_fields(&records);
        assert_eq!(m["records"], json!(4));
        assert_eq!(m["record_types"], json!({"scan": 3, "truth": 1}));
        assert_eq!(m["time"], json!({"start": 0.5, "end": 3.0, "span": 2.5, "decreasing": 1}));
        let grids = m["scans"]["grids"].as_array().unwrap();
        assert_eq!(grids.len(), 2);
        assert_eq!((grids[0]["scans"].clone(), grids[0]["beams"].clone()), (json!(2), json!(5)));
        assert_eq!(grids[0]["angle_max"], json!(1.0));
        assert_eq!(m["scans"]["readings"], json!({"valid": 8, "invalid": 3, "no_return": 3, "too_close": 0}));
    }
}
