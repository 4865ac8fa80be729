//! Object placement: translate · rotate · scale, and the matrix that carries normals.

use glam::{EulerRot, Mat3, Mat4, Quat, Vec3};

/// An object's placement in the world, applied as scale, then rotation, then translation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transform {
    /// Offset of the object's origin.
    pub translate: Vec3,
    /// Rotation in degrees about x, then y, then z (extrinsic axes).
    pub rotate_deg: Vec3,
    /// Scale along the object's own axes; non-uniform scale is why normals need
    /// [`normal_matrix`].
    pub scale: Vec3,
}

impl Default for Transform {
    fn default() -> Self {
        Self {
            translate: Vec3::ZERO,
            rotate_deg: Vec3::ZERO,
            scale: Vec3::ONE,
        }
    }
}

impl Transform {
    /// The model matrix `T·R·S`.
    pub fn matrix(&self) -> Mat4 {
        let r = self.rotate_deg;
        let rotation = Quat::from_euler(
            EulerRot::ZYX,
            r.z.to_radians(),
            r.y.to_radians(),
            r.x.to_radians(),
        );
        Mat4::from_scale_rotation_translation(self.scale, rotation, self.translate)
    }
}

/// The normal matrix `(M⁻¹)ᵀ` of the upper 3×3 of `m`: it keeps transformed normals
/// perpendicular to transformed surfaces, which `M` itself does not under non-uniform
/// scale. `None` when `m` is singular (a zero scale), where no normal direction survives.
pub fn normal_matrix(m: Mat4) -> Option<Mat3> {
    let linear = Mat3::from_mat4(m);
    let det = linear.determinant();
    (det.is_finite() && det.abs() > 1e-12).then(|| linear.inverse().transpose())
}
