//! A probe's side inset: its vectors seen from the side, so that one pointing at the
//! viewer (⊙ in the view) shows its full length next to the others.
//!
//! The inset's plane holds V (drawn to the right, towards the eye icon) and the part of
//! N perpendicular to it (up); every vector is drawn as its projection onto that plane,
//! over the trace of the tangent plane.

use glam::{Vec2, Vec3};

use crate::display::{
    Anchor, Color, DisplayList, FontStyle, Path, PathShape, Shape, Stroke, TextShape, arrow,
};
use crate::figure::Probe;

use super::ProbeReadout;
use super::labels::{LabelLayout, Obstacle, Rect};
use super::overlay::{ARROW_WIDTH, label_shapes, label_size, vector_direction};

/// Space between the inset and the canvas edge.
const MARGIN: f32 = 8.0;
/// Height of the caption line at the top of the inset.
const CAPTION: f32 = 20.0;
/// Padding inside the inset.
const PADDING: f32 = 12.0;

/// Where a probe's inset goes: the corner of `area` whose square overlaps the probe's
/// marks (`marks`) and the surface (`scene`) least.
pub(super) fn place(area: Rect, scene: Option<Rect>, probe: Vec2, marks: &Rect) -> Rect {
    let extent = area.max - area.min;
    let side = (extent.min_element() * 0.42).clamp(140.0, 260.0);
    let size = Vec2::splat(side);
    let overlap = |a: &Rect, b: &Rect| {
        let d = (a.max.min(b.max) - a.min.max(b.min)).max(Vec2::ZERO);
        d.x * d.y
    };
    let corners = [
        Vec2::new(area.max.x - MARGIN - side, area.min.y + MARGIN),
        Vec2::new(area.max.x - MARGIN - side, area.max.y - MARGIN - side),
        Vec2::new(area.min.x + MARGIN, area.min.y + MARGIN),
        Vec2::new(area.min.x + MARGIN, area.max.y - MARGIN - side),
    ];
    corners
        .into_iter()
        .enumerate()
        .map(|(rank, min)| {
            let rect = Rect {
                min,
                max: min + size,
            };
            let cost = scene.map_or(0.0, |s| overlap(&rect, &s))
                + 8.0 * overlap(&rect, marks)
                + if rect.distance(probe) == 0.0 {
                    1e9
                } else {
                    0.0
                }
                + rank as f32;
            (cost, rect)
        })
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .map_or(
            Rect {
                min: area.min,
                max: area.min + size,
            },
            |(_, r)| r,
        )
}

/// The inset's shapes inside `rect`.
pub(super) fn side_view(
    probe: &Probe,
    readout: &ProbeReadout,
    light: usize,
    rect: Rect,
) -> Vec<Shape> {
    let mut shapes = vec![Shape::Path(PathShape {
        path: Path::polygon(&[
            rect.min,
            Vec2::new(rect.max.x, rect.min.y),
            rect.max,
            Vec2::new(rect.min.x, rect.max.y),
        ]),
        fill: Some(Color::WHITE.with_alpha(240)),
        stroke: Some(Stroke::new(1.0, Color::rgb(0xaa, 0xaa, 0xaa))),
    })];
    shapes.push(Shape::Text(TextShape::new(
        "side view",
        FontStyle::Sans,
        13.0,
        Color::rgb(0x66, 0x66, 0x66),
        rect.min + Vec2::new(8.0, 15.0),
        Anchor::BaselineLeft,
    )));
    let to_viewer = readout.point.to_viewer.normalize_or(Vec3::Z);
    let normal = readout.point.normal;
    let up = (normal - to_viewer * normal.dot(to_viewer))
        .try_normalize()
        .or_else(|| (Vec3::Y - to_viewer * to_viewer.y).try_normalize())
        .unwrap_or(Vec3::Y);
    // Canvas direction (y down) of an eye-space vector in the inset's plane.
    let flat = |d: Vec3| Vec2::new(d.dot(to_viewer), -d.dot(up));
    let n2 = flat(normal).normalize_or(Vec2::NEG_Y);
    let tangent = n2.perp();
    let vectors: Vec<(crate::figure::Vector, Vec2)> = probe
        .vectors
        .iter()
        .filter_map(|&v| vector_direction(v, readout, light).map(|d| (v, flat(d))))
        .collect();
    // Fit the unit-length picture (arrows, the tangent line, the material below it and
    // the eye to the right) into the inset.
    let eye = Vec2::new(1.3, 0.0);
    let mut lo = Vec2::ZERO.min(eye);
    let mut hi = Vec2::ZERO.max(eye);
    for p in vectors.iter().map(|&(_, d)| d).chain([
        tangent * 0.9,
        -tangent * 0.9,
        tangent * 0.9 - n2 * 0.2,
        -tangent * 0.9 - n2 * 0.2,
    ]) {
        lo = lo.min(p);
        hi = hi.max(p);
    }
    let inner = Rect {
        min: rect.min + Vec2::new(PADDING, CAPTION + 4.0),
        max: rect.max - PADDING,
    };
    let room = inner.max - inner.min;
    let span = (hi - lo).max(Vec2::splat(1e-3));
    let scale = (room.x / span.x)
        .min(room.y / span.y)
        .min(room.min_element() * 0.62);
    let origin = (inner.min + inner.max) * 0.5 - (lo + hi) * 0.5 * scale;
    let at = |p: Vec2| origin + p * scale;
    // The surface: the tangent plane's trace, with the material on the far side of N.
    let (a, b) = (at(-tangent * 0.9), at(tangent * 0.9));
    let depth = -n2 * (0.2 * scale);
    shapes.push(Shape::Path(PathShape {
        path: Path::polygon(&[a, b, b + depth, a + depth]),
        fill: Some(Color::rgb(0xe4, 0xe4, 0xe4)),
        stroke: None,
    }));
    shapes.push(Shape::Path(PathShape {
        path: Path::polyline(&[a, b]),
        fill: None,
        stroke: Some(Stroke::new(2.0, Color::rgb(0x22, 0x22, 0x22)).round()),
    }));
    let mut eye_list = DisplayList::new(rect.max, None);
    crate::explain::eye_icon(&mut eye_list, at(eye), 7.0, Vec2::NEG_X);
    shapes.extend(eye_list.shapes);
    let mut layout = LabelLayout::new(inner);
    let start = at(Vec2::ZERO);
    layout.avoid(Obstacle::Segment(a, b, 2.0));
    layout.avoid(Obstacle::Disc(at(eye), 11.0));
    let mut arrows = Vec::new();
    for &(vector, d) in &vectors {
        let tip = at(d);
        if (tip - start).length() < 4.0 {
            continue;
        }
        layout.avoid(Obstacle::Segment(start, tip, ARROW_WIDTH * 0.5 + 1.5));
        arrows.push((vector, tip, (tip - start).length()));
    }
    arrows.sort_by(|x, y| y.2.total_cmp(&x.2));
    for &(vector, tip, _) in &arrows {
        shapes.extend(arrow(start, tip, vector.color(), ARROW_WIDTH));
    }
    for &(vector, tip, _) in &arrows {
        let centre = layout.place(tip, (tip - start).normalize_or(Vec2::X), label_size(vector));
        shapes.extend(label_shapes(vector, centre));
    }
    shapes.push(Shape::Path(PathShape {
        path: Path::circle(start, 3.0),
        fill: Some(Color::rgb(0x22, 0x22, 0x22)),
        stroke: Some(Stroke::new(1.5, Color::WHITE)),
    }));
    shapes
}
