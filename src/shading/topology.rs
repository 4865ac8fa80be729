//! A mesh's connectivity for the overlays: vertices welded by position, and every edge
//! with the triangles that use it.
//!
//! Meshes repeat vertices where normals differ (a sphere's seam, the 24-vertex cube), so
//! indices alone do not say which triangles are neighbours; positions do.

use std::collections::HashMap;

use glam::{Mat4, Vec3};

use crate::geometry::Mesh;
use crate::hash::FastHash;

/// Vertices closer than this fraction of the mesh's extent are one vertex.
const WELD_TOLERANCE: f32 = 1e-5;

/// One edge of a [`Topology`]: its two welded vertices (`a < b`) and where its triangles
/// are listed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct TopologyEdge {
    /// First vertex (the smaller index).
    pub a: u32,
    /// Second vertex.
    pub b: u32,
    /// Its triangles: `Topology::edge_triangles[first..first + count]`.
    first: u32,
    count: u32,
}

/// Welded vertices, triangles over them, and edges (see the module docs).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Topology {
    /// For each mesh vertex, its welded vertex.
    pub welded: Vec<u32>,
    /// The object-space position of each welded vertex.
    pub positions: Vec<Vec3>,
    /// The mesh's triangles in welded vertices, with the face each belongs to; triangles
    /// whose corners weld together are left out.
    pub triangles: Vec<([u32; 3], u32)>,
    /// Edges, sorted by their vertices.
    pub edges: Vec<TopologyEdge>,
    /// Indices into `triangles`, grouped by edge.
    edge_triangles: Vec<u32>,
}

impl Topology {
    /// Welds `mesh`'s vertices and finds its edges.
    pub fn new(mesh: &Mesh) -> Self {
        let extent = mesh
            .positions
            .iter()
            .fold(0.0f32, |m, p| m.max(p.abs().max_element()));
        let tolerance = (extent * WELD_TOLERANCE).max(f32::MIN_POSITIVE);
        let cell = 2.0 * tolerance;
        let mut cells: HashMap<(i64, i64, i64), Vec<u32>, FastHash> =
            HashMap::with_capacity_and_hasher(mesh.positions.len(), FastHash);
        let mut positions: Vec<Vec3> = Vec::new();
        let mut welded = Vec::with_capacity(mesh.positions.len());
        for &p in &mesh.positions {
            let scaled = p / cell;
            let key = scaled.floor().as_i64vec3().to_array();
            // Cells are two tolerances wide, so a vertex within the tolerance of p lies in
            // p's cell or in the neighbour on the side of p's nearer cell wall, per axis.
            let fraction = scaled - scaled.floor();
            let steps = fraction.to_array().map(|f| if f < 0.5 { -1 } else { 1 });
            let mut found = None;
            'search: for mask in 0..8u8 {
                let step = |axis: usize| {
                    key[axis]
                        + if mask >> axis & 1 == 1 {
                            steps[axis]
                        } else {
                            0
                        }
                };
                let near = (step(0), step(1), step(2));
                for &id in cells.get(&near).into_iter().flatten() {
                    if (positions[id as usize] - p).abs().max_element() <= tolerance {
                        found = Some(id);
                        break 'search;
                    }
                }
            }
            let id = found.unwrap_or_else(|| {
                let id = positions.len() as u32;
                positions.push(p);
                cells.entry((key[0], key[1], key[2])).or_default().push(id);
                id
            });
            welded.push(id);
        }
        let triangles: Vec<([u32; 3], u32)> = mesh
            .triangles
            .iter()
            .zip(&mesh.triangle_faces)
            .filter_map(|(t, &face)| {
                let [a, b, c] = t.map(|i| welded[i as usize]);
                (a != b && b != c && c != a).then_some(([a, b, c], face))
            })
            .collect();
        // Every triangle side as (smaller vertex, larger vertex, triangle), sorted: bucketed
        // by the smaller vertex, then each (short) bucket sorted.
        let mut starts = vec![0u32; positions.len() + 1];
        for (t, _) in &triangles {
            for k in 0..3 {
                starts[t[k].min(t[(k + 1) % 3]) as usize + 1] += 1;
            }
        }
        for i in 1..starts.len() {
            starts[i] += starts[i - 1];
        }
        let mut uses = vec![(0u32, 0u32, 0u32); triangles.len() * 3];
        let mut fill = starts.clone();
        for (index, (t, _)) in triangles.iter().enumerate() {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                let slot = &mut fill[a.min(b) as usize];
                uses[*slot as usize] = (a.min(b), a.max(b), index as u32);
                *slot += 1;
            }
        }
        for w in starts.windows(2) {
            uses[w[0] as usize..w[1] as usize].sort_unstable();
        }
        let mut edges = Vec::new();
        let mut edge_triangles = Vec::with_capacity(uses.len());
        for (k, &(a, b, triangle)) in uses.iter().enumerate() {
            if k == 0 || (uses[k - 1].0, uses[k - 1].1) != (a, b) {
                edges.push(TopologyEdge {
                    a,
                    b,
                    first: edge_triangles.len() as u32,
                    count: 0,
                });
            }
            edge_triangles.push(triangle);
            if let Some(edge) = edges.last_mut() {
                edge.count += 1;
            }
        }
        Self {
            welded,
            positions,
            triangles,
            edges,
            edge_triangles,
        }
    }

    /// The triangles (indices into `triangles`) that use `edge`.
    pub fn triangles_of(&self, edge: &TopologyEdge) -> &[u32] {
        &self.edge_triangles[edge.first as usize..(edge.first + edge.count) as usize]
    }
}

/// A topology placed in eye space: welded positions, and each triangle's unit normal and
/// whether it faces the camera (the test the rasterizer's back-face culling makes).
pub(crate) struct EyeTopology<'a> {
    /// The topology.
    pub topology: &'a Topology,
    /// Eye-space position of each welded vertex.
    pub positions: Vec<Vec3>,
    /// Unit eye-space normal of each triangle (zero for a degenerate one).
    pub normals: Vec<Vec3>,
    /// Whether each triangle faces the camera.
    pub front: Vec<bool>,
}

impl<'a> EyeTopology<'a> {
    /// `topology` moved to eye space by `model_view`.
    pub fn new(topology: &'a Topology, model_view: Mat4, orthographic: bool) -> Self {
        let positions: Vec<Vec3> = topology
            .positions
            .iter()
            .map(|&p| model_view.transform_point3(p))
            .collect();
        let (normals, front) = topology
            .triangles
            .iter()
            .map(|(t, _)| {
                let [a, b, c] = t.map(|i| positions[i as usize]);
                let n = (b - a).cross(c - a);
                let towards_viewer = if orthographic { Vec3::Z } else { -a };
                (n.normalize_or_zero(), n.dot(towards_viewer) > 0.0)
            })
            .unzip();
        Self {
            topology,
            positions,
            normals,
            front,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry;

    #[test]
    fn the_24_vertex_cube_welds_into_8_corners_and_18_edges() {
        let topology = Topology::new(&geometry::cube());
        assert_eq!(topology.positions.len(), 8);
        assert_eq!(topology.triangles.len(), 12);
        // 12 cube edges and 6 face diagonals, each used by two triangles.
        assert_eq!(topology.edges.len(), 18);
        assert!(
            topology
                .edges
                .iter()
                .all(|e| topology.triangles_of(e).len() == 2)
        );
    }

    #[test]
    fn a_sphere_has_no_seam_and_a_plane_has_a_rim() {
        let sphere = Topology::new(&geometry::sphere(8, 16));
        assert!(
            sphere
                .edges
                .iter()
                .all(|e| sphere.triangles_of(e).len() == 2),
            "the seam and the poles are welded"
        );
        let plane = Topology::new(&geometry::plane(3));
        let rim = plane
            .edges
            .iter()
            .filter(|e| plane.triangles_of(e).len() == 1)
            .count();
        assert_eq!(rim, 12);
    }
}
