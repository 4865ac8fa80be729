//! The diagram file format: plain serde types mirroring the TOML, before any checking.
//!
//! These types are the *document*: they round-trip through TOML unchanged (the app edits
//! and saves them). [`super::resolve`] checks them and turns them into a [`crate::Figure`].
//! Unknown keys are errors everywhere.

use serde::{Deserialize, Serialize};

/// A whole diagram file.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Diagram {
    /// Title drawn centred at the top.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub title: Option<String>,
    /// Image size and background.
    #[serde(default)]
    pub canvas: Canvas,
    /// The camera.
    #[serde(default)]
    pub camera: CameraSpec,
    /// Light sources.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub lights: Vec<LightSpec>,
    /// Lit objects.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub objects: Vec<ObjectSpec>,
    /// Points where the N, L, V, R, H vectors are drawn.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub probes: Vec<ProbeSpec>,
    /// Free text.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub labels: Vec<LabelSpec>,
}

/// `[canvas]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Canvas {
    /// Width in canvas units (pixels at scale 1).
    pub width: f64,
    /// Height in canvas units.
    pub height: f64,
    /// `"#rrggbb"`, `"#rrggbbaa"` or `"transparent"`.
    #[serde(default = "white")]
    pub background: String,
}

fn white() -> String {
    "#ffffff".to_owned()
}

impl Default for Canvas {
    fn default() -> Self {
        Self {
            width: 600.0,
            height: 400.0,
            background: white(),
        }
    }
}

/// Perspective or orthographic.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ProjectionKind {
    /// Pinhole camera with `fov_y`.
    #[default]
    Perspective,
    /// Parallel projection showing `height` world units.
    Orthographic,
}

/// `[camera]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CameraSpec {
    /// Eye position.
    pub eye: [f64; 3],
    /// Look-at point.
    pub target: [f64; 3],
    /// Up direction.
    pub up: [f64; 3],
    /// Projection type.
    pub projection: ProjectionKind,
    /// Vertical field of view in degrees (perspective).
    pub fov_y: f64,
    /// World units shown vertically (orthographic).
    pub height: f64,
    /// Near plane distance.
    pub near: f64,
    /// Far plane distance.
    pub far: f64,
}

impl Default for CameraSpec {
    fn default() -> Self {
        Self {
            eye: [0.0, 0.0, 5.0],
            target: [0.0; 3],
            up: [0.0, 1.0, 0.0],
            projection: ProjectionKind::Perspective,
            fov_y: 30.0,
            height: 3.0,
            near: 0.1,
            far: 100.0,
        }
    }
}

/// Light type names.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LightType {
    /// Uniform ambient light (`intensity`).
    Ambient,
    /// Light at infinity (`direction`).
    Directional,
    /// Point source (`position`).
    Point,
    /// Spot light (`position`, `direction`, `exponent`, `cutoff`).
    Spot,
}

/// `[[lights]]`. Which keys are required depends on `type`; the resolver checks.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LightSpec {
    /// The light's type.
    #[serde(rename = "type")]
    pub kind: LightType,
    /// Position in world space (point, spot).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub position: Option<[f64; 3]>,
    /// Direction the light travels (directional, spot).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub direction: Option<[f64; 3]>,
    /// `Ia` of an ambient light.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub intensity: Option<[f64; 3]>,
    /// `La`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ambient: Option<[f64; 3]>,
    /// `Ld`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub diffuse: Option<[f64; 3]>,
    /// `Ls`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub specular: Option<[f64; 3]>,
    /// `[kc, kl, kq]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub attenuation: Option<[f64; 3]>,
    /// Spot exponent `e`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub exponent: Option<f64>,
    /// Spot half-angle in degrees.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cutoff: Option<f64>,
}

impl LightSpec {
    /// A light of `kind` with every optional key unset.
    pub fn new(kind: LightType) -> Self {
        Self {
            kind,
            position: None,
            direction: None,
            intensity: None,
            ambient: None,
            diffuse: None,
            specular: None,
            attenuation: None,
            exponent: None,
            cutoff: None,
        }
    }
}

/// The mesh of an object: a generated shape or an OBJ file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum MeshSpec {
    /// UV sphere.
    Sphere {
        /// Bands from pole to pole.
        #[serde(default = "default_stacks")]
        stacks: u32,
        /// Segments around.
        #[serde(default = "default_slices")]
        slices: u32,
    },
    /// Subdivided icosahedron.
    Icosphere {
        /// Subdivision steps (0–7).
        #[serde(default = "default_subdivisions")]
        subdivisions: u32,
    },
    /// The lecture's 24-vertex cube.
    Cube,
    /// Torus around y.
    Torus {
        /// Ring radius.
        #[serde(default = "default_major")]
        major: f64,
        /// Tube radius.
        #[serde(default = "default_minor")]
        minor: f64,
        /// Segments around the ring.
        #[serde(default = "default_slices")]
        rings: u32,
        /// Segments around the tube.
        #[serde(default = "default_stacks")]
        sides: u32,
    },
    /// Closed cylinder along y.
    Cylinder {
        /// Sides.
        #[serde(default = "default_slices")]
        slices: u32,
    },
    /// Square in the xz plane facing +y.
    Plane {
        /// Quads per side.
        #[serde(default = "default_divisions")]
        divisions: u32,
    },
    /// The Utah teapot.
    Teapot,
    /// An OBJ file, relative to the diagram file.
    Obj(String),
}

fn default_stacks() -> u32 {
    32
}
fn default_slices() -> u32 {
    64
}
fn default_subdivisions() -> u32 {
    3
}
fn default_major() -> f64 {
    0.7
}
fn default_minor() -> f64 {
    0.3
}
fn default_divisions() -> u32 {
    8
}

/// `transform = { translate, rotate_deg, scale }`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TransformSpec {
    /// Offset.
    pub translate: [f64; 3],
    /// Rotation about x, y, z in degrees.
    pub rotate_deg: [f64; 3],
    /// Scale per axis.
    pub scale: [f64; 3],
}

impl Default for TransformSpec {
    fn default() -> Self {
        Self {
            translate: [0.0; 3],
            rotate_deg: [0.0; 3],
            scale: [1.0; 3],
        }
    }
}

/// A material: a preset name or explicit coefficients.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum MaterialSpec {
    /// A name from the preset table (`shadelab materials`).
    Preset(String),
    /// Explicit coefficients.
    Custom(CustomMaterial),
}

impl Default for MaterialSpec {
    fn default() -> Self {
        Self::Preset("default".to_owned())
    }
}

/// `material = { ambient, diffuse, specular, shininess }`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CustomMaterial {
    /// `ka`.
    pub ambient: [f64; 3],
    /// `kd`.
    pub diffuse: [f64; 3],
    /// `ks`.
    pub specular: [f64; 3],
    /// Exponent `n`.
    pub shininess: f64,
}

/// `shading = …`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ShadingSpec {
    /// Once per face.
    Flat,
    /// Per vertex, colours interpolated.
    Gouraud,
    /// Per pixel.
    #[default]
    Phong,
    /// Per pixel, diffuse quantized to `levels` bands.
    Toon,
    /// Per pixel, two colours split at `threshold`.
    TwoTone,
}

/// `reflection = …`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ReflectionSpec {
    /// `(R·V)^n`.
    #[default]
    Phong,
    /// `(N·H)^n`.
    BlinnPhong,
}

/// How missing OBJ normals are computed.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum NormalsSpec {
    /// Face normals weighted by area.
    #[default]
    Area,
    /// Face normals weighted by corner angle.
    Angle,
}

/// `[[objects]]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectSpec {
    /// Geometry.
    pub mesh: MeshSpec,
    /// Placement.
    #[serde(default)]
    pub transform: TransformSpec,
    /// Material preset or coefficients.
    #[serde(default)]
    pub material: MaterialSpec,
    /// Shading mode.
    #[serde(default)]
    pub shading: ShadingSpec,
    /// Toon bands (`shading = "toon"`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub levels: Option<u32>,
    /// Two-tone split on N·L (`shading = "two-tone"`), default 0.5.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub threshold: Option<f64>,
    /// Two-tone colours `[lit, unlit]` as `"#rrggbb"`, default yellow and red.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub colors: Option<[String; 2]>,
    /// Specular form.
    #[serde(default)]
    pub reflection: ReflectionSpec,
    /// Vertex-normal weighting for OBJ files without normals.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub normals: Option<NormalsSpec>,
}

impl ObjectSpec {
    /// A Phong-shaded object with the default material.
    pub fn new(mesh: MeshSpec) -> Self {
        Self {
            mesh,
            transform: TransformSpec::default(),
            material: MaterialSpec::default(),
            shading: ShadingSpec::default(),
            levels: None,
            threshold: None,
            colors: None,
            reflection: ReflectionSpec::default(),
            normals: None,
        }
    }
}

/// `[[probes]]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProbeSpec {
    /// Screen position `[x, y]` in canvas units.
    pub at: [f64; 2],
    /// Vectors to draw, from `"N" "L" "V" "R" "H"`; default all five.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vectors: Option<Vec<String>>,
    /// Index into `lights` of the light whose L, R, H are drawn; default the first
    /// non-ambient light.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub light: Option<usize>,
    /// Arrow length in world units, default 0.6.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub length: Option<f64>,
}

/// Font names in files.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FontSpec {
    /// Serif italic, for symbols.
    #[default]
    Math,
    /// Sans.
    Sans,
    /// Sans bold.
    Bold,
}

/// Anchor names in files.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum AnchorSpec {
    /// Left end of the baseline.
    Left,
    /// Middle of the baseline.
    #[default]
    Center,
    /// Right end of the baseline.
    Right,
    /// Centre of the cap-height box.
    Middle,
}

/// `[[labels]]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LabelSpec {
    /// The text.
    pub text: String,
    /// Anchor position `[x, y]` in canvas units.
    pub at: [f64; 2],
    /// Font size, default 18.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub size: Option<f64>,
    /// Face.
    #[serde(default)]
    pub font: FontSpec,
    /// Which point of the text sits at `at`.
    #[serde(default)]
    pub anchor: AnchorSpec,
    /// `"#rrggbb"`, default near-black.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub color: Option<String>,
}
