//! Map files: `{"landmarks": [{"id", "kind": "point"|"beacon"|"line", "mean": [..], "cov": [[..]]}]}`.
//!
//! Points and beacons have `mean` `[x, y]`, lines `[rho, alpha]`; `cov` (2×2) may be omitted
//! for a surveyed landmark (zero covariance). Unknown fields are ignored.

use super::jsonl::matrix_json;
use super::text::{create_text, read_text_lines};
use nalgebra::{Matrix2, Vector2};
use sensorkit_core::error::{Error, Result};
use sensorkit_core::map::{Landmark, LandmarkKind, LandmarkMap};
use serde_json::{json, Value};
use std::io::Write;
use std::path::Path;

/// Reads a map file.
pub fn read_map(path: &Path) -> Result<LandmarkMap> {
    let text = read_text_lines(path)?.join("\n");
    let perr = |line: usize, message: String| Error::Parse { path: path.into(), line, message };
    let v: Value = serde_json::from_str(&text).map_err(|e| perr(e.line(), format!("invalid JSON: {e}")))?;
    let arr =
        v.get("landmarks").and_then(Value::as_array).ok_or_else(|| perr(0, "missing array \"landmarks\"".into()))?;
    let mut landmarks = Vec::with_capacity(arr.len());
    for (i, l) in arr.iter().enumerate() {
        landmarks.push(parse_landmark(l).map_err(|m| perr(0, format!("landmark {}: {m}", i + 1)))?);
    }
    LandmarkMap::new(landmarks).map_err(|e| perr(0, e.to_string()))
}

fn pair(v: &Value, what: &str) -> std::result::Result<[f64; 2], String> {
    let a = v.as_array().filter(|a| a.len() == 2).ok_or_else(|| format!("{what} must be 2 numbers"))?;
    let x: Vec<f64> = a
        .iter()
        .map(|x| x.as_f64().filter(|x| x.is_finite()).ok_or_else(|| format!("{what} has a non-finite entry")))
        .collect::<std::result::Result<_, _>>()?;
    Ok([x[0], x[1]])
}

fn parse_landmark(l: &Value) -> std::result::Result<Landmark, String> {
    let id = l.get("id").and_then(Value::as_u64).ok_or("\"id\" must be a non-negative integer")?;
    let kind = match l.get("kind").and_then(Value::as_str) {
        Some("point") => LandmarkKind::Point,
        Some("beacon") => LandmarkKind::Beacon,
        Some("line") => LandmarkKind::Line,
        Some(other) => return Err(format!("\"kind\" must be point, beacon or line, found \"{other}\"")),
        None => return Err("\"kind\" must be point, beacon or line, and is missing or not a string".into()),
    };
    let m = pair(l.get("mean").ok_or("missing \"mean\"")?, "\"mean\"")?;
    let cov = match l.get("cov") {
        None | Some(Value::Null) => Matrix2::zeros(),
        Some(c) => {
            let rows = c.as_array().filter(|a| a.len() == 2).ok_or("\"cov\" must be a 2×2 nested array")?;
            let (r0, r1) = (pair(&rows[0], "\"cov\" row")?, pair(&rows[1], "\"cov\" row")?);
            Matrix2::new(r0[0], r0[1], r1[0], r1[1])
        }
    };
    Ok(Landmark::from_mean(id, kind, Vector2::new(m[0], m[1]), cov))
}

/// Writes a map file.
pub fn write_map(path: &Path, map: &LandmarkMap) -> Result<()> {
    let landmarks: Vec<Value> = map
        .landmarks()
        .iter()
        .map(|l| json!({"id": l.id, "kind": l.kind().name(), "mean": [l.mean().x, l.mean().y], "cov": matrix_json(&l.cov)}))
        .collect();
    let text = serde_json::to_string_pretty(&json!({ "landmarks": landmarks }))
        .map_err(|e| Error::invalid(format!("cannot serialize map: {e}")))?;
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
