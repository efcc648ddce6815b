//! A grayscale image as SVG in pixel coordinates (u right, v down), with overlays.
//!
//! Pixels are written as vertical runs of one gray level, one SVG path per level, so an image
//! with long uniform runs (a rendered room) stays small; the file grows with the number of
//! runs, at most one per pixel. Pixel `(u, v)` covers `[u − ½, u + ½] × [v − ½, v + ½]`, so
//! overlay points are in the same pixel coordinates as the image's detectors.

use super::ticks::{escape, legend_width, tick_label, tick_step, ticks, write_legend};
use super::{Color, LegendMark, Style};
use sensorkit_core::error::{Error, Result};
use std::fmt::Write as _;

/// A grayscale image with polylines drawn over it; see the module documentation.
#[derive(Debug, Clone)]
pub struct ImagePlot {
    width: usize,
    height: usize,
    pixels: Vec<u8>,
    title: Option<String>,
    overlays: Vec<(Vec<[f64; 2]>, Style)>,
    legend: Vec<(String, Style, LegendMark)>,
}

impl ImagePlot {
    /// An image of `width × height` gray levels, row by row from the top.
    ///
    /// # Errors
    /// `InvalidInput` when `pixels` does not hold `width × height` values or the image is empty.
    pub fn new(width: usize, height: usize, pixels: &[u8]) -> Result<Self> {
        if width == 0 || height == 0 || width.checked_mul(height) != Some(pixels.len()) {
            return Err(Error::invalid(format!("an image of {width}×{height} with {} pixels", pixels.len())));
        }
        let pixels = pixels.to_vec();
        Ok(ImagePlot { width, height, pixels, title: None, overlays: Vec::new(), legend: Vec::new() })
    }

    /// Sets the title written above the image.
    pub fn set_title(&mut self, title: &str) -> &mut Self {
        self.title = Some(title.to_string());
        self
    }

    /// A polyline through `points` (pixels); non-finite points are dropped.
    pub fn add_polyline(&mut self, points: &[[f64; 2]], style: Style) -> &mut Self {
        let points: Vec<[f64; 2]> = points.iter().copied().filter(|p| p[0].is_finite() && p[1].is_finite()).collect();
        if points.len() >= 2 {
            self.overlays.push((points, style));
        }
        self
    }

    /// An entry of the legend, right of the image.
    pub fn add_legend_entry(&mut self, label: &str, style: Style, mark: LegendMark) -> &mut Self {
        self.legend.push((label.to_string(), style, mark));
        self
    }

    /// The figure as an SVG document, each pixel `scale` screen pixels wide.
    pub fn to_svg(&self, scale: f64) -> String {
        let s = if scale.is_finite() && scale > 0.0 { scale } else { 1.0 };
        let (w, h) = (self.width as f64 * s, self.height as f64 * s);
        let (left, top) = (55.0, if self.title.is_some() { 36.0 } else { 12.0 });
        let total_w = left + w + 20.0 + legend_width(&self.legend);
        let total_h = top + h + 45.0;
        let mut out = String::new();
        let _ = writeln!(
            out,
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{total_w:.0}\" height=\"{total_h:.0}\" viewBox=\"0 0 {total_w:.0} {total_h:.0}\">"
        );
        let _ = writeln!(out, "<rect width=\"100%\" height=\"100%\" fill=\"#ffffff\"/>");
        if let Some(t) = &self.title {
            let _ = writeln!(
                out,
                "<text x=\"{:.1}\" y=\"22\" font-family=\"sans-serif\" font-size=\"15\" text-anchor=\"middle\">{}</text>",
                left + 0.5 * w,
                escape(t)
            );
        }
        // The image is a nested viewport in pixel units: pixel (u, v) is the unit square at
        // (u, v), so a point of pixel coordinates p is drawn at p + ½; overlays are clipped.
        let _ = writeln!(
            out,
            "<svg class=\"data\" x=\"{left:.2}\" y=\"{top:.2}\" width=\"{w:.2}\" height=\"{h:.2}\" viewBox=\"0 0 {} {}\" preserveAspectRatio=\"none\" overflow=\"hidden\">",
            self.width, self.height
        );
        let _ = writeln!(out, "<g class=\"image\" shape-rendering=\"crispEdges\">");
        let mut paths: Vec<String> = vec![String::new(); 256];
        for u in 0..self.width {
            let mut v = 0;
            while v < self.height {
                let level = self.pixels[v * self.width + u];
                let start = v;
                while v < self.height && self.pixels[v * self.width + u] == level {
                    v += 1;
                }
                let _ = write!(paths[usize::from(level)], "M{u},{start}h1v{}h-1z", v - start);
            }
        }
        for (level, d) in paths.iter().enumerate().filter(|(_, d)| !d.is_empty()) {
            let g = Color::rgb(level as u8, level as u8, level as u8);
            let _ = writeln!(out, "<path d=\"{d}\" fill=\"{}\"/>", g.hex());
        }
        out.push_str("</g>\n");
        for (points, style) in &self.overlays {
            let mut d = String::new();
            for (i, p) in points.iter().enumerate() {
                let _ = write!(d, "{}{:.2},{:.2}", if i == 0 { "M" } else { "L" }, p[0] + 0.5, p[1] + 0.5);
            }
            let _ = writeln!(out, "<path d=\"{d}\"{} vector-effect=\"non-scaling-stroke\"/>", style.attributes());
        }
        out.push_str("</svg>\n");
        self.write_axes(&mut out, left, top, s);
        write_legend(&mut out, &self.legend, left + w + 14.0, top);
        out.push_str("</svg>\n");
        out
    }

    fn write_axes(&self, out: &mut String, left: f64, top: f64, s: f64) {
        let (w, h) = (self.width as f64 * s, self.height as f64 * s);
        let _ = writeln!(
            out,
            "<rect x=\"{left:.2}\" y=\"{top:.2}\" width=\"{w:.2}\" height=\"{h:.2}\" stroke=\"{}\" fill=\"none\"/>",
            Color::GREY.hex()
        );
        let mut labels = String::new();
        let step = tick_step(self.width.max(self.height) as f64, 8.0);
        for u in ticks(0.0, self.width as f64 - 1.0, step) {
            let x = left + (u + 0.5) * s;
            let _ = writeln!(
                labels,
                "<text x=\"{x:.2}\" y=\"{:.2}\" text-anchor=\"middle\">{}</text>",
                top + h + 14.0,
                tick_label(u, step)
            );
        }
        for v in ticks(0.0, self.height as f64 - 1.0, step) {
            let y = top + (v + 0.5) * s;
            let _ = writeln!(
                labels,
                "<text x=\"{:.2}\" y=\"{:.2}\" text-anchor=\"end\">{}</text>",
                left - 4.0,
                y + 4.0,
                tick_label(v, step)
            );
        }
        let _ = writeln!(out, "<g font-family=\"sans-serif\" font-size=\"11\" fill=\"#333333\">\n{labels}</g>");
        let _ = writeln!(
            out,
            "<text x=\"{:.2}\" y=\"{:.2}\" font-family=\"sans-serif\" font-size=\"12\" text-anchor=\"middle\">u (px)</text>",
            left + 0.5 * w,
            top + h + 32.0
        );
        let mid = top + 0.5 * h;
        let _ = writeln!(
            out,
            "<text x=\"14\" y=\"{mid:.2}\" font-family=\"sans-serif\" font-size=\"12\" text-anchor=\"middle\" transform=\"rotate(-90 14 {mid:.2})\">v (px)</text>"
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_image_is_written_as_one_path_per_gray_level_with_its_overlays() {
        // 3 × 2: column 0 is all 10, columns 1 and 2 are 200 over 50.
        let img = ImagePlot::new(3, 2, &[10, 200, 200, 10, 50, 50]).unwrap();
        let mut plot = img.clone();
        plot.add_polyline(&[[1.0, 0.0], [1.0, 1.0]], Style::stroke(Color::RED)).add_legend_entry(
            "edge",
            Style::stroke(Color::RED),
            LegendMark::Line,
        );
        let svg = plot.to_svg(10.0);
        assert!(
            svg.contains("fill=\"#0a0a0a\"") && svg.contains("fill=\"#c8c8c8\"") && svg.contains("fill=\"#323232\"")
        );
        assert!(svg.contains("M0,0h1v2h-1z"), "column 0 is one run of two rows");
        assert!(svg.contains("M1,0h1v1h-1zM2,0h1v1h-1z"), "the 200 runs share one path");
        assert!(svg.contains("stroke=\"#d62728\"") && svg.contains("u (px)") && svg.contains(">edge<"));
        assert!(ImagePlot::new(3, 3, &[0; 6]).is_err() && ImagePlot::new(0, 0, &[]).is_err());
    }
}
