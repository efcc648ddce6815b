//! Figures of dead reckoning: a path with its confidence ellipses, and a simulated run over its
//! world.

use crate::plot::{plot_world, Color, Style, SvgPlot};
use sensorkit_core::geometry::{Point2, Pose2};
use sensorkit_core::trajectory::Trajectory;
use sensorkit_sim::World;

/// A figure of a dead-reckoned `trajectory` titled `Dead reckoning: {name}`: the path, and the
/// 95 % ellipse of (x, y) (χ²₂, 2.45σ) at every `every`-th pose after the first and at the last.
/// A pose without covariance, or with a degenerate one, gets no ellipse.
///
/// # Panics
/// When `every` is 0.
pub fn plot_dead_reckoning(name: &str, trajectory: &Trajectory, every: usize) -> SvgPlot {
    let mut plot = SvgPlot::new(800.0, 600.0);
    plot.set_title(&format!("Dead reckoning: {name}"));
    let points: Vec<Point2> = trajectory.points.iter().map(|p| Point2::new(p.pose.x, p.pose.y)).collect();
    plot.add_polyline(&points, Style::stroke(Color::BLUE).with_width(1.5));
    for p in trajectory.points.iter().step_by(every).skip(1).chain(trajectory.points.last()) {
        if let Some(c) = &p.cov {
            let xy = c.fixed_view::<2, 2>(0, 0).into_owned();
            if xy.trace() > 0.0 {
                // A degenerate ellipse is skipped rather than failing the plot.
                let _ =
                    plot.add_covariance_ellipse(Point2::new(p.pose.x, p.pose.y), &xy, 0.95, Style::stroke(Color::RED));
            }
        }
    }
    plot.add_legend("dead-reckoned path", Color::BLUE);
    plot.add_legend(&format!("95 % ellipse of x, y (χ²₂, 2.45σ), every {every} poses"), Color::RED);
    plot
}

/// A figure of a simulated run titled `scenario {name}`: the world ([`plot_world`]), the true
/// path, and the dead-reckoned one when given.
pub fn plot_simulated_run(name: &str, world: &World, truth: &Trajectory, odometry: Option<&Trajectory>) -> SvgPlot {
    let poses = |t: &Trajectory| t.points.iter().map(|p| p.pose).collect::<Vec<Pose2>>();
    let mut plot = SvgPlot::new(900.0, 640.0);
    plot.set_title(&format!("scenario {name}"));
    plot_world(&mut plot, world);
    plot.add_path(&poses(truth), Style::stroke(Color::BLUE).with_width(1.5)).add_legend("truth", Color::BLUE);
    if let Some(odometry) = odometry {
        plot.add_path(&poses(odometry), Style::stroke(Color::ORANGE).with_width(1.5).dashed())
            .add_legend("odometry (dead reckoning)", Color::ORANGE);
    }
    plot
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Matrix3;
    use sensorkit_core::trajectory::TrajectoryPoint;

    #[test]
    fn a_dead_reckoning_figure_has_an_ellipse_per_step_and_at_the_end() {
        let points: Vec<TrajectoryPoint> = (0..10)
            .map(|i| TrajectoryPoint {
                t: f64::from(i),
                pose: Pose2::new(f64::from(i), 0.0, 0.0),
                cov: Some(Matrix3::identity() * 0.01 * f64::from(i)),
            })
            .collect();
        let trajectory = Trajectory { points };
        let svg = plot_dead_reckoning("log", &trajectory, 4).to_svg();
        // Poses 4 and 8 and the last one (9), against the last one alone.
        let last_only = plot_dead_reckoning("log", &trajectory, 20).to_svg();
        assert_eq!(svg.matches("<path").count(), last_only.matches("<path").count() + 2, "{svg}");
        assert!(svg.contains("Dead reckoning: log") && svg.contains("every 4 poses"));
    }

    #[test]
    fn a_simulated_run_without_odometry_has_only_the_truth_legend() {
        let point = |t: f64, pose| TrajectoryPoint { t, pose, cov: None };
        let truth =
            Trajectory { points: vec![point(0.0, Pose2::new(0.0, 0.0, 0.0)), point(1.0, Pose2::new(1.0, 1.0, 0.5))] };
        let world = World { polygons: vec![], landmarks: vec![], ceiling_height: None };
        let svg = plot_simulated_run("office", &world, &truth, None).to_svg();
        assert!(svg.contains("scenario office") && svg.contains("truth") && !svg.contains("odometry"));
        let both = plot_simulated_run("office", &world, &truth, Some(&truth)).to_svg();
        assert!(both.contains("odometry (dead reckoning)"));
    }
}
