//! The four light types of the lecture over a floor: rays in the plane, and the floor
//! lit by the core pixel by pixel (so the strip *is* the falloff).

use glam::{Vec2, Vec3};

use super::draw::{
    CAPTION_SIZE, FlatVertex, Frame, INK, LABEL_SIZE, MUTED, arc, canvas_dir, dashed_path,
    fill_path, flat_surface, light_icon, stroke_path, text,
};
use crate::display::{
    Anchor, Color, DisplayList, FontStyle, Path, ShadingMode, Shape, SurfaceObject,
};
use crate::figure::Vector;
use crate::lighting::{
    Illumination, Light, LightKind, Material, Reflection, Rgb, SurfacePoint, light_terms,
};
use crate::math;

/// Which light [`light_type`] shows.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ShownLight {
    /// A point light above the floor, falling off as `1/d²` (the core's attenuation with
    /// `kq = 1`).
    Point,
    /// A spot light pointing straight down.
    Spot {
        /// Falloff exponent e of `cos^e φ`.
        exponent: f32,
        /// Half-angle of the cone, degrees.
        cutoff_deg: f32,
    },
    /// Parallel light arriving at this angle from the vertical, degrees.
    Directional {
        /// Angle of the rays from the vertical (positive: coming from the upper left).
        angle_deg: f32,
    },
    /// Uniform ambient light.
    Ambient,
}

/// Parameters of [`light_type`].
#[derive(Clone, Debug, PartialEq)]
pub struct LightTypeParams {
    /// The light.
    pub light: ShownLight,
    /// Height of point and spot lights above the floor, in floor half-widths (the floor
    /// spans −1 … 1).
    pub height: f32,
    /// Draw the caption (the type's name and law) under the floor.
    pub caption: bool,
    /// Background colour; `None` is transparent.
    pub background: Option<Color>,
}

impl Default for LightTypeParams {
    fn default() -> Self {
        Self {
            light: ShownLight::Point,
            height: 0.8,
            caption: true,
            background: Some(Color::WHITE),
        }
    }
}

const STRIP: f32 = 26.0;

/// The core light used for `params`, in plane coordinates with the floor on y = 0 from
/// x = −1 to 1. Intensities are chosen so that the floor right under the light is lit
/// at about 0.85.
pub fn shown_light(params: &LightTypeParams) -> Light {
    let h = params.height.max(0.05);
    let source = Vec3::new(0.0, h, 0.0);
    match params.light {
        ShownLight::Point => {
            let i = Rgb::splat(0.85 * h * h);
            Light::point(source)
                .with_colors(Rgb::ZERO, i, Rgb::ZERO)
                .with_attenuation(0.0, 0.0, 1.0)
        }
        ShownLight::Spot {
            exponent,
            cutoff_deg,
        } => Light::spot(source, Vec3::NEG_Y, exponent, cutoff_deg).with_colors(
            Rgb::ZERO,
            Rgb::splat(0.85),
            Rgb::ZERO,
        ),
        ShownLight::Directional { angle_deg } => {
            let a = angle_deg.to_radians();
            Light::directional(Vec3::new(math::sin(a), -math::cos(a), 0.0)).with_colors(
                Rgb::ZERO,
                Rgb::splat(0.85),
                Rgb::ZERO,
            )
        }
        ShownLight::Ambient => Light::ambient(Rgb::splat(0.5)),
    }
}

/// The floor's material: white, diffuse and ambient only.
const FLOOR: Material = Material {
    ambient: Vec3::ONE,
    diffuse: Vec3::ONE,
    specular: Vec3::ZERO,
    shininess: 1.0,
};

/// The plane-to-canvas frame of [`light_type`].
pub fn light_frame(params: &LightTypeParams, size: Vec2) -> Frame {
    let bottom = STRIP
        + 12.0
        + if params.caption {
            CAPTION_SIZE * 1.8
        } else {
            6.0
        };
    let floor_y = size.y - bottom;
    let scale = (size.x * 0.5 - 16.0).min((floor_y - LABEL_SIZE * 1.8) / params.height.max(0.05));
    Frame {
        origin: Vec2::new(size.x * 0.5, floor_y),
        scale: scale.max(1.0),
    }
}

/// One light type (see [`ShownLight`]).
pub fn light_type(params: &LightTypeParams, size: Vec2) -> DisplayList {
    let mut list = DisplayList::new(size, params.background);
    let frame = light_frame(params, size);
    let light = shown_light(params);
    let h = params.height.max(0.05);
    let source = frame.to_canvas(Vec2::new(0.0, h));
    let floor_at = |x: f32| frame.to_canvas(Vec2::new(x, 0.0));
    let ray_color = Vector::L.color();
    let terms_at = |x: f32| {
        light_terms(
            &light,
            &FLOOR,
            Illumination::Phong(Reflection::Phong),
            &SurfacePoint {
                position: Vec3::new(x, 0.0, 0.0),
                normal: Vec3::Y,
                to_viewer: Vec3::Z,
            },
        )
    };

    match light.kind {
        LightKind::Point { .. } => {
            for k in 0..16 {
                let a = k as f32 * std::f32::consts::TAU / 16.0 + 0.1;
                let d = Vec2::from_angle(a);
                let start = source + canvas_dir(d) * LABEL_SIZE * 1.1;
                // Downward rays end on the floor; the others after a short run.
                let end = if d.y < -0.05 {
                    let t = h / -d.y;
                    let x = d.x * t;
                    if x.abs() <= 1.0 {
                        floor_at(x)
                    } else {
                        source + canvas_dir(d) * frame.scale * 0.45
                    }
                } else {
                    source + canvas_dir(d) * frame.scale * 0.3
                };
                if (end - start).length() > 20.0 {
                    list.shapes.extend(crate::display::arrow(
                        start,
                        end,
                        ray_color.with_alpha(170),
                        2.0,
                    ));
                }
            }
            // The distance d to one floor point.
            let x = 0.62;
            dashed_path(&mut list, Path::polyline(&[source, floor_at(x)]), 1.5, INK);
            let mid = (source + floor_at(x)) * 0.5;
            let side = (floor_at(x) - source).perp().normalize_or_zero();
            let side = if side.x < 0.0 { -side } else { side };
            text(
                &mut list,
                "d",
                FontStyle::MathItalic,
                LABEL_SIZE,
                INK,
                mid + side * LABEL_SIZE * 0.7,
                Anchor::Center,
            );
        }
        LightKind::Spot { cos_cutoff, .. } => {
            let cutoff = math::acos(cos_cutoff.clamp(-1.0, 1.0));
            let edge = |s: f32| {
                let d = Vec2::new(s * math::sin(cutoff), -math::cos(cutoff));
                let t = (h / -d.y).min(1.6 / d.x.abs().max(1e-3));
                frame.to_canvas(Vec2::new(0.0, h) + d * t)
            };
            for s in [-1.0, 1.0] {
                stroke_path(
                    &mut list,
                    Path::polyline(&[source, edge(s)]),
                    2.0,
                    ray_color,
                );
            }
            // Rays inside the cone, as opaque as the core's spot factor where they land.
            for k in -4..=4 {
                let phi = cutoff * k as f32 / 4.5;
                let d = Vec2::new(math::sin(phi), -math::cos(phi));
                let x = d.x * h / -d.y;
                if x.abs() > 1.0 {
                    continue;
                }
                let spot = terms_at(x).spot;
                let alpha = (40.0 + 215.0 * spot).round() as u8;
                list.shapes.extend(crate::display::arrow(
                    source + canvas_dir(d) * LABEL_SIZE * 1.1,
                    floor_at(x),
                    ray_color.with_alpha(alpha),
                    2.0,
                ));
            }
            // The axis and the angle φ to one ray.
            dashed_path(
                &mut list,
                Path::polyline(&[source, floor_at(0.0)]),
                1.5,
                INK,
            );
            let phi = cutoff * 0.6;
            let r = frame.scale * h * 0.55;
            let a_axis = -std::f32::consts::FRAC_PI_2;
            stroke_path(&mut list, arc(source, r, a_axis, a_axis + phi), 1.8, INK);
            text(
                &mut list,
                "φ",
                FontStyle::MathItalic,
                LABEL_SIZE,
                INK,
                source + canvas_dir(Vec2::from_angle(a_axis + phi * 0.5)) * (r + LABEL_SIZE * 0.8),
                Anchor::Center,
            );
        }
        LightKind::Directional { direction } => {
            // Parallel rays landing evenly along the floor, each starting where it
            // enters the canvas (at the top, or at a side for slanted light).
            let d = direction.truncate().normalize_or(Vec2::NEG_Y);
            let top = frame.to_plane(Vec2::new(0.0, LABEL_SIZE * 0.8)).y;
            let edge = frame.to_plane(Vec2::new(size.x - 6.0, 0.0)).x;
            for k in 0..9 {
                let x = -0.9 + 1.8 * k as f32 / 8.0;
                let mut t = top / -d.y.min(-0.05);
                if d.x.abs() > 1e-3 {
                    t = t.min((edge + x * d.x.signum()) / d.x.abs());
                }
                let hit = Vec2::new(x, 0.0);
                list.shapes.extend(crate::display::arrow(
                    frame.to_canvas(hit - d * t),
                    floor_at(x),
                    ray_color,
                    2.5,
                ));
            }
        }
        LightKind::Ambient => {
            // The same light everywhere: a uniform glow, and light reaching each floor
            // point from every direction.
            let top = frame.to_plane(Vec2::new(0.0, LABEL_SIZE * 0.8)).y;
            fill_path(
                &mut list,
                Path::polygon(&[
                    floor_at(-1.0),
                    frame.to_canvas(Vec2::new(-1.0, top)),
                    frame.to_canvas(Vec2::new(1.0, top)),
                    floor_at(1.0),
                ]),
                Color::rgb(0xff, 0xf4, 0xd6),
            );
            for k in 0..4 {
                let x = -0.66 + k as f32 * 0.44;
                for a in [-55.0f32, -27.5, 0.0, 27.5, 55.0] {
                    let d = Vec2::new(math::sin(a.to_radians()), math::cos(a.to_radians()));
                    let hit = Vec2::new(x, 0.0);
                    list.shapes.extend(crate::display::arrow(
                        frame.to_canvas(hit + d * 0.25),
                        frame.to_canvas(hit + d * 0.02),
                        ray_color.with_alpha(220),
                        2.0,
                    ));
                }
            }
        }
    }
    if light.position().is_some() {
        light_icon(&mut list, source, LABEL_SIZE * 0.5);
    }

    // The floor: a strip whose pixels the rasterizer lights with the core.
    let (left, right) = (floor_at(-1.0), floor_at(1.0));
    let object = SurfaceObject {
        material: FLOOR,
        illumination: Illumination::Phong(Reflection::Phong),
        shading: ShadingMode::Phong,
    };
    let v = |screen: Vec2, x: f32| FlatVertex {
        screen,
        position: Vec3::new(x, 0.0, 0.0),
        normal: Vec3::Y,
        color: Rgb::ZERO,
    };
    let down = Vec2::new(0.0, STRIP);
    let vertices = [
        v(left, -1.0),
        v(right, 1.0),
        v(left + down, -1.0),
        v(right + down, 1.0),
    ];
    list.push(Shape::Surface(Box::new(flat_surface(
        &vertices,
        &[[0, 1, 2], [1, 3, 2]],
        object,
        vec![light],
    ))));
    list.path(
        Path::polygon(&[left, right, right + down, left + down]),
        None,
        Some(crate::display::Stroke::new(1.5, MUTED)),
    );
    stroke_path(&mut list, Path::polyline(&[left, right]), 2.5, INK);

    if params.caption {
        let y = size.y - CAPTION_SIZE * 0.7;
        let c = Vec2::new(size.x * 0.5, y);
        match params.light {
            ShownLight::Point => {
                caption_with_law(&mut list, "Point light", "", "I/d²", c);
            }
            ShownLight::Spot { exponent, .. } => {
                let cos = format!(
                    "cos{} ",
                    superscript(&super::draw::format_number(exponent, 1))
                );
                caption_with_law(&mut list, "Spot light", &cos, "φ", c);
            }
            ShownLight::Directional { .. } => text(
                &mut list,
                "Directional light (parallel rays)",
                FontStyle::Sans,
                CAPTION_SIZE,
                INK,
                c,
                Anchor::BaselineCenter,
            ),
            ShownLight::Ambient => text(
                &mut list,
                "Ambient light (uniform)",
                FontStyle::Sans,
                CAPTION_SIZE,
                INK,
                c,
                Anchor::BaselineCenter,
            ),
        }
    }
    list
}

/// "name   law", centred at `at`: the law's function names (`upright`, e.g. "cos⁸ ") in
/// the sans face as in print, its variables (`italic`) in math italic.
fn caption_with_law(list: &mut DisplayList, name: &str, upright: &str, italic: &str, at: Vec2) {
    let name = format!("{name}   ");
    let parts = [
        (name.as_str(), FontStyle::Sans),
        (upright, FontStyle::Sans),
        (italic, FontStyle::MathItalic),
    ];
    let widths = parts.map(|(t, f)| crate::display::text_width(t, f, CAPTION_SIZE));
    let mut x = at.x - widths.iter().sum::<f32>() * 0.5;
    for ((t, font), w) in parts.into_iter().zip(widths) {
        if !t.is_empty() {
            text(
                list,
                t,
                font,
                CAPTION_SIZE,
                INK,
                Vec2::new(x, at.y),
                Anchor::BaselineLeft,
            );
        }
        x += w;
    }
}

/// `digits` in Unicode superscript characters (digits, `.` and `-`).
fn superscript(digits: &str) -> String {
    digits
        .chars()
        .map(|c| match c {
            '0' => '⁰',
            '1' => '¹',
            '2' => '²',
            '3' => '³',
            '4' => '⁴',
            '5' => '⁵',
            '6' => '⁶',
            '7' => '⁷',
            '8' => '⁸',
            '9' => '⁹',
            '-' => '⁻',
            '.' => '·',
            other => other,
        })
        .collect()
}
