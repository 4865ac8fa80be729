//! Edits of the document the app's controls and view make, as plain functions on a
//! [`Diagram`]: each keeps the document valid for [`crate::diagram::resolve`] (it never
//! leaves a key that the new setting forbids).

use glam::{DQuat, DVec3, Vec2, Vec3};

use crate::Figure;
use crate::camera::Viewport;
use crate::diagram::{
    CameraSpec, CustomMaterial, Diagram, LightSpec, LightType, MaterialSpec, MeshSpec, ObjectSpec,
    ProbeSpec, ProjectionKind, ShadingSpec,
};
use crate::figure::Object;
use crate::geometry::ray_triangle;
use crate::lighting::{Material, PRESETS};

/// The scene the app opens with when there is no file and nothing remembered: a gold
/// sphere under an ambient and a point light whose handle is in view, with a probe on
/// the highlight's side.
pub fn default_diagram() -> Diagram {
    let mut ambient = LightSpec::new(LightType::Ambient);
    ambient.intensity = Some([0.3, 0.3, 0.3]);
    let mut point = LightSpec::new(LightType::Point);
    point.position = Some([-1.5, 1.4, 1.0]);
    let mut sphere = ObjectSpec::new(MeshSpec::Sphere {
        stacks: 32,
        slices: 64,
    });
    sphere.material = MaterialSpec::Preset("gold".to_owned());
    Diagram {
        canvas: crate::diagram::Canvas {
            width: 600.0,
            height: 440.0,
            background: "#ffffff".to_owned(),
        },
        camera: CameraSpec {
            eye: [0.0, 0.0, 4.5],
            target: [0.0, 0.35, 0.0],
            fov_y: 40.0,
            ..CameraSpec::default()
        },
        lights: vec![ambient, point],
        objects: vec![sphere],
        probes: vec![ProbeSpec {
            light: Some(1),
            ..ProbeSpec::new([265.0, 150.0])
        }],
        ..Diagram::default()
    }
}

/// Sets the shading mode, adding or removing the keys only some modes take.
pub fn set_shading(object: &mut ObjectSpec, shading: ShadingSpec) {
    object.shading = shading;
    if shading != ShadingSpec::Toon {
        object.levels = None;
    }
    if shading != ShadingSpec::TwoTone {
        object.threshold = None;
        object.colors = None;
    }
}

/// Changes a light's type, keeping the position, direction and colours that still apply.
pub fn set_light_type(light: &mut LightSpec, kind: LightType) {
    if light.kind == kind {
        return;
    }
    let old = light.clone();
    *light = LightSpec::new(kind);
    match kind {
        LightType::Ambient => {
            light.intensity = Some(old.ambient.or(old.intensity).unwrap_or([0.2; 3]));
            if light.intensity == Some([0.0; 3]) {
                light.intensity = Some([0.2; 3]);
            }
        }
        LightType::Directional => {
            light.direction = Some(old.direction.unwrap_or(toward_origin(old.position)));
        }
        LightType::Point => {
            light.position = Some(old.position.unwrap_or([3.0, 3.0, 5.0]));
            light.attenuation = old.attenuation;
        }
        LightType::Spot => {
            let position = old.position.unwrap_or([3.0, 3.0, 5.0]);
            light.position = Some(position);
            light.direction = Some(old.direction.unwrap_or(toward_origin(Some(position))));
            light.attenuation = old.attenuation;
            light.exponent = Some(old.exponent.unwrap_or(8.0));
            light.cutoff = Some(old.cutoff.unwrap_or(30.0));
        }
    }
    if kind != LightType::Ambient {
        light.ambient = old.ambient;
        light.diffuse = old.diffuse;
        light.specular = old.specular;
    }
}

fn toward_origin(position: Option<[f64; 3]>) -> [f64; 3] {
    let p = DVec3::from(position.unwrap_or([3.0, 3.0, 5.0]));
    (-p).try_normalize()
        .unwrap_or(DVec3::NEG_Z)
        .to_array()
        .map(short)
}

/// The coefficients a material spec stands for (presets looked up in the table; an
/// unknown name gives the default material, which the resolver reports anyway).
pub fn material_values(spec: &MaterialSpec) -> Material {
    match spec {
        MaterialSpec::Preset(name) => Material::preset(name).unwrap_or(Material::DEFAULT),
        MaterialSpec::Custom(c) => Material {
            ambient: to_vec3(c.ambient),
            diffuse: to_vec3(c.diffuse),
            specular: to_vec3(c.specular),
            shininess: c.shininess as f32,
        },
        MaterialSpec::PresetWith(o) => {
            let base = Material::preset(&o.preset).unwrap_or(Material::DEFAULT);
            Material {
                ambient: o.ambient.map_or(base.ambient, to_vec3),
                diffuse: o.diffuse.map_or(base.diffuse, to_vec3),
                specular: o.specular.map_or(base.specular, to_vec3),
                shininess: o.shininess.map_or(base.shininess, |n| n as f32),
            }
        }
    }
}

/// The material as explicit coefficients, ready to edit one of them.
pub fn custom_material(spec: &MaterialSpec) -> CustomMaterial {
    match spec {
        MaterialSpec::Custom(c) => c.clone(),
        MaterialSpec::Preset(_) | MaterialSpec::PresetWith(_) => {
            let m = material_values(spec);
            CustomMaterial {
                ambient: to_f64(m.ambient),
                diffuse: to_f64(m.diffuse),
                specular: to_f64(m.specular),
                shininess: f64::from(m.shininess),
            }
        }
    }
}

/// The preset names the material menu offers: `default` and the classic table.
pub fn preset_names() -> impl Iterator<Item = &'static str> {
    std::iter::once("default").chain(PRESETS.iter().map(|p| p.name))
}

fn to_vec3(v: [f64; 3]) -> Vec3 {
    Vec3::new(v[0] as f32, v[1] as f32, v[2] as f32)
}

fn to_f64(v: Vec3) -> [f64; 3] {
    [v.x, v.y, v.z].map(|c| short(f64::from(c)))
}

/// The shortest decimal that reads back as the same `f32` (the precision the resolver
/// reads every number at): 0.20725 for the `f32` 0.20725, whose exact value
/// 0.20724999904632568 a file would otherwise carry. Values the app computes go into the
/// document through this, so saved files hold no float noise.
pub fn short(v: f64) -> f64 {
    let single = v as f32;
    if single.is_finite() {
        single.to_string().parse().unwrap_or(v)
    } else {
        v
    }
}

/// Orbits the eye around the target: `yaw` about the up vector, `pitch` about the
/// camera's right axis (radians), stopping short of the poles.
pub fn orbit(camera: &mut CameraSpec, yaw: f64, pitch: f64) {
    let target = DVec3::from(camera.target);
    let up = DVec3::from(camera.up).try_normalize().unwrap_or(DVec3::Y);
    let offset = DVec3::from(camera.eye) - target;
    let turned = DQuat::from_axis_angle(up, yaw) * offset;
    let Some(right) = turned.cross(up).try_normalize() else {
        return;
    };
    let tilted = DQuat::from_axis_angle(right, pitch) * turned;
    let polar = tilted.angle_between(up);
    let limit = 2f64.to_radians();
    let result = if polar > limit && polar < std::f64::consts::PI - limit {
        tilted
    } else {
        turned
    };
    camera.eye = (target + result).to_array().map(short);
}

/// Zooms by `factor` (below 1 moves closer): the eye distance under perspective, the
/// visible height under orthographic projection.
pub fn zoom(camera: &mut CameraSpec, factor: f64) {
    match camera.projection {
        ProjectionKind::Perspective => {
            let target = DVec3::from(camera.target);
            let offset = DVec3::from(camera.eye) - target;
            let distance = offset.length();
            let wanted = (distance * factor).clamp(camera.near * 2.0, camera.far * 0.5);
            if distance > 0.0 {
                camera.eye = (target + offset * (wanted / distance))
                    .to_array()
                    .map(short);
            }
        }
        ProjectionKind::Orthographic => {
            camera.height = short((camera.height * factor).clamp(0.05, 1000.0));
        }
    }
}

/// Where a light's handle sits in the world: its position, or for a directional light
/// a point two units up-light of the camera target.
pub fn light_handle(light: &LightSpec, camera: &CameraSpec) -> Option<DVec3> {
    match light.kind {
        LightType::Ambient => None,
        LightType::Point | LightType::Spot => light.position.map(DVec3::from),
        LightType::Directional => {
            let direction = DVec3::from(light.direction?).try_normalize()?;
            Some(DVec3::from(camera.target) - direction * 2.0)
        }
    }
}

/// Moves a light's handle to the screen point `at` (canvas units of `figure`), keeping it
/// in the plane through its current place that faces the camera. Where that plane runs
/// through an object, a point or spot light comes forward along the pointer's ray to hover
/// in front of it instead. A directional light turns to shine from the new place towards
/// the target.
pub fn drag_light(light: &mut LightSpec, figure: &Figure, camera: &CameraSpec, at: Vec2) {
    let Some(handle) = light_handle(light, camera) else {
        return;
    };
    let viewport = Viewport::new(&figure.camera, figure.size);
    let (origin, direction) = viewport.screen_ray(at);
    let to_world = viewport.view.inverse();
    let origin = to_world.transform_point3(origin).as_dvec3();
    let direction = to_world.transform_vector3(direction).as_dvec3();
    let eye = DVec3::from(camera.eye);
    let forward = (DVec3::from(camera.target) - eye)
        .try_normalize()
        .unwrap_or(DVec3::NEG_Z);
    let denominator = direction.dot(forward);
    if denominator.abs() < 1e-9 {
        return;
    }
    // A handle behind the camera (or at the eye) is brought to the target's depth.
    let plane = if (handle - eye).dot(forward) > camera.near * 2.0 {
        handle
    } else {
        DVec3::from(camera.target)
    };
    let t = (plane - origin).dot(forward) / denominator;
    let t = match light.kind {
        LightType::Point | LightType::Spot => outside_objects(figure, origin, direction, t),
        _ => t,
    };
    let moved = origin + direction * t;
    let round = |v: DVec3| (v * 1000.0).round() / 1000.0;
    match light.kind {
        LightType::Point | LightType::Spot => light.position = Some(round(moved).to_array()),
        LightType::Directional => {
            if let Some(d) = (DVec3::from(camera.target) - moved).try_normalize() {
                light.direction = Some(round(d).to_array());
            }
        }
        LightType::Ambient => {}
    }
}

/// `t`, or a parameter nearer the eye on the ray `origin + t·direction` (world space)
/// where the point is outside every object: a light dragged into a closed object would
/// light only its inside, and the side facing the student would go dark.
///
/// A point is inside an object when the ray beyond it leaves the object's surface more
/// often than it enters it (triangles face outwards: the ray leaves through those facing
/// along it). A ray through an edge or a corner away from the silhouette meets each
/// triangle there the same way, all leaving or all entering, so this does not depend on
/// the ray missing the mesh's edges, as counting crossings would. An open mesh, such as a
/// floor, has no inside: a ray beyond a point above it enters it and never leaves.
///
/// An inside point moves to where the ray last entered the object before it, less a
/// quarter of the chord the ray cuts through the object, so that the light hovers in front
/// of the surface rather than on it; when the ray starts inside (the eye is in the
/// object), it stays.
fn outside_objects(figure: &Figure, origin: DVec3, direction: DVec3, t: f64) -> f64 {
    let crossings: Vec<Vec<Crossing>> = (figure.objects.iter())
        .map(|object| ray_crossings(object, origin, direction))
        .collect();
    let mut t = t;
    // Moving out of one object can land inside another one in front of it: up to one
    // step per object, each towards the eye.
    for _ in 0..figure.objects.len() {
        let inside = crossings.iter().find_map(|hits| {
            let beyond = hits.iter().filter(|h| h.t > t);
            let leaving = beyond.clone().filter(|h| !h.entering).count();
            if leaving <= beyond.clone().count() - leaving {
                return None;
            }
            let exit = (beyond.filter(|h| !h.entering).map(|h| h.t)).min_by(f64::total_cmp)?;
            let entry = (hits.iter().filter(|h| h.entering && h.t <= t))
                .map(|h| h.t)
                .max_by(f64::total_cmp)?;
            (entry > 0.0).then_some((entry, exit))
        });
        let Some((entry, exit)) = inside else {
            break;
        };
        // Never as far as the eye, however long the chord.
        t = (entry - (exit - entry) * 0.25).max(entry * 0.5);
    }
    t
}

/// Where a line meets one of an object's triangles.
#[derive(Clone, Copy, Debug)]
struct Crossing {
    /// The line's parameter there.
    t: f64,
    /// Whether the line goes into the object there: against the triangle's outward side.
    entering: bool,
}

/// Where the line `origin + t·direction` (world space) meets the triangles of `object`,
/// on both sides of `origin`, in mesh order. Points on a triangle's edges count, so a line
/// through an edge meets both triangles that share it.
fn ray_crossings(object: &Object, origin: DVec3, direction: DVec3) -> Vec<Crossing> {
    let model = object.transform.matrix();
    let world: Vec<Vec3> = (object.mesh.positions.iter())
        .map(|&p| model.transform_point3(p))
        .collect();
    let (origin, direction) = (origin.as_vec3(), direction.as_vec3());
    (object.mesh.triangles.iter())
        .filter_map(|t| ray_triangle(origin, direction, t.map(|i| world[i as usize])))
        .map(|(t, entering)| Crossing {
            t: f64::from(t),
            entering,
        })
        .collect()
}

/// Where "Add light" puts a new light: up and to the left in the view, a third of the way
/// from the target to the eye, so that its handle is on screen and it lights the side
/// of the object that faces the camera.
pub fn new_light_position(camera: &CameraSpec) -> [f64; 3] {
    let eye = DVec3::from(camera.eye);
    let target = DVec3::from(camera.target);
    let offset = eye - target;
    let forward = (-offset).try_normalize().unwrap_or(DVec3::NEG_Z);
    let up_hint = DVec3::from(camera.up).try_normalize().unwrap_or(DVec3::Y);
    let right = forward.cross(up_hint).try_normalize().unwrap_or(DVec3::X);
    let up = right.cross(forward);
    let place = target + offset / 3.0;
    // Half the visible height at that depth, under either projection.
    let half_height = match camera.projection {
        ProjectionKind::Perspective => {
            (offset.length() * 2.0 / 3.0) * (camera.fov_y.to_radians() * 0.5).tan()
        }
        ProjectionKind::Orthographic => camera.height * 0.5,
    };
    let position = place + (up * 0.55 - right * 0.55) * half_height;
    position.to_array().map(|c| (c * 1000.0).round() / 1000.0)
}

/// Puts the probe at `at` (canvas units) explaining light `light`, keeping its other
/// settings; creates it if the document has none.
pub fn place_probe(doc: &mut Diagram, at: Vec2, light: Option<usize>) {
    let at = [
        (f64::from(at.x) * 100.0).round() / 100.0,
        (f64::from(at.y) * 100.0).round() / 100.0,
    ];
    match doc.probes.first_mut() {
        Some(probe) => {
            probe.at = at;
            if light.is_some() {
                probe.light = light;
            }
        }
        None => doc.probes.push(ProbeSpec {
            light,
            ..ProbeSpec::new(at)
        }),
    }
}

/// The three documents of compare mode: every object flat, Gouraud and Phong shaded.
pub fn compare_documents(doc: &Diagram) -> Vec<Diagram> {
    [ShadingSpec::Flat, ShadingSpec::Gouraud, ShadingSpec::Phong]
        .into_iter()
        .map(|shading| {
            let mut variant = doc.clone();
            variant.title = None;
            for object in &mut variant.objects {
                set_shading(object, shading);
            }
            variant
        })
        .collect()
}

/// The index of the light a probe explains: its `light`, else the first non-ambient one.
pub fn probe_light(doc: &Diagram) -> Option<usize> {
    let chosen = doc.probes.first().and_then(|p| p.light);
    chosen.or_else(|| doc.lights.iter().position(|l| l.kind != LightType::Ambient))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diagram::{Disk, resolve};

    #[test]
    fn every_light_type_change_resolves() {
        let types = [
            LightType::Ambient,
            LightType::Directional,
            LightType::Point,
            LightType::Spot,
        ];
        for from in types {
            for to in types {
                let mut doc = default_diagram();
                doc.probes.clear();
                set_light_type(&mut doc.lights[1], from);
                set_light_type(&mut doc.lights[1], to);
                assert_eq!(doc.lights[1].kind, to);
                resolve(&doc, std::path::Path::new("."), &Disk)
                    .unwrap_or_else(|e| panic!("{from:?} → {to:?}: {}", e.message));
            }
        }
    }

    #[test]
    fn orbit_keeps_the_distance_and_zoom_scales_it() {
        let mut camera = CameraSpec::default();
        orbit(&mut camera, 0.7, 0.3);
        let eye = DVec3::from(camera.eye);
        // Coordinates are kept at f32 precision, the precision figures are drawn at.
        assert!((eye.length() - 5.0).abs() < 1e-6);
        assert!(eye.x.abs() > 1.0 && eye.y > 0.5);
        zoom(&mut camera, 0.5);
        assert!((DVec3::from(camera.eye).length() - 2.5).abs() < 1e-6);
    }

    #[test]
    fn a_dragged_light_lands_under_the_pointer() {
        let mut doc = default_diagram();
        let figure = resolve(&doc, std::path::Path::new("."), &Disk).unwrap();
        let at = Vec2::new(100.0, 80.0);
        let camera = doc.camera.clone();
        let before = DVec3::from(doc.lights[1].position.unwrap());
        drag_light(&mut doc.lights[1], &figure, &camera, at);
        let moved = DVec3::from(doc.lights[1].position.unwrap());
        let screen = figure.world_to_screen(moved.as_vec3()).unwrap();
        assert!((screen - at).length() < 0.25, "{screen}");
        let (eye, target) = (DVec3::from(camera.eye), DVec3::from(camera.target));
        let forward = (target - eye).normalize();
        assert!(
            // Positions are rounded to 1/1000 for the document.
            ((moved - eye).dot(forward) - (before - eye).dot(forward)).abs() < 2e-3,
            "stays in the plane facing the camera: {moved}"
        );
    }

    /// The light's depth along the view direction of `camera`.
    fn view_depth(camera: &CameraSpec, p: DVec3) -> f64 {
        let (eye, target) = (DVec3::from(camera.eye), DVec3::from(camera.target));
        (p - eye).dot((target - eye).normalize())
    }

    #[test]
    fn a_light_dragged_over_a_sphere_hovers_in_front_of_it() {
        let mut doc = default_diagram();
        // In the plane through the sphere's centre, which the drag keeps.
        doc.lights[1].position = Some([-1.5, 1.4, 0.0]);
        let figure = resolve(&doc, std::path::Path::new("."), &Disk).unwrap();
        let camera = doc.camera.clone();
        let centre = figure.world_to_screen(Vec3::ZERO).unwrap();
        drag_light(&mut doc.lights[1], &figure, &camera, centre);
        let moved = DVec3::from(doc.lights[1].position.unwrap());
        let screen = figure.world_to_screen(moved.as_vec3()).unwrap();
        assert!(
            (screen - centre).length() < 0.25,
            "under the pointer: {screen}"
        );
        // The ray from the eye through the centre enters the unit sphere at z = 1 and
        // leaves at z = −1 (up to its facets); a quarter of that chord in front.
        assert!(moved.z > 1.0, "in front of the sphere: {moved}");
        assert!((moved.length() - 1.5).abs() < 0.01, "{moved}");
        // Beside the sphere the drag keeps the plane it now has.
        let beside = figure.world_to_screen(Vec3::new(1.6, 0.0, 1.5)).unwrap();
        let depth = view_depth(&camera, moved);
        drag_light(&mut doc.lights[1], &figure, &camera, beside);
        let moved = DVec3::from(doc.lights[1].position.unwrap());
        assert!((view_depth(&camera, moved) - depth).abs() < 2e-3, "{moved}");
    }

    #[test]
    fn a_light_over_a_floor_keeps_its_plane() {
        let mut doc = default_diagram();
        doc.objects[0] = ObjectSpec::new(MeshSpec::Plane { divisions: 4 });
        doc.objects[0].transform.scale = [4.0; 3];
        doc.objects[0].transform.translate = [0.0, -1.0, 0.0];
        doc.lights[1].position = Some([-1.5, 1.4, 0.0]);
        let figure = resolve(&doc, std::path::Path::new("."), &Disk).unwrap();
        let camera = doc.camera.clone();
        let before = view_depth(&camera, DVec3::from(doc.lights[1].position.unwrap()));
        // Above the floor, which the ray beyond the light crosses once.
        let at = figure.world_to_screen(Vec3::new(0.3, 0.5, 0.0)).unwrap();
        drag_light(&mut doc.lights[1], &figure, &camera, at);
        let moved = DVec3::from(doc.lights[1].position.unwrap());
        assert!(
            (view_depth(&camera, moved) - before).abs() < 2e-3,
            "{moved}"
        );
    }
}
