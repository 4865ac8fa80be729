//! The raster backend: tiny-skia draws the display list into a pixmap, and encodes PNG.
//!
//! Surfaces are rasterized by [`crate::raster`] (exact, seam-free interiors) over their
//! bounding box, then composited, strip by strip as they are rasterized, through the
//! anti-aliased coverage of the surface's silhouette (a tiny-skia mask): interior pixels
//! keep their exact values and only the outline is blended. Edges where one part of a
//! surface passes in front of another, inside the outline, are anti-aliased by the
//! rasterizer itself. A list of several surfaces of similar size (a sheet's panels) has
//! them rasterized side by side instead, one surface per thread at a time (the last ones
//! shared), and each composited whole in its place.

use std::ops::Range;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Mutex, OnceLock, PoisonError};

use tiny_skia::{
    FillRule, IntSize, LineCap as SkiaCap, LineJoin, Mask, Paint, PathBuilder, Pixmap, StrokeDash,
    Transform,
};

use crate::display::{Color, DisplayList, LineCap, Path, PathCommand, Shape, Stroke, Surface};
use crate::raster::{
    FinishedStrip, PixelRect, RasterJob, Rasterizer, covered_neighbour, covered_region,
    covered_region_with, strips,
};
use crate::workers::{Workers, lock, one_job_each};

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
    let mut renderer = Renderer::new();
    let drawn = run_frame(threads, || renderer.draw(list, scale, threads).is_some());
    if drawn { renderer.into_pixmap() } else { None }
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

/// Draws display lists frame after frame into a pixmap it keeps, along with the other
/// buffers (the rasterizer's, each surface's pixels and its silhouette coverage), so that
/// drawing again at the same size allocates nothing. Hold one per thread of control that
/// draws repeatedly (the app's renderer, a benchmark loop).
#[derive(Clone, Debug, Default)]
pub struct Renderer {
    pixmap: Option<Pixmap>,
    rasterizer: Rasterizer,
    /// A surface's pixels over its covered region, where [`StripCompositor`] keeps them.
    pixels: Vec<[u8; 4]>,
    /// The anti-aliased coverage of a surface's silhouette over the same region.
    coverage: Vec<u8>,
    /// One per surface of the list when its surfaces are drawn side by side
    /// ([`Renderer::draw_side_by_side`]).
    side_by_side: Vec<SurfaceImage>,
}

impl Renderer {
    /// A renderer with no buffers yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// Draws `list` as [`render_with_threads`] does into this renderer's pixmap, and
    /// returns it; `None` when the image would be empty or too large.
    pub fn draw(&mut self, list: &DisplayList, scale: f32, threads: usize) -> Option<&Pixmap> {
        let width = (list.size.x * scale).round();
        let height = (list.size.y * scale).round();
        if !(1.0..=MAX_SIDE as f32).contains(&width)
            || !(1.0..=MAX_SIDE as f32).contains(&height)
            || width * height > MAX_PIXELS
        {
            return None;
        }
        let (width, height) = (width as u32, height as u32);
        let mut pixmap = match self.pixmap.take() {
            Some(p) if p.width() == width && p.height() == height => p,
            _ => Pixmap::new(width, height)?,
        };
        let target = Target {
            pixmap: &mut pixmap,
            scale,
            threads,
            background: list.background.map_or(tiny_skia::Color::TRANSPARENT, color),
        };
        if self.side_by_side(list, threads) {
            self.draw_side_by_side(list, target);
        } else {
            self.draw_in_order(list, target);
        }
        Some(self.pixmap.insert(pixmap))
    }

    /// Draws the shapes of `list` one after the other, each surface split among the
    /// target's threads ([`Renderer::draw_surface`]).
    fn draw_in_order(&mut self, list: &DisplayList, target: Target) {
        let Target { pixmap, scale, .. } = target;
        let (threads, background) = (target.threads, target.background);
        // The background is filled before the first shape is drawn; when that is a surface,
        // while other threads rasterize it (the fill is memory-bound, the raster is not).
        let mut background = Some(background);
        let transform = Transform::from_scale(scale, scale);
        for shape in &list.shapes {
            match shape {
                Shape::Surface(surface) => {
                    background = self.draw_surface(pixmap, surface, scale, threads, background);
                }
                other => {
                    if let Some(background) = background.take() {
                        fill(pixmap, background, threads);
                    }
                    paint(pixmap, other, transform);
                }
            }
        }
        if let Some(background) = background {
            fill(pixmap, background, threads);
        }
    }

    /// The pixmap of the last [`Renderer::draw`], taken out of the renderer.
    pub fn into_pixmap(self) -> Option<Pixmap> {
        self.pixmap
    }

    /// Rasterizes the surface over its covered region and composites it through the
    /// anti-aliased coverage of its silhouette: interior pixels keep their exact values,
    /// and only the outline is blended. Fills the pixmap with `background` first, if
    /// given and the surface covers a pixel; returns the background still to be filled.
    ///
    /// The coverage is found on this thread while other threads rasterize, and each strip
    /// is composited by the job that rasterized it ([`StripCompositor`]).
    fn draw_surface(
        &mut self,
        pixmap: &mut Pixmap,
        surface: &Surface,
        scale: f32,
        threads: usize,
        background: Option<tiny_skia::Color>,
    ) -> Option<tiny_skia::Color> {
        let canvas = PixelRect::image(pixmap.width(), pixmap.height());
        // With a margin for the anti-aliased silhouette (which lies inside the box, up to
        // snapping) and the neighbours its edge pixels take their colour from.
        let workers = Threads(threads);
        let covered =
            covered_region_with(surface, canvas.width(), canvas.height(), scale, &workers);
        let Some(region) = covered.map(|covered| covered.expand(2, canvas)) else {
            return background;
        };
        let (width, rows) = (region.width() as usize, region.height() as usize);
        let count = width * rows;
        let Self {
            rasterizer,
            pixels,
            coverage,
            ..
        } = self;
        // Only the kept rows are written: no need to clear.
        pixels.resize(count, [0; 4]);
        let parts = worth_splitting(threads, count, RASTER_PIXELS_PER_THREAD);
        let background = background.map(premultiplied);
        let stride = pixmap.width() as usize;
        let (above, rest) = pixmap
            .data_mut()
            .split_at_mut(region.y0 as usize * stride * 4);
        let (middle, below) = rest.split_at_mut(rows * stride * 4);
        let strips: Vec<Range<usize>> = strips(region, parts).collect();
        let targets = split_rows(middle, stride * 4, &strips)
            .into_iter()
            .zip(split_rows(pixels, width, &strips))
            .collect();
        let compositor = StripCompositor {
            x0: region.x0 as usize,
            width,
            rows,
            stride,
            background,
            coverage: OnceLock::new(),
            waiting: Mutex::new(Vec::new()),
        };
        let composite_strip =
            |strip: FinishedStrip, target: StripTarget| compositor.strip(strip, target);
        let finish = &composite_strip;
        let raster_workers = Threads(parts);
        let mut jobs = rasterizer.jobs(surface, scale, region, targets, finish, &raster_workers);
        let first = jobs.remove(0);
        let mask = std::mem::take(coverage);
        // The background outside the region's rows, the silhouette and its coverage are
        // done on this thread while the others rasterize. (Without an outline nothing is
        // composited.)
        run_jobs(first, jobs, || {
            if let Some(background) = background {
                for rows in [above, below] {
                    bytemuck::cast_slice_mut::<u8, [u8; 4]>(rows).fill(background);
                }
            }
            compositor.set_coverage(silhouette_coverage(surface, scale, region, mask));
        });
        *coverage = compositor.finish(&strips, middle, pixels);
        None
    }

    /// Whether to draw `list` with [`Renderer::draw_side_by_side`]: on several threads, when
    /// it has several surfaces and none holds most of their triangles (a sheet's panels).
    /// Then keeps a [`SurfaceImage`] per surface.
    fn side_by_side(&mut self, list: &DisplayList, threads: usize) -> bool {
        let triangles = surfaces(list).map(|s| s.triangles.len());
        if !one_job_each(&Threads(threads), triangles) {
            return false;
        }
        self.side_by_side
            .resize_with(surfaces(list).count(), SurfaceImage::default);
        true
    }

    /// Draws `list`, rasterizing its surfaces side by side: each on one thread, as jobs
    /// that the target's threads take in turn, the largest first; the last ones (as many
    /// as there are threads) share their strips with a thread that has no surface left
    /// ([`SurfaceImage::draw`]). One thread also paints: first the background and the shapes that can go before the surfaces
    /// ([`paintable_ahead`]: in a sheet, its title, headers and captions), then, after each
    /// surface it draws, the rest of the list in order as far as the finished surfaces
    /// allow ([`InOrder`]), compositing each surface ([`SurfaceImage::composite`]). What is
    /// left when the last surface is done is painted then. The bytes are those of
    /// [`Renderer::draw_in_order`], which splits each surface among the threads but finds
    /// its silhouette and composites it on this thread while the others wait: with many
    /// small surfaces, for most of the frame.
    fn draw_side_by_side(&mut self, list: &DisplayList, target: Target) {
        let Target { pixmap, scale, .. } = target;
        let (threads, background) = (target.threads, target.background);
        let surfaces: Vec<&Surface> = surfaces(list).collect();
        let canvas = PixelRect::image(pixmap.width(), pixmap.height());
        let regions = crate::workers::map(&Threads(threads), surfaces.len(), |k| {
            covered_region(surfaces[k], canvas.width(), canvas.height(), scale)
                .map(|covered| covered.expand(2, canvas))
        });
        let mut order: Vec<usize> = (0..surfaces.len()).collect();
        order.sort_by_key(|&k| std::cmp::Reverse(surfaces[k].triangles.len()));
        let next = AtomicUsize::new(0);
        let images: Vec<Mutex<&mut SurfaceImage>> =
            self.side_by_side.iter_mut().map(Mutex::new).collect();
        let done: Vec<AtomicBool> = surfaces.iter().map(|_| AtomicBool::new(false)).collect();
        let painter = Mutex::new(InOrder {
            list,
            ahead: paintable_ahead(list, &regions, scale, canvas),
            images: &images,
            done: &done,
            transform: Transform::from_scale(scale, scale),
            pixmap,
            shape: 0,
            surface: 0,
        });
        Threads(threads).run(threads.min(surfaces.len()), &|job| {
            let mut painting = (job == 0).then(|| lock(&painter));
            if let Some(painter) = painting.as_deref_mut() {
                fill(painter.pixmap, background, 1);
                painter.paint_ahead();
            }
            loop {
                let taken = next.fetch_add(1, Ordering::Relaxed);
                let Some(&k) = order.get(taken) else { break };
                // Only the last surfaces, which some thread may run out of work beside,
                // share their strips: shorter strips cost set-up.
                let sharing = if order.len() - taken <= threads {
                    threads
                } else {
                    1
                };
                lock(&images[k]).draw(surfaces[k], scale, regions[k], sharing);
                done[k].store(true, Ordering::Release);
                if let Some(painter) = painting.as_deref_mut() {
                    painter.paint_finished();
                }
            }
        });
        lock(&painter).paint_finished();
    }
}

/// The shapes of a list drawn side by side ([`Renderer::draw_side_by_side`]), painted into
/// `pixmap` in order as the surfaces are finished: `shape` is the first shape not yet
/// painted (or passed, when it was painted ahead), `surface` the surface it is or the
/// next one.
struct InOrder<'a> {
    list: &'a DisplayList,
    /// Per shape, whether it was painted ahead ([`paintable_ahead`]).
    ahead: Vec<bool>,
    images: &'a [Mutex<&'a mut SurfaceImage>],
    /// Per surface, whether its image is drawn.
    done: &'a [AtomicBool],
    transform: Transform,
    pixmap: &'a mut Pixmap,
    shape: usize,
    surface: usize,
}

impl InOrder<'_> {
    /// Paints the shapes that go before the surfaces, in order.
    fn paint_ahead(&mut self) {
        let shapes = self.list.shapes.iter().zip(&self.ahead);
        for (shape, _) in shapes.filter(|(_, ahead)| **ahead) {
            paint(self.pixmap, shape, self.transform);
        }
    }

    /// Paints the list on from where it stopped, up to the first surface not yet drawn.
    fn paint_finished(&mut self) {
        while let Some(shape) = self.list.shapes.get(self.shape) {
            if let Shape::Surface(_) = shape {
                if !self.done[self.surface].load(Ordering::Acquire) {
                    return;
                }
                lock(&self.images[self.surface]).composite(self.pixmap);
                self.surface += 1;
            } else if !self.ahead[self.shape] {
                paint(self.pixmap, shape, self.transform);
            }
            self.shape += 1;
        }
    }
}

/// Which shapes of `list` (surfaces drawn over `regions`) can be painted before every
/// surface is composited, with the same bytes: those that touch no pixel of a surface
/// before them in the list, nor of a shape before them that is not painted ahead. Painting
/// them earlier only swaps them with shapes whose pixels they do not share. Surfaces are
/// `false`.
fn paintable_ahead(
    list: &DisplayList,
    regions: &[Option<PixelRect>],
    scale: f32,
    canvas: PixelRect,
) -> Vec<bool> {
    let mut later: Vec<PixelRect> = Vec::new();
    let mut regions = regions.iter();
    let shares =
        |a: PixelRect, b: &PixelRect| a.x0 < b.x1 && b.x0 < a.x1 && a.y0 < b.y1 && b.y0 < a.y1;
    (list.shapes.iter())
        .map(|shape| {
            if let Shape::Surface(_) = shape {
                later.extend(regions.next().copied().flatten());
                return false;
            }
            let Some(painted) = painted_box(shape, scale, canvas) else {
                return true;
            };
            let ahead = !later.iter().any(|region| shares(painted, region));
            if !ahead {
                later.push(painted);
            }
            ahead
        })
        .collect()
}

/// The pixels that painting `shape` at `scale` may change, inside `canvas`: the box of its
/// points (a curve lies within the box of its control points), grown by half its stroke's
/// width (joins are round, caps butt or round) and by two pixels for anti-aliasing and
/// hairlines. `None` when it paints nothing; all of `canvas` when a point is not finite.
fn painted_box(shape: &Shape, scale: f32, canvas: PixelRect) -> Option<PixelRect> {
    let (path, margin) = match shape {
        Shape::Surface(_) => return None,
        Shape::Path(p) if p.fill.is_none() && p.stroke.is_none() => return None,
        Shape::Path(p) => (&p.path, p.stroke.as_ref().map_or(0.0, |s| s.width * 0.5)),
        Shape::Text(t) => (&t.outline, 0.0),
    };
    let points = path.commands.iter().flat_map(|command| match *command {
        PathCommand::MoveTo(p) | PathCommand::LineTo(p) => [Some(p), None, None],
        PathCommand::QuadTo(a, p) => [Some(a), Some(p), None],
        PathCommand::CubicTo(a, b, p) => [Some(a), Some(b), Some(p)],
        PathCommand::Close => [None; 3],
    });
    let (mut low, mut high) = (glam::Vec2::INFINITY, glam::Vec2::NEG_INFINITY);
    for p in points.flatten() {
        if !p.is_finite() {
            return Some(canvas);
        }
        (low, high) = (low.min(p), high.max(p));
    }
    if !(low.x <= high.x && low.y <= high.y) {
        return None;
    }
    let grow = margin * scale + 2.0;
    let (low, high) = (low * scale - grow, high * scale + grow);
    let column = |x: f32| (x.max(0.0) as u32).clamp(canvas.x0, canvas.x1);
    let row = |y: f32| (y.max(0.0) as u32).clamp(canvas.y0, canvas.y1);
    Some(PixelRect {
        x0: column(low.x.floor()),
        y0: row(low.y.floor()),
        x1: column(high.x.ceil() + 1.0),
        y1: row(high.y.ceil() + 1.0),
    })
}

/// What [`Renderer::draw`] draws a list into: `pixmap`, at `scale` pixels per canvas unit,
/// filled with `background` first, on `threads` threads.
struct Target<'a> {
    pixmap: &'a mut Pixmap,
    scale: f32,
    threads: usize,
    background: tiny_skia::Color,
}

/// The surfaces of `list`, in order.
fn surfaces(list: &DisplayList) -> impl Iterator<Item = &Surface> {
    list.shapes.iter().filter_map(|shape| match shape {
        Shape::Surface(surface) => Some(&**surface),
        _ => None,
    })
}

/// Paints a path or a text shape of a display list into `pixmap` (surfaces are the
/// renderer's).
fn paint(pixmap: &mut Pixmap, shape: &Shape, transform: Transform) {
    match shape {
        Shape::Surface(_) => {}
        Shape::Path(p) => {
            if let Some(fill) = p.fill {
                fill_path(pixmap, &p.path, fill, transform);
            }
            if let Some(stroke) = &p.stroke {
                stroke_path(pixmap, &p.path, stroke, transform);
            }
        }
        Shape::Text(t) => fill_path(pixmap, &t.outline, t.color, transform),
    }
}

/// The anti-aliased coverage of `surface`'s silhouette at `scale` over `region`, in the
/// buffer `mask` (its old contents are dropped); empty when the surface has no outline,
/// and nothing of it is composited.
fn silhouette_coverage(
    surface: &Surface,
    scale: f32,
    region: PixelRect,
    mut mask: Vec<u8>,
) -> Vec<u8> {
    mask.clear();
    let outline = to_skia_path(&surface.outline()).and_then(|p| {
        p.transform(
            Transform::from_scale(scale, scale)
                .post_translate(-(region.x0 as f32), -(region.y0 as f32)),
        )
    });
    let (Some(outline), Some(size)) = (outline, IntSize::from_wh(region.width(), region.height()))
    else {
        return mask;
    };
    mask.resize(region.width() as usize * region.height() as usize, 0);
    match Mask::from_vec(mask, size) {
        Some(mut silhouette) => {
            silhouette.fill_path(&outline, FillRule::Winding, true, Transform::identity());
            silhouette.take()
        }
        None => Vec::new(),
    }
}

/// A surface rasterized on its own, before the list is painted
/// ([`Renderer::draw_side_by_side`]): its covered region, with the margin
/// [`Renderer::draw_surface`] gives it, the pixels there and its silhouette's coverage.
/// Its buffers are kept from frame to frame.
#[derive(Clone, Debug, Default)]
struct SurfaceImage {
    rasterizer: Rasterizer,
    /// `None` when the surface covers no pixel.
    region: Option<PixelRect>,
    pixels: Vec<[u8; 4]>,
    coverage: Vec<u8>,
}

impl SurfaceImage {
    /// Rasterizes `surface` at `scale` over `region` (its covered region with the margin
    /// [`Renderer::draw_surface`] gives it; `None` when it covers no pixel), and finds its
    /// silhouette's coverage there. The strips are shared with up to `threads - 1` other
    /// jobs, left in this thread's queue of the frame's pool: one of them runs only when a
    /// thread that has no surface left to draw takes it, and then takes strips of this
    /// surface from this thread. (With more jobs the strips are shorter.)
    fn draw(&mut self, surface: &Surface, scale: f32, region: Option<PixelRect>, threads: usize) {
        self.region = region;
        let Some(region) = region else {
            return;
        };
        let width = region.width() as usize;
        let count = width * region.height() as usize;
        self.pixels.resize(count, [0; 4]);
        let parts = worth_splitting(threads, count, RASTER_PIXELS_PER_THREAD);
        let strips: Vec<Range<usize>> = strips(region, parts).collect();
        let targets = split_rows(&mut self.pixels, width, &strips);
        let copy = |strip: FinishedStrip, rows: &mut [[u8; 4]]| rows.copy_from_slice(strip.pixels);
        let mut jobs =
            (self.rasterizer).jobs(surface, scale, region, targets, &copy, &Threads(parts));
        let first = jobs.remove(0);
        run_jobs(first, jobs, || ());
        let mask = std::mem::take(&mut self.coverage);
        self.coverage = silhouette_coverage(surface, scale, region, mask);
    }

    /// Composites the surface into `pixmap`, as [`Renderer::draw_surface`] does.
    fn composite(&self, pixmap: &mut Pixmap) {
        let Some(region) = self.region else {
            return;
        };
        if self.coverage.is_empty() {
            return;
        }
        let stride = pixmap.width() as usize;
        let rows = region.y0 as usize * stride * 4..region.y1 as usize * stride * 4;
        let source = Source {
            pixels: &self.pixels,
            width: region.width() as usize,
            first: 0,
        };
        let target = &mut pixmap.data_mut()[rows];
        composite(target, stride, region.x0 as usize, source, &self.coverage);
    }
}

/// What a strip of a surface is composited into: the pixmap's rows of the strip, and its
/// rows of the surface's kept pixels.
type StripTarget<'a> = (&'a mut [u8], &'a mut [[u8; 4]]);

/// Composites a surface's strips into the pixmap as the raster jobs finish them, each
/// while its pixels are in the cache, once the silhouette's coverage is known. A row next
/// to another strip waits for [`StripCompositor::finish`]: a partly covered pixel whose
/// centre the surface misses takes the colour of a neighbour, which may be in the other
/// strip. For those rows each strip keeps its first two and last two rows, and a strip
/// finished before the coverage was is kept whole.
struct StripCompositor {
    /// The region's first column in the pixmap, and its columns.
    x0: usize,
    width: usize,
    /// The region's rows.
    rows: usize,
    /// Pixels per pixmap row.
    stride: usize,
    /// The premultiplied colour a strip's pixmap rows are filled with first, if any.
    background: Option<[u8; 4]>,
    /// The silhouette's coverage of each pixel of the region, once it is known; empty
    /// when nothing is composited.
    coverage: OnceLock<Vec<u8>>,
    /// The first rows of the strips finished before the coverage was known.
    waiting: Mutex<Vec<usize>>,
}

impl StripCompositor {
    /// Fills a finished strip's pixmap rows with the background, then composites the
    /// rows that need no other strip, or keeps the whole strip when the coverage is not
    /// known yet.
    fn strip(&self, strip: FinishedStrip, (target, kept): StripTarget) {
        let Range { start, end } = strip.rows;
        let (width, stride) = (self.width, self.stride);
        if let Some(background) = self.background {
            bytemuck::cast_slice_mut::<u8, [u8; 4]>(target).fill(background);
        }
        let Some(coverage) = self.coverage.get() else {
            kept.copy_from_slice(strip.pixels);
            let mut waiting = lock(&self.waiting);
            waiting.push(start);
            return;
        };
        if coverage.is_empty() {
            return;
        }
        let now = start + usize::from(start > 0)..end - usize::from(end < self.rows);
        if !now.is_empty() {
            let source = Source {
                pixels: strip.pixels,
                width,
                first: now.start - start,
            };
            composite(
                &mut target[(now.start - start) * stride * 4..(now.end - start) * stride * 4],
                stride,
                self.x0,
                source,
                &coverage[now.start * width..now.end * width],
            );
        }
        for row in (0..end - start).filter(|&r| r < 2 || end - start - r <= 2) {
            let row = row * width..(row + 1) * width;
            kept[row.clone()].copy_from_slice(&strip.pixels[row]);
        }
    }

    /// Makes the coverage known to the strips finished from now on.
    fn set_coverage(&self, coverage: Vec<u8>) {
        // Set once per compositor, by the one thread that finds it.
        let _ = self.coverage.set(coverage);
    }

    /// Composites the rows that waited, from the `kept` pixels of the region, into
    /// `region_rows`, the pixmap's rows of the region, once every one of `strips` is
    /// finished; returns the coverage, for its buffer.
    fn finish(self, strips: &[Range<usize>], region_rows: &mut [u8], kept: &[[u8; 4]]) -> Vec<u8> {
        let (width, stride) = (self.width, self.stride);
        let coverage = self.coverage.into_inner().unwrap_or_default();
        if coverage.len() != width * self.rows {
            return coverage;
        }
        let waiting = (self.waiting.into_inner()).unwrap_or_else(PoisonError::into_inner);
        for strip in strips {
            let Range { start, end } = strip.clone();
            let first = if waiting.contains(&start) {
                start..end
            } else {
                start..start + usize::from(start > 0)
            };
            let last = (end < self.rows && end > first.end).then_some(end - 1..end);
            for rows in std::iter::once(first).chain(last) {
                let source = Source {
                    pixels: kept,
                    width,
                    first: rows.start,
                };
                composite(
                    &mut region_rows[rows.start * stride * 4..rows.end * stride * 4],
                    stride,
                    self.x0,
                    source,
                    &coverage[rows.start * width..rows.end * width],
                );
            }
        }
        coverage
    }
}

/// `data`, rows of `row` values each, cut into the rows of each of `strips` (consecutive
/// ranges from row 0).
fn split_rows<'a, P>(
    mut data: &'a mut [P],
    row: usize,
    strips: &[Range<usize>],
) -> Vec<&'a mut [P]> {
    strips
        .iter()
        .map(|rows| {
            let (strip, rest) = std::mem::take(&mut data).split_at_mut(rows.len() * row);
            data = rest;
            strip
        })
        .collect()
}

/// Pixels of a surface's region, rows of `width` from some row on: row `first` of
/// `pixels` is the first row being composited.
struct Source<'a> {
    pixels: &'a [[u8; 4]],
    width: usize,
    first: usize,
}

/// Paints `source` (straight RGBA8, alpha 255 where the surface covers the pixel centre)
/// with the silhouette `coverage` of each pixel onto `target_rows`: whole pixmap rows of
/// `stride` pixels, the region's from column `x0`, one per row of `coverage`. Source
/// over, exact where the coverage is full. A partly covered pixel whose centre the
/// surface misses takes the colour of its first covered neighbour in row order among the
/// rows of `source` (as [`crate::raster::RasterImage::dilate`] gives it), and black when
/// it has none.
fn composite(target_rows: &mut [u8], stride: usize, x0: usize, source: Source, coverage: &[u8]) {
    const RUN: usize = 16;
    let Source {
        pixels,
        width,
        first,
    } = source;
    let height = pixels.len() / width;
    for (k, (target_row, row_coverage)) in target_rows
        .chunks_exact_mut(stride * 4)
        .zip(coverage.chunks_exact(width))
        .enumerate()
    {
        let y = first + k;
        let target = &mut target_row[x0 * 4..(x0 + width) * 4];
        let row_pixels = &pixels[y * width..(y + 1) * width];
        let mut x = 0;
        while x < width {
            // Runs wholly outside, or wholly inside and covered, go in one step: their
            // coverage read as two words, their alphas and-ed together. (Runs of 16
            // rather than 8: 2 % fewer instructions in a flat 20 k-triangle frame.)
            let end = (x + RUN).min(width);
            if let (Ok(run), Ok(source)) = (
                <[u8; RUN]>::try_from(&row_coverage[x..end]),
                <&[[u8; 4]; RUN]>::try_from(&row_pixels[x..end]),
            ) {
                let run: [u64; RUN / 8] = bytemuck::cast(run);
                if run == [0; RUN / 8] {
                    x = end;
                    continue;
                }
                if run == [u64::MAX; RUN / 8] && source.iter().fold(255, |a, p| a & p[3]) == 255 {
                    let target: &mut [u8; RUN * 4] =
                        (&mut target[x * 4..end * 4]).try_into().unwrap();
                    *target = bytemuck::cast(*source);
                    x = end;
                    continue;
                }
            }
            for x in x..end {
                let c = row_coverage[x];
                if c == 0 {
                    continue;
                }
                let mut source = row_pixels[x];
                if source[3] == 0 {
                    let neighbour = covered_neighbour(pixels, width, height, x, y);
                    source = neighbour.map_or([0, 0, 0, 255], |[r, g, b, _]| [r, g, b, 255]);
                }
                let dst = &mut target[x * 4..x * 4 + 4];
                if c == 255 {
                    dst.copy_from_slice(&source);
                    continue;
                }
                let (c, rest) = (u32::from(c), 255 - u32::from(c));
                for (d, s) in dst.iter_mut().zip(source) {
                    *d = ((u32::from(s) * c + u32::from(*d) * rest + 127) / 255) as u8;
                }
            }
            x = end;
        }
    }
}

/// The fewest pixels of a surface's region a rasterizing thread is started for. Starting
/// a thread costs about 35 µs (a 64 × 48 frame took 0.03 ms on one thread and 0.14 ms on
/// two); a Phong-shaded pixel about 7 ns.
const RASTER_PIXELS_PER_THREAD: usize = 1 << 13;
/// The same for the background fill, which writes four bytes a pixel.
const COPY_PIXELS_PER_THREAD: usize = 1 << 16;

/// How many of `threads` to share the work on `pixels` pixels between, at least
/// `per_thread` pixels each (and at least one thread).
fn worth_splitting(threads: usize, pixels: usize, per_thread: usize) -> usize {
    threads.min(pixels / per_thread).max(1)
}

/// [`Pixmap::fill`] in bands of rows side by side on up to `threads` threads.
fn fill(pixmap: &mut Pixmap, color: tiny_skia::Color, threads: usize) {
    let pixel = premultiplied(color);
    let row = pixmap.width() as usize * 4;
    let pixels = pixmap.width() as usize * pixmap.height() as usize;
    let bands = worth_splitting(threads, pixels, COPY_PIXELS_PER_THREAD);
    let band = (pixmap.height() as usize).div_ceil(bands).max(1) * row;
    let bands = pixmap
        .data_mut()
        .chunks_mut(band)
        .map(|band| move || bytemuck::cast_slice_mut::<u8, [u8; 4]>(band).fill(pixel));
    run_all(bands.collect());
}

/// `color` as a pixel of a pixmap: premultiplied RGBA8.
fn premultiplied(color: tiny_skia::Color) -> [u8; 4] {
    let c = color.premultiply().to_color_u8();
    [c.red(), c.green(), c.blue(), c.alpha()]
}

/// Runs `first` on this thread after `alongside`, and each of `others` on a worker of its
/// own meanwhile; returns what `alongside` returns.
#[cfg(not(target_arch = "wasm32"))]
fn run_jobs<T, S: Send>(
    first: RasterJob<S>,
    others: Vec<RasterJob<S>>,
    alongside: impl FnOnce() -> T,
) -> T {
    with_scope(others.len(), |scope| match scope {
        Some(scope) => {
            for job in others {
                scope.spawn(move |_| job.run());
            }
            let result = alongside();
            first.run();
            result
        }
        None => {
            let result = alongside();
            first.run();
            for job in others {
                job.run();
            }
            result
        }
    })
}

/// On the web there are no threads: one after the other.
#[cfg(target_arch = "wasm32")]
fn run_jobs<T, S: Send>(
    first: RasterJob<S>,
    others: Vec<RasterJob<S>>,
    alongside: impl FnOnce() -> T,
) -> T {
    let result = alongside();
    first.run();
    for job in others {
        job.run();
    }
    result
}

/// Runs the first of `work` on this thread and the others each on a worker of its own.
#[cfg(not(target_arch = "wasm32"))]
fn run_all(mut work: Vec<impl FnOnce() + Send>) {
    if work.is_empty() {
        return;
    }
    let first = work.remove(0);
    with_scope(work.len(), |scope| match scope {
        Some(scope) => {
            for w in work {
                scope.spawn(move |_| w());
            }
            first();
        }
        None => {
            first();
            work.into_iter().for_each(|w| w());
        }
    });
}

/// Runs `op` with a scope whose spawned jobs other threads take, for `helpers` jobs: the
/// pool this thread works for, when it is one of a pool's threads (a frame run by
/// [`run_frame`]), or else a pool of `helpers` threads ([`workers`]). `None` when
/// `helpers` is 0 or no thread can be started: then `op` does all the work itself.
///
/// Inside a pool, waiting for the scope's jobs means taking them: a job no thread has
/// taken yet is run by this one, instead of waking a sleeping thread for it and sleeping
/// until it is done: two wake-ups, of 30 to 100 µs each on a virtual machine (see
/// [`workers`]).
#[cfg(not(target_arch = "wasm32"))]
fn with_scope<'scope, R>(
    helpers: usize,
    op: impl FnOnce(Option<&rayon_core::Scope<'scope>>) -> R,
) -> R {
    if helpers == 0 {
        return op(None);
    }
    if rayon_core::current_thread_index().is_some() {
        return rayon_core::in_place_scope(|scope| op(Some(scope)));
    }
    match workers(helpers) {
        Some(pool) => pool.in_place_scope(|scope| op(Some(scope))),
        None => op(None),
    }
}

/// Runs `frame`, a frame lowered with [`Threads`]`(threads)` and drawn on `threads`
/// threads, on a pool of `threads` threads, so that each of its parallel steps hands work
/// to threads of the same pool ([`with_scope`]). Runs it on the calling thread when
/// `threads` is 1, on the web, or when this thread is already one of a pool's. What is
/// computed is the same either way.
pub fn run_frame<R: Send>(threads: usize, frame: impl FnOnce() -> R + Send) -> R {
    #[cfg(not(target_arch = "wasm32"))]
    if threads > 1
        && rayon_core::current_thread_index().is_none()
        && let Some(pool) = workers(threads)
    {
        return pool.install(frame);
    }
    #[cfg(target_arch = "wasm32")]
    let _ = threads;
    frame()
}

/// A pool of `count` worker threads that wait between frames, one pool per count asked
/// for, kept for the life of the process: a frame's pool ([`run_frame`]), or the helpers
/// of a thread outside any pool (the thread count it is given, less one for itself).
/// A worker that has gone to sleep takes 30 to 100 µs to wake on a 2-core virtual machine
/// (`cargo bench --bench handoff`; a 1024² Phong frame on two threads is about 3.5 ms).
/// `None` when there is nothing to hand over, or no thread can be started: then the work
/// is done on the calling thread.
#[cfg(not(target_arch = "wasm32"))]
fn workers(count: usize) -> Option<&'static rayon_core::ThreadPool> {
    use std::sync::Mutex;
    static POOLS: Mutex<Vec<(usize, &'static rayon_core::ThreadPool)>> = Mutex::new(Vec::new());
    if count == 0 {
        return None;
    }
    let mut pools = lock(&POOLS);
    if let Some(&(_, pool)) = pools.iter().find(|(n, _)| *n == count) {
        return Some(pool);
    }
    let pool = rayon_core::ThreadPoolBuilder::new()
        .num_threads(count)
        .thread_name(|i| format!("shadelab-raster-{i}"))
        .build()
        .ok()?;
    let pool: &'static rayon_core::ThreadPool = Box::leak(Box::new(pool));
    pools.push((count, pool));
    Some(pool)
}

/// `count` threads (at least one) as [`Workers`] for lowering: the calling thread and
/// the workers the raster waits with. On the web, the one thread there is.
#[derive(Clone, Copy, Debug)]
pub struct Threads(pub usize);

impl Workers for Threads {
    fn threads(&self) -> usize {
        #[cfg(target_arch = "wasm32")]
        return 1;
        #[cfg(not(target_arch = "wasm32"))]
        self.0.max(1)
    }

    fn run(&self, count: usize, job: &(dyn Fn(usize) + Sync)) {
        #[cfg(not(target_arch = "wasm32"))]
        if count > 1 {
            with_scope(self.threads() - 1, |scope| match scope {
                Some(scope) => super::spawn_jobs(scope, count, job),
                None => (0..count).for_each(job),
            });
            return;
        }
        (0..count).for_each(job);
    }
}

/// On the web there are no threads: one after the other.
#[cfg(target_arch = "wasm32")]
fn run_all(work: Vec<impl FnOnce() + Send>) {
    for w in work {
        w();
    }
}

/// The threads [`render`] rasterizes surfaces with: one per core (at most 16); 1 on the
/// web.
pub fn default_threads() -> usize {
    #[cfg(target_arch = "wasm32")]
    return 1;
    // Asked once: on Linux the answer reads cgroup files, and the app asks every frame.
    #[cfg(not(target_arch = "wasm32"))]
    {
        static THREADS: OnceLock<usize> = OnceLock::new();
        *THREADS.get_or_init(|| std::thread::available_parallelism().map_or(1, |n| n.get().min(16)))
    }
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

#[cfg(all(test, not(target_arch = "wasm32")))]
mod tests {
    use std::ops::Range;
    use std::sync::atomic::{AtomicUsize, Ordering};
    use std::sync::{Mutex, OnceLock};

    use super::{Source, StripCompositor, Threads, composite, run_frame, split_rows};
    use crate::lighting::random::Rng;
    use crate::raster::{FinishedStrip, PixelRect, strips};
    use crate::workers::Workers;

    /// `composite` is source-over pixel by pixel, whatever the runs it takes in one step:
    /// long stretches of no, full and partial coverage, and of covered and missed centres,
    /// at widths that end runs anywhere.
    #[test]
    fn composite_is_source_over_pixel_by_pixel() {
        let mut rng = Rng::new(5);
        for width in 1..=50 {
            let (rows, x0, stride) = (3, 2, width + 5);
            let mut pixels = vec![[0; 4]; width * rows];
            let mut coverage = vec![0u8; width * rows];
            // Stretches of one kind, so that whole runs of each kind occur.
            let mut kind = 0;
            for (pixel, c) in pixels.iter_mut().zip(&mut coverage) {
                if rng.below(12) == 0 {
                    kind = rng.below(4);
                }
                let covered = kind != 3 || rng.below(2) == 0;
                *pixel = [
                    rng.below(256) as u8,
                    rng.below(256) as u8,
                    rng.below(256) as u8,
                    if covered { 255 } else { 0 },
                ];
                *c = match kind {
                    0 => 0,
                    1 | 3 => 255,
                    _ => rng.below(256) as u8,
                };
            }
            let background: Vec<u8> = (0..stride * rows * 4)
                .map(|_| rng.below(256) as u8)
                .collect();
            let mut expected = background.clone();
            for y in 0..rows {
                for x in 0..width {
                    let c = u32::from(coverage[y * width + x]);
                    if c == 0 {
                        continue;
                    }
                    let mut source = pixels[y * width + x];
                    if source[3] == 0 {
                        source = crate::raster::covered_neighbour(&pixels, width, rows, x, y)
                            .map_or([0, 0, 0, 255], |[r, g, b, _]| [r, g, b, 255]);
                    }
                    let at = (y * stride + x0 + x) * 4;
                    for (d, s) in expected[at..at + 4].iter_mut().zip(source) {
                        *d = ((u32::from(s) * c + u32::from(*d) * (255 - c) + 127) / 255) as u8;
                    }
                }
            }
            let mut target = background;
            let source = Source {
                pixels: &pixels,
                width,
                first: 0,
            };
            composite(&mut target, stride, x0, source, &coverage);
            assert_eq!(target, expected, "width {width}");
        }
    }

    /// Strips composited in any order, with the coverage known from any point on, give
    /// the bytes of the whole region composited at once: the rows that wait for their
    /// neighbours, and the strips kept whole, are composited from the right pixels.
    #[test]
    fn strips_composited_as_they_finish_equal_the_region_composited_at_once() {
        let mut rng = Rng::new(11);
        let (stride, x0, width) = (45, 3, 37);
        for rows in [1, 2, 31, 32, 33, 34, 65, 97] {
            // Alpha 0 or 255, and coverage full, partial or none, in patches, so that
            // partly covered pixels whose centre is missed sit on every strip's edges.
            let mut pixels = vec![[0; 4]; width * rows];
            let mut coverage = vec![0; width * rows];
            for (pixel, c) in pixels.iter_mut().zip(&mut coverage) {
                let colour = [
                    rng.below(256) as u8,
                    rng.below(256) as u8,
                    rng.below(256) as u8,
                ];
                let covered = rng.below(3) != 0;
                *pixel = [
                    colour[0],
                    colour[1],
                    colour[2],
                    if covered { 255 } else { 0 },
                ];
                *c = match rng.below(4) {
                    0 => 0,
                    1 => rng.below(256) as u8,
                    _ => 255,
                };
            }
            let pixmap: Vec<u8> = (0..stride * rows * 4)
                .map(|_| rng.below(256) as u8)
                .collect();
            let background = [20, 40, 60, 255];
            let region = PixelRect {
                x0: x0 as u32,
                y0: 0,
                x1: (x0 + width) as u32,
                y1: rows as u32,
            };
            let strips: Vec<Range<usize>> = strips(region, 2).collect();
            for fill in [None, Some(background)] {
                let mut expected = pixmap.clone();
                if let Some(fill) = fill {
                    bytemuck::cast_slice_mut::<u8, [u8; 4]>(&mut expected).fill(fill);
                }
                let all = Source {
                    pixels: &pixels,
                    width,
                    first: 0,
                };
                composite(&mut expected, stride, x0, all, &coverage);
                let n = strips.len();
                let orders = [
                    (0..n).collect::<Vec<_>>(),
                    (0..n).rev().collect(),
                    (0..n).step_by(2).chain((1..n).step_by(2)).collect(),
                ];
                for order in &orders {
                    for known_after in 0..=n {
                        let mut target = pixmap.clone();
                        let mut kept = vec![[9; 4]; width * rows];
                        let compositor = StripCompositor {
                            x0,
                            width,
                            rows,
                            stride,
                            background: fill,
                            coverage: OnceLock::new(),
                            waiting: Mutex::new(Vec::new()),
                        };
                        let mut targets: Vec<_> = split_rows(&mut target, stride * 4, &strips)
                            .into_iter()
                            .zip(split_rows(&mut kept, width, &strips))
                            .map(Some)
                            .collect();
                        for (done, &k) in order.iter().enumerate() {
                            if done == known_after {
                                compositor.set_coverage(coverage.clone());
                            }
                            let rows = strips[k].clone();
                            let strip = FinishedStrip {
                                pixels: &pixels[rows.start * width..rows.end * width],
                                rows,
                            };
                            compositor.strip(strip, targets[k].take().unwrap());
                        }
                        compositor.set_coverage(coverage.clone());
                        let found = compositor.finish(&strips, &mut target, &kept);
                        assert_eq!(found, coverage);
                        assert!(
                            target == expected,
                            "{rows} rows, order {order:?}, coverage known after {known_after} strips, background {fill:?}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn a_frame_runs_on_a_pool_whose_steps_run_every_job_once() {
        let (in_pool, counts) = run_frame(2, || {
            let counts: Vec<AtomicUsize> = (0..64).map(|_| AtomicUsize::new(0)).collect();
            Threads(2).run(counts.len(), &|k| {
                counts[k].fetch_add(1, Ordering::Relaxed);
            });
            (rayon_core::current_thread_index().is_some(), counts)
        });
        assert!(in_pool);
        assert!(counts.iter().all(|c| c.load(Ordering::Relaxed) == 1));
    }

    #[test]
    fn a_frame_on_one_thread_or_inside_a_frame_runs_where_it_is_called() {
        assert_eq!(run_frame(1, rayon_core::current_thread_index), None);
        let (outer, inner) = run_frame(2, || {
            let outer = std::thread::current().id();
            (outer, run_frame(2, || std::thread::current().id()))
        });
        assert_eq!(outer, inner);
    }
}
