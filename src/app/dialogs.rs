//! Choosing files: the one place the app asks the user which file, on every platform.
//! What a file holds is read and written through [`super::files`]; this module only
//! finds out which one.
//!
//! - Natively the platform's own dialog opens (the `rfd` crate: on Linux through the
//!   desktop portal, or zenity). Where none can open (no portal, no zenity, or a dialog
//!   that fails at once) a path box in a small window takes its place and says why. Writing
//!   never replaces an existing file the user has not confirmed (the native save dialog
//!   asks itself; the path box asks). Files dropped on the window arrive as paths.
//! - In the browser, Open is the page's file picker, and files dropped on the page are read
//!   the same way; both arrive, asynchronously, as names and texts. Save and Export ask
//!   nothing: the file is a download, and the name the dialog would suggest is the one
//!   it gets ([`super::files::write`]).

use std::path::{Path, PathBuf};

use eframe::egui;

use super::ExportFormat;

/// Why a file is being chosen.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Purpose {
    /// A diagram (or an OBJ mesh for the selected object) to open.
    Open,
    /// Where to save the diagram.
    Save,
    /// Where to export the figure in a format.
    Export(ExportFormat),
}

/// What the user chose.
#[derive(Debug)]
pub enum Chosen {
    /// A file for the purpose: picked in a native dialog, typed into the path box or
    /// dropped on the window (natively, always [`Purpose::Open`]); in the browser, the
    /// name of the download for Save and Export.
    Path(Purpose, PathBuf),
    /// Files the browser read, picked or dropped together: `(file name, text)` each, or
    /// why one could not be read.
    Read(Vec<Result<(String, String), String>>),
}

/// Asks for files (see the module docs) and collects what was chosen or dropped.
pub struct FileChooser {
    #[cfg(not(target_arch = "wasm32"))]
    native: native::Chooser,
    #[cfg(target_arch = "wasm32")]
    browser: browser::Chooser,
}

impl FileChooser {
    /// A chooser with the platform's own dialogs where they can open.
    pub fn new() -> Self {
        Self {
            #[cfg(not(target_arch = "wasm32"))]
            native: native::Chooser::new(),
            #[cfg(target_arch = "wasm32")]
            browser: browser::Chooser::default(),
        }
    }

    /// A chooser that only shows the path box (tests, or a desktop whose dialogs fail);
    /// `why` is shown in it.
    #[cfg(not(target_arch = "wasm32"))]
    pub fn path_box_only(why: &str) -> Self {
        Self {
            native: native::Chooser::path_box_only(why),
        }
    }

    /// Asks for a file for `purpose`, starting at `suggested` (a folder and file name).
    /// Nothing happens while another question waits for the user.
    pub fn ask(&mut self, ctx: &egui::Context, purpose: Purpose, suggested: &Path) {
        #[cfg(not(target_arch = "wasm32"))]
        self.native.ask(ctx, purpose, suggested);
        #[cfg(target_arch = "wasm32")]
        self.browser.ask(ctx, purpose, suggested);
    }

    /// Shows what waits for the user (the path box, a hint while files are dragged over
    /// the window) and returns what was chosen or dropped since the last frame.
    pub fn show(&mut self, ctx: &egui::Context) -> Vec<Chosen> {
        drop_hint(ctx);
        #[cfg(not(target_arch = "wasm32"))]
        return self.native.show(ctx);
        #[cfg(target_arch = "wasm32")]
        return self.browser.show(ctx);
    }
}

impl Default for FileChooser {
    fn default() -> Self {
        Self::new()
    }
}

/// Darkens the window and says what a drop does while files are dragged over it.
fn drop_hint(ctx: &egui::Context) {
    if ctx.input(|i| i.raw.hovered_files.is_empty()) {
        return;
    }
    let painter = ctx.layer_painter(egui::LayerId::new(
        egui::Order::Foreground,
        egui::Id::unique("shadelab-drop-hint"),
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

#[cfg(not(target_arch = "wasm32"))]
mod native {
    //! rfd's dialogs on a thread of their own (so the window keeps drawing), the path
    //! box, and files dropped on the window.

    use std::path::{Path, PathBuf};
    use std::sync::mpsc::{Receiver, TryRecvError, channel};
    use std::time::{Duration, Instant};

    use eframe::egui;

    use super::{Chosen, ExportFormat, Purpose};

    /// A dialog that closes sooner than this without a file most likely never opened.
    const FAILED_WITHIN: Duration = Duration::from_millis(300);

    impl Purpose {
        fn writes(self) -> bool {
            !matches!(self, Purpose::Open)
        }

        fn title(self) -> &'static str {
            match self {
                Purpose::Open => "Open a diagram",
                Purpose::Save => "Save the diagram as",
                Purpose::Export(ExportFormat::Png) => "Export the figure as PNG",
                Purpose::Export(ExportFormat::Svg) => "Export the figure as SVG",
                Purpose::Export(ExportFormat::Pdf) => "Export the figure as PDF",
            }
        }

        fn extension(self) -> &'static str {
            match self {
                Purpose::Open | Purpose::Save => "toml",
                Purpose::Export(format) => format.extension(),
            }
        }
    }

    /// The path box shown where no dialog is available.
    struct PathBox {
        purpose: Purpose,
        text: String,
        /// Why there is no dialog, or what went wrong with the last path.
        message: String,
        /// The typed file exists; the user is asked to confirm replacing it.
        confirm: Option<PathBuf>,
    }

    pub struct Chooser {
        /// `Err(why)` where no native dialog can open.
        dialogs: Result<(), String>,
        path_box: Option<PathBox>,
        pending: Option<Pending>,
    }

    impl Chooser {
        pub fn new() -> Self {
            Self {
                dialogs: native_dialogs(),
                path_box: None,
                pending: None,
            }
        }

        pub fn path_box_only(why: &str) -> Self {
            Self {
                dialogs: Err(why.to_owned()),
                ..Self::new()
            }
        }

        pub fn ask(&mut self, ctx: &egui::Context, purpose: Purpose, suggested: &Path) {
            if self.path_box.is_some() || self.pending.is_some() {
                return;
            }
            match &self.dialogs {
                Ok(()) => self.pending = Some(Pending::start(ctx, purpose, suggested)),
                Err(why) => {
                    let why = why.clone();
                    self.show_path_box(purpose, suggested, why);
                }
            }
        }

        fn show_path_box(&mut self, purpose: Purpose, suggested: &Path, message: String) {
            self.path_box = Some(PathBox {
                purpose,
                text: suggested.display().to_string(),
                message,
                confirm: None,
            });
        }

        pub fn show(&mut self, ctx: &egui::Context) -> Vec<Chosen> {
            let mut chosen: Vec<Chosen> = ctx
                .input(|i| i.raw.dropped_files.clone())
                .into_iter()
                .map(|file| file.path().to_owned())
                .filter(|path| !path.as_os_str().is_empty())
                .map(|path| Chosen::Path(Purpose::Open, path))
                .collect();
            chosen.extend(self.poll_dialog());
            chosen.extend(self.path_box(ctx));
            chosen
        }

        fn poll_dialog(&mut self) -> Option<Chosen> {
            let pending = self.pending.as_ref()?;
            let purpose = pending.purpose;
            match pending.poll() {
                Poll::Waiting => None,
                Poll::Chosen(path) => {
                    self.pending = None;
                    Some(Chosen::Path(purpose, with_extension(path, purpose)))
                }
                Poll::Cancelled => {
                    self.pending = None;
                    None
                }
                Poll::Failed(suggested) => {
                    self.pending = None;
                    let why = "The file dialog did not open (this desktop may lack \
                               xdg-desktop-portal and zenity)";
                    self.dialogs = Err(why.to_owned());
                    self.show_path_box(purpose, &suggested, why.to_owned());
                    None
                }
            }
        }

        fn path_box(&mut self, ctx: &egui::Context) -> Option<Chosen> {
            let path_box = self.path_box.as_mut()?;
            let mut chosen = None;
            let mut close = false;
            egui::Window::new(path_box.purpose.title())
                .collapsible(false)
                .resizable(false)
                .anchor(egui::Align2::CENTER_TOP, egui::vec2(0.0, 60.0))
                .show(ctx, |ui| {
                    if !path_box.message.is_empty() {
                        ui.label(format!(
                            "{}: type the file's path instead.",
                            path_box.message
                        ));
                    }
                    let field = ui.horizontal(|ui| {
                        ui.label("Path");
                        ui.add(
                            egui::TextEdit::singleline(&mut path_box.text)
                                .desired_width(380.0)
                                .hint_text("folder/name.toml"),
                        )
                    });
                    let typed = field.inner;
                    if typed.changed() {
                        path_box.confirm = None;
                    }
                    let enter = typed.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter));
                    ui.horizontal(|ui| {
                        if let Some(existing) = path_box.confirm.clone() {
                            ui.colored_label(
                                ui.visuals().warn_fg_color,
                                format!("{} exists.", existing.display()),
                            );
                            if ui.button("Replace").clicked() {
                                chosen = Some(Chosen::Path(path_box.purpose, existing));
                                close = true;
                            }
                        } else {
                            let verb = if path_box.purpose.writes() {
                                "Save"
                            } else {
                                "Open"
                            };
                            if ui.button(verb).clicked() || enter {
                                let path = with_extension(
                                    PathBuf::from(path_box.text.trim()),
                                    path_box.purpose,
                                );
                                if path.as_os_str().is_empty() {
                                    path_box.message = "No path given".to_owned();
                                } else if path_box.purpose.writes() && path.exists() {
                                    path_box.confirm = Some(path);
                                } else {
                                    chosen = Some(Chosen::Path(path_box.purpose, path));
                                    close = true;
                                }
                            }
                        }
                        if ui.button("Cancel").clicked() {
                            close = true;
                        }
                    });
                });
            if close {
                self.path_box = None;
            }
            chosen
        }
    }

    /// `path` with the purpose's extension when it has none.
    fn with_extension(path: PathBuf, purpose: Purpose) -> PathBuf {
        if path.extension().is_some() || path.as_os_str().is_empty() {
            path
        } else {
            path.with_extension(purpose.extension())
        }
    }

    /// Whether native dialogs can open here, and why not.
    fn native_dialogs() -> Result<(), String> {
        if std::env::var_os("SHADELAB_NO_DIALOGS").is_some() {
            return Err("File dialogs are off (SHADELAB_NO_DIALOGS)".to_owned());
        }
        if cfg!(all(unix, not(target_os = "macos"))) {
            // The portal is reached over the session bus; zenity is rfd's fallback.
            let bus = std::env::var_os("DBUS_SESSION_BUS_ADDRESS").is_some()
                || std::env::var_os("XDG_RUNTIME_DIR")
                    .is_some_and(|dir| Path::new(&dir).join("bus").exists());
            let zenity = std::env::var_os("PATH")
                .is_some_and(|p| std::env::split_paths(&p).any(|d| d.join("zenity").is_file()));
            if !bus && !zenity {
                return Err(
                    "No file dialog here (no desktop portal on a session bus, and no zenity)"
                        .to_owned(),
                );
            }
        }
        Ok(())
    }

    /// A native dialog waiting for the user.
    struct Pending {
        purpose: Purpose,
        suggested: PathBuf,
        started: Instant,
        result: Receiver<Option<PathBuf>>,
    }

    enum Poll {
        Waiting,
        Chosen(PathBuf),
        Cancelled,
        /// The dialog could not open; carries the suggested path for the path box.
        Failed(PathBuf),
    }

    impl Pending {
        fn start(ctx: &egui::Context, purpose: Purpose, suggested: &Path) -> Self {
            let (send, result) = channel();
            let mut dialog = rfd::AsyncFileDialog::new().set_title(purpose.title());
            dialog = match purpose {
                Purpose::Open => dialog
                    .add_filter("shadelab diagram or OBJ mesh", &["toml", "obj"])
                    .add_filter("shadelab diagram", &["toml"])
                    .add_filter("OBJ mesh (for the selected object)", &["obj"]),
                Purpose::Save => dialog.add_filter("shadelab diagram", &["toml"]),
                Purpose::Export(format) => dialog.add_filter("figure", &[format.extension()]),
            };
            if let Some(folder) = suggested.parent().filter(|f| f.is_dir()) {
                dialog = dialog.set_directory(folder);
            }
            if purpose.writes()
                && let Some(name) = suggested.file_name()
            {
                dialog = dialog.set_file_name(name.to_string_lossy());
            }
            let waker = ctx.clone();
            // If the thread cannot start, the dropped sender polls as a failed dialog.
            let _ = std::thread::Builder::new()
                .name("shadelab-file-dialog".into())
                .spawn(move || {
                    let file = pollster::block_on(async {
                        match purpose {
                            Purpose::Open => dialog.pick_file().await,
                            Purpose::Save | Purpose::Export(_) => dialog.save_file().await,
                        }
                    });
                    let _ = send.send(file.map(|f| f.path().to_owned()));
                    waker.request_repaint();
                });
            Self {
                purpose,
                suggested: suggested.to_owned(),
                started: Instant::now(),
                result,
            }
        }

        fn poll(&self) -> Poll {
            match self.result.try_recv() {
                Ok(Some(path)) => Poll::Chosen(path),
                Ok(None) if self.started.elapsed() < FAILED_WITHIN => {
                    Poll::Failed(self.suggested.clone())
                }
                Ok(None) => Poll::Cancelled,
                Err(TryRecvError::Empty) => Poll::Waiting,
                Err(TryRecvError::Disconnected) => Poll::Failed(self.suggested.clone()),
            }
        }
    }
}

#[cfg(target_arch = "wasm32")]
mod browser {
    //! The page's file picker and files dropped on the page, read asynchronously into an
    //! inbox that the next frame empties.

    use std::cell::RefCell;
    use std::path::Path;
    use std::rc::Rc;

    use eframe::egui;
    use wasm_bindgen::JsCast as _;
    use wasm_bindgen::prelude::*;

    use super::{Chosen, Purpose};

    /// Largest file read from the browser, in bytes.
    const MAX_READ: f64 = 64.0 * 1024.0 * 1024.0;

    #[derive(Default)]
    pub struct Chooser {
        inbox: Rc<RefCell<Vec<Chosen>>>,
    }

    impl Chooser {
        pub fn ask(&mut self, ctx: &egui::Context, purpose: Purpose, suggested: &Path) {
            match purpose {
                Purpose::Open => pick_files(&self.inbox, ctx),
                // A download: the suggested name is the one it gets.
                Purpose::Save | Purpose::Export(_) => self
                    .inbox
                    .borrow_mut()
                    .push(Chosen::Path(purpose, suggested.to_owned())),
            }
        }

        pub fn show(&mut self, ctx: &egui::Context) -> Vec<Chosen> {
            self.read_dropped(ctx);
            self.inbox.borrow_mut().drain(..).collect()
        }

        /// Files dropped on the page: read in the background, chosen when they arrive.
        fn read_dropped(&self, ctx: &egui::Context) {
            let dropped = ctx.input(|i| i.raw.dropped_files.clone());
            if dropped.is_empty() {
                return;
            }
            let inbox = Rc::clone(&self.inbox);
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
                inbox.borrow_mut().push(Chosen::Read(files));
                ctx.request_repaint();
            });
        }
    }

    /// Opens the page's file picker; the chosen files arrive in `inbox`.
    fn pick_files(inbox: &Rc<RefCell<Vec<Chosen>>>, ctx: &egui::Context) {
        let Some(input) = web_sys::window()
            .and_then(|w| w.document())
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
                inbox.borrow_mut().push(Chosen::Read(read));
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
}
