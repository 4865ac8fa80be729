//! Polar plots of the model's response in the plane of incidence: specular lobes of Phong
//! and Blinn-Phong for several exponents, and the diffuse / mirror / glossy trio.
//!
//! The light arrives at incidence angle i from the upper left; for each outgoing
//! direction V at angle φ from the normal (−90° … 90°, positive to the right) the radius
//! of the lobe is the lighting core's value at that V (`ks = Ls = 1`, `kd = Ld = 1`).

use glam::{Vec2, Vec3};

use super::draw::{
    CAPTION_SIZE, Frame, GRID, INK, MATTER, MUTED, PALETTE, SMALL_SIZE, arc, canvas_dir,
    dashed_path, fill_path, format_number, stroke_path, text, vector_arrow,
};
use crate::display::{Anchor, Color, DisplayList, FontStyle, Path, PathShape, Shape, Stroke};
use crate::figure::Vector;
use crate::lighting::{
    Illumination, Light, LightTerms, Material, Reflection, SurfacePoint, light_terms,
};
use crate::math;

/// One lobe of [`reflection_lobes`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LobeSeries {
    /// Phong `(R·V)ⁿ` or Blinn-Phong `(N·H)ⁿ`.
    pub reflection: Reflection,
    /// The exponent n.
    pub shininess: f32,
    /// Line colour; `None` takes the palette colour of the series' index.
    pub color: Option<Color>,
    /// Draw dashed (by default Blinn-Phong lobes are).
    pub dashed: bool,
}

impl LobeSeries {
    /// A Phong lobe (solid line).
    pub fn phong(shininess: f32) -> Self {
        Self {
            reflection: Reflection::Phong,
            shininess,
            color: None,
            dashed: false,
        }
    }

    /// A Blinn-Phong lobe (dashed line).
    pub fn blinn_phong(shininess: f32) -> Self {
        Self {
            reflection: Reflection::BlinnPhong,
            dashed: true,
            ..Self::phong(shininess)
        }
    }

    fn label(&self) -> String {
        let model = match self.reflection {
            Reflection::Phong => "Phong",
            Reflection::BlinnPhong => "Blinn-Phong",
        };
        format!("{model}, n = {}", format_number(self.shininess, 1))
    }
}

/// Parameters of [`reflection_lobes`].
#[derive(Clone, Debug, PartialEq)]
pub struct LobeParams {
    /// Angle between the incoming light and the normal, in degrees.
    pub incidence_deg: f32,
    /// The specular lobes.
    pub series: Vec<LobeSeries>,
    /// Also draw the diffuse response `kd·(N·L)` (a half-disc: the same for every V).
    pub diffuse: bool,
    /// Background colour; `None` is transparent.
    pub background: Option<Color>,
}

impl Default for LobeParams {
    fn default() -> Self {
        let mut series = Vec::new();
        for (i, n) in [8.0, 40.0].into_iter().enumerate() {
            series.push(LobeSeries {
                color: Some(PALETTE[i * 2]),
                ..LobeSeries::phong(n)
            });
            series.push(LobeSeries {
                color: Some(PALETTE[i * 2]),
                ..LobeSeries::blinn_phong(n)
            });
        }
        Self {
            incidence_deg: 45.0,
            series,
            diffuse: true,
            background: Some(Color::WHITE),
        }
    }
}

/// The incoming light of a lobe plot: from the upper left at `incidence_deg`.
fn incoming(incidence_deg: f32) -> Light {
    let i = incidence_deg.to_radians();
    Light::directional(Vec3::new(math::sin(i), -math::cos(i), 0.0))
}

/// The outgoing direction at `phi` radians from the normal (+y), positive to the right.
pub(crate) fn outgoing(phi: f32) -> Vec3 {
    Vec3::new(math::sin(phi), math::cos(phi), 0.0)
}

/// The core's terms for light at `incidence_deg` and a viewer at `phi` radians.
pub(crate) fn lobe_terms(
    incidence_deg: f32,
    reflection: Reflection,
    shininess: f32,
    phi: f32,
) -> LightTerms {
    let material = Material {
        ambient: Vec3::ZERO,
        diffuse: Vec3::ONE,
        specular: Vec3::ONE,
        shininess,
    };
    let point = SurfacePoint {
        position: Vec3::ZERO,
        normal: Vec3::Y,
        to_viewer: outgoing(phi),
    };
    light_terms(
        &incoming(incidence_deg),
        &material,
        Illumination::Phong(reflection),
        &point,
    )
}

/// Sample angles of a lobe: every quarter degree over −90° … 90°, in radians.
fn lobe_angles() -> impl Iterator<Item = f32> {
    (0..=720).map(|k| (-90.0 + k as f32 * 0.25).to_radians())
}

/// The lobe plot's frame: origin at the point of incidence, scale = canvas radius of a
/// response of 1.
pub fn lobe_frame(params: &LobeParams, size: Vec2) -> Frame {
    let rows = legend_rows(params, size.x);
    let bottom = SMALL_SIZE * 1.9 + rows as f32 * SMALL_SIZE * 1.5 + 8.0;
    let top = SMALL_SIZE * 1.8;
    let radius = (size.x * 0.5 - SMALL_SIZE * 2.4).min(size.y - bottom - top);
    Frame {
        origin: Vec2::new(size.x * 0.5, size.y - bottom),
        scale: radius.max(1.0),
    }
}

fn legend_entries(params: &LobeParams) -> Vec<(String, Color, bool)> {
    let mut entries: Vec<(String, Color, bool)> = params
        .series
        .iter()
        .enumerate()
        .map(|(i, s)| {
            (
                s.label(),
                s.color.unwrap_or(PALETTE[i % PALETTE.len()]),
                s.dashed,
            )
        })
        .collect();
    if params.diffuse {
        entries.push(("diffuse".to_owned(), MUTED, false));
    }
    entries
}

const LEGEND_LINE: f32 = 28.0;

fn legend_columns(params: &LobeParams, width: f32) -> (usize, f32) {
    let entries = legend_entries(params);
    let cell = entries
        .iter()
        .map(|(label, ..)| crate::display::text_width(label, FontStyle::Sans, SMALL_SIZE))
        .fold(0.0, f32::max)
        + LEGEND_LINE
        + 8.0
        + SMALL_SIZE * 1.2;
    (((width - 20.0) / cell).floor().max(1.0) as usize, cell)
}

fn legend_rows(params: &LobeParams, width: f32) -> usize {
    let n = legend_entries(params).len();
    let (columns, _) = legend_columns(params, width);
    n.div_ceil(columns)
}

/// Specular lobes in the plane of incidence (see the module docs).
pub fn reflection_lobes(params: &LobeParams, size: Vec2) -> DisplayList {
    let mut list = DisplayList::new(size, params.background);
    let frame = lobe_frame(params, size);
    let (o, r) = (frame.origin, frame.scale);

    // Polar grid: rings at 0.25 … 1, spokes every 30°.
    for k in 1..=4 {
        let t = k as f32 * 0.25;
        stroke_path(
            &mut list,
            arc(o, r * t, 0.0, std::f32::consts::PI),
            1.0,
            GRID,
        );
    }
    for k in -2i32..=2 {
        let phi = (k as f32 * 30.0).to_radians();
        let d = canvas_dir(outgoing(phi).truncate());
        stroke_path(&mut list, Path::polyline(&[o, o + d * r]), 1.0, GRID);
        text(
            &mut list,
            &format!("{}{}°", if k < 0 { "−" } else { "" }, k.abs() * 30),
            FontStyle::Sans,
            SMALL_SIZE,
            MUTED,
            o + d * (r + SMALL_SIZE * 0.95),
            Anchor::Center,
        );
    }

    if params.diffuse {
        let mut path = Path::new();
        for (k, phi) in lobe_angles().enumerate() {
            let t = lobe_terms(params.incidence_deg, Reflection::Phong, 1.0, phi);
            let p = frame.to_canvas(outgoing(phi).truncate() * t.diffuse.x);
            if k == 0 {
                path.move_to(p);
            } else {
                path.line_to(p);
            }
        }
        path.close();
        list.push(Shape::Path(PathShape {
            path,
            fill: Some(MATTER.with_alpha(160)),
            stroke: Some(Stroke::new(2.0, MUTED)),
        }));
    }

    for (i, series) in params.series.iter().enumerate() {
        let color = series.color.unwrap_or(PALETTE[i % PALETTE.len()]);
        let points: Vec<Vec2> = lobe_angles()
            .map(|phi| {
                let t = lobe_terms(
                    params.incidence_deg,
                    series.reflection,
                    series.shininess,
                    phi,
                );
                frame.to_canvas(outgoing(phi).truncate() * t.specular.x)
            })
            .collect();
        let path = Path::polyline(&points);
        if series.dashed {
            dashed_path(&mut list, path, 3.0, color);
        } else {
            stroke_path(&mut list, path, 3.0, color);
        }
    }

    // Surface, incoming light and mirror direction (from the core's terms).
    stroke_path(
        &mut list,
        Path::polyline(&[o - Vec2::X * (r + 14.0), o + Vec2::X * (r + 14.0)]),
        2.5,
        INK,
    );
    let terms = lobe_terms(params.incidence_deg, Reflection::Phong, 1.0, 0.0);
    let l = canvas_dir(terms.to_light.truncate());
    let rr = canvas_dir(terms.reflected.truncate());
    vector_arrow(&mut list, o + l * r * 1.0, o, Vector::L.color());
    text(
        &mut list,
        "L",
        FontStyle::MathItalic,
        SMALL_SIZE * 1.25,
        Vector::L.color(),
        o + l * r * 0.92 + l.perp() * SMALL_SIZE * 1.1 * l.x.signum(),
        Anchor::Center,
    );
    dashed_path(
        &mut list,
        Path::polyline(&[o, o + rr * r]),
        2.0,
        Vector::R.color(),
    );
    text(
        &mut list,
        "R",
        FontStyle::MathItalic,
        SMALL_SIZE * 1.25,
        Vector::R.color(),
        o + rr * (r + SMALL_SIZE * 0.9),
        Anchor::Center,
    );

    // Ring values under the surface, on the right.
    for k in [2, 4] {
        let t = k as f32 * 0.25;
        text(
            &mut list,
            &format_number(t, 2),
            FontStyle::Sans,
            SMALL_SIZE * 0.95,
            MUTED,
            o + Vec2::new(r * t, SMALL_SIZE * 1.15),
            Anchor::BaselineCenter,
        );
    }

    // Legend: a grid of entries under the plot.
    let entries = legend_entries(params);
    let (columns, cell) = legend_columns(params, size.x);
    let used = columns.min(entries.len()) as f32 * cell - SMALL_SIZE * 1.2;
    let left = size.x * 0.5 - used * 0.5;
    let top = o.y + SMALL_SIZE * 2.3;
    for (k, (label, color, dashed)) in entries.iter().enumerate() {
        let x = left + (k % columns) as f32 * cell;
        let y = top + (k / columns) as f32 * SMALL_SIZE * 1.5 + SMALL_SIZE * 0.5;
        let sample = Path::polyline(&[Vec2::new(x, y), Vec2::new(x + LEGEND_LINE, y)]);
        if *dashed {
            dashed_path(&mut list, sample, 3.0, *color);
        } else {
            stroke_path(&mut list, sample, 3.0, *color);
        }
        text(
            &mut list,
            label,
            FontStyle::Sans,
            SMALL_SIZE,
            INK,
            Vec2::new(x + LEGEND_LINE + 8.0, y),
            Anchor::CenterLeft,
        );
    }
    list
}

/// Parameters of [`reflection_types`].
#[derive(Clone, Debug, PartialEq)]
pub struct ReflectionTypesParams {
    /// Angle between the incoming light and the normal, in degrees.
    pub incidence_deg: f32,
    /// The Phong exponent of the glossy lobe.
    pub glossy_shininess: f32,
    /// Background colour; `None` is transparent.
    pub background: Option<Color>,
}

impl Default for ReflectionTypesParams {
    fn default() -> Self {
        Self {
            incidence_deg: 45.0,
            glossy_shininess: 12.0,
            background: Some(Color::WHITE),
        }
    }
}

/// The three reflection types side by side: diffuse (the same radiance in every
/// direction: the core's `kd·(N·L)` for each V), mirror (the single direction R of the
/// core) and glossy (the core's Phong lobe). Each response is drawn relative to its own
/// peak, so all three fill their panel.
pub fn reflection_types(params: &ReflectionTypesParams, size: Vec2) -> DisplayList {
    let mut list = DisplayList::new(size, params.background);
    let w = size.x / 3.0;
    let below = CAPTION_SIZE * 2.6;
    let radius = (w * 0.5 - 14.0).min(size.y - below - 24.0).max(1.0);
    let baseline = (size.y - radius - below) * 0.5 + radius + 6.0;
    let caption_y = baseline + CAPTION_SIZE * 2.0;
    let i = params.incidence_deg;
    for (k, name) in ["Diffuse", "Mirror", "Glossy"].into_iter().enumerate() {
        let o = Vec2::new(w * (k as f32 + 0.5), baseline);
        let frame = Frame {
            origin: o,
            scale: radius,
        };
        // Material side.
        fill_path(
            &mut list,
            Path::polygon(&[
                Vec2::new(o.x - w * 0.46, o.y),
                Vec2::new(o.x + w * 0.46, o.y),
                Vec2::new(o.x + w * 0.46, o.y + CAPTION_SIZE * 0.8),
                Vec2::new(o.x - w * 0.46, o.y + CAPTION_SIZE * 0.8),
            ]),
            MATTER,
        );
        stroke_path(
            &mut list,
            Path::polyline(&[o - Vec2::X * w * 0.46, o + Vec2::X * w * 0.46]),
            2.5,
            INK,
        );
        let terms = lobe_terms(i, Reflection::Phong, params.glossy_shininess, 0.0);
        let l = canvas_dir(terms.to_light.truncate());
        dashed_path(
            &mut list,
            Path::polyline(&[o, o - Vec2::Y * radius * 1.02]),
            1.5,
            Vector::N.color(),
        );
        match k {
            0 => {
                let value = |phi: f32| lobe_terms(i, Reflection::Phong, 1.0, phi).diffuse.x;
                let peak = value(0.0).max(1e-6);
                let mut outline = Path::new();
                for (j, phi) in lobe_angles().enumerate() {
                    let p = frame.to_canvas(outgoing(phi).truncate() * (value(phi) / peak));
                    if j == 0 {
                        outline.move_to(p);
                    } else {
                        outline.line_to(p);
                    }
                }
                outline.close();
                list.push(Shape::Path(PathShape {
                    path: outline,
                    fill: Some(MATTER.with_alpha(150)),
                    stroke: Some(Stroke::new(1.5, MUTED)),
                }));
                let incoming = -i.to_radians();
                for j in -3..=3 {
                    let phi = (j as f32 * 25.0).to_radians();
                    if (phi - incoming).abs() < 14f32.to_radians() {
                        continue;
                    }
                    let p = frame.to_canvas(outgoing(phi).truncate() * (value(phi) / peak));
                    vector_arrow(&mut list, o, o + (p - o) * 0.92, INK);
                }
            }
            1 => {
                let rr = canvas_dir(terms.reflected.truncate());
                vector_arrow(&mut list, o, o + rr * radius, Vector::R.color());
            }
            _ => {
                let value = |phi: f32| {
                    lobe_terms(i, Reflection::Phong, params.glossy_shininess, phi)
                        .specular
                        .x
                };
                let peak = value(i.to_radians()).max(1e-6);
                let points: Vec<Vec2> = lobe_angles()
                    .map(|phi| frame.to_canvas(outgoing(phi).truncate() * (value(phi) / peak)))
                    .collect();
                list.push(Shape::Path(PathShape {
                    path: Path::polygon(&points),
                    fill: Some(Vector::R.color().with_alpha(40)),
                    stroke: Some(Stroke::new(2.0, Vector::R.color())),
                }));
                for j in -1..=1 {
                    let phi = (i + j as f32 * 13.0).to_radians();
                    let p = frame.to_canvas(outgoing(phi).truncate() * (value(phi) / peak));
                    if (p - o).length() > 12.0 {
                        vector_arrow(&mut list, o, o + (p - o) * 0.95, Vector::R.color());
                    }
                }
            }
        }
        vector_arrow(&mut list, o + l * radius * 0.95, o, Vector::L.color());
        text(
            &mut list,
            name,
            FontStyle::Sans,
            CAPTION_SIZE,
            INK,
            Vec2::new(o.x, caption_y),
            Anchor::BaselineCenter,
        );
    }
    list
}
