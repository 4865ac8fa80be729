//! The camera: look-at view, perspective or orthographic projection, and the viewport.
//!
//! Conventions are OpenGL's. Eye space looks down −z with y up. Clip space maps the view
//! volume to NDC `[-1, 1]³`; the viewport maps NDC x ∈ [-1, 1] to [0, width] and NDC
//! y ∈ [-1, 1] to [height, 0], so image row 0 is at the top and pixel `(i, j)` has its
//! centre at `(i + 0.5, j + 0.5)`. Depth is NDC z mapped to [0, 1], smaller is nearer.

use glam::camera::rh::proj::opengl;
use glam::{Mat4, Vec2, Vec3, Vec4};

/// How eye space is flattened onto the image.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Projection {
    /// A pinhole camera with vertical field of view `fov_y_deg` degrees.
    Perspective {
        /// Vertical field of view in degrees.
        fov_y_deg: f32,
    },
    /// Parallel projection showing `height` world units vertically.
    Orthographic {
        /// World units visible from the bottom to the top of the image.
        height: f32,
    },
}

/// A camera with OpenGL conventions (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// Position of the eye in world space.
    pub eye: Vec3,
    /// Point the camera looks at.
    pub target: Vec3,
    /// Approximate up direction.
    pub up: Vec3,
    /// Perspective or orthographic.
    pub projection: Projection,
    /// Distance to the near clipping plane (> 0).
    pub near: f32,
    /// Distance to the far clipping plane (> near).
    pub far: f32,
}

impl Default for Camera {
    fn default() -> Self {
        Self {
            eye: Vec3::new(0.0, 0.0, 5.0),
            target: Vec3::ZERO,
            up: Vec3::Y,
            projection: Projection::Perspective { fov_y_deg: 30.0 },
            near: 0.1,
            far: 100.0,
        }
    }
}

impl Camera {
    /// The world → eye matrix (`gluLookAt`).
    pub fn view_matrix(&self) -> Mat4 {
        glam::camera::rh::view::look_at_mat4(self.eye, self.target, self.up)
    }

    /// The eye → clip matrix for an image of the given aspect ratio (width / height).
    pub fn projection_matrix(&self, aspect: f32) -> Mat4 {
        match self.projection {
            Projection::Perspective { fov_y_deg } => {
                opengl::perspective(fov_y_deg.to_radians(), aspect, self.near, self.far)
            }
            Projection::Orthographic { height } => {
                let (h, w) = (height * 0.5, height * 0.5 * aspect);
                opengl::orthographic(-w, w, -h, h, self.near, self.far)
            }
        }
    }

    /// The unit vector V from an eye-space point towards the viewer: `normalize(−p)` under
    /// perspective, `(0, 0, 1)` under orthographic projection.
    pub fn to_viewer(&self, eye_point: Vec3) -> Vec3 {
        match self.projection {
            Projection::Perspective { .. } => (-eye_point).normalize_or(Vec3::Z),
            Projection::Orthographic { .. } => Vec3::Z,
        }
    }

    /// Whether V is the same for every point (orthographic).
    pub fn is_orthographic(&self) -> bool {
        matches!(self.projection, Projection::Orthographic { .. })
    }
}

/// A camera fixed to an image size: the matrices and the viewport mapping.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Viewport {
    /// World → eye.
    pub view: Mat4,
    /// Eye → clip.
    pub projection: Mat4,
    /// Image size in canvas units.
    pub size: Vec2,
}

impl Viewport {
    /// The viewport of `camera` on an image of `size`.
    pub fn new(camera: &Camera, size: Vec2) -> Self {
        Self {
            view: camera.view_matrix(),
            projection: camera.projection_matrix(size.x / size.y),
            size,
        }
    }

    /// Clip coordinates → screen position (canvas units, y down) and depth in [0, 1].
    /// Only meaningful for `clip.w > 0` (points in front of the near plane).
    pub fn clip_to_screen(&self, clip: Vec4) -> (Vec2, f32) {
        let (screen, depth, _) = self.clip_to_window(clip);
        (screen, depth)
    }

    /// [`Viewport::clip_to_screen`] and `1/w`, the four quotients in one lane division
    /// (each lane rounds as its scalar division would).
    pub fn clip_to_window(&self, clip: Vec4) -> (Vec2, f32, f32) {
        let quotients = clip.truncate().extend(1.0) / Vec4::splat(clip.w);
        let screen = Vec2::new(
            (quotients.x + 1.0) * 0.5 * self.size.x,
            (1.0 - quotients.y) * 0.5 * self.size.y,
        );
        (screen, quotients.z * 0.5 + 0.5, quotients.w)
    }

    /// Eye-space point → screen position and depth (it must lie in front of the camera).
    pub fn eye_to_screen(&self, eye_point: Vec3) -> (Vec2, f32) {
        self.clip_to_screen(self.projection * eye_point.extend(1.0))
    }

    /// The eye-space ray through a screen position: origin and unit direction. Under
    /// perspective the origin is the eye; under orthographic it lies on the near plane.
    pub fn screen_ray(&self, screen: Vec2) -> (Vec3, Vec3) {
        let ndc = Vec2::new(
            screen.x / self.size.x * 2.0 - 1.0,
            1.0 - screen.y / self.size.y * 2.0,
        );
        let inverse = self.projection.inverse();
        let near = inverse.project_point3(ndc.extend(-1.0));
        let far = inverse.project_point3(ndc.extend(1.0));
        (near, (far - near).normalize_or(Vec3::NEG_Z))
    }
}
