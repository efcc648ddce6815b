//! Axis ticks and the legend column, shared by the map-like [`super::SvgPlot`] and the
//! time-series [`super::SeriesPlot`].

use super::{Color, LegendMark, Style};
use std::fmt::Write as _;

/// A "nice" tick step (1, 2 or 5 × 10ᵏ) giving about `n` ticks over `span`.
pub(super) fn tick_step(span: f64, n: f64) -> f64 {
    let raw = span / n;
    if !(raw > 0.0 && raw.is_finite()) {
        return 1.0;
    }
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

/// The ticks `k·step` inside `[lo, hi]`, computed from integers so that they do not drift.
pub(super) fn ticks(lo: f64, hi: f64, step: f64) -> Vec<f64> {
    if !(step > 0.0 && lo.is_finite() && hi.is_finite()) {
        return Vec::new();
    }
    let (k0, k1) = ((lo / step - 1e-9).ceil() as i64, (hi / step + 1e-9).floor() as i64);
    (k0..=k1.min(k0 + 1000)).map(|k| k as f64 * step).collect()
}

/// The label of tick `v` for a step `step`: as many decimals as the step needs, and never "-0".
pub(super) fn tick_label(v: f64, step: f64) -> String {
    let decimals = if step >= 1.0 { 0 } else { (-step.log10().floor()).max(0.0) as usize };
    let text = format!("{v:.decimals$}");
    if text.trim_start_matches('-').chars().all(|c| c == '0' || c == '.') {
        text.trim_start_matches('-').to_string()
    } else {
        text.replace('-', "−")
    }
}

/// The pixel width of the legend column for `labels` (0 without entries).
pub(super) fn legend_width(labels: &[(String, Style, LegendMark)]) -> f64 {
    let longest = labels.iter().map(|(l, _, _)| l.chars().count()).max().unwrap_or(0);
    if longest == 0 {
        0.0
    } else {
        (36.0 + 6.6 * longest as f64).min(280.0)
    }
}

/// Escapes text for SVG.
pub(super) fn escape(text: &str) -> String {
    text.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

/// Writes the legend entries in a column whose top-left corner is (`x`, `y`).
pub(super) fn write_legend(out: &mut String, entries: &[(String, Style, LegendMark)], x: f64, y: f64) {
    if entries.is_empty() {
        return;
    }
    let _ = writeln!(out, "<g class=\"legend\" font-family=\"sans-serif\" font-size=\"12\">");
    for (i, (label, style, mark)) in entries.iter().enumerate() {
        let yy = y + 10.0 + 18.0 * i as f64;
        let line = Style { fill: None, width_px: style.width_px.clamp(1.0, 4.0), ..*style };
        let _ = match mark {
            LegendMark::Line => writeln!(out, "<path d=\"M{x:.1},{yy:.1}h22\"{}/>", line.attributes()),
            LegendMark::Dot => {
                let dot = Style { fill: style.fill.or(style.stroke), ..*style };
                writeln!(out, "<circle cx=\"{:.1}\" cy=\"{yy:.1}\" r=\"3.5\"{}/>", x + 11.0, dot.attributes())
            }
            LegendMark::Ellipse => {
                writeln!(
                    out,
                    "<ellipse cx=\"{:.1}\" cy=\"{yy:.1}\" rx=\"10\" ry=\"5\"{}/>",
                    x + 11.0,
                    line.attributes()
                )
            }
            LegendMark::Patch => writeln!(
                out,
                "<rect x=\"{x:.1}\" y=\"{:.1}\" width=\"22\" height=\"10\"{}/>",
                yy - 5.0,
                Style { stroke: None, ..*style }.attributes()
            ),
        };
        let _ = writeln!(out, "<text x=\"{:.1}\" y=\"{:.1}\">{}</text>", x + 28.0, yy + 4.0, escape(label));
    }
    let _ = writeln!(out, "</g>");
}

/// Writes the opening `<svg>` tag of a `width` × `height` figure, its white background and
/// the centred `title` when there is one.
pub(super) fn write_svg_head(out: &mut String, (width, height): (f64, f64), title: Option<&str>) {
    let _ = writeln!(
        out,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{width:.0}\" height=\"{height:.0}\" viewBox=\"0 0 {width:.0} {height:.0}\">"
    );
    let _ = writeln!(out, "<rect width=\"100%\" height=\"100%\" fill=\"#ffffff\"/>");
    if let Some(t) = title {
        let _ = writeln!(
            out,
            "<text x=\"{:.1}\" y=\"24\" font-family=\"sans-serif\" font-size=\"16\" text-anchor=\"middle\">{}</text>",
            0.5 * width,
            escape(t)
        );
    }
}

/// Writes the grid path `grid` (light grey), the tick `labels` (`<text>` lines) and the two axis
/// titles: `x_title` centred at (`x_mid`, `x_baseline`), `y_title` rotated −90° about
/// (14, `y_mid`). Titles are escaped.
pub(super) fn write_grid_and_titles(
    out: &mut String,
    (grid, labels): (&str, &str),
    (x_mid, x_baseline, x_title): (f64, f64, &str),
    (y_mid, y_title): (f64, &str),
) {
    let _ =
        writeln!(out, "<path d=\"{grid}\" stroke=\"{}\" stroke-width=\"0.5\" fill=\"none\"/>", Color::LIGHT_GREY.hex());
    let _ = writeln!(out, "<g font-family=\"sans-serif\" font-size=\"11\" fill=\"#333333\">\n{labels}</g>");
    let _ = writeln!(
        out,
        "<text x=\"{x_mid:.2}\" y=\"{x_baseline:.2}\" font-family=\"sans-serif\" font-size=\"12\" text-anchor=\"middle\">{}</text>",
        escape(x_title)
    );
    let _ = writeln!(
        out,
        "<text x=\"14\" y=\"{y_mid:.2}\" font-family=\"sans-serif\" font-size=\"12\" text-anchor=\"middle\" transform=\"rotate(-90 14 {y_mid:.2})\">{}</text>",
        escape(y_title)
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tick_steps_are_one_two_or_five_times_a_power_of_ten() {
        // Powers of ten come from powf, so compare with a relative tolerance of 1e-12.
        for (span, step) in [(10.0, 1.0), (25.0, 2.0), (40.0, 5.0), (0.3, 0.05), (150.0, 20.0)] {
            assert!((tick_step(span, 8.0) - step).abs() < 1e-12 * step, "{span}");
        }
    }

    #[test]
    fn tick_labels_never_read_minus_zero() {
        assert_eq!(tick_label(-0.0, 1.0), "0");
        assert_eq!(tick_label(-1e-17, 0.5), "0.0");
        assert_eq!(tick_label(-2.0, 1.0), "−2");
        assert_eq!(tick_label(0.25, 0.05), "0.25");
        // Ticks come from integer multiples: no 0.30000000000000004 and no −0.
        assert_eq!(ticks(-0.25, 0.31, 0.1).len(), 6);
        assert_eq!(tick_label(ticks(-0.25, 0.31, 0.1)[2], 0.1), "0.0");
    }
}
