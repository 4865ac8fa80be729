//! The egui explainer app (`shadelab app`): edit a diagram document live, see it rendered
//! by the same pipeline as `shadelab render`, probe points for the equation with its
//! numbers, compare shading modes, and save the result as a diagram file.
//!
//! The state is a [`Diagram`] document plus UI state. After every change the document is
//! resolved to a [`crate::Figure`], lowered and rasterized by [`crate::backend::png`] (off
//! the UI thread natively, see [`render`]); the pixels become an egui texture shown 1:1
//! when it fits (while a drag is going on, half-resolution previews keep up with the
//! pointer). Probe readouts come from `Lowered::probes`, never from a second formula.

pub mod controls;
pub mod edit;
pub mod explain;
pub mod files;
pub mod render;
pub mod shader;
mod view;
#[cfg(target_arch = "wasm32")]
pub mod web;

use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use eframe::egui::{self, Key, KeyboardShortcut, Modifiers};

use crate::diagram::{self, Diagram, ReflectionSpec};
use controls::{SHADING_MODES, Selection};
use files::Files;
use render::Renderer;

/// Below this width (points) the side panels move below the view (phones).
const NARROW: f32 = 720.0;

/// The key under which the document is remembered between runs.
const STORAGE_DIAGRAM: &str = "shadelab.diagram";
/// The key under which the open file's path is remembered.
const STORAGE_FILE: &str = "shadelab.file";

/// A figure file format the app exports, as `shadelab render --format` names them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ExportFormat {
    /// Raster image at scale 1.
    Png,
    /// Scalable vector graphics.
    Svg,
    /// Portable document format.
    Pdf,
}

impl ExportFormat {
    /// The formats `shadelab render` writes by default, in its order.
    pub const ALL: [ExportFormat; 3] = [ExportFormat::Png, ExportFormat::Svg, ExportFormat::Pdf];

    /// The file name extension.
    pub fn extension(self) -> &'static str {
        match self {
            ExportFormat::Png => "png",
            ExportFormat::Svg => "svg",
            ExportFormat::Pdf => "pdf",
        }
    }
}

/// What a drag in the view is doing.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Drag {
    /// Orbiting the camera.
    Orbit,
    /// Moving the handle of this light.
    Light(usize),
}

/// A request to save a screenshot of the window and quit (`--screenshot`).
struct Screenshot {
    path: PathBuf,
    ready_frames: u32,
    requested: bool,
    result: Arc<Mutex<Option<Result<(), String>>>>,
    started: std::time::Instant,
}

/// The explainer app's state: the document, the open file and the UI state.
pub struct ShadelabApp {
    doc: Diagram,
    file: Option<PathBuf>,
    file_text: String,
    files: Files,
    selection: Selection,
    compare: bool,
    status: String,
    renderer: Option<Renderer>,
    requested: Option<(Vec<Diagram>, f32, PathBuf, Files)>,
    drag: Option<Drag>,
    layout: Vec<egui::Rect>,
    screenshot: Option<Screenshot>,
    remember: bool,
    lobe: explain::LobeView,
    /// The window is too narrow for side panels: one panel below the view instead.
    narrow: bool,
    panels_open: bool,
    #[cfg(target_arch = "wasm32")]
    web: web::WebState,
}

impl ShadelabApp {
    /// An app showing `doc`, whose relative OBJ paths start from `file`'s folder (or the
    /// working folder when `file` is `None`).
    pub fn new(doc: Diagram, file: Option<PathBuf>) -> Self {
        Self {
            doc,
            file_text: file
                .as_ref()
                .map_or(String::new(), |f| f.display().to_string()),
            file,
            files: Files::platform(),
            selection: Selection::default(),
            compare: false,
            status: String::new(),
            renderer: None,
            requested: None,
            drag: None,
            layout: Vec::new(),
            screenshot: None,
            remember: false,
            lobe: explain::LobeView::default(),
            narrow: false,
            panels_open: true,
            #[cfg(target_arch = "wasm32")]
            web: web::WebState::default(),
        }
    }

    /// The app as the last session left it (document and file, from eframe's storage), or
    /// [`edit::default_diagram`] when nothing readable was remembered. It remembers its
    /// own state when it closes.
    pub fn restore(storage: Option<&dyn eframe::Storage>) -> Self {
        let remembered = storage.and_then(|s| {
            let text = s.get_string(STORAGE_DIAGRAM)?;
            let file = s
                .get_string(STORAGE_FILE)
                .filter(|f| !f.is_empty())
                .map(PathBuf::from);
            let name = file
                .clone()
                .unwrap_or_else(|| PathBuf::from("remembered.toml"));
            let doc = diagram::parse(&text, &name).ok()?;
            Some(Self::new(doc, file))
        });
        let mut app = remembered.unwrap_or_else(|| Self::new(edit::default_diagram(), None));
        app.remember = true;
        app
    }

    /// An app with the diagram file at `path` open.
    pub fn open(path: &Path) -> Result<Self, String> {
        let text = diagram::read(path).map_err(|e| e.to_string())?;
        let doc = diagram::parse(&text, path).map_err(|e| e.to_string())?;
        Ok(Self::new(doc, Some(path.to_owned())))
    }

    /// The document being edited.
    pub fn document(&self) -> &Diagram {
        &self.doc
    }

    /// The document, to change it as a control would.
    pub fn document_mut(&mut self) -> &mut Diagram {
        &mut self.doc
    }

    /// The folder relative OBJ paths start from.
    pub fn base_dir(&self) -> PathBuf {
        self.file
            .as_deref()
            .and_then(Path::parent)
            .map_or_else(|| PathBuf::from("."), Path::to_owned)
    }

    /// Whether compare mode (flat | Gouraud | Phong) is on.
    pub fn compare(&self) -> bool {
        self.compare
    }

    /// The message of the last file operation.
    pub fn status(&self) -> &str {
        &self.status
    }

    /// The last finished frame of the view, if any.
    pub fn frame(&self) -> Option<&render::Frame> {
        self.renderer.as_ref().and_then(Renderer::frame)
    }

    /// True while the view's newest request is still being drawn.
    pub fn rendering(&self) -> bool {
        self.renderer.as_ref().is_some_and(Renderer::pending)
    }

    /// Blocks until the view's newest request is drawn; the next frame shows it (tests).
    pub fn wait_for_render(&mut self) {
        if let Some(renderer) = &mut self.renderer {
            renderer.wait();
        }
    }

    /// Screen rectangles (points) of the view's panels as last drawn.
    pub fn view_rects(&self) -> &[egui::Rect] {
        &self.layout
    }

    /// Opens the diagram file at `path`, replacing the document.
    pub fn open_file(&mut self, path: &Path) {
        match self.files.read_diagram(path) {
            Ok(text) => self.open_text(path, &text),
            Err(e) => self.status = e,
        }
    }

    /// Opens `text` as the diagram file at `path` (a file read in the browser).
    pub fn open_text(&mut self, path: &Path, text: &str) {
        match diagram::parse(text, path) {
            Ok(doc) => {
                self.show_document(doc, path);
                self.status = format!("opened {}", path.display());
            }
            Err(e) => self.status = e.to_string(),
        }
    }

    /// Opens files read in the browser, picked or dropped together, as `(file name,
    /// text)`: the last diagram (`.toml`) among them becomes the document, and OBJ files
    /// go where it refers to them. OBJ files without a diagram: the last one becomes the
    /// selected object's mesh ([`Self::open_obj_text`]).
    pub fn open_texts(&mut self, texts: Vec<(String, String)>) {
        let has = |name: &str, extension: &str| {
            Path::new(name)
                .extension()
                .is_some_and(|e| e.eq_ignore_ascii_case(extension))
        };
        let (models, rest): (Vec<_>, Vec<_>) = texts.into_iter().partition(|(n, _)| has(n, "obj"));
        let (diagrams, others): (Vec<_>, Vec<_>) =
            rest.into_iter().partition(|(n, _)| has(n, "toml"));
        if let Some((name, text)) = diagrams.last() {
            self.open_text(Path::new(name), text);
            let path = self.document_path();
            for (at, text) in files::place_models(&self.doc, &path, &self.files, &models) {
                self.files.insert(at, text);
            }
        } else if let Some((name, text)) = models.last() {
            self.open_obj_text(name, text.clone());
        }
        if let Some((name, _)) = others.first() {
            self.status =
                format!("cannot open {name}: only diagram (.toml) and OBJ (.obj) files open here");
        }
    }

    /// Holds `text` as the OBJ file `name` next to the diagram and makes it the selected
    /// object's mesh (an OBJ opened or dropped in the browser).
    pub fn open_obj_text(&mut self, name: &str, text: String) {
        let path = self.base_dir().join(name);
        let Some(object) = self.doc.objects.get_mut(self.selection.object) else {
            self.status = "there is no object to give the mesh to".to_owned();
            return;
        };
        self.files.insert(path, text);
        object.mesh = diagram::MeshSpec::Obj(name.to_owned());
        self.status = format!("mesh {name}");
    }

    /// The URL fragment (without `#`) of a scene link that reopens the document exactly:
    /// see [`files::link_fragment`].
    pub fn link_fragment(&self) -> String {
        files::link_fragment(&self.doc, &self.document_path(), &self.files)
    }

    /// Opens the scene a URL fragment carries; `Ok(false)` when it asks for none. A link
    /// that cannot be opened changes nothing and returns the message to show.
    pub fn open_link(&mut self, fragment: &str) -> Result<bool, String> {
        let Some(scene) = files::open_fragment(fragment)? else {
            return Ok(false);
        };
        for (path, text) in scene.files {
            self.files.insert(path, text);
        }
        self.show_document(scene.doc, &scene.name);
        self.status = format!("opened the linked scene {}", scene.name.display());
        Ok(true)
    }

    fn show_document(&mut self, doc: Diagram, path: &Path) {
        self.doc = doc;
        self.file = Some(path.to_owned());
        self.file_text = path.display().to_string();
        self.selection = Selection::default();
    }

    /// Saves the document as a diagram file.
    pub fn save_to(&mut self, path: &Path) -> Result<(), String> {
        let result = std::fs::write(path, diagram::to_toml(&self.doc))
            .map_err(|e| format!("cannot write {}: {e}", path.display()));
        self.status = match &result {
            Ok(()) => format!("saved {}", path.display()),
            Err(e) => e.clone(),
        };
        result
    }

    /// The figure file `shadelab render` writes for the document in `format`: the same
    /// resolution (as a sheet), display list and encoder, PNG at scale 1 and SVG/PDF with
    /// the default vector options.
    pub fn export(&self, format: ExportFormat) -> Result<Vec<u8>, String> {
        let source = diagram::to_toml(&self.doc);
        let path = self.document_path();
        let sheet = diagram::resolve_sheet(&self.doc, &source, &path, &self.files)
            .map_err(|e| e.to_string())?;
        let list = sheet.display_list();
        let options = crate::backend::VectorOptions::default();
        match format {
            ExportFormat::Png => crate::backend::png::encode(&list, 1.0)
                .ok_or_else(|| "the figure is too large to draw".to_owned()),
            ExportFormat::Svg => Ok(crate::backend::svg::encode(&list, &options).into_bytes()),
            ExportFormat::Pdf => Ok(crate::backend::pdf::encode(&list, &options)),
        }
    }

    /// Writes [`Self::export`] in `format` to `path`.
    pub fn export_to(&mut self, format: ExportFormat, path: &Path) -> Result<(), String> {
        let result = self.export(format).and_then(|bytes| {
            std::fs::write(path, bytes).map_err(|e| format!("cannot write {}: {e}", path.display()))
        });
        self.status = match &result {
            Ok(()) => format!("exported {}", path.display()),
            Err(e) => e.clone(),
        };
        result
    }

    /// The path the document resolves under: its file name in [`Self::base_dir`].
    fn document_path(&self) -> PathBuf {
        let name = self.target_path("toml");
        self.base_dir().join(name.file_name().unwrap_or_default())
    }

    fn target_path(&self, extension: &str) -> PathBuf {
        let text = self.file_text.trim();
        let base = if text.is_empty() {
            PathBuf::from("shadelab.toml")
        } else {
            PathBuf::from(text)
        };
        base.with_extension(extension)
    }

    /// Draws the whole app into `ui` and handles its input (the body of `eframe::App::ui`,
    /// callable from tests).
    pub fn show(&mut self, ui: &mut egui::Ui) {
        let ctx = ui.ctx().clone();
        if self.renderer.is_none() {
            self.renderer = Some(Renderer::new(&ctx));
        }
        self.dropped_files(&ctx);
        self.shortcuts(&ctx);
        self.narrow = ui.available_width() < NARROW;
        egui::Panel::top("toolbar").show(ui, |ui| self.toolbar(ui));
        if self.narrow {
            self.narrow_panels(ui);
        } else {
            self.side_panels(ui);
        }
        egui::CentralPanel::default().show(ui, |ui| self.view(ui));
        #[cfg(target_arch = "wasm32")]
        self.web_frame(&ctx);
        if self.rendering() {
            ctx.request_repaint();
        }
        self.screenshot_step(&ctx);
    }

    /// The controls on the left and the explanation on the right.
    fn side_panels(&mut self, ui: &mut egui::Ui) {
        egui::Panel::left("controls")
            .default_size(320.0)
            .size_range(240.0..=480.0)
            .resizable(true)
            .show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| {
                    controls::controls(ui, &mut self.doc, &mut self.selection);
                });
            });
        egui::Panel::right("explanation")
            .default_size(400.0)
            .size_range(280.0..=640.0)
            .resizable(true)
            .show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| self.explanation(ui));
            });
    }

    /// On a narrow screen (a phone): the controls and the explanation below the view, in
    /// one scrolling panel that the toolbar's "Panels" toggle hides.
    fn narrow_panels(&mut self, ui: &mut egui::Ui) {
        if !self.panels_open {
            return;
        }
        let height = ui.available_height();
        egui::Panel::bottom("panels")
            .default_size(height * 0.45)
            .size_range(height * 0.2..=height * 0.8)
            .resizable(true)
            .show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| {
                    controls::controls(ui, &mut self.doc, &mut self.selection);
                    ui.separator();
                    self.explanation(ui);
                });
            });
    }

    fn toolbar(&mut self, ui: &mut egui::Ui) {
        ui.horizontal_wrapped(|ui| {
            #[cfg(target_arch = "wasm32")]
            self.web_file_row(ui);
            #[cfg(not(target_arch = "wasm32"))]
            self.file_row(ui);
            ui.separator();
            ui.toggle_value(&mut self.compare, "Compare").on_hover_text(
                "Show flat, Gouraud and Phong shading side by side with the same settings (key C).",
            );
            if self.narrow {
                ui.toggle_value(&mut self.panels_open, "Panels")
                    .on_hover_text("Show the controls and the explanation below the view.");
            }
            ui.separator();
            ui.label(&self.status);
        });
    }

    /// The path box and its buttons (natively; the browser has its own in `web`).
    #[cfg(not(target_arch = "wasm32"))]
    fn file_row(&mut self, ui: &mut egui::Ui) {
        ui.label("File");
        ui.add(egui::TextEdit::singleline(&mut self.file_text).desired_width(260.0))
            .on_hover_text("The diagram file to open or save; exports go next to it.");
        if ui
            .button("Open")
            .on_hover_text("Open the diagram file named on the left (or drop one on the window).")
            .clicked()
        {
            let path = PathBuf::from(self.file_text.trim());
            self.open_file(&path);
        }
        if ui
            .button("Save")
            .on_hover_text("Save the figure as a diagram file that `shadelab render` draws identically (Ctrl+S).")
            .clicked()
        {
            self.save_action();
        }
        if ui
            .button("Export")
            .on_hover_text("Write the figure as PNG, SVG and PDF next to the diagram file, exactly as `shadelab render` would (Ctrl+E).")
            .clicked()
        {
            self.export_action();
        }
    }

    #[cfg(not(target_arch = "wasm32"))]
    fn save_action(&mut self) {
        let path = self.target_path("toml");
        if self.save_to(&path).is_ok() {
            self.file_text = path.display().to_string();
            self.file = Some(path);
        }
    }

    /// Exports PNG, SVG and PDF next to the diagram file, as `shadelab render` does.
    #[cfg(not(target_arch = "wasm32"))]
    fn export_action(&mut self) {
        let mut written = Vec::new();
        for format in ExportFormat::ALL {
            let path = self.target_path(format.extension());
            if self.export_to(format, &path).is_err() {
                return;
            }
            written.push(path.display().to_string());
        }
        self.status = format!("exported {}", written.join(", "));
    }

    #[cfg(not(target_arch = "wasm32"))]
    fn dropped_files(&mut self, ctx: &egui::Context) {
        let dropped = ctx.input(|i| i.raw.dropped_files.clone());
        for file in dropped {
            let path = file.path().to_owned();
            if path.as_os_str().is_empty() {
                continue;
            }
            if path
                .extension()
                .is_some_and(|e| e.eq_ignore_ascii_case("obj"))
            {
                let absolute = std::path::absolute(&path).unwrap_or(path);
                if let Some(object) = self.doc.objects.get_mut(self.selection.object) {
                    object.mesh = diagram::MeshSpec::Obj(absolute.display().to_string());
                    self.status = format!("mesh {}", absolute.display());
                }
            } else {
                self.open_file(&path);
            }
        }
    }

    fn shortcuts(&mut self, ctx: &egui::Context) {
        let command = |key| KeyboardShortcut::new(Modifiers::COMMAND, key);
        if ctx.input_mut(|i| i.consume_shortcut(&command(Key::S))) {
            self.save_action();
        }
        if ctx.input_mut(|i| i.consume_shortcut(&command(Key::E))) {
            self.export_action();
        }
        if ctx.egui_wants_keyboard_input() {
            return;
        }
        let keys = [Key::F, Key::G, Key::P, Key::T, Key::W];
        for (key, (mode, _, _)) in keys.into_iter().zip(SHADING_MODES) {
            if ctx.input_mut(|i| i.consume_key(Modifiers::NONE, key))
                && let Some(object) = self.doc.objects.get_mut(self.selection.object)
            {
                edit::set_shading(object, mode);
            }
        }
        if ctx.input_mut(|i| i.consume_key(Modifiers::NONE, Key::B))
            && let Some(object) = self.doc.objects.get_mut(self.selection.object)
        {
            object.reflection = match object.reflection {
                ReflectionSpec::Phong => ReflectionSpec::BlinnPhong,
                ReflectionSpec::BlinnPhong => ReflectionSpec::Phong,
            };
        }
        if ctx.input_mut(|i| i.consume_key(Modifiers::NONE, Key::C)) {
            self.compare = !self.compare;
        }
    }

    fn explanation(&mut self, ui: &mut egui::Ui) {
        let light = edit::probe_light(&self.doc);
        let lobe = &mut self.lobe;
        let Some(frame) = self.renderer.as_ref().and_then(Renderer::frame) else {
            ui.label("Rendering…");
            return;
        };
        ui.label(format!("Last frame: {:.1} ms", frame.millis));
        let Ok(panels) = &frame.panels else { return };
        egui::CollapsingHeader::new("Probe readout")
            .default_open(true)
            .show(ui, |ui| {
                if panels.len() == 3 {
                    explain::compare_readouts(ui, panels);
                }
                let shown = panels.last().map(|p| (&p.figure, p.probes.first()));
                match shown {
                    Some((figure, Some(Some(readout)))) => {
                        explain::readout(ui, figure, readout, light);
                    }
                    Some((_, Some(None))) => {
                        ui.label("The probe misses every object; click on the object.");
                    }
                    _ => {
                        ui.label("Click the object in the view to probe a point.");
                    }
                }
            });
        let first = &panels[0];
        let probed = first.probes.first().and_then(Option::as_ref);
        egui::CollapsingHeader::new("Reflection lobe")
            .default_open(true)
            .show(ui, |ui| match probed {
                Some(readout) => {
                    let terms = light.and_then(|i| readout.explanation.lights.get(i));
                    let material = first.figure.objects.get(readout.object).map(|o| o.material);
                    match (terms, material) {
                        (Some(t), Some(m)) if t.n_dot_l > 0.0 => {
                            let incidence = t.n_dot_l.min(1.0).acos().to_degrees();
                            explain::lobe(ui, lobe, &m, incidence);
                        }
                        _ => {
                            ui.label("The probed light is behind the surface here: no lobe.");
                        }
                    }
                }
                None => {
                    ui.label("Probe a point to see the lobe at its angle of incidence.");
                }
            });
        egui::CollapsingHeader::new("Shader")
            .default_open(false)
            .show(ui, |ui| {
                let object = self.selection.object;
                if let Some((vertex, fragment)) = shader::glsl(&first.figure, object) {
                    if ui
                        .button("Copy GLSL")
                        .on_hover_text("Copy the vertex and fragment shader to the clipboard.")
                        .clicked()
                    {
                        ui.ctx().copy_text(format!("{vertex}\n{fragment}"));
                    }
                    ui.label("Vertex shader");
                    ui.add(
                        egui::Label::new(egui::RichText::new(vertex).monospace()).selectable(true),
                    );
                    ui.label("Fragment shader");
                    ui.add(
                        egui::Label::new(egui::RichText::new(fragment).monospace())
                            .selectable(true),
                    );
                }
            });
    }

    fn documents(&self) -> Vec<Diagram> {
        if self.compare {
            edit::compare_documents(&self.doc)
        } else {
            vec![self.doc.clone()]
        }
    }

    fn screenshot_step(&mut self, ctx: &egui::Context) {
        let rendering = self.rendering();
        let has_frame = self.frame().is_some();
        let Some(shot) = &mut self.screenshot else {
            return;
        };
        ctx.request_repaint();
        let finished = shot.result.lock().map(|r| r.is_some()).unwrap_or(true);
        if finished {
            ctx.send_viewport_cmd(egui::ViewportCommand::Close);
            return;
        }
        if shot.started.elapsed().as_secs() > 60 {
            if let Ok(mut r) = shot.result.lock() {
                *r = Some(Err("no frame was rendered within 60 s".to_owned()));
            }
            return;
        }
        if rendering || !has_frame {
            return;
        }
        shot.ready_frames += 1;
        if shot.ready_frames >= 3 && !shot.requested {
            shot.requested = true;
            let path = shot.path.clone();
            let result = Arc::clone(&shot.result);
            let waker = ctx.clone();
            ctx.request_screenshot(move |image| {
                let outcome = save_color_image(&image, &path);
                if let Ok(mut r) = result.lock() {
                    *r = Some(outcome);
                }
                waker.request_repaint();
            });
        }
    }
}

/// Writes an egui image (premultiplied RGBA) as PNG.
fn save_color_image(image: &egui::ColorImage, path: &Path) -> Result<(), String> {
    let [w, h] = image.size;
    let data: Vec<u8> = image.pixels.iter().flat_map(|c| c.to_array()).collect();
    let size = tiny_skia::IntSize::from_wh(w as u32, h as u32)
        .ok_or_else(|| "the screenshot is empty".to_owned())?;
    let pixmap = tiny_skia::Pixmap::from_vec(data, size)
        .ok_or_else(|| "the screenshot has the wrong size".to_owned())?;
    let png = pixmap.encode_png().map_err(|e| e.to_string())?;
    std::fs::write(path, png).map_err(|e| format!("cannot write {}: {e}", path.display()))
}

impl eframe::App for ShadelabApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        #[cfg(target_arch = "wasm32")]
        self.web_frame_time(_frame);
        self.show(ui);
    }

    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        if !self.remember {
            return;
        }
        storage.set_string(STORAGE_DIAGRAM, diagram::to_toml(&self.doc));
        let file = self
            .file
            .as_ref()
            .map_or(String::new(), |f| f.display().to_string());
        storage.set_string(STORAGE_FILE, file);
    }
}

/// Runs the app in a native window: with `file` open if given, else the remembered
/// document, else [`edit::default_diagram`]. With `screenshot`, renders a few frames,
/// saves a screenshot of the window there and exits (nothing is remembered then).
#[cfg(not(target_arch = "wasm32"))]
pub fn run(file: Option<PathBuf>, screenshot: Option<PathBuf>) -> Result<(), String> {
    let first = match &file {
        Some(path) => Some(ShadelabApp::open(path)?),
        None => None,
    };
    let result = Arc::new(Mutex::new(None));
    let shot = screenshot.map(|path| Screenshot {
        path,
        ready_frames: 0,
        requested: false,
        result: Arc::clone(&result),
        started: std::time::Instant::now(),
    });
    let remember = shot.is_none();
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_title("shadelab")
            .with_inner_size([1560.0, 860.0])
            .with_drag_and_drop(true),
        persist_window: remember,
        ..Default::default()
    };
    eframe::run_native(
        "shadelab",
        options,
        Box::new(move |cc| {
            cc.egui_ctx.set_theme(egui::Theme::Light);
            let mut app = match first {
                Some(app) => app,
                None if remember => ShadelabApp::restore(cc.storage),
                None => ShadelabApp::new(edit::default_diagram(), None),
            };
            app.remember = remember;
            app.screenshot = shot;
            Ok(Box::new(app))
        }),
    )
    .map_err(|e| format!("cannot open the app window: {e}"))?;
    match result.lock().map_err(|e| e.to_string())?.take() {
        Some(outcome) => outcome,
        None if remember => Ok(()),
        None => Err("the window closed before the screenshot was taken".to_owned()),
    }
}
