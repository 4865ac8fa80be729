//! The app in a web page (wasm32): start-up, scene links in the page's URL fragment, and a
//! few facts written into the page for tests. (Files in the browser, picked, dropped or
//! downloaded, go through the same seams as natively: [`super::dialogs`] and
//! [`super::files`].)
//!
//! The page (`web/index.html`) has a `<canvas id="shadelab-canvas">` and a hidden
//! `<div id="shadelab-state">`, whose `data-*` attributes this module keeps current:
//! `status` (`running`, or `failed: …` / `panicked: …`), `generation`, `preview`,
//! `render-ms` and `frame-ms` of the last frame, `first-frame-ms` (from navigation start to
//! the first full frame), `shading` (of the selected object in the active panel),
//! `compare`, `panels` (how many panels the view shows: more than one for a sheet),
//! `active-panel`, `narrow` (the side panels are folded into toggles), `shown` (the side
//! panels shown: `controls`, `explanation`, comma-separated), `error` (why a file did
//! not open or the document does not render), `notice`, `message`, `link` (the last
//! copied link), `document` (the diagram text), and `targets`: `name:x,y,w,h;…` in CSS
//! pixels for the menus, their items and the toolbar's buttons as drawn this frame
//! (`file`, `open`, `lecture-diagrams`, `diagram-<name>`, `save`, `export-png`,
//! `copy-link`, `edit`, `undo`, `controls`, …), the view's images (`view`, and `view-2`,
//! `view-3` in compare mode), a sheet's panels (`panel-1`, …) and the light handles
//! (`light-1`, …, where they are drawn), so a test clicks what a user clicks. Each is written only when it changes.
//!
//! Browsers deliver URL fragments that change while the page is open (the user edits the
//! address or follows a link) asynchronously: they arrive in an inbox that the next frame
//! empties.

use std::cell::RefCell;
use std::path::Path;
use std::rc::Rc;

use eframe::egui;
use wasm_bindgen::JsCast as _;
use wasm_bindgen::prelude::*;

use super::{ShadelabApp, edit};
use crate::diagram;

/// The id of the page's canvas.
const CANVAS: &str = "shadelab-canvas";
/// The id of the element whose `data-*` attributes describe the app's state.
const STATE: &str = "shadelab-state";

/// The web side of [`ShadelabApp`].
#[derive(Default)]
pub(super) struct WebState {
    /// URL fragments that arrived since the last frame.
    fragments: Rc<RefCell<Vec<String>>>,
    /// A message shown in a dialog until dismissed (a link that cannot be opened).
    notice: Option<String>,
    /// CPU time of the last egui frame (eframe's `cpu_usage`), in milliseconds.
    frame_ms: Option<f32>,
    /// Milliseconds from navigation start to the first full frame.
    first_frame_ms: Option<f64>,
    /// The last copied link.
    link: String,
    /// The document as last written into the page.
    published: Option<diagram::Diagram>,
    /// The `data-*` values as last written.
    written: Vec<(&'static str, String)>,
    /// Screen rectangles (points) of the controls drawn this frame, by name.
    targets: Vec<(String, egui::Rect)>,
    listening: bool,
}

impl WebState {
    /// Names the rectangle of a control drawn this frame (for `data-targets`).
    pub(super) fn target(&mut self, name: &str, rect: egui::Rect) {
        self.targets.push((name.to_owned(), rect));
    }
}

/// `shadelab bench` in the browser: draws the diagram `text` (its files are the bundled
/// ones, under `diagrams/`) `runs` times after a warm-up, on this one thread and with one
/// kept renderer as the app draws, and returns each frame's milliseconds. A frame is what
/// the native benchmark times: from the text to finished pixels in memory (parse, resolve,
/// lower, rasterize). `tests/web/e2e.mjs` times the gold sphere of `benches/scenes/` with
/// it.
#[wasm_bindgen]
pub fn bench_frames(text: &str, runs: u32) -> Result<Vec<f64>, String> {
    let mut renderer = crate::backend::png::Renderer::new();
    bench_frame(text, &mut renderer)?;
    (0..runs)
        .map(|_| {
            let start = web_time::Instant::now();
            bench_frame(text, &mut renderer)?;
            Ok(start.elapsed().as_secs_f64() * 1e3)
        })
        .collect()
}

/// The pixels of one [`bench_frames`] frame: RGBA, premultiplied, row by row.
#[wasm_bindgen]
pub fn bench_pixels(text: &str) -> Result<Vec<u8>, String> {
    let mut renderer = crate::backend::png::Renderer::new();
    Ok(bench_frame(text, &mut renderer)?.data().to_vec())
}

fn bench_frame<'a>(
    text: &str,
    renderer: &'a mut crate::backend::png::Renderer,
) -> Result<&'a tiny_skia::Pixmap, String> {
    let path = Path::new(diagram::bundled::FOLDER).join("bench.toml");
    let document = diagram::parse(text, &path).map_err(|e| e.to_string())?;
    let sheet = diagram::resolve_sheet(&document, text, &path, &diagram::bundled::Bundled)
        .map_err(|e| e.to_string())?;
    let (list, _) = sheet.lower_with(&crate::workers::OneThread);
    renderer
        .draw(&list, 1.0, 1)
        .ok_or_else(|| "the image is empty or too large".to_owned())
}

/// Starts the app on the page's canvas (the entry point of `shadelab-web`).
pub fn start() {
    let _ = eframe::WebLogger::init(log::LevelFilter::Info);
    let runner = eframe::WebRunner::new();
    // After eframe's panic handler (which logs), so a panic also shows on the page.
    let logged = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        set_state("status", &format!("panicked: {info}"));
        show_failure(&format!("shadelab stopped: {info}"));
        logged(info);
    }));
    wasm_bindgen_futures::spawn_local(async move {
        let Some(canvas) = document()
            .and_then(|d| d.get_element_by_id(CANVAS))
            .and_then(|e| e.dyn_into::<web_sys::HtmlCanvasElement>().ok())
        else {
            set_state("status", "failed: the page has no canvas");
            return;
        };
        let options = eframe::WebOptions {
            webgl_context_option: eframe::WebGlContextOption::WebGl2,
            // The view shows the rasterizer's bytes; dithering would change them.
            dithering: false,
            ..Default::default()
        };
        let started = runner
            .start(canvas, options, Box::new(|cc| Ok(Box::new(create(cc)))))
            .await;
        match started {
            Ok(()) => set_state("status", "running"),
            Err(error) => {
                let message = error.as_string().unwrap_or_else(|| format!("{error:?}"));
                set_state("status", &format!("failed: {message}"));
                show_failure(&format!("The explainer cannot start here: {message}"));
            }
        }
    });
}

/// The app the page opens: the scene of the URL fragment, else the remembered one, else
/// the default. A fragment that cannot be opened shows why, over the default scene.
fn create(cc: &eframe::CreationContext<'_>) -> ShadelabApp {
    cc.egui_ctx.set_theme(egui::Theme::Light);
    let fragment = location_hash();
    let mut app = ShadelabApp::new(edit::default_diagram(), None);
    match app.open_link(&fragment) {
        Ok(true) => {}
        Ok(false) => app = ShadelabApp::restore(cc.storage),
        Err(message) => {
            app.web.notice = Some(format!("{message}\n\nThe default scene is shown instead."));
            app.status = "the link cannot be opened".to_owned();
        }
    }
    app.remember = true;
    app
}

impl ShadelabApp {
    /// The web part of a frame: take the fragments that arrived, show a notice, describe
    /// the state.
    pub(super) fn web_frame(&mut self, ctx: &egui::Context) {
        if !self.web.listening {
            self.web.listening = true;
            listen_for_fragments(&self.web.fragments, ctx);
        }
        let arrived: Vec<String> = self.web.fragments.borrow_mut().drain(..).collect();
        for fragment in arrived {
            if let Err(message) = self.open_link(&fragment) {
                self.web.notice = Some(format!(
                    "{message}\n\nThe scene you had open is still shown."
                ));
            }
        }
        self.show_notice(ctx);
        self.publish();
    }

    /// Remembers eframe's CPU time of the frame (for `data-frame-ms`).
    pub(super) fn web_frame_time(&mut self, frame: &eframe::Frame) {
        self.web.frame_ms = frame.info().cpu_usage.map(|s| s * 1000.0);
    }

    /// Puts a link to the scene into the address bar and the clipboard.
    pub(super) fn copy_link(&mut self, ctx: &egui::Context) {
        let fragment = self.link_fragment();
        replace_fragment(&fragment);
        let page = web_sys::window()
            .and_then(|w| w.location().href().ok())
            .unwrap_or_default();
        let page = page.split('#').next().unwrap_or_default();
        let url = format!("{page}#{fragment}");
        self.status = if url.len() > 100_000 {
            format!(
                "link copied: {} characters, too long for some browsers and mail programs",
                url.len()
            )
        } else {
            format!("link copied ({} characters)", url.len())
        };
        ctx.copy_text(url.clone());
        self.web.link = url;
    }

    /// The view's images, a sheet's panels and the light handles, where the view drew
    /// them.
    fn view_targets(&mut self) {
        let mut found = Vec::new();
        for (i, image) in self.layout.iter().enumerate() {
            let name = if i == 0 {
                "view".to_owned()
            } else {
                format!("view-{}", i + 1)
            };
            found.push((name, image.rect));
        }
        if let Some(image) = self.layout.first().filter(|image| image.panels.len() > 1) {
            for (k, rect) in image.panels.iter().enumerate() {
                found.push((format!("panel-{}", k + 1), *rect));
            }
        }
        for handle in &self.handles {
            let name = format!("light-{}", handle.light + 1);
            if !found.iter().any(|(n, _)| *n == name) {
                found.push((
                    name,
                    egui::Rect::from_center_size(handle.at, egui::Vec2::ZERO),
                ));
            }
        }
        self.web.targets.extend(found);
    }

    fn show_notice(&mut self, ctx: &egui::Context) {
        let Some(message) = &self.web.notice else {
            return;
        };
        let modal = egui::Modal::new(egui::Id::unique("shadelab-notice")).show(ctx, |ui| {
            ui.set_max_width(440.0);
            ui.heading("Scene link");
            ui.label(message);
            ui.add_space(8.0);
            ui.button("OK").clicked()
        });
        if modal.inner || modal.should_close() {
            self.web.notice = None;
        }
    }

    /// Writes the state's `data-*` attributes (see the module docs) that changed.
    fn publish(&mut self) {
        if self.web.first_frame_ms.is_none() && self.frame().is_some_and(|f| !f.preview) {
            self.web.first_frame_ms = now();
        }
        self.view_targets();
        let targets = std::mem::take(&mut self.web.targets)
            .iter()
            .map(|(name, r)| {
                let (x, y, w, h) = (r.min.x, r.min.y, r.width(), r.height());
                format!("{name}:{x:.1},{y:.1},{w:.1},{h:.1}")
            })
            .collect::<Vec<_>>()
            .join(";");
        let (active, selected) = (self.active, self.selection.object);
        let shading = self
            .panel_documents()
            .ok()
            .and_then(|panels| {
                let object = panels.get(active)?.document.objects.get(selected)?;
                let mode = super::SHADING_MODES
                    .iter()
                    .find(|m| m.0 == object.shading)?;
                Some(mode.1.to_lowercase())
            })
            .unwrap_or_else(|| "none".to_owned());
        let frame = self.frame();
        let number = |v: Option<f64>| v.map_or(String::new(), |v| format!("{v:.1}"));
        let panels = frame
            .and_then(|f| f.images.as_ref().ok()?.first())
            .map_or(0, |image| image.sheet.panels.len());
        let error = self
            .error
            .as_deref()
            .or_else(|| self.renderer.as_ref().and_then(|r| r.error()))
            .unwrap_or_default()
            .to_owned();
        let shown: Vec<&str> = [
            (self.show_controls, "controls"),
            (self.show_explanation, "explanation"),
        ]
        .into_iter()
        .filter_map(|(shown, name)| shown.then_some(name))
        .collect();
        let mut values = vec![
            (
                "generation",
                frame.map_or(String::new(), |f| f.generation.to_string()),
            ),
            ("preview", frame.is_some_and(|f| f.preview).to_string()),
            ("render-ms", number(frame.map(|f| f64::from(f.millis)))),
            ("frame-ms", number(self.web.frame_ms.map(f64::from))),
            ("first-frame-ms", number(self.web.first_frame_ms)),
            ("shading", shading),
            ("compare", self.compare.to_string()),
            ("panels", panels.to_string()),
            ("active-panel", (active + 1).to_string()),
            (
                "narrow",
                (self.room == super::PanelRoom::Neither).to_string(),
            ),
            ("shown", shown.join(",")),
            ("error", error),
            ("targets", targets),
            ("notice", self.web.notice.clone().unwrap_or_default()),
            ("message", self.status.clone()),
            ("link", self.web.link.clone()),
        ];
        if self.web.published.as_ref() != Some(&self.doc) {
            self.web.published = Some(self.doc.clone());
            values.push(("document", diagram::to_toml(&self.doc)));
            let title = match self.file.as_deref().and_then(Path::file_stem) {
                Some(stem) => format!("{} — shadelab", stem.to_string_lossy()),
                None => "shadelab".to_owned(),
            };
            if let Some(d) = document() {
                d.set_title(&title);
            }
        }
        for (key, value) in values {
            match self.web.written.iter_mut().find(|(k, _)| *k == key) {
                Some((_, old)) if *old == value => continue,
                Some((_, old)) => old.clone_from(&value),
                None => self.web.written.push((key, value.clone())),
            }
            set_state(key, &value);
        }
    }
}

fn document() -> Option<web_sys::Document> {
    web_sys::window()?.document()
}

fn now() -> Option<f64> {
    Some(web_sys::window()?.performance()?.now())
}

fn location_hash() -> String {
    web_sys::window()
        .and_then(|w| w.location().hash().ok())
        .unwrap_or_default()
}

/// Puts `fragment` into the address bar without a new history entry or a `hashchange`.
pub(super) fn replace_fragment(fragment: &str) {
    if let Some(history) = web_sys::window().and_then(|w| w.history().ok()) {
        let _ = history.replace_state_with_url(&JsValue::NULL, "", Some(&format!("#{fragment}")));
    }
}

/// Sets `data-<key>` on the state element.
fn set_state(key: &str, value: &str) {
    let element = document()
        .and_then(|d| d.get_element_by_id(STATE))
        .and_then(|e| e.dyn_into::<web_sys::HtmlElement>().ok());
    if let Some(element) = element {
        let camel = key
            .split('-')
            .enumerate()
            .map(|(i, part)| {
                if i == 0 {
                    part.to_owned()
                } else {
                    part[..1].to_uppercase() + &part[1..]
                }
            })
            .collect::<String>();
        let _ = element.dataset().set(&camel, value);
    }
}

/// Replaces the canvas with a readable message (the app could not start, or stopped).
fn show_failure(message: &str) {
    if let Some(element) = document().and_then(|d| d.get_element_by_id("shadelab-failure")) {
        element.set_text_content(Some(message));
        let _ = element.remove_attribute("hidden");
    }
}

/// Queues the fragment whenever it changes while the page is open.
fn listen_for_fragments(inbox: &Rc<RefCell<Vec<String>>>, ctx: &egui::Context) {
    let Some(window) = web_sys::window() else {
        return;
    };
    let inbox = Rc::clone(inbox);
    let ctx = ctx.clone();
    let listener = Closure::<dyn FnMut()>::new(move || {
        inbox.borrow_mut().push(location_hash());
        ctx.request_repaint();
    });
    let _ =
        window.add_event_listener_with_callback("hashchange", listener.as_ref().unchecked_ref());
    // The listener lives as long as the page.
    listener.forget();
}
