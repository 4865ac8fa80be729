//! The explanation panels: the probe's equation with the core's numbers, and the polar
//! plot of the reflection lobe at the probe's angle of incidence.
//!
//! Every number shown is a field of a [`ProbeReadout`] (from `Lowered::probes`) or of
//! [`light_terms`]; nothing here evaluates the lighting model itself.

use eframe::egui::{self, Color32, Pos2, Sense, Stroke, Vec2, pos2, vec2};
use glam::Vec3;

use crate::Figure;
use crate::figure::Vector;
use crate::lighting::{
    Illumination, Light, LightKind, LightTerms, Material, Reflection, SurfacePoint, light_terms,
    to_rgb8,
};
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
                let diffuse = match illumination {
                    Illumination::ToonBands { .. } => {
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

/// The lobe panel: specular reflection intensity `ks·(R·V)^n` (Phong) and `ks·(N·H)^n`
/// (Blinn-Phong) for every viewing direction in the plane of N and L, at the probe's angle
/// of incidence, computed with [`light_terms`] for the probed material.
pub fn lobe(ui: &mut egui::Ui, material: &Material, incidence_deg: f32) {
    let size = vec2(ui.available_width().min(340.0), 190.0);
    let (rect, response) = ui.allocate_exact_size(size, Sense::hover());
    response
        .widget_info(|| egui::WidgetInfo::labeled(egui::Role::Image, true, "Reflection lobe plot"));
    let painter = ui.painter_at(rect);
    painter.rect_filled(rect, 4.0, Color32::from_gray(250));
    let origin = pos2(rect.center().x, rect.bottom() - 14.0);
    let radius = (rect.height() - 30.0).min(rect.width() * 0.5 - 10.0);
    painter.line_segment(
        [
            pos2(rect.left() + 6.0, origin.y),
            pos2(rect.right() - 6.0, origin.y),
        ],
        Stroke::new(1.0, Color32::DARK_GRAY),
    );
    let theta = incidence_deg.to_radians();
    let to_light = Vec3::new(-theta.sin(), theta.cos(), 0.0);
    let white = Material {
        ambient: Vec3::ZERO,
        diffuse: Vec3::ZERO,
        specular: Vec3::ONE,
        shininess: material.shininess,
    };
    let light = Light::directional(-to_light).with_colors(Vec3::ZERO, Vec3::ONE, Vec3::ONE);
    let screen = |dir: Vec3, r: f32| origin + Vec2::new(dir.x, -dir.y) * (r * radius);
    let curves = [
        (Reflection::Phong, Color32::from_gray(0x22), "Phong (R·V)^n"),
        (
            Reflection::BlinnPhong,
            color32(Vector::H.color()),
            "Blinn-Phong (N·H)^n",
        ),
    ];
    for (reflection, color, _) in curves {
        let points: Vec<Pos2> = (0..=180)
            .map(|step| {
                let phi = (step as f32 - 90.0).to_radians();
                let view = Vec3::new(phi.sin(), phi.cos(), 0.0);
                let point = SurfacePoint {
                    position: Vec3::ZERO,
                    normal: Vec3::Y,
                    to_viewer: view,
                };
                let terms = light_terms(&light, &white, Illumination::Phong(reflection), &point);
                screen(view, terms.specular.x)
            })
            .collect();
        painter.add(egui::Shape::line(points, Stroke::new(2.0, color)));
    }
    let arrow = |dir: Vec3, vector: Vector| {
        let tip = screen(dir, 1.0);
        painter.arrow(
            origin,
            tip - origin,
            Stroke::new(1.5, color32(vector.color())),
        );
        painter.text(
            tip,
            egui::Align2::CENTER_BOTTOM,
            vector.letter(),
            egui::FontId::proportional(13.0),
            color32(vector.color()),
        );
    };
    arrow(Vec3::Y, Vector::N);
    arrow(to_light, Vector::L);
    arrow(Vec3::new(-to_light.x, to_light.y, 0.0), Vector::R);
    let mut y = rect.top() + 6.0;
    for (_, color, name) in curves {
        painter.text(
            pos2(rect.left() + 8.0, y),
            egui::Align2::LEFT_TOP,
            name,
            egui::FontId::proportional(12.0),
            color,
        );
        y += 15.0;
    }
    painter.text(
        pos2(rect.right() - 8.0, rect.top() + 6.0),
        egui::Align2::RIGHT_TOP,
        format!(
            "incidence {incidence_deg:.1}°, n = {:.1}",
            material.shininess
        ),
        egui::FontId::proportional(12.0),
        Color32::DARK_GRAY,
    );
}
