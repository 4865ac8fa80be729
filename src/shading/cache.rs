//! Overlays kept from one lowering to the next.

use std::sync::Arc;

use glam::Vec2;

use crate::camera::Camera;
use crate::display::{ShadingMode, Shape};
use crate::figure::{Edges, Figure, NormalArrows, Object};
use crate::geometry::{Mesh, Transform};

use super::topology::Topology;

/// The overlays of a figure that follow from its geometry and camera alone (edge lines,
/// intersection curves, normal arrows), kept with what they were found for. Lowering with
/// the same cache after a change to the lights or materials only (a light dragged in the
/// app) reuses them: for a figure with edges they are most of the lowering's work. Any
/// other change finds them again, but keeps each mesh's edge topology, which follows from
/// the mesh alone (the camera orbited). (epaint keeps a laid-out text in the same way, for
/// as long as the text and its font are the same.)
#[derive(Clone, Debug, Default)]
pub struct OverlayCache {
    held: Option<(Geometry, Vec<Shape>)>,
    topologies: Topologies,
}

impl OverlayCache {
    /// Whether lowering `figure` with this cache reuses the overlays it holds.
    pub fn holds(&self, figure: &Figure) -> bool {
        self.held
            .as_ref()
            .is_some_and(|(geometry, _)| geometry.is_of(figure))
    }

    /// How many meshes' topologies it keeps.
    pub fn kept_topologies(&self) -> usize {
        self.topologies.0.len()
    }

    /// The overlays of `figure`: those held, if found for the same geometry, else
    /// `find(topologies)`, which are then held; only the topologies of the figure's meshes
    /// are kept.
    pub(super) fn overlays(
        &mut self,
        figure: &Figure,
        find: impl FnOnce(&mut Topologies) -> Vec<Shape>,
    ) -> Vec<Shape> {
        if let Some((geometry, shapes)) = &self.held
            && geometry.is_of(figure)
        {
            return shapes.clone();
        }
        let shapes = find(&mut self.topologies);
        let used = |mesh: &Arc<Mesh>| figure.objects.iter().any(|o| Arc::ptr_eq(&o.mesh, mesh));
        self.topologies.0.retain(|(mesh, _)| used(mesh));
        self.held = Some((Geometry::of(figure), shapes.clone()));
        shapes
    }
}

/// The edge topology of each mesh the overlays were last found for, by mesh identity.
#[derive(Clone, Debug, Default)]
pub(super) struct Topologies(Vec<(Arc<Mesh>, Arc<Topology>)>);

impl Topologies {
    /// The topology of `mesh`: the one kept, or found now and kept.
    pub fn of(&mut self, mesh: &Arc<Mesh>) -> Arc<Topology> {
        if let Some((_, topology)) = self.0.iter().find(|(m, _)| Arc::ptr_eq(m, mesh)) {
            return Arc::clone(topology);
        }
        let topology = Arc::new(Topology::new(mesh));
        self.0.push((Arc::clone(mesh), Arc::clone(&topology)));
        topology
    }
}

/// What a figure's geometric overlays depend on: the canvas, the camera and every
/// object's geometry (its mesh, held so that the comparison by address stays sound,
/// placement, shading mode and overlay styles). Lights and materials are left out.
#[derive(Clone, Debug)]
struct Geometry {
    size: Vec2,
    camera: Camera,
    objects: Vec<ObjectGeometry>,
}

#[derive(Clone, Debug)]
struct ObjectGeometry {
    mesh: Arc<Mesh>,
    transform: Transform,
    shading: ShadingMode,
    edges: Vec<Edges>,
    normals: Option<NormalArrows>,
}

impl Geometry {
    fn of(figure: &Figure) -> Self {
        let object = |o: &Object| ObjectGeometry {
            mesh: Arc::clone(&o.mesh),
            transform: o.transform,
            shading: o.shading,
            edges: o.edges.clone(),
            normals: o.normals.clone(),
        };
        Self {
            size: figure.size,
            camera: figure.camera,
            objects: figure.objects.iter().map(object).collect(),
        }
    }

    fn is_of(&self, figure: &Figure) -> bool {
        let same = |held: &ObjectGeometry, o: &Object| {
            Arc::ptr_eq(&held.mesh, &o.mesh)
                && held.transform == o.transform
                && held.shading == o.shading
                && held.edges == o.edges
                && held.normals == o.normals
        };
        self.size == figure.size
            && self.camera == figure.camera
            && self.objects.len() == figure.objects.len()
            && self
                .objects
                .iter()
                .zip(&figure.objects)
                .all(|(h, o)| same(h, o))
    }
}
