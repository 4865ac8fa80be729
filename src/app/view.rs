//! The central view: the rendered sheet (or compare mode's three panels) as large as the
//! space allows, light handles, and the input that orbits, zooms, moves lights, picks
//! the panel to edit and places the probe.

use eframe::egui::{self, Color32, Pos2, Rect, Sense, Stroke, pos2, vec2};
use glam::Vec2;

use super::render::{MAX_VIEW_PIXELS, MAX_VIEW_SIDE, Request};
use super::{Drag, ImageLayout, ShadelabApp, edit, explain, glyph, probe, sheet};
use crate::diagram::Diagram;

/// Gap between compare panels, and the margin around the view, in points.
const GAP: f32 = 10.0;
/// Height of a compare panel's name above it, in points.
const NAME_HEIGHT: f32 = 22.0;
/// Resolution factor of the frames drawn while a drag is going on (a quarter of the
/// pixels), so that orbiting, moving a light or a slider keeps up with the pointer.
const PREVIEW: f32 = 0.5;
/// Zoom per point of wheel scrolling: a wheel notch (about 50 points) changes the
/// distance by about 7 %.
const ZOOM_PER_POINT: f32 = 0.0014;

/// Where a pointer position falls: image, sheet panel, and the point in that panel's
/// canvas units.
#[derive(Clone, Copy, Debug)]
struct Hit {
    image: usize,
    panel: usize,
    at: Vec2,
}

impl ShadelabApp {
    /// The view of the document; edits (orbit, zoom, lights, probe) go into `doc`, the
    /// active panel's document.
    pub(super) fn view(&mut self, ui: &mut egui::Ui, doc: &mut Diagram, panel_count: usize) {
        let ctx = ui.ctx().clone();
        let area = ui.available_rect_before_wrap();
        let documents = if self.compare {
            edit::compare_documents(doc)
        } else {
            vec![self.doc.clone()]
        };
        let count = documents.len();
        let sizes = self.expected_sizes(doc, count);
        let labelled = self.compare;
        let (fit, columns) = arrange(area.shrink(GAP).size(), &sizes, labelled);
        let ppp = ctx.pixels_per_point();
        let preview = self.drag.is_some() || ctx.dragged_id().is_some();
        let pixels: f32 = sizes.iter().map(|s| s.x * s.y).sum::<f32>() * (fit * ppp).powi(2);
        let side = sizes.iter().map(|s| s.x.max(s.y)).fold(1.0, f32::max) * fit * ppp;
        let cap = (MAX_VIEW_PIXELS / pixels.max(1.0))
            .sqrt()
            .min(MAX_VIEW_SIDE / side)
            .min(1.0);
        let scale = fit * ppp * cap * if preview { PREVIEW } else { 1.0 };
        let anchors: Vec<Option<glam::Vec3>> = self
            .anchors
            .iter()
            .map(|a| a.and_then(|a| a.world(doc)))
            .collect();
        let wanted = Request {
            generation: 0,
            documents,
            path: self.document_path(),
            files: self.files.clone(),
            scale,
            preview: preview || cap < 1.0,
            anchors,
        };
        let Some(renderer) = &mut self.renderer else {
            return;
        };
        let same = self.requested.as_ref().is_some_and(|r| {
            r.documents == wanted.documents
                && r.path == wanted.path
                && r.files == wanted.files
                && r.scale == wanted.scale
                && r.preview == wanted.preview
                && r.anchors == wanted.anchors
        });
        if !same {
            renderer.request(wanted.clone());
            self.requested = Some(wanted);
        }
        renderer.poll(&ctx);
        self.anchor_from_frame(doc);

        let response = ui.allocate_rect(area, Sense::click_and_drag());
        response.widget_info(|| egui::WidgetInfo::labeled(egui::Role::Canvas, true, "Scene view"));
        let painter = ui.painter_at(area);
        let Some(renderer) = &self.renderer else {
            return;
        };
        let error = renderer.error().map(str::to_owned);
        let Some(frame) = renderer.frame().cloned() else {
            painter.text(
                area.center(),
                egui::Align2::CENTER_CENTER,
                error.unwrap_or_else(|| "Rendering…".to_owned()),
                egui::FontId::proportional(15.0),
                Color32::DARK_RED,
            );
            return;
        };
        let Ok(images) = &frame.images else { return };
        // Laid out with the sizes of what is drawn (the newest frame), at the current fit.
        let drawn: Vec<egui::Vec2> = images
            .iter()
            .map(|i| vec2(i.sheet.size.x, i.sheet.size.y))
            .collect();
        let (fit, columns) = if drawn == sizes {
            (fit, columns)
        } else {
            arrange(area.shrink(GAP).size(), &drawn, labelled)
        };
        let rects = place(area, &drawn, fit, columns, labelled, ppp);
        let mut layout = Vec::with_capacity(images.len());
        for (i, (image, &rect)) in images.iter().zip(&rects).enumerate() {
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
            let per_unit = rect.width() / image.sheet.size.x;
            let panels = image
                .sheet
                .panels
                .iter()
                .map(|p| {
                    Rect::from_min_size(
                        rect.min + vec2(p.origin.x, p.origin.y) * per_unit,
                        vec2(p.figure.size.x, p.figure.size.y) * per_unit,
                    )
                })
                .collect();
            layout.push(ImageLayout { rect, panels });
        }
        if labelled {
            for (rect, name) in rects.iter().zip(explain::COMPARE_NAMES) {
                let label = Rect::from_min_max(
                    pos2(rect.left(), rect.top() - NAME_HEIGHT),
                    pos2(rect.right(), rect.top() - 2.0),
                );
                ui.put(
                    label,
                    egui::Label::new(egui::RichText::new(name).strong().size(15.0)),
                );
            }
        }
        let hover = response.hover_pos().and_then(|p| hit(&layout, images, p));
        if panel_count > 1 && !self.compare {
            // Sheets: the active panel is outlined, the one under the pointer hinted.
            if let Some(active) = layout.first().and_then(|l| l.panels.get(self.active)) {
                painter.rect_stroke(
                    active.expand(2.0),
                    2.0,
                    Stroke::new(2.0, ui.visuals().selection.bg_fill),
                    egui::StrokeKind::Outside,
                );
            }
            if let Some(h) = hover.filter(|h| h.panel != self.active)
                && let Some(rect) = layout[h.image].panels.get(h.panel)
            {
                painter.rect_stroke(
                    rect.expand(1.0),
                    2.0,
                    Stroke::new(1.0, ui.visuals().selection.bg_fill.gamma_multiply(0.6)),
                    egui::StrokeKind::Outside,
                );
            }
        }

        // Handles: on the active panel, or on each compare panel.
        let mut handles = Vec::new();
        for (i, image) in images.iter().enumerate() {
            let k = if self.compare { 0 } else { self.active };
            let (Some(placed), Some(result), Some(rect)) = (
                image.sheet.panels.get(k),
                image.panels.get(k),
                layout[i].panels.get(k),
            ) else {
                continue;
            };
            let clipped = painter.with_clip_rect(rect.intersect(area));
            let mut names = Vec::new();
            for (l, light) in doc.lights.iter().enumerate() {
                let hidden = result.hidden_lights.get(l).copied().unwrap_or(false);
                if let Some(mut h) =
                    glyph::handle(l, light, &doc.camera, &placed.figure, *rect, hidden)
                {
                    // The figure draws the light's own glyph (cone, rays); the handle
                    // only marks where to grab it.
                    if light.glyph {
                        h.extent = glyph::Extent::Point;
                    }
                    glyph::draw(&clipped, &h, self.drag == Some(Drag::Light(l)), &mut names);
                    handles.push((i, h));
                }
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
        self.layout = layout;
        self.handles = handles.iter().map(|(_, h)| h.clone()).collect();

        // A click that activated a panel last frame probes it now.
        if let Some((k, at)) = self.pending_probe.take()
            && k == self.active
        {
            self.probe_at(doc, images, 0, k, at);
        }
        let under = response
            .interact_pointer_pos()
            .and_then(|p| hit(&self.layout, images, p));
        if response.drag_started()
            && let Some(pos) = ui
                .input(|i| i.pointer.press_origin())
                .or(response.interact_pointer_pos())
        {
            let near = handles
                .iter()
                .filter(|(_, h)| h.at.distance(pos) <= glyph::HANDLE_RADIUS + 4.0)
                .min_by(|a, b| a.1.at.distance(pos).total_cmp(&b.1.at.distance(pos)));
            self.drag = Some(near.map_or(Drag::Orbit, |(_, h)| Drag::Light(h.light)));
            if let Some(h) = hit(&self.layout, images, pos)
                && !self.compare
                && h.panel != self.active
                && near.is_none()
            {
                self.next_active = Some(h.panel);
            }
        }
        if response.dragged() {
            match self.drag {
                Some(Drag::Orbit) => {
                    let delta = response.drag_delta();
                    edit::orbit(
                        &mut doc.camera,
                        -f64::from(delta.x) * 0.01,
                        f64::from(delta.y) * 0.01,
                    );
                }
                Some(Drag::Light(l)) => {
                    let image = handles
                        .iter()
                        .find(|(_, h)| h.light == l)
                        .map_or(0, |(i, _)| *i);
                    let k = if self.compare { 0 } else { self.active };
                    if let (Some(pos), Some(rect), Some(placed)) = (
                        response.interact_pointer_pos(),
                        self.layout.get(image).and_then(|l| l.panels.get(k)),
                        images[image].sheet.panels.get(k),
                    ) && let Some(light) = doc.lights.get_mut(l)
                    {
                        let at = (pos - rect.min) / (rect.width() / placed.figure.size.x);
                        let camera = doc.camera.clone();
                        edit::drag_light(light, &placed.figure, &camera, Vec2::new(at.x, at.y));
                    }
                }
                None => {}
            }
        }
        if response.drag_stopped() {
            self.drag = None;
        }
        if response.clicked()
            && let Some(h) = under
        {
            if !self.compare && h.panel != self.active {
                self.next_active = Some(h.panel);
                self.pending_probe = Some((h.panel, h.at));
                self.status = format!("panel {} of {panel_count}", h.panel + 1);
            } else {
                self.probe_at(doc, images, h.image, h.panel, h.at);
            }
        }
        if response.hovered() {
            let scroll = ui.input(|i| i.smooth_scroll_delta.y);
            if scroll != 0.0 {
                edit::zoom(&mut doc.camera, f64::from((-scroll * ZOOM_PER_POINT).exp()));
            }
        }
    }

    /// The sizes (canvas units) of the images the view will show. A sheet's size is
    /// worked out once for each layout (canvas, panels, headers, title), not per edit.
    fn expected_sizes(&mut self, doc: &Diagram, count: usize) -> Vec<egui::Vec2> {
        let canvas = vec2(doc.canvas.width as f32, doc.canvas.height as f32);
        if self.compare || !sheet::is_sheet(&self.doc) {
            return vec![canvas; count];
        }
        let key = Diagram {
            canvas: self.doc.canvas.clone(),
            title: self.doc.title.clone(),
            layout: self.doc.layout.clone(),
            panels: self.doc.panels.clone(),
            sweep: self.doc.sweep.clone(),
            ..Diagram::default()
        };
        if self.sheet_size.as_ref().is_none_or(|(k, _)| k != &key) {
            let size = super::render::resolve(&self.doc, &self.document_path(), &self.files)
                .map_or(canvas, |sheet| vec2(sheet.size.x, sheet.size.y));
            self.sheet_size = Some((key, size));
        }
        let size = self.sheet_size.as_ref().map_or(canvas, |(_, size)| *size);
        vec![size; count]
    }

    /// Places the probe where a click hit an object of panel `k` (canvas point `at`),
    /// explaining the light that adds most there; a click beside the objects leaves the
    /// probe where it is.
    fn probe_at(
        &mut self,
        doc: &mut Diagram,
        images: &[super::render::Image],
        image: usize,
        k: usize,
        at: Vec2,
    ) {
        let Some(placed) = images.get(image).and_then(|i| i.sheet.panels.get(k)) else {
            return;
        };
        let Some(readout) = placed.figure.probe_at(at) else {
            self.status = "click on an object to probe it".to_owned();
            return;
        };
        let light = probe::strongest_light(&placed.figure, &readout);
        edit::place_probe(doc, at, light);
        let stored = doc.probes[0].at;
        self.anchors.resize(doc.probes.len(), None);
        self.anchors[0] = probe::Anchor::from_readout(&placed.figure, &readout, stored);
        self.status = format!("probing object {}", readout.object + 1);
    }
}

/// The image, panel and canvas point under a screen position.
fn hit(layout: &[ImageLayout], images: &[super::render::Image], pos: Pos2) -> Option<Hit> {
    layout.iter().enumerate().find_map(|(i, l)| {
        l.panels.iter().enumerate().find_map(|(k, rect)| {
            let figure = &images.get(i)?.sheet.panels.get(k)?.figure;
            rect.contains(pos).then(|| {
                let at = (pos - rect.min) * (figure.size.x / rect.width());
                Hit {
                    image: i,
                    panel: k,
                    at: Vec2::new(at.x, at.y),
                }
            })
        })
    })
}

/// The largest scale (points per canvas unit) at which `sizes` fit in `space`, and the
/// number of columns that achieves it (several images: a row, a column or a grid, each
/// with a name above it when `labelled`).
fn arrange(space: egui::Vec2, sizes: &[egui::Vec2], labelled: bool) -> (f32, usize) {
    let count = sizes.len().max(1);
    let size = sizes
        .iter()
        .fold(egui::Vec2::ZERO, |a, &b| a.max(b))
        .max(vec2(1.0, 1.0));
    let name = if labelled { NAME_HEIGHT } else { 0.0 };
    (1..=count)
        .map(|columns| {
            let rows = count.div_ceil(columns);
            let width = (space.x - GAP * (columns - 1) as f32) / (columns as f32 * size.x);
            let height = (space.y - (GAP + name) * rows as f32 + GAP) / (rows as f32 * size.y);
            (width.min(height).max(0.01), columns)
        })
        .fold((0.0, 1), |best, candidate| {
            if candidate.0 > best.0 {
                candidate
            } else {
                best
            }
        })
}

/// Screen rectangles of the images at `fit`, centred in `area`, in whole pixels.
fn place(
    area: Rect,
    sizes: &[egui::Vec2],
    fit: f32,
    columns: usize,
    labelled: bool,
    ppp: f32,
) -> Vec<Rect> {
    let name = if labelled { NAME_HEIGHT } else { 0.0 };
    let shown: Vec<egui::Vec2> = sizes
        .iter()
        .map(|s| (*s * fit * ppp).round() / ppp)
        .collect();
    let cell = shown.iter().fold(egui::Vec2::ZERO, |a, &b| a.max(b)) + vec2(GAP, GAP + name);
    let rows = sizes.len().div_ceil(columns.max(1));
    let used = vec2(
        cell.x * columns.min(sizes.len()) as f32,
        cell.y * rows as f32,
    ) - vec2(GAP, GAP);
    let origin = area.center() - used * 0.5;
    shown
        .iter()
        .enumerate()
        .map(|(i, &size)| {
            let (column, row) = (i % columns.max(1), i / columns.max(1));
            let cell_min = origin + vec2(cell.x * column as f32, cell.y * row as f32 + name);
            let min = cell_min + (cell - vec2(GAP, GAP + name) - size) * 0.5;
            Rect::from_min_size(
                pos2((min.x * ppp).round() / ppp, (min.y * ppp).round() / ppp),
                size,
            )
        })
        .collect()
}
