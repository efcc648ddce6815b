//! Plane extraction on synthetic clouds, bad inputs and determinism.

use super::voxel_reference::plain_voxel_grid;
use super::*;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

#[test]
fn room_planes_are_found_with_their_true_parameters() {
    let seed = 3;
    println!("seed {seed}");
    let room = synthetic_room_cloud(0);
    let found = extract_planes(&room.cloud, &PlaneExtractionParams { seed, ..Default::default() }).unwrap();
    assert!(found.planes.len() >= 4, "{}", found.planes.len());
    // Floor: n·p = 1 with n = R (0, 1, 0) pointing away from the camera, so the plane toward
    // the sensor is −n, d = 1.
    let (s, c) = 20f64.to_radians().sin_cos();
    let floor_n = nalgebra::Vector3::new(0.0, -c, -s);
    let floor = found.planes.iter().find(|p| (p.plane.normal.into_inner() - floor_n).norm() < 0.01).expect("floor");
    // 2 cm threshold over noise of a few mm: d within 5 mm, normal within 0.01 (checked above).
    assert!((floor.plane.d - 1.0).abs() < 5e-3, "{:?}", floor.plane);
    let floor_truth = room.labels.iter().filter(|&&l| l == 0).count();
    let correct = floor.inliers.iter().filter(|&&i| room.labels[i] == 0).count();
    assert!(correct as f64 > 0.95 * floor_truth as f64 && correct as f64 > 0.95 * floor.inliers.len() as f64);
    for w in found.planes.windows(2) {
        assert!(w[0].inliers.len() >= w[1].inliers.len());
    }
    for p in &found.planes {
        assert!(p.plane.d >= 0.0 && p.inliers.len() as f64 >= 0.03 * found.valid_points as f64);
        let cov = p.covariance.expect("covariance");
        assert!(cov.cov[(2, 2)] > 0.0 && cov.cov[(2, 2)].sqrt() < 1e-3);
    }
    assert_eq!(found.labels.len(), room.cloud.len());
}

#[test]
fn same_seed_gives_the_same_planes_with_or_without_parallel() {
    let room = synthetic_room_cloud(1);
    let params = PlaneExtractionParams { threshold: 0.01, ..Default::default() };
    let a = extract_planes(&room.cloud, &PlaneExtractionParams { seed: 9, ..params.clone() }).unwrap();
    let b = extract_planes(&room.cloud, &PlaneExtractionParams { seed: 9, ..params.clone() }).unwrap();
    assert_eq!(a, b);
    let summary: Vec<(usize, usize)> = a.planes.iter().map(|p| (p.inliers.len(), p.trials)).collect();
    println!("{summary:?} {:.17}", a.planes[0].plane.d);
    // Golden values, the same for `--features parallel`.
    assert_eq!(summary, GOLDEN);
    assert_eq!(a.planes[0].plane.d, 1.000_115_682_065_585_4);
}
const GOLDEN: [(usize, usize); 6] =
    [(168211, 27), (33471, 334), (23222, 220), (23103, 530), (16387, 222), (11483, 309)];

#[test]
fn degenerate_clouds_give_no_plane_and_no_panic() {
    let params = PlaneExtractionParams::default();
    let empty = PointCloud::default();
    let r = extract_planes(&empty, &params).unwrap();
    assert!(r.planes.is_empty() && r.labels.is_empty());
    let two = PointCloud::from_points(vec![[0.0, 0.0, 1.0], [1.0, 0.0, 1.0]]);
    assert!(extract_planes(&two, &params).unwrap().planes.is_empty());
    let same = PointCloud::from_points(vec![[0.5, 0.5, 1.0]; 100]);
    assert!(extract_planes(&same, &params).unwrap().planes.is_empty());
    let line = PointCloud::from_points((0..100).map(|i| [i as f32 * 0.01, 0.0, 1.0]).collect());
    assert!(extract_planes(&line, &params).unwrap().planes.is_empty());
    let nan = PointCloud::from_points(vec![[f32::NAN, 0.0, 1.0]; 50]);
    let r = extract_planes(&nan, &params).unwrap();
    assert!(r.planes.is_empty() && r.invalid_points == 50 && r.labels == vec![-1; 50]);
    let bad = PlaneExtractionParams { threshold: -1.0, ..Default::default() };
    assert!(extract_planes(&line, &bad).is_err());
}

#[test]
fn nan_points_are_skipped_and_counted() {
    let mut pts: Vec<[f32; 3]> = (0..400).map(|i| [(i % 20) as f32 * 0.05, (i / 20) as f32 * 0.05, 2.0]).collect();
    pts.extend(vec![[f32::NAN, f32::NAN, f32::NAN]; 30]);
    pts.push([0.1, f32::INFINITY, 2.0]);
    let cloud = PointCloud::from_points(pts);
    let r = extract_planes(&cloud, &PlaneExtractionParams { seed: 2, ..Default::default() }).unwrap();
    assert_eq!((r.invalid_points, r.valid_points, r.planes.len()), (31, 400, 1));
    assert_eq!(r.planes[0].inliers.len(), 400);
    assert!((r.planes[0].plane.d - 2.0).abs() < 1e-6 && (r.planes[0].plane.normal.z + 1.0).abs() < 1e-6);
}

#[test]
fn zero_by_zero_depth_image_gives_an_empty_cloud_and_bad_sizes_an_error() {
    let cloud = depth_to_cloud(&DepthImage::default(), &DepthParams::default()).unwrap();
    assert!(cloud.is_empty());
    let bad = DepthImage { width: 3, height: 2, data: vec![1; 5] };
    assert!(depth_to_cloud(&bad, &DepthParams::default()).is_err());
    let ok = DepthImage { width: 2, height: 1, data: vec![0, 5000] };
    let c = depth_to_cloud(&ok, &DepthParams { scale: 5000.0, ..Default::default() }).unwrap();
    assert!(c.points[0][2].is_nan() && (c.points[1][2] - 1.0).abs() < 1e-7);
    assert!(depth_to_cloud(&ok, &DepthParams { scale: 0.0, ..Default::default() }).is_err());
    // 2^63 × 2 wraps to 0 = data.len(): the product must be checked, not wrapped.
    let wraps = DepthImage { width: 1 << 63, height: 2, data: vec![] };
    assert!(depth_to_cloud(&wraps, &DepthParams::default()).is_err());
}

#[test]
fn connectivity_keeps_the_largest_cluster_of_a_plane() {
    // Two coplanar patches 1 m apart on z = 2: 300 and 100 points.
    let mut pts: Vec<[f32; 3]> = (0..300).map(|i| [(i % 20) as f32 * 0.02, (i / 20) as f32 * 0.02, 2.0]).collect();
    pts.extend((0..100).map(|i| [1.5 + (i % 10) as f32 * 0.02, (i / 10) as f32 * 0.02, 2.0]));
    let cloud = PointCloud::from_points(pts);
    let params = PlaneExtractionParams { connectivity: Some(0.05), min_fraction: 0.2, ..Default::default() };
    let r = extract_planes(&cloud, &PlaneExtractionParams { seed: 4, ..params.clone() }).unwrap();
    assert_eq!(r.planes.len(), 2);
    assert_eq!((r.planes[0].inliers.len(), r.planes[1].inliers.len()), (300, 100));
    let all: Vec<usize> = (0..400).collect();
    assert_eq!(largest_connected_subset(&cloud.points, &all, 0.05).len(), 300);
    assert!(largest_connected_subset(&cloud.points, &all, f64::NAN).is_empty());
}

#[test]
fn voxel_grid_averages_points_per_cell() {
    let room = synthetic_room_cloud(0);
    let down = voxel_downsample(&room.cloud.points, 0.02).unwrap();
    // 307 200 points with depth noise of up to 5 cm at 6 m: about 90 000 cells of 2 cm.
    assert!(down.len() > 50_000 && down.len() < room.cloud.len() / 2, "{}", down.len());
    assert!(voxel_downsample(&room.cloud.points, 0.0).is_err());
    assert!(voxel_downsample(&[], 0.1).unwrap().is_empty());
    assert_eq!(voxel_downsample(&[[f32::NAN, 0.0, 0.0]], 0.1).unwrap().len(), 0);
    // Negative coordinates floor down: −0.001 and +0.001 are in different cells.
    assert_eq!(voxel_downsample(&[[-0.001, 0.0, 0.0], [0.001, 0.0, 0.0]], 0.1).unwrap().len(), 2);
}

#[test]
fn voxel_grid_equals_a_plain_map_of_cells_in_first_met_order() {
    use rand::Rng;
    // Sparse random points: most cells hold one or two points.
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let mut points: Vec<[f32; 3]> = (0..5000).map(|_| [0; 3].map(|_: i32| rng.random_range(-1.0f32..1.0))).collect();
    points.extend_from_within(..2000); // repeated points land in cells met long before
    points.push([f32::INFINITY, 0.0, 0.0]);
    let leaf = 0.05;
    let expected = plain_voxel_grid(&points, leaf);
    assert!(expected.len() > 4000, "{}", expected.len());
    // The same sums in the same order: equal to the bit.
    assert_eq!(voxel_downsample(&points, leaf).unwrap(), expected);
    // The Kinect-like room: dense cells of a few points each.
    let room = synthetic_room_cloud(3);
    let points = &room.cloud.points[..60_000];
    assert_eq!(voxel_downsample(points, 0.02).unwrap(), plain_voxel_grid(points, 0.02));
}

#[test]
fn voxel_lane_pass_floors_as_the_scalar_key() {
    use super::voxel::{cell_coords, voxel_key};
    use rand::Rng;
    // Exact integers, ±0, ties, values just below and above cell borders, the range limits and
    // non-finite values: the branch-free floor gives the cells of `voxel_key`.
    let limit = (1u32 << 20) as f32;
    let mut values = vec![0.0f32, -0.0, 1e-30, -1e-30, 0.5, -0.5, 2.5, -2.5, 3.0, -3.0, 1.0, -1.0];
    values.extend([limit, -limit, limit * (1.0 - f32::EPSILON), -limit * (1.0 + f32::EPSILON), 1e30, -1e30]);
    values.extend([f32::NAN, f32::INFINITY, f32::NEG_INFINITY, f32::MIN_POSITIVE, -f32::MIN_POSITIVE]);
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    values.extend((0..20_000).map(|_| {
        let v: f32 = rng.random_range(-50.0..50.0);
        // Round some to a multiple of the leaf so that they sit on a cell border.
        if rng.random_bool(0.3) {
            (v / 0.02).round() * 0.02
        } else {
            v
        }
    }));
    for leaf in [1.0, 0.02, 0.1, 3.0] {
        let inv = 1.0 / leaf;
        let mut lanes = vec![0u32; values.len()];
        cell_coords(&values, inv, &mut lanes);
        for (&v, &c) in values.iter().zip(&lanes) {
            let scalar = voxel_key(&[v, 0.0, 0.0], inv).map(|k| k[0]).filter(|k| (-(1 << 20)..1 << 20).contains(k));
            assert_eq!(scalar.map(|k| (k + (1 << 20)) as u32).unwrap_or(u32::MAX), c, "{v} at leaf {leaf}");
        }
    }
}

#[test]
fn voxel_grid_of_a_regular_lattice_and_of_the_whole_room_equals_the_plain_map() {
    // Points every 8 cm in 2 cm cells: every cell has the same place in its 4 × 4 × 4 block.
    let points: Vec<[f32; 3]> = (0..40_000)
        .map(|i| [(i % 40) as f32 * 0.08 + 0.01, (i / 40 % 40) as f32 * 0.08 + 0.01, (i / 1600) as f32 * 0.08 + 0.01])
        .collect();
    let down = voxel_downsample(&points, 0.02).unwrap();
    assert_eq!(down.len(), 40_000);
    assert_eq!(down, plain_voxel_grid(&points, 0.02));
    let room = synthetic_room_cloud(0);
    assert_eq!(voxel_downsample(&room.cloud.points, 0.02).unwrap(), plain_voxel_grid(&room.cloud.points, 0.02));
}

#[test]
fn voxel_grid_of_a_cloud_kilometres_across_skips_far_points_and_refuses_points_out_of_range() {
    // ±20 km of 2 cm cells on every axis: a key of 63 bits, too wide to pack with the index.
    let mut points: Vec<[f32; 3]> = vec![[-2e4, -2e4, -2e4], [2e4, 2e4, 2e4], [1.0, 1.0, 1.0], [-2e4, -2e4, -2e4]];
    points.extend((0..100).map(|i| [i as f32 * 0.013, -(i as f32) * 0.007, 0.5]));
    assert_eq!(voxel_downsample(&points, 0.02).unwrap(), plain_voxel_grid(&points, 0.02));
    // Beyond ±2⁶² cells a point has no cell and is skipped, as a non-finite one.
    points.push([1e30, 0.0, 0.0]);
    assert_eq!(voxel_downsample(&points, 0.02).unwrap(), plain_voxel_grid(&points, 0.02));
    // 30 km of 2 cm cells is more than 2²⁰ cells: an error naming the point.
    points.push([3e4, 0.0, 0.0]);
    let e = voxel_downsample(&points, 0.02).unwrap_err().to_string();
    assert!(e.contains("30000") && e.contains("2^20"), "{e}");
}

#[test]
fn extrinsics_move_the_cloud_and_its_planes_consistently() {
    use sensorkit_core::geometry::transform3_from_xyz_quat;
    let cloud =
        PointCloud::from_points((0..100).map(|i| [(i % 10) as f32 * 0.1, (i / 10) as f32 * 0.1, 2.0]).collect());
    // world_from_camera: the optical z axis becomes world x, optical x becomes world −y, 1 m up.
    let world_from_camera = transform3_from_xyz_quat([0.1, 0.0, 1.0], [-0.5, 0.5, -0.5, 0.5]).unwrap();
    let moved = cloud.transformed(&world_from_camera);
    let p = moved.points[0];
    assert!((p[0] - 2.1).abs() < 1e-6 && p[1].abs() < 1e-6 && (p[2] - 1.0).abs() < 1e-6, "{p:?}");
    let p = moved.points[1];
    assert!((p[1] + 0.1).abs() < 1e-6, "{p:?}");
    // The plane of the moved cloud is the moved plane of the cloud (normal toward the new origin).
    let params = PlaneExtractionParams::default();
    let in_camera =
        extract_planes(&cloud, &PlaneExtractionParams { seed: 1, ..params.clone() }).unwrap().planes[0].plane;
    let in_world =
        extract_planes(&moved, &PlaneExtractionParams { seed: 1, ..params.clone() }).unwrap().planes[0].plane;
    let expected = in_camera.transform(&world_from_camera);
    // f32 storage of the moved points: 1e-6 m.
    assert!((in_world.normal.into_inner() - expected.normal.into_inner()).norm() < 1e-5, "{in_world:?} {expected:?}");
    assert!((in_world.d - expected.d).abs() < 1e-5 && (in_world.d - 2.1).abs() < 1e-5);
}

#[test]
fn synthetic_room_has_the_peer_cloud_surfaces() {
    // The peer generator's label counts (same geometry, independent noise):
    // floor 169 512, back 100 598, left 16 316, right 4 233, box 16 541.
    let room = synthetic_room_cloud(0);
    let count = |l: i32| room.labels.iter().filter(|&&x| x == l).count();
    assert_eq!([count(0), count(1), count(2), count(3), count(9)], [169_512, 100_598, 16_316, 4_233, 16_541]);
}

#[test]
fn a_plane_of_three_points_has_a_covariance_and_tangents() {
    let cloud = PointCloud::from_points(vec![[0.0, 0.0, 2.0], [1.0, 0.0, 2.0], [0.0, 1.0, 2.5]]);
    let params = PlaneExtractionParams { min_fraction: 0.0, ..Default::default() };
    let found = extract_planes(&cloud, &params).unwrap();
    assert_eq!(found.planes.len(), 1);
    let p = &found.planes[0];
    let cov = p.covariance.expect("a covariance for a 3-point plane");
    // No residual is left: σ is the prior σ₀ = threshold / √3.
    assert!((cov.sigma - 0.02 / 3f64.sqrt()).abs() < 1e-12, "{}", cov.sigma);
    assert!(cov.cov.cholesky().is_some(), "{}", cov.cov);
    let n = p.plane.normal.into_inner();
    let [t1, t2] = cov.tangents;
    for (a, b) in [(t1, t2), (t1, n), (t2, n)] {
        assert!(a.dot(&b).abs() < 1e-9 && (a.norm() - 1.0).abs() < 1e-9);
    }
}

#[test]
fn exactly_planar_points_get_the_documented_covariance_floor() {
    let points: Vec<[f32; 3]> = (0..100).map(|k| [(k % 10) as f32 * 0.1, (k / 10) as f32 * 0.1, 2.0]).collect();
    let found = extract_planes(&PointCloud::from_points(points), &PlaneExtractionParams::default()).unwrap();
    assert_eq!(found.planes.len(), 1);
    let cov = found.planes[0].covariance.expect("covariance");
    // σ² = (λ_min + σ₀²) / (m − 2) with λ_min = 0, σ₀ = threshold / √3, m = 100.
    let expected = (0.02f64.powi(2) / 3.0 / 98.0).sqrt();
    assert!((cov.sigma / expected - 1.0).abs() < 1e-6, "{} vs {expected}", cov.sigma);
    assert!((0..3).all(|k| cov.cov[(k, k)] > 0.0), "{}", cov.cov);
}

/// A floor in two patches 1.8° and 1 cm apart (as a Kinect sees a real floor), a table 10 cm
/// above it and a wall: the floor is one plane, the table and the wall stay apart.
#[test]
fn a_floor_cut_in_two_by_ransac_comes_back_as_one_plane() {
    use rand_distr::{Distribution, Normal};
    let seed = 4;
    println!("seed {seed}");
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let noise = Normal::new(0.0, 0.003).unwrap();
    let tilt = 1.8f64.to_radians().tan();
    let mut points = Vec::new();
    let mut truth = Vec::new();
    let grid = |n: usize| (0..n * n).map(move |k| ((k % n) as f64 / n as f64, (k / n) as f64 / n as f64));
    for (u, v) in grid(40) {
        let (x, y) = (1.0 + 4.0 * u, -1.0 + 2.0 * v);
        let z = if x < 3.0 { -1.0 } else { -0.99 + tilt * (x - 3.0) };
        points.push([x, y, z + noise.sample(&mut rng)]);
        truth.push(0);
    }
    for (u, v) in grid(30) {
        points.push([6.0 + noise.sample(&mut rng), -1.0 + 2.0 * u, -1.0 + 2.0 * v]);
        truth.push(1);
    }
    for (u, v) in grid(12) {
        points.push([1.5 + u, -0.5 + 0.5 * v, -0.9 + noise.sample(&mut rng)]);
        truth.push(2);
    }
    let cloud = PointCloud::from_points(points.iter().map(|p| p.map(|c| c as f32)).collect());
    let params = PlaneExtractionParams { seed, threshold: 0.01, ..Default::default() };
    let floors = |found: &PlaneExtraction| {
        found.planes.iter().filter(|p| p.inliers.iter().filter(|&&i| truth[i] == 0).count() > 50).count()
    };
    let summary = |found: &PlaneExtraction| {
        found.planes.iter().map(|p| (p.inliers.len(), p.plane.normal.z, p.plane.d)).collect::<Vec<_>>()
    };
    let unmerged = extract_planes(&cloud, &PlaneExtractionParams { merge: None, ..params.clone() }).unwrap();
    assert!(floors(&unmerged) >= 2, "RANSAC alone keeps the floor whole: {:?}", summary(&unmerged));
    let found = extract_planes(&cloud, &params).unwrap();
    assert_eq!(floors(&found), 1, "{:?}", summary(&found));
    for (label, size) in [(0, 1600), (1, 900), (2, 144)] {
        let best = found.planes.iter().map(|p| p.inliers.iter().filter(|&&i| truth[i] == label).count()).max();
        assert!(best.unwrap_or(0) as f64 > 0.9 * size as f64, "surface {label}: {best:?} of {size}");
    }
    // The table is not merged into the floor: the floor plane holds almost none of it.
    let floor = found.planes.iter().max_by_key(|p| p.inliers.iter().filter(|&&i| truth[i] == 0).count()).unwrap();
    assert!(floor.inliers.iter().filter(|&&i| truth[i] == 2).count() < 20);
    assert!(floor.covariance.is_some());
}
