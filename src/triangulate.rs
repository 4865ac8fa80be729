//! Triangulation with spade: polygons (OBJ faces, faces cut by the clipping planes) into
//! triangles.
//!
//! This is the only module that imports spade. Per-vertex data travels inside spade's
//! vertex type ([`Site`]), because spade reorders and deduplicates vertices.

use std::collections::HashSet;

use glam::{DVec2, Vec2};
use spade::{ConstrainedDelaunayTriangulation, HasPosition, Point2, Triangulation};

use crate::hash::FastHash;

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

/// Triangulates a convex polygon and refines it where `split` asks for it.
///
/// `boundary` lists the polygon's points in order (either orientation), including points
/// that lie on its straight sides: every boundary segment becomes a constraint edge and is
/// never split, so a neighbour that splits a shared side at the same points meets this
/// triangulation without T-junctions. `constraints` are further segments inside the
/// polygon that become edges (skipped where one would cross an earlier one). Then, round by round, `split` is called for every
/// triangle not yet accepted; it returns `None` to accept the triangle or a point to
/// insert. A point that is not strictly inside the polygon (farther than `margin` from its
/// sides) is replaced by the triangle's centroid; if that is not inside either, the
/// triangle is accepted. Refinement stops when every triangle is accepted or after
/// `max_points` inserted points.
///
/// Returns the triangles, each with the orientation of `boundary`. Fewer than three
/// distinct or non-finite points give no triangles.
pub fn refine_convex(
    boundary: &[DVec2],
    constraints: &[[DVec2; 2]],
    margin: f64,
    max_points: usize,
    mut split: impl FnMut([DVec2; 3]) -> Option<DVec2>,
) -> Vec<[DVec2; 3]> {
    let mut cdt = ConstrainedDelaunayTriangulation::<Site>::new();
    let mut handles = Vec::with_capacity(boundary.len());
    for p in boundary {
        match cdt.insert(Site::from(Point2::new(p.x, p.y))) {
            Ok(h) => handles.push(h),
            Err(_) => return Vec::new(),
        }
    }
    for i in 0..handles.len() {
        let (a, b) = (handles[i], handles[(i + 1) % handles.len()]);
        if a != b && cdt.can_add_constraint(a, b) {
            cdt.add_constraint(a, b);
        }
    }
    for [p, q] in constraints {
        let (Ok(a), Ok(b)) = (
            cdt.insert(Site::from(Point2::new(p.x, p.y))),
            cdt.insert(Site::from(Point2::new(q.x, q.y))),
        ) else {
            continue;
        };
        if a != b && cdt.can_add_constraint(a, b) {
            cdt.add_constraint(a, b);
        }
    }
    let n = boundary.len();
    let orientation: f64 = (0..n)
        .map(|i| boundary[i].perp_dot(boundary[(i + 1) % n]))
        .sum();
    let inside = |p: DVec2| {
        p.is_finite()
            && (0..n).all(|i| {
                let (a, b) = (boundary[i], boundary[(i + 1) % n]);
                let side = b - a;
                let length = side.length();
                length == 0.0 || side.perp_dot(p - a) * orientation.signum() > margin * length
            })
    };
    let key = |t: &[DVec2; 3]| {
        let mut k = t.map(|p| (p.x.to_bits(), p.y.to_bits()));
        k.sort_unstable();
        k
    };
    let mut accepted = HashSet::with_hasher(FastHash);
    let mut added = 0usize;
    loop {
        let mut points = Vec::new();
        for face in cdt.inner_faces() {
            let t = face.positions().map(|p| DVec2::new(p.x, p.y));
            let k = key(&t);
            if accepted.contains(&k) {
                continue;
            }
            let candidate = split(t)
                .map(|p| {
                    if inside(p) {
                        p
                    } else {
                        (t[0] + t[1] + t[2]) / 3.0
                    }
                })
                .filter(|&p| inside(p));
            match candidate {
                Some(p) => points.push((p, k)),
                None => {
                    accepted.insert(k);
                }
            }
        }
        if points.is_empty() || added >= max_points {
            break;
        }
        for (p, k) in points.into_iter().take(max_points - added) {
            let before = cdt.num_vertices();
            if cdt.insert(Site::from(Point2::new(p.x, p.y))).is_err()
                || cdt.num_vertices() == before
            {
                accepted.insert(k);
                continue;
            }
            added += 1;
        }
    }
    // Split points are collinear only up to rounding, so the convex hull can bridge a
    // slightly concave stretch of the boundary: faces reachable from the outside without
    // crossing a constraint lie outside the polygon.
    let mut outside = HashSet::with_hasher(FastHash);
    let mut stack: Vec<_> = cdt
        .inner_faces()
        .filter(|face| {
            face.adjacent_edges()
                .iter()
                .any(|e| !e.is_constraint_edge() && e.rev().face().is_outer())
        })
        .map(|face| face.fix())
        .collect();
    while let Some(f) = stack.pop() {
        if !outside.insert(f) {
            continue;
        }
        for e in cdt.face(f).adjacent_edges() {
            if let Some(next) = e
                .rev()
                .face()
                .as_inner()
                .filter(|_| !e.is_constraint_edge())
            {
                stack.push(next.fix());
            }
        }
    }
    cdt.inner_faces()
        .filter(|face| !outside.contains(&face.fix()))
        .map(|face| {
            let [a, b, c] = face.positions().map(|p| DVec2::new(p.x, p.y));
            if (b - a).perp_dot(c - a) * orientation < 0.0 {
                [a, c, b]
            } else {
                [a, b, c]
            }
        })
        .collect()
}
