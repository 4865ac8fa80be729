//! The surface of a figure's objects: each mesh's vertices projected and its triangles
//! culled, clipped, framed and lit where the shading mode needs it, in jobs a caller's
//! [`Workers`] runs (one per thread for a large mesh); the result does not depend on how.

use std::ops::Range;
use std::sync::{Mutex, PoisonError};

use glam::{Mat3, Mat4, Vec2, Vec3, Vec4};

use super::clip::{self, ClipCode, ClipVertex};
use crate::camera::Viewport;
use crate::display::{
    EyeFromScreen, ShadingMode, Surface, SurfaceObject, SurfaceTriangle, SurfaceVertex,
};
use crate::figure::{Figure, Object};
use crate::geometry::{Mesh, normal_matrix};
use crate::lanes::{Isa, Kernel, LANES, Lanes, Vec3s, finite_positive};
use crate::lighting::{LaneShader, Light, Rgb, SurfacePoint, SurfacePoints};
use crate::triangulate::triangulate_polygon;
use crate::workers::{OneThread, Workers, job_count, lock};

/// Builds the depth-tested surface of all objects.
pub fn build_surface(figure: &Figure, viewport: &Viewport) -> Surface {
    build_surface_with(figure, viewport, &OneThread)
}

/// [`build_surface`], a large mesh's work split into jobs run by `workers`. The surface is
/// the same for every way of running them.
pub fn build_surface_with(figure: &Figure, viewport: &Viewport, workers: &dyn Workers) -> Surface {
    let mut surface = Surface {
        lights: figure
            .lights
            .iter()
            .map(|l| l.to_eye(viewport.view))
            .collect(),
        orthographic: figure.camera.is_orthographic(),
        eye_from_screen: eye_from_screen(viewport),
        ..Surface::default()
    };
    for object in &figure.objects {
        add_object(&mut surface, object, viewport, workers);
    }
    surface
}

/// `p / w` from the canvas position, when `viewport`'s projection is a perspective one
/// whose clip x depends on eye x and z only, clip y on eye y and z only, and clip w is
/// `−z`: then `x_ndc = P₀₀·x/w − P₀₂` (similarly for y), and the viewport maps `x_ndc`
/// linearly to the canvas.
fn eye_from_screen(viewport: &Viewport) -> Option<EyeFromScreen> {
    let m = viewport.projection;
    let at = |row: usize, col: usize| m.col(col)[row];
    let perspective = at(3, 0) == 0.0
        && at(3, 1) == 0.0
        && at(3, 2) == -1.0
        && at(3, 3) == 0.0
        && at(0, 1) == 0.0
        && at(0, 3) == 0.0
        && at(1, 0) == 0.0
        && at(1, 3) == 0.0;
    let (p00, p11) = (at(0, 0), at(1, 1));
    let size = viewport.size;
    let finite = [p00, p11, size.x, size.y]
        .iter()
        .all(|v| v.is_finite() && *v != 0.0);
    if !(perspective && finite) {
        return None;
    }
    // screen.x = (x_ndc + 1)·W/2 and screen.y = (1 − y_ndc)·H/2 (`Viewport::clip_to_window`).
    Some(EyeFromScreen {
        scale: Vec2::new(2.0 / (size.x * p00), -2.0 / (size.y * p11)),
        offset: Vec2::new((at(0, 2) - 1.0) / p00, (1.0 + at(1, 2)) / p11),
    })
}

/// Mesh vertices below which projecting them is one job. (A split costs a few
/// microseconds with [`Workers`] that run a job no other thread has taken yet on the
/// thread that made it, as a frame's thread pool does, even where waking a sleeping
/// thread takes 100 µs.)
const VERTICES_PER_JOB: usize = 4096;
/// Mesh triangles below which culling, clipping and lighting them is one job.
const TRIANGLES_PER_JOB: usize = 4096;

fn add_object(surface: &mut Surface, object: &Object, viewport: &Viewport, workers: &dyn Workers) {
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
    let base = surface.vertices.len();
    let count = mesh.positions.len();
    // Every mesh vertex projected, in jobs of consecutive vertices; colours (Gouraud's per
    // vertex, flat's per face) are lit below, only for what is drawn. The first job
    // appends to the surface's own list of vertices (taken out meanwhile), the others'
    // lists are appended to it after them: no list is filled with placeholders first,
    // which took a third of the projection's time on two threads.
    let vertex_jobs = job_count(workers, count, VERTICES_PER_JOB);
    let chunk = count.div_ceil(vertex_jobs);
    let projected: Vec<Mutex<ProjectedPart>> = (0..vertex_jobs).map(|_| Mutex::default()).collect();
    if let Some(first) = projected.first() {
        lock(first).vertices = std::mem::take(&mut surface.vertices);
    }
    workers.run(vertex_jobs, &|k| {
        let mut guard = lock(&projected[k]);
        // Filled as locals: the lists' lengths in the shared vector of jobs would share a
        // cache line with the other jobs' and go back and forth between the cores at
        // every push.
        let mut part = std::mem::take(&mut *guard);
        let range = k * chunk..((k + 1) * chunk).min(count);
        // The first job's lists get room for the others' too, appended to them below.
        let room = if k == 0 { count } else { range.len() };
        part.clip.reserve_exact(room);
        part.cull.reserve_exact(room);
        part.vertices.reserve(room);
        project_vertices(
            VertexProjection {
                positions: &mesh.positions[range.clone()],
                normals: &mesh.normals[range],
                model_view,
                normal_m,
                viewport,
            },
            &mut part,
        );
        *guard = part;
    });
    let mut projected =
        (projected.into_iter()).map(|m| m.into_inner().unwrap_or_else(PoisonError::into_inner));
    let ProjectedPart {
        mut clip,
        mut cull,
        vertices,
    } = projected.next().unwrap_or_default();
    surface.vertices = vertices;
    for part in projected {
        clip.extend(part.clip);
        cull.extend(part.cull);
        surface.vertices.extend(part.vertices);
    }
    // The triangles in jobs of whole faces; each job's new (clipped) vertices follow the
    // mesh's and the earlier jobs' ones, as one pass over the faces would place them.
    let faces = &mesh.triangle_faces;
    let jobs = job_count(workers, mesh.triangles.len(), TRIANGLES_PER_JOB);
    let mut starts: Vec<usize> = (0..jobs)
        .map(|k| {
            let mut start = k * mesh.triangles.len() / jobs;
            while start > 0 && start < faces.len() && faces[start] == faces[start - 1] {
                start += 1;
            }
            start
        })
        .collect();
    starts.push(mesh.triangles.len());
    starts.dedup();
    let first_triangle = surface.triangles.len();
    // The first job appends to the surface's own list of triangles (taken out meanwhile),
    // so that one job copies nothing.
    let parts: Vec<Mutex<LoweredPart>> = (starts.windows(2))
        .map(|_| Mutex::new(LoweredPart::default()))
        .collect();
    if let Some(first) = parts.first() {
        lock(first).triangles = std::mem::take(&mut surface.triangles);
    }
    let lowering = ObjectLowering {
        surface,
        mesh,
        clip: &clip,
        cull: &cull,
        own: base..base + count,
        object: index,
        settings,
        normal_m,
        viewport,
    };
    workers.run(parts.len(), &|k| {
        let mut guard = lock(&parts[k]);
        // Filled as a local, as the projected vertices above.
        let mut part = std::mem::take(&mut *guard);
        // Room for every triangle of the range (fewer are drawn unless clipping adds
        // some), and in the first job's list for the other jobs' too: growing the lists
        // by doubling copied a 200 k mesh's drawn triangles about twice over.
        let room = if k == 0 {
            mesh.triangles.len()
        } else {
            starts[k + 1] - starts[k]
        };
        part.triangles.reserve(room);
        lowering.triangles(starts[k]..starts[k + 1], &mut part);
        *guard = part;
    });
    let first_new = (base + count) as u32;
    for (k, part) in parts.into_iter().enumerate() {
        let part = part.into_inner().unwrap_or_else(PoisonError::into_inner);
        let shift = surface.vertices.len() as u32 - first_new;
        if k == 0 {
            surface.triangles = part.triangles;
        } else {
            surface
                .triangles
                .extend(part.triangles.into_iter().map(|mut t| {
                    for v in &mut t.vertices {
                        if *v >= first_new {
                            *v += shift;
                        }
                    }
                    t
                }));
        }
        surface.vertices.extend(part.vertices);
    }
    if object.shading == ShadingMode::Gouraud {
        light_drawn_vertices(
            surface,
            first_triangle,
            base..base + count,
            &settings,
            workers,
        );
    }
}

/// Mesh vertices to project: positions and normals, and the matrices and viewport.
struct VertexProjection<'a> {
    positions: &'a [Vec3],
    normals: &'a [Vec3],
    model_view: Mat4,
    normal_m: Mat3,
    viewport: &'a Viewport,
}

/// Appends each vertex's clip position, culling record and surface vertex (not yet lit)
/// to `part`, [`LANES`] vertices at a time with AVX2 where the CPU has it. Every value is
/// computed by the operations glam's `transform_point3`, `Mat4 * Vec4`, `Mat3 * Vec3`,
/// `normalize_or` and [`Viewport::clip_to_window`] use, in their order, so the bits are
/// theirs.
fn project_vertices(vertices: VertexProjection, part: &mut ProjectedPart) {
    crate::lanes::run(ProjectVertices { vertices, part });
}

/// The arguments of [`project_vertices`].
struct ProjectVertices<'a, 'b> {
    vertices: VertexProjection<'a>,
    part: &'b mut ProjectedPart,
}

impl Kernel for ProjectVertices<'_, '_> {
    type Output = ();
    #[inline(always)]
    fn run_with<S: Isa>(self, isa: S) {
        let VertexProjection {
            positions,
            normals,
            model_view: m,
            normal_m: nm,
            viewport,
        } = self.vertices;
        let part = self.part;
        let proj = viewport.projection;
        for (positions, normals) in positions.chunks(LANES).zip(normals.chunks(LANES)) {
            // Coordinates gathered lane by lane; a short last set repeats its last vertex.
            let mut coordinates = [[0.0; LANES]; 6];
            for k in 0..LANES {
                let i = k.min(positions.len() - 1);
                let values = positions[i]
                    .to_array()
                    .into_iter()
                    .chain(normals[i].to_array());
                for (lanes, value) in coordinates.iter_mut().zip(values) {
                    lanes[k] = value;
                }
            }
            // No closures make lane values: one compiled on its own has no AVX2.
            let [px, py, pz, nx, ny, nz] = coordinates;
            let (px, py, pz) = (isa.f_array(px), isa.f_array(py), isa.f_array(pz));
            let (nx, ny, nz) = (isa.f_array(nx), isa.f_array(ny), isa.f_array(nz));
            // `transform_point3`: w + (z·p.z + (y·p.y + x·p.x)), column by column.
            let [m0, m1, m2, m3] = [m.x_axis, m.y_axis, m.z_axis, m.w_axis];
            let ex = isa.f(m3.x) + (isa.f(m2.x) * pz + (isa.f(m1.x) * py + isa.f(m0.x) * px));
            let ey = isa.f(m3.y) + (isa.f(m2.y) * pz + (isa.f(m1.y) * py + isa.f(m0.y) * px));
            let ez = isa.f(m3.z) + (isa.f(m2.z) * pz + (isa.f(m1.z) * py + isa.f(m0.z) * px));
            // `Mat4 * Vec4` with w = 1: ((x·e.x + y·e.y) + z·e.z) + w·1.
            let [p0, p1, p2, p3] = [proj.x_axis, proj.y_axis, proj.z_axis, proj.w_axis * 1.0];
            let cx = isa.f(p0.x) * ex + isa.f(p1.x) * ey + isa.f(p2.x) * ez + isa.f(p3.x);
            let cy = isa.f(p0.y) * ex + isa.f(p1.y) * ey + isa.f(p2.y) * ez + isa.f(p3.y);
            let cz = isa.f(p0.z) * ex + isa.f(p1.z) * ey + isa.f(p2.z) * ez + isa.f(p3.z);
            let cw = isa.f(p0.w) * ex + isa.f(p1.w) * ey + isa.f(p2.w) * ez + isa.f(p3.w);
            // `clip_to_window`, and the origin at depth 0 behind the eye.
            let (zero, one) = (isa.f(0.0), isa.f(1.0));
            let in_front = cw.gt(zero);
            let (qx, qy, qz, qw) = (cx / cw, cy / cw, cz / cw, one / cw);
            let sx = in_front.select((qx + 1.0) * 0.5 * viewport.size.x, zero);
            let sy = in_front.select((one - qy) * 0.5 * viewport.size.y, zero);
            let depth = in_front.select(qz * 0.5 + 0.5, zero);
            // `Mat3 * Vec3`: (x·n.x + y·n.y) + z·n.z, then `normalize_or(Z)`.
            let [n0, n1, n2] = [nm.x_axis, nm.y_axis, nm.z_axis];
            let tx = isa.f(n0.x) * nx + isa.f(n1.x) * ny + isa.f(n2.x) * nz;
            let ty = isa.f(n0.y) * nx + isa.f(n1.y) * ny + isa.f(n2.y) * nz;
            let tz = isa.f(n0.z) * nx + isa.f(n1.z) * ny + isa.f(n2.z) * nz;
            let reciprocal = one / (tx * tx + ty * ty + tz * tz).sqrt();
            let usable = finite_positive(reciprocal);
            let (tx, ty, tz) = (
                usable.select(tx * reciprocal, zero).to_array(),
                usable.select(ty * reciprocal, zero).to_array(),
                usable.select(tz * reciprocal, one).to_array(),
            );
            let codes = ClipCode::of_lanes([cx, cy, cz, cw]);
            let (ex, ey, ez) = (ex.to_array(), ey.to_array(), ez.to_array());
            let (cx, cy, cz, cw) = (cx.to_array(), cy.to_array(), cz.to_array(), cw.to_array());
            let (sx, sy, depth, qw) = (
                sx.to_array(),
                sy.to_array(),
                depth.to_array(),
                qw.to_array(),
            );
            // Each list extended from a range, whose length is known: no capacity test
            // per vertex (pushes took most of the projection's instructions).
            let set = 0..positions.len();
            (part.clip).extend(set.clone().map(|k| Vec4::new(cx[k], cy[k], cz[k], cw[k])));
            part.cull.extend(set.clone().map(|k| CullVertex {
                screen: Vec2::new(sx[k], sy[k]),
                code: codes[k],
            }));
            part.vertices.extend(set.map(|k| SurfaceVertex {
                screen: Vec2::new(sx[k], sy[k]),
                depth: depth[k],
                inv_w: qw[k],
                eye_position: Vec3::new(ex[k], ey[k], ez[k]),
                eye_normal: Vec3::new(tx[k], ty[k], tz[k]),
                color: Rgb::ZERO,
            }));
        }
    }
}

/// Lights the mesh vertices (surface vertices `own`) that the triangles from
/// `first_triangle` on use, in jobs of consecutive vertices; those a clipped triangle
/// added are lit already.
fn light_drawn_vertices(
    surface: &mut Surface,
    first_triangle: usize,
    own: Range<usize>,
    settings: &SurfaceObject,
    workers: &dyn Workers,
) {
    let mut drawn = vec![false; own.len()];
    for t in &surface.triangles[first_triangle..] {
        for v in t.vertices {
            if let Some(i) = (v as usize).checked_sub(own.start)
                && i < own.len()
            {
                drawn[i] = true;
            }
        }
    }
    if own.is_empty() {
        return;
    }
    let Surface {
        vertices,
        lights,
        orthographic,
        ..
    } = surface;
    let chunk = own
        .len()
        .div_ceil(job_count(workers, own.len(), VERTICES_PER_JOB));
    let chunks: Vec<Mutex<&mut [SurfaceVertex]>> =
        (vertices[own].chunks_mut(chunk)).map(Mutex::new).collect();
    let shader = LaneShader::new(&settings.material, lights, settings.illumination);
    workers.run(chunks.len(), &|k| {
        let mut guard = lock(&chunks[k]);
        let vertices: &mut [SurfaceVertex] = &mut guard;
        let drawn = &drawn[k * chunk..][..vertices.len()];
        // The drawn vertices lit in batches that stay in the L1 cache (a vertex's colour
        // does not depend on the others lit with it).
        const BATCH: usize = 256;
        let mut places = Vec::with_capacity(BATCH);
        let mut points = Vec::with_capacity(BATCH);
        let mut colors = vec![Rgb::ZERO; BATCH];
        let mut light = |places: &mut Vec<usize>| {
            points.clear();
            points.extend(places.iter().map(|&i| {
                let v = &vertices[i];
                (v.eye_position, v.eye_normal)
            }));
            let colors = &mut colors[..points.len()];
            light_points(&shader, *orthographic, &points, colors);
            for (&i, &color) in places.iter().zip(colors.iter()) {
                vertices[i].color = color;
            }
            places.clear();
        };
        for (i, _) in drawn.iter().enumerate().filter(|(_, d)| **d) {
            places.push(i);
            if places.len() == BATCH {
                light(&mut places);
            }
        }
        light(&mut places);
    });
}

/// What the triangle jobs of one object read.
struct ObjectLowering<'a> {
    surface: &'a Surface,
    mesh: &'a Mesh,
    /// Each mesh vertex's clip position.
    clip: &'a [Vec4],
    /// Each mesh vertex's screen position and clip code.
    cull: &'a [CullVertex],
    /// The mesh's vertices in the surface.
    own: Range<usize>,
    /// The object's index in the surface.
    object: u32,
    settings: SurfaceObject,
    normal_m: Mat3,
    viewport: &'a Viewport,
}

/// What one projection job made of its mesh vertices, in order.
#[derive(Default)]
struct ProjectedPart {
    clip: Vec<Vec4>,
    cull: Vec<CullVertex>,
    vertices: Vec<SurfaceVertex>,
}

/// What culling and the clip tests read of a projected mesh vertex, packed apart from the
/// surface vertex so that the pass over every triangle, half of which it culls, loads 12
/// bytes a corner rather than a whole vertex.
#[derive(Clone, Copy)]
struct CullVertex {
    screen: Vec2,
    code: ClipCode,
}

/// The triangles one job drew (after the surface's earlier ones, for the first job), with
/// the vertices its clipped triangles added. Those vertices are numbered as if they came
/// right after the mesh's in the surface.
#[derive(Default)]
struct LoweredPart {
    triangles: Vec<SurfaceTriangle>,
    vertices: Vec<SurfaceVertex>,
}

impl ObjectLowering<'_> {
    /// Culls, clips and frames the mesh triangles `range` (whole faces) into `part`, and
    /// lights their faces when flat-shaded.
    fn triangles(&self, range: Range<usize>, part: &mut LoweredPart) {
        let Self {
            surface,
            mesh,
            clip,
            cull,
            settings,
            normal_m,
            viewport,
            ..
        } = *self;
        let gouraud = settings.shading == ShadingMode::Gouraud;
        let base = self.own.start as u32;
        let own_vertices = &surface.vertices[self.own.clone()];
        let first_new = self.own.end as u32;
        // Added vertices whose normal vanished, to get their face's normal.
        let mut without_normal: Vec<usize> = Vec::new();
        // Flat faces drawn and not lit yet: each one's centroid and normal, and the
        // triangles of the part that it covers. They are lit in batches while their
        // triangles are still in the cache.
        let flat = settings.shading == ShadingMode::Flat;
        let mut faces = UnlitFaces {
            shader: flat.then(|| {
                LaneShader::new(&settings.material, &surface.lights, settings.illumination)
            }),
            orthographic: surface.orthographic,
            points: Vec::with_capacity(UnlitFaces::BATCH),
            triangles: Vec::with_capacity(UnlitFaces::BATCH),
            colors: Vec::with_capacity(UnlitFaces::BATCH),
        };
        // A triangle of this object; its face's frame and colour are set once the face is
        // done.
        let make = |vertices: [u32; 3]| SurfaceTriangle {
            vertices,
            object: self.object,
            face_normal: Vec3::ZERO,
            face_centroid: Vec3::ZERO,
            face_color: Rgb::ZERO,
        };
        for run in face_runs(mesh, range) {
            let first_drawn = part.triangles.len();
            let first_without = without_normal.len();
            for t in &mesh.triangles[run.clone()] {
                let [a, b, c] = t.map(|i| cull[i as usize]);
                let codes = [a.code, b.code, c.code];
                let unclipped = make(t.map(|i| base + i));
                // In front of the eye, a triangle facing away stays facing away however
                // it is clipped: culled before the clip tests (half of a closed mesh).
                // The signed area as `Surface::signed_area` computes it.
                let area = (b.screen - a.screen).perp_dot(c.screen - a.screen);
                if ClipCode::all_in_front(codes) && area >= 0.0 {
                    continue;
                }
                if ClipCode::all_outside_one_plane(codes) {
                    continue;
                }
                if ClipCode::all_inside(codes) {
                    push_front_facing(&mut part.triangles, unclipped, area);
                    continue;
                }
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
                let first = part.vertices.len();
                let mut screen = Vec::with_capacity(clipped.len());
                for v in &clipped {
                    let (at, depth, inv_w) = viewport.clip_to_window(v.clip);
                    let eye_normal = v.normal.try_normalize().unwrap_or_else(|| {
                        without_normal.push(part.vertices.len());
                        Vec3::ZERO
                    });
                    screen.push(at);
                    part.vertices.push(SurfaceVertex {
                        screen: at,
                        depth,
                        inv_w,
                        eye_position: v.eye,
                        eye_normal,
                        color: v.color,
                    });
                }
                for [a, b, c] in triangulate_polygon(&screen) {
                    // The signed area as `Surface::signed_area` computes it.
                    let area = (screen[b] - screen[a]).perp_dot(screen[c] - screen[a]);
                    let triangle = make([a, b, c].map(|k| first_new + (first + k) as u32));
                    push_front_facing(&mut part.triangles, triangle, area);
                }
            }
            if part.triangles.len() == first_drawn && without_normal.len() == first_without {
                continue;
            }
            let eye = |i: u32| own_vertices[i as usize].eye_position;
            let frame = if flat {
                face_frame::<true>(mesh, run, eye, normal_m)
            } else {
                face_frame::<false>(mesh, run, eye, normal_m)
            };
            for &vertex in &without_normal[first_without..] {
                part.vertices[vertex].eye_normal = frame.normal;
            }
            for triangle in &mut part.triangles[first_drawn..] {
                triangle.face_normal = frame.normal;
                triangle.face_centroid = frame.centroid;
            }
            if flat && part.triangles.len() > first_drawn {
                faces.points.push((frame.centroid, frame.normal));
                faces.triangles.push(first_drawn..part.triangles.len());
                if faces.points.len() == UnlitFaces::BATCH {
                    faces.light(&mut part.triangles);
                }
            }
        }
        faces.light(&mut part.triangles);
    }
}

/// Flat faces drawn by a triangle job and not lit yet (see [`ObjectLowering::triangles`]).
struct UnlitFaces {
    /// The object's shader; `None` unless it is flat-shaded.
    shader: Option<LaneShader>,
    orthographic: bool,
    /// Each face's centroid and unit normal.
    points: Vec<(Vec3, Vec3)>,
    /// The triangles of the part each face covers.
    triangles: Vec<Range<usize>>,
    colors: Vec<Rgb>,
}

impl UnlitFaces {
    /// Faces lit at once: a multiple of the lanes, and few enough that their triangles
    /// (52 bytes each) are still in the L1 cache when their colours are written.
    const BATCH: usize = 64;

    /// Lights the faces gathered so far into their triangles' colours, and forgets them.
    fn light(&mut self, triangles: &mut [SurfaceTriangle]) {
        let Some(shader) = self.shader.as_ref().filter(|_| !self.points.is_empty()) else {
            return;
        };
        self.colors.clear();
        self.colors.resize(self.points.len(), Rgb::ZERO);
        light_points(shader, self.orthographic, &self.points, &mut self.colors);
        for (range, &color) in self.triangles.iter().zip(&self.colors) {
            for triangle in &mut triangles[range.clone()] {
                triangle.face_color = color;
            }
        }
        self.points.clear();
        self.triangles.clear();
    }
}

/// Keeps a triangle of signed area `area` if it faces the camera, ordering it so its
/// signed area is positive. Front faces are counter-clockwise in NDC (y up), so negative in
/// canvas space (y down).
fn push_front_facing(
    triangles: &mut Vec<SurfaceTriangle>,
    mut triangle: SurfaceTriangle,
    area: f32,
) {
    if area < 0.0 {
        triangle.vertices.swap(1, 2);
        triangles.push(triangle);
    }
}

/// Lights `points` (each an eye-space position and unit normal) with `shader` into `out`,
/// [`LANES`] at a time with AVX2 where the CPU has it, as the rasterizer lights Phong
/// pixels. A lane's colour does not depend on the points beside it, so how faces fall
/// into jobs and lane sets changes no colour.
fn light_points(shader: &LaneShader, orthographic: bool, points: &[(Vec3, Vec3)], out: &mut [Rgb]) {
    crate::lanes::run(PointColors {
        shader,
        orthographic,
        points,
        out,
    });
}

/// The arguments of [`light_points`].
struct PointColors<'a> {
    shader: &'a LaneShader,
    orthographic: bool,
    points: &'a [(Vec3, Vec3)],
    out: &'a mut [Rgb],
}

impl Kernel for PointColors<'_> {
    type Output = ();
    #[inline(always)]
    fn run_with<S: Isa>(self, isa: S) {
        for (points, out) in self.points.chunks(LANES).zip(self.out.chunks_mut(LANES)) {
            // Coordinates gathered lane by lane; a short last set repeats its last point
            // in the lanes past it.
            let mut coordinates = [[0.0; LANES]; 9];
            for k in 0..LANES {
                let (p, n) = points[k.min(points.len() - 1)];
                let v = crate::display::to_viewer(self.orthographic, p);
                for (lanes, value) in coordinates
                    .iter_mut()
                    .zip([p, n, v].iter().flat_map(|c| c.to_array()))
                {
                    lanes[k] = value;
                }
            }
            // No closures make lane values: one compiled on its own has no AVX2.
            let [px, py, pz, nx, ny, nz, vx, vy, vz] = coordinates;
            let lit = self.shader.shade(&SurfacePoints {
                position_w: Vec3s {
                    x: isa.f_array(px),
                    y: isa.f_array(py),
                    z: isa.f_array(pz),
                },
                inv_w: isa.f(1.0),
                normal: Vec3s {
                    x: isa.f_array(nx),
                    y: isa.f_array(ny),
                    z: isa.f_array(nz),
                },
                to_viewer: Vec3s {
                    x: isa.f_array(vx),
                    y: isa.f_array(vy),
                    z: isa.f_array(vz),
                },
            });
            let (r, g, b) = (lit.x.to_array(), lit.y.to_array(), lit.z.to_array());
            for (k, color) in out.iter_mut().enumerate() {
                *color = Rgb::new(r[k], g[k], b[k]);
            }
        }
    }
}

fn surface_color(surface: &Surface, object: &SurfaceObject, p: Vec3, n: Vec3) -> Rgb {
    lit_color(&surface.lights, surface.orthographic, object, p, n)
}

/// The lighting core at `p` with normal `n` under `lights` (in eye space), seen by a
/// perspective or an `orthographic` camera.
fn lit_color(
    lights: &[Light],
    orthographic: bool,
    object: &SurfaceObject,
    p: Vec3,
    n: Vec3,
) -> Rgb {
    let point = SurfacePoint {
        position: p,
        normal: n,
        to_viewer: crate::display::to_viewer(orthographic, p),
    };
    crate::lighting::shade(&object.material, lights, object.illumination, &point)
}

/// A face's eye-space centroid and unit normal.
pub(super) struct FaceFrame {
    pub centroid: Vec3,
    pub normal: Vec3,
}

/// The ranges of consecutive triangles of `mesh` within `triangles` that belong to one
/// face. The generators and the OBJ reader push a face's triangles together; were a
/// face's triangles apart, each range would be lit as a face of its own.
pub(super) fn face_runs(
    mesh: &Mesh,
    triangles: Range<usize>,
) -> impl Iterator<Item = Range<usize>> + '_ {
    let mut start = triangles.start;
    mesh.triangle_faces[triangles]
        .chunk_by(|a, b| a == b)
        .map(move |run| {
            start += run.len();
            start - run.len()..start
        })
}

/// The eye-space centroid (area-weighted over its triangles) and unit normal of the face
/// made of `mesh`'s triangles `run`, whose vertices have eye-space positions `eye`. A face
/// with zero area falls back to its mean vertex normal. Without `CENTROID` the centroid is
/// left zero (only flat shading reads it), and the normal is the same.
pub(super) fn face_frame<const CENTROID: bool>(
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
        area_normal += cross;
        if CENTROID {
            let length = cross.length();
            area += length;
            weighted_centroid += (a + b + c) / 3.0 * length;
        }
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

#[cfg(test)]
mod tests {
    use super::*;

    /// What [`project_vertices`] computes for one vertex, by glam and the viewport.
    fn project_vertex(
        p: Vec3,
        n: Vec3,
        model_view: Mat4,
        normal_m: Mat3,
        viewport: &Viewport,
    ) -> (Vec4, SurfaceVertex) {
        let eye_position = model_view.transform_point3(p);
        let c = viewport.projection * eye_position.extend(1.0);
        let (screen, depth, inv_w) = viewport.clip_to_window(c);
        let (screen, depth) = if c.w > 0.0 {
            (screen, depth)
        } else {
            (Vec2::ZERO, 0.0)
        };
        let vertex = SurfaceVertex {
            screen,
            depth,
            inv_w,
            eye_position,
            eye_normal: (normal_m * n).normalize_or(Vec3::Z),
            color: Rgb::ZERO,
        };
        (c, vertex)
    }

    #[test]
    fn vertices_projected_in_lanes_have_the_bits_of_one_at_a_time() {
        // Vertices around and behind the eye, in a perspective and an orthographic view,
        // with a shearing model matrix; normals of all lengths, zero among them.
        let mut rng = crate::lighting::random::Rng::new(4);
        let mut next = move || rng.range(-4.0, 4.0);
        let mut positions: Vec<Vec3> = (0..1003)
            .map(|_| Vec3::new(next(), next(), next()))
            .collect();
        let mut normals: Vec<Vec3> = (0..1003)
            .map(|_| Vec3::new(next(), next(), next()))
            .collect();
        positions[7] = Vec3::new(0.0, 1.0, 5.0);
        normals[3] = Vec3::ZERO;
        normals[4] = Vec3::splat(1e-30);
        let model = Mat4::from_cols_array(&[
            1.2, 0.1, 0.0, 0.0, 0.3, 0.9, 0.2, 0.0, 0.0, -0.4, 1.1, 0.0, 0.5, -0.2, 0.3, 1.0,
        ]);
        for projection in [
            crate::camera::Projection::Perspective { fov_y_deg: 50.0 },
            crate::camera::Projection::Orthographic { height: 4.0 },
        ] {
            let camera = crate::camera::Camera {
                eye: Vec3::new(0.0, 1.0, 5.0),
                projection,
                ..crate::camera::Camera::default()
            };
            let viewport = Viewport::new(&camera, Vec2::new(640.0, 480.0));
            let model_view = viewport.view * model;
            let normal_m = normal_matrix(model_view).expect("invertible");
            let mut part = ProjectedPart::default();
            project_vertices(
                VertexProjection {
                    positions: &positions,
                    normals: &normals,
                    model_view,
                    normal_m,
                    viewport: &viewport,
                },
                &mut part,
            );
            assert_eq!(part.vertices.len(), positions.len());
            for (k, (&p, &n)) in positions.iter().zip(&normals).enumerate() {
                let (c, v) = project_vertex(p, n, model_view, normal_m, &viewport);
                let bits = |v: &SurfaceVertex| {
                    [v.screen.x, v.screen.y, v.depth, v.inv_w]
                        .into_iter()
                        .chain(v.eye_position.to_array())
                        .chain(v.eye_normal.to_array())
                        .map(f32::to_bits)
                        .collect::<Vec<_>>()
                };
                assert_eq!(bits(&part.vertices[k]), bits(&v), "vertex {k}");
                assert_eq!(
                    part.clip[k].to_array().map(f32::to_bits),
                    c.to_array().map(f32::to_bits)
                );
            }
        }
    }
}
