//! Rendering an [`SvgPlot`] as SVG text: the world-to-pixel map, axes and ticks, shapes.
//!
//! The data area is a nested `<svg>` viewport, so that whatever leaves the frame (an ellipse
//! hundreds of metres wide) is clipped there; the legend is a column right of the frame.

use super::ticks::{
    escape, legend_width, tick_label, tick_step, ticks, write_grid_and_titles, write_legend, write_svg_head,
};
use super::{Color, Shape, SvgPlot};
use nalgebra::Vector2;
use sensorkit_core::geometry::Point2;
use std::fmt::Write as _;

/// The map from world (metres, y up) to pixels (y down).
#[derive(Debug, Clone, Copy)]
struct Canvas {
    min: Point2,
    max: Point2,
    scale: f64,
    offset: Vector2<f64>,
}

impl Canvas {
    fn px(&self, p: &Point2) -> (f64, f64) {
        (self.offset.x + (p.x - self.min.x) * self.scale, self.offset.y + (self.max.y - p.y) * self.scale)
    }
}

impl SvgPlot {
    fn canvas(&self) -> Canvas {
        let (mut min, mut max) = self.bounds();
        let legend = legend_width(&self.legend);
        let (left, right, top, bottom) = (60.0, 20.0 + legend, if self.title.is_some() { 40.0 } else { 20.0 }, 45.0);
        let (aw, ah) = ((self.width_px - left - right).max(10.0), (self.height_px - top - bottom).max(10.0));
        let scale = (aw / (max.x - min.x)).min(ah / (max.y - min.y));
        // Widen the world rectangle to the drawing area's aspect, centred, so that the frame
        // (and the clipping) is the whole area.
        let (wx, wy) = (aw / scale, ah / scale);
        let (cx, cy) = (0.5 * (min.x + max.x), 0.5 * (min.y + max.y));
        min = Point2::new(cx - 0.5 * wx, cy - 0.5 * wy);
        max = Point2::new(cx + 0.5 * wx, cy + 0.5 * wy);
        Canvas { min, max, scale, offset: Vector2::new(left, top) }
    }

    fn write_axes(&self, out: &mut String, c: &Canvas) {
        let (x0, y1) = c.px(&c.min);
        let (x1, y0) = c.px(&c.max);
        let step = tick_step((c.max.x - c.min.x).max(c.max.y - c.min.y), 8.0);
        let mut grid = String::new();
        let mut labels = String::new();
        for v in ticks(c.min.x, c.max.x, step) {
            let (x, _) = c.px(&Point2::new(v, c.min.y));
            let _ = write!(grid, "M{x:.2},{y0:.2}V{y1:.2}");
            let _ = writeln!(
                labels,
                "<text x=\"{x:.2}\" y=\"{:.2}\" text-anchor=\"middle\">{}</text>",
                y1 + 14.0,
                tick_label(v, step)
            );
        }
        for v in ticks(c.min.y, c.max.y, step) {
            let (_, y) = c.px(&Point2::new(c.min.x, v));
            let _ = write!(grid, "M{x0:.2},{y:.2}H{x1:.2}");
            let _ = writeln!(
                labels,
                "<text x=\"{:.2}\" y=\"{:.2}\" text-anchor=\"end\">{}</text>",
                x0 - 4.0,
                y + 4.0,
                tick_label(v, step)
            );
        }
        let (x_mid, y_mid) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
        write_grid_and_titles(out, (&grid, &labels), (x_mid, y1 + 32.0, "x (m)"), (y_mid, "y (m)"));
    }

    /// The figure as an SVG document.
    pub fn to_svg(&self) -> String {
        let c = self.canvas();
        let mut out = String::new();
        write_svg_head(&mut out, (self.width_px, self.height_px), self.title.as_deref());
        if self.axes {
            self.write_axes(&mut out, &c);
        }
        let (x0, y1) = c.px(&c.min);
        let (x1, y0) = c.px(&c.max);
        let _ = writeln!(
            out,
            "<svg class=\"data\" x=\"{x0:.2}\" y=\"{y0:.2}\" width=\"{w:.2}\" height=\"{h:.2}\" viewBox=\"{x0:.2} {y0:.2} {w:.2} {h:.2}\" overflow=\"hidden\">",
            w = x1 - x0,
            h = y1 - y0
        );
        for e in &self.elements {
            let attrs = e.style.attributes();
            match &e.shape {
                Shape::Polyline { points, closed } => {
                    let mut d = String::new();
                    for (i, p) in points.iter().enumerate() {
                        let (x, y) = c.px(p);
                        let _ = write!(d, "{}{x:.2},{y:.2}", if i == 0 { "M" } else { "L" });
                    }
                    if *closed {
                        d.push('Z');
                    }
                    let _ = writeln!(out, "<path d=\"{d}\"{attrs} stroke-linejoin=\"round\"/>");
                }
                Shape::Markers { points, radius_px } => {
                    let _ = writeln!(out, "<g{attrs}>");
                    for p in points {
                        let (x, y) = c.px(p);
                        let _ = writeln!(out, "<circle cx=\"{x:.2}\" cy=\"{y:.2}\" r=\"{radius_px:.2}\"/>");
                    }
                    let _ = writeln!(out, "</g>");
                }
                Shape::Quads { quads } => {
                    let mut d = String::new();
                    for q in quads {
                        for (i, p) in q.iter().enumerate() {
                            let (x, y) = c.px(p);
                            let _ = write!(d, "{}{x:.2},{y:.2}", if i == 0 { "M" } else { "L" });
                        }
                        d.push('Z');
                    }
                    let _ = writeln!(out, "<path d=\"{d}\"{attrs}/>");
                }
                Shape::Text { at, text, size_px } => {
                    let (x, y) = c.px(at);
                    let _ = writeln!(
                        out,
                        "<text x=\"{x:.2}\" y=\"{y:.2}\" font-family=\"sans-serif\" font-size=\"{size_px:.1}\"{attrs}>{}</text>",
                        escape(text)
                    );
                }
            }
        }
        out.push_str("</svg>\n");
        if self.axes {
            let _ = writeln!(
                out,
                "<rect x=\"{x0:.2}\" y=\"{y0:.2}\" width=\"{:.2}\" height=\"{:.2}\" stroke=\"{}\" fill=\"none\"/>",
                x1 - x0,
                y1 - y0,
                Color::GREY.hex()
            );
        }
        write_legend(&mut out, &self.legend, x1 + 14.0, y0);
        out.push_str("</svg>\n");
        out
    }
}

#[cfg(test)]
mod tests {
    use super::super::Style;
    use super::*;
    use sensorkit_core::geometry::{Pose2, Segment2};

    #[test]
    fn world_y_up_becomes_pixel_y_down_with_equal_scale() {
        let mut plot = SvgPlot::new(400.0, 400.0);
        plot.set_bounds(Point2::new(0.0, 0.0), Point2::new(10.0, 5.0));
        let c = plot.canvas();
        let (x0, y0) = c.px(&Point2::new(0.0, 0.0));
        let (x1, y1) = c.px(&Point2::new(10.0, 5.0));
        assert!(x1 > x0 && y1 < y0, "x grows right, y grows up");
        // Equal aspect: 10 m wide and 5 m high take pixel spans in the ratio 2:1.
        assert!(((x1 - x0) / (y0 - y1) - 2.0).abs() < 1e-12);
    }

    #[test]
    fn svg_has_each_shape_and_escapes_text() {
        let mut plot = SvgPlot::new(300.0, 200.0);
        plot.set_title("a < b & c")
            .add_segment(&Segment2::new(Point2::new(0.0, 0.0), Point2::new(1.0, 1.0)), Style::stroke(Color::RED))
            .add_pose(&Pose2::new(0.5, 0.5, 1.0), 0.2, Style::stroke(Color::BLUE))
            .add_text(Point2::new(0.2, 0.8), "wall \"A\"", 10.0, Style::default())
            .add_legend("truth", Color::GREEN);
        let svg = plot.to_svg();
        assert!(svg.contains("a &lt; b &amp; c"));
        assert!(svg.contains("wall &quot;A&quot;"));
        assert!(svg.contains("<circle") && svg.contains("<path") && svg.contains("truth"));
        assert!(svg.trim_end().ends_with("</svg>"));
    }

    #[test]
    fn the_legend_sits_right_of_the_frame_and_nothing_reads_minus_zero() {
        let mut plot = SvgPlot::new(600.0, 400.0);
        plot.add_polyline(&[Point2::new(-3.0, -2.0), Point2::new(3.0, 2.0)], Style::stroke(Color::RED))
            .add_legend("a long legend label", Color::RED);
        let c = plot.canvas();
        let (frame_right, _) = c.px(&c.max);
        let svg = plot.to_svg();
        let legend = svg.split("<g class=\"legend\"").nth(1).unwrap();
        let x: f64 = legend.split("M").nth(1).unwrap().split(',').next().unwrap().parse().unwrap();
        assert!(x > frame_right, "legend at {x}, frame ends at {frame_right}");
        assert!(!svg.contains(">-0<") && !svg.contains(">−0<"));
    }
}
