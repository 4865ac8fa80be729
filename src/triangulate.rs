//! Triangulation with spade: polygons (OBJ faces, faces cut by the clipping planes) into
//! triangles.
//!
//! This is the only module that imports spade. Per-vertex data travels inside spade's
//! vertex type ([`Site`]), because spade reorders and deduplicates vertices.

use glam::{DVec2, Vec2};
use spade::{ConstrainedDelaunayTriangulation, HasPosition, Point2, Triangulation};

/// A triangulation vertex: a 2D position and the index of the caller's vertex it stands
/// for (`None` for Steiner points inserted by refinement).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Site {
    position: Point2<f64>,
    /// The caller's vertex index, if this site is one of the input points.
    pub source: Option<usize>,
}

impl Site {
    /// The site's position.
    pub fn position(&self) -> DVec2 {
        DVec2::new(self.position.x, self.position.y)
    }
}

impl HasPosition for Site {
    type Scalar = f64;
    fn position(&self) -> Point2<f64> {
        self.position
    }
}

impl From<Point2<f64>> for Site {
    fn from(position: Point2<f64>) -> Self {
        Self {
            position,
            source: None,
        }
    }
}

/// Triangulates a simple polygon given by its vertices in order (either orientation).
/// Returns triangles as indices into `polygon`, each with the same orientation as the
/// polygon. A self-intersecting or non-finite polygon yields no triangles; collinear or
/// duplicate points yield fewer.
pub fn triangulate_polygon(polygon: &[Vec2]) -> Vec<[usize; 3]> {
    let n = polygon.len();
    if n < 3 {
        return Vec::new();
    }
    if n == 3 {
        return vec![[0, 1, 2]];
    }
    let sites: Vec<Site> = polygon
        .iter()
        .enumerate()
        .map(|(i, p)| Site {
            position: Point2::new(p.x as f64, p.y as f64),
            source: Some(i),
        })
        .collect();
    let edges: Vec<[usize; 2]> = (0..n).map(|i| [i, (i + 1) % n]).collect();
    let mut self_intersecting = false;
    let Ok(cdt) = ConstrainedDelaunayTriangulation::<Site>::try_bulk_load_cdt(sites, edges, |_| {
        self_intersecting = true
    }) else {
        return Vec::new();
    };
    if self_intersecting {
        return Vec::new();
    }
    let area = signed_area(polygon);
    let mut triangles = Vec::new();
    for face in cdt.inner_faces() {
        let [a, b, c] = face.vertices().map(|v| v.data().source);
        let (Some(a), Some(b), Some(c)) = (a, b, c) else {
            continue;
        };
        let centroid = (polygon[a] + polygon[b] + polygon[c]) / 3.0;
        if !contains(polygon, centroid) {
            continue;
        }
        let t = [a, b, c];
        let oriented = signed_area(&t.map(|i| polygon[i])) * area;
        triangles.push(if oriented < 0.0 { [a, c, b] } else { t });
    }
    triangles
}

fn signed_area(polygon: &[Vec2]) -> f32 {
    let n = polygon.len();
    (0..n)
        .map(|i| polygon[i].perp_dot(polygon[(i + 1) % n]))
        .sum::<f32>()
        * 0.5
}

fn contains(polygon: &[Vec2], p: Vec2) -> bool {
    let mut inside = false;
    let n = polygon.len();
    for i in 0..n {
        let (a, b) = (polygon[i], polygon[(i + 1) % n]);
        if (a.y > p.y) != (b.y > p.y) && p.x < a.x + (p.y - a.y) / (b.y - a.y) * (b.x - a.x) {
            inside = !inside;
        }
    }
    inside
}
