//! Backends: each draws a [`crate::display::DisplayList`] and nothing else.
//!
//! Only this module (and the app) imports tiny-skia or a file-format crate. The vector
//! backends ([`svg`], [`pdf`]) share [`vector`], which turns lit surfaces into vector
//! triangles, and take [`VectorOptions`].

pub mod pdf;
pub mod png;
pub mod svg;
pub mod vector;

/// How the vector backends draw lit surfaces.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum SurfaceMode {
    /// Pure vector triangles: flat fills, affine gradients (SVG) or Type 4 shading (PDF),
    /// with per-pixel modes subdivided until they are within
    /// [`VectorOptions::max_color_error`].
    #[default]
    Vector,
    /// The rasterized surface embedded as an image at `dpi` (one canvas unit is one point,
    /// 1/72 inch), clipped to the vector silhouette; overlays stay vector.
    Image {
        /// Image resolution in pixels per inch.
        dpi: f32,
    },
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
            surface: SurfaceMode::Vector,
            max_color_error: 2.0 / 255.0,
        }
    }
}
