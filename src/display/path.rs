//! Vector paths and their paint.

use glam::Vec2;

use super::Color;

/// One drawing command of a [`Path`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PathCommand {
    /// Start a new contour.
    MoveTo(Vec2),
    /// Straight segment.
    LineTo(Vec2),
    /// Quadratic Bézier: control point, end point.
    QuadTo(Vec2, Vec2),
    /// Cubic Bézier: two control points, end point.
    CubicTo(Vec2, Vec2, Vec2),
    /// Close the current contour.
    Close,
}

/// A sequence of contours, in canvas units.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Path {
    /// The commands, in order.
    pub commands: Vec<PathCommand>,
}

impl Path {
    /// An empty path.
    pub fn new() -> Self {
        Self::default()
    }

    /// Starts a contour at `p`.
    pub fn move_to(&mut self, p: Vec2) -> &mut Self {
        self.commands.push(PathCommand::MoveTo(p));
        self
    }

    /// Adds a straight segment to `p`.
    pub fn line_to(&mut self, p: Vec2) -> &mut Self {
        self.commands.push(PathCommand::LineTo(p));
        self
    }

    /// Adds a quadratic Bézier segment.
    pub fn quad_to(&mut self, control: Vec2, p: Vec2) -> &mut Self {
        self.commands.push(PathCommand::QuadTo(control, p));
        self
    }

    /// Adds a cubic Bézier segment.
    pub fn cubic_to(&mut self, c1: Vec2, c2: Vec2, p: Vec2) -> &mut Self {
        self.commands.push(PathCommand::CubicTo(c1, c2, p));
        self
    }

    /// Closes the current contour.
    pub fn close(&mut self) -> &mut Self {
        self.commands.push(PathCommand::Close);
        self
    }

    /// An open polyline through `points`.
    pub fn polyline(points: &[Vec2]) -> Self {
        let mut path = Self::new();
        for (i, &p) in points.iter().enumerate() {
            if i == 0 {
                path.move_to(p)
            } else {
                path.line_to(p)
            };
        }
        path
    }

    /// A closed polygon through `points`.
    pub fn polygon(points: &[Vec2]) -> Self {
        let mut path = Self::polyline(points);
        path.close();
        path
    }

    /// A circle of radius `r` around `centre`, as four cubic arcs.
    pub fn circle(centre: Vec2, r: f32) -> Self {
        const K: f32 = 0.552_284_8;
        let mut path = Self::new();
        let pts = [Vec2::X, Vec2::Y, Vec2::NEG_X, Vec2::NEG_Y, Vec2::X];
        path.move_to(centre + pts[0] * r);
        for w in pts.windows(2) {
            let (a, b) = (w[0], w[1]);
            path.cubic_to(
                centre + (a + b * K) * r,
                centre + (b + a * K) * r,
                centre + b * r,
            );
        }
        path.close();
        path
    }

    /// Whether the path draws nothing.
    pub fn is_empty(&self) -> bool {
        !self
            .commands
            .iter()
            .any(|c| !matches!(c, PathCommand::MoveTo(_) | PathCommand::Close))
    }

    /// Moves every point by `offset`.
    pub fn translate(&mut self, offset: Vec2) {
        for c in &mut self.commands {
            match c {
                PathCommand::MoveTo(p) | PathCommand::LineTo(p) => *p += offset,
                PathCommand::QuadTo(a, p) => {
                    *a += offset;
                    *p += offset;
                }
                PathCommand::CubicTo(a, b, p) => {
                    *a += offset;
                    *b += offset;
                    *p += offset;
                }
                PathCommand::Close => {}
            }
        }
    }

    /// Appends all contours of `other`.
    pub fn extend(&mut self, other: &Path) {
        self.commands.extend_from_slice(&other.commands);
    }
}

/// How open stroke ends are drawn.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum LineCap {
    /// Flat, ending exactly at the end point.
    #[default]
    Butt,
    /// A half-disc beyond the end point.
    Round,
}

/// Outline paint. Joins are always round, which suits arrows and curves.
#[derive(Clone, Debug, PartialEq)]
pub struct Stroke {
    /// Line width in canvas units.
    pub width: f32,
    /// Line colour.
    pub color: Color,
    /// End style.
    pub cap: LineCap,
    /// Dash pattern (on, off, on, …) in canvas units; empty is solid.
    pub dash: Vec<f32>,
}

impl Stroke {
    /// A solid stroke with butt caps.
    pub fn new(width: f32, color: Color) -> Self {
        Self {
            width,
            color,
            cap: LineCap::Butt,
            dash: Vec::new(),
        }
    }

    /// The same stroke with round caps.
    pub fn round(mut self) -> Self {
        self.cap = LineCap::Round;
        self
    }

    /// The same stroke dashed.
    pub fn dashed(mut self, dash: Vec<f32>) -> Self {
        self.dash = dash;
        self
    }
}

/// A path with its paint; fill uses the non-zero winding rule.
#[derive(Clone, Debug, PartialEq)]
pub struct PathShape {
    /// Geometry.
    pub path: Path,
    /// Fill colour, if filled.
    pub fill: Option<Color>,
    /// Outline, if stroked.
    pub stroke: Option<Stroke>,
}
