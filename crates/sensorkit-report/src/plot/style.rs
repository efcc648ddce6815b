//! Colours and stroke styles of the SVG figures.

/// An sRGB colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Color {
    /// Red, 0–255.
    pub r: u8,
    /// Green, 0–255.
    pub g: u8,
    /// Blue, 0–255.
    pub b: u8,
}

impl Color {
    /// Black.
    pub const BLACK: Color = Color::rgb(0, 0, 0);
    /// Mid grey, for walls and grids.
    pub const GREY: Color = Color::rgb(127, 127, 127);
    /// Light grey, for grid lines.
    pub const LIGHT_GREY: Color = Color::rgb(221, 221, 221);
    /// Blue (the first palette colour).
    pub const BLUE: Color = Color::rgb(31, 119, 180);
    /// Orange.
    pub const ORANGE: Color = Color::rgb(255, 127, 14);
    /// Green.
    pub const GREEN: Color = Color::rgb(44, 160, 44);
    /// Red.
    pub const RED: Color = Color::rgb(214, 39, 40);
    /// Purple.
    pub const PURPLE: Color = Color::rgb(148, 103, 189);
    /// Brown.
    pub const BROWN: Color = Color::rgb(140, 86, 75);

    /// A colour from its components.
    pub const fn rgb(r: u8, g: u8, b: u8) -> Color {
        Color { r, g, b }
    }

    /// The `i`-th colour of a ten-colour qualitative palette (it repeats after ten), for
    /// telling several series apart.
    pub fn palette(i: usize) -> Color {
        const PALETTE: [Color; 10] = [
            Color::BLUE,
            Color::ORANGE,
            Color::GREEN,
            Color::RED,
            Color::PURPLE,
            Color::BROWN,
            Color::rgb(227, 119, 194),
            Color::GREY,
            Color::rgb(188, 189, 34),
            Color::rgb(23, 190, 207),
        ];
        PALETTE[i % PALETTE.len()]
    }

    /// The colour as `#rrggbb`.
    pub fn hex(&self) -> String {
        format!("#{:02x}{:02x}{:02x}", self.r, self.g, self.b)
    }
}

/// How a legend entry is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LegendMark {
    /// A line (solid or dashed, as the style says).
    Line,
    /// A dot.
    Dot,
    /// A small ellipse outline.
    Ellipse,
    /// A filled box (a band).
    Patch,
}

/// How a shape is drawn: stroke, fill, width in pixels, opacity, dashes.
///
/// Widths and marker sizes are in pixels of the figure, so that they do not depend on the
/// world's extent; positions are in metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Style {
    /// Outline colour, or none.
    pub stroke: Option<Color>,
    /// Fill colour, or none.
    pub fill: Option<Color>,
    /// Outline width (px).
    pub width_px: f64,
    /// Opacity of stroke and fill, 0–1.
    pub opacity: f64,
    /// Dashed outline.
    pub dashed: bool,
}

impl Default for Style {
    /// A black 1 px outline, no fill, opaque, solid.
    fn default() -> Self {
        Style { stroke: Some(Color::BLACK), fill: None, width_px: 1.0, opacity: 1.0, dashed: false }
    }
}

impl Style {
    /// An outline of colour `c`, 1 px wide.
    pub fn stroke(c: Color) -> Style {
        Style { stroke: Some(c), ..Style::default() }
    }

    /// A filled shape of colour `c` without outline.
    pub fn fill(c: Color) -> Style {
        Style { stroke: None, fill: Some(c), ..Style::default() }
    }

    /// The same style with outline width `w` px.
    pub fn with_width(mut self, w: f64) -> Style {
        self.width_px = w;
        self
    }

    /// The same style with fill colour `c`.
    pub fn with_fill(mut self, c: Color) -> Style {
        self.fill = Some(c);
        self
    }

    /// The same style with opacity `a` (0 transparent, 1 opaque).
    pub fn with_opacity(mut self, a: f64) -> Style {
        self.opacity = a;
        self
    }

    /// The same style, dashed.
    pub fn dashed(mut self) -> Style {
        self.dashed = true;
        self
    }

    /// The SVG presentation attributes.
    pub(crate) fn attributes(&self) -> String {
        let mut s = String::new();
        match self.stroke {
            Some(c) => s.push_str(&format!(" stroke=\"{}\" stroke-width=\"{:.2}\"", c.hex(), self.width_px.max(0.0))),
            None => s.push_str(" stroke=\"none\""),
        }
        match self.fill {
            Some(c) => s.push_str(&format!(" fill=\"{}\"", c.hex())),
            None => s.push_str(" fill=\"none\""),
        }
        let a = if self.opacity.is_finite() { self.opacity.clamp(0.0, 1.0) } else { 1.0 };
        if a < 1.0 {
            s.push_str(&format!(" opacity=\"{a:.3}\""));
        }
        if self.dashed {
            s.push_str(&format!(
                " stroke-dasharray=\"{:.1},{:.1}\"",
                4.0 * self.width_px.max(1.0),
                3.0 * self.width_px.max(1.0)
            ));
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn colours_are_written_as_hex_and_the_palette_repeats() {
        assert_eq!(Color::rgb(255, 0, 16).hex(), "#ff0010");
        assert_eq!(Color::palette(0), Color::BLUE);
        assert_eq!(Color::palette(10), Color::palette(0));
    }

    #[test]
    fn style_attributes_name_stroke_fill_and_dashes() {
        let a =
            Style::stroke(Color::RED).with_width(2.0).with_fill(Color::BLUE).with_opacity(0.5).dashed().attributes();
        assert!(a.contains("stroke=\"#d62728\""));
        assert!(a.contains("stroke-width=\"2.00\""));
        assert!(a.contains("fill=\"#1f77b4\""));
        assert!(a.contains("opacity=\"0.500\""));
        assert!(a.contains("stroke-dasharray"));
        assert!(Style::fill(Color::GREEN).attributes().contains("stroke=\"none\""));
    }
}
