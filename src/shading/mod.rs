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

use glam::{Mat3, Vec2, Vec3, Vec4};

use crate::camera::Viewport;
use crate::display::{
    Anchor, Color, DisplayList, FontStyle, ShadingMode, Shape, Surface, SurfaceObject,
    SurfaceTriangle, SurfaceVertex, TextShape, text_width,
};
use crate::figure::{Figure, Label, Object};
use crate::geometry::normal_matrix;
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
    if !surface.triangles.is_empty() {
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
            let every = vec![true; object.mesh.face_count() as usize];
            let faces = face_frames(&object.mesh, &eye, normal_m, &every);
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
    let eye: Vec<Vec3> = mesh
        .positions
        .iter()
        .map(|&p| model_view.transform_point3(p))
        .collect();
    let normals: Vec<Vec3> = mesh
        .normals
        .iter()
        .map(|&n| (normal_m * n).normalize_or(Vec3::Z))
        .collect();
    let gouraud = object.shading == ShadingMode::Gouraud;
    let clip: Vec<Vec4> = eye
        .iter()
        .map(|&p| viewport.projection * p.extend(1.0))
        .collect();
    let base = surface.vertices.len() as u32;
    // Colours (Gouraud's per vertex, flat's per face) are lit below, only for what is drawn.
    surface
        .vertices
        .extend(eye.iter().zip(&normals).zip(&clip).map(|((&p, &n), &c)| {
            let (screen, depth) = if c.w > 0.0 {
                viewport.clip_to_screen(c)
            } else {
                (Vec2::ZERO, 0.0)
            };
            SurfaceVertex {
                screen,
                depth,
                inv_w: 1.0 / c.w,
                eye_position: p,
                eye_normal: n,
                color: Rgb::ZERO,
            }
        }));
    let first_triangle = surface.triangles.len();
    // The face of each triangle drawn from `first_triangle` on, whose frame is set below.
    let mut drawn_faces: Vec<u32> = Vec::new();
    // Vertices of clipped triangles whose normal vanished, to get their face's normal.
    let mut without_normal: Vec<(u32, u32)> = Vec::new();
    for (t, &face) in mesh.triangles.iter().zip(&mesh.triangle_faces) {
        let make = |vertices: [u32; 3]| SurfaceTriangle {
            vertices,
            object: index,
            face_normal: Vec3::ZERO,
            face_centroid: Vec3::ZERO,
            face_color: Rgb::ZERO,
        };
        let corners = t.map(|i| clip[i as usize]);
        let unclipped = make(t.map(|i| base + i));
        // In front of the eye, a triangle facing away stays facing away however it is
        // clipped: culled before the clip tests (half of a closed mesh).
        if corners.iter().all(|c| c.w > 0.0) && surface.signed_area(&unclipped) >= 0.0 {
            continue;
        }
        if clip::is_outside(&corners) {
            continue;
        }
        if clip::is_inside(&corners) {
            push_front_facing(surface, unclipped);
            drawn_faces.resize(surface.triangles.len() - first_triangle, face);
            continue;
        }
        let polygon: Vec<ClipVertex> = t
            .iter()
            .map(|&i| {
                let i = i as usize;
                ClipVertex {
                    clip: clip[i],
                    eye: eye[i],
                    normal: normals[i],
                    color: if gouraud {
                        surface_color(surface, &settings, eye[i], normals[i])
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
        for v in &clipped {
            let (screen, depth) = viewport.clip_to_screen(v.clip);
            let eye_normal = match v.normal.try_normalize() {
                Some(normal) => normal,
                None => {
                    without_normal.push((surface.vertices.len() as u32, face));
                    Vec3::ZERO
                }
            };
            surface.vertices.push(SurfaceVertex {
                screen,
                depth,
                inv_w: 1.0 / v.clip.w,
                eye_position: v.eye,
                eye_normal,
                color: v.color,
            });
        }
        let screen: Vec<Vec2> = clipped
            .iter()
            .map(|v| viewport.clip_to_screen(v.clip).0)
            .collect();
        for [a, b, c] in triangulate_polygon(&screen) {
            push_front_facing(surface, make([a, b, c].map(|k| first + k as u32)));
        }
        drawn_faces.resize(surface.triangles.len() - first_triangle, face);
    }
    let mut drawn = vec![false; mesh.face_count() as usize];
    for &face in drawn_faces
        .iter()
        .chain(without_normal.iter().map(|(_, f)| f))
    {
        drawn[face as usize] = true;
    }
    let faces = face_frames(mesh, &eye, normal_m, &drawn);
    for (triangle, &face) in surface.triangles[first_triangle..]
        .iter_mut()
        .zip(&drawn_faces)
    {
        let frame = &faces[face as usize];
        triangle.face_normal = frame.normal;
        triangle.face_centroid = frame.centroid;
    }
    for &(vertex, face) in &without_normal {
        surface.vertices[vertex as usize].eye_normal = faces[face as usize].normal;
    }
    match object.shading {
        ShadingMode::Flat => {
            let mut face_colors: Vec<Option<Rgb>> = vec![None; faces.len()];
            for (i, &face) in drawn_faces.iter().enumerate() {
                let triangle = &surface.triangles[first_triangle + i];
                let color = *face_colors[face as usize].get_or_insert_with(|| {
                    surface_color(
                        surface,
                        &settings,
                        triangle.face_centroid,
                        triangle.face_normal,
                    )
                });
                surface.triangles[first_triangle + i].face_color = color;
            }
        }
        ShadingMode::Gouraud => {
            // The mesh's own vertices; those a clipped triangle added are lit already.
            let own = base..base + eye.len() as u32;
            let mut lit = vec![false; eye.len()];
            for i in first_triangle..surface.triangles.len() {
                for v in surface.triangles[i].vertices {
                    if own.contains(&v) && !lit[(v - base) as usize] {
                        lit[(v - base) as usize] = true;
                        let vertex = &surface.vertices[v as usize];
                        let color = surface_color(
                            surface,
                            &settings,
                            vertex.eye_position,
                            vertex.eye_normal,
                        );
                        surface.vertices[v as usize].color = color;
                    }
                }
            }
        }
        ShadingMode::Phong => {}
    }
}

/// Keeps a triangle if it faces the camera, ordering it so its signed area is positive.
/// Front faces are counter-clockwise in NDC (y up), so negative in canvas space (y down).
fn push_front_facing(surface: &mut Surface, mut triangle: SurfaceTriangle) {
    let area = surface.signed_area(&triangle);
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

/// Eye-space centroid (area-weighted over the face's triangles) and unit normal of each
/// face `f` with `wanted[f]` (the others get placeholders). A face with zero area falls
/// back to its mean vertex normal.
fn face_frames(
    mesh: &crate::geometry::Mesh,
    eye: &[Vec3],
    normal_m: Mat3,
    wanted: &[bool],
) -> Vec<FaceFrame> {
    let count = mesh.face_count() as usize;
    let mut area_normal = vec![Vec3::ZERO; count];
    let mut weighted_centroid = vec![Vec3::ZERO; count];
    let mut area = vec![0.0f32; count];
    for (t, &face) in mesh.triangles.iter().zip(&mesh.triangle_faces) {
        if !wanted[face as usize] {
            continue;
        }
        let [a, b, c] = t.map(|i| eye[i as usize]);
        let cross = (b - a).cross(c - a);
        let length = cross.length();
        let f = face as usize;
        area_normal[f] += cross;
        area[f] += length;
        weighted_centroid[f] += (a + b + c) / 3.0 * length;
    }
    let mut normals: Vec<Option<Vec3>> = area_normal
        .iter()
        .zip(wanted)
        .map(|(n, &wanted)| {
            if wanted {
                n.try_normalize()
            } else {
                Some(Vec3::Z)
            }
        })
        .collect();
    if normals.iter().any(Option::is_none) {
        let mut vertex_normal_sum = vec![Vec3::ZERO; count];
        for (t, &face) in mesh.triangles.iter().zip(&mesh.triangle_faces) {
            if normals[face as usize].is_none() {
                vertex_normal_sum[face as usize] += t
                    .iter()
                    .map(|&i| normal_m * mesh.normals[i as usize])
                    .sum::<Vec3>();
            }
        }
        for (normal, sum) in normals.iter_mut().zip(&vertex_normal_sum) {
            *normal = normal.or_else(|| sum.try_normalize());
        }
    }
    (0..count)
        .map(|f| FaceFrame {
            centroid: if area[f] > 0.0 {
                weighted_centroid[f] / area[f]
            } else {
                Vec3::ZERO
            },
            normal: normals[f].unwrap_or(Vec3::Z),
        })
        .collect()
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
