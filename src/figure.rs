//! The immediate-mode description of one figure panel: a resolved, typed scene.
//!
//! A [`Figure`] is what a diagram file resolves to and what code builds directly; it holds
//! no defaults to look up and no references to follow. [`Figure::display_list`] lowers it.

use std::sync::Arc;

use glam::{Vec2, Vec3};

use crate::camera::Camera;
use crate::display::{Anchor, Color, DisplayList, FontStyle, ShadingMode, Shape, TextShape};
use crate::explain::Primitive;
use crate::geometry::{Mesh, Transform};
use crate::lighting::{Illumination, Light, Material};
use crate::shading::{self, ProbeReadout};

/// One lit object.
#[derive(Clone, Debug, PartialEq)]
pub struct Object {
    /// Geometry in object space (shared: panels of a grid reuse one mesh).
    pub mesh: Arc<Mesh>,
    /// Placement in the world.
    pub transform: Transform,
    /// Reflection coefficients.
    pub material: Material,
    /// Where the lighting is evaluated.
    pub shading: ShadingMode,
    /// Which formula is evaluated.
    pub illumination: Illumination,
    /// Edge lines drawn over the object, one entry per style (e.g. thick silhouettes and
    /// thin creases); none by default.
    pub edges: Vec<Edges>,
    /// The object's normals drawn as arrows; none by default.
    pub normals: Option<NormalArrows>,
}

impl Object {
    /// A Phong-shaded, Phong-lit object with the default material and no transform.
    pub fn new(mesh: Mesh) -> Self {
        Self {
            mesh: Arc::new(mesh),
            transform: Transform::default(),
            material: Material::DEFAULT,
            shading: ShadingMode::Phong,
            illumination: Illumination::default(),
            edges: Vec::new(),
            normals: None,
        }
    }

    /// Sets the material.
    pub fn material(mut self, material: Material) -> Self {
        self.material = material;
        self
    }

    /// Sets the shading mode.
    pub fn shading(mut self, shading: ShadingMode) -> Self {
        self.shading = shading;
        self
    }

    /// Sets the illumination formula.
    pub fn illumination(mut self, illumination: Illumination) -> Self {
        self.illumination = illumination;
        self
    }

    /// Sets the placement.
    pub fn transform(mut self, transform: Transform) -> Self {
        self.transform = transform;
        self
    }

    /// Adds a set of edge lines.
    pub fn edges(mut self, edges: Edges) -> Self {
        self.edges.push(edges);
        self
    }

    /// Draws the object's normals.
    pub fn normals(mut self, normals: NormalArrows) -> Self {
        self.normals = Some(normals);
        self
    }
}

/// What becomes of the parts of an overlay that the surface hides (judged against the
/// same depth as the pixels).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum HiddenLines {
    /// They are left out.
    #[default]
    Omit,
    /// They are drawn dashed and thinner, as in technical drawings.
    Dashed,
}

/// Which triangle edges a wireframe draws.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Wireframe {
    /// Every triangle edge: the triangles Gouraud shading interpolates over.
    #[default]
    Triangles,
    /// The edges of the source polygons (a quad's diagonal is left out).
    Polygons,
}

/// Lines along a mesh's edges, drawn as vector strokes with round joins over the shaded
/// object. Edges are found on the mesh with vertices welded by position, so seams and
/// per-face vertices (the 24-vertex cube) do not count as edges of their own.
#[derive(Clone, Debug, PartialEq)]
pub struct Edges {
    /// Where front-facing and back-facing triangles meet: the outline, inner outlines
    /// included.
    pub silhouette: bool,
    /// Where the angle between the normals of two neighbouring faces exceeds
    /// `crease_angle_deg`.
    pub creases: bool,
    /// Edges used by one triangle only (the rim of an open mesh).
    pub boundary: bool,
    /// Where the object passes through itself or another object (a teapot's spout into
    /// its body): curves that are no edge of the mesh.
    pub intersections: bool,
    /// Every edge of the mesh.
    pub wireframe: Option<Wireframe>,
    /// The angle above which an edge is a crease, in degrees.
    pub crease_angle_deg: f32,
    /// Line width in canvas units.
    pub width: f32,
    /// Line colour.
    pub color: Color,
    /// What becomes of hidden parts.
    pub hidden: HiddenLines,
}

impl Edges {
    /// No edge kinds yet: black, 2.5 units wide, creases above 30°.
    pub fn new() -> Self {
        Self {
            silhouette: false,
            creases: false,
            boundary: false,
            intersections: false,
            wireframe: None,
            crease_angle_deg: 30.0,
            width: 2.5,
            color: Color::BLACK,
            hidden: HiddenLines::Omit,
        }
    }

    /// Silhouettes, creases, boundaries and intersections: the outlines of a cel drawing.
    pub fn outlines() -> Self {
        Self {
            silhouette: true,
            creases: true,
            boundary: true,
            intersections: true,
            ..Self::new()
        }
    }

    /// Every triangle edge, one unit wide, in dark grey.
    pub fn wireframe(kind: Wireframe) -> Self {
        Self {
            wireframe: Some(kind),
            width: 1.0,
            color: Color::rgb(0x22, 0x22, 0x22),
            ..Self::new()
        }
    }

    /// Sets the width.
    pub fn width(mut self, width: f32) -> Self {
        self.width = width;
        self
    }

    /// Sets the colour.
    pub fn color(mut self, color: Color) -> Self {
        self.color = color;
        self
    }

    /// Sets what becomes of hidden parts.
    pub fn hidden(mut self, hidden: HiddenLines) -> Self {
        self.hidden = hidden;
        self
    }
}

impl Default for Edges {
    fn default() -> Self {
        Self::new()
    }
}

/// Where [`NormalArrows`] stand.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum NormalsAt {
    /// At every vertex, with the normal the mesh stores there (the one lighting uses): an
    /// averaged normal on a smooth mesh, one per face on a mesh whose faces have their
    /// own vertices (the 24-vertex cube shows three at each corner). Vertices that share
    /// both position and normal are drawn once.
    #[default]
    Vertex,
    /// At every vertex, shared by the faces around it, with the average of their normals
    /// (weighted by the faces' corner angles): what the mesh would store had its faces
    /// shared their vertices (the 24-vertex cube then shows one diagonal normal at each
    /// corner).
    Averaged,
    /// At the centroid of every face, with the face normal (what flat shading uses).
    Face,
}

/// A mesh's normals drawn as arrows, like a probe's N.
#[derive(Clone, Debug, PartialEq)]
pub struct NormalArrows {
    /// Vertices or face centroids.
    pub at: NormalsAt,
    /// Arrow length in world units.
    pub length: f32,
    /// Draw every n-th normal only (1: all).
    pub every: u32,
    /// Arrow colour.
    pub color: Color,
    /// Shaft width in canvas units.
    pub width: f32,
    /// What becomes of arrows whose base the surface hides.
    pub hidden: HiddenLines,
}

impl NormalArrows {
    /// Every normal at `at`, 0.3 world units long, in N's colour.
    pub fn new(at: NormalsAt) -> Self {
        Self {
            at,
            length: 0.3,
            every: 1,
            color: Vector::N.color(),
            width: 2.0,
            hidden: HiddenLines::Omit,
        }
    }

    /// Sets the length in world units.
    pub fn length(mut self, length: f32) -> Self {
        self.length = length;
        self
    }

    /// Sets what becomes of arrows with hidden bases.
    pub fn hidden(mut self, hidden: HiddenLines) -> Self {
        self.hidden = hidden;
        self
    }
}

/// The vectors a probe can draw.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Vector {
    /// Surface normal.
    N,
    /// Towards the light.
    L,
    /// Towards the viewer.
    V,
    /// Mirror direction of L.
    R,
    /// Halfway between L and V.
    H,
}

impl Vector {
    /// All five, in the order they are drawn and listed.
    pub const ALL: [Vector; 5] = [Vector::N, Vector::L, Vector::V, Vector::R, Vector::H];

    /// The letter used as its label.
    pub fn letter(self) -> &'static str {
        match self {
            Vector::N => "N",
            Vector::L => "L",
            Vector::V => "V",
            Vector::R => "R",
            Vector::H => "H",
        }
    }

    /// Its colour in every figure (Okabe–Ito palette, distinguishable with colour-blindness):
    /// N blue, L orange, V bluish green, R vermilion, H reddish purple.
    pub fn color(self) -> Color {
        match self {
            Vector::N => Color::rgb(0x00, 0x72, 0xb2),
            Vector::L => Color::rgb(0xe6, 0x9f, 0x00),
            Vector::V => Color::rgb(0x00, 0x9e, 0x73),
            Vector::R => Color::rgb(0xd5, 0x5e, 0x00),
            Vector::H => Color::rgb(0xcc, 0x79, 0xa7),
        }
    }
}

/// A point of interest on the surface where the model's vectors are drawn.
#[derive(Clone, Debug, PartialEq)]
pub struct Probe {
    /// Screen position (canvas units) of the ray that picks the surface point.
    pub at: Vec2,
    /// Which vectors to draw.
    pub vectors: Vec<Vector>,
    /// Index of the light whose L, R and H are drawn.
    pub light: usize,
    /// Arrow length in world units.
    pub length: f32,
    /// Label positions chosen by hand: the offset (canvas units) from a vector's arrow tip
    /// to the centre of its letter. Other labels are placed automatically, clear of every
    /// arrow and of each other.
    pub label_offsets: Vec<(Vector, Vec2)>,
    /// A small inset showing the vectors from the side, where one pointing at the viewer
    /// (drawn ⊙ in the view) has its full length.
    pub inset: Option<InsetView>,
}

/// The view a probe's inset shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum InsetView {
    /// From the side: the plane through V and the normal, the viewer to the right.
    Side,
}

impl Probe {
    /// A probe at `at` drawing all five vectors for light 0, arrows 0.6 units long.
    pub fn new(at: Vec2) -> Self {
        Self {
            at,
            vectors: Vector::ALL.to_vec(),
            light: 0,
            length: 0.6,
            label_offsets: Vec::new(),
            inset: None,
        }
    }
}

/// A text label placed on the canvas.
#[derive(Clone, Debug, PartialEq)]
pub struct Label {
    /// The text.
    pub text: String,
    /// Position of the anchor point.
    pub at: Vec2,
    /// Font size in canvas units.
    pub size: f32,
    /// Face.
    pub font: FontStyle,
    /// Which point of the text sits at `at`.
    pub anchor: Anchor,
    /// Colour.
    pub color: Color,
}

impl Label {
    /// The label laid out as a text shape.
    pub fn to_shape(&self) -> Shape {
        Shape::Text(TextShape::new(
            &self.text,
            self.font,
            self.size,
            self.color,
            self.at,
            self.anchor,
        ))
    }
}

/// A complete one-panel figure.
#[derive(Clone, Debug, PartialEq)]
pub struct Figure {
    /// Canvas size in canvas units (pixels at scale 1).
    pub size: Vec2,
    /// Background; `None` is transparent.
    pub background: Option<Color>,
    /// The camera.
    pub camera: Camera,
    /// Lights in world space.
    pub lights: Vec<Light>,
    /// Objects, all depth-tested together.
    pub objects: Vec<Object>,
    /// Probes with vector arrows.
    pub probes: Vec<Probe>,
    /// Free text.
    pub labels: Vec<Label>,
    /// An explanatory 2D diagram filling the canvas, drawn over the objects.
    pub explain: Option<Primitive>,
    /// A title centred at the top.
    pub title: Option<String>,
    /// Indices into `lights` of the lights drawn where they are: a point light as a sun
    /// glyph, a spot light with its axis and cone, a directional light as parallel arrows.
    pub light_glyphs: Vec<usize>,
}

impl Figure {
    /// An empty figure of `width × height` with a white background, the default camera
    /// and no lights.
    pub fn new(width: f32, height: f32) -> Self {
        Self {
            size: Vec2::new(width, height),
            background: Some(Color::WHITE),
            camera: Camera::default(),
            lights: Vec::new(),
            objects: Vec::new(),
            probes: Vec::new(),
            labels: Vec::new(),
            explain: None,
            title: None,
            light_glyphs: Vec::new(),
        }
    }

    /// Sets the camera.
    pub fn camera(mut self, camera: Camera) -> Self {
        self.camera = camera;
        self
    }

    /// Adds a light.
    pub fn light(mut self, light: Light) -> Self {
        self.lights.push(light);
        self
    }

    /// Adds an object.
    pub fn object(mut self, object: Object) -> Self {
        self.objects.push(object);
        self
    }

    /// Adds a probe.
    pub fn probe(mut self, probe: Probe) -> Self {
        self.probes.push(probe);
        self
    }

    /// Adds a label in the math italic face, anchored at its baseline centre.
    pub fn label(mut self, text: &str, at: Vec2, size: f32) -> Self {
        self.labels.push(Label {
            text: text.to_owned(),
            at,
            size,
            font: FontStyle::MathItalic,
            anchor: Anchor::BaselineCenter,
            color: Color::BLACK,
        });
        self
    }

    /// Draws light `index` where it is (see [`Figure::light_glyphs`]).
    pub fn light_glyph(mut self, index: usize) -> Self {
        self.light_glyphs.push(index);
        self
    }

    /// Sets the explanatory diagram.
    pub fn explain(mut self, primitive: Primitive) -> Self {
        self.explain = Some(primitive);
        self
    }

    /// Sets the title.
    pub fn title(mut self, title: &str) -> Self {
        self.title = Some(title.to_owned());
        self
    }

    /// Sets the background (`None` for transparent).
    pub fn background(mut self, background: Option<Color>) -> Self {
        self.background = background;
        self
    }

    /// Lowers the figure to a display list.
    pub fn display_list(&self) -> DisplayList {
        shading::lower(self).display_list
    }

    /// Lowers the figure and also returns what each probe found.
    pub fn lower(&self) -> shading::Lowered {
        shading::lower(self)
    }

    /// What the probe at screen position `at` would find: the picked point and the full
    /// lighting explanation there (`None` if the ray misses every object).
    pub fn probe_at(&self, at: Vec2) -> Option<ProbeReadout> {
        shading::probe(self, at)
    }

    /// The point on the screen where a world-space point appears.
    pub fn world_to_screen(&self, world: Vec3) -> Option<Vec2> {
        shading::world_to_screen(self, world)
    }
}
