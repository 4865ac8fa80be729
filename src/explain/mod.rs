//! Explanatory 2D figures: textbook cross-sections computed by the lighting core.
//!
//! Each primitive is a function `fn xxx(params: &XxxParams, size: Vec2) -> DisplayList`
//! that draws into a canvas of `size` canvas units (origin top-left, y down), so a figure
//! can place it as a panel with [`DisplayList::append_translated`]. The parameters are
//! plain structs with a `Default` that draws the lecture's version of the figure.
//!
//! Nothing here is drawn by hand: every direction, radius, colour and number comes from
//! [`crate::lighting`] (`light_terms`, `shade`), from [`crate::geometry`] (`normal_matrix`,
//! `face_normal`, `vertex_normals`) or from [`Surface::color_at`](crate::display::Surface)
//! evaluated by the rasterizer. The 2D diagrams live in the plane `z = 0` of a 3D space
//! with x to the right and y up; the lighting core is called with those 3D vectors and
//! its answers are projected back onto the plane.
//!
//! Vector colours and letters are those of [`Vector`]; series colours come from
//! [`PALETTE`]. Text sizes (at least 16 units) are chosen to be readable with a
//! ~600-unit-wide panel shown at a third of a 16:9 slide, and layouts measure their text
//! with [`text_width`](crate::display::text_width) so that no label leaves the canvas.
//!
//! # Example
//!
//! Two primitives as the panels of one figure (a panel's own background is not copied
//! by `append_translated`; the host's shows through):
//!
//! ```
//! use glam::Vec2;
//! use shadelab::display::{Color, DisplayList};
//! use shadelab::explain::{PlotParams, VectorDiagramParams, plot, spot_falloff_series, vector_diagram};
//!
//! let panel = Vec2::new(600.0, 420.0);
//! let mut figure = DisplayList::new(Vec2::new(1200.0, 420.0), Some(Color::WHITE));
//! figure.append_translated(vector_diagram(&VectorDiagramParams::default(), panel), Vec2::ZERO);
//! let falloff = PlotParams {
//!     x_label: "φ (degrees)".into(),
//!     series: spot_falloff_series(&[1.0, 8.0, 32.0], 45.0),
//!     ..PlotParams::default()
//! };
//! figure.append_translated(plot(&falloff, panel), Vec2::new(600.0, 0.0));
//! assert!(shadelab::backend::png::encode(&figure, 1.0).is_some());
//! ```

use glam::Vec2;

mod draw;
mod gouraud;
mod lights;
mod lobes;
mod normals;
mod plot;
mod vectors;

pub use draw::{Frame, PALETTE};
pub(crate) use draw::{eye_icon, light_icon};
pub use gouraud::{ScanlineParams, ScanlineValues, scanline_interpolation, scanline_values};
pub use lights::{LightTypeParams, ShownLight, light_frame, light_type, shown_light};
pub use lobes::{
    LobeParams, LobeSeries, ReflectionTypesParams, lobe_frame, reflection_lobes, reflection_types,
};
pub use normals::{
    NormalTransformParams, NormalTransformVectors, SurfaceShape, VertexNormalsParams,
    face_vs_vertex_normals, normal_transform, normal_transform_vectors, profile_normals,
};
pub use plot::{
    LegendPosition, PlotFrame, PlotParams, Series, attenuation_series, cos_lobe_series, nice_ticks,
    plot, plot_frame, spot_falloff_series,
};
pub use vectors::{VectorDiagramParams, VectorSurface, vector_diagram, vector_frame, vector_terms};

#[cfg(doc)]
use crate::display::DisplayList;
#[cfg(doc)]
use crate::figure::Vector;

/// Any one explanatory primitive with its parameters: the single entry point a diagram
/// file or a panel grid needs.
#[derive(Clone, Debug, PartialEq)]
pub enum Primitive {
    /// [`vector_diagram`].
    Vectors(VectorDiagramParams),
    /// [`reflection_lobes`].
    Lobes(LobeParams),
    /// [`reflection_types`].
    ReflectionTypes(ReflectionTypesParams),
    /// [`light_type`].
    LightType(LightTypeParams),
    /// [`scanline_interpolation`].
    Scanline(ScanlineParams),
    /// [`normal_transform`].
    NormalTransform(NormalTransformParams),
    /// [`face_vs_vertex_normals`].
    FaceVsVertexNormals(VertexNormalsParams),
    /// [`plot`].
    Plot(PlotParams),
}

impl Primitive {
    /// Draws the primitive into a canvas of `size` canvas units.
    pub fn display_list(&self, size: Vec2) -> crate::display::DisplayList {
        match self {
            Self::Vectors(p) => vector_diagram(p, size),
            Self::Lobes(p) => reflection_lobes(p, size),
            Self::ReflectionTypes(p) => reflection_types(p, size),
            Self::LightType(p) => light_type(p, size),
            Self::Scanline(p) => scanline_interpolation(p, size),
            Self::NormalTransform(p) => normal_transform(p, size),
            Self::FaceVsVertexNormals(p) => face_vs_vertex_normals(p, size),
            Self::Plot(p) => plot(p, size),
        }
    }
}
