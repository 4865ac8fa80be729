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

use std::ops::Range;

use glam::{Vec2, Vec3};

use crate::display::{ShadingMode, Surface, SurfaceTriangle};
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

    /// Gives every uncovered pixel next to a covered one (8-neighbourhood) the colour of
    /// its first covered neighbour in row order, keeping alpha 0. Anti-aliased silhouette
    /// pixels whose centre lies just outside the surface then blend a sensible colour
    /// instead of transparent black.
    pub fn dilate(&mut self) {
        let (w, h) = (self.width as usize, self.height as usize);
        let mut filled = vec![false; w * h];
        for y in 0..h {
            for x in 0..w {
                let [r, g, b, a] = self.pixels[y * w + x];
                if a == 0 {
                    continue;
                }
                for ny in y.saturating_sub(1)..(y + 2).min(h) {
                    for nx in x.saturating_sub(1)..(x + 2).min(w) {
                        let n = ny * w + nx;
                        if self.pixels[n][3] == 0 && !filled[n] {
                            filled[n] = true;
                            self.pixels[n] = [r, g, b, 0];
                        }
                    }
                }
            }
        }
    }
}

/// Rasterizes `surface` into an image of `width × height` pixels, where one canvas unit
/// is `scale` pixels.
pub fn rasterize(surface: &Surface, width: u32, height: u32, scale: f32) -> RasterImage {
    let pixels = rasterize_rows(surface, width, height, scale, 0..height);
    RasterImage {
        width,
        height,
        pixels,
    }
}

/// Rasterizes only the image rows `rows` (of an image `width × height`), returning their
/// `rows.len() × width` pixels. Every pixel depends only on the surface, so bands
/// rasterized separately (e.g. on several threads) join into exactly [`rasterize`]'s image.
pub fn rasterize_rows(
    surface: &Surface,
    width: u32,
    height: u32,
    scale: f32,
    rows: Range<u32>,
) -> Vec<[u8; 4]> {
    let rows = rows.start.min(height)..rows.end.min(height);
    let count = (rows.len() as u32 * width) as usize;
    let mut band = Band {
        width,
        first_row: rows.start,
        rows: rows.len() as u32,
        pixels: vec![[0; 4]; count],
        depth: vec![f32::INFINITY; count],
    };
    for triangle in &surface.triangles {
        fill_triangle(surface, triangle, scale, &mut band);
    }
    band.pixels
}

/// The rows being rasterized, with their depth buffer.
struct Band {
    width: u32,
    first_row: u32,
    rows: u32,
    pixels: Vec<[u8; 4]>,
    depth: Vec<f32>,
}

/// A screen position in fixed point (1/256 pixel).
fn snap(p: Vec2, scale: f32) -> [i64; 2] {
    [
        (p.x * scale * SUBPIXEL).round() as i64,
        (p.y * scale * SUBPIXEL).round() as i64,
    ]
}

fn fill_triangle(surface: &Surface, triangle: &SurfaceTriangle, scale: f32, band: &mut Band) {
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
    let coordinate = |axis: usize, pick: fn(i64, i64) -> i64| {
        q.iter()
            .map(|p| p[axis])
            .fold(q[0][axis], pick)
            .div_euclid(sub)
    };
    let min_x = coordinate(0, i64::min).max(0);
    let max_x = coordinate(0, i64::max).min(band.width as i64 - 1);
    let min_y = coordinate(1, i64::min).max(band.first_row as i64);
    let max_y = coordinate(1, i64::max).min((band.first_row + band.rows) as i64 - 1);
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
        // Tie rule: a pixel centre exactly on an edge shared by two triangles belongs to
        // exactly one of them (they see the edge with opposite directions, so exactly one
        // of the two gets the value lowered by one).
        let owns_tie = dy < 0 || (dy == 0 && dx > 0);
        c[i] = dy * s[0] - dx * s[1] - if owns_tie { 0 } else { 1 };
    }
    let depths = Vec3::from(vertices.map(|v| v.depth));
    let flat = match surface.objects[triangle.object as usize].shading {
        ShadingMode::Flat => Some(to_rgb8(triangle.face_color)),
        ShadingMode::Gouraud | ShadingMode::Phong => None,
    };
    let inverse_area = 1.0 / area as f64;
    let half = sub / 2;
    for y in min_y..=max_y {
        let py = y * sub + half;
        let px0 = min_x * sub + half;
        let mut e = [0i64; 3];
        for i in 0..3 {
            e[i] = a[i] * px0 + b[i] * py + c[i];
        }
        let row = ((y - band.first_row as i64) * band.width as i64) as usize;
        for x in min_x..=max_x {
            if (e[0] | e[1] | e[2]) >= 0 {
                let screen_bary = Vec3::new(
                    (e[0] as f64 * inverse_area) as f32,
                    (e[1] as f64 * inverse_area) as f32,
                    (e[2] as f64 * inverse_area) as f32,
                );
                let index = row + x as usize;
                let z = depths.dot(screen_bary);
                if z < band.depth[index] {
                    band.depth[index] = z;
                    let [red, green, blue] = flat.unwrap_or_else(|| {
                        let bary = surface.perspective_correct(triangle, screen_bary);
                        to_rgb8(surface.color_at(triangle, bary))
                    });
                    band.pixels[index] = [red, green, blue, 255];
                }
            }
            for i in 0..3 {
                e[i] += a[i] * sub;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lighting::{Light, Material};
    use crate::{Figure, Object, geometry};

    fn surface() -> Surface {
        let figure = Figure::new(120.0, 90.0)
            .light(Light::point(glam::vec3(2.0, 3.0, 4.0)))
            .object(Object::new(geometry::torus(0.7, 0.3, 24, 12)).material(Material::DEFAULT));
        match figure.display_list().shapes.into_iter().next() {
            Some(crate::display::Shape::Surface(s)) => *s,
            _ => panic!("the figure has a surface"),
        }
    }

    #[test]
    fn bands_join_into_the_whole_image() {
        let s = surface();
        let whole = rasterize(&s, 120, 90, 1.0);
        let joined: Vec<[u8; 4]> = [0..17, 17..50, 50..90]
            .into_iter()
            .flat_map(|rows| rasterize_rows(&s, 120, 90, 1.0, rows))
            .collect();
        assert_eq!(joined, whole.pixels);
        assert!(whole.pixels.iter().filter(|p| p[3] == 255).count() > 1000);
    }

    #[test]
    fn dilation_fills_only_the_ring_around_coverage() {
        let mut image = RasterImage {
            width: 5,
            height: 5,
            pixels: vec![[0; 4]; 25],
        };
        image.pixels[12] = [10, 20, 30, 255];
        image.dilate();
        let ring = image
            .pixels
            .iter()
            .filter(|p| **p == [10, 20, 30, 0])
            .count();
        assert_eq!(ring, 8);
        assert_eq!(image.pixels[0], [0; 4]);
        assert_eq!(image.pixels[12], [10, 20, 30, 255]);
    }
}
