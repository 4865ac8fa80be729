//! Face normals and vertex normals averaged from the faces around a vertex.

use glam::Vec3;

/// How each face's normal is weighted when averaging it into its vertices.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum NormalWeighting {
    /// By face area: big faces count more (the cross product's length does this for free).
    #[default]
    Area,
    /// By the face's corner angle at the vertex, independent of how faces are split.
    Angle,
}

/// The unit normal of the polygon `points` (counter-clockwise), by Newell's method, which
/// also works for slightly non-planar polygons. `None` for a degenerate polygon.
pub fn face_normal(points: &[Vec3]) -> Option<Vec3> {
    let mut n = Vec3::ZERO;
    for (i, p) in points.iter().enumerate() {
        let q = points[(i + 1) % points.len()];
        n += Vec3::new(
            (p.y - q.y) * (p.z + q.z),
            (p.z - q.z) * (p.x + q.x),
            (p.x - q.x) * (p.y + q.y),
        );
    }
    n.try_normalize()
}

/// Vertex normals for `positions` and `triangles`: each vertex gets the weighted average of
/// the normals of the triangles around it. Vertices no triangle uses, or whose faces cancel
/// out, get `fallback`.
pub fn vertex_normals(
    positions: &[Vec3],
    triangles: &[[u32; 3]],
    weighting: NormalWeighting,
    fallback: Vec3,
) -> Vec<Vec3> {
    let mut sums = vec![Vec3::ZERO; positions.len()];
    for t in triangles {
        let [a, b, c] = t.map(|i| positions[i as usize]);
        let cross = (b - a).cross(c - a);
        match weighting {
            NormalWeighting::Area => {
                for &i in t {
                    sums[i as usize] += cross;
                }
            }
            NormalWeighting::Angle => {
                let Some(n) = cross.try_normalize() else {
                    continue;
                };
                for k in 0..3 {
                    let p = positions[t[k] as usize];
                    let e1 = positions[t[(k + 1) % 3] as usize] - p;
                    let e2 = positions[t[(k + 2) % 3] as usize] - p;
                    sums[t[k] as usize] += n * e1.angle_between(e2);
                }
            }
        }
    }
    sums.into_iter()
        .map(|s| s.try_normalize().unwrap_or(fallback))
        .collect()
}
