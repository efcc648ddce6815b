//! Plane extraction on the shared real clouds and depth images: Kinect tabletops with
//! ground-truth labels, PCL test clouds, 3D laser room scans, PbMap RGB-D clouds, KITTI
//! Velodyne and single RGB-D frames. Every run uses seed 0 and is deterministic.

use sensorkit::cloud::{
    depth_to_cloud, extract_planes, DepthParams, PlaneExtraction, PlaneExtractionParams, PointCloud,
};

use sensorkit::camera::PinholeIntrinsics;
use sensorkit::io::cloud_file::read_cloud;
use sensorkit::io::depth_png::read_depth_png;
use sensorkit::testdata::dataset;

#[path = "../../sensorkit-sensors/src/cloud/voxel_reference.rs"]
mod voxel_reference;
use voxel_reference::plain_voxel_grid;

fn planes(cloud: &PointCloud, threshold: f64, max_planes: usize) -> PlaneExtraction {
    let params = PlaneExtractionParams { threshold, max_planes, ..Default::default() };
    extract_planes(cloud, &params).expect("valid parameters")
}

/// The pairs of planes that are one surface twice: normals within 3° and, at the midpoint of
/// their centroids, less than the inlier threshold apart.
fn same_surface_pairs(found: &PlaneExtraction, threshold: f64) -> Vec<(usize, usize, f64, f64)> {
    let mut out = Vec::new();
    for (i, a) in found.planes.iter().enumerate() {
        for (j, b) in found.planes.iter().enumerate().skip(i + 1) {
            let cos = a.plane.normal.dot(&b.plane.normal);
            let angle = cos.abs().min(1.0).acos().to_degrees();
            let m = (a.centroid.coords + b.centroid.coords) / 2.0;
            let step = (a.plane.normal.dot(&m) + a.plane.d) - cos.signum() * (b.plane.normal.dot(&m) + b.plane.d);
            if angle < 3.0 && step.abs() < threshold {
                out.push((i, j, angle, step));
            }
        }
    }
    out
}

fn every_kth(cloud: &PointCloud, k: usize) -> PointCloud {
    PointCloud::from_points(cloud.points.iter().step_by(k).copied().collect())
}

#[test]
fn table_plane_inliers_of_every_mosd_cloud_match_the_labels() {
    let Some(dir) = dataset("mosd-tabletop-segmentation") else { return };
    for name in ["learn0", "learn33", "test0", "test16", "test24", "test31", "test43", "test55"] {
        let cloud = read_cloud(&dir.join(format!("{name}.ascii.pcd.gz"))).unwrap();
        let labels = cloud.label.clone().unwrap();
        let found = planes(&cloud, 0.01, 1);
        let is_table = |i: usize| (1..=9).contains(&labels[i]);
        let table = (0..cloud.len()).filter(|&i| cloud.points[i][2].is_finite() && is_table(i)).count();
        let inliers = &found.planes[0].inliers;
        let hit = inliers.iter().filter(|&&i| is_table(i)).count();
        let (precision, recall) = (hit as f64 / inliers.len() as f64, hit as f64 / table as f64);
        println!("{name}: precision {precision:.4} recall {recall:.4}");
        // Measured (seed 0, 1 cm): precision 0.967–0.998, recall ≥ 0.997; Open3D's
        // segment_plane gets 0.968–0.999 and ≥ 0.988. The bounds leave room for other seeds.
        assert!(precision > 0.95 && recall > 0.98, "{name}: precision {precision} recall {recall}");
        assert_eq!(found.invalid_points, cloud.invalid_count());
    }
}

#[test]
fn pcl_test_clouds_have_their_table_and_office_planes() {
    let Some(dir) = dataset("pcl-test-clouds") else { return };
    let table = read_cloud(&dir.join("table_scene_mug_stereo_textured.ascii.pcd.gz")).unwrap();
    let found = planes(&table, 0.01, 3);
    println!("table scene: {:?}", found.planes.iter().map(|p| p.inliers.len()).collect::<Vec<_>>());
    // The table fills most of the valid points (PCL's tutorial cloud).
    assert!(found.planes[0].inliers.len() as f64 > 0.4 * found.valid_points as f64);
    let office = read_cloud(&dir.join("office1.ascii.pcd.gz")).unwrap();
    let found = planes(&every_kth(&office, 4), 0.02, 10);
    println!("office1: {} planes", found.planes.len());
    assert!(found.planes.len() >= 3);
}

#[test]
fn room_scans_have_floor_and_ceiling_planes() {
    let Some(dir) = dataset("pcl-room-scans") else { return };
    for name in ["room_scan1", "room_scan2"] {
        let cloud = every_kth(&read_cloud(&dir.join(format!("{name}.ascii.pcd.gz"))).unwrap(), 4);
        let found = planes(&cloud, 0.03, 6);
        // Heights z = −d / n_z of the horizontal planes (floor, ceiling, furniture).
        let heights: Vec<f64> = found
            .planes
            .iter()
            .filter(|p| p.plane.normal.z.abs() > 0.99)
            .map(|p| -p.plane.d / p.plane.normal.z)
            .collect();
        println!("{name}: {} planes, horizontal ones at z = {heights:.2?}", found.planes.len());
        let spread =
            heights.iter().cloned().fold(f64::MIN, f64::max) - heights.iter().cloned().fold(f64::MAX, f64::min);
        // Floor and ceiling of a room: more than 1.5 m apart (the scans span about 3 m in z).
        assert!(heights.len() >= 2 && spread > 1.5, "{name}: {heights:?}");
    }
}

#[test]
fn pbmap_rgbd_clouds_have_a_dominant_plane_and_their_nan_points_are_skipped() {
    let Some(dir) = dataset("pbmap-rgbd-planes") else { return };
    for k in 0..4 {
        let cloud = read_cloud(&dir.join(format!("pointcloud{k}.pcd.gz"))).unwrap();
        assert_eq!((cloud.width, cloud.height), (160, 120));
        let found = planes(&cloud, 0.02, 10);
        println!("pointcloud{k}: {} valid, {} planes", found.valid_points, found.planes.len());
        assert!(found.valid_points > 15_000 && found.valid_points < 19_200);
        // Cloud 0 is a single wall; the others hold several planes.
        let share = found.planes[0].inliers.len() as f64 / found.valid_points as f64;
        assert!(share > 0.15, "pointcloud{k}: largest plane holds {share}");
        assert_eq!(found.invalid_points, 19_200 - found.valid_points);
    }
}

#[test]
fn kitti_velodyne_ground_plane_is_below_the_sensor() {
    let Some(dir) = dataset("kitti-samples") else { return };
    for name in ["odometry_seq00_velodyne_000000.bin.gz", "raw_2011_09_26_drive_0079_velodyne_0000000000.bin.gz"] {
        let cloud = every_kth(&read_cloud(&dir.join(name)).unwrap(), 2);
        let found = planes(&cloud, 0.1, 1);
        let ground = &found.planes[0];
        println!(
            "{name}: n {:?} d {:.3} inliers {}",
            ground.plane.normal.as_slice(),
            ground.plane.d,
            ground.inliers.len()
        );
        // The HDL-64E is mounted 1.73 m above the road; the road is not perfectly flat.
        assert!(ground.plane.normal.z > 0.98 && (ground.plane.d - 1.73).abs() < 0.2, "{:?}", ground.plane);
    }
}

/// At the command's defaults (2 cm, up to 10 planes) the road used to be cut into four to six
/// planes, 0.1–1.4° and up to 11 cm apart: the four largest planes were all ground, and the
/// largest held less than half of the ground's inliers.
#[test]
fn kitti_ground_is_mostly_one_plane_at_the_default_threshold() {
    let Some(dir) = dataset("kitti-samples") else { return };
    for name in ["odometry_seq00_velodyne_000000.bin.gz", "raw_2011_09_26_drive_0079_velodyne_0000000000.bin.gz"] {
        let cloud = every_kth(&read_cloud(&dir.join(name)).unwrap(), 2);
        let found = planes(&cloud, 0.02, 10);
        let ground = |p: &&sensorkit::cloud::DetectedPlane| p.plane.normal.z > 0.99 && (p.plane.d - 1.75).abs() < 0.15;
        let grounds: Vec<_> = found.planes.iter().filter(ground).map(|p| (p.plane.d, p.inliers.len())).collect();
        println!("{name}: {} planes, ground planes (d, inliers): {grounds:?}", found.planes.len());
        let total: usize = grounds.iter().map(|g| g.1).sum();
        let largest = grounds.iter().map(|g| g.1).max().unwrap_or(0);
        assert!(grounds.len() <= 2 && largest * 2 > total, "{name}: {grounds:?}");
        assert!(found.planes.iter().all(|p| p.covariance.is_some()));
    }
}

#[test]
fn rgbd_depth_frames_give_planes_in_the_optical_frame() {
    let Some(dir) = dataset("rgbd-frames") else { return };
    let frames = [
        ("tum/depth.png", PinholeIntrinsics::KINECT_V1, 5000.0),
        (
            "mrpt-openni2-bookshelf/depth_mm.png",
            PinholeIntrinsics::new(572.882768, 542.739980, 314.649173, 240.160459).unwrap(),
            1000.0,
        ),
        (
            "pcl-openni-grabber/frame_20121214T142255.814212_depth_mm.png",
            PinholeIntrinsics::new(525.0, 525.0, 320.0, 240.0).unwrap(),
            1000.0,
        ),
        ("nyu-v2/depth_mm_derived.png", PinholeIntrinsics::KINECT_V1, 1000.0),
        ("sun-rgbd/depth_mm_derived.png", PinholeIntrinsics::KINECT_V1, 1000.0),
    ];
    for (name, intrinsics, scale) in frames {
        let depth = read_depth_png(&dir.join(name)).unwrap();
        assert_eq!((depth.width, depth.height), (640, 480));
        let cloud = depth_to_cloud(&depth, &DepthParams { intrinsics, scale, ..Default::default() }).unwrap();
        let found = planes(&cloud, 0.02, 10);
        println!("{name}: {} planes, largest {}", found.planes.len(), found.planes[0].inliers.len());
        assert_eq!(found.labels.len(), 640 * 480);
        assert!(!found.planes.is_empty());
        for p in &found.planes {
            assert!(p.plane.d >= 0.0 && p.covariance.is_some());
        }
        // The TUM floor used to come back as two planes 1–3° and 1–3 cm apart.
        let twice = same_surface_pairs(&found, 0.02);
        assert!(twice.is_empty(), "{name}: one surface in several planes (i, j, angle °, step m): {twice:?}");
    }
}

#[test]
fn voxel_grid_of_real_clouds_equals_a_plain_map_of_cells() {
    let mut clouds = Vec::new();
    if let Some(dir) = dataset("rgbd-frames") {
        let depth = read_depth_png(&dir.join("tum/depth.png")).unwrap();
        let params = DepthParams { intrinsics: PinholeIntrinsics::KINECT_V1, scale: 5000.0, ..Default::default() };
        clouds.push(("tum/depth.png", depth_to_cloud(&depth, &params).unwrap()));
    }
    if let Some(dir) = dataset("kitti-samples") {
        for name in ["odometry_seq00_velodyne_000000.bin.gz", "raw_2011_09_26_drive_0079_velodyne_0000000000.bin.gz"] {
            clouds.push((name, read_cloud(&dir.join(name)).unwrap()));
        }
    }
    for (name, cloud) in &clouds {
        for leaf in [0.02, 0.1] {
            let down = sensorkit::cloud::voxel_downsample(&cloud.points, leaf).unwrap();
            println!("{name}: {} points, {} cells of {leaf} m", cloud.points.len(), down.len());
            assert!(down.len() > 1000, "{name}: {}", down.len());
            assert!(down == plain_voxel_grid(&cloud.points, leaf), "{name} at {leaf} m");
        }
    }
}
