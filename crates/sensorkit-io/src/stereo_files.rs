//! Files around stereo: rig calibrations (Middlebury `calib.txt`, KITTI `calib_cam_to_cam.txt`),
//! ground-truth disparity images as raw values, and colour-mapped disparity plots. Stereo pairs
//! themselves are read with [`crate::image_file::read_gray_image`].

use sensorkit_core::error::{Error, Result};
use sensorkit_vision::stereo::StereoRig;
use sensorkit_vision::Image;
use std::path::Path;

fn read_string(path: &Path) -> Result<String> {
    std::fs::read_to_string(path).map_err(|e| Error::Io { path: path.to_path_buf(), source: e })
}

fn in_file(path: &Path, e: Error) -> Error {
    Error::Parse { path: path.to_path_buf(), line: 0, message: e.to_string() }
}

/// Reads a Middlebury `calib.txt` (either layout of [`StereoRig::from_middlebury_calib`]).
pub fn read_middlebury_calib(path: &Path) -> Result<StereoRig> {
    StereoRig::from_middlebury_calib(&read_string(path)?).map_err(|e| in_file(path, e))
}

/// Reads KITTI's `calib_cam_to_cam.txt` for the rectified cameras `left` and `right`.
pub fn read_kitti_calib(path: &Path, left: usize, right: usize) -> Result<StereoRig> {
    StereoRig::from_kitti_calib(&read_string(path)?, left, right).map_err(|e| in_file(path, e))
}

/// Reads a 16-bit or 8-bit single-channel image as raw values in f32 (e.g. a ground-truth
/// disparity PNG whose values are `scale · d`).
pub fn read_gray_values(path: &Path) -> Result<Image<f32>> {
    let reader = image::ImageReader::open(path).map_err(|e| Error::Io { path: path.to_path_buf(), source: e })?;
    let img =
        reader.with_guessed_format().map_err(|e| Error::Io { path: path.to_path_buf(), source: e })?.decode().map_err(
            |e| Error::Parse { path: path.to_path_buf(), line: 0, message: format!("cannot decode image: {e}") },
        )?;
    let (w, h) = (img.width() as usize, img.height() as usize);
    match img {
        image::DynamicImage::ImageLuma16(buf) => {
            Image::from_vec(w, h, buf.into_raw().into_iter().map(f32::from).collect())
        }
        other => Image::from_vec(w, h, other.to_luma8().into_raw().into_iter().map(f32::from).collect()),
    }
}

/// A colour map of disparity (blue far … red near, black = invalid) as an RGB PNG.
pub fn write_disparity_plot(path: &Path, disparity: &Image<f32>, max_disparity: f32) -> Result<()> {
    let (w, h) = (disparity.width(), disparity.height());
    let (Ok(w32), Ok(h32)) = (u32::try_from(w), u32::try_from(h)) else {
        return Err(Error::invalid(format!("disparity image {w}×{h} is too large for PNG")));
    };
    let scale = if max_disparity > 0.0 { max_disparity } else { 1.0 };
    let mut rgb = Vec::with_capacity(3 * w * h);
    for &d in disparity.as_slice() {
        if d.is_finite() {
            let t = (d / scale).clamp(0.0, 1.0);
            // A "jet"-like ramp: blue → cyan → yellow → red.
            let r = (1.5 - (4.0 * t - 3.0).abs()).clamp(0.0, 1.0);
            let g = (1.5 - (4.0 * t - 2.0).abs()).clamp(0.0, 1.0);
            let b = (1.5 - (4.0 * t - 1.0).abs()).clamp(0.0, 1.0);
            rgb.extend_from_slice(&[(255.0 * r) as u8, (255.0 * g) as u8, (255.0 * b) as u8]);
        } else {
            rgb.extend_from_slice(&[0, 0, 0]);
        }
    }
    let buf = image::RgbImage::from_raw(w32, h32, rgb).ok_or_else(|| Error::invalid("plot buffer size mismatch"))?;
    buf.save_with_format(path, image::ImageFormat::Png).map_err(|e| Error::Parse {
        path: path.to_path_buf(),
        line: 0,
        message: format!("cannot write PNG: {e}"),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn calibration_files_in_the_data_folder_give_the_documented_rigs() {
        let Some(mb) = sensorkit_core::testdata::dataset("middlebury-stereo") else { return };
        let rig = read_middlebury_calib(&mb.join("motorcycle-2014/calib.txt")).unwrap();
        assert_eq!((rig.focal_px, rig.cx, rig.cy, rig.doffs_px), (994.978, 311.193, 254.877, 31.086));
        assert!((rig.baseline - 0.193001).abs() < 1e-12);
        let Some(k) = sensorkit_core::testdata::dataset("kitti-samples") else { return };
        let rig = read_kitti_calib(&k.join("calib_cam_to_cam_2011_09_26.txt"), 0, 1).unwrap();
        assert!((rig.baseline - 0.537).abs() < 0.001, "{}", rig.baseline);
        assert_eq!(rig.focal_px, 721.5377);
        let e = read_middlebury_calib(&k.join("calib_cam_to_cam_2011_09_26.txt")).unwrap_err().to_string();
        assert!(e.contains("calib_cam_to_cam_2011_09_26.txt"), "{e}");
    }

    #[test]
    fn plots_and_gray_images_round_trip_through_png() {
        let dir = std::env::temp_dir().join(format!("sensorkit-stereo-files-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let d = Image::from_vec(2, 1, vec![4.0, f32::INFINITY]).unwrap();
        let p = dir.join("plot.png");
        write_disparity_plot(&p, &d, 8.0).unwrap();
        let g = crate::image_file::read_gray_image(&p).unwrap();
        assert_eq!((g.width(), g.height()), (2, 1));
        assert_eq!(g.get(1, 0), Some(0));
        assert!(g.get(0, 0).unwrap() > 0);
        assert!(crate::image_file::read_gray_image(&dir.join("missing.png"))
            .unwrap_err()
            .to_string()
            .contains("missing.png"));
    }
}
