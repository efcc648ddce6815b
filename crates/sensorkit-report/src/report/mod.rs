//! The HTML report: a self-contained page ([`HtmlReport`]) and the main job's report
//! ([`run_report`]) built from plain data, so that the figures and their captions are decided
//! here, by what there is to draw, and not in the command.
//!
//! ```
//! use sensorkit::report::HtmlReport;
//! let mut report = HtmlReport::new("Run");
//! report.heading("Summary").table(&[("scans", "100".to_string()), ("ATE RMSE (m)", "0.12".to_string())]);
//! assert!(report.to_html().contains("<td>ATE RMSE (m)</td>"));
//! ```

mod figures;
mod html;
mod run;
mod sensors;

pub use html::{escape_html, HtmlReport};
pub use run::{run_report, BananaFigure, RunFigures, ScanFigure};
pub use sensors::{CameraFigure, SonarFigure, VoteGrid};

#[cfg(test)]
mod tests;
