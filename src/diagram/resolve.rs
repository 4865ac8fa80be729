//! Resolution: a checked [`Diagram`] document becomes a [`Figure`].
//!
//! Every value is validated here (finite, in range, present where its type needs it), so
//! that lowering and rendering cannot fail. Errors carry the key path of the offending
//! value; [`super`] turns the path into a line and column.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use glam::{Vec2, Vec3};

use super::format::*;
use super::messages::{count, number, suggestion};
use crate::camera::{Camera, Projection};
use crate::display::{Anchor, Color, FontStyle, ShadingMode};
use crate::figure::{
    Edges, Figure, HiddenLines, InsetView, Label, NormalArrows, NormalsAt, Object, Probe, Vector,
    Wireframe,
};
use crate::geometry::{self, Mesh, NormalWeighting, Transform};
use crate::lighting::{Attenuation, Illumination, Light, LightKind, Material, PRESETS, Reflection};

/// One step of a key path: a table key or an array index.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Key {
    /// A table key.
    Name(&'static str),
    /// A table key that is not a fixed name (a dotted key of a panel's `set`).
    Text(String),
    /// An array element.
    Index(usize),
}

/// A resolution error: where (key path) and what.
#[derive(Clone, Debug, PartialEq)]
pub struct ResolveError {
    /// Path of the offending value from the document root.
    pub path: Vec<Key>,
    /// What is wrong.
    pub message: String,
    /// How to fix it, when the message does not say (`did you mean …?`).
    pub help: Option<String>,
    /// For errors inside a referenced file (OBJ): that file, and the 1-based line and
    /// column there, plus the file's text for the snippet.
    pub external: Option<Box<External>>,
}

/// A position inside a file the diagram refers to.
#[derive(Clone, Debug, PartialEq)]
pub struct External {
    /// The referenced file.
    pub path: std::path::PathBuf,
    /// Its text.
    pub source: String,
    /// 1-based line.
    pub line: usize,
    /// 1-based column.
    pub column: usize,
}

mod explain;

type Result<T> = std::result::Result<T, ResolveError>;

/// Loads files referenced by a diagram (OBJ meshes). The CLI reads from disk; the app
/// and tests can supply files from memory.
pub trait FileSource {
    /// The text of the file at `path`, or a message saying why it cannot be read.
    fn read(&self, path: &Path) -> std::result::Result<String, String>;

    /// The names of the files in `folder`, for "did you mean" when a path is misspelt
    /// (none by default).
    fn file_names(&self, folder: &Path) -> Vec<String> {
        let _ = folder;
        Vec::new()
    }
}

/// Reads referenced files from the file system.
pub struct Disk;

impl FileSource for Disk {
    fn read(&self, path: &Path) -> std::result::Result<String, String> {
        std::fs::read_to_string(path).map_err(|e| e.to_string())
    }

    fn file_names(&self, folder: &Path) -> Vec<String> {
        let Ok(entries) = std::fs::read_dir(folder) else {
            return Vec::new();
        };
        entries
            .filter_map(|e| e.ok())
            .filter(|e| e.file_type().is_ok_and(|t| t.is_file()))
            .filter_map(|e| e.file_name().into_string().ok())
            .collect()
    }
}

/// What a file's `hidden` key says (left out unless `"dashed"`).
fn hidden_lines(hidden: Option<HiddenSpec>) -> HiddenLines {
    match hidden.unwrap_or_default() {
        HiddenSpec::Omit => HiddenLines::Omit,
        HiddenSpec::Dashed => HiddenLines::Dashed,
    }
}

/// Largest canvas side accepted, in canvas units.
pub const MAX_CANVAS: f64 = 8192.0;
/// Largest number of triangles in one figure (all objects together).
pub const MAX_TRIANGLES: usize = 4_000_000;

struct Resolver<'a> {
    base_dir: &'a Path,
    files: &'a dyn FileSource,
    path: Vec<Key>,
    meshes: &'a mut MeshCache,
}

/// Resolves `diagram`; OBJ paths are relative to `base_dir` and read through `files`.
pub fn resolve(diagram: &Diagram, base_dir: &Path, files: &dyn FileSource) -> Result<Figure> {
    resolve_cached(diagram, base_dir, files, &mut MeshCache::default())
}

/// [`resolve`], taking meshes from `meshes` where it holds the same one and adding those
/// it does not: the panels of a sheet that share a mesh (a sweep over materials) generate
/// or parse it once, and so does a sequence of frames that keeps the cache.
pub fn resolve_cached(
    diagram: &Diagram,
    base_dir: &Path,
    files: &dyn FileSource,
    meshes: &mut MeshCache,
) -> Result<Figure> {
    Resolver {
        base_dir,
        files,
        path: Vec::new(),
        meshes,
    }
    .diagram(diagram)
}

/// Resolved meshes, by what they were resolved from: the mesh description and normal
/// weighting, and for an OBJ file its text (a file that changed is parsed again). Meshes
/// are shared, not copied. Keep one across the frames of an app, and call
/// [`MeshCache::forget_unused`] after each, so that it holds what the last frame used.
#[derive(Clone, Debug, Default)]
pub struct MeshCache {
    entries: Vec<CachedMesh>,
}

#[derive(Clone, Debug)]
struct CachedMesh {
    spec: MeshSpec,
    weighting: NormalWeighting,
    /// The text of the OBJ file the mesh was read from.
    source: Option<String>,
    mesh: Arc<Mesh>,
    /// Whether a resolution took it since the last [`MeshCache::forget_unused`].
    used: bool,
}

impl MeshCache {
    /// Forgets the meshes no resolution has taken since the last call.
    pub fn forget_unused(&mut self) {
        self.entries.retain(|e| e.used);
        for entry in &mut self.entries {
            entry.used = false;
        }
    }

    /// How many meshes it holds.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// Whether it holds no mesh.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    fn take(
        &mut self,
        spec: &MeshSpec,
        weighting: NormalWeighting,
        source: Option<&str>,
    ) -> Option<Arc<Mesh>> {
        let entry = self.entries.iter_mut().find(|e| {
            e.spec == *spec && e.weighting == weighting && e.source.as_deref() == source
        })?;
        entry.used = true;
        Some(Arc::clone(&entry.mesh))
    }
}

impl Resolver<'_> {
    fn error<T>(&self, message: impl Into<String>) -> Result<T> {
        self.error_with_help(message, None)
    }

    fn error_with_help<T>(&self, message: impl Into<String>, help: Option<String>) -> Result<T> {
        Err(ResolveError {
            path: self.path.clone(),
            message: message.into(),
            help,
            external: None,
        })
    }

    fn at<T>(&mut self, key: Key, f: impl FnOnce(&mut Self) -> Result<T>) -> Result<T> {
        self.path.push(key);
        let result = f(self);
        self.path.pop();
        result
    }

    fn field<T>(
        &mut self,
        name: &'static str,
        f: impl FnOnce(&mut Self) -> Result<T>,
    ) -> Result<T> {
        self.at(Key::Name(name), f)
    }

    fn diagram(&mut self, d: &Diagram) -> Result<Figure> {
        if !d.panels.is_empty() || d.sweep.is_some() {
            let key = if d.panels.is_empty() {
                "sweep"
            } else {
                "panels"
            };
            return self.field(key, |r| {
                r.error("this diagram has several panels; load it as a sheet")
            });
        }
        let (size, background) = self.field("canvas", |r| r.canvas(&d.canvas))?;
        let camera = self.field("camera", |r| r.camera(&d.camera))?;
        let lights: Vec<Light> = self.field("lights", |r| {
            d.lights
                .iter()
                .enumerate()
                .map(|(i, l)| r.at(Key::Index(i), |r| r.light(l)))
                .collect()
        })?;
        let light_glyphs: Vec<usize> = self.field("lights", |r| {
            d.lights
                .iter()
                .enumerate()
                .filter(|(_, l)| l.glyph)
                .map(|(i, l)| {
                    r.at(Key::Index(i), |r| {
                        if l.kind == LightType::Ambient {
                            r.field("glyph", |r| {
                                r.error("an ambient light is everywhere; it has no glyph to draw")
                            })
                        } else {
                            Ok(i)
                        }
                    })
                })
                .collect()
        })?;
        let objects: Vec<Object> = self.field("objects", |r| {
            d.objects
                .iter()
                .enumerate()
                .map(|(i, o)| r.at(Key::Index(i), |r| r.object(o)))
                .collect()
        })?;
        let triangles: usize = objects.iter().map(|o| o.mesh.triangles.len()).sum();
        if triangles > MAX_TRIANGLES {
            return self.field("objects", |r| {
                r.error(format!(
                    "the objects have {triangles} triangles together; the limit is {MAX_TRIANGLES}"
                ))
            });
        }
        let probes = self.field("probes", |r| {
            d.probes
                .iter()
                .enumerate()
                .map(|(i, p)| r.at(Key::Index(i), |r| r.probe(p, &lights, size)))
                .collect()
        })?;
        // The document as a table, to check the keys labels describe against.
        let document = if d.labels.iter().any(|l| l.describes.is_some()) {
            match toml::Table::try_from(d) {
                Ok(table) => table,
                Err(e) => return self.error(e.to_string()),
            }
        } else {
            toml::Table::new()
        };
        let labels = self.field("labels", |r| {
            d.labels
                .iter()
                .enumerate()
                .map(|(i, l)| r.at(Key::Index(i), |r| r.label(l, &document)))
                .collect()
        })?;
        let explain = match &d.explain {
            Some(e) => Some(self.field("explain", |r| r.explain(e, background))?),
            None => None,
        };
        Ok(Figure {
            size,
            background,
            camera,
            lights,
            objects,
            probes,
            labels,
            explain,
            title: d.title.clone(),
            light_glyphs,
        })
    }

    fn canvas(&mut self, c: &Canvas) -> Result<(Vec2, Option<Color>)> {
        let width = self.field("width", |r| r.range(c.width, 1.0, MAX_CANVAS))?;
        let height = self.field("height", |r| r.range(c.height, 1.0, MAX_CANVAS))?;
        let background = self.field("background", |r| {
            if c.background == "transparent" {
                Ok(None)
            } else {
                r.color(&c.background, true).map(Some)
            }
        })?;
        Ok((Vec2::new(width as f32, height as f32), background))
    }

    fn camera(&mut self, c: &CameraSpec) -> Result<Camera> {
        let eye = self.field("eye", |r| r.vector(c.eye))?;
        let target = self.field("target", |r| r.vector(c.target))?;
        if (target - eye).length() < 1e-6 {
            return self.field("target", |r| {
                r.error("the camera target must differ from the eye position")
            });
        }
        let up = self.field("up", |r| r.direction(c.up))?;
        if (target - eye).normalize().cross(up).length() < 1e-4 {
            return self.field("up", |r| {
                r.error("`up` must not be parallel to the viewing direction")
            });
        }
        let projection = match c.projection {
            ProjectionKind::Perspective => Projection::Perspective {
                fov_y_deg: self.field("fov_y", |r| r.open_range(c.fov_y, 0.0, 180.0))? as f32,
            },
            ProjectionKind::Orthographic => Projection::Orthographic {
                height: self.field("height", |r| r.open_range(c.height, 0.0, 1e6))? as f32,
            },
        };
        let near = self.field("near", |r| r.open_range(c.near, 0.0, 1e6))?;
        let far = self.field("far", |r| r.open_range(c.far, 0.0, 1e7))?;
        if far <= near {
            return self.field("far", |r| {
                r.error(format!(
                    "`far` ({}) must be greater than `near` ({})",
                    number(far),
                    number(near)
                ))
            });
        }
        Ok(Camera {
            eye,
            target,
            up,
            projection,
            near: near as f32,
            far: far as f32,
        })
    }

    fn light(&mut self, l: &LightSpec) -> Result<Light> {
        let forbid = |r: &mut Self, present: bool, name: &'static str, kind: &str| -> Result<()> {
            if present {
                r.field(name, |r| r.error(format!("{kind} lights take no `{name}`")))
            } else {
                Ok(())
            }
        };
        if l.kind == LightType::Ambient {
            for (present, name) in [
                (l.position.is_some(), "position"),
                (l.direction.is_some(), "direction"),
                (l.ambient.is_some(), "ambient"),
                (l.diffuse.is_some(), "diffuse"),
                (l.specular.is_some(), "specular"),
                (l.attenuation.is_some(), "attenuation"),
                (l.exponent.is_some(), "exponent"),
                (l.cutoff.is_some(), "cutoff"),
            ] {
                forbid(self, present, name, "ambient")?;
            }
            let intensity = self.field("intensity", |r| match l.intensity {
                Some(c) => r.intensity(c),
                None => r.error("ambient lights need `intensity = [r, g, b]` (Ia)"),
            })?;
            return Ok(Light::ambient(intensity));
        }
        if l.intensity.is_some() {
            return self.field("intensity", |r| {
                r.error("`intensity` is only for ambient lights; use `ambient`, `diffuse` and `specular`")
            });
        }
        let kind_name = match l.kind {
            LightType::Directional => "directional",
            LightType::Point => "point",
            LightType::Spot => "spot",
            LightType::Ambient => "ambient",
        };
        let needs =
            |r: &mut Self, value: Option<[f64; 3]>, name: &'static str| -> Result<[f64; 3]> {
                match value {
                    Some(v) => Ok(v),
                    None => r.error(format!("{kind_name} lights need `{name} = [x, y, z]`")),
                }
            };
        let kind = match l.kind {
            LightType::Directional => {
                forbid(self, l.position.is_some(), "position", "directional")?;
                forbid(self, l.exponent.is_some(), "exponent", "directional")?;
                forbid(self, l.cutoff.is_some(), "cutoff", "directional")?;
                forbid(self, l.attenuation.is_some(), "attenuation", "directional")?;
                let d = needs(self, l.direction, "direction")?;
                LightKind::Directional {
                    direction: self.field("direction", |r| r.direction(d))?,
                }
            }
            LightType::Point => {
                forbid(self, l.direction.is_some(), "direction", "point")?;
                forbid(self, l.exponent.is_some(), "exponent", "point")?;
                forbid(self, l.cutoff.is_some(), "cutoff", "point")?;
                let p = needs(self, l.position, "position")?;
                LightKind::Point {
                    position: self.field("position", |r| r.vector(p))?,
                }
            }
            LightType::Spot | LightType::Ambient => {
                let p = needs(self, l.position, "position")?;
                let d = needs(self, l.direction, "direction")?;
                let position = self.field("position", |r| r.vector(p))?;
                let direction = self.field("direction", |r| r.direction(d))?;
                let exponent = self.field("exponent", |r| {
                    r.range(l.exponent.unwrap_or(0.0), 0.0, 10_000.0)
                })?;
                let cutoff = self.field("cutoff", |r| {
                    let cutoff = r.finite(l.cutoff.unwrap_or(45.0))?;
                    if cutoff == 180.0 || (cutoff > 0.0 && cutoff <= 90.0) {
                        Ok(cutoff)
                    } else {
                        r.error(format!(
                            "must be more than 0 and at most 90 degrees, or 180 for a light \
                             without a cone (as in OpenGL); it is {}",
                            number(cutoff)
                        ))
                    }
                })?;
                // OpenGL's GL_SPOT_CUTOFF = 180: no cone, the light is a point light.
                if cutoff == 180.0 {
                    LightKind::Point { position }
                } else {
                    LightKind::Spot {
                        position,
                        direction,
                        exponent: exponent as f32,
                        cos_cutoff: crate::math::cos((cutoff as f32).to_radians()),
                    }
                }
            }
        };
        let ambient = self.field("ambient", |r| r.intensity(l.ambient.unwrap_or([0.0; 3])))?;
        let diffuse = self.field("diffuse", |r| r.intensity(l.diffuse.unwrap_or([1.0; 3])))?;
        let specular = self.field("specular", |r| r.intensity(l.specular.unwrap_or([1.0; 3])))?;
        let [kc, kl, kq] = self
            .field("attenuation", |r| {
                let a = l.attenuation.unwrap_or([1.0, 0.0, 0.0]);
                let v = r.intensity(a)?;
                if v.max_element() <= 0.0 {
                    return r.error("attenuation [kc, kl, kq] must not be all zero");
                }
                Ok(v)
            })?
            .to_array();
        Ok(Light {
            kind,
            ambient,
            diffuse,
            specular,
            attenuation: Attenuation::NONE,
        }
        .with_attenuation(kc, kl, kq))
    }

    fn object(&mut self, o: &ObjectSpec) -> Result<Object> {
        let weighting = match o.normals {
            Some(NormalsSpec::Angle) => NormalWeighting::Angle,
            Some(NormalsSpec::Area) | None => NormalWeighting::Area,
        };
        if o.normals.is_some() && !matches!(o.mesh, MeshSpec::Obj(_)) {
            return self.field("normals", |r| {
                r.error("`normals` only applies to OBJ meshes")
            });
        }
        let mesh = self.field("mesh", |r| r.mesh(&o.mesh, weighting))?;
        let transform = self.field("transform", |r| r.transform(&o.transform))?;
        let material = self.field("material", |r| r.material(&o.material))?;
        let reflection = match o.reflection {
            ReflectionSpec::Phong => Reflection::Phong,
            ReflectionSpec::BlinnPhong => Reflection::BlinnPhong,
        };
        if o.levels.is_some() && o.shading != ShadingSpec::Toon {
            return self.field("levels", |r| {
                r.error("`levels` applies only to `shading = \"toon\"`")
            });
        }
        if (o.threshold.is_some() || o.colors.is_some()) && o.shading != ShadingSpec::TwoTone {
            let key = if o.threshold.is_some() {
                "threshold"
            } else {
                "colors"
            };
            return self.field(key, |r| {
                r.error(format!("`{key}` applies only to `shading = \"two-tone\"`"))
            });
        }
        let (shading, illumination) = match o.shading {
            ShadingSpec::Flat => (ShadingMode::Flat, Illumination::Phong(reflection)),
            ShadingSpec::Gouraud => (ShadingMode::Gouraud, Illumination::Phong(reflection)),
            ShadingSpec::Phong => (ShadingMode::Phong, Illumination::Phong(reflection)),
            ShadingSpec::Toon => {
                let levels = self.field("levels", |r| {
                    let levels = o.levels.unwrap_or(3);
                    if (1..=256).contains(&levels) {
                        Ok(levels)
                    } else {
                        r.error(format!(
                            "must be a whole number between 1 and 256; it is {levels}"
                        ))
                    }
                })?;
                (ShadingMode::Phong, Illumination::ToonBands { levels })
            }
            ShadingSpec::TwoTone => {
                let threshold = self.field("threshold", |r| {
                    r.range(o.threshold.unwrap_or(0.5), -1.0, 1.0)
                })? as f32;
                let [lit, unlit] = match &o.colors {
                    Some([a, b]) => self.field("colors", |r| {
                        let to_rgb =
                            |c: Color| Vec3::new(c.r as f32, c.g as f32, c.b as f32) / 255.0;
                        let lit = r.at(Key::Index(0), |r| r.color(a, false))?;
                        let unlit = r.at(Key::Index(1), |r| r.color(b, false))?;
                        Ok([to_rgb(lit), to_rgb(unlit)])
                    })?,
                    None => [Vec3::new(1.0, 1.0, 0.0), Vec3::new(1.0, 0.0, 0.0)],
                };
                (
                    ShadingMode::Phong,
                    Illumination::ToonTwoTone {
                        threshold,
                        lit,
                        unlit,
                    },
                )
            }
        };
        let edges = self.field("edges", |r| {
            o.edges
                .iter()
                .enumerate()
                .map(|(i, e)| {
                    if o.edges.len() == 1 {
                        r.edges(e)
                    } else {
                        r.at(Key::Index(i), |r| r.edges(e))
                    }
                })
                .collect::<Result<Vec<_>>>()
        })?;
        let normals = match &o.show_normals {
            Some(n) => Some(self.field("show_normals", |r| r.show_normals(n))?),
            None => None,
        };
        Ok(Object {
            mesh,
            transform,
            material,
            shading,
            illumination,
            edges,
            normals,
        })
    }

    fn edges(&mut self, e: &EdgesSpec) -> Result<Edges> {
        if e.show.is_empty() {
            return self.field("show", |r| {
                r.error(
                    "`show` lists the edges to draw: any of \"silhouette\", \"creases\", \
                     \"intersections\", \"wireframe\", \"boundary\"",
                )
            });
        }
        let has = |kind: EdgeKind| e.show.contains(&kind);
        if e.wireframe.is_some() && !has(EdgeKind::Wireframe) {
            return self.field("wireframe", |r| {
                r.error("`wireframe` chooses a wireframe's edges; add \"wireframe\" to `show`")
            });
        }
        if e.crease_angle.is_some() && !has(EdgeKind::Creases) {
            return self.field("crease_angle", |r| {
                r.error("`crease_angle` applies to creases; add \"creases\" to `show`")
            });
        }
        let wireframe_only = e.show.iter().all(|&k| k == EdgeKind::Wireframe);
        let width = self.field("width", |r| {
            r.open_range(
                e.width.unwrap_or(if wireframe_only { 1.0 } else { 2.5 }),
                0.0,
                100.0,
            )
        })? as f32;
        let color = match &e.color {
            Some(c) => self.field("color", |r| r.color(c, false))?,
            None if wireframe_only => Color::rgb(0x22, 0x22, 0x22),
            None => Color::BLACK,
        };
        let crease_angle_deg = self.field("crease_angle", |r| {
            r.range(e.crease_angle.unwrap_or(30.0), 0.0, 180.0)
        })? as f32;
        Ok(Edges {
            silhouette: has(EdgeKind::Silhouette),
            creases: has(EdgeKind::Creases),
            boundary: has(EdgeKind::Boundary),
            intersections: has(EdgeKind::Intersections),
            wireframe: has(EdgeKind::Wireframe).then(|| match e.wireframe.unwrap_or_default() {
                WireframeSpec::Triangles => Wireframe::Triangles,
                WireframeSpec::Polygons => Wireframe::Polygons,
            }),
            crease_angle_deg,
            width,
            color,
            hidden: hidden_lines(e.hidden),
        })
    }

    fn show_normals(&mut self, n: &ShowNormalsSpec) -> Result<NormalArrows> {
        let at = match n.at {
            NormalsAtSpec::Vertex => NormalsAt::Vertex,
            NormalsAtSpec::Averaged => NormalsAt::Averaged,
            NormalsAtSpec::Face => NormalsAt::Face,
        };
        let defaults = NormalArrows::new(at);
        let length = self.field("length", |r| {
            r.open_range(n.length.map_or(f64::from(defaults.length), |v| v), 0.0, 1e4)
        })? as f32;
        let every = self.field("every", |r| {
            let every = n.every.unwrap_or(1);
            if every >= 1 {
                Ok(every)
            } else {
                r.error("`every` must be at least 1 (1 draws every normal)")
            }
        })?;
        let color = match &n.color {
            Some(c) => self.field("color", |r| r.color(c, false))?,
            None => defaults.color,
        };
        let width = self.field("width", |r| {
            r.open_range(n.width.map_or(f64::from(defaults.width), |v| v), 0.0, 100.0)
        })? as f32;
        Ok(NormalArrows {
            at,
            length,
            every,
            color,
            width,
            hidden: hidden_lines(n.hidden),
        })
    }

    /// The mesh `m` describes, from the cache or generated or parsed (then checked and
    /// cached).
    fn mesh(&mut self, m: &MeshSpec, weighting: NormalWeighting) -> Result<Arc<Mesh>> {
        if !matches!(m, MeshSpec::Obj(_))
            && let Some(mesh) = self.meshes.take(m, weighting, None)
        {
            return Ok(mesh);
        }
        // The text of an OBJ file, read before the cache is asked: it holds the file's mesh
        // only for the same text.
        let mut source = None;
        let count =
            |r: &mut Self, name: &'static str, value: u32, min: u32, max: u32| -> Result<u32> {
                r.at(Key::Name(name), |r| {
                    if (min..=max).contains(&value) {
                        Ok(value)
                    } else {
                        r.error(format!(
                            "must be a whole number between {min} and {max}; it is {value}"
                        ))
                    }
                })
            };
        let mut mesh = match m {
            MeshSpec::Sphere { stacks, slices } => self.field("sphere", |r| {
                Ok(geometry::sphere(
                    count(r, "stacks", *stacks, 2, 1024)?,
                    count(r, "slices", *slices, 3, 2048)?,
                ))
            })?,
            MeshSpec::Icosphere { subdivisions } => self.field("icosphere", |r| {
                Ok(geometry::icosphere(count(
                    r,
                    "subdivisions",
                    *subdivisions,
                    0,
                    7,
                )?))
            })?,
            MeshSpec::Cube => geometry::cube(),
            MeshSpec::Torus {
                major,
                minor,
                rings,
                sides,
            } => self.field("torus", |r| {
                let major = r.field("major", |r| r.open_range(*major, 0.0, 1e6))? as f32;
                let minor = r.field("minor", |r| r.open_range(*minor, 0.0, 1e6))? as f32;
                Ok(geometry::torus(
                    major,
                    minor,
                    count(r, "rings", *rings, 3, 2048)?,
                    count(r, "sides", *sides, 3, 1024)?,
                ))
            })?,
            MeshSpec::Cylinder { slices } => self.field("cylinder", |r| {
                Ok(geometry::cylinder(count(r, "slices", *slices, 3, 4096)?))
            })?,
            MeshSpec::Plane { divisions } => self.field("plane", |r| {
                Ok(geometry::plane(count(r, "divisions", *divisions, 1, 1024)?))
            })?,
            MeshSpec::Teapot { subdivisions } => self.field("teapot", |r| {
                Ok(geometry::teapot(count(
                    r,
                    "subdivisions",
                    *subdivisions,
                    1,
                    64,
                )?))
            })?,
            MeshSpec::Obj(file) => {
                let (path, text) = self.field("obj", |r| r.obj_source(file))?;
                if let Some(mesh) = self.meshes.take(m, weighting, Some(&text)) {
                    return Ok(mesh);
                }
                let mesh = self.field("obj", |r| r.parse_obj(&path, &text, weighting))?;
                source = Some(text);
                mesh
            }
        };
        if mesh.triangles.len() > MAX_TRIANGLES {
            return self.error(format!(
                "the mesh has {} triangles; the limit is {MAX_TRIANGLES}",
                mesh.triangles.len()
            ));
        }
        if let Err(e) = mesh.validate() {
            return self.error(format!("invalid mesh: {e}"));
        }
        let mesh = Arc::new(mesh);
        self.meshes.entries.push(CachedMesh {
            spec: m.clone(),
            weighting,
            source,
            mesh: Arc::clone(&mesh),
            used: true,
        });
        Ok(mesh)
    }

    /// The path and text of OBJ file `file`.
    fn obj_source(&mut self, file: &str) -> Result<(PathBuf, String)> {
        let path = self.base_dir.join(file);
        let source = match self.files.read(&path) {
            Ok(s) => s,
            Err(e) => {
                // `models/tepot.obj` → `models/teapot.obj`, among the folder's OBJ files.
                let (folder, name) = file.rsplit_once('/').unwrap_or(("", file));
                let names: Vec<String> = self
                    .files
                    .file_names(&self.base_dir.join(folder))
                    .into_iter()
                    .filter(|n| n.to_ascii_lowercase().ends_with(".obj"))
                    .collect();
                let help = super::messages::did_you_mean(name, names.iter().map(String::as_str))
                    .map(|n| {
                        let written = if folder.is_empty() {
                            n.to_owned()
                        } else {
                            format!("{folder}/{n}")
                        };
                        format!("did you mean `{written}`?")
                    });
                return self.error_with_help(
                    format!("cannot read OBJ file `{}`: {e}", path.display()),
                    help,
                );
            }
        };
        Ok((path, source))
    }

    /// The mesh of the OBJ file at `path` with text `source`.
    fn parse_obj(&self, path: &Path, source: &str, weighting: NormalWeighting) -> Result<Mesh> {
        crate::obj::parse_obj(source, weighting).map_err(|e| ResolveError {
            path: self.path.clone(),
            message: e.message,
            help: None,
            external: Some(Box::new(External {
                path: path.to_owned(),
                source: source.to_owned(),
                line: e.line,
                column: e.column,
            })),
        })
    }

    fn transform(&mut self, t: &TransformSpec) -> Result<Transform> {
        let translate = self.field("translate", |r| r.vector(t.translate))?;
        let rotate_deg = self.field("rotate_deg", |r| r.vector(t.rotate_deg))?;
        let scale = self.field("scale", |r| {
            let s = r.vector(t.scale)?;
            if s.abs().min_element() < 1e-6 {
                return r
                    .error("scale factors must be non-zero (a flattened object has no normals)");
            }
            Ok(s)
        })?;
        Ok(Transform {
            translate,
            rotate_deg,
            scale,
        })
    }

    fn material(&mut self, m: &MaterialSpec) -> Result<Material> {
        match m {
            MaterialSpec::Preset(name) => self.preset(name),
            MaterialSpec::Custom(c) => Ok(Material {
                ambient: self.field("ambient", |r| r.intensity(c.ambient))?,
                diffuse: self.field("diffuse", |r| r.intensity(c.diffuse))?,
                specular: self.field("specular", |r| r.intensity(c.specular))?,
                shininess: self.field("shininess", |r| r.shininess(c.shininess))?,
            }),
            MaterialSpec::PresetWith(o) => {
                let base = self.field("preset", |r| r.preset(&o.preset))?;
                let rgb = |r: &mut Self, name: &'static str, v: Option<[f64; 3]>, d: Vec3| match v {
                    Some(v) => r.field(name, |r| r.intensity(v)),
                    None => Ok(d),
                };
                Ok(Material {
                    ambient: rgb(self, "ambient", o.ambient, base.ambient)?,
                    diffuse: rgb(self, "diffuse", o.diffuse, base.diffuse)?,
                    specular: rgb(self, "specular", o.specular, base.specular)?,
                    shininess: match o.shininess {
                        Some(n) => self.field("shininess", |r| r.shininess(n))?,
                        None => base.shininess,
                    },
                })
            }
        }
    }

    /// A preset by name: `default` or a row of [`PRESETS`].
    fn preset(&self, name: &str) -> Result<Material> {
        if name == "default" {
            return Ok(Material::DEFAULT);
        }
        if let Some(m) = Material::preset(name) {
            return Ok(m);
        }
        let names = std::iter::once("default").chain(PRESETS.iter().map(|p| p.name));
        let help = suggestion(name, names.clone()).unwrap_or_else(|| {
            format!(
                "`shadelab materials` lists the presets: {}",
                names.collect::<Vec<_>>().join(", ")
            )
        });
        self.error_with_help(format!("unknown material preset `{name}`"), Some(help))
    }

    fn shininess(&self, n: f64) -> Result<f32> {
        Ok(self.range(n, 0.0, 100_000.0)? as f32)
    }

    fn probe(&mut self, p: &ProbeSpec, lights: &[Light], size: Vec2) -> Result<Probe> {
        let at = self.field("at", |r| {
            let x = r.range(p.at[0], 0.0, size.x as f64)?;
            let y = r.range(p.at[1], 0.0, size.y as f64)?;
            Ok(Vec2::new(x as f32, y as f32))
        })?;
        let vectors = match &p.vectors {
            None => Vector::ALL.to_vec(),
            Some(names) => self.field("vectors", |r| {
                names
                    .iter()
                    .enumerate()
                    .map(|(i, n)| {
                        r.at(Key::Index(i), |r| {
                            Vector::ALL
                                .into_iter()
                                .find(|v| v.letter().eq_ignore_ascii_case(n))
                                .map_or_else(
                                    || {
                                        r.error(format!(
                                            "unknown vector `{n}`; use N, L, V, R or H"
                                        ))
                                    },
                                    Ok,
                                )
                        })
                    })
                    .collect::<Result<Vec<_>>>()
            })?,
        };
        let is_directed = |l: &Light| !matches!(l.kind, LightKind::Ambient);
        let light = match p.light {
            Some(i) => self.field("light", |r| match lights.get(i) {
                Some(l) if is_directed(l) => Ok(i),
                Some(_) => r.error(format!("light {i} is ambient and has no direction to draw")),
                None => r.error(format!(
                    "there is no light {i}; the diagram has {}",
                    count(lights.len(), "light", "lights")
                )),
            })?,
            None => match lights.iter().position(is_directed) {
                Some(i) => i,
                None if vectors.iter().all(|v| matches!(v, Vector::N | Vector::V)) => 0,
                None => return self.error("the probe draws L, R or H but the diagram has no point, spot or directional light"),
            },
        };
        let length = self.field("length", |r| {
            r.open_range(p.length.unwrap_or(0.6), 0.0, 1e4)
        })? as f32;
        let label_offsets = self.field("label_offsets", |r| {
            p.label_offsets
                .iter()
                .map(|(name, &[dx, dy])| {
                    r.at(Key::Text(name.clone()), |r| {
                        let Some(vector) = Vector::ALL
                            .into_iter()
                            .find(|v| v.letter().eq_ignore_ascii_case(name))
                        else {
                            return r
                                .error(format!("unknown vector `{name}`; use N, L, V, R or H"));
                        };
                        if !vectors.contains(&vector) {
                            return r.error(format!(
                                "the probe does not draw {}; add it to `vectors`",
                                vector.letter()
                            ));
                        }
                        let offset = Vec2::new(
                            r.range(dx, -1000.0, 1000.0)? as f32,
                            r.range(dy, -1000.0, 1000.0)? as f32,
                        );
                        Ok((vector, offset))
                    })
                })
                .collect::<Result<Vec<_>>>()
        })?;
        Ok(Probe {
            at,
            vectors,
            light,
            length,
            label_offsets,
            inset: p.inset.map(|InsetSpec::Side| InsetView::Side),
        })
    }

    fn label(&mut self, l: &LabelSpec, document: &toml::Table) -> Result<Label> {
        if let Some(keys) = &l.describes {
            self.field("describes", |r| {
                keys.paths()
                    .iter()
                    .try_for_each(|key| r.described_key(key, document))
            })?;
        }
        let at = self.field("at", |r| {
            Ok(Vec2::new(
                r.range(l.at[0], -1e5, 1e5)? as f32,
                r.range(l.at[1], -1e5, 1e5)? as f32,
            ))
        })?;
        let size = self.field("size", |r| {
            r.open_range(l.size.unwrap_or(18.0), 0.0, 1000.0)
        })? as f32;
        let color = match &l.color {
            Some(c) => self.field("color", |r| r.color(c, false))?,
            None => Color::rgb(0x22, 0x22, 0x22),
        };
        let font = match l.font {
            FontSpec::Math => FontStyle::MathItalic,
            FontSpec::Sans => FontStyle::Sans,
            FontSpec::Bold => FontStyle::SansBold,
        };
        let anchor = match l.anchor {
            AnchorSpec::Left => Anchor::BaselineLeft,
            AnchorSpec::Center => Anchor::BaselineCenter,
            AnchorSpec::Right => Anchor::BaselineRight,
            AnchorSpec::Middle => Anchor::Center,
        };
        Ok(Label {
            text: l.text.clone(),
            at,
            size,
            font,
            anchor,
            color,
        })
    }

    /// Checks that a label's `describes` key is a key of the format whose list indices
    /// exist in `document` (the diagram as a table); a table key it does not hold is
    /// one left at its default.
    fn described_key(&self, key: &str, document: &toml::Table) -> Result<()> {
        let parts: Vec<&str> = key.split('.').collect();
        let known = !parts.contains(&"")
            && !super::panels::SHEET_KEYS.contains(&parts[0])
            && !matches!(parts[0], "labels" | "title")
            && super::schema::schema()
                .shape(&super::schema::schema_path(parts.iter().copied()))
                .is_some();
        if !known {
            return self.error_with_help(
                format!("`{key}` is not a key of a figure a label can describe"),
                Some(super::panels::KEY_PATH_HELP.to_owned()),
            );
        }
        let mut current: Option<&toml::Value> = None;
        for (depth, part) in parts.iter().enumerate() {
            let next = match (current, part.parse::<usize>()) {
                (None, _) => document.get(*part),
                (Some(toml::Value::Table(t)), _) => t.get(*part),
                (Some(toml::Value::Array(items)), Ok(index)) => {
                    if index >= items.len() {
                        return self.error(format!(
                            "there is no `{key}`: `{}` has {}",
                            parts[..depth].join("."),
                            count(items.len(), "entry", "entries")
                        ));
                    }
                    items.get(index)
                }
                _ => None,
            };
            match next {
                Some(v) => current = Some(v),
                None => break,
            }
        }
        Ok(())
    }

    fn finite(&self, v: f64) -> Result<f64> {
        if v.is_finite() {
            Ok(v)
        } else {
            self.error(format!("must be a finite number; it is {}", number(v)))
        }
    }

    /// `v` in `min..=max`.
    fn range(&self, v: f64, min: f64, max: f64) -> Result<f64> {
        let v = self.finite(v)?;
        if (min..=max).contains(&v) {
            Ok(v)
        } else {
            self.error(format!(
                "must be between {} and {}; it is {}",
                number(min),
                number(max),
                number(v)
            ))
        }
    }

    /// `v` strictly between `min` and `max`.
    fn open_range(&self, v: f64, min: f64, max: f64) -> Result<f64> {
        let v = self.finite(v)?;
        if v > min && v < max {
            Ok(v)
        } else {
            self.error(format!(
                "must be more than {} and less than {}; it is {}",
                number(min),
                number(max),
                number(v)
            ))
        }
    }

    /// `v` above `min` and at most `max`.
    fn above_up_to(&self, v: f64, min: f64, max: f64) -> Result<f64> {
        let v = self.finite(v)?;
        if v > min && v <= max {
            Ok(v)
        } else {
            self.error(format!(
                "must be more than {} and at most {}; it is {}",
                number(min),
                number(max),
                number(v)
            ))
        }
    }

    fn vector(&self, v: [f64; 3]) -> Result<Vec3> {
        for (i, c) in v.into_iter().enumerate() {
            if !c.is_finite() || c.abs() > 1e6 {
                return self.error(format!(
                    "coordinates must be finite numbers within ±1000000; item {} is {}",
                    i + 1,
                    number(c)
                ));
            }
        }
        Ok(Vec3::new(v[0] as f32, v[1] as f32, v[2] as f32))
    }

    fn direction(&self, v: [f64; 3]) -> Result<Vec3> {
        let d = self.vector(v)?;
        d.try_normalize().map_or_else(
            || self.error("a direction must not be the zero vector [0, 0, 0]"),
            Ok,
        )
    }

    fn intensity(&self, v: [f64; 3]) -> Result<Vec3> {
        let c = self.vector(v)?;
        if c.min_element() < 0.0 {
            return self.error("colour and coefficient values must not be negative");
        }
        Ok(c)
    }

    /// A colour `#rgb`, `#rrggbb` or `#rrggbbaa` (or `transparent` where allowed).
    fn color(&self, text: &str, transparent: bool) -> Result<Color> {
        Color::from_hex(text).map_or_else(
            || {
                let also = if transparent {
                    " or \"transparent\""
                } else {
                    ""
                };
                self.error(format!(
                    "`{text}` is not a colour; use \"#rrggbb\" (such as \"#1f77b4\"), \"#rgb\" \
                     or \"#rrggbbaa\"{also}"
                ))
            },
            Ok,
        )
    }
}
