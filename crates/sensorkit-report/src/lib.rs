//! sensorkit-report: figures and the HTML report.
//!
//! - [`plot`]: dependency-free SVG figures in world coordinates (y up, equal scale), and
//!   [`plot::plot_world`] for the simulator's worlds.
//! - [`report`]: a self-contained HTML report with inline SVG figures.

// Library code never unwraps data-dependent values (tests, benches and examples may).
#![warn(clippy::unwrap_used)]

pub mod plot;
pub mod report;
