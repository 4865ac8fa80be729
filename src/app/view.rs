//! The central view: the rendered panels, light handles, and the input that orbits,
//! zooms, moves lights and places the probe.

use eframe::egui::{self, Color32, Pos2, Rect, Sense, Stroke, pos2, vec2};
use glam::Vec2;

use super::{Drag, ShadelabApp, edit, explain};

/// Radius of a light handle in points.
const HANDLE_RADIUS: f32 = 8.0;
/// Gap between compare panels in points.
const GAP: f32 = 8.0;

impl ShadelabApp {
    pub(super) fn view(&mut self, ui: &mut egui::Ui) {
        let ctx = ui.ctx().clone();
        let area = ui.available_rect_before_wrap();
        let documents = self.documents();
        let count = documents.len() as f32;
        let canvas = egui::vec2(self.doc.canvas.width as f32, self.doc.canvas.height as f32);
        let cell = vec2((area.width() - GAP * (count - 1.0)) / count, area.height());
        let fit = (cell.x / canvas.x).min(cell.y / canvas.y).clamp(0.05, 1.0);
        let ppp = ctx.pixels_per_point();
        let scale = fit * ppp;
        let base_dir = self.base_dir();
        let Some(renderer) = &mut self.renderer else {
            return;
        };
        let wanted = (documents, scale);
        if self.requested.as_ref() != Some(&wanted) {
            renderer.request(wanted.0.clone(), &base_dir, scale);
            self.requested = Some(wanted);
        }
        renderer.poll(&ctx);

        let response = ui.allocate_rect(area, Sense::click_and_drag());
        response.widget_info(|| egui::WidgetInfo::labeled(egui::Role::Canvas, true, "Scene view"));
        let painter = ui.painter_at(area);
        let Some(renderer) = &self.renderer else {
            return;
        };
        let error = renderer.error().map(str::to_owned);
        let Some(frame) = renderer.frame() else {
            painter.text(
                area.center(),
                egui::Align2::CENTER_CENTER,
                error.unwrap_or_else(|| "Rendering…".to_owned()),
                egui::FontId::proportional(15.0),
                Color32::DARK_RED,
            );
            return;
        };
        let Ok(panels) = &frame.panels else { return };
        let mut rects = Vec::new();
        let total = panels
            .iter()
            .map(|p| p.image.size[0] as f32 / ppp)
            .sum::<f32>()
            + GAP * (panels.len() as f32 - 1.0);
        let mut x = area.center().x - total * 0.5;
        for (i, panel) in panels.iter().enumerate() {
            let size = vec2(panel.image.size[0] as f32, panel.image.size[1] as f32) / ppp;
            let rect = Rect::from_min_size(
                pos2(x.round(), (area.center().y - size.y * 0.5).round()),
                size,
            );
            x += size.x + GAP;
            if let Some(texture) = renderer.texture(i) {
                painter.image(
                    texture.id(),
                    rect,
                    Rect::from_min_max(pos2(0.0, 0.0), pos2(1.0, 1.0)),
                    Color32::WHITE,
                );
            }
            painter.rect_stroke(
                rect,
                0.0,
                Stroke::new(1.0, Color32::from_gray(200)),
                egui::StrokeKind::Outside,
            );
            rects.push(rect);
        }
        let units = |rect: &Rect, figure: &crate::Figure| rect.width() / figure.size.x;
        let mut handles = Vec::new();
        for (rect, panel) in rects.iter().zip(panels.iter()) {
            let per_unit = units(rect, &panel.figure);
            for (i, light) in self.doc.lights.iter().enumerate() {
                let Some(world) = edit::light_handle(light, &self.doc.camera) else {
                    continue;
                };
                let Some(screen) = panel.figure.world_to_screen(world.as_vec3()) else {
                    continue;
                };
                let at = rect.min + egui::vec2(screen.x, screen.y) * per_unit;
                if !rect.contains(at) {
                    continue;
                }
                let colour = explain::color32(crate::figure::Vector::L.color());
                let active = self.drag == Some(Drag::Light(i));
                painter.circle(
                    at,
                    HANDLE_RADIUS,
                    colour,
                    Stroke::new(if active { 3.0 } else { 1.5 }, Color32::from_gray(40)),
                );
                painter.text(
                    at + vec2(HANDLE_RADIUS + 2.0, -HANDLE_RADIUS),
                    egui::Align2::LEFT_BOTTOM,
                    format!("light {}", i + 1),
                    egui::FontId::proportional(12.0),
                    Color32::from_gray(40),
                );
                handles.push((i, at));
            }
        }
        if let Some(message) = error {
            painter.text(
                area.left_top() + vec2(8.0, 8.0),
                egui::Align2::LEFT_TOP,
                message,
                egui::FontId::proportional(14.0),
                Color32::DARK_RED,
            );
        }
        let panel_under = |pos: Pos2| {
            rects.iter().position(|r| r.contains(pos)).map(|i| {
                (
                    i,
                    ((pos - rects[i].min) / units(&rects[i], &panels[i].figure)),
                )
            })
        };
        let figures: Vec<crate::Figure> = panels.iter().map(|p| p.figure.clone()).collect();
        let under = response.interact_pointer_pos().and_then(panel_under);
        self.layout = rects;

        if response.drag_started()
            && let Some(pos) = ui
                .input(|i| i.pointer.press_origin())
                .or(response.interact_pointer_pos())
        {
            let near = handles
                .iter()
                .filter(|(_, at)| at.distance(pos) <= HANDLE_RADIUS + 4.0)
                .min_by(|a, b| a.1.distance(pos).total_cmp(&b.1.distance(pos)));
            self.drag = Some(near.map_or(Drag::Orbit, |&(i, _)| Drag::Light(i)));
        }
        if response.dragged() {
            match self.drag {
                Some(Drag::Orbit) => {
                    let delta = response.drag_delta();
                    edit::orbit(
                        &mut self.doc.camera,
                        -f64::from(delta.x) * 0.01,
                        f64::from(delta.y) * 0.01,
                    );
                }
                Some(Drag::Light(i)) => {
                    if let (Some((panel, at)), Some(light)) = (under, self.doc.lights.get_mut(i)) {
                        let camera = self.doc.camera.clone();
                        edit::drag_light(light, &figures[panel], &camera, Vec2::new(at.x, at.y));
                    }
                }
                None => {}
            }
        }
        if response.drag_stopped() {
            self.drag = None;
        }
        if response.clicked()
            && let Some((_, at)) = under
        {
            edit::place_probe(&mut self.doc, Vec2::new(at.x, at.y));
        }
        if response.hovered() {
            let scroll = ui.input(|i| i.smooth_scroll_delta.y);
            if scroll != 0.0 {
                edit::zoom(&mut self.doc.camera, f64::from((-scroll * 0.003).exp()));
            }
        }
    }
}
