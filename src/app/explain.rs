//! The explanation panels: the probe's equation with the core's numbers, and the polar
//! plot of the reflection lobe at the probe's angle of incidence.
//!
//! Every number shown is a field of a [`ProbeReadout`] (from `Lowered::probes`); the lobe
//! is [`crate::explain::reflection_lobes`]. Nothing here evaluates the lighting model.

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

fn light_name(light: &Light, i: usize) -> String {
    let kind = match light.kind {
        LightKind::Ambient => "ambient",
        LightKind::Directional { .. } => "directional",
        LightKind::Point { .. } => "point",
        LightKind::Spot { .. } => "spot",
    };
    format!("Light {} ({kind})", i + 1)
}

/// The probe readout: vectors and angles, then per light and channel the terms of
/// `I = ka·La + kd·Ld·(N·L) + ks·Ls·(R·V)^n`, the sum, the clamped colour and the colour
/// the pixel shows, with swatches.
pub fn readout(ui: &mut egui::Ui, figure: &Figure, readout: &ProbeReadout, light: Option<usize>) {
    let e = &readout.explanation;
    let Some(object) = figure.objects.get(readout.object) else {
        return;
    };
    let m = object.material;
    ui.label(format!(
        "Probe at ({:.1}, {:.1}) on object {}",
        readout.screen.x,
        readout.screen.y,
        readout.object + 1
    ));
    let n = e.point.normal;
    let v = e.point.to_viewer;
    ui.label(format!(
        "N = ({}, {}, {})  V = ({}, {}, {})  (eye space)",
        num(n.x),
        num(n.y),
        num(n.z),
        num(v.x),
        num(v.y),
        num(v.z)
    ));
    if let Some(t) = light.and_then(|i| e.lights.get(i)) {
        ui.label(format!(
            "angle(N, L) = {:.1}°   angle(R, V) = {:.1}°   angle(N, H) = {:.1}°",
            angle_deg(n, t.to_light),
            angle_deg(t.reflected, v),
            angle_deg(n, t.halfway)
        ));
    }
    let specular_name = match object.illumination {
        Illumination::Phong(Reflection::BlinnPhong) => "N·H",
        _ => "R·V",
    };
    let equation = match object.illumination {
        Illumination::Phong(_) => format!("I = ka·La + kd·Ld·(N·L) + ks·Ls·({specular_name})^n"),
        Illumination::ToonBands { levels } => {
            format!("I = ka·La + kd·Ld·ceil((N·L)·{levels})/{levels}")
        }
        Illumination::ToonTwoTone { threshold, .. } => {
            format!("I = N·L > {threshold:.2} for some light ? lit : unlit")
        }
    };
    ui.strong(equation);
    for (i, (light, t)) in figure.lights.iter().zip(&e.lights).enumerate() {
        light_block(ui, i, light, t, &m, object.illumination, specular_name);
    }
    ui.separator();
    egui::Grid::new("probe-totals")
        .num_columns(3)
        .show(ui, |ui| {
            let rows = [
                ("Σ before clamping", e.unclamped),
                ("colour (clamped)", e.color),
                ("pixel shows", readout.displayed),
            ];
            for (name, c) in rows {
                ui.label(name);
                ui.label(format!("{} {} {}", num(c.x), num(c.y), num(c.z)));
                let [r, g, b] = to_rgb8(c);
                swatch(ui, c, &format!("rgb8 {r} {g} {b}"));
                ui.end_row();
            }
        });
    let [r, g, b] = to_rgb8(readout.displayed);
    ui.label(format!("pixel rgb8 = ({r}, {g}, {b})"));
    if readout.displayed != e.color {
        ui.label(
            "Gouraud shading: the pixel shows the vertex colours interpolated, not the model \
             evaluated here — that difference is what per-pixel (Phong) shading removes.",
        );
    }
}

/// Compare mode's summary: for the flat, Gouraud and Phong panels, the colour the pixel
/// at the probe shows and the model's colour at that point, side by side.
pub fn compare_readouts(ui: &mut egui::Ui, panels: &[super::render::Panel]) {
    egui::Grid::new("compare-readouts")
        .num_columns(4)
        .striped(true)
        .show(ui, |ui| {
            ui.label("");
            ui.label("pixel shows");
            ui.label("model at the point");
            ui.label("N·L");
            ui.end_row();
            for (panel, name) in panels.iter().zip(["Flat", "Gouraud", "Phong"]) {
                ui.strong(name);
                match panel.probes.first().and_then(Option::as_ref) {
                    Some(r) => {
                        let [red, green, blue] = to_rgb8(r.displayed);
                        ui.horizontal(|ui| {
                            swatch(ui, r.displayed, "the pixel's colour");
                            ui.label(format!("({red}, {green}, {blue})"));
                        });
                        let [red, green, blue] = to_rgb8(r.explanation.color);
                        ui.horizontal(|ui| {
                            swatch(ui, r.explanation.color, "the model evaluated for this mode");
                            ui.label(format!("({red}, {green}, {blue})"));
                        });
                        let lit = r
                            .explanation
                            .lights
                            .iter()
                            .find(|t| t.to_light != Vec3::ZERO)
                            .map_or(String::new(), |t| num(t.n_dot_l));
                        ui.label(lit);
                    }
                    None => {
                        ui.label("missed");
                        ui.label("");
                        ui.label("");
                    }
                }
                ui.end_row();
            }
        });
    ui.label(
        "Flat evaluates the model at the face centre; Gouraud interpolates vertex colours; \
         Phong evaluates at this pixel. The equation below is the Phong panel's.",
    );
    ui.separator();
}

fn light_block(
    ui: &mut egui::Ui,
    i: usize,
    light: &Light,
    t: &LightTerms,
    m: &Material,
    illumination: Illumination,
    specular_name: &str,
) {
    ui.separator();
    ui.strong(light_name(light, i));
    if !matches!(light.kind, LightKind::Ambient) {
        let closeness = if specular_name == "N·H" {
            t.n_dot_h
        } else {
            t.r_dot_v
        };
        ui.label(format!(
            "N·L = {}   {specular_name} = {}   attenuation = {}   spot = {}",
            num(t.n_dot_l),
            num(closeness),
            num(t.attenuation),
            num(t.spot)
        ));
    }
    let falloff = t.attenuation * t.spot;
    let falloff_text = if falloff == 1.0 {
        String::new()
    } else {
        format!("·{}", num(falloff))
    };
    egui::Grid::new(("probe-light", i))
        .num_columns(5)
        .striped(true)
        .show(ui, |ui| {
            ui.label("");
            ui.label("ka·La");
            ui.label("diffuse");
            ui.label("specular");
            ui.label("sum");
            ui.end_row();
            let lit = t.n_dot_l > 0.0 && falloff > 0.0;
            for (c, channel) in ["R", "G", "B"].into_iter().enumerate() {
                ui.label(channel);
                ui.label(format!(
                    "{}·{} = {}",
                    num(m.ambient[c]),
                    num(light.ambient[c]),
                    num(t.ambient[c])
                ));
                let directed = !matches!(light.kind, LightKind::Ambient);
                let diffuse = match illumination {
                    Illumination::ToonBands { .. } if directed => {
                        format!(
                            "{}·{}·band = {}",
                            num(m.diffuse[c]),
                            num(light.diffuse[c]),
                            num(t.diffuse[c])
                        )
                    }
                    _ if lit => format!(
                        "{}·{}·{}{falloff_text} = {}",
                        num(m.diffuse[c]),
                        num(light.diffuse[c]),
                        num(t.n_dot_l),
                        num(t.diffuse[c])
                    ),
                    _ => num(t.diffuse[c]),
                };
                ui.label(diffuse);
                let closeness = if specular_name == "N·H" {
                    t.n_dot_h
                } else {
                    t.r_dot_v
                };
                let specular = if lit && matches!(illumination, Illumination::Phong(_)) {
                    format!(
                        "{}·{}·{}^{:.1}{falloff_text} = {}",
                        num(m.specular[c]),
                        num(light.specular[c]),
                        num(closeness.max(0.0)),
                        m.shininess,
                        num(t.specular[c])
                    )
                } else {
                    num(t.specular[c])
                };
                ui.label(specular);
                ui.label(num(t.total()[c]));
                ui.end_row();
            }
        });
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
