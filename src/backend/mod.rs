//! Backends: each draws a [`crate::display::DisplayList`] and nothing else.
//!
//! Only this module (and the app) imports tiny-skia or a file-format crate. The vector
//! backends ([`svg`], [`pdf`]) share [`vector`], which turns lit surfaces into vector
//! triangles, and take [`VectorOptions`].

pub mod pdf;
pub mod png;
pub mod svg;
pub mod vector;

/// `work(i)` for every `i` in `0..count`, in no particular order: items spawned into the
/// current `rayon-core` pool (the global one, of one thread per core, when the caller is
/// not in a pool), so that a thread with nothing left to do takes them from a busy one;
/// one after the other on the web, which has no threads. For work whose result does not
/// depend on the order, such as the surfaces of one figure.
pub(crate) fn for_each_parallel(count: usize, work: impl Fn(usize) + Sync) {
    #[cfg(not(target_arch = "wasm32"))]
    if count > 1 {
        rayon_core::in_place_scope(|scope| spawn_jobs(scope, count, &work));
        return;
    }
    (0..count).for_each(work);
}

/// `job(k)` for every `k` in `0..count` in `scope`: jobs 1.. spawned into its pool, job 0
/// run on the calling thread. When that is one of the pool's threads, it then runs those
/// no other thread has taken yet (else it sleeps until they are done).
#[cfg(not(target_arch = "wasm32"))]
pub(crate) fn spawn_jobs<'scope>(
    scope: &rayon_core::Scope<'scope>,
    count: usize,
    job: &'scope (dyn Fn(usize) + Sync),
) {
    for k in 1..count {
        scope.spawn(move |_| job(k));
    }
    job(0);
}

/// `work(i)` for every `i` in `0..count` as [`for_each_parallel`] does it, in the order of
/// `i`.
pub(crate) fn map_parallel<T: Send>(count: usize, work: impl Fn(usize) -> T + Sync) -> Vec<T> {
    use std::sync::{Mutex, PoisonError};
    let slots: Vec<Mutex<Option<T>>> = (0..count).map(|_| Mutex::new(None)).collect();
    for_each_parallel(count, |i| {
        *crate::workers::lock(&slots[i]) = Some(work(i));
    });
    slots
        .into_iter()
        .map(|slot| {
            (slot.into_inner().unwrap_or_else(PoisonError::into_inner))
                .expect("every index was run")
        })
        .collect()
}

/// How the vector backends draw lit surfaces.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SurfaceMode {
    /// Pure vector triangles: flat fills, affine gradients (SVG) or Type 4 shading (PDF),
    /// with per-pixel modes subdivided until they are within
    /// [`VectorOptions::max_color_error`].
    Vector,
    /// The rasterized surface embedded as an image at `dpi` (one canvas unit is one point,
    /// 1/72 inch), clipped to the vector silhouette; overlays stay vector.
    Image {
        /// Image resolution in pixels per inch.
        dpi: f32,
    },
    /// Vector while that stays small, images otherwise. A PDF is always vector: its Type 4
    /// meshes are compressed and stay small (tens of kilobytes a sphere). An SVG is vector
    /// when the whole document stays within `max_svg_bytes`; otherwise every surface is
    /// an image at `dpi` (an SVG writes each vector triangle as text, about 400 bytes of
    /// gradients and paths, so a sheet of Phong panels runs to tens of megabytes).
    Auto {
        /// Resolution of the images, in pixels per inch.
        dpi: f32,
        /// The largest all-vector SVG document, in bytes.
        max_svg_bytes: usize,
    },
}

/// The default limit of an all-vector SVG document under [`SurfaceMode::Auto`]: a single
/// Phong sphere (about 1 MB) stays vector, sheets of Phong panels become images.
pub const AUTO_MAX_SVG_BYTES: usize = 2_000_000;

impl Default for SurfaceMode {
    /// [`SurfaceMode::Auto`] at 288 dpi (4 pixels per point) and [`AUTO_MAX_SVG_BYTES`].
    fn default() -> Self {
        SurfaceMode::Auto {
            dpi: 288.0,
            max_svg_bytes: AUTO_MAX_SVG_BYTES,
        }
    }
}

/// Settings of the SVG and PDF backends.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VectorOptions {
    /// How surfaces are drawn.
    pub surface: SurfaceMode,
    /// The largest per-channel colour error (colours in [0, 1]) allowed between vector
    /// triangles and per-pixel shading; default 2/255.
    pub max_color_error: f32,
}

impl Default for VectorOptions {
    fn default() -> Self {
        Self {
            surface: SurfaceMode::default(),
            max_color_error: 2.0 / 255.0,
        }
    }
}
