//! Vector overlays: arrows and the N, L, V, R, H vectors of a probe.

use glam::{Vec2, Vec3};

use crate::camera::Viewport;
use crate::display::{Anchor, Color, FontStyle, Path, PathShape, Shape, Stroke, TextShape};
use crate::figure::{Probe, Vector};
use crate::lighting::Light;

use super::ProbeReadout;

/// Width of probe arrows in canvas units.
const ARROW_WIDTH: f32 = 2.5;
/// Font size of probe labels.
const LABEL_SIZE: f32 = 18.0;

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

/// The eye-space direction of one of a probe's vectors.
pub fn vector_direction(vector: Vector, readout: &ProbeReadout, light: usize) -> Option<Vec3> {
    let terms = readout.explanation.lights.get(light);
    let d = match vector {
        Vector::N => readout.point.normal,
        Vector::V => readout.point.to_viewer,
        Vector::L => terms?.to_light,
        Vector::R => terms?.reflected,
        Vector::H => terms?.halfway,
    };
    d.try_normalize()
}

/// Arrows and labels for a probe's vectors, drawn from the picked point. Each arrow is
/// the projection of the 3D segment from the point to point + length·direction.
pub fn probe_shapes(
    probe: &Probe,
    readout: &ProbeReadout,
    viewport: &Viewport,
    lights: &[Light],
) -> Vec<Shape> {
    let mut shapes = Vec::new();
    let origin = readout.point.position;
    let (start, _) = viewport.eye_to_screen(origin);
    let light = probe.light.min(lights.len().saturating_sub(1));
    for &vector in &probe.vectors {
        let Some(dir) = vector_direction(vector, readout, light) else {
            continue;
        };
        let tip_eye = origin + dir * probe.length;
        if tip_eye.z >= 0.0 {
            continue;
        }
        let (tip, _) = viewport.eye_to_screen(tip_eye);
        shapes.extend(arrow(start, tip, vector.color(), ARROW_WIDTH));
        let out = (tip - start).try_normalize().unwrap_or(Vec2::NEG_Y);
        shapes.push(Shape::Text(TextShape::new(
            vector.letter(),
            FontStyle::MathItalic,
            LABEL_SIZE,
            vector.color(),
            tip + out * (LABEL_SIZE * 0.6),
            Anchor::Center,
        )));
    }
    shapes.push(Shape::Path(PathShape {
        path: Path::circle(start, 3.5),
        fill: Some(Color::rgb(0x22, 0x22, 0x22)),
        stroke: Some(Stroke::new(1.5, Color::WHITE)),
    }));
    shapes
}
