//! The indexed triangle mesh every object is made of.

use glam::Vec3;

use crate::lanes::{Isa, Kernel, LANES, Lanes, Mask, Vec3s, finite, finite_positive};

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
        crate::lanes::run(UnitNormals {
            positions: &self.positions,
            normals: &mut self.normals,
        })?;
        // The largest index first; the triangle is looked for only when one is out of
        // range.
        let count = self.positions.len() as u32;
        if crate::lanes::run(LargestIndex(bytemuck::cast_slice(&self.triangles))) >= count {
            let triangle = (self.triangles.iter())
                .position(|t| t.iter().any(|&i| i >= count))
                .unwrap_or_default();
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

/// Checks that every position and normal is finite and makes every normal unit, as
/// [`Mesh::validate`] documents: [`LANES`] vertices at a time, with the operations (and
/// so the bits) of glam's `try_normalize` one vertex at a time. A set of vertices with a
/// bad one is done one vertex at a time, to name the first.
struct UnitNormals<'a> {
    positions: &'a [Vec3],
    normals: &'a mut [Vec3],
}

impl Kernel for UnitNormals<'_> {
    type Output = Result<(), MeshError>;
    #[inline(always)]
    fn run_with<S: Isa>(self, isa: S) -> Result<(), MeshError> {
        let sets = self
            .positions
            .chunks(LANES)
            .zip(self.normals.chunks_mut(LANES));
        for (set, (positions, normals)) in sets.enumerate() {
            if let (Ok(p), Ok(n)) = (
                <&[Vec3; LANES]>::try_from(positions),
                <&mut [Vec3; LANES]>::try_from(&mut *normals),
            ) {
                let (p, normal) = (gather(isa, p), gather(isa, n));
                // glam: `1 / sqrt(x·x + y·y + z·z)`, usable when finite and positive.
                let rcp = isa.f(1.0) / normal.dot(normal).sqrt();
                if (finite3(p) & finite3(normal) & finite_positive(rcp)).all() {
                    let unit = normal.scale(rcp);
                    let (x, y, z) = (unit.x.to_array(), unit.y.to_array(), unit.z.to_array());
                    for (k, n) in n.iter_mut().enumerate() {
                        *n = Vec3::new(x[k], y[k], z[k]);
                    }
                    continue;
                }
            }
            for (k, (p, n)) in positions.iter().zip(normals).enumerate() {
                let vertex = set * LANES + k;
                if !p.is_finite() || !n.is_finite() {
                    return Err(MeshError::NonFinite { vertex });
                }
                *n = n.try_normalize().ok_or(MeshError::ZeroNormal { vertex })?;
            }
        }
        Ok(())
    }
}

/// The largest of the indices, 0 if there are none: a plain loop, which LLVM vectorizes
/// when it is compiled for AVX2 (the SSE2 baseline has no unsigned maximum, and this took
/// 1.7 M instructions of a 200 k-triangle sphere's check, one index at a time).
struct LargestIndex<'a>(&'a [u32]);

impl Kernel for LargestIndex<'_> {
    type Output = u32;
    #[inline(always)]
    fn run_with<S: Isa>(self, _: S) -> u32 {
        self.0.iter().fold(0, |largest, &i| largest.max(i))
    }
}

/// The vectors `v` as lanes.
#[inline(always)]
fn gather<S: Isa>(isa: S, v: &[Vec3; LANES]) -> Vec3s<S> {
    // A loop, not `array::from_fn`: a closure compiled on its own has no AVX2.
    let mut c = [[0.0; LANES]; 3];
    for (k, v) in v.iter().enumerate() {
        [c[0][k], c[1][k], c[2][k]] = v.to_array();
    }
    Vec3s {
        x: isa.f_array(c[0]),
        y: isa.f_array(c[1]),
        z: isa.f_array(c[2]),
    }
}

/// The lanes whose three coordinates are [`finite`].
#[inline(always)]
fn finite3<S: Isa>(v: Vec3s<S>) -> Mask<S> {
    finite(v.x) & finite(v.y) & finite(v.z)
}

#[cfg(test)]
mod tests {
    use glam::{Vec3, vec3};

    use super::{Mesh, MeshError};
    use crate::lighting::random::Rng;

    /// `validate` one vertex at a time, as glam gives it: the reference for the lanes.
    fn validated_one_at_a_time(mesh: &mut Mesh) -> Result<(), MeshError> {
        for (vertex, (p, n)) in mesh.positions.iter().zip(&mut mesh.normals).enumerate() {
            if !p.is_finite() || !n.is_finite() {
                return Err(MeshError::NonFinite { vertex });
            }
            *n = n.try_normalize().ok_or(MeshError::ZeroNormal { vertex })?;
        }
        Ok(())
    }

    /// A coordinate of any size, and sometimes 0, a subnormal, infinite or NaN.
    fn coordinate(rng: &mut Rng, bad: bool) -> f32 {
        match rng.below(if bad { 8 } else { 6 }) {
            0 => 0.0,
            1 => rng.range(-1.0, 1.0) * 1e-30,
            2 => rng.range(-1.0, 1.0) * 1e15,
            6 => f32::INFINITY * rng.range(-1.0, 1.0).signum(),
            7 => f32::NAN,
            _ => rng.range(-3.0, 3.0),
        }
    }

    #[test]
    fn normals_made_unit_in_lanes_have_the_bits_of_one_at_a_time_and_the_same_errors() {
        let mut rng = Rng::new(17);
        let mut errors = 0;
        for case in 0..400 {
            let count = 1 + rng.below(60);
            // Most meshes are good; the others have a bad vertex somewhere (or several).
            let bad = case % 3 == 0;
            let mut mesh = Mesh::default();
            for _ in 0..count {
                let bad_here = bad && rng.below(count) < 2;
                let p = vec3(rng.range(-5.0, 5.0), coordinate(&mut rng, bad_here), 1.0);
                let n = Vec3::from(std::array::from_fn(|_| coordinate(&mut rng, bad_here)));
                mesh.push_vertex(p, n);
            }
            let face = mesh.next_face();
            mesh.push_triangle([0, 0, 0], face);
            let mut reference = mesh.clone();
            let expected = validated_one_at_a_time(&mut reference);
            let got = mesh.validate();
            assert_eq!(got, expected, "case {case}");
            errors += usize::from(got.is_err());
            if got.is_ok() {
                let bits = |m: &Mesh| {
                    (m.normals.iter())
                        .flat_map(|n| n.to_array().map(f32::to_bits))
                        .collect::<Vec<_>>()
                };
                assert_eq!(bits(&mesh), bits(&reference), "case {case}");
            }
        }
        // Both outcomes are exercised.
        assert!((40..360).contains(&errors), "{errors} meshes failed");
    }

    #[test]
    fn the_first_triangle_with_an_index_out_of_range_is_named() {
        let mut rng = Rng::new(5);
        for case in 0..200 {
            let vertices = 1 + rng.below(40) as u32;
            let mut mesh = Mesh::default();
            for _ in 0..vertices {
                mesh.push_vertex(Vec3::ONE, Vec3::Z);
            }
            let triangles = 1 + rng.below(50);
            // Half the meshes have bad indices: just past the last vertex, or far past it.
            let bad = case % 2 == 0;
            let mut first_bad = None;
            for t in 0..triangles {
                let face = mesh.next_face();
                let mut corners = [0; 3].map(|_| rng.below(vertices as usize) as u32);
                if bad && rng.below(triangles) < 2 {
                    corners[rng.below(3)] = [vertices, vertices + 1, u32::MAX][rng.below(3)];
                    first_bad.get_or_insert(t);
                }
                mesh.push_triangle(corners, face);
            }
            let expected = match first_bad {
                Some(triangle) => Err(MeshError::IndexOutOfRange { triangle }),
                None => Ok(()),
            };
            assert_eq!(mesh.validate(), expected, "case {case}");
        }
    }
}
