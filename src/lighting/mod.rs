//! The lighting core: the one place where light meets a surface.
//!
//! Everything that shows a colour or a number — raster pixels, vertex colours, vector
//! subdivision, the probe arrows and the app's readout — calls [`light_terms`], [`shade`] or
//! [`explain`]; the rasterizer's per-pixel kernel, [`LaneShader`], evaluates the same model
//! for several pixels at once and is tested against [`shade`]. The module is pure: no I/O,
//! no threads, no rendering types.
//!
//! All vectors are in **eye space** (camera at the origin looking down −z, y up), as in the
//! lecture's GLSL shaders. Colours are linear RGB triples ([`Rgb`]) with no gamma; a final
//! colour `c` becomes the 8-bit value `round(255·clamp(c, 0, 1))`.

mod kernel;
mod light;
mod material;
mod model;

#[cfg(test)]
pub(crate) use kernel::random;
pub use kernel::{LaneShader, SurfacePoints};
pub(crate) use kernel::{to_rgba8, unit_to_rgba8};
pub use light::{Attenuation, Light, LightKind};
pub use material::{Material, MaterialPreset, PRESETS};
pub(crate) use model::unit_or;
pub use model::{
    Explanation, Illumination, LightTerms, Reflection, SurfacePoint, explain, light_terms, shade,
    to_rgb8,
};

/// A linear RGB colour or intensity, one `f32` per channel (x = red, y = green, z = blue).
pub type Rgb = glam::Vec3;
