//! PCD point clouds (PCL's format, v0.7): ASCII and binary, organized or not, optionally `.gz`.
//!
//! Fields `x y z` are required; `rgb`/`rgba` (packed colour, as `U` or as the bits of an `F`),
//! `intensity` and `label` are kept when present; other fields are skipped.
//! `binary_compressed` (LZF) data is refused with a clear error.

use super::cloud_util::{binary_err, colours, next_line, parse_err, read_bytes};
use sensorkit_core::error::{Error, Result};
use sensorkit_sensors::cloud::PointCloud;
use std::io::Write;
use std::path::Path;

/// One field of a PCD header.
#[derive(Debug, Clone)]
struct Field {
    name: String,
    size: usize,
    kind: u8,
    count: usize,
}

#[derive(Clone, Copy, PartialEq)]
enum Encoding {
    Ascii,
    Binary,
}

/// Reads a PCD file (ASCII or binary; `.gz` is decompressed).
///
/// Invalid points (NaN) are kept, so that an organized cloud keeps its grid; use
/// [`PointCloud::invalid_count`] to count them. A truncated file or a header that promises
/// more points than the file holds is an [`Error::Parse`] naming the line (ASCII) or the
/// byte offset (binary). A field of `COUNT 0` or `SIZE 0`, and a `WIDTH × HEIGHT` or byte size
/// that overflows, are an [`Error::Parse`] at the header line; nothing is allocated for points
/// the data cannot hold.
pub fn read_pcd(path: &Path) -> Result<PointCloud> {
    let bytes = read_bytes(path)?;
    parse_pcd(path, &bytes)
}

fn parse_pcd(path: &Path, bytes: &[u8]) -> Result<PointCloud> {
    let mut pos = 0;
    let mut line_no = 0;
    let (mut names, mut sizes, mut kinds, mut counts) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let (mut width, mut height, mut points) = (None, None, None);
    // The line of each size-giving keyword, to name it in errors found after the header.
    let (mut width_line, mut height_line, mut points_line) = (0, 0, 0);
    let encoding = loop {
        let Some(raw) = next_line(bytes, &mut pos) else {
            return Err(parse_err(path, line_no + 1, "end of file before the DATA line of the header"));
        };
        line_no += 1;
        let line = String::from_utf8_lossy(raw);
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let mut tok = line.split_whitespace();
        let key = tok.next().unwrap_or("").to_ascii_uppercase();
        let rest: Vec<&str> = tok.collect();
        let number =
            |s: &str| s.parse::<usize>().map_err(|_| parse_err(path, line_no, format!("{key}: bad number {s:?}")));
        match key.as_str() {
            "VERSION" | "VIEWPOINT" => {}
            "FIELDS" => names = rest.iter().map(|s| s.to_string()).collect(),
            "SIZE" | "COUNT" => {
                let list: Vec<usize> = rest.iter().map(|s| number(s)).collect::<Result<_>>()?;
                if let Some(i) = list.iter().position(|&v| v == 0) {
                    let field = names.get(i).map_or_else(|| format!("#{}", i + 1), |s| s.clone());
                    return Err(parse_err(
                        path,
                        line_no,
                        format!("{key} 0 for field {field}: a field needs at least one value of at least one byte"),
                    ));
                }
                if key == "SIZE" {
                    sizes = list;
                } else {
                    counts = list;
                }
            }
            "TYPE" => kinds = rest.iter().map(|s| s.bytes().next().unwrap_or(b'?').to_ascii_uppercase()).collect(),
            "WIDTH" => (width, width_line) = (Some(number(rest.first().copied().unwrap_or(""))?), line_no),
            "HEIGHT" => (height, height_line) = (Some(number(rest.first().copied().unwrap_or(""))?), line_no),
            "POINTS" => (points, points_line) = (Some(number(rest.first().copied().unwrap_or(""))?), line_no),
            "DATA" => {
                break match rest.first().map(|s| s.to_ascii_lowercase()).as_deref() {
                    Some("ascii") => Encoding::Ascii,
                    Some("binary") => Encoding::Binary,
                    Some("binary_compressed") => {
                        return Err(parse_err(
                            path,
                            line_no,
                            "DATA binary_compressed (LZF) is not supported; convert to binary or ascii",
                        ))
                    }
                    other => return Err(parse_err(path, line_no, format!("unknown DATA encoding {other:?}"))),
                };
            }
            other => return Err(parse_err(path, line_no, format!("unknown header keyword {other:?}"))),
        }
    };
    if counts.is_empty() {
        counts = vec![1; names.len()];
    }
    if names.is_empty() || sizes.len() != names.len() || kinds.len() != names.len() || counts.len() != names.len() {
        return Err(parse_err(path, line_no, "FIELDS, SIZE, TYPE and COUNT do not have the same length"));
    }
    let fields: Vec<Field> = (0..names.len())
        .map(|i| Field { name: names[i].to_ascii_lowercase(), size: sizes[i], kind: kinds[i], count: counts[i] })
        .collect();
    for f in &fields {
        let ok = matches!((f.kind, f.size), (b'F', 4 | 8) | (b'U' | b'I', 1 | 2 | 4 | 8));
        if !ok {
            return Err(parse_err(
                path,
                line_no,
                format!("field {} has unsupported TYPE/SIZE {}{}", f.name, f.kind as char, f.size),
            ));
        }
    }
    let width = width.ok_or_else(|| parse_err(path, line_no, "header has no WIDTH"))?;
    let height = height.unwrap_or(1);
    let grid = width.checked_mul(height).ok_or_else(|| {
        parse_err(path, height_line.max(width_line), format!("WIDTH × HEIGHT = {width} × {height} overflows"))
    })?;
    let n = points.unwrap_or(grid);
    if n != grid {
        return Err(parse_err(path, points_line, format!("POINTS {n} is not WIDTH × HEIGHT = {width} × {height}")));
    }
    let find = |name: &str| fields.iter().position(|f| f.name == name);
    let (Some(ix), Some(iy), Some(iz)) = (find("x"), find("y"), find("z")) else {
        return Err(parse_err(path, line_no, "FIELDS must include x, y and z"));
    };
    let irgb = find("rgb").or_else(|| find("rgba"));
    let (iint, ilab) = (find("intensity"), find("label"));
    let data = &bytes[pos.min(bytes.len())..];
    // The header's count is checked against the data before anything is allocated, and the
    // reservation never exceeds what the data can hold.
    let (capacity, step) = match encoding {
        Encoding::Ascii => (n.min(data.split(|&b| b == b'\n').count()), 0),
        Encoding::Binary => {
            let step = fields
                .iter()
                .try_fold(0usize, |acc, f| f.size.checked_mul(f.count).and_then(|b| acc.checked_add(b)))
                .ok_or_else(|| parse_err(path, line_no, "SIZE × COUNT of the fields overflows"))?;
            let need = n.checked_mul(step).ok_or_else(|| {
                parse_err(path, points_line.max(width_line), format!("{n} points of {step} bytes overflow"))
            })?;
            if data.len() < need {
                return Err(binary_err(
                    path,
                    pos + data.len(),
                    format!(
                        "header promises {n} points of {step} bytes, the file ends after {} points",
                        data.len() / step.max(1)
                    ),
                ));
            }
            (n.min(data.len() / step.max(1)), step)
        }
    };
    let mut cloud = PointCloud {
        points: Vec::with_capacity(capacity),
        width,
        height,
        rgb: irgb.map(|_| Vec::with_capacity(capacity)),
        intensity: iint.map(|_| Vec::with_capacity(capacity)),
        label: ilab.map(|_| Vec::with_capacity(capacity)),
    };
    // Values per point, in the order of the fields (first element of each).
    let mut values = vec![0f64; fields.len()];
    let mut bits = vec![0u64; fields.len()];
    match encoding {
        Encoding::Ascii => {
            for k in 0..n {
                let Some(raw) = next_line(bytes, &mut pos) else {
                    return Err(parse_err(
                        path,
                        line_no + 1,
                        format!("header promises {n} points, the file ends after {k}"),
                    ));
                };
                line_no += 1;
                let text = std::str::from_utf8(raw).map_err(|_| parse_err(path, line_no, "not UTF-8 text"))?;
                let mut tok = text.split_whitespace();
                for (i, f) in fields.iter().enumerate() {
                    for c in 0..f.count {
                        let Some(t) = tok.next() else {
                            return Err(parse_err(
                                path,
                                line_no,
                                format!("point {k}: missing value for field {}", f.name),
                            ));
                        };
                        if c > 0 {
                            continue;
                        }
                        let (v, b) = parse_ascii_value(t, f).ok_or_else(|| {
                            parse_err(path, line_no, format!("point {k}: bad value {t:?} for field {}", f.name))
                        })?;
                        values[i] = v;
                        bits[i] = b;
                    }
                }
                if tok.next().is_some() {
                    return Err(parse_err(path, line_no, format!("point {k}: more values than the FIELDS")));
                }
                push_point(&mut cloud, &values, &bits, [ix, iy, iz], irgb, iint, ilab);
            }
        }
        Encoding::Binary => {
            // `data` holds `n · step` bytes (checked above), so no offset below overflows.
            for k in 0..n {
                let mut off = k * step;
                for (i, f) in fields.iter().enumerate() {
                    let (v, b) = binary_value(&data[off..off + f.size], f);
                    values[i] = v;
                    bits[i] = b;
                    off += f.size * f.count;
                }
                push_point(&mut cloud, &values, &bits, [ix, iy, iz], irgb, iint, ilab);
            }
        }
    }
    Ok(cloud)
}

/// Parses one ASCII value: its numeric value and, for colour packed in a float, its bits.
fn parse_ascii_value(t: &str, f: &Field) -> Option<(f64, u64)> {
    if f.kind == b'F' {
        let v: f64 = t.parse().ok()?;
        Some((v, u64::from((v as f32).to_bits())))
    } else if f.kind == b'U' {
        let v: u64 = t.parse().ok()?;
        Some((v as f64, v))
    } else {
        let v: i64 = t.parse().ok()?;
        Some((v as f64, v as u64))
    }
}

/// Decodes one little-endian binary value.
fn binary_value(b: &[u8], f: &Field) -> (f64, u64) {
    let mut buf = [0u8; 8];
    buf[..f.size].copy_from_slice(b);
    let raw = u64::from_le_bytes(buf);
    match (f.kind, f.size) {
        (b'F', 4) => (f64::from(f32::from_bits(raw as u32)), raw),
        (b'F', _) => (f64::from_bits(raw), raw),
        (b'U', _) => (raw as f64, raw),
        (_, 1) => (f64::from(raw as u8 as i8), raw),
        (_, 2) => (f64::from(raw as u16 as i16), raw),
        (_, 4) => (f64::from(raw as u32 as i32), raw),
        _ => (raw as i64 as f64, raw),
    }
}

fn push_point(
    cloud: &mut PointCloud,
    values: &[f64],
    bits: &[u64],
    xyz: [usize; 3],
    irgb: Option<usize>,
    iint: Option<usize>,
    ilab: Option<usize>,
) {
    cloud.points.push([values[xyz[0]] as f32, values[xyz[1]] as f32, values[xyz[2]] as f32]);
    if let (Some(i), Some(v)) = (irgb, cloud.rgb.as_mut()) {
        v.push((bits[i] & 0x00FF_FFFF) as u32);
    }
    if let (Some(i), Some(v)) = (iint, cloud.intensity.as_mut()) {
        v.push(values[i] as f32);
    }
    if let (Some(i), Some(v)) = (ilab, cloud.label.as_mut()) {
        v.push(values[i] as i32);
    }
}

/// Writes a cloud as PCD v0.7 (`DATA ascii`, or `binary` when `binary` is true; `.gz` paths are
/// compressed). With `labels` (one per point, −1 for none) the points are coloured by plane
/// and a `label` field is written; otherwise the cloud's own colour, if any.
pub fn write_pcd(path: &Path, cloud: &PointCloud, labels: Option<&[i32]>, binary: bool) -> Result<()> {
    let rgb = colours(cloud, labels)?;
    let mut out = super::create_text(path)?;
    let io = |e| Error::Io { path: path.to_path_buf(), source: e };
    let (mut names, mut sizes, mut types) = (vec!["x", "y", "z"], vec!["4"; 3], vec!["F"; 3]);
    if rgb.is_some() {
        names.push("rgb");
        sizes.push("4");
        types.push("U");
    }
    if labels.is_some() {
        names.push("label");
        sizes.push("4");
        types.push("I");
    }
    let height = cloud.height.max(1);
    let width = if cloud.width.checked_mul(height) == Some(cloud.len()) { cloud.width } else { cloud.len() };
    let height = if width == cloud.width { height } else { 1 };
    write!(
        out,
        "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS {}\nSIZE {}\nTYPE {}\nCOUNT {}\nWIDTH {width}\nHEIGHT {height}\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS {}\nDATA {}\n",
        names.join(" "),
        sizes.join(" "),
        types.join(" "),
        vec!["1"; names.len()].join(" "),
        cloud.len(),
        if binary { "binary" } else { "ascii" }
    )
    .map_err(io)?;
    for (i, p) in cloud.points.iter().enumerate() {
        if binary {
            for v in p {
                out.write_all(&v.to_le_bytes()).map_err(io)?;
            }
            if let Some(c) = &rgb {
                out.write_all(&c[i].to_le_bytes()).map_err(io)?;
            }
            if let Some(l) = labels {
                out.write_all(&l[i].to_le_bytes()).map_err(io)?;
            }
        } else {
            write!(out, "{} {} {}", p[0], p[1], p[2]).map_err(io)?;
            if let Some(c) = &rgb {
                write!(out, " {}", c[i]).map_err(io)?;
            }
            if let Some(l) = labels {
                write!(out, " {}", l[i]).map_err(io)?;
            }
            writeln!(out).map_err(io)?;
        }
    }
    out.flush().map_err(io)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tmp(name: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("sensorkit-pcd-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir.join(name)
    }

    fn header(n: usize, data: &str) -> String {
        format!("# c\nVERSION 0.7\nFIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F U\nCOUNT 1 1 1 1\nWIDTH {n}\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS {n}\nDATA {data}\n")
    }

    #[test]
    fn ascii_pcd_with_nan_and_colour_is_read() {
        let text = header(3, "ascii") + "1 2 3 255\nnan nan nan 65280\n0.5 -0.25 4e-1 16711680\n";
        let c = parse_pcd(Path::new("a.pcd"), text.as_bytes()).unwrap();
        assert_eq!(c.len(), 3);
        assert_eq!(c.points[0], [1.0, 2.0, 3.0]);
        assert!(c.points[1][0].is_nan() && c.invalid_count() == 1);
        assert_eq!(c.rgb.as_deref(), Some(&[255u32, 65280, 16711680][..]));
    }

    #[test]
    fn truncated_ascii_pcd_names_the_line() {
        let text = header(3, "ascii") + "1 2 3 255\n4 5 6 7\n";
        let err = parse_pcd(Path::new("t.pcd"), text.as_bytes()).unwrap_err();
        match err {
            Error::Parse { line, message, .. } => {
                assert_eq!(line, 14, "{message}");
                assert!(message.contains("promises 3 points"), "{message}");
            }
            e => panic!("{e}"),
        }
        let short = header(1, "ascii") + "1 2\n";
        assert!(matches!(parse_pcd(Path::new("s.pcd"), short.as_bytes()), Err(Error::Parse { line: 12, .. })));
        let bad = header(1, "ascii") + "1 2 x 4\n";
        assert!(matches!(parse_pcd(Path::new("b.pcd"), bad.as_bytes()), Err(Error::Parse { line: 12, .. })));
        assert!(matches!(parse_pcd(Path::new("h.pcd"), b"VERSION 0.7\nFIELDS x y z\n"), Err(Error::Parse { .. })));
    }

    #[test]
    fn binary_pcd_round_trips_and_truncation_gives_the_offset() {
        let cloud = PointCloud {
            points: vec![[1.0, 2.0, 3.0], [f32::NAN, 0.0, 0.0], [-1.5, 0.25, 8.0], [0.0, 0.0, 1.0]],
            width: 2,
            height: 2,
            ..Default::default()
        };
        let labels = [0, -1, 1, 0];
        for binary in [false, true] {
            let path = tmp(if binary { "b.pcd" } else { "a.pcd.gz" });
            write_pcd(&path, &cloud, Some(&labels), binary).unwrap();
            let back = read_pcd(&path).unwrap();
            assert_eq!((back.width, back.height), (2, 2));
            assert_eq!(back.points[0], cloud.points[0]);
            assert_eq!(back.points[2], cloud.points[2]);
            assert!(back.points[1][0].is_nan());
            assert_eq!(back.label.as_deref(), Some(&labels[..]));
        }
        let path = tmp("b.pcd");
        let bytes = std::fs::read(&path).unwrap();
        let cut = &bytes[..bytes.len() - 5];
        match parse_pcd(&path, cut).unwrap_err() {
            Error::Parse { line: 0, message, .. } => assert!(message.contains("byte offset"), "{message}"),
            e => panic!("{e}"),
        }
    }

    #[test]
    fn every_truncation_of_a_pcd_is_an_error_or_a_cloud_never_a_panic() {
        let cloud = PointCloud::from_points(vec![[1.0, 2.0, 3.0], [f32::NAN, 0.5, 0.25], [-4.0, 5.0, 6.0]]);
        for binary in [false, true] {
            let path = tmp(if binary { "cut.pcd" } else { "cut_a.pcd" });
            write_pcd(&path, &cloud, Some(&[0, -1, 1]), binary).unwrap();
            let bytes = std::fs::read(&path).unwrap();
            for n in 0..bytes.len() {
                let r = parse_pcd(&path, &bytes[..n]);
                // An ASCII cut inside the last number still parses (as a shorter number).
                assert!(
                    r.is_err() || (!binary && n + 12 > bytes.len()),
                    "binary {binary}, {n} of {} bytes",
                    bytes.len()
                );
            }
            assert_eq!(parse_pcd(&path, &bytes).unwrap().len(), 3);
        }
    }

    /// A header with the given FIELDS/SIZE/TYPE/COUNT lines (lines 2–5) and n points.
    fn header_with(fields: &str, size: &str, kind: &str, count: &str, n: usize, data: &str) -> String {
        format!("VERSION 0.7\nFIELDS {fields}\nSIZE {size}\nTYPE {kind}\nCOUNT {count}\nWIDTH {n}\nHEIGHT 1\nPOINTS {n}\nDATA {data}\n")
    }

    fn parse_error(r: Result<PointCloud>) -> (usize, String) {
        match r {
            Err(Error::Parse { line, message, .. }) => (line, message),
            Err(e) => panic!("not a parse error: {e}"),
            Ok(c) => panic!("parsed {} points", c.len()),
        }
    }

    #[test]
    fn count_0_or_size_0_is_refused_at_its_header_line_in_ascii_and_binary() {
        for data in ["ascii", "binary"] {
            let mut text = header_with("x y z intensity", "4 4 4 4", "F F F F", "1 1 1 0", 2, data).into_bytes();
            text.extend_from_slice(if data == "ascii" { b"1 2 3\n4 5 6\n" } else { &[0u8; 24] });
            let (line, message) = parse_error(parse_pcd(Path::new("c.pcd"), &text));
            assert_eq!(line, 5, "{data}: {message}");
            assert!(message.contains("COUNT 0") && message.contains("intensity"), "{message}");
            let mut text = header_with("x y z intensity", "4 4 4 0", "F F F F", "1 1 1 1", 2, data).into_bytes();
            text.extend_from_slice(if data == "ascii" { b"1 2 3 0\n4 5 6 0\n" } else { &[0u8; 24] });
            let (line, message) = parse_error(parse_pcd(Path::new("s.pcd"), &text));
            assert_eq!(line, 3, "{data}: {message}");
            assert!(message.contains("SIZE 0"), "{message}");
        }
    }

    #[test]
    fn fields_with_count_above_1_are_skipped_in_ascii_and_binary() {
        // normal_x..z as one F field of COUNT 3 between y and z, then intensity.
        let fields = ("x y normal z intensity", "4 4 4 4 4", "F F F F F", "1 1 3 1 1");
        let ascii = header_with(fields.0, fields.1, fields.2, fields.3, 2, "ascii")
            + "1 2 0.1 0.2 0.3 3 7\n4 5 0.4 0.5 0.6 6 8\n";
        let mut binary = header_with(fields.0, fields.1, fields.2, fields.3, 2, "binary").into_bytes();
        for v in [1.0f32, 2.0, 0.1, 0.2, 0.3, 3.0, 7.0, 4.0, 5.0, 0.4, 0.5, 0.6, 6.0, 8.0] {
            binary.extend_from_slice(&v.to_le_bytes());
        }
        for bytes in [ascii.as_bytes(), &binary[..]] {
            let c = parse_pcd(Path::new("n.pcd"), bytes).unwrap();
            assert_eq!(c.points, vec![[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]]);
            assert_eq!(c.intensity.as_deref(), Some(&[7.0f32, 8.0][..]));
        }
        let short = header_with(fields.0, fields.1, fields.2, fields.3, 1, "ascii") + "1 2 0.1 0.2 3 7\n";
        assert_eq!(parse_error(parse_pcd(Path::new("n.pcd"), short.as_bytes())).0, 10);
    }

    #[test]
    fn a_tiny_pcd_claiming_10_to_the_15_points_is_an_error_not_an_abort() {
        let n = 1_000_000_000_000_000;
        for data in ["ascii", "binary"] {
            let text = header(n, data) + "1 2 3 4\n";
            let (line, message) = parse_error(parse_pcd(Path::new("big.pcd"), text.as_bytes()));
            if data == "ascii" {
                assert!(line == 13 && message.contains("ends after 1"), "{line} {message}");
            } else {
                assert!(line == 0 && message.contains("byte offset"), "{message}");
            }
        }
    }

    #[test]
    fn width_times_height_overflow_is_an_error_at_the_header_line() {
        let big = 1usize << 40;
        let text = format!(
            "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH {big}\nHEIGHT {big}\nPOINTS 1\nDATA ascii\n0 0 0\n"
        );
        let (line, message) = parse_error(parse_pcd(Path::new("wh.pcd"), text.as_bytes()));
        assert!(line == 6 && message.contains("overflows"), "{line} {message}");
        // n × step overflows although n = WIDTH × HEIGHT does not: 2^62 points of 12 bytes.
        let text = format!(
            "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH {}\nHEIGHT 1\nPOINTS {}\nDATA binary\n",
            1usize << 62,
            1usize << 62
        );
        let (line, message) = parse_error(parse_pcd(Path::new("ns.pcd"), text.as_bytes()));
        assert!(line == 7 && message.contains("overflow"), "{line} {message}");
        // A COUNT whose SIZE × COUNT overflows.
        let text = format!("FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 {}\nWIDTH 1\nDATA binary\n", usize::MAX);
        assert!(parse_error(parse_pcd(Path::new("sc.pcd"), text.as_bytes())).1.contains("overflows"));
    }
}
