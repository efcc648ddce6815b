//! MCAP files for Foxglove: a sensor log, and a run's estimate and map, as protobuf messages.
//!
//! Why protobuf: Foxglove's JSON encoding cannot carry `inf` and `NaN`, and a laser scan's
//! "no return" (+∞) and "invalid" (NaN) readings must survive the export unchanged. The
//! messages are Foxglove's own schemas ([`proto`] declares them for encoding, [`schema`] gives
//! each channel its `FileDescriptorSet`), so Foxglove Studio draws them without configuration.
//!
//! Topics (see `INTERFACES.md`): `/scan` (`foxglove.LaserScan`, one per `scan` record, in the
//! `laser` frame, `end_angle` the angle of the last ray), `/tf` (`foxglove.FrameTransform`:
//! `map → odom → base_link → laser`), `/odometry` and `/truth` (`foxglove.PosesInFrame`, one pose
//! per message), `/estimate` (the same for an estimator's trajectory), `/landmarks` and
//! `/features` (`foxglove.SceneUpdate`). Message times are the log's `t` in nanoseconds.
//!
//! Chunks are written uncompressed, so that the crate needs no C compression library.

mod content;
pub mod proto;
mod scene;
pub mod schema;

pub use content::{write_mcap, McapContent};
pub use scene::{landmark_entities, observation_entity, segments_entity};

use sensorkit_core::error::{Error, Result};
use sensorkit_core::geometry::Pose2;
use sensorkit_core::scan::LaserScan;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

/// How many messages an MCAP file got, per topic.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct McapSummary {
    /// Topic → message count.
    pub topics: BTreeMap<String, u64>,
}

impl McapSummary {
    /// Every message.
    pub fn messages(&self) -> u64 {
        self.topics.values().sum()
    }
}

/// The time stamp `t` (s) in nanoseconds, for MCAP's `log_time`.
///
/// # Errors
/// `InvalidInput` when `t` is negative, not finite or beyond the year 2500.
pub fn nanoseconds(t: f64) -> Result<u64> {
    if !(0.0..1.6e10).contains(&t) {
        return Err(Error::invalid(format!("time {t} s cannot be an MCAP time (it needs 0 ≤ t < 1.6e10 s)")));
    }
    Ok((t * 1e9).round() as u64)
}

/// `google.protobuf.Timestamp` of `t` (s).
pub fn timestamp(t: f64) -> Result<proto::Timestamp> {
    let ns = nanoseconds(t)?;
    Ok(proto::Timestamp { seconds: (ns / 1_000_000_000) as i64, nanos: (ns % 1_000_000_000) as i32 })
}

/// A planar pose as a Foxglove pose (z = 0, rotation about z).
pub fn pose(p: &Pose2) -> proto::Pose {
    proto::Pose { position: Some(proto::Vector3 { x: p.x, y: p.y, z: 0.0 }), orientation: Some(yaw(p.theta)) }
}

/// The quaternion of a rotation by `theta` about z.
pub fn yaw(theta: f64) -> proto::Quaternion {
    let h = 0.5 * theta;
    proto::Quaternion { x: 0.0, y: 0.0, z: h.sin(), w: h.cos() }
}

/// An MCAP file being written: channels are added on first use, one schema per message type.
pub struct McapWriter {
    writer: mcap::Writer<BufWriter<File>>,
    path: PathBuf,
    schemas: BTreeMap<&'static str, u16>,
    channels: BTreeMap<String, (u16, u32)>,
    summary: McapSummary,
}

impl McapWriter {
    /// Creates `path` (uncompressed chunks, `profile` empty as Foxglove's own writers leave it).
    ///
    /// # Errors
    /// `Io` when the file cannot be created.
    pub fn create(path: &Path) -> Result<Self> {
        let file = File::create(path).map_err(|source| Error::Io { path: path.into(), source })?;
        let writer = mcap::WriteOptions::new()
            .compression(None)
            .library("sensorkit")
            .create(BufWriter::new(file))
            .map_err(|e| mcap_error(path, e))?;
        Ok(McapWriter {
            writer,
            path: path.into(),
            schemas: BTreeMap::new(),
            channels: BTreeMap::new(),
            summary: McapSummary::default(),
        })
    }

    /// Writes one protobuf message of type `schema` (e.g. `"foxglove.LaserScan"`) on `topic` at `t`.
    ///
    /// # Errors
    /// `InvalidInput` for a bad time or an unknown schema; `Io` on a write error.
    pub fn write<M: prost::Message>(&mut self, topic: &str, schema: &'static str, t: f64, message: &M) -> Result<()> {
        let log_time = nanoseconds(t)?;
        let channel = self.channel(topic, schema)?;
        let (id, sequence) = *channel;
        let header = mcap::records::MessageHeader { channel_id: id, sequence, log_time, publish_time: log_time };
        let path = self.path.clone();
        self.writer.write_to_known_channel(&header, &message.encode_to_vec()).map_err(|e| mcap_error(&path, e))?;
        if let Some(c) = self.channels.get_mut(topic) {
            c.1 = c.1.wrapping_add(1);
        }
        *self.summary.topics.entry(topic.to_string()).or_insert(0) += 1;
        Ok(())
    }

    fn channel(&mut self, topic: &str, schema: &'static str) -> Result<&(u16, u32)> {
        if !self.channels.contains_key(topic) {
            let schema_id = match self.schemas.get(schema) {
                Some(id) => *id,
                None => {
                    let data = schema::descriptor_set(schema)
                        .ok_or_else(|| Error::invalid(format!("no protobuf schema for {schema}")))?;
                    let id =
                        self.writer.add_schema(schema, "protobuf", &data).map_err(|e| mcap_error(&self.path, e))?;
                    self.schemas.insert(schema, id);
                    id
                }
            };
            let id = self
                .writer
                .add_channel(schema_id, topic, "protobuf", &BTreeMap::new())
                .map_err(|e| mcap_error(&self.path, e))?;
            self.channels.insert(topic.to_string(), (id, 0));
        }
        self.channels.get(topic).ok_or_else(|| Error::invalid(format!("no channel {topic}")))
    }

    /// A laser scan in frame `frame_id`, ranges unchanged (∞ and NaN included); the rays are at
    /// `angle_min + i·angle_increment`, so `end_angle` is the angle of the last ray.
    pub fn laser_scan(&mut self, topic: &str, t: f64, frame_id: &str, scan: &LaserScan) -> Result<()> {
        let n = scan.ranges.len();
        let end_angle = scan.angle_min + scan.angle_increment * n.saturating_sub(1) as f64;
        let message = proto::LaserScan {
            timestamp: Some(timestamp(t)?),
            frame_id: frame_id.to_string(),
            pose: Some(pose(&Pose2::identity())),
            start_angle: scan.angle_min,
            end_angle,
            ranges: scan.ranges.clone(),
            intensities: Vec::new(),
        };
        self.write(topic, "foxglove.LaserScan", t, &message)
    }

    /// The transform `parent → child` (`child`'s pose in `parent`) on `/tf`.
    pub fn transform(&mut self, t: f64, parent: &str, child: &str, parent_from_child: &Pose2) -> Result<()> {
        let message = proto::FrameTransform {
            timestamp: Some(timestamp(t)?),
            parent_frame_id: parent.to_string(),
            child_frame_id: child.to_string(),
            translation: Some(proto::Vector3 { x: parent_from_child.x, y: parent_from_child.y, z: 0.0 }),
            rotation: Some(yaw(parent_from_child.theta)),
        };
        self.write("/tf", "foxglove.FrameTransform", t, &message)
    }

    /// Poses in frame `frame_id` as one `foxglove.PosesInFrame` message.
    pub fn poses(&mut self, topic: &str, t: f64, frame_id: &str, poses: &[Pose2]) -> Result<()> {
        let message = proto::PosesInFrame {
            timestamp: Some(timestamp(t)?),
            frame_id: frame_id.to_string(),
            poses: poses.iter().map(pose).collect(),
        };
        self.write(topic, "foxglove.PosesInFrame", t, &message)
    }

    /// A scene update adding or replacing `entities`.
    pub fn scene(&mut self, topic: &str, t: f64, entities: Vec<proto::SceneEntity>) -> Result<()> {
        let message = proto::SceneUpdate { deletions: Vec::new(), entities };
        self.write(topic, "foxglove.SceneUpdate", t, &message)
    }

    /// Writes the summary section and closes the file.
    ///
    /// # Errors
    /// `Io` on a write error.
    pub fn finish(mut self) -> Result<McapSummary> {
        self.writer.finish().map_err(|e| mcap_error(&self.path, e))?;
        Ok(self.summary)
    }
}

fn mcap_error(path: &Path, e: mcap::McapError) -> Error {
    match e {
        mcap::McapError::Io(source) => Error::Io { path: path.into(), source },
        other => Error::invalid(format!("{}: {other}", path.display())),
    }
}
