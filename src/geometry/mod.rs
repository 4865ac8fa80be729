//! Meshes in object space: the generated primitives, the Utah teapot, normals and
//! transforms.
//!
//! Pure data and maths (glam only). File formats live in [`crate::obj`] (meshes) and
//! [`crate::diagram`] (scenes).

mod mesh;
mod normals;
mod primitives;
mod teapot;
mod transform;

pub use mesh::{Mesh, MeshError};
pub use normals::{NormalWeighting, face_normal, vertex_normals};
pub use primitives::{cube, cylinder, icosphere, plane, sphere, torus};
pub use teapot::teapot;
pub use transform::{Transform, normal_matrix};
