//! What goes into an MCAP file: a log's records, and optionally a run's trajectories, features and map.

use super::scene::{landmark_entities, observation_entity, segments_entity};
use super::{McapSummary, McapWriter};
use sensorkit_core::error::Result;
use sensorkit_core::geometry::{Point2, Pose2, Segment2};
use sensorkit_core::log::{Record, Stamped};
use sensorkit_core::map::LandmarkMap;
use sensorkit_core::trajectory::Trajectory;
use std::path::Path;

/// The streams of one MCAP file. Only `records` is needed; `sensorkit convert` gives the log and
/// its dead reckoning, `sensorkit run --mcap` adds the estimate, the extracted lines and the map.
#[derive(Debug, Clone, Copy)]
pub struct McapContent<'a> {
    /// The log: `scan` → `/scan`, `truth` → `/truth` (frame `map`), `landmarks` → `/features`.
    pub records: &'a [Stamped],
    /// Dead reckoning, the pose of `base_link` in `odom`: `/tf` and `/odometry`.
    pub odometry: Option<&'a Trajectory>,
    /// An estimate of the pose of `base_link` in `map`: `/estimate`, and `/tf` `map → odom` as
    /// `estimate ⊕ ⊖odometry` (identity once at the start when there is none).
    pub estimate: Option<&'a Trajectory>,
    /// Segments extracted from each scan at time `t`, in the `laser` frame: `/features`.
    pub features: &'a [(f64, Vec<Segment2>)],
    /// A map in the `map` frame, written once at the last time on `/landmarks`.
    pub map: Option<&'a LandmarkMap>,
}

#[derive(Clone, Copy)]
enum Event {
    Record(usize),
    Odometry(usize),
    Estimate(usize),
    Features(usize),
}

/// Writes `content` to `path` in time order and returns the message count per topic.
///
/// # Errors
/// `InvalidInput` for a negative or non-finite time stamp; `Io` when the file cannot be written.
pub fn write_mcap(path: &Path, content: &McapContent) -> Result<McapSummary> {
    let mut events: Vec<(f64, Event)> = Vec::new();
    for (i, s) in content.records.iter().enumerate() {
        if matches!(s.record, Record::Scan(_) | Record::Truth { .. } | Record::Landmarks { .. }) {
            events.push((s.t, Event::Record(i)));
        }
    }
    if let Some(o) = content.odometry {
        events.extend(o.points.iter().enumerate().map(|(i, p)| (p.t, Event::Odometry(i))));
    }
    if let Some(e) = content.estimate {
        events.extend(e.points.iter().enumerate().map(|(i, p)| (p.t, Event::Estimate(i))));
    }
    events.extend(content.features.iter().enumerate().map(|(i, f)| (f.0, Event::Features(i))));
    events.sort_by(|a, b| a.0.total_cmp(&b.0));

    let mut w = McapWriter::create(path)?;
    let t0 = events.first().map_or(0.0, |e| e.0);
    let t_end = events.last().map_or(0.0, |e| e.0);
    if content.estimate.is_none() {
        w.transform(t0, "map", "odom", &Pose2::identity())?;
    }
    for (t, event) in events {
        match event {
            Event::Record(i) => match &content.records[i].record {
                Record::Scan(scan) => {
                    w.transform(t, "base_link", "laser", &scan.sensor_pose)?;
                    w.laser_scan("/scan", t, "laser", scan)?;
                }
                Record::Truth { pose } => w.poses("/truth", t, "map", &[*pose])?,
                Record::Landmarks { observations, .. } => {
                    let points: Vec<Point2> = observations
                        .iter()
                        .filter(|o| o.range.is_finite() && o.bearing.is_finite())
                        .map(|o| Point2::new(o.range * o.bearing.cos(), o.range * o.bearing.sin()))
                        .collect();
                    w.scene("/features", t, vec![observation_entity(t, "base_link", "landmarks", &points)?])?;
                }
                _ => {}
            },
            Event::Odometry(i) => {
                if let Some(p) = content.odometry.map(|o| o.points[i].pose) {
                    w.transform(t, "odom", "base_link", &p)?;
                    w.poses("/odometry", t, "odom", &[p])?;
                }
            }
            Event::Estimate(i) => {
                if let Some(p) = content.estimate.map(|e| e.points[i].pose) {
                    let map_from_odom = match content.odometry.and_then(|o| o.pose_at(t)) {
                        Some(odo) => p.compose(&odo.inverse()),
                        None => p,
                    };
                    w.transform(t, "map", "odom", &map_from_odom)?;
                    w.poses("/estimate", t, "map", &[p])?;
                }
            }
            Event::Features(i) => {
                let segments = &content.features[i].1;
                w.scene("/features", t, vec![segments_entity(t, "laser", "lines", segments, [0.84, 0.15, 0.16])?])?;
            }
        }
    }
    if let Some(map) = content.map {
        let extent = extent(content);
        w.scene("/landmarks", t_end, landmark_entities(t_end, "map", map, extent)?)?;
    }
    w.finish()
}

/// The box around every estimated, dead-reckoned and true position, 2 m wider on each side.
fn extent(content: &McapContent) -> (Point2, Point2) {
    let mut lo = Point2::new(f64::INFINITY, f64::INFINITY);
    let mut hi = Point2::new(f64::NEG_INFINITY, f64::NEG_INFINITY);
    let truth = content.records.iter().filter_map(|s| match s.record {
        Record::Truth { pose } => Some(pose),
        _ => None,
    });
    let poses = content.estimate.into_iter().chain(content.odometry).flat_map(|t| t.points.iter().map(|p| p.pose));
    for p in poses.chain(truth).filter(|p| p.x.is_finite() && p.y.is_finite()) {
        lo = Point2::new(lo.x.min(p.x), lo.y.min(p.y));
        hi = Point2::new(hi.x.max(p.x), hi.y.max(p.y));
    }
    if !(lo.x <= hi.x) {
        return (Point2::new(-10.0, -10.0), Point2::new(10.0, 10.0));
    }
    (Point2::new(lo.x - 2.0, lo.y - 2.0), Point2::new(hi.x + 2.0, hi.y + 2.0))
}

#[cfg(test)]
mod tests {
    use super::*;
    use sensorkit_core::scan::LaserScan;

    fn scan(ranges: Vec<f64>) -> Record {
        Record::Scan(LaserScan {
            angle_min: -1.0,
            angle_increment: 0.5,
            range_min: 0.1,
            range_max: 10.0,
            ranges,
            sensor_pose: Pose2::new(0.1, 0.0, 0.0),
            range_sigma: None,
            bearing_sigma: None,
        })
    }

    #[test]
    fn a_log_with_two_scans_and_a_truth_gets_one_message_per_record_and_transforms() {
        let records = vec![
            Stamped::new(0.0, scan(vec![1.0, f64::INFINITY, f64::NAN, 2.0, 3.0])),
            Stamped::new(0.1, Record::Truth { pose: Pose2::new(1.0, 2.0, 0.3) }),
            Stamped::new(0.2, scan(vec![1.0; 5])),
        ];
        let dir = std::env::temp_dir().join(format!("sensorkit-mcap-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("two_scans.mcap");
        let content = McapContent { records: &records, odometry: None, estimate: None, features: &[], map: None };
        let summary = write_mcap(&path, &content).unwrap();
        assert_eq!(summary.topics.get("/scan"), Some(&2));
        assert_eq!(summary.topics.get("/truth"), Some(&1));
        // map → odom once, base_link → laser with each scan.
        assert_eq!(summary.topics.get("/tf"), Some(&3));
        let bytes = std::fs::read(&path).unwrap();
        assert_eq!(&bytes[..8], b"\x89MCAP0\r\n");
        let bad = [Stamped::new(-1.0, scan(vec![1.0]))];
        let content = McapContent { records: &bad, ..content };
        assert!(write_mcap(&dir.join("bad.mcap"), &content).is_err());
    }
}
