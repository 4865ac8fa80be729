//! The PDF backend: the display list as a one-page PDF, one canvas unit per point.
//!
//! The content stream flips y once (`1 0 0 -1 0 h cm`), so everything is written in canvas
//! coordinates. Paths are filled (non-zero) and stroked with round joins, caps and dashes
//! as in the PNG backend; transparency uses ExtGState alpha. Text is its glyph outlines.
//! Surfaces ([`SurfaceMode::Vector`]) become one free-form Gouraud shading (Type 4) of
//! the triangles of [`vectorize`], back to front, painted with `sh` inside a clip to the
//! silhouette; flat triangles are Type 4 triangles with three equal colours, so a surface
//! is one seamless mesh in every viewer. [`SurfaceMode::Image`] paints the rasterized
//! surface as an image XObject under the same clip. All streams are Flate-compressed.
//!
//! Output is deterministic: no dates or ids, resources are numbered in painting order.

use std::collections::BTreeMap;

use glam::Vec2;
use pdf_writer::types::{LineCapStyle, LineJoinStyle};
use pdf_writer::writers::StreamShadingType;
use pdf_writer::{Content, Filter, Finish, Name, Pdf, Rect, Ref};

use super::vector::{SurfacePicture, VectorFigure, VectorSurface, surface_pictures};
use super::{SurfaceMode, VectorOptions};
use crate::display::{Color, DisplayList, LineCap, Path, PathCommand, Shape};

/// The largest embedded image side, in pixels.
const MAX_IMAGE_SIDE: u32 = 16_384;

/// Writes `list` as a PDF document; one canvas unit is one point.
pub fn encode(list: &DisplayList, options: &VectorOptions) -> Vec<u8> {
    encode_figure(&VectorFigure::new(list, options))
}

/// [`encode`] for a figure whose surfaces the SVG backend may share.
pub fn encode_figure(figure: &VectorFigure) -> Vec<u8> {
    let (list, options) = (figure.list, &figure.options);
    if matches!(
        options.surface,
        SurfaceMode::Vector | SurfaceMode::Auto { .. }
    ) {
        figure.vectorize_all();
    }
    let (w, h) = (finite(list.size.x), finite(list.size.y));
    let mut doc = Document {
        pdf: Pdf::new(),
        content: Content::new(),
        next_ref: 5,
        shadings: Vec::new(),
        images: Vec::new(),
        states: BTreeMap::new(),
    };
    doc.content.transform([1.0, 0.0, 0.0, -1.0, 0.0, h]);
    doc.content.set_line_join(LineJoinStyle::RoundJoin);
    if let Some(background) = list.background {
        doc.with_alpha(background.a, 255, |c| {
            set_fill(c, background);
            c.rect(0.0, 0.0, w, h);
            c.fill_nonzero();
        });
    }
    // Images are rasterized and compressed beforehand, several at once where there are
    // threads; then written in order.
    let mut pictures = match options.surface {
        SurfaceMode::Image { dpi } => surface_pictures(list, dpi, MAX_IMAGE_SIDE, |image| {
            Some(compress(&image.rgb))
        }),
        SurfaceMode::Vector | SurfaceMode::Auto { .. } => Vec::new(),
    }
    .into_iter();
    for (index, shape) in list.shapes.iter().enumerate() {
        match shape {
            Shape::Surface(_) => match options.surface {
                SurfaceMode::Vector | SurfaceMode::Auto { .. } => {
                    if let Some(vector) = figure.surface(index) {
                        doc.vector_surface(vector);
                    }
                }
                SurfaceMode::Image { .. } => {
                    if let Some(picture) = pictures.next().flatten() {
                        doc.picture(picture);
                    }
                }
            },
            Shape::Path(p) => {
                if p.path.is_empty() || (p.fill.is_none() && p.stroke.is_none()) {
                    continue;
                }
                let fill_alpha = p.fill.map_or(255, |c| c.a);
                let stroke_alpha = p.stroke.as_ref().map_or(255, |s| s.color.a);
                doc.with_alpha(fill_alpha, stroke_alpha, |c| {
                    if let Some(fill) = p.fill {
                        set_fill(c, fill);
                    }
                    if let Some(stroke) = &p.stroke {
                        c.set_stroke_rgb(
                            stroke.color.r as f32 / 255.0,
                            stroke.color.g as f32 / 255.0,
                            stroke.color.b as f32 / 255.0,
                        );
                        c.set_line_width(stroke.width);
                        c.set_line_cap(match stroke.cap {
                            LineCap::Butt => LineCapStyle::ButtCap,
                            LineCap::Round => LineCapStyle::RoundCap,
                        });
                        c.set_dash_pattern(stroke.dash.iter().copied(), 0.0);
                    }
                    path_ops(c, &p.path);
                    match (p.fill.is_some(), p.stroke.is_some()) {
                        (true, true) => c.fill_nonzero_and_stroke(),
                        (true, false) => c.fill_nonzero(),
                        _ => c.stroke(),
                    };
                });
            }
            Shape::Text(t) => {
                if t.outline.is_empty() {
                    continue;
                }
                doc.with_alpha(t.color.a, 255, |c| {
                    set_fill(c, t.color);
                    path_ops(c, &t.outline);
                    c.fill_nonzero();
                });
            }
        }
    }
    doc.finish(w, h)
}

/// The document under construction: the content stream and the resources it uses.
struct Document {
    pdf: Pdf,
    content: Content,
    next_ref: i32,
    /// Shading streams (already compressed) with their dictionaries' values.
    shadings: Vec<(Ref, ShadingData)>,
    /// Images: reference, width, height, compressed RGB samples.
    images: Vec<(Ref, u32, u32, Vec<u8>)>,
    /// Graphics states by (fill alpha, stroke alpha).
    states: BTreeMap<(u8, u8), (Ref, String)>,
}

/// A compressed Type 4 stream and its coordinate range.
struct ShadingData {
    stream: Vec<u8>,
    decode: [f32; 4],
}

impl Document {
    fn alloc(&mut self) -> Ref {
        let r = Ref::new(self.next_ref);
        self.next_ref += 1;
        r
    }

    /// Runs `draw` with the given alphas in effect (inside `q … Q` when not opaque).
    fn with_alpha(&mut self, fill: u8, stroke: u8, draw: impl FnOnce(&mut Content)) {
        if fill == 255 && stroke == 255 {
            draw(&mut self.content);
            return;
        }
        let name = match self.states.get(&(fill, stroke)) {
            Some((_, name)) => name.clone(),
            None => {
                let r = self.alloc();
                let name = format!("G{}", self.states.len());
                self.states.insert((fill, stroke), (r, name.clone()));
                name
            }
        };
        self.content.save_state();
        self.content.set_parameters(Name(name.as_bytes()));
        draw(&mut self.content);
        self.content.restore_state();
    }

    fn vector_surface(&mut self, surface: &VectorSurface) {
        if surface.triangles.is_empty() || surface.outline.is_empty() {
            return;
        }
        let (mut lo, mut hi) = (Vec2::splat(f32::INFINITY), Vec2::splat(f32::NEG_INFINITY));
        for t in &surface.triangles {
            for p in t.points {
                lo = lo.min(p);
                hi = hi.max(p);
            }
        }
        let span = (hi - lo).max(Vec2::splat(1e-3));
        let quantize = |v: f32, lo: f32, span: f32| {
            (((v - lo) / span).clamp(0.0, 1.0) * 65535.0).round() as u16
        };
        let mut data = Vec::with_capacity(surface.triangles.len() * 3 * 11);
        for t in &surface.triangles {
            for (p, c) in t.points.iter().zip(t.colors) {
                data.push(0u8);
                data.extend_from_slice(&quantize(p.x, lo.x, span.x).to_be_bytes());
                data.extend_from_slice(&quantize(p.y, lo.y, span.y).to_be_bytes());
                for v in c.to_array() {
                    let q = (v.clamp(0.0, 1.0) * 255.0).round() as u8;
                    data.push(q);
                }
            }
        }
        let r = self.alloc();
        let name = format!("S{}", self.shadings.len());
        self.shadings.push((
            r,
            ShadingData {
                stream: compress(&data),
                decode: [lo.x, lo.x + span.x, lo.y, lo.y + span.y],
            },
        ));
        self.content.save_state();
        path_ops(&mut self.content, &surface.outline);
        self.content.clip_nonzero();
        self.content.end_path();
        self.content.shading(Name(name.as_bytes()));
        self.content.restore_state();
    }

    /// A surface as its image, clipped to its silhouette.
    fn picture(&mut self, picture: SurfacePicture<Vec<u8>>) {
        let r = self.alloc();
        let name = format!("I{}", self.images.len());
        let (origin, size) = (picture.origin, picture.size);
        self.images
            .push((r, picture.width, picture.height, picture.encoded));
        self.content.save_state();
        path_ops(&mut self.content, &picture.outline);
        self.content.clip_nonzero();
        self.content.end_path();
        self.content
            .transform([size.x, 0.0, 0.0, -size.y, origin.x, origin.y + size.y]);
        self.content.x_object(Name(name.as_bytes()));
        self.content.restore_state();
    }

    fn finish(mut self, w: f32, h: f32) -> Vec<u8> {
        let (catalog, tree, page, contents) = (Ref::new(1), Ref::new(2), Ref::new(3), Ref::new(4));
        self.pdf.catalog(catalog).pages(tree);
        self.pdf.pages(tree).kids([page]).count(1);
        {
            let mut p = self.pdf.page(page);
            p.parent(tree)
                .media_box(Rect::new(0.0, 0.0, w, h))
                .contents(contents);
            let mut resources = p.resources();
            if !self.shadings.is_empty() {
                let mut dict = resources.shadings();
                for (i, (r, _)) in self.shadings.iter().enumerate() {
                    dict.pair(Name(format!("S{i}").as_bytes()), *r);
                }
            }
            if !self.images.is_empty() {
                let mut dict = resources.x_objects();
                for (i, (r, ..)) in self.images.iter().enumerate() {
                    dict.pair(Name(format!("I{i}").as_bytes()), *r);
                }
            }
            if !self.states.is_empty() {
                let mut dict = resources.ext_g_states();
                for (r, name) in self.states.values() {
                    dict.pair(Name(name.as_bytes()), *r);
                }
            }
        }
        let content = compress(&self.content.finish());
        self.pdf
            .stream(contents, &content)
            .filter(Filter::FlateDecode);
        for (r, data) in &self.shadings {
            let mut s = self.pdf.stream_shading(*r, &data.stream);
            s.filter(Filter::FlateDecode);
            s.shading_type(StreamShadingType::FreeformGouraud);
            s.color_space().device_rgb();
            s.bits_per_coordinate(16)
                .bits_per_component(8)
                .bits_per_flag(8);
            let [x0, x1, y0, y1] = data.decode;
            s.decode([x0, x1, y0, y1, 0.0, 1.0, 0.0, 1.0, 0.0, 1.0]);
            s.finish();
        }
        for (r, width, height, samples) in &self.images {
            let mut image = self.pdf.image_xobject(*r, samples);
            image.filter(Filter::FlateDecode);
            image.width(*width as i32).height(*height as i32);
            image.color_space().device_rgb();
            image.bits_per_component(8);
            image.finish();
        }
        for (&(fill, stroke), (r, _)) in &self.states {
            self.pdf
                .ext_graphics(*r)
                .non_stroking_alpha(fill as f32 / 255.0)
                .stroking_alpha(stroke as f32 / 255.0);
        }
        self.pdf.finish()
    }
}

fn finite(v: f32) -> f32 {
    if v.is_finite() { v } else { 0.0 }
}

fn set_fill(content: &mut Content, color: Color) {
    content.set_fill_rgb(
        color.r as f32 / 255.0,
        color.g as f32 / 255.0,
        color.b as f32 / 255.0,
    );
}

/// Appends `path` as path construction operators (quadratics raised to cubics).
fn path_ops(content: &mut Content, path: &Path) {
    let mut current = Vec2::ZERO;
    let mut start = Vec2::ZERO;
    for command in &path.commands {
        match *command {
            PathCommand::MoveTo(p) => {
                content.move_to(p.x, p.y);
                (current, start) = (p, p);
            }
            PathCommand::LineTo(p) => {
                content.line_to(p.x, p.y);
                current = p;
            }
            PathCommand::QuadTo(c, p) => {
                let c1 = current + (c - current) * (2.0 / 3.0);
                let c2 = p + (c - p) * (2.0 / 3.0);
                content.cubic_to(c1.x, c1.y, c2.x, c2.y, p.x, p.y);
                current = p;
            }
            PathCommand::CubicTo(c1, c2, p) => {
                content.cubic_to(c1.x, c1.y, c2.x, c2.y, p.x, p.y);
                current = p;
            }
            PathCommand::Close => {
                content.close_path();
                current = start;
            }
        }
    }
}

/// zlib (Flate) compression at level 5 through zlib-rs: the figure set's PDFs are as
/// large as at level 6 (6 parts in 100 000 larger) and 0.3 % larger than at level 9, and
/// level 5 takes a tenth less of the PDFs' time than 6 (BENCHMARKS.md).
fn compress(data: &[u8]) -> Vec<u8> {
    use std::io::Write as _;
    let mut encoder = flate2::write::ZlibEncoder::new(
        Vec::with_capacity(data.len() / 2),
        flate2::Compression::new(5),
    );
    encoder
        .write_all(data)
        .and_then(|()| encoder.finish())
        .expect("writing to a Vec cannot fail")
}
