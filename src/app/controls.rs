//! The control panel: every widget edits the [`Diagram`] document directly, through the
//! helpers of [`super::edit`] where a change must add or drop keys. Each control has a
//! one-sentence tooltip in the lecture's vocabulary.

use eframe::egui::{self, Ui};

use super::edit;
use crate::diagram::{
    Diagram, EdgeKind, EdgesSpec, LightSpec, LightType, MaterialSpec, MeshSpec, NormalsAtSpec,
    ObjectSpec, ProjectionKind, ReflectionSpec, ShadingSpec, ShowNormalsSpec,
};
use crate::display::Color;
use crate::figure::Vector;

/// Which object and light the controls edit.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Selection {
    /// Index into `objects`.
    pub object: usize,
}

/// The shading modes with their button labels and tooltips.
pub const SHADING_MODES: [(ShadingSpec, &str, &str); 5] = [
    (
        ShadingSpec::Flat,
        "Flat",
        "Flat shading evaluates the model once per face, at its centroid with the face normal (key F).",
    ),
    (
        ShadingSpec::Gouraud,
        "Gouraud",
        "Gouraud shading evaluates the model at the vertices and interpolates the colours across each triangle (key G).",
    ),
    (
        ShadingSpec::Phong,
        "Phong",
        "Phong shading interpolates the normal and evaluates the model at every pixel (key P).",
    ),
    (
        ShadingSpec::Toon,
        "Toon",
        "Toon shading quantizes the diffuse term N·L into a few flat bands (key T).",
    ),
    (
        ShadingSpec::TwoTone,
        "Two-tone",
        "Two-tone shading paints one colour where N·L exceeds a threshold and another elsewhere (key W).",
    ),
];

/// Shows all controls; returns nothing because every edit goes into `doc`.
pub fn controls(ui: &mut Ui, doc: &mut Diagram, selection: &mut Selection) {
    egui::CollapsingHeader::new("Scene")
        .default_open(true)
        .show(ui, |ui| scene(ui, doc));
    if doc.objects.is_empty() {
        if ui
            .button("Add a sphere")
            .on_hover_text("The scene has no object; add a sphere to light.")
            .clicked()
        {
            doc.objects.push(ObjectSpec::new(MeshSpec::Sphere {
                stacks: 32,
                slices: 64,
            }));
        }
    } else {
        selection.object = selection.object.min(doc.objects.len() - 1);
        if doc.objects.len() > 1 {
            egui::ComboBox::from_label("Object")
                .selected_text(format!("object {}", selection.object + 1))
                .show_ui(ui, |ui| {
                    for i in 0..doc.objects.len() {
                        ui.selectable_value(&mut selection.object, i, format!("object {}", i + 1));
                    }
                })
                .response
                .on_hover_text("Which object of the scene the controls below edit.");
        }
        let object = &mut doc.objects[selection.object];
        egui::CollapsingHeader::new("Mesh")
            .default_open(true)
            .show(ui, |ui| mesh(ui, object));
        egui::CollapsingHeader::new("Shading")
            .default_open(true)
            .show(ui, |ui| shading(ui, object));
        egui::CollapsingHeader::new("Material")
            .default_open(true)
            .show(ui, |ui| material(ui, object));
        egui::CollapsingHeader::new("Overlays")
            .default_open(true)
            .show(ui, |ui| overlays(ui, object));
    }
    egui::CollapsingHeader::new("Lights")
        .default_open(true)
        .show(ui, |ui| lights(ui, doc));
    egui::CollapsingHeader::new("Probe")
        .default_open(true)
        .show(ui, |ui| probe(ui, doc));
}

fn scene(ui: &mut Ui, doc: &mut Diagram) {
    ui.horizontal_wrapped(|ui| {
        ui.label("Canvas");
        ui.add(
            egui::DragValue::new(&mut doc.canvas.width)
                .range(16.0..=4096.0)
                .speed(2.0)
                .suffix(" w"),
        )
        .on_hover_text("Width of the figure in canvas units (pixels of the exported PNG).");
        ui.add(
            egui::DragValue::new(&mut doc.canvas.height)
                .range(16.0..=4096.0)
                .speed(2.0)
                .suffix(" h"),
        )
        .on_hover_text("Height of the figure in canvas units.");
    });
    ui.horizontal_wrapped(|ui| {
        let mut transparent = doc.canvas.background == "transparent";
        if ui
            .checkbox(&mut transparent, "Transparent")
            .on_hover_text("Leave the background empty, for figures placed on coloured slides.")
            .changed()
        {
            doc.canvas.background = if transparent {
                "transparent".to_owned()
            } else {
                "#ffffff".to_owned()
            };
        }
        if !transparent {
            let mut bytes =
                Color::from_hex(&doc.canvas.background).map_or([255; 3], |c| [c.r, c.g, c.b]);
            ui.label("Background");
            if ui
                .color_edit_button_srgb(&mut bytes)
                .on_hover_text("The colour behind the objects.")
                .changed()
            {
                doc.canvas.background = Color::rgb(bytes[0], bytes[1], bytes[2]).to_hex();
            }
        }
    });
    let camera = &mut doc.camera;
    ui.horizontal_wrapped(|ui| {
        ui.label("Projection");
        ui.selectable_value(
            &mut camera.projection,
            ProjectionKind::Perspective,
            "Perspective",
        )
        .on_hover_text("A pinhole camera: distant things look smaller.");
        ui.selectable_value(
            &mut camera.projection,
            ProjectionKind::Orthographic,
            "Orthographic",
        )
        .on_hover_text("Parallel projection: V is the same at every point.");
    });
    match camera.projection {
        ProjectionKind::Perspective => ui
            .add(egui::Slider::new(&mut camera.fov_y, 5.0..=120.0).text("Field of view"))
            .on_hover_text("The vertical opening angle of the perspective camera, in degrees."),
        ProjectionKind::Orthographic => ui
            .add(
                egui::Slider::new(&mut camera.height, 0.2..=20.0)
                    .logarithmic(true)
                    .text("View height"),
            )
            .on_hover_text("How many world units the orthographic view shows from bottom to top."),
    };
    ui.label(
        "Drag the view to orbit, scroll to zoom, drag a light's circle to move it, click the object to probe it.",
    );
    ui.weak("Keys: F G P T W shading modes · B Phong/Blinn · C compare · Ctrl+Z undo · Ctrl+Shift+Z redo · Ctrl+O open · Ctrl+S save · Ctrl+E export");
}

fn mesh_name(mesh: &MeshSpec) -> &'static str {
    match mesh {
        MeshSpec::Sphere { .. } => "Sphere",
        MeshSpec::Icosphere { .. } => "Icosphere",
        MeshSpec::Cube => "Cube",
        MeshSpec::Torus { .. } => "Torus",
        MeshSpec::Cylinder { .. } => "Cylinder",
        MeshSpec::Plane { .. } => "Plane",
        MeshSpec::Teapot { .. } => "Teapot",
        MeshSpec::Obj(_) => "OBJ file",
    }
}

fn mesh(ui: &mut Ui, object: &mut ObjectSpec) {
    let choices = [
        MeshSpec::Sphere {
            stacks: 32,
            slices: 64,
        },
        MeshSpec::Icosphere { subdivisions: 3 },
        MeshSpec::Cube,
        MeshSpec::Torus {
            major: 0.7,
            minor: 0.3,
            rings: 64,
            sides: 32,
        },
        MeshSpec::Cylinder { slices: 64 },
        MeshSpec::Plane { divisions: 8 },
        MeshSpec::Teapot { subdivisions: 10 },
        MeshSpec::Obj(String::new()),
    ];
    egui::ComboBox::from_label("Mesh")
        .selected_text(mesh_name(&object.mesh))
        .show_ui(ui, |ui| {
            for choice in choices {
                let name = mesh_name(&choice);
                let current = mesh_name(&object.mesh) == name;
                if ui.selectable_label(current, name).clicked() && !current {
                    object.mesh = choice;
                    if !matches!(object.mesh, MeshSpec::Obj(_)) {
                        object.normals = None;
                    }
                }
            }
        })
        .response
        .on_hover_text(
            "The surface being lit; coarse meshes show the shading modes' differences best.",
        );
    let count = |ui: &mut Ui,
                 value: &mut u32,
                 range: std::ops::RangeInclusive<u32>,
                 name: &str,
                 tip: &str| {
        ui.add(egui::Slider::new(value, range).text(name))
            .on_hover_text(tip);
    };
    match &mut object.mesh {
        MeshSpec::Sphere { stacks, slices } => {
            count(
                ui,
                stacks,
                2..=128,
                "Stacks",
                "Bands of the UV sphere from pole to pole.",
            );
            count(
                ui,
                slices,
                3..=256,
                "Slices",
                "Segments of the UV sphere around its axis.",
            );
        }
        MeshSpec::Icosphere { subdivisions } => count(
            ui,
            subdivisions,
            0..=6,
            "Subdivisions",
            "Times each triangle of the icosahedron is split in four.",
        ),
        MeshSpec::Torus {
            major,
            minor,
            rings,
            sides,
        } => {
            count(
                ui,
                rings,
                3..=256,
                "Rings",
                "Segments around the torus ring.",
            );
            count(ui, sides, 3..=128, "Sides", "Segments around the tube.");
            ui.add(egui::Slider::new(major, 0.1..=1.5).text("Ring radius"))
                .on_hover_text("Distance from the centre of the torus to the centre of the tube.");
            ui.add(egui::Slider::new(minor, 0.05..=1.0).text("Tube radius"))
                .on_hover_text("Radius of the tube.");
        }
        MeshSpec::Cylinder { slices } => {
            count(ui, slices, 3..=256, "Slices", "Sides of the cylinder.");
        }
        MeshSpec::Plane { divisions } => {
            count(
                ui,
                divisions,
                1..=64,
                "Divisions",
                "Quads along each side of the plane.",
            );
        }
        MeshSpec::Obj(path) => {
            ui.horizontal_wrapped(|ui| {
                ui.label("OBJ path");
                ui.text_edit_singleline(path).on_hover_text(
                    "An OBJ file, relative to the diagram file; or drop one on the window.",
                );
            });
        }
        MeshSpec::Cube | MeshSpec::Teapot { .. } => {}
    }
}

fn shading(ui: &mut Ui, object: &mut ObjectSpec) {
    ui.horizontal_wrapped(|ui| {
        for (mode, name, tip) in SHADING_MODES {
            if ui
                .selectable_label(object.shading == mode, name)
                .on_hover_text(tip)
                .clicked()
            {
                edit::set_shading(object, mode);
            }
        }
    });
    match object.shading {
        ShadingSpec::Toon => {
            let mut levels = object.levels.unwrap_or(3);
            if ui
                .add(egui::Slider::new(&mut levels, 1..=12).text("Toon levels"))
                .on_hover_text("How many flat bands the diffuse term N·L is quantized into.")
                .changed()
            {
                object.levels = Some(levels);
            }
        }
        ShadingSpec::TwoTone => {
            let mut threshold = object.threshold.unwrap_or(0.5);
            if ui
                .add(egui::Slider::new(&mut threshold, -1.0..=1.0).text("Threshold"))
                .on_hover_text("The value of N·L above which a point gets the lit colour.")
                .changed()
            {
                object.threshold = Some(threshold);
            }
            let mut colors = object
                .colors
                .clone()
                .unwrap_or(["#ffff00".to_owned(), "#ff0000".to_owned()]);
            let mut changed = false;
            ui.horizontal_wrapped(|ui| {
                for (i, name) in ["Lit", "Unlit"].into_iter().enumerate() {
                    ui.label(name);
                    let mut bytes = Color::from_hex(&colors[i]).map_or([0; 3], |c| [c.r, c.g, c.b]);
                    if ui
                        .color_edit_button_srgb(&mut bytes)
                        .on_hover_text("The two flat colours of two-tone shading.")
                        .changed()
                    {
                        colors[i] = Color::rgb(bytes[0], bytes[1], bytes[2]).to_hex();
                        changed = true;
                    }
                }
            });
            if changed {
                object.colors = Some(colors);
            }
        }
        _ => {}
    }
    ui.horizontal_wrapped(|ui| {
        ui.label("Reflection");
        ui.selectable_value(&mut object.reflection, ReflectionSpec::Phong, "R·V (Phong)")
            .on_hover_text(
                "The highlight measures how close the mirror direction R comes to the viewer V.",
            );
        ui.selectable_value(
            &mut object.reflection,
            ReflectionSpec::BlinnPhong,
            "N·H (Blinn-Phong)",
        )
        .on_hover_text(
            "The highlight measures how close the halfway vector H comes to the normal N (key B).",
        );
    });
}

/// A colour button for a linear triple with the file's 1/255 meaning; writes back only
/// when the user picks a colour, so untouched values keep their precision.
/// Which edges each checkbox toggles, with its tooltip.
const EDGE_KINDS: [(EdgeKind, &str, &str); 5] = [
    (
        EdgeKind::Silhouette,
        "Silhouette",
        "Outline where front-facing and back-facing triangles meet, as a cel drawing has it.",
    ),
    (
        EdgeKind::Creases,
        "Creases",
        "Edges where neighbouring faces bend by more than the crease angle.",
    ),
    (
        EdgeKind::Wireframe,
        "Wireframe",
        "Every triangle edge: the triangles Gouraud shading interpolates over.",
    ),
    (
        EdgeKind::Boundary,
        "Boundary",
        "Edges of one triangle only: the rim of an open mesh.",
    ),
    (
        EdgeKind::Intersections,
        "Intersections",
        "Where the object passes through itself or another object.",
    ),
];

/// What the normals menu offers: none, or one of the places they are drawn at.
const NORMALS_AT: [(Option<NormalsAtSpec>, &str, &str); 4] = [
    (None, "None", "Draw no normals."),
    (
        Some(NormalsAtSpec::Vertex),
        "Vertex",
        "The normal each vertex stores: a cube's corner, split per face, shows three.",
    ),
    (
        Some(NormalsAtSpec::Averaged),
        "Averaged",
        "One normal per shared vertex, the faces' normals averaged.",
    ),
    (
        Some(NormalsAtSpec::Face),
        "Face",
        "One normal per face, at its centroid: what flat shading uses.",
    ),
];

/// The overlays drawn on the object: its edges and its normals. They are keys of the
/// document, so the figure the app shows and the file `shadelab render` draws agree.
fn overlays(ui: &mut Ui, object: &mut ObjectSpec) {
    ui.horizontal_wrapped(|ui| {
        ui.label("Edges");
        for (kind, name, tip) in EDGE_KINDS {
            let mut on = object.edges.iter().any(|e| e.show.contains(&kind));
            if ui.checkbox(&mut on, name).on_hover_text(tip).changed() {
                set_edge(object, kind, on);
            }
        }
    });
    let current = object.show_normals.as_ref().map(|n| n.at);
    let name = NORMALS_AT
        .iter()
        .find(|(at, ..)| *at == current)
        .map_or("None", |(_, name, _)| *name);
    egui::ComboBox::from_label("Normals")
        .selected_text(name)
        .show_ui(ui, |ui| {
            for (at, name, tip) in NORMALS_AT {
                if ui
                    .selectable_label(current == at, name)
                    .on_hover_text(tip)
                    .clicked()
                {
                    object.show_normals = at.map(|at| ShowNormalsSpec {
                        at,
                        ..object.show_normals.clone().unwrap_or_default()
                    });
                }
            }
        })
        .response
        .on_hover_text("The mesh's normals as arrows, the ones lighting uses.");
}

/// Turns one kind of edge on or off: in the first `edges` table that shows it (or the
/// first table, when turning it on); a table left showing nothing is removed.
fn set_edge(object: &mut ObjectSpec, kind: EdgeKind, on: bool) {
    if on {
        match object.edges.first_mut() {
            Some(first) => first.show.push(kind),
            None => object.edges.push(EdgesSpec {
                show: vec![kind],
                width: None,
                color: None,
                crease_angle: None,
                wireframe: None,
                hidden: None,
            }),
        }
    } else {
        for edges in &mut object.edges {
            edges.show.retain(|k| *k != kind);
        }
        object.edges.retain(|e| !e.show.is_empty());
    }
}

fn rgb_edit(ui: &mut Ui, name: &str, value: &mut [f64; 3], tip: &str) -> bool {
    let q = |c: f64| (c.clamp(0.0, 1.0) * 255.0).round() as u8;
    let mut bytes = [q(value[0]), q(value[1]), q(value[2])];
    let mut changed = false;
    ui.horizontal_wrapped(|ui| {
        ui.label(name);
        if ui
            .color_edit_button_srgb(&mut bytes)
            .on_hover_text(tip)
            .changed()
        {
            *value = bytes.map(|b| edit::short(f64::from(b) / 255.0));
            changed = true;
        }
        ui.label(format!("{:.3} {:.3} {:.3}", value[0], value[1], value[2]));
    });
    changed
}

fn material(ui: &mut Ui, object: &mut ObjectSpec) {
    let current = match &object.material {
        MaterialSpec::Preset(name) => name.clone(),
        MaterialSpec::Custom(_) | MaterialSpec::PresetWith(_) => "custom".to_owned(),
    };
    egui::ComboBox::from_label("Preset")
        .selected_text(current.replace('_', " "))
        .show_ui(ui, |ui| {
            for name in edit::preset_names() {
                if ui
                    .selectable_label(current == name, name.replace('_', " "))
                    .clicked()
                {
                    object.material = MaterialSpec::Preset(name.to_owned());
                }
            }
        })
        .response
        .on_hover_text("Coefficients from the classic OpenGL material table.");
    let mut custom = edit::custom_material(&object.material);
    let mut changed = false;
    changed |= rgb_edit(
        ui,
        "ka",
        &mut custom.ambient,
        "Ambient reflection coefficient: the fraction of ambient light La the surface reflects.",
    );
    changed |= rgb_edit(
        ui,
        "kd",
        &mut custom.diffuse,
        "Diffuse reflection coefficient: the fraction of light scattered equally in all directions (Lambert).",
    );
    changed |= rgb_edit(
        ui,
        "ks",
        &mut custom.specular,
        "Specular reflection coefficient: the fraction of light reflected around the mirror direction.",
    );
    changed |= ui
        .add(
            egui::Slider::new(&mut custom.shininess, 1.0..=1000.0)
                .logarithmic(true)
                .text("Shininess"),
        )
        .on_hover_text("The specular exponent n: larger values give a smaller, sharper highlight.")
        .changed();
    if changed {
        object.material = MaterialSpec::Custom(custom);
    }
}

fn light_type_name(kind: LightType) -> &'static str {
    match kind {
        LightType::Ambient => "ambient",
        LightType::Directional => "directional",
        LightType::Point => "point",
        LightType::Spot => "spot",
    }
}

fn lights(ui: &mut Ui, doc: &mut Diagram) {
    let mut remove = None;
    for (i, light) in doc.lights.iter_mut().enumerate() {
        ui.push_id(("light", i), |ui| {
            ui.horizontal_wrapped(|ui| {
                ui.strong(format!("Light {}", i + 1));
                egui::ComboBox::from_id_salt("type")
                    .selected_text(light_type_name(light.kind))
                    .show_ui(ui, |ui| {
                        for kind in [
                            LightType::Ambient,
                            LightType::Directional,
                            LightType::Point,
                            LightType::Spot,
                        ] {
                            if ui
                                .selectable_label(light.kind == kind, light_type_name(kind))
                                .clicked()
                            {
                                edit::set_light_type(light, kind);
                            }
                        }
                    })
                    .response
                    .on_hover_text("Ambient light comes from everywhere; directional from infinitely far; point from a place; spot from a place within a cone.");
                if ui
                    .small_button("Remove")
                    .on_hover_text("Delete this light.")
                    .clicked()
                {
                    remove = Some(i);
                }
            });
            light_controls(ui, light);
        });
        ui.separator();
    }
    if let Some(i) = remove {
        doc.lights.remove(i);
        for probe in &mut doc.probes {
            probe.light = probe.light.filter(|&l| l < doc.lights.len());
        }
    }
    if ui
        .button("Add light")
        .on_hover_text(
            "Add a white point light in view, up and to the left, in front of the object.",
        )
        .clicked()
    {
        let mut light = LightSpec::new(LightType::Point);
        light.position = Some(edit::new_light_position(&doc.camera));
        doc.lights.push(light);
    }
}

fn light_controls(ui: &mut Ui, light: &mut LightSpec) {
    let vector = |ui: &mut Ui, name: &str, v: &mut [f64; 3], tip: &str| {
        ui.horizontal_wrapped(|ui| {
            ui.label(name);
            for c in v.iter_mut() {
                ui.add(egui::DragValue::new(c).speed(0.05).max_decimals(3))
                    .on_hover_text(tip);
            }
        });
    };
    if light.kind == LightType::Ambient {
        let mut intensity = light.intensity.unwrap_or([0.2; 3]);
        if rgb_edit(
            ui,
            "Ia",
            &mut intensity,
            "Intensity of the ambient light, which reaches every point equally.",
        ) {
            light.intensity = Some(intensity);
        }
        return;
    }
    ui.checkbox(&mut light.glyph, "Draw in the figure")
        .on_hover_text(
            "Draw the light where it is, in the view and in exports: a sun for a point light, a \
         spot light's axis and cone at its cutoff, a directional light's parallel rays.",
        );
    if let Some(p) = &mut light.position {
        vector(
            ui,
            "Position",
            p,
            "Where the light is, in world coordinates.",
        );
    }
    if let Some(d) = &mut light.direction {
        vector(
            ui,
            "Direction",
            d,
            "The direction the light travels, in world coordinates.",
        );
    }
    let mut colours = [
        (
            "La",
            &mut light.ambient,
            [0.0; 3],
            "This light's ambient part, multiplied by ka.",
        ),
        (
            "Ld",
            &mut light.diffuse,
            [1.0; 3],
            "This light's diffuse intensity, multiplied by kd and N·L.",
        ),
        (
            "Ls",
            &mut light.specular,
            [1.0; 3],
            "This light's specular intensity, multiplied by ks and the highlight term.",
        ),
    ];
    for (name, value, default, tip) in &mut colours {
        let mut v = value.unwrap_or(*default);
        if rgb_edit(ui, name, &mut v, tip) {
            **value = Some(v);
        }
    }
    if matches!(light.kind, LightType::Point | LightType::Spot) {
        let mut a = light.attenuation.unwrap_or([1.0, 0.0, 0.0]);
        let mut changed = false;
        ui.horizontal_wrapped(|ui| {
            ui.label("Attenuation");
            for (value, name) in a.iter_mut().zip(["kc", "kl", "kq"]) {
                changed |= ui
                    .add(
                        egui::DragValue::new(value)
                            .range(0.0..=10.0)
                            .speed(0.01)
                            .prefix(format!("{name} ")),
                    )
                    .on_hover_text("Distance attenuation 1/(kc + kl·d + kq·d²): constant, linear and quadratic coefficients.")
                    .changed();
            }
        });
        if changed && a.iter().any(|&v| v > 0.0) {
            light.attenuation = Some(a);
        }
    }
    if light.kind == LightType::Spot {
        let mut exponent = light.exponent.unwrap_or(0.0);
        if ui
            .add(egui::Slider::new(&mut exponent, 0.0..=128.0).text("Spot exponent"))
            .on_hover_text(
                "How fast the spot light fades from its axis to the edge of the cone: (−L·D)^e.",
            )
            .changed()
        {
            light.exponent = Some(exponent);
        }
        let mut cutoff = light.cutoff.unwrap_or(45.0);
        if ui
            .add(egui::Slider::new(&mut cutoff, 1.0..=90.0).text("Spot cutoff"))
            .on_hover_text("Half the opening angle of the spot light's cone, in degrees.")
            .changed()
        {
            light.cutoff = Some(cutoff);
        }
    }
}

fn probe(ui: &mut Ui, doc: &mut Diagram) {
    let Some(probe) = doc.probes.first_mut() else {
        ui.label("Click the object in the view to probe a point.");
        return;
    };
    ui.horizontal_wrapped(|ui| {
        ui.label("Arrows");
        let mut shown: Vec<String> = probe
            .vectors
            .clone()
            .unwrap_or_else(|| Vector::ALL.iter().map(|v| v.letter().to_owned()).collect());
        let mut changed = false;
        for v in Vector::ALL {
            let letter = v.letter();
            let mut on = shown.iter().any(|s| s == letter);
            let tip = match v {
                Vector::N => "Show N, the unit surface normal.",
                Vector::L => "Show L, the unit vector towards the light.",
                Vector::V => "Show V, the unit vector towards the viewer.",
                Vector::R => "Show R, the mirror direction of L about N.",
                Vector::H => "Show H, the halfway vector between L and V.",
            };
            if ui
                .toggle_value(&mut on, letter)
                .on_hover_text(tip)
                .changed()
            {
                changed = true;
                shown.retain(|s| s != letter);
                if on {
                    shown.push(letter.to_owned());
                }
            }
        }
        if changed {
            shown.sort_by_key(|s| Vector::ALL.iter().position(|v| v.letter() == s));
            probe.vectors = (shown.len() != Vector::ALL.len()).then_some(shown);
        }
    });
    ui.weak("The readout on the right picks the light the arrows show.");
    if ui
        .button("Remove probe")
        .on_hover_text("Take the probe and its arrows off the figure.")
        .clicked()
    {
        doc.probes.clear();
    }
}
