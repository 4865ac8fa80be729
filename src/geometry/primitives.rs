//! Generated meshes: the shapes a lighting lecture draws.
//!
//! Every generator returns a closed (or, for [`plane`], one-sided) mesh centred on the
//! origin with unit-length normals; sizes are chosen so each fits in a unit-radius ball
//! unless stated otherwise.

use std::f32::consts::{PI, TAU};

use glam::{Vec3, vec3};

use super::Mesh;
use crate::math;

/// A UV sphere of radius 1: `stacks` bands from pole to pole, `slices` around the axis
/// (y up). Each band cell is one face, so flat shading shows the classic quads.
pub fn sphere(stacks: u32, slices: u32) -> Mesh {
    let (stacks, slices) = (stacks.max(2), slices.max(3));
    let (rings, meridians) = (stacks as usize + 1, slices as usize + 1);
    let mut mesh = Mesh::with_capacity(rings * meridians, 2 * (rings - 2) * (meridians - 1));
    // Each ring's and each meridian's sine and cosine, computed once.
    let azimuths: Vec<(f32, f32)> = (0..=slices)
        .map(|j| {
            let azimuth = TAU * j as f32 / slices as f32;
            (math::sin(azimuth), math::cos(azimuth))
        })
        .collect();
    // Whole rings and rows at a time through `extend`, whose lengths are known, rather
    // than a push per vertex and triangle: a 200 k-triangle sphere is generated in every
    // frame of a benchmark, on one thread.
    for i in 0..=stacks {
        let polar = PI * i as f32 / stacks as f32;
        let (sin_polar, cos_polar) = (math::sin(polar), math::cos(polar));
        mesh.positions
            .extend(azimuths.iter().map(|&(sin_azimuth, cos_azimuth)| {
                vec3(sin_polar * sin_azimuth, cos_polar, sin_polar * cos_azimuth)
            }));
    }
    mesh.normals.extend_from_slice(&mesh.positions);
    // Each band cell is face `i·slices + j`; the cells of the first and last bands meet
    // at a pole and keep one triangle each.
    let row = slices + 1;
    for i in 0..stacks {
        let cells = (0..slices).map(|j| (i * slices + j, i * row + j, (i + 1) * row + j));
        if i != 0 && i != stacks - 1 {
            mesh.triangles.extend(
                cells
                    .clone()
                    .flat_map(|(_, a, b)| [[a, b, a + 1], [b, b + 1, a + 1]]),
            );
            mesh.triangle_faces
                .extend(cells.flat_map(|(face, ..)| [face, face]));
        } else {
            let top = i == 0;
            mesh.triangles.extend(cells.clone().map(|(_, a, b)| {
                if top {
                    [b, b + 1, a + 1]
                } else {
                    [a, b, a + 1]
                }
            }));
            mesh.triangle_faces.extend(cells.map(|(face, ..)| face));
        }
    }
    mesh
}

/// An icosahedron subdivided `subdivisions` times and pushed onto the unit sphere: nearly
/// equal triangles, no poles. Each triangle is its own face.
pub fn icosphere(subdivisions: u32) -> Mesh {
    let t = (1.0 + 5.0_f32.sqrt()) / 2.0;
    #[rustfmt::skip]
    let corners = [
        [-1.0, t, 0.0], [1.0, t, 0.0], [-1.0, -t, 0.0], [1.0, -t, 0.0],
        [0.0, -1.0, t], [0.0, 1.0, t], [0.0, -1.0, -t], [0.0, 1.0, -t],
        [t, 0.0, -1.0], [t, 0.0, 1.0], [-t, 0.0, -1.0], [-t, 0.0, 1.0],
    ];
    let mut points: Vec<Vec3> = corners
        .into_iter()
        .map(|p| Vec3::from(p).normalize())
        .collect();
    #[rustfmt::skip]
    let mut triangles: Vec<[u32; 3]> = vec![
        [0, 11, 5], [0, 5, 1], [0, 1, 7], [0, 7, 10], [0, 10, 11], [1, 5, 9], [5, 11, 4],
        [11, 10, 2], [10, 7, 6], [7, 1, 8], [3, 9, 4], [3, 4, 2], [3, 2, 6], [3, 6, 8],
        [3, 8, 9], [4, 9, 5], [2, 4, 11], [6, 2, 10], [8, 6, 7], [9, 8, 1],
    ];
    for _ in 0..subdivisions.min(7) {
        let mut midpoints = std::collections::HashMap::new();
        let mut midpoint = |a: u32, b: u32, points: &mut Vec<Vec3>| {
            *midpoints.entry((a.min(b), a.max(b))).or_insert_with(|| {
                points.push(((points[a as usize] + points[b as usize]) * 0.5).normalize());
                (points.len() - 1) as u32
            })
        };
        triangles = triangles
            .iter()
            .flat_map(|&[a, b, c]| {
                let ab = midpoint(a, b, &mut points);
                let bc = midpoint(b, c, &mut points);
                let ca = midpoint(c, a, &mut points);
                [[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]
            })
            .collect();
    }
    let mut mesh = Mesh::default();
    for p in &points {
        mesh.push_vertex(*p, *p);
    }
    for (face, t) in triangles.into_iter().enumerate() {
        mesh.push_triangle(t, face as u32);
    }
    mesh
}

/// The lecture's cube: side 1, 24 vertices (4 per face, each carrying its face's normal)
/// and 12 triangles, so every face is lit as one flat plane.
pub fn cube() -> Mesh {
    let mut mesh = Mesh::default();
    let faces: [(Vec3, Vec3, Vec3); 6] = [
        (Vec3::Z, Vec3::X, Vec3::Y),
        (Vec3::X, Vec3::NEG_Z, Vec3::Y),
        (Vec3::NEG_Z, Vec3::NEG_X, Vec3::Y),
        (Vec3::NEG_X, Vec3::Z, Vec3::Y),
        (Vec3::Y, Vec3::X, Vec3::NEG_Z),
        (Vec3::NEG_Y, Vec3::X, Vec3::Z),
    ];
    for (normal, right, up) in faces {
        let corner = |u: f32, v: f32| (normal + right * u + up * v) * 0.5;
        let a = mesh.push_vertex(corner(-1.0, -1.0), normal);
        let b = mesh.push_vertex(corner(1.0, -1.0), normal);
        let c = mesh.push_vertex(corner(1.0, 1.0), normal);
        let d = mesh.push_vertex(corner(-1.0, 1.0), normal);
        mesh.push_quad([a, b, c, d]);
    }
    mesh
}

/// A torus around the y axis: ring radius `major`, tube radius `minor`, `rings` segments
/// around the ring and `sides` around the tube.
pub fn torus(major: f32, minor: f32, rings: u32, sides: u32) -> Mesh {
    let (rings, sides) = (rings.max(3), sides.max(3));
    let mut mesh = Mesh::default();
    for i in 0..=rings {
        let u = TAU * i as f32 / rings as f32;
        let centre_dir = vec3(math::sin(u), 0.0, math::cos(u));
        for j in 0..=sides {
            let v = TAU * j as f32 / sides as f32;
            let n = centre_dir * math::cos(v) + Vec3::Y * math::sin(v);
            mesh.push_vertex(centre_dir * major + n * minor, n);
        }
    }
    let row = sides + 1;
    for i in 0..rings {
        for j in 0..sides {
            let a = i * row + j;
            mesh.push_quad([a, a + row, a + row + 1, a + 1]);
        }
    }
    mesh
}

/// A closed cylinder of radius 1 and height 2 along y, with `slices` sides and flat caps.
pub fn cylinder(slices: u32) -> Mesh {
    let slices = slices.max(3);
    let mut mesh = Mesh::default();
    let ring = |j: u32| {
        let a = TAU * j as f32 / slices as f32;
        vec3(math::sin(a), 0.0, math::cos(a))
    };
    let base = mesh.positions.len() as u32;
    for j in 0..=slices {
        let n = ring(j);
        mesh.push_vertex(n - Vec3::Y, n);
        mesh.push_vertex(n + Vec3::Y, n);
    }
    for j in 0..slices {
        let a = base + 2 * j;
        mesh.push_quad([a, a + 2, a + 3, a + 1]);
    }
    for (y, normal) in [(1.0, Vec3::Y), (-1.0, Vec3::NEG_Y)] {
        let centre = mesh.push_vertex(Vec3::Y * y, normal);
        let first = mesh.positions.len() as u32;
        for j in 0..slices {
            mesh.push_vertex(ring(j) + Vec3::Y * y, normal);
        }
        let face = mesh.next_face();
        for j in 0..slices {
            let (a, b) = (first + j, first + (j + 1) % slices);
            let triangle = if y > 0.0 {
                [centre, a, b]
            } else {
                [centre, b, a]
            };
            mesh.push_triangle(triangle, face);
        }
    }
    mesh
}

/// A square of side 2 in the xz plane facing +y, split into `divisions × divisions` quads
/// (more divisions give Gouraud shading more vertices to work with).
pub fn plane(divisions: u32) -> Mesh {
    let n = divisions.max(1);
    let mut mesh = Mesh::default();
    for i in 0..=n {
        for j in 0..=n {
            let x = -1.0 + 2.0 * j as f32 / n as f32;
            let z = 1.0 - 2.0 * i as f32 / n as f32;
            mesh.push_vertex(vec3(x, 0.0, z), Vec3::Y);
        }
    }
    for i in 0..n {
        for j in 0..n {
            let a = i * (n + 1) + j;
            mesh.push_quad([a, a + 1, a + n + 2, a + n + 1]);
        }
    }
    mesh
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The sphere built one vertex and one cell at a time, each cell's triangles pushed
    /// as one face: the layout the generator's whole-row version must give.
    fn sphere_cell_by_cell(stacks: u32, slices: u32) -> Mesh {
        let mut mesh = Mesh::default();
        for i in 0..=stacks {
            let polar = PI * i as f32 / stacks as f32;
            for j in 0..=slices {
                let azimuth = TAU * j as f32 / slices as f32;
                let n = vec3(
                    math::sin(polar) * math::sin(azimuth),
                    math::cos(polar),
                    math::sin(polar) * math::cos(azimuth),
                );
                mesh.push_vertex(n, n);
            }
        }
        let row = slices + 1;
        for i in 0..stacks {
            for j in 0..slices {
                let (a, b) = (i * row + j, (i + 1) * row + j);
                let face = mesh.next_face();
                if i != 0 {
                    mesh.push_triangle([a, b, a + 1], face);
                }
                if i != stacks - 1 {
                    mesh.push_triangle([b, b + 1, a + 1], face);
                }
            }
        }
        mesh
    }

    #[test]
    fn the_sphere_is_built_cell_by_cell_in_mesh_order() {
        for (stacks, slices) in [(2, 3), (3, 4), (8, 16), (71, 142)] {
            let (whole_rows, by_cell) =
                (sphere(stacks, slices), sphere_cell_by_cell(stacks, slices));
            assert_eq!(
                whole_rows.positions, by_cell.positions,
                "{stacks} × {slices}"
            );
            assert_eq!(whole_rows.normals, by_cell.normals, "{stacks} × {slices}");
            assert_eq!(
                whole_rows.triangles, by_cell.triangles,
                "{stacks} × {slices}"
            );
            assert_eq!(
                whole_rows.triangle_faces, by_cell.triangle_faces,
                "{stacks} × {slices}"
            );
        }
    }
}
