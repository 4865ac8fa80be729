//! The software rasterizer: a [`Surface`] becomes pixels, each coloured by the lighting
//! core at its centre.
//!
//! Triangles are scan-converted with integer edge functions on coordinates snapped to
//! 1/256 pixel, with a tie-breaking rule that gives every pixel centre on a shared edge
//! to exactly one of the two triangles: no pixel is written twice and none is skipped, so
//! interiors have no seams. Visibility comes first: a depth buffer keeps, per pixel, the
//! nearest triangle and its depth ([`depth_buffer`] returns it); then every visible pixel
//! is shaded exactly once, several at a time ([`crate::lanes`], [`LaneShader`]), with
//! attributes interpolated perspective-correctly, as OpenGL does. Pixels keep the exact
//! value at their centre, except along occlusion edges inside the surface (one part in
//! front of another), which are anti-aliased with 4 × 4 sub-samples. The outer
//! silhouette is not: backends add an anti-aliased outline (see [`Surface::outline`]).
//!
//! [`Rasterizer`] keeps its buffers from frame to frame and splits a frame into jobs that
//! may run on several threads (the PNG backend does); every split gives the same bytes.
//!
//! Pure: no I/O, no threads, no backend types.

mod edges;
mod setup;
mod strip;
mod visibility;

use std::ops::Range;
use std::sync::{Arc, Mutex};

use glam::Vec2;

use crate::display::{ShadingMode, Surface, SurfaceTriangle, SurfaceVertex};
use crate::lanes::{Isa, Kernel, LANES, Lanes};
use crate::lighting::LaneShader;
use crate::workers::{OneThread, Workers, job_count, lock, map};
use setup::{pixel_of, snap, snap_lanes};
use strip::{Cut, Frame, Worker, bin};
pub use visibility::{DepthBuffer, Shown, Visibility, depth_buffer};

/// A rasterized surface: straight RGBA8 pixels, row 0 at the top; alpha is 255 where a
/// triangle covers the pixel centre and 0 elsewhere.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RasterImage {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `width × height` pixels, row by row.
    pub pixels: Vec<[u8; 4]>,
}

impl RasterImage {
    /// The pixel at column `x`, row `y`.
    pub fn pixel(&self, x: u32, y: u32) -> [u8; 4] {
        self.pixels[(y * self.width + x) as usize]
    }

    /// Gives every uncovered pixel next to a covered one (8-neighbourhood) the colour of
    /// its first covered neighbour in row order, keeping alpha 0. Anti-aliased silhouette
    /// pixels whose centre lies just outside the surface then blend a sensible colour
    /// instead of transparent black.
    pub fn dilate(&mut self) {
        let (w, h) = (self.width as usize, self.height as usize);
        // Per column (shifted by one), whether rows y − 1 ..= y + 1 cover it: an uncovered
        // pixel with no such column next to it has nothing to take, without a search.
        let covered: Vec<bool> = self.pixels.iter().map(|p| p[3] != 0).collect();
        let mut near = vec![false; w + 2];
        for y in 0..h {
            let rows = y.saturating_sub(1)..(y + 2).min(h);
            let row = &covered[y * w..(y + 1) * w];
            let above = &covered[rows.start * w..(rows.start + 1) * w];
            let below = &covered[(rows.end - 1) * w..rows.end * w];
            for (((near, a), r), b) in near[1..=w].iter_mut().zip(above).zip(row).zip(below) {
                *near = *a | *r | *b;
            }
            for x in 0..w {
                if row[x] || !(near[x] | near[x + 1] | near[x + 2]) {
                    continue;
                }
                // Dilated pixels keep alpha 0, so they never count as covered.
                if let Some([r, g, b, _]) = covered_neighbour(&self.pixels, w, h, x, y) {
                    self.pixels[y * w + x] = [r, g, b, 0];
                }
            }
        }
    }
}

/// The first pixel in row order of the 3 × 3 neighbourhood of (`x`, `y`) in `pixels`
/// (`width × height`, row by row) whose alpha is not 0.
pub fn covered_neighbour(
    pixels: &[[u8; 4]],
    width: usize,
    height: usize,
    x: usize,
    y: usize,
) -> Option<[u8; 4]> {
    let columns = x.saturating_sub(1)..(x + 2).min(width);
    (y.saturating_sub(1)..(y + 2).min(height))
        .flat_map(|ny| columns.clone().map(move |nx| pixels[ny * width + nx]))
        .find(|p| p[3] != 0)
}

/// A rectangle of whole pixels: columns `x0..x1` and rows `y0..y1`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PixelRect {
    /// First column.
    pub x0: u32,
    /// First row.
    pub y0: u32,
    /// One past the last column.
    pub x1: u32,
    /// One past the last row.
    pub y1: u32,
}

impl PixelRect {
    /// The whole image `width × height`.
    pub fn image(width: u32, height: u32) -> Self {
        Self {
            x0: 0,
            y0: 0,
            x1: width,
            y1: height,
        }
    }

    /// Number of columns.
    pub fn width(&self) -> u32 {
        self.x1.saturating_sub(self.x0)
    }

    /// Number of rows.
    pub fn height(&self) -> u32 {
        self.y1.saturating_sub(self.y0)
    }

    /// The rectangle grown by `margin` pixels on every side, kept inside `bounds`.
    pub fn expand(&self, margin: u32, bounds: PixelRect) -> Self {
        Self {
            x0: self.x0.saturating_sub(margin).max(bounds.x0),
            y0: self.y0.saturating_sub(margin).max(bounds.y0),
            x1: self.x1.saturating_add(margin).min(bounds.x1),
            y1: self.y1.saturating_add(margin).min(bounds.y1),
        }
    }
}

/// Rasterizes `surface` into an image of `width × height` pixels, where one canvas unit
/// is `scale` pixels.
pub fn rasterize(surface: &Surface, width: u32, height: u32, scale: f32) -> RasterImage {
    rasterize_region(surface, scale, PixelRect::image(width, height))
}

/// Rasterizes only the pixels of `region`: pixel (x, y) of the result is pixel
/// (`region.x0 + x`, `region.y0 + y`) of the whole image. Every pixel depends only on the
/// surface, so regions rasterized separately (e.g. bands on several threads, or only the
/// [`covered_region`]) agree exactly with [`rasterize`]'s image.
pub fn rasterize_region(surface: &Surface, scale: f32, region: PixelRect) -> RasterImage {
    let mut pixels = vec![[0; 4]; region.width() as usize * region.height() as usize];
    Rasterizer::new().rasterize_into(surface, scale, region, &mut pixels);
    RasterImage {
        width: region.width(),
        height: region.height(),
        pixels,
    }
}

/// Which instructions the rasterizer's hot loops use. Every choice gives the same bytes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Simd {
    /// AVX2 where the CPU has it (x86-64, detected once), else the baseline.
    #[default]
    Best,
    /// The target's baseline only (SSE2 on x86-64; `simd128` on wasm32 when the build
    /// enables it): for tests and benchmarks of the portable path.
    Baseline,
}

/// A rasterizer that keeps its buffers (visibility buffers, triangle setups, the lighting
/// kernels) from one call to the next, so that drawing frame after frame allocates
/// nothing once the buffers have grown to the frame's size. Hold one per drawing thread
/// of control (the app's renderer, a benchmark loop).
#[derive(Clone, Debug, Default)]
pub struct Rasterizer {
    /// One prepared kernel per object of the surface being drawn.
    shaders: Vec<LaneShader>,
    /// One set of buffers per job.
    workers: Vec<Worker>,
    /// The surface's vertices in fixed point ([`Frame::snapped`]).
    snapped: Vec<[i64; 2]>,
    /// The triangles of each strip, binned in parts ([`Frame::bins`]); parts past
    /// `bin_parts` are left from larger frames, with their buffers.
    bins: Vec<Vec<Vec<u32>>>,
    bin_parts: usize,
    simd: Simd,
}

impl Rasterizer {
    /// A rasterizer with no buffers yet, using the best instructions the CPU has.
    pub fn new() -> Self {
        Self::default()
    }

    /// The same rasterizer using `simd`.
    pub fn with_simd(mut self, simd: Simd) -> Self {
        self.simd = simd;
        self
    }

    /// Rasterizes `region` of `surface` at `scale` into `out`, which holds
    /// `region.width() × region.height()` pixels row by row (straight RGBA8, alpha 255
    /// where a triangle covers the pixel centre and 0 elsewhere): the pixels of
    /// [`rasterize_region`].
    ///
    /// # Panics
    /// If `out` does not hold exactly the region's pixels.
    pub fn rasterize_into(
        &mut self,
        surface: &Surface,
        scale: f32,
        region: PixelRect,
        out: &mut [[u8; 4]],
    ) {
        let targets = strip_targets(region, 1, out);
        for job in self.jobs(surface, scale, region, targets, &copy_strip, &OneThread) {
            job.run();
        }
    }

    /// The work of [`Rasterizer::rasterize_into`] as one job per thread of `workers` (at
    /// most one per strip), to be run on as many threads, in any order and at any time:
    /// each takes strips of rows from a queue they share until none is left, and hands
    /// each strip's pixels, while they are still in the cache, to `finish` with the
    /// strip's target, `targets[k]` for strip `k` of [`strips`] (for as many jobs as
    /// `workers` has threads). The pixels are the same however many jobs there are and
    /// whichever job rasterizes which strip.
    ///
    /// What every job reads (the vertices snapped, the triangles of each strip) is made
    /// here, before any job starts, on `workers`.
    ///
    /// # Panics
    /// If there is not one target per strip.
    pub fn jobs<'a, T: Send>(
        &'a mut self,
        surface: &'a Surface,
        scale: f32,
        region: PixelRect,
        targets: Vec<T>,
        finish: &'a (dyn Fn(FinishedStrip, T) + Sync),
        workers: &dyn Workers,
    ) -> Vec<RasterJob<'a, T>> {
        let cut = Cut::new(region, workers.threads());
        assert_eq!(
            targets.len(),
            cut.count() as usize,
            "one target per strip of the region"
        );
        let parts = workers.threads().clamp(1, cut.count().max(1) as usize);
        self.shaders.truncate(surface.objects.len());
        for (i, object) in surface.objects.iter().enumerate() {
            match self.shaders.get_mut(i) {
                Some(shader) => {
                    shader.prepare(&object.material, &surface.lights, object.illumination)
                }
                None => self.shaders.push(LaneShader::new(
                    &object.material,
                    &surface.lights,
                    object.illumination,
                )),
            }
        }
        if self.workers.len() < parts {
            self.workers.resize_with(parts, Worker::default);
        }
        snap_vertices(surface, scale, &mut self.snapped, workers);
        self.bin_parts = bin(surface, &self.snapped, cut, &mut self.bins, workers);
        let frame = Frame {
            surface,
            scale,
            snapped: &self.snapped,
            cut,
            bins: &self.bins[..self.bin_parts],
            shaders: &self.shaders,
            simd: self.simd,
            eye_from_pixel: eye_from_pixel(surface, scale),
        };
        // Strips are taken from one queue as jobs get to them (the first strip first), so
        // a job that starts late, or whose thread has other work, takes fewer.
        let mut queue: Vec<(u32, T)> = (0..).zip(targets).collect();
        queue.reverse();
        let queue = Arc::new(Mutex::new(queue));
        self.workers
            .iter_mut()
            .take(parts)
            .map(|worker| RasterJob {
                frame,
                worker,
                queue: Arc::clone(&queue),
                finish,
            })
            .collect()
    }
}

/// [`Surface::eye_from_screen`] at the pixel centres of an image at `scale` (see
/// [`strip::Frame::eye_from_pixel`]), for surfaces with Phong objects; `None` also when a
/// Phong triangle has a corner whose `1/w` is not positive and finite (its planes are then
/// affine, see `setup`). Only Phong triangles are looked at: only they read it.
fn eye_from_pixel(surface: &Surface, scale: f32) -> Option<(Vec2, Vec2)> {
    let e = surface.eye_from_screen?;
    let phong = |object: u32| surface.objects[object as usize].shading == ShadingMode::Phong;
    if !(0..surface.objects.len() as u32).any(phong) {
        return None;
    }
    let perspective = |i: u32| {
        let inv_w = surface.vertices[i as usize].inv_w;
        inv_w > 0.0 && inv_w <= f32::MAX
    };
    let usable = (surface.triangles.iter())
        .all(|t| !phong(t.object) || t.vertices.iter().all(|&i| perspective(i)));
    if !usable {
        return None;
    }
    // Pixel (x, y) has its centre at canvas point ((x, y) + ½) / scale.
    let a = e.scale / scale;
    Some((a, e.offset + a * 0.5))
}

/// Vertices snapped, or triangles binned or boxed, per job of [`snap_vertices`], [`bin`]
/// and [`covered_region`]: below it a job costs more to start than it saves.
const PER_JOB: usize = 1 << 14;

/// Every vertex of `surface` at `scale` in fixed point, into `snapped`: [`snap`] of each,
/// [`LANES`] vertices at a time (see [`SnapVertices`]), in jobs of consecutive vertices on
/// `workers`.
fn snap_vertices(
    surface: &Surface,
    scale: f32,
    snapped: &mut Vec<[i64; 2]>,
    workers: &dyn Workers,
) {
    let count = surface.vertices.len();
    // Every entry is written below: only new ones need a value first.
    snapped.resize(count, [0; 2]);
    let chunk = count.div_ceil(job_count(workers, count, PER_JOB)).max(1);
    let parts: Vec<Mutex<&mut [[i64; 2]]>> = snapped.chunks_mut(chunk).map(Mutex::new).collect();
    workers.run(parts.len(), &|k| {
        let mut part = lock(&parts[k]);
        crate::lanes::run(SnapVertices {
            vertices: &surface.vertices[k * chunk..][..part.len()],
            scale,
            snapped: &mut part,
        });
    });
}

/// The arguments of [`snap_vertices`] for one job, as a lane kernel: with AVX2 where the
/// CPU has it (the bits are the same on every instruction set). `snapped` has one entry
/// per vertex.
struct SnapVertices<'a> {
    vertices: &'a [SurfaceVertex],
    scale: f32,
    snapped: &'a mut [[i64; 2]],
}

impl Kernel for SnapVertices<'_> {
    type Output = ();
    #[inline(always)]
    fn run_with<S: Isa>(self, isa: S) {
        let sets = self.vertices.chunks_exact(LANES);
        let rest = sets.remainder();
        let mut out = self.snapped.chunks_exact_mut(LANES);
        for (set, out) in sets.zip(&mut out) {
            let (mut x, mut y) = ([0.0; LANES], [0.0; LANES]);
            for (k, v) in set.iter().enumerate() {
                [x[k], y[k]] = v.screen.to_array();
            }
            let x = snap_lanes(isa.f_array(x), self.scale).to_array();
            let y = snap_lanes(isa.f_array(y), self.scale).to_array();
            for (k, out) in out.iter_mut().enumerate() {
                *out = [i64::from(x[k]), i64::from(y[k])];
            }
        }
        for (v, out) in rest.iter().zip(out.into_remainder()) {
            *out = snap(v.screen, self.scale);
        }
    }
}

/// The rows of each strip a frame of `region` in `jobs` jobs is rasterized in, relative
/// to the region's first row: the strips [`Rasterizer::jobs`] hands out, top to bottom.
/// Several jobs get shorter strips of small regions, to share them out evenly.
pub fn strips(region: PixelRect, jobs: usize) -> impl ExactSizeIterator<Item = Range<usize>> {
    let cut = Cut::new(region, jobs);
    (0..cut.count()).map(move |k| relative_rows(cut, k))
}

/// The rows of strip `strip` of `cut`, relative to the region's first row.
fn relative_rows(cut: Cut, strip: u32) -> Range<usize> {
    let (y0, y1) = cut.strip(strip);
    let first = cut.region().y0;
    (y0 - first) as usize..(y1 - first) as usize
}

/// Copies a finished strip's pixels into `rows`, its rows of an image of the region.
fn copy_strip(strip: FinishedStrip, rows: &mut [[u8; 4]]) {
    rows.copy_from_slice(strip.pixels);
}

/// `out`, the pixels of `region` row by row, cut into the rows of each of its [`strips`]
/// for `jobs` jobs.
fn strip_targets(region: PixelRect, jobs: usize, out: &mut [[u8; 4]]) -> Vec<&mut [[u8; 4]]> {
    let width = region.width() as usize;
    assert_eq!(
        out.len(),
        width * region.height() as usize,
        "the output holds the region"
    );
    if width == 0 {
        return strips(region, jobs).map(|_| Default::default()).collect();
    }
    out.chunks_mut(Cut::new(region, jobs).rows() as usize * width)
        .collect()
}

/// A strip a [`RasterJob`] has rasterized.
pub struct FinishedStrip<'a> {
    /// Its rows, relative to the region's first row (as [`strips`] gives them).
    pub rows: Range<usize>,
    /// Its pixels, row by row (straight RGBA8, as [`Rasterizer::rasterize_into`] gives).
    pub pixels: &'a [[u8; 4]],
}

/// One part of a frame from [`Rasterizer::jobs`]: strips of its rows, taken from a queue
/// the frame's jobs share.
pub struct RasterJob<'a, T> {
    frame: Frame<'a>,
    worker: &'a mut Worker,
    queue: Arc<StripQueue<T>>,
    finish: &'a (dyn Fn(FinishedStrip, T) + Sync),
}

/// The strips of a frame no job has taken yet (index and target), the next one last.
type StripQueue<T> = Mutex<Vec<(u32, T)>>;

impl<T> RasterJob<'_, T> {
    /// Rasterizes strips and hands them on until none is left.
    pub fn run(self) {
        let RasterJob {
            frame,
            worker,
            queue,
            finish,
        } = self;
        // A job that panicked while holding the lock took only its strip.
        let next = || lock(&queue).pop();
        while let Some((strip, target)) = next() {
            let rows = relative_rows(frame.cut, strip);
            let pixels = worker.strip(&frame, strip);
            finish(FinishedStrip { rows, pixels }, target);
        }
    }
}

/// The smallest rectangle of a `width × height` image holding every pixel that `surface`
/// can cover at `scale` (the pixels under its triangles' bounding box); `None` when the
/// surface covers no pixel of the image.
pub fn covered_region(surface: &Surface, width: u32, height: u32, scale: f32) -> Option<PixelRect> {
    covered_region_with(surface, width, height, scale, &OneThread)
}

/// [`covered_region`], in jobs of consecutive triangles on `workers`.
pub fn covered_region_with(
    surface: &Surface,
    width: u32,
    height: u32,
    scale: f32,
    workers: &dyn Workers,
) -> Option<PixelRect> {
    let triangles = &surface.triangles;
    if triangles.is_empty() {
        return None;
    }
    let chunk = triangles
        .len()
        .div_ceil(job_count(workers, triangles.len(), PER_JOB));
    let parts = triangles.len().div_ceil(chunk);
    let boxes = map(workers, parts, |k| {
        let part = &triangles[k * chunk..triangles.len().min((k + 1) * chunk)];
        corner_box(&surface.vertices, part)
    });
    // `min` and `max` give the same box whichever way the triangles are split.
    let (min, max) = (boxes.into_iter()).fold(
        (Vec2::INFINITY, Vec2::NEG_INFINITY),
        |(lo, hi), (min, max)| (lo.min(min), hi.max(max)),
    );
    let [x0, y0] = snap(min, scale).map(pixel_of);
    let [x1, y1] = snap(max, scale).map(pixel_of);
    let clamp = |v: i64, size: u32| v.clamp(0, size as i64) as u32;
    let rect = PixelRect {
        x0: clamp(x0, width),
        y0: clamp(y0, height),
        x1: clamp(x1 + 1, width),
        y1: clamp(y1 + 1, height),
    };
    (rect.width() > 0 && rect.height() > 0).then_some(rect)
}

/// The box of the corners of `triangles` (screen positions of `vertices`), NaN counted as
/// 0. Snapping is monotonic, so the box snapped is the box of the snapped corners.
fn corner_box(vertices: &[SurfaceVertex], triangles: &[SurfaceTriangle]) -> (Vec2, Vec2) {
    // Each triangle's corners are combined first, and two triangles at a time go into two
    // boxes: a chain of one `min` per corner waits on each one's latency.
    let corner = |i: u32| {
        let p = vertices[i as usize].screen;
        Vec2::select(p.is_nan_mask(), Vec2::ZERO, p)
    };
    let corners = |t: &SurfaceTriangle| {
        let [a, b, c] = t.vertices.map(corner);
        (a.min(b).min(c), a.max(b).max(c))
    };
    let mut boxes = [(Vec2::INFINITY, Vec2::NEG_INFINITY); 2];
    let pairs = triangles.chunks_exact(2);
    let last = pairs.remainder().first();
    for pair in pairs {
        for (t, (min, max)) in pair.iter().zip(&mut boxes) {
            let (lo, hi) = corners(t);
            *min = min.min(lo);
            *max = max.max(hi);
        }
    }
    if let Some(t) = last {
        let (lo, hi) = corners(t);
        boxes[0] = (boxes[0].0.min(lo), boxes[0].1.max(hi));
    }
    (boxes[0].0.min(boxes[1].0), boxes[0].1.max(boxes[1].1))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::camera::{Camera, Projection};
    use crate::display::ShadingMode;
    use crate::geometry::Transform;
    use crate::lighting::random::{self, Rng};
    use crate::lighting::{Light, Material, to_rgb8};
    use crate::{Figure, Object, geometry};

    use crate::workers::Backwards;

    fn surface() -> Surface {
        let figure = Figure::new(120.0, 90.0)
            .light(Light::point(glam::vec3(2.0, 3.0, 4.0)))
            .object(Object::new(geometry::torus(0.7, 0.3, 24, 12)).material(Material::DEFAULT));
        match figure.display_list().shapes.into_iter().next() {
            Some(crate::display::Shape::Surface(s)) => *s,
            _ => panic!("the figure has a surface"),
        }
    }

    /// What the scalar model gives at each pixel centre of a `width × height` image:
    /// the triangle the depth buffer shows, its perspective-correct barycentric weights
    /// from exact edge values, and [`crate::display::TriangleShading::color_at`] (through
    /// `light_terms`), then the same occlusion-edge anti-aliasing (which samples the
    /// scalar model too).
    fn scalar_reference(surface: &Surface, width: u32, height: u32) -> Vec<[u8; 4]> {
        use setup::{ExactTriangle, SUBPIXEL};
        // With the border the strips have: a row and a column past the image.
        let grown = PixelRect::image(width + 1, height + 1);
        let depth = depth_buffer(surface, 1.0, grown);
        let mut out = vec![[0; 4]; width as usize * height as usize];
        for y in 0..height {
            for x in 0..width {
                let Some((index, _)) = depth.at(x, y) else {
                    continue;
                };
                let triangle = &surface.triangles[index];
                let exact = ExactTriangle::new(surface, triangle, 1.0).expect("it has area");
                let centre = [x, y].map(|v| i64::from(v) * SUBPIXEL + SUBPIXEL / 2);
                let bary = exact.perspective(exact.screen_bary(centre));
                let [r, g, b] = to_rgb8(surface.triangle_shading(triangle).color_at(bary));
                out[(y * width + x) as usize] = [r, g, b, 255];
            }
        }
        // How many triangles cover each centre of `grown`, by their exact edge values.
        let mut covers = vec![0u32; grown.width() as usize * grown.height() as usize];
        for triangle in &surface.triangles {
            let Some(exact) = ExactTriangle::new(surface, triangle, 1.0) else {
                continue;
            };
            let corners = triangle
                .vertices
                .map(|i| surface.vertices[i as usize].screen);
            let (lo, hi) = (
                corners[0].min(corners[1]).min(corners[2]),
                corners[0].max(corners[1]).max(corners[2]),
            );
            let clamp = |v: f32, end: u32| (v.floor().max(0.0) as u32).min(end);
            for y in clamp(lo.y - 1.0, grown.y1)..clamp(hi.y + 2.0, grown.y1) {
                for x in clamp(lo.x - 1.0, grown.x1)..clamp(hi.x + 2.0, grown.x1) {
                    let centre = [x, y].map(|v| i64::from(v) * SUBPIXEL + SUBPIXEL / 2);
                    if exact.covers(centre) {
                        covers[(y * grown.width() + x) as usize] += 1;
                    }
                }
            }
        }
        let twice: Vec<bool> = covers.iter().map(|&n| n > 1).collect();
        let image = PixelRect::image(width, height);
        let owners = &depth.triangles;
        edges::smooth_occlusion_edges(surface, 1.0, owners, &twice, grown, image, &mut out);
        out
    }

    /// A random figure: up to three meshes with random placements, materials, shading
    /// modes and formulas, lights of every kind, a perspective or orthographic camera.
    fn random_figure(rng: &mut Rng, scene: usize) -> Figure {
        let projection = if scene % 3 == 2 {
            Projection::Orthographic {
                height: rng.range(2.5, 5.0),
            }
        } else {
            Projection::Perspective {
                fov_y_deg: rng.range(20.0, 60.0),
            }
        };
        let camera = Camera {
            eye: rng.direction() * rng.range(4.0, 8.0),
            projection,
            ..Camera::default()
        };
        let mut figure = Figure::new(rng.range(60.0, 200.0), rng.range(60.0, 160.0)).camera(camera);
        for light in random::lights(rng, scene, glam::Vec3::ZERO) {
            figure = figure.light(light);
        }
        for k in 0..1 + rng.below(3) {
            let mesh = match rng.below(5) {
                0 => geometry::sphere(8 + rng.below(40) as u32, 8 + rng.below(60) as u32),
                1 => geometry::torus(0.7, 0.3, 24, 12),
                2 => geometry::cube(),
                3 => geometry::icosphere(rng.below(4) as u32),
                _ => geometry::cylinder(6 + rng.below(30) as u32),
            };
            // Mostly per-pixel shading, the subject of the comparison.
            let shading = [
                ShadingMode::Phong,
                ShadingMode::Phong,
                ShadingMode::Gouraud,
                ShadingMode::Flat,
            ][rng.below(4)];
            let transform = Transform {
                translate: rng.direction() * rng.range(0.0, 1.2),
                rotate_deg: glam::vec3(
                    rng.range(0.0, 360.0),
                    rng.range(0.0, 360.0),
                    rng.range(0.0, 360.0),
                ),
                scale: glam::vec3(
                    rng.range(0.4, 1.3),
                    rng.range(0.4, 1.3),
                    rng.range(0.4, 1.3),
                ),
            };
            figure = figure.object(
                Object::new(mesh)
                    .material(random::material(rng))
                    .shading(shading)
                    .illumination(random::illumination(rng, scene / 4 + k))
                    .transform(transform),
            );
        }
        figure
    }

    #[test]
    fn lanes_agree_with_the_scalar_model_at_every_pixel_of_random_scenes() {
        let mut rng = Rng::new(7);
        let (mut shaded, mut worst) = (0usize, 0u8);
        for scene in 0..96 {
            let figure = random_figure(&mut rng, scene);
            let (width, height) = (figure.size.x.ceil() as u32, figure.size.y.ceil() as u32);
            for shape in figure.display_list().shapes {
                let crate::display::Shape::Surface(surface) = shape else {
                    continue;
                };
                let image = rasterize(&surface, width, height, 1.0);
                let baseline = Rasterizer::new().with_simd(Simd::Baseline);
                let mut portable = vec![[0; 4]; image.pixels.len()];
                let mut threads = baseline.clone();
                baseline.clone().rasterize_into(
                    &surface,
                    1.0,
                    PixelRect::image(width, height),
                    &mut portable,
                );
                assert_eq!(
                    portable, image.pixels,
                    "scene {scene}: baseline and best lanes"
                );
                // Three jobs on three threads, which take the strips as they come.
                let mut split = vec![[0; 4]; image.pixels.len()];
                let region = PixelRect::image(width, height);
                let targets = strip_targets(region, 3, &mut split);
                let jobs = threads.jobs(&surface, 1.0, region, targets, &copy_strip, &Backwards(3));
                std::thread::scope(|scope| {
                    for job in jobs {
                        scope.spawn(move || job.run());
                    }
                });
                assert_eq!(split, image.pixels, "scene {scene}: three jobs");
                let reference = scalar_reference(&surface, width, height);
                for (i, (lanes, scalar)) in image.pixels.iter().zip(&reference).enumerate() {
                    let (x, y) = (i as u32 % width, i as u32 / width);
                    assert_eq!(lanes[3], scalar[3], "scene {scene}: coverage at ({x}, {y})");
                    for c in 0..3 {
                        let difference = lanes[c].abs_diff(scalar[c]);
                        worst = worst.max(difference);
                        assert!(
                            difference <= 1,
                            "scene {scene}: ({x}, {y}) is {lanes:?}, the scalar model gives {scalar:?}"
                        );
                    }
                    shaded += usize::from(scalar[3] == 255);
                }
            }
        }
        assert!(shaded > 300_000, "only {shaded} pixels were covered");
        assert!(worst <= 1);
    }

    #[test]
    fn vanishing_normals_fall_back_to_each_triangles_face_normal() {
        // Zero vertex normals interpolate to zero everywhere: every lane takes the face
        // normal of its own triangle, in runs of one triangle and of several.
        let mut s = surface();
        for v in &mut s.vertices {
            v.eye_normal = glam::Vec3::ZERO;
        }
        for object in &mut s.objects {
            object.shading = ShadingMode::Phong;
        }
        let image = rasterize(&s, 120, 90, 1.0);
        let reference = scalar_reference(&s, 120, 90);
        let mut shaded = 0;
        for (lanes, scalar) in image.pixels.iter().zip(&reference) {
            assert_eq!(lanes[3], scalar[3]);
            for c in 0..3 {
                assert!(
                    lanes[c].abs_diff(scalar[c]) <= 1,
                    "{lanes:?} against {scalar:?}"
                );
            }
            shaded += usize::from(scalar[3] == 255);
        }
        assert!(shaded > 1000, "only {shaded} pixels were covered");
        // Faceted: the face normals differ, so neighbouring triangles differ in colour.
        let colours: std::collections::HashSet<[u8; 4]> = image.pixels.iter().copied().collect();
        assert!(colours.len() > 50, "{} colours", colours.len());
    }

    #[test]
    fn bands_join_into_the_whole_image() {
        let s = surface();
        let whole = rasterize(&s, 120, 90, 1.0);
        let joined: Vec<[u8; 4]> = [0..17, 17..50, 50..90]
            .into_iter()
            .flat_map(|rows| {
                let band = PixelRect {
                    x0: 0,
                    y0: rows.start,
                    x1: 120,
                    y1: rows.end,
                };
                rasterize_region(&s, 1.0, band).pixels
            })
            .collect();
        assert_eq!(joined, whole.pixels);
        assert!(whole.pixels.iter().filter(|p| p[3] == 255).count() > 1000);
    }

    #[test]
    fn occlusion_edges_do_not_depend_on_where_the_strips_fall() {
        // The teapot's spout and handle pass in front of its body, and at places a
        // silhouette of the body meets one of theirs. Regions starting at every row of a
        // strip, and wide ones (shorter strips), cut the image into strips differently.
        let path = std::path::Path::new("diagrams/toon-outlines.toml");
        let figure = crate::diagram::load(path).expect("the bundled diagram loads");
        let list = figure.display_list();
        let (width, height) = (list.size.x as u32, list.size.y as u32);
        let Some(crate::display::Shape::Surface(s)) =
            (list.shapes.iter()).find(|shape| matches!(shape, crate::display::Shape::Surface(_)))
        else {
            panic!("the figure has a surface");
        };
        let whole = rasterize(s, width, height, 1.0);
        let regions = (0..64)
            .map(|y0| (y0, width))
            .chain([(0, 1600), (5, 2100), (40, 3300)]);
        for (y0, x1) in regions {
            let region = PixelRect {
                x0: 0,
                y0,
                x1,
                y1: height,
            };
            let part = rasterize_region(s, 1.0, region);
            for y in y0..height {
                for x in 0..width {
                    assert_eq!(
                        part.pixel(x, y - y0),
                        whole.pixel(x, y),
                        "({x}, {y}) in the region from row {y0}, {x1} columns wide"
                    );
                }
            }
        }
    }

    #[test]
    fn vertices_snapped_and_triangles_binned_in_jobs_give_the_same_image() {
        // Enough triangles for three jobs of binning and of the covered region, and the
        // vertices for three jobs of snapping.
        let figure = Figure::new(160.0, 120.0)
            .light(Light::point(glam::vec3(2.0, 3.0, 4.0)))
            .object(Object::new(geometry::sphere(256, 384)).shading(ShadingMode::Gouraud));
        let list = figure.display_list();
        let Some(crate::display::Shape::Surface(s)) = list.shapes.first() else {
            panic!("the figure has a surface");
        };
        assert!(
            s.triangles.len() > 3 * PER_JOB && s.vertices.len() > 3 * PER_JOB,
            "{} triangles, {} vertices",
            s.triangles.len(),
            s.vertices.len()
        );
        let whole = rasterize(s, 160, 120, 1.0);
        let region = covered_region(s, 160, 120, 1.0).expect("the sphere is on the canvas");
        assert_eq!(
            covered_region_with(s, 160, 120, 1.0, &Backwards(3)),
            Some(region)
        );
        let mut rasterizer = Rasterizer::new();
        for workers in [&Backwards(3) as &dyn Workers, &Backwards(2), &OneThread] {
            let mut pixels = vec![[0; 4]; region.width() as usize * region.height() as usize];
            let targets = strip_targets(region, workers.threads(), &mut pixels);
            for job in rasterizer.jobs(s, 1.0, region, targets, &copy_strip, workers) {
                job.run();
            }
            assert_eq!(rasterizer.bin_parts, workers.threads());
            let crop = rasterize_region(s, 1.0, region);
            assert_eq!(pixels, crop.pixels, "{} jobs", workers.threads());
        }
        assert!(whole.pixels.iter().filter(|p| p[3] == 255).count() > 5000);
    }

    #[test]
    fn vertices_snapped_in_lanes_are_snapped_one_at_a_time() {
        // Coordinates of every kind: halves of a fixed-point step either way (where the
        // rounding turns), large, beyond the snapping limit, infinite and NaN; counts that
        // are not whole sets of lanes.
        let mut rng = Rng::new(23);
        let mut coordinate = |scale: f32| -> f32 {
            let step = 1.0 / (setup::SUBPIXEL as f32 * scale);
            match rng.below(8) {
                0 => (rng.below(4000) as f32 - 2000.0 + 0.5) * step,
                1 => (rng.below(4000) as f32 - 2000.0) * step,
                2 => rng.range(-1.0, 1.0) * 1e7,
                3 => rng.range(-1.0, 1.0) * 1e30,
                4 => [f32::INFINITY, f32::NEG_INFINITY, f32::NAN][rng.below(3)],
                _ => rng.range(-50.0, 600.0),
            }
        };
        for count in [0, 1, 7, 8, 9, 100, 1003, 50_001] {
            for scale in [1.0, 2.5, 0.37] {
                let mut s = surface();
                s.vertices.truncate(1);
                s.vertices.resize(count, s.vertices[0]);
                for v in &mut s.vertices {
                    v.screen = glam::vec2(coordinate(scale), coordinate(scale));
                }
                let mut snapped = Vec::new();
                snap_vertices(&s, scale, &mut snapped, &OneThread);
                let one_at_a_time: Vec<[i64; 2]> =
                    s.vertices.iter().map(|v| snap(v.screen, scale)).collect();
                assert_eq!(snapped, one_at_a_time, "{count} vertices at {scale}");
                // In jobs, into a list left longer by a larger frame.
                snapped.extend([[7, 7]; 3]);
                snap_vertices(&s, scale, &mut snapped, &Backwards(3));
                assert_eq!(
                    snapped, one_at_a_time,
                    "{count} vertices at {scale}, 3 jobs"
                );
            }
        }
    }

    #[test]
    fn the_covered_region_is_the_box_of_the_triangles_snapped_vertices() {
        // Each vertex's pixel, snapped one by one: the definition the box is taken from.
        let by_vertex = |s: &Surface, scale: f32| {
            let pixels: Vec<[i64; 2]> = s
                .triangles
                .iter()
                .flat_map(|t| t.vertices)
                .map(|i| snap(s.vertices[i as usize].screen, scale).map(pixel_of))
                .collect();
            let low = |k: usize| pixels.iter().map(|p| p[k]).min().unwrap();
            let high = |k: usize| pixels.iter().map(|p| p[k]).max().unwrap();
            let clamp = |v: i64, size: i64| v.clamp(0, size) as u32;
            PixelRect {
                x0: clamp(low(0), 500),
                y0: clamp(low(1), 400),
                x1: clamp(high(0) + 1, 500),
                y1: clamp(high(1) + 1, 400),
            }
        };
        let mut s = surface();
        for scale in [1.0, 2.5] {
            assert_eq!(
                covered_region(&s, 500, 400, scale),
                Some(by_vertex(&s, scale))
            );
        }
        // The first triangles alone, odd and even counts (the box takes them in pairs),
        // the last one reaching furthest.
        for count in 1..=9 {
            let mut first = s.clone();
            first.triangles.truncate(count);
            let last = first.triangles[count - 1].vertices[0] as usize;
            first.vertices[last].screen += glam::vec2(60.0 + count as f32, 40.0);
            assert_eq!(
                covered_region(&first, 500, 400, 1.0),
                Some(by_vertex(&first, 1.0)),
                "{count} triangles"
            );
        }
        // A vertex at NaN snaps to the origin; one at infinity to the snapping limit.
        let [a, b, ..] = s.triangles[0].vertices;
        s.vertices[a as usize].screen = glam::vec2(f32::NAN, 30.0);
        s.vertices[b as usize].screen = glam::vec2(50.0, f32::INFINITY);
        let region = covered_region(&s, 500, 400, 1.0);
        assert_eq!(region, Some(by_vertex(&s, 1.0)));
        assert_eq!(region.map(|r| (r.x0, r.y1)), Some((0, 400)));
    }

    #[test]
    fn the_covered_region_rasterized_alone_is_the_crop_of_the_whole_image() {
        let s = surface();
        let whole = rasterize(&s, 120, 90, 1.0);
        let region = covered_region(&s, 120, 90, 1.0).expect("the torus is on the canvas");
        assert!(region.width() < 120 && region.height() < 90);
        let crop = rasterize_region(&s, 1.0, region);
        for y in 0..90 {
            for x in 0..120 {
                let inside =
                    (region.x0..region.x1).contains(&x) && (region.y0..region.y1).contains(&y);
                let expected = whole.pixel(x, y);
                if inside {
                    assert_eq!(
                        crop.pixel(x - region.x0, y - region.y0),
                        expected,
                        "({x}, {y})"
                    );
                } else {
                    assert_eq!(expected, [0; 4], "({x}, {y}) is covered outside the region");
                }
            }
        }
        let off_canvas = {
            let mut t = s.clone();
            t.translate(glam::vec2(500.0, 0.0));
            t
        };
        assert_eq!(covered_region(&off_canvas, 120, 90, 1.0), None);
    }

    #[test]
    fn absurd_coordinates_do_not_overflow() {
        let mut s = surface();
        let far = [f32::MAX, -f32::MAX, 1e30, -1e30, f32::INFINITY, f32::NAN];
        for (i, v) in s.vertices.iter_mut().enumerate() {
            v.screen = glam::vec2(far[i % far.len()], far[(i + 1) % far.len()]);
        }
        let image = rasterize(&s, 64, 48, 1.0);
        assert_eq!(image.pixels.len(), 64 * 48);
        // A triangle far larger than the clamp still covers the whole image once clamped.
        let mut huge = surface();
        huge.triangles.truncate(1);
        let [a, b, c] = huge.triangles[0].vertices.map(|i| i as usize);
        huge.vertices[a].screen = glam::vec2(-1e12, -1e12);
        huge.vertices[b].screen = glam::vec2(1e12, 100.0);
        huge.vertices[c].screen = glam::vec2(-1e12, 1e12);
        if huge.signed_area(&huge.triangles[0]) < 0.0 {
            huge.triangles[0].vertices.swap(1, 2);
        }
        let image = rasterize(&huge, 64, 48, 1.0);
        assert!(
            image.pixels.iter().all(|p| p[3] == 255),
            "the image is covered"
        );
    }

    /// A row of owners read at once is what `triangle_at` gives pixel by pixel, also for
    /// rows and columns outside the sampled region.
    #[test]
    fn owners_in_a_row_are_the_triangles_shown_at_each_pixel() {
        let surface = surface();
        let visibility = Visibility::new(&surface);
        let mut row = Vec::new();
        let mut shown = 0;
        for y in -3..95 {
            for (x, count) in [(-3, 130), (40, 7), (118, 9), (200, 4), (-9, 5)] {
                visibility.owners_in_row(y, x, count, &mut row);
                let one_by_one: Vec<u32> = (x..x + count as i64)
                    .map(|x| {
                        let centre = glam::DVec2::new(x as f64 + 0.5, y as f64 + 0.5);
                        visibility.triangle_at(centre).map_or(0, |t| t as u32 + 1)
                    })
                    .collect();
                assert_eq!(row, one_by_one, "row {y} from column {x}");
                shown += row.iter().filter(|&&t| t > 0).count();
            }
        }
        assert!(shown > 1000, "{shown} pixels show a triangle");
    }

    #[test]
    fn dilation_takes_the_first_covered_neighbour_in_row_order() {
        let mut image = RasterImage {
            width: 4,
            height: 3,
            pixels: vec![[0; 4]; 12],
        };
        // Covered: (1, 0) red and (2, 2) blue; (1, 1) and (2, 1) touch both.
        image.pixels[1] = [255, 0, 0, 255];
        image.pixels[10] = [0, 0, 255, 255];
        image.dilate();
        let red = [255, 0, 0, 0];
        let blue = [0, 0, 255, 0];
        assert_eq!(image.pixel(1, 1), red);
        assert_eq!(image.pixel(2, 1), red);
        assert_eq!(image.pixel(3, 1), blue);
        assert_eq!(image.pixel(3, 0), [0; 4]);
        assert_eq!(image.pixel(0, 2), [0; 4]);
        assert_eq!(image.pixel(1, 2), blue);
    }

    #[test]
    fn dilation_fills_only_the_ring_around_coverage() {
        let mut image = RasterImage {
            width: 5,
            height: 5,
            pixels: vec![[0; 4]; 25],
        };
        image.pixels[12] = [10, 20, 30, 255];
        image.dilate();
        let ring = image
            .pixels
            .iter()
            .filter(|p| **p == [10, 20, 30, 0])
            .count();
        assert_eq!(ring, 8);
        assert_eq!(image.pixels[0], [0; 4]);
        assert_eq!(image.pixels[12], [10, 20, 30, 255]);
    }
}
