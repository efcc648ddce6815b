//! Map files: `{"landmarks": [{"id", "kind": "point"|"beacon"|"line", "mean": [..], "cov": [[..]]}]}`.
//!
//! Points and beacons have `mean` `[x, y]`, lines `[rho, alpha]`; `cov` (2×2) may be omitted
//! for a surveyed landmark (zero covariance). Unknown fields are ignored.

use super::json::{opt_cov, to_sorted_string_pretty};
use super::text::{create_text, read_text_lines};
use nalgebra::{Matrix2, Vector2};
use sensorkit_core::error::{Error, Result};
use sensorkit_core::map::{Landmark, LandmarkKind, LandmarkMap};
use serde::{Deserialize, Serialize};
use std::io::Write;
use std::path::Path;

/// The map file.
#[derive(Serialize, Deserialize)]
struct MapJson {
    landmarks: Vec<LandmarkJson>,
}

/// One landmark of the file.
#[derive(Serialize, Deserialize)]
struct LandmarkJson {
    id: u64,
    /// `point`, `beacon` or `line` (checked with a message naming the landmark).
    kind: String,
    mean: [f64; 2],
    #[serde(default, with = "opt_cov")]
    cov: Option<Matrix2<f64>>,
}

/// Reads a map file.
pub fn read_map(path: &Path) -> Result<LandmarkMap> {
    let text = read_text_lines(path)?.join("\n");
    let perr = |line: usize, message: String| Error::Parse { path: path.into(), line, message };
    let file: MapJson = serde_json::from_str(&text).map_err(|e| perr(e.line(), format!("invalid map: {e}")))?;
    let mut landmarks = Vec::with_capacity(file.landmarks.len());
    for (i, l) in file.landmarks.into_iter().enumerate() {
        landmarks.push(parse_landmark(l).map_err(|m| perr(0, format!("landmark {}: {m}", i + 1)))?);
    }
    LandmarkMap::new(landmarks).map_err(|e| perr(0, e.to_string()))
}

fn parse_landmark(l: LandmarkJson) -> std::result::Result<Landmark, String> {
    let kind = match l.kind.as_str() {
        "point" => LandmarkKind::Point,
        "beacon" => LandmarkKind::Beacon,
        "line" => LandmarkKind::Line,
        other => return Err(format!("\"kind\" must be point, beacon or line, found \"{other}\"")),
    };
    Ok(Landmark::from_mean(l.id, kind, Vector2::new(l.mean[0], l.mean[1]), l.cov.unwrap_or_else(Matrix2::zeros)))
}

/// Writes a map file.
pub fn write_map(path: &Path, map: &LandmarkMap) -> Result<()> {
    let landmarks = map
        .landmarks()
        .iter()
        .map(|l| LandmarkJson {
            id: l.id,
            kind: l.kind().name().into(),
            mean: [l.mean().x, l.mean().y],
            cov: Some(l.cov),
        })
        .collect();
    let text = to_sorted_string_pretty(&MapJson { landmarks });
    let mut w = create_text(path)?;
    let io = |e| Error::Io { path: path.into(), source: e };
    writeln!(w, "{text}").map_err(io)?;
    w.flush().map_err(io)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn maps_round_trip_and_bad_maps_name_the_file() {
        let dir = std::env::temp_dir().join(format!("sensorkit-map-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let map = LandmarkMap::new(vec![
            Landmark::from_mean(1, LandmarkKind::Point, Vector2::new(1.0, 2.0), Matrix2::identity() * 0.01),
            Landmark::from_mean(5, LandmarkKind::Line, Vector2::new(3.0, -0.5), Matrix2::zeros()),
            Landmark::from_mean(9, LandmarkKind::Beacon, Vector2::new(-4.0, 0.0), Matrix2::zeros()),
        ])
        .unwrap();
        let path = dir.join("m.json");
        write_map(&path, &map).unwrap();
        assert_eq!(read_map(&path).unwrap(), map);
        std::fs::write(dir.join("bad.json"), r#"{"landmarks":[{"id":1,"kind":"tree","mean":[0,0]}]}"#).unwrap();
        let e = read_map(&dir.join("bad.json")).unwrap_err().to_string();
        assert!(e.contains("bad.json") && e.contains("kind"), "{e}");
        std::fs::write(
            dir.join("dup.json"),
            r#"{"landmarks":[{"id":1,"kind":"point","mean":[0,0]},{"id":1,"kind":"point","mean":[1,0]}]}"#,
        )
        .unwrap();
        assert!(read_map(&dir.join("dup.json")).is_err());
        std::fs::remove_dir_all(dir).ok();
    }
}
