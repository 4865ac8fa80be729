//! End-to-end pixel tests: figures rendered by the PNG backend against the lecture's
//! equations evaluated independently (in f64) at pixel centres.

use glam::{DVec3, Vec2, Vec3, dvec3, vec3};
use shadelab::camera::{Camera, Projection};
use shadelab::display::ShadingMode;
use shadelab::geometry::{self, Transform};
use shadelab::lighting::{Light, Material};
use shadelab::{Figure, Object};

const SIZE: f32 = 100.0;

/// An orthographic camera on +z showing world x, y ∈ [-1, 1] on a 100 × 100 canvas.
fn ortho_camera() -> Camera {
    Camera {
        projection: Projection::Orthographic { height: 2.0 },
        ..Camera::default()
    }
}

/// A large plane facing the camera (+z), finely divided.
fn facing_plane(shading: ShadingMode, material: Material) -> Object {
    Object::new(geometry::plane(16))
        .transform(Transform {
            rotate_deg: vec3(90.0, 0.0, 0.0),
            scale: Vec3::splat(1.5),
            ..Transform::default()
        })
        .material(material)
        .shading(shading)
}

fn render(figure: &Figure) -> tiny_skia::Pixmap {
    shadelab::backend::png::render(&figure.display_list(), 1.0).expect("renders")
}

fn pixel(pixmap: &tiny_skia::Pixmap, x: u32, y: u32) -> [u8; 3] {
    let p = pixmap.pixel(x, y).expect("in range");
    [p.red(), p.green(), p.blue()]
}

/// World position of a pixel centre on the z = 0 plane under [`ortho_camera`].
fn world_at(x: u32, y: u32) -> DVec3 {
    let s = SIZE as f64;
    dvec3(
        (x as f64 + 0.5) / s * 2.0 - 1.0,
        1.0 - (y as f64 + 0.5) / s * 2.0,
        0.0,
    )
}

fn to_byte(c: f64) -> u8 {
    (c.clamp(0.0, 1.0) * 255.0).round() as u8
}

fn assert_within_one(got: [u8; 3], expected: DVec3, at: (u32, u32)) {
    let e = [
        to_byte(expected.x),
        to_byte(expected.y),
        to_byte(expected.z),
    ];
    for c in 0..3 {
        assert!(
            got[c].abs_diff(e[c]) <= 1,
            "pixel {at:?}: got {got:?}, expected {e:?} ({expected})"
        );
    }
}

fn d(v: Vec3) -> DVec3 {
    v.as_dvec3()
}

/// Phong with one light on the z = 0 plane, where N = V = +z, all in f64.
fn phong_at(m: &Material, to_light: DVec3, falloff: f64, la: DVec3, ld: DVec3, ls: DVec3) -> DVec3 {
    let n = DVec3::Z;
    let v = DVec3::Z;
    let mut c = d(m.ambient) * la;
    let n_dot_l = n.dot(to_light);
    if n_dot_l > 0.0 {
        let r = 2.0 * n_dot_l * n - to_light;
        c += d(m.diffuse) * ld * n_dot_l * falloff;
        c += d(m.specular) * ls * r.dot(v).max(0.0).powf(m.shininess as f64) * falloff;
    }
    c
}

const MATERIAL: Material = Material {
    ambient: vec3(0.2, 0.1, 0.05),
    diffuse: vec3(0.6, 0.5, 0.3),
    specular: vec3(0.5, 0.5, 0.5),
    shininess: 20.0,
};

fn samples() -> impl Iterator<Item = (u32, u32)> {
    (5..95)
        .step_by(7)
        .flat_map(|y| (5..95).step_by(9).map(move |x| (x, y)))
}

#[test]
fn directional_light_pixels_match_the_equation() {
    let direction = vec3(-0.3, -0.4, -1.0);
    let light = Light::directional(direction).with_colors(
        vec3(0.3, 0.3, 0.3),
        vec3(1.0, 0.9, 0.8),
        Vec3::ONE,
    );
    let figure = Figure::new(SIZE, SIZE)
        .camera(ortho_camera())
        .light(light)
        .object(facing_plane(ShadingMode::Phong, MATERIAL));
    let pixmap = render(&figure);
    let l = -d(direction).normalize();
    for (x, y) in samples() {
        let expected = phong_at(
            &MATERIAL,
            l,
            1.0,
            d(light.ambient),
            d(light.diffuse),
            d(light.specular),
        );
        assert_within_one(pixel(&pixmap, x, y), expected, (x, y));
    }
}

#[test]
fn point_light_with_attenuation_matches_the_equation() {
    let position = vec3(0.3, 0.2, 1.5);
    let light = Light::point(position).with_attenuation(0.5, 0.3, 0.2);
    let figure = Figure::new(SIZE, SIZE)
        .camera(ortho_camera())
        .light(Light::ambient(vec3(0.4, 0.4, 0.4)))
        .light(light)
        .object(facing_plane(ShadingMode::Phong, MATERIAL));
    let pixmap = render(&figure);
    for (x, y) in samples() {
        let p = world_at(x, y);
        let to = d(position) - p;
        let dist = to.length();
        let falloff = 1.0 / (0.5 + 0.3 * dist + 0.2 * dist * dist);
        let expected = d(MATERIAL.ambient) * 0.4
            + phong_at(
                &MATERIAL,
                to / dist,
                falloff,
                DVec3::ZERO,
                DVec3::ONE,
                DVec3::ONE,
            );
        assert_within_one(pixel(&pixmap, x, y), expected, (x, y));
    }
}

#[test]
fn spot_light_is_cos_e_inside_the_cone_and_dark_outside() {
    let position = vec3(0.0, 0.0, 1.0);
    let cutoff = 25.0f32;
    let light = Light::spot(position, Vec3::NEG_Z, 4.0, cutoff);
    let figure = Figure::new(SIZE, SIZE)
        .camera(ortho_camera())
        .light(light)
        .object(facing_plane(ShadingMode::Phong, MATERIAL));
    let pixmap = render(&figure);
    let cos_cutoff = (cutoff as f64).to_radians().cos();
    let mut inside = 0;
    let mut outside = 0;
    for y in (2..98).step_by(3) {
        for x in (2..98).step_by(3) {
            let p = world_at(x, y);
            let to = d(position) - p;
            let l = to.normalize();
            let cos_phi = (-l).dot(DVec3::NEG_Z);
            // Skip pixels within a hair of the cone edge, where f32 and f64 may disagree.
            if (cos_phi - cos_cutoff).abs() < 1e-4 {
                continue;
            }
            let spot = if cos_phi >= cos_cutoff {
                cos_phi.powf(4.0)
            } else {
                0.0
            };
            if spot > 0.0 {
                inside += 1
            } else {
                outside += 1
            }
            let expected = phong_at(&MATERIAL, l, spot, DVec3::ZERO, DVec3::ONE, DVec3::ONE);
            assert_within_one(pixel(&pixmap, x, y), expected, (x, y));
        }
    }
    assert!(
        inside > 50 && outside > 50,
        "both sides of the cone edge are sampled"
    );
}

#[test]
fn ambient_light_alone_gives_ka_times_ia_everywhere() {
    let figure = Figure::new(SIZE, SIZE)
        .camera(ortho_camera())
        .light(Light::ambient(vec3(1.0, 0.5, 0.25)))
        .object(facing_plane(ShadingMode::Gouraud, MATERIAL));
    let pixmap = render(&figure);
    for (x, y) in samples() {
        assert_eq!(
            pixel(&pixmap, x, y),
            [51, 13, 3],
            "0.2·1, 0.1·0.5, 0.05·0.25 at {x},{y}"
        );
    }
}

#[test]
fn flat_shading_paints_each_face_with_its_centroid_colour() {
    let light = Light::point(vec3(0.0, 0.0, 1.0));
    let figure = Figure::new(SIZE, SIZE)
        .camera(ortho_camera())
        .light(light)
        .object(facing_plane(ShadingMode::Flat, MATERIAL));
    let pixmap = render(&figure);
    // 16 × 16 quads of side 3/16 world units; test the centre pixel of a few quads.
    let cell = 3.0 / 16.0;
    for (i, j) in [(5, 5), (7, 8), (8, 8), (10, 6)] {
        let centre = dvec3(
            -1.5 + (i as f64 + 0.5) * cell,
            -1.5 + (j as f64 + 0.5) * cell,
            0.0,
        );
        let px = ((centre.x + 1.0) / 2.0 * SIZE as f64) as u32;
        let py = ((1.0 - centre.y) / 2.0 * SIZE as f64) as u32;
        let l = (dvec3(0.0, 0.0, 1.0) - centre).normalize();
        let expected = phong_at(&MATERIAL, l, 1.0, DVec3::ZERO, DVec3::ONE, DVec3::ONE);
        assert_within_one(pixel(&pixmap, px, py), expected, (px, py));
    }
}

#[test]
fn gouraud_interpolates_vertex_colours_perspective_correctly() {
    // A receding plane of two triangles, lit at its four corners by a point light. The
    // expected colour at a pixel is the corner colours blended with the barycentric
    // weights of the *world-space* point the pixel sees (what OpenGL's perspective-correct
    // interpolation computes), evaluated here in f64 without the renderer.
    let eye = dvec3(0.0, 1.5, 2.5);
    let camera = Camera {
        eye: eye.as_vec3(),
        ..Camera::default()
    };
    let light_at = dvec3(0.0, 0.5, 0.5);
    let plane = Object::new(geometry::plane(1))
        .material(MATERIAL)
        .shading(ShadingMode::Gouraud);
    let figure = Figure::new(SIZE, SIZE)
        .camera(camera)
        .light(Light::point(light_at.as_vec3()))
        .object(plane);
    let pixmap = render(&figure);
    let corner_color = |p: DVec3| {
        let l = (light_at - p).normalize();
        let v = (eye - p).normalize();
        let n = DVec3::Y;
        let r = 2.0 * n.dot(l) * n - l;
        d(MATERIAL.diffuse) * n.dot(l).max(0.0)
            + d(MATERIAL.specular) * r.dot(v).max(0.0).powf(MATERIAL.shininess as f64)
    };
    // plane(1): corners (x, z) = (-1, 1), (1, 1), (-1, -1), (1, -1); triangles 0 1 3 and 0 3 2.
    let corners = [
        dvec3(-1.0, 0.0, 1.0),
        dvec3(1.0, 0.0, 1.0),
        dvec3(-1.0, 0.0, -1.0),
        dvec3(1.0, 0.0, -1.0),
    ];
    let colors = corners.map(corner_color);
    let viewport = shadelab::camera::Viewport::new(&camera, Vec2::splat(SIZE));
    let view_inverse = viewport.view.inverse().as_dmat4();
    let mut differs_from_screen_linear = 0;
    for (x, y) in [(50, 60), (30, 75), (70, 45), (52, 88), (40, 52)] {
        let (origin, dir) = viewport.screen_ray(Vec2::new(x as f32 + 0.5, y as f32 + 0.5));
        let (o, dir) = (
            view_inverse.transform_point3(d(origin)),
            view_inverse.transform_vector3(d(dir)),
        );
        let p = o + dir * (-o.y / dir.y);
        let weights = |[a, b, c]: [usize; 3]| {
            let area = |p0: DVec3, p1: DVec3, p2: DVec3| (p1 - p0).cross(p2 - p0).y;
            let whole = area(corners[a], corners[b], corners[c]);
            [
                area(p, corners[b], corners[c]) / whole,
                area(corners[a], p, corners[c]) / whole,
                area(corners[a], corners[b], p) / whole,
            ]
        };
        let (triangle, w) = [[0, 1, 3], [0, 3, 2]]
            .into_iter()
            .map(|t| (t, weights(t)))
            .find(|(_, w)| w.iter().all(|&x| x >= -1e-9))
            .expect("the pixel sees the plane");
        let expected: DVec3 = (0..3).map(|k| colors[triangle[k]] * w[k]).sum();
        assert_within_one(pixel(&pixmap, x, y), expected, (x, y));
        // The same corners blended with screen-space weights give a visibly different colour.
        let screen = |q: DVec3| {
            viewport
                .eye_to_screen(viewport.view.transform_point3(q.as_vec3()))
                .0
                .as_dvec2()
        };
        let [s0, s1, s2] = triangle.map(|k| screen(corners[k]));
        let at = glam::dvec2(x as f64 + 0.5, y as f64 + 0.5);
        let whole = (s1 - s0).perp_dot(s2 - s0);
        let linear = [
            (s1 - at).perp_dot(s2 - at) / whole,
            (s2 - at).perp_dot(s0 - at) / whole,
            (s0 - at).perp_dot(s1 - at) / whole,
        ];
        let screen_linear: DVec3 = (0..3).map(|k| colors[triangle[k]] * linear[k]).sum();
        if (screen_linear - expected).abs().max_element() * 255.0 > 3.0 {
            differs_from_screen_linear += 1;
        }
    }
    assert!(
        differs_from_screen_linear >= 2,
        "the test can tell perspective-correct from screen-linear"
    );
}

#[test]
fn no_seams_inside_a_dense_uniform_mesh() {
    let uniform = Material {
        ambient: Vec3::splat(0.5),
        diffuse: Vec3::ZERO,
        specular: Vec3::ZERO,
        shininess: 1.0,
    };
    let camera = Camera {
        eye: vec3(0.3, 0.4, 5.0),
        ..Camera::default()
    };
    let figure = Figure::new(300.0, 300.0)
        .background(Some(shadelab::display::Color::BLACK))
        .camera(camera)
        .light(Light::ambient(Vec3::ONE))
        .object(
            Object::new(geometry::sphere(96, 192))
                .material(uniform)
                .shading(ShadingMode::Flat),
        );
    let pixmap = shadelab::backend::png::render(&figure.display_list(), 1.0).unwrap();
    let (w, h) = (pixmap.width(), pixmap.height());
    let covered = |x: u32, y: u32| pixel(&pixmap, x, y) != [0, 0, 0];
    let mut interior = 0;
    for y in 1..h - 1 {
        for x in 1..w - 1 {
            let all = (0..9).all(|k| covered(x + k % 3 - 1, y + k / 3 - 1));
            if all {
                interior += 1;
                assert_eq!(pixel(&pixmap, x, y), [128, 128, 128], "seam at {x},{y}");
            }
        }
    }
    assert!(
        interior > 30_000,
        "the sphere covers the middle of the image ({interior})"
    );
}

/// Möller–Trumbore: distance along the ray to the triangle, if hit.
fn ray_triangle(origin: DVec3, dir: DVec3, [a, b, c]: [DVec3; 3]) -> Option<(f64, f64)> {
    let (e1, e2) = (b - a, c - a);
    let p = dir.cross(e2);
    let det = e1.dot(p);
    if det.abs() < 1e-12 {
        return None;
    }
    let s = origin - a;
    let u = s.dot(p) / det;
    let q = s.cross(e1);
    let v = dir.dot(q) / det;
    let t = e2.dot(q) / det;
    let edge_margin = u.min(v).min(1.0 - u - v);
    (u >= 0.0 && v >= 0.0 && u + v <= 1.0 && t > 0.0).then_some((t, edge_margin))
}

#[test]
fn torus_self_occlusion_matches_a_ray_caster() {
    let tilt = Transform {
        rotate_deg: vec3(55.0, 0.0, 20.0),
        ..Transform::default()
    };
    let torus = geometry::torus(0.65, 0.3, 48, 24);
    let direction = vec3(-0.4, -0.5, -1.0);
    let material = Material {
        specular: Vec3::ZERO,
        ..MATERIAL
    };
    let figure = Figure::new(SIZE, SIZE)
        .camera(ortho_camera())
        .light(Light::directional(direction))
        .object(
            Object::new(torus.clone())
                .transform(tilt)
                .material(material)
                .shading(ShadingMode::Flat),
        );
    let pixmap = render(&figure);
    let m = tilt.matrix().as_dmat4();
    let world: Vec<DVec3> = torus
        .positions
        .iter()
        .map(|&p| m.transform_point3(d(p)))
        .collect();
    let l = -d(direction).normalize();
    let mut checked = 0;
    let mut background = 0;
    for y in (1..99).step_by(2) {
        for x in (1..99).step_by(2) {
            let cast = |offset: DVec3| {
                let origin = world_at(x, y) + dvec3(0.0, 0.0, 5.0) + offset;
                torus
                    .triangles
                    .iter()
                    .filter_map(|t| {
                        let corners = t.map(|i| world[i as usize]);
                        ray_triangle(origin, DVec3::NEG_Z, corners)
                            .map(|(dist, margin)| (dist, margin, corners))
                    })
                    .min_by(|a, b| a.0.total_cmp(&b.0))
            };
            let hit = cast(DVec3::ZERO);
            // One pixel is 0.02 world units. Only pixels whose neighbours (a pixel away)
            // see the same sheet of the surface are compared, which leaves out
            // anti-aliased silhouettes and the edges where the tube hides itself.
            let neighbours: Vec<_> = [
                dvec3(0.02, 0.0, 0.0),
                dvec3(-0.02, 0.0, 0.0),
                dvec3(0.0, 0.02, 0.0),
                dvec3(0.0, -0.02, 0.0),
            ]
            .into_iter()
            .map(cast)
            .collect();
            match hit {
                None if neighbours.iter().any(Option::is_some) => {}
                None => {
                    background += 1;
                    assert_eq!(
                        pixel(&pixmap, x, y),
                        [255, 255, 255],
                        "background at {x},{y}"
                    );
                }
                Some((depth, margin, [a, b, c]))
                    if margin > 0.02
                        && neighbours
                            .iter()
                            .all(|n| n.is_some_and(|n| (n.0 - depth).abs() < 0.05)) =>
                {
                    let n = (b - a).cross(c - a).normalize();
                    let expected = d(material.diffuse) * n.dot(l).max(0.0);
                    let got = pixel(&pixmap, x, y);
                    let e = [
                        to_byte(expected.x),
                        to_byte(expected.y),
                        to_byte(expected.z),
                    ];
                    // Faces are quads lit at their centroid with their averaged normal, so
                    // allow a few levels between the two triangles' planes.
                    for k in 0..3 {
                        assert!(got[k].abs_diff(e[k]) <= 3, "{x},{y}: {got:?} vs {e:?}");
                    }
                    checked += 1;
                }
                Some(_) => {}
            }
        }
    }
    assert!(
        checked > 600 && background > 300,
        "checked {checked}, background {background}"
    );
}

#[test]
fn normal_matrix_keeps_normals_perpendicular_under_non_uniform_scale() {
    let transform = Transform {
        scale: vec3(2.0, 0.5, 1.0),
        rotate_deg: vec3(10.0, 30.0, 0.0),
        ..Transform::default()
    };
    let m = transform.matrix();
    let normal_m = geometry::normal_matrix(m).expect("invertible");
    let sphere = geometry::sphere(8, 16);
    for t in &sphere.triangles {
        for k in 0..3 {
            let (i, j) = (t[k] as usize, t[(k + 1) % 3] as usize);
            let tangent = m.transform_vector3(sphere.positions[j] - sphere.positions[i]);
            let n = normal_m * ((sphere.normals[i] + sphere.normals[j]) * 0.5);
            let cos_right = n.normalize().dot(tangent.normalize()).abs();
            // Chords of the tessellated sphere are not exactly tangent; the error is small
            // for the normal matrix and large for M itself on the stretched axis.
            assert!(
                cos_right < 0.2,
                "(M⁻¹)ᵀ·n is perpendicular to the surface: {cos_right}"
            );
        }
    }
    // Analytic check on the ellipsoid x²/4 + y²/0.25 + z² = 1 (no rotation): the normal
    // at the image of a unit-sphere point p is the gradient (x/4, y/0.25, z).
    let stretch = Transform {
        scale: vec3(2.0, 0.5, 1.0),
        ..Transform::default()
    }
    .matrix();
    let nm = geometry::normal_matrix(stretch).unwrap();
    let p = vec3(0.6, 0.0, 0.8);
    let q = stretch.transform_point3(p);
    let gradient = vec3(q.x / 4.0, q.y / 0.25, q.z).normalize();
    assert!((nm * p).normalize().dot(gradient) > 0.99999);
    assert!(
        stretch.transform_vector3(p).normalize().dot(gradient) < 0.95,
        "M·n is wrong"
    );
    assert!(
        geometry::normal_matrix(
            Transform {
                scale: vec3(1.0, 0.0, 1.0),
                ..Transform::default()
            }
            .matrix()
        )
        .is_none()
    );
}

#[test]
fn faces_cut_by_the_near_plane_are_clipped_not_dropped() {
    // A floor far larger than the view: many of its triangles reach behind the camera and
    // are clipped in clip space, then re-triangulated. With a diffuse-only material and a
    // directional light every visible floor pixel has the same colour, right down to the
    // bottom rows, which only clipped triangles cover.
    let matte = Material {
        ambient: Vec3::ZERO,
        diffuse: vec3(0.8, 0.6, 0.4),
        specular: Vec3::ZERO,
        shininess: 1.0,
    };
    let floor = Object::new(geometry::plane(6))
        .transform(Transform {
            scale: vec3(100.0, 1.0, 100.0),
            ..Transform::default()
        })
        .material(matte);
    let camera = Camera {
        eye: vec3(0.0, 1.0, 0.0),
        target: vec3(0.0, 0.0, -3.0),
        near: 0.5,
        ..Camera::default()
    };
    let figure = Figure::new(SIZE, SIZE)
        .camera(camera)
        .light(Light::directional(vec3(0.0, -1.0, 0.0)))
        .object(floor);
    let pixmap = render(&figure);
    let expected = [204, 153, 102];
    for x in (2..98).step_by(5) {
        for y in [60, 80, 99] {
            assert_eq!(pixel(&pixmap, x, y), expected, "floor pixel {x},{y}");
        }
    }
}

/// Where one part of the surface passes in front of another, the edge is anti-aliased like
/// the outer silhouette: a red disc in front of a larger blue one (ambient only, so each
/// is one uniform colour) gives pure red and pure blue pixels away from the red disc's
/// rim, and along it pixels that mix the two in proportion (red + blue = 255, no green).
#[test]
fn occlusion_edges_inside_the_silhouette_are_anti_aliased() {
    let disc = |colour: Vec3, radius: f32, z: f32| {
        Object::new(geometry::sphere(48, 96))
            .material(Material {
                ambient: colour,
                diffuse: Vec3::ZERO,
                specular: Vec3::ZERO,
                shininess: 1.0,
            })
            .shading(ShadingMode::Flat)
            .transform(Transform {
                translate: vec3(0.0, 0.0, z),
                scale: Vec3::splat(radius),
                ..Transform::default()
            })
    };
    let figure = Figure::new(SIZE, SIZE)
        .camera(ortho_camera())
        .light(Light::ambient(Vec3::ONE))
        .object(disc(vec3(0.0, 0.0, 1.0), 0.9, 0.0))
        .object(disc(vec3(1.0, 0.0, 0.0), 0.45, 1.0));
    let pixmap = render(&figure);
    let mut blends = 0;
    for y in 0..100 {
        for x in 0..100 {
            let p = world_at(x, y);
            let r = (p.x * p.x + p.y * p.y).sqrt();
            let [red, green, blue] = pixel(&pixmap, x, y);
            if r > 0.85 {
                continue; // the outer silhouette and the background
            }
            assert_eq!(green, 0, "{x},{y}");
            if (r - 0.45).abs() > 0.03 {
                let pure = if r < 0.45 { [255, 0, 0] } else { [0, 0, 255] };
                assert_eq!([red, green, blue], pure, "{x},{y} at r = {r:.3}");
            } else {
                assert!(
                    (i32::from(red) + i32::from(blue) - 255).abs() <= 2,
                    "{x},{y}: {red} + {blue}"
                );
                if red > 16 && blue > 16 {
                    blends += 1;
                }
            }
        }
    }
    // The rim is about 2π · 22.5 ≈ 141 pixels long; without anti-aliasing none blends.
    assert!(blends > 50, "{blends} blended pixels along the rim");
}

/// Runs jobs one after the other, last first, as if on `threads` threads; remembers the
/// most jobs one call asked for.
struct Backwards {
    threads: usize,
    most: std::sync::atomic::AtomicUsize,
}

impl shadelab::workers::Workers for Backwards {
    fn threads(&self) -> usize {
        self.threads
    }

    fn run(&self, count: usize, job: &(dyn Fn(usize) + Sync)) {
        self.most
            .fetch_max(count, std::sync::atomic::Ordering::Relaxed);
        (0..count).rev().for_each(job);
    }
}

#[test]
fn lowering_in_jobs_builds_the_same_surface_however_the_jobs_run() {
    // A large Gouraud floor reaching behind the camera (clipped triangles, whose added
    // vertices every job numbers on its own), a dense flat sphere and a Phong one.
    let floor = Object::new(geometry::plane(80))
        .transform(Transform {
            scale: vec3(60.0, 1.0, 60.0),
            ..Transform::default()
        })
        .shading(ShadingMode::Gouraud);
    let sphere = |x: f32, shading| {
        Object::new(geometry::sphere(100, 200))
            .transform(Transform {
                translate: vec3(x, 1.0, -4.0),
                ..Transform::default()
            })
            .shading(shading)
            .material(Material::preset("gold").expect("gold"))
    };
    let camera = Camera {
        eye: vec3(0.0, 1.5, 0.0),
        target: vec3(0.0, 0.5, -4.0),
        near: 0.5,
        ..Camera::default()
    };
    let figure = Figure::new(400.0, 300.0)
        .camera(camera)
        .light(Light::ambient(vec3(0.1, 0.1, 0.1)))
        .light(Light::point(vec3(2.0, 4.0, 1.0)))
        .object(floor)
        .object(sphere(-1.2, ShadingMode::Flat))
        .object(sphere(1.2, ShadingMode::Phong));
    let viewport = shadelab::camera::Viewport::new(&figure.camera, figure.size);
    let alone = shadelab::shading::build_surface(&figure, &viewport);
    let objects: Vec<u32> = alone.triangles.iter().map(|t| t.object).collect();
    for k in 0..3 {
        assert!(objects.contains(&k), "object {k} is drawn");
    }
    let mesh_vertices = 81 * 81 + 2 * 101 * 201;
    assert!(
        alone.vertices.len() > mesh_vertices,
        "the floor's clipped triangles add vertices"
    );
    for threads in [2, 3, 8] {
        let workers = Backwards {
            threads,
            most: 0.into(),
        };
        let split = shadelab::shading::build_surface_with(&figure, &viewport, &workers);
        assert!(workers.most.into_inner() > 1, "the work was split");
        assert!(split == alone, "{threads} threads");
    }
    let threads = shadelab::backend::png::Threads(2);
    assert!(shadelab::shading::build_surface_with(&figure, &viewport, &threads) == alone);
    assert!(shadelab::shading::lower_with(&figure, &threads) == figure.lower());
    let in_frame = shadelab::backend::png::run_frame(2, || {
        shadelab::shading::build_surface_with(&figure, &viewport, &threads)
    });
    assert!(in_frame == alone, "lowered on a frame's pool");
}

#[test]
fn a_perspective_surface_says_how_eye_positions_follow_from_the_screen() {
    // A floor reaching behind the camera (its clipped triangles add vertices) and a sphere.
    let floor = Object::new(geometry::plane(20)).transform(Transform {
        scale: vec3(30.0, 1.0, 30.0),
        ..Transform::default()
    });
    let sphere = Object::new(geometry::sphere(16, 32)).transform(Transform {
        translate: vec3(0.8, 1.0, -4.0),
        ..Transform::default()
    });
    let camera = Camera {
        eye: vec3(0.0, 1.5, 0.0),
        target: vec3(0.3, 0.5, -4.0),
        near: 0.5,
        ..Camera::default()
    };
    let figure = Figure::new(400.0, 300.0)
        .camera(camera)
        .light(Light::point(vec3(2.0, 4.0, 1.0)))
        .object(floor)
        .object(sphere);
    let viewport = shadelab::camera::Viewport::new(&figure.camera, figure.size);
    let mut surface = shadelab::shading::build_surface(&figure, &viewport);
    let check = |surface: &shadelab::display::Surface| {
        let e = surface.eye_from_screen.expect("a perspective camera");
        let mut drawn = 0;
        for t in &surface.triangles {
            for &i in &t.vertices {
                let v = &surface.vertices[i as usize];
                let over_w = (v.screen * e.scale + e.offset).extend(-1.0);
                let p = over_w / v.inv_w;
                let error = (p - v.eye_position).length();
                assert!(
                    error <= 1e-4 * v.eye_position.length().max(1.0),
                    "vertex {i}: {p} from the screen, {} lowered",
                    v.eye_position
                );
                drawn += 1;
            }
        }
        assert!(drawn > 1000);
    };
    check(&surface);
    // Panels move surfaces on the canvas; the mapping moves with them.
    surface.translate(Vec2::new(130.0, -45.0));
    check(&surface);
    let flat = Figure::new(400.0, 300.0)
        .camera(ortho_camera())
        .object(Object::new(geometry::sphere(8, 16)));
    let viewport = shadelab::camera::Viewport::new(&flat.camera, flat.size);
    assert!(
        shadelab::shading::build_surface(&flat, &viewport)
            .eye_from_screen
            .is_none(),
        "no such mapping under an orthographic camera"
    );
}

#[test]
fn lowered_flat_faces_and_gouraud_vertices_are_lit_by_the_model() {
    // Lowering lights flat faces and Gouraud vertices eight at a time; each colour must be
    // the model's (`Surface::shade_point`, the scalar reference) at that face's centroid
    // and normal or that vertex, within 1/255, for every light type and formula.
    use shadelab::lighting::{Illumination, Reflection, SurfacePoint};
    let lights = [
        Light::ambient(vec3(0.1, 0.1, 0.1)),
        Light::point(vec3(2.0, 3.0, 2.0)).with_attenuation(1.0, 0.1, 0.05),
        Light::spot(vec3(-1.5, 2.0, 1.5), vec3(0.5, -0.6, -0.4), 8.0, 35.0),
        Light::directional(vec3(-0.3, -0.5, -1.0)),
    ];
    let illuminations = [
        Illumination::Phong(Reflection::Phong),
        Illumination::Phong(Reflection::BlinnPhong),
        Illumination::ToonBands { levels: 4 },
    ];
    for projection in [
        Projection::Perspective { fov_y_deg: 40.0 },
        Projection::Orthographic { height: 3.0 },
    ] {
        for illumination in illuminations {
            let sphere = |x: f32, shading| {
                Object::new(geometry::sphere(13, 22))
                    .transform(Transform {
                        translate: vec3(x, 0.0, 0.0),
                        ..Transform::default()
                    })
                    .shading(shading)
                    .illumination(illumination)
                    .material(Material::preset("copper").expect("copper"))
            };
            let camera = Camera {
                eye: vec3(0.0, 1.0, 5.0),
                projection,
                ..Camera::default()
            };
            let mut figure = Figure::new(300.0, 200.0)
                .camera(camera)
                .object(sphere(-1.1, ShadingMode::Flat))
                .object(sphere(1.1, ShadingMode::Gouraud));
            for light in &lights {
                figure = figure.light(*light);
            }
            let viewport = shadelab::camera::Viewport::new(&figure.camera, figure.size);
            let surface = shadelab::shading::build_surface(&figure, &viewport);
            let near = |got: Vec3, point: SurfacePoint, object: usize| {
                let expected = surface.shade_point(&surface.objects[object], &point);
                let error = (got - expected).abs().max_element();
                assert!(
                    error <= 1.0 / 255.0,
                    "{got} against {expected} ({illumination:?})"
                );
            };
            let (mut faces, mut vertices) = (0, 0);
            for t in &surface.triangles {
                let point = |position, normal| SurfacePoint {
                    position,
                    normal,
                    to_viewer: surface.to_viewer(position),
                };
                if t.object == 0 {
                    near(t.face_color, point(t.face_centroid, t.face_normal), 0);
                    faces += 1;
                } else {
                    for v in t.vertices.map(|i| surface.vertices[i as usize]) {
                        near(v.color, point(v.eye_position, v.eye_normal), 1);
                        vertices += 1;
                    }
                }
            }
            assert!(
                faces > 100 && vertices > 300,
                "{faces} faces, {vertices} vertices"
            );
        }
    }
}

#[test]
fn a_sheet_lowered_panel_by_panel_in_jobs_is_the_sheet_lowered_on_one_thread() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("diagrams/phong-light-and-shininess.toml");
    let sheet = shadelab::diagram::load_sheet(&path).expect("the bundled sheet loads");
    assert!(sheet.panels.len() > 2, "{} panels", sheet.panels.len());
    let workers = Backwards {
        threads: 2,
        most: 0.into(),
    };
    let (list, probes) = sheet.lower_with(&workers);
    assert_eq!(
        workers.most.into_inner(),
        sheet.panels.len(),
        "one job per panel"
    );
    let (alone, alone_probes) = sheet.lower();
    assert!(list == alone, "the display lists differ");
    assert!(probes == alone_probes, "the probe readouts differ");
    let threads = shadelab::backend::png::Threads(2);
    let in_frame = shadelab::backend::png::run_frame(2, || sheet.lower_with(&threads).0);
    assert!(in_frame == alone, "lowered on a frame's pool");
}

#[test]
fn overlays_kept_for_the_same_geometry_are_those_found_again() {
    use shadelab::shading::{OverlayCache, lower_cached};
    use shadelab::workers::OneThread;
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("diagrams/toon-outlines.toml");
    let sheet = shadelab::diagram::load_sheet(&path).expect("the bundled diagram loads");
    let figure = sheet.panels[0].figure.clone();
    let mut cache = OverlayCache::default();
    assert!(!cache.holds(&figure));
    let first = lower_cached(&figure, &OneThread, &mut cache);
    assert!(first == figure.lower(), "lowered with an empty cache");
    assert!(cache.holds(&figure));
    // Another light direction: the edges are kept, and the frame is the one lowered afresh.
    let mut lit = figure.clone();
    lit.lights[1] = Light::directional(vec3(-0.4, -1.0, -0.5));
    assert!(cache.holds(&lit), "a light is not geometry");
    let reused = lower_cached(&lit, &OneThread, &mut cache);
    assert!(reused == lit.lower(), "lowered with the edges kept");
    assert!(
        reused.display_list != first.display_list,
        "the light changes the shading"
    );
    // Another camera: the edges are found again.
    let mut turned = lit.clone();
    turned.camera.eye += vec3(0.4, 0.0, 0.0);
    assert!(!cache.holds(&turned), "the camera is geometry");
    let found = lower_cached(&turned, &OneThread, &mut cache);
    assert!(
        found == turned.lower(),
        "lowered after the camera moved, the topology kept"
    );
    assert!(cache.holds(&turned));
    assert_eq!(cache.kept_topologies(), 1);
    // Another mesh with the same shape is another mesh.
    let mut remeshed = turned.clone();
    remeshed.objects[0].mesh = std::sync::Arc::new((*turned.objects[0].mesh).clone());
    assert!(!cache.holds(&remeshed), "meshes are compared by identity");
    let again = lower_cached(&remeshed, &OneThread, &mut cache);
    assert!(again == remeshed.lower(), "lowered with another mesh");
    assert_eq!(
        cache.kept_topologies(),
        1,
        "the old mesh's topology is dropped"
    );
}
