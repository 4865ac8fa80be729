//! Where surfaces pass through each other (a teapot's spout into its body, a sphere
//! through a floor): the curves along which two triangles intersect, as eye-space
//! segments. A cel drawing outlines them like creases.
//!
//! Candidates come from the depth buffer: triangles seen within two pixels of each other
//! that share no corner. Each pair is intersected exactly in eye space, so the curve is
//! not the pixel staircase where the depth buffer switches between them.

use std::collections::HashSet;
use std::ops::Range;

use glam::Vec3;

use crate::display::Surface;
use crate::hash::FastHash;
use crate::workers::{Workers, job_count, map};

use super::depth::SceneDepth;

/// One piece of an intersection curve: eye-space ends and the surface triangles (indices
/// into the surface's triangles) that meet there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Crossing {
    /// The segment's ends, in eye space.
    pub ends: [Vec3; 2],
    /// The two triangles, the smaller index first.
    pub triangles: [u32; 2],
}

/// Depth-buffer pixels of a band of rows scanned for crossings by one job: fewer are not
/// worth handing to another thread.
const PIXELS_PER_JOB: usize = 1 << 16;

/// The intersection segments of the triangles the depth buffer shows near each other, in
/// the order a scan of the pixels row by row first meets each pair. The rows are scanned
/// in bands, one job each on `workers`; a pair met in several bands is kept where the
/// first one met it, so the result is the same however many bands there are.
pub(crate) fn crossings(depth: &SceneDepth<'_>, workers: &dyn Workers) -> Vec<Crossing> {
    let size = depth.viewport().size;
    let (width, height) = (size.x.max(0.0).ceil() as i64, size.y.max(0.0).ceil() as i64);
    let pixels = (width.max(0) * height.max(0)) as usize;
    let bands = job_count(workers, pixels, PIXELS_PER_JOB);
    if bands == 1 {
        return scan(depth, width, 0..height);
    }
    let rows = (height.max(0) as usize).div_ceil(bands) as i64;
    let found = map(workers, bands, |k| {
        let first = k as i64 * rows;
        scan(depth, width, first..height.min(first + rows))
    });
    let mut kept: HashSet<[u32; 2], FastHash> = HashSet::with_hasher(FastHash);
    (found.into_iter().flatten())
        .filter(|crossing| kept.insert(crossing.triangles))
        .collect()
}

/// The crossings of pairs first met in rows `rows` of a depth buffer `width` pixels wide
/// (see [`crossings`]).
fn scan(depth: &SceneDepth<'_>, width: i64, rows: Range<i64>) -> Vec<Crossing> {
    let surface = depth.surface();
    // The triangle shown at each pixel of the three rows the scan reads (the row and the
    // two below, each with the two columns past the viewport on either side), looked up
    // once a row: plus one, 0 for none.
    let (left, columns) = (-2, width + 4);
    let fill = |row: &mut Vec<u32>, y: i64| depth.owners_in_row(y, left, columns as usize, row);
    let mut window: [Vec<u32>; 3] = Default::default();
    for (dy, row) in window.iter_mut().enumerate() {
        fill(row, rows.start + dy as i64);
    }
    let mut pairs: HashSet<(u32, u32), FastHash> = HashSet::with_hasher(FastHash);
    // The pair met last: neighbouring pixels mostly show the same two triangles.
    let mut last = None;
    let mut found = Vec::new();
    for y in rows.clone() {
        if y > rows.start {
            window.rotate_left(1);
            fill(&mut window[2], y + 2);
        }
        let owner = |x: i64, dy: i64| window[dy as usize][(x - left) as usize].checked_sub(1);
        for x in 0..width {
            let Some(a) = owner(x, 0) else { continue };
            // The neighbours within two pixels ahead in row order (each pair once).
            for (dx, dy) in [
                (1, 0),
                (2, 0),
                (-2, 1),
                (-1, 1),
                (0, 1),
                (1, 1),
                (2, 1),
                (-1, 2),
                (0, 2),
                (1, 2),
            ] {
                let Some(b) = owner(x + dx, dy) else {
                    continue;
                };
                if a == b {
                    continue;
                }
                let key = (a.min(b), a.max(b));
                // Triangles sharing a corner never cross, met once or again: only the
                // others are remembered, and each is intersected once.
                if last == Some(key) || share_a_corner(surface, key.0, key.1) {
                    last = Some(key);
                    continue;
                }
                last = Some(key);
                if !pairs.insert(key) {
                    continue;
                }
                if let Some(ends) = intersect(surface, key.0, key.1) {
                    found.push(Crossing {
                        ends,
                        triangles: [key.0, key.1],
                    });
                }
            }
        }
    }
    found
}

/// Whether two surface triangles share a corner (by index, or by position: meshes repeat
/// vertices along seams, and clipping makes new ones).
fn share_a_corner(surface: &Surface, a: u32, b: u32) -> bool {
    let (ta, tb) = (
        surface.triangles[a as usize].vertices,
        surface.triangles[b as usize].vertices,
    );
    let position = |i: u32| surface.vertices[i as usize].eye_position;
    ta.iter().any(|i| tb.contains(i))
        || ta
            .iter()
            .any(|&i| tb.iter().any(|&j| position(i) == position(j)))
}

/// The segment where two triangles cross, if they do (and are not coplanar).
fn intersect(surface: &Surface, a: u32, b: u32) -> Option<[Vec3; 2]> {
    let corners = |t: u32| {
        surface.triangles[t as usize]
            .vertices
            .map(|i| surface.vertices[i as usize].eye_position.as_dvec3())
    };
    let (p, q) = (corners(a), corners(b));
    let plane = |t: &[glam::DVec3; 3]| {
        let n = (t[1] - t[0]).cross(t[2] - t[0]);
        (n, n.dot(t[0]))
    };
    let (np, dp) = plane(&p);
    let (nq, dq) = plane(&q);
    let direction = np.cross(nq);
    if direction.length_squared() <= 1e-18 * np.length_squared() * nq.length_squared() {
        return None;
    }
    // Corners within the positions' f32 rounding of the other plane lie on it: the
    // neighbours of a convex mesh touch the planes of their neighbours' quads there, and
    // the sign of that noise must not make a crossing along an edge.
    let reach = p
        .iter()
        .chain(&q)
        .map(|v| v.abs().max_element())
        .fold(0.0, f64::max);
    let on_plane = 4e-6 * reach;
    // The part of the line of the two planes inside each triangle, as an interval of
    // the parameter along `direction`; none unless the triangle has corners on both sides.
    let interval = |t: &[glam::DVec3; 3], n: glam::DVec3, d: f64| -> Option<(f64, f64)> {
        let tolerance = on_plane * n.length();
        let side = t.map(|v| {
            let s = n.dot(v) - d;
            if s.abs() <= tolerance { 0.0 } else { s }
        });
        if !(side.iter().any(|&s| s < 0.0) && side.iter().any(|&s| s > 0.0)) {
            return None;
        }
        let mut hits = Vec::with_capacity(2);
        for k in 0..3 {
            let (s0, s1) = (side[k], side[(k + 1) % 3]);
            if (s0 < 0.0) != (s1 < 0.0) {
                let point = t[k] + (t[(k + 1) % 3] - t[k]) * (s0 / (s0 - s1));
                hits.push(point.dot(direction));
            }
        }
        match hits[..] {
            [u, v] => Some((u.min(v), u.max(v))),
            _ => None,
        }
    };
    let (p0, p1) = interval(&p, nq, dq)?;
    let (q0, q1) = interval(&q, np, dp)?;
    let (lo, hi) = (p0.max(q0), p1.min(q1));
    if hi <= lo {
        return None;
    }
    // A point on both planes: the one on the line nearest the origin.
    let origin = (nq.cross(direction) * dp + direction.cross(np) * dq) / direction.length_squared();
    let along = direction / direction.length_squared();
    let at = |s: f64| (origin + along * (s - origin.dot(direction))).as_vec3();
    Some([at(lo), at(hi)])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::camera::Viewport;
    use crate::workers::{Backwards, OneThread};

    #[test]
    fn crossings_found_in_bands_of_rows_are_those_of_one_scan() {
        let path =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("diagrams/toon-outlines.toml");
        let sheet = crate::diagram::load_sheet(&path).expect("the bundled diagram loads");
        let figure = &sheet.panels[0].figure;
        let viewport = Viewport::new(&figure.camera, figure.size);
        let surface = crate::shading::build_surface(figure, &viewport);
        let depth = SceneDepth::new(&surface, &viewport);
        let one = crossings(&depth, &OneThread);
        assert!(
            one.len() > 20,
            "the spout and the handle pass through the body: {} crossings",
            one.len()
        );
        for threads in [2, 3] {
            assert!(
                crossings(&depth, &Backwards(threads)) == one,
                "{threads} bands"
            );
        }
    }
}
