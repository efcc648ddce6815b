//! The `sensorkit` command line. Each subcommand lives in its own module under `commands/`.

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
    /// The uncertain-pose calculator: compose, inverse, between.
    Pose(commands::pose::PoseArgs),
    /// Line extraction on every laser scan of a log, with optional evaluation.
    Lines(commands::lines::LinesArgs),
    // ---- further commands: one variant per module ----
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Pose(args) => commands::pose::run(args),
        Command::Lines(args) => commands::lines::run(args),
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
