//! The 3D overlays against geometry computed independently: silhouettes on the analytic
//! outline of a sphere, a cube's hidden edges and normals, light glyphs at the projected
//! light positions, probe labels that never overlap, and strokes that stay vector in SVG
//! and PDF.

use glam::{Vec2, Vec3, vec3};
use shadelab::backend::{SurfaceMode, VectorOptions};
use shadelab::camera::{Camera, Projection, Viewport};
use shadelab::display::{Color, DisplayList, PathCommand, PathShape, ShadingMode, Shape};
use shadelab::figure::{Edges, HiddenLines, InsetView, NormalArrows, NormalsAt, Vector, Wireframe};
use shadelab::lighting::{Light, Material, Rgb};
use shadelab::shading::GLYPH_RADIUS;
use shadelab::{Figure, Object, Probe, geometry};

/// A colour no other shape of these figures uses.
const MARK: Color = Color::rgb(0xff, 0x00, 0xff);

/// The polylines of every path stroked in `color`, with whether the stroke is dashed.
fn stroked(list: &DisplayList, color: Color) -> Vec<(Vec<Vec2>, bool)> {
    let mut lines = Vec::new();
    for shape in &list.shapes {
        let Shape::Path(PathShape {
            path,
            stroke: Some(stroke),
            ..
        }) = shape
        else {
            continue;
        };
        if (stroke.color.r, stroke.color.g, stroke.color.b) != (color.r, color.g, color.b) {
            continue;
        }
        // Curves belong to glyphs and marks, not to lines.
        let curved = path
            .commands
            .iter()
            .any(|c| matches!(c, PathCommand::QuadTo(..) | PathCommand::CubicTo(..)));
        if curved {
            continue;
        }
        let dashed = !stroke.dash.is_empty();
        let mut current: Vec<Vec2> = Vec::new();
        for command in &path.commands {
            match *command {
                PathCommand::MoveTo(p) => {
                    if current.len() > 1 {
                        lines.push((std::mem::take(&mut current), dashed));
                    }
                    current = vec![p];
                }
                PathCommand::LineTo(p) => current.push(p),
                PathCommand::Close => {
                    if let Some(&first) = current.first() {
                        current.push(first);
                    }
                }
                PathCommand::QuadTo(..) | PathCommand::CubicTo(..) => {}
            }
        }
        if current.len() > 1 {
            lines.push((current, dashed));
        }
    }
    lines
}

/// Points every half unit along the polylines.
fn samples(lines: &[(Vec<Vec2>, bool)]) -> Vec<Vec2> {
    let mut points = Vec::new();
    for (line, _) in lines {
        for w in line.windows(2) {
            let n = ((w[1] - w[0]).length() / 0.5).ceil().max(1.0) as usize;
            points.extend((0..=n).map(|k| w[0].lerp(w[1], k as f32 / n as f32)));
        }
    }
    points
}

fn distance_to_segment(p: Vec2, a: Vec2, b: Vec2) -> f32 {
    let d = b - a;
    let t = ((p - a).dot(d) / d.length_squared().max(1e-12)).clamp(0.0, 1.0);
    (a + d * t - p).length()
}

/// Whether `p` lies within `reach` of a segment of the polylines.
fn covered(lines: &[(Vec<Vec2>, bool)], p: Vec2, reach: f32) -> bool {
    lines.iter().any(|(line, _)| {
        line.windows(2)
            .any(|w| distance_to_segment(p, w[0], w[1]) <= reach)
    })
}

fn lit(figure: Figure) -> Figure {
    figure
        .light(Light::ambient(Rgb::splat(0.2)))
        .light(Light::point(vec3(3.0, 4.0, 5.0)))
}

/// The silhouette of a unit sphere seen along its axis from `eye` with `projection`.
fn sphere_silhouette(
    projection: Projection,
    eye: Vec3,
    stacks: u32,
    slices: u32,
) -> (Figure, Vec<(Vec<Vec2>, bool)>) {
    let figure = lit(Figure::new(400.0, 400.0))
        .camera(Camera {
            eye,
            projection,
            ..Camera::default()
        })
        .object(Object::new(geometry::sphere(stacks, slices)).edges(Edges {
            silhouette: true,
            color: MARK,
            ..Edges::new()
        }));
    let lines = stroked(&figure.display_list(), MARK);
    (figure, lines)
}

/// Asserts that `points` lie within `tolerance` of the circle and go all the way round.
fn assert_on_circle(points: &[Vec2], centre: Vec2, radius: f32, tolerance: f32) {
    assert!(points.len() > 100, "{} points", points.len());
    let mut bins = [false; 72];
    for &p in points {
        let d = (p - centre).length();
        assert!(
            (d - radius).abs() <= tolerance,
            "{p} is {d} from the centre; the silhouette has radius {radius}"
        );
        let angle = (p - centre).to_angle().rem_euclid(std::f32::consts::TAU);
        bins[((angle / std::f32::consts::TAU * 72.0) as usize).min(71)] = true;
    }
    assert!(
        bins.iter().all(|&b| b),
        "the silhouette goes all the way round"
    );
}

#[test]
fn the_silhouette_of_an_orthographic_sphere_lies_on_its_circle_within_a_pixel() {
    // 2.5 world units over 400 pixels: the unit sphere's outline has radius 160.
    let (_, lines) = sphere_silhouette(
        Projection::Orthographic { height: 2.5 },
        vec3(0.0, 0.0, 6.0),
        48,
        96,
    );
    assert_on_circle(&samples(&lines), Vec2::splat(200.0), 160.0, 1.0);
    assert!(lines.iter().all(|(_, dashed)| !dashed));
    // One closed loop, chained through every vertex (a single subpath joins round).
    assert_eq!(lines.len(), 1, "{} pieces", lines.len());
    let loop_ = &lines[0].0;
    assert_eq!(loop_.first(), loop_.last());
}

#[test]
fn the_silhouette_of_a_sphere_in_perspective_lies_on_the_tangent_cone() {
    // The tangent cone from the eye at distance 5 has half-angle asin(1/5); the image of
    // the outline is the circle of radius tan(asin(1/5)) · (200 / tan(15°)).
    let (_, lines) = sphere_silhouette(
        Projection::Perspective { fov_y_deg: 30.0 },
        vec3(0.0, 0.0, 5.0),
        48,
        96,
    );
    let radius = (1.0f32 / 5.0).asin().tan() * 200.0 / 15f32.to_radians().tan();
    assert_on_circle(&samples(&lines), Vec2::splat(200.0), radius, 1.0);
}

/// The lecture's cube seen from a corner, with its polygon edges.
fn cube_figure(hidden: HiddenLines) -> Figure {
    lit(Figure::new(400.0, 400.0))
        .camera(Camera {
            eye: vec3(3.0, 2.4, 4.0),
            ..Camera::default()
        })
        .object(
            Object::new(geometry::cube())
                .shading(ShadingMode::Flat)
                .edges(Edges {
                    wireframe: Some(Wireframe::Polygons),
                    color: MARK,
                    hidden,
                    ..Edges::new()
                }),
        )
}

/// The cube's 12 edges as world-space segments, and whether each touches the corner
/// facing away from the eye (the one the cube hides).
fn cube_edges() -> Vec<(Vec3, Vec3, bool)> {
    let mut edges = Vec::new();
    for axis in 0..3 {
        for a in [-0.5f32, 0.5] {
            for b in [-0.5f32, 0.5] {
                let mut p = [0.0f32; 3];
                let (i, j) = ((axis + 1) % 3, (axis + 2) % 3);
                p[i] = a;
                p[j] = b;
                let (mut from, mut to) = (p, p);
                from[axis] = -0.5;
                to[axis] = 0.5;
                let hidden = a < 0.0 && b < 0.0;
                edges.push((Vec3::from(from), Vec3::from(to), hidden));
            }
        }
    }
    edges
}

#[test]
fn hidden_edges_of_a_cube_are_absent_and_the_visible_ones_whole() {
    let figure = cube_figure(HiddenLines::Omit);
    let lines = stroked(&figure.display_list(), MARK);
    let mut shown = 0;
    for (from, to, hidden) in cube_edges() {
        let points: Vec<Vec2> = [0.1f32, 0.3, 0.5, 0.7, 0.9]
            .iter()
            .map(|&t| figure.world_to_screen(from.lerp(to, t)).expect("in front"))
            .collect();
        let hits = points.iter().filter(|&&p| covered(&lines, p, 1.0)).count();
        if hidden {
            assert_eq!(hits, 0, "the hidden edge {from} → {to} is drawn");
        } else {
            assert_eq!(
                hits,
                points.len(),
                "the visible edge {from} → {to} is not whole"
            );
            shown += 1;
        }
    }
    assert_eq!(shown, 9);
    // No face diagonal: every drawn point lies on one of the 9 visible edges.
    let visible: Vec<(Vec2, Vec2)> = cube_edges()
        .into_iter()
        .filter(|e| !e.2)
        .map(|(a, b, _)| {
            (
                figure.world_to_screen(a).unwrap(),
                figure.world_to_screen(b).unwrap(),
            )
        })
        .collect();
    for p in samples(&lines) {
        assert!(
            visible
                .iter()
                .any(|&(a, b)| distance_to_segment(p, a, b) < 0.05),
            "{p} is not on a visible edge"
        );
    }
}

#[test]
fn hidden_edges_of_a_cube_can_be_drawn_dashed() {
    let figure = cube_figure(HiddenLines::Dashed);
    let lines = stroked(&figure.display_list(), MARK);
    let (solid, dashed): (Vec<_>, Vec<_>) = lines.into_iter().partition(|(_, d)| !d);
    for (from, to, hidden) in cube_edges() {
        let mid = figure.world_to_screen(from.lerp(to, 0.5)).unwrap();
        let (expected, other) = if hidden {
            (&dashed, &solid)
        } else {
            (&solid, &dashed)
        };
        assert!(covered(expected, mid, 0.5), "{from} → {to}");
        assert!(!covered(other, mid, 0.5), "{from} → {to}");
    }
}

/// A PDF's content streams, inflated.
fn pdf_streams(pdf: &[u8]) -> Vec<String> {
    let mut streams = Vec::new();
    let mut rest = pdf;
    while let Some(start) = find(rest, b"stream\n") {
        let body = &rest[start + 7..];
        let Some(end) = find(body, b"endstream") else {
            break;
        };
        if let Ok(data) = miniz_oxide::inflate::decompress_to_vec_zlib(&body[..end]) {
            streams.push(String::from_utf8_lossy(&data).into_owned());
        }
        rest = &body[end..];
    }
    streams
}

fn find(haystack: &[u8], needle: &[u8]) -> Option<usize> {
    haystack.windows(needle.len()).position(|w| w == needle)
}

#[test]
fn edges_are_vector_strokes_in_svg_and_pdf() {
    let figure = cube_figure(HiddenLines::Dashed);
    let list = figure.display_list();
    let edge_paths = list
        .shapes
        .iter()
        .filter(|s| matches!(s, Shape::Path(p) if p.stroke.as_ref().is_some_and(|s| s.color == MARK || s.color.r == 0xff && s.color.b == 0xff)))
        .count();
    assert_eq!(
        edge_paths, 2,
        "one dashed path for hidden lines, one for visible ones"
    );
    for surface in [SurfaceMode::Vector, SurfaceMode::Image { dpi: 72.0 }] {
        let options = VectorOptions {
            surface,
            ..VectorOptions::default()
        };
        let svg = shadelab::backend::svg::encode(&list, &options);
        let strokes: Vec<&str> = svg
            .lines()
            .filter(|l| l.starts_with("<path d=\"M") && l.contains("stroke=\"#ff00ff\""))
            .collect();
        assert_eq!(strokes.len(), 2, "{surface:?}");
        for line in &strokes {
            assert!(line.contains("fill=\"none\""));
            assert!(line.contains("stroke-linejoin=\"round\""));
        }
        assert_eq!(
            strokes
                .iter()
                .filter(|l| l.contains("stroke-dasharray"))
                .count(),
            1
        );
        let pdf = shadelab::backend::pdf::encode(&list, &options);
        let content = pdf_streams(&pdf)
            .into_iter()
            .find(|s| s.contains(" cm"))
            .expect("the page's content stream")
            + "\n";
        assert!(content.contains("1 j"), "round joins");
        // The magenta stroke colour, then the edges' segments and the stroke operator:
        // 3 hidden and 9 visible edges.
        let segments: usize = content
            .match_indices("1 0 1 RG")
            .map(|(at, _)| {
                let after = &content[at..];
                let stroke = after.find("\nS\n").expect("the edges are stroked");
                after[..=stroke].matches(" l\n").count()
            })
            .sum();
        assert_eq!(segments, 12);
    }
}

/// The arrows of `color` in a display list: (tail, tip, dashed). An arrow is a shaft
/// (a stroked two-point polyline) followed by its head (a triangle whose first point is
/// the tip), halos in white before them.
fn arrows(list: &DisplayList, color: Color) -> Vec<(Vec2, Vec2, bool)> {
    let mut found = Vec::new();
    let mut tail = None;
    let same = |c: Color| (c.r, c.g, c.b) == (color.r, color.g, color.b);
    for shape in &list.shapes {
        let Shape::Path(p) = shape else { continue };
        let points: Vec<Vec2> = p
            .path
            .commands
            .iter()
            .filter_map(|c| match *c {
                PathCommand::MoveTo(p) | PathCommand::LineTo(p) => Some(p),
                _ => None,
            })
            .collect();
        let closed = p.path.commands.last() == Some(&PathCommand::Close);
        match (&p.stroke, p.fill) {
            (Some(s), None) if same(s.color) && !closed && points.len() == 2 => {
                tail = Some((points[0], !s.dash.is_empty()));
            }
            (_, Some(f)) if same(f) && closed && points.len() == 3 => {
                if let Some((from, dashed)) = tail.take() {
                    found.push((from, points[0], dashed));
                }
            }
            (Some(s), None) if same(s.color) && closed && points.len() == 3 => {
                if let Some((from, dashed)) = tail.take() {
                    found.push((from, points[0], dashed));
                }
            }
            _ => {}
        }
    }
    found
}

#[test]
fn the_24_vertex_cube_shows_three_normals_at_each_corner() {
    let length = 0.4;
    let figure_with = |hidden| {
        lit(Figure::new(400.0, 400.0))
            .camera(Camera {
                eye: vec3(3.0, 2.4, 4.0),
                ..Camera::default()
            })
            .object(
                Object::new(geometry::cube()).normals(NormalArrows {
                    color: MARK,
                    ..NormalArrows::new(NormalsAt::Vertex)
                        .length(length)
                        .hidden(hidden)
                }),
            )
    };
    let figure = figure_with(HiddenLines::Dashed);
    let drawn = arrows(&figure.display_list(), MARK);
    assert_eq!(drawn.len(), 24);
    // Each (corner, face normal) pair of the cube, projected, matches one arrow.
    let mut expected = Vec::new();
    for x in [-0.5f32, 0.5] {
        for y in [-0.5f32, 0.5] {
            for z in [-0.5f32, 0.5] {
                let corner = vec3(x, y, z);
                let hidden = x < 0.0 && y < 0.0 && z < 0.0;
                for n in [
                    Vec3::X * x.signum(),
                    Vec3::Y * y.signum(),
                    Vec3::Z * z.signum(),
                ] {
                    let base = figure.world_to_screen(corner).unwrap();
                    let tip = figure.world_to_screen(corner + n * length).unwrap();
                    expected.push((base, tip, hidden));
                }
            }
        }
    }
    for &(base, tip, hidden) in &expected {
        let matching: Vec<_> = drawn
            .iter()
            .filter(|(b, t, _)| (*b - base).length() < 0.01 && (*t - tip).length() < 0.01)
            .collect();
        assert_eq!(matching.len(), 1, "the normal from {base} to {tip}");
        assert_eq!(matching[0].2, hidden, "the normal from {base} to {tip}");
    }
    // Left out, the three normals of the hidden corner are gone.
    let visible = arrows(&figure_with(HiddenLines::Omit).display_list(), MARK);
    assert_eq!(visible.len(), 21);
    assert!(visible.iter().all(|a| !a.2));
}

#[test]
fn face_normals_stand_at_the_centroids_of_the_faces_in_view() {
    let figure = lit(Figure::new(400.0, 400.0))
        .camera(Camera {
            eye: vec3(3.0, 2.4, 4.0),
            ..Camera::default()
        })
        .object(Object::new(geometry::cube()).normals(NormalArrows {
            color: MARK,
            ..NormalArrows::new(NormalsAt::Face).length(0.5)
        }));
    let drawn = arrows(&figure.display_list(), MARK);
    // The three faces towards the eye (+x, +y, +z).
    assert_eq!(drawn.len(), 3);
    for n in [Vec3::X, Vec3::Y, Vec3::Z] {
        let base = figure.world_to_screen(n * 0.5).unwrap();
        let tip = figure.world_to_screen(n).unwrap();
        assert!(
            drawn
                .iter()
                .any(|(b, t, _)| (*b - base).length() < 0.01 && (*t - tip).length() < 0.01),
            "the normal of face {n}"
        );
    }
}

/// The sun glyph's disc: a circle of radius GLYPH_RADIUS filled in the glyph's yellow.
fn sun_discs(list: &DisplayList) -> Vec<Vec2> {
    list.shapes
        .iter()
        .filter_map(|s| match s {
            Shape::Path(p) if p.fill == Some(Color::rgb(0xff, 0xd8, 0x6b)) => {
                match p.path.commands.first() {
                    Some(PathCommand::MoveTo(p)) => Some(*p - Vec2::new(GLYPH_RADIUS, 0.0)),
                    _ => None,
                }
            }
            _ => None,
        })
        .collect()
}

#[test]
fn point_light_glyphs_stand_at_the_projected_light_positions_unless_hidden() {
    let seen = vec3(-0.8, 0.6, 2.0);
    let behind = vec3(0.3, -0.2, -2.5);
    let figure = Figure::new(500.0, 400.0)
        .light(Light::ambient(Rgb::splat(0.2)))
        .light(Light::point(seen))
        .light(Light::point(behind))
        .object(Object::new(geometry::sphere(24, 48)))
        .light_glyph(0)
        .light_glyph(1)
        .light_glyph(2);
    let lowered = figure.lower();
    // The ambient light has no glyph.
    assert_eq!(lowered.glyphs.len(), 2);
    let front = &lowered.glyphs[0];
    assert_eq!(front.light, 1);
    assert!(!front.hidden);
    let expected = figure.world_to_screen(seen).unwrap();
    assert!(
        (front.at - expected).length() < 1e-3,
        "{} vs {expected}",
        front.at
    );
    let back = &lowered.glyphs[1];
    assert_eq!(back.light, 2);
    assert!(back.hidden, "the sphere hides the light behind it");
    assert!((back.at - figure.world_to_screen(behind).unwrap()).length() < 1e-3);
    // Only the visible glyph is drawn, centred on the light.
    let discs = sun_discs(&lowered.display_list);
    assert_eq!(discs.len(), 1);
    assert!((discs[0] - expected).length() < 1e-3);
}

/// The world point on the floor y = 0 that canvas point `p` shows.
fn on_floor(viewport: &Viewport, p: Vec2) -> Vec3 {
    let to_world = viewport.view.inverse();
    let (origin, direction) = viewport.screen_ray(p);
    let (origin, direction) = (
        to_world.transform_point3(origin),
        to_world.transform_vector3(direction),
    );
    origin + direction * (-origin.y / direction.y)
}

/// A spot light 1.6 above a floor, pointing straight down, with its glyph.
fn spot_figure(cutoff: f32) -> Figure {
    Figure::new(520.0, 420.0)
        .camera(Camera {
            eye: vec3(2.2, 3.4, 4.4),
            target: vec3(0.0, 0.5, 0.0),
            ..Camera::default()
        })
        .light(Light::ambient(Rgb::splat(0.1)))
        .light(Light::spot(vec3(0.1, 1.6, 0.2), Vec3::NEG_Y, 10.0, cutoff))
        .object(
            Object::new(geometry::plane(16)).transform(shadelab::geometry::Transform {
                scale: vec3(1.4, 1.0, 1.4),
                ..Default::default()
            }),
        )
        .light_glyph(1)
}

#[test]
fn a_spot_lights_cone_meets_the_floor_at_the_cutoff_angle() {
    for cutoff in [20.0f32, 35.0] {
        let figure = spot_figure(cutoff);
        let lowered = figure.lower();
        let glyph = &lowered.glyphs[0];
        let apex = vec3(0.1, 1.6, 0.2);
        assert!((glyph.at - figure.world_to_screen(apex).unwrap()).length() < 1e-3);
        // The first orange stroke is the cone's foot: lift each point back onto the floor
        // and measure its angle from the axis.
        let glyph_list = DisplayList {
            size: figure.size,
            background: None,
            shapes: glyph.shapes.clone(),
        };
        let lines = stroked(&glyph_list, Vector::L.color());
        let foot = &lines[0].0;
        assert!(foot.len() > 60, "{} points", foot.len());
        assert_eq!(foot.first(), foot.last(), "the foot is a closed curve");
        let viewport = Viewport::new(&figure.camera, figure.size);
        for &p in foot {
            let floor = on_floor(&viewport, p);
            let angle = (floor - apex).angle_between(Vec3::NEG_Y).to_degrees();
            assert!(
                (angle - cutoff).abs() < 0.3,
                "{angle}° for a cutoff of {cutoff}°"
            );
        }
        // The glyph is drawn at the apex, and the cutoff is written next to its arc.
        let discs = sun_discs(&lowered.display_list);
        assert_eq!(discs.len(), 1);
        assert!((discs[0] - glyph.at).length() < 1e-3);
        let label = format!("{cutoff}°");
        assert!(
            lowered
                .display_list
                .shapes
                .iter()
                .any(|s| matches!(s, Shape::Text(t) if t.text == label)),
            "{label}"
        );
    }
}

/// A spot light above the frame is out of sight, but its cone reaches into the view: the
/// cone is drawn down to the floor at the cutoff angle, without the sun.
#[test]
fn a_spot_light_above_the_frame_still_draws_its_cone() {
    let apex = vec3(0.1, 5.0, 0.2);
    let mut figure = spot_figure(12.0);
    figure.lights[1] = Light::spot(apex, Vec3::NEG_Y, 10.0, 12.0);
    let at = figure.world_to_screen(apex).unwrap();
    assert!(at.y < 0.0, "the apex {at} is above the canvas");
    let lowered = figure.lower();
    let [glyph] = &lowered.glyphs[..] else {
        panic!("one glyph: {:?}", lowered.glyphs)
    };
    assert!((glyph.at - at).length() < 1e-3);
    assert!(
        sun_discs(&lowered.display_list).is_empty(),
        "no sun off the canvas"
    );
    let glyph_list = DisplayList {
        size: figure.size,
        background: None,
        shapes: glyph.shapes.clone(),
    };
    let lines = stroked(&glyph_list, Vector::L.color());
    let foot = &lines[0].0;
    assert_eq!(foot.first(), foot.last(), "the foot is a closed curve");
    let viewport = Viewport::new(&figure.camera, figure.size);
    for &p in foot {
        assert!(
            p.cmpge(Vec2::ZERO).all() && p.cmple(figure.size).all(),
            "{p}"
        );
        let floor = on_floor(&viewport, p);
        let angle = (floor - apex).angle_between(Vec3::NEG_Y).to_degrees();
        assert!((angle - 12.0).abs() < 0.3, "{angle}°");
    }
}

#[test]
fn directional_light_arrows_are_parallel_in_space() {
    let direction = vec3(-1.0, -0.6, -0.8).normalize();
    let figure = Figure::new(500.0, 400.0)
        .camera(Camera {
            eye: vec3(0.0, 1.0, 6.0),
            ..Camera::default()
        })
        .light(Light::directional(direction))
        .object(Object::new(geometry::sphere(16, 32)))
        .light_glyph(0);
    let lowered = figure.lower();
    let drawn = arrows(&lowered.display_list, Vector::L.color());
    assert_eq!(drawn.len(), 3);
    // Lines parallel in space meet at the image of their direction (the vanishing point).
    let viewport = Viewport::new(&figure.camera, figure.size);
    let clip = viewport.projection * viewport.view.transform_vector3(direction).extend(0.0);
    let vanishing = viewport.clip_to_screen(clip).0;
    for (tail, tip, _) in &drawn {
        let d = (*tip - *tail).normalize();
        let off_line = d.perp_dot(vanishing - *tail).abs() / (vanishing - *tail).length();
        assert!(
            off_line < 1e-3,
            "the arrow {tail} → {tip} misses the vanishing point"
        );
        // It points along the light's travel, towards the vanishing point.
        assert!(d.dot(vanishing - *tail) > 0.0);
    }
    assert_eq!(
        lowered.glyphs[0].at, drawn[1].0,
        "the glyph marks the middle arrow's tail"
    );
    // Each arrow enters from the canvas edge (or runs its full reach inside).
    assert!(drawn.iter().any(|(tail, ..)| {
        tail.x <= 7.0 || tail.y <= 7.0 || tail.x >= 493.0 || tail.y >= 393.0
    }));
}

/// The boxes of a display list's one-letter vector labels.
fn label_boxes(list: &DisplayList) -> Vec<(String, Vec2, Vec2)> {
    list.shapes
        .iter()
        .filter_map(|s| match s {
            Shape::Text(t) if ["N", "L", "V", "R", "H"].contains(&t.text.as_str()) => {
                let points = t.outline.commands.iter().filter_map(|c| match *c {
                    PathCommand::MoveTo(p) | PathCommand::LineTo(p) => Some(p),
                    PathCommand::QuadTo(_, p) | PathCommand::CubicTo(_, _, p) => Some(p),
                    PathCommand::Close => None,
                });
                let (lo, hi) = points.fold(
                    (Vec2::splat(f32::INFINITY), Vec2::splat(f32::NEG_INFINITY)),
                    |(lo, hi), p| (lo.min(p), hi.max(p)),
                );
                Some((t.text.clone(), lo, hi))
            }
            _ => None,
        })
        .collect()
}

fn gold_probe(at: Vec2, light: Vec3, inset: Option<InsetView>) -> Figure {
    Figure::new(640.0, 480.0)
        .camera(Camera {
            eye: vec3(0.0, 0.0, 6.0),
            ..Camera::default()
        })
        .light(Light::ambient(Rgb::splat(0.25)))
        .light(Light::point(light))
        .object(Object::new(geometry::sphere(32, 64)).material(Material::preset("gold").unwrap()))
        .probe(Probe {
            light: 1,
            length: 0.9,
            inset,
            ..Probe::new(at)
        })
}

#[test]
fn probe_labels_never_overlap_each_other_or_an_arrow() {
    let mut checked = 0;
    for light in [
        vec3(-4.0, 3.0, 3.0),
        vec3(0.5, 0.3, 8.0),
        vec3(4.0, -2.0, 1.0),
    ] {
        for y in [150.0f32, 240.0, 330.0] {
            for x in [220.0f32, 320.0, 420.0] {
                let figure = gold_probe(Vec2::new(x, y), light, None);
                let list = figure.display_list();
                let boxes = label_boxes(&list);
                let shafts: Vec<(Vec<Vec2>, bool)> = Vector::ALL
                    .iter()
                    .flat_map(|v| arrows(&list, v.color()))
                    .map(|(a, b, _)| (vec![a, b], false))
                    .collect();
                for (i, (name, lo, hi)) in boxes.iter().enumerate() {
                    assert!(lo.x >= 0.0 && lo.y >= 0.0 && hi.x <= 640.0 && hi.y <= 480.0);
                    for (other, lo2, hi2) in &boxes[i + 1..] {
                        let apart =
                            hi.x <= lo2.x || hi2.x <= lo.x || hi.y <= lo2.y || hi2.y <= lo.y;
                        assert!(
                            apart,
                            "{name} and {other} overlap at probe ({x}, {y}), light {light}"
                        );
                    }
                    // Every shaft keeps clear of the letter box (its stroke half width).
                    let centre = (*lo + *hi) * 0.5;
                    let half = (*hi - *lo) * 0.5;
                    for (shaft, _) in &shafts {
                        let steps = 40;
                        for k in 0..=steps {
                            let p = shaft[0].lerp(shaft[1], k as f32 / steps as f32);
                            let inside = ((p - centre).abs() - half).max_element() < -1.25;
                            assert!(
                                !inside,
                                "{name} covers an arrow at probe ({x}, {y}), light {light}"
                            );
                        }
                    }
                }
                checked += boxes.len();
            }
        }
    }
    assert!(checked > 100);
}

#[test]
fn h_along_l_gets_its_own_label_place() {
    // The eye in front and V towards it: H's arrow lies along L's.
    let figure = gold_probe(Vec2::new(300.0, 200.0), vec3(-4.0, 3.0, 3.0), None);
    let list = figure.display_list();
    let tips: Vec<(Vec2, Vec2, bool)> = arrows(&list, Vector::H.color());
    let l = arrows(&list, Vector::L.color());
    let (h_dir, l_dir) = (
        (tips[0].1 - tips[0].0).normalize(),
        (l[0].1 - l[0].0).normalize(),
    );
    assert!(h_dir.dot(l_dir) > 0.98, "this probe has H along L");
    let boxes = label_boxes(&list);
    let find = |n: &str| boxes.iter().find(|b| b.0 == n).unwrap().clone();
    let (h, l_box) = (find("H"), find("L"));
    assert!(h.2.x <= l_box.1.x || l_box.2.x <= h.1.x || h.2.y <= l_box.1.y || l_box.2.y <= h.1.y);
}

#[test]
fn hand_placed_label_offsets_are_kept() {
    let offset = Vec2::new(-24.0, -6.0);
    let mut figure = gold_probe(Vec2::new(300.0, 200.0), vec3(-4.0, 3.0, 3.0), None);
    figure.probes[0].label_offsets = vec![(Vector::N, offset)];
    let list = figure.display_list();
    let n_tip = arrows(&list, Vector::N.color())[0].1;
    let boxes = label_boxes(&list);
    let n = boxes.iter().find(|b| b.0 == "N").unwrap();
    let centre = (n.1 + n.2) * 0.5;
    assert!(
        (centre - (n_tip + offset)).length() < 2.0,
        "{centre} vs {}",
        n_tip + offset
    );
}

#[test]
fn the_side_inset_shows_v_at_full_length() {
    let plain = gold_probe(Vec2::new(300.0, 200.0), vec3(-4.0, 3.0, 3.0), None);
    let with_inset = gold_probe(
        Vec2::new(300.0, 200.0),
        vec3(-4.0, 3.0, 3.0),
        Some(InsetView::Side),
    );
    // In the view V points at the viewer: no arrow, a ⊙ mark.
    assert!(arrows(&plain.display_list(), Vector::V.color()).is_empty());
    let list = with_inset.display_list();
    let v = arrows(&list, Vector::V.color());
    assert_eq!(v.len(), 1, "the inset draws V as an arrow");
    let (tail, tip, _) = v[0];
    // V runs to the right, and is the longest arrow of the inset (the others are
    // projections onto the inset's plane, which holds V).
    assert!((tip - tail).normalize().dot(Vec2::X) > 0.999);
    let inset_arrows: Vec<f32> = Vector::ALL
        .iter()
        .flat_map(|c| arrows(&list, c.color()))
        .filter(|(a, ..)| (*a - tail).length() < 1e-3)
        .map(|(a, b, _)| (b - a).length())
        .collect();
    assert_eq!(inset_arrows.len(), 5);
    let longest = inset_arrows.iter().copied().fold(0.0f32, f32::max);
    assert!((tip - tail).length() >= longest - 1e-3);
    // The main view's arrows are unchanged, and the inset keeps clear of the probe point.
    let main = |list: &DisplayList| {
        arrows(list, Vector::R.color())
            .into_iter()
            .map(|(a, b, _)| (a, b))
            .next()
    };
    assert_eq!(main(&plain.display_list()), main(&list));
    assert!((tail - Vec2::new(300.0, 200.0)).length() > 50.0);
}

#[test]
fn a_toon_figure_with_outlines_is_black_on_the_rim_in_png() {
    let figure = Figure::new(300.0, 300.0)
        .camera(Camera {
            eye: vec3(0.0, 0.0, 8.0),
            projection: Projection::Orthographic { height: 2.5 },
            ..Camera::default()
        })
        .light(Light::directional(vec3(1.0, -1.0, -1.0)))
        .object(
            Object::new(geometry::sphere(32, 64))
                .illumination(shadelab::lighting::Illumination::ToonBands { levels: 3 })
                .edges(Edges::outlines().width(3.0)),
        );
    let png = shadelab::backend::png::encode(&figure.display_list(), 1.0).unwrap();
    let pixmap = tiny_skia::Pixmap::decode_png(&png).unwrap();
    // The outline has radius 120 around the centre; its stroke covers the rim.
    for k in 0..16 {
        let a = k as f32 / 16.0 * std::f32::consts::TAU;
        let p = Vec2::splat(150.0) + Vec2::from_angle(a) * 120.0;
        let px = pixmap.pixel(p.x as u32, p.y as u32).unwrap();
        assert!(
            px.red() < 40 && px.green() < 40 && px.blue() < 40,
            "the rim at {p} is {px:?}"
        );
    }
}

#[test]
fn averaged_normals_of_the_cube_point_along_its_diagonals() {
    let length = 0.4;
    let figure = lit(Figure::new(400.0, 400.0))
        .camera(Camera {
            eye: vec3(3.0, 2.4, 4.0),
            ..Camera::default()
        })
        .object(
            Object::new(geometry::cube()).normals(NormalArrows {
                color: MARK,
                ..NormalArrows::new(NormalsAt::Averaged)
                    .length(length)
                    .hidden(HiddenLines::Dashed)
            }),
        );
    let drawn = arrows(&figure.display_list(), MARK);
    assert_eq!(drawn.len(), 8, "one normal per corner");
    for (base, tip, dashed) in drawn {
        let corner = [-0.5f32, 0.5]
            .iter()
            .flat_map(|&x| [-0.5f32, 0.5].map(move |y| (x, y)))
            .flat_map(|(x, y)| [-0.5f32, 0.5].map(move |z| vec3(x, y, z)))
            .find(|&c| (figure.world_to_screen(c).unwrap() - base).length() < 0.01)
            .expect("the arrow stands on a corner");
        let expected = figure
            .world_to_screen(corner + corner.normalize() * length)
            .unwrap();
        assert!((tip - expected).length() < 0.01, "{tip} vs {expected}");
        assert_eq!(dashed, corner == Vec3::splat(-0.5));
    }
}

/// A diagram from text, as `shadelab render` reads it.
fn load(text: &str) -> Result<Figure, shadelab::diagram::Diagnostic> {
    let path = std::path::Path::new("test.toml");
    let d = shadelab::diagram::parse(text, path)?;
    shadelab::diagram::resolve_source(&d, text, path, &shadelab::diagram::Disk)
}

const OVERLAY_KEYS: &str = r##"
[[lights]]
type = "point"
position = [2.0, 3.0, 4.0]
glyph = true

[[lights]]
type = "spot"
position = [0.0, 2.0, 0.0]
direction = [0.0, -1.0, 0.0]
cutoff = 25.0

[[objects]]
mesh = { teapot = { subdivisions = 4 } }
edges = [
  { show = ["silhouette", "boundary"], width = 3.5 },
  { show = ["creases", "wireframe"], crease_angle = 40, wireframe = "polygons", color = "#336699", hidden = "dashed" },
]
show_normals = { at = "face", length = 0.25, every = 3, color = "#ff0000", width = 1.5, hidden = "dashed" }

[[objects]]
mesh = "teapot"
edges = { show = ["wireframe"] }
show_normals = { at = "averaged" }

[[probes]]
at = [300, 200]
vectors = ["N", "L", "H"]
label_offsets = { H = [12, -8], n = [0, -20] }
inset = "side"
"##;

#[test]
fn the_overlay_keys_of_a_diagram_file_resolve() {
    let figure = load(OVERLAY_KEYS).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(figure.light_glyphs, vec![0]);
    let [first, second] = &figure.objects[..] else {
        panic!("two objects")
    };
    let same = |mesh: &geometry::Mesh, n: u32| {
        let expected = geometry::teapot(n);
        mesh.triangles == expected.triangles && mesh.positions == expected.positions
    };
    assert!(same(&first.mesh, 4), "subdivisions = 4");
    assert!(
        same(&second.mesh, 10),
        "\"teapot\" alone is 10 subdivisions"
    );
    assert_eq!(
        first.edges,
        vec![
            Edges {
                silhouette: true,
                boundary: true,
                width: 3.5,
                ..Edges::new()
            },
            Edges {
                creases: true,
                wireframe: Some(Wireframe::Polygons),
                crease_angle_deg: 40.0,
                color: Color::rgb(0x33, 0x66, 0x99),
                hidden: HiddenLines::Dashed,
                ..Edges::new()
            },
        ]
    );
    assert_eq!(
        first.normals,
        Some(NormalArrows {
            at: NormalsAt::Face,
            length: 0.25,
            every: 3,
            color: Color::rgb(0xff, 0, 0),
            width: 1.5,
            hidden: HiddenLines::Dashed,
        })
    );
    // A wireframe alone defaults to thin dark grey lines.
    assert_eq!(second.edges, vec![Edges::wireframe(Wireframe::Triangles)]);
    assert_eq!(second.normals, Some(NormalArrows::new(NormalsAt::Averaged)));
    let probe = &figure.probes[0];
    assert_eq!(probe.inset, Some(InsetView::Side));
    let mut offsets = probe.label_offsets.clone();
    offsets.sort_by_key(|(v, _)| v.letter());
    assert_eq!(
        offsets,
        vec![
            (Vector::H, Vec2::new(12.0, -8.0)),
            (Vector::N, Vec2::new(0.0, -20.0)),
        ]
    );
    // Saved and read back, the document is the same (one `edges` table stays a table).
    let path = std::path::Path::new("test.toml");
    let doc = shadelab::diagram::parse(OVERLAY_KEYS, path).unwrap();
    let saved = shadelab::diagram::to_toml(&doc);
    assert_eq!(
        shadelab::diagram::parse(&saved, path).unwrap(),
        doc,
        "{saved}"
    );
}

#[test]
fn wrong_overlay_keys_are_errors_at_their_line() {
    let cases: [(&str, &str, usize); 8] = [
        (
            "[[objects]]\nmesh = \"cube\"\nedges = { show = [] }\n",
            "`show` lists the edges",
            3,
        ),
        (
            "[[objects]]\nmesh = \"cube\"\nedges = { show = [\"outline\"] }\n",
            "outline",
            3,
        ),
        (
            "[[objects]]\nmesh = \"cube\"\nedges = { show = [\"silhouette\"], wireframe = \"polygons\" }\n",
            "add \"wireframe\" to `show`",
            3,
        ),
        (
            "[[objects]]\nmesh = \"cube\"\nshow_normals = { at = \"corner\" }\n",
            "corner",
            3,
        ),
        (
            "[[objects]]\nmesh = { teapot = { subdivisions = 0 } }\n",
            "must be a whole number between 1 and 64",
            2,
        ),
        (
            "[[lights]]\ntype = \"ambient\"\nintensity = [0.2, 0.2, 0.2]\nglyph = true\n",
            "no glyph",
            4,
        ),
        (
            "[[lights]]\ntype = \"point\"\nposition = [1.0, 1.0, 1.0]\n[[objects]]\nmesh = \"cube\"\n[[probes]]\nat = [10, 10]\nvectors = [\"N\"]\nlabel_offsets = { H = [1, 1] }\n",
            "does not draw H",
            9,
        ),
        ("[[objects]]\nmesh = \"dodecahedron\"\n", "dodecahedron", 2),
    ];
    for (text, message, line) in cases {
        let e = load(text).expect_err(text);
        assert!(e.message.contains(message), "{text}: {e}");
        assert_eq!(e.line, line, "{text}: {e}");
    }
}

#[test]
fn a_sphere_through_a_floor_is_outlined_along_their_intersection_circle() {
    // A unit sphere whose centre is 0.6 below the floor y = 0 meets it in a circle of
    // radius 0.8 around (0, 0, 0).
    let figure = lit(Figure::new(400.0, 400.0))
        .camera(Camera {
            eye: vec3(0.0, 3.0, 4.0),
            target: vec3(0.0, 0.3, 0.0),
            ..Camera::default()
        })
        .object(
            Object::new(geometry::sphere(48, 96)).transform(shadelab::geometry::Transform {
                translate: vec3(0.0, -0.6, 0.0),
                ..Default::default()
            }),
        )
        .object(
            Object::new(geometry::plane(24))
                .transform(shadelab::geometry::Transform {
                    scale: vec3(2.0, 1.0, 2.0),
                    ..Default::default()
                })
                .edges(Edges {
                    intersections: true,
                    color: MARK,
                    ..Edges::new()
                }),
        );
    let lines = stroked(&figure.display_list(), MARK);
    let points = samples(&lines);
    assert!(points.len() > 200, "{} points", points.len());
    // Lift each point back onto the floor: it lies on the circle, to a fraction of a
    // floor cell's sag (the sphere is a mesh).
    let viewport = Viewport::new(&figure.camera, figure.size);
    let mut bins = [false; 36];
    for p in points {
        let floor = on_floor(&viewport, p);
        let radius = Vec2::new(floor.x, floor.z).length();
        assert!(
            (radius - 0.8).abs() < 0.01,
            "{floor} is {radius} from the axis"
        );
        let angle = floor.z.atan2(floor.x).rem_euclid(std::f32::consts::TAU);
        bins[((angle / std::f32::consts::TAU * 36.0) as usize).min(35)] = true;
    }
    // The cap above the floor hides the far part of the circle from the raised eye; the
    // near half and more is drawn.
    let seen = bins.iter().filter(|&&b| b).count();
    assert!((18..=30).contains(&seen), "{seen} of 36 directions");
}

/// The overlay keys go through the format's schema like every other key: a misspelt key
/// or value gets the nearest one, the message names the key by its dotted path (in both
/// forms of `edges`) and says what it takes in plain words.
#[test]
fn misspelt_overlay_keys_get_a_suggestion_and_their_path() {
    let object = |keys: &str| format!("[[objects]]\nmesh = \"cube\"\n{keys}\n");
    let cases = [
        (
            object("edges = { show = [\"silhouette\"], widht = 2 }"),
            "objects.0.edges.widht",
            "did you mean `width`?",
        ),
        (
            object(
                "edges = [{ show = [\"creases\"] }, { show = [\"wireframe\"], colour = \"#000\" }]",
            ),
            "objects.0.edges.1.colour",
            "did you mean `color`?",
        ),
        (
            object("edges = { show = [\"silhoutte\"] }"),
            "objects.0.edges.show.0",
            "did you mean `silhouette`?",
        ),
        (
            object("show_normals = { at = \"vertex\", lenght = 0.3 }"),
            "objects.0.show_normals.lenght",
            "did you mean `length`?",
        ),
        (
            object("show_normals = { at = \"faces\" }"),
            "objects.0.show_normals.at",
            "did you mean `face`?",
        ),
        (
            "[[objects]]\nmesh = { teapot = { subdivision = 4 } }\n".to_owned(),
            "objects.0.mesh.teapot.subdivision",
            "did you mean `subdivisions`?",
        ),
        (
            "[[lights]]\ntype = \"point\"\nposition = [1, 1, 1]\nglpyh = true\n".to_owned(),
            "lights.0.glpyh",
            "did you mean `glyph`?",
        ),
        (
            "[[objects]]\nmesh = \"cube\"\n[[probes]]\nat = [1, 1]\ninset = \"sides\"\n".to_owned(),
            "probes.0.inset",
            "did you mean `side`?",
        ),
    ];
    for (text, field, help) in cases {
        let e = load(&text).expect_err(&text);
        let shown = e.to_string();
        assert_eq!(e.context.field.as_deref(), Some(field), "{shown}");
        assert!(shown.contains(help), "{text}: {shown}");
    }
    let e = load(&object("show_normals = { length = \"long\" }")).unwrap_err();
    assert!(e.message.contains("expected a number"), "{e}");
    let e = load(&object("edges = [{ show = [\"creases\"], width = [1] }]")).unwrap_err();
    assert_eq!(
        e.context.field.as_deref(),
        Some("objects.0.edges.0.width"),
        "{e}"
    );
    assert!(e.message.contains("expected a number"), "{e}");
    // The teapot is a bare name and a table.
    let e = load("[[objects]]\nmesh = 5\n").unwrap_err();
    assert!(
        e.message.contains("\"cube\"") && e.message.contains("\"teapot\", { teapot = … }"),
        "{e}"
    );
    let e = load(&object("edges = \"silhouette\"")).unwrap_err();
    assert!(
        e.message.contains("a table { … } or a list of tables"),
        "{e}"
    );
}

/// A convex mesh does not pass through itself: no intersection curve, not even along the
/// edges where a triangle's corner lies (to rounding) on a neighbouring quad's plane.
#[test]
fn a_convex_mesh_has_no_intersection_curves() {
    for (stacks, eye) in [
        (8, vec3(1.5, 1.0, 5.0)),
        (12, vec3(0.0, 4.0, 2.0)),
        (24, vec3(-3.0, 0.5, 3.5)),
    ] {
        let figure = lit(Figure::new(600.0, 400.0))
            .camera(Camera {
                eye,
                ..Camera::default()
            })
            .object(
                Object::new(geometry::sphere(stacks, 2 * stacks))
                    .shading(ShadingMode::Flat)
                    .edges(Edges {
                        intersections: true,
                        color: MARK,
                        ..Edges::new()
                    }),
            );
        let lines = stroked(&figure.display_list(), MARK);
        assert!(lines.is_empty(), "{stacks} stacks from {eye}: {lines:?}");
    }
    let cube = lit(Figure::new(400.0, 400.0)).object(Object::new(geometry::cube()).edges(Edges {
        intersections: true,
        color: MARK,
        ..Edges::new()
    }));
    assert!(stroked(&cube.display_list(), MARK).is_empty());
}
