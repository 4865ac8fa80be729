//! The indexed triangle mesh every object is made of.

use glam::Vec3;

/// An indexed triangle mesh with one normal per vertex.
///
/// Triangles are counter-clockwise seen from outside (the side their vertex normals point
/// to). Each triangle belongs to a *face*, the polygon it was cut from (a quad of a sphere,
/// a polygon of an OBJ file); flat shading lights each face once, so a quad split in two
/// still shows one colour.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    /// Vertex positions.
    pub positions: Vec<Vec3>,
    /// Unit vertex normals, one per position.
    pub normals: Vec<Vec3>,
    /// Vertex indices of each triangle.
    pub triangles: Vec<[u32; 3]>,
    /// For each triangle, the index of the face it belongs to. A face's triangles are
    /// consecutive (as the generators and the OBJ reader push them): lowering treats each
    /// run of triangles with one face index as that face.
    pub triangle_faces: Vec<u32>,
}

/// Why a mesh is unusable.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum MeshError {
    /// A position or normal has a NaN or infinite coordinate.
    NonFinite {
        /// Index of the offending vertex.
        vertex: usize,
    },
    /// A normal has (nearly) zero length, so it has no direction.
    ZeroNormal {
        /// Index of the offending vertex.
        vertex: usize,
    },
    /// A triangle refers to a vertex that does not exist.
    IndexOutOfRange {
        /// Index of the offending triangle.
        triangle: usize,
    },
    /// The arrays that must have equal lengths do not.
    LengthMismatch,
    /// The mesh has no triangles.
    Empty,
}

impl std::fmt::Display for MeshError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::NonFinite { vertex } => {
                write!(f, "vertex {vertex} has a NaN or infinite coordinate")
            }
            Self::ZeroNormal { vertex } => {
                write!(f, "the normal of vertex {vertex} has zero length")
            }
            Self::IndexOutOfRange { triangle } => {
                write!(
                    f,
                    "triangle {triangle} refers to a vertex that does not exist"
                )
            }
            Self::LengthMismatch => {
                write!(f, "positions, normals and faces have different lengths")
            }
            Self::Empty => write!(f, "the mesh has no triangles"),
        }
    }
}

impl std::error::Error for MeshError {}

impl Mesh {
    /// An empty mesh with room for `vertices` vertices and `triangles` triangles.
    pub fn with_capacity(vertices: usize, triangles: usize) -> Self {
        Self {
            positions: Vec::with_capacity(vertices),
            normals: Vec::with_capacity(vertices),
            triangles: Vec::with_capacity(triangles),
            triangle_faces: Vec::with_capacity(triangles),
        }
    }

    /// Appends a vertex and returns its index.
    pub fn push_vertex(&mut self, position: Vec3, normal: Vec3) -> u32 {
        self.positions.push(position);
        self.normals.push(normal);
        (self.positions.len() - 1) as u32
    }

    /// Appends a triangle belonging to `face`.
    pub fn push_triangle(&mut self, indices: [u32; 3], face: u32) {
        self.triangles.push(indices);
        self.triangle_faces.push(face);
    }

    /// The index a new face gets: one more than the face of the last triangle pushed
    /// (generators number faces in the order they push them). Constant time, unlike
    /// [`Mesh::face_count`], so generators of million-triangle meshes stay linear.
    pub fn next_face(&self) -> u32 {
        self.triangle_faces.last().map_or(0, |&f| f + 1)
    }

    /// Appends the quad `a b c d` (counter-clockwise) as two triangles of one new face.
    pub fn push_quad(&mut self, [a, b, c, d]: [u32; 4]) {
        let face = self.next_face();
        self.push_triangle([a, b, c], face);
        self.push_triangle([a, c, d], face);
    }

    /// Number of faces (one more than the largest face index).
    pub fn face_count(&self) -> u32 {
        self.triangle_faces.iter().max().map_or(0, |&f| f + 1)
    }

    /// Checks the invariants every later stage relies on: equal array lengths, indices in
    /// range, finite coordinates and unit-length normals (normals are re-normalized here,
    /// so only zero-length ones are errors).
    pub fn validate(&mut self) -> Result<(), MeshError> {
        if self.positions.len() != self.normals.len()
            || self.triangles.len() != self.triangle_faces.len()
        {
            return Err(MeshError::LengthMismatch);
        }
        if self.triangles.is_empty() {
            return Err(MeshError::Empty);
        }
        for (vertex, (p, n)) in self.positions.iter().zip(&mut self.normals).enumerate() {
            if !p.is_finite() || !n.is_finite() {
                return Err(MeshError::NonFinite { vertex });
            }
            *n = n.try_normalize().ok_or(MeshError::ZeroNormal { vertex })?;
        }
        let count = self.positions.len() as u32;
        if let Some(triangle) = self
            .triangles
            .iter()
            .position(|t| t.iter().any(|&i| i >= count))
        {
            return Err(MeshError::IndexOutOfRange { triangle });
        }
        Ok(())
    }

    /// Appends another mesh, keeping its faces distinct from this mesh's.
    pub fn append(&mut self, other: &Mesh) {
        let base = self.positions.len() as u32;
        let face_base = self.face_count();
        self.positions.extend_from_slice(&other.positions);
        self.normals.extend_from_slice(&other.normals);
        self.triangles
            .extend(other.triangles.iter().map(|t| t.map(|i| i + base)));
        self.triangle_faces
            .extend(other.triangle_faces.iter().map(|f| f + face_base));
    }
}
