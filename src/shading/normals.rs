//! A mesh's normals as arrows: at its vertices (the normals lighting interpolates) or at
//! its face centroids (the normals flat shading uses).

use glam::{Mat3, Vec2, Vec3};

use crate::display::{Color, LineCap, Path, PathShape, Shape, Stroke, arrow};
use crate::figure::{HiddenLines, NormalArrows, NormalsAt, Object};

use super::FaceFrame;
use super::depth::SceneDepth;
use super::edges::faded;
use super::topology::EyeTopology;

/// One normal to draw, in eye space.
struct Normal {
    base: Vec3,
    direction: Vec3,
    hidden: bool,
}

/// The arrows of `style` on `object`, farthest first so that nearer ones lie on top;
/// arrows with hidden bases (when drawn dashed) come before all others.
pub(super) fn normal_shapes(
    style: &NormalArrows,
    object: &Object,
    mesh: &EyeTopology<'_>,
    faces: &[FaceFrame],
    normal_matrix: Mat3,
    depth: &SceneDepth<'_>,
) -> Vec<Shape> {
    let orthographic = depth.surface().orthographic;
    let facing = |p: Vec3, n: Vec3| n.dot(if orthographic { Vec3::Z } else { -p }) > 0.0;
    let normals: Vec<Normal> = match style.at {
        NormalsAt::Face => faces
            .iter()
            .map(|f| Normal {
                base: f.centroid,
                direction: f.normal,
                hidden: !facing(f.centroid, f.normal) || depth.hides(f.centroid),
            })
            .collect(),
        NormalsAt::Vertex | NormalsAt::Averaged => {
            // A welded vertex is hidden outright when no front-facing triangle uses it
            // (it is on a culled part of an open mesh, or behind a closed one).
            let mut touches_front = vec![false; mesh.positions.len()];
            for ((t, _), &front) in mesh.topology.triangles.iter().zip(&mesh.front) {
                if front {
                    for &v in t {
                        touches_front[v as usize] = true;
                    }
                }
            }
            let normal = |w: u32, direction: Vec3| {
                let base = mesh.positions[w as usize];
                Normal {
                    base,
                    direction,
                    hidden: !touches_front[w as usize] || depth.hides(base),
                }
            };
            if style.at == NormalsAt::Averaged {
                averaged(mesh)
                    .into_iter()
                    .enumerate()
                    .map(|(w, n)| normal(w as u32, n))
                    .collect()
            } else {
                let mut seen = std::collections::HashSet::new();
                mesh.topology
                    .welded
                    .iter()
                    .zip(&object.mesh.normals)
                    .filter(|&(&w, n)| seen.insert((w, (*n * 1e4).round().as_ivec3().to_array())))
                    .map(|(&w, &n)| normal(w, (normal_matrix * n).normalize_or(Vec3::Z)))
                    .collect()
            }
        }
    };
    let viewport = depth.viewport();
    let near = -depth.near();
    let mut arrows: Vec<(f32, bool, Vec2, Vec2)> = normals
        .iter()
        .step_by(style.every.max(1) as usize)
        .filter(|n| !n.hidden || style.hidden == HiddenLines::Dashed)
        .filter_map(|n| {
            let tip = n.base + n.direction * style.length;
            if n.base.z > near || tip.z > near {
                return None;
            }
            let (from, d) = viewport.eye_to_screen(n.base);
            let (to, _) = viewport.eye_to_screen(tip);
            Some((d, n.hidden, from, to))
        })
        .collect();
    arrows.sort_by(|a, b| b.1.cmp(&a.1).then(b.0.total_cmp(&a.0)));
    let mut shapes = Vec::new();
    for (_, hidden, from, to) in arrows {
        if hidden {
            shapes.extend(dashed_arrow(from, to, style));
        } else {
            shapes.extend(arrow(from, to, style.color, style.width));
            // The foot, so that an arrow foreshortened towards the viewer still shows
            // where it stands.
            shapes.push(Shape::Path(PathShape {
                path: Path::circle(from, style.width),
                fill: Some(style.color),
                stroke: Some(Stroke::new(1.0, Color::WHITE)),
            }));
        }
    }
    shapes
}

/// An arrow drawn as hidden: a thin dashed shaft and an outlined head, faded.
fn dashed_arrow(from: Vec2, to: Vec2, style: &NormalArrows) -> Vec<Shape> {
    let d = to - from;
    let length = d.length();
    if length < 1e-3 {
        return Vec::new();
    }
    let dir = d / length;
    let head_length = (style.width * 4.0).min(length * 0.5);
    let base = to - dir * head_length;
    let half = dir.perp() * head_length * 0.45;
    let color = faded(style.color);
    let width = (style.width * 0.6).max(0.75);
    vec![
        Shape::Path(PathShape {
            path: Path::polyline(&[from, base]),
            fill: None,
            stroke: Some(Stroke {
                width,
                color,
                cap: LineCap::Butt,
                dash: vec![(width * 3.0).max(3.0), (width * 2.0).max(2.0)],
            }),
        }),
        Shape::Path(PathShape {
            path: Path::polygon(&[to, base + half, base - half]),
            fill: None,
            stroke: Some(Stroke::new(width, color)),
        }),
    ]
}

/// The normal of each welded vertex averaged from the faces around it, each weighted by
/// its corner angle there (what a mesh that shares its vertices between faces would
/// store; unlike area weights, angles do not depend on how faces are cut into triangles,
/// so a cube's corner gets its diagonal).
fn averaged(mesh: &EyeTopology<'_>) -> Vec<Vec3> {
    let mut sums = vec![Vec3::ZERO; mesh.positions.len()];
    for ((t, _), &n) in mesh.topology.triangles.iter().zip(&mesh.normals) {
        for k in 0..3 {
            let p = mesh.positions[t[k] as usize];
            let e1 = mesh.positions[t[(k + 1) % 3] as usize] - p;
            let e2 = mesh.positions[t[(k + 2) % 3] as usize] - p;
            sums[t[k] as usize] += n * e1.angle_between(e2);
        }
    }
    sums.into_iter().map(|s| s.normalize_or(Vec3::Z)).collect()
}
