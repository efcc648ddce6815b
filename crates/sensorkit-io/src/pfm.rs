//! PFM (portable float map) images: disparity, depth and σ maps (INTERFACES.md).
//!
//! A grayscale PFM is the text header `Pf\n<width> <height>\n<scale>\n` followed by
//! `width · height` 32-bit floats, rows from the **bottom** of the image to the top. A negative
//! scale means little-endian (what sensorkit writes: −1), a positive one big-endian. Invalid
//! pixels are `+inf`, as in the Middlebury ground truth.

use sensorkit_core::error::{Error, Result};
use sensorkit_vision::Image;
use std::path::Path;

fn parse_err(path: &Path, message: impl Into<String>) -> Error {
    Error::Parse { path: path.to_path_buf(), line: 0, message: message.into() }
}

/// Reads a grayscale (`Pf`) PFM file into an image whose row 0 is the top row.
pub fn read_pfm(path: &Path) -> Result<Image<f32>> {
    let bytes = std::fs::read(path).map_err(|e| Error::Io { path: path.to_path_buf(), source: e })?;
    decode(&bytes).map_err(|m| parse_err(path, m))
}

/// Decodes PFM bytes (see the module docs); malformed bytes are [`Error::InvalidInput`] saying
/// what was wrong ([`read_pfm`] reports them as [`Error::Parse`] naming the file).
pub fn decode_pfm(bytes: &[u8]) -> Result<Image<f32>> {
    decode(bytes).map_err(|m| Error::invalid(format!("PFM: {m}")))
}

fn decode(bytes: &[u8]) -> std::result::Result<Image<f32>, String> {
    // Three whitespace-separated header fields after the magic, each ended by one whitespace byte.
    let mut pos = 0;
    let mut token = || -> std::result::Result<String, String> {
        while pos < bytes.len() && bytes[pos].is_ascii_whitespace() {
            pos += 1;
        }
        let start = pos;
        while pos < bytes.len() && !bytes[pos].is_ascii_whitespace() {
            pos += 1;
        }
        if start == pos {
            return Err("truncated PFM header".into());
        }
        let t = String::from_utf8_lossy(&bytes[start..pos]).into_owned();
        pos += 1; // the single whitespace byte that ends the field
        Ok(t)
    };
    let magic = token()?;
    match magic.as_str() {
        "Pf" => {}
        "PF" => return Err("colour PFM (PF) is not supported; expected a grayscale Pf".into()),
        other => return Err(format!("not a PFM file (magic \"{}\")", other.chars().take(8).collect::<String>())),
    }
    let w: usize = token()?.parse().map_err(|_| "PFM width is not a number".to_string())?;
    let h: usize = token()?.parse().map_err(|_| "PFM height is not a number".to_string())?;
    let scale: f64 = token()?.parse().map_err(|_| "PFM scale is not a number".to_string())?;
    if !(scale.is_finite() && scale != 0.0) {
        return Err(format!("PFM scale {scale} must be a non-zero number"));
    }
    let little = scale < 0.0;
    let n = w.checked_mul(h).ok_or("PFM size overflows")?;
    let data = bytes.get(pos.min(bytes.len())..).unwrap_or(&[]);
    if data.len() < n.saturating_mul(4) {
        return Err(format!("PFM data has {} bytes, expected {} for {w}×{h}", data.len(), 4 * n));
    }
    let mut img = Image::<f32>::new(w, h);
    for (k, chunk) in data.chunks_exact(4).take(n).enumerate() {
        let b = [chunk[0], chunk[1], chunk[2], chunk[3]];
        let v = if little { f32::from_le_bytes(b) } else { f32::from_be_bytes(b) };
        let (x, row_from_bottom) = (k % w.max(1), k / w.max(1));
        img.set(x, h - 1 - row_from_bottom, v);
    }
    Ok(img)
}

/// Encodes an image as a little-endian grayscale PFM (scale −1, rows bottom to top).
pub fn encode_pfm(img: &Image<f32>) -> Vec<u8> {
    let (w, h) = (img.width(), img.height());
    let mut out = format!("Pf\n{w} {h}\n-1\n").into_bytes();
    out.reserve(4 * w * h);
    for y in (0..h).rev() {
        for v in img.row(y) {
            out.extend_from_slice(&v.to_le_bytes());
        }
    }
    out
}

/// Writes an image as a little-endian grayscale PFM.
pub fn write_pfm(path: &Path, img: &Image<f32>) -> Result<()> {
    std::fs::write(path, encode_pfm(img)).map_err(|e| Error::Io { path: path.to_path_buf(), source: e })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pfm_round_trips_with_infinity_and_bottom_to_top_rows() {
        let img = Image::from_vec(3, 2, vec![1.0, 2.5, f32::INFINITY, -4.0, 0.0, 7.25]).unwrap();
        let bytes = encode_pfm(&img);
        assert!(bytes.starts_with(b"Pf\n3 2\n-1\n"));
        // The first stored row is the bottom one: -4.0 first.
        assert_eq!(&bytes[10..14], &(-4.0f32).to_le_bytes());
        assert_eq!(decode_pfm(&bytes).unwrap(), img);
    }

    #[test]
    fn big_endian_pfm_is_read() {
        let mut bytes = b"Pf\n2 1\n1.0\n".to_vec();
        bytes.extend_from_slice(&1.5f32.to_be_bytes());
        bytes.extend_from_slice(&(-2.0f32).to_be_bytes());
        assert_eq!(decode_pfm(&bytes).unwrap().as_slice(), &[1.5, -2.0]);
    }

    #[test]
    fn bad_pfm_files_give_errors_naming_the_file() {
        assert!(decode_pfm(b"P5\n2 2\n255\n").unwrap_err().to_string().contains("not a PFM"));
        assert!(decode_pfm(b"PF\n1 1\n-1\n\0\0\0\0\0\0\0\0\0\0\0\0").unwrap_err().to_string().contains("colour"));
        assert!(decode_pfm(b"Pf\n2 2\n-1\n\0\0").unwrap_err().to_string().contains("expected 16"));
        assert!(decode_pfm(b"Pf\n2").unwrap_err().to_string().contains("truncated"));
        assert!(decode_pfm(b"Pf\n2 2\n0\n").unwrap_err().to_string().contains("scale"));
        let e = read_pfm(Path::new("/nonexistent/x.pfm")).unwrap_err().to_string();
        assert!(e.contains("/nonexistent/x.pfm"), "{e}");
        let dir = std::env::temp_dir().join(format!("sensorkit-pfm-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("bad.pfm");
        std::fs::write(&p, b"Pf\n2 2\n-1\n").unwrap();
        let e = read_pfm(&p).unwrap_err().to_string();
        assert!(e.contains("bad.pfm") && e.contains("bytes"), "{e}");
        let empty = Image::<f32>::new(0, 0);
        assert_eq!(decode_pfm(&encode_pfm(&empty)).unwrap(), empty);
    }
}
