//! Lowering: a [`Figure`] becomes a [`DisplayList`].
//!
//! Per object: model-view transform (normals by the normal matrix), lighting at vertices
//! and faces where the shading mode needs it, clipping in clip space, projection to the
//! canvas and back-face culling. All objects of a figure go into one [`Surface`] so that
//! they hide each other per pixel. The 3D overlays (edges, normals, light glyphs) follow
//! as vector shapes, their hidden parts removed against the surface's depth buffer; then
//! the explanatory diagram ([`crate::explain`]), probes, labels and the title, in that
//! order. The explanatory diagram fills the canvas below the title's band.

mod clip;
mod depth;
mod edges;
mod glyphs;
mod inset;
mod intersections;
mod labels;
mod normals;
mod overlay;
mod topology;

use std::ops::Range;

use glam::{Mat3, Vec2, Vec3, Vec4};

use crate::camera::Viewport;
use crate::display::{
    Anchor, Color, DisplayList, FontStyle, ShadingMode, Shape, Surface, SurfaceObject,
    SurfaceTriangle, SurfaceVertex, TextShape, text_width,
};
use crate::figure::{Figure, Label, Object};
use crate::geometry::{Mesh, normal_matrix};
use crate::lighting::{Explanation, Rgb, SurfacePoint, explain};
use crate::triangulate::triangulate_polygon;

use clip::ClipVertex;

pub use glyphs::{GLYPH_RADIUS, LightGlyph, light_icon};
use overlay::probe_shapes;
pub use overlay::vector_direction;

use depth::SceneDepth;
use labels::Rect;
use topology::{EyeTopology, Topology};

/// The result of lowering: the display list and what each probe found.
#[derive(Clone, Debug, PartialEq)]
pub struct Lowered {
    /// What to draw.
    pub display_list: DisplayList,
    /// One entry per probe of the figure, `None` where its ray missed every object.
    pub probes: Vec<Option<ProbeReadout>>,
    /// The glyphs of the lights in [`Figure::light_glyphs`] that have one (not ambient
    /// lights, nor lights behind the camera, nor point lights off the canvas), hidden ones
    /// included.
    pub glyphs: Vec<LightGlyph>,
    /// Whether the first shape of `display_list` is the scene's surface (there is none
    /// when no triangle is drawn).
    scene_surface: bool,
}

impl Lowered {
    /// The depth-tested surface of the figure's objects, if any triangle is drawn (the
    /// display list's first shape).
    pub fn surface(&self) -> Option<&Surface> {
        match self.display_list.shapes.first() {
            Some(Shape::Surface(surface)) if self.scene_surface => Some(surface),
            _ => None,
        }
    }
}

/// What a probe found on the surface.
#[derive(Clone, Debug, PartialEq)]
pub struct ProbeReadout {
    /// Index of the object hit.
    pub object: usize,
    /// Screen position of the picked point.
    pub screen: Vec2,
    /// The lighting model evaluated where (and with the normal) the shading mode
    /// evaluates it: the face centroid for flat shading, the picked point otherwise.
    pub explanation: Explanation,
    /// The colour the pixel shows: for Gouraud shading the interpolated vertex colours,
    /// which differ from `explanation.color` (that difference is the lesson).
    pub displayed: Rgb,
    /// The picked point on the surface, in eye space, with its shading normal; arrows
    /// start here.
    pub point: SurfacePoint,
}

/// Lowers a figure (see the module docs).
pub fn lower(figure: &Figure) -> Lowered {
    let viewport = Viewport::new(&figure.camera, figure.size);
    let surface = build_surface(figure, &viewport);
    let mut list = DisplayList::new(figure.size, figure.background);
    let probes: Vec<Option<ProbeReadout>> =
        figure.probes.iter().map(|p| pick(&surface, p.at)).collect();
    let (overlays, glyphs) = scene_overlays(figure, &viewport, &surface);
    let scene = screen_bounds(&surface);
    let lights = figure.lights.clone();
    let scene_surface = !surface.triangles.is_empty();
    if scene_surface {
        list.push(Shape::Surface(Box::new(surface)));
    }
    list.shapes.extend(overlays);
    let title_size = figure.title.as_deref().map(|t| title_size(t, figure.size));
    let (origin, size) = explain_area(figure);
    if let Some(primitive) = &figure.explain {
        list.append_translated(primitive.display_list(size), origin);
    }
    let area = Rect {
        min: origin,
        max: origin + size,
    };
    for (probe, readout) in figure.probes.iter().zip(&probes) {
        if let Some(readout) = readout {
            list.shapes.extend(probe_shapes(
                probe, readout, &viewport, &lights, area, scene,
            ));
        }
    }
    list.shapes
        .extend(figure.labels.iter().map(Label::to_shape));
    if let (Some(title), Some(size)) = (&figure.title, title_size) {
        list.push(Shape::Text(TextShape::new(
            title,
            FontStyle::SansBold,
            size,
            Color::rgb(0x22, 0x22, 0x22),
            Vec2::new(figure.size.x * 0.5, size * 1.5),
            Anchor::BaselineCenter,
        )));
    }
    Lowered {
        display_list: list,
        probes,
        glyphs,
        scene_surface,
    }
}

/// The edges, normals and light glyphs of a figure, in that order (each object's edges
/// and normals together, in object order), with the glyphs of [`Figure::light_glyphs`].
fn scene_overlays(
    figure: &Figure,
    viewport: &Viewport,
    surface: &Surface,
) -> (Vec<Shape>, Vec<LightGlyph>) {
    let wanted = figure
        .objects
        .iter()
        .any(|o| !o.edges.is_empty() || o.normals.is_some())
        || !figure.light_glyphs.is_empty();
    if !wanted {
        return (Vec::new(), Vec::new());
    }
    let depth = SceneDepth::new(surface, viewport);
    // Objects with a singular transform were left out of the surface: the surface's
    // object k is the k-th object with a normal matrix.
    let mut surface_object = Vec::with_capacity(figure.objects.len());
    let mut next = 0u32;
    for object in &figure.objects {
        let placed = normal_matrix(viewport.view * object.transform.matrix()).is_some();
        surface_object.push(placed.then_some(next));
        next += u32::from(placed);
    }
    let wants_crossings = |o: &Object| o.edges.iter().any(|e| e.intersections);
    let crossings = if figure.objects.iter().any(wants_crossings) {
        intersections::crossings(&depth)
    } else {
        Vec::new()
    };
    // A crossing belongs to the first of its two objects that draws intersections.
    let owner_of = |c: &intersections::Crossing| {
        c.triangles
            .iter()
            .map(|&t| surface.triangles[t as usize].object)
            .filter_map(|k| surface_object.iter().position(|&s| s == Some(k)))
            .filter(|&i| wants_crossings(&figure.objects[i]))
            .min()
    };
    let owners: Vec<Option<usize>> = crossings.iter().map(owner_of).collect();
    let mut shapes = Vec::new();
    for (index, object) in figure.objects.iter().enumerate() {
        if object.edges.is_empty() && object.normals.is_none() {
            continue;
        }
        let model_view = viewport.view * object.transform.matrix();
        let Some(normal_m) = normal_matrix(model_view) else {
            continue;
        };
        let topology = Topology::new(&object.mesh);
        let mesh = EyeTopology::new(&topology, model_view, surface.orthographic);
        let own: Vec<intersections::Crossing> = crossings
            .iter()
            .zip(&owners)
            .filter(|(_, o)| **o == Some(index))
            .map(|(c, _)| *c)
            .collect();
        for style in &object.edges {
            shapes.extend(edges::edge_shapes(style, &mesh, &own, &depth));
        }
        if let Some(style) = &object.normals {
            let eye: Vec<Vec3> = object
                .mesh
                .positions
                .iter()
                .map(|&p| model_view.transform_point3(p))
                .collect();
            let mut faces: Vec<FaceFrame> = Vec::new();
            for run in face_runs(&object.mesh) {
                let face = object.mesh.triangle_faces[run.start] as usize;
                if faces.len() <= face {
                    // A face number no triangle has (a gap) gets a placeholder.
                    faces.resize_with(face + 1, || FaceFrame {
                        centroid: Vec3::ZERO,
                        normal: Vec3::Z,
                    });
                }
                faces[face] = face_frame(&object.mesh, run, |i| eye[i as usize], normal_m);
            }
            shapes.extend(normals::normal_shapes(
                style, object, &mesh, &faces, normal_m, &depth,
            ));
        }
    }
    let mut glyphs = Vec::new();
    for &index in &figure.light_glyphs {
        let Some(light) = surface.lights.get(index) else {
            continue;
        };
        if let Some(glyph) = glyphs::light_glyph(index, light, &depth) {
            if !glyph.hidden || matches!(light.kind, crate::lighting::LightKind::Spot { .. }) {
                shapes.extend(glyph.shapes.iter().cloned());
            }
            glyphs.push(glyph);
        }
    }
    (shapes, glyphs)
}

/// The canvas box the surface's vertices span.
fn screen_bounds(surface: &Surface) -> Option<Rect> {
    let mut vertices = surface
        .triangles
        .iter()
        .flat_map(|t| t.vertices)
        .map(|i| surface.vertices[i as usize].screen);
    let first = vertices.next()?;
    let (min, max) = vertices.fold((first, first), |(lo, hi), p| (lo.min(p), hi.max(p)));
    Some(Rect { min, max })
}

/// Where a figure's explanatory diagram is drawn: its top-left corner and size. It fills
/// the canvas below the title's band, so that the two never overlap.
pub fn explain_area(figure: &Figure) -> (Vec2, Vec2) {
    let band = figure.title.as_deref().map_or(0.0, |t| {
        (title_size(t, figure.size) * 2.2).min(figure.size.y * 0.5)
    });
    (
        Vec2::new(0.0, band),
        Vec2::new(figure.size.x, figure.size.y - band),
    )
}

/// The font size of a figure's title: as large as suits the canvas height, but never
/// wider than the canvas.
fn title_size(title: &str, canvas: Vec2) -> f32 {
    let fitting = canvas.x * 0.94 / text_width(title, FontStyle::SansBold, 1.0).max(1e-3);
    (canvas.y * 0.05).clamp(12.0, 24.0).min(fitting)
}

/// What a probe at screen position `at` finds (see [`ProbeReadout`]).
pub fn probe(figure: &Figure, at: Vec2) -> Option<ProbeReadout> {
    let viewport = Viewport::new(&figure.camera, figure.size);
    pick(&build_surface(figure, &viewport), at)
}

/// Where a world-space point lands on the canvas, if it is in front of the camera.
pub fn world_to_screen(figure: &Figure, world: Vec3) -> Option<Vec2> {
    let viewport = Viewport::new(&figure.camera, figure.size);
    let clip = viewport.projection * viewport.view * world.extend(1.0);
    (clip.w > 0.0).then(|| viewport.clip_to_screen(clip).0)
}

/// Builds the depth-tested surface of all objects.
pub fn build_surface(figure: &Figure, viewport: &Viewport) -> Surface {
    let mut surface = Surface {
        lights: figure
            .lights
            .iter()
            .map(|l| l.to_eye(viewport.view))
            .collect(),
        orthographic: figure.camera.is_orthographic(),
        ..Surface::default()
    };
    for object in &figure.objects {
        add_object(&mut surface, object, viewport);
    }
    surface
}

fn add_object(surface: &mut Surface, object: &Object, viewport: &Viewport) {
    let model_view = viewport.view * object.transform.matrix();
    let Some(normal_m) = normal_matrix(model_view) else {
        return;
    };
    let index = surface.objects.len() as u32;
    let settings = SurfaceObject {
        material: object.material,
        illumination: object.illumination,
        shading: object.shading,
    };
    surface.objects.push(settings);
    let mesh = &object.mesh;
    let gouraud = object.shading == ShadingMode::Gouraud;
    let base = surface.vertices.len() as u32;
    // Colours (Gouraud's per vertex, flat's per face) are lit below, only for what is drawn.
    let mut clip: Vec<Vec4> = Vec::with_capacity(mesh.positions.len());
    surface.vertices.reserve(mesh.positions.len());
    for (&p, &n) in mesh.positions.iter().zip(&mesh.normals) {
        let eye_position = model_view.transform_point3(p);
        let c = viewport.projection * eye_position.extend(1.0);
        let (screen, depth, inv_w) = viewport.clip_to_window(c);
        let (screen, depth) = if c.w > 0.0 {
            (screen, depth)
        } else {
            (Vec2::ZERO, 0.0)
        };
        clip.push(c);
        surface.vertices.push(SurfaceVertex {
            screen,
            depth,
            inv_w,
            eye_position,
            eye_normal: (normal_m * n).normalize_or(Vec3::Z),
            color: Rgb::ZERO,
        });
    }
    let own = base as usize..surface.vertices.len();
    // Vertices of clipped triangles whose normal vanished, to get their face's normal.
    let mut without_normal: Vec<u32> = Vec::new();
    let first_triangle = surface.triangles.len();
    // A triangle of this object; its face's frame and colour are set once the face is done.
    let make = |vertices: [u32; 3]| SurfaceTriangle {
        vertices,
        object: index,
        face_normal: Vec3::ZERO,
        face_centroid: Vec3::ZERO,
        face_color: Rgb::ZERO,
    };
    for run in face_runs(mesh) {
        let first_drawn = surface.triangles.len();
        let first_without = without_normal.len();
        for t in &mesh.triangles[run.clone()] {
            let corners = t.map(|i| clip[i as usize]);
            let unclipped = make(t.map(|i| base + i));
            // In front of the eye, a triangle facing away stays facing away however it is
            // clipped: culled before the clip tests (half of a closed mesh).
            let in_front = corners.iter().all(|c| c.w > 0.0);
            let area = surface.signed_area(&unclipped);
            if in_front && area >= 0.0 {
                continue;
            }
            if clip::is_outside(&corners) {
                continue;
            }
            if clip::is_inside(&corners) {
                push_front_facing(surface, unclipped, area);
                continue;
            }
            let own_vertices = &surface.vertices[own.clone()];
            let polygon: Vec<ClipVertex> = t
                .iter()
                .map(|&i| {
                    let i = i as usize;
                    let vertex = &own_vertices[i];
                    ClipVertex {
                        clip: clip[i],
                        eye: vertex.eye_position,
                        normal: vertex.eye_normal,
                        color: if gouraud {
                            surface_color(
                                surface,
                                &settings,
                                vertex.eye_position,
                                vertex.eye_normal,
                            )
                        } else {
                            Rgb::ZERO
                        },
                    }
                })
                .collect();
            let clipped = clip::clip_polygon(polygon);
            if clipped.len() < 3 {
                continue;
            }
            let first = surface.vertices.len() as u32;
            let mut screen = Vec::with_capacity(clipped.len());
            for v in &clipped {
                let (at, depth, inv_w) = viewport.clip_to_window(v.clip);
                let eye_normal = v.normal.try_normalize().unwrap_or_else(|| {
                    without_normal.push(surface.vertices.len() as u32);
                    Vec3::ZERO
                });
                screen.push(at);
                surface.vertices.push(SurfaceVertex {
                    screen: at,
                    depth,
                    inv_w,
                    eye_position: v.eye,
                    eye_normal,
                    color: v.color,
                });
            }
            for [a, b, c] in triangulate_polygon(&screen) {
                let triangle = make([a, b, c].map(|k| first + k as u32));
                let area = surface.signed_area(&triangle);
                push_front_facing(surface, triangle, area);
            }
        }
        if surface.triangles.len() == first_drawn && without_normal.len() == first_without {
            continue;
        }
        let vertices = &surface.vertices[own.clone()];
        let frame = face_frame(mesh, run, |i| vertices[i as usize].eye_position, normal_m);
        for &vertex in &without_normal[first_without..] {
            surface.vertices[vertex as usize].eye_normal = frame.normal;
        }
        let color = match object.shading {
            ShadingMode::Flat if surface.triangles.len() > first_drawn => {
                surface_color(surface, &settings, frame.centroid, frame.normal)
            }
            _ => Rgb::ZERO,
        };
        for triangle in &mut surface.triangles[first_drawn..] {
            triangle.face_normal = frame.normal;
            triangle.face_centroid = frame.centroid;
            triangle.face_color = color;
        }
    }
    if gouraud {
        // The mesh's own vertices; those a clipped triangle added are lit already.
        let mut lit = vec![false; own.len()];
        for i in first_triangle..surface.triangles.len() {
            for v in surface.triangles[i].vertices {
                let Some(own_index) = (v as usize).checked_sub(own.start) else {
                    continue;
                };
                if own_index < own.len() && !lit[own_index] {
                    lit[own_index] = true;
                    let vertex = &surface.vertices[v as usize];
                    let color =
                        surface_color(surface, &settings, vertex.eye_position, vertex.eye_normal);
                    surface.vertices[v as usize].color = color;
                }
            }
        }
    }
}

/// Keeps a triangle of signed area `area` if it faces the camera, ordering it so its
/// signed area is positive. Front faces are counter-clockwise in NDC (y up), so negative in
/// canvas space (y down).
fn push_front_facing(surface: &mut Surface, mut triangle: SurfaceTriangle, area: f32) {
    if area < 0.0 {
        triangle.vertices.swap(1, 2);
        surface.triangles.push(triangle);
    }
}

fn surface_color(surface: &Surface, object: &SurfaceObject, p: Vec3, n: Vec3) -> Rgb {
    let point = SurfacePoint {
        position: p,
        normal: n,
        to_viewer: surface.to_viewer(p),
    };
    crate::lighting::shade(
        &object.material,
        &surface.lights,
        object.illumination,
        &point,
    )
}

/// A face's eye-space centroid and unit normal.
struct FaceFrame {
    centroid: Vec3,
    normal: Vec3,
}

/// The ranges of consecutive triangles of `mesh` that belong to one face. The generators
/// and the OBJ reader push a face's triangles together; were a face's triangles apart, each
/// range would be lit as a face of its own.
fn face_runs(mesh: &Mesh) -> impl Iterator<Item = Range<usize>> + '_ {
    let mut start = 0;
    mesh.triangle_faces.chunk_by(|a, b| a == b).map(move |run| {
        start += run.len();
        start - run.len()..start
    })
}

/// The eye-space centroid (area-weighted over its triangles) and unit normal of the face
/// made of `mesh`'s triangles `run`, whose vertices have eye-space positions `eye`. A face with zero area
/// falls back to its mean vertex normal.
fn face_frame(
    mesh: &Mesh,
    run: Range<usize>,
    eye: impl Fn(u32) -> Vec3,
    normal_m: Mat3,
) -> FaceFrame {
    let triangles = &mesh.triangles[run];
    let mut area_normal = Vec3::ZERO;
    let mut weighted_centroid = Vec3::ZERO;
    let mut area = 0.0f32;
    for t in triangles {
        let [a, b, c] = t.map(&eye);
        let cross = (b - a).cross(c - a);
        let length = cross.length();
        area_normal += cross;
        area += length;
        weighted_centroid += (a + b + c) / 3.0 * length;
    }
    let normal = area_normal.try_normalize().or_else(|| {
        let mut vertex_normal_sum = Vec3::ZERO;
        for t in triangles {
            vertex_normal_sum += t
                .iter()
                .map(|&i| normal_m * mesh.normals[i as usize])
                .sum::<Vec3>();
        }
        vertex_normal_sum.try_normalize()
    });
    FaceFrame {
        centroid: if area > 0.0 {
            weighted_centroid / area
        } else {
            Vec3::ZERO
        },
        normal: normal.unwrap_or(Vec3::Z),
    }
}

/// The nearest surface point under a screen position: the triangle that covers it with
/// the smallest depth, exactly as the depth buffer decides.
fn pick(surface: &Surface, at: Vec2) -> Option<ProbeReadout> {
    let (index, screen_bary, _) = surface.nearest_at(at)?;
    let triangle = &surface.triangles[index];
    let bary = surface.perspective_correct(triangle, screen_bary);
    let object = &surface.objects[triangle.object as usize];
    let picked = surface.interpolate(triangle, bary);
    let point = match object.shading {
        ShadingMode::Flat => SurfacePoint {
            normal: triangle.face_normal,
            ..picked
        },
        ShadingMode::Gouraud | ShadingMode::Phong => picked,
    };
    let evaluated = match object.shading {
        ShadingMode::Flat => SurfacePoint {
            position: triangle.face_centroid,
            normal: triangle.face_normal,
            to_viewer: surface.to_viewer(triangle.face_centroid),
        },
        ShadingMode::Gouraud | ShadingMode::Phong => picked,
    };
    let explanation = explain(
        &object.material,
        &surface.lights,
        object.illumination,
        &evaluated,
    );
    Some(ProbeReadout {
        object: triangle.object as usize,
        screen: at,
        displayed: surface.color_at(triangle, bary),
        explanation,
        point,
    })
}
