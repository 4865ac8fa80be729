//! The raster backend: tiny-skia draws the display list into a pixmap, and encodes PNG.
//!
//! Surfaces are rasterized by [`crate::raster`] (exact, seam-free interiors) into a scratch
//! pixmap the size of their bounding box, which is then painted through the surface's
//! anti-aliased silhouette path as a pattern: interior pixels keep their exact values and
//! only the outline is blended. Edges where one part of a surface passes in front of
//! another, inside the outline, are anti-aliased by the rasterizer itself.

use tiny_skia::{
    FillRule, IntSize, LineCap as SkiaCap, LineJoin, Paint, PathBuilder, Pattern, Pixmap,
    SpreadMode, StrokeDash, Transform,
};

use crate::display::{Color, DisplayList, LineCap, Path, PathCommand, Shape, Stroke, Surface};
use crate::raster::{PixelRect, RasterImage, RasterJob, Rasterizer, covered_region};

/// The largest image side this backend draws, in pixels.
pub const MAX_SIDE: u32 = 16_384;
/// The largest image this backend draws, in pixels (8192², about 0.8 GB of buffers).
pub const MAX_PIXELS: f32 = 8192.0 * 8192.0;

/// Draws `list` at `scale` pixels per canvas unit. `None` when the image would be empty
/// or larger than [`MAX_SIDE`] on a side or [`MAX_PIXELS`] in all (the diagram resolver
/// rejects absurd canvases first; large scales are the caller's to refuse).
pub fn render(list: &DisplayList, scale: f32) -> Option<Pixmap> {
    render_with_threads(list, scale, default_threads())
}

/// [`render`] with surfaces rasterized on `threads` threads (at least one; ignored on the
/// web). The pixels are the same for every thread count.
pub fn render_with_threads(list: &DisplayList, scale: f32, threads: usize) -> Option<Pixmap> {
    let width = (list.size.x * scale).round();
    let height = (list.size.y * scale).round();
    if !(1.0..=MAX_SIDE as f32).contains(&width)
        || !(1.0..=MAX_SIDE as f32).contains(&height)
        || width * height > MAX_PIXELS
    {
        return None;
    }
    let mut pixmap = Pixmap::new(width as u32, height as u32)?;
    if let Some(background) = list.background {
        pixmap.fill(color(background));
    }
    let transform = Transform::from_scale(scale, scale);
    for shape in &list.shapes {
        match shape {
            Shape::Surface(surface) => draw_surface(&mut pixmap, surface, scale, threads),
            Shape::Path(p) => {
                if let Some(fill) = p.fill {
                    fill_path(&mut pixmap, &p.path, fill, transform);
                }
                if let Some(stroke) = &p.stroke {
                    stroke_path(&mut pixmap, &p.path, stroke, transform);
                }
            }
            Shape::Text(t) => fill_path(&mut pixmap, &t.outline, t.color, transform),
        }
    }
    Some(pixmap)
}

/// The zlib level of PNG images (figures, and images in SVGs). Measured on the figure
/// set (BENCHMARKS.md): zlib-rs at the default level 6 deflates about twice as fast as
/// miniz_oxide at 6, for files 4 % smaller; level 4 takes half the instructions of 6 again,
/// for files about 10 % larger than 6 (fdeflate, the png crate's `Fast`, is faster still
/// but its files are half as large again).
const DEFLATE_LEVEL: u8 = 4;

/// Draws `list` and encodes it as PNG bytes.
pub fn encode(list: &DisplayList, scale: f32) -> Option<Vec<u8>> {
    encode_pixmap(&render(list, scale)?)
}

/// `pixmap` as PNG bytes: opaque images as RGB, others as RGBA (not premultiplied).
pub fn encode_pixmap(pixmap: &Pixmap) -> Option<Vec<u8>> {
    let (width, height) = (pixmap.width(), pixmap.height());
    if pixmap.pixels().iter().all(|p| p.alpha() == 255) {
        let rgb: Vec<u8> = pixmap
            .data()
            .chunks_exact(4)
            .flat_map(|p| [p[0], p[1], p[2]])
            .collect();
        encode_image(&rgb, width, height, png::ColorType::Rgb)
    } else {
        let rgba = pixmap.clone().take_demultiplied();
        encode_image(&rgba, width, height, png::ColorType::Rgba)
    }
}

/// Opaque `width × height` RGB pixels, row by row, as PNG bytes.
pub fn encode_rgb(rgb: &[u8], width: u32, height: u32) -> Option<Vec<u8>> {
    encode_image(rgb, width, height, png::ColorType::Rgb)
}

/// PNG bytes: adaptive row filters, then zlib at [`DEFLATE_LEVEL`] through zlib-rs.
fn encode_image(data: &[u8], width: u32, height: u32, color: png::ColorType) -> Option<Vec<u8>> {
    let mut out = Vec::new();
    let mut encoder = png::Encoder::new(&mut out, width, height);
    encoder.set_color(color);
    encoder.set_depth(png::BitDepth::Eight);
    encoder.set_deflate_compression(png::DeflateCompression::Level(DEFLATE_LEVEL));
    let mut writer = encoder.write_header().ok()?;
    writer.write_image_data(data).ok()?;
    writer.finish().ok()?;
    Some(out)
}

fn draw_surface(pixmap: &mut Pixmap, surface: &Surface, scale: f32, threads: usize) {
    let canvas = PixelRect::image(pixmap.width(), pixmap.height());
    let Some(covered) = covered_region(surface, canvas.width(), canvas.height(), scale) else {
        return;
    };
    // Only the surface's bounding box is rasterized, with a margin for the dilated ring
    // and the anti-aliased silhouette (which lies inside the box, up to snapping).
    let region = covered.expand(2, canvas);
    let mut image = rasterize_in_parallel(surface, scale, region, threads);
    image.dilate();
    let mut data = image.pixels.into_flattened();
    for alpha in data.iter_mut().skip(3).step_by(4) {
        *alpha = 255;
    }
    let Some(size) = IntSize::from_wh(region.width(), region.height()) else {
        return;
    };
    let Some(scratch) = Pixmap::from_vec(data, size) else {
        return;
    };
    let Some(outline) = to_skia_path(&surface.outline())
        .and_then(|p| p.transform(Transform::from_scale(scale, scale)))
    else {
        return;
    };
    let pattern = Pattern::new(
        scratch.as_ref(),
        SpreadMode::Pad,
        tiny_skia::FilterQuality::Nearest,
        1.0,
        Transform::from_translate(region.x0 as f32, region.y0 as f32),
    );
    let paint = Paint {
        shader: pattern,
        anti_alias: true,
        ..Paint::default()
    };
    pixmap.fill_path(
        &outline,
        &paint,
        FillRule::Winding,
        Transform::identity(),
        None,
    );
}

/// Rasterizes `region` of `surface` with `threads` threads (the rasterizer's jobs: strips
/// of rows dealt out in turn). Every thread count gives the same pixels.
fn rasterize_in_parallel(
    surface: &Surface,
    scale: f32,
    region: PixelRect,
    threads: usize,
) -> RasterImage {
    let mut pixels = vec![[0; 4]; region.width() as usize * region.height() as usize];
    let mut rasterizer = Rasterizer::new();
    let mut jobs = rasterizer.jobs(surface, scale, region, &mut pixels, threads);
    let first = jobs.remove(0);
    run_jobs(first, jobs);
    RasterImage {
        width: region.width(),
        height: region.height(),
        pixels,
    }
}

/// Runs `first` on this thread and each of `others` on a thread of its own.
#[cfg(not(target_arch = "wasm32"))]
fn run_jobs(first: RasterJob, others: Vec<RasterJob>) {
    std::thread::scope(|scope| {
        for job in others {
            scope.spawn(move || job.run());
        }
        first.run();
    });
}

/// On the web there are no threads: one after the other.
#[cfg(target_arch = "wasm32")]
fn run_jobs(first: RasterJob, others: Vec<RasterJob>) {
    first.run();
    for job in others {
        job.run();
    }
}

/// The threads [`render`] rasterizes surfaces with: one per core (at most 16); 1 on the
/// web.
pub fn default_threads() -> usize {
    #[cfg(target_arch = "wasm32")]
    return 1;
    #[cfg(not(target_arch = "wasm32"))]
    std::thread::available_parallelism().map_or(1, |n| n.get().min(16))
}

fn color(c: Color) -> tiny_skia::Color {
    tiny_skia::Color::from_rgba8(c.r, c.g, c.b, c.a)
}

fn solid(c: Color) -> Paint<'static> {
    let mut paint = Paint::default();
    paint.set_color(color(c));
    paint.anti_alias = true;
    paint
}

fn fill_path(pixmap: &mut Pixmap, path: &Path, fill: Color, transform: Transform) {
    if let Some(p) = to_skia_path(path) {
        pixmap.fill_path(&p, &solid(fill), FillRule::Winding, transform, None);
    }
}

fn stroke_path(pixmap: &mut Pixmap, path: &Path, stroke: &Stroke, transform: Transform) {
    let Some(p) = to_skia_path(path) else { return };
    let skia_stroke = tiny_skia::Stroke {
        width: stroke.width,
        line_cap: match stroke.cap {
            LineCap::Butt => SkiaCap::Butt,
            LineCap::Round => SkiaCap::Round,
        },
        line_join: LineJoin::Round,
        dash: if stroke.dash.is_empty() {
            None
        } else {
            StrokeDash::new(stroke.dash.clone(), 0.0)
        },
        ..tiny_skia::Stroke::default()
    };
    pixmap.stroke_path(&p, &solid(stroke.color), &skia_stroke, transform, None);
}

/// Converts a display path; `None` for an empty or degenerate path.
fn to_skia_path(path: &Path) -> Option<tiny_skia::Path> {
    let mut builder = PathBuilder::new();
    for command in &path.commands {
        match *command {
            PathCommand::MoveTo(p) => builder.move_to(p.x, p.y),
            PathCommand::LineTo(p) => builder.line_to(p.x, p.y),
            PathCommand::QuadTo(c, p) => builder.quad_to(c.x, c.y, p.x, p.y),
            PathCommand::CubicTo(c1, c2, p) => builder.cubic_to(c1.x, c1.y, c2.x, c2.y, p.x, p.y),
            PathCommand::Close => builder.close(),
        }
    }
    builder.finish()
}
