//! A synthetic Kinect-size cloud of a room corner, for tests and benchmarks.

use super::PointCloud;
use nalgebra::{Matrix3, Vector3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use sensorkit_core::camera::PinholeIntrinsics;

/// A synthetic cloud and the true surface of every point.
#[derive(Debug, Clone, PartialEq)]
pub struct SyntheticCloud {
    /// The organized 640×480 cloud, optical frame.
    pub cloud: PointCloud,
    /// Per point: 0 floor, 1 back wall, 2 left wall, 3 right wall, 9 box, −1 background.
    pub labels: Vec<i32>,
}

/// A 640×480 Kinect v1 view of a room corner (307 200 points): a floor, three walls and a box.
///
/// The camera is 1 m above the floor and pitched down by 20°. In the camera frame, with
/// `R = Rx(20°)`, the surfaces are `n·p = d` for the floor `R (0, 1, 0)`, 1 m; the back wall
/// `R (0, 0, 1)`, 4 m; the left wall `R (−1, 0, 0)`, 1.8 m; the right wall `R (1, 0, 0)`,
/// 2.2 m. Each pixel sees the nearest surface beyond 0.3 m; pixels 250 < u < 390,
/// 260 < v < 380 see a box at 1.6 m; rays that hit nothing get 6 m. The depth then gets
/// Gaussian noise `σ = 0.0015 z²`. This is the geometry of the peer benchmarks' cloud; the
/// noise is drawn from `ChaCha8Rng::seed_from_u64(seed)`, so it is deterministic.
pub fn synthetic_room_cloud(seed: u64) -> SyntheticCloud {
    let (w, h) = (640usize, 480usize);
    let k =
        PinholeIntrinsics { cx: (w as f64 - 1.0) / 2.0, cy: (h as f64 - 1.0) / 2.0, ..PinholeIntrinsics::KINECT_V1 };
    let (s, c) = 20f64.to_radians().sin_cos();
    let rx = Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c);
    let surfaces = [
        (rx * Vector3::new(0.0, 1.0, 0.0), 1.0),
        (rx * Vector3::new(0.0, 0.0, 1.0), 4.0),
        (rx * Vector3::new(-1.0, 0.0, 0.0), 1.8),
        (rx * Vector3::new(1.0, 0.0, 0.0), 2.2),
    ];
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut points = Vec::with_capacity(w * h);
    let mut labels = Vec::with_capacity(w * h);
    for v in 0..h {
        for u in 0..w {
            let ray = Vector3::new((u as f64 - k.cx) / k.fx, (v as f64 - k.cy) / k.fy, 1.0);
            let (mut depth, mut label) = (f64::INFINITY, -1);
            for (id, (n, d)) in surfaces.iter().enumerate() {
                let z = d / n.dot(&ray);
                if z > 0.3 && z < depth {
                    (depth, label) = (z, id as i32);
                }
            }
            if u > 250 && u < 390 && v > 260 && v < 380 {
                (depth, label) = (1.6, 9);
            }
            if !depth.is_finite() {
                depth = 6.0;
            }
            let noise: f64 = StandardNormal.sample(&mut rng);
            let z = depth + noise * 0.0015 * depth * depth;
            let p = ray * z;
            points.push([p.x as f32, p.y as f32, p.z as f32]);
            labels.push(label);
        }
    }
    SyntheticCloud { cloud: PointCloud { points, width: w, height: h, ..Default::default() }, labels }
}
