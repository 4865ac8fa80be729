//! Shared drawing vocabulary of the explanatory figures: the plane-to-canvas frame,
//! the palette, text sizes, arcs, subscripted labels and the light and eye icons.

use glam::Vec2;

use crate::display::{
    Anchor, Color, DisplayList, FontStyle, Path, PathShape, Shape, Stroke, TextShape, arrow,
    text_width,
};
use crate::figure::Vector;
use crate::math;

/// Series colours, in order: the five vector colours of [`Vector::color`] (so a curve of
/// R·V can share R's colour) followed by the rest of the Okabe–Ito palette.
pub const PALETTE: [Color; 7] = [
    Color::rgb(0x00, 0x72, 0xb2),
    Color::rgb(0xd5, 0x5e, 0x00),
    Color::rgb(0x00, 0x9e, 0x73),
    Color::rgb(0xcc, 0x79, 0xa7),
    Color::rgb(0xe6, 0x9f, 0x00),
    Color::rgb(0x56, 0xb4, 0xe9),
    Color::rgb(0x00, 0x00, 0x00),
];

/// Text and line colour.
pub(crate) const INK: Color = Color::rgb(0x22, 0x22, 0x22);
/// Secondary lines (grids, construction lines).
pub(crate) const MUTED: Color = Color::rgb(0x88, 0x88, 0x88);
/// Light grid lines.
pub(crate) const GRID: Color = Color::rgb(0xdd, 0xdd, 0xdd);
/// Fill of a surface's material side in cross-sections.
pub(crate) const MATTER: Color = Color::rgb(0xe4, 0xe4, 0xe4);

/// Vector letters and angle names.
pub(crate) const LABEL_SIZE: f32 = 22.0;
/// Readouts, ticks, captions and legends.
pub(crate) const SMALL_SIZE: f32 = 17.0;
/// Panel captions.
pub(crate) const CAPTION_SIZE: f32 = 19.0;
/// Vector arrows.
pub(crate) const ARROW_WIDTH: f32 = 3.0;
/// Size of a subscript relative to its symbol (16.5 units under a 22-unit label).
pub(crate) const SUB_RATIO: f32 = 0.75;
/// Cap height of the bundled DejaVu faces, as a fraction of the font size.
pub(crate) const CAP_HEIGHT: f32 = 0.73;

/// Maps the diagram plane (x right, y up, in scene units) to the canvas.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    /// Canvas position of the plane's origin.
    pub origin: Vec2,
    /// Canvas units per scene unit.
    pub scale: f32,
}

impl Frame {
    /// The canvas point of plane point `p`.
    pub fn to_canvas(&self, p: Vec2) -> Vec2 {
        self.origin + Vec2::new(p.x, -p.y) * self.scale
    }

    /// The plane point at canvas point `c` (inverse of [`Frame::to_canvas`]).
    pub fn to_plane(&self, c: Vec2) -> Vec2 {
        let d = (c - self.origin) / self.scale;
        Vec2::new(d.x, -d.y)
    }
}

/// The canvas direction of a plane direction (y flipped).
pub(crate) fn canvas_dir(d: Vec2) -> Vec2 {
    Vec2::new(d.x, -d.y)
}

/// The unit plane vector at `angle` radians counter-clockwise from +x.
pub(crate) fn polar(angle: f32) -> Vec2 {
    Vec2::new(math::cos(angle), math::sin(angle))
}

pub(crate) fn text(
    list: &mut DisplayList,
    s: &str,
    font: FontStyle,
    size: f32,
    color: Color,
    at: Vec2,
    anchor: Anchor,
) {
    list.push(Shape::Text(TextShape::new(
        s, font, size, color, at, anchor,
    )));
}

/// Width of `base` followed by a subscript `sub`.
pub(crate) fn sub_width(base: &str, sub: &str, size: f32) -> f32 {
    text_width(base, FontStyle::MathItalic, size)
        + text_width(sub, FontStyle::MathItalic, size * SUB_RATIO)
}

/// `base` in math italic with `sub` as a subscript (and `rest`, e.g. " = 0.42", in sans
/// after it), placed like a single text with `anchor` at `at`. Returns the box
/// `(left, right)` in x so callers can check it fits.
#[allow(clippy::too_many_arguments)]
pub(crate) fn sub_label(
    list: &mut DisplayList,
    base: &str,
    sub: &str,
    rest: &str,
    size: f32,
    color: Color,
    at: Vec2,
    anchor: Anchor,
) -> (f32, f32) {
    let sub_size = size * SUB_RATIO;
    let w_base = text_width(base, FontStyle::MathItalic, size);
    let w_sub = text_width(sub, FontStyle::MathItalic, sub_size);
    let w_rest = text_width(rest, FontStyle::Sans, rest_size(size));
    let width = w_base + w_sub + w_rest;
    let cap = size * CAP_HEIGHT;
    let (dx, dy) = match anchor {
        Anchor::BaselineLeft => (0.0, 0.0),
        Anchor::BaselineCenter => (width * 0.5, 0.0),
        Anchor::BaselineRight => (width, 0.0),
        Anchor::Center => (width * 0.5, -cap * 0.5),
        Anchor::CenterLeft => (0.0, -cap * 0.5),
        Anchor::CenterRight => (width, -cap * 0.5),
    };
    let left = at - Vec2::new(dx, dy);
    text(
        list,
        base,
        FontStyle::MathItalic,
        size,
        color,
        left,
        Anchor::BaselineLeft,
    );
    if !sub.is_empty() {
        text(
            list,
            sub,
            FontStyle::MathItalic,
            sub_size,
            color,
            left + Vec2::new(w_base, size * 0.22),
            Anchor::BaselineLeft,
        );
    }
    if !rest.is_empty() {
        text(
            list,
            rest,
            FontStyle::Sans,
            rest_size(size),
            color,
            left + Vec2::new(w_base + w_sub, 0.0),
            Anchor::BaselineLeft,
        );
    }
    (left.x, left.x + width)
}

/// Size of the sans text after a math symbol: a little smaller, so both look alike, but
/// never below 16 units.
pub(crate) fn rest_size(size: f32) -> f32 {
    (size * 0.85).max(16.0)
}

/// An open arc around canvas point `centre` of radius `r`, from plane angle `a0` to `a1`
/// (radians, counter-clockwise in the plane, i.e. as seen with y up).
pub(crate) fn arc(centre: Vec2, r: f32, a0: f32, a1: f32) -> Path {
    let steps = ((a1 - a0).abs() / 0.05).ceil().max(2.0) as usize;
    let points: Vec<Vec2> = (0..=steps)
        .map(|i| {
            let a = a0 + (a1 - a0) * i as f32 / steps as f32;
            centre + canvas_dir(polar(a)) * r
        })
        .collect();
    Path::polyline(&points)
}

pub(crate) fn stroke_path(list: &mut DisplayList, path: Path, width: f32, color: Color) {
    list.push(Shape::Path(PathShape {
        path,
        fill: None,
        stroke: Some(Stroke::new(width, color).round()),
    }));
}

pub(crate) fn dashed_path(list: &mut DisplayList, path: Path, width: f32, color: Color) {
    list.push(Shape::Path(PathShape {
        path,
        fill: None,
        stroke: Some(Stroke::new(width, color).dashed(vec![6.0, 5.0])),
    }));
}

pub(crate) fn fill_path(list: &mut DisplayList, path: Path, color: Color) {
    list.push(Shape::Path(PathShape {
        path,
        fill: Some(color),
        stroke: None,
    }));
}

pub(crate) fn vector_arrow(list: &mut DisplayList, from: Vec2, to: Vec2, color: Color) {
    list.shapes.extend(arrow(from, to, color, ARROW_WIDTH));
}

/// A small sun: the light source icon, in L's colour, centred at `at`.
pub(crate) fn light_icon(list: &mut DisplayList, at: Vec2, r: f32) {
    let color = Vector::L.color();
    for k in 0..8 {
        let d = canvas_dir(polar(k as f32 * std::f32::consts::FRAC_PI_4));
        stroke_path(
            list,
            Path::polyline(&[at + d * (r * 1.35), at + d * (r * 1.9)]),
            2.5,
            color,
        );
    }
    list.push(Shape::Path(PathShape {
        path: Path::circle(at, r),
        fill: Some(Color::rgb(0xff, 0xd8, 0x6b)),
        stroke: Some(Stroke::new(2.0, color)),
    }));
}

/// A small eye looking along canvas direction `look` (unit), centred at `at`.
pub(crate) fn eye_icon(list: &mut DisplayList, at: Vec2, r: f32, look: Vec2) {
    let color = Vector::V.color();
    let along = look.try_normalize().unwrap_or(Vec2::X);
    let across = along.perp();
    let tip_a = at - along * r * 1.4;
    let tip_b = at + along * r * 1.4;
    let mut lids = Path::new();
    lids.move_to(tip_a)
        .quad_to(at + across * r * 1.5, tip_b)
        .quad_to(at - across * r * 1.5, tip_a)
        .close();
    list.push(Shape::Path(PathShape {
        path: lids,
        fill: Some(Color::WHITE),
        stroke: Some(Stroke::new(2.0, color)),
    }));
    fill_path(list, Path::circle(at + along * r * 0.35, r * 0.55), color);
    fill_path(list, Path::circle(at + along * r * 0.45, r * 0.22), INK);
}

/// A dot marking a point of interest.
pub(crate) fn dot(list: &mut DisplayList, at: Vec2, r: f32, color: Color) {
    list.push(Shape::Path(PathShape {
        path: Path::circle(at, r),
        fill: Some(color),
        stroke: Some(Stroke::new(1.5, Color::WHITE)),
    }));
}

/// Formats a value with at most `decimals` decimals, trimming trailing zeros.
pub(crate) fn format_number(value: f32, decimals: usize) -> String {
    let s = format!("{value:.decimals$}");
    let s = if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_owned()
    } else {
        s
    };
    if s == "-0" { "0".to_owned() } else { s }
}

/// One vertex of a [`flat_surface`]: canvas position, the plane point it stands for (where
/// the lighting core is evaluated), its normal and its Gouraud colour.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct FlatVertex {
    pub screen: Vec2,
    pub position: glam::Vec3,
    pub normal: glam::Vec3,
    pub color: crate::lighting::Rgb,
}

/// A depth-flat [`Surface`](crate::display::Surface) of triangles over `vertices`, lit
/// by `lights` with one object's settings; the rasterizer colours each pixel with
/// `Surface::color_at`. Triangles are reoriented to positive signed area.
pub(crate) fn flat_surface(
    vertices: &[FlatVertex],
    triangles: &[[u32; 3]],
    object: crate::display::SurfaceObject,
    lights: Vec<crate::lighting::Light>,
) -> crate::display::Surface {
    use crate::display::{Surface, SurfaceTriangle, SurfaceVertex};
    let mut surface = Surface {
        vertices: vertices
            .iter()
            .map(|v| SurfaceVertex {
                screen: v.screen,
                depth: 0.5,
                inv_w: 1.0,
                eye_position: v.position,
                eye_normal: v.normal,
                color: v.color,
            })
            .collect(),
        triangles: Vec::new(),
        objects: vec![object],
        lights,
        orthographic: true,
        eye_from_screen: None,
    };
    for &[a, b, c] in triangles {
        let [pa, pb, pc] = [a, b, c].map(|i| vertices[i as usize]);
        let area = (pb.screen - pa.screen).perp_dot(pc.screen - pa.screen);
        if area.abs() < 1e-6 {
            continue;
        }
        let indices = if area > 0.0 { [a, b, c] } else { [a, c, b] };
        let centroid = (pa.position + pb.position + pc.position) / 3.0;
        let normal = (pa.normal + pb.normal + pc.normal).normalize_or(glam::Vec3::Z);
        let face_color = crate::lighting::shade(
            &object.material,
            &surface.lights,
            object.illumination,
            &crate::lighting::SurfacePoint {
                position: centroid,
                normal,
                to_viewer: glam::Vec3::Z,
            },
        );
        surface.triangles.push(SurfaceTriangle {
            vertices: indices,
            object: 0,
            face_normal: normal,
            face_centroid: centroid,
            face_color,
        });
    }
    surface
}
