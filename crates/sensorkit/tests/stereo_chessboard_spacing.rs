//! The real stereo chessboard pairs (`opencv-samples/stereo-chessboard`): corners triangulated
//! through the rig are 25 mm apart, the board's square size.
//!
//! The pairs are not rectified, so the stored sub-pixel corners (an OpenCV result) are first
//! undistorted with the derived calibration and rotated into a rectified frame whose x axis is
//! the baseline (the right camera's centre `C = −Rᵀ·T` in the left frame); both cameras then
//! share the focal length of the left one and the rig is `StereoRig(f, 0, 0, |C|)`.

use nalgebra::{Matrix3, Vector3};
use sensorkit::vision::stereo::{triangulate, StereoMatch, StereoRig};
use std::collections::HashMap;

/// The `data: [...]` numbers of `name: !!opencv-matrix` in an OpenCV YAML file.
fn matrix(yml: &str, name: &str) -> Vec<f64> {
    let start = yml.find(&format!("{name}: !!opencv-matrix")).unwrap();
    let rest = &yml[start..];
    let open = rest.find('[').unwrap();
    let close = rest.find(']').unwrap();
    rest[open + 1..close].split(',').map(|s| s.trim().parse().unwrap()).collect()
}

/// Normalized image coordinates of pixel (u, v) with the 5-coefficient distortion removed
/// (fixed-point iteration, as `cv::undistortPoints`).
fn undistort(k: &[f64], d: &[f64], u: f64, v: f64) -> Vector3<f64> {
    let (x0, y0) = ((u - k[2]) / k[0], (v - k[5]) / k[4]);
    let (k1, k2, p1, p2, k3) = (d[0], d[1], d[2], d[3], d[4]);
    let (mut x, mut y) = (x0, y0);
    for _ in 0..50 {
        let r2 = x * x + y * y;
        let radial = 1.0 + k1 * r2 + k2 * r2 * r2 + k3 * r2 * r2 * r2;
        let dx = 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x);
        let dy = p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y;
        x = (x0 - dx) / radial;
        y = (y0 - dy) / radial;
    }
    Vector3::new(x, y, 1.0)
}

#[test]
fn triangulated_chessboard_corners_are_one_square_apart() {
    let Some(dir) = sensorkit::testdata::dataset("opencv-samples") else { return };
    let dir = dir.join("stereo-chessboard");
    let yml = std::fs::read_to_string(dir.join("stereo_calibration_opencv_derived.yml")).unwrap();
    let (k1, d1, k2, d2) = (matrix(&yml, "K1"), matrix(&yml, "D1"), matrix(&yml, "K2"), matrix(&yml, "D2"));
    let r = Matrix3::from_row_slice(&matrix(&yml, "R"));
    let t = Vector3::from_column_slice(&matrix(&yml, "T"));
    // Rectifying rotation: rows e1 (along the baseline), e2 (⊥ e1 and the old z), e3.
    let c = -r.transpose() * t;
    let e1 = c.normalize();
    let e2 = Vector3::new(-e1.y, e1.x, 0.0).normalize();
    let e3 = e1.cross(&e2);
    let rect = Matrix3::from_rows(&[e1.transpose(), e2.transpose(), e3.transpose()]);
    let f = k1[0];
    let rig = StereoRig::new(f, 0.0, 0.0, c.norm()).unwrap();
    let project = |ray: Vector3<f64>| (f * ray.x / ray.z, f * ray.y / ray.z);

    let mut corners: HashMap<String, Vec<(f64, f64)>> = HashMap::new();
    for line in std::fs::read_to_string(dir.join("corners_opencv_reference.txt")).unwrap().lines() {
        let f: Vec<&str> = line.split_whitespace().collect();
        if line.starts_with('#') || f.len() != 4 {
            continue;
        }
        corners.entry(f[0].to_string()).or_default().push((f[2].parse().unwrap(), f[3].parse().unwrap()));
    }
    let mut spacing = Vec::new();
    let mut sigmas = Vec::new();
    let mut rows = Vec::new();
    for (name, left) in &corners {
        let Some(id) = name.strip_prefix("left") else { continue };
        let Some(right) = corners.get(&format!("right{id}")) else { continue };
        if left.len() != 54 || right.len() != 54 {
            continue;
        }
        let pts: Vec<_> = left
            .iter()
            .zip(right)
            .map(|(&(ul, vl), &(ur, vr))| {
                let (xl, yl) = project(rect * undistort(&k1, &d1, ul, vl));
                let (xr, yr) = project(rect * r.transpose() * undistort(&k2, &d2, ur, vr));
                rows.push((yl - yr).abs());
                triangulate(&rig, &StereoMatch { u_left: xl, v: 0.5 * (yl + yr), u_right: xr }, 0.3).unwrap()
            })
            .collect();
        for i in 0..54 {
            if i % 9 != 8 {
                spacing.push((pts[i + 1].point - pts[i].point).norm());
            }
            if i + 9 < 54 {
                spacing.push((pts[i + 9].point - pts[i].point).norm());
            }
            sigmas.push(pts[i].cov[(2, 2)].sqrt());
        }
    }
    assert!(spacing.len() >= 10 * 93, "{} spacings", spacing.len());
    spacing.sort_by(f64::total_cmp);
    rows.sort_by(f64::total_cmp);
    let median = spacing[spacing.len() / 2];
    let (p10, p90) = (spacing[spacing.len() / 10], spacing[spacing.len() * 9 / 10]);
    let row_err = rows[rows.len() / 2];
    println!(
        "{} spacings: median {:.4} m (10–90 %: {:.4}–{:.4}), median row mismatch after rectification {row_err:.3} px, \
         median σ_z {:.4} m",
        spacing.len(),
        median,
        p10,
        p90,
        sigmas[sigmas.len() / 2]
    );
    // The calibration assumed 25 mm squares; its residual (0.45 px RMS) allows ~1 % of scale.
    assert!((median - 0.025).abs() < 0.0005, "median spacing {median}");
    assert!(p90 - p10 < 0.004, "spread {p10}…{p90}");
    assert!(row_err < 0.5, "rectification leaves {row_err} px between the rows");
}
