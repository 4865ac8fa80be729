//! Vector overlays: arrows and the N, L, V, R, H vectors of a probe.

use glam::{Vec2, Vec3};

use crate::camera::Viewport;
use crate::display::{Anchor, Color, FontStyle, Path, PathShape, Shape, Stroke, TextShape, arrow};
use crate::figure::{Probe, Vector};
use crate::lighting::Light;

use super::ProbeReadout;

/// Width of probe arrows in canvas units.
const ARROW_WIDTH: f32 = 2.5;
/// Font size of probe labels.
const LABEL_SIZE: f32 = 18.0;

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
    let mut placed: Vec<(Vec2, f32)> = vec![(start, 6.0)];
    let mut labels = Vec::new();
    // Each vector's marks with the length of its projection. H lies in the plane of L and
    // V, and V nearly faces the viewer, so H's arrow tends to lie along L's: drawing the
    // longer arrows first keeps the shorter ones on top, and both visible.
    let mut marks: Vec<(f32, Vec<Shape>)> = Vec::new();
    for &vector in &probe.vectors {
        let Some(dir) = vector_direction(vector, readout, light) else {
            continue;
        };
        let tip_eye = origin + dir * probe.length;
        let (tip, _) = if tip_eye.z < 0.0 {
            viewport.eye_to_screen(tip_eye)
        } else {
            (start, 0.0)
        };
        let color = vector.color();
        let mut shapes = Vec::new();
        let out = if (tip - start).length() < MIN_ARROW {
            // The vector points (almost) straight at the viewer: draw the "out of the
            // page" symbol, a ring with a dot, as in printed diagrams.
            let ring = Path::circle(start, 9.0);
            shapes.push(Shape::Path(PathShape {
                path: ring,
                fill: None,
                stroke: Some(Stroke::new(2.0, color)),
            }));
            shapes.push(Shape::Path(PathShape {
                path: Path::circle(start, 2.5),
                fill: Some(color),
                stroke: None,
            }));
            placed.push((start, 11.0));
            Vec2::new(-1.0, 1.0).normalize()
        } else {
            shapes.extend(arrow(start, tip, color, ARROW_WIDTH));
            let steps = ((tip - start).length() / 8.0).ceil() as usize;
            placed.extend((1..=steps).map(|k| (start.lerp(tip, k as f32 / steps as f32), 3.0)));
            (tip - start).normalize()
        };
        marks.push(((tip - start).length(), shapes));
        let anchor = if (tip - start).length() < MIN_ARROW {
            start + out * 9.0
        } else {
            tip
        };
        labels.push((vector, anchor, out));
    }
    marks.sort_by(|a, b| b.0.total_cmp(&a.0));
    shapes.extend(marks.into_iter().flat_map(|(_, marks)| marks));
    for (vector, anchor, out) in labels {
        let position = place_label(anchor, out, &mut placed);
        let text = TextShape::new(
            vector.letter(),
            FontStyle::MathItalic,
            LABEL_SIZE,
            vector.color(),
            position,
            Anchor::Center,
        );
        shapes.push(Shape::Path(PathShape {
            path: text.outline.clone(),
            fill: None,
            stroke: Some(Stroke::new(3.0, Color::WHITE.with_alpha(220))),
        }));
        shapes.push(Shape::Text(text));
    }
    shapes.push(Shape::Path(PathShape {
        path: Path::circle(start, 3.5),
        fill: Some(Color::rgb(0x22, 0x22, 0x22)),
        stroke: Some(Stroke::new(1.5, Color::WHITE)),
    }));
    shapes
}

/// Projected arrows shorter than this (canvas units) are drawn as pointing at the viewer.
const MIN_ARROW: f32 = 10.0;

/// A label position beyond `anchor` in direction `out`, turned away from labels and arrow
/// tips already placed so that letters do not overlap. `placed` holds discs (centre,
/// radius) to avoid; the chosen label's disc is added.
fn place_label(anchor: Vec2, out: Vec2, placed: &mut Vec<(Vec2, f32)>) -> Vec2 {
    let radius = LABEL_SIZE * 0.45;
    let distance = LABEL_SIZE * 0.75;
    let turns = [0.0f32, 0.5, -0.5, 1.0, -1.0, 1.6, -1.6, 2.3, -2.3, 3.1];
    let candidates = turns
        .iter()
        .map(|&a| anchor + Vec2::from_angle(a).rotate(out) * distance);
    let clearance = |p: Vec2| {
        placed
            .iter()
            .map(|&(c, r)| (p - c).length() - r - radius)
            .fold(f32::INFINITY, f32::min)
    };
    let best = candidates
        .clone()
        .find(|&p| clearance(p) >= 0.0)
        .unwrap_or_else(|| {
            candidates
                .max_by(|a, b| clearance(*a).total_cmp(&clearance(*b)))
                .unwrap_or(anchor)
        });
    placed.push((best, radius));
    best
}
