//! Where a line meets a triangle.

use glam::Vec3;

/// Where the line `origin + t·direction` meets the triangle with corners `a`, `b`, `c`
/// (Möller and Trumbore's solution of `origin + t·direction = a + u·(b − a) + v·(c − a)`):
/// `t`, and whether the line runs against the side the corners face when they turn
/// counter-clockwise (`(b − a) × (c − a)`), that is into a closed mesh wound that way.
/// Points on the edges count. `None` when the line misses the triangle or runs along
/// its plane.
pub fn ray_triangle(origin: Vec3, direction: Vec3, [a, b, c]: [Vec3; 3]) -> Option<(f32, bool)> {
    let (e1, e2) = (b - a, c - a);
    let p = direction.cross(e2);
    // −direction·(e1 × e2): positive when the line runs against the corners' side.
    let det = e1.dot(p);
    if det.abs() < 1e-12 {
        return None;
    }
    let s = origin - a;
    let u = s.dot(p) / det;
    if !(0.0..=1.0).contains(&u) {
        return None;
    }
    let q = s.cross(e1);
    let v = direction.dot(q) / det;
    if v < 0.0 || u + v > 1.0 {
        return None;
    }
    Some((e2.dot(q) / det, det > 0.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_line_meets_a_triangle_where_it_crosses_its_plane() {
        // The triangle in the plane z = 2, counter-clockwise seen from +z.
        let corners = [
            Vec3::new(0.0, 0.0, 2.0),
            Vec3::new(1.0, 0.0, 2.0),
            Vec3::new(0.0, 1.0, 2.0),
        ];
        let down = Vec3::new(0.0, 0.0, -0.5);
        let (t, entering) = ray_triangle(Vec3::new(0.25, 0.25, 3.0), down, corners).unwrap();
        assert_eq!(t, 2.0);
        assert!(entering, "against the side the corners face");
        let (t, entering) = ray_triangle(Vec3::new(0.25, 0.25, 0.0), -down, corners).unwrap();
        assert_eq!(t, 4.0);
        assert!(!entering);
        // Behind the origin too: the line, not only the ray.
        let (t, _) = ray_triangle(Vec3::new(0.25, 0.25, 3.0), -down, corners).unwrap();
        assert_eq!(t, -2.0);
        // On an edge, at a corner, beside it, and along its plane.
        assert!(ray_triangle(Vec3::new(0.5, 0.5, 3.0), down, corners).is_some());
        assert!(ray_triangle(Vec3::new(0.0, 0.0, 3.0), down, corners).is_some());
        assert!(ray_triangle(Vec3::new(0.6, 0.6, 3.0), down, corners).is_none());
        assert!(ray_triangle(Vec3::new(-0.5, 0.2, 2.0), Vec3::X, corners).is_none());
    }
}
