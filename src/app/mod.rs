//! The egui explainer app (`shadelab app`): edit a diagram document live, see it rendered
//! by the same pipeline as `shadelab render`, probe points for the equation with its
//! numbers, compare shading modes, and save the result as a diagram file.
//!
//! The state is a [`Diagram`] document plus UI state. A document with `[[panels]]` or a
//! `[sweep]` is shown as the sheet it draws; the controls edit one panel of it at a time
//! ([`sheet`]). After every change the document is resolved as a sheet, lowered and
//! rasterized by [`crate::backend::png`] at the size the view shows it (off the UI thread
//! natively, see [`render`]); while a drag goes on, half-resolution previews keep up with
//! the pointer. Probe readouts come from `Sheet::lower`, never from a second formula.
//! Document edits can be undone ([`egui::util::undoer::Undoer`]).

pub mod controls;
pub mod dialogs;
pub mod edit;
pub mod explain;
pub mod files;
pub mod glyph;
pub mod probe;
pub mod render;
pub mod shader;
pub mod sheet;
mod view;
#[cfg(target_arch = "wasm32")]
pub mod web;

use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use eframe::egui::util::undoer::{Settings as UndoSettings, Undoer};
use eframe::egui::{self, Key, KeyboardShortcut, Modifiers};

use crate::diagram::{self, CameraSpec, Diagram, PanelDocument, ReflectionSpec};
use controls::{SHADING_MODES, Selection};
use dialogs::{Chosen, FileChooser, Purpose};
use files::Files;
use probe::Anchor;
use render::Renderer;

/// The key under which the document is remembered between runs.
const STORAGE_DIAGRAM: &str = "shadelab.diagram";
/// The key under which the open file's path is remembered.
const STORAGE_FILE: &str = "shadelab.file";
/// The key under which the recent files are remembered (one path per line).
const STORAGE_RECENT: &str = "shadelab.recent";
/// How many recent files the File menu lists.
const RECENT_FILES: usize = 8;
/// Below this window width (points) a side panel, when shown, takes the view's place.
pub const NARROW: f32 = 900.0;
/// Below this window width (points) one side panel at a time sits beside the view.
pub const ONE_PANEL: f32 = 1200.0;
/// The controls panel's least width (points): its rows of a slider, a value and a label
/// fit without clipping.
const CONTROLS_WIDTH: f32 = 290.0;

/// How many side panels fit beside the view at a window's width.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum PanelRoom {
    /// Both, the scene keeping more than half of the width.
    Both,
    /// One at a time beside the view: showing one hides the other.
    One,
    /// Neither: a panel, when shown, takes the view's place.
    Neither,
}

impl PanelRoom {
    fn at(width: f32) -> Self {
        if width < NARROW {
            Self::Neither
        } else if width < ONE_PANEL {
            Self::One
        } else {
            Self::Both
        }
    }
}

/// The file name of a document that was never saved.
const UNTITLED: &str = "shadelab.toml";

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

/// Where the view drew one image: its rectangle (points) and each sheet panel's.
#[derive(Clone, Debug, PartialEq)]
pub struct ImageLayout {
    /// The whole image.
    pub rect: egui::Rect,
    /// One per panel of the image's sheet.
    pub panels: Vec<egui::Rect>,
}

/// The explainer app's state: the document, the open file and the UI state.
pub struct ShadelabApp {
    doc: Diagram,
    /// The document as opened, for "Reset view".
    opened: Diagram,
    file: Option<PathBuf>,
    /// Where Save writes without asking (`None`: Save asks, as Save as does).
    save_path: Option<PathBuf>,
    /// What documents and models are read from (see [`files`]).
    files: Files,
    selection: Selection,
    active: usize,
    panel_cache: Option<(Diagram, Result<Vec<PanelDocument>, String>)>,
    /// A sheet's size, for the layout that decides it (see `view::expected_sizes`).
    sheet_size: Option<(Diagram, egui::Vec2)>,
    compare: bool,
    status: String,
    error: Option<String>,
    renderer: Option<Renderer>,
    requested: Option<render::Request>,
    drag: Option<Drag>,
    layout: Vec<ImageLayout>,
    handles: Vec<glyph::Handle>,
    screenshot: Option<Screenshot>,
    remember: bool,
    lobe: explain::LobeView,
    undoer: Undoer<Diagram>,
    anchors: Vec<Option<Anchor>>,
    chooser: FileChooser,
    recent: Vec<PathBuf>,
    show_controls: bool,
    show_explanation: bool,
    room: PanelRoom,
    /// A click on a panel that was not the active one: probed once it is.
    pending_probe: Option<(usize, glam::Vec2)>,
    next_active: Option<usize>,
    #[cfg(target_arch = "wasm32")]
    web: web::WebState,
}

fn undoer() -> Undoer<Diagram> {
    Undoer::with_settings(UndoSettings {
        max_undos: 200,
        stable_time: 0.4,
        auto_save_interval: 10.0,
    })
}

impl ShadelabApp {
    /// An app showing `doc`, whose relative OBJ paths start from `file`'s folder (or the
    /// working folder when `file` is `None`).
    pub fn new(doc: Diagram, file: Option<PathBuf>) -> Self {
        Self {
            opened: doc.clone(),
            doc,
            save_path: file.clone(),
            file,
            files: Files::platform(),
            selection: Selection::default(),
            active: 0,
            panel_cache: None,
            sheet_size: None,
            compare: false,
            status: String::new(),
            error: None,
            renderer: None,
            requested: None,
            drag: None,
            layout: Vec::new(),
            handles: Vec::new(),
            screenshot: None,
            remember: false,
            lobe: explain::LobeView::default(),
            undoer: undoer(),
            anchors: Vec::new(),
            chooser: FileChooser::new(),
            recent: Vec::new(),
            show_controls: true,
            show_explanation: true,
            room: PanelRoom::Both,
            pending_probe: None,
            next_active: None,
            #[cfg(target_arch = "wasm32")]
            web: web::WebState::default(),
        }
    }

    /// The app as the last session left it (document, file and recent files, from
    /// eframe's storage), or [`edit::default_diagram`] when nothing readable was
    /// remembered. It remembers its own state when it closes.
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
        app.recent = recent_files(storage);
        app.remember = true;
        app
    }

    /// An app with the diagram file at `path` open (it must read, parse and resolve).
    pub fn open(path: &Path) -> Result<Self, String> {
        let doc = load_diagram(path, &Files::platform())?;
        Ok(Self::new(doc, Some(path.to_owned())))
    }

    /// Uses only the path box for file names, never a native dialog (tests; `why` is
    /// shown in the box).
    #[cfg(not(target_arch = "wasm32"))]
    pub fn without_native_dialogs(mut self, why: &str) -> Self {
        self.chooser = FileChooser::path_box_only(why);
        self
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

    /// The open file, if any.
    pub fn file(&self) -> Option<&Path> {
        self.file.as_deref()
    }

    /// The path the document resolves under: the open file, or an untitled name in the
    /// working folder.
    fn document_path(&self) -> PathBuf {
        self.file.clone().unwrap_or_else(|| PathBuf::from(UNTITLED))
    }

    /// Whether compare mode (flat | Gouraud | Phong) is on.
    pub fn compare(&self) -> bool {
        self.compare
    }

    /// The message of the last file operation.
    pub fn status(&self) -> &str {
        &self.status
    }

    /// The last error shown above the view (a file that did not open or save).
    pub fn error(&self) -> Option<&str> {
        self.error.as_deref()
    }

    /// The index of the sheet panel the controls edit and the probe reads.
    pub fn active_panel(&self) -> usize {
        self.active
    }

    /// The anchor of the document's first probe, once it has one.
    pub fn probe_anchor(&self) -> Option<Anchor> {
        self.anchors.first().copied().flatten()
    }

    /// The recent files, newest first.
    pub fn recent_files(&self) -> &[PathBuf] {
        &self.recent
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

    /// Where the view drew its images and their panels, as last drawn.
    pub fn view_layout(&self) -> &[ImageLayout] {
        &self.layout
    }

    /// The light handles as last drawn (on the active panel, or on each compare panel).
    pub fn light_handles(&self) -> &[glyph::Handle] {
        &self.handles
    }

    /// The documents of the sheet's panels (one for a one-panel diagram).
    pub fn panel_documents(&mut self) -> Result<&[PanelDocument], String> {
        let fresh = self
            .panel_cache
            .as_ref()
            .is_some_and(|(d, _)| d == &self.doc);
        if !fresh {
            self.panel_cache = Some((self.doc.clone(), sheet::panels(&self.doc)));
        }
        match &self.panel_cache {
            Some((_, Ok(panels))) => Ok(panels),
            Some((_, Err(e))) => Err(e.clone()),
            None => Err("no document".to_owned()),
        }
    }

    /// Opens the diagram file at `path` (read through [`files`]), replacing the document;
    /// a file that does not read, parse or resolve leaves everything as it was and shows
    /// why.
    pub fn open_file(&mut self, path: &Path) {
        match load_diagram(path, &self.files) {
            Ok(doc) => {
                self.replace_document(doc, Some(path.to_owned()));
                self.save_path = Some(path.to_owned());
                self.status = format!("opened {}", path.display());
                self.remember_recent(path);
            }
            Err(e) => self.failed_to_open(path, e),
        }
    }

    /// Opens the bundled lecture diagram `name` (one of [`diagram::bundled::names`]) as a
    /// template: Save then asks where to write. Natively a `diagrams/` folder in the
    /// working folder comes first (see [`files`]). Returns whether it opened.
    pub fn open_lecture_diagram(&mut self, name: &str) -> bool {
        let path = Path::new(diagram::bundled::FOLDER).join(format!("{name}.toml"));
        self.open_file(&path);
        let opened = self.file.as_deref() == Some(path.as_path()) && self.error.is_none();
        if opened {
            self.save_path = None;
        }
        opened
    }

    /// Opens a file chosen by path: an OBJ file becomes the selected object's mesh, any
    /// other file opens as a diagram.
    pub fn open_path(&mut self, path: &Path) {
        if !is_obj(path) {
            self.open_file(path);
            return;
        }
        let absolute = std::path::absolute(path).unwrap_or_else(|_| path.to_owned());
        let files = self.files.clone();
        self.open_mesh(absolute.display().to_string(), files);
    }

    /// Opens files the browser read, picked or dropped together (see
    /// [`Self::open_texts`]); a file that could not be read is named in the status.
    pub fn open_read(&mut self, read: Vec<Result<(String, String), String>>) {
        let (texts, failed): (Vec<_>, Vec<_>) = read.into_iter().partition(Result::is_ok);
        self.open_texts(texts.into_iter().flatten().collect());
        if let Some(Err(message)) = failed.into_iter().next() {
            self.status = message;
        }
    }

    /// Opens files held as `(file name, text)` (read in the browser): the last diagram
    /// (`.toml`) among them becomes the document, and OBJ files go where it refers to
    /// them. OBJ files without a diagram: the last one becomes the selected object's
    /// mesh. As with [`Self::open_file`], what does not parse or resolve changes nothing.
    pub fn open_texts(&mut self, texts: Vec<(String, String)>) {
        let (models, rest): (Vec<_>, Vec<_>) =
            texts.into_iter().partition(|(n, _)| is_obj(Path::new(n)));
        let (diagrams, others): (Vec<_>, Vec<_>) = rest
            .into_iter()
            .partition(|(n, _)| has_extension(Path::new(n), "toml"));
        if let Some((name, text)) = diagrams.last() {
            let path = PathBuf::from(name);
            let mut files = self.files.clone();
            files.insert(path.clone(), text.clone());
            if let Ok(doc) = diagram::parse(text, &path) {
                for (at, model) in files::place_models(&doc, &path, &files, &models) {
                    files.insert(at, model);
                }
            }
            match load_diagram(&path, &files) {
                Ok(doc) => {
                    self.files = files;
                    self.replace_document(doc, Some(path.clone()));
                    self.save_path = Some(path.clone());
                    self.status = format!("opened {}", path.display());
                }
                Err(e) => self.failed_to_open(&path, e),
            }
        } else if let Some((name, text)) = models.last() {
            let mut files = self.files.clone();
            files.insert(self.document_path().with_file_name(name), text.clone());
            self.open_mesh(name.clone(), files);
        }
        if let Some((name, _)) = others.first() {
            self.status =
                format!("cannot open {name}: only diagram (.toml) and OBJ (.obj) files open here");
        }
    }

    /// Makes the OBJ file `mesh` (as the document names it, read from `files`) the
    /// selected object's mesh, if the document then resolves.
    fn open_mesh(&mut self, mesh: String, files: Files) {
        let mut doc = self.doc.clone();
        let Some(object) = doc.objects.get_mut(self.selection.object) else {
            self.status = "there is no object to give the mesh to".to_owned();
            return;
        };
        object.mesh = diagram::MeshSpec::Obj(mesh.clone());
        match check_resolves(&doc, &self.document_path(), &files) {
            Ok(()) => {
                self.files = files;
                self.doc = doc;
                self.error = None;
                self.status = format!("mesh {mesh}");
            }
            Err(e) => self.failed_to_open(Path::new(&mesh), e),
        }
    }

    fn failed_to_open(&mut self, path: &Path, error: String) {
        self.status = format!("could not open {}", path.display());
        self.error = Some(error);
    }

    /// The URL fragment (without `#`) of a scene link that reopens the document exactly
    /// (see [`files::link_fragment`]).
    pub fn link_fragment(&self) -> String {
        files::link_fragment(&self.doc, &self.document_path(), &self.files)
    }

    /// Opens the scene a URL fragment carries; `Ok(false)` when it asks for none. A link
    /// that cannot be opened, or whose scene cannot be drawn, changes nothing and returns
    /// the message to show.
    pub fn open_link(&mut self, fragment: &str) -> Result<bool, String> {
        let Some(scene) = files::open_fragment(fragment)? else {
            return Ok(false);
        };
        let mut files = self.files.clone();
        for (path, text) in scene.files {
            files.insert(path, text);
        }
        check_resolves(&scene.doc, &scene.name, &files)
            .map_err(|e| format!("This link's scene cannot be drawn:\n{e}"))?;
        self.files = files;
        self.replace_document(scene.doc, Some(scene.name.clone()));
        self.save_path = None;
        self.status = format!("opened the linked scene {}", scene.name.display());
        Ok(true)
    }

    fn replace_document(&mut self, doc: Diagram, file: Option<PathBuf>) {
        self.opened = doc.clone();
        self.doc = doc;
        self.file = file;
        self.selection = Selection::default();
        self.active = 0;
        self.anchors.clear();
        self.error = None;
        self.pending_probe = None;
        self.undoer = undoer();
    }

    /// Adds `path` to the recent files, if it is a file on disk (not a bundled diagram
    /// or a file in the browser's memory).
    fn remember_recent(&mut self, path: &Path) {
        if !path.is_file() {
            return;
        }
        let path = std::path::absolute(path).unwrap_or_else(|_| path.to_owned());
        self.recent.retain(|p| p != &path);
        self.recent.insert(0, path);
        self.recent.truncate(RECENT_FILES);
    }

    /// Saves the document as a diagram file at `path` (replacing it).
    pub fn save_to(&mut self, path: &Path) -> Result<(), String> {
        let result = files::write(path, diagram::to_toml(&self.doc).as_bytes());
        self.report(&result, || {
            format!("{} {}", files::written("saved"), path.display())
        });
        if result.is_ok() {
            self.save_path = Some(path.to_owned());
            if self.file.as_deref() != Some(path) {
                self.file = Some(path.to_owned());
            }
            self.remember_recent(path);
        }
        result
    }

    /// The figure file `shadelab render` writes for the document in `format`: the same
    /// resolution (as a sheet), display list and encoder, PNG at scale 1 and SVG/PDF with
    /// the default vector options.
    pub fn export(&self, format: ExportFormat) -> Result<Vec<u8>, String> {
        let sheet = render::resolve(&self.doc, &self.document_path(), &self.files)?;
        let list = sheet.display_list();
        let options = crate::backend::VectorOptions::default();
        match format {
            ExportFormat::Png => crate::backend::png::encode(&list, 1.0)
                .ok_or_else(|| "the figure is too large to draw".to_owned()),
            ExportFormat::Svg => Ok(crate::backend::svg::encode(&list, &options).into_bytes()),
            ExportFormat::Pdf => Ok(crate::backend::pdf::encode(&list, &options)),
        }
    }

    /// Writes [`Self::export`] in `format` to `path` (replacing it).
    pub fn export_to(&mut self, format: ExportFormat, path: &Path) -> Result<(), String> {
        let result = self
            .export(format)
            .and_then(|bytes| files::write(path, &bytes));
        self.report(&result, || {
            format!("{} {}", files::written("exported"), path.display())
        });
        result
    }

    fn report(&mut self, result: &Result<(), String>, done: impl FnOnce() -> String) {
        match result {
            Ok(()) => {
                self.status = done();
                self.error = None;
            }
            Err(e) => {
                self.status = "the file was not written".to_owned();
                self.error = Some(e.clone());
            }
        }
    }

    /// Where a dialog for `purpose` starts: the document's folder and name, with the
    /// purpose's extension (natively the working folder stands in for a folder that is
    /// not on disk). In the browser it is the name of the download.
    fn suggestion(&self, purpose: Purpose) -> PathBuf {
        let document = self.document_path();
        let folder = document.parent().map(Path::to_owned).unwrap_or_default();
        #[cfg(not(target_arch = "wasm32"))]
        let folder = if self.file.is_some() && folder.is_dir() {
            folder
        } else {
            std::env::current_dir().unwrap_or(folder)
        };
        let stem = document.file_stem().unwrap_or_default().to_string_lossy();
        match purpose {
            Purpose::Open => folder.join(""),
            Purpose::Save => folder.join(format!("{stem}.toml")),
            Purpose::Export(format) => folder.join(format!("{stem}.{}", format.extension())),
        }
    }

    fn ask(&mut self, ctx: &egui::Context, purpose: Purpose) {
        let suggested = self.suggestion(purpose);
        self.chooser.ask(ctx, purpose, &suggested);
    }

    fn save_action(&mut self, ctx: &egui::Context) {
        match self.save_path.clone() {
            Some(path) => {
                let _ = self.save_to(&path);
            }
            None => self.ask(ctx, Purpose::Save),
        }
    }

    fn file_chosen(&mut self, chosen: Chosen) {
        match chosen {
            Chosen::Path(Purpose::Open, path) => self.open_path(&path),
            Chosen::Path(Purpose::Save, path) => {
                let _ = self.save_to(&path);
            }
            Chosen::Path(Purpose::Export(format), path) => {
                let _ = self.export_to(format, &path);
            }
            Chosen::Read(read) => self.open_read(read),
        }
    }

    /// Draws the whole app into `ui` and handles its input (the body of `eframe::App::ui`,
    /// callable from tests).
    pub fn show(&mut self, ui: &mut egui::Ui) {
        let ctx = ui.ctx().clone();
        if self.renderer.is_none() {
            self.renderer = Some(Renderer::new(&ctx));
        }
        for chosen in self.chooser.show(&ctx) {
            self.file_chosen(chosen);
        }
        self.undo_shortcuts(&ctx);
        let width = ui.available_width();
        let room = PanelRoom::at(width);
        if room != self.room {
            match room {
                // Collapsing: the view first, panels on demand.
                PanelRoom::Neither => {
                    self.show_controls = false;
                    self.show_explanation = false;
                }
                PanelRoom::One => {
                    self.show_controls = self.show_controls || self.room == PanelRoom::Neither;
                    self.show_explanation = self.show_explanation && !self.show_controls;
                }
                PanelRoom::Both => {
                    self.show_controls = true;
                    self.show_explanation = true;
                }
            }
            self.room = room;
        }

        let panels = self.panel_documents().map(<[PanelDocument]>::to_vec);
        let count = panels.as_ref().map_or(1, Vec::len);
        self.active = self.active.min(count.saturating_sub(1));
        let active = self.active;
        let original = panels.as_ref().ok().and_then(|p| p.get(active).cloned());
        let mut edited = original.as_ref().map(|p| p.document.clone());

        let shown_before = (self.show_controls, self.show_explanation);
        egui::Panel::top("toolbar").show(ui, |ui| self.toolbar(ui, count));
        if self.room != PanelRoom::Both && self.show_controls && self.show_explanation {
            // Only one fits: the one just shown stays.
            if shown_before.0 {
                self.show_controls = false;
            } else {
                self.show_explanation = false;
            }
        }
        if let Some(message) = self.error.clone() {
            egui::Panel::top("error").show(ui, |ui| self.error_bar(ui, &message));
        }
        if let Err(message) = &panels {
            egui::Panel::top("sheet-error").show(ui, |ui| {
                ui.colored_label(ui.visuals().error_fg_color, message);
            });
        }
        if let Some(doc) = &mut edited {
            self.shortcuts(&ctx, doc);
            self.side_panels(ui, doc, width);
        }
        let view_shown =
            !(self.room == PanelRoom::Neither && (self.show_controls || self.show_explanation));
        if view_shown {
            egui::CentralPanel::default().show(ui, |ui| {
                if let Some(doc) = &mut edited {
                    self.view(ui, doc, count);
                }
            });
        } else {
            self.layout.clear();
            self.handles.clear();
        }
        if let (Some(mut doc), Some(panel)) = (edited, original) {
            self.sync_anchors(&mut doc);
            if doc != panel.document {
                match sheet::write_back(&self.doc, &panel, &doc) {
                    Ok(written) => self.doc = written,
                    Err(e) => self.status = e,
                }
            }
        }
        if let Some(next) = self.next_active.take() {
            self.active = next;
            self.anchors.clear();
        }
        let time = ctx.input(|i| i.time);
        self.undoer.feed_state(time, &self.doc);
        if self.rendering() || self.undoer.is_in_flux() {
            ctx.request_repaint();
        }
        #[cfg(target_arch = "wasm32")]
        self.web_frame(&ctx);
        self.screenshot_step(&ctx);
    }

    fn side_panels(&mut self, ui: &mut egui::Ui, doc: &mut Diagram, width: f32) {
        if self.room == PanelRoom::Neither {
            // One panel at a time, over the whole window; its toggle brings the view back.
            if self.show_controls {
                egui::CentralPanel::default().show(ui, |ui| {
                    egui::ScrollArea::both()
                        .auto_shrink([false, false])
                        .show(ui, |ui| controls::controls(ui, doc, &mut self.selection));
                });
            } else if self.show_explanation {
                egui::CentralPanel::default().show(ui, |ui| {
                    egui::ScrollArea::both()
                        .auto_shrink([false, false])
                        .show(ui, |ui| self.explanation(ui, doc));
                });
            }
            return;
        }
        // The scene stays the largest thing: each panel takes at most about a quarter of
        // the width, a third when it is alone (they keep their widths when the window
        // shrinks, up to that).
        let alone = self.room == PanelRoom::One;
        let most = width * if alone { 0.33 } else { 0.26 };
        if self.show_controls {
            egui::Panel::left("controls")
                .default_size((width * 0.21).clamp(CONTROLS_WIDTH, 330.0))
                .size_range(CONTROLS_WIDTH..=most.max(CONTROLS_WIDTH))
                .resizable(true)
                .show(ui, |ui| {
                    egui::ScrollArea::both()
                        .auto_shrink([false, false])
                        .show(ui, |ui| controls::controls(ui, doc, &mut self.selection));
                });
        }
        if self.show_explanation {
            egui::Panel::right("explanation")
                .default_size((width * if alone { 0.32 } else { 0.22 }).clamp(250.0, 380.0))
                .size_range(240.0..=most.max(240.0))
                .resizable(true)
                .show(ui, |ui| {
                    egui::ScrollArea::both()
                        .auto_shrink([false, false])
                        .show(ui, |ui| self.explanation(ui, doc));
                });
        }
    }

    fn error_bar(&mut self, ui: &mut egui::Ui, message: &str) {
        ui.horizontal(|ui| {
            if ui.small_button("Dismiss").clicked() {
                self.error = None;
            }
            ui.colored_label(ui.visuals().error_fg_color, "The previous scene is kept:");
        });
        ui.add(
            egui::Label::new(
                egui::RichText::new(message)
                    .monospace()
                    .color(ui.visuals().error_fg_color),
            )
            .wrap(),
        );
    }

    fn toolbar(&mut self, ui: &mut egui::Ui, panels: usize) {
        let ctx = ui.ctx().clone();
        egui::MenuBar::new().ui(ui, |ui| {
            let file = ui.menu_button("File", |ui| self.file_menu(ui, &ctx));
            self.target(ui, "file", &file.response);
            let edit = ui.menu_button("Edit", |ui| {
                let undo = ui.add_enabled(
                    self.undoer.has_undo(&self.doc),
                    egui::Button::new("Undo").shortcut_text("Ctrl+Z"),
                );
                self.target(ui, "undo", &undo);
                if undo.clicked() {
                    self.undo();
                }
                let redo = ui.add_enabled(
                    self.undoer.has_redo(&self.doc),
                    egui::Button::new("Redo").shortcut_text("Ctrl+Shift+Z"),
                );
                self.target(ui, "redo", &redo);
                if redo.clicked() {
                    self.redo();
                }
            });
            self.target(ui, "edit", &edit.response);
            let view = ui.menu_button("View", |ui| {
                let controls = ui.checkbox(&mut self.show_controls, "Controls panel");
                self.target(ui, "show-controls", &controls);
                let explanation = ui.checkbox(&mut self.show_explanation, "Explanation panel");
                self.target(ui, "show-explanation", &explanation);
                let compare = ui.checkbox(&mut self.compare, "Compare flat, Gouraud, Phong (C)");
                self.target(ui, "show-compare", &compare);
                let reset = ui.button("Reset view");
                self.target(ui, "menu-reset-view", &reset);
                if reset.clicked() {
                    self.reset_view();
                }
            });
            self.target(ui, "view-menu", &view.response);
            ui.separator();
            let controls = ui
                .toggle_value(&mut self.show_controls, "Controls")
                .on_hover_text("Show or hide the controls panel.");
            self.target(ui, "controls", &controls);
            let explanation = ui
                .toggle_value(&mut self.show_explanation, "Explanation")
                .on_hover_text("Show or hide the probe readout, lobe and shader panel.");
            self.target(ui, "explanation", &explanation);
            if self.room != PanelRoom::Neither {
                let compare = ui.toggle_value(&mut self.compare, "Compare").on_hover_text(
                    "Show flat, Gouraud and Phong shading side by side with the same settings (key C).",
                );
                self.target(ui, "compare", &compare);
                let reset = ui
                    .button("Reset view")
                    .on_hover_text("Put the camera back where the file (or the default scene) has it.");
                self.target(ui, "reset-view", &reset);
                if reset.clicked() {
                    self.reset_view();
                }
            }
            if panels > 1 {
                ui.separator();
                ui.label(format!("panel {} of {panels}", self.active + 1))
                    .on_hover_text("Click a panel in the view to edit and probe it.");
            }
            ui.separator();
            ui.add(egui::Label::new(&self.status).truncate());
        });
    }

    fn file_menu(&mut self, ui: &mut egui::Ui, ctx: &egui::Context) {
        let open = ui
            .add(egui::Button::new("Open…").shortcut_text("Ctrl+O"))
            .on_hover_text(
                "Open a diagram (.toml), or an OBJ file as the selected object's mesh (or drop \
                 one on the window). In the browser, pick a diagram and its OBJ files together.",
            );
        self.target(ui, "open", &open);
        if open.clicked() {
            self.ask(ctx, Purpose::Open);
        }
        // Files in the browser's memory cannot be reopened by name later.
        #[cfg(not(target_arch = "wasm32"))]
        ui.menu_button("Open recent", |ui| {
            if self.recent.is_empty() {
                ui.weak("No recent files");
            }
            for path in self.recent.clone() {
                if ui.button(path.display().to_string()).clicked() {
                    self.open_file(&path);
                }
            }
        });
        let lecture = ui.menu_button("Lecture diagrams", |ui| {
            let names: Vec<&str> = diagram::bundled::names().collect();
            // As many columns as the window's height needs.
            let rows = ((ui.ctx().content_rect().height() - 80.0) / 24.0).max(4.0) as usize;
            let per_column = rows.min(names.len().div_ceil(2)).max(1);
            ui.horizontal_top(|ui| {
                for column in names.chunks(per_column) {
                    ui.vertical(|ui| {
                        for name in column {
                            let item = ui.button(*name);
                            self.target(ui, &format!("diagram-{name}"), &item);
                            if item.clicked() && self.open_lecture_diagram(name) {
                                // The address bar links to what is shown.
                                #[cfg(target_arch = "wasm32")]
                                web::replace_fragment(&format!("diagram={name}"));
                            }
                        }
                    });
                }
            });
        });
        let lecture = lecture
            .response
            .on_hover_text("Open one of the lecture's figures; Save then asks where to keep it.");
        self.target(ui, "lecture-diagrams", &lecture);
        ui.separator();
        let (save_label, export_label) = if cfg!(target_arch = "wasm32") {
            ("Download diagram (.toml)", "Download")
        } else {
            ("Save", "Export")
        };
        let save = ui
            .add(egui::Button::new(save_label).shortcut_text("Ctrl+S"))
            .on_hover_text("The scene as a diagram file that `shadelab render` draws identically.");
        self.target(ui, "save", &save);
        if save.clicked() {
            self.save_action(ctx);
        }
        #[cfg(not(target_arch = "wasm32"))]
        if ui
            .add(egui::Button::new("Save as…").shortcut_text("Ctrl+Shift+S"))
            .clicked()
        {
            self.ask(ctx, Purpose::Save);
        }
        ui.separator();
        for format in ExportFormat::ALL {
            let ellipsis = if cfg!(target_arch = "wasm32") {
                ""
            } else {
                "…"
            };
            let label = format!(
                "{export_label} {}{ellipsis}",
                format.extension().to_uppercase()
            );
            let mut button = egui::Button::new(label);
            if format == ExportFormat::Png {
                button = button.shortcut_text("Ctrl+E");
            }
            let item = ui
                .add(button)
                .on_hover_text("The figure exactly as `shadelab render` writes it.");
            self.target(ui, &format!("export-{}", format.extension()), &item);
            if item.clicked() {
                self.ask(ctx, Purpose::Export(format));
            }
        }
        #[cfg(target_arch = "wasm32")]
        {
            ui.separator();
            let copy = ui.button("Copy link").on_hover_text(
                "Copy a link that opens this exact scene (it also goes into the address bar).",
            );
            self.target(ui, "copy-link", &copy);
            if copy.clicked() {
                self.copy_link(ctx);
            }
        }
    }

    /// Names the rectangle of `response`, drawn in `ui`, in the page state the browser
    /// test reads (see [`web`]); nothing natively. Not while `ui` is a popup's sizing
    /// pass: that pass is invisible and takes no clicks, so a click at the rectangle it
    /// reports would land on nothing and close the menu.
    fn target(&mut self, _ui: &egui::Ui, _name: &str, _response: &egui::Response) {
        #[cfg(target_arch = "wasm32")]
        if !_ui.is_sizing_pass() {
            self.web.target(_name, _response.rect);
        }
    }

    /// Undoes the last document edit (Ctrl+Z).
    pub fn undo(&mut self) {
        if let Some(previous) = self.undoer.undo(&self.doc) {
            self.doc = previous.clone();
            self.status = "undone".to_owned();
        }
    }

    /// Redoes the last undone edit (Ctrl+Shift+Z).
    pub fn redo(&mut self) {
        if let Some(next) = self.undoer.redo(&self.doc) {
            self.doc = next.clone();
            self.status = "redone".to_owned();
        }
    }

    /// Puts the active panel's camera back where the opened document has it.
    pub fn reset_view(&mut self) {
        let Ok(opened) = sheet::panels(&self.opened) else {
            return;
        };
        let Some(camera) = opened
            .get(self.active)
            .or(opened.first())
            .map(|p| p.document.camera.clone())
        else {
            return;
        };
        self.set_camera(camera);
    }

    fn set_camera(&mut self, camera: CameraSpec) {
        let Ok(panels) = self.panel_documents().map(<[PanelDocument]>::to_vec) else {
            return;
        };
        let Some(panel) = panels.get(self.active) else {
            return;
        };
        let mut edited = panel.document.clone();
        edited.camera = camera;
        self.sync_anchors(&mut edited);
        match sheet::write_back(&self.doc, panel, &edited) {
            Ok(doc) => self.doc = doc,
            Err(e) => self.status = e,
        }
    }

    fn undo_shortcuts(&mut self, ctx: &egui::Context) {
        let command = |key| KeyboardShortcut::new(Modifiers::COMMAND, key);
        let shifted = |key| KeyboardShortcut::new(Modifiers::COMMAND | Modifiers::SHIFT, key);
        // The longer shortcuts first: consuming Ctrl+Z would also take Ctrl+Shift+Z.
        if ctx.input_mut(|i| {
            i.consume_shortcut(&shifted(Key::Z)) || i.consume_shortcut(&command(Key::Y))
        }) {
            self.redo();
        }
        if ctx.input_mut(|i| i.consume_shortcut(&command(Key::Z))) {
            self.undo();
        }
        if ctx.input_mut(|i| i.consume_shortcut(&shifted(Key::S))) {
            self.ask(ctx, Purpose::Save);
        }
        if ctx.input_mut(|i| i.consume_shortcut(&command(Key::S))) {
            self.save_action(ctx);
        }
        if ctx.input_mut(|i| i.consume_shortcut(&command(Key::O))) {
            self.ask(ctx, Purpose::Open);
        }
        if ctx.input_mut(|i| i.consume_shortcut(&command(Key::E))) {
            self.ask(ctx, Purpose::Export(ExportFormat::Png));
        }
    }

    fn shortcuts(&mut self, ctx: &egui::Context, doc: &mut Diagram) {
        if ctx.egui_wants_keyboard_input() {
            return;
        }
        let keys = [Key::F, Key::G, Key::P, Key::T, Key::W];
        for (key, (mode, _, _)) in keys.into_iter().zip(SHADING_MODES) {
            if ctx.input_mut(|i| i.consume_key(Modifiers::NONE, key))
                && let Some(object) = doc.objects.get_mut(self.selection.object)
            {
                edit::set_shading(object, mode);
            }
        }
        if ctx.input_mut(|i| i.consume_key(Modifiers::NONE, Key::B))
            && let Some(object) = doc.objects.get_mut(self.selection.object)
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

    /// Keeps anchored probes on their surface points: where the camera (or the object)
    /// moved, the probe position follows; a probe moved by anything else loses its
    /// anchor and gets a new one from the next frame.
    fn sync_anchors(&mut self, doc: &mut Diagram) {
        self.anchors.resize(doc.probes.len(), None);
        for (j, anchor) in self.anchors.iter_mut().enumerate() {
            let Some(a) = anchor else { continue };
            if a.at != doc.probes[j].at {
                *anchor = None;
                continue;
            }
            if let Some(at) = a.project(doc)
                && at != a.at
            {
                doc.probes[j].at = at;
                a.at = at;
            }
        }
    }

    /// Anchors probes that have none from what the last frame found at them.
    fn anchor_from_frame(&mut self, doc: &Diagram) {
        let Some(frame) = self.frame() else { return };
        let Ok(images) = &frame.images else { return };
        let Some(image) = images.first() else { return };
        // Only a frame of this document (not one drawn before a file was opened).
        let drawn_doc = frame.documents.first();
        let current = if self.compare {
            edit::compare_documents(doc).into_iter().next()
        } else {
            Some(self.doc.clone())
        };
        if drawn_doc != current.as_ref() {
            return;
        }
        let panel = if self.compare { 0 } else { self.active };
        let (Some(placed), Some(result)) = (image.sheet.panels.get(panel), image.panels.get(panel))
        else {
            return;
        };
        let mut found = Vec::new();
        for (j, probe) in doc.probes.iter().enumerate() {
            if self.anchors.get(j).copied().flatten().is_some() {
                continue;
            }
            let drawn_at = placed
                .figure
                .probes
                .iter()
                .map(|p| p.at)
                .collect::<Vec<_>>();
            let same_place = result.probes.get(j).and_then(Option::as_ref).filter(|r| {
                let wanted = glam::Vec2::new(probe.at[0] as f32, probe.at[1] as f32);
                r.screen == wanted && drawn_at.contains(&wanted)
            });
            if let Some(readout) = same_place
                && let Some(anchor) = Anchor::from_readout(&placed.figure, readout, probe.at)
            {
                found.push((j, anchor));
            }
        }
        self.anchors.resize(doc.probes.len(), None);
        for (j, anchor) in found {
            self.anchors[j] = Some(anchor);
        }
    }

    fn explanation(&mut self, ui: &mut egui::Ui, doc: &mut Diagram) {
        let Some(frame) = self.frame().cloned() else {
            ui.label("Rendering…");
            return;
        };
        let Ok(images) = &frame.images else { return };
        let (image, panel) = if self.compare {
            (images.len().saturating_sub(1), 0)
        } else {
            (0, self.active)
        };
        let Some((placed, result)) = images
            .get(image)
            .and_then(|i| Some((i.sheet.panels.get(panel)?, i.panels.get(panel)?)))
        else {
            return;
        };
        let figure = &placed.figure;
        let readout = result.probes.first().and_then(Option::as_ref);
        let arrows = figure.probes.first().map(|p| p.light);
        egui::CollapsingHeader::new("Probe readout")
            .default_open(true)
            .show(ui, |ui| {
                if self.compare {
                    let readouts: Vec<_> = images
                        .iter()
                        .map(|i| i.panels.first().and_then(|p| p.probes.first()?.as_ref()))
                        .collect();
                    explain::compare_readouts(ui, &readouts);
                    ui.separator();
                }
                if doc.probes.is_empty() {
                    ui.label("Click the object in the view to probe a point.");
                    return;
                }
                if result.hidden_probes.first() == Some(&true) {
                    ui.label(
                        "The probe's point has turned away from the camera or lies behind \
                         another surface; orbit back, or click the object to probe again.",
                    );
                    return;
                }
                let Some(readout) = readout else {
                    ui.label("The probe misses every object; click on the object.");
                    return;
                };
                ui.label(format!(
                    "Probe on object {} at ({:.1}, {:.1})",
                    readout.object + 1,
                    readout.screen.x,
                    readout.screen.y
                ));
                self.light_choice(ui, doc, figure, readout);
                explain::readout(ui, figure, readout, arrows);
            });
        egui::CollapsingHeader::new("Reflection lobe")
            .default_open(true)
            .show(ui, |ui| match readout {
                Some(readout) => {
                    let terms = arrows.and_then(|i| readout.explanation.lights.get(i));
                    let material = figure.objects.get(readout.object).map(|o| o.material);
                    match (terms, material) {
                        (Some(t), Some(m)) if t.n_dot_l > 0.0 => {
                            let incidence = t.n_dot_l.min(1.0).acos().to_degrees();
                            let name = arrows.map_or(String::new(), |i| {
                                explain::light_name(&figure.lights[i], i)
                            });
                            ui.label(format!("For {name}, at {incidence:.1}° incidence"));
                            explain::lobe(ui, &mut self.lobe, &m, incidence);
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
                if let Some((vertex, fragment)) = shader::glsl(figure, object) {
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
        ui.separator();
        if let Some(image) = images.first() {
            ui.weak(format!(
                "Last frame: {:.1} ms, {}×{} px",
                frame.millis, image.image.size[0], image.image.size[1]
            ));
        }
    }

    /// The menu of the light the probe explains, each with what it adds at the point.
    fn light_choice(
        &mut self,
        ui: &mut egui::Ui,
        doc: &mut Diagram,
        figure: &crate::Figure,
        readout: &crate::shading::ProbeReadout,
    ) {
        let Some(probe) = doc.probes.first_mut() else {
            return;
        };
        let Some(current) = figure.probes.first().map(|p| p.light) else {
            return;
        };
        let strongest = probe::strongest_light(figure, readout);
        let label = |i: usize| {
            let t = &readout.explanation.lights[i];
            let mut text = format!(
                "{} adds {}",
                explain::light_name(&figure.lights[i], i),
                explain::num((t.diffuse + t.specular).element_sum() / 3.0)
            );
            if strongest == Some(i) {
                text.push_str(" (strongest)");
            }
            text
        };
        let directed: Vec<usize> = (0..figure.lights.len())
            .filter(|&i| !matches!(figure.lights[i].kind, crate::lighting::LightKind::Ambient))
            .collect();
        if directed.is_empty() {
            return;
        }
        let mut chosen = current;
        ui.horizontal(|ui| {
            ui.label("Arrows and lobe for");
            egui::ComboBox::from_id_salt("probe-light")
                .selected_text(explain::light_name(&figure.lights[current], current))
                .show_ui(ui, |ui| {
                    for &i in &directed {
                        ui.selectable_value(&mut chosen, i, label(i));
                    }
                })
                .response
                .on_hover_text(
                    "The light whose L, R and H the probe draws and whose lobe is shown; a new \
                     probe starts with the light that adds most at its point.",
                );
        });
        if chosen != current {
            probe.light = Some(chosen);
        }
    }

    fn screenshot_step(&mut self, ctx: &egui::Context) {
        let rendering = self.rendering();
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
        // A document that cannot be drawn shows its error: that is the screenshot then.
        if rendering {
            shot.ready_frames = 0;
            return;
        }
        shot.ready_frames += 1;
        if shot.ready_frames >= 3 && !shot.requested {
            shot.requested = true;
            // What the screenshot shows, for scripts and the real-window test.
            let ppp = ctx.pixels_per_point();
            let scale = self.requested.as_ref().map_or(0.0, |r| r.scale);
            for (i, l) in self.layout.iter().enumerate() {
                eprintln!(
                    "shadelab: image {i} at ({:.0}, {:.0}) px, {:.0}×{:.0} px, scale {scale}",
                    l.rect.min.x * ppp,
                    l.rect.min.y * ppp,
                    l.rect.width() * ppp,
                    l.rect.height() * ppp,
                );
            }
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

/// The recent files remembered in `storage`.
fn recent_files(storage: Option<&dyn eframe::Storage>) -> Vec<PathBuf> {
    storage
        .and_then(|s| s.get_string(STORAGE_RECENT))
        .map(|text| {
            text.lines()
                .filter(|l| !l.is_empty())
                .map(PathBuf::from)
                .collect()
        })
        .unwrap_or_default()
}

/// Reads (through `files`), parses and resolves a diagram file (as a sheet, so files
/// with panels open); the error names the file, line and column.
fn load_diagram(path: &Path, files: &Files) -> Result<diagram::Diagram, String> {
    let source = files.read_diagram(path)?;
    let doc = diagram::parse(&source, path).map_err(|e| e.to_string())?;
    diagram::resolve_sheet(&doc, &source, path, files).map_err(|e| e.to_string())?;
    Ok(doc)
}

/// Whether `doc`, opened at `path`, resolves with `files`; the error names the file (an
/// OBJ file it reads, say), line and column.
fn check_resolves(doc: &Diagram, path: &Path, files: &Files) -> Result<(), String> {
    let source = diagram::to_toml(doc);
    diagram::resolve_sheet(doc, &source, path, files)
        .map(drop)
        .map_err(|e| e.to_string())
}

/// Whether `path` ends in `.extension` (in any case).
fn has_extension(path: &Path, extension: &str) -> bool {
    path.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case(extension))
}

fn is_obj(path: &Path) -> bool {
    has_extension(path, "obj")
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
    files::write(path, &png)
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
        let recent: Vec<String> = self
            .recent
            .iter()
            .map(|p| p.display().to_string())
            .collect();
        storage.set_string(STORAGE_RECENT, recent.join("\n"));
    }
}

/// How `shadelab app` starts.
#[derive(Clone, Debug, Default)]
pub struct RunOptions {
    /// A diagram file to open (else the remembered document, else the default scene).
    pub file: Option<PathBuf>,
    /// Render a few frames, save a screenshot of the window there and exit: the app as it
    /// starts on a new machine (nothing of earlier sessions is read, nothing is remembered).
    pub screenshot: Option<PathBuf>,
    /// The window's inner size in points (default: as the last session left it, else
    /// 1400 × 860).
    pub size: Option<[f32; 2]>,
}

/// Runs the app in a native window (see [`RunOptions`]).
#[cfg(not(target_arch = "wasm32"))]
pub fn run(options: RunOptions) -> Result<(), String> {
    let first = match &options.file {
        Some(path) => Some(ShadelabApp::open(path)?),
        None => None,
    };
    let result = Arc::new(Mutex::new(None));
    let shot = options.screenshot.map(|path| Screenshot {
        path,
        ready_frames: 0,
        requested: false,
        result: Arc::clone(&result),
        started: std::time::Instant::now(),
    });
    let remember = shot.is_none();
    // A screenshot shows the app as it starts on a new machine: eframe's state of earlier
    // sessions (window size, panel widths, zoom) is not read, and its own is thrown away.
    let scratch = (shot.as_ref()).map(|_| {
        std::env::temp_dir().join(format!("shadelab-screenshot-{}.ron", std::process::id()))
    });
    let native = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_title("shadelab")
            .with_inner_size(options.size.unwrap_or([1400.0, 860.0]))
            .with_min_inner_size([320.0, 320.0])
            .with_drag_and_drop(true),
        persist_window: remember && options.size.is_none(),
        persistence_path: scratch.clone(),
        ..Default::default()
    };
    let run = eframe::run_native(
        "shadelab",
        native,
        Box::new(move |cc| {
            cc.egui_ctx.set_theme(egui::Theme::Light);
            let mut app = match first {
                Some(mut app) => {
                    if remember {
                        app.recent = recent_files(cc.storage);
                        if let Some(path) = app.file.clone() {
                            app.remember_recent(&path);
                        }
                    }
                    app
                }
                None if remember => ShadelabApp::restore(cc.storage),
                None => ShadelabApp::new(edit::default_diagram(), None),
            };
            app.remember = remember;
            app.screenshot = shot;
            // eframe sizes the window as the last session left it, if it saved one,
            // whatever the viewport asks for: an explicit size is set again.
            if let Some(size) = options.size {
                cc.egui_ctx
                    .send_viewport_cmd(egui::ViewportCommand::InnerSize(size.into()));
            }
            Ok(Box::new(app))
        }),
    );
    if let Some(scratch) = scratch {
        let _ = std::fs::remove_file(scratch);
    }
    run.map_err(|e| format!("cannot open the app window: {e}"))?;
    match result.lock().map_err(|e| e.to_string())?.take() {
        Some(outcome) => outcome,
        None if remember => Ok(()),
        None => Err("the window closed before the screenshot was taken".to_owned()),
    }
}
