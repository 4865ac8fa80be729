//! Surfaces as vector triangles: the part of the SVG and PDF backends that both share.
//!
//! A vector format can fill a triangle with one colour (SVG paths, PDF fills) or with a
//! colour that is affine in canvas space (SVG channel gradients, PDF Type 4 shading). This
//! module turns a [`Surface`] into such triangles, each colour taken with
//! perspective-corrected weights from the colours the PNG backend uses (flat and Gouraud
//! from [`Surface::color_at`], Phong points through the same lane kernel as pixels,
//! [`crate::lighting::LaneShader`], several points per call), so the lighting core is the
//! only formula:
//!
//! - Every projected triangle is kept as long as the affine interpolation of its corner
//!   colours stays within the tolerance of the per-pixel colour (always true for flat
//!   shading, nearly always for Gouraud; the error checked is against what the PNG
//!   backend computes, perspective correction included).
//! - Otherwise (Phong shading, toon bands, large perspective triangles) it is subdivided.
//!   First each *edge* is split by a rule that depends only on that edge: the union of the
//!   points every triangle using it needs so that the colour along the edge is within
//!   tolerance, placed on the edge's canonical parametrisation; neighbours therefore split
//!   a shared edge at identical points (no T-junctions). Then the interior is triangulated
//!   with the split edges as constraints ([`refine_convex`]) and refined where samples
//!   exceed the tolerance.
//! - Colour jumps (toon band edges) are narrowed down to [`JUMP_PRECISION`], to an eighth
//!   of the interval per step: on the edges first, then each band edge crossing a triangle
//!   is traced between its two boundary crossings into a polyline within `JUMP_HEIGHT`/2
//!   of the true curve, which becomes constraint edges. A corner on a jump takes the
//!   colour of its own triangle's side, and an edge along a jump is judged on that side,
//!   so both sides of a band edge keep their own colours and the edge comes out crisp.
//!   Jumps not reached this way (a band closing inside one triangle) are refined until
//!   the triangles across them are thinner than `JUMP_HEIGHT`, and such unresolved
//!   triangles are painted flat.
//!
//! Triangles are returned back to front (painter's algorithm on the mean depth of each
//! projected triangle). On its own that is exact only when projected triangles do not
//! overlap or are ordered by depth, so the PNG's depth buffer ([`Visibility`]) decides
//! too: triangles it hides at every pixel centre they cover are left out, and triangles
//! it shows in part are cut along the edge of what it shows, to the pixel (where meshes
//! interpenetrate, or overlap cyclically).

use std::collections::{HashMap, HashSet};
use std::sync::OnceLock;

use glam::{DMat2, DVec2, Vec2, Vec3};

use super::VectorOptions;
use crate::display::{Color, DisplayList, Path, Shape, Surface, SurfaceTriangle, TriangleShading};
use crate::hash::FastHash;
use crate::lanes::{F32s, Isa, Kernel, LANES, Lanes, Vec3s};
use crate::lighting::{LaneShader, Rgb, SurfacePoints};
use crate::raster::{Shown, Visibility, rasterize};
use crate::triangulate::refine_convex;

/// Segments and triangles shorter than this (canvas units) are not split further.
pub const MIN_EDGE: f64 = 0.25;
/// How exactly a colour jump is located along a segment, in canvas units.
pub const JUMP_PRECISION: f64 = 1e-5;
/// How far towards the centroid (as a fraction) a corner's colour is compared, to tell
/// whether the corner sits on a colour jump.
const NUDGE: f64 = 1e-2;
/// Triangles thinner than this (canvas units) are not split further.
const MIN_HEIGHT: f64 = 0.05;
/// Triangles across a colour jump thinner than this are not split further: the jump's
/// vector boundary is then within this distance (canvas units) of the true one.
const JUMP_HEIGHT: f64 = 0.2;
/// The share of the tolerance allowed along edges; interiors can then converge next to them.
const EDGE_SHARE: f32 = 0.75;
/// Pieces of a partly hidden triangle are cut along the edge of what the depth buffer
/// shows until they are this short (canvas units); then the pixel under the centroid
/// decides whether a piece is drawn.
const VISIBILITY_EDGE: f64 = 0.7;
/// The most points inserted into one projected triangle.
const MAX_POINTS_PER_TRIANGLE: usize = 4096;
/// Width of the skirt around the silhouette, in canvas units.
const SKIRT: f32 = 1.0;
/// Points nearer than this (canvas units) to a split edge are not inserted into the interior.
const MARGIN: f64 = 1e-4;

/// A triangle of the vector approximation: colours at its corners, interpolated affinely
/// in canvas space (what SVG gradients and PDF Type 4 shadings draw).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VectorTriangle {
    /// Corners in canvas units, ordered like the surface's triangles (positive
    /// [`Surface::signed_area`]).
    pub points: [Vec2; 3],
    /// Colours at the corners, in [0, 1].
    pub colors: [Rgb; 3],
}

impl VectorTriangle {
    /// The one 8-bit colour that fills the triangle within half a step, if its corner
    /// colours differ by at most half a step per channel.
    pub fn flat_color(&self) -> Option<Color> {
        let [a, b, c] = self.colors;
        let spread = a.max(b).max(c) - a.min(b).min(c);
        (spread.max_element() <= 0.5 / 255.0).then(|| Color::from_rgb((a + b + c) / 3.0))
    }
}

/// A surface as vector triangles, back to front, with its silhouette. The first
/// triangles are a one-unit skirt outside the boundary edges (flat, in the edge's colour),
/// so that the anti-aliased rim of the clip shows the surface's colour, as the PNG
/// backend's dilation does.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct VectorSurface {
    /// Triangles in painting order.
    pub triangles: Vec<VectorTriangle>,
    /// How many of the first triangles are the skirt.
    pub skirt: usize,
    /// The silhouette ([`Surface::outline`]); backends clip to it.
    pub outline: Path,
}

/// A display list to be written as vectors, with its options and the vector triangles of
/// its surfaces, each vectorized the first time a backend asks for it and then kept: the
/// SVG and the PDF of one figure share them, and an SVG that stops at its byte limit
/// leaves the surfaces after that point undone.
pub struct VectorFigure<'a> {
    /// What is drawn.
    pub list: &'a DisplayList,
    /// How surfaces are drawn.
    pub options: VectorOptions,
    /// By shape index; empty cells for shapes that are not surfaces or not asked for yet.
    surfaces: Vec<OnceLock<VectorSurface>>,
}

impl<'a> VectorFigure<'a> {
    /// `list` with nothing vectorized yet.
    pub fn new(list: &'a DisplayList, options: &VectorOptions) -> Self {
        Self {
            list,
            options: *options,
            surfaces: list.shapes.iter().map(|_| OnceLock::new()).collect(),
        }
    }

    /// The vector triangles of shape `index` ([`vectorize`] at the options' colour error);
    /// `None` when that shape is not a surface.
    pub fn surface(&self, index: usize) -> Option<&VectorSurface> {
        let Some(Shape::Surface(surface)) = self.list.shapes.get(index) else {
            return None;
        };
        Some(self.surfaces[index].get_or_init(|| vectorize(surface, self.options.max_color_error)))
    }

    /// Vectorizes every surface not done yet, several at once where there are threads
    /// ([`super::for_each_parallel`]): what a document that draws all of them (a PDF)
    /// asks for anyway. The triangles are the same as one at a time.
    pub fn vectorize_all(&self) {
        let missing: Vec<usize> = (self.list.shapes.iter().enumerate())
            .filter(|&(index, shape)| {
                matches!(shape, Shape::Surface(_)) && self.surfaces[index].get().is_none()
            })
            .map(|(index, _)| index)
            .collect();
        super::for_each_parallel(missing.len(), |k| {
            self.surface(missing[k]);
        });
    }
}

/// Converts `surface` to vector triangles whose affine colours are within
/// `max_color_error` (per channel, colours in [0, 1]) of the per-pixel colours, except on
/// colour jumps and in triangles smaller than [`MIN_EDGE`] or thinner than `MIN_HEIGHT`
/// (see the module docs).
pub fn vectorize(surface: &Surface, max_color_error: f32) -> VectorSurface {
    let tolerance = if max_color_error.is_finite() {
        max_color_error.max(0.25 / 255.0)
    } else {
        2.0 / 255.0
    };
    let mut order: Vec<usize> = (0..surface.triangles.len()).collect();
    let depth = |t: &SurfaceTriangle| -> f32 {
        t.vertices
            .iter()
            .map(|&i| surface.vertices[i as usize].depth)
            .sum()
    };
    order.sort_by(|&a, &b| depth(&surface.triangles[b]).total_cmp(&depth(&surface.triangles[a])));
    // Vertices that coincide up to 1/256 unit (duplicates along a mesh's seams, whose
    // projections differ in the last bits) get one position, so shared edges match exactly.
    let mut canonical: HashMap<[i64; 2], DVec2, FastHash> = HashMap::default();
    // Painted in depth order, a triangle could land on top of one in front of it (where
    // meshes interpenetrate, as the teapot's spout does the body). So triangles the depth
    // buffer hides are left out, and those it shows in part are cut along the boundary of
    // what it shows, to the pixel.
    let visibility = Visibility::new(surface);
    let shaders: Vec<LaneShader> = surface
        .objects
        .iter()
        .map(|o| LaneShader::new(&o.material, &surface.lights, o.illumination))
        .collect();
    let parents: Vec<Option<Parent>> = surface
        .triangles
        .iter()
        .enumerate()
        .map(|(index, t)| {
            if visibility.triangle(index) == Shown::None {
                return None;
            }
            let corners = t.vertices.map(|i| {
                let p = surface.vertices[i as usize].screen.as_dvec2();
                *canonical.entry(snap(p)).or_insert(p)
            });
            Parent::new(surface, t, corners, &shaders[t.object as usize])
        })
        .collect();

    // Edge splits: the union of what every triangle using an edge needs.
    let mut edges: HashMap<EdgeKey, EdgeSplits, FastHash> = HashMap::default();
    for parent in parents.iter().flatten() {
        // Each edge's colours just inside its ends and at its quarter points, for all three
        // edges in one call (fifteen points in two sets of lanes rather than six).
        let mut sides = [None; 3];
        let mut points = [DVec2::ZERO; 15];
        let mut count = 0;
        for (k, side) in sides.iter_mut().enumerate() {
            let (a, b) = (parent.corners[k], parent.corners[(k + 1) % 3]);
            let Some((key, reversed)) = EdgeKey::new(a, b) else {
                continue;
            };
            let entry = edges.entry(key).or_insert_with(|| {
                let (start, end) = if reversed { (b, a) } else { (a, b) };
                EdgeSplits {
                    start,
                    end,
                    splits: Vec::new(),
                }
            });
            let along = Line {
                parent,
                origin: entry.start,
                direction: entry.end - entry.start,
            };
            let length = along.direction.length();
            let inset = (JUMP_PRECISION / length).min(0.25);
            for t in [inset, 1.0 - inset].into_iter().chain(QUARTERS) {
                points[count] = along.at(t);
                count += 1;
            }
            *side = Some((key, along, length));
        }
        let mut colors = [Rgb::ZERO; 15];
        parent.colors_into(&points[..count], &mut colors[..count]);
        for ((key, along, length), c) in sides.into_iter().flatten().zip(colors.chunks_exact(5)) {
            let (a, b) = ((0.0, c[0]), (1.0, c[1]));
            let Some(edge) = edges.get_mut(&key) else {
                continue;
            };
            if !stays_whole(a, b, length, 0) {
                let [q1, q2, q3] = QUARTERS;
                let points = [a, (q1, c[2]), (q2, c[3]), (q3, c[4]), b];
                let tolerance = tolerance * EDGE_SHARE;
                split_sampled(&along, points, length, tolerance, 0, &mut edge.splits);
            }
        }
    }
    for edge in edges.values_mut() {
        let length = (edge.end - edge.start).length();
        edge.splits.sort_by(f64::total_cmp);
        let mut kept: Vec<f64> = Vec::with_capacity(edge.splits.len());
        for &t in &edge.splits {
            let clear_of_last = kept.last().is_none_or(|&last| (t - last) * length > MARGIN);
            if t * length > MARGIN && (1.0 - t) * length > MARGIN && clear_of_last {
                kept.push(t);
            }
        }
        edge.splits = kept;
    }

    let mut triangles = Vec::with_capacity(surface.triangles.len());
    let visible = order
        .iter()
        .filter_map(|&index| Some((index, parents[index].as_ref()?)));
    for (index, parent) in visible {
        let mut boundary = Vec::with_capacity(3);
        for k in 0..3 {
            let (a, b) = (parent.corners[k], parent.corners[(k + 1) % 3]);
            boundary.push(a);
            let Some((key, reversed)) = EdgeKey::new(a, b) else {
                continue;
            };
            if let Some(edge) = edges.get(&key) {
                let point = |t: &f64| edge.start + (edge.end - edge.start) * *t;
                if reversed {
                    boundary.extend(edge.splits.iter().rev().map(point));
                } else {
                    boundary.extend(edge.splits.iter().map(point));
                }
            }
        }
        // Triangles accepted without meeting the tolerance (too small to split, or thin
        // across a jump, or off at their centroid) are painted flat in their centroid's
        // colour: across a band edge that keeps the edge crisp instead of a ramp.
        let curves = parent.trace_jumps(&boundary, tolerance);
        let partly_shown = visibility.triangle(index) == Shown::Part;
        let mut unresolved: HashSet<_, FastHash> = HashSet::default();
        let mut split = |t: [DVec2; 3]| {
            if partly_shown
                && visibility.piece(index, t, parent.corners) == Shown::Part
                && longest_edge(t) > VISIBILITY_EDGE
            {
                return Some((t[0] + t[1] + t[2]) / 3.0);
            }
            match parent.split(t, tolerance, &curves) {
                Verdict::Within => None,
                Verdict::Unresolved => {
                    unresolved.insert(face_key(&t));
                    None
                }
                Verdict::Insert(p) => Some(p),
            }
        };
        let mut pieces = if boundary.len() == 3 && split(parent.corners).is_none() {
            vec![parent.corners]
        } else {
            refine_convex(&boundary, &curves, MARGIN, MAX_POINTS_PER_TRIANGLE, split)
        };
        if partly_shown {
            pieces.retain(|&t| match visibility.piece(index, t, parent.corners) {
                Shown::All => true,
                Shown::None => false,
                Shown::Part | Shown::Unsampled => visibility
                    .shows_at(index, (t[0] + t[1] + t[2]) / 3.0)
                    .unwrap_or(true),
            });
        }
        triangles.extend(pieces.into_iter().map(|t| {
            let (corners, centre) = parent.corner_colors(t, tolerance);
            let mean = (corners[0] + corners[1] + corners[2]) / 3.0;
            let flat = unresolved.contains(&face_key(&t)) || difference(mean, centre) > tolerance;
            VectorTriangle {
                points: t.map(|p| p.as_vec2()),
                colors: if flat { [centre; 3] } else { corners },
            }
        }));
    }
    let mut painted = skirt(&triangles);
    let skirt = painted.len();
    painted.extend(triangles);
    VectorSurface {
        triangles: painted,
        skirt,
        outline: surface.outline(),
    }
}

/// Flat quads of width [`SKIRT`] outside every boundary edge of `triangles`, in the colour
/// of the edge's midpoint. They are painted first, under everything, and only show in
/// the anti-aliased rim of the silhouette clip, where pixels whose centre lies just
/// outside the triangles would otherwise show the background.
fn skirt(triangles: &[VectorTriangle]) -> Vec<VectorTriangle> {
    // Every edge between distinct snapped points, with its place 3 × triangle + k, sorted:
    // an edge whose points no other edge has is a boundary. (A sort, not a map: a map of
    // a refined surface's edges misses the cache.)
    let mut edges: Vec<(EdgeKey, u32)> = Vec::with_capacity(triangles.len() * 3);
    for (i, t) in triangles.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (t.points[k], t.points[(k + 1) % 3]);
            if let Some((key, _)) = EdgeKey::new(a.as_dvec2(), b.as_dvec2()) {
                edges.push((key, (3 * i + k) as u32));
            }
        }
    }
    edges.sort_unstable();
    let mut boundary = vec![false; triangles.len() * 3];
    for same in edges.chunk_by(|a, b| a.0 == b.0) {
        if let [(_, place)] = same {
            boundary[*place as usize] = true;
        }
    }
    let mut quads = Vec::new();
    for (t, sides) in triangles.iter().zip(boundary.chunks_exact(3)) {
        for k in (0..3).filter(|&k| sides[k]) {
            let (a, b) = (t.points[k], t.points[(k + 1) % 3]);
            let d = b - a;
            let outward = Vec2::new(d.y, -d.x).normalize_or_zero() * SKIRT;
            let color = (t.colors[k] + t.colors[(k + 1) % 3]) * 0.5;
            for points in [[a, a + outward, b], [b, a + outward, b + outward]] {
                quads.push(VectorTriangle {
                    points,
                    colors: [color; 3],
                });
            }
        }
    }
    quads
}

/// A surface rasterized for embedding: the crop of the canvas raster that covers the
/// silhouette, opaque everywhere (colours next to the silhouette are copied outwards, so
/// an anti-aliased clip to the outline shows no dark fringe).
#[derive(Clone, Debug, PartialEq)]
pub struct SurfaceImage {
    /// Top-left corner of the crop in canvas units.
    pub origin: Vec2,
    /// Size of the crop in canvas units.
    pub size: Vec2,
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `width × height` RGB pixels, row by row.
    pub rgb: Vec<u8>,
}

/// Rasterizes `surface` for a canvas of `canvas` units at `dpi` (one canvas unit is one
/// point, 1/72 inch), cropped to the silhouette. `None` when the surface covers no pixel
/// or the image would exceed `max_side` pixels on a side.
pub fn surface_image(
    surface: &Surface,
    canvas: Vec2,
    dpi: f32,
    max_side: u32,
) -> Option<SurfaceImage> {
    let scale = dpi / 72.0;
    if !(scale.is_finite() && scale > 0.0) || surface.triangles.is_empty() {
        return None;
    }
    let (mut lo, mut hi) = (Vec2::splat(f32::INFINITY), Vec2::splat(f32::NEG_INFINITY));
    for t in &surface.triangles {
        for &i in &t.vertices {
            let p = surface.vertices[i as usize].screen;
            lo = lo.min(p);
            hi = hi.max(p);
        }
    }
    let full = (canvas * scale).round();
    let x0 = ((lo.x * scale).floor() - 1.0).clamp(0.0, full.x);
    let y0 = ((lo.y * scale).floor() - 1.0).clamp(0.0, full.y);
    let x1 = ((hi.x * scale).ceil() + 1.0).clamp(0.0, full.x);
    let y1 = ((hi.y * scale).ceil() + 1.0).clamp(0.0, full.y);
    let (width, height) = (x1 - x0, y1 - y0);
    if !(width >= 1.0 && height >= 1.0 && width <= max_side as f32 && height <= max_side as f32) {
        return None;
    }
    let (width, height) = (width as u32, height as u32);
    let mut shifted = surface.clone();
    shifted.translate(-Vec2::new(x0, y0) / scale);
    let mut image = rasterize(&shifted, width, height, scale);
    image.dilate();
    Some(SurfaceImage {
        origin: Vec2::new(x0, y0) / scale,
        size: Vec2::new(width as f32, height as f32) / scale,
        width,
        height,
        rgb: image
            .pixels
            .iter()
            .flat_map(|p| [p[0], p[1], p[2]])
            .collect(),
    })
}

/// A surface drawn as an image: its silhouette, where the image goes (canvas units), its
/// size in pixels and its pixels as the backend encodes them.
pub(super) struct SurfacePicture<T> {
    pub outline: Path,
    pub origin: Vec2,
    pub size: Vec2,
    pub width: u32,
    pub height: u32,
    pub encoded: T,
}

/// Every surface of `list`, in order, as an image at `dpi` ([`surface_image`], at most
/// `max_side` pixels a side) with its pixels encoded by `encode`: several surfaces at once
/// where there are threads ([`super::map_parallel`]). `None` for a surface that covers
/// nothing or whose image is too large (or fails to encode).
pub(super) fn surface_pictures<T: Send>(
    list: &DisplayList,
    dpi: f32,
    max_side: u32,
    encode: impl Fn(&SurfaceImage) -> Option<T> + Sync,
) -> Vec<Option<SurfacePicture<T>>> {
    let surfaces: Vec<&Surface> = (list.shapes.iter())
        .filter_map(|shape| match shape {
            Shape::Surface(surface) => Some(&**surface),
            _ => None,
        })
        .collect();
    super::map_parallel(surfaces.len(), |k| {
        let outline = surfaces[k].outline();
        if outline.is_empty() {
            return None;
        }
        let image = surface_image(surfaces[k], list.size, dpi, max_side)?;
        Some(SurfacePicture {
            outline,
            origin: image.origin,
            size: image.size,
            width: image.width,
            height: image.height,
            encoded: encode(&image)?,
        })
    })
}

/// The colours of points inside one Gouraud- or Phong-shaded triangle, [`LANES`] at a
/// time (the work of [`Parent::colors_into`]), with AVX2 where the CPU has it: the lanes
/// give the same bits either way.
struct ChunkColors<'a> {
    parent: &'a Parent<'a>,
    points: &'a [DVec2],
    out: &'a mut [Rgb],
}

impl Kernel for ChunkColors<'_> {
    type Output = ();
    #[inline(always)]
    fn run_with<S: Isa>(self, isa: S) {
        let parent = self.parent;
        let chunks = self.points.chunks(LANES).zip(self.out.chunks_mut(LANES));
        for (points, out) in chunks {
            let weights = parent.bary_lanes(isa, points);
            match &parent.shading {
                TriangleShading::Phong(triangle) => {
                    let attributes = &triangle.attributes;
                    let points = SurfacePoints::interpolated(
                        interpolate(&attributes.positions, &weights),
                        isa.f(1.0),
                        interpolate(&attributes.normals, &weights),
                        || isa.vec3(attributes.face_normal),
                        attributes.orthographic,
                    );
                    let lit = parent.shader.shade(&points);
                    let (r, g, b) = (lit.x.to_array(), lit.y.to_array(), lit.z.to_array());
                    for (k, color) in out.iter_mut().enumerate() {
                        *color = Rgb::new(r[k], g[k], b[k]);
                    }
                }
                shading => {
                    let [a, b, c] = weights.map(F32s::to_array);
                    for (k, color) in out.iter_mut().enumerate() {
                        let bary = Vec3::new(a[k], b[k], c[k]);
                        *color = shading.color_at(bary).clamp(Rgb::ZERO, Rgb::ONE);
                    }
                }
            }
        }
    }
}

/// The point of each lane at the lanes' barycentric `weights` of the three `corners`.
#[inline(always)]
fn interpolate<S: Isa>(corners: &[glam::Vec3A; 3], weights: &[F32s<S>; 3]) -> Vec3s<S> {
    let [a, b, c] = corners;
    let [wa, wb, wc] = *weights;
    Vec3s {
        x: wa * a.x + wb * b.x + wc * c.x,
        y: wa * a.y + wb * b.y + wc * c.y,
        z: wa * a.z + wb * b.z + wc * c.z,
    }
}

/// A projected triangle with what is needed to colour any canvas point inside it.
struct Parent<'a> {
    corners: [DVec2; 3],
    /// Maps `p − corners[0]` to the screen-space weights of corners 1 and 2.
    inverse: DMat2,
    /// The corners' 1/w, for perspective correction.
    inv_w: Vec3,
    /// The triangle's shading data, fetched once.
    shading: TriangleShading<'a>,
    /// Its object's model in lanes: Phong-shaded points are lit as the PNG backend lights
    /// pixels, [`LANES`] at a time.
    shader: &'a LaneShader,
}

impl<'a> Parent<'a> {
    /// The triangle with its screen `corners`; `None` for a degenerate (zero-area or
    /// non-finite) triangle, which covers no pixel.
    fn new(
        surface: &'a Surface,
        triangle: &'a SurfaceTriangle,
        corners: [DVec2; 3],
        shader: &'a LaneShader,
    ) -> Option<Self> {
        let m = DMat2::from_cols(corners[1] - corners[0], corners[2] - corners[0]);
        let det = m.determinant();
        (det.is_finite() && det.abs() > 1e-12).then(|| Self {
            corners,
            inverse: m.inverse(),
            inv_w: Vec3::from(
                triangle
                    .vertices
                    .map(|i| surface.vertices[i as usize].inv_w),
            ),
            shading: surface.triangle_shading(triangle),
            shader,
        })
    }

    /// The per-pixel colours at canvas points `points` (in [0, 1]), as the rasterizer
    /// computes them for pixel centres there; Phong-shaded points go through the lane
    /// kernel together.
    fn colors<const N: usize>(&self, points: [DVec2; N]) -> [Rgb; N] {
        let mut out = [Rgb::ZERO; N];
        self.colors_into(&points, &mut out);
        out
    }

    /// [`Parent::colors`] for a slice of points, into `out` (as long).
    fn colors_into(&self, points: &[DVec2], out: &mut [Rgb]) {
        if let TriangleShading::Flat(color) = self.shading {
            out.fill(color.clamp(Rgb::ZERO, Rgb::ONE));
            return;
        }
        crate::lanes::run(ChunkColors {
            parent: self,
            points,
            out,
        });
    }

    /// The perspective-corrected barycentric weights of up to [`LANES`] canvas `points`
    /// (clamped to the triangle; lanes past the points repeat the last one): the map to
    /// screen weights per point in `f64`, the clamp, the normalization and
    /// [`perspective_correct`](crate::display::perspective_correct) in lanes, giving
    /// that function's bits.
    #[inline(always)]
    fn bary_lanes<S: Isa>(&self, isa: S, points: &[DVec2]) -> [F32s<S>; 3] {
        let mut screen = [[0.0; LANES]; 3];
        for k in 0..LANES {
            let l = self.inverse * (points[k.min(points.len() - 1)] - self.corners[0]);
            screen[0][k] = (1.0 - l.x - l.y) as f32;
            screen[1][k] = l.x as f32;
            screen[2][k] = l.y as f32;
        }
        let zero = isa.f(0.0);
        let w = screen.map(|lane| isa.f_array(lane).max(zero));
        let sum = w[0] + w[1] + w[2];
        let positive = sum.gt(zero);
        let screen = [
            positive.select(w[0] / sum, isa.f(1.0)),
            positive.select(w[1] / sum, zero),
            positive.select(w[2] / sum, zero),
        ];
        let inv_w = self.inv_w.to_array();
        let weighted: [F32s<S>; 3] = std::array::from_fn(|k| screen[k] * inv_w[k]);
        let sum = weighted[0] + weighted[1] + weighted[2];
        let positive = sum.gt(zero);
        std::array::from_fn(|k| positive.select(weighted[k] / sum, screen[k]))
    }

    /// The colours a vector triangle `t` inside this one gets at its corners: the colour
    /// at the corner, unless it differs by more than `tolerance` from the colour a little
    /// way ([`NUDGE`]) towards the centroid, i.e. the corner sits on a colour jump; then
    /// the colour of the triangle's own side. Also returns the colour at the centroid,
    /// lit with them (seven points take one set of lanes, as six do).
    fn corner_colors(&self, t: [DVec2; 3], tolerance: f32) -> ([Rgb; 3], Rgb) {
        let centroid = (t[0] + t[1] + t[2]) / 3.0;
        let nudged = t.map(|p| p + (centroid - p) * NUDGE);
        let c = self.colors([t[0], t[1], t[2], nudged[0], nudged[1], nudged[2], centroid]);
        let corners = [0, 1, 2].map(|k| {
            let (at, inside) = (c[k], c[k + 3]);
            if difference(at, inside) <= tolerance {
                at
            } else {
                inside
            }
        });
        (corners, c[6])
    }

    /// Band edges crossing this triangle, as polylines between the colour jumps found on
    /// its split `boundary`: two jump points whose colours swap sides are joined, and the
    /// curve between them is traced by bisection across the chord until the polyline is
    /// within half of `JUMP_HEIGHT` of it. Returns the polylines' segments (they become
    /// constraint edges, so the band edge is a crisp boundary of the triangulation).
    fn trace_jumps(&self, boundary: &[DVec2], tolerance: f32) -> Vec<[DVec2; 2]> {
        let n = boundary.len();
        // Just before and just after each boundary point, lit together.
        let step = 10.0 * JUMP_PRECISION;
        let around: Vec<DVec2> = (0..n)
            .flat_map(|i| {
                let (prev, p, next) = (
                    boundary[(i + n - 1) % n],
                    boundary[i],
                    boundary[(i + 1) % n],
                );
                [
                    p + (prev - p).normalize_or_zero() * step,
                    p + (next - p).normalize_or_zero() * step,
                ]
            })
            .collect();
        let mut colors = vec![Rgb::ZERO; around.len()];
        self.colors_into(&around, &mut colors);
        let mut jumps: Vec<(DVec2, Rgb, Rgb)> = Vec::new();
        for (&p, pair) in boundary.iter().zip(colors.chunks_exact(2)) {
            let (before, after) = (pair[0], pair[1]);
            if difference(before, after) > tolerance {
                jumps.push((p, before, after));
            }
        }
        let mut paired = vec![false; jumps.len()];
        let mut segments = Vec::new();
        for i in 0..jumps.len() {
            if paired[i] {
                continue;
            }
            let (_, before, after) = jumps[i];
            let partner = (1..jumps.len()).map(|k| (i + k) % jumps.len()).find(|&j| {
                !paired[j]
                    && difference(jumps[j].1, after) <= tolerance
                    && difference(jumps[j].2, before) <= tolerance
            });
            let Some(j) = partner else { continue };
            paired[i] = true;
            paired[j] = true;
            let mut points = vec![jumps[i].0];
            self.trace(jumps[i].0, jumps[j].0, tolerance, 0, &mut points);
            points.push(jumps[j].0);
            segments.extend(points.windows(2).map(|w| [w[0], w[1]]));
        }
        segments
    }

    /// Appends the curve points strictly between jump points `a` and `b`.
    fn trace(&self, a: DVec2, b: DVec2, tolerance: f32, depth: u32, out: &mut Vec<DVec2>) {
        let d = b - a;
        let length = d.length();
        if length < MIN_EDGE || depth > 12 {
            return;
        }
        let normal = d.perp() / length;
        let middle = (a + b) * 0.5;
        const STEPS: i32 = 16;
        let offsets: Vec<f64> = (0..=STEPS)
            .map(|k| (k as f64 / STEPS as f64 - 0.5) * length)
            .filter(|&s| self.contains(middle + normal * s))
            .collect();
        let points: Vec<DVec2> = offsets.iter().map(|&s| middle + normal * s).collect();
        let mut colors = vec![Rgb::ZERO; points.len()];
        self.colors_into(&points, &mut colors);
        let samples: Vec<(f64, Rgb)> = offsets.into_iter().zip(colors).collect();
        let along = Line {
            parent: self,
            origin: middle,
            direction: normal,
        };
        let crossing = samples
            .windows(2)
            .filter_map(|w| find_jump(&along, w[0], w[1], 1.0, tolerance))
            .map(|(s, _, _)| s)
            .min_by(|x, y| x.abs().total_cmp(&y.abs()));
        let Some(s) = crossing else { return };
        let c = middle + normal * s;
        if s.abs() > 0.5 * JUMP_HEIGHT {
            self.trace(a, c, tolerance, depth + 1, out);
            out.push(c);
            self.trace(c, b, tolerance, depth + 1, out);
        }
    }

    /// Whether canvas point `p` lies inside (or on) this triangle.
    fn contains(&self, p: DVec2) -> bool {
        let l = self.inverse * (p - self.corners[0]);
        l.x >= 0.0 && l.y >= 0.0 && l.x + l.y <= 1.0
    }

    /// Whether the affine colours of `t` are within `tolerance` at the samples, and if not,
    /// where to split it.
    fn split(&self, t: [DVec2; 3], tolerance: f32, curves: &[[DVec2; 2]]) -> Verdict {
        // The points of a 4 × 4 grid of barycentric weights in `t`, corners left out: three
        // inside, nine on the edges.
        const LEVEL: f64 = 4.0;
        #[rustfmt::skip]
        const GRID: [[u8; 3]; 12] = [
            [0, 1, 3], [0, 2, 2], [0, 3, 1], [1, 0, 3], [1, 1, 2], [1, 2, 1],
            [1, 3, 0], [2, 0, 2], [2, 1, 1], [2, 2, 0], [3, 0, 1], [3, 1, 0],
        ];
        let (corners, _) = self.corner_colors(t, tolerance);
        let affine = |w: Vec3| corners[0] * w.x + corners[1] * w.y + corners[2] * w.z;
        let weights = GRID.map(|w| Vec3::from(w.map(f32::from)) / LEVEL as f32);
        let points = GRID.map(|[i, j, k]| {
            (t[0] * f64::from(i) + t[1] * f64::from(j) + t[2] * f64::from(k)) / LEVEL
        });
        let truths = self.colors(points);
        let mut errors: [f32; 12] =
            std::array::from_fn(|s| difference(truths[s], affine(weights[s])));
        // An edge that runs along a jump (two corners on a traced band edge, as the jump
        // points of the refinement are) has samples that may read the colour across it.
        // Such a sample passes when the colour a little way towards the centroid, on the
        // triangle's own side, does, as a corner takes that colour (see `corner_colors`).
        let failing: [bool; 12] =
            std::array::from_fn(|s| GRID[s].contains(&0) && errors[s] > tolerance);
        if failing.contains(&true) {
            let centroid = (t[0] + t[1] + t[2]) / 3.0;
            // Only the failing samples, moved (usually fewer than a set of lanes).
            let (mut moved, mut inside, mut count) = ([0; 12], [DVec2::ZERO; 12], 0);
            for s in (0..GRID.len()).filter(|&s| failing[s]) {
                moved[count] = s;
                inside[count] = points[s] + (centroid - points[s]) * NUDGE;
                count += 1;
            }
            let mut colors = [Rgb::ZERO; 12];
            self.colors_into(&inside[..count], &mut colors[..count]);
            for (&s, color) in moved[..count].iter().zip(colors) {
                let w = weights[s] + (Vec3::splat(1.0 / 3.0) - weights[s]) * NUDGE as f32;
                let error = difference(color, affine(w));
                if error <= tolerance {
                    errors[s] = error;
                }
            }
        }
        let mut worst: Option<(f32, DVec2, Rgb)> = None;
        for ((error, p), truth) in errors.into_iter().zip(points).zip(truths) {
            if error > tolerance && worst.is_none_or(|(e, _, _)| error > e) {
                worst = Some((error, p, truth));
            }
        }
        let Some((_, sample, truth)) = worst else {
            return Verdict::Within;
        };
        let longest = longest_edge(t);
        let height = (t[1] - t[0]).perp_dot(t[2] - t[0]).abs() / longest.max(1e-12);
        if longest < MIN_EDGE || height < MIN_HEIGHT {
            return Verdict::Unresolved;
        }
        // A jump between the most different corner and the worst sample becomes a vertex.
        let corner = (0..3)
            .max_by(|&a, &b| {
                difference(corners[a], truth).total_cmp(&difference(corners[b], truth))
            })
            .unwrap_or(0);
        let centroid = (t[0] + t[1] + t[2]) / 3.0;
        let start = t[corner] + (centroid - t[corner]) * NUDGE;
        let along = Line {
            parent: self,
            origin: start,
            direction: sample - start,
        };
        let length = (sample - start).length();
        match find_jump(
            &along,
            (0.0, corners[corner]),
            (1.0, truth),
            length,
            tolerance,
        ) {
            // Across a jump, a triangle this thin misplaces the edge by less than its height.
            // A jump on a traced band edge is already a boundary of the triangulation.
            Some((s, _, _))
                if curves.iter().any(|&[a, b]| {
                    distance_to_segment(start + (sample - start) * s, a, b) < JUMP_HEIGHT
                }) =>
            {
                Verdict::Within
            }
            Some(_) if height < JUMP_HEIGHT => Verdict::Unresolved,
            Some((s, _, _)) => Verdict::Insert(start + (sample - start) * s),
            None => Verdict::Insert(sample),
        }
    }
}

/// What [`Parent::split`] decided about a triangle.
enum Verdict {
    /// Its affine colours are within the tolerance.
    Within,
    /// They are not, but it is too small or thin to split.
    Unresolved,
    /// Insert this point.
    Insert(DVec2),
}

/// A triangle's corners as bits, in an order independent of their rotation.
fn face_key(t: &[DVec2; 3]) -> [(u64, u64); 3] {
    let mut k = t.map(|p| (p.x.to_bits(), p.y.to_bits()));
    k.sort_unstable();
    k
}

/// The length of the longest side of `t`.
fn longest_edge(t: [DVec2; 3]) -> f64 {
    (0..3)
        .map(|k| (t[(k + 1) % 3] - t[k]).length())
        .fold(0.0, f64::max)
}

/// The distance from `p` to the segment from `a` to `b`.
fn distance_to_segment(p: DVec2, a: DVec2, b: DVec2) -> f64 {
    let d = b - a;
    let t = ((p - a).dot(d) / d.length_squared().max(1e-300)).clamp(0.0, 1.0);
    (a + d * t - p).length()
}

/// The largest per-channel difference.
fn difference(a: Rgb, b: Rgb) -> f32 {
    (a - b).abs().max_element()
}

/// Adds to `out` the parameters where segment `[a, b]` (of a function of the edge
/// parameter, `length` canvas units for a parameter range of 1) must be split so that
/// linear interpolation is within `tolerance`: at colour jumps, else in the middle.
fn split_segment(
    f: &Line,
    a: (f64, Rgb),
    b: (f64, Rgb),
    length: f64,
    tolerance: f32,
    depth: u32,
    out: &mut Vec<f64>,
) {
    if stays_whole(a, b, length, depth) {
        return;
    }
    let span = b.0 - a.0;
    let at = QUARTERS.map(|s| a.0 + span * s);
    let colors = f.colors(at);
    let points = [
        a,
        (at[0], colors[0]),
        (at[1], colors[1]),
        (at[2], colors[2]),
        b,
    ];
    split_sampled(f, points, length, tolerance, depth, out);
}

/// The quarter points of a segment's parameter range, where [`split_segment`] samples it.
const QUARTERS: [f64; 3] = [0.25, 0.5, 0.75];

/// Whether [`split_segment`] leaves segment `[a, b]` whole without sampling it: shorter
/// than [`MIN_EDGE`], or split too often already.
fn stays_whole(a: (f64, Rgb), b: (f64, Rgb), length: f64, depth: u32) -> bool {
    (b.0 - a.0) * length < MIN_EDGE || depth > 24
}

/// [`split_segment`] with the colours known at `points`: the segment's ends and, between
/// them, its quarter points.
fn split_sampled(
    f: &Line,
    points: [(f64, Rgb); 5],
    length: f64,
    tolerance: f32,
    depth: u32,
    out: &mut Vec<f64>,
) {
    let [a, _, middle, _, b] = points;
    let error = (points[1..4].iter())
        .zip(QUARTERS)
        .map(|(&(_, c), s)| difference(c, a.1.lerp(b.1, s as f32)))
        .fold(0.0, f32::max);
    if error <= tolerance {
        return;
    }
    let steepest = (0..4)
        .max_by(|&i, &j| {
            difference(points[i].1, points[i + 1].1)
                .total_cmp(&difference(points[j].1, points[j + 1].1))
        })
        .unwrap_or(0);
    if let Some((t, left, right)) =
        find_jump(f, points[steepest], points[steepest + 1], length, tolerance)
    {
        out.push(t);
        split_segment(f, a, (t, left), length, tolerance, depth + 1, out);
        split_segment(f, (t, right), b, length, tolerance, depth + 1, out);
    } else {
        out.push(middle.0);
        split_segment(f, a, middle, length, tolerance, depth + 1, out);
        split_segment(f, middle, b, length, tolerance, depth + 1, out);
    }
}

/// Narrows `[a, b]` towards a jump of more than `tolerance`: `Some((t, colour just before,
/// colour just after))` when the difference survives down to [`JUMP_PRECISION`], `None`
/// when it fades (the function is merely steep). Each step lights seven points between
/// the ends in one call and keeps the eighth of the interval whose ends differ most (the
/// first of equals), a bisection three halvings at a time.
fn find_jump(
    f: &Line,
    a: (f64, Rgb),
    b: (f64, Rgb),
    length: f64,
    tolerance: f32,
) -> Option<(f64, Rgb, Rgb)> {
    const PARTS: usize = 8;
    let ((mut ta, mut ca), (mut tb, mut cb)) = (a, b);
    loop {
        if difference(ca, cb) <= tolerance {
            return None;
        }
        if (tb - ta) * length < JUMP_PRECISION {
            return Some((0.5 * (ta + tb), ca, cb));
        }
        let span = tb - ta;
        let inner: [f64; PARTS - 1] =
            std::array::from_fn(|k| ta + span * (k + 1) as f64 / PARTS as f64);
        let lit = f.colors(inner);
        let t: [f64; PARTS + 1] = std::array::from_fn(|k| match k {
            0 => ta,
            PARTS => tb,
            _ => inner[k - 1],
        });
        let c: [Rgb; PARTS + 1] = std::array::from_fn(|k| match k {
            0 => ca,
            PARTS => cb,
            _ => lit[k - 1],
        });
        let gap = |k: usize| difference(c[k], c[k + 1]);
        let widest = (1..PARTS).fold(0, |best, k| if gap(k) > gap(best) { k } else { best });
        (ta, ca, tb, cb) = (t[widest], c[widest], t[widest + 1], c[widest + 1]);
    }
}

/// The colours of a triangle along the line `origin + direction · t`, several values of
/// `t` per call.
#[derive(Clone, Copy)]
struct Line<'p, 'a> {
    parent: &'p Parent<'a>,
    origin: DVec2,
    direction: DVec2,
}

impl Line<'_, '_> {
    /// The canvas point at parameter `t`.
    fn at(&self, t: f64) -> DVec2 {
        self.origin + self.direction * t
    }

    fn colors<const N: usize>(&self, at: [f64; N]) -> [Rgb; N] {
        self.parent.colors(at.map(|t| self.at(t)))
    }
}

/// A canvas point snapped to 1/256 unit.
fn snap(p: DVec2) -> [i64; 2] {
    [(p.x * 256.0).round() as i64, (p.y * 256.0).round() as i64]
}

/// An undirected edge, keyed by its end points snapped to 1/256 canvas unit (as
/// [`Surface::outline`] matches them), smaller end first.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
struct EdgeKey([i64; 2], [i64; 2]);

impl EdgeKey {
    /// The key of the edge from `a` to `b` and whether `b` is its canonical start; `None`
    /// for a degenerate edge.
    fn new(a: DVec2, b: DVec2) -> Option<(Self, bool)> {
        let (ka, kb) = (snap(a), snap(b));
        match ka.cmp(&kb) {
            std::cmp::Ordering::Less => Some((Self(ka, kb), false)),
            std::cmp::Ordering::Greater => Some((Self(kb, ka), true)),
            std::cmp::Ordering::Equal => None,
        }
    }
}

/// Where one edge is split, as parameters along its canonical direction.
struct EdgeSplits {
    start: DVec2,
    end: DVec2,
    splits: Vec<f64>,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::display::perspective_correct;
    use crate::lanes::Portable;
    use crate::lighting::{Illumination, Material, Reflection};

    /// The weights one point at a time, through the display list's own
    /// [`perspective_correct`].
    fn bary(parent: &Parent, p: DVec2) -> Vec3 {
        let l = parent.inverse * (p - parent.corners[0]);
        let w = Vec3::new((1.0 - l.x - l.y) as f32, l.x as f32, l.y as f32).max(Vec3::ZERO);
        let sum = w.x + w.y + w.z;
        let screen = if sum > 0.0 { w / sum } else { Vec3::X };
        perspective_correct(screen, parent.inv_w)
    }

    #[test]
    fn lane_weights_are_the_scalar_weights_bit_for_bit() {
        let shader = LaneShader::new(
            &Material::default(),
            &[],
            Illumination::Phong(Reflection::Phong),
        );
        let corners = [
            DVec2::new(3.25, 1.5),
            DVec2::new(97.0, 12.125),
            DVec2::new(41.5, 80.0),
        ];
        let m = DMat2::from_cols(corners[1] - corners[0], corners[2] - corners[0]);
        let parent = Parent {
            corners,
            inverse: m.inverse(),
            inv_w: Vec3::new(0.31, 0.027, 1.9),
            shading: TriangleShading::Flat(Rgb::ONE),
            shader: &shader,
        };
        // Inside, on the edges and corners, and outside (clamped), in chunks of every
        // length up to a full set of lanes.
        let mut points: Vec<DVec2> = corners.to_vec();
        for i in 0..40 {
            for j in 0..40 {
                points.push(DVec2::new(i as f64 * 2.7 - 5.0, j as f64 * 2.3 - 4.0));
            }
        }
        points.push((corners[0] + corners[1]) / 2.0);
        for chunk in (1..=LANES).flat_map(|n| points.chunks(n)) {
            let lanes = parent.bary_lanes(Portable, chunk).map(F32s::to_array);
            for (k, &p) in chunk.iter().enumerate() {
                let expected = bary(&parent, p);
                let got = Vec3::new(lanes[0][k], lanes[1][k], lanes[2][k]);
                assert_eq!(
                    got.to_array().map(f32::to_bits),
                    expected.to_array().map(f32::to_bits),
                    "{p}"
                );
            }
        }
    }
}
