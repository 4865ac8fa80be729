//! Diagram files: the documented form parses, and bad input gets a precise diagnostic.

use std::path::Path;
use std::sync::Arc;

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
fn a_label_describes_keys_of_the_figure_with_indices_that_exist() {
    let with = |describes: &str| {
        format!(
            "{ISSUE_EXAMPLE}[[labels]]\ntext = \"Phong\"\nat = [10, 20]\ndescribes = {describes}\n"
        )
    };
    let line = |text: &str| {
        text.lines()
            .position(|l| l.starts_with("describes"))
            .unwrap()
            + 1
    };
    load(&with("\"objects.0.shading\"")).expect("a key of the figure");
    load(&with("[\"objects.0.shading\", \"lights.0.attenuation\"]")).expect("two keys");
    let text = with("\"objects.0.shadng\"");
    let e = error(&text);
    assert_eq!(e.line, line(&text), "{e}");
    assert!(e.message.contains("`objects.0.shadng` is not a key"), "{e}");
    let text = with("\"objects.3.shading\"");
    let e = error(&text);
    assert_eq!(e.line, line(&text), "{e}");
    assert_eq!(
        e.message, "there is no `objects.3.shading`: `objects` has 1 entry",
        "{e}"
    );
    for sheet_key in ["\"title\"", "\"labels.0.text\"", "\"panels\""] {
        let e = error(&with(sheet_key));
        assert!(e.message.contains("is not a key of a figure"), "{e}");
    }
}

#[test]
fn a_label_drawn_in_every_panel_cannot_describe_what_a_panel_sets() {
    let text = PANELS.to_owned()
        + "[[labels]]\ntext = \"flat\"\nat = [10, 20]\ndescribes = \"objects.0.shading\"\n";
    let e = sheet(&text).expect_err("panel 2 sets the shading");
    let line = text
        .lines()
        .position(|l| l.starts_with("describes"))
        .unwrap()
        + 1;
    assert_eq!(e.line, line, "{e}");
    assert!(
        e.message.contains("`objects.0.shading` is set by panel 2"),
        "{e}"
    );
    let shared = text.replace(
        "describes = \"objects.0.shading\"",
        "describes = \"objects.0.mesh\"",
    );
    sheet(&shared).expect("no panel sets the mesh");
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
        e.to_string().contains("stacks") && e.message.contains("between 2"),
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
        e.message.contains("unobtainium") && e.to_string().contains("copper"),
        "{e}"
    );
}

#[test]
fn a_missing_obj_file_is_reported_on_the_mesh_line() {
    let e = error(&ISSUE_EXAMPLE.replace(
        "{ sphere = { stacks = 32, slices = 64 } }",
        "{ obj = \"missing.obj\" }",
    ));
    assert_eq!(e.line, 22, "{e}");
    assert!(e.message.contains("missing.obj"), "{e}");
    // A misspelt OBJ path gets the nearest OBJ file of its folder.
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("diagrams/x.toml");
    let text = ISSUE_EXAMPLE.replace(
        "{ sphere = { stacks = 32, slices = 64 } }",
        "{ obj = \"models/tepot.obj\" }",
    );
    let d = diagram::parse(&text, &path).unwrap();
    let e = diagram::resolve_source(&d, &text, &path, &Disk).expect_err("no such file");
    assert!(
        e.to_string().contains("did you mean `models/teapot.obj`?"),
        "{e}"
    );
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
        e.to_string().contains("set by panel 2") && e.message.contains("non-zero"),
        "{e}"
    );
    let text = PANELS.replace(
        "\"objects.0.shading\" = \"flat\"",
        "\"objects.3.shading\" = \"flat\"",
    );
    let e = sheet(&text).expect_err("no such object");
    assert!(e.message.contains("has 1 object"), "{e}");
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
fn headers_wider_than_their_space_are_set_smaller_and_row_headers_stop_widening_the_grid() {
    use shadelab::display::{FontStyle, text_width};
    let with_labels = |columns: &str, rows: &str| {
        let text = PANELS.split("[layout]").next().unwrap().to_owned()
            + &format!(
                "[sweep]\ncolumns = {{ set = \"objects.0.material.shininess\", values = [1.0, 10.0], labels = [\"{columns}\", \"x\"] }}\n\
                 rows = {{ set = \"lights.0.direction\", values = [[0, 0, -1], [1, 0, -1]], labels = [\"{rows}\", \"y\"] }}\n"
            );
        sheet(&text).expect("valid")
    };
    let short = with_labels("n", "front");
    let long = "a header far wider than the hundred-unit panel";
    let wide = with_labels(long, long);
    let header = |s: &shadelab::Sheet, i: usize| s.labels[i].clone();
    assert_eq!(
        header(&short, 1).size,
        18.0,
        "a header that fits keeps its size"
    );
    let (column, row) = (header(&wide, 1), header(&wide, 3));
    assert_eq!(column.text, long);
    // The panel is 100 wide and the gap 8 (the layout default): a column header fits
    // in 108, a row header in three quarters of the panel.
    assert!(column.size < 18.0);
    let column_width = text_width(long, FontStyle::Sans, column.size);
    assert!((column_width - 108.0).abs() < 0.01, "{column_width}");
    // A row header that long is wrapped onto three lines at spaces (the panel is 100
    // high: four lines of 18 would fit) and set as large as its widest line allows.
    assert_eq!(row.text.replace('\n', " "), long);
    let lines: Vec<&str> = row.text.split('\n').collect();
    assert_eq!(lines.len(), 3, "{lines:?}");
    let widest = |size: f32| {
        (lines.iter())
            .map(|l| text_width(l, FontStyle::Sans, size))
            .fold(0.0, f32::max)
    };
    assert!(
        (widest(row.size) - 75.0).abs() < 0.01,
        "{}",
        widest(row.size)
    );
    let one_line = 18.0 * 75.0 / text_width(long, FontStyle::Sans, 18.0);
    assert!(
        row.size > 2.0 * one_line,
        "{} against {one_line} on one line",
        row.size
    );
    // Its lines are a line pitch apart, centred on the row.
    let shape = |label: &shadelab::Label| match label.to_shape() {
        shadelab::display::Shape::Text(text) => text,
        _ => unreachable!("a label is text"),
    };
    let drawn = shape(&row);
    let single = shape(&shadelab::Label {
        text: lines[0].to_owned(),
        ..row.clone()
    });
    let height = |t: &shadelab::display::TextShape| {
        use shadelab::display::PathCommand::{Close, CubicTo, LineTo, MoveTo, QuadTo};
        let ys: Vec<f32> = (t.outline.commands.iter())
            .filter_map(|c| match *c {
                MoveTo(p) | LineTo(p) | QuadTo(_, p) | CubicTo(_, _, p) => Some(p.y),
                Close => None,
            })
            .collect();
        ys.iter().fold(f32::MIN, |a, &b| a.max(b)) - ys.iter().fold(f32::MAX, |a, &b| a.min(b))
    };
    assert!(
        height(&drawn) > height(&single) + 2.0 * 1.1 * row.size,
        "{}",
        height(&drawn)
    );
    assert!((drawn.width - widest(row.size)).abs() < 0.01);
    // A header a little too wide is set a little smaller, not wrapped.
    let slightly = with_labels("n", "a bit wide");
    let row = header(&slightly, 3);
    assert!(
        row.text == "a bit wide" && (0.8 * 18.0..18.0).contains(&row.size),
        "{row:?}"
    );
    let longer = with_labels("n", &format!("{long}, and longer still"));
    assert_eq!(
        longer.size, wide.size,
        "the grid is as wide as for the long header"
    );
    assert!(short.size.x < wide.size.x);
}

/// An OBJ file in memory that counts how often it is read.
struct CountedObj {
    reads: std::cell::Cell<usize>,
}

impl diagram::FileSource for CountedObj {
    fn read(&self, _path: &Path) -> Result<String, String> {
        self.reads.set(self.reads.get() + 1);
        // A square pyramid without normals: its vertex normals depend on the weighting.
        Ok("v 0 0 0\nv 1 0 0\nv 1 0 1\nv 0 0 1\nv 0.5 1 0.5\n\
            f 1 2 3 4\nf 1 5 2\nf 2 5 3\nf 3 5 4\nf 4 5 1\n"
            .into())
    }
}

#[test]
fn panels_that_describe_the_same_mesh_share_one() {
    let sweep = |axis: &str| {
        let text = PANELS
            .split("[layout]")
            .next()
            .unwrap()
            .replace("mesh = \"cube\"", "mesh = { obj = \"pyramid.obj\" }")
            + "[sweep]\n"
            + axis;
        let path = Path::new("panels.toml");
        let files = CountedObj {
            reads: std::cell::Cell::new(0),
        };
        let d = diagram::parse(&text, path).unwrap_or_else(|e| panic!("{e}"));
        let s = diagram::resolve_sheet(&d, &text, path, &files).unwrap_or_else(|e| panic!("{e}"));
        (s, files.reads.get())
    };
    let (materials, reads) = sweep(
        "columns = { set = \"objects.0.material.shininess\", values = [1.0, 10.0, 100.0] }\n",
    );
    // Each panel reads the file (a file that changed between panels is noticed), and
    // the first one's mesh serves all three.
    assert_eq!(reads, 3);
    let meshes: Vec<_> = (materials.panels.iter())
        .map(|p| &p.figure.objects[0].mesh)
        .collect();
    assert!(meshes.iter().all(|m| Arc::ptr_eq(m, meshes[0])));
    assert_eq!(meshes[0].triangles.len(), 6);
    // The same file under two normal weightings is two meshes.
    let (weightings, reads) = sweep(
        "columns = { set = \"objects.0.normals\", values = [\"area\", \"angle\", \"area\"] }\n",
    );
    assert_eq!(reads, 3);
    let meshes: Vec<_> = (weightings.panels.iter())
        .map(|p| &p.figure.objects[0].mesh)
        .collect();
    assert_ne!(meshes[0].normals, meshes[1].normals);
    assert!(Arc::ptr_eq(meshes[0], meshes[2]));
    // Each panel's own mesh is its own.
    let (resolutions, _) = sweep(
        "columns = { set = \"objects.0.mesh\", values = [{ sphere = { stacks = 4, slices = 8 } }, \
         { sphere = { stacks = 6, slices = 8 } }] }\n",
    );
    let triangles: Vec<usize> = (resolutions.panels.iter())
        .map(|p| p.figure.objects[0].mesh.triangles.len())
        .collect();
    assert_eq!(triangles, [2 * 3 * 8, 2 * 5 * 8]);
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

// ---- Issue 10: defects found writing figures by hand. Each test failed before its fix.

/// A sweep base: one object with a preset material, one light.
const SWEEP_BASE: &str = r##"[canvas]
width = 120
height = 90
[[lights]]
type = "point"
position = [3, 3, 5]
[[objects]]
mesh = { sphere = { stacks = 8, slices = 12 } }
material = "gold"
"##;

fn sweep(axes: &str) -> Result<shadelab::Sheet, Diagnostic> {
    sheet(&format!("{SWEEP_BASE}[sweep]\n{axes}"))
}

/// The line (1-based) of `needle` in `text`.
fn line_of(text: &str, needle: &str) -> usize {
    text.lines()
        .position(|l| l.contains(needle))
        .unwrap_or_else(|| panic!("`{needle}` not in the text"))
        + 1
}

#[test]
fn an_axis_that_replaces_what_the_other_sets_is_an_error_naming_both() {
    let axes = "columns = { set = \"objects.0.material.shininess\", values = [5, 30, 150], label = \"n = {}\" }\n\
                rows = { set = \"objects.0\", values = [{ mesh = \"cube\" }, { mesh = \"teapot\" }] }\n";
    let e = sweep(axes).expect_err("the rows would throw the columns' shininess away");
    let text = format!("{SWEEP_BASE}[sweep]\n{axes}");
    assert_eq!(e.line, line_of(&text, "rows ="), "{e}");
    let shown = e.to_string();
    assert!(
        shown.contains("objects.0.material.shininess") && shown.contains("`objects.0`"),
        "names both keys: {shown}"
    );
    assert!(
        shown.contains(&format!("panels.toml:{}:", line_of(&text, "columns ="))),
        "points at the other axis too: {shown}"
    );
    // The other way round, and the same key on both axes.
    let e = sweep(
        "columns = { set = \"objects.0\", values = [{ mesh = \"cube\" }] }\n\
         rows = { set = \"objects.0.shading\", values = [\"flat\", \"phong\"] }\n",
    )
    .expect_err("the columns' object is partly replaced by the rows");
    assert!(e.to_string().contains("objects.0.shading"), "{e}");
    let e = sweep(
        "columns = { set = \"objects.0.shading\", values = [\"flat\", \"phong\"] }\n\
         rows = { set = \"objects.0.shading\", values = [\"gouraud\"] }\n",
    )
    .expect_err("the same key on both axes");
    assert!(e.message.contains("both"), "{e}");
}

#[test]
fn a_panel_that_sets_a_key_and_a_key_inside_it_is_an_error() {
    let text = format!(
        "{SWEEP_BASE}[[panels]]\nset = {{ \"objects.0\" = {{ mesh = \"cube\" }}, \"objects.0.material.shininess\" = 9 }}\n"
    );
    let e = sheet(&text).expect_err("one replacement hides the other");
    assert!(
        e.to_string().contains("objects.0.material.shininess"),
        "{e}"
    );
}

#[test]
fn an_error_in_the_rows_points_at_the_rows() {
    let axes = "columns = { set = \"objects.0.shading\", values = [\"flat\", \"phong\"] }\n\
                rows = { set = \"objects.0.reflection\", values = [\"phong\", \"blin-phong\"] }\n";
    let text = format!("{SWEEP_BASE}[sweep]\n{axes}");
    let e = sweep(axes).expect_err("unknown reflection");
    assert_eq!(e.line, line_of(&text, "rows ="), "{e}");
    let column = text
        .lines()
        .nth(e.line - 1)
        .unwrap()
        .find("\"blin-phong\"")
        .unwrap()
        + 1;
    assert_eq!(e.column, column, "points at the bad value: {e}");
    assert!(
        e.to_string().contains("blinn-phong"),
        "suggests the value: {e}"
    );
}

#[test]
fn an_axis_may_set_several_keys_at_once() {
    let s = sweep(
        "rows = { set = [\"objects.0.shading\", \"objects.0.reflection\"], \
         values = [[\"phong\", \"phong\"], [\"phong\", \"blinn-phong\"], [\"flat\", \"phong\"]], \
         labels = [\"Phong\", \"Blinn-Phong\", \"flat\"] }\n",
    )
    .expect("valid");
    assert_eq!(s.panels.len(), 3);
    use shadelab::display::ShadingMode;
    use shadelab::lighting::{Illumination, Reflection};
    let modes: Vec<_> = s
        .panels
        .iter()
        .map(|p| {
            (
                p.figure.objects[0].shading,
                p.figure.objects[0].illumination,
            )
        })
        .collect();
    assert_eq!(
        modes,
        [
            (ShadingMode::Phong, Illumination::Phong(Reflection::Phong)),
            (
                ShadingMode::Phong,
                Illumination::Phong(Reflection::BlinnPhong)
            ),
            (ShadingMode::Flat, Illumination::Phong(Reflection::Phong)),
        ]
    );
    let texts: Vec<&str> = s.labels.iter().map(|l| l.text.as_str()).collect();
    assert_eq!(texts, ["Phong", "Blinn-Phong", "flat"]);
    let e = sweep(
        "rows = { set = [\"objects.0.shading\", \"objects.0.reflection\"], values = [[\"phong\"]] }\n",
    )
    .expect_err("one value for two keys");
    assert!(
        e.message.contains("a list of 2 values") && e.message.contains("1"),
        "{e}"
    );
}

#[test]
fn panel_grids_get_row_and_column_headers() {
    let text = format!(
        "{SWEEP_BASE}[layout]\ncolumns = 2\ncolumn_headers = [\"flat\", \"smooth\"]\nrow_headers = [\"cube\", \"sphere\"]\n\
         [[panels]]\nset = {{ \"objects.0.shading\" = \"flat\", \"objects.0.mesh\" = \"cube\" }}\n\
         [[panels]]\nset = {{ \"objects.0.mesh\" = \"cube\" }}\n\
         [[panels]]\nset = {{ \"objects.0.shading\" = \"flat\" }}\n\
         [[panels]]\n"
    );
    let s = sheet(&text).expect("valid");
    let texts: Vec<&str> = s.labels.iter().map(|l| l.text.as_str()).collect();
    assert_eq!(texts, ["flat", "smooth", "cube", "sphere"]);
    let e = sheet(&text.replace("[\"cube\", \"sphere\"]", "[\"a\", \"b\", \"c\"]"))
        .expect_err("three row headers for two rows");
    assert!(
        e.message.contains("3") && e.message.contains("2 rows"),
        "{e}"
    );
}

#[test]
fn a_preset_takes_overrides() {
    let gold = shadelab::lighting::Material::preset("gold").unwrap();
    let text = SWEEP_BASE.replace(
        "material = \"gold\"",
        "material = { preset = \"gold\", shininess = 10 }",
    );
    let f = load(&text).expect("valid");
    assert_eq!(
        f.objects[0].material,
        shadelab::lighting::Material {
            shininess: 10.0,
            ..gold
        }
    );
    // Dotted paths reach into a preset given by name.
    let s = sweep("columns = { set = \"objects.0.material.shininess\", values = [5, 30, 150] }\n")
        .expect("a preset's field can be swept");
    let shininess: Vec<f32> = s
        .panels
        .iter()
        .map(|p| p.figure.objects[0].material.shininess)
        .collect();
    assert_eq!(shininess, [5.0, 30.0, 150.0]);
    assert!(
        s.panels
            .iter()
            .all(|p| p.figure.objects[0].material.diffuse == gold.diffuse)
    );
    let e = error(&SWEEP_BASE.replace(
        "material = \"gold\"",
        "material = { preset = \"golld\", shininess = 10 }",
    ));
    assert!(e.to_string().contains("did you mean `gold`"), "{e}");
    // The document keeps the overrides through the app's save.
    let d = diagram::parse(&text, Path::new("a.toml")).unwrap();
    assert_eq!(
        diagram::parse(&diagram::to_toml(&d), Path::new("b.toml")).unwrap(),
        d
    );
}

#[test]
fn a_material_table_without_a_field_names_it() {
    let e = error(&ISSUE_EXAMPLE.replace(
        "\"gold\"",
        "{ ambient = [0.1, 0.1, 0.1], diffuse = [0.5, 0.5, 0.5], specular = [1, 1, 1] }",
    ));
    assert!(e.message.contains("`shininess`"), "{e}");
    assert_eq!(e.line, 24, "{e}");
    let e = error(&ISSUE_EXAMPLE.replace("\"gold\"", "{ ambient = [1, 1, 1] }"));
    assert!(
        e.message.contains("`diffuse`")
            && e.message.contains("`specular`")
            && e.message.contains("`shininess`")
            && e.message.contains("preset"),
        "{e}"
    );
    let e = error(&ISSUE_EXAMPLE.replace("\"gold\"", "{ preset = \"gold\", shinyness = 3 }"));
    assert!(e.to_string().contains("did you mean `shininess`"), "{e}");
}

#[test]
fn misspelt_keys_presets_meshes_and_values_get_a_suggestion() {
    let cases = [
        ("position = [3.0", "positon = [3.0", "`position`"),
        ("\"gold\"", "\"rubby\"", "`ruby`"),
        ("shading = \"phong\"", "shading = \"gouraurd\"", "`gouraud`"),
        (
            "mesh = { sphere = { stacks = 32, slices = 64 } }",
            "mesh = { shpere = { stacks = 32, slices = 64 } }",
            "`sphere`",
        ),
        (
            "mesh = { sphere = { stacks = 32, slices = 64 } }",
            "mesh = \"teapott\"",
            "`teapot`",
        ),
        ("stacks = 32", "stacks = 32, slice = 64", "`slices`"),
    ];
    for (from, to, suggestion) in cases {
        let e = error(&ISSUE_EXAMPLE.replacen(from, to, 1));
        let shown = e.to_string();
        assert!(
            shown.contains(&format!("did you mean {suggestion}")),
            "{to}: {shown}"
        );
    }
}

#[test]
fn messages_use_plain_words_and_numbers_as_written() {
    let e = error(&ISSUE_EXAMPLE.replace("width = 600", "width = \"wide\""));
    assert!(!e.message.contains("f64"), "{e}");
    assert!(e.message.contains("a number"), "{e}");
    assert!(
        e.to_string().contains("canvas.width"),
        "names the field: {e}"
    );
    let e = error(&ISSUE_EXAMPLE.replace("eye = [0.0, 0.0, 5.0]", "eye = [0.0, 5.0]"));
    assert!(e.message.contains("a list of 3 numbers"), "{e}");
    let e = error(&ISSUE_EXAMPLE.replace("stacks = 32", "stacks = -2"));
    assert!(!e.message.contains("u32"), "{e}");
    let spot = ISSUE_EXAMPLE.replace(
        "type = \"point\"",
        "type = \"spot\"\ndirection = [0, 0, -1]\ncutoff = 95",
    );
    let e = error(&spot);
    assert!(
        e.message.contains("90") && !e.message.contains("90.0000"),
        "{e}"
    );
    let e = error(&ISSUE_EXAMPLE.replace("far = 100.0", "far = 0.05"));
    assert!(
        e.message.contains("0.1") && !e.message.contains("0.100"),
        "{e}"
    );
    let e = error(&ISSUE_EXAMPLE.replace("background = \"#ffffff\"", "background = \"white\""));
    assert!(
        e.message.contains("#rgb"),
        "`#fff` is accepted, so say so: {e}"
    );
    load(&ISSUE_EXAMPLE.replace("background = \"#ffffff\"", "background = \"#fff\"")).unwrap();
    let text = PANELS.replace(
        "\"objects.0.shading\" = \"flat\"",
        "\"objects.3.shading\" = \"flat\"",
    );
    let e = sheet(&text).expect_err("no such object");
    assert!(!e.message.contains("1 entries"), "{e}");
    assert!(e.message.contains("1 object"), "{e}");
}

/// `shadelab materials` lists `default` too (tests/cli.rs checks that every name
/// offered here is in its table).
#[test]
fn an_unknown_preset_points_at_the_materials_table() {
    let e = error(&ISSUE_EXAMPLE.replace("\"gold\"", "\"unobtainium\""));
    assert!(e.to_string().contains("`shadelab materials` lists"), "{e}");
}

#[test]
fn a_spot_cutoff_of_180_is_opengls_point_light() {
    let spot = ISSUE_EXAMPLE.replace(
        "type = \"point\"",
        "type = \"spot\"\ndirection = [0, 0, -1]\ncutoff = 180",
    );
    let f = load(&spot).expect("cutoff = 180 means no cone");
    let point = load(ISSUE_EXAMPLE).unwrap();
    assert_eq!(f.lights[0], point.lights[0], "lights like a point light");
}

#[test]
fn an_error_in_an_obj_file_names_the_diagram_that_loads_it() {
    let dir = std::env::temp_dir().join(format!("shadelab-obj-note-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("bad.obj"), "v 0 0 0\nv 1 x 0\n").unwrap();
    let text = ISSUE_EXAMPLE.replace(
        "{ sphere = { stacks = 32, slices = 64 } }",
        "{ obj = \"bad.obj\" }",
    );
    let path = dir.join("figure.toml");
    std::fs::write(&path, &text).unwrap();
    let e = diagram::load_sheet(&path).expect_err("bad OBJ");
    let shown = e.to_string();
    assert!(shown.contains("bad.obj:2:5"), "{shown}");
    assert!(
        shown.contains(&format!("note: loaded by {}:22:", path.display())),
        "{shown}"
    );
    let e = diagram::load(&path).expect_err("bad OBJ");
    assert!(e.to_string().contains("note: loaded by"), "{e}");
    std::fs::write(dir.join("bad.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n").unwrap();
    let e = diagram::load(&path).expect_err("index out of range");
    assert!(e.message.contains("3 vertices"), "{e}");
}

/// The sheet's warnings, which `load_checked` (reading the text from a file) finds too.
fn warnings(text: &str) -> Vec<Diagnostic> {
    let dir = std::env::temp_dir().join(format!("shadelab-warn-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!("warn-{:016x}.toml", fnv(text)));
    std::fs::write(&path, text).unwrap();
    let d = diagram::parse(text, &path).unwrap_or_else(|e| panic!("{e}"));
    let s = diagram::resolve_sheet(&d, text, &path, &Disk).unwrap_or_else(|e| panic!("{e}"));
    let found = diagram::lint(&d, &s, text, &path);
    assert!(
        found
            .iter()
            .all(|w| w.severity == diagram::Severity::Warning)
    );
    let checked = diagram::load_checked(&path, &Disk).unwrap_or_else(|e| panic!("{e}"));
    let shown = |w: &[Diagnostic]| w.iter().map(|w| format!("{w}\n")).collect::<String>();
    assert_eq!(shown(&checked.warnings), shown(&found));
    std::fs::remove_file(&path).unwrap();
    found
}

/// A 64-bit FNV-1a hash of `text`: a file name of its own for each test's diagram.
fn fnv(text: &str) -> u64 {
    text.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x100_0000_01b3)
    })
}

#[test]
fn a_probe_that_misses_every_surface_is_a_warning() {
    assert!(
        warnings(ISSUE_EXAMPLE).is_empty(),
        "{:?}",
        warnings(ISSUE_EXAMPLE)
    );
    let text = format!("{ISSUE_EXAMPLE}[[probes]]\nat = [300, 200]\n[[probes]]\nat = [5, 5]\n");
    let found = warnings(&text);
    assert_eq!(found.len(), 1, "{found:?}");
    assert_eq!(found[0].line, line_of(&text, "at = [5, 5]"), "{}", found[0]);
    assert!(
        found[0].to_string().starts_with("warning: "),
        "{}",
        found[0]
    );
    assert!(found[0].message.contains("misses"), "{}", found[0]);
}

#[test]
fn a_label_outside_the_canvas_is_a_warning() {
    let text = format!(
        "{ISSUE_EXAMPLE}[[labels]]\ntext = \"inside\"\nat = [300, 200]\n\
         [[labels]]\ntext = \"far too long to fit at the right edge\"\nat = [590, 200]\nanchor = \"left\"\n"
    );
    let found = warnings(&text);
    assert_eq!(found.len(), 1, "{found:?}");
    assert_eq!(
        found[0].line,
        line_of(&text, "at = [590, 200]"),
        "{}",
        found[0]
    );
    assert!(
        found[0].message.contains("outside the canvas"),
        "{}",
        found[0]
    );
}

#[test]
fn a_label_naming_an_objects_shading_or_material_without_describing_it_is_a_warning() {
    let with = |label: &str| format!("{ISSUE_EXAMPLE}[[labels]]\nat = [300, 200]\n{label}\n");
    let text = with("text = \"Phong: lit at every pixel\"");
    let found = warnings(&text);
    assert_eq!(found.len(), 1, "{found:?}");
    assert_eq!(
        found[0].line,
        line_of(&text, "text = \"Phong"),
        "{}",
        found[0]
    );
    assert!(
        found[0]
            .message
            .contains("names `phong`, the shading of object 1"),
        "{}",
        found[0]
    );
    assert_eq!(
        found[0].context.help.as_deref(),
        Some("add `describes = \"objects.0.shading\"`")
    );
    let declared = with("text = \"Phong: lit at every pixel\"\ndescribes = \"objects.0.shading\"");
    assert!(warnings(&declared).is_empty());
    // The material preset, as words of their own.
    let found = warnings(&with("text = \"Gold, lit by one point light\""));
    assert_eq!(found.len(), 1, "{found:?}");
    assert!(
        found[0]
            .message
            .contains("names `gold`, the material of object 1"),
        "{}",
        found[0]
    );
    assert_eq!(
        found[0].context.help.as_deref(),
        Some("add `describes = \"objects.0.material\"`")
    );
    // Another mode than the object's, a name inside a longer word, or none: nothing to
    // keep true.
    assert!(warnings(&with("text = \"flat would show facets\"")).is_empty());
    assert!(warnings(&with("text = \"a golden highlight\"")).is_empty());
    assert!(warnings(&with("text = \"the highlight\"")).is_empty());
}

#[test]
fn fewer_labels_than_values_is_a_warning() {
    let text = format!(
        "{SWEEP_BASE}[sweep]\ncolumns = {{ set = \"objects.0.material.shininess\", values = [5, 30, 150], labels = [\"low\", \"mid\"] }}\n"
    );
    let found = warnings(&text);
    assert_eq!(found.len(), 1, "{found:?}");
    assert!(
        found[0].message.contains("2 labels") && found[0].message.contains("3 values"),
        "{}",
        found[0]
    );
}

#[test]
fn a_light_that_lights_nothing_visible_is_a_warning() {
    // The second light is behind the sphere, seen from the eye.
    let text = ISSUE_EXAMPLE.replace(
        "[[objects]]",
        "[[lights]]\ntype = \"directional\"\ndirection = [0, 0, 1]\n[[objects]]",
    );
    let found = warnings(&text);
    assert_eq!(found.len(), 1, "{found:?}");
    assert_eq!(
        found[0].line,
        line_of(&text, "type = \"directional\"") - 1,
        "at the light's [[lights]]: {}",
        found[0]
    );
    assert!(found[0].message.contains("lights nothing"), "{}", found[0]);
    // A spot aimed away from everything.
    let text = ISSUE_EXAMPLE.replace(
        "type = \"point\"",
        "type = \"spot\"\ndirection = [1, 1, 1]\ncutoff = 10",
    );
    assert_eq!(warnings(&text).len(), 1);
    // A narrow spot in the middle of a big floor quad still lights it.
    let floor = r##"
[camera]
eye = [0, 4, 4]
[[lights]]
type = "spot"
position = [0, 2, 0]
direction = [0, -1, 0]
cutoff = 4
[[objects]]
mesh = { plane = { divisions = 1 } }
transform = { scale = [3, 1, 3] }
"##;
    assert!(warnings(floor).is_empty(), "{:?}", warnings(floor));
}

#[test]
fn a_glyph_that_is_not_drawn_is_a_warning() {
    let scene = |position: &str| {
        format!(
            "[[lights]]\ntype = \"point\"\nposition = [2, 2, 4]\n\
             [[lights]]\ntype = \"point\"\nposition = {position}\nglyph = true\n\
             [[objects]]\nmesh = {{ sphere = {{ stacks = 16, slices = 32 }} }}\n"
        )
    };
    let glyph_warnings = |text: &str| -> Vec<Diagnostic> {
        warnings(text)
            .into_iter()
            .filter(|w| w.message.contains("glyph"))
            .collect()
    };
    assert!(glyph_warnings(&scene("[0.5, 0.5, 2]")).is_empty());
    for (position, why) in [
        ("[0, 0, 9]", "behind the camera or off the canvas"),
        ("[6, 0, 2]", "behind the camera or off the canvas"),
        ("[0, 0, -3]", "the surface hides the light"),
    ] {
        let text = scene(position);
        let found = glyph_warnings(&text);
        assert_eq!(found.len(), 1, "{position}: {found:?}");
        assert!(found[0].message.contains(why), "{position}: {}", found[0]);
        assert_eq!(
            found[0].line,
            line_of(&text, "glyph = true"),
            "{}",
            found[0]
        );
        assert_eq!(found[0].context.field.as_deref(), Some("lights.1.glyph"));
    }
}

#[test]
fn the_bundled_diagrams_have_no_warnings() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("diagrams");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    for file in files {
        let text = std::fs::read_to_string(&file).unwrap();
        let d = diagram::parse(&text, &file).unwrap();
        let s = diagram::resolve_sheet(&d, &text, &file, &Disk).unwrap();
        let found = diagram::lint(&d, &s, &text, &file);
        assert!(
            found.is_empty(),
            "{}",
            found.iter().map(|w| format!("{w}\n")).collect::<String>()
        );
        // What `render` draws: the panels lowered once, for the warnings and the figure.
        let checked = diagram::load_checked(&file, &Disk).unwrap();
        assert!(checked.warnings.is_empty());
        assert_eq!(checked.lowered.len(), s.panels.len());
        assert!(
            checked.display_list() == s.display_list(),
            "{} draws what its sheet draws",
            file.display()
        );
    }
}

/// The README's key reference: the rows of its table, by key path.
fn readme_reference() -> Vec<(String, String)> {
    let readme =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("README.md")).unwrap();
    let section = readme
        .split("### Every key")
        .nth(1)
        .expect("README has a `### Every key` reference");
    let section = section.split("\n## ").next().unwrap();
    section
        .lines()
        .filter_map(|row| {
            let key = row.strip_prefix("| `")?.split('`').next()?;
            Some((key.to_owned(), row.to_owned()))
        })
        .collect()
}

/// Every key the parser knows (read off the serde types, so new keys are included) has
/// a row in the README reference, whose text names every value an enum key takes.
#[test]
fn every_key_the_parser_knows_is_in_the_readme() {
    let traced = diagram::schema::trace().expect("the format's serde types can be traced");
    assert!(traced.shape("objects.N.material.shininess").is_some());
    let rows = readme_reference();
    let mut missing = Vec::new();
    for (path, shape) in diagram::schema::schema().keys() {
        if path.ends_with(".N") {
            continue;
        }
        let Some((_, row)) = rows.iter().find(|(key, _)| key == path) else {
            missing.push(format!("{path} ({shape:?})"));
            continue;
        };
        // Lists of names (`models = ["phong"]`) list them on the list's row.
        let item = diagram::schema::schema().shape(&format!("{path}.N"));
        if let diagram::schema::Shape::OneOf(variants) = item.unwrap_or(shape) {
            for v in variants {
                let written = if v.unit {
                    format!("\"{}\"", v.name)
                } else {
                    format!("{{ {} = ", v.name)
                };
                if !row.contains(&written) {
                    missing.push(format!("{path}: value {written}"));
                }
            }
        }
    }
    for (key, _) in &rows {
        assert!(
            diagram::schema::schema().shape(key).is_some(),
            "the README documents `{key}`, which the parser does not know"
        );
    }
    assert!(
        missing.is_empty(),
        "not in README.md:\n{}",
        missing.join("\n")
    );
}

#[test]
fn lists_longer_than_the_key_takes_are_errors_at_the_extra_value() {
    let e = error(&ISSUE_EXAMPLE.replace("eye = [0.0, 0.0, 5.0]", "eye = [0.0, 0.0, 5.0, 1.0]"));
    assert_eq!(e.context.field.as_deref(), Some("camera.eye"), "{e}");
    assert!(e.message.contains("found a list of 4"), "{e}");
    assert_eq!((e.line, e.column), (7, 23), "at the fourth value: {e}");
    let e = error(&ISSUE_EXAMPLE.replace(
        "position = [3.0, 3.0, 5.0]",
        "position = [3.0, 3.0, 5.0, 9.0]",
    ));
    assert_eq!(e.context.field.as_deref(), Some("lights.0.position"), "{e}");
    assert_eq!((e.line, e.column), (16, 28), "{e}");
}
