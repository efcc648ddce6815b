//! `sensorkit pose compose|inverse|between A [B] [--cov-a C --cov-b C]`.

use super::{emit_json, parse_numbers, CliError, CliResult};
use clap::{Args, ValueEnum};
use nalgebra::Matrix3;
use sensorkit::geometry::Pose2;
use sensorkit::io::jsonl::{matrix_json, pose_json};
use sensorkit::uncertainty::UncertainPose2;
use serde_json::json;

/// The pose operation.
#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum PoseOp {
    /// a ⊕ b
    Compose,
    /// ⊖a
    Inverse,
    /// ⊖a ⊕ b
    Between,
}

/// Arguments of `sensorkit pose`.
#[derive(Args, Debug)]
#[command(
    after_help = "Examples:\n  sensorkit pose compose 1,2,0.5 -1,0.5,-0.3 --cov-a 0.01,0,0,0,0.01,0,0,0,0.001\n  sensorkit pose inverse -1,2,-0.3\n\nPoses are x,y,theta (m, m, rad); a covariance is 9 comma-separated numbers, row-major.\nPrints {\"pose\", \"cov\", \"jacobians\": {\"wrt_a\", \"wrt_b\"}} (inverse: {\"pose\", \"cov\", \"jacobian\"})."
)]
pub struct PoseArgs {
    /// compose, inverse or between.
    op: PoseOp,
    /// Pose A as x,y,theta.
    #[arg(allow_hyphen_values = true)]
    a: String,
    /// Pose B as x,y,theta (compose and between).
    #[arg(allow_hyphen_values = true)]
    b: Option<String>,
    /// Covariance of A: 9 numbers, row-major (default zero).
    #[arg(long, allow_hyphen_values = true)]
    cov_a: Option<String>,
    /// Covariance of B: 9 numbers, row-major (default zero).
    #[arg(long, allow_hyphen_values = true)]
    cov_b: Option<String>,
}

fn parse_pose(text: &str, what: &str) -> Result<Pose2, CliError> {
    let v = parse_numbers(text, 3, what)?;
    Ok(Pose2::new(v[0], v[1], v[2]))
}

fn parse_cov(text: Option<&str>, what: &str) -> Result<Matrix3<f64>, CliError> {
    match text {
        None => Ok(Matrix3::zeros()),
        Some(t) => Ok(Matrix3::from_row_slice(&parse_numbers(t, 9, what)?)),
    }
}

/// Runs the calculator.
pub fn run(args: PoseArgs) -> CliResult {
    let a = UncertainPose2::new(parse_pose(&args.a, "pose A")?, parse_cov(args.cov_a.as_deref(), "--cov-a")?)?;
    let output = match args.op {
        PoseOp::Inverse => {
            if args.b.is_some() || args.cov_b.is_some() {
                return Err(CliError::Usage("inverse takes one pose".into()));
            }
            let inv = a.inverse()?;
            json!({"pose": pose_json(&inv.mean), "cov": matrix_json(&inv.cov), "jacobian": matrix_json(&a.mean.inverse_jacobian())})
        }
        PoseOp::Compose | PoseOp::Between => {
            let b_text = args
                .b
                .as_deref()
                .ok_or_else(|| CliError::Usage("compose and between take two poses, A and B".into()))?;
            let b = UncertainPose2::new(parse_pose(b_text, "pose B")?, parse_cov(args.cov_b.as_deref(), "--cov-b")?)?;
            let (result, jac) = match args.op {
                PoseOp::Compose => (a.compose(&b)?, a.mean.compose_jacobians(&b.mean)),
                _ => (a.between(&b)?, a.mean.between_jacobians(&b.mean)),
            };
            json!({
                "pose": pose_json(&result.mean),
                "cov": matrix_json(&result.cov),
                "jacobians": {"wrt_a": matrix_json(&jac.wrt_a), "wrt_b": matrix_json(&jac.wrt_b)},
            })
        }
    };
    emit_json(&output, None)
}
