//! The Utah teapot: Martin Newell's 32 bicubic Bézier patches (1975), tessellated.
//!
//! The control points are the public data set as Newell published it (306 points, of which
//! the four unused ones near the lid tip are kept so the indices match the published file;
//! the bottom is Frank Crow's later addition). The data is z-up; [`teapot`] turns it y-up.

use glam::DVec3;

use super::Mesh;

/// Newell's control points, z up, in the published order (index `k` in [`PATCHES`] is
/// `CONTROL_POINTS[k - 1]`).
#[rustfmt::skip]
const CONTROL_POINTS: [[f64; 3]; 306] = [
    [1.4, 0.0, 2.4], [1.4, -0.784, 2.4], [0.784, -1.4, 2.4],
    [0.0, -1.4, 2.4], [1.3375, 0.0, 2.53125], [1.3375, -0.749, 2.53125],
    [0.749, -1.3375, 2.53125], [0.0, -1.3375, 2.53125], [1.4375, 0.0, 2.53125],
    [1.4375, -0.805, 2.53125], [0.805, -1.4375, 2.53125], [0.0, -1.4375, 2.53125],
    [1.5, 0.0, 2.4], [1.5, -0.84, 2.4], [0.84, -1.5, 2.4],
    [0.0, -1.5, 2.4], [-0.784, -1.4, 2.4], [-1.4, -0.784, 2.4],
    [-1.4, 0.0, 2.4], [-0.749, -1.3375, 2.53125], [-1.3375, -0.749, 2.53125],
    [-1.3375, 0.0, 2.53125], [-0.805, -1.4375, 2.53125], [-1.4375, -0.805, 2.53125],
    [-1.4375, 0.0, 2.53125], [-0.84, -1.5, 2.4], [-1.5, -0.84, 2.4],
    [-1.5, 0.0, 2.4], [-1.4, 0.784, 2.4], [-0.784, 1.4, 2.4],
    [0.0, 1.4, 2.4], [-1.3375, 0.749, 2.53125], [-0.749, 1.3375, 2.53125],
    [0.0, 1.3375, 2.53125], [-1.4375, 0.805, 2.53125], [-0.805, 1.4375, 2.53125],
    [0.0, 1.4375, 2.53125], [-1.5, 0.84, 2.4], [-0.84, 1.5, 2.4],
    [0.0, 1.5, 2.4], [0.784, 1.4, 2.4], [1.4, 0.784, 2.4],
    [0.749, 1.3375, 2.53125], [1.3375, 0.749, 2.53125], [0.805, 1.4375, 2.53125],
    [1.4375, 0.805, 2.53125], [0.84, 1.5, 2.4], [1.5, 0.84, 2.4],
    [1.75, 0.0, 1.875], [1.75, -0.98, 1.875], [0.98, -1.75, 1.875],
    [0.0, -1.75, 1.875], [2.0, 0.0, 1.35], [2.0, -1.12, 1.35],
    [1.12, -2.0, 1.35], [0.0, -2.0, 1.35], [2.0, 0.0, 0.9],
    [2.0, -1.12, 0.9], [1.12, -2.0, 0.9], [0.0, -2.0, 0.9],
    [-0.98, -1.75, 1.875], [-1.75, -0.98, 1.875], [-1.75, 0.0, 1.875],
    [-1.12, -2.0, 1.35], [-2.0, -1.12, 1.35], [-2.0, 0.0, 1.35],
    [-1.12, -2.0, 0.9], [-2.0, -1.12, 0.9], [-2.0, 0.0, 0.9],
    [-1.75, 0.98, 1.875], [-0.98, 1.75, 1.875], [0.0, 1.75, 1.875],
    [-2.0, 1.12, 1.35], [-1.12, 2.0, 1.35], [0.0, 2.0, 1.35],
    [-2.0, 1.12, 0.9], [-1.12, 2.0, 0.9], [0.0, 2.0, 0.9],
    [0.98, 1.75, 1.875], [1.75, 0.98, 1.875], [1.12, 2.0, 1.35],
    [2.0, 1.12, 1.35], [1.12, 2.0, 0.9], [2.0, 1.12, 0.9],
    [2.0, 0.0, 0.45], [2.0, -1.12, 0.45], [1.12, -2.0, 0.45],
    [0.0, -2.0, 0.45], [1.5, 0.0, 0.225], [1.5, -0.84, 0.225],
    [0.84, -1.5, 0.225], [0.0, -1.5, 0.225], [1.5, 0.0, 0.15],
    [1.5, -0.84, 0.15], [0.84, -1.5, 0.15], [0.0, -1.5, 0.15],
    [-1.12, -2.0, 0.45], [-2.0, -1.12, 0.45], [-2.0, 0.0, 0.45],
    [-0.84, -1.5, 0.225], [-1.5, -0.84, 0.225], [-1.5, 0.0, 0.225],
    [-0.84, -1.5, 0.15], [-1.5, -0.84, 0.15], [-1.5, 0.0, 0.15],
    [-2.0, 1.12, 0.45], [-1.12, 2.0, 0.45], [0.0, 2.0, 0.45],
    [-1.5, 0.84, 0.225], [-0.84, 1.5, 0.225], [0.0, 1.5, 0.225],
    [-1.5, 0.84, 0.15], [-0.84, 1.5, 0.15], [0.0, 1.5, 0.15],
    [1.12, 2.0, 0.45], [2.0, 1.12, 0.45], [0.84, 1.5, 0.225],
    [1.5, 0.84, 0.225], [0.84, 1.5, 0.15], [1.5, 0.84, 0.15],
    [-1.6, 0.0, 2.025], [-1.6, -0.3, 2.025], [-1.5, -0.3, 2.25],
    [-1.5, 0.0, 2.25], [-2.3, 0.0, 2.025], [-2.3, -0.3, 2.025],
    [-2.5, -0.3, 2.25], [-2.5, 0.0, 2.25], [-2.7, 0.0, 2.025],
    [-2.7, -0.3, 2.025], [-3.0, -0.3, 2.25], [-3.0, 0.0, 2.25],
    [-2.7, 0.0, 1.8], [-2.7, -0.3, 1.8], [-3.0, -0.3, 1.8],
    [-3.0, 0.0, 1.8], [-1.5, 0.3, 2.25], [-1.6, 0.3, 2.025],
    [-2.5, 0.3, 2.25], [-2.3, 0.3, 2.025], [-3.0, 0.3, 2.25],
    [-2.7, 0.3, 2.025], [-3.0, 0.3, 1.8], [-2.7, 0.3, 1.8],
    [-2.7, 0.0, 1.575], [-2.7, -0.3, 1.575], [-3.0, -0.3, 1.35],
    [-3.0, 0.0, 1.35], [-2.5, 0.0, 1.125], [-2.5, -0.3, 1.125],
    [-2.65, -0.3, 0.9375], [-2.65, 0.0, 0.9375], [-2.0, -0.3, 0.9],
    [-1.9, -0.3, 0.6], [-1.9, 0.0, 0.6], [-3.0, 0.3, 1.35],
    [-2.7, 0.3, 1.575], [-2.65, 0.3, 0.9375], [-2.5, 0.3, 1.125],
    [-1.9, 0.3, 0.6], [-2.0, 0.3, 0.9], [1.7, 0.0, 1.425],
    [1.7, -0.66, 1.425], [1.7, -0.66, 0.6], [1.7, 0.0, 0.6],
    [2.6, 0.0, 1.425], [2.6, -0.66, 1.425], [3.1, -0.66, 0.825],
    [3.1, 0.0, 0.825], [2.3, 0.0, 2.1], [2.3, -0.25, 2.1],
    [2.4, -0.25, 2.025], [2.4, 0.0, 2.025], [2.7, 0.0, 2.4],
    [2.7, -0.25, 2.4], [3.3, -0.25, 2.4], [3.3, 0.0, 2.4],
    [1.7, 0.66, 0.6], [1.7, 0.66, 1.425], [3.1, 0.66, 0.825],
    [2.6, 0.66, 1.425], [2.4, 0.25, 2.025], [2.3, 0.25, 2.1],
    [3.3, 0.25, 2.4], [2.7, 0.25, 2.4], [2.8, 0.0, 2.475],
    [2.8, -0.25, 2.475], [3.525, -0.25, 2.49375], [3.525, 0.0, 2.49375],
    [2.9, 0.0, 2.475], [2.9, -0.15, 2.475], [3.45, -0.15, 2.5125],
    [3.45, 0.0, 2.5125], [2.8, 0.0, 2.4], [2.8, -0.15, 2.4],
    [3.2, -0.15, 2.4], [3.2, 0.0, 2.4], [3.525, 0.25, 2.49375],
    [2.8, 0.25, 2.475], [3.45, 0.15, 2.5125], [2.9, 0.15, 2.475],
    [3.2, 0.15, 2.4], [2.8, 0.15, 2.4], [0.0, 0.0, 3.15],
    [0.0, -0.002, 3.15], [0.002, 0.0, 3.15], [0.8, 0.0, 3.15],
    [0.8, -0.45, 3.15], [0.45, -0.8, 3.15], [0.0, -0.8, 3.15],
    [0.0, 0.0, 2.85], [0.2, 0.0, 2.7], [0.2, -0.112, 2.7],
    [0.112, -0.2, 2.7], [0.0, -0.2, 2.7], [-0.002, 0.0, 3.15],
    [-0.45, -0.8, 3.15], [-0.8, -0.45, 3.15], [-0.8, 0.0, 3.15],
    [-0.112, -0.2, 2.7], [-0.2, -0.112, 2.7], [-0.2, 0.0, 2.7],
    [0.0, 0.002, 3.15], [-0.8, 0.45, 3.15], [-0.45, 0.8, 3.15],
    [0.0, 0.8, 3.15], [-0.2, 0.112, 2.7], [-0.112, 0.2, 2.7],
    [0.0, 0.2, 2.7], [0.45, 0.8, 3.15], [0.8, 0.45, 3.15],
    [0.112, 0.2, 2.7], [0.2, 0.112, 2.7], [0.4, 0.0, 2.55],
    [0.4, -0.224, 2.55], [0.224, -0.4, 2.55], [0.0, -0.4, 2.55],
    [1.3, 0.0, 2.55], [1.3, -0.728, 2.55], [0.728, -1.3, 2.55],
    [0.0, -1.3, 2.55], [1.3, 0.0, 2.4], [1.3, -0.728, 2.4],
    [0.728, -1.3, 2.4], [0.0, -1.3, 2.4], [-0.224, -0.4, 2.55],
    [-0.4, -0.224, 2.55], [-0.4, 0.0, 2.55], [-0.728, -1.3, 2.55],
    [-1.3, -0.728, 2.55], [-1.3, 0.0, 2.55], [-0.728, -1.3, 2.4],
    [-1.3, -0.728, 2.4], [-1.3, 0.0, 2.4], [-0.4, 0.224, 2.55],
    [-0.224, 0.4, 2.55], [0.0, 0.4, 2.55], [-1.3, 0.728, 2.55],
    [-0.728, 1.3, 2.55], [0.0, 1.3, 2.55], [-1.3, 0.728, 2.4],
    [-0.728, 1.3, 2.4], [0.0, 1.3, 2.4], [0.224, 0.4, 2.55],
    [0.4, 0.224, 2.55], [0.728, 1.3, 2.55], [1.3, 0.728, 2.55],
    [0.728, 1.3, 2.4], [1.3, 0.728, 2.4], [0.0, 0.0, 0.0],
    [1.5, 0.0, 0.15], [1.5, 0.84, 0.15], [0.84, 1.5, 0.15],
    [0.0, 1.5, 0.15], [1.5, 0.0, 0.075], [1.5, 0.84, 0.075],
    [0.84, 1.5, 0.075], [0.0, 1.5, 0.075], [1.425, 0.0, 0.0],
    [1.425, 0.798, 0.0], [0.798, 1.425, 0.0], [0.0, 1.425, 0.0],
    [-0.84, 1.5, 0.15], [-1.5, 0.84, 0.15], [-1.5, 0.0, 0.15],
    [-0.84, 1.5, 0.075], [-1.5, 0.84, 0.075], [-1.5, 0.0, 0.075],
    [-0.798, 1.425, 0.0], [-1.425, 0.798, 0.0], [-1.425, 0.0, 0.0],
    [-1.5, -0.84, 0.15], [-0.84, -1.5, 0.15], [0.0, -1.5, 0.15],
    [-1.5, -0.84, 0.075], [-0.84, -1.5, 0.075], [0.0, -1.5, 0.075],
    [-1.425, -0.798, 0.0], [-0.798, -1.425, 0.0], [0.0, -1.425, 0.0],
    [0.84, -1.5, 0.15], [1.5, -0.84, 0.15], [0.84, -1.5, 0.075],
    [1.5, -0.84, 0.075], [0.798, -1.425, 0.0], [1.425, -0.798, 0.0],
];

/// The 32 patches as 1-based indices into [`CONTROL_POINTS`], row by row: within a row the
/// first parameter `u` runs, from row to row the second parameter `v`. With this ordering
/// `∂P/∂u × ∂P/∂v` points out of the teapot on every patch.
#[rustfmt::skip]
const PATCHES: [[u16; 16]; 32] = [
    // rim
    [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16],
    [4, 17, 18, 19, 8, 20, 21, 22, 12, 23, 24, 25, 16, 26, 27, 28],
    [19, 29, 30, 31, 22, 32, 33, 34, 25, 35, 36, 37, 28, 38, 39, 40],
    [31, 41, 42, 1, 34, 43, 44, 5, 37, 45, 46, 9, 40, 47, 48, 13],
    [13, 14, 15, 16, 49, 50, 51, 52, 53, 54, 55, 56, 57, 58, 59, 60],
    [16, 26, 27, 28, 52, 61, 62, 63, 56, 64, 65, 66, 60, 67, 68, 69],
    [28, 38, 39, 40, 63, 70, 71, 72, 66, 73, 74, 75, 69, 76, 77, 78],
    [40, 47, 48, 13, 72, 79, 80, 49, 75, 81, 82, 53, 78, 83, 84, 57],
    [57, 58, 59, 60, 85, 86, 87, 88, 89, 90, 91, 92, 93, 94, 95, 96],
    [60, 67, 68, 69, 88, 97, 98, 99, 92, 100, 101, 102, 96, 103, 104, 105],
    [69, 76, 77, 78, 99, 106, 107, 108, 102, 109, 110, 111, 105, 112, 113, 114],
    [78, 83, 84, 57, 108, 115, 116, 85, 111, 117, 118, 89, 114, 119, 120, 93],
    [121, 122, 123, 124, 125, 126, 127, 128, 129, 130, 131, 132, 133, 134, 135, 136],
    [124, 137, 138, 121, 128, 139, 140, 125, 132, 141, 142, 129, 136, 143, 144, 133],
    [133, 134, 135, 136, 145, 146, 147, 148, 149, 150, 151, 152, 69, 153, 154, 155],
    [136, 143, 144, 133, 148, 156, 157, 145, 152, 158, 159, 149, 155, 160, 161, 69],
    [162, 163, 164, 165, 166, 167, 168, 169, 170, 171, 172, 173, 174, 175, 176, 177],
    [165, 178, 179, 162, 169, 180, 181, 166, 173, 182, 183, 170, 177, 184, 185, 174],
    [174, 175, 176, 177, 186, 187, 188, 189, 190, 191, 192, 193, 194, 195, 196, 197],
    [177, 184, 185, 174, 189, 198, 199, 186, 193, 200, 201, 190, 197, 202, 203, 194],
    [204, 204, 204, 204, 207, 208, 209, 210, 211, 211, 211, 211, 212, 213, 214, 215],
    [204, 204, 204, 204, 210, 217, 218, 219, 211, 211, 211, 211, 215, 220, 221, 222],
    [204, 204, 204, 204, 219, 224, 225, 226, 211, 211, 211, 211, 222, 227, 228, 229],
    [204, 204, 204, 204, 226, 230, 231, 207, 211, 211, 211, 211, 229, 232, 233, 212],
    [212, 213, 214, 215, 234, 235, 236, 237, 238, 239, 240, 241, 242, 243, 244, 245],
    [215, 220, 221, 222, 237, 246, 247, 248, 241, 249, 250, 251, 245, 252, 253, 254],
    [222, 227, 228, 229, 248, 255, 256, 257, 251, 258, 259, 260, 254, 261, 262, 263],
    [229, 232, 233, 212, 257, 264, 265, 234, 260, 266, 267, 238, 263, 268, 269, 242],
    [270, 270, 270, 270, 279, 280, 281, 282, 275, 276, 277, 278, 271, 272, 273, 274],
    [270, 270, 270, 270, 282, 289, 290, 291, 278, 286, 287, 288, 274, 283, 284, 285],
    [270, 270, 270, 270, 291, 298, 299, 300, 288, 295, 296, 297, 285, 292, 293, 294],
    [270, 270, 270, 270, 300, 305, 306, 279, 297, 303, 304, 275, 294, 301, 302, 271],
];

/// The patches of the lid's brim, whose last control row is the lid's edge.
const LID_BRIM: std::ops::Range<usize> = 24..28;

/// The lid's edge has radius 1.3 and the rim's inner edge radius 1.4, which leaves a gap
/// one sees the background through (the body's inside faces away and is culled). Moving
/// the brim's last control row out by this factor makes the two edges coincide while the
/// rest of the brim stays inside the rim (widening the whole lid instead would make the
/// brim and the rim's crest cross, which shows as a dotted seam).
const LID_WIDENING: f64 = 1.4 / 1.3;

/// The Utah teapot, y up, spout towards +x, centred on the centre of its bounding box and
/// scaled so that its control points (and hence, by the convex-hull property, its surface)
/// fit in the unit ball, so it frames like [`super::sphere`].
///
/// Each patch is evaluated on a `subdivisions × subdivisions` grid (clamped to 1..=64) with
/// analytic normals `∂P/∂u × ∂P/∂v`; where that cross product vanishes (the lid tip and the
/// bottom centre, where a whole row of control points coincides) the normal is taken from
/// a sample a little inside the patch. Every grid cell is one face; the cells that touch a
/// collapsed row become single triangles. The lid's edge is moved out from radius 1.3 to
/// 1.4 so it meets the rim (Newell's lid leaves a see-through gap); the spout and handle
/// stay open tubes pushed into the body, as in the original.
pub fn teapot(subdivisions: u32) -> Mesh {
    let n = subdivisions.clamp(1, 64);
    let (centre, scale) = framing();
    let mut mesh = Mesh::default();
    for (index, patch) in PATCHES.iter().enumerate() {
        let control: [[DVec3; 4]; 4] = std::array::from_fn(|row| {
            let widen = if row == 3 && LID_BRIM.contains(&index) {
                DVec3::new(LID_WIDENING, 1.0, LID_WIDENING)
            } else {
                DVec3::ONE
            };
            std::array::from_fn(|col| point(patch[4 * row + col]) * widen)
        });
        let base = mesh.positions.len() as u32;
        for i in 0..=n {
            let v = f64::from(i) / f64::from(n);
            for j in 0..=n {
                let u = f64::from(j) / f64::from(n);
                let position = (evaluate(&control, u, v).0 - centre) * scale;
                mesh.push_vertex(position.as_vec3(), normal(&control, u, v).as_vec3());
            }
        }
        let row = n + 1;
        for i in 0..n {
            for j in 0..n {
                let a = base + i * row + j;
                push_cell(&mut mesh, [a, a + 1, a + row + 1, a + row]);
            }
        }
    }
    mesh
}

/// Appends the grid cell `corners` (counter-clockwise) as a quad, or as one triangle when
/// two neighbouring corners coincide.
fn push_cell(mesh: &mut Mesh, corners: [u32; 4]) {
    let position = |i: u32| mesh.positions[i as usize];
    let distinct: Vec<u32> = (0..4)
        .filter(|&k| position(corners[k]) != position(corners[(k + 1) % 4]))
        .map(|k| corners[k])
        .collect();
    match distinct[..] {
        [a, b, c, d] => mesh.push_quad([a, b, c, d]),
        [a, b, c] => {
            let face = mesh.next_face();
            mesh.push_triangle([a, b, c], face);
        }
        _ => {}
    }
}

/// Control point `index` (1-based) turned from Newell's z-up frame to y up, keeping the
/// frame right-handed: (x, y, z) ↦ (x, z, −y).
fn point(index: u16) -> DVec3 {
    let [x, y, z] = CONTROL_POINTS[usize::from(index) - 1];
    DVec3::new(x, z, -y)
}

/// The centre of the control points' bounding box and the scale that brings the farthest
/// control point to distance 1 from it.
fn framing() -> (DVec3, f64) {
    let points = || (1..=CONTROL_POINTS.len() as u16).map(point);
    let min = points().fold(DVec3::INFINITY, DVec3::min);
    let max = points().fold(DVec3::NEG_INFINITY, DVec3::max);
    let centre = (min + max) * 0.5;
    let radius = points().map(|p| p.distance(centre)).fold(0.0, f64::max);
    (centre, 1.0 / radius)
}

/// The cubic Bernstein polynomials at `t` and their derivatives.
fn bernstein(t: f64) -> ([f64; 4], [f64; 4]) {
    let s = 1.0 - t;
    (
        [s * s * s, 3.0 * t * s * s, 3.0 * t * t * s, t * t * t],
        [
            -3.0 * s * s,
            3.0 * s * s - 6.0 * t * s,
            6.0 * t * s - 3.0 * t * t,
            3.0 * t * t,
        ],
    )
}

/// The patch's point and its partial derivatives ∂P/∂u and ∂P/∂v at (u, v).
fn evaluate(control: &[[DVec3; 4]; 4], u: f64, v: f64) -> (DVec3, DVec3, DVec3) {
    let (bu, du) = bernstein(u);
    let (bv, dv) = bernstein(v);
    let mut result = (DVec3::ZERO, DVec3::ZERO, DVec3::ZERO);
    for (row, points) in control.iter().enumerate() {
        for (col, &p) in points.iter().enumerate() {
            result.0 += p * (bu[col] * bv[row]);
            result.1 += p * (du[col] * bv[row]);
            result.2 += p * (bu[col] * dv[row]);
        }
    }
    result
}

/// The unit outward normal at (u, v). Where the cross product of the partial derivatives
/// (nearly) vanishes, because they are parallel or one of them is zero, the normal of a
/// point moved slightly towards the patch centre is used.
fn normal(control: &[[DVec3; 4]; 4], u: f64, v: f64) -> DVec3 {
    // "Nearly" relative to the patch's size: the derivatives scale with its extent, so
    // the cross product scales with its square.
    let points = || control.iter().flatten().copied();
    let min = points().fold(DVec3::INFINITY, DVec3::min);
    let max = points().fold(DVec3::NEG_INFINITY, DVec3::max);
    let tiny = 1e-8 * (max - min).length_squared();
    for step in [0.0, 1e-4, 1e-3, 1e-2, 1e-1] {
        let (u, v) = (u + (0.5 - u) * step, v + (0.5 - v) * step);
        let (_, du, dv) = evaluate(control, u, v);
        let cross = du.cross(dv);
        if cross.length() > tiny {
            return cross.normalize();
        }
    }
    DVec3::Y
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    #[test]
    fn the_data_has_32_patches_over_306_control_points() {
        assert_eq!(PATCHES.len(), 32);
        assert_eq!(CONTROL_POINTS.len(), 306);
        let mut used: Vec<u16> = PATCHES.iter().flatten().copied().collect();
        used.sort_unstable();
        used.dedup();
        assert_eq!(used.first(), Some(&1));
        assert_eq!(used.last(), Some(&306));
        // The four unused points are the perturbed copies of the lid tip.
        assert_eq!(used.len(), 302);
        assert!(!used.contains(&205) && !used.contains(&223));
    }

    #[test]
    fn counts_follow_the_grid() {
        let n = 6;
        let mesh = teapot(n);
        assert_eq!(mesh.positions.len() as u32, 32 * (n + 1) * (n + 1));
        // Eight patches (four of the lid, four of the bottom) collapse one row to a point,
        // so one of the two triangles of each of their n cells along it disappears.
        assert_eq!(mesh.triangles.len() as u32, 32 * 2 * n * n - 8 * n);
        assert_eq!(mesh.face_count(), 32 * n * n);
        assert_eq!(mesh.triangle_faces.len(), mesh.triangles.len());
    }

    #[test]
    fn fits_the_unit_ball_and_touches_it() {
        let mesh = teapot(8);
        let radius = mesh
            .positions
            .iter()
            .map(|p| p.length())
            .fold(0.0, f32::max);
        assert!(radius <= 1.0 + 1e-6, "{radius}");
        assert!(radius > 0.95, "{radius}");
        let top = mesh.positions.iter().map(|p| p.y).fold(f32::MIN, f32::max);
        let bottom = mesh.positions.iter().map(|p| p.y).fold(f32::MAX, f32::min);
        let spout = mesh.positions.iter().map(|p| p.x).fold(f32::MIN, f32::max);
        let handle = mesh.positions.iter().map(|p| p.x).fold(f32::MAX, f32::min);
        // Height 3.15 and width 3.525 + 3.0 in Newell's units, with the same scale.
        assert!(((top - bottom) / (spout - handle) - 3.15 / 6.525).abs() < 0.01);
    }

    #[test]
    fn normals_are_unit_and_agree_with_the_winding() {
        let mut mesh = teapot(8);
        for n in &mesh.normals {
            assert!(n.is_finite() && (n.length() - 1.0).abs() < 1e-5, "{n}");
        }
        for t in &mesh.triangles {
            let [a, b, c] = t.map(|i| mesh.positions[i as usize]);
            let cross = (b - a).cross(c - a);
            for &i in t {
                assert!(cross.dot(mesh.normals[i as usize]) > 0.0, "triangle {t:?}");
            }
        }
        assert_eq!(mesh.validate(), Ok(()));
    }

    #[test]
    fn winding_is_counter_clockwise_from_outside() {
        let mesh = teapot(8);
        let outward: f32 = mesh
            .triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| mesh.positions[i as usize]);
                ((a + b + c) / 3.0).dot((b - a).cross(c - a))
            })
            .sum();
        // Six times the enclosed volume; positive when the triangles face outwards.
        assert!(outward > 0.5, "{outward}");
    }

    #[test]
    fn lid_tip_points_up_and_bottom_centre_down() {
        let mesh = teapot(8);
        let (top, _) = extreme(&mesh, |p| p.y);
        let (bottom, _) = extreme(&mesh, |p| -p.y);
        assert!(
            mesh.normals[top].dot(Vec3::Y) > 0.999,
            "{}",
            mesh.normals[top]
        );
        assert!(mesh.normals[bottom].dot(Vec3::NEG_Y) > 0.999);
        let (spout, _) = extreme(&mesh, |p| p.x);
        let (handle, _) = extreme(&mesh, |p| -p.x);
        assert!(mesh.normals[spout].x > 0.0 && mesh.normals[handle].x < 0.0);
    }

    /// The vertex with the largest `key`.
    fn extreme(mesh: &Mesh, key: impl Fn(Vec3) -> f32) -> (usize, f32) {
        mesh.positions
            .iter()
            .enumerate()
            .map(|(i, &p)| (i, key(p)))
            .fold((0, f32::MIN), |best, x| if x.1 > best.1 { x } else { best })
    }

    #[test]
    fn patches_meet_without_cracks() {
        let n = 4;
        let mesh = teapot(n);
        // Weld by position, then count edges used by one triangle only.
        let mut ids: Vec<usize> = Vec::new();
        let mut welded: Vec<Vec3> = Vec::new();
        for p in &mesh.positions {
            match welded.iter().position(|q| q.distance(*p) < 1e-5) {
                Some(k) => ids.push(k),
                None => {
                    ids.push(welded.len());
                    welded.push(*p);
                }
            }
        }
        let mut edges = std::collections::HashMap::new();
        for t in &mesh.triangles {
            for k in 0..3 {
                let (a, b) = (ids[t[k] as usize], ids[t[(k + 1) % 3] as usize]);
                *edges.entry((a.min(b), a.max(b))).or_insert(0) += 1;
            }
        }
        assert!(edges.values().all(|&count| count <= 2));
        let open = edges.values().filter(|&&count| count == 1).count() as u32;
        // The widened lid closes the rim; what stays open are both ends of the spout and
        // of the handle (2 patches around each).
        assert_eq!(open, 2 * 2 * n + 2 * 2 * n);
    }
}
