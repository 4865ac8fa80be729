//! Choosing files: the one place the app asks the user for a file name. Natively the
//! platform's own dialog opens (the `rfd` crate: on Linux through the desktop portal, or
//! zenity); where none can open (no portal, no zenity, or a dialog that fails at once) a
//! path box in a small window takes its place and says why. Writing refuses to replace an
//! existing file the user has not confirmed (the native save dialog asks itself; the
//! path box asks). The web build supplies its own module with the same surface.

use std::path::{Path, PathBuf};

use eframe::egui;

use super::ExportFormat;

/// Why a file is being chosen.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Purpose {
    /// A diagram to open.
    Open,
    /// Where to save the diagram.
    Save,
    /// Where to export the figure in a format.
    Export(ExportFormat),
}

impl Purpose {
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

    fn writes(self) -> bool {
        !matches!(self, Purpose::Open)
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

/// Asks for files through native dialogs or the path box (see the module docs).
pub struct FileChooser {
    /// `Err(why)` where no native dialog can open.
    dialogs: Result<(), String>,
    path_box: Option<PathBox>,
    #[cfg(not(target_arch = "wasm32"))]
    pending: Option<native::Pending>,
}

impl FileChooser {
    /// A chooser that uses native dialogs where they can open.
    pub fn new() -> Self {
        Self {
            dialogs: native_dialogs(),
            path_box: None,
            #[cfg(not(target_arch = "wasm32"))]
            pending: None,
        }
    }

    /// A chooser that only shows the path box (tests, or a desktop whose dialogs fail).
    pub fn path_box_only(why: &str) -> Self {
        Self {
            dialogs: Err(why.to_owned()),
            ..Self::new()
        }
    }

    /// Whether a dialog or the path box is waiting for the user.
    pub fn busy(&self) -> bool {
        self.path_box.is_some() || self.native_pending()
    }

    #[cfg(not(target_arch = "wasm32"))]
    fn native_pending(&self) -> bool {
        self.pending.is_some()
    }

    #[cfg(target_arch = "wasm32")]
    fn native_pending(&self) -> bool {
        false
    }

    /// Asks for a file for `purpose`, starting at `suggested` (a folder and file name).
    pub fn ask(&mut self, ctx: &egui::Context, purpose: Purpose, suggested: &Path) {
        if self.busy() {
            return;
        }
        match &self.dialogs {
            Ok(()) => self.open_native(ctx, purpose, suggested),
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

    #[cfg(not(target_arch = "wasm32"))]
    fn open_native(&mut self, ctx: &egui::Context, purpose: Purpose, suggested: &Path) {
        self.pending = Some(native::Pending::start(ctx, purpose, suggested));
    }

    #[cfg(target_arch = "wasm32")]
    fn open_native(&mut self, _ctx: &egui::Context, purpose: Purpose, suggested: &Path) {
        self.show_path_box(purpose, suggested, String::new());
    }

    /// Shows the path box if it is open and collects a chosen file: `(purpose, path)`.
    pub fn show(&mut self, ctx: &egui::Context) -> Option<(Purpose, PathBuf)> {
        #[cfg(not(target_arch = "wasm32"))]
        if let Some(pending) = &self.pending {
            match pending.poll() {
                native::Poll::Waiting => return None,
                native::Poll::Chosen(path) => {
                    let purpose = pending.purpose;
                    self.pending = None;
                    return Some((purpose, with_extension(path, purpose)));
                }
                native::Poll::Cancelled => self.pending = None,
                native::Poll::Failed(suggested) => {
                    let purpose = pending.purpose;
                    self.pending = None;
                    let why = "The file dialog did not open (this desktop may lack \
                               xdg-desktop-portal and zenity)";
                    self.dialogs = Err(why.to_owned());
                    self.show_path_box(purpose, &suggested, why.to_owned());
                }
            }
        }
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
                            chosen = Some((path_box.purpose, existing));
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
                                chosen = Some((path_box.purpose, path));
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

impl Default for FileChooser {
    fn default() -> Self {
        Self::new()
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

/// Writes through a temporary file in the same folder and renames it into place, so a
/// failed write never leaves half a file.
pub fn write(path: &Path, bytes: &[u8]) -> Result<(), String> {
    let fail = |e: std::io::Error| format!("cannot write {}: {e}", path.display());
    let name = path.file_name().unwrap_or_default().to_string_lossy();
    let temporary = path.with_file_name(format!(".{name}.partial"));
    std::fs::write(&temporary, bytes).map_err(fail)?;
    std::fs::rename(&temporary, path).map_err(|e| {
        let _ = std::fs::remove_file(&temporary);
        fail(e)
    })
}

/// Whether native dialogs can open here, and why not.
fn native_dialogs() -> Result<(), String> {
    if cfg!(target_arch = "wasm32") {
        return Err("No file dialog in this build".to_owned());
    }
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

#[cfg(not(target_arch = "wasm32"))]
mod native {
    //! rfd's dialog on a thread of its own, so the window keeps drawing.

    use std::path::{Path, PathBuf};
    use std::sync::mpsc::{Receiver, TryRecvError, channel};
    use std::time::{Duration, Instant};

    use eframe::egui;

    use super::Purpose;

    /// A dialog that closes sooner than this without a file most likely never opened.
    const FAILED_WITHIN: Duration = Duration::from_millis(300);

    pub struct Pending {
        pub purpose: Purpose,
        suggested: PathBuf,
        started: Instant,
        result: Receiver<Option<PathBuf>>,
    }

    pub enum Poll {
        Waiting,
        Chosen(PathBuf),
        Cancelled,
        /// The dialog could not open; carries the suggested path for the path box.
        Failed(PathBuf),
    }

    impl Pending {
        pub fn start(ctx: &egui::Context, purpose: Purpose, suggested: &Path) -> Self {
            let (send, result) = channel();
            let mut dialog = rfd::AsyncFileDialog::new()
                .set_title(purpose.title())
                .add_filter(
                    match purpose {
                        Purpose::Open | Purpose::Save => "shadelab diagram",
                        Purpose::Export(_) => "figure",
                    },
                    &[purpose.extension()],
                );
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

        pub fn poll(&self) -> Poll {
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
