//! Triangle setup: fixed-point edge functions for exact coverage, and planes for every
//! attribute a pixel needs.

use glam::{Vec2, Vec3};

use super::PixelRect;
use crate::display::{ShadingMode, Surface, SurfaceTriangle, perspective_correct};
use crate::lanes::{F32s, I32s, Isa, LANES, Lanes, Portable};
use crate::lighting::to_rgb8;

/// Sub-pixel precision: coordinates are snapped to 1/`SUBPIXEL` pixel.
pub(super) const SUBPIXEL: i64 = 256;

/// The largest distance from the origin, in pixels, that a snapped coordinate keeps.
/// Clipping keeps lowered surfaces within a few canvas widths; the limit only matters for
/// surfaces built by hand. At 2²¹ pixels a fixed-point coordinate stays below 2²⁹, so the
/// edge products stay below 2⁶² and cannot overflow `i64`.
const SNAP_LIMIT: f32 = (1 << 21) as f32;

/// Triangles whose bounding box is at most this many pixels on both sides have edge
/// values that fit `i32` everywhere in the box (below 2 · 64² · 256² < 2³¹), so their rows
/// are scanned [`LANES`] pixels at a time; larger ones get exact spans per row.
pub(super) const SMALL_SIDE: i64 = 64;

/// A screen coordinate in fixed point (1/256 pixel): rounded to the nearest, halves away
/// from zero, clamped to ±[`SNAP_LIMIT`] pixels (NaN snaps to 0).
#[inline(always)]
pub(super) fn snap_coordinate(v: f32, scale: f32) -> i64 {
    let s = SUBPIXEL as f32;
    // `f32::round` is a libm call on the x86-64 baseline; truncation is one instruction,
    // and the fraction it leaves is exact.
    let fixed = (v * scale * s).clamp(-SNAP_LIMIT * s, SNAP_LIMIT * s);
    let whole = fixed as i64;
    let fraction = fixed - whole as f32;
    whole + i64::from(fraction >= 0.5) - i64::from(fraction <= -0.5)
}

/// A screen position in fixed point.
#[inline(always)]
pub(super) fn snap(p: Vec2, scale: f32) -> [i64; 2] {
    [snap_coordinate(p.x, scale), snap_coordinate(p.y, scale)]
}

/// [`snap_coordinate`] of each lane, by the same operations: the result fits `i32`, since
/// the clamp keeps it within ±2²⁹.
#[inline(always)]
pub(super) fn snap_lanes<S: Isa>(v: F32s<S>, scale: f32) -> I32s<S> {
    let isa = v.isa();
    let s = SUBPIXEL as f32;
    let product = v * scale * s;
    // NaN snaps to 0, as the scalar conversion gives it (the lanes' clamp would make it
    // the lower limit).
    let fixed = product
        .eq(product)
        .select(product.clamp(-SNAP_LIMIT * s, SNAP_LIMIT * s), isa.f(0.0));
    let whole = fixed.truncate_i32();
    let fraction = fixed - whole.to_f32();
    let (one, zero) = (isa.i(1), isa.i(0));
    whole + fraction.ge(isa.f(0.5)).select_i32(one, zero)
        - fraction.le(isa.f(-0.5)).select_i32(one, zero)
}

/// The pixel column or row holding a fixed-point coordinate.
#[inline(always)]
pub(super) fn pixel_of(fixed: i64) -> i64 {
    fixed.div_euclid(SUBPIXEL)
}

/// The edge functions of a triangle with fixed-point corners `q` (positive area): edge i
/// runs from corner i+1 to corner i+2 and is opposite corner i, `a·x + b·y + c` at
/// fixed-point `(x, y)`, ≥ 0 inside. A pixel centre exactly on an edge shared by two
/// triangles belongs to exactly one of them: they see the edge in opposite directions, and
/// exactly one of the two gets its value lowered by one.
#[inline(always)]
fn edges(q: [[i64; 2]; 3]) -> ([i64; 3], [i64; 3], [i64; 3]) {
    let (a, b, bias) = edge_slopes(q);
    let c = [0, 1, 2].map(|i| {
        let s = q[(i + 1) % 3];
        -a[i] * s[0] - b[i] * s[1] - bias[i]
    });
    (a, b, c)
}

/// The `a` and `b` of [`edges`], and what each edge's value is lowered by (0 or 1), so
/// that edge i at `p` is `a·(p − s) − bias`, with `s` its first corner.
#[inline(always)]
fn edge_slopes(q: [[i64; 2]; 3]) -> ([i64; 3], [i64; 3], [i64; 3]) {
    let mut a = [0i64; 3];
    let mut b = [0i64; 3];
    let mut bias = [0i64; 3];
    for i in 0..3 {
        let (s, e) = (q[(i + 1) % 3], q[(i + 2) % 3]);
        let (dx, dy) = (e[0] - s[0], e[1] - s[1]);
        a[i] = -dy;
        b[i] = dx;
        let owns_tie = dy < 0 || (dy == 0 && dx > 0);
        bias[i] = i64::from(!owns_tie);
    }
    (a, b, bias)
}

/// Twice the signed area in fixed point; positive for the canvas winding (y down) that
/// lowering gives every triangle.
#[inline(always)]
fn doubled_area(q: [[i64; 2]; 3]) -> i64 {
    (q[1][0] - q[0][0]) * (q[2][1] - q[0][1]) - (q[1][1] - q[0][1]) * (q[2][0] - q[0][0])
}

/// How the pixels of a set-up triangle get their colour.
#[derive(Clone, Copy, Debug)]
pub(super) enum Fill {
    /// One packed RGBA colour.
    Flat(u32),
    /// Planes 2–4 are `colour / w`, plane 1 is `1/w`.
    Gouraud,
    /// Planes 2–4 are `normal / w`, 5–7 `position / w`, plane 1 is `1/w`; the face normal
    /// stands in where the interpolated one vanishes. (Where the frame has
    /// [`super::strip::Frame::eye_from_pixel`], planes 5–7 are not read.)
    Phong { face_normal: Vec3 },
}

/// Attribute planes: value `(c + dy·(y − oy)) + dx·(x − ox)` at the centre of pixel (x, y),
/// where (ox, oy) is the triangle's [`Triangle::origin`], one lane per attribute. Lane 0 is
/// the depth.
#[derive(Clone, Copy, Debug)]
pub(super) struct Planes {
    pub c: [f32; LANES],
    pub dx: [f32; LANES],
    pub dy: [f32; LANES],
}

/// A triangle set up for the strip rasterizer.
#[derive(Clone, Copy, Debug)]
pub(super) struct Triangle {
    /// Inclusive bounds of the pixels whose centres lie in the bounding box, clipped to the
    /// rows and columns being rasterized.
    pub x0: i32,
    pub x1: i32,
    pub y0: i32,
    pub y1: i32,
    /// The edge values at the centre of pixel (x0, y0), and their change per pixel step
    /// along x and along y.
    pub e0: [i64; 3],
    pub step_x: [i64; 3],
    pub step_y: [i64; 3],
    /// Whether the unclipped bounding box is at most [`SMALL_SIDE`] on both sides.
    pub small: bool,
    /// The pixel the planes are relative to: the corner of the unclipped bounding box, so
    /// that a pixel's values do not depend on how the image is split into regions.
    pub origin: [i32; 2],
    /// Index in [`Surface::triangles`].
    pub index: u32,
    /// Index in [`Surface::objects`].
    pub object: u32,
    pub fill: Fill,
    pub planes: Planes,
}

impl Triangle {
    /// Sets up triangle `index` of `surface` for the pixels of `bounds`, given every
    /// vertex's [`snap`]ped position (`snapped`); `None` when it has no area or lies
    /// outside.
    #[inline(always)]
    pub fn new(
        surface: &Surface,
        index: u32,
        snapped: &[[i64; 2]],
        bounds: PixelRect,
    ) -> Option<Self> {
        let triangle = &surface.triangles[index as usize];
        let q = triangle.vertices.map(|i| snapped[i as usize]);
        let area = doubled_area(q);
        if area <= 0 {
            return None;
        }
        let min = [0, 1].map(|k| q[0][k].min(q[1][k]).min(q[2][k]));
        let max = [0, 1].map(|k| q[0][k].max(q[1][k]).max(q[2][k]));
        let (lo, hi) = (min.map(pixel_of), max.map(pixel_of));
        let small = hi[0] - lo[0] < SMALL_SIDE && hi[1] - lo[1] < SMALL_SIDE;
        // Only pixels whose centres lie in the bounding box can be covered: the first
        // centre at or after the minimum, the last at or before the maximum.
        let first = min.map(|m| pixel_of(m - SUBPIXEL / 2 + SUBPIXEL - 1));
        let last = max.map(|m| pixel_of(m - SUBPIXEL / 2));
        let x0 = first[0].max(bounds.x0 as i64);
        let x1 = last[0].min(bounds.x1 as i64 - 1);
        let y0 = first[1].max(bounds.y0 as i64);
        let y1 = last[1].min(bounds.y1 as i64 - 1);
        if x0 > x1 || y0 > y1 {
            return None;
        }
        let (a, b, bias) = edge_slopes(q);
        let step_x = a.map(|a| a * SUBPIXEL);
        let step_y = b.map(|b| b * SUBPIXEL);
        let (ox, oy) = (
            lo[0] * SUBPIXEL + SUBPIXEL / 2,
            lo[1] * SUBPIXEL + SUBPIXEL / 2,
        );
        // Each edge's value at the origin's centre, from its first corner; the first
        // pixel is a whole number of steps from there. (Written out, not `map`: that is
        // left a function call of its own.)
        let from = |i: usize, s: [i64; 2]| a[i] * (ox - s[0]) + b[i] * (oy - s[1]) - bias[i];
        let at_origin = [from(0, q[1]), from(1, q[2]), from(2, q[0])];
        let (dx0, dy0) = (x0 - lo[0], y0 - lo[1]);
        let first_pixel = |i: usize| at_origin[i] + step_x[i] * dx0 + step_y[i] * dy0;
        let e0 = [first_pixel(0), first_pixel(1), first_pixel(2)];

        // Screen-space barycentric weights are the edge values over the area: planes in
        // pixel steps, from which every attribute plane is a weighted sum.
        let inverse_area = 1.0 / area as f64;
        let weight = |e: i64| (e as f64 * inverse_area) as f32;
        let object = &surface.objects[triangle.object as usize];
        let (fill, values) = vertex_values(surface, triangle, object.shading);
        let [w0, w1, w2] = [0, 1, 2].map(|i| {
            [
                Portable.f(weight(at_origin[i])),
                Portable.f(weight(step_x[i])),
                Portable.f(weight(step_y[i])),
            ]
        });
        let plane = |k: usize| values[0] * w0[k] + values[1] * w1[k] + values[2] * w2[k];
        Some(Self {
            x0: x0 as i32,
            x1: x1 as i32,
            y0: y0 as i32,
            y1: y1 as i32,
            e0,
            step_x,
            step_y,
            small,
            origin: [lo[0] as i32, lo[1] as i32],
            index,
            object: triangle.object,
            fill,
            planes: Planes {
                c: plane(0).to_array(),
                dx: plane(1).to_array(),
                dy: plane(2).to_array(),
            },
        })
    }

    /// The columns of row `y` (as offsets from `x0`) where all three edge values are ≥ 0:
    /// an empty range when there are none.
    #[inline(always)]
    pub fn row_span(&self, y: i32) -> (i32, i32) {
        let dy = (y - self.y0) as i64;
        let row = [0, 1, 2].map(|i| self.e0[i] + self.step_y[i] * dy);
        let mut first = 0i64;
        let mut last = (self.x1 - self.x0) as i64;
        for (&e, &s) in row.iter().zip(&self.step_x) {
            // e + s·k ≥ 0 for the offsets k of the span.
            match s.signum() {
                1 => first = first.max(-e.div_euclid(s)),
                -1 => last = last.min(e.div_euclid(-s)),
                _ if e < 0 => return (0, -1),
                _ => {}
            }
        }
        (first.min(i32::MAX as i64) as i32, last.max(-1) as i32)
    }

    /// The edge steps of consecutive lanes, for the visibility pass's scan of small
    /// triangles: `k·step_x` in lane k, one lane multiply per edge. A small triangle's box
    /// spans fewer than ([`SMALL_SIDE`] + 1) · 256 fixed-point steps, so `|k·step_x|` <
    /// 8 · 65 · 256² < 2²⁶ fits the lanes.
    #[inline(always)]
    pub fn lane_steps<S: Isa>(&self, isa: S) -> [I32s<S>; 3] {
        debug_assert!(self.small, "only a small triangle's steps fit i32");
        let lane = isa.ramp(0);
        // Written out, not `map`: a closure compiled on its own has no AVX2.
        let [a, b, c] = self.step_x;
        [
            isa.i(a as i32) * lane,
            isa.i(b as i32) * lane,
            isa.i(c as i32) * lane,
        ]
    }
}

/// The values the planes interpolate, per corner, one lane per attribute (see [`Fill`]).
#[inline(always)]
fn vertex_values(
    surface: &Surface,
    triangle: &SurfaceTriangle,
    shading: ShadingMode,
) -> (Fill, [F32s<Portable>; 3]) {
    let vertices = triangle.vertices.map(|i| &surface.vertices[i as usize]);
    // Perspective-correct interpolation divides by the interpolated 1/w; a corner whose
    // 1/w is not positive (never after clipping) makes the triangle affine instead. (Not
    // needed for flat triangles, so not worked out before.)
    let perspective = || {
        vertices
            .iter()
            .all(|v| v.inv_w > 0.0 && v.inv_w <= f32::MAX)
    };
    let inv_w = |v: &crate::display::SurfaceVertex, perspective: bool| {
        if perspective { v.inv_w } else { 1.0 }
    };
    match shading {
        ShadingMode::Flat => {
            let [r, g, b] = to_rgb8(triangle.face_color);
            let rgba = u32::from_le_bytes([r, g, b, 255]);
            let values = vertices.map(|v| {
                let mut lanes = [0.0; LANES];
                lanes[0] = v.depth;
                Portable.f_array(lanes)
            });
            (Fill::Flat(rgba), values)
        }
        ShadingMode::Gouraud => {
            let perspective = perspective();
            let values = vertices.map(|v| {
                let w = inv_w(v, perspective);
                let c = v.color * w;
                Portable.f_array([v.depth, w, c.x, c.y, c.z, 0.0, 0.0, 0.0])
            });
            (Fill::Gouraud, values)
        }
        ShadingMode::Phong => {
            let perspective = perspective();
            let values = vertices.map(|v| {
                let w = inv_w(v, perspective);
                let (p, n) = (v.eye_position * w, v.eye_normal * w);
                Portable.f_array([v.depth, w, n.x, n.y, n.z, p.x, p.y, p.z])
            });
            (
                Fill::Phong {
                    face_normal: triangle.face_normal,
                },
                values,
            )
        }
    }
}

/// A triangle set up for exact scalar evaluation at any fixed-point point: the
/// occlusion-edge pass samples pixels at sub-pixel positions with it.
pub(super) struct ExactTriangle {
    /// Edge i is `a[i]·x + b[i]·y + c[i]` in fixed point; it is ≥ 0 inside.
    a: [i64; 3],
    b: [i64; 3],
    c: [i64; 3],
    /// `1 / (twice the area)`, turning edge values into barycentric weights.
    inverse_area: f64,
    depths: Vec3,
    inv_w: Vec3,
}

impl ExactTriangle {
    /// `triangle` at `scale`; `None` when it has no area.
    pub fn new(surface: &Surface, triangle: &SurfaceTriangle, scale: f32) -> Option<Self> {
        let vertices = triangle.vertices.map(|i| &surface.vertices[i as usize]);
        let q = vertices.map(|v| snap(v.screen, scale));
        let area = doubled_area(q);
        if area <= 0 {
            return None;
        }
        let (a, b, c) = edges(q);
        Some(Self {
            a,
            b,
            c,
            inverse_area: 1.0 / area as f64,
            depths: Vec3::from(vertices.map(|v| v.depth)),
            inv_w: Vec3::from(vertices.map(|v| v.inv_w)),
        })
    }

    /// Screen-space barycentric weights at the fixed-point point `p` (anywhere: outside
    /// the triangle some are negative).
    pub fn screen_bary(&self, p: [i64; 2]) -> Vec3 {
        Vec3::from(std::array::from_fn::<f32, 3, _>(|i| {
            ((self.a[i] * p[0] + self.b[i] * p[1] + self.c[i]) as f64 * self.inverse_area) as f32
        }))
    }

    /// The depth of the triangle's plane at the fixed-point point `p`.
    pub fn depth_at(&self, p: [i64; 2]) -> f32 {
        self.depths.dot(self.screen_bary(p))
    }

    /// How much the depth changes across one pixel, along x plus along y.
    pub fn depth_step(&self) -> f32 {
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
    pub fn covers(&self, p: [i64; 2]) -> bool {
        (0..3).all(|i| self.a[i] * p[0] + self.b[i] * p[1] + self.c[i] >= 0)
    }

    /// Perspective-correct weights from screen-space ones.
    pub fn perspective(&self, screen_bary: Vec3) -> Vec3 {
        perspective_correct(screen_bary, self.inv_w)
    }
}
