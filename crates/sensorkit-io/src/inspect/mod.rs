//! What a file holds, as a JSON summary (`sensorkit inspect FILE`).
//!
//! The kind is picked by name first (clouds, images, PFM, MCAP, maps, trajectories, the UCI
//! sonar ring, the Victoria Park graph), then by content through [`crate::detect_log_format`]
//! for logs. A text file that no reader takes is summarized as text (its lines), so that every
//! file of a data set gets an answer; a file that a reader takes but cannot parse is an error
//! naming the file and line.

mod log;

pub use log::log_fields;

use crate::any::{detect_log_format, read_any_log, LogFormat};
use crate::cloud_file::read_cloud;
use crate::real_log::ReadOptions;
use crate::text::read_bytes;
use log::json_number;
use sensorkit_core::error::{Error, Result};
use serde_json::{json, Map, Value};
use std::collections::BTreeMap;
use std::path::Path;

/// The summary of one file.
#[derive(Debug, Clone, PartialEq)]
pub struct Inspection {
    /// `log`, `cloud`, `image`, `pfm`, `mcap`, `map`, `trajectory`, `sonar_ring`, `graph` or `text`.
    pub kind: &'static str,
    /// The kind's fields (see [`inspect_file`]).
    pub fields: Map<String, Value>,
}

impl Inspection {
    /// `{"kind", …fields}`.
    pub fn to_json(&self) -> Value {
        let mut m = Map::new();
        m.insert("kind".into(), json!(self.kind));
        m.extend(self.fields.clone());
        Value::Object(m)
    }
}

/// The lower-case file name without a trailing `.gz`.
fn stem(path: &Path) -> String {
    let name = path.file_name().map(|n| n.to_string_lossy().to_lowercase()).unwrap_or_default();
    name.strip_suffix(".gz").unwrap_or(&name).to_string()
}

/// Summarizes `path`:
/// - a log (any format of [`read_any_log`]): `format` and [`log_fields`] (record types and
///   counts, time span, scan angle grids and beam counts, reading classes, observations);
/// - a cloud (PCD, PLY, KITTI `.bin`): `points`, `valid_points`, `width`, `height`, `fields`, `bounds`;
/// - an image (PNG, JPEG, PGM/PPM): `width`, `height`, `channels`, `bit_depth`;
/// - a PFM: `width`, `height`, `finite`, `infinite`; an MCAP file: its `topics` with schema and count;
/// - a map: `landmarks` per kind; a trajectory (`.tum`, or trajectory JSON Lines): `poses`, `time`, `path_length`;
/// - anything else that is text: `lines` and `bytes`.
///
/// # Errors
/// `Io` when the file cannot be read; `Parse` (file and line) when a reader rejects it.
pub fn inspect_file(path: &Path) -> Result<Inspection> {
    let name = stem(path);
    let ext = name.rsplit('.').next().unwrap_or("");
    let mut fields = Map::new();
    fields.insert("file".into(), json!(path.display().to_string()));
    let bytes = std::fs::metadata(path).map_err(|source| Error::Io { path: path.into(), source })?.len();
    fields.insert("bytes".into(), json!(bytes));
    let kind = match ext {
        "pcd" | "ply" | "bin" => {
            cloud_fields(path, ext, &mut fields)?;
            "cloud"
        }
        "png" | "jpg" | "jpeg" | "pgm" | "ppm" | "pnm" => {
            image_fields(path, &mut fields)?;
            "image"
        }
        "pfm" => {
            let img = crate::pfm::read_pfm(path)?;
            let finite = img.as_slice().iter().filter(|v| v.is_finite()).count();
            let infinite = img.as_slice().iter().filter(|v| v.is_infinite()).count();
            fields.extend(obj(
                json!({"width": img.width(), "height": img.height(), "finite": finite, "infinite": infinite}),
            ));
            "pfm"
        }
        "mcap" => {
            mcap_fields(path, &mut fields)?;
            "mcap"
        }
        "tum" => {
            trajectory_fields(path, &mut fields)?;
            "trajectory"
        }
        "json" => {
            let map = crate::map::read_map(path)?;
            let mut kinds: BTreeMap<&str, usize> = BTreeMap::new();
            for l in map.landmarks() {
                *kinds.entry(l.kind().name()).or_insert(0) += 1;
            }
            fields.extend(obj(json!({"landmarks": map.len(), "kinds": kinds})));
            "map"
        }
        "csv" if name.contains("sensor_readings") => {
            let ring = crate::uci_sonar::read_uci_sonar(path)?;
            let mut labels: BTreeMap<&str, usize> = BTreeMap::new();
            for l in &ring.labels {
                *labels.entry(l.as_str()).or_insert(0) += 1;
            }
            fields.extend(log_fields(&ring.records));
            fields.insert("labels".into(), json!(labels));
            "sonar_ring"
        }
        _ if name.contains("gtsam_graph") => {
            let g = crate::victoria_graph::read_victoria_graph(path)?;
            fields.extend(obj(
                json!({"odometry": g.odometry.len(), "sightings": g.sightings.len(), "poses": g.pose_count()}),
            ));
            "graph"
        }
        _ => return other_fields(path, &name, fields),
    };
    Ok(Inspection { kind, fields })
}

fn obj(v: Value) -> Map<String, Value> {
    match v {
        Value::Object(m) => m,
        _ => Map::new(),
    }
}

/// A log when a log reader recognizes it (a trajectory JSON Lines file when its records have
/// poses but no type), else text.
fn other_fields(path: &Path, name: &str, mut fields: Map<String, Value>) -> Result<Inspection> {
    if name.ends_with(".jsonl") && first_line_is_trajectory(path)? {
        trajectory_fields(path, &mut fields)?;
        return Ok(Inspection { kind: "trajectory", fields });
    }
    if let Ok(format) = detect_log_format(path) {
        let log = read_any_log(path, &ReadOptions::default())?;
        fields.insert("format".into(), json!(format_name(format)));
        fields.extend(log_fields(&log.records));
        fields.insert("warnings".into(), json!(log.warnings.len()));
        fields.insert("skipped_lines".into(), json!(log.skipped_lines));
        return Ok(Inspection { kind: "log", fields });
    }
    let data = read_bytes(path)?;
    match std::str::from_utf8(&data) {
        Ok(text) => {
            fields.insert("lines".into(), json!(text.lines().count()));
            fields.insert("note".into(), json!("text that no sensorkit reader takes as a log, cloud, image or map"));
            Ok(Inspection { kind: "text", fields })
        }
        Err(_) => Err(Error::Parse {
            path: path.into(),
            line: 1,
            message: "not a format sensorkit reads (logs, clouds, images, PFM, MCAP, maps, trajectories)".into(),
        }),
    }
}

fn format_name(f: LogFormat) -> &'static str {
    match f {
        LogFormat::JsonLines => "jsonl",
        LogFormat::BreezySlam => "breezyslam",
        LogFormat::Mrpt => "mrpt",
        LogFormat::VictoriaPark => "victoria_park",
        LogFormat::Plaza => "plaza",
        LogFormat::Carmen => "carmen",
        LogFormat::VictoriaGraph => "victoria_graph",
    }
}

fn first_line_is_trajectory(path: &Path) -> Result<bool> {
    use std::io::BufRead;
    let reader = crate::text::open_text(path)?;
    let first = reader.lines().next().transpose().map_err(|source| Error::Io { path: path.into(), source })?;
    Ok(first
        .and_then(|l| serde_json::from_str::<Value>(&l).ok())
        .is_some_and(|v| v.get("pose").is_some() && v.get("type").is_none()))
}

fn trajectory_fields(path: &Path, fields: &mut Map<String, Value>) -> Result<()> {
    let t = crate::trajectory::read_trajectory(path, None)?;
    let (start, end) = (t.points.first().map(|p| p.t), t.points.last().map(|p| p.t));
    fields.insert("poses".into(), json!(t.len()));
    fields.insert("with_covariance".into(), json!(t.points.iter().filter(|p| p.cov.is_some()).count()));
    fields.insert("time".into(), json!({"start": start, "end": end}));
    fields.insert("path_length".into(), json!(t.path_length()));
    Ok(())
}

fn cloud_fields(path: &Path, ext: &str, fields: &mut Map<String, Value>) -> Result<()> {
    let c = read_cloud(path)?;
    let mut names = vec!["x", "y", "z"];
    if c.rgb.is_some() {
        names.push("rgb");
    }
    if c.intensity.is_some() {
        names.push("intensity");
    }
    if c.label.is_some() {
        names.push("label");
    }
    let valid: Vec<&[f32; 3]> = c.points.iter().filter(|p| p.iter().all(|v| v.is_finite())).collect();
    let mut lo = [f32::INFINITY; 3];
    let mut hi = [f32::NEG_INFINITY; 3];
    for p in &valid {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let bounds = if valid.is_empty() { Value::Null } else { json!({"min": lo, "max": hi}) };
    fields.extend(obj(json!({"format": ext, "points": c.points.len(), "valid_points": valid.len(), "width": c.width,
        "height": c.height, "organized": c.height > 1, "fields": names, "bounds": bounds})));
    Ok(())
}

fn image_fields(path: &Path, fields: &mut Map<String, Value>) -> Result<()> {
    let data = read_bytes(path)?;
    let parse = |message: String| Error::Parse { path: path.into(), line: 1, message };
    let img = image::load_from_memory(&data).map_err(|e| parse(format!("not a readable image: {e}")))?;
    let color = img.color();
    let bit_depth = color.bits_per_pixel() / u16::from(color.channel_count());
    fields.extend(obj(json!({"width": img.width(), "height": img.height(), "channels": color.channel_count(),
        "bit_depth": bit_depth, "color": format!("{color:?}")})));
    if bit_depth == 16 && color.channel_count() == 1 {
        fields.insert("note".into(), json!("16-bit single channel: a depth image for `sensorkit planes`"));
    }
    Ok(())
}

fn mcap_fields(path: &Path, fields: &mut Map<String, Value>) -> Result<()> {
    let data = read_bytes(path)?;
    let parse = |message: String| Error::Parse { path: path.into(), line: 1, message };
    let summary = mcap::Summary::read(&data)
        .map_err(|e| parse(format!("not a readable MCAP file: {e}")))?
        .ok_or_else(|| parse("an MCAP file without a summary section".into()))?;
    let counts = summary.stats.as_ref().map(|s| s.channel_message_counts.clone()).unwrap_or_default();
    let mut topics = Map::new();
    for (id, channel) in &summary.channels {
        let schema = channel.schema.as_ref().map(|s| s.name.clone());
        topics.insert(
            channel.topic.clone(),
            json!({"schema": schema, "encoding": channel.message_encoding, "messages": counts.get(id).copied().unwrap_or(0)}),
        );
    }
    let (start, end) = summary.stats.as_ref().map_or((Value::Null, Value::Null), |s| {
        (json_number(s.message_start_time as f64 * 1e-9), json_number(s.message_end_time as f64 * 1e-9))
    });
    fields.extend(obj(json!({"topics": topics, "time": {"start": start, "end": end}})));
    Ok(())
}
