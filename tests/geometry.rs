//! Meshes: the generated primitives, the teapot and OBJ files, checked for unit normals,
//! outward winding, closedness and the polygon and normal computations of the OBJ loader.

use std::collections::HashMap;
use std::f32::consts::PI;

use glam::{Quat, Vec3};
use shadelab::geometry::{self, Mesh, NormalWeighting};
use shadelab::obj::parse_obj;

/// The cross product of each triangle's edges: its normal times twice its area.
fn area_vectors(mesh: &Mesh) -> impl Iterator<Item = ([u32; 3], Vec3)> + '_ {
    mesh.triangles.iter().map(|&t| {
        let [a, b, c] = t.map(|i| mesh.positions[i as usize]);
        (t, (b - a).cross(c - a))
    })
}

/// Normals unit and finite; every non-degenerate triangle winds counter-clockwise about
/// the normals of its three vertices.
fn assert_normals_agree(name: &str, mesh: &Mesh) {
    for (i, n) in mesh.normals.iter().enumerate() {
        assert!(
            n.is_finite() && (n.length() - 1.0).abs() < 1e-5,
            "{name}: normal {i} = {n}"
        );
    }
    for (t, cross) in area_vectors(mesh) {
        if cross.length() < 1e-9 {
            continue;
        }
        for &i in &t {
            assert!(
                cross.normalize().dot(mesh.normals[i as usize]) > 0.0,
                "{name}: triangle {t:?} winds against the normal of vertex {i}"
            );
        }
    }
}

/// Σ centroid · (2·area·n) over all triangles, which is 6 × the enclosed volume for a
/// closed mesh whose triangles face outwards.
fn six_volumes(mesh: &Mesh) -> f32 {
    area_vectors(mesh)
        .map(|(t, cross)| {
            let c = t.map(|i| mesh.positions[i as usize]);
            ((c[0] + c[1] + c[2]) / 3.0).dot(cross)
        })
        .sum()
}

/// How many triangles use each edge, after welding vertices closer than 1e-5.
fn edge_uses(mesh: &Mesh) -> HashMap<(usize, usize), usize> {
    let mut welded: Vec<Vec3> = Vec::new();
    let ids: Vec<usize> = mesh
        .positions
        .iter()
        .map(|p| {
            welded
                .iter()
                .position(|q| q.distance(*p) < 1e-5)
                .unwrap_or_else(|| {
                    welded.push(*p);
                    welded.len() - 1
                })
        })
        .collect();
    let mut uses = HashMap::new();
    for t in &mesh.triangles {
        for k in 0..3 {
            let (a, b) = (ids[t[k] as usize], ids[t[(k + 1) % 3] as usize]);
            if a != b {
                *uses.entry((a.min(b), a.max(b))).or_insert(0) += 1;
            }
        }
    }
    uses
}

fn assert_closed(name: &str, mesh: &Mesh) {
    let uses = edge_uses(mesh);
    let bad: Vec<_> = uses.iter().filter(|&(_, &n)| n != 2).collect();
    assert!(
        bad.is_empty(),
        "{name}: edges not shared by two triangles: {bad:?}"
    );
}

#[test]
fn closed_primitives_are_outward_watertight_and_enclose_their_volume() {
    let (major, minor) = (0.7, 0.3);
    let cases: [(&str, Mesh, f32, f32); 5] = [
        ("sphere", geometry::sphere(16, 32), 4.0 / 3.0 * PI, 0.03),
        ("icosphere", geometry::icosphere(3), 4.0 / 3.0 * PI, 0.02),
        ("cube", geometry::cube(), 1.0, 1e-5),
        (
            "torus",
            geometry::torus(major, minor, 48, 24),
            2.0 * PI * PI * major * minor * minor,
            0.02,
        ),
        ("cylinder", geometry::cylinder(48), 2.0 * PI, 0.01),
    ];
    for (name, mut mesh, volume, tolerance) in cases {
        assert_eq!(mesh.validate(), Ok(()), "{name}");
        assert_normals_agree(name, &mesh);
        assert_closed(name, &mesh);
        let measured = six_volumes(&mesh) / 6.0;
        assert!(
            (measured / volume - 1.0).abs() < tolerance,
            "{name}: volume {measured}, expected {volume}"
        );
        let radius = mesh
            .positions
            .iter()
            .map(|p| p.length())
            .fold(0.0, f32::max);
        assert!(radius <= 2f32.sqrt() + 1e-5, "{name}: radius {radius}");
    }
}

#[test]
fn sphere_normals_are_the_positions() {
    for (name, mesh) in [
        ("sphere", geometry::sphere(8, 16)),
        ("icosphere", geometry::icosphere(2)),
    ] {
        for (p, n) in mesh.positions.iter().zip(&mesh.normals) {
            assert!(
                p.distance(*n) < 1e-6 && (p.length() - 1.0).abs() < 1e-6,
                "{name}"
            );
        }
    }
}

#[test]
fn torus_and_cylinder_normals_point_away_from_their_core() {
    let torus = geometry::torus(0.7, 0.3, 24, 12);
    for (p, n) in torus.positions.iter().zip(&torus.normals) {
        let ring = Vec3::new(p.x, 0.0, p.z).normalize() * 0.7;
        assert!((*p - ring).normalize().distance(*n) < 1e-5);
    }
    let cylinder = geometry::cylinder(12);
    for (p, n) in cylinder.positions.iter().zip(&cylinder.normals) {
        let axis = Vec3::new(0.0, p.y, 0.0);
        assert!((*p - axis).dot(*n) > 0.0 || (p.y.abs() == 1.0 && n.y == p.y));
    }
}

#[test]
fn plane_faces_up_with_an_open_border() {
    let n = 5;
    let mesh = geometry::plane(n);
    assert_normals_agree("plane", &mesh);
    assert!(mesh.normals.iter().all(|&v| v == Vec3::Y));
    assert_eq!(mesh.triangles.len() as u32, 2 * n * n);
    let uses = edge_uses(&mesh);
    let border = uses.values().filter(|&&u| u == 1).count() as u32;
    assert_eq!(border, 4 * n);
    assert!(uses.values().all(|&u| u <= 2));
    let area: f32 = area_vectors(&mesh).map(|(_, c)| c.length() / 2.0).sum();
    assert!((area - 4.0).abs() < 1e-5);
}

#[test]
fn cube_faces_are_quads_of_one_face_each() {
    let mesh = geometry::cube();
    assert_eq!(mesh.positions.len(), 24);
    assert_eq!(mesh.triangles.len(), 12);
    assert_eq!(mesh.face_count(), 6);
}

#[test]
fn teapot_is_oriented_and_has_unit_normals() {
    let mut mesh = geometry::teapot(6);
    assert_eq!(mesh.validate(), Ok(()));
    assert_normals_agree("teapot", &mesh);
    assert!(six_volumes(&mesh) > 0.0);
}

/// A polygon in a tilted plane: `points` in the xy plane, rotated and moved.
fn tilted(points: &[[f32; 2]]) -> (Vec<Vec3>, Vec3) {
    let rotation = Quat::from_euler(glam::EulerRot::XYZ, 0.4, -0.7, 0.2);
    let placed = points
        .iter()
        .map(|&[x, y]| rotation * Vec3::new(x, y, 0.0) + Vec3::new(0.3, -1.0, 2.0))
        .collect();
    (placed, rotation * Vec3::Z)
}

fn obj_of_polygon(points: &[Vec3]) -> String {
    let mut source: String = points
        .iter()
        .map(|p| format!("v {} {} {}\n", p.x, p.y, p.z))
        .collect();
    source.push('f');
    for i in 1..=points.len() {
        source.push_str(&format!(" {i}"));
    }
    source.push('\n');
    source
}

#[test]
fn polygons_become_one_face_of_n_minus_2_triangles_with_the_same_area() {
    let pentagon: Vec<[f32; 2]> = (0..5)
        .map(|k| {
            let a = 2.0 * PI * k as f32 / 5.0;
            [a.cos(), a.sin()]
        })
        .collect();
    let cases: [(&str, Vec<[f32; 2]>, f32); 3] = [
        (
            "quad",
            vec![[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]],
            2.0,
        ),
        ("pentagon", pentagon, 2.5 * (0.4 * PI).sin()),
        (
            "L-shaped hexagon",
            vec![
                [0.0, 0.0],
                [2.0, 0.0],
                [2.0, 1.0],
                [1.0, 1.0],
                [1.0, 2.0],
                [0.0, 2.0],
            ],
            3.0,
        ),
    ];
    for (name, points, area) in cases {
        let (points, normal) = tilted(&points);
        let mesh = parse_obj(&obj_of_polygon(&points), NormalWeighting::Area).unwrap();
        assert_eq!(mesh.triangles.len(), points.len() - 2, "{name}");
        assert_eq!(mesh.face_count(), 1, "{name}");
        let mut total = 0.0;
        for (_, cross) in area_vectors(&mesh) {
            // Every triangle keeps the polygon's counter-clockwise winding.
            assert!(cross.normalize().dot(normal) > 0.999, "{name}");
            total += cross.length() / 2.0;
        }
        assert!(
            (total - area).abs() < 1e-5,
            "{name}: area {total}, expected {area}"
        );
        for n in &mesh.normals {
            assert!(n.distance(normal) < 1e-5, "{name}: normal {n}");
        }
    }
}

/// A box from −size/2 to size/2 with 8 shared vertices and 6 quads, no normals.
fn box_obj(size: Vec3) -> String {
    let mut source = String::new();
    for k in 0..8 {
        let s = Vec3::new(
            if k & 1 == 0 { -0.5 } else { 0.5 },
            if k & 2 == 0 { -0.5 } else { 0.5 },
            if k & 4 == 0 { -0.5 } else { 0.5 },
        ) * size;
        source.push_str(&format!("v {} {} {}\n", s.x, s.y, s.z));
    }
    // Counter-clockwise seen from outside; vertex k + 1 has bits (x, y, z) of k.
    source.push_str("f 1 3 4 2\nf 5 6 8 7\nf 1 2 6 5\nf 3 7 8 4\nf 1 5 7 3\nf 2 4 8 6\n");
    source
}

#[test]
fn computed_normals_of_a_cube_point_along_the_diagonals() {
    let source = box_obj(Vec3::ONE);
    for weighting in [NormalWeighting::Area, NormalWeighting::Angle] {
        let mesh = parse_obj(&source, weighting).unwrap();
        assert_eq!(mesh.positions.len(), 8);
        assert_eq!(mesh.triangles.len(), 12);
        assert_eq!(mesh.face_count(), 6);
        for (p, n) in mesh.positions.iter().zip(&mesh.normals) {
            assert!(
                (*p * 2.0 / 3f32.sqrt()).distance(*n) < 1e-6,
                "{weighting:?}: {p} {n}"
            );
        }
        assert!((six_volumes(&mesh) - 6.0).abs() < 1e-5);
        assert_normals_agree("cube.obj", &mesh);
    }
}

#[test]
fn area_and_angle_weighting_differ_on_a_long_box() {
    let source = box_obj(Vec3::new(2.0, 1.0, 1.0));
    let corner = Vec3::new(1.0, 0.5, 0.5);
    let normal_at = |weighting| {
        let mesh = parse_obj(&source, weighting).unwrap();
        let i = mesh.positions.iter().position(|&p| p == corner).unwrap();
        mesh.normals[i]
    };
    // Area: the ±x faces have area 1, the others 2. Angle: every corner angle is 90°.
    let area = normal_at(NormalWeighting::Area);
    let angle = normal_at(NormalWeighting::Angle);
    assert!(
        area.distance(Vec3::new(1.0, 2.0, 2.0) / 3.0) < 1e-6,
        "{area}"
    );
    assert!(angle.distance(Vec3::ONE / 3f32.sqrt()) < 1e-6, "{angle}");
}

#[test]
fn normals_average_across_groups() {
    // Two triangles in different groups sharing an edge, folded by 90°.
    let source = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\ng a\nf 1 2 3\ng b\nf 1 4 2\n";
    let mesh = parse_obj(source, NormalWeighting::Angle).unwrap();
    let shared = Vec3::new(1.0, 0.0, 0.0);
    let expected = Vec3::new(0.0, 1.0, 1.0).normalize();
    let at_shared: Vec<Vec3> = mesh
        .positions
        .iter()
        .zip(&mesh.normals)
        .filter(|&(p, _)| *p == shared)
        .map(|(_, n)| *n)
        .collect();
    // One vertex per group, both with the normal of the welded vertex.
    assert_eq!(at_shared.len(), 2);
    for n in at_shared {
        assert!(n.distance(expected) < 1e-6, "{n}");
    }
}

#[test]
fn the_bundled_soccer_ball_loads_as_pentagons_and_hexagons() {
    let source = include_str!("../diagrams/models/soccer_ball.obj");
    let mut mesh = parse_obj(source, NormalWeighting::Area).unwrap();
    assert_eq!(mesh.validate(), Ok(()));
    assert_eq!(mesh.positions.len(), 60);
    assert_eq!(mesh.face_count(), 32);
    // 12 pentagons of 3 triangles and 20 hexagons of 4.
    assert_eq!(mesh.triangles.len(), 12 * 3 + 20 * 4);
    assert_closed("soccer ball", &mesh);
    assert_normals_agree("soccer ball", &mesh);
    // The symmetry maps every vertex to every other, so each normal makes the same small
    // angle with its position (not zero: the bigger hexagons pull it their way).
    let tilt = mesh.normals[0].dot(mesh.positions[0]);
    assert!(tilt > 0.99 && tilt < 0.9999, "{tilt}");
    for (p, n) in mesh.positions.iter().zip(&mesh.normals) {
        assert!((p.length() - 1.0).abs() < 1e-5 && (p.dot(*n) - tilt).abs() < 1e-5);
    }
    // Volume of the truncated icosahedron of edge a: (125 + 43√5)/4 · a³, here with
    // a = 2 / √(9φ + 10).
    let phi = (1.0 + 5f32.sqrt()) / 2.0;
    let a = 2.0 / (9.0 * phi + 10.0).sqrt();
    let volume = (125.0 + 43.0 * 5f32.sqrt()) / 4.0 * a * a * a;
    assert!((six_volumes(&mesh) / 6.0 - volume).abs() < 1e-4);
}

#[test]
fn sphere_faces_are_its_grid_cells_in_order() {
    let (stacks, slices) = (5, 7);
    let mesh = geometry::sphere(stacks, slices);
    assert_eq!(mesh.face_count(), stacks * slices);
    // Cells are visited row by row; the pole rows have one triangle per cell, the others two.
    let mut expected = Vec::new();
    for i in 0..stacks {
        for j in 0..slices {
            let triangles = if i == 0 || i == stacks - 1 { 1 } else { 2 };
            expected.extend(std::iter::repeat_n(i * slices + j, triangles));
        }
    }
    assert_eq!(mesh.triangle_faces, expected);
}
