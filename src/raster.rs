//! The software rasterizer: a [`Surface`] becomes pixels, each coloured by the lighting
//! core at its centre.
//!
//! Triangles are scan-converted with integer edge functions on coordinates snapped to
//! 1/256 pixel, with a tie-breaking rule that gives every pixel centre on a shared edge
//! to exactly one of the two triangles: no pixel is written twice and none is skipped, so
//! interiors have no seams. A depth buffer resolves visibility. Barycentric weights are
//! perspective-corrected before interpolation, as OpenGL does. The result has no
//! anti-aliasing; backends add an anti-aliased silhouette (see [`Surface::outline`]).
//!
//! Pure: no I/O, no threads, no backend types.

use glam::{Vec2, Vec3};

use crate::display::{Surface, SurfaceTriangle};
use crate::lighting::to_rgb8;

/// Sub-pixel precision: coordinates are snapped to 1/`SUBPIXEL` pixel.
const SUBPIXEL: f32 = 256.0;

/// A rasterized surface: straight RGBA8 pixels, row 0 at the top; alpha is 255 where a
/// triangle covers the pixel centre and 0 elsewhere.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RasterImage {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `width × height` pixels, row by row.
    pub pixels: Vec<[u8; 4]>,
}

impl RasterImage {
    /// The pixel at column `x`, row `y`.
    pub fn pixel(&self, x: u32, y: u32) -> [u8; 4] {
        self.pixels[(y * self.width + x) as usize]
    }

    /// Copies the colour of a covered neighbour into every uncovered pixel next to a
    /// covered one (alpha stays 0). Anti-aliased edge pixels whose centre lies just outside
    /// the surface then sample a sensible colour instead of transparent black.
    pub fn dilate(&mut self) {
        let (w, h) = (self.width as i64, self.height as i64);
        let source = self.pixels.clone();
        for y in 0..h {
            for x in 0..w {
                let index = (y * w + x) as usize;
                if source[index][3] != 0 {
                    continue;
                }
                let neighbour = [
                    (-1, 0),
                    (1, 0),
                    (0, -1),
                    (0, 1),
                    (-1, -1),
                    (1, -1),
                    (-1, 1),
                    (1, 1),
                ]
                .iter()
                .map(|(dx, dy)| (x + dx, y + dy))
                .filter(|&(nx, ny)| nx >= 0 && ny >= 0 && nx < w && ny < h)
                .map(|(nx, ny)| source[(ny * w + nx) as usize])
                .find(|p| p[3] != 0);
                if let Some([r, g, b, _]) = neighbour {
                    self.pixels[index] = [r, g, b, 0];
                }
            }
        }
    }
}

/// Rasterizes `surface` into an image of `width × height` pixels, where one canvas unit
/// is `scale` pixels.
pub fn rasterize(surface: &Surface, width: u32, height: u32, scale: f32) -> RasterImage {
    let mut image = RasterImage {
        width,
        height,
        pixels: vec![[0; 4]; (width * height) as usize],
    };
    let mut depth = vec![f32::INFINITY; (width * height) as usize];
    for triangle in &surface.triangles {
        fill_triangle(surface, triangle, scale, &mut image, &mut depth);
    }
    image
}

/// A screen position in fixed point (1/256 pixel).
fn snap(p: Vec2, scale: f32) -> [i64; 2] {
    [
        (p.x * scale * SUBPIXEL).round() as i64,
        (p.y * scale * SUBPIXEL).round() as i64,
    ]
}

fn fill_triangle(
    surface: &Surface,
    triangle: &SurfaceTriangle,
    scale: f32,
    image: &mut RasterImage,
    depth_buffer: &mut [f32],
) {
    let vertices = triangle.vertices.map(|i| &surface.vertices[i as usize]);
    let q = vertices.map(|v| snap(v.screen, scale));
    // Twice the signed area in fixed point; the lowering stage made it positive in canvas
    // coordinates (y down), which is clockwise on screen.
    let area =
        (q[1][0] - q[0][0]) * (q[2][1] - q[0][1]) - (q[1][1] - q[0][1]) * (q[2][0] - q[0][0]);
    if area <= 0 {
        return;
    }
    let sub = SUBPIXEL as i64;
    let min_x = q
        .iter()
        .map(|p| p[0])
        .min()
        .unwrap_or(0)
        .div_euclid(sub)
        .max(0);
    let max_x = q
        .iter()
        .map(|p| p[0])
        .max()
        .unwrap_or(0)
        .div_euclid(sub)
        .min(image.width as i64 - 1);
    let min_y = q
        .iter()
        .map(|p| p[1])
        .min()
        .unwrap_or(0)
        .div_euclid(sub)
        .max(0);
    let max_y = q
        .iter()
        .map(|p| p[1])
        .max()
        .unwrap_or(0)
        .div_euclid(sub)
        .min(image.height as i64 - 1);
    if min_x > max_x || min_y > max_y {
        return;
    }
    // Edge i runs from vertex i+1 to vertex i+2 and is opposite vertex i, so its value
    // divided by the area is the barycentric weight of vertex i.
    let mut a = [0i64; 3];
    let mut b = [0i64; 3];
    let mut c = [0i64; 3];
    for i in 0..3 {
        let (s, e) = (q[(i + 1) % 3], q[(i + 2) % 3]);
        let (dx, dy) = (e[0] - s[0], e[1] - s[1]);
        // value(p) = (e − s) × (p − s), positive inside for our winding.
        a[i] = -dy;
        b[i] = dx;
        // Top-left rule: on an edge exactly through a pixel centre, only one of the two
        // triangles sharing it (the one for which the edge is a "top" or "left" edge)
        // owns the pixel; the other sees the value lowered by one.
        let owns_tie = dy < 0 || (dy == 0 && dx > 0);
        c[i] = dy * s[0] - dx * s[1] - if owns_tie { 0 } else { 1 };
    }
    let depths = Vec3::from(vertices.map(|v| v.depth));
    let inverse_area = 1.0 / area as f64;
    let half = sub / 2;
    for y in min_y..=max_y {
        let py = y * sub + half;
        let px0 = min_x * sub + half;
        let mut e = [0i64; 3];
        for i in 0..3 {
            e[i] = a[i] * px0 + b[i] * py + c[i];
        }
        for x in min_x..=max_x {
            if (e[0] | e[1] | e[2]) >= 0 {
                let screen_bary = Vec3::new(
                    (e[0] as f64 * inverse_area) as f32,
                    (e[1] as f64 * inverse_area) as f32,
                    (e[2] as f64 * inverse_area) as f32,
                );
                let index = (y * image.width as i64 + x) as usize;
                let z = depths.dot(screen_bary);
                if z < depth_buffer[index] {
                    depth_buffer[index] = z;
                    let bary = surface.perspective_correct(triangle, screen_bary);
                    let [red, green, blue] = to_rgb8(surface.color_at(triangle, bary));
                    image.pixels[index] = [red, green, blue, 255];
                }
            }
            for i in 0..3 {
                e[i] += a[i] * sub;
            }
        }
    }
}
