//! Lit triangles in screen space, carrying everything needed to colour any point of them.
//!
//! A surface keeps per-vertex eye-space positions and normals and the lights in eye space,
//! so a backend can colour a pixel centre, a refined vector triangle or a probe with
//! [`Surface::color_at`], which calls the lighting core: there is no second formula.

use glam::{Vec2, Vec3};

use super::Path;

use crate::lighting::{Illumination, Light, Material, Rgb, SurfacePoint, shade};

/// Where the lighting equation is evaluated.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum ShadingMode {
    /// Once per face, at its centroid, with the face normal.
    Flat,
    /// At the vertices; colours are interpolated across each triangle.
    Gouraud,
    /// At every pixel, with interpolated position and normal.
    #[default]
    Phong,
}

/// How one object of a surface is lit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfaceObject {
    /// Reflection coefficients.
    pub material: Material,
    /// The formula (Phong, Blinn-Phong, toon).
    pub illumination: Illumination,
    /// Where it is evaluated.
    pub shading: ShadingMode,
}

/// A projected vertex with its eye-space attributes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfaceVertex {
    /// Position in canvas units (y down).
    pub screen: Vec2,
    /// Depth in [0, 1], 0 at the near plane; linear in screen space.
    pub depth: f32,
    /// `1/w` of the clip position, for perspective-correct interpolation.
    pub inv_w: f32,
    /// Eye-space position.
    pub eye_position: Vec3,
    /// Unit eye-space normal (the normal matrix already applied).
    pub eye_normal: Vec3,
    /// The lit colour at this vertex, used by Gouraud shading.
    pub color: Rgb,
}

/// A front-facing projected triangle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfaceTriangle {
    /// Indices into [`Surface::vertices`], ordered so that [`Surface::signed_area`] is
    /// positive.
    pub vertices: [u32; 3],
    /// Index into [`Surface::objects`].
    pub object: u32,
    /// Unit eye-space normal of the face the triangle was cut from.
    pub face_normal: Vec3,
    /// Eye-space centroid of that face, where flat shading evaluates the model.
    pub face_centroid: Vec3,
    /// The face's colour, lit once at its centroid (flat shading).
    pub face_color: Rgb,
}

/// All lit triangles of one panel, depth-tested against each other.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Surface {
    /// Projected vertices.
    pub vertices: Vec<SurfaceVertex>,
    /// Visible (front-facing, clipped) triangles.
    pub triangles: Vec<SurfaceTriangle>,
    /// Lighting settings, one per object.
    pub objects: Vec<SurfaceObject>,
    /// The lights, in eye space.
    pub lights: Vec<Light>,
    /// Whether V is the constant (0, 0, 1) (orthographic camera) or `normalize(−p)`.
    pub orthographic: bool,
}

impl Surface {
    /// The colour of triangle `triangle` at the point with *perspective-corrected*
    /// barycentric coordinates `bary` (weights of its three vertices, summing to 1).
    pub fn color_at(&self, triangle: &SurfaceTriangle, bary: Vec3) -> Rgb {
        let object = &self.objects[triangle.object as usize];
        match object.shading {
            ShadingMode::Flat => triangle.face_color,
            ShadingMode::Gouraud => {
                let [a, b, c] = triangle.vertices.map(|i| self.vertices[i as usize].color);
                a * bary.x + b * bary.y + c * bary.z
            }
            ShadingMode::Phong => self.shade_point(object, &self.interpolate(triangle, bary)),
        }
    }

    /// The eye-space point of `triangle` at `bary`, with its normal interpolated (and
    /// re-normalized, as the lecture's fragment shader does) and its V.
    pub fn interpolate(&self, triangle: &SurfaceTriangle, bary: Vec3) -> SurfacePoint {
        let [a, b, c] = triangle.vertices.map(|i| &self.vertices[i as usize]);
        let position = a.eye_position * bary.x + b.eye_position * bary.y + c.eye_position * bary.z;
        let normal = (a.eye_normal * bary.x + b.eye_normal * bary.y + c.eye_normal * bary.z)
            .normalize_or(triangle.face_normal);
        SurfacePoint {
            position,
            normal,
            to_viewer: self.to_viewer(position),
        }
    }

    /// V at an eye-space point.
    pub fn to_viewer(&self, position: Vec3) -> Vec3 {
        if self.orthographic {
            Vec3::Z
        } else {
            (-position).normalize_or(Vec3::Z)
        }
    }

    /// The lighting core at `point` with the settings of `object`.
    pub fn shade_point(&self, object: &SurfaceObject, point: &SurfacePoint) -> Rgb {
        shade(&object.material, &self.lights, object.illumination, point)
    }

    /// Perspective-correct barycentric weights from screen-space (linear) ones.
    pub fn perspective_correct(&self, triangle: &SurfaceTriangle, screen_bary: Vec3) -> Vec3 {
        let w = Vec3::from(triangle.vertices.map(|i| self.vertices[i as usize].inv_w));
        let weighted = screen_bary * w;
        let sum = weighted.x + weighted.y + weighted.z;
        if sum > 0.0 {
            weighted / sum
        } else {
            screen_bary
        }
    }

    /// Twice the signed screen area of a triangle in canvas coordinates (y down). Lowering
    /// orders every triangle's vertices so that this is positive.
    pub fn signed_area(&self, triangle: &SurfaceTriangle) -> f32 {
        let [a, b, c] = triangle.vertices.map(|i| self.vertices[i as usize].screen);
        (b - a).perp_dot(c - a)
    }

    /// Moves the surface on the canvas by `offset` (panels); lighting is unaffected.
    pub fn translate(&mut self, offset: Vec2) {
        for v in &mut self.vertices {
            v.screen += offset;
        }
    }
}

/// A screen position snapped to 1/256 canvas unit, used to match vertices.
type SnappedPoint = (i64, i64);

fn snapped(p: Vec2) -> SnappedPoint {
    ((p.x * 256.0).round() as i64, (p.y * 256.0).round() as i64)
}

/// A directed boundary edge waiting to be chained: its start point and its end key.
#[derive(Clone, Copy)]
struct BoundaryEdge {
    from: Vec2,
    to: SnappedPoint,
}

impl Surface {
    /// The silhouette of the surface: the closed loops formed by triangle edges that only
    /// one triangle uses, oriented like the triangles, so that filling the path with the
    /// non-zero rule covers exactly the union of all triangles. Vertices are matched by
    /// their screen position snapped to 1/256 unit, so seams of a mesh (duplicated
    /// vertices with different normals) do not count as boundaries. The result does not
    /// depend on hash order (figures are byte-for-byte reproducible).
    pub fn outline(&self) -> Path {
        use std::collections::{BTreeMap, HashMap};
        // Count each directed edge; an edge met in both directions is interior.
        let mut counts: HashMap<(SnappedPoint, SnappedPoint), (Vec2, i32)> = HashMap::new();
        for t in &self.triangles {
            let p = t.vertices.map(|i| self.vertices[i as usize].screen);
            for k in 0..3 {
                let (a, b) = (p[k], p[(k + 1) % 3]);
                let (ka, kb) = (snapped(a), snapped(b));
                if ka == kb {
                    continue;
                }
                match counts.get_mut(&(kb, ka)) {
                    Some(reverse) if reverse.1 > 0 => reverse.1 -= 1,
                    _ => counts.entry((ka, kb)).or_insert((a, 0)).1 += 1,
                }
            }
        }
        let mut outgoing: BTreeMap<SnappedPoint, Vec<BoundaryEdge>> = BTreeMap::new();
        let mut sorted: Vec<_> = counts.into_iter().filter(|(_, (_, n))| *n > 0).collect();
        sorted.sort_unstable_by_key(|(key, _)| *key);
        for ((ka, kb), (from, n)) in sorted.into_iter().rev() {
            for _ in 0..n {
                outgoing
                    .entry(ka)
                    .or_default()
                    .push(BoundaryEdge { from, to: kb });
            }
        }
        // Every vertex of a triangle set's boundary has as many edges in as out, so
        // following unused edges from any start always returns to it.
        let starts: Vec<SnappedPoint> = outgoing.keys().copied().collect();
        let mut path = Path::new();
        for start in starts {
            while let Some(first) = outgoing.get_mut(&start).and_then(Vec::pop) {
                path.move_to(first.from);
                let mut current = first.to;
                while current != start {
                    let Some(edge) = outgoing.get_mut(&current).and_then(Vec::pop) else {
                        break;
                    };
                    path.line_to(edge.from);
                    current = edge.to;
                }
                path.close();
            }
        }
        path
    }
}
