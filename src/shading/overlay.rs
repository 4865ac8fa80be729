//! Vector overlays: the N, L, V, R, H arrows of a probe, their labels and the probe's
//! side inset.

use glam::{Vec2, Vec3};

use crate::camera::Viewport;
use crate::display::{
    Anchor, Color, FontStyle, Path, PathShape, Shape, Stroke, TextShape, arrow, text_width,
};
use crate::figure::{InsetView, Probe, Vector};
use crate::lighting::Light;

use super::ProbeReadout;
use super::inset;
use super::labels::{LabelLayout, Obstacle, Rect};

/// Width of probe arrows in canvas units.
pub(super) const ARROW_WIDTH: f32 = 2.5;
/// Font size of probe labels.
pub(super) const LABEL_SIZE: f32 = 18.0;
/// Cap height of the math italic face, as a fraction of the font size.
const CAP_HEIGHT: f32 = 0.73;
/// Projected arrows shorter than this (canvas units) are drawn as pointing at the viewer.
const MIN_ARROW: f32 = 10.0;
/// Radius of the ⊙ mark.
const OUT_OF_PAGE_RADIUS: f32 = 9.0;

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

/// The box a label's letter occupies.
pub(super) fn label_size(vector: Vector) -> Vec2 {
    Vec2::new(
        text_width(vector.letter(), FontStyle::MathItalic, LABEL_SIZE) + 2.0,
        LABEL_SIZE * CAP_HEIGHT + 2.0,
    )
}

/// A vector's letter in its colour, centred at `centre`, over a white halo.
pub(super) fn label_shapes(vector: Vector, centre: Vec2) -> [Shape; 2] {
    let text = TextShape::new(
        vector.letter(),
        FontStyle::MathItalic,
        LABEL_SIZE,
        vector.color(),
        centre,
        Anchor::Center,
    );
    [
        Shape::Path(PathShape {
            path: text.outline.clone(),
            fill: None,
            stroke: Some(Stroke::new(3.0, Color::WHITE.with_alpha(220))),
        }),
        Shape::Text(text),
    ]
}

/// One vector of a probe as drawn.
struct Mark {
    vector: Vector,
    /// Where the label goes next to: the arrow's tip, or the ⊙ mark's centre.
    anchor: Vec2,
    /// Preferred label direction from the anchor.
    out: Vec2,
    /// Projected length (0 for ⊙).
    length: f32,
    shapes: Vec<Shape>,
}

/// Arrows and labels for a probe's vectors, drawn from the picked point (and, with an
/// inset, the inset). Each arrow is the projection of the 3D segment from the point to
/// point + length·direction. `area` is where labels and the inset may go (the canvas
/// below the title); `scene` is the box the surface covers, which an inset avoids.
pub(crate) fn probe_shapes(
    probe: &Probe,
    readout: &ProbeReadout,
    viewport: &Viewport,
    lights: &[Light],
    area: Rect,
    scene: Option<Rect>,
) -> Vec<Shape> {
    let origin = readout.point.position;
    let (start, _) = viewport.eye_to_screen(origin);
    let light = probe.light.min(lights.len().saturating_sub(1));
    let mut layout = LabelLayout::new(area);
    layout.avoid(Obstacle::Disc(start, 6.0));
    let mut marks = Vec::new();
    for &vector in &probe.vectors {
        let Some(dir) = vector_direction(vector, readout, light) else {
            continue;
        };
        let tip_eye = origin + dir * probe.length;
        let tip = if tip_eye.z < 0.0 {
            viewport.eye_to_screen(tip_eye).0
        } else {
            start
        };
        let color = vector.color();
        let length = (tip - start).length();
        let mark = if length < MIN_ARROW {
            // The vector points (almost) straight at the viewer: the "out of the page"
            // symbol, a ring with a dot, as in printed diagrams.
            layout.avoid(Obstacle::Disc(start, OUT_OF_PAGE_RADIUS + 2.0));
            Mark {
                vector,
                anchor: start,
                out: Vec2::new(-1.0, 1.0).normalize(),
                length: 0.0,
                shapes: vec![
                    Shape::Path(PathShape {
                        path: Path::circle(start, OUT_OF_PAGE_RADIUS),
                        fill: None,
                        stroke: Some(Stroke::new(2.0, color)),
                    }),
                    Shape::Path(PathShape {
                        path: Path::circle(start, 2.5),
                        fill: Some(color),
                        stroke: None,
                    }),
                ],
            }
        } else {
            let out = (tip - start) / length;
            layout.avoid(Obstacle::Segment(start, tip, ARROW_WIDTH * 0.5 + 1.5));
            let head = (ARROW_WIDTH * 4.0).min(length * 0.5);
            layout.avoid(Obstacle::Disc(tip - out * head * 0.5, head * 0.55));
            Mark {
                vector,
                anchor: tip,
                out,
                length,
                shapes: arrow(start, tip, color, ARROW_WIDTH),
            }
        };
        marks.push(mark);
    }
    let mut shapes = Vec::new();
    let inset = probe.inset.map(|InsetView::Side| {
        let rect = inset::place(area, scene, start, &marks_extent(&marks, start));
        layout.avoid(Obstacle::Rect(rect));
        rect
    });
    // H lies in the plane of L and V, and V nearly faces the viewer, so H's arrow tends to
    // lie along L's: drawing the longer arrows first keeps the shorter ones on top.
    let mut order: Vec<usize> = (0..marks.len()).collect();
    order.sort_by(|&a, &b| marks[b].length.total_cmp(&marks[a].length));
    for &i in &order {
        shapes.extend(marks[i].shapes.iter().cloned());
    }
    // Hand-placed labels first, so the automatic ones avoid them.
    let offset = |v: Vector| {
        probe
            .label_offsets
            .iter()
            .find(|(w, _)| *w == v)
            .map(|&(_, o)| o)
    };
    let mut centres = vec![Vec2::ZERO; marks.len()];
    for (i, mark) in marks.iter().enumerate() {
        if let Some(o) = offset(mark.vector) {
            centres[i] = layout.place_at(mark.anchor + o, label_size(mark.vector));
        }
    }
    for (i, mark) in marks.iter().enumerate() {
        if offset(mark.vector).is_none() {
            centres[i] = layout.place(mark.anchor, mark.out, label_size(mark.vector));
        }
    }
    for (mark, &centre) in marks.iter().zip(&centres) {
        shapes.extend(label_shapes(mark.vector, centre));
    }
    shapes.push(Shape::Path(PathShape {
        path: Path::circle(start, 3.5),
        fill: Some(Color::rgb(0x22, 0x22, 0x22)),
        stroke: Some(Stroke::new(1.5, Color::WHITE)),
    }));
    if let Some(rect) = inset {
        shapes.extend(inset::side_view(probe, readout, light, rect));
    }
    shapes
}

/// The box around a probe's arrow tips and its point.
fn marks_extent(marks: &[Mark], start: Vec2) -> Rect {
    let (min, max) = marks.iter().fold((start, start), |(lo, hi), m| {
        (lo.min(m.anchor), hi.max(m.anchor))
    });
    Rect {
        min: min - LABEL_SIZE,
        max: max + LABEL_SIZE,
    }
}
