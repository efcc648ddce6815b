//! Drawing a world: walls, pillars and furniture, trees and beacons.

use crate::plot::{Color, Style, SvgPlot};
use sensorkit_sim::{LandmarkKind, ObstacleKind, World};

/// Draws the world into `plot`: walls in dark grey, pillars and furniture shaded, trees as
/// green dots, beacons as red dots labelled with their id, marked corners as small black dots.
pub fn plot_world(plot: &mut SvgPlot, world: &World) {
    for p in &world.polygons {
        let style = match p.kind {
            ObstacleKind::Wall => Style::stroke(Color::rgb(64, 64, 64)).with_width(2.0),
            ObstacleKind::Pillar => Style::stroke(Color::rgb(64, 64, 64)).with_fill(Color::GREY).with_width(1.5),
            ObstacleKind::Furniture => Style::stroke(Color::BROWN).with_fill(Color::rgb(222, 203, 180)),
        };
        if p.closed {
            plot.add_polygon(&p.vertices, style);
        } else {
            plot.add_polyline(&p.vertices, style);
        }
    }
    for l in &world.landmarks {
        match l.kind {
            LandmarkKind::Tree => {
                plot.add_points(&[l.position], 3.0, Style::fill(Color::GREEN));
            }
            LandmarkKind::Beacon => {
                plot.add_points(&[l.position], 4.0, Style::fill(Color::RED)).add_text(
                    l.position,
                    &format!(" b{}", l.id),
                    10.0,
                    Style::fill(Color::RED),
                );
            }
            LandmarkKind::Corner => {
                plot.add_points(&[l.position], 2.0, Style::fill(Color::BLACK));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use sensorkit_core::geometry::Point2;
    use sensorkit_sim::{Landmark, Polygon};

    #[test]
    fn a_plotted_world_shows_walls_and_labelled_beacons() {
        let w = World {
            polygons: vec![Polygon::wall(vec![Point2::new(0.0, 0.0), Point2::new(5.0, 0.0)], None)],
            landmarks: vec![Landmark {
                id: 3,
                kind: LandmarkKind::Beacon,
                position: Point2::new(1.0, 1.0),
                radius: 0.0,
            }],
            ceiling_height: None,
        };
        let mut plot = SvgPlot::new(200.0, 200.0);
        plot_world(&mut plot, &w);
        let svg = plot.to_svg();
        assert!(svg.contains("b3") && svg.contains("<circle") && svg.contains("#404040"));
    }
}
