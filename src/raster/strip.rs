//! The strip rasterizer: visibility first, shading second, [`LANES`] pixels at a time.
//!
//! The image is cut into strips of rows ([`Cut`]: their buffers stay in the L2 cache).
//! For each strip:
//!
//! 1. Every triangle overlapping it is set up ([`Triangle`]).
//! 2. **Visibility**: each triangle's covered pixel centres are found row by row (small
//!    triangles test their bounding-box row [`LANES`] pixels at a time; larger ones get
//!    the exact span of each row from their edge functions, so slivers cost what they
//!    cover) and depth-tested, leaving the nearest triangle's id and depth per pixel.
//! 3. **Shading**: each pixel is shaded exactly once, whatever the overdraw: runs of
//!    [`LANES`] pixels, 4 × 2 ([`Tile`]), whose lanes take the attributes of the triangle
//!    they show (in a run crossing several triangles each lane selects its triangle's
//!    plane coefficients, and the planes are evaluated once), then one call of the lane
//!    kernel ([`LaneShader`]) per object in the run.
//!    A strip whose triangles are all flat skips this: each pixel looks its triangle's
//!    colour up.
//! 4. Where a pixel centre was covered twice in the strip (one part of the surface in
//!    front of another), the triangles covering each centre are counted, and occlusion
//!    edges next to a centre covered twice are anti-aliased ([`super::edges`]).
//!
//! Each pixel's value depends only on the surface: planes are relative to a point fixed
//! per triangle and evaluated per lane the same way wherever the run starts, so strips,
//! regions and threads give identical bytes. The hot loops run with AVX2 where the CPU has
//! it, portable lanes elsewhere ([`crate::lanes`]), with identical results.

use std::sync::Mutex;

use glam::{Vec2, Vec3};

use super::edges::smooth_occlusion_edges;
use super::setup::{Fill, Triangle, pixel_of};
use super::{PixelRect, Simd};
use crate::display::{Surface, SurfaceTriangle};
use crate::lanes::{F32s, I32s, Isa, Kernel, LANES, Lanes, Mask, Portable, Vec3s};
use crate::lighting::{LaneShader, SurfacePoints, to_rgba8, unit_to_rgba8};
use crate::workers::{Workers, job_count, lock};

/// About how many bytes a strip's buffers take: its visibility buffer (depth and id) and
/// its pixels, 12 bytes a pixel. Small enough for the L2 cache (1 MiB a core on recent
/// CPUs), and as large as that allows: a triangle over two strips is set up and scanned
/// in both, and at 1024 columns rows of 64 rather than 32 take 2 % fewer instructions.
const STRIP_BYTES: u32 = 768 << 10;

/// Strips per job a region shared by several jobs is cut into at least, where strips of
/// [`MIN_STRIP_ROWS`] allow: the jobs take strips from one queue, and of a small surface
/// in three strips, one job of two does two while the other waits.
const STRIPS_PER_JOB: u32 = 4;

/// Fewest rows of a strip.
const MIN_STRIP_ROWS: u32 = 16;

/// How a region is cut into strips of rows, top to bottom: all as tall as
/// [`STRIP_BYTES`] allows (16 to 64 rows), but the last; when several jobs share the
/// region, short enough for [`STRIPS_PER_JOB`] strips a job. Every cut gives the same
/// pixels.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct Cut {
    region: PixelRect,
    rows: u32,
}

impl Cut {
    /// The cut of `region` for `jobs` jobs.
    pub fn new(region: PixelRect, jobs: usize) -> Self {
        let cache = (STRIP_BYTES / (12 * region.width().max(1))).clamp(MIN_STRIP_ROWS, 64);
        let rows = if jobs > 1 {
            let strips = STRIPS_PER_JOB.saturating_mul(u32::try_from(jobs).unwrap_or(u32::MAX));
            cache.min(region.height().div_ceil(strips).max(MIN_STRIP_ROWS))
        } else {
            cache
        };
        Self { region, rows }
    }

    /// The region cut.
    pub fn region(self) -> PixelRect {
        self.region
    }

    /// Rows per strip (the last may have fewer).
    pub fn rows(self) -> u32 {
        self.rows
    }

    /// How many strips there are.
    pub fn count(self) -> u32 {
        self.region.height().div_ceil(self.rows)
    }

    /// The rows `y0..y1` of strip `strip`.
    pub fn strip(self, strip: u32) -> (u32, u32) {
        let y0 = self.region.y0 + strip * self.rows;
        (y0, (y0 + self.rows).min(self.region.y1))
    }
}

/// What every worker of one frame reads.
#[derive(Clone, Copy)]
pub(super) struct Frame<'a> {
    pub surface: &'a Surface,
    pub scale: f32,
    /// Each surface vertex's screen position at `scale` in fixed point
    /// ([`super::setup::snap`]), snapped once per frame.
    pub snapped: &'a [[i64; 2]],
    /// The pixels being rasterized, and how they are cut into strips.
    pub cut: Cut,
    /// Per part of the surface's triangles and strip of the region, the part's triangles
    /// overlapping the strip ([`bin`]).
    pub bins: &'a [Vec<Vec<u32>>],
    /// One prepared kernel per object of the surface.
    pub shaders: &'a [LaneShader],
    /// Only x86-64 has a choice of instruction sets.
    #[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))]
    pub simd: Simd,
    /// The surface's [`Surface::eye_from_screen`] per pixel (`p.x/w = a.x·column + b.x`,
    /// `p.y/w = a.y·row + b.y` at pixel centres), when every drawn vertex is
    /// perspective-correct: then Phong pixels take their position from `1/w`.
    pub eye_from_pixel: Option<(Vec2, Vec2)>,
}

impl Frame<'_> {
    /// How many strips the region has.
    pub fn strips(&self) -> u32 {
        self.cut.count()
    }

    /// The rows of strip `strip`.
    pub fn strip_rows(&self, strip: u32) -> (u32, u32) {
        self.cut.strip(strip)
    }

    /// The triangles overlapping strip `strip`, in surface order.
    pub fn bin(&self, strip: usize) -> Bin<'_> {
        Bin {
            parts: self.bins,
            strip,
        }
    }
}

/// The triangles overlapping a strip: the strip's list of each part of [`Frame::bins`].
#[derive(Clone, Copy)]
pub(super) struct Bin<'a> {
    parts: &'a [Vec<Vec<u32>>],
    strip: usize,
}

impl<'a> Bin<'a> {
    /// How many triangles there are.
    fn len(self) -> usize {
        self.parts.iter().map(|part| part[self.strip].len()).sum()
    }

    /// The triangles in lists, one per part, in surface order.
    fn lists(self) -> impl Iterator<Item = &'a [u32]> {
        (self.parts.iter()).map(move |part| part[self.strip].as_slice())
    }
}

/// One worker's buffers, kept from frame to frame. Aligned to two cache lines (a line and
/// the one the CPU fetches with it): the workers of a frame sit side by side in one vector,
/// and without it one worker's list lengths, written at every triangle, would share a
/// line with the next worker's.
#[derive(Clone, Debug, Default)]
#[repr(align(128))]
pub(super) struct Worker {
    /// The current strip's set-up triangles.
    triangles: Vec<Triangle>,
    /// Visibility buffer of the current strip, with a border of one pixel: depth, and the
    /// index in `triangles` plus one (0: nothing).
    depth: Vec<f32>,
    ids: Vec<i32>,
    /// Surface triangle plus one per pixel, for the occlusion-edge pass.
    owners: Vec<u32>,
    /// Per pixel, whether its centre is covered by two triangles or more, for the
    /// occlusion-edge pass.
    twice: Vec<bool>,
    lookup: Lookup,
    /// The pixels of the current strip's rows: small enough to stay in the L2 cache
    /// until whoever takes the strip has used them.
    pixels: Vec<[u8; 4]>,
}

/// A strip's visibility buffer: `stride` values per row (the row plus [`LANES`] of slack
/// for the last run), rows of `bounds`.
struct Buffer<'a> {
    bounds: PixelRect,
    stride: usize,
    depth: &'a mut [f32],
    ids: &'a mut [i32],
}

impl Worker {
    /// Rasterizes strip `strip`: its rows of the region, row by row.
    pub fn strip(&mut self, frame: &Frame, strip: u32) -> &[[u8; 4]] {
        let (y0, y1) = frame.strip_rows(strip);
        let region = frame.cut.region();
        let bounds = PixelRect {
            x0: region.x0.saturating_sub(1),
            y0: y0.saturating_sub(1),
            x1: region.x1.saturating_add(1),
            y1: y1.saturating_add(1),
        };
        let rows = PixelRect { y0, y1, ..region };
        // Every pixel of the rows is written: no need to clear.
        self.pixels
            .resize(rows.width() as usize * rows.height() as usize, [0; 4]);
        let overlap = rasterize_strip(Strip {
            frame,
            bin: frame.bin(strip as usize),
            bounds,
            worker: self,
            rows,
        });
        // Occlusion edges are smoothed only next to a centre covered twice: only a strip
        // that has one counts its covers and looks for edges.
        if overlap {
            let stride = stride(bounds);
            let width = bounds.width() as usize;
            self.owners.clear();
            for y in 0..bounds.height() as usize {
                let row = &self.ids[y * stride..][..width];
                self.owners.extend(row.iter().map(|&id| {
                    if id > 0 {
                        self.triangles[id as usize - 1].index + 1
                    } else {
                        0
                    }
                }));
            }
            depth_only(Depth {
                frame,
                bin: frame.bin(strip as usize),
                bounds,
                worker: self,
                pass: DepthPass::CoverCounts,
            });
            self.twice.clear();
            for y in 0..bounds.height() as usize {
                let row = &self.ids[y * stride..][..width];
                self.twice.extend(row.iter().map(|&count| count > 1));
            }
            let (owners, twice, out) = (&self.owners, &self.twice, &mut self.pixels);
            smooth_occlusion_edges(frame.surface, frame.scale, owners, twice, bounds, rows, out);
        }
        &self.pixels
    }

    /// The depth buffer of `rows` (no border) of strip `strip`: for each pixel the
    /// surface triangle plus one (0: none) and, if asked, its depth; adds each triangle's
    /// covered pixel centres to `covered`, if given.
    pub fn depth_rows(
        &mut self,
        frame: &Frame,
        strip: usize,
        rows: PixelRect,
        ids: &mut [u32],
        mut depths: Option<&mut [f32]>,
        covered: Option<&mut [u32]>,
    ) {
        depth_only(Depth {
            frame,
            bin: frame.bin(strip),
            bounds: rows,
            worker: self,
            pass: DepthPass::Nearest(covered),
        });
        let stride = stride(rows);
        let width = rows.width() as usize;
        for y in 0..rows.height() as usize {
            for x in 0..width {
                let id = self.ids[y * stride + x];
                ids[y * width + x] = if id > 0 {
                    self.triangles[id as usize - 1].index + 1
                } else {
                    0
                };
                if let Some(depths) = depths.as_deref_mut() {
                    depths[y * width + x] = self.depth[y * stride + x];
                }
            }
        }
    }
}

/// Distributes the triangles of `surface` (vertices `snapped`, see [`Frame::snapped`])
/// over the strips of `cut`, in parts of consecutive triangles binned by jobs on
/// `workers`: `bins[k][s]` gets the triangles of part `k` overlapping strip `s`, in
/// surface order. Returns how many parts there are; the strip's triangles are those of
/// every part in turn ([`Frame::bin`]). Done once per frame, for all of its jobs.
pub(super) fn bin(
    surface: &Surface,
    snapped: &[[i64; 2]],
    cut: Cut,
    bins: &mut Vec<Vec<Vec<u32>>>,
    workers: &dyn Workers,
) -> usize {
    let strips = cut.count() as usize;
    let triangles = &surface.triangles;
    let chunk = triangles
        .len()
        .div_ceil(job_count(workers, triangles.len(), super::PER_JOB))
        .max(1);
    let parts = triangles.len().div_ceil(chunk).max(1);
    // Longer lists are kept, with their buffers, for larger frames.
    if bins.len() < parts {
        bins.resize_with(parts, Vec::new);
    }
    let jobs: Vec<Mutex<&mut Vec<Vec<u32>>>> =
        bins.iter_mut().take(parts).map(Mutex::new).collect();
    workers.run(parts, &|k| {
        let mut guard = lock(&jobs[k]);
        let bins: &mut Vec<Vec<u32>> = &mut guard;
        bins.resize_with(strips.max(bins.len()), Vec::new);
        for bin in bins.iter_mut() {
            bin.clear();
        }
        let first = (k * chunk).min(triangles.len());
        let part = &triangles[first..triangles.len().min(first + chunk)];
        bin_part(part, first, snapped, cut, bins);
    });
    parts
}

/// Bins `triangles`, the surface's from index `first` on, over the strips of `cut` (see
/// [`bin`]).
fn bin_part(
    triangles: &[SurfaceTriangle],
    first: usize,
    snapped: &[[i64; 2]],
    cut: Cut,
    bins: &mut [Vec<u32>],
) {
    let (y0, last) = (i64::from(cut.region.y0), i64::from(cut.count()) - 1);
    let rows = i64::from(cut.rows());
    for (index, triangle) in (first..).zip(triangles) {
        let [a, b, c] = triangle.vertices.map(|i| snapped[i as usize][1]);
        let (top, bottom) = (pixel_of(a.min(b).min(c)), pixel_of(a.max(b).max(c)));
        // Strips whose rows, with a border row on each side, meet the triangle's.
        let first = (top - y0 - 1).div_euclid(rows).max(0);
        let end = (bottom + 1 - y0).div_euclid(rows).min(last);
        for strip in first..=end {
            bins[strip as usize].push(index as u32);
        }
    }
}

/// The values per row of the visibility buffer over `bounds`: the row plus [`LANES`] of
/// slack for the last run.
fn stride(bounds: PixelRect) -> usize {
    bounds.width() as usize + LANES
}

/// Sets up the triangles of `bin` for the pixels of `bounds` into `triangles`, and clears
/// the visibility buffer (`depth`, `ids`) over `bounds`. Inlined into the lane kernels, so
/// that the set-up's attribute lanes use their instructions (the same bits).
#[inline(always)]
fn begin<'a>(
    frame: &Frame,
    bin: Bin,
    bounds: PixelRect,
    triangles: &mut Vec<Triangle>,
    depth: &'a mut Vec<f32>,
    ids: &'a mut Vec<i32>,
) -> Buffer<'a> {
    triangles.clear();
    triangles.reserve(bin.len());
    for list in bin.lists() {
        for &t in list {
            if let Some(triangle) = Triangle::new(frame.surface, t, frame.snapped, bounds) {
                triangles.push(triangle);
            }
        }
    }
    let stride = stride(bounds);
    let size = stride * bounds.height() as usize;
    depth.clear();
    depth.resize(size, f32::INFINITY);
    ids.clear();
    ids.resize(size, 0);
    Buffer {
        bounds,
        stride,
        depth,
        ids,
    }
}

/// Set-up, visibility and shading of one strip (see [`Strip`]); returns whether some
/// pixel centre of its buffer was covered twice. With AVX2 where [`Simd::Best`] allows it,
/// else portable lanes.
fn rasterize_strip(strip: Strip) -> bool {
    #[cfg(target_arch = "x86_64")]
    if strip.frame.simd == Simd::Best
        && let Some(isa) = crate::lanes::Avx2::detect()
    {
        return isa.run(strip);
    }
    strip.run_with(Portable)
}

/// The arguments of [`rasterize_strip`]: the triangles of `bin` are set up for the pixels
/// of `bounds` (the strip's rows with a border) into `worker`'s buffers, and `rows` are
/// shaded into its pixels.
struct Strip<'a> {
    frame: &'a Frame<'a>,
    bin: Bin<'a>,
    bounds: PixelRect,
    worker: &'a mut Worker,
    rows: PixelRect,
}

impl Kernel for Strip<'_> {
    type Output = bool;
    #[inline(always)]
    fn run_with<S: Isa>(self, isa: S) -> bool {
        let Worker {
            triangles,
            depth,
            ids,
            lookup,
            pixels,
            ..
        } = self.worker;
        let mut buffer = begin(self.frame, self.bin, self.bounds, triangles, depth, ids);
        lookup.fill(triangles);
        let overlap = visibility::<S, false, false>(isa, triangles, &mut buffer, &mut []);
        shade(
            isa, self.frame, triangles, lookup, &buffer, self.rows, pixels,
        );
        overlap
    }
}

/// Per triangle of a strip, indexed by its id in the visibility buffer (entry 0 for no
/// triangle): what the shading pass looks up per lane, in arrays small enough to stay in
/// the L1 cache.
#[derive(Clone, Debug, Default)]
struct Lookup {
    /// The object, or `u32::MAX`.
    objects: Vec<u32>,
    /// The packed colour of flat triangles (0 for others).
    flat: Vec<u32>,
    /// Whether every triangle of the strip is flat: then a pixel's colour is its id's
    /// entry of `flat`, 0 where none.
    all_flat: bool,
}

impl Lookup {
    fn fill(&mut self, triangles: &[Triangle]) {
        self.objects.clear();
        self.flat.clear();
        self.objects.push(u32::MAX);
        self.flat.push(0);
        self.all_flat = true;
        for t in triangles {
            self.objects.push(t.object);
            self.flat.push(match t.fill {
                Fill::Flat(rgba) => rgba,
                _ => {
                    self.all_flat = false;
                    0
                }
            });
        }
    }
}

/// A pass over a strip's buffer without shading (see [`DepthPass`]).
fn depth_only(depth: Depth) {
    #[cfg(target_arch = "x86_64")]
    if depth.frame.simd == Simd::Best
        && let Some(isa) = crate::lanes::Avx2::detect()
    {
        return isa.run(depth);
    }
    depth.run_with(Portable)
}

/// What [`depth_only`] leaves in the buffer.
enum DepthPass<'a> {
    /// The depth buffer ([`Worker::depth_rows`]); adds to `covered[i]` how many centres
    /// surface triangle `i` covers, if given.
    Nearest(Option<&'a mut [u32]>),
    /// How many triangles cover each centre, hidden or not, in the ids.
    CoverCounts,
}

/// The arguments of [`depth_only`]: as [`Strip`]'s, and the pass.
struct Depth<'a> {
    frame: &'a Frame<'a>,
    bin: Bin<'a>,
    bounds: PixelRect,
    worker: &'a mut Worker,
    pass: DepthPass<'a>,
}

impl Kernel for Depth<'_> {
    type Output = ();
    #[inline(always)]
    fn run_with<S: Isa>(self, isa: S) {
        let Worker {
            triangles,
            depth,
            ids,
            ..
        } = self.worker;
        let mut buffer = begin(self.frame, self.bin, self.bounds, triangles, depth, ids);
        let buffer = &mut buffer;
        match self.pass {
            DepthPass::Nearest(Some(covered)) => {
                visibility::<S, true, false>(isa, triangles, buffer, covered)
            }
            DepthPass::Nearest(None) => {
                visibility::<S, false, false>(isa, triangles, buffer, &mut [])
            }
            DepthPass::CoverCounts => visibility::<S, false, true>(isa, triangles, buffer, &mut []),
        };
    }
}

/// Depth-tests every triangle's covered pixel centres into `buffer`; with `COUNT`, adds
/// to `covered[i]` how many centres surface triangle `i` covers. Returns whether a centre
/// was covered twice. With `COVERS`, only counts the triangles covering each centre, in
/// the buffer's ids, and returns false.
#[inline(always)]
fn visibility<S: Isa, const COUNT: bool, const COVERS: bool>(
    isa: S,
    triangles: &[Triangle],
    buffer: &mut Buffer,
    covered: &mut [u32],
) -> bool {
    // The ids found under covered lanes, or-ed together: non-zero once a centre was
    // covered twice. (A vector accumulator, and no branch on a mask.)
    let mut overlap = isa.i(0);
    let lane = isa.ramp(0);
    for (k, t) in triangles.iter().enumerate() {
        let id = k as i32 + 1;
        let mut count = 0;
        if t.small {
            // Every row of the box has the same number of runs: for the usual one to three,
            // a loop of that many steps unrolled (no loop exit to mispredict per row).
            let (seen, n) = match box_runs(t) {
                1 => scan_box::<S, COUNT, COVERS, 1>(isa, t, id, buffer),
                2 => scan_box::<S, COUNT, COVERS, 2>(isa, t, id, buffer),
                3 => scan_box::<S, COUNT, COVERS, 3>(isa, t, id, buffer),
                _ => scan_box::<S, COUNT, COVERS, 0>(isa, t, id, buffer),
            };
            overlap = overlap | seen;
            count += n;
        } else {
            for y in t.y0..=t.y1 {
                let (first, last) = t.row_span(y);
                let mut offset = first;
                while offset <= last {
                    let inside = (isa.i(last - offset) - lane).gt(isa.i(-1));
                    let x = t.x0 + offset;
                    overlap = overlap | depth_test::<S, COVERS>(isa, t, id, buffer, x, y, inside);
                    if COUNT {
                        count += (last - offset + 1).min(LANES as i32) as u32;
                    }
                    offset += LANES as i32;
                }
            }
        }
        if COUNT {
            covered[t.index as usize] += count;
        }
    }
    overlap.gt(isa.i(0)).any()
}

/// How many runs of [`LANES`] pixels cover a row of triangle `t`'s box.
#[inline(always)]
fn box_runs(t: &Triangle) -> usize {
    (t.x1 - t.x0) as usize / LANES + 1
}

/// The visibility pass over a small triangle's bounding box (see [`visibility`]), row by
/// row in runs of [`LANES`] pixels: `RUNS` a row, or as many as the box needs when 0.
/// Returns the ids found under covered lanes, or-ed, and with `COUNT` the centres covered;
/// with `COVERS` it counts covers instead (see [`visibility`]).
///
/// Everything a run tests is kept in lanes and stepped by whole runs and rows (edge values
/// wrapping, as the lanes past the box may leave `i32`; they are outside anyway), and
/// each row's buffer is sliced once: a run costs its test and little else.
#[inline(always)]
fn scan_box<S: Isa, const COUNT: bool, const COVERS: bool, const RUNS: usize>(
    isa: S,
    t: &Triangle,
    id: i32,
    buffer: &mut Buffer,
) -> (I32s<S>, u32) {
    let lane = isa.ramp(0);
    let mut overlap = isa.i(0);
    let mut count = 0;
    let runs = if RUNS == 0 { box_runs(t) } else { RUNS };
    // Written out, not `map`: a closure compiled on its own has no AVX2.
    let [s0, s1, s2] = t.lane_steps(isa);
    let [e0, e1, e2] = t.e0;
    let mut row_edges = [
        isa.i(e0 as i32) + s0,
        isa.i(e1 as i32) + s1,
        isa.i(e2 as i32) + s2,
    ];
    let [a0, a1, a2] = t.step_x;
    let run = LANES as i64;
    let along = [
        isa.i((a0 * run) as i32),
        isa.i((a1 * run) as i32),
        isa.i((a2 * run) as i32),
    ];
    let [b0, b1, b2] = t.step_y;
    let down = [isa.i(b0 as i32), isa.i(b1 as i32), isa.i(b2 as i32)];
    let (zc, zdx, zdy) = (t.planes.c[0], t.planes.dx[0], t.planes.dy[0]);
    // Per lane its column relative to the origin, and how many columns of the box are left
    // from it (negative past the box).
    let first_columns = isa.i(t.x0 - t.origin[0]) + lane;
    let first_left = isa.i(t.x1 - t.x0) - lane;
    let step = isa.i(LANES as i32);
    let (x0, y0) = (
        (t.x0 - buffer.bounds.x0 as i32) as usize,
        (t.y0 - buffer.bounds.y0 as i32) as usize,
    );
    for (k, y) in (t.y0..=t.y1).enumerate() {
        let z_row = isa.f(zc + zdy * (y - t.origin[1]) as f32);
        let start = (y0 + k) * buffer.stride + x0;
        let depth = &mut buffer.depth[start..][..runs * LANES];
        let ids = &mut buffer.ids[start..][..runs * LANES];
        let mut edges = row_edges;
        let mut columns = first_columns;
        let mut left = first_left;
        for (depth, ids) in depth
            .chunks_exact_mut(LANES)
            .zip(ids.chunks_exact_mut(LANES))
        {
            // Lane k is inside when its three edge values and the columns left are all
            // ≥ 0: one sign test of their bitwise or.
            let inside = (edges[0] | edges[1] | edges[2] | left).gt(isa.i(-1));
            let z = z_row + columns.to_f32() * zdx;
            // Runs that miss the triangle are tested too (no lane passes): a branch on
            // them mispredicts more than the test costs, even for a sliver's box whose
            // runs mostly miss it.
            let (depth, ids) = (depth.try_into().unwrap(), ids.try_into().unwrap());
            if COVERS {
                count_run(isa, ids, inside);
            } else {
                overlap = overlap | test_run(isa, depth, ids, id, z, inside);
            }
            if COUNT {
                count += inside.bits().count_ones();
            }
            for (edge, along) in edges.iter_mut().zip(along) {
                *edge = *edge + along;
            }
            columns = columns + step;
            left = left - step;
        }
        for (edge, down) in row_edges.iter_mut().zip(down) {
            *edge = *edge + down;
        }
    }
    (overlap, count)
}

/// Depth-tests the `inside` lanes of a run of triangle `t` (id `id` in the buffer) at
/// columns `x …` of row `y`; returns the ids that were there under `inside` lanes (0
/// elsewhere). With `COVERS`, counts the covers instead and returns 0.
#[inline(always)]
fn depth_test<S: Isa, const COVERS: bool>(
    isa: S,
    t: &Triangle,
    id: i32,
    buffer: &mut Buffer,
    x: i32,
    y: i32,
    inside: Mask<S>,
) -> I32s<S> {
    let (zc, zdx, zdy) = (t.planes.c[0], t.planes.dx[0], t.planes.dy[0]);
    let z_row = zc + zdy * (y - t.origin[1]) as f32;
    let offsets = (isa.i(x - t.origin[0]) + isa.ramp(0)).to_f32();
    let z = isa.f(z_row) + offsets * zdx;
    let i = (y - buffer.bounds.y0 as i32) as usize * buffer.stride
        + (x - buffer.bounds.x0 as i32) as usize;
    let depth: &mut [f32; LANES] = (&mut buffer.depth[i..i + LANES]).try_into().unwrap();
    let ids: &mut [i32; LANES] = (&mut buffer.ids[i..i + LANES]).try_into().unwrap();
    if COVERS {
        count_run(isa, ids, inside);
        return isa.i(0);
    }
    test_run(isa, depth, ids, id, z, inside)
}

/// Adds one to the cover counts `counts` in the `inside` lanes.
#[inline(always)]
fn count_run<S: Isa>(isa: S, counts: &mut [i32; LANES], inside: Mask<S>) {
    *counts = (isa.i_array(*counts) + inside.select_i32(isa.i(1), isa.i(0))).to_array();
}

/// Depth-tests depths `z` of triangle `id` in the `inside` lanes against a run of the
/// buffer (`depth`, `ids`); returns the ids that were there under `inside` lanes (0
/// elsewhere).
#[inline(always)]
fn test_run<S: Isa>(
    isa: S,
    depth: &mut [f32; LANES],
    ids: &mut [i32; LANES],
    id: i32,
    z: F32s<S>,
    inside: Mask<S>,
) -> I32s<S> {
    let (stored, stored_id) = (isa.f_array(*depth), isa.i_array(*ids));
    // Lanes outside get an infinite depth, which never passes.
    let z = inside.select(z, isa.f(f32::INFINITY));
    let pass = z.lt(stored);
    // `min` is `select(z < stored, z, stored)` lane by lane. Written as a select, LLVM
    // turns the store into a masked store (`vmaskmovps`), which is microcoded and slow on
    // AMD cores: a tenth of the Phong frame.
    *depth = z.min(stored).to_array();
    *ids = pass.select_i32(isa.i(id), stored_id).to_array();
    inside.select_i32(stored_id, isa.i(0))
}

/// The first `N` attribute planes after the depth (planes 1 ..= N) of triangle `t` in the
/// lanes of `tile` (see [`super::setup::Planes`]).
#[inline(always)]
fn attributes<S: Isa, const N: usize>(isa: S, t: &Triangle, tile: Tile) -> [F32s<S>; N] {
    PlaneLanes::of(isa, t).at(tile)
}

/// Planes 1 ..= N of a triangle in every lane, or of each lane's own triangle: their
/// origins and coefficients (see [`super::setup::Planes`]).
#[derive(Clone, Copy)]
struct PlaneLanes<S: Isa, const N: usize> {
    origin: [I32s<S>; 2],
    c: [F32s<S>; N],
    dx: [F32s<S>; N],
    dy: [F32s<S>; N],
}

impl<S: Isa, const N: usize> PlaneLanes<S, N> {
    /// Triangle `t`'s planes in every lane.
    #[inline(always)]
    fn of(isa: S, t: &Triangle) -> Self {
        // Loops and arrays written out, not `map` or `array::from_fn`: a closure compiled
        // on its own has no AVX2 (here one cost 1 % of a frame's instructions).
        let mut planes = Self {
            origin: [isa.i(t.origin[0]), isa.i(t.origin[1])],
            c: [isa.f(0.0); N],
            dx: [isa.f(0.0); N],
            dy: [isa.f(0.0); N],
        };
        for j in 0..N {
            planes.c[j] = isa.f(t.planes.c[j + 1]);
            planes.dx[j] = isa.f(t.planes.dx[j + 1]);
            planes.dy[j] = isa.f(t.planes.dy[j + 1]);
        }
        planes
    }

    /// `other`'s planes in the lanes of `mask`, these elsewhere.
    #[inline(always)]
    fn select(self, mask: Mask<S>, other: Self) -> Self {
        let mut planes = self;
        for k in 0..2 {
            planes.origin[k] = mask.select_i32(other.origin[k], self.origin[k]);
        }
        for j in 0..N {
            planes.c[j] = mask.select(other.c[j], self.c[j]);
            planes.dx[j] = mask.select(other.dx[j], self.dx[j]);
            planes.dy[j] = mask.select(other.dy[j], self.dy[j]);
        }
        planes
    }

    /// The values at the pixels of `tile`: `(c + dy·(y − oy)) + dx·(x − ox)` in each lane,
    /// by the same operations whichever triangle a lane shows.
    #[inline(always)]
    fn at(self, tile: Tile) -> [F32s<S>; N] {
        let isa = self.c[0].isa();
        let columns = (tile.columns(isa) - self.origin[0]).to_f32();
        let rows = (tile.rows(isa) - self.origin[1]).to_f32();
        let mut values = [columns; N];
        for (j, value) in values.iter_mut().enumerate() {
            *value = (self.c[j] + rows * self.dy[j]) + columns * self.dx[j];
        }
        values
    }
}

/// The pixels a run of [`LANES`] shades: [`TILE_COLUMNS`] columns from `x` of rows `y`
/// and `y + 1`, the first row in the first half of the lanes. Runs of two short rows
/// meet fewer triangles than runs of one long row: at 20 k triangles a run of 8 × 1
/// pixels shows 2.2 triangles on average, one of 4 × 2 pixels 1.7, and every further
/// triangle is a set of planes more to evaluate.
#[derive(Clone, Copy)]
struct Tile {
    x: i32,
    y: i32,
}

/// Columns of a [`Tile`].
const TILE_COLUMNS: usize = LANES / 2;

impl Tile {
    /// Each lane's column.
    #[inline(always)]
    fn columns<S: Isa>(self, isa: S) -> I32s<S> {
        isa.i(self.x) + isa.i_array(std::array::from_fn(|k| (k % TILE_COLUMNS) as i32))
    }

    /// Each lane's row.
    #[inline(always)]
    fn rows<S: Isa>(self, isa: S) -> I32s<S> {
        isa.i(self.y) + isa.i_array(std::array::from_fn(|k| (k / TILE_COLUMNS) as i32))
    }
}

/// Shades the pixels of `rows` from the visibility buffer into `out`: rows whose
/// triangles are all flat by look-up, others in [`Tile`]s.
#[inline(always)]
fn shade<S: Isa>(
    isa: S,
    frame: &Frame,
    triangles: &[Triangle],
    lookup: &Lookup,
    buffer: &Buffer,
    rows: PixelRect,
    out: &mut [[u8; 4]],
) {
    let width = rows.width() as usize;
    let start = |y: u32| {
        (y - buffer.bounds.y0) as usize * buffer.stride + (rows.x0 - buffer.bounds.x0) as usize
    };
    if lookup.all_flat {
        for (y, out_row) in (rows.y0..rows.y1).zip(out.chunks_exact_mut(width)) {
            flat_row(&lookup.flat, &buffer.ids[start(y)..][..width], out_row);
        }
        return;
    }
    for (y, out_rows) in (rows.y0..rows.y1).step_by(2).zip(out.chunks_mut(2 * width)) {
        let first = start(y);
        let pair = out_rows.len() > width;
        for column in (0..width).step_by(TILE_COLUMNS) {
            // The buffer holds a border and slack past the row: lanes past the region are
            // shaded too, and not stored. Lanes of a row past the strip's (the border)
            // show nothing.
            let row = |start: usize| -> [i32; TILE_COLUMNS] {
                *buffer.ids[start + column..].first_chunk().unwrap()
            };
            let mut ids: [i32; LANES] = bytemuck::cast([row(first), row(first + buffer.stride)]);
            if !pair {
                ids[TILE_COLUMNS..].fill(0);
            }
            let lanes = isa.i_array(ids);
            let top = lanes.max_lane();
            let tile = Tile {
                x: (rows.x0 as usize + column) as i32,
                y: y as i32,
            };
            let colors = if top == 0 {
                [0; LANES]
            } else {
                let shown = lanes.gt(isa.i(0));
                let colors = if (lanes.eq(isa.i(top)) | !shown).all() {
                    let t = &triangles[top as usize - 1];
                    shown.select_i32(one_triangle(isa, frame, t, tile), isa.i(0))
                } else {
                    several_triangles(isa, frame, triangles, lookup, ids, tile)
                };
                colors.to_array()
            };
            let [top, bottom]: [[[u8; 4]; TILE_COLUMNS]; 2] = bytemuck::cast(colors);
            store(&mut out_rows[column..width], top);
            if pair {
                store(&mut out_rows[width + column..], bottom);
            }
        }
    }
}

/// The first pixels of `row`, as many as it has of `pixels`: a whole tile's row in one
/// store.
#[inline(always)]
fn store(row: &mut [[u8; 4]], pixels: [[u8; 4]; TILE_COLUMNS]) {
    match row.first_chunk_mut::<TILE_COLUMNS>() {
        Some(whole) => *whole = pixels,
        None => row.copy_from_slice(&pixels[..row.len()]),
    }
}

/// The pixels of a row whose triangles are all flat: each id's colour in `flat`.
#[inline(always)]
fn flat_row(flat: &[u32], ids: &[i32], out: &mut [[u8; 4]]) {
    let whole = out.len() / LANES * LANES;
    let (runs, rest) = out.split_at_mut(whole);
    // Whole runs as arrays: the look-ups unrolled, and runs outside the surface in one step.
    for (pixels, ids) in runs.chunks_exact_mut(LANES).zip(ids.chunks_exact(LANES)) {
        let ids: [i32; LANES] = ids.try_into().unwrap();
        let pixels: &mut [[u8; 4]; LANES] = pixels.try_into().unwrap();
        *pixels = if ids == [0; LANES] {
            [[0; 4]; LANES]
        } else {
            ids.map(|id| flat[id as usize].to_le_bytes())
        };
    }
    for (pixel, &id) in rest.iter_mut().zip(&ids[whole..]) {
        *pixel = flat[id as usize].to_le_bytes();
    }
}

/// The packed colours of `tile`, every lane inside `t`.
#[inline(always)]
fn one_triangle<S: Isa>(isa: S, frame: &Frame, t: &Triangle, tile: Tile) -> I32s<S> {
    match t.fill {
        Fill::Flat(rgba) => isa.i(rgba as i32),
        Fill::Gouraud => gouraud(attributes::<S, 4>(isa, t, tile)),
        Fill::Phong { face_normal } => {
            let fallback = || isa.vec3(face_normal);
            match frame.eye_from_pixel {
                Some(mapping) => {
                    let values = attributes::<S, 4>(isa, t, tile);
                    phong(
                        frame,
                        t.object,
                        values,
                        projected(isa, mapping, tile),
                        fallback,
                    )
                }
                None => {
                    let (values, position) = with_position(attributes::<S, 7>(isa, t, tile));
                    phong(frame, t.object, values, position, fallback)
                }
            }
        }
    }
}

/// Planes 1 ..= 7 of a Phong triangle read where the frame has no
/// [`Frame::eye_from_pixel`]: `1/w` and `normal/w`, then `position/w`.
#[inline(always)]
fn with_position<S: Isa>(planes: [F32s<S>; 7]) -> ([F32s<S>; 4], Vec3s<S>) {
    let [inv_w, nx, ny, nz, x, y, z] = planes;
    ([inv_w, nx, ny, nz], Vec3s { x, y, z })
}

/// `p / w` at the pixels of `tile` from the frame's [`Frame::eye_from_pixel`] `(a, b)`.
#[inline(always)]
fn projected<S: Isa>(isa: S, (a, b): (Vec2, Vec2), tile: Tile) -> Vec3s<S> {
    Vec3s {
        x: tile.columns(isa).to_f32() * a.x + b.x,
        y: tile.rows(isa).to_f32() * a.y + b.y,
        z: isa.f(-1.0),
    }
}

/// The packed colours of a run whose lanes show several triangles (`ids`, 0 for none):
/// per object, each triangle's planes are evaluated and selected into its lanes, then
/// the object's colours are computed once.
#[inline(always)]
fn several_triangles<S: Isa>(
    isa: S,
    frame: &Frame,
    triangles: &[Triangle],
    lookup: &Lookup,
    ids: [i32; LANES],
    tile: Tile,
) -> I32s<S> {
    let lanes = isa.i_array(ids);
    let mut colors = isa.i(0);
    let mut todo = lanes.gt(isa.i(0)).bits();
    while todo != 0 {
        let first = todo.trailing_zeros() as usize;
        let object = lookup.objects[ids[first] as usize];
        // Most surfaces hold one object: then every shown lane is in the group.
        let group = if frame.surface.objects.len() == 1 {
            todo
        } else {
            let objects = isa.i_array(ids.map(|id| lookup.objects[id as usize] as i32));
            objects.eq(isa.i(object as i32)).bits() & todo
        };
        todo &= !group;
        let shaded = match triangles[ids[first] as usize - 1].fill {
            Fill::Flat(_) => isa.i_array(ids.map(|id| lookup.flat[id as usize] as i32)),
            Fill::Gouraud => gouraud(own_attributes::<S, 4>(isa, triangles, ids, group, tile)),
            Fill::Phong { .. } => {
                // Each lane's own face normal where its interpolated normal vanishes.
                let fallback = || {
                    let mut normals = isa.vec3(Vec3::Z);
                    let mut rest = group;
                    while let Some((id, mask)) = next_triangle(isa, lanes, ids, &mut rest) {
                        if let Fill::Phong { face_normal } = triangles[id as usize - 1].fill {
                            normals = Vec3s::select(mask, isa.vec3(face_normal), normals);
                        }
                    }
                    normals
                };
                match frame.eye_from_pixel {
                    Some(mapping) => {
                        let values = own_attributes::<S, 4>(isa, triangles, ids, group, tile);
                        phong(
                            frame,
                            object,
                            values,
                            projected(isa, mapping, tile),
                            fallback,
                        )
                    }
                    None => {
                        let planes = own_attributes::<S, 7>(isa, triangles, ids, group, tile);
                        let (values, position) = with_position(planes);
                        phong(frame, object, values, position, fallback)
                    }
                }
            }
        };
        colors = isa.mask_bits(group).select_i32(shaded, colors);
    }
    colors
}

/// Planes 1 ..= N (see [`attributes`]) of the triangles the lanes of `group` show
/// (`ids`), each lane its own triangle's; lanes outside `group` get the first one's. The
/// lanes take their triangles' coefficients, then the planes are evaluated once.
#[inline(always)]
fn own_attributes<S: Isa, const N: usize>(
    isa: S,
    triangles: &[Triangle],
    ids: [i32; LANES],
    group: u32,
    tile: Tile,
) -> [F32s<S>; N] {
    let lanes = isa.i_array(ids);
    let mut rest = group;
    let (first, _) = next_triangle(isa, lanes, ids, &mut rest).expect("the group shows lanes");
    let mut planes = PlaneLanes::<S, N>::of(isa, &triangles[first as usize - 1]);
    while let Some((id, mask)) = next_triangle(isa, lanes, ids, &mut rest) {
        planes = planes.select(mask, PlaneLanes::of(isa, &triangles[id as usize - 1]));
    }
    planes.at(tile)
}

/// The id (`ids`, as lanes `lanes`) of the first lane in `rest` and the lanes showing it,
/// which leave `rest`; `None` once `rest` is empty.
#[inline(always)]
fn next_triangle<S: Isa>(
    isa: S,
    lanes: I32s<S>,
    ids: [i32; LANES],
    rest: &mut u32,
) -> Option<(i32, Mask<S>)> {
    if *rest == 0 {
        return None;
    }
    let id = ids[rest.trailing_zeros() as usize];
    let mask = lanes.eq(isa.i(id));
    *rest &= !mask.bits();
    Some((id, mask))
}

/// Gouraud colours from planes `1/w` and `colour/w`.
#[inline(always)]
fn gouraud<S: Isa>(values: [F32s<S>; 4]) -> I32s<S> {
    let inv = values[0].isa().f(1.0) / values[0];
    to_rgba8(Vec3s {
        x: values[1] * inv,
        y: values[2] * inv,
        z: values[3] * inv,
    })
}

/// Phong colours of `object` from planes `1/w` and `normal/w` (`values`) and
/// `position_w`, `position/w`, with the `fallback` normals where the interpolated one
/// vanishes (rare: the fallback is only built then).
#[inline(always)]
fn phong<S: Isa>(
    frame: &Frame,
    object: u32,
    values: [F32s<S>; 4],
    position_w: Vec3s<S>,
    fallback: impl FnOnce() -> Vec3s<S>,
) -> I32s<S> {
    let normal = Vec3s {
        x: values[1],
        y: values[2],
        z: values[3],
    };
    let orthographic = frame.surface.orthographic;
    let points = SurfacePoints::interpolated(position_w, values[0], normal, fallback, orthographic);
    unit_to_rgba8(frame.shaders[object as usize].shade(&points))
}
