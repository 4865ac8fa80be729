//! The app in a web page (wasm32): start-up, scene links in the page's URL fragment,
//! files through the browser (file picker, drag and drop, downloads), and a few facts
//! written into the page for tests.
//!
//! The page (`web/index.html`) has a `<canvas id="shadelab-canvas">` and a hidden
//! `<div id="shadelab-state">`, whose `data-*` attributes this module keeps current:
//! `status` (`running`, or `failed: …` / `panicked: …`), `generation`, `preview`,
//! `render-ms` and `frame-ms` of the last frame, `first-frame-ms` (from navigation start to
//! the first full frame), `shading`, `compare`, `error` (why the document does not
//! render), `notice`, `message`, `link` (the last copied link), `document` (the diagram
//! text), and `targets`: `name:x,y,w,h;…` in CSS pixels for the file buttons and menu
//! items, the view (`view`) and the light handles in it (`light-1`, …), so a test clicks
//! what a user clicks. Each is written only when it changes.
//!
//! Browsers read files asynchronously: picked and dropped files, and URL fragments that
//! change while the page is open, arrive in an inbox that the next frame empties.

use std::cell::RefCell;
use std::path::Path;
use std::rc::Rc;

use eframe::egui;
use wasm_bindgen::JsCast as _;
use wasm_bindgen::prelude::*;

use super::{ExportFormat, ShadelabApp, edit};
use crate::diagram::{self, bundled};

/// The id of the page's canvas.
const CANVAS: &str = "shadelab-canvas";
/// The id of the element whose `data-*` attributes describe the app's state.
const STATE: &str = "shadelab-state";
/// Largest file read from the browser, in bytes.
const MAX_READ: f64 = 64.0 * 1024.0 * 1024.0;

/// Something that arrived between frames.
enum Arrival {
    /// Files picked or dropped together: `(name, text)`, or why one could not be read.
    Files(Vec<Result<(String, String), String>>),
    /// The URL fragment changed (the user edited the address or followed a link).
    Fragment(String),
}

/// The web side of [`ShadelabApp`].
#[derive(Default)]
pub(super) struct WebState {
    inbox: Rc<RefCell<Vec<Arrival>>>,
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
    /// The web part of a frame: take what arrived, show a notice, describe the state.
    pub(super) fn web_frame(&mut self, ctx: &egui::Context) {
        if !self.web.listening {
            self.web.listening = true;
            listen_for_fragments(&self.web.inbox, ctx);
        }
        let arrived: Vec<Arrival> = self.web.inbox.borrow_mut().drain(..).collect();
        for arrival in arrived {
            match arrival {
                Arrival::Files(files) => {
                    let mut texts = Vec::new();
                    let mut failed = None;
                    for file in files {
                        match file {
                            Ok(text) => texts.push(text),
                            Err(message) => failed = Some(message),
                        }
                    }
                    self.open_texts(texts);
                    if let Some(message) = failed {
                        self.status = message;
                    }
                }
                Arrival::Fragment(fragment) => {
                    if let Err(message) = self.open_link(&fragment) {
                        self.web.notice = Some(format!(
                            "{message}\n\nThe scene you had open is still shown."
                        ));
                    }
                }
            }
        }
        self.show_notice(ctx);
        self.show_drop_hint(ctx);
        self.publish();
    }

    /// The toolbar's file buttons in the browser: open (file picker), bundled diagrams,
    /// downloads and the scene link.
    pub(super) fn web_file_row(&mut self, ui: &mut egui::Ui) {
        let open = ui.button("Open…").on_hover_text(
            "Open a diagram (.toml) or OBJ file from this computer (or drop it on the page). \
             Pick a diagram and its OBJ files together to open both.",
        );
        self.target("open", &open);
        if open.clicked() {
            pick_files(&self.web.inbox, ui.ctx());
        }
        let examples = ui.menu_button("Examples", |ui| {
            let height = ui.ctx().content_rect().height() * 0.7;
            egui::ScrollArea::vertical()
                .max_height(height)
                .show(ui, |ui| {
                    for name in bundled::names() {
                        let item = ui.button(name);
                        self.target(&format!("example-{name}"), &item);
                        if item.clicked() {
                            let fragment = format!("diagram={name}");
                            if self.open_link(&fragment).is_ok() {
                                replace_fragment(&fragment);
                            }
                        }
                    }
                });
        });
        let examples = examples
            .response
            .on_hover_text("Open one of the lecture's diagrams.");
        self.target("examples", &examples);
        let downloads = ui.menu_button("Download", |ui| {
            let item = ui.button("Diagram (.toml)").on_hover_text(
                "The scene as a diagram file that `shadelab render` draws identically (Ctrl+S).",
            );
            self.target("download-toml", &item);
            if item.clicked() {
                self.save_action();
            }
            for format in ExportFormat::ALL {
                let item = ui
                    .button(format.extension().to_uppercase())
                    .on_hover_text("The figure exactly as `shadelab render` writes it.");
                self.target(&format!("download-{}", format.extension()), &item);
                if item.clicked() {
                    self.download_export(format);
                }
            }
        });
        let downloads = downloads
            .response
            .on_hover_text("Download the diagram or the figure (Ctrl+E: PNG, SVG and PDF).");
        self.target("download", &downloads);
        let copy = ui.button("Copy link").on_hover_text(
            "Copy a link that opens this exact scene (it also goes into the address bar).",
        );
        self.target("copy-link", &copy);
        if copy.clicked() {
            self.copy_link(ui.ctx());
        }
    }

    /// Downloads the document as a diagram file (Ctrl+S in the browser).
    pub(super) fn save_action(&mut self) {
        let name = self.download_name("toml");
        let text = diagram::to_toml(&self.doc);
        self.status = match download(&name, text.as_bytes(), "application/toml") {
            Ok(()) => format!("downloaded {name}"),
            Err(e) => format!("cannot download {name}: {e}"),
        };
    }

    /// Downloads PNG, SVG and PDF (Ctrl+E in the browser).
    pub(super) fn export_action(&mut self) {
        for format in ExportFormat::ALL {
            if !self.download_export(format) {
                return;
            }
        }
        self.status = format!("downloaded {}", self.download_name("{png,svg,pdf}"));
    }

    /// Files dropped on the page: read in the background, opened when they arrive.
    pub(super) fn dropped_files(&mut self, ctx: &egui::Context) {
        let dropped = ctx.input(|i| i.raw.dropped_files.clone());
        if dropped.is_empty() {
            return;
        }
        let inbox = Rc::clone(&self.web.inbox);
        let ctx = ctx.clone();
        wasm_bindgen_futures::spawn_local(async move {
            let mut files = Vec::new();
            for file in dropped {
                let name = file.path().display().to_string();
                let read = file
                    .bytes_async()
                    .await
                    .and_then(|bytes| String::from_utf8(bytes).map_err(|e| e.to_string()));
                files.push(
                    read.map(|text| (name.clone(), text))
                        .map_err(|e| format!("cannot read {name}: {e}")),
                );
            }
            inbox.borrow_mut().push(Arrival::Files(files));
            ctx.request_repaint();
        });
    }

    /// Remembers eframe's CPU time of the frame (for `data-frame-ms`).
    pub(super) fn web_frame_time(&mut self, frame: &eframe::Frame) {
        self.web.frame_ms = frame.info().cpu_usage.map(|s| s * 1000.0);
    }

    fn target(&mut self, name: &str, response: &egui::Response) {
        self.web.targets.push((name.to_owned(), response.rect));
    }

    /// The view's first panel and the light handles in it, where the view draws them.
    fn view_targets(&mut self) {
        let (Some(&rect), Some(frame)) = (self.layout.first(), self.frame()) else {
            return;
        };
        let Ok(panels) = &frame.panels else { return };
        let figure = &panels[0].figure;
        let per_unit = rect.width() / figure.size.x;
        let mut found = vec![("view".to_owned(), rect)];
        for (i, light) in self.doc.lights.iter().enumerate() {
            let screen = edit::light_handle(light, &self.doc.camera)
                .and_then(|world| figure.world_to_screen(world.as_vec3()));
            if let Some(screen) = screen {
                let at = rect.min + egui::vec2(screen.x, screen.y) * per_unit;
                let point = egui::Rect::from_center_size(at, egui::Vec2::ZERO);
                found.push((format!("light-{}", i + 1), point));
            }
        }
        self.web.targets.extend(found);
    }

    fn download_export(&mut self, format: ExportFormat) -> bool {
        let name = self.download_name(format.extension());
        let mime = match format {
            ExportFormat::Png => "image/png",
            ExportFormat::Svg => "image/svg+xml",
            ExportFormat::Pdf => "application/pdf",
        };
        let result = self
            .export(format)
            .and_then(|bytes| download(&name, &bytes, mime));
        self.status = match &result {
            Ok(()) => format!("downloaded {name}"),
            Err(e) => format!("cannot download {name}: {e}"),
        };
        result.is_ok()
    }

    /// The file name downloads get: the document's, with `extension`.
    fn download_name(&self, extension: &str) -> String {
        let path = self.target_path(extension);
        path.file_name().map_or_else(
            || format!("shadelab.{extension}"),
            |n| n.to_string_lossy().into_owned(),
        )
    }

    fn copy_link(&mut self, ctx: &egui::Context) {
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

    fn show_drop_hint(&self, ctx: &egui::Context) {
        if ctx.input(|i| i.raw.hovered_files.is_empty()) {
            return;
        }
        let painter = ctx.layer_painter(egui::LayerId::new(
            egui::Order::Foreground,
            egui::Id::unique("shadelab-drop"),
        ));
        let rect = ctx.content_rect();
        painter.rect_filled(rect, 0.0, egui::Color32::from_black_alpha(150));
        painter.text(
            rect.center(),
            egui::Align2::CENTER_CENTER,
            "Drop a diagram (.toml) or OBJ file to open it",
            egui::FontId::proportional(22.0),
            egui::Color32::WHITE,
        );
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
        let frame = self.frame();
        let shading = self
            .doc
            .objects
            .get(self.selection.object)
            .and_then(|o| super::SHADING_MODES.iter().find(|m| m.0 == o.shading))
            .map_or("none".to_owned(), |m| m.1.to_lowercase());
        let number = |v: Option<f64>| v.map_or(String::new(), |v| format!("{v:.1}"));
        let error = self
            .renderer
            .as_ref()
            .and_then(|r| r.error())
            .unwrap_or_default()
            .to_owned();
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
fn replace_fragment(fragment: &str) {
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
fn listen_for_fragments(inbox: &Rc<RefCell<Vec<Arrival>>>, ctx: &egui::Context) {
    let Some(window) = web_sys::window() else {
        return;
    };
    let inbox = Rc::clone(inbox);
    let ctx = ctx.clone();
    let listener = Closure::<dyn FnMut()>::new(move || {
        inbox.borrow_mut().push(Arrival::Fragment(location_hash()));
        ctx.request_repaint();
    });
    let _ =
        window.add_event_listener_with_callback("hashchange", listener.as_ref().unchecked_ref());
    // The listener lives as long as the page.
    listener.forget();
}

/// Opens the browser's file picker; the chosen files arrive in `inbox`.
fn pick_files(inbox: &Rc<RefCell<Vec<Arrival>>>, ctx: &egui::Context) {
    let Some(input) = document()
        .and_then(|d| d.create_element("input").ok())
        .and_then(|e| e.dyn_into::<web_sys::HtmlInputElement>().ok())
    else {
        return;
    };
    input.set_type("file");
    input.set_multiple(true);
    input.set_accept(".toml,.obj");
    let inbox = Rc::clone(inbox);
    let ctx = ctx.clone();
    let chosen = input.clone();
    let on_change = Closure::once_into_js(move || {
        let files: Vec<web_sys::File> = chosen
            .files()
            .map(|list| (0..list.length()).filter_map(|i| list.get(i)).collect())
            .unwrap_or_default();
        wasm_bindgen_futures::spawn_local(async move {
            let mut read = Vec::new();
            for file in files {
                read.push(read_text(&file).await);
            }
            inbox.borrow_mut().push(Arrival::Files(read));
            ctx.request_repaint();
        });
    });
    input.set_onchange(Some(on_change.unchecked_ref()));
    input.click();
}

async fn read_text(file: &web_sys::File) -> Result<(String, String), String> {
    let name = file.name();
    if file.size() > MAX_READ {
        return Err(format!(
            "cannot open {name}: it is {:.0} MB; the limit is {:.0} MB",
            file.size() / 1e6,
            MAX_READ / 1e6
        ));
    }
    let text = wasm_bindgen_futures::JsFuture::from(file.text())
        .await
        .map_err(|e| format!("cannot read {name}: {e:?}"))?;
    let text = text
        .as_string()
        .ok_or_else(|| format!("cannot read {name} as text"))?;
    Ok((name, text))
}

/// Hands `bytes` to the browser as a download named `name`.
fn download(name: &str, bytes: &[u8], mime: &str) -> Result<(), String> {
    let failed = |e: JsValue| e.as_string().unwrap_or_else(|| format!("{e:?}"));
    let document = document().ok_or("no document")?;
    let parts = js_sys::Array::of1(&js_sys::Uint8Array::from(bytes));
    let options = web_sys::BlobPropertyBag::new();
    options.set_type(mime);
    let blob =
        web_sys::Blob::new_with_u8_array_sequence_and_options(&parts, &options).map_err(failed)?;
    let url = web_sys::Url::create_object_url_with_blob(&blob).map_err(failed)?;
    let anchor = document
        .create_element("a")
        .map_err(failed)?
        .dyn_into::<web_sys::HtmlAnchorElement>()
        .map_err(|_| "no anchor element")?;
    anchor.set_href(&url);
    anchor.set_download(name);
    anchor.click();
    // Released a while later: some browsers read the blob after `click` returns.
    let release = Closure::once_into_js(move || {
        let _ = web_sys::Url::revoke_object_url(&url);
    });
    web_sys::window()
        .ok_or("no window")?
        .set_timeout_with_callback_and_timeout_and_arguments_0(release.unchecked_ref(), 60_000)
        .map_err(failed)?;
    Ok(())
}
