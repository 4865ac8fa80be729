//! The explainer app under egui_kittest, headless: controls edit the document and the
//! view re-renders; a click probes with the core's numbers; save → load round-trips and
//! `shadelab render` of the saved file equals the app's export byte for byte; compare
//! mode shows three panels.

use std::path::Path;

use egui::accesskit::Role;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use shadelab::app::explain::num;
use shadelab::app::{ExportFormat, ShadelabApp, edit};
use shadelab::diagram::{self, Disk, MaterialSpec, ShadingSpec};
use shadelab::display::ShadingMode;
use shadelab::lighting::{Illumination, to_rgb8};

use eframe::egui;

fn harness(app: ShadelabApp) -> Harness<'static, ShadelabApp> {
    let mut h = Harness::builder()
        .with_size([1560.0, 900.0])
        .with_max_steps(20)
        .build_ui_state(|ui, app: &mut ShadelabApp| app.show(ui), app);
    settle(&mut h);
    h
}

/// Lets the render worker finish the newest request and shows its frame.
fn settle(h: &mut Harness<'_, ShadelabApp>) {
    for _ in 0..3 {
        h.step();
        h.state_mut().wait_for_render();
    }
    h.run();
    assert!(!h.state().rendering());
}

fn panels(app: &ShadelabApp) -> &[shadelab::app::render::Panel] {
    match &app.frame().expect("a finished frame").panels {
        Ok(panels) => panels,
        Err(e) => panic!("the document does not render: {e}"),
    }
}

fn click_at(h: &mut Harness<'_, ShadelabApp>, pos: egui::Pos2) {
    h.hover_at(pos);
    h.step();
    for pressed in [true, false] {
        h.event(egui::Event::PointerButton {
            pos,
            button: egui::PointerButton::Primary,
            pressed,
            modifiers: egui::Modifiers::NONE,
        });
    }
    h.step();
}

#[test]
fn controls_change_the_document_and_the_view_rerenders() {
    let mut h = harness(ShadelabApp::new(edit::default_diagram(), None));
    let first = h.state().frame().unwrap().generation;

    h.get_by_role_and_label(Role::Slider, "Shininess")
        .set_value_accesskit(10.0);
    settle(&mut h);
    let MaterialSpec::Custom(m) = &h.state().document().objects[0].material else {
        panic!("editing the shininess makes the material custom");
    };
    assert_eq!(m.shininess, 10.0);
    assert_eq!(
        m.diffuse[0], 0.75164_f32 as f64,
        "the other coefficients keep the preset's"
    );
    let app = h.state();
    assert!(
        app.frame().unwrap().generation > first,
        "the view re-rendered"
    );
    assert_eq!(panels(app)[0].figure.objects[0].material.shininess, 10.0);

    h.get_by_label("Flat").click();
    settle(&mut h);
    assert_eq!(h.state().document().objects[0].shading, ShadingSpec::Flat);
    assert_eq!(
        panels(h.state())[0].figure.objects[0].shading,
        ShadingMode::Flat
    );

    h.get_by_label("Toon").click();
    settle(&mut h);
    h.get_by_role_and_label(Role::Slider, "Toon levels")
        .set_value_accesskit(5.0);
    settle(&mut h);
    let object = &h.state().document().objects[0];
    assert_eq!(
        (object.shading, object.levels),
        (ShadingSpec::Toon, Some(5))
    );
    assert_eq!(
        panels(h.state())[0].figure.objects[0].illumination,
        Illumination::ToonBands { levels: 5 }
    );

    // Keyboard: G switches to Gouraud once no text field has focus.
    h.key_press(egui::Key::G);
    settle(&mut h);
    assert_eq!(
        h.state().document().objects[0].shading,
        ShadingSpec::Gouraud
    );
}

#[test]
fn clicking_the_view_shows_the_cores_numbers_for_that_point() {
    let mut h = harness(ShadelabApp::new(edit::default_diagram(), None));
    let rect = h.state().view_rects()[0];
    let size = panels(h.state())[0].figure.size;
    assert_eq!(rect.width(), size.x, "the view is shown 1:1");
    let pos = rect.min + egui::vec2(280.0, 200.0);
    click_at(&mut h, pos);
    settle(&mut h);

    let app = h.state();
    let at = app.document().probes[0].at;
    assert_eq!(at, [280.0, 200.0]);
    let figure = diagram::resolve(app.document(), Path::new("."), &Disk).unwrap();
    let expected = figure
        .probe_at(glam::vec2(280.0, 200.0))
        .expect("the click hits the sphere");
    let shown = panels(app)[0].probes[0].clone().expect("the probe hits");
    assert_eq!(
        shown, expected,
        "Lowered::probes agrees with Figure::probe_at"
    );

    let t = &expected.explanation.lights[1];
    h.get_by_label_contains(&format!("N·L = {}", num(t.n_dot_l)));
    let m = figure.objects[0].material;
    h.get_by_label(&format!(
        "{}·{}·{} = {}",
        num(m.diffuse.x),
        num(1.0),
        num(t.n_dot_l),
        num(t.diffuse.x)
    ));
    let [r, g, b] = to_rgb8(expected.displayed);
    h.get_by_label(&format!("pixel rgb8 = ({r}, {g}, {b})"));
    let c = expected.explanation.color;
    assert_eq!(
        h.query_all_by_label(&format!("{} {} {}", num(c.x), num(c.y), num(c.z)))
            .count(),
        3,
        "Σ, clamped colour and pixel agree for Phong shading below 1"
    );
}

#[test]
fn save_load_round_trip_and_the_cli_draws_the_exports_byte_for_byte() {
    let dir = std::env::temp_dir().join(format!("shadelab-app-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut h = harness(ShadelabApp::new(edit::default_diagram(), None));
    h.get_by_label("Gouraud").click();
    h.get_by_role_and_label(Role::Slider, "Shininess")
        .set_value_accesskit(20.0);
    settle(&mut h);
    let saved = dir.join("figure.toml");
    h.state_mut().save_to(&saved).unwrap();
    let reopened = ShadelabApp::open(&saved).unwrap();
    assert_eq!(reopened.document(), h.state().document());

    let out = dir.join("out");
    let status = std::process::Command::new(env!("CARGO_BIN_EXE_shadelab"))
        .arg("render")
        .arg(&saved)
        .arg("-o")
        .arg(&out)
        .status()
        .unwrap();
    assert!(status.success());
    for format in ExportFormat::ALL {
        let exported = dir.join("export").with_extension(format.extension());
        h.state_mut().export_to(format, &exported).unwrap();
        let cli = std::fs::read(out.join("figure").with_extension(format.extension())).unwrap();
        let app = std::fs::read(&exported).unwrap();
        assert!(
            cli == app,
            "{format:?}: shadelab render of the saved file = the app's export"
        );
    }

    // The view shows the same pixels (drawn 1:1 at one pixel per point).
    let png = std::fs::read(out.join("figure.png")).unwrap();
    let decoded = tiny_skia::Pixmap::decode_png(&png).unwrap();
    let view = &panels(h.state())[0].image;
    assert_eq!(
        view.size,
        [decoded.width() as usize, decoded.height() as usize]
    );
    let same = view
        .pixels
        .iter()
        .zip(decoded.pixels())
        .all(|(a, b)| a.to_array() == [b.red(), b.green(), b.blue(), b.alpha()]);
    assert!(same, "the view's pixels equal the exported PNG's");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn compare_mode_shows_three_panels_with_the_probe_mirrored() {
    let mut h = harness(ShadelabApp::new(edit::default_diagram(), None));
    h.get_by_label("Compare").click();
    settle(&mut h);
    let app = h.state();
    assert!(app.compare());
    let panels = panels(app);
    assert_eq!(panels.len(), 3);
    assert_eq!(app.view_rects().len(), 3);
    let modes: Vec<ShadingMode> = panels.iter().map(|p| p.figure.objects[0].shading).collect();
    assert_eq!(
        modes,
        [ShadingMode::Flat, ShadingMode::Gouraud, ShadingMode::Phong]
    );
    let screens: Vec<_> = panels
        .iter()
        .map(|p| {
            p.probes[0]
                .as_ref()
                .expect("the probe hits in every panel")
                .screen
        })
        .collect();
    assert!(
        screens.iter().all(|s| (*s - screens[0]).length() < 1.0),
        "{screens:?}"
    );
    for name in ["Flat", "Gouraud", "Phong"] {
        assert!(
            h.query_all_by_label(name).count() >= 2,
            "{name}: button and heading"
        );
    }
}

#[test]
fn dragging_moves_the_light_handle_and_orbits_the_camera() {
    let mut h = harness(ShadelabApp::new(edit::default_diagram(), None));
    let rect = h.state().view_rects()[0];
    let figure = panels(h.state())[0].figure.clone();
    let light = glam::DVec3::from(h.state().document().lights[1].position.unwrap()).as_vec3();
    let handle = figure.world_to_screen(light).expect("the light is in view");
    let from = rect.min + egui::vec2(handle.x, handle.y);
    let to = from + egui::vec2(60.0, 40.0);
    h.hover_at(from);
    h.step();
    h.drag_at(from);
    h.step();
    h.hover_at(from + egui::vec2(30.0, 20.0));
    h.step();
    h.hover_at(to);
    h.step();
    h.drop_at(to);
    settle(&mut h);
    let moved = glam::DVec3::from(h.state().document().lights[1].position.unwrap()).as_vec3();
    assert_ne!(moved, light);
    let landed = figure.world_to_screen(moved).unwrap();
    let wanted = to - rect.min;
    assert!(
        (landed - glam::vec2(wanted.x, wanted.y)).length() < 0.5,
        "the handle follows the pointer: {landed} vs {wanted:?}"
    );
    let camera = edit::default_diagram().camera;
    assert_eq!(h.state().document().camera.eye, camera.eye, "no orbit");

    // Bottom left: background, away from the light's handle.
    let start = rect.left_bottom() + egui::vec2(40.0, -40.0);
    h.hover_at(start);
    h.step();
    h.drag_at(start);
    h.step();
    h.hover_at(start + egui::vec2(50.0, 0.0));
    h.step();
    h.drop_at(start + egui::vec2(50.0, 0.0));
    settle(&mut h);
    let eye = glam::DVec3::from(h.state().document().camera.eye);
    let target = glam::DVec3::from(camera.target);
    assert!(
        eye.x < -0.1,
        "dragging right turns the eye around the target: {eye}"
    );
    let distance = (glam::DVec3::from(camera.eye) - target).length();
    assert!(((eye - target).length() - distance).abs() < 1e-9);
    let drawn = panels(h.state())[0].figure.camera.eye;
    assert_eq!(
        drawn,
        eye.as_vec3(),
        "the view re-rendered from the new eye"
    );
}

#[test]
fn the_wheel_zooms_the_camera() {
    let mut h = harness(ShadelabApp::new(edit::default_diagram(), None));
    let centre = h.state().view_rects()[0].center();
    h.hover_at(centre);
    h.step();
    h.event(egui::Event::MouseWheel {
        unit: egui::MouseWheelUnit::Point,
        delta: egui::vec2(0.0, 100.0),
        phase: egui::TouchPhase::Move,
        source: egui::MouseWheelSource::Unknown,
        modifiers: egui::Modifiers::NONE,
    });
    for _ in 0..10 {
        h.step();
    }
    settle(&mut h);
    let camera = edit::default_diagram().camera;
    let (start, target) = (
        glam::DVec3::from(camera.eye),
        glam::DVec3::from(camera.target),
    );
    let eye = glam::DVec3::from(h.state().document().camera.eye);
    let (before, after) = ((start - target).length(), (eye - target).length());
    assert!(
        after < 0.98 * before && after > 0.3 * before,
        "scrolling up moves the eye closer: {eye}"
    );
    assert!(
        (eye - target).normalize().dot((start - target).normalize()) > 1.0 - 1e-12,
        "along the line of sight: {eye}"
    );
    assert_eq!(panels(h.state())[0].figure.camera.eye, eye.as_vec3());
}

/// eframe's storage kept in memory.
#[derive(Default)]
struct Memory(std::collections::HashMap<String, String>);

impl eframe::Storage for Memory {
    fn get_string(&self, key: &str) -> Option<String> {
        self.0.get(key).cloned()
    }

    fn set_string(&mut self, key: &str, value: String) {
        self.0.insert(key.to_owned(), value);
    }

    fn remove_string(&mut self, key: &str) {
        self.0.remove(key);
    }

    fn flush(&mut self) {}
}

#[test]
fn the_document_is_remembered_between_runs() {
    let fresh = ShadelabApp::restore(None);
    assert_eq!(fresh.document(), &edit::default_diagram());
    let mut app = ShadelabApp::restore(Some(&Memory::default()));
    app.document_mut().objects[0].material = MaterialSpec::Preset("ruby".to_owned());
    app.document_mut().camera.eye = [1.0, 2.0, 5.0];
    let mut storage = Memory::default();
    eframe::App::save(&mut app, &mut storage);
    let again = ShadelabApp::restore(Some(&storage));
    assert_eq!(again.document(), app.document());
}

/// A file dropped on the window, as the native integration hands it over.
#[derive(Debug)]
struct Dropped(std::path::PathBuf);

impl egui::DroppedFile for Dropped {
    fn path(&self) -> &Path {
        &self.0
    }

    fn bytes(&self) -> Result<Vec<u8>, String> {
        std::fs::read(&self.0).map_err(|e| e.to_string())
    }
}

#[test]
fn dropping_a_diagram_file_opens_it() {
    let dir = std::env::temp_dir().join(format!("shadelab-drop-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("dropped.toml");
    let mut doc = edit::default_diagram();
    doc.objects[0].mesh = shadelab::diagram::MeshSpec::Torus {
        major: 0.7,
        minor: 0.3,
        rings: 24,
        sides: 12,
    };
    std::fs::write(&file, diagram::to_toml(&doc)).unwrap();
    let mut h = harness(ShadelabApp::new(edit::default_diagram(), None));
    h.input_mut()
        .dropped_files
        .push(std::sync::Arc::new(Dropped(file.clone())));
    settle(&mut h);
    assert_eq!(h.state().document(), &doc);
    assert_eq!(h.state().base_dir(), dir);
    assert_eq!(h.state().status(), format!("opened {}", file.display()));
    std::fs::remove_dir_all(&dir).unwrap();
}
