//! Seed inputs of every target: small slices of the real data sets (`SENSORKIT_DATA`, see
//! `sensorkit::testdata`) and a few hand-written files, built at run time so that no data set is
//! copied into the repository.
//!
//! Text logs give their first lines; clouds give their first points, written back by
//! sensorkit's own writers (ASCII and binary); images give a small crop. A seed is kept under
//! a few kilobytes so that libFuzzer's mutations stay cheap.

use crate::{f64_bytes, gzip, scratch};
use sensorkit::io;
use sensorkit::testdata::dataset;
use std::path::{Path, PathBuf};

/// Lines of a text file kept in a seed.
const LINES: usize = 40;

/// `set/file` of the shared data, when present.
fn data_file(set: &str, file: &str) -> Option<PathBuf> {
    dataset(set).map(|d| d.join(file)).filter(|p| p.is_file())
}

/// The first `n` lines of a (possibly gzipped) text file.
fn head(path: &Path, n: usize) -> Option<Vec<u8>> {
    let lines = io::read_text_lines(path).ok()?;
    let mut out = lines.into_iter().take(n).collect::<Vec<_>>().join("\n");
    out.push('\n');
    Some(out.into_bytes())
}

fn head_of(set: &str, file: &str, n: usize) -> Option<Vec<u8>> {
    head(&data_file(set, file)?, n)
}

/// The first lines of a data file, plain and gzipped.
fn text_seeds(out: &mut Vec<Vec<u8>>, set: &str, file: &str) {
    if let Some(h) = head_of(set, file, LINES) {
        out.push(gzip(&h));
        out.push(h);
    }
}

/// Lines of a data file that start with one of `tags`, at most `n` of them, with the header
/// lines that start with `#` or `PARAM`.
fn tagged_lines(set: &str, file: &str, tags: &[&str], n: usize) -> Option<Vec<u8>> {
    let lines = io::read_text_lines(&data_file(set, file)?).ok()?;
    let mut count = 0;
    let mut out = String::new();
    for l in lines {
        let keep_header = l.starts_with('#') || l.starts_with("PARAM");
        if keep_header || (tags.iter().any(|t| l.starts_with(t)) && count < n) {
            count += usize::from(!keep_header);
            out.push_str(&l);
            out.push('\n');
        }
        if count >= n {
            break;
        }
    }
    Some(out.into_bytes())
}

/// The first `n` valid points of a cloud file.
fn cloud_head(set: &str, file: &str, n: usize) -> Option<sensorkit::cloud::PointCloud> {
    let cloud = io::cloud_file::read_cloud(&data_file(set, file)?).ok()?;
    let points: Vec<[f32; 3]> = cloud.points.into_iter().filter(|p| p.iter().all(|v| v.is_finite())).take(n).collect();
    Some(sensorkit::cloud::PointCloud::from_points(points))
}

/// A cloud written by one of sensorkit's writers, as bytes.
fn written(file: &str, write: impl FnOnce(&Path) -> sensorkit::Result<()>) -> Option<Vec<u8>> {
    let path = scratch(file);
    write(&path).ok()?;
    std::fs::read(&path).ok()
}

/// A small crop of a gray image file.
fn gray_crop(set: &str, file: &str, w: usize, h: usize) -> Option<sensorkit::vision::GrayImage> {
    let img = io::image_file::read_gray_image(&data_file(set, file)?).ok()?;
    let (x0, y0) = (img.width().saturating_sub(w) / 2, img.height().saturating_sub(h) / 2);
    Some(sensorkit::vision::Image::from_fn(w.min(img.width()), h.min(img.height()), |x, y| {
        img.get(x0 + x, y0 + y).unwrap_or(0)
    }))
}

/// A small crop of a 16-bit depth PNG.
fn depth_crop(set: &str, file: &str, w: usize, h: usize) -> Option<sensorkit::cloud::DepthImage> {
    let d = io::depth_png::read_depth_png(&data_file(set, file)?).ok()?;
    let (w, h) = (w.min(d.width), h.min(d.height));
    let (x0, y0) = ((d.width - w) / 2, (d.height - h) / 2);
    let data =
        (0..h).flat_map(|y| (0..w).map(move |x| (x, y))).map(|(x, y)| d.data[(y0 + y) * d.width + x0 + x]).collect();
    Some(sensorkit::cloud::DepthImage { width: w, height: h, data })
}

/// The bytes of a PGM (P5) of `img`.
fn pgm(img: &sensorkit::vision::GrayImage) -> Vec<u8> {
    let mut out = format!("P5\n{} {}\n255\n", img.width(), img.height()).into_bytes();
    out.extend_from_slice(img.as_slice());
    out
}

/// The laser harness's input for `ranges` (see `arrays::laser_lines`).
pub fn laser_input(method: u8, angle_min: f64, increment: f64, range_max: f64, ranges: &[f64]) -> Vec<u8> {
    let mut out = vec![method];
    for v in [angle_min, increment, 0.0, range_max] {
        out.extend_from_slice(&f64_bytes(v));
    }
    for &r in ranges {
        out.extend_from_slice(&(r as f32).to_le_bytes());
    }
    out
}

/// The plane harness's input for `points` (see `arrays::planes`).
pub fn planes_input(threshold: f64, leaf: f64, flags: u8, points: &[[f32; 3]]) -> Vec<u8> {
    let mut out = Vec::new();
    out.extend_from_slice(&f64_bytes(threshold));
    out.extend_from_slice(&f64_bytes(leaf));
    out.push(flags);
    for p in points {
        for v in p {
            out.extend_from_slice(&v.to_le_bytes());
        }
    }
    out
}

/// The seeds of the target `name` (empty for an unknown name).
pub fn seeds(name: &str) -> Vec<Vec<u8>> {
    let mut out: Vec<Vec<u8>> = Vec::new();
    match name {
        "jsonl" | "trajectory" => {
            out.push(br#"{"t":0,"type":"start","pose":[0,0,0]}
{"t":0.1,"type":"odometry","delta":[0.1,0,0.01],"cov":[1e-4,0,0,0,1e-4,0,0,0,1e-5]}
{"t":0.2,"type":"truth","pose":[0.1,0,0.01]}
{"t":0.3,"type":"ranges","observations":[{"id":1,"range":2.5}],"range_sigma":0.1}
{"t":0.4,"type":"scan","angle_min":-1.57,"angle_increment":0.5,"range_min":0.1,"range_max":8,"ranges":[1,2,null,3,4,5,6]}
"#
            .to_vec());
            if name == "trajectory" {
                out.push(b"# t x y z qx qy qz qw\n0.0 0 0 0 0 0 0 1\n0.1 0.1 0 0 0 0 0.00499998 0.99998750\n".to_vec());
                out.push(br#"{"t":0,"pose":[0,0,0],"cov":[1e-4,0,0,0,1e-4,0,0,0,1e-5]}"#.to_vec());
            }
        }
        "carmen" => {
            for f in ["intel-corrected.log.gz", "fhw-corrected.log.gz"] {
                if let Some(s) = tagged_lines("carmen-radish-corrected", f, &["FLASER", "ODOM", "ROBOTLASER1"], 6) {
                    out.push(s);
                }
            }
        }
        "mrpt" => {
            if let Some(s) = tagged_lines("intel-lab-mrpt", "intel_odom_scans.txt.gz", &["ODOM", "SCAN"], 6) {
                out.push(s);
            }
            if let Some(s) = tagged_lines("malaga-2006-mrpt", "localization_demo.txt.gz", &["ODOM", "SCAN"], 6) {
                out.push(s);
            }
        }
        "breezyslam" => {
            if let Some(h) = head_of("mines-paristech-breezyslam", "exp1.dat.gz", 3) {
                out.push(h);
            }
        }
        "victoria" => {
            text_seeds(&mut out, "victoria-park", "dead_reckoning_speed_steering.txt.gz");
            if let Some(h) = head_of("victoria-park", "gps_local_m.txt.gz", LINES) {
                out.push(h);
            }
        }
        "victoria_graph" => text_seeds(&mut out, "victoria-park", "victoria_park_gtsam_graph.txt.gz"),
        "plaza" => {
            let parts: Option<Vec<Vec<u8>>> = crate::readers::PLAZA_PARTS
                .iter()
                .map(|p| head_of("plaza-range-only-cmu", &format!("Plaza1_{p}.txt.gz"), LINES))
                .collect();
            if let Some(parts) = parts {
                out.push(parts.join(&0u8));
            }
        }
        "any_log" => {
            for (pick, seed) in
                [(0u8, seeds("jsonl")), (1, seeds("breezyslam")), (2, seeds("carmen")), (3, seeds("victoria"))]
            {
                for s in seed.into_iter().take(1) {
                    out.push([vec![pick], s].concat());
                }
            }
            for s in seeds("mrpt").into_iter().take(1) {
                out.push([vec![4u8], s].concat());
            }
        }
        "map" => {
            out.push(br#"{"landmarks":[{"id":1,"kind":"beacon","mean":[1.0,2.0],"cov":[[0.01,0],[0,0.01]]},{"id":2,"kind":"point","mean":[3,4]},{"id":3,"kind":"line","mean":[2.0,0.5],"cov":[[1e-4,0],[0,1e-4]]}]}"#.to_vec());
        }
        "pcd" | "ply" | "kitti" | "planes" => {
            let clouds = [
                cloud_head("pcl-test-clouds", "table_scene_mug_stereo_textured.ascii.pcd.gz", 60),
                cloud_head("pbmap-rgbd-planes", "pointcloud0.pcd.gz", 60),
                cloud_head("kitti-samples", "odometry_seq00_velodyne_000000.bin.gz", 60),
            ];
            for c in clouds.into_iter().flatten() {
                match name {
                    "pcd" => {
                        for binary in [false, true] {
                            out.extend(written("seed.pcd", |p| io::pcd::write_pcd(p, &c, None, binary)));
                        }
                    }
                    "ply" => {
                        for binary in [false, true] {
                            out.extend(written("seed.ply", |p| io::ply::write_ply(p, &c, None, binary)));
                        }
                    }
                    "kitti" => out.push(
                        c.points.iter().flat_map(|p| [p[0], p[1], p[2], 0.5]).flat_map(f32::to_le_bytes).collect(),
                    ),
                    _ => out.push(planes_input(0.02, 0.02, 0, &c.points)),
                }
            }
            if name == "pcd" {
                for f in ["test0.ascii.pcd.gz"] {
                    if let Some(h) = head_of("mosd-tabletop-segmentation", f, 11) {
                        out.push(h);
                    }
                }
            }
            if name == "planes" {
                // Three walls of a box corner, exactly planar, and a few points off them.
                let mut pts = Vec::new();
                for i in 0..8 {
                    for j in 0..8 {
                        let (u, v) = (i as f32 * 0.1, j as f32 * 0.1);
                        pts.extend([[u, v, 2.0], [u, 0.0, 2.0 - v], [0.0, u, 2.0 - v]]);
                    }
                }
                pts.push([f32::NAN, 0.0, 1.0]);
                out.push(planes_input(0.01, 0.05, 3, &pts));
            }
        }
        "depth_png" => {
            for (set, file) in
                [("rgbd-frames", "tum/depth.png"), ("rgbd-frames", "mrpt-openni2-bookshelf/depth_mm.png")]
            {
                if let Some(d) = depth_crop(set, file, 16, 12) {
                    out.extend(written("seed.png", |p| io::depth_png::write_depth_png(p, &d)));
                }
            }
        }
        "pfm" => {
            if let Some(d) = depth_crop("rgbd-frames", "tum/depth.png", 12, 8) {
                let data = d.data.iter().map(|&v| f32::from(v) / 5000.0).collect();
                if let Ok(img) = sensorkit::vision::Image::from_vec(d.width, d.height, data) {
                    out.push(io::pfm::encode_pfm(&img));
                }
            }
            if let Some(p) = data_file("middlebury-stereo", "motorcycle-2014/disp0GT.pfm") {
                // The header and the first rows of a real PFM (a truncated file is a seed too).
                if let Ok(bytes) = std::fs::read(p) {
                    out.push(bytes.into_iter().take(2048).collect());
                }
            }
        }
        "image" => {
            for (set, file) in [
                ("skimage-images", "camera.png"),
                ("middlebury-stereo", "aloe/aloeL.jpg"),
                ("opencv-samples", "box.png"),
            ] {
                if let Some(img) = gray_crop(set, file, 16, 16) {
                    out.extend(io::image_file::encode_gray_png(img.view()).ok());
                    out.push(pgm(&img));
                    let rgb: Vec<u8> = img.as_slice().iter().flat_map(|&v| [v, v / 2, 255 - v]).collect();
                    out.extend(io::image_file::encode_rgb_png(img.width(), img.height(), rgb).ok());
                }
            }
            if let Some(d) = depth_crop("rgbd-frames", "tum/depth.png", 16, 12) {
                out.extend(written("seed.png", |p| io::depth_png::write_depth_png(p, &d)));
            }
            if let Some(p) = data_file("opencv-samples", "blox.jpg") {
                if let Ok(bytes) = std::fs::read(p) {
                    out.push(bytes.into_iter().take(4096).collect());
                }
            }
        }
        "uci_sonar" => text_seeds(&mut out, "uci-wall-following-sonar", "sensor_readings_24.csv.gz"),
        "stereo_calib" => {
            for (set, file) in [
                ("middlebury-stereo", "motorcycle-2014/calib.txt"),
                ("kitti-samples", "calib_cam_to_cam_2011_09_26.txt"),
            ] {
                if let Some(h) = head_of(set, file, 60) {
                    out.push(h);
                }
            }
            out.push(b"cam0=[3997.684 0 1176.728; 0 3997.684 1011.728; 0 0 1]\ndoffs=131.111\nbaseline=193.001\nwidth=2964\nheight=1988\nndisp=280\n".to_vec());
        }
        "stereo_match" => {
            if let (Some(l), Some(r)) = (
                gray_crop("middlebury-stereo", "tsukuba/im3.png", 32, 24),
                gray_crop("middlebury-stereo", "tsukuba/im4.png", 32, 24),
            ) {
                for (flags, block) in [(0u8, 5u8), (7, 3)] {
                    out.push(
                        [
                            vec![l.width() as u8, l.height() as u8, 16, block, flags],
                            l.as_slice().to_vec(),
                            r.as_slice().to_vec(),
                        ]
                        .concat(),
                    );
                }
            }
            let tex = |x: usize, y: usize| ((x * 7919 + y * 104729) % 251) as u8;
            let (w, h) = (40usize, 20usize);
            let left: Vec<u8> = (0..w * h).map(|i| tex(i % w + 95, i / w)).collect();
            let right: Vec<u8> = (0..w * h).map(|i| tex(i % w + 100, i / w)).collect();
            out.push([vec![w as u8, h as u8, 16, 7, 2], left, right].concat());
        }
        "laser_lines" => {
            if let Some(s) = tagged_lines("intel-lab-mrpt", "intel_odom_scans.txt.gz", &["SCAN"], 1) {
                let path = crate::write_scratch("seed_scan.txt", &s);
                if let Ok(log) = io::mrpt::read_mrpt(&path, &io::ReadOptions::default()) {
                    for r in &log.records {
                        if let sensorkit::log::Record::Scan(scan) = &r.record {
                            for method in 0..5 {
                                out.push(laser_input(
                                    method,
                                    scan.angle_min,
                                    scan.angle_increment,
                                    scan.range_max,
                                    &scan.ranges,
                                ));
                            }
                        }
                    }
                }
            }
            // A square room seen from its centre by a 360° scanner, with a no-return and a NaN.
            let n = 90;
            let ranges: Vec<f64> = (0..n)
                .map(|i| {
                    let a = -std::f64::consts::PI + i as f64 * std::f64::consts::TAU / n as f64;
                    match i {
                        10 => f64::INFINITY,
                        20 => f64::NAN,
                        _ => 2.0 / a.cos().abs().max(a.sin().abs()),
                    }
                })
                .collect();
            for method in 0..5 {
                out.push(laser_input(method, -std::f64::consts::PI, std::f64::consts::TAU / n as f64, 8.0, &ranges));
            }
        }
        _ => {}
    }
    out
}
