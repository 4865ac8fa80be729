//! Homogeneous clipping of triangles against the near and far planes and a guard band.
//!
//! Clipping happens in clip space, before the perspective divide, where attributes are
//! still linear along edges. The guard band (twice the view volume in x and y) keeps
//! screen coordinates small enough for the rasterizer's fixed-point arithmetic while
//! leaving triangles that merely overlap the border unclipped.

use glam::{Vec3, Vec4};

use crate::lanes::{F32s, I32s, Isa, LANES, Lanes, Mask};

/// Half-width of the guard band in NDC units: |x|, |y| ≤ GUARD·w survive.
const GUARD: f32 = 2.0;

/// A polygon corner during clipping: its clip position and eye-space attributes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClipVertex {
    /// Clip-space position.
    pub clip: Vec4,
    /// Eye-space position.
    pub eye: Vec3,
    /// Eye-space normal (not yet re-normalized after interpolation).
    pub normal: Vec3,
    /// Lit colour for Gouraud.
    pub color: Vec3,
}

impl ClipVertex {
    fn lerp(&self, other: &Self, t: f32) -> Self {
        Self {
            clip: self.clip.lerp(other.clip, t),
            eye: self.eye.lerp(other.eye, t),
            normal: self.normal.lerp(other.normal, t),
            color: self.color.lerp(other.color, t),
        }
    }
}

/// Signed distances to the six planes; a vertex is inside where all are ≥ 0.
fn distances(c: Vec4) -> [f32; 6] {
    [
        c.z + c.w,
        c.w - c.z,
        GUARD * c.w - c.x,
        GUARD * c.w + c.x,
        GUARD * c.w - c.y,
        GUARD * c.w + c.y,
    ]
}

/// Where one clip position lies against the six planes and the eye, tested once per
/// vertex so that a triangle's tests are bit operations on its corners' codes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ClipCode(u8);

impl ClipCode {
    /// Bits 0–5: outside plane k (its distance is below 0).
    const OUTSIDE: u8 = 0b11_1111;
    /// Not inside every plane: some distance is not ≥ 0 (NaN is neither inside nor
    /// outside).
    const NOT_INSIDE: u8 = 1 << 6;
    /// In front of the eye: `w > 0`.
    const IN_FRONT: u8 = 1 << 7;

    /// The codes of [`LANES`] clip positions, given as lanes of their coordinates `x`,
    /// `y`, `z` and `w`: the six distances of [`distances`], by the same operations, tested
    /// in lanes.
    #[inline(always)]
    pub fn of_lanes<S: Isa>([x, y, z, w]: [F32s<S>; 4]) -> [Self; LANES] {
        let isa = w.isa();
        let (zero, guard) = (isa.f(0.0), isa.f(GUARD));
        let distances = [
            z + w,
            w - z,
            guard * w - x,
            guard * w + x,
            guard * w - y,
            guard * w + y,
        ];
        let mut code = flag(isa, w.gt(zero), Self::IN_FRONT);
        let mut inside = isa.mask(true);
        for (plane, d) in distances.into_iter().enumerate() {
            code = code | flag(isa, d.lt(zero), 1 << plane);
            inside = inside & d.ge(zero);
        }
        code = code | flag(isa, !inside, Self::NOT_INSIDE);
        code.to_array().map(|c| Self(c as u8))
    }

    /// Whether all three corners are in front of the eye.
    pub fn all_in_front(codes: [Self; 3]) -> bool {
        codes.iter().all(|c| c.0 & Self::IN_FRONT != 0)
    }

    /// Whether every corner is inside every plane (the common case: no clipping needed).
    pub fn all_inside(codes: [Self; 3]) -> bool {
        (codes[0].0 | codes[1].0 | codes[2].0) & Self::NOT_INSIDE == 0
    }

    /// Whether all corners are outside one plane (the triangle cannot be visible).
    pub fn all_outside_one_plane(codes: [Self; 3]) -> bool {
        codes[0].0 & codes[1].0 & codes[2].0 & Self::OUTSIDE != 0
    }
}

/// `bit` in the lanes of `mask`, 0 elsewhere. A function, not a closure: a closure
/// compiled on its own has no AVX2.
#[inline(always)]
fn flag<S: Isa>(isa: S, mask: Mask<S>, bit: u8) -> I32s<S> {
    mask.select_i32(isa.i(i32::from(bit)), isa.i(0))
}

/// Clips a convex polygon against all six planes (Sutherland–Hodgman). The intersection
/// point of an edge is always computed from its endpoints in a fixed order, so the two
/// triangles sharing an edge get bit-identical new vertices (no cracks).
pub fn clip_polygon(mut polygon: Vec<ClipVertex>) -> Vec<ClipVertex> {
    for plane in 0..6 {
        if polygon.is_empty() {
            break;
        }
        let mut out = Vec::with_capacity(polygon.len() + 2);
        for i in 0..polygon.len() {
            let a = &polygon[i];
            let b = &polygon[(i + 1) % polygon.len()];
            let (da, db) = (distances(a.clip)[plane], distances(b.clip)[plane]);
            if da >= 0.0 {
                out.push(*a);
            }
            if (da >= 0.0) != (db >= 0.0) {
                out.push(intersect(a, da, b, db));
            }
        }
        polygon = out;
    }
    polygon
}

fn intersect(a: &ClipVertex, da: f32, b: &ClipVertex, db: f32) -> ClipVertex {
    let key = |v: &ClipVertex| v.clip.to_array().map(f32::to_bits);
    if key(a) <= key(b) {
        a.lerp(b, da / (da - db))
    } else {
        b.lerp(a, db / (db - da))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The codes of `points`, [`LANES`] at a time on `isa`.
    fn codes_in_lanes<S: Lanes>(isa: S, points: &[Vec4]) -> Vec<ClipCode> {
        let mut codes = Vec::new();
        for set in points.chunks(LANES) {
            let lanes =
                |axis: usize| isa.f_array(std::array::from_fn(|k| set[k.min(set.len() - 1)][axis]));
            let set_codes = ClipCode::of_lanes([lanes(0), lanes(1), lanes(2), lanes(3)]);
            codes.extend_from_slice(&set_codes[..set.len()]);
        }
        codes
    }

    #[test]
    fn clip_codes_answer_what_the_plane_distances_say() {
        // Corners inside, outside, on the planes, behind the eye, infinite and NaN, in
        // triples; more corners than lanes, so that a short set of lanes is tested too.
        let corners = [
            Vec4::new(0.0, 0.0, 0.0, 1.0),
            Vec4::new(1.9, -1.9, 0.9, 1.0),
            Vec4::new(2.0, 0.0, 1.0, 1.0),
            Vec4::new(2.5, 0.0, 0.0, 1.0),
            Vec4::new(0.0, -3.0, 0.0, 1.0),
            Vec4::new(0.0, 0.0, -1.5, 1.0),
            Vec4::new(0.0, 0.0, 0.0, -1.0),
            Vec4::new(0.0, 0.0, 0.0, 0.0),
            Vec4::new(f32::NAN, 0.0, 0.0, 1.0),
            Vec4::new(0.0, f32::INFINITY, 0.0, 1.0),
            Vec4::new(0.0, 0.0, -0.0, -0.0),
        ];
        let codes = codes_in_lanes(crate::lanes::Portable, &corners);
        #[cfg(target_arch = "x86_64")]
        if let Some(isa) = crate::lanes::Avx2::detect() {
            assert_eq!(codes_in_lanes(isa, &corners), codes);
        }
        let count = corners.len();
        for (a, b, c) in (0..count)
            .flat_map(|a| (0..count).flat_map(move |b| (0..count).map(move |c| (a, b, c))))
        {
            let triangle = [corners[a], corners[b], corners[c]];
            let codes = [codes[a], codes[b], codes[c]];
            let inside = (triangle.iter()).all(|&v| distances(v).iter().all(|&d| d >= 0.0));
            let outside = (0..6).any(|plane| triangle.iter().all(|&v| distances(v)[plane] < 0.0));
            let in_front = triangle.iter().all(|v| v.w > 0.0);
            assert_eq!(ClipCode::all_inside(codes), inside, "{triangle:?}");
            assert_eq!(
                ClipCode::all_outside_one_plane(codes),
                outside,
                "{triangle:?}"
            );
            assert_eq!(ClipCode::all_in_front(codes), in_front, "{triangle:?}");
        }
    }
}
