//! The display list: what a figure looks like, as plain shapes in canvas units.
//!
//! Lowering a [`crate::Figure`] produces a [`DisplayList`]; every backend (PNG, SVG, PDF,
//! the egui app) draws the same list and nothing else. The list holds no backend types and
//! does no I/O. Coordinates are canvas units (1 unit = 1 pixel at scale 1), x right, y down,
//! origin at the top-left corner. Shapes are painted in order, later ones on top.

mod arrow;
mod color;
mod path;
mod surface;
mod text;

pub use arrow::arrow;
pub use color::Color;
pub use path::{LineCap, Path, PathCommand, PathShape, Stroke};
pub(crate) use surface::to_viewer;
pub use surface::{
    EyeFromScreen, GouraudTriangle, PhongTriangle, ShadingMode, Surface, SurfaceObject,
    SurfaceTriangle, SurfaceVertex, TriangleAttributes, TriangleShading, perspective_correct,
};
pub use text::{Anchor, FontStyle, LINE_PITCH, TextShape, text_width};

use glam::Vec2;

/// One drawable item.
#[derive(Clone, Debug, PartialEq)]
pub enum Shape {
    /// Lit, depth-tested triangles (all objects of one panel share one surface, so they
    /// hide each other per pixel).
    Surface(Box<Surface>),
    /// A filled and/or stroked vector path.
    Path(PathShape),
    /// Text, already laid out as glyph outlines.
    Text(TextShape),
}

/// A whole figure, ready for a backend.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DisplayList {
    /// Canvas size.
    pub size: Vec2,
    /// Background colour; `None` is transparent.
    pub background: Option<Color>,
    /// Shapes in painting order.
    pub shapes: Vec<Shape>,
}

impl DisplayList {
    /// An empty list of the given size and background.
    pub fn new(size: Vec2, background: Option<Color>) -> Self {
        Self {
            size,
            background,
            shapes: Vec::new(),
        }
    }

    /// Appends a shape.
    pub fn push(&mut self, shape: Shape) {
        self.shapes.push(shape);
    }

    /// Appends a filled and/or stroked path.
    pub fn path(&mut self, path: Path, fill: Option<Color>, stroke: Option<Stroke>) {
        self.shapes
            .push(Shape::Path(PathShape { path, fill, stroke }));
    }

    /// Appends all shapes of `other`, moved by `offset` (used to assemble panels).
    pub fn append_translated(&mut self, other: DisplayList, offset: Vec2) {
        for mut shape in other.shapes {
            match &mut shape {
                Shape::Surface(s) => s.translate(offset),
                Shape::Path(p) => p.path.translate(offset),
                Shape::Text(t) => t.translate(offset),
            }
            self.shapes.push(shape);
        }
    }
}
