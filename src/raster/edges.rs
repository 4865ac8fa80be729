//! Anti-aliasing of occlusion edges inside a surface (a teapot's handle over its body).

use super::PixelRect;
use super::setup::{ExactTriangle, SUBPIXEL};
use crate::display::Surface;
use crate::lighting::to_rgb8;

/// Sub-samples per side of a pixel on an occlusion edge (16 per pixel).
const EDGE_SAMPLES: i64 = 4;

/// Anti-aliases the edges where one part of the surface passes in front of another:
/// pixels of `rows` whose neighbours show a triangle that shares no corner with theirs and
/// lies at a clearly different depth there, and whose 3 × 3 neighbourhood has a pixel
/// centre covered twice (one part over the other). Each such pixel becomes the mean of
/// 4 × 4 sub-samples, each the colour of the nearest of the triangles shown around it (by
/// the scalar lighting core). Every other pixel keeps its exact centre value, and the
/// outer silhouette is left to the backend's anti-aliased outline.
///
/// Asking for a double cover nearby makes the result the same however the image is cut
/// into strips and regions: each pixel's value depends on its neighbours alone. (Where two
/// silhouettes meet, an edge pixel can have none nearby; it keeps its centre value.)
///
/// `owners` holds the surface triangle plus one (0: none) shown at each pixel of `grown`,
/// which is `rows` with a border of one pixel (where the image has one), and `twice`
/// whether two triangles or more cover its centre; `out` holds the pixels of `rows`.
pub(super) fn smooth_occlusion_edges(
    surface: &Surface,
    scale: f32,
    owners: &[u32],
    twice: &[bool],
    grown: PixelRect,
    rows: PixelRect,
    out: &mut [[u8; 4]],
) {
    let sub = SUBPIXEL;
    let triangle = |owner: u32| &surface.triangles[owner as usize - 1];
    let share_a_corner = |a: u32, b: u32| {
        let (a, b) = (triangle(a).vertices, triangle(b).vertices);
        if a.iter().any(|i| b.contains(i)) {
            return true;
        }
        // Meshes repeat vertices along seams: the same corner under another index.
        let screen = |i: &u32| surface.vertices[*i as usize].screen;
        a.iter().any(|i| b.iter().any(|j| screen(i) == screen(j)))
    };
    let setup = |owner: u32| ExactTriangle::new(surface, triangle(owner), scale);
    // Neighbouring pixels (to the right and below) that show different triangles, which
    // share no corner and whose planes are clearly apart between the two pixel centres.
    let (width, height) = (grown.width() as usize, grown.height() as usize);
    let index = |x: u32, y: u32| (y - grown.y0) as usize * width + (x - grown.x0) as usize;
    let mut marked = vec![false; width * height];
    let mut check = |i: usize, j: usize, dx: i64, dy: i64| {
        let (owner, other) = (owners[i], owners[j]);
        if other == 0 || other == owner || share_a_corner(owner, other) {
            return;
        }
        let (Some(a), Some(b)) = (setup(owner), setup(other)) else {
            return;
        };
        let x = grown.x0 as i64 + (i % width) as i64;
        let y = grown.y0 as i64 + (i / width) as i64;
        let midpoint = [
            x * sub + sub / 2 + dx * sub / 2,
            y * sub + sub / 2 + dy * sub / 2,
        ];
        let gap = (a.depth_at(midpoint) - b.depth_at(midpoint)).abs();
        if gap > a.depth_step().min(b.depth_step()) {
            marked[i] = true;
            marked[j] = true;
        }
    };
    for row in 0..height {
        let start = row * width;
        let below = start + width < owners.len();
        for i in start..start + width {
            let owner = owners[i];
            if owner == 0 {
                continue;
            }
            if i + 1 < start + width && owners[i + 1] != owner {
                check(i, i + 1, 1, 0);
            }
            if below && owners[i + width] != owner {
                check(i, i + width, 0, 1);
            }
        }
    }
    let mut edges = Vec::new();
    for y in rows.y0..rows.y1 {
        for x in rows.x0..rows.x1 {
            if !marked[index(x, y)]
                || x == grown.x0
                || y == grown.y0
                || x + 1 >= grown.x1
                || y + 1 >= grown.y1
            {
                continue;
            }
            let over = (y - 1..=y + 1).any(|ny| (x - 1..=x + 1).any(|nx| twice[index(nx, ny)]));
            if !over {
                continue;
            }
            let mut around = Vec::with_capacity(9);
            for ny in y - 1..=y + 1 {
                for nx in x - 1..=x + 1 {
                    let o = owners[index(nx, ny)];
                    if !around.contains(&o) {
                        around.push(o);
                    }
                }
            }
            // Next to the background the outline's anti-aliasing takes over.
            if !around.contains(&0) {
                edges.push((x, y, around));
            }
        }
    }
    let row_width = rows.width() as usize;
    for (x, y, around) in edges {
        let i = (y - rows.y0) as usize * row_width + (x - rows.x0) as usize;
        let [r0, g0, b0, _] = out[i];
        let setups: Vec<(u32, ExactTriangle)> = around
            .iter()
            .filter(|&&o| o != 0)
            .filter_map(|&o| setup(o).map(|s| (o, s)))
            .collect();
        let mut sum = [0u32; 3];
        for sy in 0..EDGE_SAMPLES {
            for sx in 0..EDGE_SAMPLES {
                let p = [
                    x as i64 * sub + (2 * sx + 1) * sub / (2 * EDGE_SAMPLES),
                    y as i64 * sub + (2 * sy + 1) * sub / (2 * EDGE_SAMPLES),
                ];
                let nearest = setups
                    .iter()
                    .filter(|(_, s)| s.covers(p))
                    .min_by(|a, b| a.1.depth_at(p).total_cmp(&b.1.depth_at(p)));
                let rgb = match nearest {
                    Some((o, s)) => {
                        let bary = s.perspective(s.screen_bary(p));
                        to_rgb8(surface.triangle_shading(triangle(*o)).color_at(bary))
                    }
                    None => [r0, g0, b0],
                };
                for k in 0..3 {
                    sum[k] += u32::from(rgb[k]);
                }
            }
        }
        let n = (EDGE_SAMPLES * EDGE_SAMPLES) as u32;
        let mean = sum.map(|v| ((v + n / 2) / n) as u8);
        out[i] = [mean[0], mean[1], mean[2], 255];
    }
}
