//! Normals in 2D: the normal matrix under non-uniform scale, and face normals against
//! averaged vertex normals on a mesh cross-section.

use glam::{Mat3, Mat4, Vec2, Vec3};

use super::draw::{
    CAPTION_SIZE, Frame, INK, MATTER, MUTED, arc, canvas_dir, dashed_path, dot, fill_path,
    stroke_path, text, vector_arrow,
};
use crate::display::{Anchor, Color, DisplayList, FontStyle, Path, text_width};
use crate::figure::Vector;
use crate::geometry::{NormalWeighting, face_normal, normal_matrix, vertex_normals};
use crate::math;

/// Colour of tangent lines.
const TANGENT: Color = Color::rgb(0x55, 0x55, 0x55);
/// Colour of the verdicts: right and wrong.
const RIGHT: Color = Color::rgb(0x00, 0x9e, 0x73);
const WRONG: Color = Color::rgb(0xd5, 0x5e, 0x00);

/// The surface transformed in [`normal_transform`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SurfaceShape {
    /// The unit circle (it becomes an ellipse).
    Circle,
    /// A line through the origin at this angle from +x, degrees.
    Line {
        /// Slope angle in degrees.
        angle_deg: f32,
    },
}

/// Parameters of [`normal_transform`].
#[derive(Clone, Debug, PartialEq)]
pub struct NormalTransformParams {
    /// The non-uniform scale M = diag(sx, sy).
    pub scale: Vec2,
    /// The surface before scaling.
    pub shape: SurfaceShape,
    /// Where the normal is drawn: the angle on the circle in degrees, or the position
    /// along the line (−1 … 1).
    pub at: f32,
    /// Background colour; `None` is transparent.
    pub background: Option<Color>,
}

impl Default for NormalTransformParams {
    fn default() -> Self {
        Self {
            scale: Vec2::new(2.0, 0.6),
            shape: SurfaceShape::Circle,
            at: 40.0,
            background: Some(Color::WHITE),
        }
    }
}

/// The point, tangent and normal of the untransformed surface at `params.at`.
fn surface_point(params: &NormalTransformParams) -> (Vec2, Vec2, Vec2) {
    match params.shape {
        SurfaceShape::Circle => {
            let a = params.at.to_radians();
            let p = Vec2::from_angle(a);
            (p, p.perp(), p)
        }
        SurfaceShape::Line { angle_deg } => {
            let t = Vec2::from_angle(angle_deg.to_radians());
            (t * params.at.clamp(-1.0, 1.0), t, t.perp())
        }
    }
}

/// What the figure shows: the transformed point and tangent, `M·n` and `(M⁻¹)ᵀ·n` (unit
/// length, in the plane). `None` when M is singular.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NormalTransformVectors {
    /// The transformed point `M·p`.
    pub point: Vec2,
    /// The transformed tangent `M·t`, unit length.
    pub tangent: Vec2,
    /// `normalize(M·n)`: the wrong normal.
    pub wrong: Vec2,
    /// `normalize((M⁻¹)ᵀ·n)`: the right normal.
    pub right: Vec2,
}

/// The vectors of [`normal_transform`], from [`normal_matrix`].
pub fn normal_transform_vectors(params: &NormalTransformParams) -> Option<NormalTransformVectors> {
    let m4 = Mat4::from_scale(params.scale.extend(1.0));
    let m = Mat3::from_mat4(m4);
    let nm = normal_matrix(m4)?;
    let (p, t, n) = surface_point(params);
    let apply = |m: Mat3, v: Vec2| (m * v.extend(0.0)).truncate();
    Some(NormalTransformVectors {
        point: apply(m, p),
        tangent: apply(m, t).try_normalize()?,
        wrong: apply(m, n).try_normalize()?,
        right: apply(nm, n).try_normalize()?,
    })
}

/// A surface under non-uniform scale, twice: with its normal transformed by M (left,
/// wrong: no longer perpendicular) and by the normal matrix (M⁻¹)ᵀ (right).
pub fn normal_transform(params: &NormalTransformParams, size: Vec2) -> DisplayList {
    let mut list = DisplayList::new(size, params.background);
    let Some(vectors) = normal_transform_vectors(params) else {
        return list;
    };
    let pw = size.x * 0.5;
    let caption_room = CAPTION_SIZE * 3.4;
    let ph = size.y - caption_room;
    let arrow = (pw.min(ph) * 0.3).max(20.0);
    let s = params.scale.abs();
    let (ext_x, ext_y) = match params.shape {
        SurfaceShape::Circle => (s.x.max(1.0), s.y.max(1.0)),
        SurfaceShape::Line { .. } => (s.x.max(0.2), s.y.max(0.2)),
    };
    let scale = ((pw * 0.5 - arrow * 0.6 - 10.0) / ext_x)
        .min((ph * 0.5 - arrow * 0.6 - 10.0) / ext_y)
        .max(1.0);
    let (_, _, n0) = surface_point(params);
    let (p0, _, _) = surface_point(params);
    let m_label = format!(
        "M = scale({}, {})",
        super::draw::format_number(params.scale.x, 2),
        super::draw::format_number(params.scale.y, 2)
    );
    // Above the centre: the shape and an upward arrow; below: the shape and two captions.
    let above = ext_y * scale + arrow * 0.6 + 10.0;
    let below = ext_y * scale + CAPTION_SIZE * 3.6;
    let centre_y = (CAPTION_SIZE * 1.6).max((size.y - above - below) * 0.5) + above;
    let half_height = above;
    let name_y = centre_y + ext_y * scale + CAPTION_SIZE * 2.2;
    for (k, correct) in [false, true].into_iter().enumerate() {
        let frame = Frame {
            origin: Vec2::new(pw * (k as f32 + 0.5), centre_y),
            scale,
        };
        // The original surface, dashed, and the scaled one.
        let (before, after) = shape_paths(params, frame);
        dashed_path(&mut list, before, 1.5, MUTED);
        stroke_path(&mut list, after, 2.5, INK);
        dashed_path(
            &mut list,
            Path::polyline(&[
                frame.to_canvas(p0),
                frame.to_canvas(p0 + n0 * (arrow * 0.6 / scale)),
            ]),
            1.5,
            MUTED,
        );
        let o = frame.to_canvas(vectors.point);
        let t = canvas_dir(vectors.tangent);
        stroke_path(
            &mut list,
            Path::polyline(&[o - t * arrow * 0.75, o + t * arrow * 0.75]),
            2.0,
            TANGENT,
        );
        let n = if correct {
            vectors.right
        } else {
            vectors.wrong
        };
        let tip = o + canvas_dir(n) * arrow;
        vector_arrow(&mut list, o, tip, Vector::N.color());
        // The angle between the tangent and the arrow.
        let tangent_angle = math::atan2(vectors.tangent.y, vectors.tangent.x);
        let normal_angle = math::atan2(n.y, n.x);
        let mut sweep = normal_angle - tangent_angle;
        while sweep > std::f32::consts::PI {
            sweep -= std::f32::consts::TAU;
        }
        while sweep < -std::f32::consts::PI {
            sweep += std::f32::consts::TAU;
        }
        // Measure from the nearer end of the tangent line: the acute angle.
        let (start, sweep) = if sweep.abs() > std::f32::consts::FRAC_PI_2 {
            let back = sweep - std::f32::consts::PI.copysign(sweep);
            (tangent_angle + std::f32::consts::PI, back)
        } else {
            (tangent_angle, sweep)
        };
        let degrees = sweep.abs().to_degrees();
        let color = if correct { RIGHT } else { WRONG };
        let r = arrow * 0.42;
        if correct {
            let u = t * r * 0.6;
            let v = canvas_dir(n) * r * 0.6;
            stroke_path(
                &mut list,
                Path::polyline(&[o + u, o + u + v, o + v]),
                2.0,
                color,
            );
        } else {
            stroke_path(&mut list, arc(o, r, start, start + sweep), 2.0, color);
        }
        dot(&mut list, o, 4.0, INK);
        let name = if correct { "(M⁻¹)ᵀ n" } else { "M n" };
        let verdict = if correct {
            format!("✓ {degrees:.0}° to the surface")
        } else {
            format!("✗ {degrees:.0}° to the surface")
        };
        let cx = frame.origin.x;
        text(
            &mut list,
            name,
            FontStyle::MathItalic,
            CAPTION_SIZE * 1.1,
            Vector::N.color(),
            Vec2::new(cx, name_y),
            Anchor::BaselineCenter,
        );
        text(
            &mut list,
            &verdict,
            FontStyle::Sans,
            CAPTION_SIZE * 0.9,
            color,
            Vec2::new(cx, name_y + CAPTION_SIZE * 1.3),
            Anchor::BaselineCenter,
        );
    }
    if text_width(&m_label, FontStyle::MathItalic, CAPTION_SIZE) < size.x * 0.5 {
        text(
            &mut list,
            &m_label,
            FontStyle::MathItalic,
            CAPTION_SIZE * 0.9,
            MUTED,
            Vec2::new(
                size.x * 0.5,
                (centre_y - half_height).max(CAPTION_SIZE * 1.6) - CAPTION_SIZE * 0.6,
            ),
            Anchor::BaselineCenter,
        );
    }
    stroke_path(
        &mut list,
        Path::polyline(&[
            Vec2::new(pw, centre_y - half_height),
            Vec2::new(pw, name_y + CAPTION_SIZE * 1.5),
        ]),
        1.0,
        Color::rgb(0xcc, 0xcc, 0xcc),
    );
    list
}

fn shape_paths(params: &NormalTransformParams, frame: Frame) -> (Path, Path) {
    let m = params.scale;
    match params.shape {
        SurfaceShape::Circle => {
            let pts = |s: Vec2| -> Vec<Vec2> {
                (0..=128)
                    .map(|k| {
                        frame.to_canvas(
                            Vec2::from_angle(k as f32 / 128.0 * std::f32::consts::TAU) * s,
                        )
                    })
                    .collect()
            };
            (Path::polygon(&pts(Vec2::ONE)), Path::polygon(&pts(m)))
        }
        SurfaceShape::Line { angle_deg } => {
            let t = Vec2::from_angle(angle_deg.to_radians());
            let seg = |s: Vec2| {
                Path::polyline(&[frame.to_canvas(-t * s * 1.2), frame.to_canvas(t * s * 1.2)])
            };
            (seg(Vec2::ONE), seg(m))
        }
    }
}

/// Parameters of [`face_vs_vertex_normals`].
#[derive(Clone, Debug, PartialEq)]
pub struct VertexNormalsParams {
    /// The cross-section's vertices, left to right, in a unit box (x right, y up) that is
    /// stretched to the panel.
    pub profile: Vec<Vec2>,
    /// How face normals are averaged into vertex normals.
    pub weighting: NormalWeighting,
    /// Background colour; `None` is transparent.
    pub background: Option<Color>,
}

impl Default for VertexNormalsParams {
    fn default() -> Self {
        Self {
            profile: vec![
                Vec2::new(0.0, 0.25),
                Vec2::new(0.18, 0.6),
                Vec2::new(0.4, 0.78),
                Vec2::new(0.58, 0.52),
                Vec2::new(0.8, 0.58),
                Vec2::new(1.0, 0.22),
            ],
            weighting: NormalWeighting::Area,
            background: Some(Color::WHITE),
        }
    }
}

/// Face normals (one per segment) and vertex normals (per vertex) of a profile, computed
/// by [`face_normal`] and [`vertex_normals`] on the profile extruded into a strip of unit
/// depth along −z. Each quad of the strip is split along both diagonals, so that every
/// corner of a quad meets it equally: [`NormalWeighting::Area`] then weights a segment by
/// its length and [`NormalWeighting::Angle`] weights all segments equally.
pub fn profile_normals(profile: &[Vec2], weighting: NormalWeighting) -> (Vec<Vec2>, Vec<Vec2>) {
    let n = profile.len();
    let mut positions: Vec<Vec3> = profile.iter().map(|p| p.extend(0.0)).collect();
    positions.extend(profile.iter().map(|p| p.extend(-1.0)));
    let back = |i: usize| (i + n) as u32;
    let mut triangles = Vec::new();
    let mut faces = Vec::new();
    for i in 0..n.saturating_sub(1) {
        let (a, b, c, d) = (i as u32, i as u32 + 1, back(i + 1), back(i));
        triangles.extend([[a, b, c], [a, c, d], [a, b, d], [b, c, d]]);
        let quad = [a, b, c, d].map(|k| positions[k as usize]);
        faces.push(face_normal(&quad).map_or(Vec2::Y, |v| v.truncate().normalize_or(Vec2::Y)));
    }
    let vertex = vertex_normals(&positions, &triangles, weighting, Vec3::Y)
        .into_iter()
        .take(n)
        .map(|v| v.truncate().normalize_or(Vec2::Y))
        .collect();
    (faces, vertex)
}

/// Two panels of one mesh cross-section: left its face normals (flat shading uses one
/// per face), right its vertex normals averaged from the adjacent faces (drawn faintly
/// at each vertex), which Gouraud and Phong shading interpolate.
pub fn face_vs_vertex_normals(params: &VertexNormalsParams, size: Vec2) -> DisplayList {
    let mut list = DisplayList::new(size, params.background);
    if params.profile.len() < 2 {
        return list;
    }
    let pw = size.x * 0.5;
    let caption = CAPTION_SIZE * 2.0;
    let arrow = (pw * 0.13).min(size.y * 0.18);
    let margin = arrow + 12.0;
    let frame_w = pw - 2.0 * margin;
    let frame_h = size.y - caption - 2.0 * margin;
    // Normals are computed on the profile as drawn (canvas proportions, y up): computing
    // them in the unit box and then stretching would be the very mistake of
    // `normal_transform`.
    let drawn: Vec<Vec2> = params
        .profile
        .iter()
        .map(|p| Vec2::new(p.x * frame_w, p.y * frame_h))
        .collect();
    let (faces, vertex) = profile_normals(&drawn, params.weighting);
    for (k, name) in [
        "Face normals (flat shading)",
        "Averaged vertex normals (smooth)",
    ]
    .into_iter()
    .enumerate()
    {
        let min = Vec2::new(pw * k as f32 + margin, margin);
        let frame = Frame {
            origin: Vec2::new(min.x, min.y + frame_h),
            scale: 1.0,
        };
        let map = |p: Vec2| frame.origin + Vec2::new(p.x * frame_w, -p.y * frame_h);
        let pts: Vec<Vec2> = params.profile.iter().map(|&p| map(p)).collect();
        let mut region = Path::polyline(&pts);
        let bottom = size.y - caption + 2.0;
        region
            .line_to(Vec2::new(pts[pts.len() - 1].x, bottom))
            .line_to(Vec2::new(pts[0].x, bottom))
            .close();
        fill_path(&mut list, region, MATTER);
        stroke_path(&mut list, Path::polyline(&pts), 2.5, INK);
        if k == 0 {
            for (w, n) in pts.windows(2).zip(&faces) {
                let mid = (w[0] + w[1]) * 0.5;
                vector_arrow(
                    &mut list,
                    mid,
                    mid + canvas_dir(*n) * arrow,
                    Vector::N.color(),
                );
            }
        } else {
            for (i, (&p, n)) in pts.iter().zip(&vertex).enumerate() {
                for f in [i.checked_sub(1), (i < faces.len()).then_some(i)]
                    .into_iter()
                    .flatten()
                {
                    dashed_path(
                        &mut list,
                        Path::polyline(&[p, p + canvas_dir(faces[f]) * arrow * 0.8]),
                        1.5,
                        MUTED,
                    );
                }
                vector_arrow(&mut list, p, p + canvas_dir(*n) * arrow, Vector::N.color());
            }
        }
        for &p in &pts {
            dot(&mut list, p, 4.0, INK);
        }
        text(
            &mut list,
            name,
            FontStyle::Sans,
            CAPTION_SIZE,
            INK,
            Vec2::new(pw * (k as f32 + 0.5), size.y - CAPTION_SIZE * 0.6),
            Anchor::BaselineCenter,
        );
    }
    list
}
