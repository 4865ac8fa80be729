//! Lowering: a [`Figure`] becomes a [`DisplayList`].
//!
//! Per object: model-view transform (normals by the normal matrix), lighting at vertices
//! and faces where the shading mode needs it, clipping in clip space, projection to the
//! canvas and back-face culling. All objects of a figure go into one [`Surface`] so that
//! they hide each other per pixel. The 3D overlays (edges, normals, light glyphs) follow
//! as vector shapes, their hidden parts removed against the surface's depth buffer; then
//! the explanatory diagram ([`crate::explain`]), probes, labels and the title, in that
//! order. The explanatory diagram fills the canvas below the title's band.

mod cache;
mod clip;
mod depth;
mod edges;
mod glyphs;
mod inset;
mod intersections;
mod labels;
mod normals;
mod overlay;
mod surface;
mod topology;

use glam::{Vec2, Vec3};

use crate::camera::Viewport;
use crate::display::{
    Anchor, Color, DisplayList, FontStyle, ShadingMode, Shape, Surface, TextShape, text_width,
};
use crate::figure::{Figure, Label, Object};
use crate::geometry::normal_matrix;
use crate::lighting::{Explanation, Rgb, SurfacePoint, explain};
use crate::workers::{OneThread, Workers};

pub use cache::OverlayCache;
pub use glyphs::{GLYPH_RADIUS, LightGlyph, light_icon};
use overlay::probe_shapes;
pub use overlay::vector_direction;

use cache::Topologies;
use depth::SceneDepth;
use labels::Rect;
use surface::{FaceFrame, face_frame, face_runs};
pub use surface::{build_surface, build_surface_with};
use topology::EyeTopology;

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
    lower_with(figure, &OneThread)
}

/// [`lower`], a large mesh's work split into jobs run by `workers`; the result is the same
/// for every way of running them.
pub fn lower_with(figure: &Figure, workers: &dyn Workers) -> Lowered {
    lower_cached(figure, workers, &mut OverlayCache::default())
}

/// [`lower_with`], the overlays that follow from the geometry alone taken from `cache`
/// when it holds them for this figure's geometry, else found and kept there. The result
/// is the same as without the cache.
pub fn lower_cached(figure: &Figure, workers: &dyn Workers, cache: &mut OverlayCache) -> Lowered {
    let viewport = Viewport::new(&figure.camera, figure.size);
    let surface = build_surface_with(figure, &viewport, workers);
    let mut list = DisplayList::new(figure.size, figure.background);
    let probes: Vec<Option<ProbeReadout>> =
        figure.probes.iter().map(|p| pick(&surface, p.at)).collect();
    let (overlays, glyphs) = scene_overlays(figure, &viewport, &surface, workers, cache);
    // Only probes' readouts need the surface's box, a pass over every drawn corner.
    let scene = if figure.probes.is_empty() {
        None
    } else {
        screen_bounds(&surface)
    };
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
/// The edges and normals come from `cache` when it holds them for this geometry, else
/// are found in jobs on `workers`.
fn scene_overlays(
    figure: &Figure,
    viewport: &Viewport,
    surface: &Surface,
    workers: &dyn Workers,
    cache: &mut OverlayCache,
) -> (Vec<Shape>, Vec<LightGlyph>) {
    let geometric = figure
        .objects
        .iter()
        .any(|o| !o.edges.is_empty() || o.normals.is_some());
    if !geometric && figure.light_glyphs.is_empty() {
        return (Vec::new(), Vec::new());
    }
    // The depth buffer is built only when something is tested against it: not for the
    // overlays the cache holds, when there are no light glyphs.
    let depth = std::cell::OnceCell::new();
    let depth = || depth.get_or_init(|| SceneDepth::new(surface, viewport));
    let mut shapes = if geometric {
        cache.overlays(figure, |topologies| {
            edges_and_normals(figure, viewport, surface, depth(), workers, topologies)
        })
    } else {
        Vec::new()
    };
    let mut glyphs = Vec::new();
    for &index in &figure.light_glyphs {
        let Some(light) = surface.lights.get(index) else {
            continue;
        };
        if let Some(glyph) = glyphs::light_glyph(index, light, depth()) {
            if !glyph.hidden || matches!(light.kind, crate::lighting::LightKind::Spot { .. }) {
                shapes.extend(glyph.shapes.iter().cloned());
            }
            glyphs.push(glyph);
        }
    }
    (shapes, glyphs)
}

/// Each object's edges and normals, in object order ([`scene_overlays`]), its mesh's
/// topology from `topologies`.
fn edges_and_normals(
    figure: &Figure,
    viewport: &Viewport,
    surface: &Surface,
    depth: &SceneDepth,
    workers: &dyn Workers,
    topologies: &mut Topologies,
) -> Vec<Shape> {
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
        intersections::crossings(depth, workers)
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
        let topology = topologies.of(&object.mesh);
        let mesh = EyeTopology::new(&topology, model_view, surface.orthographic);
        let own: Vec<intersections::Crossing> = crossings
            .iter()
            .zip(&owners)
            .filter(|(_, o)| **o == Some(index))
            .map(|(c, _)| *c)
            .collect();
        for style in &object.edges {
            shapes.extend(edges::edge_shapes(style, &mesh, &own, depth));
        }
        if let Some(style) = &object.normals {
            let eye: Vec<Vec3> = object
                .mesh
                .positions
                .iter()
                .map(|&p| model_view.transform_point3(p))
                .collect();
            let mut faces: Vec<FaceFrame> = Vec::new();
            for run in face_runs(&object.mesh, 0..object.mesh.triangles.len()) {
                let face = object.mesh.triangle_faces[run.start] as usize;
                if faces.len() <= face {
                    // A face number no triangle has (a gap) gets a placeholder.
                    faces.resize_with(face + 1, || FaceFrame {
                        centroid: Vec3::ZERO,
                        normal: Vec3::Z,
                    });
                }
                faces[face] = face_frame::<true>(&object.mesh, run, |i| eye[i as usize], normal_m);
            }
            shapes.extend(normals::normal_shapes(
                style, object, &mesh, &faces, normal_m, depth,
            ));
        }
    }
    shapes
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
