//! The explainer app under egui_kittest, headless, driven as a student would drive it:
//! controls edit the document and the view re-renders; every bundled diagram opens from
//! the File menu (sheets as sheets); a file that fails to load keeps the previous scene;
//! the view fills the window at any size, one side panel at a time beside it on a
//! narrower one, the panels folded into toggles on a narrow one;
//! compare mode labels its three panels; the probe stays on its surface point while the
//! camera orbits; undo and redo; lights are always in reach; the readout prints the
//! lighting core's numbers for point and spot lights, toon and two-tone shading; save →
//! load round-trips and `shadelab render` of the saved file equals the app's export byte
//! for byte; the overlay toggles (edges, normals, light glyphs) write the document.

use std::path::{Path, PathBuf};

use egui::accesskit::Role;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use glam::{DVec3, Vec2};
use shadelab::app::explain::{band, num, passes_two_tone};
use shadelab::app::glyph::Extent;
use shadelab::app::render::Image;
use shadelab::app::{ExportFormat, ShadelabApp, edit};
use shadelab::diagram::{
    self, Diagram, Disk, EdgeKind, LightSpec, LightType, MaterialSpec, NormalsAtSpec, ShadingSpec,
};
use shadelab::display::ShadingMode;
use shadelab::lighting::{Illumination, to_rgb8};
use shadelab::shading::ProbeReadout;

use eframe::egui;

const WINDOW: [f32; 2] = [1400.0, 860.0];

fn harness(app: ShadelabApp) -> Harness<'static, ShadelabApp> {
    harness_sized(app, WINDOW)
}

fn harness_sized(app: ShadelabApp, size: [f32; 2]) -> Harness<'static, ShadelabApp> {
    let app = app.without_native_dialogs("Tests type paths");
    let mut h = Harness::builder()
        .with_size(size)
        .with_max_steps(40)
        .build_ui_state(|ui, app: &mut ShadelabApp| app.show(ui), app);
    settle(&mut h);
    h
}

/// Lets the render worker finish the newest request and shows its frame.
fn settle(h: &mut Harness<'_, ShadelabApp>) {
    for _ in 0..4 {
        h.step();
        h.state_mut().wait_for_render();
    }
    h.run();
    assert!(!h.state().rendering());
}

fn images(app: &ShadelabApp) -> &[Image] {
    match &app.frame().expect("a finished frame").images {
        Ok(images) => images,
        Err(e) => panic!("the document does not render: {e}"),
    }
}

/// The figure of the active panel as last drawn.
fn figure(app: &ShadelabApp) -> shadelab::Figure {
    images(app)[0].sheet.panels[app.active_panel()]
        .figure
        .clone()
}

/// The readout of the active panel's first probe.
fn readout(app: &ShadelabApp) -> Option<ProbeReadout> {
    images(app)[0].panels[app.active_panel()].probes[0].clone()
}

/// The screen rectangle of the active panel.
fn panel_rect(app: &ShadelabApp) -> egui::Rect {
    app.view_layout()[0].panels[app.active_panel()]
}

/// A screen point of the active panel at canvas point `at`.
fn screen(app: &ShadelabApp, at: Vec2) -> egui::Pos2 {
    let rect = panel_rect(app);
    let per_unit = rect.width() / figure(app).size.x;
    rect.min + egui::vec2(at.x, at.y) * per_unit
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
    settle(h);
}

fn drag(h: &mut Harness<'_, ShadelabApp>, from: egui::Pos2, to: egui::Pos2) {
    h.hover_at(from);
    h.step();
    h.drag_at(from);
    h.step();
    h.hover_at(from + (to - from) * 0.5);
    h.step();
    h.hover_at(to);
    h.step();
    h.drop_at(to);
    settle(h);
}

/// The bundled lecture diagrams, as files of the repository's `diagrams/` folder.
fn bundled() -> Vec<PathBuf> {
    let folder = Path::new(env!("CARGO_MANIFEST_DIR")).join("diagrams");
    diagram::bundled::names()
        .map(|name| folder.join(format!("{name}.toml")))
        .collect()
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("shadelab-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Opens a file through File → Open… and the path box, as a user without a native
/// dialog does.
fn open_by_path(h: &mut Harness<'_, ShadelabApp>, path: &Path) {
    h.get_by_label("File").click();
    h.run();
    h.get_by_label_contains("Open…").click();
    h.run();
    h.get_by_role(Role::TextInput)
        .set_text_value_accesskit(&path.display().to_string());
    h.run();
    h.get_by_role_and_label(Role::Button, "Open").click();
    settle(h);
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
        m.diffuse[0], 0.75164,
        "the preset's coefficients, without float noise"
    );
    let app = h.state();
    assert!(
        app.frame().unwrap().generation > first,
        "the view re-rendered"
    );
    assert_eq!(figure(app).objects[0].material.shininess, 10.0);

    h.get_by_label("Flat").click();
    settle(&mut h);
    assert_eq!(h.state().document().objects[0].shading, ShadingSpec::Flat);
    assert_eq!(figure(h.state()).objects[0].shading, ShadingMode::Flat);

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
        figure(h.state()).objects[0].illumination,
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
fn every_bundled_diagram_opens_from_the_menu_sheets_as_sheets() {
    let files = bundled();
    assert_eq!(
        files.len(),
        34,
        "the lecture's 28 diagrams and the 6 of the overlays"
    );
    let mut h = harness(ShadelabApp::new(edit::default_diagram(), None));
    let mut sheets = 0;
    for file in &files {
        let name = file.file_stem().unwrap().to_string_lossy().into_owned();
        h.get_by_label("File").click();
        h.run();
        h.get_by_label("Lecture diagrams").hover();
        h.run();
        let item = h.get_by_role_and_label(Role::Button, &name);
        item.scroll_to_me();
        h.run();
        h.get_by_role_and_label(Role::Button, &name).click();
        settle(&mut h);
        let app = h.state();
        assert_eq!(app.error(), None, "{name}");
        let opened = app.file().map(|f| std::path::absolute(f).unwrap());
        assert_eq!(opened, Some(file.clone()), "{name}");
        let text = std::fs::read_to_string(file).unwrap();
        let doc = diagram::parse(&text, file).unwrap();
        assert_eq!(
            diagram::to_toml(app.document()),
            diagram::to_toml(&doc),
            "{name}: the document is the file's"
        );
        let expected = diagram::load_sheet(file).unwrap();
        let shown = &images(app)[0].sheet;
        assert_eq!(
            shown.panels.len(),
            expected.panels.len(),
            "{name}: every panel"
        );
        assert_eq!(shown.size, expected.size, "{name}");
        let rendered = &images(app)[0].image;
        assert!(rendered.size[0] > 100 && rendered.size[1] > 60, "{name}");
        if expected.panels.len() > 1 {
            sheets += 1;
            assert_eq!(app.view_layout()[0].panels.len(), expected.panels.len());
        }
    }
    assert_eq!(
        sheets, 18,
        "the 18 sheets ([sweep] or [[panels]]) open as sheets"
    );
}

#[test]
fn a_file_that_fails_to_load_leaves_the_previous_scene_in_place() {
    let dir = temp_dir("broken");
    let broken = dir.join("broken.toml");
    std::fs::write(&broken, "[canvas]\nwidth = 300\nheight = 200\n[[objects]]\nmesh = \"cube\"\nmaterial = \"unobtanium\"\n").unwrap();
    let mut h = harness(ShadelabApp::new(edit::default_diagram(), None));
    let before = h.state().document().clone();
    let pixels = images(h.state())[0].image.clone();
    open_by_path(&mut h, &broken);
    let app = h.state();
    assert_eq!(app.document(), &before);
    assert_eq!(
        images(app)[0].image,
        pixels,
        "the view still shows the old scene"
    );
    let error = app.error().expect("the error is shown");
    assert!(
        error.contains("unknown material preset `unobtanium`"),
        "{error}"
    );
    assert!(
        error.contains("broken.toml:6"),
        "names file and line: {error}"
    );
    h.get_by_label_contains("unknown material preset `unobtanium`");
    // It opens once fixed.
    std::fs::write(
        &broken,
        "[canvas]\nwidth = 300\nheight = 200\n[[objects]]\nmesh = \"cube\"\n",
    )
    .unwrap();
    open_by_path(&mut h, &broken);
    assert_eq!(h.state().error(), None);
    assert_eq!(h.state().document().canvas.width, 300.0);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_view_fills_the_window_at_every_size_and_panels_collapse_when_narrow() {
    let mut h = harness(ShadelabApp::new(edit::default_diagram(), None));
    for size in [[1400.0, 860.0], [1100.0, 750.0], [2400.0, 1350.0]] {
        h.set_size(egui::vec2(size[0], size[1]));
        settle(&mut h);
        let app = h.state();
        let rect = app.view_layout()[0].rect;
        let share = rect.area() / (size[0] * size[1]);
        assert!(
            rect.width() > 0.4 * size[0] && share > 0.2,
            "{size:?}: the scene is the largest thing on screen ({rect:?})"
        );
        let image = &images(app)[0].image;
        assert_eq!(
            [image.size[0] as f32, image.size[1] as f32],
            [rect.width(), rect.height()],
            "{size:?}: rendered at the size shown"
        );
        // The readout's longest rows stay inside the window.
        h.get_by_label("Scene view");
    }
    // A phone-sized window: the view takes the width, the panels become toggles.
    h.set_size(egui::vec2(420.0, 800.0));
    settle(&mut h);
    let rect = h.state().view_layout()[0].rect;
    assert!(rect.width() > 350.0, "{rect:?}");
    assert!(h.query_by_label("Scene").is_none(), "controls collapsed");
    h.get_by_role_and_label(Role::Button, "Controls").click();
    settle(&mut h);
    h.get_by_label("Scene");
    assert!(
        h.state().view_layout().is_empty(),
        "the controls take the view's place"
    );
    h.get_by_role_and_label(Role::Button, "Explanation").click();
    settle(&mut h);
    assert!(h.query_by_label("Scene").is_none(), "one panel at a time");
    h.get_by_label("Probe readout");
    h.get_by_role_and_label(Role::Button, "Explanation").click();
    settle(&mut h);
    let back = h.state().view_layout()[0].rect;
    assert_eq!(back, rect, "folding the panel brings the view back");
}

#[test]
fn at_every_width_the_scene_leads_and_the_controls_rows_fit_their_panel() {
    // Widths of the window; the app's own area is 16 points narrower under the harness.
    for (width, both) in [
        (920.0, false),
        (1000.0, false),
        (1150.0, false),
        (1250.0, true),
        (1400.0, true),
    ] {
        let mut h = harness_sized(
            ShadelabApp::new(edit::default_diagram(), None),
            [width, 760.0],
        );
        let view = h.state().view_layout()[0].rect;
        assert!(
            view.width() > 0.5 * width,
            "{width}: the scene leads ({view:?})"
        );
        h.get_by_label("Scene");
        assert_eq!(
            h.query_by_label("Probe readout").is_some(),
            both,
            "{width}: the explanation beside the controls only where both fit"
        );
        // The rows' last buttons end inside the panel, not cut off at its edge.
        let ends: Vec<f32> = (h.query_all_by_role_and_label(Role::Button, "Remove"))
            .map(|n| n.rect().right())
            .collect();
        assert!(!ends.is_empty());
        for right in ends {
            assert!(
                right < view.left() - 8.0,
                "{width}: `Remove` ends at {right}, the view starts at {}",
                view.left()
            );
        }
        if !both {
            // Showing the explanation folds the controls, and back.
            h.get_by_role_and_label(Role::Button, "Explanation").click();
            settle(&mut h);
            h.get_by_label("Probe readout");
            assert!(
                h.query_by_label("Scene").is_none(),
                "{width}: one panel at a time"
            );
            assert!(
                h.state().view_layout()[0].rect.width() > 0.5 * width,
                "{width}: beside the scene"
            );
            h.get_by_role_and_label(Role::Button, "Controls").click();
            settle(&mut h);
            h.get_by_label("Scene");
            assert!(h.query_by_label("Probe readout").is_none());
        }
    }
}

#[test]
fn clicking_the_view_shows_the_cores_numbers_for_that_point() {
    let mut h = harness(ShadelabApp::new(edit::default_diagram(), None));
    let at = Vec2::new(280.0, 200.0);
    let pos = screen(h.state(), at);
    click_at(&mut h, pos);
    let app = h.state();
    let placed = app.document().probes[0].at;
    assert!((placed[0] - 280.0).abs() < 0.02 && (placed[1] - 200.0).abs() < 0.02);
    let figure = diagram::resolve(app.document(), Path::new("."), &Disk).unwrap();
    let at = Vec2::new(placed[0] as f32, placed[1] as f32);
    let expected = figure.probe_at(at).expect("the click hits the sphere");
    assert_eq!(
        readout(app).unwrap(),
        expected,
        "Lowered::probes agrees with Figure::probe_at"
    );
    assert_eq!(
        app.document().probes[0].light,
        Some(1),
        "the light that adds most"
    );

    let t = &expected.explanation.lights[1];
    let shown = |h: &Harness<'_, ShadelabApp>, text: &str| {
        assert!(
            h.query_all_by_label_contains(text).count() >= 1,
            "shows {text}"
        );
    };
    shown(&h, &format!("N·L = {}", num(t.n_dot_l)));
    shown(&h, &format!("att = {}", num(t.attenuation)));
    for c in [t.diffuse.x, t.diffuse.y, t.diffuse.z] {
        assert!(h.query_all_by_label(&num(c)).count() >= 1);
    }
    let [r, g, b] = to_rgb8(expected.displayed);
    h.get_by_label(&format!("pixel rgb8 = ({r}, {g}, {b})"));
    h.get_by_label("kd·Ld·f_d");
    h.get_by_label("ks·Ls·f_s");
    h.get_by_label(&format!(
        "f_d = (N·L)·att·spot = {}",
        num(t.n_dot_l * t.attenuation * t.spot)
    ));
    h.get_by_label("f_d = (N·L)·att·spot,  f_s = (R·V)^n·att·spot; both 0 where N·L <= 0");
    h.get_by_label_contains("Arrows and lobe for");
}

/// Opens `doc`, probes canvas point `at` and returns the harness and the readout.
fn probed(doc: Diagram, at: Vec2) -> (Harness<'static, ShadelabApp>, ProbeReadout) {
    let mut h = harness(ShadelabApp::new(doc, None));
    let pos = screen(h.state(), at);
    click_at(&mut h, pos);
    let app = h.state();
    let figure = diagram::resolve(app.document(), Path::new("."), &Disk).unwrap();
    let p = app.document().probes[0].at;
    let expected = figure
        .probe_at(Vec2::new(p[0] as f32, p[1] as f32))
        .unwrap();
    assert_eq!(readout(app).unwrap(), expected);
    (h, expected)
}

#[test]
fn a_spot_lights_readout_names_and_multiplies_attenuation_and_the_spot_factor() {
    let mut doc = edit::default_diagram();
    let mut spot = LightSpec::new(LightType::Spot);
    spot.position = Some([0.0, 1.8, 2.4]);
    spot.direction = Some([0.0, -0.45, -1.0]);
    spot.exponent = Some(6.0);
    spot.cutoff = Some(40.0);
    spot.attenuation = Some([1.0, 0.1, 0.05]);
    doc.lights = vec![doc.lights[0].clone(), spot];
    let (h, expected) = probed(doc, Vec2::new(300.0, 190.0));
    let t = &expected.explanation.lights[1];
    assert!(
        t.spot > 0.0 && t.spot < 1.0,
        "inside the cone, off its axis: {}",
        t.spot
    );
    assert!(t.attenuation < 0.9, "attenuated: {}", t.attenuation);
    h.get_by_label(&format!(
        "N·L = {}   att = {}   spot = {}",
        num(t.n_dot_l),
        num(t.attenuation),
        num(t.spot)
    ));
    h.get_by_label(&format!(
        "f_d = (N·L)·att·spot = {}",
        num(t.n_dot_l * (t.attenuation * t.spot))
    ));
    // The diffuse row is kd·Ld·(N·L)·att·spot, and the core's number.
    let m = figure(h.state()).objects[0].material;
    let product = m.diffuse.x * 1.0 * (t.n_dot_l * (t.attenuation * t.spot));
    assert_eq!(
        product, t.diffuse.x,
        "the named factors multiply to the core's term"
    );
    assert!(h.query_all_by_label(&num(t.diffuse.x)).count() >= 1);
    h.get_by_label_contains("Light 2 (spot)");
}

#[test]
fn a_toon_readout_shows_the_band_value() {
    let mut doc = edit::default_diagram();
    edit::set_shading(&mut doc.objects[0], ShadingSpec::Toon);
    doc.objects[0].levels = Some(4);
    let (h, expected) = probed(doc, Vec2::new(280.0, 200.0));
    let t = &expected.explanation.lights[1];
    let b = band(t.n_dot_l, 4);
    let m = figure(h.state()).objects[0].material;
    assert_eq!(
        m.diffuse.x * 1.0 * (b * (t.attenuation * t.spot)),
        t.diffuse.x
    );
    h.get_by_label(&format!("band = ceil({}·4)/4 = {}", num(t.n_dot_l), num(b)));
    h.get_by_label(&format!(
        "f_d = band·att·spot = {}",
        num(b * t.attenuation * t.spot)
    ));
    h.get_by_label("kd·Ld·f_d");
    assert!(
        h.query_by_label_contains("ks·Ls").is_none(),
        "toon has no specular term"
    );
}

#[test]
fn a_two_tone_readout_shows_the_test_and_the_chosen_colour() {
    let mut doc = edit::default_diagram();
    edit::set_shading(&mut doc.objects[0], ShadingSpec::TwoTone);
    doc.objects[0].threshold = Some(0.3);
    let (h, expected) = probed(doc, Vec2::new(280.0, 200.0));
    let figure = figure(h.state());
    let t = &expected.explanation.lights[1];
    let passes = passes_two_tone(&figure.lights[1], t, 0.3);
    assert!(passes, "the probe is on the lit side");
    assert_eq!(expected.explanation.color, glam::Vec3::new(1.0, 1.0, 0.0));
    h.get_by_label_contains(&format!("N·L = {} > {},", num(t.n_dot_l), num(0.3)));
    h.get_by_label("light 2 passes: the lit colour");
    assert!(
        h.query_by_label("Σ before clamping").is_none(),
        "no sum: the colour is chosen"
    );
    assert!(h.query_all_by_label("1.000").count() >= 2);
}

#[test]
fn compare_mode_shows_three_labelled_panels_side_by_side() {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("diagrams/gold-sphere-vectors.toml");
    let mut h = harness(ShadelabApp::open(&file).unwrap());
    let single = h.state().view_layout()[0].rect;
    h.get_by_role_and_label(Role::Button, "Compare").click();
    settle(&mut h);
    let app = h.state();
    assert!(app.compare());
    let shown = images(app);
    assert_eq!(shown.len(), 3);
    let modes: Vec<ShadingMode> = shown
        .iter()
        .map(|i| i.sheet.panels[0].figure.objects[0].shading)
        .collect();
    assert_eq!(
        modes,
        [ShadingMode::Flat, ShadingMode::Gouraud, ShadingMode::Phong]
    );
    assert!(
        shown
            .iter()
            .all(|i| i.sheet.panels[0].figure.title.is_none()),
        "the diagram's title is not repeated over each panel"
    );
    let rects: Vec<egui::Rect> = app.view_layout().iter().map(|l| l.rect).collect();
    assert!(
        rects.iter().all(|r| r.size() == rects[0].size()),
        "the same size"
    );
    assert!(rects[0].width() > 0.3 * single.width());
    for (name, rect) in ["Flat", "Gouraud", "Phong"].into_iter().zip(&rects) {
        let bounds = h
            .query_all_by_role_and_label(Role::Label, name)
            .map(|n| n.rect())
            .find(|b| b.bottom() <= rect.top() + 1.0 && b.bottom() > rect.top() - 30.0)
            .unwrap_or_else(|| panic!("{name}'s label sits just above its panel"));
        assert!(
            (bounds.center().x - rect.center().x).abs() < 2.0,
            "{name} is centred over its panel"
        );
    }
}

#[test]
fn the_probe_stays_on_its_surface_point_while_the_camera_orbits_and_zooms() {
    let mut h = harness(ShadelabApp::new(edit::default_diagram(), None));
    let pos = screen(h.state(), Vec2::new(300.0, 220.0));
    click_at(&mut h, pos);
    let anchor = h
        .state()
        .probe_anchor()
        .expect("a placed probe has an anchor");
    let world = anchor.world(h.state().document()).unwrap();
    let start = h.state().document().probes[0].at;
    // Orbit from the background, then zoom.
    let from = panel_rect(h.state()).left_bottom() + egui::vec2(30.0, -30.0);
    drag(&mut h, from, from + egui::vec2(60.0, -25.0));
    h.hover_at(panel_rect(h.state()).center());
    h.step();
    h.event(egui::Event::MouseWheel {
        unit: egui::MouseWheelUnit::Point,
        delta: egui::vec2(0.0, 150.0),
        phase: egui::TouchPhase::Move,
        source: egui::MouseWheelSource::Unknown,
        modifiers: egui::Modifiers::NONE,
    });
    for _ in 0..10 {
        h.step();
    }
    settle(&mut h);
    let app = h.state();
    assert_ne!(
        app.document().camera.eye,
        edit::default_diagram().camera.eye
    );
    let moved = app.document().probes[0].at;
    assert!(
        (moved[0] - start[0]).abs() + (moved[1] - start[1]).abs() > 5.0,
        "the probe moved on screen with the surface: {start:?} → {moved:?}"
    );
    let figure = figure(app);
    let eye = figure.camera.view_matrix().transform_point3(world);
    let found = readout(app).expect("still on the sphere");
    assert!(
        found.point.position.distance(eye) < 0.01,
        "the readout is for the same surface point"
    );
    assert_eq!(app.probe_anchor().map(|a| a.local), Some(anchor.local));

    // Orbiting half way round turns the point away: the probe is left out, and says so.
    let from = panel_rect(h.state()).left_bottom() + egui::vec2(30.0, -30.0);
    for _ in 0..3 {
        drag(&mut h, from, from + egui::vec2(105.0, 0.0));
    }
    let app = h.state();
    assert!(images(app)[0].panels[0].hidden_probes[0]);
    assert!(
        figure_probes(app).is_empty(),
        "no arrows at a point the camera cannot see"
    );
    h.get_by_label_contains("has turned away");
}

fn figure_probes(app: &ShadelabApp) -> Vec<shadelab::figure::Probe> {
    figure(app).probes
}

#[test]
fn undo_restores_the_previous_document_and_redo_the_next() {
    let mut h = harness(ShadelabApp::new(edit::default_diagram(), None));
    let original = h.state().document().clone();
    h.get_by_label("Flat").click();
    settle(&mut h);
    h.get_by_role_and_label(Role::Slider, "Shininess")
        .set_value_accesskit(12.0);
    settle(&mut h);
    let edited = h.state().document().clone();
    assert_ne!(edited, original);
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    settle(&mut h);
    let once = h.state().document().clone();
    assert_eq!(once.objects[0].shading, ShadingSpec::Flat, "one step back");
    assert_eq!(once.objects[0].material, original.objects[0].material);
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    settle(&mut h);
    assert_eq!(h.state().document(), &original, "back to the start");
    assert_eq!(
        figure(h.state()).objects[0].shading,
        ShadingMode::Phong,
        "and drawn"
    );
    h.key_press_modifiers(
        egui::Modifiers::COMMAND | egui::Modifiers::SHIFT,
        egui::Key::Z,
    );
    settle(&mut h);
    h.key_press_modifiers(
        egui::Modifiers::COMMAND | egui::Modifiers::SHIFT,
        egui::Key::Z,
    );
    settle(&mut h);
    assert_eq!(h.state().document(), &edited, "redone");

    // Reset view puts the camera back; undo takes that back too.
    let from = panel_rect(h.state()).left_bottom() + egui::vec2(30.0, -30.0);
    drag(&mut h, from, from + egui::vec2(80.0, 0.0));
    assert_ne!(h.state().document().camera, original.camera);
    h.get_by_role_and_label(Role::Button, "Reset view").click();
    settle(&mut h);
    assert_eq!(h.state().document().camera, original.camera);
}

#[test]
fn lights_are_always_in_reach() {
    // The README's diagram: its light lies outside the view.
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("diagrams/gold-sphere-vectors.toml");
    let mut h = harness(ShadelabApp::open(&file).unwrap());
    let rect = panel_rect(h.state());
    let handles = h.state().light_handles().to_vec();
    assert_eq!(handles.len(), 1, "one handle per non-ambient light");
    let outside = &handles[0];
    assert!(outside.outside.is_some(), "marked as outside the view");
    assert!(rect.contains(outside.at), "but its handle is on screen");
    // Dragging the edge handle brings the light into view.
    drag(
        &mut h,
        outside.at,
        rect.center() + egui::vec2(-150.0, -120.0),
    );
    let moved = &h.state().light_handles()[0];
    assert!(moved.outside.is_none(), "{moved:?}");

    // A new light appears in view, in front of the object.
    h.get_by_label("Add light").scroll_to_me();
    h.run();
    h.get_by_label("Add light").click();
    settle(&mut h);
    let handles = h.state().light_handles().to_vec();
    assert_eq!(handles.len(), 2);
    assert!(
        handles[1].outside.is_none() && !handles[1].hidden,
        "{:?}",
        handles[1]
    );

    // A light behind the sphere is drawn as hidden; a spot light shows its cone.
    let mut doc = edit::default_diagram();
    let mut behind = LightSpec::new(LightType::Point);
    behind.position = Some([0.1, 0.4, -3.0]);
    let mut spot = LightSpec::new(LightType::Spot);
    spot.position = Some([-1.2, 1.5, 1.5]);
    spot.direction = Some([0.5, -0.6, -0.6]);
    spot.cutoff = Some(25.0);
    spot.exponent = Some(4.0);
    let mut sun = LightSpec::new(LightType::Directional);
    sun.direction = Some([-1.0, -0.5, -0.5]);
    doc.lights.extend([behind, spot, sun]);
    let h = harness(ShadelabApp::new(doc, None));
    let handles = h.state().light_handles();
    assert_eq!(handles.len(), 4);
    assert!(!handles[0].hidden, "light 2 is in front");
    assert!(handles[1].hidden, "light 3 is behind the sphere");
    assert!(
        matches!(handles[2].extent, Extent::Spot { .. }),
        "the spot's cone"
    );
    assert!(
        matches!(handles[3].extent, Extent::Directional { .. }),
        "the direction"
    );
    assert!(images(h.state())[0].panels[0].hidden_lights[2]);
}

#[test]
fn a_sheet_panel_is_chosen_by_clicking_and_edits_write_a_valid_sheet() {
    let dir = temp_dir("sheet");
    let file =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("diagrams/phong-light-and-shininess.toml");
    let mut h = harness(ShadelabApp::open(&file).unwrap());
    let panels = h.state().view_layout()[0].panels.clone();
    assert!(panels.len() >= 4);
    // Click on the sphere of panel 3: it becomes the active panel and is probed.
    click_at(&mut h, panels[2].center());
    settle(&mut h);
    assert_eq!(h.state().active_panel(), 2);
    assert!(
        readout(h.state()).is_some(),
        "the probe reads the clicked panel"
    );
    let shininess = figure(h.state()).objects[0].material.shininess;
    h.get_by_role_and_label(Role::Slider, "Shininess")
        .set_value_accesskit(33.0);
    settle(&mut h);
    let doc = h.state().document().clone();
    let sheet = images(h.state())[0].sheet.clone();
    assert_eq!(sheet.panels[2].figure.objects[0].material.shininess, 33.0);
    assert_ne!(shininess, 33.0);
    // The sweep's column value changed: the panels of that column share it.
    let columns = doc
        .sweep
        .as_ref()
        .unwrap()
        .columns
        .as_ref()
        .unwrap()
        .values
        .len();
    for (i, p) in sheet.panels.iter().enumerate() {
        let n = p.figure.objects[0].material.shininess;
        assert_eq!(n == 33.0, i % columns == 2, "panel {i}: n = {n}");
    }
    let saved = dir.join("sheet.toml");
    h.state_mut().save_to(&saved).unwrap();
    let reloaded = diagram::load_sheet(&saved).expect("a valid sheet");
    assert_eq!(reloaded.panels.len(), sheet.panels.len());
    assert_eq!(
        reloaded.panels[2].figure.objects[0].material.shininess,
        33.0
    );
    let text = std::fs::read_to_string(&saved).unwrap();
    assert_eq!(diagram::parse(&text, &saved).unwrap(), doc);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn save_load_round_trip_and_the_cli_draws_the_exports_byte_for_byte() {
    let dir = temp_dir("app-test");
    let mut h = harness(ShadelabApp::new(edit::default_diagram(), None));
    h.get_by_label("Gouraud").click();
    h.get_by_role_and_label(Role::Slider, "Shininess")
        .set_value_accesskit(20.0);
    settle(&mut h);
    let from = panel_rect(h.state()).left_bottom() + egui::vec2(30.0, -30.0);
    drag(&mut h, from, from + egui::vec2(37.0, 11.0));
    let saved = dir.join("figure.toml");
    h.state_mut().save_to(&saved).unwrap();
    let text = std::fs::read_to_string(&saved).unwrap();
    for number in text.split(|c: char| !(c.is_ascii_digit() || c == '.')) {
        let digits = number.split('.').nth(1).map_or(0, str::len);
        assert!(
            digits <= 8,
            "no float noise in the saved file: {number}\n{text}"
        );
    }
    let reopened = ShadelabApp::open(&saved).unwrap();
    assert_eq!(reopened.document(), h.state().document());
    assert_eq!(
        h.state().recent_files()[0],
        std::path::absolute(&saved).unwrap()
    );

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
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_path_box_asks_before_replacing_a_file() {
    let dir = temp_dir("replace");
    let target = dir.join("figure.png");
    std::fs::write(&target, b"keep me").unwrap();
    let mut h = harness(ShadelabApp::new(edit::default_diagram(), None));
    h.get_by_label("File").click();
    h.run();
    h.get_by_label_contains("Export PNG…").click();
    h.run();
    h.get_by_label_contains("Tests type paths");
    h.get_by_role(Role::TextInput)
        .set_text_value_accesskit(&target.display().to_string());
    h.run();
    h.get_by_role_and_label(Role::Button, "Save").click();
    h.run();
    h.get_by_label_contains("exists.");
    assert_eq!(
        std::fs::read(&target).unwrap(),
        b"keep me",
        "not replaced silently"
    );
    h.get_by_role_and_label(Role::Button, "Replace").click();
    settle(&mut h);
    let png = std::fs::read(&target).unwrap();
    assert_eq!(png, h.state().export(ExportFormat::Png).unwrap());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_wheel_zooms_gently() {
    let mut h = harness(ShadelabApp::new(edit::default_diagram(), None));
    let centre = panel_rect(h.state()).center();
    h.hover_at(centre);
    h.step();
    // One wheel notch.
    h.event(egui::Event::MouseWheel {
        unit: egui::MouseWheelUnit::Line,
        delta: egui::vec2(0.0, 1.0),
        phase: egui::TouchPhase::Move,
        source: egui::MouseWheelSource::Unknown,
        modifiers: egui::Modifiers::NONE,
    });
    for _ in 0..10 {
        h.step();
    }
    settle(&mut h);
    let camera = edit::default_diagram().camera;
    let (start, target) = (DVec3::from(camera.eye), DVec3::from(camera.target));
    let eye = DVec3::from(h.state().document().camera.eye);
    let (before, after) = ((start - target).length(), (eye - target).length());
    assert!(
        after < 0.99 * before && after > 0.88 * before,
        "one notch moves the eye a little closer: {before} → {after}"
    );
    assert!(
        (eye - target).normalize().dot((start - target).normalize()) > 1.0 - 1e-9,
        "along the line of sight: {eye}"
    );
    assert_eq!(figure(h.state()).camera.eye, eye.as_vec3());
}

#[test]
fn dragging_moves_the_light_handle_and_orbits_the_camera() {
    let mut h = harness(ShadelabApp::new(edit::default_diagram(), None));
    let figure0 = figure(h.state());
    let light = DVec3::from(h.state().document().lights[1].position.unwrap()).as_vec3();
    let handle = figure0
        .world_to_screen(light)
        .expect("the light is in view");
    let from = screen(h.state(), handle);
    let to = from + egui::vec2(60.0, 40.0);
    drag(&mut h, from, to);
    let moved = DVec3::from(h.state().document().lights[1].position.unwrap()).as_vec3();
    assert_ne!(moved, light);
    let landed = screen(h.state(), figure0.world_to_screen(moved).unwrap());
    assert!(
        (landed - to).length() < 0.5,
        "the handle follows the pointer: {landed:?} vs {to:?}"
    );
    let camera = edit::default_diagram().camera;
    assert_eq!(h.state().document().camera.eye, camera.eye, "no orbit");

    let start = panel_rect(h.state()).left_bottom() + egui::vec2(40.0, -40.0);
    drag(&mut h, start, start + egui::vec2(50.0, 0.0));
    let eye = DVec3::from(h.state().document().camera.eye);
    let target = DVec3::from(camera.target);
    assert!(
        eye.x < -0.1,
        "dragging right turns the eye around the target: {eye}"
    );
    let distance = (DVec3::from(camera.eye) - target).length();
    assert!(((eye - target).length() - distance).abs() < 1e-5);
    assert_eq!(
        figure(h.state()).camera.eye,
        eye.as_vec3(),
        "re-rendered from the new eye"
    );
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
fn the_document_and_recent_files_are_remembered_between_runs() {
    let fresh = ShadelabApp::restore(None);
    assert_eq!(fresh.document(), &edit::default_diagram());
    let mut app = ShadelabApp::restore(Some(&Memory::default()));
    app.document_mut().objects[0].material = MaterialSpec::Preset("ruby".to_owned());
    app.document_mut().camera.eye = [1.0, 2.0, 5.0];
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("diagrams/toon-sphere.toml");
    let mut opened = ShadelabApp::restore(Some(&Memory::default()));
    opened.open_file(&file);
    let mut storage = Memory::default();
    eframe::App::save(&mut app, &mut storage);
    let again = ShadelabApp::restore(Some(&storage));
    assert_eq!(again.document(), app.document());
    let mut storage = Memory::default();
    eframe::App::save(&mut opened, &mut storage);
    let again = ShadelabApp::restore(Some(&storage));
    assert_eq!(again.recent_files(), [file]);
}

/// A file dropped on the window, as the native integration hands it over.
#[derive(Debug)]
struct Dropped(PathBuf);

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
    let dir = temp_dir("drop-test");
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

/// A tetrahedron, unlike any bundled model.
const TETRAHEDRON: &str =
    "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";

#[test]
fn files_read_by_the_browser_open_with_their_models() {
    // What the browser's file picker and drops hand over: names and texts.
    let folder = Path::new(env!("CARGO_MANIFEST_DIR")).join("diagrams");
    let text = std::fs::read_to_string(folder.join("obj-soccer-ball.toml")).unwrap();
    let mut h = harness(ShadelabApp::new(edit::default_diagram(), None));
    h.state_mut().open_read(vec![
        Ok(("obj-soccer-ball.toml".to_owned(), text.clone())),
        Ok(("soccer_ball.obj".to_owned(), TETRAHEDRON.to_owned())),
    ]);
    settle(&mut h);
    let app = h.state();
    assert_eq!(app.error(), None);
    assert_eq!(app.file(), Some(Path::new("obj-soccer-ball.toml")));
    let path = Path::new("obj-soccer-ball.toml");
    assert_eq!(app.document(), &diagram::parse(&text, path).unwrap());
    assert_eq!(
        figure(app).objects[0].mesh.triangles.len(),
        4,
        "the model picked with the diagram, not the one on disk"
    );
    let exported = h.state().export(ExportFormat::Svg).unwrap();
    assert!(!exported.is_empty(), "exports read the same files");

    // An OBJ on its own becomes the selected object's mesh; a broken one changes nothing.
    let mut h = harness(ShadelabApp::new(edit::default_diagram(), None));
    h.state_mut()
        .open_read(vec![Ok(("tetra.obj".to_owned(), TETRAHEDRON.to_owned()))]);
    settle(&mut h);
    assert_eq!(
        h.state().document().objects[0].mesh,
        diagram::MeshSpec::Obj("tetra.obj".to_owned())
    );
    assert_eq!(figure(h.state()).objects[0].mesh.triangles.len(), 4);
    let before = h.state().document().clone();
    h.state_mut().open_read(vec![Ok((
        "broken.obj".to_owned(),
        "v 0 0\nf 1 2 9\n".to_owned(),
    ))]);
    settle(&mut h);
    assert_eq!(h.state().document(), &before);
    let error = h.state().error().expect("the error is shown");
    assert!(error.contains("broken.obj"), "{error}");

    // What cannot be read, or is neither a diagram nor a model, is named.
    h.state_mut().open_read(vec![
        Ok(("notes.txt".to_owned(), String::new())),
        Err("cannot read huge.toml: it is 80 MB; the limit is 67 MB".to_owned()),
    ]);
    settle(&mut h);
    assert_eq!(h.state().document(), &before);
    assert!(
        h.state().status().contains("huge.toml"),
        "{}",
        h.state().status()
    );
}

#[test]
fn a_dropped_obj_file_becomes_the_selected_objects_mesh() {
    let dir = temp_dir("drop-obj");
    let file = dir.join("tetra.obj");
    std::fs::write(&file, TETRAHEDRON).unwrap();
    let mut h = harness(ShadelabApp::new(edit::default_diagram(), None));
    h.input_mut()
        .dropped_files
        .push(std::sync::Arc::new(Dropped(file.clone())));
    settle(&mut h);
    assert_eq!(
        h.state().document().objects[0].mesh,
        diagram::MeshSpec::Obj(file.display().to_string())
    );
    assert_eq!(figure(h.state()).objects[0].mesh.triangles.len(), 4);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn scene_links_reopen_the_scene_and_broken_ones_change_nothing() {
    let mut h = harness(ShadelabApp::new(edit::default_diagram(), None));
    assert_eq!(h.state_mut().open_link("#diagram=spot-floor"), Ok(true));
    settle(&mut h);
    let expected = diagram::load_sheet(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("diagrams/spot-floor.toml"),
    )
    .unwrap();
    assert!(expected.panels.len() > 1);
    assert_eq!(
        images(h.state())[0].sheet.panels.len(),
        expected.panels.len(),
        "a linked sheet opens as a sheet"
    );
    assert_eq!(h.state().link_fragment(), "diagram=spot-floor");

    h.state_mut().document_mut().objects[0].shading = ShadingSpec::Flat;
    let changed = h.state().document().clone();
    let fragment = h.state().link_fragment();
    assert!(fragment.starts_with("scene="), "{fragment}");
    let mut reopened = ShadelabApp::new(edit::default_diagram(), None);
    assert_eq!(reopened.open_link(&format!("#{fragment}")), Ok(true));
    assert_eq!(reopened.document(), &changed);

    for broken in [
        format!("#{}", &fragment[..fragment.len() / 2]),
        "#diagram=no-such-figure".to_owned(),
    ] {
        let message = reopened.open_link(&broken).unwrap_err();
        assert!(message.starts_with("This link"), "{message}");
        assert_eq!(reopened.document(), &changed, "{broken}");
    }
    assert_eq!(reopened.open_link("#top"), Ok(false));
}

#[test]
fn overlay_toggles_write_the_document_and_draw_in_the_view() {
    let mut h = harness(ShadelabApp::new(edit::default_diagram(), None));
    let plain = images(h.state())[0].image.clone();

    h.get_by_label("Silhouette").click();
    settle(&mut h);
    let object = &h.state().document().objects[0];
    assert_eq!(object.edges.len(), 1);
    assert_eq!(object.edges[0].show, vec![EdgeKind::Silhouette]);
    assert_eq!(figure(h.state()).objects[0].edges.len(), 1);
    let outlined = images(h.state())[0].image.clone();
    assert_ne!(outlined, plain, "the outline is drawn in the view");

    h.get_by_label("Wireframe").click();
    settle(&mut h);
    assert_eq!(
        h.state().document().objects[0].edges[0].show,
        vec![EdgeKind::Silhouette, EdgeKind::Wireframe]
    );
    h.get_by_label("Wireframe").click();
    h.get_by_label("Silhouette").click();
    settle(&mut h);
    assert!(
        h.state().document().objects[0].edges.is_empty(),
        "a table showing nothing is removed"
    );
    assert_eq!(images(h.state())[0].image, plain, "back to the plain view");

    h.get_by_label("Normals").click();
    h.run();
    h.get_by_label("Face").click();
    settle(&mut h);
    let normals = h.state().document().objects[0].show_normals.clone();
    assert_eq!(normals.map(|n| n.at), Some(NormalsAtSpec::Face));
    assert!(figure(h.state()).objects[0].normals.is_some());

    let glyphs_before = h.state().document().lights[1].glyph;
    assert!(!glyphs_before);
    h.get_by_label("Draw in the figure").click();
    settle(&mut h);
    assert!(h.state().document().lights[1].glyph);
    assert_eq!(figure(h.state()).light_glyphs, vec![1]);
}

/// The render worker's cache keeps the meshes of the last frame, and only those: a light
/// moved (or a material changed) on an OBJ model does not parse its file again, a changed
/// file is parsed again, and the pixels are those drawn without the cache.
#[test]
fn frames_keep_the_meshes_they_drew_and_draw_the_same_pixels() {
    use shadelab::app::files::Files;
    use shadelab::app::render::{FrameCache, Request, render};
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("diagrams/lit-obj-teapot.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let teapot = diagram::parse(&text, &path).unwrap_or_else(|e| panic!("{e}"));
    let request = |doc: &Diagram, files: &Files| Request {
        generation: 1,
        documents: vec![doc.clone()],
        path: path.clone(),
        files: files.clone(),
        scale: 0.5,
        preview: false,
        anchors: Vec::new(),
    };
    let pixels = |frame: &shadelab::app::render::Frame| {
        let images = frame.images.as_ref().unwrap_or_else(|e| panic!("{e}"));
        images[0].image.pixels.clone()
    };
    let files = Files::platform();
    let mut cache = FrameCache::new();
    let first = render(&request(&teapot, &files), &mut cache);
    // The three panels of the sweep share one mesh.
    assert_eq!(cache.kept_meshes(), 1);
    let mut moved = teapot.clone();
    moved.lights[1].position = Some([4.0, 6.0, 5.0]);
    let again = render(&request(&moved, &files), &mut cache);
    assert_eq!(cache.kept_meshes(), 1);
    assert_eq!(
        pixels(&again),
        pixels(&render(&request(&moved, &files), &mut FrameCache::new()))
    );
    assert_ne!(pixels(&again), pixels(&first));
    // The same path with other text is another mesh; the old one is forgotten.
    let mut edited = files.clone();
    let obj = path.parent().unwrap().join("models/teapot.obj");
    let scaled: String = (std::fs::read_to_string(&obj).unwrap().lines())
        .map(|l| match l.strip_prefix("v ") {
            Some(xyz) => {
                let v: Vec<f32> = xyz.split_whitespace().map(|c| c.parse().unwrap()).collect();
                format!("v {} {} {}\n", v[0] * 0.5, v[1] * 0.5, v[2] * 0.5)
            }
            None => format!("{l}\n"),
        })
        .collect();
    edited.insert(obj, scaled);
    let smaller = render(&request(&moved, &edited), &mut cache);
    assert_eq!(cache.kept_meshes(), 1);
    assert_eq!(
        pixels(&smaller),
        pixels(&render(&request(&moved, &edited), &mut FrameCache::new()))
    );
    assert_ne!(pixels(&smaller), pixels(&again));
    // A frame without the teapot keeps only its own sphere.
    render(&request(&edit::default_diagram(), &files), &mut cache);
    assert_eq!(cache.kept_meshes(), 1);
}
