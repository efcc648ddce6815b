//! Waypoint following by pure pursuit, for the simulated robot.
//!
//! The route is the polyline from the start through the waypoints. At each step the robot
//! aims at the point `L` metres ahead along the route from its projection on the current leg,
//! and steers on the arc through it: curvature `κ = 2 y / (x² + y²)` for the aim point
//! `(x, y)` in the robot frame, `ω = κ v`. When the aim point is more than 60° off the heading
//! it turns on the spot. Speed and turn rate are clipped to their limits, and the robot slows
//! down on the last metre.

use nalgebra::Vector2;
use sensorkit_core::geometry::{Point2, Pose2};

/// Turn on the spot beyond this bearing of the aim point (rad).
const TURN_IN_PLACE: f64 = std::f64::consts::FRAC_PI_3;

/// The state of a pure-pursuit follower along a polyline route.
#[derive(Debug, Clone)]
pub(crate) struct PurePursuit {
    route: Vec<Point2>,
    leg: usize,
}

/// A speed command.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Command {
    /// Forward speed (m/s).
    pub v: f64,
    /// Turn rate (rad/s).
    pub omega: f64,
}

impl PurePursuit {
    /// A follower from `start` through `waypoints`.
    pub(crate) fn new(start: Point2, waypoints: &[Point2]) -> Self {
        let mut route = vec![start];
        route.extend_from_slice(waypoints);
        PurePursuit { route, leg: 0 }
    }

    /// The final waypoint.
    fn goal(&self) -> Point2 {
        self.route[self.route.len() - 1]
    }

    /// Parameter of the projection of `p` on leg `i`, in [0, 1].
    fn project(&self, i: usize, p: &Point2) -> f64 {
        let (a, b) = (self.route[i], self.route[i + 1]);
        let d = b - a;
        let len2 = d.norm_squared();
        if len2 > 0.0 {
            ((p - a).dot(&d) / len2).clamp(0.0, 1.0)
        } else {
            1.0
        }
    }

    /// The command at `pose`, or `None` when the goal is reached (within `tolerance`).
    pub(crate) fn command(
        &mut self,
        pose: &Pose2,
        lookahead: f64,
        tolerance: f64,
        max_speed: f64,
        max_turn_rate: f64,
    ) -> Option<Command> {
        let p = Point2::new(pose.x, pose.y);
        let last_leg = self.route.len().saturating_sub(2);
        if self.route.len() < 2 {
            return None;
        }
        // Leave a leg once its end is reached or the robot has passed it.
        while self.leg < last_leg
            && ((p - self.route[self.leg + 1]).norm() < tolerance.max(0.5 * lookahead)
                || self.project(self.leg, &p) >= 1.0)
        {
            self.leg += 1;
        }
        let to_goal = (self.goal() - p).norm();
        if self.leg == last_leg && to_goal < tolerance {
            return None;
        }
        // The aim point: `lookahead` along the route from the projection on the current leg.
        let (a, b) = (self.route[self.leg], self.route[self.leg + 1]);
        let mut at = a + (b - a) * self.project(self.leg, &p);
        let mut left = lookahead;
        let mut j = self.leg;
        loop {
            let end = self.route[j + 1];
            let d = (end - at).norm();
            if d >= left {
                at += (end - at) * (left / d);
                break;
            }
            left -= d;
            at = end;
            if j + 1 == self.route.len() - 1 {
                break;
            }
            j += 1;
        }
        let aim = pose.inverse_transform_point(&at);
        let bearing = aim.y.atan2(aim.x);
        if bearing.abs() > TURN_IN_PLACE {
            return Some(Command { v: 0.0, omega: max_turn_rate.copysign(bearing) });
        }
        let d2 = Vector2::new(aim.x, aim.y).norm_squared();
        let kappa = if d2 > 0.0 { 2.0 * aim.y / d2 } else { 0.0 };
        let mut v = max_speed * bearing.cos();
        if self.leg == last_leg {
            v = v.min(0.1 + to_goal);
        }
        let mut omega = kappa * v;
        if omega.abs() > max_turn_rate {
            v *= max_turn_rate / omega.abs();
            omega = max_turn_rate.copysign(omega);
        }
        Some(Command { v, omega })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_aim_point_to_the_left_turns_left_and_one_behind_turns_on_the_spot() {
        let mut f = PurePursuit::new(Point2::new(0.0, 0.0), &[Point2::new(0.0, 5.0)]);
        let c = f.command(&Pose2::new(0.0, 0.0, 0.0), 0.5, 0.1, 0.5, 1.0).unwrap();
        assert_eq!(c.v, 0.0);
        assert_eq!(c.omega, 1.0);
        let mut f = PurePursuit::new(Point2::new(0.0, 0.0), &[Point2::new(5.0, 1.0)]);
        let c = f.command(&Pose2::new(0.0, 0.0, 0.0), 0.5, 0.1, 0.5, 1.0).unwrap();
        assert!(c.v > 0.4 && c.omega > 0.0);
        assert!(f.command(&Pose2::new(5.0, 1.05, 0.0), 0.5, 0.1, 0.5, 1.0).is_none(), "at the goal");
    }
}
