//! Edge lines over a shaded object: silhouettes, creases, boundaries and wireframes, with
//! hidden lines removed against the depth buffer, chained into polylines so that strokes
//! join round at every vertex.

use std::collections::HashMap;

use glam::Vec2;

use crate::display::{Color, LineCap, Path, PathShape, Shape, Stroke};
use crate::figure::{Edges, HiddenLines, Wireframe};
use crate::hash::FastHash;
use crate::math;

use super::depth::{Piece, SceneDepth};
use super::intersections::Crossing;
use super::topology::{EyeTopology, TopologyEdge};

/// The strokes of one [`Edges`] style on one object: hidden parts first (when drawn
/// dashed), then the visible ones. `crossings` are the intersection curves that belong to
/// the object (drawn with `style.intersections`).
pub(super) fn edge_shapes(
    style: &Edges,
    mesh: &EyeTopology<'_>,
    crossings: &[Crossing],
    depth: &SceneDepth<'_>,
) -> Vec<Shape> {
    let topology = mesh.topology;
    let creases = if style.creases {
        creases(mesh, style.crease_angle_deg)
    } else {
        Vec::new()
    };
    let mut visible = Vec::new();
    let mut hidden = Vec::new();
    for (index, edge) in topology.edges.iter().enumerate() {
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
        let is_crease = creases.get(index).copied().unwrap_or(false);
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
    if style.intersections {
        // Pieces of one curve meet where neighbouring triangle pairs computed the same
        // point; they are joined at the point snapped to 1/256 unit.
        let mut nodes: HashMap<(i64, i64), u32, FastHash> = HashMap::with_hasher(FastHash);
        let first_node = topology.positions.len() as u32;
        let mut node = |p: Vec2| {
            let key = ((p.x * 256.0).round() as i64, (p.y * 256.0).round() as i64);
            let next = first_node + nodes.len() as u32;
            *nodes.entry(key).or_insert(next)
        };
        for crossing in crossings {
            let [a, b] = crossing.ends;
            for piece in depth.split(a, b, false) {
                let (start, end) = (node(piece.from), node(piece.to));
                let chained = ChainPiece::between(&piece, start, end);
                if piece.visible {
                    visible.push(chained);
                } else if style.hidden == HiddenLines::Dashed {
                    hidden.push(chained);
                }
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

/// Which edges are creases: those whose faces meet at more than `angle_deg`, and, so that
/// a crease line does not break up where the angle hovers around the threshold, the
/// edges beyond more than 60 % of it that continue a crease (hysteresis, as edge detectors
/// do). Edges between triangles of one face are never creases.
fn creases(mesh: &EyeTopology<'_>, angle_deg: f32) -> Vec<bool> {
    let topology = mesh.topology;
    let bend = |edge: &TopologyEdge| {
        let triangles = topology.triangles_of(edge);
        let faces_differ = triangles
            .windows(2)
            .any(|w| topology.triangles[w[0] as usize].1 != topology.triangles[w[1] as usize].1);
        if !faces_differ {
            return 1.0f32;
        }
        triangles
            .windows(2)
            .map(|w| mesh.normals[w[0] as usize].dot(mesh.normals[w[1] as usize]))
            .fold(1.0, f32::min)
    };
    let (strong, weak) = (
        math::cos(angle_deg.to_radians()),
        math::cos((angle_deg * 0.6).to_radians()),
    );
    let bends: Vec<f32> = topology.edges.iter().map(bend).collect();
    let mut crease: Vec<bool> = bends.iter().map(|&b| b < strong).collect();
    // Grow from strong creases along weak ones, through shared vertices.
    let mut at_vertex: HashMap<u32, Vec<usize>, FastHash> = HashMap::with_hasher(FastHash);
    for (index, edge) in topology.edges.iter().enumerate() {
        if bends[index] < weak {
            at_vertex.entry(edge.a).or_default().push(index);
            at_vertex.entry(edge.b).or_default().push(index);
        }
    }
    let mut queue: Vec<usize> = (0..crease.len()).filter(|&i| crease[i]).collect();
    while let Some(index) = queue.pop() {
        let edge = &topology.edges[index];
        for vertex in [edge.a, edge.b] {
            for &next in at_vertex.get(&vertex).into_iter().flatten() {
                if !crease[next] {
                    crease[next] = true;
                    queue.push(next);
                }
            }
        }
    }
    crease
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
