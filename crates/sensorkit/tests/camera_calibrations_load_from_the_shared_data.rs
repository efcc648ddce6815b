//! KITTI's raw calibration and the EuRoC cam0 model load into the pinhole camera, and
//! undistortion inverts the distortion over the whole KITTI image.

use sensorkit::testdata::dataset;
use sensorkit::vision::PinholeCamera;

#[test]
fn kitti_cam_to_cam_loads_raw_and_rectified_cameras() {
    let Some(dir) = dataset("kitti-samples") else { return };
    let text = std::fs::read_to_string(dir.join("calib_cam_to_cam_2011_09_26.txt")).unwrap();
    let raw = PinholeCamera::from_kitti_calib(&text, 0, false).unwrap();
    assert_eq!(raw.size, [1392, 512]);
    assert!((raw.intrinsics.fx - 984.2439).abs() < 1e-9 && (raw.intrinsics.cy - 233.1966).abs() < 1e-9);
    assert!((raw.distortion.k1 + 0.3728755).abs() < 1e-12 && (raw.distortion.k3 + 0.07233722).abs() < 1e-12);
    let rect = PinholeCamera::from_kitti_calib(&text, 1, true).unwrap();
    assert_eq!(rect.size, [1242, 375]);
    assert!((rect.intrinsics.fx - 721.5377).abs() < 1e-9 && rect.distortion.is_zero());
    // Undistortion round trip at the image corners, where the lens distorts most.
    for (u, v) in [(0.0, 0.0), (1391.0, 0.0), (0.0, 511.0), (1391.0, 511.0), (700.0, 250.0)] {
        let [x, y] = raw.pixel_to_normalized(u, v).unwrap();
        let back = raw.normalized_to_pixel(x, y);
        assert!((back[0] - u).abs() < 1e-7 && (back[1] - v).abs() < 1e-7, "({u}, {v}) → {back:?}");
    }
    for cam in 0..4 {
        assert!(PinholeCamera::from_kitti_calib(&text, cam, false).is_ok(), "camera {cam}");
    }
}

#[test]
fn euroc_cam0_matches_the_intrinsics_of_the_frames_source_notes() {
    let Some(dir) = dataset("euroc-mh01-frames") else { return };
    let notes = std::fs::read_to_string(dir.join("SOURCE.md")).unwrap();
    let cam = PinholeCamera::euroc_cam0();
    for v in [cam.intrinsics.fx, cam.intrinsics.fy, cam.intrinsics.cx, cam.intrinsics.cy] {
        assert!(notes.contains(&format!("{v}")), "{v} is in SOURCE.md");
    }
    let img = sensorkit::io::image_file::read_gray_image(&dir.join("mh01_frame1.png")).unwrap();
    assert_eq!([img.width(), img.height()], cam.size);
    // The strong barrel distortion moves a corner pixel outwards when undistorted.
    let [u, v] = cam.undistort_pixel(0.0, 0.0).unwrap();
    assert!(u < -10.0 && v < -10.0, "({u}, {v})");
}
