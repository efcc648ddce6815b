//! Time series as SVG: lines, dots and horizontal bands over independent x and y axes (NEES
//! and NIS against their χ² bands, errors over time).
//!
//! Unlike [`super::SvgPlot`], the axes have their own scales and labels with units. A log y
//! axis keeps a diverged filter's NEES of 10⁶ and a consistent one's of 3 on one figure.
//! What leaves the frame is clipped; the legend is a column right of the frame.

use super::ticks::{legend_width, tick_label, tick_step, ticks, write_grid_and_titles, write_legend, write_svg_head};
use super::{Color, LegendMark, Style};
use std::fmt::Write as _;

#[derive(Debug, Clone)]
enum Item {
    Line(Vec<(f64, f64)>, Style),
    Dots(Vec<(f64, f64)>, f64, Style),
    Band(f64, f64, Style),
}

/// A figure of series over x (e.g. time in s) and y; build it with the `add_*` methods.
#[derive(Debug, Clone)]
pub struct SeriesPlot {
    width_px: f64,
    height_px: f64,
    title: Option<String>,
    x_label: String,
    y_label: String,
    log_y: bool,
    y_range: Option<(f64, f64)>,
    items: Vec<Item>,
    legend: Vec<(String, Style, LegendMark)>,
}

fn finite_pairs(points: &[(f64, f64)]) -> Vec<(f64, f64)> {
    points.iter().copied().filter(|(x, y)| x.is_finite() && y.is_finite()).collect()
}

impl SeriesPlot {
    /// An empty figure of `width_px` × `height_px` pixels with axis labels (units included,
    /// e.g. `"time (s)"`).
    pub fn new(width_px: f64, height_px: f64, x_label: &str, y_label: &str) -> Self {
        SeriesPlot {
            width_px: if width_px.is_finite() && width_px >= 100.0 { width_px } else { 640.0 },
            height_px: if height_px.is_finite() && height_px >= 80.0 { height_px } else { 320.0 },
            title: None,
            x_label: x_label.to_string(),
            y_label: y_label.to_string(),
            log_y: false,
            y_range: None,
            items: Vec::new(),
            legend: Vec::new(),
        }
    }

    /// The title above the figure.
    pub fn set_title(&mut self, title: &str) -> &mut Self {
        self.title = Some(title.to_string());
        self
    }

    /// A base-10 logarithmic y axis (values ≤ 0 are not drawn).
    pub fn set_log_y(&mut self, log: bool) -> &mut Self {
        self.log_y = log;
        self
    }

    /// Fixes the y range shown (ignored unless finite, increasing and, on a log axis, positive).
    pub fn set_y_range(&mut self, lo: f64, hi: f64) -> &mut Self {
        if lo.is_finite() && hi.is_finite() && hi > lo && (!self.log_y || lo > 0.0) {
            self.y_range = Some((lo, hi));
        }
        self
    }

    /// A line through `points` (x, y); non-finite points are dropped.
    pub fn add_line(&mut self, points: &[(f64, f64)], style: Style) -> &mut Self {
        let p = finite_pairs(points);
        if p.len() >= 2 {
            self.items.push(Item::Line(p, style));
        }
        self
    }

    /// Dots of radius `radius_px` at `points`.
    pub fn add_dots(&mut self, points: &[(f64, f64)], radius_px: f64, style: Style) -> &mut Self {
        let p = finite_pairs(points);
        if !p.is_empty() {
            let style = Style { fill: style.fill.or(style.stroke), stroke: None, ..style };
            self.items.push(Item::Dots(p, radius_px.max(0.5), style));
        }
        self
    }

    /// A horizontal band `lo ≤ y ≤ hi` across the whole x range (give the style a fill).
    pub fn add_band(&mut self, lo: f64, hi: f64, style: Style) -> &mut Self {
        if lo.is_finite() && hi.is_finite() && hi >= lo {
            self.items.push(Item::Band(lo, hi, style));
        }
        self
    }

    /// A legend entry (right of the frame).
    pub fn add_legend_entry(&mut self, label: &str, style: Style, mark: LegendMark) -> &mut Self {
        self.legend.push((label.to_string(), style, mark));
        self
    }

    /// The number of series (lines and dot sets) drawn, bands excluded.
    pub fn series_count(&self) -> usize {
        self.items.iter().filter(|i| !matches!(i, Item::Band(..))).count()
    }

    fn ty(&self, y: f64) -> Option<f64> {
        if self.log_y {
            (y > 0.0).then(|| y.log10())
        } else {
            Some(y)
        }
    }

    /// The (x, y) rectangle shown, y already on the axis scale (log10 on a log axis).
    fn bounds(&self) -> ((f64, f64), (f64, f64)) {
        let (mut x0, mut x1, mut y0, mut y1) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
        for item in &self.items {
            let ys: Vec<f64> = match item {
                Item::Line(p, _) | Item::Dots(p, _, _) => {
                    for (x, _) in p {
                        (x0, x1) = (x0.min(*x), x1.max(*x));
                    }
                    p.iter().map(|q| q.1).collect()
                }
                Item::Band(lo, hi, _) => vec![*lo, *hi],
            };
            for y in ys.into_iter().filter_map(|y| self.ty(y)) {
                (y0, y1) = (y0.min(y), y1.max(y));
            }
        }
        if let Some((lo, hi)) = self.y_range {
            (y0, y1) = (self.ty(lo).unwrap_or(0.0), self.ty(hi).unwrap_or(1.0));
        }
        if !(x0 < x1) {
            (x0, x1) = if x0.is_finite() { (x0 - 1.0, x0 + 1.0) } else { (0.0, 1.0) };
        }
        if !(y0 < y1) {
            (y0, y1) = if y0.is_finite() { (y0 - 1.0, y1 + 1.0) } else { (0.0, 1.0) };
        }
        let pad = 0.04 * (y1 - y0);
        ((x0, x1), (y0 - pad, y1 + pad))
    }

    /// The figure as an SVG document.
    pub fn to_svg(&self) -> String {
        let ((xa, xb), (ya, yb)) = self.bounds();
        let legend = legend_width(&self.legend);
        let (left, top) = (64.0, if self.title.is_some() { 40.0 } else { 16.0 });
        let (w, h) = ((self.width_px - left - 20.0 - legend).max(10.0), (self.height_px - top - 46.0).max(10.0));
        let px = |x: f64| left + (x - xa) / (xb - xa) * w;
        let py = |y: f64| top + (yb - y) / (yb - ya) * h;
        let mut out = String::new();
        write_svg_head(&mut out, (self.width_px, self.height_px), self.title.as_deref());
        // Grid and tick labels.
        let (mut grid, mut labels) = (String::new(), String::new());
        let xs = tick_step(xb - xa, 8.0);
        for v in ticks(xa, xb, xs) {
            let _ = write!(grid, "M{:.2},{top:.2}v{h:.2}", px(v));
            let _ = writeln!(
                labels,
                "<text x=\"{:.2}\" y=\"{:.2}\" text-anchor=\"middle\">{}</text>",
                px(v),
                top + h + 14.0,
                tick_label(v, xs)
            );
        }
        let y_ticks: Vec<(f64, String)> = if self.log_y {
            // At most about 7 labelled decades, so that the labels do not overlap.
            let every = ((yb - ya) / 7.0).ceil().max(1.0);
            let decades: Vec<f64> = ticks(ya, yb, every);
            let mut t: Vec<(f64, String)> = Vec::new();
            for d in decades.iter().copied() {
                let mult: &[f64] = if decades.len() < 3 { &[1.0, 2.0, 5.0] } else { &[1.0] };
                for m in mult {
                    let v = m * 10f64.powf(d);
                    let lv = v.log10();
                    if lv >= ya && lv <= yb {
                        let step = 10f64.powf(d.min(0.0));
                        t.push((lv, tick_label(v, step)));
                    }
                }
            }
            t
        } else {
            let ys = tick_step(yb - ya, 6.0);
            ticks(ya, yb, ys).into_iter().map(|v| (v, tick_label(v, ys))).collect()
        };
        for (v, text) in &y_ticks {
            let _ = write!(grid, "M{left:.2},{:.2}h{w:.2}", py(*v));
            let _ = writeln!(
                labels,
                "<text x=\"{:.2}\" y=\"{:.2}\" text-anchor=\"end\">{text}</text>",
                left - 4.0,
                py(*v) + 4.0
            );
        }
        let (x_title, y_title) =
            ((left + 0.5 * w, top + h + 34.0, &self.x_label[..]), (top + 0.5 * h, &self.y_label[..]));
        write_grid_and_titles(&mut out, (&grid, &labels), x_title, y_title);
        let _ = writeln!(
            out,
            "<svg class=\"data\" x=\"{left:.2}\" y=\"{top:.2}\" width=\"{w:.2}\" height=\"{h:.2}\" viewBox=\"{left:.2} {top:.2} {w:.2} {h:.2}\" overflow=\"hidden\">"
        );
        for item in &self.items {
            match item {
                Item::Band(lo, hi, style) => {
                    let (Some(l), Some(u)) = (self.ty(*lo), self.ty(*hi)) else { continue };
                    let _ = writeln!(
                        out,
                        "<rect x=\"{left:.2}\" y=\"{:.2}\" width=\"{w:.2}\" height=\"{:.2}\"{}/>",
                        py(u),
                        (py(l) - py(u)).max(0.5),
                        style.attributes()
                    );
                }
                Item::Line(p, style) => {
                    let mut d = String::new();
                    let mut pen = false;
                    for (x, y) in p {
                        match self.ty(*y) {
                            Some(v) => {
                                let _ = write!(d, "{}{:.2},{:.2}", if pen { "L" } else { "M" }, px(*x), py(v));
                                pen = true;
                            }
                            None => pen = false,
                        }
                    }
                    let _ = writeln!(out, "<path d=\"{d}\"{} stroke-linejoin=\"round\"/>", style.attributes());
                }
                Item::Dots(p, r, style) => {
                    let _ = writeln!(out, "<g{}>", style.attributes());
                    for (x, y) in p {
                        if let Some(v) = self.ty(*y) {
                            let _ = writeln!(out, "<circle cx=\"{:.2}\" cy=\"{:.2}\" r=\"{r:.2}\"/>", px(*x), py(v));
                        }
                    }
                    let _ = writeln!(out, "</g>");
                }
            }
        }
        out.push_str("</svg>\n");
        let _ = writeln!(
            out,
            "<rect x=\"{left:.2}\" y=\"{top:.2}\" width=\"{w:.2}\" height=\"{h:.2}\" stroke=\"{}\" fill=\"none\"/>",
            Color::GREY.hex()
        );
        write_legend(&mut out, &self.legend, left + w + 14.0, top);
        out.push_str("</svg>\n");
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_series_plot_draws_its_band_line_and_dots_with_labelled_axes() {
        let mut p = SeriesPlot::new(500.0, 300.0, "time (s)", "NEES");
        p.add_band(0.2, 9.3, Style::fill(Color::LIGHT_GREY))
            .add_line(&[(0.0, 3.0), (1.0, 2.0), (2.0, f64::NAN), (3.0, 4.0)], Style::stroke(Color::BLUE))
            .add_dots(&[(0.5, 1.0)], 2.0, Style::fill(Color::RED))
            .add_legend_entry("NEES", Style::stroke(Color::BLUE), LegendMark::Line);
        let svg = p.to_svg();
        assert_eq!(p.series_count(), 2);
        assert!(svg.contains("time (s)") && svg.contains("NEES") && svg.contains("<rect x="));
        assert!(svg.contains("<circle") && !svg.contains("NaN"));
    }

    #[test]
    fn a_log_axis_spans_decades_and_skips_non_positive_values() {
        let mut p = SeriesPlot::new(500.0, 300.0, "t (s)", "NEES");
        p.set_log_y(true).add_line(&[(0.0, 1.0), (1.0, 1e4), (2.0, 0.0)], Style::stroke(Color::BLUE));
        let svg = p.to_svg();
        // Ticks at 1, 10, 100, 1000, 10000 (0 is not on a log axis).
        for label in [">1<", ">10<", ">100<", ">1000<", ">10000<"] {
            assert!(svg.contains(label), "{label}");
        }
    }
}
