//! Explanatory diagrams in diagram files: the `[explain]` table round-trips, resolves
//! into the primitive's parameters (defaults = the primitive's `Default`), reports bad
//! values at their line and column, works with panels and sweeps, and the figure set's
//! files draw their primitive.

use std::path::Path;

use glam::Vec2;
use shadelab::diagram::{self, Diagnostic, Disk};
use shadelab::display::{DisplayList, Shape};
use shadelab::explain::*;
use shadelab::figure::Vector;
use shadelab::lighting::Reflection;

fn load(text: &str) -> Result<shadelab::Figure, Diagnostic> {
    let path = Path::new("explain.toml");
    let d = diagram::parse(text, path)?;
    diagram::resolve_source(&d, text, path, &Disk)
}

fn sheet(text: &str) -> Result<shadelab::Sheet, Diagnostic> {
    let path = Path::new("explain.toml");
    let d = diagram::parse(text, path)?;
    diagram::resolve_sheet(&d, text, path, &Disk)
}

fn primitive(text: &str) -> Primitive {
    load(text)
        .unwrap_or_else(|e| panic!("{e}"))
        .explain
        .expect("the figure has an explanatory diagram")
}

fn error(text: &str) -> Diagnostic {
    load(text).expect_err("the diagram must be rejected")
}

fn minimal(kind: &str) -> String {
    format!("[explain]\nkind = \"{kind}\"\n")
}

/// Every kind with every key it reads set to a non-default value.
const FULL: [&str; 10] = [
    r#"kind = "vectors"
light_position = [-2.0, 3.0]
eye_position = [4.0, 1.0]
surface = "arc"
radius = 5.0
vectors = ["N", "L", "R"]
theta = false
alpha = false
psi = true
values = false"#,
    r#"kind = "lobes"
incidence = 30.0
exponents = [2.0, 20.0, 200.0]
models = ["blinn-phong"]
diffuse = false"#,
    r#"kind = "reflection-types"
incidence = 60.0
shininess = 30.0"#,
    r#"kind = "light-type"
light = "spot"
exponent = 20.0
cutoff = 25.0
height = 1.5
caption = false"#,
    r#"kind = "scanline"
vertices = [[0.5, 0.0], [0.0, 1.0], [1.0, 0.9]]
intensities = [0.1, 0.5, 0.9]
scanline = 0.3
p = 0.7
values = false"#,
    r#"kind = "normal-transform"
scale = [3.0, 0.5]
shape = "line"
angle = 30.0
at = 0.5"#,
    r#"kind = "face-vs-vertex-normals"
profile = [[0.0, 0.2], [0.5, 0.9], [1.0, 0.3]]
weighting = "angle""#,
    r#"kind = "plot"
curves = "cos-lobe"
exponents = [3.0, 30.0]
model = "blinn-phong"
title = "Lobes"
x_label = "α"
y_label = "I"
x_range = [0.0, 60.0]
y_range = [0.0, 1.0]
legend = "top-left""#,
    r#"kind = "plot"
curves = "attenuation"
coefficients = [[1.0, 0.1, 0.0], [0.5, 0.0, 1.0]]
max_distance = 4.0
legend = "hidden""#,
    r#"kind = "plot"
curves = "spot-falloff"
exponents = [0.0, 5.0]
cutoff = 50.0"#,
];

#[test]
fn every_kind_round_trips_through_toml() {
    for table in FULL {
        let text = format!("[canvas]\nwidth = 500\nheight = 300\n[explain]\n{table}\n");
        let d = diagram::parse(&text, Path::new("a.toml")).unwrap_or_else(|e| panic!("{e}"));
        assert!(d.explain.is_some());
        let written = diagram::to_toml(&d);
        assert_eq!(
            diagram::parse(&written, Path::new("b.toml")).unwrap(),
            d,
            "{written}"
        );
        // And every key of the full table is one the kind reads.
        load(&text).unwrap_or_else(|e| panic!("{e}"));
    }
}

#[test]
fn a_minimal_table_gives_the_primitive_default() {
    let cases = [
        (
            "vectors",
            Primitive::Vectors(VectorDiagramParams::default()),
        ),
        ("lobes", Primitive::Lobes(LobeParams::default())),
        (
            "reflection-types",
            Primitive::ReflectionTypes(ReflectionTypesParams::default()),
        ),
        (
            "light-type",
            Primitive::LightType(LightTypeParams::default()),
        ),
        ("scanline", Primitive::Scanline(ScanlineParams::default())),
        (
            "normal-transform",
            Primitive::NormalTransform(NormalTransformParams::default()),
        ),
        (
            "face-vs-vertex-normals",
            Primitive::FaceVsVertexNormals(VertexNormalsParams::default()),
        ),
    ];
    for (kind, expected) in cases {
        assert_eq!(primitive(&minimal(kind)), expected, "{kind}");
    }
    let Primitive::Plot(p) = primitive(&(minimal("plot") + "curves = \"cos-lobe\"\n")) else {
        panic!("a plot");
    };
    assert_eq!(
        p.series,
        cos_lobe_series(&[1.0, 5.0, 20.0, 100.0], Reflection::Phong)
    );
    assert_eq!((p.x_range, p.y_range), (None, None));
    assert_eq!(p.legend, LegendPosition::Auto);
    assert_eq!(p.x_label, "angle between R and V (degrees)");
}

#[test]
fn keys_become_the_parameters() {
    let Primitive::Vectors(v) = primitive(&format!("[explain]\n{}", FULL[0])) else {
        panic!()
    };
    assert_eq!(
        (v.light, v.eye, v.surface),
        (
            Vec2::new(-2.0, 3.0),
            Vec2::new(4.0, 1.0),
            VectorSurface::Arc { radius: 5.0 }
        )
    );
    assert_eq!(v.vectors, [Vector::N, Vector::L, Vector::R]);
    assert_eq!(
        (v.theta, v.alpha, v.psi, v.values),
        (false, false, true, false)
    );

    let Primitive::Lobes(l) = primitive(&format!("[explain]\n{}", FULL[1])) else {
        panic!()
    };
    assert_eq!(l.incidence_deg, 30.0);
    assert!(!l.diffuse);
    let lobes: Vec<(Reflection, f32, bool)> = l
        .series
        .iter()
        .map(|s| (s.reflection, s.shininess, s.dashed))
        .collect();
    assert_eq!(
        lobes,
        [2.0, 20.0, 200.0].map(|n| (Reflection::BlinnPhong, n, true))
    );
    // One colour per exponent, all different.
    assert!(l.series[0].color != l.series[1].color && l.series[1].color != l.series[2].color);

    let Primitive::LightType(t) = primitive(&format!("[explain]\n{}", FULL[3])) else {
        panic!()
    };
    assert_eq!(
        t.light,
        ShownLight::Spot {
            exponent: 20.0,
            cutoff_deg: 25.0
        }
    );
    assert_eq!((t.height, t.caption), (1.5, false));

    let Primitive::NormalTransform(n) = primitive(&format!("[explain]\n{}", FULL[5])) else {
        panic!()
    };
    assert_eq!(n.shape, SurfaceShape::Line { angle_deg: 30.0 });
    assert_eq!((n.scale, n.at), (Vec2::new(3.0, 0.5), 0.5));

    let Primitive::Plot(a) = primitive(&format!("[explain]\n{}", FULL[8])) else {
        panic!()
    };
    assert_eq!(
        a.series,
        attenuation_series(&[(1.0, 0.1, 0.0), (0.5, 0.0, 1.0)], 4.0)
    );
    assert_eq!(a.legend, LegendPosition::Hidden);

    let Primitive::Plot(s) = primitive(&format!("[explain]\n{}", FULL[9])) else {
        panic!()
    };
    assert_eq!(s.series, spot_falloff_series(&[0.0, 5.0], 50.0));
    assert_eq!(s.x_label, "angle φ off the axis (degrees)");
}

#[test]
fn the_primitive_takes_the_canvas_background() {
    let text = "[canvas]\nwidth = 300\nheight = 200\nbackground = \"transparent\"\n".to_owned()
        + &minimal("scanline");
    let Primitive::Scanline(p) = primitive(&text) else {
        panic!()
    };
    assert_eq!(p.background, None);
}

/// (text, line, column, words the message must contain).
fn assert_error_at(text: &str, line: usize, column: usize, words: &[&str]) {
    let e = error(text);
    assert_eq!((e.line, e.column), (line, column), "{e}");
    for w in words {
        assert!(e.message.contains(w), "`{w}` missing from: {e}");
    }
}

#[test]
fn bad_values_point_at_the_value() {
    let base = "[canvas]\nwidth = 600\nheight = 400\n\n[explain]\n";
    // Line 6 is the first key after `kind`.
    let at = |rest: &str| format!("{base}{rest}");
    assert_error_at(
        &at("kind = \"lobes\"\nincidence = 95.0\n"),
        7,
        13,
        &["95", "between 0 and 89"],
    );
    assert_error_at(
        &at("kind = \"lobes\"\nexponents = [8.0, -1.0]\n"),
        7,
        19,
        &["-1"],
    );
    assert_error_at(
        &at("kind = \"vectors\"\nlight_position = [-3.0, -1.0]\n"),
        7,
        18,
        &["above the surface"],
    );
    assert_error_at(
        &at("kind = \"vectors\"\nvectors = [\"N\", \"Q\"]\n"),
        7,
        17,
        &["unknown vector `Q`"],
    );
    assert_error_at(
        &at("kind = \"vectors\"\nsurface = \"flat\"\nradius = 2.0\n"),
        8,
        10,
        &["radius", "arc"],
    );
    assert_error_at(
        &at("kind = \"light-type\"\nlight = \"point\"\nexponent = 4.0\n"),
        8,
        12,
        &["exponent", "spot"],
    );
    assert_error_at(
        &at("kind = \"scanline\"\nvertices = [[0.0, 0.0], [0.5, 0.5], [1.0, 1.0]]\n"),
        7,
        12,
        &["triangle"],
    );
    assert_error_at(
        &at("kind = \"face-vs-vertex-normals\"\nprofile = [[0.0, 0.5], [0.6, 0.5], [0.4, 0.2]]\n"),
        7,
        36,
        &["left to right"],
    );
    assert_error_at(
        &at("kind = \"plot\"\ncurves = \"spot-falloff\"\ncutoff = 120.0\n"),
        8,
        10,
        &["120"],
    );
    assert_error_at(
        &at("kind = \"plot\"\ncurves = \"attenuation\"\nx_range = [5.0, 1.0]\n"),
        8,
        17,
        &["increase"],
    );
}

#[test]
fn keys_of_another_kind_are_rejected_where_they_are_written() {
    let text = "[explain]\nkind = \"reflection-types\"\nincidence = 30.0\nexponents = [1.0]\n";
    assert_error_at(
        text,
        4,
        13,
        &[
            "`exponents`",
            "reflection-types",
            "`incidence`, `shininess`",
        ],
    );
    let text = "[explain]\nkind = \"plot\"\ncurves = \"cos-lobe\"\nmax_distance = 3.0\n";
    assert_error_at(text, 4, 16, &["max_distance", "cos-lobe"]);
}

#[test]
fn a_plot_needs_its_curves_and_unknown_kinds_are_parse_errors() {
    let text = "[canvas]\nwidth = 600\nheight = 400\n[explain]\nkind = \"plot\"\n";
    let e = error(text);
    assert_eq!(e.line, 4, "points at the [explain] table: {e}");
    assert!(e.message.contains("curves"), "{e}");
    let e = error("[explain]\nkind = \"sketch\"\n");
    assert_eq!((e.line, e.column), (2, 8), "{e}");
    assert!(
        e.message.contains("vectors") && e.message.contains("plot"),
        "{e}"
    );
    let e = error("[explain]\nkind = \"lobes\"\nshine = 3\n");
    assert_eq!((e.line, e.column), (3, 1), "{e}");
}

#[test]
fn a_sweep_over_spot_exponents_sets_each_panel() {
    let text = r#"
[canvas]
width = 300
height = 240
[explain]
kind = "light-type"
light = "spot"
[sweep]
columns = { set = "explain.exponent", values = [1.0, 10.0, 50.0], label = "e = {}" }
"#;
    let s = sheet(text).unwrap_or_else(|e| panic!("{e}"));
    let exponents: Vec<f32> = s
        .panels
        .iter()
        .map(|p| match &p.figure.explain {
            Some(Primitive::LightType(LightTypeParams {
                light: ShownLight::Spot { exponent, .. },
                ..
            })) => *exponent,
            other => panic!("{other:?}"),
        })
        .collect();
    assert_eq!(exponents, [1.0, 10.0, 50.0]);
    let headers: Vec<&str> = s.labels.iter().map(|l| l.text.as_str()).collect();
    assert_eq!(headers, ["e = 1", "e = 10", "e = 50"]);

    // A bad swept value points at that value in the sweep.
    let bad = text.replace("50.0]", "-5.0]");
    let e = sheet(&bad).expect_err("negative exponent");
    assert_eq!(e.line, 9, "{e}");
    assert_eq!(
        e.column,
        bad.lines().nth(8).unwrap().find("-5.0").unwrap() + 1
    );
}

#[test]
fn a_sweep_over_lobe_exponents_and_incidence() {
    let text = r#"
[explain]
kind = "lobes"
exponents = [10.0]
[sweep]
columns = { set = "explain.exponents.0", values = [2.0, 50.0] }
rows = { set = "explain.incidence", values = [20.0, 60.0] }
"#;
    let s = sheet(text).unwrap_or_else(|e| panic!("{e}"));
    let got: Vec<(f32, Vec<f32>)> = s
        .panels
        .iter()
        .map(|p| match &p.figure.explain {
            Some(Primitive::Lobes(l)) => (
                l.incidence_deg,
                l.series.iter().map(|s| s.shininess).collect(),
            ),
            other => panic!("{other:?}"),
        })
        .collect();
    assert_eq!(
        got,
        [
            (20.0, vec![2.0, 2.0]),
            (20.0, vec![50.0, 50.0]),
            (60.0, vec![2.0, 2.0]),
            (60.0, vec![50.0, 50.0])
        ]
    );
}

/// Whether `inner`'s shapes appear in `outer` in order (not necessarily adjacent).
fn contains_in_order(outer: &[Shape], inner: &[Shape]) -> bool {
    let mut rest = outer.iter();
    inner.iter().all(|s| rest.any(|o| o == s))
}

#[test]
fn lowering_draws_the_primitive_over_the_objects() {
    let text = r#"
[canvas]
width = 400
height = 300
[[lights]]
type = "directional"
direction = [0.0, 0.0, -1.0]
[[objects]]
mesh = { sphere = { stacks = 8, slices = 16 } }
[explain]
kind = "reflection-types"
"#;
    let figure = load(text).unwrap_or_else(|e| panic!("{e}"));
    let list = figure.display_list();
    assert!(matches!(list.shapes[0], Shape::Surface(_)));
    let own = figure.explain.as_ref().unwrap().display_list(figure.size);
    assert!(!own.shapes.is_empty());
    assert_eq!(list.shapes.len(), 1 + own.shapes.len());
    assert_eq!(&list.shapes[1..], &own.shapes[..]);

    // With a title, the diagram moves below the title's band and the title comes last.
    let titled = shadelab::Figure {
        title: Some("Reflection types".into()),
        ..figure.clone()
    };
    let (origin, size) = shadelab::shading::explain_area(&titled);
    assert!(
        origin.y > 20.0 && origin.y + size.y == titled.size.y,
        "{origin} {size}"
    );
    let mut below = DisplayList::new(titled.size, None);
    below.append_translated(titled.explain.as_ref().unwrap().display_list(size), origin);
    let list = titled.display_list();
    assert_eq!(&list.shapes[1..list.shapes.len() - 1], &below.shapes[..]);
    assert!(matches!(list.shapes.last(), Some(Shape::Text(t)) if t.text == "Reflection types"));
}

/// The figure set's explanatory files and the kinds of primitive each panel draws.
const SET: [(&str, &[&str]); 11] = [
    ("vector-diagram", &["vectors"]),
    ("phong-vs-blinn-vectors", &["vectors", "vectors"]),
    ("reflection-types", &["reflection-types"]),
    ("lobes-phong-vs-blinn", &["lobes"]),
    ("light-types", &["point", "spot", "directional", "ambient"]),
    ("spot-exponent", &["spot", "spot", "spot", "plot"]),
    ("attenuation", &["plot"]),
    ("specular-exponent-plot", &["plot"]),
    ("scanline", &["scanline"]),
    ("normal-transform", &["normal-transform"]),
    ("face-vs-vertex-normals", &["face-vs-vertex-normals"]),
];

fn kind_of(p: &Primitive) -> &'static str {
    match p {
        Primitive::Vectors(_) => "vectors",
        Primitive::Lobes(_) => "lobes",
        Primitive::ReflectionTypes(_) => "reflection-types",
        Primitive::LightType(t) => match t.light {
            ShownLight::Point => "point",
            ShownLight::Spot { .. } => "spot",
            ShownLight::Directional { .. } => "directional",
            ShownLight::Ambient => "ambient",
        },
        Primitive::Scanline(_) => "scanline",
        Primitive::NormalTransform(_) => "normal-transform",
        Primitive::FaceVsVertexNormals(_) => "face-vs-vertex-normals",
        Primitive::Plot(_) => "plot",
    }
}

#[test]
fn the_figure_set_files_draw_their_primitives() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("diagrams");
    for (name, kinds) in SET {
        let path = dir.join(format!("{name}.toml"));
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(text.starts_with("# "), "{name} starts with a comment");
        let s = diagram::load_sheet(&path).unwrap_or_else(|e| panic!("{e}"));
        let found: Vec<&str> = s
            .panels
            .iter()
            .map(|p| kind_of(p.figure.explain.as_ref().expect("an explain table")))
            .collect();
        assert_eq!(found, kinds, "{name}");
        let list = s.display_list();
        for panel in &s.panels {
            let primitive = panel.figure.explain.as_ref().unwrap();
            let (origin, size) = shadelab::shading::explain_area(&panel.figure);
            let mut own = DisplayList::new(s.size, None);
            own.append_translated(primitive.display_list(size), panel.origin + origin);
            assert!(own.shapes.len() > 5, "{name}");
            assert!(contains_in_order(&list.shapes, &own.shapes), "{name}");
        }
        assert!(shadelab::backend::png::render(&list, 0.25).is_some());
    }
}

#[test]
fn the_spot_and_attenuation_floors_sweep_the_light() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("diagrams");
    let s = diagram::load_sheet(&dir.join("spot-floor.toml")).unwrap_or_else(|e| panic!("{e}"));
    let exponents: Vec<f32> = s
        .panels
        .iter()
        .map(|p| match p.figure.lights[1].kind {
            shadelab::lighting::LightKind::Spot { exponent, .. } => exponent,
            _ => panic!("a spot light"),
        })
        .collect();
    assert_eq!(exponents, [1.0, 10.0, 50.0]);
    let s =
        diagram::load_sheet(&dir.join("attenuation-floor.toml")).unwrap_or_else(|e| panic!("{e}"));
    // Every setting gives the same factor 1 right under the light (d = 0.5).
    for p in &s.panels {
        let a = p.figure.lights[1].attenuation;
        let f = 1.0 / (a.constant + a.linear * 0.5 + a.quadratic * 0.25);
        assert!((f - 1.0).abs() < 1e-5, "{a:?}");
    }
}

#[test]
fn the_readme_example_of_explain_resolves() {
    let readme =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("README.md")).unwrap();
    let section = readme
        .split("### Explanatory diagrams")
        .nth(1)
        .expect("README documents [explain]");
    let block = section
        .split("```toml\n")
        .nth(1)
        .and_then(|b| b.split("```").next())
        .expect("a toml block");
    assert!(matches!(primitive(block), Primitive::Vectors(_)));
}

#[test]
fn any_value_of_any_key_is_rejected_or_rendered_without_panicking() {
    const VALUES: [&str; 16] = [
        "nan",
        "inf",
        "-inf",
        "0",
        "-1",
        "1e30",
        "1e-30",
        "\"\"",
        "[]",
        "[0, 0, 0]",
        "[[0.0, 0.0]]",
        "[nan, 1]",
        "[1e9, -1e9]",
        "99999999",
        "true",
        "\"flat\"",
    ];
    let (mut rejected, mut rendered) = (0, 0);
    for table in FULL {
        let lines: Vec<&str> = table.lines().collect();
        for (i, line) in lines.iter().enumerate().skip(1) {
            let key = line.split(" = ").next().unwrap();
            for value in VALUES {
                let mut changed = lines.clone();
                let replaced = format!("{key} = {value}");
                changed[i] = &replaced;
                let text = format!(
                    "[canvas]\nwidth = 300\nheight = 200\n[explain]\n{}\n",
                    changed.join("\n")
                );
                let outcome = std::panic::catch_unwind(|| {
                    let figure = load(&text)?;
                    let list = figure.display_list();
                    Ok::<_, Diagnostic>(shadelab::backend::png::render(&list, 0.2).is_some())
                });
                match outcome {
                    Ok(Ok(true)) => rendered += 1,
                    Ok(Ok(false)) => panic!("a resolved figure failed to render:\n{text}"),
                    Ok(Err(e)) => {
                        assert!(e.line >= 5, "points into [explain]: {e}\n{text}");
                        rejected += 1;
                    }
                    Err(_) => panic!("panicked on:\n{text}"),
                }
            }
        }
    }
    assert!(
        rejected > 500 && rendered > 20,
        "{rejected} rejected, {rendered} rendered"
    );
}

/// Every point of every path and glyph outline of `list`.
fn points(list: &DisplayList) -> Vec<Vec2> {
    use shadelab::display::PathCommand;
    let mut out = Vec::new();
    for shape in &list.shapes {
        let path = match shape {
            Shape::Path(p) => &p.path,
            Shape::Text(t) => &t.outline,
            Shape::Surface(s) => {
                out.extend(s.vertices.iter().map(|v| v.screen));
                continue;
            }
        };
        for c in &path.commands {
            match *c {
                PathCommand::MoveTo(p) | PathCommand::LineTo(p) => out.push(p),
                PathCommand::QuadTo(a, b) => out.extend([a, b]),
                PathCommand::CubicTo(a, b, c) => out.extend([a, b, c]),
                PathCommand::Close => {}
            }
        }
    }
    out
}

#[test]
fn the_set_draws_inside_each_panel_so_panels_never_overlap() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("diagrams");
    for (name, _) in SET {
        let s = diagram::load_sheet(&dir.join(format!("{name}.toml"))).unwrap();
        for panel in &s.panels {
            let (_, size) = shadelab::shading::explain_area(&panel.figure);
            let list = panel.figure.explain.as_ref().unwrap().display_list(size);
            let outside: Vec<Vec2> = points(&list)
                .into_iter()
                .filter(|p| {
                    p.x < -0.01 || p.y < -0.01 || p.x > size.x + 0.01 || p.y > size.y + 0.01
                })
                .collect();
            assert!(
                outside.is_empty(),
                "{name}: {} points outside {size}, e.g. {:?}",
                outside.len(),
                &outside[..outside.len().min(4)]
            );
        }
    }
}

/// How an SVG rendered back with resvg differs from the PNG of the same list.
#[derive(Debug)]
struct RenderBack {
    pixels: usize,
    /// Mean over pixels of the largest channel difference.
    mean: f64,
    /// Pixels off by more than 32.
    far: usize,
    /// Pixels off by more than 4 where the PNG is smooth: no pixel of the 5 × 5 around
    /// differs by more than 6 (away from text, lines and edges, inside gradients). A
    /// patch of wrong colour there is a visible defect, whatever the mean.
    off_where_smooth: usize,
}

fn render_back(list: &DisplayList, options: &shadelab::backend::VectorOptions) -> RenderBack {
    use resvg::tiny_skia::PremultipliedColorU8;
    let reference = shadelab::backend::png::render(list, 1.0).expect("png");
    let text = shadelab::backend::svg::encode(list, options);
    let tree = resvg::usvg::Tree::from_str(&text, &resvg::usvg::Options::default())
        .expect("resvg parses our SVG");
    let mut back = resvg::tiny_skia::Pixmap::new(reference.width(), reference.height()).unwrap();
    resvg::render(
        &tree,
        resvg::tiny_skia::Transform::identity(),
        &mut back.as_mut(),
    );
    let difference = |p: PremultipliedColorU8, q: PremultipliedColorU8| {
        let (p, q) = (p.demultiply(), q.demultiply());
        [
            p.red().abs_diff(q.red()),
            p.green().abs_diff(q.green()),
            p.blue().abs_diff(q.blue()),
        ]
        .into_iter()
        .max()
        .unwrap_or(0)
    };
    let (width, height) = (reference.width() as usize, reference.height() as usize);
    let (pixels, back) = (reference.pixels(), back.pixels());
    let smooth = |x: usize, y: usize| {
        let columns = x.saturating_sub(2)..(x + 3).min(width);
        (y.saturating_sub(2)..(y + 3).min(height))
            .flat_map(|v| columns.clone().map(move |u| (u, v)))
            .all(|(u, v)| difference(pixels[y * width + x], pixels[v * width + u]) <= 6)
    };
    let (mut sum, mut far, mut off_where_smooth) = (0u64, 0usize, 0usize);
    for (i, (&p, &q)) in pixels.iter().zip(back).enumerate() {
        let d = difference(p, q);
        sum += d as u64;
        far += usize::from(d > 32);
        off_where_smooth += usize::from(d > 4 && smooth(i % width, i / width));
    }
    RenderBack {
        pixels: pixels.len(),
        mean: sum as f64 / pixels.len() as f64,
        far,
        off_where_smooth,
    }
}

#[test]
fn the_set_exports_as_svg_that_renders_like_the_png() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("diagrams");
    for (name, _) in SET {
        let list = diagram::load_sheet(&dir.join(format!("{name}.toml")))
            .unwrap()
            .display_list();
        let back = render_back(&list, &shadelab::backend::VectorOptions::default());
        eprintln!("{name}: {back:?}");
        assert!(
            back.mean < 0.2 && back.far * 5000 < back.pixels,
            "{name}: {back:?}"
        );
        assert!(
            back.off_where_smooth * 20_000 < back.pixels,
            "{name}: {back:?}"
        );
    }
}

/// Every bundled diagram, its surfaces as vectors: where the PNG is smooth, the SVG shows
/// its colours. (The spot-light floors once had wedges of flat slivers there, up to
/// 29/255 off.)
#[test]
fn every_bundled_svg_matches_its_png_where_the_png_is_smooth() {
    let options = shadelab::backend::VectorOptions {
        surface: shadelab::backend::SurfaceMode::Vector,
        ..shadelab::backend::VectorOptions::default()
    };
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("diagrams");
    for name in diagram::bundled::names() {
        let file = dir.join(format!("{name}.toml"));
        let list = diagram::load_sheet(&file).unwrap().display_list();
        let back = render_back(&list, &options);
        eprintln!("{}: {back:?}", file.display());
        assert!(
            back.off_where_smooth * 20_000 < back.pixels,
            "{}: {back:?}",
            file.display()
        );
    }
}
