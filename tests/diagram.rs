//! Diagram files: the documented form parses, and bad input gets a precise diagnostic.

use std::path::Path;

use shadelab::diagram::{self, Diagnostic, Disk};

const ISSUE_EXAMPLE: &str = r##"
[canvas]
width = 600
height = 400
background = "#ffffff"
[camera]
eye = [0.0, 0.0, 5.0]
target = [0.0, 0.0, 0.0]
up = [0.0, 1.0, 0.0]
projection = "perspective"
fov_y = 30.0
near = 0.1
far = 100.0
[[lights]]
type = "point"
position = [3.0, 3.0, 5.0]
ambient = [0.1, 0.1, 0.1]
diffuse = [1.0, 1.0, 1.0]
specular = [1.0, 1.0, 1.0]
attenuation = [1.0, 0.0, 0.0]
[[objects]]
mesh = { sphere = { stacks = 32, slices = 64 } }
transform = { translate = [0, 0, 0], rotate_deg = [0, 0, 0], scale = [1, 1, 1] }
material = "gold"
shading = "phong"
reflection = "phong"
"##;

fn load(text: &str) -> Result<shadelab::Figure, Diagnostic> {
    let path = Path::new("test.toml");
    let d = diagram::parse(text, path)?;
    diagram::resolve_source(&d, text, path, &Disk)
}

fn error(text: &str) -> Diagnostic {
    load(text).expect_err("the diagram must be rejected")
}

#[test]
fn the_documented_example_resolves() {
    let figure = load(ISSUE_EXAMPLE).expect("valid");
    assert_eq!(figure.size, glam::Vec2::new(600.0, 400.0));
    assert_eq!(figure.objects.len(), 1);
    assert_eq!(
        figure.objects[0].material,
        shadelab::lighting::Material::preset("gold").unwrap()
    );
    assert_eq!(figure.lights[0].ambient, glam::Vec3::splat(0.1));
}

#[test]
fn the_document_round_trips_through_toml() {
    let d = diagram::parse(ISSUE_EXAMPLE, Path::new("a.toml")).unwrap();
    let text = diagram::to_toml(&d);
    assert_eq!(diagram::parse(&text, Path::new("b.toml")).unwrap(), d);
}

#[test]
fn unknown_keys_are_errors_with_line_and_column() {
    let text = ISSUE_EXAMPLE.replace("fov_y = 30.0", "fov_y = 30.0\nzoom = 2");
    let e = error(&text);
    assert_eq!((e.line, e.column), (12, 1), "{e}");
    assert!(e.message.contains("zoom"), "{e}");
    let shown = e.to_string();
    assert!(
        shown.contains("test.toml:12:1") && shown.contains("zoom = 2") && shown.contains('^'),
        "{shown}"
    );
}

#[test]
fn wrong_types_point_at_the_value() {
    let e = error(&ISSUE_EXAMPLE.replace("width = 600", "width = \"wide\""));
    assert_eq!(e.line, 3, "{e}");
    assert_eq!(e.column, 9, "{e}");
}

#[test]
fn out_of_range_values_point_at_the_value() {
    let e = error(&ISSUE_EXAMPLE.replace("stacks = 32", "stacks = 1"));
    assert_eq!(e.line, 22, "{e}");
    assert!(
        e.message.contains("stacks") && e.message.contains("between 2"),
        "{e}"
    );
    let e = error(&ISSUE_EXAMPLE.replace("fov_y = 30.0", "fov_y = nan"));
    assert_eq!((e.line, e.column), (11, 9), "{e}");
    assert!(e.message.contains("finite"), "{e}");
    let e = error(&ISSUE_EXAMPLE.replace("width = 600", "width = 100000"));
    assert_eq!(e.line, 3, "{e}");
    let e = error(&ISSUE_EXAMPLE.replace("scale = [1, 1, 1]", "scale = [1, 0, 1]"));
    assert!(e.message.contains("non-zero"), "{e}");
}

#[test]
fn lights_need_the_keys_of_their_type() {
    let e = error(&ISSUE_EXAMPLE.replace("position = [3.0, 3.0, 5.0]\n", ""));
    assert!(e.message.contains("point lights need `position"), "{e}");
    assert_eq!(e.line, 14, "points at the [[lights]] table: {e}");
    let e = error(&ISSUE_EXAMPLE.replace("type = \"point\"", "type = \"spot\""));
    assert!(e.message.contains("direction"), "{e}");
    let e = error(&ISSUE_EXAMPLE.replace("type = \"point\"", "type = \"laser\""));
    assert_eq!(e.line, 15, "{e}");
    let e = error(&ISSUE_EXAMPLE.replace("type = \"point\"", "type = \"ambient\""));
    assert!(
        e.message.contains("ambient lights take no `position`"),
        "{e}"
    );
}

#[test]
fn unknown_materials_list_the_presets() {
    let e = error(&ISSUE_EXAMPLE.replace("\"gold\"", "\"unobtainium\""));
    assert_eq!(e.line, 24, "{e}");
    assert!(
        e.message.contains("unobtainium") && e.message.contains("copper"),
        "{e}"
    );
    let e = error(&ISSUE_EXAMPLE.replace("\"gold\"", "{ ambient = [1, 1, 1] }"));
    assert!(e.message.contains("material preset name"), "{e}");
}

#[test]
fn a_missing_obj_file_is_reported_on_the_mesh_line() {
    let e = error(&ISSUE_EXAMPLE.replace(
        "{ sphere = { stacks = 32, slices = 64 } }",
        "{ obj = \"missing.obj\" }",
    ));
    assert_eq!(e.line, 22, "{e}");
    assert!(e.message.contains("missing.obj"), "{e}");
}

#[test]
fn syntax_errors_have_positions() {
    let e = error("[canvas]\nwidth = 600\nheight = = 4\n");
    assert_eq!(e.line, 3, "{e}");
}

const PANELS: &str = r##"
title = "t"
[canvas]
width = 100
height = 80
[[lights]]
type = "directional"
direction = [0, 0, -1]
[[objects]]
mesh = "cube"
material = { ambient = [0.1, 0.1, 0.1], diffuse = [0.5, 0.5, 0.5], specular = [0, 0, 0], shininess = 1 }
[layout]
columns = 2
[[panels]]
caption = "a"
set = { "objects.0.material.diffuse" = [1.0, 0.0, 0.0] }
[[panels]]
caption = "b"
set = { "objects.0.shading" = "flat" }
[[panels]]
caption = "c"
"##;

fn sheet(text: &str) -> Result<shadelab::Sheet, Diagnostic> {
    let path = Path::new("panels.toml");
    let d = diagram::parse(text, path)?;
    diagram::resolve_sheet(&d, text, path, &Disk)
}

#[test]
fn panels_replace_keys_of_the_shared_document() {
    let s = sheet(PANELS).expect("valid");
    assert_eq!(s.panels.len(), 3);
    let red = shadelab::lighting::Material {
        diffuse: glam::vec3(1.0, 0.0, 0.0),
        ..s.panels[2].figure.objects[0].material
    };
    assert_eq!(s.panels[0].figure.objects[0].material, red);
    assert_eq!(
        s.panels[1].figure.objects[0].shading,
        shadelab::display::ShadingMode::Flat
    );
    assert_eq!(
        s.panels[2].figure.objects[0].shading,
        shadelab::display::ShadingMode::Phong
    );
    // Two columns: the third panel starts the second row, right below the first.
    assert_eq!(s.panels[2].origin.x, s.panels[0].origin.x);
    assert!(s.panels[2].origin.y > s.panels[0].origin.y + 80.0);
    assert!(s.size.x >= 200.0 && s.size.y >= 160.0);
    let captions: Vec<&str> = s.labels.iter().map(|l| l.text.as_str()).collect();
    assert_eq!(captions, ["t", "a", "b", "c"]);
}

#[test]
fn a_bad_replacement_points_at_the_panel_that_wrote_it() {
    let text = PANELS.replace("\"flat\" }", "\"glossy\" }");
    let e = sheet(&text).expect_err("unknown shading");
    assert_eq!(
        (e.line, e.column),
        (19, 31),
        "points at the replacement value: {e}"
    );
    let text = PANELS.replace(
        "\"objects.0.shading\" = \"flat\"",
        "\"objects.0.transform.scale\" = [0, 1, 1]",
    );
    let e = sheet(&text).expect_err("zero scale");
    assert_eq!(e.line, 19, "{e}");
    assert!(
        e.message.contains("in this panel") && e.message.contains("non-zero"),
        "{e}"
    );
    let text = PANELS.replace(
        "\"objects.0.shading\" = \"flat\"",
        "\"objects.3.shading\" = \"flat\"",
    );
    let e = sheet(&text).expect_err("no such object");
    assert!(e.message.contains("only 1 entries"), "{e}");
}

#[test]
fn a_sweep_makes_a_grid_with_headers() {
    let text = PANELS.split("[layout]").next().unwrap().to_owned()
        + "[sweep]\ncolumns = { set = \"objects.0.material.shininess\", values = [1.0, 10.0, 100.0], label = \"n = {}\" }\n\
           rows = { set = \"lights.0.direction\", values = [[0, 0, -1], [1, 0, -1]], labels = [\"front\", \"side\"] }\n";
    let s = sheet(&text).expect("valid");
    assert_eq!(s.panels.len(), 6);
    assert_eq!(s.panels[4].figure.objects[0].material.shininess, 10.0);
    assert!(s.panels[4].figure.lights[0].kind != s.panels[1].figure.lights[0].kind);
    let texts: Vec<&str> = s.labels.iter().map(|l| l.text.as_str()).collect();
    assert_eq!(texts, ["t", "n = 1", "n = 10", "n = 100", "front", "side"]);
    let list = s.display_list();
    let surfaces = list
        .shapes
        .iter()
        .filter(|s| matches!(s, shadelab::display::Shape::Surface(_)))
        .count();
    assert_eq!(surfaces, 6);
}

#[test]
fn a_single_panel_sheet_draws_exactly_its_figure() {
    let f = load(ISSUE_EXAMPLE).unwrap();
    let s = sheet(ISSUE_EXAMPLE).unwrap();
    assert_eq!(s.display_list(), f.display_list());
}

#[test]
fn absurd_sizes_are_refused_before_rendering() {
    let big = "mesh = { sphere = { stacks = 1000, slices = 1100 } }";
    let two = ISSUE_EXAMPLE.replace("mesh = { sphere = { stacks = 32, slices = 64 } }", big)
        + &format!("[[objects]]\n{big}\n");
    let e = error(&two);
    assert!(e.message.contains("triangles together"), "{e}");
    assert_eq!(e.line, 21, "points at the objects: {e}");
    let e = error(&ISSUE_EXAMPLE.replace("stacks = 32, slices = 64", "stacks = 100000"));
    assert!(e.message.contains("between 2 and 1024"), "{e}");
    let many = PANELS.to_owned() + &"[[panels]]\n".repeat(300);
    let e = sheet(&many).expect_err("too many panels");
    assert!(e.message.contains("the limit is 256"), "{e}");
}
