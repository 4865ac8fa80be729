//! Rendering for the app: document → [`Sheet`] → display list → pixels, with the same
//! calls as `shadelab render`, off the UI thread where threads exist.
//!
//! Every document is resolved as a sheet ([`diagram::resolve_sheet`]), so a diagram with
//! `[[panels]]` or a `[sweep]` draws exactly as the CLI draws it, and a one-panel diagram
//! is a one-panel sheet. Natively a worker thread takes the newest [`Request`] (older ones
//! still queued are dropped), renders it and hands back a [`Frame`]; the UI keeps showing
//! the last finished frame meanwhile. On wasm32 there are no threads and requests render
//! synchronously.
//!
//! Besides pixels, a frame says what the view needs to draw on top without evaluating
//! anything itself: each probe's readout (from `Sheet::lower`, the core's numbers), which
//! probes sit on a surface point that has turned away or behind something (those are left
//! out of the picture), and which light handles lie behind a surface.

use std::path::{Path, PathBuf};

use eframe::egui;
use glam::{Vec2, Vec3};

use super::files::Files;
use crate::Sheet;
use crate::backend::png;
use crate::camera::Camera;
use crate::diagram::{self, Diagnostic, Diagram, MeshCache};
use crate::display::{Shape, Surface};
use crate::lighting::{Light, LightKind};
use crate::shading::{OverlayCache, ProbeReadout};

/// Largest image the view asks for, in pixels: larger views show it stretched.
pub const MAX_VIEW_PIXELS: f32 = 4.0e6;

/// Longest side of an image the view asks for, in pixels (GPUs and egui's test renderer
/// take textures up to 2048 on a side everywhere).
pub const MAX_VIEW_SIDE: f32 = 2048.0;

/// What to draw: one or more documents (three in compare mode) at one scale.
#[derive(Clone, Debug)]
pub struct Request {
    /// Increases with every request; frames carry it back.
    pub generation: u64,
    /// The documents, one image each; each is resolved as a sheet.
    pub documents: Vec<Diagram>,
    /// The document's path: relative OBJ paths start from its folder, and errors name it.
    pub path: PathBuf,
    /// Where OBJ files are read.
    pub files: Files,
    /// Pixels per canvas unit.
    pub scale: f32,
    /// A reduced-resolution frame while the user drags (shown smoothed, replaced by a
    /// full-resolution frame when the drag ends).
    pub preview: bool,
    /// For each probe of the documents, the world-space surface point it was placed on,
    /// if known: a probe whose ray no longer reaches that point is left out.
    pub anchors: Vec<Option<Vec3>>,
}

/// One panel of a rendered sheet: what its probes found and which handles are hidden.
#[derive(Clone, Debug)]
pub struct PanelResult {
    /// One entry per probe of the panel's figure, `None` where its ray missed every object
    /// or the probe was left out (see `hidden_probes`).
    pub probes: Vec<Option<ProbeReadout>>,
    /// Per probe: its surface point faces away or lies behind another surface, so the
    /// probe is not drawn.
    pub hidden_probes: Vec<bool>,
    /// Per light of the figure: its handle lies behind a surface.
    pub hidden_lights: Vec<bool>,
}

/// One rendered document: the resolved sheet, per-panel results and the pixels.
#[derive(Clone)]
pub struct Image {
    /// The sheet the pixels show (panel figures and where they sit).
    pub sheet: Sheet,
    /// One per panel of the sheet.
    pub panels: Vec<PanelResult>,
    /// The pixels, exactly as `backend::png::render` drew the sheet's display list.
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
    /// The documents drawn.
    pub documents: Vec<Diagram>,
    /// The images, or why the document cannot be drawn.
    pub images: Result<Vec<Image>, String>,
    /// Time spent resolving, lowering and rasterizing, in milliseconds.
    pub millis: f32,
}

/// What rendering keeps from one frame to the next: the rasterizer's buffers, the meshes
/// the last frame drew (a drag that moves a light parses no OBJ file again) and the edge
/// lines and normals of each panel of each document compared (a drag that moves a light
/// finds no edge again).
#[derive(Debug, Default)]
pub struct FrameCache {
    pixels: png::Renderer,
    meshes: MeshCache,
    overlays: Vec<Vec<OverlayCache>>,
}

impl FrameCache {
    /// A cache with nothing kept yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// How many meshes it keeps for the next frame.
    pub fn kept_meshes(&self) -> usize {
        self.meshes.len()
    }
}

/// Renders a request with the CLI's pipeline (see the module docs), with what `cache`
/// kept from the frames before.
pub fn render(request: &Request, cache: &mut FrameCache) -> Frame {
    let elapsed = stopwatch();
    cache
        .overlays
        .resize_with(request.documents.len(), Vec::new);
    let images = (request.documents.iter().enumerate())
        .map(|(k, doc)| {
            render_image(
                doc,
                &request.path,
                &request.files,
                request.scale,
                &request.anchors,
                cache,
                k,
            )
        })
        .collect();
    cache.meshes.forget_unused();
    Frame {
        generation: request.generation,
        scale: request.scale,
        preview: request.preview,
        documents: request.documents.clone(),
        images,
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

/// Resolves `doc`, opened at `path`, as a sheet, as `shadelab render` does, reading OBJ
/// files from `files` (the source text only serves the error message).
pub fn resolve(doc: &Diagram, path: &Path, files: &Files) -> Result<Sheet, String> {
    resolve_cached(doc, path, files, &mut MeshCache::default())
}

/// [`resolve`] with meshes from and into `meshes`.
fn resolve_cached(
    doc: &Diagram,
    path: &Path,
    files: &Files,
    meshes: &mut MeshCache,
) -> Result<Sheet, String> {
    let source = diagram::to_toml(doc);
    diagram::resolve_sheet_cached(doc, &source, path, files, meshes).map_err(|e| describe(&e))
}

/// Renders `doc`, document `document` of a request, keeping its panels' overlays in that
/// document's caches.
fn render_image(
    doc: &Diagram,
    path: &Path,
    files: &Files,
    scale: f32,
    anchors: &[Option<Vec3>],
    cache: &mut FrameCache,
    document: usize,
) -> Result<Image, String> {
    let mut sheet = resolve_cached(doc, path, files, &mut cache.meshes)?;
    let threads = png::Threads(png::default_threads());
    let overlays = &mut cache.overlays[document];
    let (mut list, mut probes) = sheet.lower_cached(&threads, overlays);
    let mut hidden_probes: Vec<Vec<bool>> = Vec::with_capacity(sheet.panels.len());
    let mut any_hidden = false;
    for (panel, found) in sheet.panels.iter().zip(&probes) {
        let view = panel.figure.camera.view_matrix();
        let hidden: Vec<bool> = found
            .iter()
            .enumerate()
            .map(|(j, readout)| match anchors.get(j).copied().flatten() {
                Some(world) => !reaches(readout.as_ref(), view.transform_point3(world)),
                None => false,
            })
            .collect();
        any_hidden |= hidden.iter().any(|&h| h);
        hidden_probes.push(hidden);
    }
    if any_hidden {
        for (panel, hidden) in sheet.panels.iter_mut().zip(&hidden_probes) {
            let mut j = 0;
            panel.figure.probes.retain(|_| {
                j += 1;
                !hidden[j - 1]
            });
        }
        (list, probes) = sheet.lower_cached(&threads, overlays);
        for (found, hidden) in probes.iter_mut().zip(&hidden_probes) {
            let mut kept = std::mem::take(found).into_iter();
            *found = hidden
                .iter()
                .map(|&h| if h { None } else { kept.next().flatten() })
                .collect();
        }
    }
    let surfaces: Vec<&Surface> = list
        .shapes
        .iter()
        .filter_map(|s| match s {
            Shape::Surface(surface) => Some(&**surface),
            _ => None,
        })
        .collect();
    let panels = sheet
        .panels
        .iter()
        .zip(probes)
        .zip(hidden_probes)
        .map(|((panel, probes), hidden_probes)| {
            let figure = &panel.figure;
            let view = figure.camera.view_matrix();
            let hidden_lights = figure
                .lights
                .iter()
                .map(|light| {
                    let Some(world) = light_handle(light, &figure.camera) else {
                        return false;
                    };
                    let Some(screen) = figure.world_to_screen(world) else {
                        return false;
                    };
                    let eye = view.transform_point3(world);
                    nearest_hit(&surfaces, panel.origin + screen)
                        .is_some_and(|hit| hit.z > eye.z + 1e-4 * eye.length().max(1.0))
                })
                .collect();
            PanelResult {
                probes,
                hidden_probes,
                hidden_lights,
            }
        })
        .collect();
    let pixmap = cache
        .pixels
        .draw(&list, scale, png::default_threads())
        .ok_or_else(|| format!("the view at scale {scale:.2} is too large to draw"))?;
    let size = [pixmap.width() as usize, pixmap.height() as usize];
    Ok(Image {
        image: egui::ColorImage::from_rgba_premultiplied(size, pixmap.data()),
        sheet,
        panels,
    })
}

/// Whether a probe's readout found the eye-space point it was placed on (and not a
/// surface in front of it, or nothing).
fn reaches(readout: Option<&ProbeReadout>, anchor_eye: Vec3) -> bool {
    readout.is_some_and(|r| {
        r.point.position.distance(anchor_eye) <= 0.02 * anchor_eye.length().max(1.0)
    })
}

/// Where a light's handle sits in the world: its position, or for a directional light a
/// point two units up-light of the camera target (the same place as
/// [`super::edit::light_handle`] gives for the document).
pub fn light_handle(light: &Light, camera: &Camera) -> Option<Vec3> {
    match light.kind {
        LightKind::Ambient => None,
        LightKind::Point { position } | LightKind::Spot { position, .. } => Some(position),
        LightKind::Directional { direction } => Some(camera.target - direction * 2.0),
    }
}

/// The eye-space position of the nearest surface point under a sheet position, as the
/// depth buffer decides (panels never overlap, so at most one surface covers a point).
fn nearest_hit(surfaces: &[&Surface], at: Vec2) -> Option<Vec3> {
    let (surface, (index, screen_bary, _)) = surfaces
        .iter()
        .filter_map(|surface| Some((surface, surface.nearest_at(at)?)))
        .min_by(|(_, (.., a)), (_, (.., b))| a.total_cmp(b))?;
    let triangle = &surface.triangles[index];
    let bary = surface.perspective_correct(triangle, screen_bary);
    Some(surface.interpolate(triangle, bary).position)
}

/// A diagnostic as one line for the view: the message and the text it points at.
pub fn describe(error: &Diagnostic) -> String {
    match &error.snippet {
        Some((text, _)) if !text.trim().is_empty() => {
            format!("{} (at `{}`)", error.message, text.trim())
        }
        _ => error.message.clone(),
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

    /// Asks for `request` to be drawn (its generation is set here); returns the
    /// generation.
    pub fn request(&mut self, mut request: Request) -> u64 {
        self.sent += 1;
        request.generation = self.sent;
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

    /// The texture of image `i` of [`Self::frame`].
    pub fn texture(&self, i: usize) -> Option<&egui::TextureHandle> {
        self.textures.get(i)
    }

    fn accept(&mut self, frame: Frame) {
        self.finished = self.finished.max(frame.generation);
        match &frame.images {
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
        let Ok(images) = &frame.images else {
            return false;
        };
        // Full frames are shown texel for pixel when they fit; previews and views larger
        // than the pixel cap are stretched, smoothly.
        let options = if frame.preview {
            egui::TextureOptions::LINEAR
        } else {
            egui::TextureOptions::NEAREST
        };
        self.textures.truncate(images.len());
        for (i, image) in images.iter().enumerate() {
            let pixels = image.image.clone();
            match self.textures.get_mut(i) {
                Some(texture) => texture.set(pixels, options),
                None => self.textures.push(ctx.load_texture(
                    format!("shadelab-view-{i}"),
                    pixels,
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

    use super::{Frame, FrameCache, Request, egui, render};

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
                    let mut cache = FrameCache::new();
                    while let Ok(mut request) = inbox.recv() {
                        while let Ok(newer) = inbox.try_recv() {
                            request = newer;
                        }
                        let threads = crate::backend::png::default_threads();
                        let frame = crate::backend::png::run_frame(threads, || {
                            render(&request, &mut cache)
                        });
                        if outbox.send(frame).is_err() {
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

    use super::{Frame, FrameCache, Request, egui, render};

    pub struct Backend {
        cache: FrameCache,
    }

    impl Backend {
        pub fn new(_ctx: &egui::Context) -> Self {
            Self {
                cache: FrameCache::new(),
            }
        }

        pub fn submit(&mut self, request: Request) -> Option<Frame> {
            Some(render(&request, &mut self.cache))
        }

        pub fn try_receive(&mut self) -> Option<Frame> {
            None
        }

        pub fn receive(&mut self) -> Option<Frame> {
            None
        }
    }
}
