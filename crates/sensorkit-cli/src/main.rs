//! The `sensorkit` command line. Each subcommand lives in its own module under `commands/`.

#![warn(clippy::unwrap_used)]

use clap::{Parser, Subcommand};
use std::process::ExitCode;

mod commands;

/// sensorkit: sensor models, features, localization and SLAM for mobile robots.
#[derive(Parser)]
#[command(name = "sensorkit", version, about, long_about = None)]
struct Cli {
    /// No progress bar, warnings or notes on stderr (errors are still reported); for every command.
    #[arg(long, global = true)]
    quiet: bool,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// The main job: dead reckoning, lines and corners, and EKF-SLAM on a log (default: a simulated office), with an HTML report.
    Run(commands::run::RunArgs),
    /// The uncertain-pose calculator: compose, inverse, between.
    Pose(commands::pose::PoseArgs),
    /// Line extraction on every laser scan of a log, with optional evaluation.
    Lines(commands::lines::LinesArgs),
    /// Simulate a built-in scenario and write its sensor log with ground truth.
    Simulate(commands::simulate::SimulateArgs),
    /// Dead reckoning with covariance from encoders, odometry or controls.
    Odometry(commands::odometry::OdometryArgs),
    /// Converts any supported log to JSON Lines, or to MCAP for Foxglove.
    Convert(commands::convert::ConvertArgs),
    /// Map-based localization (EKF or UKF) against a known map.
    Localize(commands::localize::LocalizeArgs),
    /// Trajectory error: ATE or RPE against a reference.
    Eval(commands::eval::EvalArgs),
    /// RANSAC planes from a PCD, PLY, KITTI .bin cloud or a 16-bit depth PNG.
    Planes(commands::planes::PlanesArgs),
    /// Canny edges of an image, written as an 8-bit PNG.
    Edges(commands::edges::EdgesArgs),
    /// Hough lines, segments and vertical-edge bearings of an image's Canny edges.
    ImageLines(commands::image_lines::ImageLinesArgs),
    /// Corners and keypoints of an image: Harris, Shi-Tomasi, FAST, ORB, SIFT.
    Features(commands::features::FeaturesArgs),
    /// Descriptor matches between two images (SIFT or ORB) with the ratio test.
    Match(commands::matching::MatchArgs),
    /// Dense disparity of a rectified stereo pair (block matching or SGM), with depth and sigma.
    Stereo(commands::stereo::StereoArgs),
    /// One stereo match triangulated to a 3D point with its covariance.
    Triangulate(commands::triangulate::TriangulateArgs),
    /// Hough voting of sonar rings for corners and walls, over windows of robot positions.
    Sonar(commands::sonar::SonarArgs),
    /// Walls from the 360° scans of a mechanically scanned imaging sonar.
    SonarImage(commands::sonar_image::SonarImageArgs),
    /// What a file holds: record types and counts, time span, scan grid, image size, point count.
    Inspect(commands::inspect::InspectArgs),
    /// EKF-SLAM with point and line landmarks (NN, JCBB or known association), writing the SLAM output folder.
    Slam(commands::slam::SlamArgs),
    // ---- further commands: one variant per module ----
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    commands::set_quiet(cli.quiet);
    let result = match cli.command {
        Command::Run(args) => commands::run::run(args),
        Command::Pose(args) => commands::pose::run(args),
        Command::Lines(args) => commands::lines::run(args),
        Command::Simulate(args) => commands::simulate::run(args),
        Command::Odometry(args) => commands::odometry::run(args),
        Command::Convert(args) => commands::convert::run(args),
        Command::Localize(args) => commands::localize::run(args),
        Command::Eval(args) => commands::eval::run(args),
        Command::Planes(args) => commands::planes::run(args),
        Command::Edges(args) => commands::edges::run(args),
        Command::ImageLines(args) => commands::image_lines::run(args),
        Command::Features(args) => commands::features::run(args),
        Command::Match(args) => commands::matching::run(args),
        Command::Stereo(args) => commands::stereo::run(args),
        Command::Triangulate(args) => commands::triangulate::run(args),
        Command::Sonar(args) => commands::sonar::run(args),
        Command::SonarImage(args) => commands::sonar_image::run(args),
        Command::Inspect(args) => commands::inspect::run(args),
        Command::Slam(args) => commands::slam::run(args),
        // ---- dispatch ----
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("sensorkit: {e}");
            ExitCode::from(e.exit_code())
        }
    }
}
