//! The `sensorkit` command line. Each subcommand lives in its own module under `commands/`.

#![warn(clippy::unwrap_used)]

use clap::{Parser, Subcommand};
use std::process::ExitCode;

mod commands;

/// sensorkit: sensor models, features, localization and SLAM for mobile robots.
#[derive(Parser)]
#[command(name = "sensorkit", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// The main job: odometry, line features and localization on a log (default: a simulated office), with an HTML report.
    Run(commands::run::RunArgs),
    /// The uncertain-pose calculator: compose, inverse, between.
    Pose(commands::pose::PoseArgs),
    /// Line extraction on every laser scan of a log, with optional evaluation.
    Lines(commands::lines::LinesArgs),
    /// Simulate a built-in scenario and write its sensor log with ground truth.
    Simulate(commands::simulate::SimulateArgs),
    /// Dead reckoning with covariance from encoders, odometry or controls.
    Odometry(commands::odometry::OdometryArgs),
    /// Converts any supported log to JSON Lines.
    Convert(commands::convert::ConvertArgs),
    /// Map-based localization (EKF or UKF) against a known map.
    Localize(commands::localize::LocalizeArgs),
    /// Trajectory error: ATE or RPE against a reference.
    Eval(commands::eval::EvalArgs),
    /// RANSAC planes from a PCD, PLY, KITTI .bin cloud or a 16-bit depth PNG.
    Planes(commands::planes::PlanesArgs),
    /// Hough voting of sonar rings for corners and walls, over windows of robot positions.
    Sonar(commands::sonar::SonarArgs),
    /// Walls from the 360° scans of a mechanically scanned imaging sonar.
    SonarImage(commands::sonar_image::SonarImageArgs),
    // ---- further commands: one variant per module ----
}

fn main() -> ExitCode {
    let cli = Cli::parse();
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
        Command::Sonar(args) => commands::sonar::run(args),
        Command::SonarImage(args) => commands::sonar_image::run(args),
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
