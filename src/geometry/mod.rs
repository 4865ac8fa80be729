//! Meshes in object space: the generated primitives, the Utah teapot, normals,
//! transforms, and where a line meets a triangle.
//!
//! Pure data and maths (glam only). File formats live in [`crate::obj`] (meshes) and
//! [`crate::diagram`] (scenes).

mod mesh;
mod normals;
mod primitives;
mod ray;
mod teapot;
mod transform;

pub use mesh::{Mesh, MeshError};
pub use normals::{NormalWeighting, face_normal, vertex_normals};
pub use primitives::{cube, cylinder, icosphere, plane, sphere, torus};
pub use ray::ray_triangle;
pub use teapot::teapot;
pub use transform::{Transform, normal_matrix};
