//! Probes that stick to the surface: a probe placed on a point of an object remembers
//! that point in the object's own coordinates ([`Anchor`]); when the camera moves, the
//! point is projected again and the document's probe position (`at`, a screen position,
//! as diagram files store it) follows. The renderer leaves a probe out where its point
//! has turned away or gone behind something (see [`super::render::Request::anchors`]).

use glam::{Mat4, Vec3};

use crate::Figure;
use crate::diagram::{self, Diagram, Disk, TransformSpec};
use crate::geometry::Transform;
use crate::shading::ProbeReadout;

/// The surface point a probe was placed on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Anchor {
    /// Index of the object.
    pub object: usize,
    /// The point in the object's coordinates (before its transform).
    pub local: Vec3,
    /// The probe position the anchor last wrote; a probe moved by anything else (typed,
    /// undone, loaded) loses its anchor.
    pub at: [f64; 2],
}

impl Anchor {
    /// The anchor of what a probe found on `figure` (at probe position `at`).
    pub fn from_readout(figure: &Figure, readout: &ProbeReadout, at: [f64; 2]) -> Option<Self> {
        let object = figure.objects.get(readout.object)?;
        let eye_to_object = (figure.camera.view_matrix() * object.transform.matrix()).inverse();
        let local = eye_to_object.transform_point3(readout.point.position);
        local.is_finite().then_some(Self {
            object: readout.object,
            local,
            at,
        })
    }

    /// The point in the world of `doc` (its object transform), if the object exists.
    pub fn world(&self, doc: &Diagram) -> Option<Vec3> {
        let spec = &doc.objects.get(self.object)?.transform;
        Some(model_matrix(spec).transform_point3(self.local))
    }

    /// The probe position (canvas units, kept on the canvas) where the point appears in
    /// `doc`, rounded as the document stores it; `None` if the point is behind the camera
    /// or `doc` cannot be resolved.
    pub fn project(&self, doc: &Diagram) -> Option<[f64; 2]> {
        let world = self.world(doc)?;
        let view = camera_only(doc)?;
        let screen = view.world_to_screen(world)?;
        let round = |v: f32, max: f32| (f64::from(v.clamp(0.0, max)) * 100.0).round() / 100.0;
        Some([round(screen.x, view.size.x), round(screen.y, view.size.y)])
    }
}

/// `doc` resolved without lights, objects or overlays: its camera and canvas, cheaply.
fn camera_only(doc: &Diagram) -> Option<Figure> {
    let bare = Diagram {
        lights: Vec::new(),
        objects: Vec::new(),
        probes: Vec::new(),
        labels: Vec::new(),
        explain: None,
        panels: Vec::new(),
        sweep: None,
        layout: None,
        ..doc.clone()
    };
    diagram::resolve(&bare, std::path::Path::new("."), &Disk).ok()
}

fn model_matrix(t: &TransformSpec) -> Mat4 {
    let v = |a: [f64; 3]| Vec3::new(a[0] as f32, a[1] as f32, a[2] as f32);
    Transform {
        translate: v(t.translate),
        rotate_deg: v(t.rotate_deg),
        scale: v(t.scale),
    }
    .matrix()
}

/// The light that contributes most to the colour at a probe (diffuse plus specular,
/// summed over the channels; where none does, the one facing the point most): the
/// light a new probe explains.
pub fn strongest_light(figure: &Figure, readout: &ProbeReadout) -> Option<usize> {
    let directed = |i: &usize| {
        !matches!(
            figure.lights.get(*i).map(|l| l.kind),
            Some(crate::lighting::LightKind::Ambient) | None
        )
    };
    let terms = &readout.explanation.lights;
    (0..terms.len()).filter(directed).max_by(|&a, &b| {
        let score = |i: usize| {
            let t = &terms[i];
            let shown = (t.diffuse + t.specular).element_sum();
            (shown, t.n_dot_l * t.attenuation * t.spot)
        };
        let (sa, sb) = (score(a), score(b));
        sa.0.total_cmp(&sb.0).then(sa.1.total_cmp(&sb.1))
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::app::edit::{default_diagram, orbit, zoom};
    use glam::Vec2;

    #[test]
    fn an_anchor_projects_back_where_it_was_found_and_follows_the_camera() {
        let mut doc = default_diagram();
        let figure = diagram::resolve(&doc, std::path::Path::new("."), &Disk).unwrap();
        let at = Vec2::new(280.0, 200.0);
        let readout = figure.probe_at(at).unwrap();
        let anchor = Anchor::from_readout(&figure, &readout, [280.0, 200.0]).unwrap();
        let back = anchor.project(&doc).unwrap();
        assert!((back[0] - 280.0).abs() < 0.02 && (back[1] - 200.0).abs() < 0.02);

        orbit(&mut doc.camera, 0.3, 0.1);
        zoom(&mut doc.camera, 0.8);
        let moved = anchor.project(&doc).unwrap();
        let figure = diagram::resolve(&doc, std::path::Path::new("."), &Disk).unwrap();
        let again = figure
            .probe_at(Vec2::new(moved[0] as f32, moved[1] as f32))
            .unwrap();
        let eye = figure
            .camera
            .view_matrix()
            .transform_point3(anchor.world(&doc).unwrap());
        assert!(
            again.point.position.distance(eye) < 0.01,
            "the re-projected probe lands on the same surface point"
        );
    }
}
