//! Rendering for the app: document → [`Figure`] → display list → pixels, with the same
//! calls as `shadelab render`, off the UI thread where threads exist.
//!
//! Natively a worker thread takes the newest [`Request`] (older ones still queued are
//! dropped), renders it and hands back a [`Frame`]; the UI keeps showing the last finished
//! frame meanwhile. On wasm32 there are no threads and requests render synchronously.

use std::path::{Path, PathBuf};

use eframe::egui;

use super::files::Files;
use crate::Figure;
use crate::diagram::{self, Diagram, Key, ResolveError};
use crate::display::DisplayList;
use crate::shading::ProbeReadout;

/// What to draw: one or more documents (three in compare mode) at one scale.
#[derive(Clone, Debug)]
pub struct Request {
    /// Increases with every request; frames carry it back.
    pub generation: u64,
    /// The documents, one per panel.
    pub documents: Vec<Diagram>,
    /// Folder that relative OBJ paths start from.
    pub base_dir: PathBuf,
    /// Where OBJ files are read.
    pub files: Files,
    /// Pixels per canvas unit.
    pub scale: f32,
    /// A reduced-resolution frame while the user drags (shown smoothed, replaced by a
    /// full-resolution frame when the drag ends).
    pub preview: bool,
}

/// One rendered panel: the resolved figure, what its probes found and its pixels.
#[derive(Clone)]
pub struct Panel {
    /// The figure the pixels show (for handles, probes and readouts).
    pub figure: Figure,
    /// The display list the pixels were drawn from.
    pub display_list: DisplayList,
    /// `Lowered::probes` of this figure.
    pub probes: Vec<Option<ProbeReadout>>,
    /// The pixels, exactly as `backend::png::render` drew them.
    pub image: egui::ColorImage,
}

/// A finished request.
#[derive(Clone)]
pub struct Frame {
    /// The request's generation.
    pub generation: u64,
    /// The request's scale.
    pub scale: f32,
    /// Whether the request was a preview.
    pub preview: bool,
    /// The panels, or why the document cannot be drawn.
    pub panels: Result<Vec<Panel>, String>,
    /// Time spent resolving, lowering and rasterizing, in milliseconds.
    pub millis: f32,
}

/// Renders a request with the CLI's pipeline (see the module docs).
pub fn render(request: &Request) -> Frame {
    let elapsed = stopwatch();
    let panels = request
        .documents
        .iter()
        .map(|doc| render_panel(doc, &request.base_dir, &request.files, request.scale))
        .collect();
    Frame {
        generation: request.generation,
        scale: request.scale,
        preview: request.preview,
        panels,
        millis: elapsed(),
    }
}

/// Starts timing; the closure returns the milliseconds since. (`std::time::Instant`
/// panics on wasm32-unknown-unknown; `web_time` is it natively and `performance.now()`
/// in the browser.)
fn stopwatch() -> impl Fn() -> f32 {
    let start = web_time::Instant::now();
    move || start.elapsed().as_secs_f32() * 1000.0
}

fn render_panel(
    doc: &Diagram,
    base_dir: &Path,
    files: &Files,
    scale: f32,
) -> Result<Panel, String> {
    let figure = diagram::resolve(doc, base_dir, files).map_err(|e| describe(&e))?;
    let lowered = figure.lower();
    let pixmap = crate::backend::png::render(&lowered.display_list, scale)
        .ok_or_else(|| format!("the view at scale {scale:.2} is too large to draw"))?;
    let size = [pixmap.width() as usize, pixmap.height() as usize];
    Ok(Panel {
        image: egui::ColorImage::from_rgba_premultiplied(size, pixmap.data()),
        figure,
        display_list: lowered.display_list,
        probes: lowered.probes,
    })
}

/// A resolve error as one line: the key path, then the message.
pub fn describe(error: &ResolveError) -> String {
    let mut path = String::new();
    for key in &error.path {
        match key {
            Key::Name(name) => {
                if !path.is_empty() {
                    path.push('.');
                }
                path.push_str(name);
            }
            Key::Text(name) => {
                if !path.is_empty() {
                    path.push('.');
                }
                path.push_str(name);
            }
            Key::Index(i) => path.push_str(&format!("[{i}]")),
        }
    }
    if path.is_empty() {
        error.message.clone()
    } else {
        format!("{path}: {}", error.message)
    }
}

/// Sends requests to the renderer and collects frames (see the module docs).
pub struct Renderer {
    sent: u64,
    finished: u64,
    good: Option<Frame>,
    error: Option<String>,
    uploaded: u64,
    textures: Vec<egui::TextureHandle>,
    backend: Backend,
}

impl Renderer {
    /// A renderer whose worker (if any) wakes `ctx` when a frame is ready.
    pub fn new(ctx: &egui::Context) -> Self {
        Self {
            sent: 0,
            finished: 0,
            good: None,
            error: None,
            uploaded: 0,
            textures: Vec::new(),
            backend: Backend::new(ctx),
        }
    }

    /// Asks for `documents` to be drawn at `scale` (a `preview` while dragging), with
    /// OBJ paths relative to `base_dir` read from `files`; returns the request's
    /// generation.
    pub fn request(
        &mut self,
        documents: Vec<Diagram>,
        base_dir: &Path,
        files: &Files,
        scale: f32,
        preview: bool,
    ) -> u64 {
        self.sent += 1;
        let request = Request {
            generation: self.sent,
            documents,
            base_dir: base_dir.to_owned(),
            files: files.clone(),
            scale,
            preview,
        };
        if let Some(frame) = self.backend.submit(request) {
            self.accept(frame);
        }
        self.sent
    }

    /// Takes finished frames and uploads the newest drawable one; true if the view
    /// changed.
    pub fn poll(&mut self, ctx: &egui::Context) -> bool {
        while let Some(frame) = self.backend.try_receive() {
            self.accept(frame);
        }
        self.upload(ctx)
    }

    /// Blocks until the newest request is drawn; the next [`Self::poll`] shows it.
    pub fn wait(&mut self) {
        while self.pending() {
            match self.backend.receive() {
                Some(frame) => self.accept(frame),
                None => break,
            }
        }
    }

    /// True while the newest request has not come back.
    pub fn pending(&self) -> bool {
        self.finished < self.sent
    }

    /// The last frame that could be drawn (a document with errors keeps the previous one).
    pub fn frame(&self) -> Option<&Frame> {
        self.good.as_ref()
    }

    /// Why the newest finished document cannot be drawn, if it cannot.
    pub fn error(&self) -> Option<&str> {
        self.error.as_deref()
    }

    /// The texture of panel `i` of [`Self::frame`].
    pub fn texture(&self, i: usize) -> Option<&egui::TextureHandle> {
        self.textures.get(i)
    }

    fn accept(&mut self, frame: Frame) {
        self.finished = self.finished.max(frame.generation);
        match &frame.panels {
            Ok(_) => {
                self.error = None;
                self.good = Some(frame);
            }
            Err(message) => self.error = Some(message.clone()),
        }
    }

    fn upload(&mut self, ctx: &egui::Context) -> bool {
        let Some(frame) = &self.good else {
            return false;
        };
        if frame.generation == self.uploaded {
            return false;
        }
        self.uploaded = frame.generation;
        let Ok(panels) = &frame.panels else {
            return false;
        };
        // Full frames are shown 1:1, texel for pixel; previews are stretched, smoothly.
        let options = if frame.preview {
            egui::TextureOptions::LINEAR
        } else {
            egui::TextureOptions::NEAREST
        };
        self.textures.truncate(panels.len());
        for (i, panel) in panels.iter().enumerate() {
            let image = panel.image.clone();
            match self.textures.get_mut(i) {
                Some(texture) => texture.set(image, options),
                None => self.textures.push(ctx.load_texture(
                    format!("shadelab-view-{i}"),
                    image,
                    options,
                )),
            }
        }
        true
    }
}

#[cfg(not(target_arch = "wasm32"))]
use threaded::Backend;

#[cfg(target_arch = "wasm32")]
use synchronous::Backend;

#[cfg(not(target_arch = "wasm32"))]
mod threaded {
    //! A worker thread: newest request wins, frames come back through a channel.

    use std::sync::mpsc::{Receiver, Sender, channel};

    use super::{Frame, Request, egui, render};

    pub struct Backend {
        requests: Sender<Request>,
        frames: Receiver<Frame>,
    }

    impl Backend {
        pub fn new(ctx: &egui::Context) -> Self {
            let (requests, inbox) = channel::<Request>();
            let (outbox, frames) = channel();
            let ctx = ctx.clone();
            std::thread::Builder::new()
                .name("shadelab-render".into())
                .spawn(move || {
                    while let Ok(mut request) = inbox.recv() {
                        while let Ok(newer) = inbox.try_recv() {
                            request = newer;
                        }
                        if outbox.send(render(&request)).is_err() {
                            break;
                        }
                        ctx.request_repaint();
                    }
                })
                .expect("spawning the render thread");
            Self { requests, frames }
        }

        /// Queues the request; the frame comes later.
        pub fn submit(&mut self, request: Request) -> Option<Frame> {
            // The worker only stops when this side is dropped, so sending cannot fail.
            let _ = self.requests.send(request);
            None
        }

        pub fn try_receive(&mut self) -> Option<Frame> {
            self.frames.try_recv().ok()
        }

        pub fn receive(&mut self) -> Option<Frame> {
            self.frames.recv().ok()
        }
    }
}

#[cfg(target_arch = "wasm32")]
mod synchronous {
    //! No threads: render at once.

    use super::{Frame, Request, egui, render};

    pub struct Backend;

    impl Backend {
        pub fn new(_ctx: &egui::Context) -> Self {
            Self
        }

        pub fn submit(&mut self, request: Request) -> Option<Frame> {
            Some(render(&request))
        }

        pub fn try_receive(&mut self) -> Option<Frame> {
            None
        }

        pub fn receive(&mut self) -> Option<Frame> {
            None
        }
    }
}
