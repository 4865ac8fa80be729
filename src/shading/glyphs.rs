//! Lights drawn where they are in a 3D scene: a point light as the sun glyph of the 2D
//! figures at its projected position, a spot light with its axis and its cone at the
//! cutoff angle down to where the cone meets the surface, a directional light as parallel
//! arrows entering the frame. Every part is tested against the depth buffer.

use glam::{Vec2, Vec3};

use crate::display::{
    Anchor, Color, DisplayList, FontStyle, Path, PathShape, Shape, Stroke, TextShape, arrow,
    text_width,
};
use crate::figure::Vector;
use crate::geometry::ray_triangle;
use crate::lighting::{Light, LightKind};
use crate::math;

use super::depth::SceneDepth;
use super::edges::{ChainPiece, chain};
use super::labels::{LabelLayout, Obstacle, Rect};

/// Radius of the sun glyph's disc, in canvas units.
pub const GLYPH_RADIUS: f32 = 10.0;
/// Rays cast around a spot light's cone to find where it meets the surface.
const CONE_RAYS: usize = 120;
/// Width of cone and ray lines.
const LINE_WIDTH: f32 = 2.0;
/// Font size of the cutoff angle's value.
const CUTOFF_SIZE: f32 = 15.0;
/// Axis and construction lines.
const INK: Color = Color::rgb(0x22, 0x22, 0x22);

/// A light as a figure draws it (see the module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct LightGlyph {
    /// Index of the light in the figure.
    pub light: usize,
    /// Where the glyph marks the light on the canvas: the projected position of a point
    /// or spot light (a spot light's may lie off the canvas while its cone is in view);
    /// for a directional light the tail of the middle arrow.
    pub at: Vec2,
    /// Whether the surface hides the light's position (point and spot lights). A figure
    /// leaves hidden glyphs out; `shapes` still holds the sun glyph so an app can draw a
    /// handle for it.
    pub hidden: bool,
    /// The shapes, in canvas units.
    pub shapes: Vec<Shape>,
}

/// The sun glyph of the 2D figures (a disc with eight rays, in L's colour) centred at
/// `at`; `radius` is the disc's radius.
pub fn light_icon(at: Vec2, radius: f32) -> Vec<Shape> {
    let mut list = DisplayList::new(Vec2::ONE, None);
    crate::explain::light_icon(&mut list, at, radius);
    list.shapes
}

/// The glyph of `light` (eye space), index `index` of the figure; `None` for ambient
/// lights, lights behind the camera and point lights outside the canvas. A spot light
/// outside the canvas draws its cone without the sun.
pub(super) fn light_glyph(
    index: usize,
    light: &Light,
    depth: &SceneDepth<'_>,
) -> Option<LightGlyph> {
    let viewport = depth.viewport();
    let in_front = |p: Vec3| p.z < -depth.near();
    match light.kind {
        LightKind::Ambient => None,
        LightKind::Point { position } => {
            if !in_front(position) {
                return None;
            }
            let (at, _) = viewport.eye_to_screen(position);
            on_canvas(at, viewport.size).then(|| LightGlyph {
                light: index,
                at,
                hidden: depth.hides(position),
                shapes: light_icon(at, GLYPH_RADIUS),
            })
        }
        LightKind::Spot {
            position,
            direction,
            cos_cutoff,
            ..
        } => {
            if !in_front(position) {
                return None;
            }
            // Above the frame the light is out of sight, but its cone may not be.
            let (at, _) = viewport.eye_to_screen(position);
            let hidden = depth.hides(position);
            let mut shapes = cone(position, direction, cos_cutoff, depth);
            if !hidden && on_canvas(at, viewport.size) {
                shapes.extend(light_icon(at, GLYPH_RADIUS));
            }
            (at.is_finite() && !shapes.is_empty()).then_some(LightGlyph {
                light: index,
                at,
                hidden,
                shapes,
            })
        }
        LightKind::Directional { direction } => parallel_rays(index, direction, depth),
    }
}

fn on_canvas(p: Vec2, size: Vec2) -> bool {
    p.is_finite() && p.x >= 0.0 && p.y >= 0.0 && p.x <= size.x && p.y <= size.y
}

/// The nearest surface point along the eye-space ray `origin + t·direction`, `t > 0`.
fn cast(depth: &SceneDepth<'_>, origin: Vec3, direction: Vec3) -> Option<f32> {
    let surface = depth.surface();
    let mut best: Option<f32> = None;
    for triangle in &surface.triangles {
        let corners = (triangle.vertices).map(|i| surface.vertices[i as usize].eye_position);
        let Some((t, _)) = ray_triangle(origin, direction, corners) else {
            continue;
        };
        if t > 1e-5 && best.is_none_or(|b| t < b) {
            best = Some(t);
        }
    }
    best
}

/// Two unit vectors perpendicular to `axis` and to each other.
fn perpendiculars(axis: Vec3) -> (Vec3, Vec3) {
    let helper = if axis.y.abs() < 0.9 { Vec3::Y } else { Vec3::X };
    let u = axis.cross(helper).normalize_or(Vec3::X);
    (u, axis.cross(u))
}

/// The parts of the eye-space segment `a → b` that the surface leaves in view, as one
/// polyline path.
fn visible_segment(depth: &SceneDepth<'_>, a: Vec3, b: Vec3) -> Path {
    let pieces: Vec<ChainPiece> = depth
        .split(a, b, false)
        .into_iter()
        .filter(|p| p.visible)
        .map(|p| ChainPiece::between(&p, 0, 1))
        .collect();
    chain(&pieces)
}

fn stroke(path: Path, stroke: Stroke) -> Option<Shape> {
    (!path.is_empty()).then_some(Shape::Path(PathShape {
        path,
        fill: None,
        stroke: Some(stroke),
    }))
}

/// A spot light's axis (dashed, down to the surface), its cone at the cutoff angle (the
/// two outline generators and the closed curve where the cone meets the surface) and the
/// cutoff angle marked between the axis and one generator.
fn cone(apex: Vec3, axis: Vec3, cos_cutoff: f32, depth: &SceneDepth<'_>) -> Vec<Shape> {
    let viewport = depth.viewport();
    let cutoff = math::acos(cos_cutoff.clamp(-1.0, 1.0)).min(1.45);
    let axis = axis.normalize_or(Vec3::NEG_Z);
    let (u, v) = perpendiculars(axis);
    let axis_hit = cast(depth, apex, axis);
    // Where nothing is hit, the cone ends at the distance of the camera's target (the
    // origin of the eye space's −z axis lies that far away) or 1.5 units.
    let fallback = axis_hit.unwrap_or_else(|| (apex.length() * 0.8).clamp(0.5, 1.5));
    let rays: Vec<(Vec3, Option<f32>)> = (0..CONE_RAYS)
        .map(|k| {
            let theta = k as f32 / CONE_RAYS as f32 * std::f32::consts::TAU;
            let d = axis * math::cos(cutoff)
                + (u * math::cos(theta) + v * math::sin(theta)) * math::sin(cutoff);
            (d, cast(depth, apex, d))
        })
        .collect();
    let hits = rays.iter().filter(|r| r.1.is_some()).count();
    let ends: Vec<Vec3> = rays
        .iter()
        .map(|&(d, t)| apex + d * t.unwrap_or(fallback))
        .collect();
    let orange = Vector::L.color();
    let mut shapes = Vec::new();
    // The cone's foot: where it meets the surface, or its base circle in the air.
    let mut foot = Vec::new();
    for k in 0..CONE_RAYS {
        let next = (k + 1) % CONE_RAYS;
        if hits > 0 && (rays[k].1.is_none() || rays[next].1.is_none()) {
            continue;
        }
        for piece in depth.split(ends[k], ends[next], false) {
            if piece.visible {
                foot.push(ChainPiece::between(&piece, k as u32, next as u32));
            }
        }
    }
    shapes.extend(stroke(
        chain(&foot),
        Stroke::new(LINE_WIDTH, orange).round(),
    ));
    // The generators that outline the cone on the canvas: the extreme directions from
    // the apex, unless the apex lies inside the foot (looking into the cone).
    let (apex_screen, _) = viewport.eye_to_screen(apex);
    let screen: Vec<Vec2> = ends.iter().map(|&p| viewport.eye_to_screen(p).0).collect();
    let centre = screen.iter().copied().sum::<Vec2>() / screen.len() as f32;
    let reference = (centre - apex_screen).normalize_or(Vec2::Y);
    let angle = |p: Vec2| {
        math::atan2(
            reference.perp_dot(p - apex_screen),
            reference.dot(p - apex_screen),
        )
    };
    let inside = winding(&screen, apex_screen) != 0;
    let mut marked = None;
    if !inside && ends.iter().all(|p| p.z < -depth.near()) {
        let by_angle = |a: &usize, b: &usize| angle(screen[*a]).total_cmp(&angle(screen[*b]));
        let lowest = (0..CONE_RAYS).min_by(by_angle);
        let highest = (0..CONE_RAYS).max_by(by_angle);
        for k in [lowest, highest].into_iter().flatten() {
            shapes.extend(stroke(
                visible_segment(depth, apex, ends[k]),
                Stroke::new(LINE_WIDTH, orange).round(),
            ));
        }
        marked = highest;
    }
    // The axis, dashed.
    let axis_end = apex + axis * fallback;
    shapes.extend(stroke(
        visible_segment(depth, apex, axis_end),
        Stroke::new(1.5, INK).dashed(vec![6.0, 4.0]),
    ));
    // The cutoff angle between the axis and the marked generator.
    if let Some(k) = marked {
        let side = (rays[k].0 - axis * rays[k].0.dot(axis)).normalize_or(u);
        let radius = fallback.min(rays[k].1.unwrap_or(fallback)) * 0.32;
        let steps = 24;
        let points: Vec<Vec2> = (0..=steps)
            .map(|i| {
                let a = cutoff * i as f32 / steps as f32;
                viewport
                    .eye_to_screen(apex + (axis * math::cos(a) + side * math::sin(a)) * radius)
                    .0
            })
            .collect();
        let arc = Path::polyline(&points);
        shapes.extend(stroke(arc, Stroke::new(1.5, INK).round()));
        // The value goes outside the cone, next to where the arc meets the generator.
        let text = format!("{}°", degrees(cutoff));
        let size = Vec2::new(
            text_width(&text, FontStyle::Sans, CUTOFF_SIZE) + 2.0,
            CUTOFF_SIZE * 0.73 + 2.0,
        );
        let (arc_end, on_axis) = (points[steps], points[0]);
        let along = (viewport.eye_to_screen(ends[k]).0 - apex_screen).normalize_or(Vec2::Y);
        let out = if along.perp().dot(on_axis - arc_end) > 0.0 {
            -along.perp()
        } else {
            along.perp()
        };
        let mut layout = LabelLayout::new(Rect {
            min: Vec2::ZERO,
            max: viewport.size,
        });
        layout.avoid(Obstacle::Segment(
            apex_screen,
            viewport.eye_to_screen(ends[k]).0,
            2.0,
        ));
        layout.avoid(Obstacle::Segment(
            apex_screen,
            viewport.eye_to_screen(axis_end).0,
            2.0,
        ));
        layout.avoid(Obstacle::Disc(apex_screen, GLYPH_RADIUS * 2.0));
        for w in points.windows(2) {
            layout.avoid(Obstacle::Segment(w[0], w[1], 1.5));
        }
        let centre = layout.place(arc_end, out, size);
        let text = TextShape::new(
            &text,
            FontStyle::Sans,
            CUTOFF_SIZE,
            INK,
            centre,
            Anchor::Center,
        );
        shapes.push(Shape::Path(PathShape {
            path: text.outline.clone(),
            fill: None,
            stroke: Some(Stroke::new(3.0, Color::WHITE.with_alpha(220))),
        }));
        shapes.push(Shape::Text(text));
    }
    shapes
}

/// An angle in degrees, with one decimal where it has one.
fn degrees(radians: f32) -> String {
    let d = (radians.to_degrees() * 10.0).round() / 10.0;
    if d.fract() == 0.0 {
        format!("{d:.0}")
    } else {
        format!("{d:.1}")
    }
}

/// The winding number of the closed polygon `points` around `p`.
fn winding(points: &[Vec2], p: Vec2) -> i32 {
    let mut w = 0;
    for (i, &a) in points.iter().enumerate() {
        let b = points[(i + 1) % points.len()];
        let side = (b - a).perp_dot(p - a);
        if a.y <= p.y && b.y > p.y && side > 0.0 {
            w += 1;
        } else if a.y > p.y && b.y <= p.y && side < 0.0 {
            w -= 1;
        }
    }
    w
}

/// Parallel arrows along a directional light's travel direction `direction` (eye space),
/// upstream of the scene, each entering from the edge of the canvas; where the light
/// travels (almost) along the view, ⊙ or ⊗ marks instead.
fn parallel_rays(index: usize, direction: Vec3, depth: &SceneDepth<'_>) -> Option<LightGlyph> {
    let viewport = depth.viewport();
    let surface = depth.surface();
    let d = direction.normalize_or(Vec3::NEG_Z);
    // The scene's bounding sphere, or a unit sphere at the camera's target.
    let (centre, radius) = if surface.vertices.is_empty() {
        (Vec3::new(0.0, 0.0, -5.0), 1.0)
    } else {
        let (lo, hi) = surface.vertices.iter().fold(
            (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
            |(lo, hi), v| (lo.min(v.eye_position), hi.max(v.eye_position)),
        );
        let centre = (lo + hi) * 0.5;
        let radius = surface
            .vertices
            .iter()
            .map(|v| (v.eye_position - centre).length())
            .fold(0.0f32, f32::max)
            .max(1e-3);
        (centre, radius)
    };
    let view = if surface.orthographic {
        Vec3::NEG_Z
    } else {
        centre.normalize_or(Vec3::NEG_Z)
    };
    let across = d.cross(view).normalize_or(Vec3::X);
    let color = Vector::L.color();
    let mut shapes = Vec::new();
    let mut middle = None;
    let project = |p: Vec3| viewport.eye_to_screen(p).0;
    let canvas = viewport.size;
    let reach = canvas.length() * 0.3;
    for (k, offset) in [-0.6f32, 0.0, 0.6].into_iter().enumerate() {
        let tip = centre + across * (offset * radius) - d * (radius * 1.12);
        if tip.z >= -depth.near() || depth.hides(tip) {
            continue;
        }
        let head = project(tip);
        let upstream = tip - d * radius;
        let along = if upstream.z < -depth.near() {
            head - project(upstream)
        } else {
            Vec2::ZERO
        };
        let (start, mark) = if along.length() < 12.0 {
            (head, Some(d.dot(view) > 0.0))
        } else {
            let back = -along.normalize();
            // Enter from the canvas edge (6 units inside), but no farther than `reach`.
            let to_edge = [
                (back.x, head.x - 6.0, canvas.x - 6.0 - head.x),
                (back.y, head.y - 6.0, canvas.y - 6.0 - head.y),
            ]
            .iter()
            .map(|&(b, low, high)| {
                if b < 0.0 {
                    low / -b
                } else if b > 0.0 {
                    high / b
                } else {
                    f32::INFINITY
                }
            })
            .fold(f32::INFINITY, f32::min);
            (head + back * to_edge.clamp(radius.min(40.0), reach), None)
        };
        match mark {
            Some(into_page) => shapes.extend(view_marks(head, color, into_page)),
            None => shapes.extend(arrow(start, head, color, 2.5)),
        }
        if k == 1 || middle.is_none() {
            middle = Some(start);
        }
    }
    Some(LightGlyph {
        light: index,
        at: middle?,
        hidden: false,
        shapes,
    })
}

/// ⊗ (light travelling into the page) or ⊙ (out of it) at `at`.
fn view_marks(at: Vec2, color: Color, into_page: bool) -> Vec<Shape> {
    let r = 9.0;
    let mut shapes = vec![Shape::Path(PathShape {
        path: Path::circle(at, r),
        fill: Some(Color::WHITE.with_alpha(200)),
        stroke: Some(Stroke::new(2.0, color)),
    })];
    if into_page {
        let k = r * 0.62;
        let mut cross = Path::polyline(&[at - Vec2::splat(k), at + Vec2::splat(k)]);
        cross.extend(&Path::polyline(&[
            at + Vec2::new(k, -k),
            at + Vec2::new(-k, k),
        ]));
        shapes.push(Shape::Path(PathShape {
            path: cross,
            fill: None,
            stroke: Some(Stroke::new(2.0, color).round()),
        }));
    } else {
        shapes.push(Shape::Path(PathShape {
            path: Path::circle(at, 2.5),
            fill: Some(color),
            stroke: None,
        }));
    }
    shapes
}
