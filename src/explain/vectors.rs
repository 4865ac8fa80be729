//! The N, L, V, R, H vector diagram at one surface point, as a textbook cross-section.

use glam::{Vec2, Vec3};

use super::draw::{
    Frame, INK, LABEL_SIZE, MATTER, SMALL_SIZE, arc, canvas_dir, eye_icon, fill_path, light_icon,
    stroke_path, sub_label, text, vector_arrow,
};
use crate::display::{Anchor, Color, DisplayList, FontStyle, Path, text_width};
use crate::figure::Vector;
use crate::lighting::{Illumination, Light, LightTerms, Material, SurfacePoint, light_terms};
use crate::math;

/// The cross-section the vectors stand on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum VectorSurface {
    /// A straight line.
    Flat,
    /// A convex arc through the point, of this radius in arrow lengths (3 is gentle).
    Arc {
        /// Radius of curvature, in arrow lengths.
        radius: f32,
    },
}

/// Parameters of [`vector_diagram`]. The surface point is the plane's origin with the
/// normal N = +y; positions are in arrow lengths.
#[derive(Clone, Debug, PartialEq)]
pub struct VectorDiagramParams {
    /// Position of the point light relative to the surface point.
    pub light: Vec2,
    /// Position of the eye relative to the surface point.
    pub eye: Vec2,
    /// The cross-section.
    pub surface: VectorSurface,
    /// Which vectors to draw.
    pub vectors: Vec<Vector>,
    /// Draw θ between N and L (and its mirror between N and R).
    pub theta: bool,
    /// Draw α between R and V.
    pub alpha: bool,
    /// Draw ψ between N and H (the Blinn-Phong angle).
    pub psi: bool,
    /// Print the angles' values under the surface.
    pub values: bool,
    /// Background colour; `None` is transparent.
    pub background: Option<Color>,
}

impl Default for VectorDiagramParams {
    fn default() -> Self {
        Self {
            light: Vec2::new(-3.0, 4.0),
            eye: Vec2::new(5.0, 2.2),
            surface: VectorSurface::Arc { radius: 3.0 },
            vectors: Vector::ALL.to_vec(),
            theta: true,
            alpha: true,
            psi: false,
            values: true,
            background: Some(Color::WHITE),
        }
    }
}

/// The lighting core's terms for the diagram's configuration: a point light at
/// `params.light` and an eye at `params.eye`, seen from the origin with N = +y.
pub fn vector_terms(params: &VectorDiagramParams) -> (SurfacePoint, LightTerms) {
    let point = SurfacePoint {
        position: Vec3::ZERO,
        normal: Vec3::Y,
        to_viewer: params.eye.extend(0.0).normalize_or(Vec3::Y),
    };
    let light = Light::point(params.light.extend(0.0));
    let terms = light_terms(&light, &Material::DEFAULT, Illumination::default(), &point);
    (point, terms)
}

/// Canvas room beyond an arrow tip for its label or icon.
const TIP_ROOM: f32 = LABEL_SIZE * 2.0;

/// Where [`vector_diagram`] puts the surface point and how long a unit vector is: as long
/// as the canvas allows with every shown arrow, label and icon inside, and the drawing
/// centred horizontally.
pub fn vector_frame(params: &VectorDiagramParams, size: Vec2) -> Frame {
    let bottom = if params.values {
        SMALL_SIZE * 3.4
    } else {
        SMALL_SIZE * 1.5
    };
    let (point, terms) = vector_terms(params);
    let dirs: Vec<Vec2> = params
        .vectors
        .iter()
        .filter_map(|&v| vector_direction(v, &point, &terms))
        .collect();
    let min_x = dirs.iter().map(|d| d.x).fold(0.0, f32::min);
    let max_x = dirs.iter().map(|d| d.x).fold(0.0, f32::max);
    let max_y = dirs.iter().map(|d| d.y).fold(0.0, f32::max);
    let pad = 6.0;
    let y0 = size.y - bottom;
    let wide = (size.x - 2.0 * (pad + TIP_ROOM)) / (max_x - min_x).max(0.2);
    let tall = (y0 - pad - TIP_ROOM) / max_y.max(0.2);
    let scale = wide.min(tall).max(1.0);
    Frame {
        origin: Vec2::new(size.x * 0.5 - (min_x + max_x) * 0.5 * scale, y0),
        scale,
    }
}

/// The plane direction of one of the diagram's vectors: N and V of the point, L, R and H
/// of the core's terms, projected onto the plane.
fn vector_direction(v: Vector, point: &SurfacePoint, terms: &LightTerms) -> Option<Vec2> {
    let d = match v {
        Vector::N => point.normal,
        Vector::L => terms.to_light,
        Vector::V => point.to_viewer,
        Vector::R => terms.reflected,
        Vector::H => terms.halfway,
    };
    d.truncate().try_normalize()
}

/// The vector diagram (see [`VectorDiagramParams`]).
pub fn vector_diagram(params: &VectorDiagramParams, size: Vec2) -> DisplayList {
    let mut list = DisplayList::new(size, params.background);
    let frame = vector_frame(params, size);
    let (point, terms) = vector_terms(params);
    let len = frame.scale;
    let o = frame.origin;

    draw_surface(&mut list, params.surface, frame, size);

    let dir = |v: Vector| vector_direction(v, &point, &terms);
    let angle = |v: Vector| dir(v).map(|d| math::atan2(d.y, d.x));
    let shows = |v: Vector| params.vectors.contains(&v);
    let drawn: Vec<f32> = params.vectors.iter().filter_map(|&v| angle(v)).collect();

    let arc_label = |list: &mut DisplayList, a: Vector, b: Vector, r: f32, name: &str| {
        let (Some(a0), Some(a1)) = (angle(a), angle(b)) else {
            return;
        };
        if (a1 - a0).abs() < 1e-3 {
            return;
        }
        stroke_path(list, arc(o, r, a0, a1), 1.8, INK);
        // On the arc, as far as possible from every drawn arrow.
        let clearance = |a: f32| {
            drawn
                .iter()
                .map(|d| (a - d).abs())
                .fold(f32::INFINITY, f32::min)
        };
        let mid = (2..=8)
            .map(|k| a0 + (a1 - a0) * k as f32 / 10.0)
            .max_by(|p, q| clearance(*p).total_cmp(&clearance(*q)))
            .unwrap_or((a0 + a1) * 0.5);
        let sweep = (a1 - a0).abs() * r;
        let gap = if sweep < LABEL_SIZE * 1.2 {
            LABEL_SIZE * 0.9
        } else {
            LABEL_SIZE * 0.6
        };
        let at = o + canvas_dir(Vec2::from_angle(mid)) * (r + gap);
        text(
            list,
            name,
            FontStyle::MathItalic,
            LABEL_SIZE * 0.9,
            INK,
            at,
            Anchor::Center,
        );
    };
    if params.theta && shows(Vector::L) {
        arc_label(&mut list, Vector::N, Vector::L, len * 0.3, "θ");
        if shows(Vector::R) {
            arc_label(&mut list, Vector::N, Vector::R, len * 0.3, "θ");
        }
    }
    if params.alpha && shows(Vector::R) && shows(Vector::V) {
        arc_label(&mut list, Vector::R, Vector::V, len * 0.58, "α");
    }
    if params.psi && shows(Vector::H) {
        arc_label(&mut list, Vector::N, Vector::H, len * 0.44, "ψ");
    }

    for &v in Vector::ALL.iter().filter(|v| shows(**v)) {
        let Some(d) = dir(v) else { continue };
        let tip = o + canvas_dir(d) * len;
        vector_arrow(&mut list, o, tip, v.color());
        let along = canvas_dir(d);
        let at = match v {
            Vector::L | Vector::V => {
                let icon = tip + along * LABEL_SIZE * 1.25;
                if v == Vector::L {
                    light_icon(&mut list, icon, LABEL_SIZE * 0.45);
                } else {
                    eye_icon(&mut list, icon, LABEL_SIZE * 0.55, -along);
                }
                // Beside the arrow head, on the side away from N.
                let mut side = along.perp();
                if side.dot(Vec2::NEG_Y) > 0.0 {
                    side = -side;
                }
                tip - along * LABEL_SIZE * 0.9 + side * LABEL_SIZE * 0.8
            }
            _ => tip + along * LABEL_SIZE * 0.75,
        };
        text(
            &mut list,
            v.letter(),
            FontStyle::MathItalic,
            LABEL_SIZE,
            v.color(),
            at,
            Anchor::Center,
        );
    }
    super::draw::dot(&mut list, o, 4.0, INK);

    if params.values {
        let deg = |c: f32| math::acos(c.clamp(-1.0, 1.0)).to_degrees();
        let mut items = Vec::new();
        if params.theta {
            items.push(("θ", deg(terms.n_dot_l)));
        }
        if params.alpha {
            items.push(("α", deg(terms.r_dot_v)));
        }
        if params.psi {
            items.push(("ψ", deg(terms.n_dot_h)));
        }
        let parts: Vec<(String, f32)> = items
            .iter()
            .map(|(name, value)| {
                let rest = format!(" = {value:.1}°");
                let w = text_width(name, FontStyle::MathItalic, SMALL_SIZE)
                    + text_width(&rest, FontStyle::Sans, super::draw::rest_size(SMALL_SIZE));
                (rest, w)
            })
            .collect();
        let gap = SMALL_SIZE * 1.5;
        let total: f32 =
            parts.iter().map(|p| p.1).sum::<f32>() + gap * parts.len().saturating_sub(1) as f32;
        let mut x = size.x * 0.5 - total * 0.5;
        let y = size.y - SMALL_SIZE * 0.9;
        for ((name, _), (rest, w)) in items.iter().zip(&parts) {
            sub_label(
                &mut list,
                name,
                "",
                rest,
                SMALL_SIZE,
                INK,
                Vec2::new(x, y),
                Anchor::BaselineLeft,
            );
            x += w + gap;
        }
    }
    list
}

fn draw_surface(list: &mut DisplayList, surface: VectorSurface, frame: Frame, size: Vec2) {
    let o = frame.origin;
    // Exactly inside the canvas, so that panels side by side do not overlap.
    let edge = match surface {
        VectorSurface::Flat => Path::polyline(&[Vec2::new(0.0, o.y), Vec2::new(size.x, o.y)]),
        VectorSurface::Arc { radius } => {
            let r = (radius.max(0.6)) * frame.scale;
            let centre = o + Vec2::new(0.0, r);
            // The angle from the top at which the arc leaves the canvas: through a side
            // `d` away, or through the bottom edge, whichever comes first.
            let below = (size.y - o.y).max(0.0);
            let bottom = math::acos((1.0 - below / r).clamp(-1.0, 1.0));
            let reach = |d: f32| math::asin((d.max(0.0) / r).min(1.0)).min(bottom);
            let top = std::f32::consts::FRAC_PI_2;
            arc(centre, r, top + reach(o.x), top - reach(size.x - o.x))
        }
    };
    let mut region = edge.clone();
    region
        .line_to(Vec2::new(size.x, size.y))
        .line_to(Vec2::new(0.0, size.y))
        .close();
    fill_path(list, region, MATTER);
    stroke_path(list, edge, 2.5, INK);
}
