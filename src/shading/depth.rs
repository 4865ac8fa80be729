//! Hidden-line removal for the 3D overlays (edges, normals, light glyphs): whether a point
//! is hidden, judged against the same depth buffer the pixels come from.
//!
//! [`Visibility`] says which triangle the depth buffer shows at each pixel centre (scale
//! 1); a point is hidden where that triangle's depth plane, evaluated at the point's
//! screen position, lies clearly in front of it. "Clearly" is a tolerance of about one
//! pixel: one pixel's worth of world distance at the point's depth, plus how much the
//! occluder's depth changes across one pixel (so that a line on the surface, or on its
//! rim, is never hidden by the neighbouring triangle that owns the pixel it crosses).

use glam::{DVec2, Vec2, Vec3};

use crate::camera::Viewport;
use crate::display::{Surface, SurfaceTriangle};
use crate::raster::Visibility;

/// Distance between samples along a segment, in canvas units.
const SAMPLE_STEP: f32 = 0.5;
/// Most samples taken along one segment.
const MAX_SAMPLES: usize = 1 << 14;
/// How far outside the canvas segments are kept, in canvas units.
const CANVAS_MARGIN: f32 = 8.0;
/// Runs of samples this short between runs of the other kind are noise.
const NOISE_SAMPLES: usize = 2;
/// The tolerance, in pixels (see the module docs).
const TOLERANCE_PIXELS: f32 = 1.0;

/// The depth buffer of a lowered surface, for testing overlay points against it.
pub(crate) struct SceneDepth<'a> {
    surface: &'a Surface,
    visibility: Visibility,
    viewport: &'a Viewport,
    /// The near-plane distance.
    near: f32,
    /// Each triangle's depth as a function of the canvas position.
    planes: Vec<DepthPlane>,
}

/// `depth = gradient · p + offset` on a triangle, and `|gradient|`.
#[derive(Clone, Copy, Debug, Default)]
struct DepthPlane {
    gradient: DVec2,
    offset: f64,
    slope: f32,
}

/// A part of a segment, all visible or all hidden, in canvas units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Piece {
    /// Start on the canvas.
    pub from: Vec2,
    /// End on the canvas.
    pub to: Vec2,
    /// Whether the piece starts at the segment's first end (not cut by the near plane,
    /// the canvas or a change of visibility).
    pub at_start: bool,
    /// Whether it ends at the segment's second end.
    pub at_end: bool,
    /// Whether the surface leaves it in view.
    pub visible: bool,
}

impl<'a> SceneDepth<'a> {
    /// The depth buffer of `surface` as the rasterizer fills it at scale 1.
    pub fn new(surface: &'a Surface, viewport: &'a Viewport) -> Self {
        // Eye z at NDC z = −1 on the axis.
        let near = -viewport
            .projection
            .inverse()
            .project_point3(Vec3::new(0.0, 0.0, -1.0))
            .z;
        let planes = surface
            .triangles
            .iter()
            .map(|t| depth_plane(surface, t).unwrap_or_default())
            .collect();
        Self {
            surface,
            visibility: Visibility::new(surface),
            viewport,
            near,
            planes,
        }
    }

    /// The viewport the surface was projected with.
    pub fn viewport(&self) -> &Viewport {
        self.viewport
    }

    /// The near-plane distance.
    pub fn near(&self) -> f32 {
        self.near
    }

    /// The triangles shown at `count` pixels of row `y` from column `x` on (see
    /// [`Visibility::owners_in_row`]).
    pub fn owners_in_row(&self, y: i64, x: i64, count: usize, row: &mut Vec<u32>) {
        self.visibility.owners_in_row(y, x, count, row);
    }

    /// The lowered surface.
    pub fn surface(&self) -> &Surface {
        self.surface
    }

    /// Whether the eye-space point `eye` is hidden by the surface (or behind the camera).
    pub fn hides(&self, eye: Vec3) -> bool {
        if eye.z >= -self.near {
            return true;
        }
        let (screen, depth) = self.viewport.eye_to_screen(eye);
        let w = (self.viewport.projection * eye.extend(1.0)).w;
        self.hidden_at(screen, depth, self.tolerance(eye.z, w, depth))
    }

    /// The depth tolerance (see the module docs, without the occluder's slope) at a point
    /// of eye-space z `z`, clip w `w` and depth `depth`.
    fn tolerance(&self, z: f32, w: f32, depth: f32) -> f32 {
        // One pixel of world distance at this depth, towards the camera, in depth units.
        let pixel_world =
            2.0 * w / (self.viewport.projection.y_axis.y.abs() * self.viewport.size.y);
        let nearer = self.depth_of_z(z + pixel_world * TOLERANCE_PIXELS);
        (depth - nearer).abs() + 1e-7
    }

    /// Whether a point at canvas position `p` with depth `depth` is hidden, given its
    /// [`SceneDepth::tolerance`].
    fn hidden_at(&self, p: Vec2, depth: f32, tolerance: f32) -> bool {
        let Some(plane) = self
            .visibility
            .triangle_at(p.as_dvec2())
            .and_then(|owner| self.planes.get(owner))
        else {
            return false;
        };
        let occluder = (plane.gradient.dot(p.as_dvec2()) + plane.offset) as f32;
        occluder < depth - tolerance - plane.slope * TOLERANCE_PIXELS
    }

    /// The depth in [0, 1] of eye-space z (both projections map depth from z alone).
    fn depth_of_z(&self, z: f32) -> f32 {
        let clip = self.viewport.projection * Vec3::new(0.0, 0.0, z).extend(1.0);
        clip.z / clip.w * 0.5 + 0.5
    }

    /// The eye-space segment `a → b` on the canvas, cut where it enters the near plane and
    /// leaves the canvas, split into visible and hidden pieces. With `hidden` set the
    /// whole segment counts as hidden (an edge no front face uses).
    pub fn split(&self, a: Vec3, b: Vec3, hidden: bool) -> Vec<Piece> {
        let near = self.near * (1.0 + 1e-4);
        // Keep the part with z ≤ −near.
        let (mut a, mut b, mut at_start, mut at_end) = (a, b, true, true);
        let inside = |p: Vec3| p.z <= -near;
        match (inside(a), inside(b)) {
            (false, false) => return Vec::new(),
            (true, false) => {
                b = a + (b - a) * ((-near - a.z) / (b.z - a.z));
                at_end = false;
            }
            (false, true) => {
                a = a + (b - a) * ((-near - a.z) / (b.z - a.z));
                at_start = false;
            }
            (true, true) => {}
        }
        let project = |p: Vec3| {
            let clip = self.viewport.projection * p.extend(1.0);
            let (screen, depth) = self.viewport.clip_to_screen(clip);
            (screen, depth, clip.w)
        };
        let (sa, da, wa) = project(a);
        let (sb, db, wb) = project(b);
        // Clip the canvas segment to the canvas (Liang–Barsky).
        let lo = Vec2::splat(-CANVAS_MARGIN);
        let hi = self.viewport.size + CANVAS_MARGIN;
        let d = sb - sa;
        let (mut t0, mut t1) = (0.0f32, 1.0f32);
        for (p, q) in [
            (-d.x, sa.x - lo.x),
            (d.x, hi.x - sa.x),
            (-d.y, sa.y - lo.y),
            (d.y, hi.y - sa.y),
        ] {
            if p == 0.0 {
                if q < 0.0 {
                    return Vec::new();
                }
            } else {
                let r = q / p;
                if p < 0.0 {
                    t0 = t0.max(r);
                } else {
                    t1 = t1.min(r);
                }
            }
        }
        if t0 >= t1 || t0.is_nan() || t1.is_nan() || !sa.is_finite() || !sb.is_finite() {
            return Vec::new();
        }
        at_start &= t0 == 0.0;
        at_end &= t1 == 1.0;
        let length = d.length() * (t1 - t0);
        let n = ((length / SAMPLE_STEP).ceil() as usize).clamp(1, MAX_SAMPLES);
        let at = |t: f32| if t == 1.0 { sb } else { sa + d * t };
        let flags: Vec<bool> = if hidden {
            vec![false; n]
        } else {
            // The tolerance changes slowly along a segment: interpolate it between the ends.
            let (tol_a, tol_b) = (self.tolerance(a.z, wa, da), self.tolerance(b.z, wb, db));
            let mut flags: Vec<bool> = (0..n)
                .map(|i| {
                    let t = t0 + (t1 - t0) * (i as f32 + 0.5) / n as f32;
                    let depth = da + (db - da) * t;
                    !self.hidden_at(at(t), depth, tol_a + (tol_b - tol_a) * t)
                })
                .collect();
            // A run of up to a pixel (two samples) that disagrees with the runs on both
            // sides is noise at the scale of the depth buffer, not a change of visibility.
            let mut i = 0;
            while i < n {
                let mut end = i;
                while end < n && flags[end] == flags[i] {
                    end += 1;
                }
                if i > 0 && end < n && end - i <= NOISE_SAMPLES {
                    let outer = flags[i - 1];
                    flags[i..end].fill(outer);
                }
                i = end;
            }
            flags
        };
        let mut pieces = Vec::new();
        let mut start = 0;
        for i in 1..=n {
            if i == n || flags[i] != flags[start] {
                let (ta, tb) = (
                    t0 + (t1 - t0) * start as f32 / n as f32,
                    t0 + (t1 - t0) * i as f32 / n as f32,
                );
                pieces.push(Piece {
                    from: at(ta),
                    to: at(tb),
                    at_start: at_start && start == 0,
                    at_end: at_end && i == n,
                    visible: flags[start],
                });
                start = i;
            }
        }
        pieces
    }
}

/// The depth plane of `triangle` (depth is affine in canvas space on a triangle); `None`
/// for a degenerate one.
fn depth_plane(surface: &Surface, triangle: &SurfaceTriangle) -> Option<DepthPlane> {
    let [a, b, c] = triangle.vertices.map(|i| &surface.vertices[i as usize]);
    let (pa, pb, pc) = (
        a.screen.as_dvec2(),
        b.screen.as_dvec2(),
        c.screen.as_dvec2(),
    );
    let (e1, e2) = (pb - pa, pc - pa);
    let area = e1.perp_dot(e2);
    if area.abs() < 1e-12 {
        return None;
    }
    let (za, zb, zc) = (f64::from(a.depth), f64::from(b.depth), f64::from(c.depth));
    // g · e1 = zb − za and g · e2 = zc − za.
    let gradient = DVec2::new(
        ((zb - za) * e2.y - (zc - za) * e1.y) / area,
        ((zc - za) * e1.x - (zb - za) * e2.x) / area,
    );
    Some(DepthPlane {
        gradient,
        offset: za - gradient.dot(pa),
        slope: gradient.length() as f32,
    })
}
