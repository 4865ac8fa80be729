//! The SVG backend: the display list as an SVG document in canvas units.
//!
//! - Paths become `<path>` elements (non-zero fill, round joins, caps and dashes as in
//!   the PNG backend); text is its glyph outlines, with the string kept as `aria-label`,
//!   so the figure needs no font.
//! - Surfaces ([`SurfaceMode::Vector`]) become the triangles of [`vectorize`], back to
//!   front, inside a group clipped to the anti-aliased silhouette: an isolated group over
//!   black (see `Svg::open_backdrop`). A surface of flat triangles is one layer, a path
//!   per batch of equal colour ([`paint_batches`]). Any other surface is three channel
//!   layers: the red layer holds every triangle's red channel (a flat fill or a linear
//!   gradient that reproduces the triangle's affine colour exactly), the green and blue
//!   layers are combined with `mix-blend-mode:lighten`; since each layer holds one
//!   channel, `max` adds them.
//! - Surfaces show no seams in any renderer. Those that honour
//!   `shape-rendering="crispEdges"` (resvg, librsvg, Chromium) give each pixel to the
//!   triangle holding its centre, so abutting triangles leave no seam, and the clip gives
//!   the silhouette its smooth edge, as the PNG backend does. Inkscape (and what converts
//!   through it, such as LaTeX's `svg` package) anti-aliases every shape, which would let
//!   the background show along every edge: under the exact fills lies an underpaint, the
//!   same triangles stroked in their own paint (see `Svg::triangle_layer`).
//! - [`SurfaceMode::Image`] embeds the rasterized surface as a PNG `<image>`, clipped to
//!   the silhouette.
//! - [`SurfaceMode::Auto`] (the default) writes the all-vector document and keeps it when
//!   it is within its byte limit; once it passes the limit, it stops and writes the
//!   document with images instead.
//!
//! References (gradients to their base, the exact fills to their underpaint, images to
//! their data) are `xlink:href`, which SVG 1.1 consumers need (Inkscape 1.2 ignores SVG 2's
//! bare `href`) and SVG 2 ones still read.
//!
//! Output is deterministic: numbers are written with at most two decimals, ids count up.

use std::collections::HashMap;
use std::fmt::Write;
use std::ops::RangeInclusive;

use glam::{DMat2, DVec2, Vec2};

use super::vector::{
    SurfacePicture, VectorFigure, VectorSurface, VectorTriangle, surface_pictures,
};
use super::{SurfaceMode, VectorOptions};
use crate::display::{Color, DisplayList, LineCap, Path, PathCommand, Shape, Stroke};

/// The largest embedded image side, in pixels.
const MAX_IMAGE_SIDE: u32 = 16_384;

/// Stroke width of a vector surface's underpaint, in canvas units (see
/// `Svg::triangle_layer`): it reaches three quarters of a unit past every triangle edge,
/// which covers the pixels on an edge down to half a pixel per unit (at 1.0, Inkscape's
/// Gouraud p99 error at scale 0.5 was 3/255 instead of 1/255).
const UNDERPAINT_WIDTH: f32 = 1.5;

/// Writes `list` as an SVG document; one canvas unit is one SVG user unit.
pub fn encode(list: &DisplayList, options: &VectorOptions) -> String {
    encode_with_report(list, options).text
}

/// An SVG document and how its surfaces were drawn.
#[derive(Clone, Debug, PartialEq)]
pub struct Encoded {
    /// The document.
    pub text: String,
    /// With [`SurfaceMode::Auto`], whether the all-vector document was over its byte
    /// limit, so the surfaces became images instead. Writing it stops where it passes the
    /// limit, so how far over it would have been is not known.
    pub vector_over_limit: bool,
    /// Whether a surface is drawn as channel layers combined with `mix-blend-mode` (every
    /// vector surface but one of flat faces or toon bands, whose one layer comes out
    /// right without blending). Browsers, resvg, librsvg and Inkscape draw them exactly;
    /// tools that convert SVG into their own shapes (PowerPoint, Keynote, LibreOffice
    /// 7.4) drop the blend modes and show the blue layer alone.
    pub blend_modes: bool,
}

/// [`encode`], also saying whether [`SurfaceMode::Auto`] turned the surfaces into images
/// and whether the document relies on blend modes.
pub fn encode_with_report(list: &DisplayList, options: &VectorOptions) -> Encoded {
    encode_figure(&VectorFigure::new(list, options))
}

/// [`encode_with_report`] for a figure whose surfaces the PDF backend may share.
///
/// [`SurfaceMode::Auto`] writes the all-vector document until it passes `max_svg_bytes`
/// (surfaces after that point are not vectorized); only then does it write the document
/// with images.
pub fn encode_figure(figure: &VectorFigure) -> Encoded {
    let SurfaceMode::Auto { dpi, max_svg_bytes } = figure.options.surface else {
        if figure.options.surface == SurfaceMode::Vector {
            figure.vectorize_all();
        }
        return encode_document(figure, Surfaces::AsOptions, usize::MAX)
            .expect("a document without a limit is complete");
    };
    match encode_document(figure, Surfaces::Vector, max_svg_bytes) {
        Some(vector) => vector,
        None => Encoded {
            vector_over_limit: true,
            ..encode_document(figure, Surfaces::Image { dpi }, usize::MAX)
                .expect("a document without a limit is complete")
        },
    }
}

/// How [`encode_document`] draws surfaces.
#[derive(Clone, Copy)]
enum Surfaces {
    /// As the figure's options say ([`SurfaceMode::Auto`] counts as vector).
    AsOptions,
    /// As vector triangles.
    Vector,
    /// As images at `dpi`.
    Image { dpi: f32 },
}

/// The document with surfaces drawn as `surfaces` says; `None` when it is longer than
/// `limit` bytes (writing stops as soon as it is).
fn encode_document(figure: &VectorFigure, surfaces: Surfaces, limit: usize) -> Option<Encoded> {
    let list = figure.list;
    let image_dpi = match (surfaces, figure.options.surface) {
        (Surfaces::Image { dpi }, _) | (Surfaces::AsOptions, SurfaceMode::Image { dpi }) => {
            Some(dpi)
        }
        _ => None,
    };
    let mut svg = Svg {
        limit,
        ..Svg::default()
    };
    let (w, h) = (list.size.x, list.size.y);
    svg.out.push_str(
        r#"<svg xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink" width=""#,
    );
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
    // Images are rasterized and encoded beforehand, several at once where there are
    // threads; then written in order.
    let mut pictures = match image_dpi {
        Some(dpi) => surface_pictures(list, dpi, MAX_IMAGE_SIDE, |image| {
            super::png::encode_rgb(&image.rgb, image.width, image.height)
        }),
        None => Vec::new(),
    }
    .into_iter();
    for (index, shape) in list.shapes.iter().enumerate() {
        if svg.over_limit() {
            return None;
        }
        match shape {
            Shape::Surface(_) => match image_dpi {
                None => {
                    if let Some(vector) = figure.surface(index) {
                        svg.vector_surface(vector);
                    }
                }
                Some(_) => {
                    if let Some(picture) = pictures.next().flatten() {
                        svg.picture(&picture);
                    }
                }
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
    if svg.over_limit() {
        return None;
    }
    Some(Encoded {
        text: svg.out,
        vector_over_limit: false,
        blend_modes: svg.has_base_gradient,
    })
}

/// The document being written and its id counter.
#[derive(Default)]
struct Svg {
    out: String,
    /// The most bytes the document may have: writing stops once `out` is longer (its
    /// length only grows, so the finished document would be too).
    limit: usize,
    next_id: usize,
    /// Whether the three channel gradients (black to full red, green, blue, in user space)
    /// that all triangle gradients inherit from are defined: whether channel layers, and
    /// so blend modes, are used.
    has_base_gradient: bool,
}

impl Svg {
    /// Whether the document is already longer than its limit.
    fn over_limit(&self) -> bool {
        self.out.len() > self.limit
    }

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
        let points: Vec<[Vec2; 3]> = surface.triangles.iter().map(|t| t.points).collect();
        self.open_backdrop(&points);
        let flat: Option<Vec<Color>> = surface
            .triangles
            .iter()
            .map(VectorTriangle::flat_color)
            .collect();
        match flat {
            Some(colors) => {
                let paints: Vec<Paint> =
                    colors.iter().map(|c| Paint::Rgb([c.r, c.g, c.b])).collect();
                self.out.push_str("<g style=\"mix-blend-mode:lighten\">\n");
                self.triangle_layer(&points, &paints);
                self.out.push_str("</g>\n");
            }
            None => self.channel_layers(surface, &points),
        }
        self.out.push_str("</g>\n</g>\n");
    }

    /// Opens the isolated group of a vector surface, over a black rectangle that covers
    /// the skirt (so all of the clip). Its layers are combined with `mix-blend-mode:lighten`
    /// (all but the red channel layer), which over black is plain painting; a flat surface
    /// is one such layer, for Chromium's sake: Chromium applies a group's clip to each
    /// element in turn unless the group is composited as a layer, which an isolated group
    /// with a blended child is, and clipped one by one, the overlapping underpaint and
    /// fills would darken the anti-aliased rim. (A mask would avoid that too, but Inkscape
    /// turns masks into 96 dpi images when it writes a PDF.) Where blend modes are ignored,
    /// a flat surface still comes out right: its layer is opaque over the black.
    fn open_backdrop(&mut self, points: &[[Vec2; 3]]) {
        let (mut lo, mut hi) = (Vec2::splat(f32::INFINITY), Vec2::splat(f32::NEG_INFINITY));
        for t in points {
            for &p in t {
                lo = lo.min(p);
                hi = hi.max(p);
            }
        }
        let (lo, hi) = (lo.floor(), hi.ceil());
        self.out
            .push_str("<g shape-rendering=\"crispEdges\" style=\"isolation:isolate\">\n<rect x=\"");
        num(&mut self.out, lo.x);
        self.out.push_str("\" y=\"");
        num(&mut self.out, lo.y);
        self.out.push_str("\" width=\"");
        num(&mut self.out, hi.x - lo.x);
        self.out.push_str("\" height=\"");
        num(&mut self.out, hi.y - lo.y);
        self.out.push_str("\"/>\n");
    }

    /// Triangles with their paints (`paints[i]` for `points[i]`), in batches
    /// of one paint ([`paint_batches`]): first the underpaint, each batch filled and
    /// stroked [`UNDERPAINT_WIDTH`] wide (round joins) in its own paint, then, as a `<use>`
    /// of the same group with `stroke-width="0"`, the exact fills.
    ///
    /// A renderer that anti-aliases every shape covers a pixel on an edge between two
    /// triangles part by one and part by the other; the rest shows what lies below them.
    /// Without the underpaint that is the background, a seam along every edge (the blend
    /// of the two coverages is short by their product, up to a quarter of the pixel).
    /// With it, it is the colour of a triangle within three quarters of a unit: the same
    /// affine colour continued past its edge, or the flat colour of a neighbouring face.
    /// The stroke covers the pixels the exact fills leave partly uncovered, and the fill
    /// the rest (a stroke alone has an anti-aliased inner edge of its own). Pixels the
    /// exact fills cover completely show them alone, so in renderers honouring
    /// `crispEdges`, whose fills cover every pixel of the surface, nothing changes.
    fn triangle_layer(&mut self, points: &[[Vec2; 3]], paints: &[Paint]) {
        let id = self.id('u');
        self.out.push_str("<g stroke-width=\"");
        num(&mut self.out, UNDERPAINT_WIDTH);
        let _ = writeln!(self.out, "\" stroke-linejoin=\"round\"><g id=\"{id}\">");
        for batch in paint_batches(points, paints) {
            if self.over_limit() {
                return;
            }
            self.out.push_str("<path d=\"");
            for &i in &batch {
                triangle_data(&mut self.out, points[i]);
            }
            let paint = &paints[batch[0]];
            let _ = writeln!(self.out, "\" fill=\"{paint}\" stroke=\"{paint}\"/>");
        }
        let _ = writeln!(
            self.out,
            "</g></g>\n<use xlink:href=\"#{id}\" stroke-width=\"0\"/>"
        );
    }

    /// The three lighten-combined channel layers of a shaded surface.
    fn channel_layers(&mut self, surface: &VectorSurface, points: &[[Vec2; 3]]) {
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
        for channel in 0..3 {
            if self.over_limit() {
                return;
            }
            self.out.push_str(if channel == 0 {
                "<g>\n"
            } else {
                "<g style=\"mix-blend-mode:lighten\">\n"
            });
            let paints: Vec<Paint> = surface
                .triangles
                .iter()
                .map(|t| {
                    let values = t.colors.map(|c| c[channel]);
                    match channel_gradient(t.points, values) {
                        None => {
                            let mean = (values[0] + values[1] + values[2]) / 3.0;
                            let mut rgb = [0; 3];
                            rgb[channel] = (mean.clamp(0.0, 1.0) * 255.0).round() as u8;
                            Paint::Rgb(rgb)
                        }
                        Some(gradient) => {
                            let id = self.id('g');
                            self.channel_gradient_element(&id, channel, &gradient);
                            Paint::Gradient(id)
                        }
                    }
                })
                .collect();
            self.triangle_layer(points, &paints);
            self.out.push_str("</g>\n");
        }
    }

    /// A `<linearGradient>` inheriting the stops of `channel`'s base gradient.
    fn channel_gradient_element(&mut self, id: &str, channel: usize, gradient: &ChannelGradient) {
        let base = ["R", "G", "B"][channel];
        let d = gradient.decimals;
        let _ = write!(
            self.out,
            "<linearGradient id=\"{id}\" xlink:href=\"#{base}\" x1=\""
        );
        num_with(&mut self.out, gradient.start.x, d);
        self.out.push_str("\" y1=\"");
        num_with(&mut self.out, gradient.start.y, d);
        self.out.push_str("\" x2=\"");
        num_with(&mut self.out, gradient.end.x, d);
        self.out.push_str("\" y2=\"");
        num_with(&mut self.out, gradient.end.y, d);
        self.out.push_str("\"/>\n");
    }

    /// A surface as its image, clipped to its silhouette.
    fn picture(&mut self, picture: &SurfacePicture<Vec<u8>>) {
        self.open_clip(&picture.outline);
        self.out.push_str("<image x=\"");
        num(&mut self.out, picture.origin.x);
        self.out.push_str("\" y=\"");
        num(&mut self.out, picture.origin.y);
        self.out.push_str("\" width=\"");
        num(&mut self.out, picture.size.x);
        self.out.push_str("\" height=\"");
        num(&mut self.out, picture.size.y);
        self.out
            .push_str("\" preserveAspectRatio=\"none\" xlink:href=\"data:image/png;base64,");
        base64(&mut self.out, &picture.encoded);
        self.out.push_str("\"/>\n</g>\n");
    }
}

/// The paint of a triangle in a layer.
#[derive(Clone, Debug, PartialEq)]
enum Paint {
    /// A flat colour.
    Rgb([u8; 3]),
    /// A gradient of its own, by id.
    Gradient(String),
}

impl std::fmt::Display for Paint {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Paint::Rgb([r, g, b]) => write!(f, "#{r:02x}{g:02x}{b:02x}"),
            Paint::Gradient(id) => write!(f, "url(#{id})"),
        }
    }
}

/// Groups triangles (given in painting order) into batches of one paint, each batch
/// drawn as one path, batches in painting order. A triangle joins the latest batch of its
/// paint when no triangle in a later batch overlaps it, so moving it forward changes
/// nothing where triangles overlap; otherwise it starts a new batch.
///
/// Fewer, larger paths mean fewer edges that an anti-aliasing renderer draws as two
/// partial coverages: the two triangles of a flat quad, or all the triangles of a toon
/// band, become one shape with no edge inside.
fn paint_batches(points: &[[Vec2; 3]], paints: &[Paint]) -> Vec<Vec<usize>> {
    let grid = Grid::new(points);
    let mut cells: Vec<Vec<usize>> = vec![Vec::new(); grid.columns * grid.rows];
    // Triangles the grid does not hold (huge or not finite): checked against every other.
    let mut wide: Vec<usize> = Vec::new();
    let mut batches: Vec<Vec<usize>> = Vec::new();
    let mut batch_of = vec![0usize; points.len()];
    let mut latest: HashMap<[u8; 3], usize> = HashMap::new();
    for (i, t) in points.iter().enumerate() {
        let range = grid.cells(t);
        // Whether a triangle in a batch after `b` overlaps this one.
        let overlaps_after = |b: usize| {
            let later = |j: &usize| batch_of[*j] > b && overlap(t, &points[*j]);
            match &range {
                Some((xs, ys)) => {
                    ys.clone().any(|y| {
                        xs.clone()
                            .any(|x| cells[y * grid.columns + x].iter().any(later))
                    }) || wide.iter().any(later)
                }
                None => (0..i).any(|j| later(&j)),
            }
        };
        let joined = match &paints[i] {
            Paint::Rgb(rgb) => latest.get(rgb).copied().filter(|&b| !overlaps_after(b)),
            Paint::Gradient(_) => None,
        };
        let batch = joined.unwrap_or_else(|| {
            batches.push(Vec::new());
            batches.len() - 1
        });
        if let Paint::Rgb(rgb) = paints[i] {
            latest.insert(rgb, batch);
        }
        batches[batch].push(i);
        batch_of[i] = batch;
        match range {
            Some((xs, ys)) => {
                for y in ys {
                    for x in xs.clone() {
                        cells[y * grid.columns + x].push(i);
                    }
                }
            }
            None => wide.push(i),
        }
    }
    batches
}

/// A uniform grid over the triangles' bounds, for finding the ones a triangle may overlap.
struct Grid {
    origin: Vec2,
    cell: f32,
    columns: usize,
    rows: usize,
}

impl Grid {
    /// Triangles spanning more cells than this on a side are not placed in the grid.
    const MAX_SPAN: f32 = 64.0;

    /// Cells about as large as the mean triangle, at most a few per triangle, over the
    /// triangles within ±`FAR` units (the others are not placed in the grid).
    fn new(points: &[[Vec2; 3]]) -> Self {
        const FAR: f32 = 1e7;
        let (mut lo, mut hi) = (Vec2::splat(f32::INFINITY), Vec2::splat(f32::NEG_INFINITY));
        let (mut extent, mut count) = (0.0f64, 0usize);
        for t in points {
            let (a, b) = bounds(t);
            let e = (b - a).max_element();
            let near = a.cmpgt(Vec2::splat(-FAR)).all() && b.cmplt(Vec2::splat(FAR)).all();
            if near && e < FAR {
                lo = lo.min(a);
                hi = hi.max(b);
                extent += e as f64;
                count += 1;
            }
        }
        if count == 0 {
            return Self {
                origin: Vec2::ZERO,
                cell: 1.0,
                columns: 1,
                rows: 1,
            };
        }
        let size = hi - lo;
        let mut cell = ((extent / count as f64) as f32).max(1.0);
        while (size.x / cell + 1.0) * (size.y / cell + 1.0) > (4 * count + 16) as f32 {
            cell *= 2.0;
        }
        Self {
            origin: lo,
            cell,
            columns: (size.x / cell) as usize + 1,
            rows: (size.y / cell) as usize + 1,
        }
    }

    /// The columns and rows of the cells `t`'s bounds touch; `None` for a triangle that is
    /// not finite, lies outside the grid or spans more than [`Self::MAX_SPAN`] cells.
    fn cells(&self, t: &[Vec2; 3]) -> Option<(RangeInclusive<usize>, RangeInclusive<usize>)> {
        let (a, b) = bounds(t);
        let (a, b) = ((a - self.origin) / self.cell, (b - self.origin) / self.cell);
        let inside = a.cmpge(Vec2::ZERO).all()
            && b.x < self.columns as f32
            && b.y < self.rows as f32
            && (b - a).max_element() <= Self::MAX_SPAN;
        inside.then_some((a.x as usize..=b.x as usize, a.y as usize..=b.y as usize))
    }
}

/// The smallest and largest corner coordinates of `t`.
fn bounds(t: &[Vec2; 3]) -> (Vec2, Vec2) {
    (t[0].min(t[1]).min(t[2]), t[0].max(t[1]).max(t[2]))
}

/// Whether the interiors of two triangles overlap by more than a thousandth of a unit
/// (triangles that only share an edge or a corner do not). Conservative: `true` unless
/// one of the six edge normals separates them, and for non-finite corners.
fn overlap(a: &[Vec2; 3], b: &[Vec2; 3]) -> bool {
    const TOUCH: f64 = 1e-3;
    if !a.iter().chain(b).all(|p| p.is_finite()) {
        return true;
    }
    let (a, b) = (a.map(|p| p.as_dvec2()), b.map(|p| p.as_dvec2()));
    let separated = |edges: &[DVec2; 3], other: &[DVec2; 3]| {
        (0..3).any(|k| {
            let normal = (edges[(k + 1) % 3] - edges[k]).perp().normalize_or_zero();
            if normal == DVec2::ZERO {
                return false;
            }
            let span = |t: &[DVec2; 3]| {
                t.iter()
                    .map(|p| p.dot(normal))
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                        (lo.min(v), hi.max(v))
                    })
            };
            let ((lo, hi), (other_lo, other_hi)) = (span(edges), span(other));
            hi <= other_lo + TOUCH || other_hi <= lo + TOUCH
        })
    };
    !(separated(&a, &b) || separated(&b, &a))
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

/// [`num`] with `decimals` decimals (at most 9). Digits are written by hand: a figure's
/// SVG holds hundreds of thousands of numbers, and `write!` took a tenth of its time.
fn num_with(out: &mut String, value: f64, decimals: u32) {
    let decimals = decimals.min(9);
    let unit = 10u64.pow(decimals);
    let value = if value.is_finite() { value } else { 0.0 };
    let Some(scaled) = rounded(value * unit as f64) else {
        out.push('0');
        return;
    };
    if scaled < 0 {
        out.push('-');
    }
    let magnitude = scaled.unsigned_abs();
    let (whole, mut fraction) = (magnitude / unit, magnitude % unit);
    if whole != 0 || fraction == 0 {
        digits(out, whole, 1);
    }
    if fraction != 0 {
        let mut width = decimals as usize;
        while fraction % 10 == 0 {
            fraction /= 10;
            width -= 1;
        }
        out.push('.');
        digits(out, fraction, width);
    }
}

/// `x` rounded to the nearest integer, halves away from zero, as [`f64::round`] does
/// (a library call on the x86-64 baseline; truncation is one instruction, and the
/// fraction it leaves is exact); `None` from 9·10¹⁸ in magnitude on.
fn rounded(x: f64) -> Option<i64> {
    if x.is_nan() || x.abs() >= 9e18 {
        return None;
    }
    let whole = x as i64;
    let fraction = x - whole as f64;
    Some(whole + i64::from(fraction >= 0.5) - i64::from(fraction <= -0.5))
}

/// `n` in decimal, with leading zeros up to `width` digits (at most 20).
fn digits(out: &mut String, mut n: u64, width: usize) {
    let mut ascii = [b'0'; 20];
    let mut start = ascii.len();
    while n > 0 {
        start -= 1;
        ascii[start] = b'0' + (n % 10) as u8;
        n /= 10;
    }
    let start = start.min(ascii.len() - width.min(ascii.len()));
    for &digit in &ascii[start..] {
        out.push(char::from(digit));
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
    fn numbers_are_written_as_rounding_and_formatting_would() {
        // The formatter's definition: round the scaled value, then print its whole and
        // fractional parts, trimmed.
        fn reference(value: f64, decimals: u32) -> String {
            let unit = 10f64.powi(decimals as i32);
            let scaled = (value * unit).round();
            if !value.is_finite() || scaled.is_nan() || scaled.abs() >= 9e18 {
                return "0".into();
            }
            let text = format!("{:.*}", decimals as usize, scaled / unit);
            let text = if text.contains('.') {
                text.trim_end_matches('0').trim_end_matches('.')
            } else {
                &text
            };
            let text = text.replacen("0.", ".", usize::from(text.starts_with("0.")));
            let text = text.replacen("-0.", "-.", 1);
            if text == "-0" { "0".into() } else { text }
        }
        let mut rng = crate::lighting::random::Rng::new(3);
        let mut values = vec![
            0.5,
            -0.5,
            1.5,
            2.5,
            -2.5,
            0.125,
            1e15,
            -1e15,
            9.1e18,
            f64::INFINITY,
        ];
        for _ in 0..20_000 {
            // Values from 10⁻⁴ to 10⁸, with short and long fractions, of both signs.
            let r = rng.next();
            let magnitude = 10f64.powi((r % 13) as i32 - 4) * ((r >> 8) % 1000) as f64 / 1000.0;
            let quantum = [1.0, 0.5, 0.25, 0.01, 1e-3][(r >> 20) as usize % 5];
            let value = (magnitude / quantum).floor() * quantum;
            values.push(if r >> 63 == 1 { -value } else { value });
        }
        for &value in &values {
            for decimals in [0, 1, 2, 3, 6] {
                let mut ours = String::new();
                num_with(&mut ours, value, decimals);
                assert_eq!(ours, reference(value, decimals), "{value} at {decimals}");
            }
        }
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

    fn triangle(x: f32, y: f32, size: f32) -> [Vec2; 3] {
        [
            Vec2::new(x, y),
            Vec2::new(x + size, y),
            Vec2::new(x, y + size),
        ]
    }

    #[test]
    fn triangles_sharing_an_edge_or_corner_do_not_overlap() {
        let a = triangle(0.0, 0.0, 4.0);
        let across = [
            Vec2::new(4.0, 0.0),
            Vec2::new(4.0, 4.0),
            Vec2::new(0.0, 4.0),
        ];
        assert!(!overlap(&a, &across));
        assert!(!overlap(&a, &triangle(4.0, 0.0, 4.0)));
        assert!(overlap(&a, &triangle(1.0, 1.0, 4.0)));
        assert!(
            overlap(&a, &triangle(0.5, 0.5, 1.0)),
            "one inside the other"
        );
        let broken = [Vec2::new(f32::NAN, 0.0), Vec2::new(90.0, 0.0), Vec2::ZERO];
        assert!(
            overlap(&a, &broken),
            "non-finite corners overlap everything"
        );
    }

    #[test]
    fn batches_keep_the_order_of_overlapping_triangles() {
        let (red, blue) = (Paint::Rgb([255, 0, 0]), Paint::Rgb([0, 0, 255]));
        // The second red triangle clears the blue one, so it joins the first red batch.
        let points = [
            triangle(0.0, 0.0, 4.0),
            triangle(2.0, 2.0, 4.0),
            triangle(10.0, 0.0, 4.0),
        ];
        let paints = [red.clone(), blue, red];
        assert_eq!(paint_batches(&points, &paints), vec![vec![0, 2], vec![1]]);
        // Here it lies on the blue one and must be painted after it.
        let points = [points[0], points[1], triangle(3.0, 3.0, 4.0)];
        assert_eq!(
            paint_batches(&points, &paints),
            vec![vec![0], vec![1], vec![2]]
        );
        // A gradient is a paint of its own.
        let gradients = [0, 1].map(|_| Paint::Gradient("g".to_string()));
        let apart = [triangle(0.0, 0.0, 1.0), triangle(5.0, 0.0, 1.0)];
        assert_eq!(paint_batches(&apart, &gradients), vec![vec![0], vec![1]]);

        // Many small triangles in three paints: every overlapping pair of different
        // paints is drawn in its original order.
        let mut seed = 12345u32;
        let mut next = || {
            seed = seed.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            (seed >> 8) as f32 / (1u32 << 24) as f32
        };
        let points: Vec<[Vec2; 3]> = (0..600)
            .map(|_| triangle(next() * 60.0, next() * 60.0, 1.0 + next() * 6.0))
            .collect();
        let paints: Vec<Paint> = (0..600)
            .map(|i| Paint::Rgb([[255, 0, 0], [0, 255, 0], [0, 0, 255]][i % 3]))
            .collect();
        let batches = paint_batches(&points, &paints);
        assert!(batches.len() < 600, "some triangles share a batch");
        let mut batch_of = vec![usize::MAX; points.len()];
        for (b, batch) in batches.iter().enumerate() {
            for &i in batch {
                assert_eq!(batch_of[i], usize::MAX, "each triangle once");
                assert_eq!(paints[i], paints[batch[0]]);
                batch_of[i] = b;
            }
        }
        for i in 0..points.len() {
            for j in i + 1..points.len() {
                if paints[i] != paints[j] && overlap(&points[i], &points[j]) {
                    assert!(batch_of[i] < batch_of[j], "{i} must stay under {j}");
                }
            }
        }
    }
}
