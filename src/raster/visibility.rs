//! What the depth buffer shows: per pixel ([`DepthBuffer`]) and per triangle
//! ([`Visibility`]).

use glam::{DVec2, Vec2};

use super::strip::{Cut, Frame, Worker, bin};
use super::{PixelRect, Simd, covered_region, snap_vertices};
use crate::display::Surface;
use crate::workers::OneThread;

/// The depth buffer of a surface over a region: at each pixel centre, the triangle the
/// rasterizer shows there and its depth. These are the depths the pixels were drawn
/// with, so overlays (edges, vectors) can be hidden against exactly what the image shows.
#[derive(Clone, Debug, PartialEq)]
pub struct DepthBuffer {
    /// The pixels sampled.
    pub region: PixelRect,
    /// Per pixel of `region`, row by row: the index in [`Surface::triangles`] plus one, or
    /// 0 where no triangle covers the pixel centre.
    pub triangles: Vec<u32>,
    /// Per pixel of `region`, row by row: the depth ([`SurfaceVertex::depth`], NDC depth
    /// in [0, 1], smaller is nearer) of the triangle shown, or infinity where none is.
    ///
    /// [`SurfaceVertex::depth`]: crate::display::SurfaceVertex::depth
    pub depths: Vec<f32>,
}

impl DepthBuffer {
    /// The triangle shown at pixel (x, y) of the image and its depth; `None` outside the
    /// region or where no triangle covers the pixel centre.
    pub fn at(&self, x: u32, y: u32) -> Option<(usize, f32)> {
        let r = &self.region;
        if !(r.x0..r.x1).contains(&x) || !(r.y0..r.y1).contains(&y) {
            return None;
        }
        let i = (y - r.y0) as usize * r.width() as usize + (x - r.x0) as usize;
        let triangle = self.triangles[i].checked_sub(1)?;
        Some((triangle as usize, self.depths[i]))
    }
}

/// The depth buffer of `surface` at `scale` (pixels per canvas unit) over `region`:
/// exactly the visibility [`super::rasterize_region`] shades. Costs 8 bytes per pixel of
/// the region.
pub fn depth_buffer(surface: &Surface, scale: f32, region: PixelRect) -> DepthBuffer {
    let count = region.width() as usize * region.height() as usize;
    let mut triangles = vec![0; count];
    let mut depths = vec![f32::INFINITY; count];
    sample(
        surface,
        scale,
        region,
        &mut triangles,
        Some(&mut depths),
        None,
    );
    DepthBuffer {
        region,
        triangles,
        depths,
    }
}

/// Fills `triangles` (and `depths`) for `region`; adds to `covered[t]` how many pixel
/// centres of the region triangle t covers, shown or hidden.
fn sample(
    surface: &Surface,
    scale: f32,
    region: PixelRect,
    triangles: &mut [u32],
    mut depths: Option<&mut [f32]>,
    mut covered: Option<&mut [u32]>,
) {
    let mut snapped = Vec::new();
    snap_vertices(surface, scale, &mut snapped, &OneThread);
    let mut bins = Vec::new();
    let cut = Cut::new(region, 1);
    let parts = bin(surface, &snapped, cut, &mut bins, &OneThread);
    let frame = Frame {
        surface,
        scale,
        snapped: &snapped,
        cut,
        bins: &bins[..parts],
        shaders: &[],
        simd: Simd::Best,
        eye_from_pixel: None,
    };
    let mut worker = Worker::default();
    let width = region.width() as usize;
    for strip in 0..frame.strips() {
        let (y0, y1) = frame.strip_rows(strip);
        let rows = PixelRect { y0, y1, ..region };
        let range = (y0 - region.y0) as usize * width..(y1 - region.y0) as usize * width;
        worker.depth_rows(
            &frame,
            strip as usize,
            rows,
            &mut triangles[range.clone()],
            depths.as_deref_mut().map(|d| &mut d[range]),
            covered.as_deref_mut(),
        );
    }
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
        let mut covered = vec![0u32; surface.triangles.len()];
        let mut owners = vec![0; region.width() as usize * region.height() as usize];
        sample(surface, 1.0, region, &mut owners, None, Some(&mut covered));
        let mut wins = vec![0usize; surface.triangles.len()];
        for &owner in &owners {
            if owner > 0 {
                wins[owner as usize - 1] += 1;
            }
        }
        for (index, &covered) in covered.iter().enumerate() {
            visibility.shown[index] = match (wins[index], covered as usize) {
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

    /// The triangles shown at `count` pixels of row `y` from column `x` on, into `row`:
    /// each as its index plus one, 0 where [`Visibility::triangle_at`] is `None`.
    pub fn owners_in_row(&self, y: i64, x: i64, count: usize, row: &mut Vec<u32>) {
        let r = &self.region;
        row.clear();
        row.resize(count, 0);
        if !(i64::from(r.y0)..i64::from(r.y1)).contains(&y) {
            return;
        }
        let (first, end) = (
            x.max(i64::from(r.x0)),
            (x + count as i64).min(i64::from(r.x1)),
        );
        if first >= end {
            return;
        }
        let width = r.width() as usize;
        let start = (y - i64::from(r.y0)) as usize * width + (first - i64::from(r.x0)) as usize;
        let shown = &self.owners[start..start + (end - first) as usize];
        row[(first - x) as usize..(end - x) as usize].copy_from_slice(shown);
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
