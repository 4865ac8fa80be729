//! The SVG backend: the display list as an SVG document in canvas units.
//!
//! - Paths become `<path>` elements (non-zero fill, round joins, caps and dashes as in
//!   the PNG backend); text is its glyph outlines, with the string kept as `aria-label`,
//!   so the figure needs no font.
//! - Surfaces ([`SurfaceMode::Vector`]) become the triangles of [`vectorize`], back to
//!   front, inside a group clipped to the anti-aliased silhouette. The triangles are drawn
//!   with `shape-rendering="crispEdges"`: without anti-aliasing, abutting triangles tile
//!   the plane exactly (no seams), and the clip gives the silhouette its smooth edge, as
//!   the PNG backend does. A surface of flat triangles is drawn with one path per run of
//!   equal colour. Any other surface is drawn as three channel layers in an isolated
//!   group over black: the red layer holds every triangle's red channel (a flat fill or a
//!   linear gradient that reproduces the triangle's affine colour exactly), the green and
//!   blue layers are combined with `mix-blend-mode:lighten`; since each layer holds one
//!   channel, `max` adds them. Gradient stops are integer bytes: the gradient line is
//!   extended to where the channel reaches whole steps.
//! - [`SurfaceMode::Image`] embeds the rasterized surface as a PNG `<image>` under the
//!   same clip.
//! - [`SurfaceMode::Auto`] (the default) writes the all-vector document and keeps it when
//!   it is within its byte limit; otherwise it writes the document again with images.
//!
//! Output is deterministic: numbers are written with at most two decimals, ids count up.

use std::fmt::Write;

use glam::{DMat2, DVec2, Vec2};
use tiny_skia::{IntSize, Pixmap};

use super::vector::{VectorSurface, VectorTriangle, surface_image, vectorize};
use super::{SurfaceMode, VectorOptions};
use crate::display::{Color, DisplayList, LineCap, Path, PathCommand, Shape, Stroke, Surface};

/// The largest embedded image side, in pixels.
const MAX_IMAGE_SIDE: u32 = 16_384;

/// Writes `list` as an SVG document; one canvas unit is one SVG user unit.
pub fn encode(list: &DisplayList, options: &VectorOptions) -> String {
    encode_with_report(list, options).text
}

/// An SVG document and how its surfaces were drawn.
#[derive(Clone, Debug, PartialEq)]
pub struct Encoded {
    /// The document.
    pub text: String,
    /// With [`SurfaceMode::Auto`], the size in bytes of the all-vector document when it
    /// was over the limit and the surfaces became images instead; `None` otherwise.
    pub vector_bytes_over_limit: Option<usize>,
}

/// [`encode`], also saying whether [`SurfaceMode::Auto`] turned the surfaces into images.
pub fn encode_with_report(list: &DisplayList, options: &VectorOptions) -> Encoded {
    let SurfaceMode::Auto { dpi, max_svg_bytes } = options.surface else {
        return Encoded {
            text: encode_document(list, options),
            vector_bytes_over_limit: None,
        };
    };
    let vector = encode_document(
        list,
        &VectorOptions {
            surface: SurfaceMode::Vector,
            ..*options
        },
    );
    if vector.len() <= max_svg_bytes {
        return Encoded {
            text: vector,
            vector_bytes_over_limit: None,
        };
    }
    Encoded {
        text: encode_document(
            list,
            &VectorOptions {
                surface: SurfaceMode::Image { dpi },
                ..*options
            },
        ),
        vector_bytes_over_limit: Some(vector.len()),
    }
}

/// The document with surfaces drawn as `options` says ([`SurfaceMode::Auto`] is decided
/// by the caller and counts as vector here).
fn encode_document(list: &DisplayList, options: &VectorOptions) -> String {
    let mut svg = Svg::default();
    let (w, h) = (list.size.x, list.size.y);
    svg.out
        .push_str(r#"<svg xmlns="http://www.w3.org/2000/svg" width=""#);
    num(&mut svg.out, w);
    svg.out.push_str(r#"" height=""#);
    num(&mut svg.out, h);
    svg.out.push_str(r#"" viewBox="0 0 "#);
    num(&mut svg.out, w);
    svg.out.push(' ');
    num(&mut svg.out, h);
    svg.out.push_str("\">\n");
    if let Some(background) = list.background {
        svg.out.push_str(r#"<rect width=""#);
        num(&mut svg.out, w);
        svg.out.push_str(r#"" height=""#);
        num(&mut svg.out, h);
        svg.out.push('"');
        paint(&mut svg.out, "fill", background);
        svg.out.push_str("/>\n");
    }
    for shape in &list.shapes {
        match shape {
            Shape::Surface(surface) => match options.surface {
                SurfaceMode::Vector | SurfaceMode::Auto { .. } => {
                    svg.vector_surface(&vectorize(surface, options.max_color_error))
                }
                SurfaceMode::Image { dpi } => svg.image_surface(surface, list.size, dpi),
            },
            Shape::Path(p) => {
                if !p.path.is_empty() && (p.fill.is_some() || p.stroke.is_some()) {
                    svg.out.push_str("<path d=\"");
                    path_data(&mut svg.out, &p.path);
                    svg.out.push('"');
                    match p.fill {
                        Some(fill) => paint(&mut svg.out, "fill", fill),
                        None => svg.out.push_str(r#" fill="none""#),
                    }
                    if let Some(stroke) = &p.stroke {
                        stroke_attributes(&mut svg.out, stroke);
                    }
                    svg.out.push_str("/>\n");
                }
            }
            Shape::Text(t) => {
                if !t.outline.is_empty() {
                    svg.out.push_str("<path aria-label=\"");
                    escape(&mut svg.out, &t.text);
                    svg.out.push_str("\" d=\"");
                    path_data(&mut svg.out, &t.outline);
                    svg.out.push('"');
                    paint(&mut svg.out, "fill", t.color);
                    svg.out.push_str("/>\n");
                }
            }
        }
    }
    svg.out.push_str("</svg>\n");
    svg.out
}

/// The document being written and its id counter.
#[derive(Default)]
struct Svg {
    out: String,
    next_id: usize,
    /// Whether the three channel gradients (black to full red, green, blue, in user space)
    /// that all triangle gradients inherit from are defined.
    has_base_gradient: bool,
}

impl Svg {
    /// A fresh id with `prefix`.
    fn id(&mut self, prefix: char) -> String {
        let mut id = String::from(prefix);
        let mut n = self.next_id;
        self.next_id += 1;
        loop {
            id.push(char::from_digit((n % 36) as u32, 36).unwrap_or('0'));
            n /= 36;
            if n == 0 {
                break;
            }
        }
        id
    }

    /// Opens a group clipped to `outline`.
    fn open_clip(&mut self, outline: &Path) {
        let id = self.id('c');
        let _ = write!(self.out, "<clipPath id=\"{id}\"><path d=\"");
        path_data(&mut self.out, outline);
        let _ = writeln!(self.out, "\"/></clipPath>\n<g clip-path=\"url(#{id})\">");
    }

    fn vector_surface(&mut self, surface: &VectorSurface) {
        if surface.triangles.is_empty() || surface.outline.is_empty() {
            return;
        }
        self.open_clip(&surface.outline);
        let flat: Option<Vec<Color>> = surface
            .triangles
            .iter()
            .map(VectorTriangle::flat_color)
            .collect();
        match flat {
            Some(colors) => {
                self.out.push_str("<g shape-rendering=\"crispEdges\">\n");
                let mut start = 0;
                while start < colors.len() {
                    let color = colors[start];
                    let end = (start..colors.len())
                        .find(|&i| colors[i] != color)
                        .unwrap_or(colors.len());
                    self.out.push_str("<path d=\"");
                    for t in &surface.triangles[start..end] {
                        triangle_data(&mut self.out, t.points);
                    }
                    self.out.push('"');
                    paint(&mut self.out, "fill", color);
                    self.out.push_str("/>\n");
                    start = end;
                }
                self.out.push_str("</g>\n");
            }
            None => self.channel_layers(surface),
        }
        self.out.push_str("</g>\n");
    }

    /// The three lighten-combined channel layers of a shaded surface.
    fn channel_layers(&mut self, surface: &VectorSurface) {
        if !self.has_base_gradient {
            for (id, color) in [("R", "#f00"), ("G", "#0f0"), ("B", "#00f")] {
                let _ = writeln!(
                    self.out,
                    "<linearGradient id=\"{id}\" gradientUnits=\"userSpaceOnUse\">\
                     <stop stop-color=\"#000\"/><stop offset=\"1\" stop-color=\"{color}\"/>\
                     </linearGradient>"
                );
            }
            self.has_base_gradient = true;
        }
        let (mut lo, mut hi) = (Vec2::splat(f32::INFINITY), Vec2::splat(f32::NEG_INFINITY));
        for t in &surface.triangles {
            for p in t.points {
                lo = lo.min(p);
                hi = hi.max(p);
            }
        }
        self.out
            .push_str("<g shape-rendering=\"crispEdges\" style=\"isolation:isolate\">\n<rect x=\"");
        num(&mut self.out, lo.x.floor());
        self.out.push_str("\" y=\"");
        num(&mut self.out, lo.y.floor());
        self.out.push_str("\" width=\"");
        num(&mut self.out, hi.x.ceil() - lo.x.floor());
        self.out.push_str("\" height=\"");
        num(&mut self.out, hi.y.ceil() - lo.y.floor());
        self.out.push_str("\"/>\n");
        for channel in 0..3 {
            self.out.push_str(if channel == 0 {
                "<g>\n"
            } else {
                "<g style=\"mix-blend-mode:lighten\">\n"
            });
            let mut run: Option<(u8, String)> = None;
            for t in &surface.triangles {
                let values = t.colors.map(|c| c[channel]);
                match channel_gradient(t.points, values) {
                    None => {
                        let mean = (values[0] + values[1] + values[2]) / 3.0;
                        let byte = (mean.clamp(0.0, 1.0) * 255.0).round() as u8;
                        match &mut run {
                            Some((b, d)) if *b == byte => triangle_data(d, t.points),
                            _ => {
                                self.flush_run(run.take(), channel);
                                let mut d = String::new();
                                triangle_data(&mut d, t.points);
                                run = Some((byte, d));
                            }
                        }
                    }
                    Some(gradient) => {
                        self.flush_run(run.take(), channel);
                        let id = self.id('g');
                        let base = ["R", "G", "B"][channel];
                        let d = gradient.decimals;
                        let _ = write!(
                            self.out,
                            "<linearGradient id=\"{id}\" href=\"#{base}\" x1=\""
                        );
                        num_with(&mut self.out, gradient.start.x, d);
                        self.out.push_str("\" y1=\"");
                        num_with(&mut self.out, gradient.start.y, d);
                        self.out.push_str("\" x2=\"");
                        num_with(&mut self.out, gradient.end.x, d);
                        self.out.push_str("\" y2=\"");
                        num_with(&mut self.out, gradient.end.y, d);
                        self.out.push_str("\"/>\n<path d=\"");
                        triangle_data(&mut self.out, t.points);
                        let _ = writeln!(self.out, "\" fill=\"url(#{id})\"/>");
                    }
                }
            }
            self.flush_run(run.take(), channel);
            self.out.push_str("</g>\n");
        }
        self.out.push_str("</g>\n");
    }

    /// Writes a run of flat triangles of one channel value.
    fn flush_run(&mut self, run: Option<(u8, String)>, channel: usize) {
        if let Some((byte, d)) = run {
            let _ = write!(self.out, "<path d=\"{d}\" fill=\"");
            channel_hex(&mut self.out, channel, byte);
            self.out.push_str("\"/>\n");
        }
    }

    fn image_surface(&mut self, surface: &Surface, canvas: Vec2, dpi: f32) {
        let outline = surface.outline();
        if outline.is_empty() {
            return;
        }
        let Some(image) = surface_image(surface, canvas, dpi, MAX_IMAGE_SIDE) else {
            return;
        };
        let data: Vec<u8> = image
            .rgb
            .chunks_exact(3)
            .flat_map(|p| [p[0], p[1], p[2], 255])
            .collect();
        let Some(png) = IntSize::from_wh(image.width, image.height)
            .and_then(|size| Pixmap::from_vec(data, size))
            .and_then(|pixmap| pixmap.encode_png().ok())
        else {
            return;
        };
        self.open_clip(&outline);
        self.out.push_str("<image x=\"");
        num(&mut self.out, image.origin.x);
        self.out.push_str("\" y=\"");
        num(&mut self.out, image.origin.y);
        self.out.push_str("\" width=\"");
        num(&mut self.out, image.size.x);
        self.out.push_str("\" height=\"");
        num(&mut self.out, image.size.y);
        self.out
            .push_str("\" preserveAspectRatio=\"none\" href=\"data:image/png;base64,");
        base64(&mut self.out, &png);
        self.out.push_str("\"/>\n</g>\n");
    }
}

/// A channel's linear gradient over a triangle: the line from `start` (where the
/// triangle's affine channel value is 0) to `end` (where it is 1), so the stops are the
/// shared black and full channel colour; `decimals` keeps the colour error from rounding
/// the end points below a tenth of a step.
struct ChannelGradient {
    start: DVec2,
    end: DVec2,
    decimals: u32,
}

/// The gradient reproducing the affine function with `values` at `points`; `None` when
/// the values differ by at most half a step (a flat fill of their mean is as exact).
fn channel_gradient(points: [Vec2; 3], values: [f32; 3]) -> Option<ChannelGradient> {
    let (min, max) = values
        .iter()
        .fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    if max - min <= 0.5 / 255.0 {
        return None;
    }
    let p = points.map(|p| p.as_dvec2());
    let v = values.map(|v| v.clamp(0.0, 1.0) as f64);
    // g · (p_i − p_0) = v_i − v_0 for i = 1, 2.
    let m = DMat2::from_cols(p[1] - p[0], p[2] - p[0]).transpose();
    if m.determinant().abs() < 1e-12 {
        return None;
    }
    let g = m.inverse() * DVec2::new(v[1] - v[0], v[2] - v[0]);
    let g2 = g.length_squared();
    if !(g2 > 0.0 && g2.is_finite()) {
        return None;
    }
    // Rounding a point by 0.5·10^−d changes the value by up to |g|·0.71·10^−d.
    let decimals = crate::math::log10_f64(g2.sqrt() * 0.71 * 255.0 / 0.1)
        .ceil()
        .clamp(1.0, 5.0) as u32;
    Some(ChannelGradient {
        start: p[0] - g * (v[0] / g2),
        end: p[0] + g * ((1.0 - v[0]) / g2),
        decimals,
    })
}

/// `#rr0000`, `#00gg00` or `#0000bb`.
fn channel_hex(out: &mut String, channel: usize, value: u8) {
    let mut bytes = [0u8; 3];
    bytes[channel] = value;
    let _ = write!(out, "#{:02x}{:02x}{:02x}", bytes[0], bytes[1], bytes[2]);
}

/// ` name="#rrggbb"`, with ` name-opacity` when not opaque.
fn paint(out: &mut String, name: &str, color: Color) {
    let _ = write!(
        out,
        " {name}=\"#{:02x}{:02x}{:02x}\"",
        color.r, color.g, color.b
    );
    if color.a != 255 {
        let _ = write!(out, " {name}-opacity=\"");
        num(out, color.a as f32 / 255.0);
        out.push('"');
    }
}

fn stroke_attributes(out: &mut String, stroke: &Stroke) {
    paint(out, "stroke", stroke.color);
    out.push_str(" stroke-width=\"");
    num(out, stroke.width);
    out.push_str("\" stroke-linejoin=\"round\"");
    if stroke.cap == LineCap::Round {
        out.push_str(" stroke-linecap=\"round\"");
    }
    if !stroke.dash.is_empty() {
        out.push_str(" stroke-dasharray=\"");
        for (i, &d) in stroke.dash.iter().enumerate() {
            if i > 0 {
                out.push(' ');
            }
            num(out, d);
        }
        out.push('"');
    }
}

/// A closed triangle as `Mx y x y x yz`.
fn triangle_data(out: &mut String, points: [Vec2; 3]) {
    for (i, p) in points.iter().enumerate() {
        out.push(if i == 0 { 'M' } else { ' ' });
        num(out, p.x);
        out.push(' ');
        num(out, p.y);
    }
    out.push('z');
}

/// SVG path data for `path`.
fn path_data(out: &mut String, path: &Path) {
    let point = |out: &mut String, p: Vec2| {
        num(out, p.x);
        out.push(' ');
        num(out, p.y);
    };
    for command in &path.commands {
        match *command {
            PathCommand::MoveTo(p) => {
                out.push('M');
                point(out, p);
            }
            PathCommand::LineTo(p) => {
                out.push('L');
                point(out, p);
            }
            PathCommand::QuadTo(c, p) => {
                out.push('Q');
                point(out, c);
                out.push(' ');
                point(out, p);
            }
            PathCommand::CubicTo(c1, c2, p) => {
                out.push('C');
                point(out, c1);
                out.push(' ');
                point(out, c2);
                out.push(' ');
                point(out, p);
            }
            PathCommand::Close => out.push('z'),
        }
    }
}

/// A number rounded to two decimals, without trailing zeros or a leading `0`
/// (`12`, `-3.5`, `.25`); non-finite values are written as `0`.
fn num(out: &mut String, value: f32) {
    num_with(out, value as f64, 2);
}

/// [`num`] with `decimals` decimals (at most 9).
fn num_with(out: &mut String, value: f64, decimals: u32) {
    let decimals = decimals.min(9);
    let unit = 10u64.pow(decimals);
    let value = if value.is_finite() { value } else { 0.0 };
    let scaled = (value * unit as f64).round();
    if scaled.is_nan() || scaled.abs() >= 9e18 {
        out.push('0');
        return;
    }
    let scaled = scaled as i64;
    if scaled < 0 {
        out.push('-');
    }
    let magnitude = scaled.unsigned_abs();
    let (whole, mut fraction) = (magnitude / unit, magnitude % unit);
    if whole != 0 || fraction == 0 {
        let _ = write!(out, "{whole}");
    }
    if fraction != 0 {
        let mut width = decimals as usize;
        while fraction % 10 == 0 {
            fraction /= 10;
            width -= 1;
        }
        let _ = write!(out, ".{fraction:0width$}");
    }
}

/// XML attribute escaping.
fn escape(out: &mut String, text: &str) {
    for ch in text.chars() {
        match ch {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            _ => out.push(ch),
        }
    }
}

/// Standard base64 with padding.
fn base64(out: &mut String, bytes: &[u8]) {
    const TABLE: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            chunk.get(1).copied().unwrap_or(0),
            chunk.get(2).copied().unwrap_or(0),
        ];
        let n = (b[0] as u32) << 16 | (b[1] as u32) << 8 | b[2] as u32;
        for i in 0..4 {
            if i <= chunk.len() {
                out.push(TABLE[(n >> (18 - 6 * i) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_short_and_stable() {
        let mut s = String::new();
        for v in [0.0, -0.001, 12.0, -3.5, 0.25, 1.005, 100.1, f32::NAN] {
            num(&mut s, v);
            s.push(',');
        }
        assert_eq!(s, "0,0,12,-3.5,.25,1,100.1,0,");
    }

    #[test]
    fn base64_matches_the_standard_alphabet() {
        let mut s = String::new();
        base64(&mut s, b"Man");
        s.push(' ');
        base64(&mut s, b"Ma");
        s.push(' ');
        base64(&mut s, b"M");
        assert_eq!(s, "TWFu TWE= TQ==");
    }

    #[test]
    fn channel_gradient_reproduces_the_affine_values() {
        let points = [
            Vec2::new(0.0, 0.0),
            Vec2::new(10.0, 0.0),
            Vec2::new(0.0, 10.0),
        ];
        let values = [0.2, 0.6, 0.4];
        let g = channel_gradient(points, values).expect("not flat");
        // The padded linear gradient from 0 at `start` to 1 at `end`, at each corner.
        let along = g.end - g.start;
        for (p, v) in points.iter().zip(values) {
            let s = (p.as_dvec2() - g.start).dot(along) / along.length_squared();
            assert!((s - v as f64).abs() < 1e-6, "{s} vs {v}");
        }
        assert_eq!(g.decimals, 2);
        assert!(channel_gradient(points, [0.5, 0.501, 0.5]).is_none());
    }
}
