//! Edge lines over a shaded object: silhouettes, creases, boundaries and wireframes, with
//! hidden lines removed against the depth buffer, chained into polylines so that strokes
//! join round at every vertex.

use glam::Vec2;

use crate::display::{Color, LineCap, Path, PathShape, Shape, Stroke};
use crate::figure::{Edges, HiddenLines, Wireframe};
use crate::math;

use super::depth::{Piece, SceneDepth};
use super::topology::{EyeTopology, TopologyEdge};

/// The strokes of one [`Edges`] style on one object: hidden parts first (when drawn
/// dashed), then the visible ones.
pub(super) fn edge_shapes(
    style: &Edges,
    mesh: &EyeTopology<'_>,
    depth: &SceneDepth<'_>,
) -> Vec<Shape> {
    let topology = mesh.topology;
    let cos_crease = math::cos(style.crease_angle_deg.to_radians());
    let mut visible = Vec::new();
    let mut hidden = Vec::new();
    for edge in &topology.edges {
        let triangles = topology.triangles_of(edge);
        let front = triangles
            .iter()
            .filter(|&&t| mesh.front[t as usize])
            .count();
        let faces_differ = triangles
            .windows(2)
            .any(|w| topology.triangles[w[0] as usize].1 != topology.triangles[w[1] as usize].1);
        let is_boundary = triangles.len() == 1;
        let is_silhouette = front > 0 && front < triangles.len();
        let is_crease = faces_differ
            && triangles.windows(2).any(|w| {
                let (n0, n1) = (mesh.normals[w[0] as usize], mesh.normals[w[1] as usize]);
                n0.dot(n1) < cos_crease
            });
        let in_wireframe = match style.wireframe {
            None => false,
            Some(Wireframe::Triangles) => true,
            Some(Wireframe::Polygons) => is_boundary || faces_differ,
        };
        let selected = (style.boundary && is_boundary)
            || (style.silhouette && is_silhouette)
            || (style.creases && is_crease)
            || in_wireframe;
        if !selected {
            continue;
        }
        // An edge no front face uses is hidden: behind a closed mesh, or on a part that
        // back-face culling leaves out.
        let all_hidden = front == 0;
        if all_hidden && style.hidden == HiddenLines::Omit {
            continue;
        }
        let (a, b) = (
            mesh.positions[edge.a as usize],
            mesh.positions[edge.b as usize],
        );
        for piece in depth.split(a, b, all_hidden) {
            let chained = ChainPiece::new(edge, &piece);
            if piece.visible {
                visible.push(chained);
            } else if style.hidden == HiddenLines::Dashed {
                hidden.push(chained);
            }
        }
    }
    let mut shapes = Vec::new();
    let hidden_path = chain(&hidden);
    if !hidden_path.is_empty() {
        let width = (style.width * 0.6).max(0.75);
        shapes.push(Shape::Path(PathShape {
            path: hidden_path,
            fill: None,
            stroke: Some(Stroke {
                width,
                color: faded(style.color),
                cap: LineCap::Butt,
                dash: vec![(width * 3.0).max(4.0), (width * 2.0).max(3.0)],
            }),
        }));
    }
    let visible_path = chain(&visible);
    if !visible_path.is_empty() {
        shapes.push(Shape::Path(PathShape {
            path: visible_path,
            fill: None,
            stroke: Some(Stroke::new(style.width, style.color).round()),
        }));
    }
    shapes
}

/// The colour of hidden lines: the line colour at 60 % of its opacity.
pub(super) fn faded(color: Color) -> Color {
    color.with_alpha((u16::from(color.a) * 3 / 5) as u8)
}

/// A piece of an edge with the graph nodes of its ends: the welded vertex where the piece
/// reaches the edge's end, or no node where it was cut.
#[derive(Clone, Copy)]
pub(super) struct ChainPiece {
    from: Vec2,
    to: Vec2,
    start: Option<u32>,
    end: Option<u32>,
}

impl ChainPiece {
    /// A piece of the segment from node `a` to node `b`.
    pub fn between(piece: &Piece, a: u32, b: u32) -> Self {
        Self {
            from: piece.from,
            to: piece.to,
            start: piece.at_start.then_some(a),
            end: piece.at_end.then_some(b),
        }
    }

    fn new(edge: &TopologyEdge, piece: &Piece) -> Self {
        Self::between(piece, edge.a, edge.b)
    }
}

/// Joins pieces that meet at a vertex used by exactly two of them into polylines (closed
/// where they come round), so strokes join there instead of overlapping caps. The result
/// follows the order of `pieces` (figures are reproducible byte for byte).
pub(super) fn chain(pieces: &[ChainPiece]) -> Path {
    use std::collections::HashMap;
    let mut at: HashMap<u32, Vec<usize>> = HashMap::new();
    for (index, piece) in pieces.iter().enumerate() {
        for node in [piece.start, piece.end].into_iter().flatten() {
            at.entry(node).or_default().push(index);
        }
    }
    let degree = |node: Option<u32>| node.map_or(0, |n| at.get(&n).map_or(0, Vec::len));
    let mut used = vec![false; pieces.len()];
    let mut path = Path::new();
    // Open chains start where a chain cannot continue (degree other than 2); what is left
    // afterwards are closed loops.
    for pass in 0..2 {
        for first in 0..pieces.len() {
            if used[first] {
                continue;
            }
            let piece = pieces[first];
            let (start, reversed) = if pass == 1 || degree(piece.start) != 2 {
                (piece.start, false)
            } else if degree(piece.end) != 2 {
                (piece.end, true)
            } else {
                continue;
            };
            let (mut current, mut node) = (first, if reversed { piece.start } else { piece.end });
            path.move_to(if reversed { piece.to } else { piece.from });
            path.line_to(if reversed { piece.from } else { piece.to });
            used[first] = true;
            loop {
                if node.is_some() && node == start {
                    path.close();
                    break;
                }
                if degree(node) != 2 {
                    break;
                }
                let Some(n) = node else { break };
                let Some(&next) = at[&n].iter().find(|&&i| i != current && !used[i]) else {
                    break;
                };
                let p = pieces[next];
                let forward = p.start == Some(n);
                path.line_to(if forward { p.to } else { p.from });
                node = if forward { p.end } else { p.start };
                used[next] = true;
                current = next;
            }
        }
    }
    path
}
