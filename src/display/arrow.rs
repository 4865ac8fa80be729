//! Arrows: the one arrow shape of every figure (probe vectors, explanatory diagrams).

use glam::Vec2;

use super::{Color, Path, PathShape, Shape, Stroke};

/// An arrow from `from` to `to`: a shaft and a filled head, with a thin white halo under
/// both so the arrow reads on dark and light surfaces. Returns nothing for a zero-length
/// arrow.
pub fn arrow(from: Vec2, to: Vec2, color: Color, width: f32) -> Vec<Shape> {
    let d = to - from;
    let length = d.length();
    if length < 1e-3 {
        return Vec::new();
    }
    let dir = d / length;
    let normal = dir.perp();
    let head_length = (width * 4.0).min(length * 0.5);
    let head_half_width = head_length * 0.45;
    let base = to - dir * head_length;
    let shaft = Path::polyline(&[from, base + dir * (head_length * 0.2)]);
    let head = Path::polygon(&[
        to,
        base + normal * head_half_width,
        base - normal * head_half_width,
    ]);
    let halo = Color::WHITE.with_alpha(200);
    vec![
        Shape::Path(PathShape {
            path: shaft.clone(),
            fill: None,
            stroke: Some(Stroke::new(width + 2.5, halo).round()),
        }),
        Shape::Path(PathShape {
            path: head.clone(),
            fill: None,
            stroke: Some(Stroke::new(2.5, halo)),
        }),
        Shape::Path(PathShape {
            path: shaft,
            fill: None,
            stroke: Some(Stroke::new(width, color).round()),
        }),
        Shape::Path(PathShape {
            path: head,
            fill: Some(color),
            stroke: None,
        }),
    ]
}
