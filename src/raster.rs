//! The software rasterizer: a [`Surface`] becomes pixels, each coloured by the lighting
//! core at its centre.
//!
//! Triangles are scan-converted with integer edge functions on coordinates snapped to
//! 1/256 pixel, with a tie-breaking rule that gives every pixel centre on a shared edge
//! to exactly one of the two triangles: no pixel is written twice and none is skipped, so
//! interiors have no seams. A depth buffer resolves visibility. Barycentric weights are
//! perspective-corrected before interpolation, as OpenGL does. Pixels keep the exact
//! value at their centre, except along occlusion edges inside the surface (one part in
//! front of another), which are anti-aliased with 4 × 4 sub-samples when any pixel
//! centre was covered twice. The outer silhouette is not: backends add an anti-aliased
//! outline (see [`Surface::outline`]).
//!
//! Pure: no I/O, no threads, no backend types.

use glam::{DVec2, Vec2, Vec3};

use crate::display::{Surface, SurfaceTriangle, TriangleShading, perspective_correct};
use crate::lighting::to_rgb8;

/// Sub-pixel precision: coordinates are snapped to 1/`SUBPIXEL` pixel.
const SUBPIXEL: f32 = 256.0;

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
        for y in 0..h {
            let rows = y.saturating_sub(1)..(y + 2).min(h);
            for x in 0..w {
                if self.pixels[y * w + x][3] != 0 {
                    continue;
                }
                // The first covered neighbour in row order gives its colour; dilated pixels
                // keep alpha 0, so they never count as covered.
                let columns = x.saturating_sub(1)..(x + 2).min(w);
                let mut source = None;
                'search: for ny in rows.clone() {
                    for nx in columns.clone() {
                        if self.pixels[ny * w + nx][3] != 0 {
                            source = Some(ny * w + nx);
                            break 'search;
                        }
                    }
                }
                if let Some(source) = source {
                    let [r, g, b, _] = self.pixels[source];
                    self.pixels[y * w + x] = [r, g, b, 0];
                }
            }
        }
    }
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
    let (width, height) = (region.width(), region.height());
    if width == 0 || height == 0 {
        return RasterImage {
            width,
            height,
            pixels: Vec::new(),
        };
    }
    // One more pixel on every side, so that the occlusion-edge pass sees each pixel's
    // neighbours whichever way the image is split into regions.
    let grown = PixelRect {
        x0: region.x0.saturating_sub(1),
        y0: region.y0.saturating_sub(1),
        x1: region.x1.saturating_add(1),
        y1: region.y1.saturating_add(1),
    };
    let mut target = Target::new(grown);
    let mut setups = Vec::with_capacity(surface.triangles.len());
    let mut covered = 0;
    for triangle in &surface.triangles {
        let (setup, count) = fill_triangle(surface, triangle, scale, &mut target);
        setups.push(setup);
        covered += count;
    }
    // Where no pixel centre was covered twice, no part of the surface is in front of
    // another and there is no occlusion edge to smooth.
    let shown = target.pixels.iter().filter(|p| p[3] == 255).count();
    if covered > shown && surface.triangles.len() < 1 << 24 {
        let (owners, _) = owners(&setups, grown);
        smooth_occlusion_edges(surface, &setups, &owners, &mut target, region);
    }
    let stride = grown.width() as usize;
    let mut pixels = Vec::with_capacity(width as usize * height as usize);
    for y in region.y0..region.y1 {
        let start = (y - grown.y0) as usize * stride + (region.x0 - grown.x0) as usize;
        pixels.extend_from_slice(&target.pixels[start..start + width as usize]);
    }
    RasterImage {
        width,
        height,
        pixels,
    }
}

/// The smallest rectangle of a `width × height` image holding every pixel that `surface`
/// can cover at `scale` (the pixels under its triangles' bounding box); `None` when the
/// surface covers no pixel of the image.
pub fn covered_region(surface: &Surface, width: u32, height: u32, scale: f32) -> Option<PixelRect> {
    let mut bounds: Option<[i64; 4]> = None;
    for triangle in &surface.triangles {
        for &i in &triangle.vertices {
            let [x, y] = snap(surface.vertices[i as usize].screen, scale).map(pixel_of);
            let b = bounds.get_or_insert([x, y, x, y]);
            *b = [b[0].min(x), b[1].min(y), b[2].max(x), b[3].max(y)];
        }
    }
    let [x0, y0, x1, y1] = bounds?;
    let clamp = |v: i64, size: u32| v.clamp(0, size as i64) as u32;
    let rect = PixelRect {
        x0: clamp(x0, width),
        y0: clamp(y0, height),
        x1: clamp(x1 + 1, width),
        y1: clamp(y1 + 1, height),
    };
    (rect.width() > 0 && rect.height() > 0).then_some(rect)
}

/// The largest region [`Visibility`] samples, in pixels.
const MAX_VISIBILITY_SAMPLES: u64 = 1 << 24;

/// How much of a triangle (or a piece of one) the depth buffer shows, judged at the pixel
/// centres it covers.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shown {
    /// At every one.
    All,
    /// At some but not all.
    Part,
    /// At none.
    None,
    /// It covers no pixel centre (or lies outside the sampled region): nothing is known.
    Unsampled,
}

/// Which triangle of a surface the depth buffer shows at each pixel centre of the canvas
/// at scale 1: what the PNG backend draws. The vector backends paint back to front instead
/// of testing depth, and use this to leave out what the depth buffer hides. Nothing is
/// sampled when the surface spans more than 2²⁴ pixels or has 2²⁴ triangles or more.
pub struct Visibility {
    region: PixelRect,
    /// The triangle shown at each pixel of `region`, as its index plus one (0: none).
    owners: Vec<u32>,
    /// Per triangle.
    shown: Vec<Shown>,
}

impl Visibility {
    /// Rasterizes the depth of `surface` and records the winner at every pixel centre.
    pub fn new(surface: &Surface) -> Self {
        let mut visibility = Visibility {
            region: PixelRect::image(0, 0),
            owners: Vec::new(),
            shown: vec![Shown::Unsampled; surface.triangles.len()],
        };
        let extent = surface
            .vertices
            .iter()
            .fold(Vec2::ZERO, |m, v| m.max(v.screen));
        let side = |v: f32| {
            if v.is_finite() {
                v.clamp(0.0, 65_536.0) as u32 + 1
            } else {
                0
            }
        };
        let Some(region) = covered_region(surface, side(extent.x), side(extent.y), 1.0) else {
            return visibility;
        };
        let too_many = surface.triangles.len() >= 1 << 24;
        if too_many
            || u64::from(region.width()) * u64::from(region.height()) > MAX_VISIBILITY_SAMPLES
        {
            return visibility;
        }
        let setups: Vec<Option<Setup>> = surface
            .triangles
            .iter()
            .map(|t| Setup::new(surface, t, 1.0, region))
            .collect();
        let (owners, covered) = owners(&setups, region);
        let mut wins = vec![0usize; surface.triangles.len()];
        for &owner in &owners {
            if owner > 0 {
                wins[owner as usize - 1] += 1;
            }
        }
        for (index, &covered) in covered.iter().enumerate() {
            visibility.shown[index] = match (wins[index], covered) {
                (_, 0) => Shown::Unsampled,
                (0, _) => Shown::None,
                (w, c) if w == c => Shown::All,
                _ => Shown::Part,
            };
        }
        visibility.region = region;
        visibility.owners = owners;
        visibility
    }

    /// How much of triangle `index` the depth buffer shows.
    pub fn triangle(&self, index: usize) -> Shown {
        self.shown.get(index).copied().unwrap_or(Shown::Unsampled)
    }

    /// How much of the piece `corners` of triangle `index` (whose corners are `whole`;
    /// canvas units) the depth buffer shows as that triangle, judged at the pixel centres
    /// inside the whole triangle and within half a pixel of the piece (so that a sliver
    /// between pixel centres is judged by its neighbours too).
    pub fn piece(&self, index: usize, corners: [DVec2; 3], whole: [DVec2; 3]) -> Shown {
        const REACH: f64 = 0.5;
        let id = index as u32 + 1;
        let lo = corners[0].min(corners[1]).min(corners[2]) - REACH;
        let hi = corners[0].max(corners[1]).max(corners[2]) + REACH;
        let (x0, y0) = (self.region.x0 as f64, self.region.y0 as f64);
        let (x1, y1) = (self.region.x1 as f64, self.region.y1 as f64);
        if !(lo.x < x1 && lo.y < y1 && hi.x > x0 && hi.y > y0) {
            return Shown::Unsampled;
        }
        let sign = (corners[1] - corners[0])
            .perp_dot(corners[2] - corners[0])
            .signum();
        let within = |t: [DVec2; 3], p: DVec2, reach: f64| {
            (0..3).all(|k| {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                let length = (b - a).length();
                length > 0.0 && (b - a).perp_dot(p - a) * sign > -reach * length
            })
        };
        let near = |p: DVec2| within(corners, p, REACH) && within(whole, p, 1e-9);
        let (mut owned, mut other) = (false, false);
        let columns =
            (lo.x - 0.5).ceil().max(x0) as u32..=((hi.x - 0.5).floor().min(x1 - 1.0)) as u32;
        for y in (lo.y - 0.5).ceil().max(y0) as u32..=((hi.y - 0.5).floor().min(y1 - 1.0)) as u32 {
            for x in columns.clone() {
                if !near(DVec2::new(x as f64 + 0.5, y as f64 + 0.5)) {
                    continue;
                }
                let i = (y - self.region.y0) as usize * self.region.width() as usize
                    + (x - self.region.x0) as usize;
                if self.owners[i] == id {
                    owned = true;
                } else {
                    other = true;
                }
                if owned && other {
                    return Shown::Part;
                }
            }
        }
        match (owned, other) {
            (true, _) => Shown::All,
            (false, true) => Shown::None,
            (false, false) => Shown::Unsampled,
        }
    }

    /// Whether the pixel holding `p` (canvas units) shows triangle `index`; `None` outside
    /// the sampled region.
    pub fn shows_at(&self, index: usize, p: DVec2) -> Option<bool> {
        let (x, y) = (p.x.floor(), p.y.floor());
        let r = &self.region;
        if !(x >= r.x0 as f64 && y >= r.y0 as f64 && x < r.x1 as f64 && y < r.y1 as f64) {
            return None;
        }
        let i = (y as u32 - r.y0) as usize * r.width() as usize + (x as u32 - r.x0) as usize;
        Some(self.owners[i] == index as u32 + 1)
    }

    /// The triangle the depth buffer shows at the pixel holding `p` (canvas units): `None`
    /// where no triangle covers that pixel's centre, outside the sampled region, and
    /// everywhere when nothing was sampled. Overlays use it for hidden-line removal.
    pub fn triangle_at(&self, p: DVec2) -> Option<usize> {
        let (x, y) = (p.x.floor(), p.y.floor());
        let r = &self.region;
        if !(x >= r.x0 as f64 && y >= r.y0 as f64 && x < r.x1 as f64 && y < r.y1 as f64) {
            return None;
        }
        let i = (y as u32 - r.y0) as usize * r.width() as usize + (x as u32 - r.x0) as usize;
        self.owners[i].checked_sub(1).map(|owner| owner as usize)
    }
}

/// The pixels being rasterized, with their depth buffer.
struct Target {
    region: PixelRect,
    pixels: Vec<[u8; 4]>,
    depth: Vec<f32>,
}

impl Target {
    fn new(region: PixelRect) -> Self {
        let count = region.width() as usize * region.height() as usize;
        Target {
            region,
            pixels: vec![[0; 4]; count],
            depth: vec![f32::INFINITY; count],
        }
    }

    fn index(&self, x: u32, y: u32) -> usize {
        (y - self.region.y0) as usize * self.region.width() as usize + (x - self.region.x0) as usize
    }
}

/// The largest distance from the origin, in pixels, that a snapped coordinate keeps.
/// Clipping keeps lowered surfaces within a few canvas widths; the limit only matters for
/// surfaces built by hand. At 2²¹ pixels a fixed-point coordinate stays below 2²⁹, so the
/// edge products stay below 2⁶² and cannot overflow `i64`.
const SNAP_LIMIT: f32 = (1 << 21) as f32;

/// A screen position in fixed point (1/256 pixel), clamped to ±[`SNAP_LIMIT`] pixels
/// (NaN snaps to 0).
fn snap(p: Vec2, scale: f32) -> [i64; 2] {
    let fixed = |v: f32| {
        (v * scale * SUBPIXEL)
            .round()
            .clamp(-SNAP_LIMIT * SUBPIXEL, SNAP_LIMIT * SUBPIXEL) as i64
    };
    [fixed(p.x), fixed(p.y)]
}

/// The pixel column or row holding a fixed-point coordinate.
fn pixel_of(fixed: i64) -> i64 {
    fixed.div_euclid(SUBPIXEL as i64)
}

/// One triangle set up for scan conversion: its edge functions, the pixels it may cover
/// and its per-vertex depth and `1/w`.
struct Setup {
    /// Edge i is `a[i]·x + b[i]·y + c[i]` in fixed point; it is ≥ 0 inside.
    a: [i64; 3],
    b: [i64; 3],
    c: [i64; 3],
    /// `1 / (twice the area)`, turning edge values into barycentric weights.
    inverse_area: f64,
    depths: Vec3,
    inv_w: Vec3,
    /// Inclusive pixel bounds, clipped to the target region.
    x: [i64; 2],
    y: [i64; 2],
}

impl Setup {
    // Inlined into its callers: with [`Visibility`] calling it too, the compiler stopped
    // doing so, which cost 1–2 % of the instructions of a frame.
    #[inline(always)]
    fn new(
        surface: &Surface,
        triangle: &SurfaceTriangle,
        scale: f32,
        region: PixelRect,
    ) -> Option<Self> {
        let vertices = triangle.vertices.map(|i| &surface.vertices[i as usize]);
        let q = vertices.map(|v| snap(v.screen, scale));
        // Twice the signed area in fixed point; the lowering stage made it positive in
        // canvas coordinates (y down), which is clockwise on screen.
        let area =
            (q[1][0] - q[0][0]) * (q[2][1] - q[0][1]) - (q[1][1] - q[0][1]) * (q[2][0] - q[0][0]);
        if area <= 0 {
            return None;
        }
        let bound = |axis: usize, pick: fn(i64, i64) -> i64| {
            pixel_of(q.iter().map(|p| p[axis]).fold(q[0][axis], pick))
        };
        let x = [
            bound(0, i64::min).max(region.x0 as i64),
            bound(0, i64::max).min(region.x1 as i64 - 1),
        ];
        let y = [
            bound(1, i64::min).max(region.y0 as i64),
            bound(1, i64::max).min(region.y1 as i64 - 1),
        ];
        if x[0] > x[1] || y[0] > y[1] {
            return None;
        }
        // Edge i runs from vertex i+1 to vertex i+2 and is opposite vertex i, so its value
        // divided by the area is the barycentric weight of vertex i.
        let mut a = [0i64; 3];
        let mut b = [0i64; 3];
        let mut c = [0i64; 3];
        for i in 0..3 {
            let (s, e) = (q[(i + 1) % 3], q[(i + 2) % 3]);
            let (dx, dy) = (e[0] - s[0], e[1] - s[1]);
            // value(p) = (e − s) × (p − s), positive inside for our winding.
            a[i] = -dy;
            b[i] = dx;
            // Tie rule: a pixel centre exactly on an edge shared by two triangles belongs
            // to exactly one of them (they see the edge with opposite directions, so
            // exactly one of the two gets the value lowered by one).
            let owns_tie = dy < 0 || (dy == 0 && dx > 0);
            c[i] = dy * s[0] - dx * s[1] - if owns_tie { 0 } else { 1 };
        }
        Some(Self {
            a,
            b,
            c,
            inverse_area: 1.0 / area as f64,
            depths: Vec3::from(vertices.map(|v| v.depth)),
            inv_w: Vec3::from(vertices.map(|v| v.inv_w)),
            x,
            y,
        })
    }

    /// Visits every pixel whose centre the triangle covers and that passes the depth
    /// test, writing `color(screen-space barycentric weights)` there.
    /// Returns how many pixel centres it covers, drawn or not.
    fn scan(&self, target: &mut Target, mut color: impl FnMut(Vec3) -> [u8; 3]) -> usize {
        let mut covered = 0;
        let sub = SUBPIXEL as i64;
        let half = sub / 2;
        let step = self.a.map(|a| a * sub);
        let width = target.region.width() as usize;
        let columns = (self.x[0] - target.region.x0 as i64) as usize
            ..=(self.x[1] - target.region.x0 as i64) as usize;
        for y in self.y[0]..=self.y[1] {
            let py = y * sub + half;
            let px0 = self.x[0] * sub + half;
            let mut e: [i64; 3] =
                std::array::from_fn(|i| self.a[i] * px0 + self.b[i] * py + self.c[i]);
            let row = (y - target.region.y0 as i64) as usize * width;
            let range = row + columns.start()..=row + columns.end();
            let pixels = &mut target.pixels[range.clone()];
            let depth = &mut target.depth[range];
            for (pixel, stored) in pixels.iter_mut().zip(depth) {
                if (e[0] | e[1] | e[2]) >= 0 {
                    // e/area in f64, rounded once: f32 arithmetic (two roundings) tips
                    // exact ties such as a uniform 0.5 (byte 127.5) either way. The f64
                    // product costs about one instruction per weight.
                    let screen_bary = Vec3::from(e.map(|e| (e as f64 * self.inverse_area) as f32));
                    let z = self.depths.dot(screen_bary);
                    covered += 1;
                    if z < *stored {
                        *stored = z;
                        let [red, green, blue] = color(screen_bary);
                        *pixel = [red, green, blue, 255];
                    }
                }
                for i in 0..3 {
                    e[i] += step[i];
                }
            }
        }
        covered
    }

    /// Screen-space barycentric weights at the fixed-point point `p` (anywhere: outside
    /// the triangle some are negative).
    fn screen_bary(&self, p: [i64; 2]) -> Vec3 {
        Vec3::from(std::array::from_fn::<f32, 3, _>(|i| {
            ((self.a[i] * p[0] + self.b[i] * p[1] + self.c[i]) as f64 * self.inverse_area) as f32
        }))
    }

    /// The depth of the triangle's plane at the fixed-point point `p`.
    fn depth_at(&self, p: [i64; 2]) -> f32 {
        self.depths.dot(self.screen_bary(p))
    }

    /// How much the depth changes across one pixel, along x plus along y.
    fn depth_step(&self) -> f32 {
        let sub = SUBPIXEL as f64;
        let along = |w: [i64; 3]| {
            (0..3)
                .map(|i| f64::from(self.depths[i]) * w[i] as f64 * sub * self.inverse_area)
                .sum::<f64>()
                .abs()
        };
        (along(self.a) + along(self.b)) as f32
    }

    /// Whether the fixed-point point `p` is inside, by the same rule as the scan.
    fn covers(&self, p: [i64; 2]) -> bool {
        (0..3).all(|i| self.a[i] * p[0] + self.b[i] * p[1] + self.c[i] >= 0)
    }

    /// Perspective-correct weights from screen-space ones.
    fn perspective(&self, screen_bary: Vec3) -> Vec3 {
        perspective_correct(screen_bary, self.inv_w)
    }
}

/// Scans `triangle` into `target`; returns its setup (for the occlusion-edge pass) and
/// how many pixel centres it covers, drawn or hidden.
fn fill_triangle(
    surface: &Surface,
    triangle: &SurfaceTriangle,
    scale: f32,
    target: &mut Target,
) -> (Option<Setup>, usize) {
    let Some(setup) = Setup::new(surface, triangle, scale, target.region) else {
        return (None, 0);
    };
    // One scan loop per shading mode, so the pixel loop does not branch on the mode.
    let covered = match surface.triangle_shading(triangle) {
        TriangleShading::Flat(color) => {
            let rgb = to_rgb8(color);
            setup.scan(target, |_| rgb)
        }
        TriangleShading::Gouraud(gouraud) => setup.scan(target, |screen_bary| {
            to_rgb8(gouraud.color_at(setup.perspective(screen_bary)))
        }),
        TriangleShading::Phong(phong) => setup.scan(target, |screen_bary| {
            to_rgb8(phong.color_at(setup.perspective(screen_bary)))
        }),
    };
    (Some(setup), covered)
}

/// The triangle each pixel of `region` shows, as its index plus one (0: none), found by
/// scanning `setups` again with their indices as colours (24 bits).
/// Also returns, per triangle, how many pixel centres of `region` it covers.
fn owners(setups: &[Option<Setup>], region: PixelRect) -> (Vec<u32>, Vec<usize>) {
    let mut target = Target::new(region);
    let covered = setups
        .iter()
        .enumerate()
        .map(|(index, setup)| {
            let [_, r, g, b] = (index as u32 + 1).to_be_bytes();
            setup
                .as_ref()
                .map_or(0, |setup| setup.scan(&mut target, |_| [r, g, b]))
        })
        .collect();
    let owners = target
        .pixels
        .iter()
        .map(|&[r, g, b, _]| u32::from_be_bytes([0, r, g, b]))
        .collect();
    (owners, covered)
}

/// Sub-samples per side of a pixel on an occlusion edge (16 per pixel).
const EDGE_SAMPLES: i64 = 4;

/// Anti-aliases the edges where one part of the surface passes in front of another (a
/// teapot's handle over its body): pixels of `region` whose neighbours show a triangle
/// that shares no corner with theirs and lies at a clearly different depth there. Each
/// such pixel becomes the mean of 4 × 4 sub-samples, each the colour of the nearest of
/// the triangles shown around it. Every other pixel keeps its exact centre value, and
/// the outer silhouette is left to the backend's anti-aliased outline.
fn smooth_occlusion_edges(
    surface: &Surface,
    setups: &[Option<Setup>],
    owners: &[u32],
    target: &mut Target,
    region: PixelRect,
) {
    let grown = target.region;
    let sub = SUBPIXEL as i64;
    let triangle = |owner: u32| &surface.triangles[owner as usize - 1];
    let share_a_corner = |a: u32, b: u32| {
        let (a, b) = (triangle(a).vertices, triangle(b).vertices);
        if a.iter().any(|i| b.contains(i)) {
            return true;
        }
        // Meshes repeat vertices along seams: the same corner under another index.
        let screen = |i: &u32| surface.vertices[*i as usize].screen;
        a.iter().any(|i| b.iter().any(|j| screen(i) == screen(j)))
    };
    let setup = |owner: u32| setups[owner as usize - 1].as_ref();
    // Neighbouring pixels (to the right and below) that show different triangles, which
    // share no corner and whose planes are clearly apart between the two pixel centres.
    let (width, height) = (grown.width() as usize, grown.height() as usize);
    let mut marked = vec![false; width * height];
    let mut check = |i: usize, j: usize, dx: i64, dy: i64| {
        let (owner, other) = (owners[i], owners[j]);
        if other == 0 || other == owner || share_a_corner(owner, other) {
            return;
        }
        let (Some(a), Some(b)) = (setup(owner), setup(other)) else {
            return;
        };
        let x = grown.x0 as i64 + (i % width) as i64;
        let y = grown.y0 as i64 + (i / width) as i64;
        let midpoint = [
            x * sub + sub / 2 + dx * sub / 2,
            y * sub + sub / 2 + dy * sub / 2,
        ];
        let gap = (a.depth_at(midpoint) - b.depth_at(midpoint)).abs();
        if gap > a.depth_step().min(b.depth_step()) {
            marked[i] = true;
            marked[j] = true;
        }
    };
    for row in 0..height {
        let start = row * width;
        let below = start + width < owners.len();
        for i in start..start + width {
            let owner = owners[i];
            if owner == 0 {
                continue;
            }
            if i + 1 < start + width && owners[i + 1] != owner {
                check(i, i + 1, 1, 0);
            }
            if below && owners[i + width] != owner {
                check(i, i + width, 0, 1);
            }
        }
    }
    let mut edges = Vec::new();
    for y in region.y0..region.y1 {
        for x in region.x0..region.x1 {
            if !marked[target.index(x, y)]
                || x == grown.x0
                || y == grown.y0
                || x + 1 >= grown.x1
                || y + 1 >= grown.y1
            {
                continue;
            }
            let mut around = Vec::with_capacity(9);
            for ny in y - 1..=y + 1 {
                for nx in x - 1..=x + 1 {
                    let o = owners[target.index(nx, ny)];
                    if !around.contains(&o) {
                        around.push(o);
                    }
                }
            }
            // Next to the background the outline's anti-aliasing takes over.
            if !around.contains(&0) {
                edges.push((x, y, around));
            }
        }
    }
    for (x, y, around) in edges {
        let i = target.index(x, y);
        let [r0, g0, b0, _] = target.pixels[i];
        let mut sum = [0u32; 3];
        for sy in 0..EDGE_SAMPLES {
            for sx in 0..EDGE_SAMPLES {
                let p = [
                    x as i64 * sub + (2 * sx + 1) * sub / (2 * EDGE_SAMPLES),
                    y as i64 * sub + (2 * sy + 1) * sub / (2 * EDGE_SAMPLES),
                ];
                let nearest = around
                    .iter()
                    .filter_map(|&o| setup(o).map(|s| (o, s)))
                    .filter(|(_, s)| s.covers(p))
                    .min_by(|a, b| a.1.depth_at(p).total_cmp(&b.1.depth_at(p)));
                let rgb = match nearest {
                    Some((o, s)) => {
                        let bary = s.perspective(s.screen_bary(p));
                        to_rgb8(surface.triangle_shading(triangle(o)).color_at(bary))
                    }
                    None => [r0, g0, b0],
                };
                for k in 0..3 {
                    sum[k] += u32::from(rgb[k]);
                }
            }
        }
        let n = (EDGE_SAMPLES * EDGE_SAMPLES) as u32;
        let mean = sum.map(|v| ((v + n / 2) / n) as u8);
        target.pixels[i] = [mean[0], mean[1], mean[2], 255];
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lighting::{Light, Material};
    use crate::{Figure, Object, geometry};

    fn surface() -> Surface {
        let figure = Figure::new(120.0, 90.0)
            .light(Light::point(glam::vec3(2.0, 3.0, 4.0)))
            .object(Object::new(geometry::torus(0.7, 0.3, 24, 12)).material(Material::DEFAULT));
        match figure.display_list().shapes.into_iter().next() {
            Some(crate::display::Shape::Surface(s)) => *s,
            _ => panic!("the figure has a surface"),
        }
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
