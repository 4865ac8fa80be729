//! Gouraud's scanline interpolation on one triangle: I₁, I₂, I₃ at the vertices, I_a and
//! I_b where a scan line crosses the edges, I_p along the scan line.
//!
//! The triangle is a Gouraud [`Surface`](crate::display::Surface), so its fill is the
//! rasterizer's own interpolation, and every number printed is
//! `Surface::color_at` at that point.

use glam::{Vec2, Vec3};

use super::draw::{
    FlatVertex, INK, LABEL_SIZE, PALETTE, dashed_path, dot, fill_path, flat_surface, format_number,
    stroke_path, sub_label, sub_width,
};
use crate::display::{
    Anchor, Color, DisplayList, Path, ShadingMode, Shape, Surface, SurfaceObject, SurfaceTriangle,
};
use crate::lighting::{Illumination, Material, Rgb};

/// Parameters of [`scanline_interpolation`].
#[derive(Clone, Debug, PartialEq)]
pub struct ScanlineParams {
    /// The vertices 1, 2, 3, as fractions of the triangle's box (x right, y down).
    pub vertices: [Vec2; 3],
    /// The intensities I₁, I₂, I₃ in [0, 1] (drawn as grey levels).
    pub intensities: [f32; 3],
    /// Height of the scan line, as a fraction from the top vertex (0) to the bottom (1).
    pub scanline: f32,
    /// Where p lies between a (0) and b (1).
    pub p: f32,
    /// Print the values in a column on the right.
    pub values: bool,
    /// Background colour; `None` is transparent.
    pub background: Option<Color>,
}

impl Default for ScanlineParams {
    fn default() -> Self {
        Self {
            vertices: [
                Vec2::new(0.42, 0.0),
                Vec2::new(0.0, 1.0),
                Vec2::new(1.0, 0.72),
            ],
            intensities: [0.95, 0.2, 0.6],
            scanline: 0.5,
            p: 0.4,
            values: true,
            background: Some(Color::WHITE),
        }
    }
}

/// The points and values of a scanline figure.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScanlineValues {
    /// The vertices on the canvas.
    pub vertices: [Vec2; 3],
    /// Left and right crossings of the scan line with the triangle's edges.
    pub a: Vec2,
    /// Right crossing.
    pub b: Vec2,
    /// The point on the scan line.
    pub p: Vec2,
    /// Interpolated intensity at a (`Surface::color_at`); `None` for a degenerate
    /// (zero-area) triangle.
    pub i_a: Option<f32>,
    /// At b.
    pub i_b: Option<f32>,
    /// At p.
    pub i_p: Option<f32>,
}

fn layout(params: &ScanlineParams, size: Vec2) -> (Vec2, Vec2) {
    let label = LABEL_SIZE * 1.6;
    let right = if params.values {
        size.x * 0.64
    } else {
        size.x - label - 10.0
    };
    let min = Vec2::new(label + sub_width("I", "a", LABEL_SIZE) + 6.0, label);
    let max = Vec2::new(right, size.y - label);
    (min, max.max(min + Vec2::ONE))
}

fn triangle_surface(vertices: [Vec2; 3], intensities: [f32; 3]) -> Surface {
    let v: Vec<FlatVertex> = vertices
        .iter()
        .zip(intensities)
        .map(|(&screen, i)| FlatVertex {
            screen,
            position: screen.extend(0.0),
            normal: Vec3::Z,
            color: Rgb::splat(i.clamp(0.0, 1.0)),
        })
        .collect();
    flat_surface(
        &v,
        &[[0, 1, 2]],
        SurfaceObject {
            material: Material::DEFAULT,
            illumination: Illumination::default(),
            shading: ShadingMode::Gouraud,
        },
        Vec::new(),
    )
}

/// Screen-space barycentric weights of `p` in the triangle `t` of `surface`.
fn barycentric(surface: &Surface, t: &SurfaceTriangle, p: Vec2) -> Vec3 {
    let [a, b, c] = t.vertices.map(|i| surface.vertices[i as usize].screen);
    let area = (b - a).perp_dot(c - a);
    Vec3::new(
        (b - p).perp_dot(c - p) / area,
        (c - p).perp_dot(a - p) / area,
        (a - p).perp_dot(b - p) / area,
    )
}

/// The scanline's points and the surface's interpolated values at them.
pub fn scanline_values(params: &ScanlineParams, size: Vec2) -> ScanlineValues {
    let (min, max) = layout(params, size);
    let vertices = params
        .vertices
        .map(|v| min + v.clamp(Vec2::ZERO, Vec2::ONE) * (max - min));
    let top = vertices.iter().map(|v| v.y).fold(f32::INFINITY, f32::min);
    let bottom = vertices
        .iter()
        .map(|v| v.y)
        .fold(f32::NEG_INFINITY, f32::max);
    let y = top + (bottom - top) * params.scanline.clamp(0.02, 0.98);
    let mut crossings: Vec<Vec2> = (0..3)
        .filter_map(|k| {
            let (p, q) = (vertices[k], vertices[(k + 1) % 3]);
            let (lo, hi) = (p.y.min(q.y), p.y.max(q.y));
            (lo <= y && y <= hi && hi > lo).then(|| p.lerp(q, (y - p.y) / (q.y - p.y)))
        })
        .collect();
    crossings.sort_by(|u, v| u.x.total_cmp(&v.x));
    let a = crossings.first().copied().unwrap_or(vertices[0]);
    let b = crossings.last().copied().unwrap_or(vertices[0]);
    let p = a.lerp(b, params.p.clamp(0.0, 1.0));
    let surface = triangle_surface(vertices, params.intensities);
    let value = |q: Vec2| {
        let t = surface.triangles.first()?;
        Some(surface.color_at(t, barycentric(&surface, t, q)).x)
    };
    ScanlineValues {
        vertices,
        a,
        b,
        p,
        i_a: value(a),
        i_b: value(b),
        i_p: value(p),
    }
}

/// The scanline figure (see the module docs).
pub fn scanline_interpolation(params: &ScanlineParams, size: Vec2) -> DisplayList {
    let mut list = DisplayList::new(size, params.background);
    let s = scanline_values(params, size);
    list.push(Shape::Surface(Box::new(triangle_surface(
        s.vertices,
        params.intensities,
    ))));
    list.path(
        Path::polygon(&s.vertices),
        None,
        Some(crate::display::Stroke::new(2.0, INK)),
    );
    let (min, max) = layout(params, size);
    dashed_path(
        &mut list,
        Path::polyline(&[
            Vec2::new(min.x - 14.0, s.a.y),
            Vec2::new(max.x + 14.0, s.a.y),
        ]),
        1.8,
        INK,
    );
    let centroid = (s.vertices[0] + s.vertices[1] + s.vertices[2]) / 3.0;
    for (k, v) in s.vertices.iter().enumerate() {
        let out = (*v - centroid).normalize_or(Vec2::NEG_Y);
        let at = *v + out * LABEL_SIZE * 0.95;
        sub_label(
            &mut list,
            "I",
            &(k + 1).to_string(),
            "",
            LABEL_SIZE,
            INK,
            at,
            Anchor::Center,
        );
        dot(&mut list, *v, 4.5, INK);
    }
    let point_color = PALETTE[0];
    let p_color = PALETTE[1];
    stroke_path(&mut list, Path::polyline(&[s.a, s.b]), 3.0, point_color);
    for (q, name, anchor, dx) in [
        (s.a, "a", Anchor::CenterRight, -10.0),
        (s.b, "b", Anchor::CenterLeft, 10.0),
    ] {
        dot(&mut list, q, 5.5, point_color);
        sub_label(
            &mut list,
            "I",
            name,
            "",
            LABEL_SIZE,
            point_color,
            q + Vec2::new(dx, -LABEL_SIZE * 0.85),
            anchor,
        );
    }
    dot(&mut list, s.p, 5.5, p_color);
    // I_p on a white tab under p, so it reads on any grey.
    let w = sub_width("I", "p", LABEL_SIZE);
    let tab = s.p + Vec2::new(0.0, LABEL_SIZE * 1.1);
    fill_path(
        &mut list,
        Path::polygon(&[
            tab + Vec2::new(-w * 0.5 - 5.0, -LABEL_SIZE * 0.55),
            tab + Vec2::new(w * 0.5 + 5.0, -LABEL_SIZE * 0.55),
            tab + Vec2::new(w * 0.5 + 5.0, LABEL_SIZE * 0.6),
            tab + Vec2::new(-w * 0.5 - 5.0, LABEL_SIZE * 0.6),
        ]),
        Color::WHITE.with_alpha(225),
    );
    sub_label(
        &mut list,
        "I",
        "p",
        "",
        LABEL_SIZE,
        p_color,
        tab,
        Anchor::Center,
    );

    if params.values {
        let rows: [(&str, Option<f32>, Color); 6] = [
            ("1", Some(params.intensities[0]), INK),
            ("2", Some(params.intensities[1]), INK),
            ("3", Some(params.intensities[2]), INK),
            ("a", s.i_a, point_color),
            ("b", s.i_b, point_color),
            ("p", s.i_p, p_color),
        ];
        let x = size.x * 0.64 + LABEL_SIZE * 2.2;
        let row = (size.y - 20.0).min(LABEL_SIZE * 1.7 * 7.0) / 7.0;
        let top = size.y * 0.5 - row * 3.0;
        for (k, (name, value, color)) in rows.iter().enumerate() {
            let y = top + row * (k as f32 + if k >= 3 { 0.5 } else { 0.0 });
            sub_label(
                &mut list,
                "I",
                name,
                &value.map_or(" = –".to_owned(), |v| {
                    format!(" = {}", format_number(v, 3))
                }),
                LABEL_SIZE,
                *color,
                Vec2::new(x, y),
                Anchor::CenterLeft,
            );
        }
    }
    list
}
