//! A self-contained HTML report: headings, text, key–value tables and inline SVG figures.
//!
//! The main job (`sensorkit run`) writes one, so that a user can open a single file and see
//! the trajectory, the features and the numbers. Figures come from [`crate::plot::SvgPlot`] and
//! are embedded inline, so the page has no external references.
//!

use crate::plot::SvgPlot;
use sensorkit_core::error::{Error, Result};
use std::fmt::Write as _;
use std::path::Path;

/// An HTML page built section by section.
#[derive(Debug, Clone, Default)]
pub struct HtmlReport {
    title: String,
    body: String,
}

/// Escapes `&`, `<`, `>` and `"` for HTML text and attributes.
pub fn escape_html(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for ch in text.chars() {
        match ch {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            c => out.push(c),
        }
    }
    out
}

impl HtmlReport {
    /// An empty report with a title.
    pub fn new(title: &str) -> Self {
        HtmlReport { title: title.to_owned(), body: String::new() }
    }

    /// A section heading.
    pub fn heading(&mut self, text: &str) -> &mut Self {
        let _ = writeln!(self.body, "<h2>{}</h2>", escape_html(text));
        self
    }

    /// A paragraph of text.
    pub fn paragraph(&mut self, text: &str) -> &mut Self {
        let _ = writeln!(self.body, "<p>{}</p>", escape_html(text));
        self
    }

    /// A two-column table of names and values.
    pub fn table(&mut self, rows: &[(&str, String)]) -> &mut Self {
        self.body.push_str("<table>\n");
        for (k, v) in rows {
            let _ = writeln!(self.body, "<tr><td>{}</td><td>{}</td></tr>", escape_html(k), escape_html(v));
        }
        self.body.push_str("</table>\n");
        self
    }

    /// A figure with a caption.
    pub fn figure(&mut self, plot: &SvgPlot, caption: &str) -> &mut Self {
        self.figure_svg(&plot.to_svg(), caption)
    }

    /// A figure from SVG text (e.g. [`crate::plot::SeriesPlot::to_svg`]) with a caption.
    pub fn figure_svg(&mut self, svg: &str, caption: &str) -> &mut Self {
        let _ = writeln!(self.body, "<figure>{svg}<figcaption>{}</figcaption></figure>", escape_html(caption));
        self
    }

    /// Several figures side by side (wrapping on a narrow screen) with one caption.
    pub fn figure_row(&mut self, svgs: &[String], caption: &str) -> &mut Self {
        let _ = writeln!(
            self.body,
            "<figure><div class=\"row\">{}</div><figcaption>{}</figcaption></figure>",
            svgs.concat(),
            escape_html(caption)
        );
        self
    }

    /// A warning box, shown before what follows.
    pub fn warning(&mut self, text: &str) -> &mut Self {
        let _ = writeln!(self.body, "<p class=\"warning\">⚠ {}</p>", escape_html(text));
        self
    }

    /// The page as HTML.
    pub fn to_html(&self) -> String {
        format!(
            "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{t}</title>\n\
             <style>body{{font-family:sans-serif;max-width:1200px;margin:2em auto;padding:0 1em}}\
             table{{border-collapse:collapse}}td{{border:1px solid #ccc;padding:0.2em 0.6em}}\
             figure{{margin:1em 0}}figcaption{{color:#555}}.row{{display:flex;flex-wrap:wrap;gap:6px}}\
             .warning{{background:#fde8e8;border:1px solid #d62728;padding:0.5em 0.8em;color:#8b0000}}\
             svg{{max-width:100%;height:auto}}</style></head>\n<body>\n<h1>{t}</h1>\n{b}</body></html>\n",
            t = escape_html(&self.title),
            b = self.body
        )
    }

    /// Writes the page.
    pub fn write(&self, path: &Path) -> Result<()> {
        std::fs::write(path, self.to_html()).map_err(|source| Error::Io { path: path.to_path_buf(), source })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plot::{Color, Style};
    use sensorkit_core::geometry::Point2;

    #[test]
    fn report_escapes_text_and_embeds_figures() {
        let mut plot = SvgPlot::new(100.0, 100.0);
        plot.add_polyline(&[Point2::new(0.0, 0.0), Point2::new(1.0, 1.0)], Style::stroke(Color::BLUE));
        let mut r = HtmlReport::new("a <b> & c");
        r.paragraph("x < y").figure(&plot, "path");
        let html = r.to_html();
        assert!(html.contains("<title>a &lt;b&gt; &amp; c</title>"));
        assert!(html.contains("<p>x &lt; y</p>"));
        assert!(html.contains("<svg") && html.contains("<figcaption>path</figcaption>"));
    }
}
