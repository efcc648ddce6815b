//! Rendering an [`SvgPlot`] as SVG text: the world-to-pixel map, axes and ticks, shapes.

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

fn escape(text: &str) -> String {
    text.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

/// A "nice" tick step (1, 2 or 5 × 10ᵏ) giving about `n` ticks over `span`.
fn tick_step(span: f64, n: f64) -> f64 {
    let raw = span / n;
    let mag = 10f64.powf(raw.log10().floor());
    let r = raw / mag;
    let nice = if r < 1.5 {
        1.0
    } else if r < 3.5 {
        2.0
    } else if r < 7.5 {
        5.0
    } else {
        10.0
    };
    nice * mag
}

impl SvgPlot {
    fn canvas(&self) -> Canvas {
        let (min, max) = self.bounds();
        let (left, right, top, bottom) = (60.0, 20.0, if self.title.is_some() { 40.0 } else { 20.0 }, 45.0);
        let (aw, ah) = ((self.width_px - left - right).max(10.0), (self.height_px - top - bottom).max(10.0));
        let scale = (aw / (max.x - min.x)).min(ah / (max.y - min.y));
        // Centre the world rectangle in the drawing area.
        let offset =
            Vector2::new(left + 0.5 * (aw - (max.x - min.x) * scale), top + 0.5 * (ah - (max.y - min.y) * scale));
        Canvas { min, max, scale, offset }
    }

    fn write_axes(&self, out: &mut String, c: &Canvas) {
        let (x0, y1) = c.px(&c.min);
        let (x1, y0) = c.px(&c.max);
        let step = tick_step((c.max.x - c.min.x).max(c.max.y - c.min.y), 8.0);
        let decimals = if step >= 1.0 { 0 } else { (-step.log10().floor()) as usize };
        let mut grid = String::new();
        let mut labels = String::new();
        let mut v = (c.min.x / step).ceil() * step;
        while v <= c.max.x {
            let (x, _) = c.px(&Point2::new(v, c.min.y));
            let _ = write!(grid, "M{x:.2},{y0:.2}V{y1:.2}");
            let _ = writeln!(
                labels,
                "<text x=\"{x:.2}\" y=\"{:.2}\" text-anchor=\"middle\">{v:.decimals$}</text>",
                y1 + 14.0
            );
            v += step;
        }
        let mut v = (c.min.y / step).ceil() * step;
        while v <= c.max.y {
            let (_, y) = c.px(&Point2::new(c.min.x, v));
            let _ = write!(grid, "M{x0:.2},{y:.2}H{x1:.2}");
            let _ = writeln!(
                labels,
                "<text x=\"{:.2}\" y=\"{:.2}\" text-anchor=\"end\">{v:.decimals$}</text>",
                x0 - 4.0,
                y + 4.0
            );
            v += step;
        }
        let _ = writeln!(
            out,
            "<path d=\"{grid}\" stroke=\"{}\" stroke-width=\"0.5\" fill=\"none\"/>",
            Color::LIGHT_GREY.hex()
        );
        let _ = writeln!(
            out,
            "<rect x=\"{x0:.2}\" y=\"{y0:.2}\" width=\"{:.2}\" height=\"{:.2}\" stroke=\"{}\" fill=\"none\"/>",
            x1 - x0,
            y1 - y0,
            Color::GREY.hex()
        );
        let _ = writeln!(out, "<g font-family=\"sans-serif\" font-size=\"11\" fill=\"#333333\">\n{labels}</g>");
        let _ = writeln!(
            out,
            "<text x=\"{:.2}\" y=\"{:.2}\" font-family=\"sans-serif\" font-size=\"12\" text-anchor=\"middle\">x (m)</text>",
            0.5 * (x0 + x1),
            y1 + 32.0
        );
        let _ = writeln!(
            out,
            "<text x=\"14\" y=\"{:.2}\" font-family=\"sans-serif\" font-size=\"12\" text-anchor=\"middle\" transform=\"rotate(-90 14 {:.2})\">y (m)</text>",
            0.5 * (y0 + y1),
            0.5 * (y0 + y1)
        );
    }

    /// The figure as an SVG document.
    pub fn to_svg(&self) -> String {
        let c = self.canvas();
        let mut out = String::new();
        let _ = writeln!(
            out,
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w:.0}\" height=\"{h:.0}\" viewBox=\"0 0 {w:.0} {h:.0}\">",
            w = self.width_px,
            h = self.height_px
        );
        let _ = writeln!(out, "<rect width=\"100%\" height=\"100%\" fill=\"#ffffff\"/>");
        if let Some(t) = &self.title {
            let _ = writeln!(
                out,
                "<text x=\"{:.1}\" y=\"24\" font-family=\"sans-serif\" font-size=\"16\" text-anchor=\"middle\">{}</text>",
                0.5 * self.width_px,
                escape(t)
            );
        }
        if self.axes {
            self.write_axes(&mut out, &c);
        }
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
        for (i, (label, colour)) in self.legend.iter().enumerate() {
            let (x, y) = (c.offset.x + 10.0, c.offset.y + 16.0 + 16.0 * i as f64);
            let _ = writeln!(
                out,
                "<path d=\"M{x:.1},{y:.1}h18\" stroke=\"{}\" stroke-width=\"3\"/><text x=\"{:.1}\" y=\"{:.1}\" font-family=\"sans-serif\" font-size=\"12\">{}</text>",
                colour.hex(),
                x + 24.0,
                y + 4.0,
                escape(label)
            );
        }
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
    fn tick_steps_are_one_two_or_five_times_a_power_of_ten() {
        // Powers of ten come from powf, so compare with a relative tolerance of 1e-12.
        for (span, step) in [(10.0, 1.0), (25.0, 2.0), (40.0, 5.0), (0.3, 0.05), (150.0, 20.0)] {
            assert!((tick_step(span, 8.0) - step).abs() < 1e-12 * step, "{span}");
        }
    }
}
