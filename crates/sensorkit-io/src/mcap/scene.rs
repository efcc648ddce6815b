//! Scene entities: landmarks with their covariance ellipses, segments, observed points.

use super::proto::{Color, LinePrimitive, Point3, SceneEntity, SpherePrimitive, TextPrimitive, Vector3};
use super::{pose, timestamp};
use nalgebra::Vector2;
use sensorkit_core::error::Result;
use sensorkit_core::geometry::{Point2, Pose2, Segment2};
use sensorkit_core::map::{LandmarkGeometry, LandmarkMap};
use sensorkit_core::uncertainty::Gaussian;

/// Probability of the drawn landmark ellipses: 1 − e⁻² = 0.8647, the 2σ ellipse in 2D.
const TWO_SIGMA_2D: f64 = 0.864_664_716_763_387_3;

fn color(r: f64, g: f64, b: f64) -> Option<Color> {
    Some(Color { r, g, b, a: 1.0 })
}

fn p3(p: &Point2) -> Point3 {
    Point3 { x: p.x, y: p.y, z: 0.0 }
}

/// One entity per landmark of `map`, in frame `frame_id`: a point or beacon is a flat ellipsoid
/// whose axes are its 2σ ellipse (a 5 cm disc when the covariance is not usable) with its id as
/// text; a line is the stretch of `x cos α + y sin α = ρ` inside the rectangle `extent`
/// (corners in the same frame), centred on the rectangle's centre.
pub fn landmark_entities(
    t: f64,
    frame_id: &str,
    map: &LandmarkMap,
    extent: (Point2, Point2),
) -> Result<Vec<SceneEntity>> {
    let stamp = timestamp(t)?;
    let (lo, hi) = extent;
    let centre = Point2::new(0.5 * (lo.x + hi.x), 0.5 * (lo.y + hi.y));
    let half = 0.5 * (hi - lo).norm();
    let mut out = Vec::with_capacity(map.len());
    for l in map.landmarks() {
        let mut entity = SceneEntity {
            timestamp: Some(stamp.clone()),
            frame_id: frame_id.to_string(),
            id: format!("landmark-{}", l.id),
            ..Default::default()
        };
        match l.geometry {
            LandmarkGeometry::Line(line) => {
                let n = Vector2::new(line.alpha.cos(), line.alpha.sin());
                let foot = Point2::from(n * (line.rho - n.dot(&centre.coords))) + centre.coords;
                let d = Vector2::new(-n.y, n.x) * half;
                entity.lines.push(LinePrimitive {
                    r#type: 2,
                    thickness: 0.05,
                    points: vec![p3(&(foot - d)), p3(&(foot + d))],
                    color: color(0.84, 0.15, 0.16),
                    ..Default::default()
                });
            }
            _ => {
                let Some(at) = l.position() else { continue };
                let (a, b, theta) =
                    match Gaussian::new(at.coords, l.cov).and_then(|g| g.confidence_ellipse(TWO_SIGMA_2D)) {
                        Ok(e) => (e.semi_major.max(0.025), e.semi_minor.max(0.025), e.orientation),
                        Err(_) => (0.025, 0.025, 0.0),
                    };
                entity.spheres.push(SpherePrimitive {
                    pose: Some(pose(&Pose2::new(at.x, at.y, theta))),
                    size: Some(Vector3 { x: 2.0 * a, y: 2.0 * b, z: 0.02 }),
                    color: color(0.58, 0.40, 0.74),
                });
                entity.texts.push(TextPrimitive {
                    pose: Some(pose(&Pose2::new(at.x, at.y, 0.0))),
                    billboard: true,
                    font_size: 12.0,
                    scale_invariant: true,
                    color: color(0.2, 0.2, 0.2),
                    text: format!("{} {}", l.kind().name(), l.id),
                });
            }
        }
        out.push(entity);
    }
    Ok(out)
}

/// One entity `id` holding `segments` (in `frame_id`) as a list of lines of the given colour.
pub fn segments_entity(t: f64, frame_id: &str, id: &str, segments: &[Segment2], rgb: [f64; 3]) -> Result<SceneEntity> {
    let points = segments.iter().flat_map(|s| [p3(&s.start), p3(&s.end)]).collect();
    Ok(SceneEntity {
        timestamp: Some(timestamp(t)?),
        frame_id: frame_id.to_string(),
        id: id.to_string(),
        frame_locked: true,
        lines: vec![LinePrimitive {
            r#type: 2,
            thickness: 0.04,
            points,
            color: color(rgb[0], rgb[1], rgb[2]),
            ..Default::default()
        }],
        ..Default::default()
    })
}

/// One entity `id` of 10 cm dots at `points` (in `frame_id`), e.g. range-bearing observations.
pub fn observation_entity(t: f64, frame_id: &str, id: &str, points: &[Point2]) -> Result<SceneEntity> {
    Ok(SceneEntity {
        timestamp: Some(timestamp(t)?),
        frame_id: frame_id.to_string(),
        id: id.to_string(),
        frame_locked: true,
        spheres: points
            .iter()
            .map(|p| SpherePrimitive {
                pose: Some(pose(&Pose2::new(p.x, p.y, 0.0))),
                size: Some(Vector3 { x: 0.1, y: 0.1, z: 0.1 }),
                color: color(0.17, 0.63, 0.17),
            })
            .collect(),
        ..Default::default()
    })
}
