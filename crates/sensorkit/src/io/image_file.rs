//! Grayscale image files: PNG (8- and 16-bit), JPEG and PGM/PPM in, 8-bit PNG out, through the
//! `image` crate.
//!
//! Colour converts to gray with OpenCV's weights ([`crate::vision::rgb_to_gray`], what
//! `cv::imread(path, IMREAD_GRAYSCALE)` gives for PNG); 16-bit gray is scaled to 8 bits by
//! `v >> 8` (OpenCV's `IMREAD_GRAYSCALE` conversion). A file that cannot be decoded (corrupt,
//! truncated, not an image) is an [`Error::Parse`] naming the file.

use crate::error::{Error, Result};
use crate::vision::{rgb_to_gray, GrayImage, Image, ImageView};
use std::path::Path;

fn parse_error(path: &Path, message: String) -> Error {
    Error::Parse { path: path.to_path_buf(), line: 0, message }
}

/// Reads an image file as 8-bit gray (see the module docs for the conversions).
pub fn read_gray_image(path: &Path) -> Result<GrayImage> {
    let bytes = std::fs::read(path).map_err(|e| Error::Io { path: path.to_path_buf(), source: e })?;
    decode_gray_image(&bytes, path)
}

/// Decodes an in-memory image file as 8-bit gray; `path` only names it in errors.
pub fn decode_gray_image(bytes: &[u8], path: &Path) -> Result<GrayImage> {
    let reader = image::ImageReader::new(std::io::Cursor::new(bytes))
        .with_guessed_format()
        .map_err(|e| Error::Io { path: path.to_path_buf(), source: e })?;
    if reader.format().is_none() {
        return Err(parse_error(path, "not a PNG, JPEG or PNM image".into()));
    }
    let img = reader.decode().map_err(|e| parse_error(path, format!("cannot decode image: {e}")))?;
    let (w, h) = (img.width() as usize, img.height() as usize);
    let data: Vec<u8> = match img {
        image::DynamicImage::ImageLuma8(b) => b.into_raw(),
        image::DynamicImage::ImageLuma16(b) => b.into_raw().into_iter().map(|v| (v >> 8) as u8).collect(),
        image::DynamicImage::ImageLumaA8(b) => b.pixels().map(|p| p.0[0]).collect(),
        image::DynamicImage::ImageRgb8(b) => b.pixels().map(|p| rgb_to_gray(p.0[0], p.0[1], p.0[2])).collect(),
        image::DynamicImage::ImageRgba8(b) => b.pixels().map(|p| rgb_to_gray(p.0[0], p.0[1], p.0[2])).collect(),
        other => {
            let rgb = other.to_rgb8();
            rgb.pixels().map(|p| rgb_to_gray(p.0[0], p.0[1], p.0[2])).collect()
        }
    };
    Image::from_vec(w, h, data).map_err(|e| parse_error(path, e.to_string()))
}

/// Writes an 8-bit gray image as PNG. A 0-sized image is [`Error::InvalidInput`] (PNG cannot
/// hold one).
pub fn write_gray_png(path: &Path, img: ImageView<'_, u8>) -> Result<()> {
    let png = encode_gray_png(img)?;
    std::fs::write(path, png).map_err(|e| Error::Io { path: path.to_path_buf(), source: e })
}

/// Encodes an 8-bit gray image as PNG bytes.
pub fn encode_gray_png(img: ImageView<'_, u8>) -> Result<Vec<u8>> {
    encode_png(img.width(), img.height(), img.to_image().into_vec(), image::ExtendedColorType::L8)
}

/// Encodes an 8-bit RGB image (`3 · w · h` bytes, row-major RGB) as PNG bytes, for overlays.
pub fn encode_rgb_png(width: usize, height: usize, rgb: Vec<u8>) -> Result<Vec<u8>> {
    if width.checked_mul(height).and_then(|n| n.checked_mul(3)) != Some(rgb.len()) {
        return Err(Error::invalid("RGB buffer does not match the image size"));
    }
    encode_png(width, height, rgb, image::ExtendedColorType::Rgb8)
}

fn encode_png(width: usize, height: usize, data: Vec<u8>, color: image::ExtendedColorType) -> Result<Vec<u8>> {
    if width == 0 || height == 0 {
        return Err(Error::invalid(format!("cannot write a {width} × {height} image as PNG")));
    }
    let (Ok(w), Ok(h)) = (u32::try_from(width), u32::try_from(height)) else {
        return Err(Error::invalid(format!("image of {width} × {height} is too large for PNG")));
    };
    let mut out = Vec::new();
    let encoder = image::codecs::png::PngEncoder::new(&mut out);
    image::ImageEncoder::write_image(encoder, &data, w, h, color)
        .map_err(|e| Error::invalid(format!("cannot encode PNG: {e}")))?;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn temp_dir() -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("sensorkit-gray-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn a_gray_png_round_trips_and_a_truncated_one_names_the_file() {
        let dir = temp_dir();
        let img = Image::from_fn(7, 5, |x, y| (x * 30 + y) as u8);
        let path = dir.join("g.png");
        write_gray_png(&path, img.view()).unwrap();
        assert_eq!(read_gray_image(&path).unwrap(), img);
        let bytes = std::fs::read(&path).unwrap();
        let cut = dir.join("cut.png");
        std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
        let err = read_gray_image(&cut).unwrap_err();
        assert!(err.to_string().contains("cut.png"), "{err}");
        let junk = dir.join("junk.png");
        std::fs::write(&junk, b"hello, not an image").unwrap();
        assert!(read_gray_image(&junk).unwrap_err().to_string().contains("junk.png"));
        assert!(matches!(read_gray_image(&dir.join("missing.png")), Err(Error::Io { .. })));
        assert!(write_gray_png(&path, GrayImage::new(0, 3).view()).is_err());
    }

    #[test]
    fn colour_and_16_bit_pngs_convert_like_opencv() {
        let dir = temp_dir();
        let rgb = image::RgbImage::from_raw(2, 1, vec![100, 150, 200, 255, 0, 0]).unwrap();
        let p = dir.join("c.png");
        rgb.save(&p).unwrap();
        assert_eq!(read_gray_image(&p).unwrap().as_slice(), &[141, 76]);
        let g16 = image::ImageBuffer::<image::Luma<u16>, _>::from_raw(2, 1, vec![65535u16, 0x1234]).unwrap();
        let p16 = dir.join("d.png");
        g16.save(&p16).unwrap();
        assert_eq!(read_gray_image(&p16).unwrap().as_slice(), &[255, 0x12]);
        let pgm = b"P5\n3 1\n255\n\x01\x02\x03";
        assert_eq!(decode_gray_image(pgm, Path::new("x.pgm")).unwrap().as_slice(), &[1, 2, 3]);
    }
}
