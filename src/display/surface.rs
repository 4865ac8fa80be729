//! Lit triangles in screen space, carrying everything needed to colour any point of them.
//!
//! A surface keeps per-vertex eye-space positions and normals and the lights in eye space,
//! so a backend can colour a pixel centre, a refined vector triangle or a probe with
//! [`Surface::color_at`], which calls the lighting core: there is no second formula.

use std::collections::{BTreeMap, HashMap};

use glam::{Vec2, Vec3, Vec3A};

use super::Path;

use crate::hash::FastHash;
use crate::lighting::{Illumination, Light, Material, Rgb, SurfacePoint, shade, unit_or};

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
    /// Eye-space centroid of that face, where flat shading evaluates the model; zero in
    /// triangles of objects that are not flat-shaded (nothing reads it there).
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
    /// How eye-space positions follow from screen positions, when every vertex is one
    /// perspective camera's projection (lowering sets it; `None` for a surface built by
    /// hand or seen orthographically). With it, the rasterizer takes a pixel's position
    /// from its `1/w` instead of interpolating three more planes.
    pub eye_from_screen: Option<EyeFromScreen>,
}

/// Eye-space `p / w` at canvas point (x, y) under a perspective camera:
/// `(x·scale.x + offset.x, y·scale.y + offset.y, −1)`, `w` being the clip w (`−p.z`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EyeFromScreen {
    /// `p.x/w` and `p.y/w` per canvas unit.
    pub scale: Vec2,
    /// `p.x/w` and `p.y/w` at the canvas origin.
    pub offset: Vec2,
}

impl Surface {
    /// The colour of triangle `triangle` at the point with *perspective-corrected*
    /// barycentric coordinates `bary` (weights of its three vertices, summing to 1).
    pub fn color_at(&self, triangle: &SurfaceTriangle, bary: Vec3) -> Rgb {
        self.triangle_shading(triangle).color_at(bary)
    }

    /// Everything needed to colour points of `triangle`, fetched once (a rasterizer colours
    /// many pixels of one triangle). [`Surface::color_at`] is this followed by
    /// [`TriangleShading::color_at`].
    pub fn triangle_shading(&self, triangle: &SurfaceTriangle) -> TriangleShading<'_> {
        let object = &self.objects[triangle.object as usize];
        match object.shading {
            ShadingMode::Flat => TriangleShading::Flat(triangle.face_color),
            ShadingMode::Gouraud => TriangleShading::Gouraud(GouraudTriangle {
                colors: triangle.vertices.map(|i| self.vertices[i as usize].color),
            }),
            ShadingMode::Phong => TriangleShading::Phong(PhongTriangle {
                attributes: self.attributes(triangle),
                object,
                lights: &self.lights,
            }),
        }
    }

    /// The eye-space vertex attributes of `triangle`.
    pub fn attributes(&self, triangle: &SurfaceTriangle) -> TriangleAttributes {
        let vertices = triangle.vertices.map(|i| &self.vertices[i as usize]);
        TriangleAttributes {
            positions: vertices.map(|v| v.eye_position.into()),
            normals: vertices.map(|v| v.eye_normal.into()),
            face_normal: triangle.face_normal,
            orthographic: self.orthographic,
        }
    }

    /// The eye-space point of `triangle` at `bary`, with its normal interpolated (and
    /// re-normalized, as the lecture's fragment shader does) and its V.
    pub fn interpolate(&self, triangle: &SurfaceTriangle, bary: Vec3) -> SurfacePoint {
        self.attributes(triangle).point(bary)
    }

    /// V at an eye-space point.
    pub fn to_viewer(&self, position: Vec3) -> Vec3 {
        to_viewer(self.orthographic, position)
    }

    /// The lighting core at `point` with the settings of `object`.
    pub fn shade_point(&self, object: &SurfaceObject, point: &SurfacePoint) -> Rgb {
        shade(&object.material, &self.lights, object.illumination, point)
    }

    /// Perspective-correct barycentric weights from screen-space (linear) ones.
    pub fn perspective_correct(&self, triangle: &SurfaceTriangle, screen_bary: Vec3) -> Vec3 {
        let inv_w = Vec3::from(triangle.vertices.map(|i| self.vertices[i as usize].inv_w));
        perspective_correct(screen_bary, inv_w)
    }

    /// Twice the signed screen area of a triangle in canvas coordinates (y down). Lowering
    /// orders every triangle's vertices so that this is positive.
    pub fn signed_area(&self, triangle: &SurfaceTriangle) -> f32 {
        let [a, b, c] = triangle.vertices.map(|i| self.vertices[i as usize].screen);
        (b - a).perp_dot(c - a)
    }

    /// The triangle that covers canvas point `at` with the smallest depth, as the depth
    /// buffer decides: its index, its screen-space (linear) barycentric weights at `at`
    /// and its depth there.
    pub fn nearest_at(&self, at: Vec2) -> Option<(usize, Vec3, f32)> {
        let mut best: Option<(usize, Vec3, f32)> = None;
        for (index, triangle) in self.triangles.iter().enumerate() {
            let [a, b, c] = triangle.vertices.map(|i| &self.vertices[i as usize]);
            let area = self.signed_area(triangle);
            let w0 = (c.screen - b.screen).perp_dot(at - b.screen) / area;
            let w1 = (a.screen - c.screen).perp_dot(at - c.screen) / area;
            let w2 = 1.0 - w0 - w1;
            if w0 < 0.0 || w1 < 0.0 || w2 < 0.0 {
                continue;
            }
            let depth = w0 * a.depth + w1 * b.depth + w2 * c.depth;
            if best.is_none_or(|(.., d)| depth < d) {
                best = Some((index, Vec3::new(w0, w1, w2), depth));
            }
        }
        best
    }

    /// Moves the surface on the canvas by `offset` (panels); lighting is unaffected.
    pub fn translate(&mut self, offset: Vec2) {
        for v in &mut self.vertices {
            v.screen += offset;
        }
        if let Some(e) = &mut self.eye_from_screen {
            e.offset -= e.scale * offset;
        }
    }
}

/// Perspective-correct barycentric weights from screen-space (linear) ones, given the
/// `1/w` of the three vertices: `bᵢ·(1/wᵢ) / Σⱼ bⱼ·(1/wⱼ)`, as OpenGL interpolates.
pub fn perspective_correct(screen_bary: Vec3, inv_w: Vec3) -> Vec3 {
    let weighted = screen_bary * inv_w;
    let sum = weighted.x + weighted.y + weighted.z;
    if sum > 0.0 {
        weighted / sum
    } else {
        screen_bary
    }
}

/// V at an eye-space point: the constant (0, 0, 1) for an orthographic camera, else
/// `normalize(−p)`.
pub(crate) fn to_viewer(orthographic: bool, position: Vec3) -> Vec3 {
    if orthographic {
        Vec3::Z
    } else {
        unit_or(-position, Vec3::Z)
    }
}

/// How the points of one triangle get their colour, with the triangle's data copied out of
/// the [`Surface`] once.
#[derive(Clone, Copy, Debug)]
pub enum TriangleShading<'a> {
    /// Flat shading: the face colour everywhere.
    Flat(Rgb),
    /// Gouraud shading: the vertex colours, interpolated.
    Gouraud(GouraudTriangle),
    /// Phong shading: the lighting core at every point.
    Phong(PhongTriangle<'a>),
}

impl TriangleShading<'_> {
    /// The colour at perspective-corrected barycentric coordinates `bary`.
    pub fn color_at(&self, bary: Vec3) -> Rgb {
        match self {
            Self::Flat(color) => *color,
            Self::Gouraud(triangle) => triangle.color_at(bary),
            Self::Phong(triangle) => triangle.color_at(bary),
        }
    }
}

/// A Gouraud-shaded triangle: its three lit vertex colours.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GouraudTriangle {
    /// The colours lit at the vertices.
    pub colors: [Rgb; 3],
}

impl GouraudTriangle {
    /// The interpolated colour at perspective-corrected barycentric coordinates `bary`.
    pub fn color_at(&self, bary: Vec3) -> Rgb {
        let [a, b, c] = self.colors;
        a * bary.x + b * bary.y + c * bary.z
    }
}

/// The eye-space attributes of one triangle's vertices, for interpolating surface points.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TriangleAttributes {
    /// Eye-space vertex positions (SIMD vectors: interpolation is one multiply-add per
    /// vertex).
    pub positions: [Vec3A; 3],
    /// Unit eye-space vertex normals.
    pub normals: [Vec3A; 3],
    /// The face normal, used where the interpolated normal vanishes.
    pub face_normal: Vec3,
    /// Whether V is the constant (0, 0, 1).
    pub orthographic: bool,
}

impl TriangleAttributes {
    /// The point at perspective-corrected barycentric coordinates `bary`, with its normal
    /// interpolated and re-normalized (as the lecture's fragment shader does) and its V.
    pub fn point(&self, bary: Vec3) -> SurfacePoint {
        let [pa, pb, pc] = self.positions;
        let [na, nb, nc] = self.normals;
        let position = Vec3::from(pa * bary.x + pb * bary.y + pc * bary.z);
        let normal = Vec3::from(na * bary.x + nb * bary.y + nc * bary.z);
        let normal = unit_or(normal, self.face_normal);
        SurfacePoint {
            position,
            normal,
            to_viewer: to_viewer(self.orthographic, position),
        }
    }
}

/// A Phong-shaded triangle: its attributes and the lighting settings of its object.
#[derive(Clone, Copy, Debug)]
pub struct PhongTriangle<'a> {
    /// The vertex attributes.
    pub attributes: TriangleAttributes,
    /// The object's material, formula and mode.
    pub object: &'a SurfaceObject,
    /// The lights, in eye space.
    pub lights: &'a [Light],
}

impl PhongTriangle<'_> {
    /// The lighting core at the point with perspective-corrected barycentric coordinates
    /// `bary`.
    pub fn color_at(&self, bary: Vec3) -> Rgb {
        let point = self.attributes.point(bary);
        shade(
            &self.object.material,
            self.lights,
            self.object.illumination,
            &point,
        )
    }
}

/// A screen position snapped to 1/256 canvas unit, used to match vertices.
type SnappedPoint = (i64, i64);

fn snapped(p: Vec2) -> SnappedPoint {
    ((p.x * 256.0).round() as i64, (p.y * 256.0).round() as i64)
}

/// The open edges between two snapped points, from the smaller to the larger: their net
/// count, and where the first one each way starts.
#[derive(Default)]
struct SnappedPair {
    net: i32,
    forward_start: Option<Vec2>,
    backward_start: Option<Vec2>,
}

/// Triangle edges between two vertex indices, with each open pair's net count: for each
/// vertex, a list of the open pairs whose smaller index it is. A pair that closes (an edge
/// the other way cancelled it) leaves its list and its entry goes to the next pair that
/// opens, so the entries are as many as the pairs open at once: for a mesh, about a row of
/// its triangles and the silhouette so far, which fit the L1 cache whatever the mesh's
/// size. Meshes list their triangles in an order that keeps their vertices' indices close
/// (a sphere's rows one after the other), so the lists' heads are read nearly in order.
/// (With a linear-probing hash table of the pairs, rebuilt whenever closed pairs had
/// filled half of it, the outline took 9.4 % of a 200 k-triangle Gouraud frame; with these
/// lists it takes 4.7 %.)
struct OpenEdges {
    /// Per vertex index, its list's first entry in `pairs`, or [`OpenEdges::NONE`].
    heads: Vec<u32>,
    /// The entries: open pairs, and free ones (net count 0).
    pairs: Vec<OpenPair>,
    /// The first free entry, the others following through [`OpenPair::next`].
    free: u32,
    /// How many pairs were opened so far: the next one's [`OpenPair::order`].
    opened: u32,
}

#[derive(Clone, Copy)]
struct OpenPair {
    /// The vertex indices, `small < large`.
    small: u32,
    large: u32,
    /// Edges from the smaller index to the larger, minus those the other way; 0 in a free
    /// entry.
    net: i32,
    /// When the pair was opened (its count went from 0 to another value), in triangle
    /// order.
    order: u32,
    /// The next entry of the same list.
    next: u32,
}

impl OpenEdges {
    /// No entry: the end of a list.
    const NONE: u32 = u32::MAX;

    /// A table for edges among vertices `0..vertices`.
    fn new(vertices: usize) -> Self {
        Self {
            heads: vec![Self::NONE; vertices],
            pairs: Vec::new(),
            free: Self::NONE,
            opened: 0,
        }
    }

    /// Counts the edge from vertex `a` to vertex `b` (`a ≠ b`).
    #[inline(always)]
    fn add(&mut self, a: u32, b: u32) {
        let (small, large) = (a.min(b), a.max(b));
        let step = if a < b { 1 } else { -1 };
        let mut previous = Self::NONE;
        let mut at = self.heads[small as usize];
        while at != Self::NONE && self.pairs[at as usize].large != large {
            previous = at;
            at = self.pairs[at as usize].next;
        }
        if at == Self::NONE {
            let pair = OpenPair {
                small,
                large,
                net: step,
                order: self.opened,
                next: self.heads[small as usize],
            };
            let entry = if self.free == Self::NONE {
                self.pairs.push(pair);
                self.pairs.len() as u32 - 1
            } else {
                let entry = self.free;
                self.free = self.pairs[entry as usize].next;
                self.pairs[entry as usize] = pair;
                entry
            };
            self.heads[small as usize] = entry;
            self.opened += 1;
            return;
        }
        let pair = &mut self.pairs[at as usize];
        pair.net += step;
        if pair.net != 0 {
            return;
        }
        let next = std::mem::replace(&mut pair.next, self.free);
        self.free = at;
        if previous == Self::NONE {
            self.heads[small as usize] = next;
        } else {
            self.pairs[previous as usize].next = next;
        }
    }

    /// The open pairs, in no particular order.
    fn open(&self) -> impl Iterator<Item = &OpenPair> {
        self.pairs.iter().filter(|p| p.net != 0)
    }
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
        // First by vertex index: a triangle edge that a neighbour runs the other way over
        // the same two vertices cancels it (nearly every edge inside a mesh). The open
        // edges at any moment are few (about a row of a mesh's triangles, the silhouette
        // so far and its seams), so the table stays in the cache whatever the mesh's size.
        // Each pair of vertices keeps its net count (positive from the smaller index to
        // the larger) and when it first opened, so that what is left comes out in
        // triangle order.
        let mut open = OpenEdges::new(self.vertices.len());
        for t in &self.triangles {
            let [i, j, k] = t.vertices;
            for (a, b) in [(i, j), (j, k), (k, i)] {
                if a != b {
                    open.add(a, b);
                }
            }
        }
        // (when opened, from, to, how many times), from and to in the net direction.
        let mut unmatched: Vec<(u32, u32, u32, i32)> = (open.open())
            .map(|pair| {
                let (from, to) = if pair.net > 0 {
                    (pair.small, pair.large)
                } else {
                    (pair.large, pair.small)
                };
                (pair.order, from, to, pair.net.abs())
            })
            .collect();
        unmatched.sort_unstable();
        // Then by position: vertices that snap to the same point (a mesh's seams and poles,
        // a clipped triangle's new corners) are one, and edges over the same two points
        // cancel as above. What one direction has more of is boundary, starting at that
        // direction's first vertex in triangle order.
        let mut pairs: HashMap<(SnappedPoint, SnappedPoint), SnappedPair, FastHash> =
            HashMap::default();
        for &(_, from, to, count) in &unmatched {
            let (start, end) = (
                self.vertices[from as usize].screen,
                self.vertices[to as usize].screen,
            );
            let (ka, kb) = (snapped(start), snapped(end));
            if ka == kb {
                continue;
            }
            let pair = pairs.entry((ka.min(kb), ka.max(kb))).or_default();
            if ka < kb {
                pair.net += count;
                pair.forward_start.get_or_insert(start);
            } else {
                pair.net -= count;
                pair.backward_start.get_or_insert(start);
            }
        }
        let mut boundary: Vec<((SnappedPoint, SnappedPoint), (Vec2, i32))> = (pairs.into_iter())
            .filter_map(|((small, large), pair)| match pair.net.signum() {
                1 => Some(((small, large), (pair.forward_start?, pair.net))),
                -1 => Some(((large, small), (pair.backward_start?, -pair.net))),
                _ => None,
            })
            .collect();
        let mut outgoing: BTreeMap<SnappedPoint, Vec<BoundaryEdge>> = BTreeMap::new();
        boundary.sort_unstable_by_key(|(key, _)| *key);
        for ((ka, kb), (from, n)) in boundary.into_iter().rev() {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::display::PathCommand;
    use crate::lighting::random::Rng;

    /// A surface of `triangles` over vertices at `points` (positive signed area each).
    fn surface(points: &[[f32; 2]], triangles: &[[u32; 3]]) -> Surface {
        let vertex = |&[x, y]: &[f32; 2]| SurfaceVertex {
            screen: Vec2::new(x, y),
            depth: 0.5,
            inv_w: 1.0,
            eye_position: Vec3::ZERO,
            eye_normal: Vec3::Z,
            color: Rgb::ZERO,
        };
        let triangle = |&vertices: &[u32; 3]| SurfaceTriangle {
            vertices,
            object: 0,
            face_normal: Vec3::Z,
            face_centroid: Vec3::ZERO,
            face_color: Rgb::ZERO,
        };
        let surface = Surface {
            vertices: points.iter().map(vertex).collect(),
            triangles: triangles.iter().map(triangle).collect(),
            ..Surface::default()
        };
        for t in &surface.triangles {
            assert!(surface.signed_area(t) > 0.0, "test triangles are oriented");
        }
        surface
    }

    /// The outline's loops, each as the points it visits.
    fn loops(path: &Path) -> Vec<Vec<[f32; 2]>> {
        let mut loops: Vec<Vec<[f32; 2]>> = Vec::new();
        for command in &path.commands {
            match *command {
                PathCommand::MoveTo(p) => loops.push(vec![p.to_array()]),
                PathCommand::LineTo(p) => loops.last_mut().unwrap().push(p.to_array()),
                PathCommand::Close => {}
                other => panic!("an outline has only straight segments, not {other:?}"),
            }
        }
        loops
    }

    #[test]
    fn a_seam_of_duplicated_vertices_is_not_part_of_the_outline() {
        // A square as two triangles whose shared edge has its own vertices on each side
        // (2 and 4, 0 and 5 share points), as a mesh's seam does.
        let square = surface(
            &[
                [0.0, 0.0],
                [10.0, 0.0],
                [10.0, 10.0],
                [0.0, 10.0],
                [10.0, 10.0],
                [0.0, 0.0],
            ],
            &[[0, 1, 2], [5, 4, 3]],
        );
        let loops = loops(&square.outline());
        assert_eq!(loops.len(), 1, "{loops:?}");
        let mut corners = loops[0].clone();
        corners.sort_by(|a, b| a.partial_cmp(b).unwrap());
        assert_eq!(
            corners,
            [[0.0, 0.0], [0.0, 10.0], [10.0, 0.0], [10.0, 10.0]],
            "{loops:?}"
        );
    }

    #[test]
    fn points_within_a_snapping_step_are_one_vertex_and_apart_ones_are_two() {
        // Vertex 3 is 1/1000 unit from vertex 2: the same point. Vertex 5 is 1/100 unit
        // from vertex 2, so the second pair of triangles leaves a slit.
        let points = [
            [0.0, 0.0],
            [10.0, 0.0],
            [10.0, 10.0],
            [10.001, 10.0],
            [0.0, 10.0],
            [10.01, 10.0],
        ];
        let joined = surface(&points, &[[0, 1, 2], [0, 3, 4]]);
        assert_eq!(
            loops(&joined.outline()).iter().map(Vec::len).sum::<usize>(),
            4
        );
        let slit = surface(&points, &[[0, 1, 2], [0, 5, 4]]);
        assert_eq!(
            loops(&slit.outline()).iter().map(Vec::len).sum::<usize>(),
            6
        );
    }

    #[test]
    fn separate_pieces_give_one_loop_each_and_overlaps_count_twice() {
        let points = [
            [0.0, 0.0],
            [4.0, 0.0],
            [0.0, 4.0],
            [10.0, 0.0],
            [14.0, 0.0],
            [10.0, 4.0],
        ];
        let two = surface(&points, &[[0, 1, 2], [3, 4, 5]]);
        assert_eq!(loops(&two.outline()).len(), 2);
        // The same triangle twice: its boundary twice, so the non-zero fill still covers it.
        let twice = surface(&points, &[[0, 1, 2], [0, 1, 2]]);
        let loops = loops(&twice.outline());
        assert_eq!(loops.iter().map(Vec::len).sum::<usize>(), 6, "{loops:?}");
    }

    #[test]
    fn the_outline_is_what_is_left_once_opposite_edges_cancel() {
        // Random triangles over a 12 × 12 grid whose points are each two vertices (as at
        // a seam), so edges meet in both directions, several times, by index and by
        // position; thousands of pairs open at once make the edge table grow and delete
        // out of order. The reference counts every edge by position directly.
        let mut rng = Rng::new(1);
        let side = 12;
        let grid = side * side;
        let points: Vec<[f32; 2]> = (0..2 * grid)
            .map(|v| {
                [
                    (v % grid % side) as f32 * 10.0,
                    (v % grid / side) as f32 * 10.0,
                ]
            })
            .collect();
        let mut triangles = Vec::new();
        while triangles.len() < 3000 {
            let mut t = [0; 3].map(|_| rng.below(2 * grid) as u32);
            let [a, b, c] = t.map(|v| Vec2::from(points[v as usize]));
            let area = (b - a).perp_dot(c - a);
            if area < 0.0 {
                t.swap(1, 2);
            }
            if area != 0.0 {
                triangles.push(t);
            }
        }
        let mut net: BTreeMap<([i64; 2], [i64; 2]), i32> = BTreeMap::new();
        let key = |p: [f32; 2]| p.map(|c| c as i64);
        for t in &triangles {
            for (a, b) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
                let (a, b) = (key(points[a as usize]), key(points[b as usize]));
                *net.entry((a.min(b), a.max(b))).or_default() += if a < b { 1 } else { -1 };
            }
        }
        let mut expected: Vec<([i64; 2], [i64; 2])> = Vec::new();
        for (&(a, b), &n) in &net {
            let edge = if n > 0 { (a, b) } else { (b, a) };
            expected.extend(std::iter::repeat_n(edge, n.unsigned_abs() as usize));
        }
        expected.sort();
        let mut drawn: Vec<([i64; 2], [i64; 2])> = Vec::new();
        for points in loops(&surface(&points, &triangles).outline()) {
            for (k, &p) in points.iter().enumerate() {
                drawn.push((key(p), key(points[(k + 1) % points.len()])));
            }
        }
        drawn.sort();
        assert!(expected.len() > 100, "{}", expected.len());
        assert_eq!(drawn, expected);
    }

    #[test]
    fn the_open_edge_table_holds_each_open_pair_once_with_its_net_count_and_opening() {
        // Edges among 300 vertices in random order: tens of thousands of additions, with
        // pairs opened, cancelled and opened again, and lists of several pairs. The
        // reference is a map of each open pair's count and opening number.
        let mut rng = Rng::new(2);
        let mut open = OpenEdges::new(300);
        let mut reference: BTreeMap<(u32, u32), (i32, u32)> = BTreeMap::new();
        let mut opened = 0;
        let mut most_open = 0;
        for step in 0..60_000 {
            let (a, b) = (rng.below(300) as u32, rng.below(300) as u32);
            if a == b {
                continue;
            }
            open.add(a, b);
            let key = (a.min(b), a.max(b));
            let (net, _) = reference.entry(key).or_insert_with(|| {
                opened += 1;
                (0, opened - 1)
            });
            *net += if a < b { 1 } else { -1 };
            if *net == 0 {
                reference.remove(&key);
            }
            most_open = most_open.max(reference.len());
            if step % 10_000 == 0 || step == 59_999 {
                let mut held: Vec<((u32, u32), i32, u32)> = open
                    .open()
                    .map(|p| ((p.small, p.large), p.net, p.order))
                    .collect();
                held.sort();
                let expected: Vec<((u32, u32), i32, u32)> =
                    reference.iter().map(|(&k, &(n, o))| (k, n, o)).collect();
                assert_eq!(held, expected, "after {step} edges");
            }
        }
        // Closed pairs' entries were taken again.
        assert_eq!(open.pairs.len(), most_open);
    }
}
