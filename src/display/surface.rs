//! Lit triangles in screen space, carrying everything needed to colour any point of them.
//!
//! A surface keeps per-vertex eye-space positions and normals and the lights in eye space,
//! so a backend can colour a pixel centre, a refined vector triangle or a probe with
//! [`Surface::color_at`], which calls the lighting core: there is no second formula.

use glam::{Vec2, Vec3, Vec3A};

use super::Path;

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

/// The indices of `points`, those of equal points next to each other and each run of them
/// in increasing order: a stable radix sort of the points packed into 64-bit keys, 11
/// bits a pass (a comparison sort, when the points span too much to pack).
fn places_by_point(points: &[SnappedPoint]) -> Vec<u32> {
    const DIGIT: u32 = 11;
    let Some(&first) = points.first() else {
        return Vec::new();
    };
    let (lo, hi) = points.iter().fold((first, first), |(lo, hi), &(x, y)| {
        ((lo.0.min(x), lo.1.min(y)), (hi.0.max(x), hi.1.max(y)))
    });
    let span_bits = |lo: i64, hi: i64| {
        hi.checked_sub(lo)
            .map(|d| u64::BITS - (d as u64).leading_zeros())
    };
    let (Some(x_bits), Some(y_bits)) = (span_bits(lo.0, hi.0), span_bits(lo.1, hi.1)) else {
        return sorted_places(points);
    };
    if x_bits + y_bits > u64::BITS {
        return sorted_places(points);
    }
    let mut items: Vec<(u64, u32)> = (points.iter().enumerate())
        .map(|(place, &(x, y))| {
            // A shift by all 64 bits comes only with an x span of 0.
            let x = ((x - lo.0) as u64).checked_shl(y_bits).unwrap_or(0);
            (x | (y - lo.1) as u64, place as u32)
        })
        .collect();
    let mut spare = vec![(0, 0); items.len()];
    let mut counts = vec![0usize; 1 << DIGIT];
    for pass in 0..(x_bits + y_bits).div_ceil(DIGIT) {
        let digit = |key: u64| (key >> (pass * DIGIT)) as usize & ((1 << DIGIT) - 1);
        counts.fill(0);
        for &(key, _) in &items {
            counts[digit(key)] += 1;
        }
        let mut start = 0;
        for count in &mut counts {
            (*count, start) = (start, start + *count);
        }
        for &item in &items {
            let slot = &mut counts[digit(item.0)];
            spare[*slot] = item;
            *slot += 1;
        }
        std::mem::swap(&mut items, &mut spare);
    }
    items.into_iter().map(|(_, place)| place).collect()
}

/// [`places_by_point`] by a comparison sort.
fn sorted_places(points: &[SnappedPoint]) -> Vec<u32> {
    let mut items: Vec<(SnappedPoint, u32)> = (points.iter().enumerate())
        .map(|(place, &point)| (point, place as u32))
        .collect();
    items.sort_unstable();
    items.into_iter().map(|(_, place)| place).collect()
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
        use std::collections::BTreeMap;
        // Vertices that snap to the same point (a mesh's seams and poles) share one id.
        // Ids are numbered in the order the triangles first use them, so that the rows
        // below are filled in nearly the order of the triangles. Each used vertex is
        // snapped once and sorted with its point: a hash map of a dense mesh's points
        // misses the cache on almost every vertex.
        let mut ids = vec![u32::MAX; self.vertices.len()];
        // The used vertices, in the order the triangles first use them (their places).
        let mut used: Vec<u32> = Vec::new();
        for t in &self.triangles {
            for &v in &t.vertices {
                if ids[v as usize] == u32::MAX {
                    // Listed; the id itself is set below.
                    ids[v as usize] = 0;
                    used.push(v);
                }
            }
        }
        let points: Vec<SnappedPoint> = (used.iter())
            .map(|&v| snapped(self.vertices[v as usize].screen))
            .collect();
        // For each place, the first place of its point.
        let mut first_place = vec![0u32; used.len()];
        let order = places_by_point(&points);
        for same in order.chunk_by(|&a, &b| points[a as usize] == points[b as usize]) {
            for &place in same {
                first_place[place as usize] = same[0];
            }
        }
        let mut keys: Vec<SnappedPoint> = Vec::new();
        let mut place_ids = vec![0u32; used.len()];
        for (place, &v) in used.iter().enumerate() {
            let first = first_place[place] as usize;
            if first == place {
                place_ids[place] = keys.len() as u32;
                keys.push(points[place]);
            }
            ids[v as usize] = place_ids[first];
        }
        // Each edge between two distinct ids, in the row of its smaller id: (smaller id,
        // (larger id, whether it runs from the smaller one, its start vertex)).
        let mut undirected = Vec::with_capacity(self.triangles.len() * 3);
        for t in &self.triangles {
            let [i, j, k] = t.vertices;
            for (a, b) in [(i, j), (j, k), (k, i)] {
                let (from, to) = (ids[a as usize], ids[b as usize]);
                if from != to {
                    undirected.push((from.min(to), (from.max(to), from < to, a)));
                }
            }
        }
        // Compressed rows: `first[s]..first[s + 1]` holds the edges of row `s`, in
        // triangle order.
        let mut first = vec![0u32; keys.len() + 1];
        for &(row, _) in &undirected {
            first[row as usize + 1] += 1;
        }
        for s in 1..first.len() {
            first[s] += first[s - 1];
        }
        let mut cursor = first.clone();
        let mut edges = vec![(0u32, false, 0u32); undirected.len()];
        for &(row, edge) in &undirected {
            edges[cursor[row as usize] as usize] = edge;
            cursor[row as usize] += 1;
        }
        // An edge met as often in both directions is interior; what one direction has
        // more of is boundary, starting at that direction's first vertex in triangle
        // order (the sort is stable).
        let mut boundary = Vec::new();
        for s in 0..keys.len() {
            let row = &mut edges[first[s] as usize..first[s + 1] as usize];
            row.sort_by_key(|&(other, _, _)| other);
            for run in row.chunk_by(|a, b| a.0 == b.0) {
                let forward = run.iter().filter(|e| e.1).count() as i32;
                let net = 2 * forward - run.len() as i32;
                // The direction with more edges has one in the run.
                if net != 0
                    && let Some(&(other, _, vertex)) = run.iter().find(|e| e.1 == (net > 0))
                {
                    let (a, b) = if net > 0 {
                        (s as u32, other)
                    } else {
                        (other, s as u32)
                    };
                    let from = self.vertices[vertex as usize].screen;
                    boundary.push(((keys[a as usize], keys[b as usize]), (from, net.abs())));
                }
            }
        }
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
    fn the_radix_sort_of_points_is_the_comparison_sort() {
        // A small random generator (xorshift), points with many repeats, spans from none
        // to more than 64 bits together (the comparison sort's fallback).
        let mut state = 0x9e37_79b9_7f4a_7c15_u64;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        for span in [0, 1, 7, 300, 1 << 20, 1 << 40, i64::MAX] {
            for n in [0, 1, 2, 17, 5000] {
                let points: Vec<SnappedPoint> = (0..n)
                    .map(|_| {
                        let coordinate = |r: u64| (r % (span as u64 / 2 + 1)) as i64 - span / 4;
                        (coordinate(next()), coordinate(next()))
                    })
                    .collect();
                assert_eq!(
                    places_by_point(&points),
                    sorted_places(&points),
                    "{span} {n}"
                );
            }
        }
        let extremes = [
            (i64::MIN, 0),
            (i64::MAX, 0),
            (0, i64::MIN),
            (0, 0),
            (i64::MIN, 0),
        ];
        assert_eq!(places_by_point(&extremes), sorted_places(&extremes));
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
}
