//! The central view: the rendered panels, light handles, and the input that orbits,
//! zooms, moves lights and places the probe.

use eframe::egui::{self, Color32, Pos2, Rect, Sense, Stroke, pos2, vec2};
use glam::Vec2;

use super::{Drag, ShadelabApp, edit, explain};

/// Radius of a light handle in points.
const HANDLE_RADIUS: f32 = 8.0;
/// Gap between compare panels in points.
const GAP: f32 = 8.0;
/// Resolution factor of the frames drawn while a drag is going on (a quarter of the
/// pixels), so that orbiting, moving a light or a slider keeps up with the pointer.
const PREVIEW: f32 = 0.5;

impl ShadelabApp {
    pub(super) fn view(&mut self, ui: &mut egui::Ui) {
        let ctx = ui.ctx().clone();
        let area = ui.available_rect_before_wrap();
        let documents = self.documents();
        let count = documents.len() as f32;
        let canvas = egui::vec2(self.doc.canvas.width as f32, self.doc.canvas.height as f32);
        let fit_in = |cell: egui::Vec2| (cell.x / canvas.x).min(cell.y / canvas.y);
        let gaps = GAP * (count - 1.0);
        let in_row = fit_in(vec2((area.width() - gaps) / count, area.height()));
        let in_column = fit_in(vec2(area.width(), (area.height() - gaps) / count));
        let column = in_column > in_row;
        let fit = in_row.max(in_column).clamp(0.05, 1.0);
        let ppp = ctx.pixels_per_point();
        let preview = self.drag.is_some() || ctx.dragged_id().is_some();
        let scale = fit * ppp * if preview { PREVIEW } else { 1.0 };
        let base_dir = self.base_dir();
        let Some(renderer) = &mut self.renderer else {
            return;
        };
        let wanted = (documents, scale, base_dir, self.files.clone());
        if self.requested.as_ref() != Some(&wanted) {
            renderer.request(wanted.0.clone(), &wanted.2, &wanted.3, scale, preview);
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
        // Shown at the current fit: 1:1 for full frames, stretched for previews. Sizes
        // are whole pixels, as `backend::png::render` rounds them.
        let sizes: Vec<egui::Vec2> = panels
            .iter()
            .map(|p| (vec2(p.figure.size.x, p.figure.size.y) * fit * ppp).round() / ppp)
            .collect();
        let along = |v: egui::Vec2| if column { v.y } else { v.x };
        let total = sizes.iter().map(|&v| along(v)).sum::<f32>() + GAP * (sizes.len() as f32 - 1.0);
        let mut offset = -total * 0.5;
        for (i, &size) in sizes.iter().enumerate() {
            let centre = if column {
                pos2(area.center().x, area.center().y + offset + size.y * 0.5)
            } else {
                pos2(area.center().x + offset + size.x * 0.5, area.center().y)
            };
            let min = centre - size * 0.5;
            let rect = Rect::from_min_size(pos2(min.x.round(), min.y.round()), size);
            offset += along(size) + GAP;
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
                    at + vec2(0.0, HANDLE_RADIUS + 2.0),
                    egui::Align2::CENTER_TOP,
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
