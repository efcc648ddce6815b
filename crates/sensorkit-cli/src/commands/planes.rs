//! `sensorkit planes CLOUD [--intrinsics fx,fy,cx,cy --depth-scale S] [--threshold M] …`.

use super::{emit_json, parse_numbers, CliError, CliResult};
use clap::Args;
use sensorkit::camera::PinholeIntrinsics;
use sensorkit::cloud::{depth_to_cloud, extract_planes, DepthParams, PlaneExtractionParams, PointCloud};
use sensorkit::io::cloud_file::{read_cloud, write_labels, CloudFormat};
use sensorkit::io::output::PlaneJson;
use serde_json::json;
use std::path::PathBuf;

/// Arguments of `sensorkit planes`.
#[derive(Args, Debug)]
#[command(
    after_help = "Examples:\n  sensorkit planes ../shared/data/pcl-test-clouds/table_scene_mug_stereo_textured.ascii.pcd.gz --threshold 0.01 --labels table.labels\n  sensorkit planes ../shared/data/rgbd-frames/tum/depth.png --intrinsics tum1 --depth-scale 5000 --out planes.json\n  sensorkit planes ../shared/data/kitti-samples/odometry_seq00_velodyne_000000.bin.gz --max-planes 3 --cloud-out planes.ply\n\nReads PCD, PLY, KITTI .bin (all optionally .gz) or a 16-bit depth PNG. Prints\n{\"planes\": [{\"normal\": [nx,ny,nz], \"d\", \"inliers\", \"cov\", ...}], ...}, largest first, with the\nnormal toward the sensor (d >= 0). Planes from a depth image are in the optical frame\n(x right, y down, z forward); from a cloud, in the cloud's frame. --labels writes one integer\nper input point (per pixel, row-major, for a depth image): its plane index, or -1.\n\"cov\" is the covariance of (tilt1, tilt2, d): two small angles of the normal toward the\n\"tangents\" directions, and the offset."
)]
pub struct PlanesArgs {
    /// The cloud: .pcd, .ply, .bin (KITTI), or a 16-bit depth .png; .gz allowed except for .png.
    cloud: PathBuf,
    /// Depth image intrinsics: fx,fy,cx,cy in pixels, or a preset: kinect, tum1, tum2, tum3
    /// (default kinect).
    #[arg(long)]
    intrinsics: Option<String>,
    /// Depth image units per metre: 1000 for millimetres, 5000 for TUM RGB-D (default 1000).
    #[arg(long)]
    depth_scale: Option<f64>,
    /// Inlier distance threshold in metres (default 0.02).
    #[arg(long)]
    threshold: Option<f64>,
    /// Report at most this many planes (default 10).
    #[arg(long)]
    max_planes: Option<usize>,
    /// Each plane holds at least this fraction of the valid points (default 0.03).
    #[arg(long)]
    min_fraction: Option<f64>,
    /// Keep only the largest connected part of each plane, at this scale in metres.
    #[arg(long)]
    connectivity: Option<f64>,
    /// Write per-point plane indices (one integer per line) to this file.
    #[arg(long)]
    labels: Option<PathBuf>,
    /// Write the cloud coloured by plane (.ply or .pcd, optionally .gz).
    #[arg(long)]
    cloud_out: Option<PathBuf>,
    /// Write the JSON here instead of stdout.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Random seed (default 0); the same seed gives the same planes.
    #[arg(long, default_value_t = 0)]
    seed: u64,
}

fn load(args: &PlanesArgs) -> Result<(PointCloud, &'static str), CliError> {
    if CloudFormat::of(&args.cloud) == Some(CloudFormat::DepthPng) {
        let intrinsics = match args.intrinsics.as_deref() {
            None => PinholeIntrinsics::KINECT_V1,
            Some(text) => match PinholeIntrinsics::preset(text) {
                Some(k) => k,
                None => {
                    let v = parse_numbers(text, 4, "--intrinsics")?;
                    PinholeIntrinsics::new(v[0], v[1], v[2], v[3])?
                }
            },
        };
        let scale = args.depth_scale.unwrap_or(1000.0);
        let depth = sensorkit::io::depth_png::read_depth_png(&args.cloud)?;
        let params = DepthParams { intrinsics, scale, ..DepthParams::default() };
        return Ok((depth_to_cloud(&depth, &params)?, "optical"));
    }
    if args.intrinsics.is_some() || args.depth_scale.is_some() {
        return Err(CliError::Usage("--intrinsics and --depth-scale apply to depth PNGs only".into()));
    }
    Ok((read_cloud(&args.cloud)?, "cloud"))
}

/// Runs plane extraction.
pub fn run(args: PlanesArgs) -> CliResult {
    let defaults = PlaneExtractionParams::default();
    let params = PlaneExtractionParams {
        threshold: args.threshold.unwrap_or(defaults.threshold),
        max_planes: args.max_planes.unwrap_or(defaults.max_planes),
        min_fraction: args.min_fraction.unwrap_or(defaults.min_fraction),
        connectivity: args.connectivity,
        seed: args.seed,
        ..defaults
    };
    if !(params.threshold > 0.0 && params.threshold.is_finite()) {
        return Err(CliError::Usage(format!("--threshold {} must be a positive number of metres", params.threshold)));
    }
    if !(0.0..=1.0).contains(&params.min_fraction) {
        return Err(CliError::Usage(format!("--min-fraction {} must be in [0, 1]", params.min_fraction)));
    }
    let (cloud, frame) = load(&args)?;
    let found = extract_planes(&cloud, &params)?;
    let planes: Vec<PlaneJson> = found.planes.iter().map(PlaneJson::from).collect();
    if let Some(path) = &args.labels {
        write_labels(path, &found.labels)?;
    }
    if let Some(path) = &args.cloud_out {
        match CloudFormat::of(path) {
            Some(CloudFormat::Ply) => sensorkit::io::ply::write_ply(path, &cloud, Some(&found.labels), true)?,
            Some(CloudFormat::Pcd) => sensorkit::io::pcd::write_pcd(path, &cloud, Some(&found.labels), true)?,
            _ => return Err(CliError::Usage(format!("--cloud-out {} must end in .ply or .pcd", path.display()))),
        }
    }
    let output = json!({
        "planes": planes,
        "frame": frame,
        "points": cloud.len(),
        "valid_points": found.valid_points,
        "invalid_points": found.invalid_points,
        "threshold": params.threshold,
        "seed": args.seed,
    });
    emit_json(&output, args.out.as_deref())
}
