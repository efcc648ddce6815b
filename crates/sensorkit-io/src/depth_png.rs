//! 16-bit PNG depth images (TUM RGB-D, OpenNI, Kinect), through the `image` crate.

use sensorkit_core::error::{Error, Result};
use sensorkit_sensors::cloud::DepthImage;
use std::path::Path;

/// Reads a single-channel 16-bit PNG as a [`DepthImage`] of raw values (0 = no measurement).
///
/// Any other pixel format is an [`Error::Parse`], because an 8-bit or colour image cannot hold
/// depth.
pub fn read_depth_png(path: &Path) -> Result<DepthImage> {
    let reader = image::ImageReader::open(path).map_err(|e| Error::Io { path: path.to_path_buf(), source: e })?;
    let img =
        reader.with_guessed_format().map_err(|e| Error::Io { path: path.to_path_buf(), source: e })?.decode().map_err(
            |e| Error::Parse { path: path.to_path_buf(), line: 0, message: format!("cannot decode image: {e}") },
        )?;
    match img {
        image::DynamicImage::ImageLuma16(buf) => {
            let (w, h) = buf.dimensions();
            Ok(DepthImage { width: w as usize, height: h as usize, data: buf.into_raw() })
        }
        other => Err(Error::Parse {
            path: path.to_path_buf(),
            line: 0,
            message: format!("expected a 16-bit single-channel depth PNG, found {}", color_name(other.color())),
        }),
    }
}

/// Writes a [`DepthImage`] as a 16-bit grayscale PNG.
pub fn write_depth_png(path: &Path, depth: &DepthImage) -> Result<()> {
    let (Ok(w), Ok(h)) = (u32::try_from(depth.width), u32::try_from(depth.height)) else {
        return Err(Error::invalid(format!("depth image of {}×{} is too large for PNG", depth.width, depth.height)));
    };
    if depth.width.checked_mul(depth.height) != Some(depth.data.len()) {
        return Err(Error::invalid("depth image data does not match its size"));
    }
    let buf = image::ImageBuffer::<image::Luma<u16>, _>::from_raw(w, h, depth.data.clone())
        .ok_or_else(|| Error::invalid("depth image data does not match its size"))?;
    buf.save(path).map_err(|e| Error::Parse {
        path: path.to_path_buf(),
        line: 0,
        message: format!("cannot write PNG: {e}"),
    })
}

/// A PNG colour type in words, for messages.
fn color_name(c: image::ColorType) -> String {
    use image::ColorType::*;
    match c {
        L8 => "8-bit grey".into(),
        La8 => "8-bit grey with alpha".into(),
        Rgb8 => "8-bit RGB".into(),
        Rgba8 => "8-bit RGBA".into(),
        La16 => "16-bit grey with alpha".into(),
        Rgb16 => "16-bit RGB".into(),
        Rgba16 => "16-bit RGBA".into(),
        other => format!("{} bytes per pixel", other.bytes_per_pixel()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn depth_png_round_trips_and_an_8_bit_png_is_refused() {
        let dir = std::env::temp_dir().join(format!("sensorkit-png-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let depth = DepthImage { width: 3, height: 2, data: vec![0, 1000, 65535, 5000, 1, 2] };
        let path = dir.join("d.png");
        write_depth_png(&path, &depth).unwrap();
        assert_eq!(read_depth_png(&path).unwrap(), depth);
        let gray = image::GrayImage::from_raw(2, 1, vec![1, 2]).unwrap();
        let p8 = dir.join("g.png");
        gray.save(&p8).unwrap();
        assert!(matches!(read_depth_png(&p8), Err(Error::Parse { .. })));
        let bytes = std::fs::read(&path).unwrap();
        let cut = dir.join("cut.png");
        std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
        assert!(read_depth_png(&cut).is_err());
        assert!(matches!(read_depth_png(&dir.join("missing.png")), Err(Error::Io { .. })));
    }

    /// A PNG of only a signature and an IHDR chunk (16-bit grey of `w × h`).
    fn png_header(w: u32, h: u32) -> Vec<u8> {
        let mut chunk = b"IHDR".to_vec();
        chunk.extend_from_slice(&w.to_be_bytes());
        chunk.extend_from_slice(&h.to_be_bytes());
        chunk.extend_from_slice(&[16, 0, 0, 0, 0]);
        let mut crc = flate2::Crc::new();
        crc.update(&chunk);
        let mut png = b"\x89PNG\r\n\x1a\n".to_vec();
        png.extend_from_slice(&13u32.to_be_bytes());
        png.extend_from_slice(&chunk);
        png.extend_from_slice(&crc.sum().to_be_bytes());
        png
    }

    #[test]
    fn a_tiny_png_claiming_a_huge_image_and_an_oversized_image_are_errors() {
        let dir = std::env::temp_dir().join(format!("sensorkit-png-big-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("huge.png");
        // 2^31 − 1 squared pixels of 2 bytes: the decoder's allocation limit refuses it.
        std::fs::write(&path, png_header(i32::MAX as u32, i32::MAX as u32)).unwrap();
        assert!(matches!(read_depth_png(&path), Err(Error::Parse { .. })));
        // Sizes past u32 (PNG's limit) are refused, not truncated: (2^32 + 1) × 1 would be 1 × 1.
        let wide = DepthImage { width: (1 << 32) + 1, height: 1, data: vec![7] };
        assert!(matches!(write_depth_png(&dir.join("wide.png"), &wide), Err(Error::InvalidInput { .. })));
        let wraps = DepthImage { width: 1 << 63, height: 2, data: vec![] };
        assert!(write_depth_png(&dir.join("wraps.png"), &wraps).is_err());
    }
}
