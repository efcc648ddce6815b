//! PLY point clouds (Stanford format): ASCII and binary, optionally `.gz`.
//!
//! The `vertex` element is read (it must be the first element); `x y z` are required,
//! `red green blue` (uchar) and `intensity` are kept, other properties are skipped.
//! Faces and later elements are ignored.

use super::cloud_util::{binary_err, colours, next_line, parse_err, read_bytes};
use sensorkit_core::error::{Error, Result};
use sensorkit_sensors::cloud::PointCloud;
use std::io::Write;
use std::path::Path;

#[derive(Clone, Copy, PartialEq)]
enum Format {
    Ascii,
    Little,
    Big,
}

/// A scalar property: its name, its size in bytes, and whether it is a float / signed.
struct Property {
    name: String,
    size: usize,
    float: bool,
    signed: bool,
}

fn property_type(t: &str) -> Option<(usize, bool, bool)> {
    Some(match t {
        "char" | "int8" => (1, false, true),
        "uchar" | "uint8" => (1, false, false),
        "short" | "int16" => (2, false, true),
        "ushort" | "uint16" => (2, false, false),
        "int" | "int32" => (4, false, true),
        "uint" | "uint32" => (4, false, false),
        "float" | "float32" => (4, true, true),
        "double" | "float64" => (8, true, true),
        _ => return None,
    })
}

/// Reads a PLY file (ASCII, binary little- or big-endian; `.gz` is decompressed).
///
/// A truncated file, or a header that promises more vertices than the file holds, is an
/// [`Error::Parse`] naming the line (ASCII) or the byte offset (binary); nothing is allocated
/// for vertices the data cannot hold.
pub fn read_ply(path: &Path) -> Result<PointCloud> {
    let bytes = read_bytes(path)?;
    parse_ply(path, &bytes)
}

fn parse_ply(path: &Path, bytes: &[u8]) -> Result<PointCloud> {
    let mut pos = 0;
    let mut line_no = 0;
    let mut format = None;
    let mut vertices: Option<usize> = None;
    let mut vertex_line = 0;
    let mut in_vertex = false;
    let mut seen_element = false;
    let mut props: Vec<Property> = Vec::new();
    loop {
        let Some(raw) = next_line(bytes, &mut pos) else {
            return Err(parse_err(path, line_no + 1, "end of file before end_header"));
        };
        line_no += 1;
        let line = String::from_utf8_lossy(raw);
        let tok: Vec<&str> = line.split_whitespace().collect();
        if line_no == 1 {
            if tok.first() != Some(&"ply") {
                return Err(parse_err(path, 1, "not a PLY file (first line is not \"ply\")"));
            }
            continue;
        }
        match tok.as_slice() {
            ["format", f, ..] => {
                format = Some(match *f {
                    "ascii" => Format::Ascii,
                    "binary_little_endian" => Format::Little,
                    "binary_big_endian" => Format::Big,
                    other => return Err(parse_err(path, line_no, format!("unknown format {other:?}"))),
                })
            }
            ["comment", ..] | ["obj_info", ..] => {}
            ["element", name, count] => {
                let count: usize =
                    count.parse().map_err(|_| parse_err(path, line_no, format!("bad element count {count:?}")))?;
                in_vertex = *name == "vertex";
                if in_vertex {
                    if seen_element {
                        return Err(parse_err(path, line_no, "the vertex element must come first"));
                    }
                    vertices = Some(count);
                    vertex_line = line_no;
                }
                seen_element = true;
            }
            ["property", "list", ..] if in_vertex => {
                return Err(parse_err(path, line_no, "list properties in vertices are not supported"))
            }
            ["property", t, name] if in_vertex => {
                let (size, float, signed) =
                    property_type(t).ok_or_else(|| parse_err(path, line_no, format!("unknown property type {t:?}")))?;
                props.push(Property { name: name.to_string(), size, float, signed });
            }
            ["property", ..] => {}
            ["end_header"] => break,
            [] => {}
            _ => return Err(parse_err(path, line_no, format!("unexpected header line {:?}", line.trim()))),
        }
    }
    let format = format.ok_or_else(|| parse_err(path, line_no, "header has no format line"))?;
    let n = vertices.ok_or_else(|| parse_err(path, line_no, "header has no vertex element"))?;
    let find = |name: &str| props.iter().position(|p| p.name == name);
    let (Some(ix), Some(iy), Some(iz)) = (find("x"), find("y"), find("z")) else {
        return Err(parse_err(path, line_no, "vertex needs x, y and z properties"));
    };
    let colour = match (find("red"), find("green"), find("blue")) {
        (Some(r), Some(g), Some(b)) => Some([r, g, b]),
        _ => None,
    };
    let iint = find("intensity");
    let step: usize = props.iter().map(|p| p.size).sum();
    // The header's count is checked against the data before anything is allocated, and the
    // reservation never exceeds what the data can hold.
    let data = &bytes[pos.min(bytes.len())..];
    let capacity = if format == Format::Ascii {
        n.min(data.split(|&b| b == b'\n').count())
    } else {
        let need = n
            .checked_mul(step)
            .ok_or_else(|| parse_err(path, vertex_line, format!("{n} vertices of {step} bytes overflow")))?;
        if data.len() < need {
            return Err(binary_err(
                path,
                bytes.len(),
                format!(
                    "header promises {n} vertices of {step} bytes, the file ends after {}",
                    data.len() / step.max(1)
                ),
            ));
        }
        n.min(data.len() / step.max(1))
    };
    let mut cloud = PointCloud {
        points: Vec::with_capacity(capacity),
        width: n,
        height: 1,
        rgb: colour.map(|_| Vec::with_capacity(capacity)),
        intensity: iint.map(|_| Vec::with_capacity(capacity)),
        label: None,
    };
    let mut values = vec![0f64; props.len()];
    for k in 0..n {
        if format == Format::Ascii {
            let Some(raw) = next_line(bytes, &mut pos) else {
                return Err(parse_err(
                    path,
                    line_no + 1,
                    format!("header promises {n} vertices, the file ends after {k}"),
                ));
            };
            line_no += 1;
            let text = String::from_utf8_lossy(raw);
            let mut tok = text.split_whitespace();
            for (i, p) in props.iter().enumerate() {
                let t = tok
                    .next()
                    .ok_or_else(|| parse_err(path, line_no, format!("vertex {k}: missing value for {}", p.name)))?;
                values[i] = t
                    .parse::<f64>()
                    .map_err(|_| parse_err(path, line_no, format!("vertex {k}: bad value {t:?} for {}", p.name)))?;
            }
        } else {
            // `data` holds `n · step` bytes (checked above), so no offset below overflows.
            let mut off = k * step;
            for (i, p) in props.iter().enumerate() {
                values[i] = binary_scalar(&data[off..off + p.size], p, format == Format::Big);
                off += p.size;
            }
        }
        cloud.points.push([values[ix] as f32, values[iy] as f32, values[iz] as f32]);
        if let (Some([r, g, b]), Some(v)) = (colour, cloud.rgb.as_mut()) {
            let c = |x: f64| (x.clamp(0.0, 255.0) as u32) & 0xFF;
            v.push((c(values[r]) << 16) | (c(values[g]) << 8) | c(values[b]));
        }
        if let (Some(i), Some(v)) = (iint, cloud.intensity.as_mut()) {
            v.push(values[i] as f32);
        }
    }
    Ok(cloud)
}

fn binary_scalar(b: &[u8], p: &Property, big: bool) -> f64 {
    let mut buf = [0u8; 8];
    if big {
        buf[8 - p.size..].copy_from_slice(b);
        buf.reverse();
    } else {
        buf[..p.size].copy_from_slice(b);
    }
    let raw = u64::from_le_bytes(buf);
    match (p.float, p.size, p.signed) {
        (true, 4, _) => f64::from(f32::from_bits(raw as u32)),
        (true, _, _) => f64::from_bits(raw),
        (false, 1, true) => f64::from(raw as u8 as i8),
        (false, 2, true) => f64::from(raw as u16 as i16),
        (false, 4, true) => f64::from(raw as u32 as i32),
        (false, _, _) => raw as f64,
    }
}

/// Writes a cloud as PLY (`ascii`, or `binary_little_endian` when `binary`; `.gz` paths are
/// compressed), with `red green blue` by plane when `labels` are given (−1 grey), or the
/// cloud's own colour.
pub fn write_ply(path: &Path, cloud: &PointCloud, labels: Option<&[i32]>, binary: bool) -> Result<()> {
    let rgb = colours(cloud, labels)?;
    let mut out = super::create_text(path)?;
    let io = |e| Error::Io { path: path.to_path_buf(), source: e };
    let format = if binary { "binary_little_endian" } else { "ascii" };
    write!(
        out,
        "ply\nformat {format} 1.0\nelement vertex {}\nproperty float x\nproperty float y\nproperty float z\n",
        cloud.len()
    )
    .map_err(io)?;
    if rgb.is_some() {
        write!(out, "property uchar red\nproperty uchar green\nproperty uchar blue\n").map_err(io)?;
    }
    writeln!(out, "end_header").map_err(io)?;
    for (i, p) in cloud.points.iter().enumerate() {
        let c = rgb.as_ref().map(|c| [(c[i] >> 16) as u8, (c[i] >> 8) as u8, c[i] as u8]);
        if binary {
            for v in p {
                out.write_all(&v.to_le_bytes()).map_err(io)?;
            }
            if let Some(c) = c {
                out.write_all(&c).map_err(io)?;
            }
        } else {
            write!(out, "{} {} {}", p[0], p[1], p[2]).map_err(io)?;
            if let Some(c) = c {
                write!(out, " {} {} {}", c[0], c[1], c[2]).map_err(io)?;
            }
            writeln!(out).map_err(io)?;
        }
    }
    out.flush().map_err(io)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ply_round_trips_in_ascii_and_binary() {
        let dir = std::env::temp_dir().join(format!("sensorkit-ply-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let cloud = PointCloud::from_points(vec![[1.0, 2.0, 3.0], [-0.5, 0.125, 7.0], [f32::NAN, 0.0, 0.0]]);
        for (name, binary) in [("a.ply", false), ("b.ply.gz", true)] {
            let path = dir.join(name);
            write_ply(&path, &cloud, Some(&[0, 1, -1]), binary).unwrap();
            let back = read_ply(&path).unwrap();
            assert_eq!(back.points[..2], cloud.points[..2]);
            assert!(back.points[2][0].is_nan());
            assert_eq!(back.rgb.as_ref().unwrap()[2], 0x808080);
        }
    }

    #[test]
    fn truncated_ply_names_the_line_or_the_byte() {
        let text = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nend_header\n1 2 3\n4 5 6\n";
        match parse_ply(Path::new("t.ply"), text.as_bytes()).unwrap_err() {
            Error::Parse { line, message, .. } => {
                assert!(line == 10 && message.contains("promises 3"), "{line} {message}")
            }
            e => panic!("{e}"),
        }
        let mut bin = b"ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\nend_header\n".to_vec();
        bin.extend_from_slice(&[0u8; 20]);
        match parse_ply(Path::new("b.ply"), &bin).unwrap_err() {
            Error::Parse { line: 0, message, .. } => assert!(message.contains("byte offset"), "{message}"),
            e => panic!("{e}"),
        }
        // Big-endian float 1.0 = 3F 80 00 00.
        let mut be = b"ply\nformat binary_big_endian 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n".to_vec();
        for _ in 0..3 {
            be.extend_from_slice(&[0x3F, 0x80, 0, 0]);
        }
        assert_eq!(parse_ply(Path::new("be.ply"), &be).unwrap().points[0], [1.0, 1.0, 1.0]);
        assert!(parse_ply(Path::new("x.ply"), b"plx\n").is_err());
    }

    #[test]
    fn every_truncation_of_a_ply_is_an_error_or_a_cloud_never_a_panic() {
        let dir = std::env::temp_dir().join(format!("sensorkit-ply-cut-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let cloud = PointCloud::from_points(vec![[1.0, 2.0, 3.0], [-4.0, 5.0, 6.0]]);
        for binary in [false, true] {
            let path = dir.join(if binary { "b.ply" } else { "a.ply" });
            write_ply(&path, &cloud, Some(&[0, 1]), binary).unwrap();
            let bytes = std::fs::read(&path).unwrap();
            for n in 0..bytes.len() {
                let r = parse_ply(&path, &bytes[..n]);
                assert!(
                    r.is_err() || (!binary && n + 12 > bytes.len()),
                    "binary {binary}, {n} of {} bytes",
                    bytes.len()
                );
            }
        }
    }

    #[test]
    fn a_tiny_ply_claiming_10_to_the_15_vertices_is_an_error_not_an_abort() {
        for format in ["ascii", "binary_little_endian"] {
            let text = format!("ply\nformat {format} 1.0\nelement vertex 1000000000000000\nproperty float x\nproperty float y\nproperty float z\nend_header\n1 2 3\n");
            match parse_ply(Path::new("big.ply"), text.as_bytes()) {
                Err(Error::Parse { line, message, .. }) if format == "ascii" => {
                    assert!(line == 9 && message.contains("ends after 1"), "{line} {message}")
                }
                Err(Error::Parse { line, message, .. }) => {
                    assert!(line == 0 && message.contains("byte offset"), "{message}")
                }
                other => panic!("{format}: {:?}", other.map(|c| c.len())),
            }
        }
        // n × step overflows: 2^62 vertices of 12 bytes, named at the element line.
        let text = format!("ply\nformat binary_big_endian 1.0\nelement vertex {}\nproperty float x\nproperty float y\nproperty float z\nend_header\n", 1usize << 62);
        match parse_ply(Path::new("ovf.ply"), text.as_bytes()) {
            Err(Error::Parse { line, message, .. }) => assert!(line == 3 && message.contains("overflow"), "{message}"),
            other => panic!("{:?}", other.map(|c| c.len())),
        }
    }
}
