//! The explanation panels: the probe's equation with the core's numbers, and the polar
//! plot of the reflection lobe at the probe's angle of incidence.
//!
//! Every term shown is a field of a [`ProbeReadout`] (from `Lowered::probes`), and so is
//! every dot product, attenuation and spot factor; the few scalars printed besides (the
//! highlight `(R·V)^n`, the toon band, two-tone's test) are the core's own expressions on
//! those values, and the tests check that the factors multiply to the core's terms. The
//! lobe is [`crate::explain::reflection_lobes`].

use eframe::egui::{self, Color32, Sense, Stroke, Vec2, vec2};
use glam::Vec3;

use crate::Figure;
use crate::explain::{LobeParams, LobeSeries, reflection_lobes};
use crate::lighting::{Illumination, Light, LightKind, LightTerms, Material, Reflection, to_rgb8};
use crate::shading::ProbeReadout;

/// An egui colour from a display colour.
pub fn color32(c: crate::display::Color) -> Color32 {
    Color32::from_rgba_unmultiplied(c.r, c.g, c.b, c.a)
}

/// An egui colour showing a linear value the way the figures write it (`round(255·c)`).
pub fn swatch_color(c: Vec3) -> Color32 {
    let [r, g, b] = to_rgb8(c);
    Color32::from_rgb(r, g, b)
}

/// Formats a number as the readout shows it.
pub fn num(v: f32) -> String {
    format!("{v:.3}")
}

fn angle_deg(a: Vec3, b: Vec3) -> f32 {
    a.dot(b).clamp(-1.0, 1.0).acos().to_degrees()
}

fn swatch(ui: &mut egui::Ui, color: Vec3, label: &str) -> egui::Response {
    let (rect, response) = ui.allocate_exact_size(vec2(28.0, 18.0), Sense::hover());
    ui.painter().rect_filled(rect, 2.0, swatch_color(color));
    ui.painter().rect_stroke(
        rect,
        2.0,
        Stroke::new(1.0, Color32::GRAY),
        egui::StrokeKind::Inside,
    );
    response.on_hover_text(label)
}

/// A light's name as the readout and the menus write it: `light 2 (spot)`.
pub fn light_name(light: &Light, i: usize) -> String {
    let kind = match light.kind {
        LightKind::Ambient => "ambient",
        LightKind::Directional { .. } => "directional",
        LightKind::Point { .. } => "point",
        LightKind::Spot { .. } => "spot",
    };
    format!("light {} ({kind})", i + 1)
}

/// The equation the readout's numbers fill in, with every factor it multiplies: the
/// equation, then what its named factors stand for.
pub fn equation(illumination: Illumination) -> [String; 2] {
    match illumination {
        Illumination::Phong(reflection) => {
            let closeness = match reflection {
                Reflection::Phong => "R·V",
                Reflection::BlinnPhong => "N·H",
            };
            [
                "I = Σ over lights [ ka·La + kd·Ld·f_d + ks·Ls·f_s ]".to_owned(),
                format!(
                    "f_d = (N·L)·att·spot,  f_s = ({closeness})^n·att·spot; both 0 where N·L <= 0"
                ),
            ]
        }
        Illumination::ToonBands { levels } => [
            "I = Σ over lights [ ka·La + kd·Ld·f_d ]".to_owned(),
            format!("f_d = band·att·spot,  band = ceil((N·L)·{levels})/{levels}"),
        ],
        Illumination::ToonTwoTone { threshold, .. } => [
            "colour = lit if some light passes, else unlit".to_owned(),
            format!(
                "a light passes where N·L > {} and att·spot > 0",
                num(threshold)
            ),
        ],
    }
}

/// The toon band `⌈max(N·L, 0)·k⌉/k` the core multiplies the diffuse term by.
pub fn band(n_dot_l: f32, levels: u32) -> f32 {
    let levels = levels.max(1) as f32;
    (n_dot_l.max(0.0) * levels).ceil() / levels
}

/// Whether a light passes two-tone shading's test at a point (the core's rule: a
/// directed light with `N·L` above the threshold that reaches the point).
pub fn passes_two_tone(light: &Light, t: &LightTerms, threshold: f32) -> bool {
    !matches!(light.kind, LightKind::Ambient)
        && t.n_dot_l > threshold
        && t.attenuation * t.spot > 0.0
}

fn triple(v: Vec3) -> String {
    format!("({}, {}, {})", num(v.x), num(v.y), num(v.z))
}

/// A grid of named rows of R, G, B values.
fn channel_grid(ui: &mut egui::Ui, id: impl egui::AsIdSalt, rows: &[(String, Vec3)]) {
    egui::Grid::new(id)
        .num_columns(4)
        .striped(true)
        .spacing(vec2(10.0, 2.0))
        .show(ui, |ui| {
            ui.label("");
            for channel in ["R", "G", "B"] {
                ui.weak(channel);
            }
            ui.end_row();
            for (name, value) in rows {
                ui.label(name);
                for c in 0..3 {
                    ui.monospace(num(value[c]));
                }
                ui.end_row();
            }
        });
}

/// The probe readout: the equation with every factor, the material, then per light its
/// scalar factors (named once) and the R, G, B of its terms, then the sum, the colour and
/// the colour the pixel shows. `arrows` is the light whose L, R and H the probe draws.
/// Every number is a field of the core's [`ProbeReadout`] or a product it multiplies.
pub fn readout(ui: &mut egui::Ui, figure: &Figure, readout: &ProbeReadout, arrows: Option<usize>) {
    let e = &readout.explanation;
    let Some(object) = figure.objects.get(readout.object) else {
        return;
    };
    let m = object.material;
    let [law, factors] = equation(object.illumination);
    ui.label(egui::RichText::new(law).strong());
    ui.label(factors);
    let n = e.point.normal;
    let v = e.point.to_viewer;
    ui.label(format!(
        "N = {}   V = {}  (eye space)",
        triple(n),
        triple(v)
    ));
    let two_tone = match object.illumination {
        Illumination::ToonTwoTone {
            threshold,
            lit,
            unlit,
        } => Some((threshold, lit, unlit)),
        _ => None,
    };
    if two_tone.is_none() {
        ui.add_space(4.0);
        ui.strong(format!("Material of object {}", readout.object + 1));
        let mut rows = vec![("ka".to_owned(), m.ambient), ("kd".to_owned(), m.diffuse)];
        if matches!(object.illumination, Illumination::Phong(_)) {
            rows.push(("ks".to_owned(), m.specular));
        }
        channel_grid(ui, "probe-material", &rows);
        if matches!(object.illumination, Illumination::Phong(_)) {
            ui.label(format!("n = {:.1}", m.shininess));
        }
    }
    for (i, (light, t)) in figure.lights.iter().zip(&e.lights).enumerate() {
        ui.separator();
        light_block(ui, i, light, t, object, arrows == Some(i), (n, v));
    }
    ui.separator();
    match two_tone {
        Some((threshold, lit, unlit)) => {
            let passing: Vec<String> = figure
                .lights
                .iter()
                .zip(&e.lights)
                .enumerate()
                .filter(|(_, (l, t))| passes_two_tone(l, t, threshold))
                .map(|(i, _)| (i + 1).to_string())
                .collect();
            let verdict = if passing.is_empty() {
                "no light passes: the unlit colour".to_owned()
            } else {
                format!("light {} passes: the lit colour", passing.join(", "))
            };
            ui.label(verdict);
            let chosen = if passing.is_empty() { unlit } else { lit };
            totals(
                ui,
                &[("colour", chosen), ("pixel shows", readout.displayed)],
            );
        }
        None => {
            egui::Grid::new("probe-sum").num_columns(4).show(ui, |ui| {
                ui.label("Σ before clamping");
                for c in 0..3 {
                    ui.monospace(num(e.unclamped[c]));
                }
                ui.end_row();
            });
            totals(
                ui,
                &[
                    ("colour = clamp(Σ, 0, 1)", e.color),
                    ("pixel shows", readout.displayed),
                ],
            );
        }
    }
    let [r, g, b] = to_rgb8(readout.displayed);
    ui.label(format!("pixel rgb8 = ({r}, {g}, {b})"));
    if readout.displayed != e.color {
        ui.label(
            "Gouraud shading: the pixel shows the vertex colours interpolated, not the model \
             evaluated here — that difference is what per-pixel (Phong) shading removes.",
        );
    }
}

fn totals(ui: &mut egui::Ui, rows: &[(&str, Vec3)]) {
    egui::Grid::new(("probe-totals", rows.len()))
        .num_columns(5)
        .show(ui, |ui| {
            for (name, c) in rows {
                ui.label(*name);
                for k in 0..3 {
                    ui.monospace(num(c[k]));
                }
                let [r, g, b] = to_rgb8(*c);
                swatch(ui, *c, &format!("rgb8 {r} {g} {b}"));
                ui.end_row();
            }
        });
}

/// Compare mode's summary: for the flat, Gouraud and Phong panels, the colour the pixel
/// at the probe shows and the model's colour at that point, side by side.
pub fn compare_readouts(ui: &mut egui::Ui, readouts: &[Option<&ProbeReadout>]) {
    let rgb = |ui: &mut egui::Ui, c: Vec3, tip: &str| {
        let [r, g, b] = to_rgb8(c);
        ui.horizontal(|ui| {
            swatch(ui, c, tip);
            ui.monospace(format!("{r:>3} {g:>3} {b:>3}"));
        });
    };
    egui::Grid::new("compare-readouts")
        .num_columns(3)
        .striped(true)
        .show(ui, |ui| {
            ui.label("rgb8");
            ui.label("pixel shows");
            ui.label("model here");
            ui.end_row();
            for (readout, name) in readouts.iter().zip(COMPARE_NAMES) {
                ui.strong(name);
                match readout {
                    Some(r) => {
                        rgb(ui, r.displayed, "the pixel's colour");
                        rgb(ui, r.explanation.color, "the model evaluated for this mode");
                    }
                    None => {
                        ui.label("missed");
                        ui.label("");
                    }
                }
                ui.end_row();
            }
        });
    ui.label(
        "Flat evaluates the model at the face centre with the face normal; Gouraud \
         interpolates vertex colours; Phong evaluates at this pixel. The equation below is \
         the Phong panel's.",
    );
}

/// The names of compare mode's panels, in order.
pub const COMPARE_NAMES: [&str; 3] = ["Flat", "Gouraud", "Phong"];

fn light_block(
    ui: &mut egui::Ui,
    i: usize,
    light: &Light,
    t: &LightTerms,
    object: &crate::Object,
    arrows: bool,
    (n, v): (Vec3, Vec3),
) {
    let (m, illumination) = (&object.material, object.illumination);
    let name = light_name(light, i);
    ui.horizontal(|ui| {
        ui.strong(format!("{}{}", name[..1].to_uppercase(), &name[1..]));
        if arrows {
            ui.weak("— the probe's L, R, H");
        }
    });
    if matches!(light.kind, LightKind::Ambient) {
        if !matches!(illumination, Illumination::ToonTwoTone { .. }) {
            channel_grid(
                ui,
                ("probe-light", i),
                &[
                    ("Ia".to_owned(), light.ambient),
                    ("ka·Ia".to_owned(), t.ambient),
                ],
            );
        } else {
            ui.label("Ambient light takes no part in two-tone shading.");
        }
        return;
    }
    ui.label(format!(
        "angles (N, L) {:.1}°   (R, V) {:.1}°   (N, H) {:.1}°",
        angle_deg(n, t.to_light),
        angle_deg(t.reflected, v),
        angle_deg(n, t.halfway)
    ));
    ui.label(format!(
        "N·L = {}   att = {}   spot = {}",
        num(t.n_dot_l),
        num(t.attenuation),
        num(t.spot)
    ));
    // The products exactly as the core forms them: `(N·L)·(att·spot)`.
    let falloff = t.attenuation * t.spot;
    let reaches = t.n_dot_l > 0.0 && falloff > 0.0;
    match illumination {
        Illumination::Phong(reflection) => {
            let (closeness_name, closeness) = match reflection {
                Reflection::Phong => ("R·V", t.r_dot_v),
                Reflection::BlinnPhong => ("N·H", t.n_dot_h),
            };
            let highlight = closeness.max(0.0).powf(m.shininess);
            ui.label(format!(
                "({closeness_name})^n = {}^{:.1} = {}",
                num(closeness.max(0.0)),
                m.shininess,
                num(highlight),
            ));
            if reaches {
                ui.label(format!(
                    "f_d = (N·L)·att·spot = {}",
                    num(t.n_dot_l * falloff)
                ));
                ui.label(format!(
                    "f_s = ({closeness_name})^n·att·spot = {}",
                    num(highlight * falloff)
                ));
            } else {
                unlit_note(ui, t);
            }
            channel_grid(
                ui,
                ("probe-light", i),
                &[
                    ("La".to_owned(), light.ambient),
                    ("ka·La".to_owned(), t.ambient),
                    ("Ld".to_owned(), light.diffuse),
                    ("kd·Ld·f_d".to_owned(), t.diffuse),
                    ("Ls".to_owned(), light.specular),
                    ("ks·Ls·f_s".to_owned(), t.specular),
                    ("sum".to_owned(), t.total()),
                ],
            );
        }
        Illumination::ToonBands { levels } => {
            let b = band(t.n_dot_l, levels);
            ui.label(format!(
                "band = ceil({}·{levels})/{levels} = {}",
                num(t.n_dot_l.max(0.0)),
                num(b),
            ));
            ui.label(format!("f_d = band·att·spot = {}", num(b * falloff)));
            channel_grid(
                ui,
                ("probe-light", i),
                &[
                    ("La".to_owned(), light.ambient),
                    ("ka·La".to_owned(), t.ambient),
                    ("Ld".to_owned(), light.diffuse),
                    ("kd·Ld·f_d".to_owned(), t.diffuse),
                    ("sum".to_owned(), t.total()),
                ],
            );
        }
        Illumination::ToonTwoTone { threshold, .. } => {
            let passes = passes_two_tone(light, t, threshold);
            let comparison = if t.n_dot_l > threshold { ">" } else { "<=" };
            ui.label(format!(
                "N·L = {} {comparison} {},  att·spot = {}:  {}",
                num(t.n_dot_l),
                num(threshold),
                num(falloff),
                if passes { "passes" } else { "does not pass" }
            ));
        }
    }
}

fn unlit_note(ui: &mut egui::Ui, t: &LightTerms) {
    if t.n_dot_l <= 0.0 {
        ui.weak("f_d = f_s = 0: N·L <= 0, the light is behind the surface here.");
    } else if t.spot == 0.0 {
        ui.weak("f_d = f_s = 0: outside the spot's cone (spot = 0).");
    } else {
        ui.weak("f_d = f_s = 0: the attenuation is 0 here.");
    }
}

/// The lobe panel's picture, redrawn only when what it shows changes.
#[derive(Default)]
pub struct LobeView {
    key: Option<(f32, f32, u32)>,
    texture: Option<egui::TextureHandle>,
}

/// Canvas size of the lobe plot (the lecture figure's proportions).
const LOBE_CANVAS: Vec2 = vec2(600.0, 420.0);

/// The lobe panel: [`crate::explain::reflection_lobes`] for the probed material's exponent
/// (Phong solid, Blinn-Phong dashed, and the diffuse half-disc) at the probe's angle of
/// incidence, drawn by [`crate::backend::png`] like every figure.
pub fn lobe(ui: &mut egui::Ui, view: &mut LobeView, material: &Material, incidence_deg: f32) {
    let width = ui.available_width().clamp(200.0, 420.0);
    let ppp = ui.ctx().pixels_per_point();
    let scale = width / LOBE_CANVAS.x * ppp;
    let key = (incidence_deg, material.shininess, (scale * 1000.0) as u32);
    if view.key != Some(key) {
        let params = LobeParams {
            incidence_deg,
            series: vec![
                LobeSeries::phong(material.shininess),
                LobeSeries::blinn_phong(material.shininess),
            ],
            diffuse: true,
            background: Some(crate::display::Color::WHITE),
        };
        let list = reflection_lobes(&params, glam::Vec2::new(LOBE_CANVAS.x, LOBE_CANVAS.y));
        if let Some(pixmap) = crate::backend::png::render(&list, scale) {
            let size = [pixmap.width() as usize, pixmap.height() as usize];
            let image = egui::ColorImage::from_rgba_premultiplied(size, pixmap.data());
            match &mut view.texture {
                Some(texture) => texture.set(image, egui::TextureOptions::NEAREST),
                None => {
                    view.texture = Some(ui.ctx().load_texture(
                        "shadelab-lobe",
                        image,
                        egui::TextureOptions::NEAREST,
                    ));
                }
            }
            view.key = Some(key);
        }
    }
    if let Some(texture) = &view.texture {
        let size = texture.size_vec2() / ppp;
        ui.add(egui::Image::new((texture.id(), size)).alt_text(format!(
            "Reflection lobes at incidence {incidence_deg:.1}° for n = {:.1}",
            material.shininess
        )));
    }
}
