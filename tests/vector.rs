//! The SVG and PDF backends against the PNG backend: golden text, render-back with resvg
//! (in process), Inkscape, librsvg (`rsvg-convert`), Chromium and poppler (`pdftocairo`),
//! seams, T-junctions, determinism and file sizes.
//!
//! PDF render-back needs poppler-utils (`apt-get install -y poppler-utils`); without it
//! those tests fail with a message, unless `SHADELAB_SKIP_POPPLER=1` is set. The Inkscape,
//! librsvg and Chromium tests need `inkscape`, `librsvg2-bin` (and poppler for Inkscape's
//! PDF) and `chromium`; without them they say so and pass, except under CI (env `CI` set),
//! where they fail.
//! `SHADELAB_UPDATE_GOLDEN=1` rewrites the golden files under `tests/golden/`.

use std::path::PathBuf;
use std::process::Command;

use glam::{Vec2, Vec3, vec3};
use resvg::tiny_skia::{Pixmap, Transform};
use shadelab::backend::vector::{VectorFigure, vectorize};
use shadelab::backend::{SurfaceMode, VectorOptions, pdf, png, svg};
use shadelab::camera::Camera;
use shadelab::display::{
    Color, DisplayList, ShadingMode, Shape, Surface, SurfaceObject, SurfaceTriangle, SurfaceVertex,
};
use shadelab::explain::{LightTypeParams, ShownLight, light_type};
use shadelab::figure::{Edges, HiddenLines, NormalArrows, NormalsAt, Wireframe};
use shadelab::lighting::{Illumination, Light, Material};
use shadelab::raster::rasterize;
use shadelab::{Figure, Object, Probe, geometry};

/// A gold sphere under an ambient and a point light, as in `examples/probe_vectors.rs`.
fn sphere_figure(stacks: u32, shading: ShadingMode, illumination: Illumination) -> Figure {
    Figure::new(600.0, 400.0)
        .camera(Camera {
            eye: vec3(1.5, 1.0, 5.0),
            ..Camera::default()
        })
        .light(Light::ambient(vec3(0.2, 0.2, 0.2)))
        .light(Light::point(vec3(3.0, 3.0, 5.0)))
        .object(
            Object::new(geometry::sphere(stacks, 2 * stacks))
                .material(Material::preset("gold").expect("gold"))
                .shading(shading)
                .illumination(illumination),
        )
}

fn with_overlays(figure: Figure) -> Figure {
    figure
        .probe(Probe {
            light: 1,
            ..Probe::new(Vec2::new(330.0, 170.0))
        })
        .title("Phong reflection at one point")
}

fn surface(list: &DisplayList) -> &Surface {
    list.shapes
        .iter()
        .find_map(|s| match s {
            Shape::Surface(s) => Some(&**s),
            _ => None,
        })
        .expect("the figure has a surface")
}

fn render_svg(text: &str, size: Vec2) -> Pixmap {
    let tree = resvg::usvg::Tree::from_str(text, &resvg::usvg::Options::default())
        .expect("resvg parses our SVG");
    let mut pixmap = Pixmap::new(size.x as u32, size.y as u32).expect("pixmap");
    resvg::render(&tree, Transform::identity(), &mut pixmap.as_mut());
    pixmap
}

/// Surfaces as vectors always, whatever their size (the default, `SurfaceMode::Auto`,
/// turns large SVGs into images).
fn all_vector() -> VectorOptions {
    VectorOptions {
        surface: SurfaceMode::Vector,
        ..VectorOptions::default()
    }
}

/// Whether poppler may be used; panics with instructions when it is missing and the
/// skip variable is not set.
fn poppler() -> bool {
    if Command::new("pdftocairo").arg("-v").output().is_ok() {
        return true;
    }
    if std::env::var("SHADELAB_SKIP_POPPLER").is_ok_and(|v| v == "1") {
        eprintln!("SKIPPED: pdftocairo (poppler-utils) is missing and SHADELAB_SKIP_POPPLER=1");
        return false;
    }
    panic!(
        "pdftocairo (poppler-utils) is needed for the PDF render-back tests: \
         apt-get install -y poppler-utils, or set SHADELAB_SKIP_POPPLER=1 to skip them"
    );
}

/// Renders PDF bytes at 72 dpi (one point per pixel) with poppler's Cairo backend.
fn render_pdf(bytes: &[u8], name: &str) -> Pixmap {
    let dir = std::env::temp_dir().join(format!("shadelab-vector-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let input: PathBuf = dir.join(format!("{name}.pdf"));
    std::fs::write(&input, bytes).expect("write pdf");
    let stem = dir.join(name);
    let status = Command::new("pdftocairo")
        .args(["-r", "72", "-png", "-singlefile"])
        .arg(&input)
        .arg(&stem)
        .status()
        .expect("run pdftocairo");
    assert!(status.success(), "pdftocairo failed on {}", input.display());
    Pixmap::load_png(stem.with_extension("png")).expect("pdftocairo wrote a PNG")
}

/// Pixels whose 3×3 neighbourhood is covered by the surface and that are at least two
/// pixels away from any overlay (arrows, text).
fn interior(list: &DisplayList) -> Vec<bool> {
    let (w, h) = (list.size.x as i64, list.size.y as i64);
    let covered = rasterize(surface(list), w as u32, h as u32, 1.0);
    let mut overlays = DisplayList::new(list.size, None);
    for shape in &list.shapes {
        if !matches!(shape, Shape::Surface(_)) {
            overlays.push(shape.clone());
        }
    }
    let overlay = png::render(&overlays, 1.0).expect("overlay pixmap");
    let mut mask = vec![false; (w * h) as usize];
    for y in 2..h - 2 {
        for x in 2..w - 2 {
            let all_covered = (-1..=1).all(|dy| {
                (-1..=1).all(|dx| covered.pixel((x + dx) as u32, (y + dy) as u32)[3] == 255)
            });
            let near_overlay = (-2..=2).any(|dy| {
                (-2..=2).any(|dx| {
                    overlay
                        .pixel((x + dx) as u32, (y + dy) as u32)
                        .is_some_and(|p| p.alpha() > 0)
                })
            });
            mask[(y * w + x) as usize] = all_covered && !near_overlay;
        }
    }
    mask
}

/// Differences in 1/255 steps. "Mean" in the targets is `channel_mean`.
#[derive(Debug)]
struct Stats {
    /// Pixels compared.
    count: usize,
    /// Largest channel difference.
    max: u8,
    /// Mean over pixels of the largest channel difference.
    mean: f64,
    /// Mean absolute difference over all channels.
    channel_mean: f64,
}

fn compare(a: &Pixmap, b: &Pixmap, mask: Option<&[bool]>) -> Stats {
    assert_eq!((a.width(), a.height()), (b.width(), b.height()));
    let (mut count, mut max, mut sum, mut channel_sum) = (0usize, 0u8, 0u64, 0u64);
    for (i, (p, q)) in a.pixels().iter().zip(b.pixels()).enumerate() {
        if mask.is_some_and(|m| !m[i]) {
            continue;
        }
        let (p, q) = (p.demultiply(), q.demultiply());
        let d = [
            p.red().abs_diff(q.red()),
            p.green().abs_diff(q.green()),
            p.blue().abs_diff(q.blue()),
            p.alpha().abs_diff(q.alpha()),
        ];
        let m = d.into_iter().max().unwrap_or(0);
        count += 1;
        max = max.max(m);
        sum += m as u64;
        channel_sum += d[..3].iter().map(|&v| v as u64).sum::<u64>();
    }
    Stats {
        count,
        max,
        mean: sum as f64 / count.max(1) as f64,
        channel_mean: channel_sum as f64 / (3 * count.max(1)) as f64,
    }
}

/// Splits `mask` for flat shading: pixels whose 3×3 neighbourhood in `reference` has one
/// colour (inside a face), and the others (on an edge between faces, where a renderer
/// may anti-alias or assign the pixel to either face).
fn split_faces(reference: &Pixmap, mask: &[bool]) -> (Vec<bool>, Vec<bool>) {
    let w = reference.width() as usize;
    let pixels = reference.pixels();
    let mut inside = mask.to_vec();
    let mut edges = vec![false; mask.len()];
    for (i, &m) in mask.iter().enumerate() {
        if !m {
            continue;
        }
        let uniform = [
            i - w - 1,
            i - w,
            i - w + 1,
            i - 1,
            i + 1,
            i + w - 1,
            i + w,
            i + w + 1,
        ]
        .iter()
        .all(|&j| pixels[j] == pixels[i]);
        inside[i] = uniform;
        edges[i] = !uniform;
    }
    (inside, edges)
}

/// Seam check on face edges: each rendered pixel must lie within the range of the
/// reference's 3×3 neighbourhood (±`slack`), so no background shows between faces.
/// Returns how many pixels fall outside.
fn seams(reference: &Pixmap, back: &Pixmap, edges: &[bool], slack: u8) -> usize {
    let w = reference.width() as usize;
    let (r, b) = (reference.pixels(), back.pixels());
    let mut bad = 0;
    for (i, _) in edges.iter().enumerate().filter(|(_, e)| **e) {
        let around = [
            i - w - 1,
            i - w,
            i - w + 1,
            i - 1,
            i,
            i + 1,
            i + w - 1,
            i + w,
            i + w + 1,
        ];
        let channel =
            |p: resvg::tiny_skia::PremultipliedColorU8, c: usize| [p.red(), p.green(), p.blue()][c];
        let outside = (0..3).any(|c| {
            let lo = around.iter().map(|&j| channel(r[j], c)).min().unwrap_or(0);
            let hi = around
                .iter()
                .map(|&j| channel(r[j], c))
                .max()
                .unwrap_or(255);
            let v = channel(b[i], c);
            v.saturating_add(slack) < lo || v > hi.saturating_add(slack)
        });
        bad += outside as usize;
    }
    bad
}

fn golden(name: &str, actual: &str) {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/golden")
        .join(name);
    if std::env::var("SHADELAB_UPDATE_GOLDEN").is_ok_and(|v| v == "1") {
        std::fs::create_dir_all(path.parent().expect("golden dir")).expect("golden dir");
        std::fs::write(&path, actual).expect("write golden");
        return;
    }
    let expected = std::fs::read_to_string(&path).unwrap_or_else(|_| {
        panic!(
            "missing {}; run with SHADELAB_UPDATE_GOLDEN=1",
            path.display()
        )
    });
    assert!(
        expected == actual,
        "{} differs from the output (run with SHADELAB_UPDATE_GOLDEN=1 after review)",
        path.display()
    );
}

fn small_figure(shading: ShadingMode) -> Figure {
    Figure::new(48.0, 40.0)
        .light(Light::ambient(vec3(0.2, 0.2, 0.2)))
        .light(Light::directional(vec3(-1.0, -1.0, -1.0)))
        .object(
            Object::new(geometry::sphere(4, 8))
                .material(Material::preset("gold").expect("gold"))
                .shading(shading),
        )
        .label("N", Vec2::new(40.0, 36.0), 10.0)
}

#[test]
fn golden_svg_of_a_small_flat_sphere() {
    let list = small_figure(ShadingMode::Flat).display_list();
    let encoded = svg::encode_with_report(&list, &all_vector());
    assert!(!encoded.blend_modes, "flat faces need no blend modes");
    golden("small_flat_sphere.svg", &encoded.text);
}

#[test]
fn golden_svg_of_a_small_gouraud_sphere() {
    let list = small_figure(ShadingMode::Gouraud).display_list();
    golden(
        "small_gouraud_sphere.svg",
        &svg::encode(&list, &all_vector()),
    );
}

/// Every reference (a gradient to its base, the underpaint `<use>`, an embedded image) is
/// `xlink:href` with the namespace declared on the root: Inkscape 1.2 and other SVG 1.1
/// consumers ignore SVG 2's bare `href`.
#[test]
fn svg_references_are_xlink() {
    let image = VectorOptions {
        surface: SurfaceMode::Image { dpi: 72.0 },
        ..all_vector()
    };
    for (shading, options) in [
        (ShadingMode::Flat, all_vector()),
        (ShadingMode::Gouraud, all_vector()),
        (ShadingMode::Phong, image),
    ] {
        let text = svg::encode(&small_figure(shading).display_list(), &options);
        let root = text.lines().next().expect("root element");
        assert!(
            root.contains(r#"xmlns:xlink="http://www.w3.org/1999/xlink""#),
            "{root}"
        );
        assert!(text.contains("xlink:href=\""), "{shading:?}: no reference");
        assert_eq!(
            text.matches(" href=").count(),
            0,
            "{shading:?}: a bare href"
        );
    }
}

/// SVG rendered back with resvg: interior within 3/255 (max) and 0.5/255 (mean) of the
/// PNG for every shading mode; everything else (silhouette, arrows, text) within AA. For
/// flat shading, "interior" is inside faces; on face edges (where either face's colour is
/// right) the pixel must lie between its neighbours' colours: no seam.
#[test]
fn svg_render_back_matches_png() {
    for (shading, illumination) in [
        (ShadingMode::Flat, Illumination::default()),
        (ShadingMode::Gouraud, Illumination::default()),
        (ShadingMode::Phong, Illumination::default()),
    ] {
        let list = with_overlays(sphere_figure(24, shading, illumination)).display_list();
        let reference = png::render(&list, 1.0).expect("png");
        let text = svg::encode(&list, &all_vector());
        let back = render_svg(&text, list.size);
        let mut mask = interior(&list);
        if shading == ShadingMode::Flat {
            let (faces, edges) = split_faces(&reference, &mask);
            let bad = seams(&reference, &back, &edges, 2);
            eprintln!("SVG Flat: {bad} face-edge pixels outside their neighbours' range");
            assert_eq!(bad, 0);
            mask = faces;
        }
        let inside = compare(&reference, &back, Some(&mask));
        let all = compare(&reference, &back, None);
        eprintln!(
            "SVG {shading:?}: {} bytes, interior {inside:?}, all {all:?}",
            text.len()
        );
        assert!(inside.count > 30_000, "{inside:?}");
        assert!(inside.max <= 3, "{shading:?}: {inside:?}");
        assert!(inside.channel_mean <= 0.5, "{shading:?}: {inside:?}");
        assert!(all.max <= 64 && all.mean <= 0.5, "{shading:?}: {all:?}");
    }
}

/// Whether `program` (from Debian's `package`) runs. When it does not, the test says so
/// and passes, except under CI (env `CI` set), where `.ci/run` installs it and a missing
/// tool fails the test.
fn external_tool(program: &str, package: &str) -> bool {
    let runs = Command::new(program)
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    if runs {
        return true;
    }
    if std::env::var_os("CI").is_some() {
        panic!("`{program}` is needed under CI: apt-get install {package} (.ci/run does)");
    }
    eprintln!("SKIPPED: `{program}` is missing (apt-get install {package}); CI runs this test");
    false
}

/// One figure for the external renderers, in one of the ways a surface is drawn.
struct ToolCase {
    name: &'static str,
    list: DisplayList,
    options: VectorOptions,
    /// The surface is flat colours (faces, toon bands): compare inside them, and check
    /// the edges between them for seams.
    flat: bool,
    /// Edges and normals cover the surface: less of it is interior, and each renderer
    /// rasterizes the joins and dash ends of thin strokes its own way (a few pixels
    /// differ by up to half the stroke's contrast).
    line_art: bool,
}

/// Flat faces, Gouraud gradients, refined Phong, toon bands and an embedded image (the
/// figures of `svg_render_back_matches_png` and `image_mode_embeds_the_raster`), and
/// flat faces under edges and normals.
fn tool_cases() -> Vec<ToolCase> {
    let case = |name, shading, illumination, options, flat| ToolCase {
        name,
        list: with_overlays(sphere_figure(24, shading, illumination)).display_list(),
        options,
        flat,
        line_art: false,
    };
    let image = VectorOptions {
        surface: SurfaceMode::Image { dpi: 72.0 },
        ..all_vector()
    };
    let toon = Illumination::ToonBands { levels: 4 };
    let plain = Illumination::default();
    vec![
        case("flat", ShadingMode::Flat, plain, all_vector(), true),
        case("gouraud", ShadingMode::Gouraud, plain, all_vector(), false),
        case("phong", ShadingMode::Phong, plain, all_vector(), false),
        case("toon", ShadingMode::Phong, toon, all_vector(), true),
        case("image", ShadingMode::Phong, plain, image, false),
        ToolCase {
            name: "overlays",
            list: outlined_sphere().display_list(),
            options: all_vector(),
            flat: true,
            line_art: true,
        },
    ]
}

/// A flat-shaded sphere with the illustration overlays as strokes: outline, its polygons'
/// wireframe with the hidden edges dashed, and dashed normals.
fn outlined_sphere() -> Figure {
    let mut figure = with_overlays(sphere_figure(6, ShadingMode::Flat, Illumination::default()));
    let object = figure.objects.pop().expect("the sphere");
    figure.object(
        object
            .edges(Edges::outlines().width(3.0))
            .edges(
                Edges::wireframe(Wireframe::Polygons)
                    .width(1.5)
                    .hidden(HiddenLines::Dashed),
            )
            .normals(NormalArrows {
                every: 3,
                ..NormalArrows::new(NormalsAt::Face)
                    .length(0.25)
                    .hidden(HiddenLines::Dashed)
            }),
    )
}

/// Writes the cases' SVGs into a fresh folder for `tool`; returns their paths.
fn write_tool_cases(tool: &str, cases: &[ToolCase]) -> Vec<PathBuf> {
    let dir = std::env::temp_dir().join(format!("shadelab-{tool}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir");
    cases
        .iter()
        .map(|case| {
            let path = dir.join(format!("{}.svg", case.name));
            std::fs::write(&path, svg::encode(&case.list, &case.options)).expect("write svg");
            path
        })
        .collect()
}

/// How far a render-back may be from the PNG beyond the fixed limits.
#[derive(Clone, Copy)]
struct Limits {
    /// Mean absolute difference per channel inside the surface.
    channel_mean: f64,
    /// The largest difference anywhere (the silhouette and overlays included).
    all_max: u8,
}

/// What resvg meets.
const SVG_LIMITS: Limits = Limits {
    channel_mean: 0.5,
    all_max: 64,
};

/// Compares each case rendered back by `tool` with the PNG, as the resvg tests do: the
/// interior (inside faces and bands, for flat surfaces) within 3/255 and a mean of
/// 0.5/255 per channel, an embedded image within 1/255, no seams between faces, and the
/// whole figure (silhouette, arrows, text) within anti-aliasing. Reports every case
/// before it fails.
///
/// The seam check allows 3/255 outside the neighbours' range, not 2 as with resvg: in
/// Inkscape, which anti-aliases each face, a few face-edge pixels next to the silhouette
/// (where faces are slivers) take 3/255 of a third face's colour. `limits` loosens the
/// mean per channel and the largest difference anywhere for a PDF in poppler, which
/// adds its own error to gradients and anti-aliases the silhouette its own way (as in
/// `pdf_render_back_matches_png`).
fn check_tool_render_back(tool: &str, cases: &[ToolCase], backs: &[Pixmap], limits: Limits) {
    let mut failures = Vec::new();
    for (case, back) in cases.iter().zip(backs) {
        let reference = png::render(&case.list, 1.0).expect("png");
        let mut mask = interior(&case.list);
        let mut seam_pixels = 0;
        if case.flat {
            let (faces, edges) = split_faces(&reference, &mask);
            seam_pixels = seams(&reference, back, &edges, 3);
            mask = faces;
        }
        let inside = compare(&reference, back, Some(&mask));
        let all = compare(&reference, back, None);
        eprintln!(
            "{tool} {}: interior {inside:?}, {seam_pixels} seam pixels, all {all:?}",
            case.name
        );
        let max = if matches!(case.options.surface, SurfaceMode::Image { .. }) {
            1
        } else {
            3
        };
        let (interior, all_max) = if case.line_art {
            (20_000, limits.all_max.max(128))
        } else {
            (30_000, limits.all_max)
        };
        let within = inside.count > interior
            && inside.max <= max
            && inside.channel_mean <= limits.channel_mean
            && seam_pixels == 0
            && all.max <= all_max
            && all.mean <= 0.5;
        if !within {
            failures.push(case.name);
        }
    }
    assert!(
        failures.is_empty(),
        "{tool} differs from the PNG in {failures:?}"
    );
}

/// Inkscape 1.2 renders every kind of surface as resvg does. It is the editor lecturers
/// touch figures up in, and what LaTeX's `svg` package converts SVG to PDF with; it reads
/// only `xlink:href` references and anti-aliases every shape (`crispEdges` is ignored),
/// so without the underpaint the triangles' edges show as a mesh of seams. All figures
/// go through one Inkscape process (each start costs seconds), with fresh preferences.
#[test]
fn svg_render_back_in_inkscape() {
    if !external_tool("inkscape", "inkscape") {
        return;
    }
    let cases = tool_cases();
    let files = write_tool_cases("inkscape", &cases);
    let dir = files[0].parent().expect("folder").to_path_buf();
    let size = cases[0].list.size;
    assert!(cases.iter().all(|c| c.list.size == size), "one export size");
    let output = Command::new("inkscape")
        .args(&files)
        .arg("--export-type=png")
        .arg(format!("--export-width={}", size.x))
        .arg(format!("--export-height={}", size.y))
        .env("INKSCAPE_PROFILE_DIR", dir.join("profile"))
        .output()
        .expect("run inkscape");
    assert!(
        output.status.success(),
        "inkscape failed: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    let backs: Vec<Pixmap> = files
        .iter()
        .map(|svg| {
            let png = svg.with_extension("png");
            Pixmap::load_png(&png).unwrap_or_else(|e| {
                panic!(
                    "inkscape wrote no {} ({e}): {}",
                    png.display(),
                    String::from_utf8_lossy(&output.stderr)
                )
            })
        })
        .collect();
    check_tool_render_back("inkscape", &cases, &backs, SVG_LIMITS);
}

/// LaTeX's `svg` package turns an SVG into PDF with Inkscape (`--export-type=pdf`). That
/// PDF, rendered back by poppler at 96 dpi (Inkscape's user unit is a 96 dpi pixel),
/// agrees with the PNG as Inkscape's own PNG export does, and vector surfaces stay vector
/// in it (Inkscape writes some constructs, masks for one, as 96 dpi images).
#[test]
fn svg_through_inkscape_to_pdf() {
    if !external_tool("inkscape", "inkscape") || !poppler() {
        return;
    }
    let cases = tool_cases();
    let files = write_tool_cases("inkscape-pdf", &cases);
    let dir = files[0].parent().expect("folder").to_path_buf();
    let output = Command::new("inkscape")
        .args(&files)
        .arg("--export-type=pdf")
        .env("INKSCAPE_PROFILE_DIR", dir.join("profile"))
        .output()
        .expect("run inkscape");
    assert!(
        output.status.success(),
        "inkscape failed: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    let backs: Vec<Pixmap> = cases
        .iter()
        .zip(&files)
        .map(|(case, svg)| {
            let pdf = svg.with_extension("pdf");
            let images = Command::new("pdfimages")
                .arg("-list")
                .arg(&pdf)
                .output()
                .expect("run pdfimages");
            // Two header lines, then one line per image.
            let listed = String::from_utf8_lossy(&images.stdout).lines().count();
            let expected = match case.options.surface {
                SurfaceMode::Image { .. } => 1,
                _ => 0,
            };
            assert_eq!(
                listed.saturating_sub(2),
                expected,
                "images in {}",
                pdf.display()
            );
            let stem = svg.with_extension("");
            let status = Command::new("pdftocairo")
                .args(["-r", "96", "-png", "-singlefile"])
                .arg(&pdf)
                .arg(&stem)
                .status()
                .expect("run pdftocairo");
            assert!(status.success(), "pdftocairo failed on {}", pdf.display());
            Pixmap::load_png(stem.with_extension("png")).expect("pdftocairo wrote a PNG")
        })
        .collect();
    // Measured: Phong 0.59 per channel (0.31 in Inkscape's PNG), rim pixels up to 68.
    let poppler = Limits {
        channel_mean: 0.65,
        all_max: 96,
    };
    check_tool_render_back("inkscape-pdf", &cases, &backs, poppler);
}

/// Chromium (what reveal.js slides and web pages show figures in) draws every kind of
/// surface as resvg does, each SVG in an `<img>` as on a web page. One page holds all the
/// figures, one under the other, so Chromium starts once.
#[test]
fn svg_render_back_in_chromium() {
    if !external_tool("chromium", "chromium") {
        return;
    }
    let cases = tool_cases();
    let files = write_tool_cases("chromium", &cases);
    let dir = files[0].parent().expect("folder").to_path_buf();
    let size = cases[0].list.size;
    assert!(cases.iter().all(|c| c.list.size == size), "one size");
    let mut page = String::from("<!doctype html><body style=\"margin:0\">");
    for svg in &files {
        let name = svg.file_name().expect("name").to_string_lossy();
        page.push_str(&format!("<img src=\"{name}\" style=\"display:block\">"));
    }
    let html = dir.join("page.html");
    std::fs::write(&html, page).expect("write page");
    let screenshot = dir.join("page.png");
    let output = Command::new("chromium")
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--hide-scrollbars",
            "--allow-file-access-from-files",
            "--force-device-scale-factor=1",
        ])
        .arg(format!("--user-data-dir={}", dir.join("profile").display()))
        .arg(format!(
            "--window-size={},{}",
            size.x,
            size.y * files.len() as f32
        ))
        .arg(format!("--screenshot={}", screenshot.display()))
        .arg(format!("file://{}", html.display()))
        .output()
        .expect("run chromium");
    let shot = Pixmap::load_png(&screenshot).unwrap_or_else(|e| {
        panic!(
            "chromium wrote no screenshot ({e}): {}",
            String::from_utf8_lossy(&output.stderr)
        )
    });
    let backs: Vec<Pixmap> = (0..cases.len())
        .map(|i| {
            let rect = resvg::tiny_skia::IntRect::from_xywh(
                0,
                (i as f32 * size.y) as i32,
                size.x as u32,
                size.y as u32,
            )
            .expect("rect");
            shot.clone_rect(rect)
                .expect("the figure is on the screenshot")
        })
        .collect();
    check_tool_render_back("chromium", &cases, &backs, SVG_LIMITS);
}

/// librsvg (`rsvg-convert`, what GNOME, ImageMagick and many converters draw SVG with)
/// renders every kind of surface as resvg does.
#[test]
fn svg_render_back_in_librsvg() {
    if !external_tool("rsvg-convert", "librsvg2-bin") {
        return;
    }
    let cases = tool_cases();
    let files = write_tool_cases("rsvg", &cases);
    let backs: Vec<Pixmap> = cases
        .iter()
        .zip(&files)
        .map(|(case, svg)| {
            let png = svg.with_extension("png");
            let output = Command::new("rsvg-convert")
                .arg(format!("--width={}", case.list.size.x))
                .arg(format!("--height={}", case.list.size.y))
                .arg("--output")
                .arg(&png)
                .arg(svg)
                .output()
                .expect("run rsvg-convert");
            assert!(
                output.status.success(),
                "rsvg-convert failed on {}: {}",
                svg.display(),
                String::from_utf8_lossy(&output.stderr)
            );
            Pixmap::load_png(&png).expect("rsvg-convert wrote a PNG")
        })
        .collect();
    check_tool_render_back("rsvg-convert", &cases, &backs, SVG_LIMITS);
}

/// Toon bands: colours on both sides of each band edge are exact, the edge itself is
/// crisp (only pixels on it may differ).
#[test]
fn svg_toon_bands_are_exact_and_crisp() {
    let list = sphere_figure(
        16,
        ShadingMode::Phong,
        Illumination::ToonBands { levels: 4 },
    )
    .display_list();
    let reference = png::render(&list, 1.0).expect("png");
    let text = svg::encode(&list, &all_vector());
    let back = render_svg(&text, list.size);
    let mask = interior(&list);
    let inside = compare(&reference, &back, Some(&mask));
    eprintln!("SVG toon: {} bytes, interior {inside:?}", text.len());
    // Pixels that differ at all are band-edge pixels: fewer than 0.2 % of the interior.
    let differing = reference
        .pixels()
        .iter()
        .zip(back.pixels())
        .zip(&mask)
        .filter(|((p, q), m)| **m && p != q)
        .count();
    assert!(
        differing * 500 < inside.count,
        "{differing} of {}",
        inside.count
    );
    assert!(inside.channel_mean <= 0.5, "{inside:?}");
    // Band edges are traced as polylines: the bands are flat, so the SVG is one layer of
    // merged flat paths, and the triangle count stays near the projected one.
    let vector = vectorize(surface(&list), 2.0 / 255.0);
    assert!(vector.triangles.iter().all(|t| t.flat_color().is_some()));
    assert!(!text.contains("<linearGradient") && text.matches("mix-blend-mode").count() == 1);
    assert!(
        vector.triangles.len() < 3 * surface(&list).triangles.len(),
        "{} vector triangles for {} projected",
        vector.triangles.len(),
        surface(&list).triangles.len()
    );
}

/// PDF rendered back with poppler (Cairo backend). Flat shading and embedded images are
/// exact inside faces (Cairo anti-aliases the edges between mesh triangles, which the
/// seam check bounds by the neighbouring colours). For Gouraud and Phong, poppler's own Type 4 rasterizer is off
/// by up to 6/255 where the colour changes fast (measured: the same with 4× as many
/// triangles, and Splash is worse, quantizing to steps of ~3/256); its mean per channel
/// is 0.5/255 for Gouraud and 0.61/255 for Phong (our refinement's own error adds).
#[test]
fn pdf_render_back_matches_png() {
    if !poppler() {
        return;
    }
    for (shading, max, mean) in [
        (ShadingMode::Flat, 3, 0.5),
        (ShadingMode::Gouraud, 6, 0.5),
        (ShadingMode::Phong, 6, 0.65),
    ] {
        let list =
            with_overlays(sphere_figure(24, shading, Illumination::default())).display_list();
        let reference = png::render(&list, 1.0).expect("png");
        let bytes = pdf::encode(&list, &all_vector());
        let back = render_pdf(&bytes, &format!("{shading:?}"));
        let mut mask = interior(&list);
        if shading == ShadingMode::Flat {
            let (faces, edges) = split_faces(&reference, &mask);
            let bad = seams(&reference, &back, &edges, 2);
            eprintln!(
                "PDF Flat: {} face-edge pixels, {bad} outside their neighbours' range",
                edges.iter().filter(|e| **e).count()
            );
            assert_eq!(bad, 0);
            mask = faces;
        }
        let inside = compare(&reference, &back, Some(&mask));
        let all = compare(&reference, &back, None);
        eprintln!(
            "PDF {shading:?}: {} bytes, interior {inside:?}, all {all:?}",
            bytes.len()
        );
        assert!(inside.count > 30_000, "{inside:?}");
        assert!(inside.max <= max, "{shading:?}: {inside:?}");
        assert!(inside.channel_mean <= mean, "{shading:?}: {inside:?}");
        assert!(all.mean <= 0.5, "{shading:?}: {all:?}");
    }
}

/// `SurfaceMode::Image` at 72 dpi is the PNG's surface, pixel for pixel, in SVG and PDF.
#[test]
fn image_mode_embeds_the_raster() {
    let list = with_overlays(sphere_figure(
        24,
        ShadingMode::Phong,
        Illumination::default(),
    ))
    .display_list();
    let reference = png::render(&list, 1.0).expect("png");
    let options = VectorOptions {
        surface: SurfaceMode::Image { dpi: 72.0 },
        ..all_vector()
    };
    let mask = interior(&list);
    let text = svg::encode(&list, &options);
    assert!(text.contains("data:image/png;base64,"));
    let inside = compare(&reference, &render_svg(&text, list.size), Some(&mask));
    eprintln!("SVG image mode: {} bytes, interior {inside:?}", text.len());
    assert!(inside.max <= 1, "{inside:?}");
    if poppler() {
        let bytes = pdf::encode(&list, &options);
        let inside = compare(&reference, &render_pdf(&bytes, "image"), Some(&mask));
        eprintln!("PDF image mode: {} bytes, interior {inside:?}", bytes.len());
        assert!(inside.max <= 1, "{inside:?}");
    }
}

/// `SurfaceMode::Auto` keeps an SVG within its limit all vector, and draws one over it
/// with images, saying that the vector form was over it; a PDF stays vector. One figure
/// shared by the SVG and the PDF gives the same files as encoding each on its own.
#[test]
fn auto_mode_turns_large_svgs_into_images() {
    let list = with_overlays(sphere_figure(
        24,
        ShadingMode::Phong,
        Illumination::default(),
    ))
    .display_list();
    let vector_text = svg::encode(&list, &all_vector());
    let auto = |max_svg_bytes| VectorOptions {
        surface: SurfaceMode::Auto {
            dpi: 144.0,
            max_svg_bytes,
        },
        ..all_vector()
    };
    let within = svg::encode_with_report(&list, &auto(vector_text.len()));
    assert!(!within.vector_over_limit);
    assert_eq!(within.text, vector_text);
    assert!(within.blend_modes, "Phong surfaces are channel layers");

    let over = svg::encode_with_report(&list, &auto(vector_text.len() - 1));
    assert!(over.vector_over_limit);
    assert!(!over.blend_modes, "images need no blend modes");
    let images = VectorOptions {
        surface: SurfaceMode::Image { dpi: 144.0 },
        ..all_vector()
    };
    assert_eq!(over.text, svg::encode(&list, &images));
    assert!(
        over.text.len() < vector_text.len() / 2,
        "images are smaller"
    );

    assert_eq!(
        pdf::encode(&list, &auto(0)),
        pdf::encode(&list, &all_vector()),
        "a PDF stays vector"
    );
    let shared = VectorFigure::new(&list, &auto(vector_text.len() - 1));
    assert_eq!(svg::encode_figure(&shared), over);
    assert_eq!(
        pdf::encode_figure(&shared),
        pdf::encode(&list, &all_vector())
    );
    assert!(matches!(
        VectorOptions::default().surface,
        SurfaceMode::Auto { .. }
    ));
}

/// A dense grid of `n × n` cells (two triangles each) over the canvas with Gouraud vertex
/// colours from `color`.
fn grid(n: u32, size: f32, color: impl Fn(Vec2) -> Vec3) -> DisplayList {
    let mut surface = Surface {
        objects: vec![SurfaceObject {
            material: Material::DEFAULT,
            illumination: Illumination::default(),
            shading: ShadingMode::Gouraud,
        }],
        ..Surface::default()
    };
    let step = size / n as f32;
    for j in 0..=n {
        for i in 0..=n {
            let screen = Vec2::new(i as f32, j as f32) * step;
            surface.vertices.push(SurfaceVertex {
                screen,
                depth: 0.5,
                inv_w: 1.0,
                eye_position: Vec3::ZERO,
                eye_normal: Vec3::Z,
                color: color(screen / size),
            });
        }
    }
    let index = |i: u32, j: u32| j * (n + 1) + i;
    let triangle = |vertices| SurfaceTriangle {
        vertices,
        object: 0,
        face_normal: Vec3::Z,
        face_centroid: Vec3::ZERO,
        face_color: Vec3::ZERO,
    };
    for j in 0..n {
        for i in 0..n {
            let (a, b, c, d) = (
                index(i, j),
                index(i + 1, j),
                index(i + 1, j + 1),
                index(i, j + 1),
            );
            surface.triangles.push(triangle([a, b, c]));
            surface.triangles.push(triangle([a, c, d]));
        }
    }
    for t in &surface.triangles {
        assert!(surface.signed_area(t) > 0.0);
    }
    let mut list = DisplayList::new(Vec2::splat(size), Some(Color::WHITE));
    list.push(Shape::Surface(Box::new(surface)));
    list
}

/// Seams: a uniform dense mesh renders back as one colour, and a dense mesh of gradient
/// triangles shows no lines along its edges (mean signed error on edge pixels ≈ 0).
#[test]
fn svg_dense_meshes_have_no_seams() {
    let uniform = grid(50, 300.0, |_| Vec3::splat(0.5));
    let back = render_svg(&svg::encode(&uniform, &all_vector()), uniform.size);
    let mask = interior(&uniform);
    let grey = back.pixel(150, 150).expect("pixel").demultiply();
    assert_eq!((grey.red(), grey.green(), grey.blue()), (128, 128, 128));
    let stats = compare(
        &png::render(&uniform, 1.0).expect("png"),
        &back,
        Some(&mask),
    );
    assert_eq!(stats.max, 0, "{stats:?}");

    let shaded = grid(50, 300.0, |p| vec3(0.2 + 0.6 * p.x, 0.3 + 0.4 * p.y, 0.5));
    let reference = png::render(&shaded, 1.0).expect("png");
    let back = render_svg(&svg::encode(&shaded, &all_vector()), shaded.size);
    let stats = compare(&reference, &back, Some(&interior(&shaded)));
    eprintln!("dense gradient grid: {stats:?}");
    assert!(stats.max <= 1, "{stats:?}");
    // Pixels on the grid lines (every 6 px) against the PNG, signed.
    let mut signed = 0i64;
    let mut count = 0i64;
    for y in 3..297u32 {
        for x in (6..294u32).step_by(6) {
            let (p, q) = (
                reference.pixel(x, y).expect("px"),
                back.pixel(x, y).expect("px"),
            );
            signed += q.red() as i64 - p.red() as i64 + q.green() as i64 - p.green() as i64;
            count += 2;
        }
    }
    let mean = signed as f64 / count as f64;
    assert!(mean.abs() < 0.1, "mean signed error on grid lines {mean}");
}

/// No T-junctions: every edge of every refined triangle meets an edge of another
/// triangle with exactly the same end points (the skirt closes the silhouette).
#[test]
fn refined_triangles_meet_edge_to_edge() {
    let list = sphere_figure(12, ShadingMode::Phong, Illumination::default()).display_list();
    let surface = surface(&list);
    let vector = vectorize(surface, 2.0 / 255.0);
    assert!(vector.triangles.len() > surface.triangles.len() * 2);
    let key = |p: Vec2| (p.x.to_bits(), p.y.to_bits());
    let mut edges = std::collections::BTreeSet::new();
    for t in &vector.triangles {
        for k in 0..3 {
            edges.insert((key(t.points[k]), key(t.points[(k + 1) % 3])));
        }
    }
    // The skirt's outer edges have no partner; every edge of the refined surface does.
    let unmatched: Vec<_> = vector.triangles[vector.skirt..]
        .iter()
        .flat_map(|t| (0..3).map(move |k| (t.points[k], t.points[(k + 1) % 3])))
        .filter(|&(a, b)| !edges.contains(&(key(b), key(a))))
        .collect();
    assert!(
        unmatched.is_empty(),
        "{} unmatched edges, e.g. {:?}",
        unmatched.len(),
        unmatched.first()
    );
}

fn phong_sphere() -> DisplayList {
    with_overlays(sphere_figure(
        32,
        ShadingMode::Phong,
        Illumination::default(),
    ))
    .display_list()
}

#[test]
fn output_is_deterministic() {
    let toon = sphere_figure(8, ShadingMode::Phong, Illumination::ToonBands { levels: 3 });
    for list in [phong_sphere(), with_overlays(toon).display_list()] {
        let options = all_vector();
        assert_eq!(svg::encode(&list, &options), svg::encode(&list, &options));
        assert_eq!(pdf::encode(&list, &options), pdf::encode(&list, &options));
    }
    // Lowering the same figure twice gives the same bytes too.
    let (a, b) = (phong_sphere(), phong_sphere());
    let options = all_vector();
    assert_eq!(svg::encode(&a, &options), svg::encode(&b, &options));
    assert_eq!(pdf::encode(&a, &options), pdf::encode(&b, &options));
}

/// A Gouraud sphere of about 2000 visible triangles: SVG ≤ 1.1 MB (1.08 MB measured; the
/// underpaint's stroke paints add a tenth), PDF ≤ 40 KB.
#[test]
fn gouraud_sphere_sizes() {
    let list = sphere_figure(38, ShadingMode::Gouraud, Illumination::default()).display_list();
    let triangles = surface(&list).triangles.len();
    let options = all_vector();
    let (svg_bytes, pdf_bytes) = (
        svg::encode(&list, &options).len(),
        pdf::encode(&list, &options).len(),
    );
    eprintln!(
        "Gouraud sphere: {triangles} triangles, SVG {svg_bytes} bytes, PDF {pdf_bytes} bytes"
    );
    assert!((1900..=2300).contains(&triangles), "{triangles}");
    assert!(svg_bytes <= 1_100_000, "{svg_bytes}");
    assert!(pdf_bytes <= 40_000, "{pdf_bytes}");
}

/// The Phong sphere of `examples/probe_vectors.rs` in vector form: how many triangles and
/// bytes, and its measured error against the PNG (resvg).
#[test]
fn phong_sphere_in_vector_form() {
    let list = phong_sphere();
    let surface = surface(&list);
    let vector = vectorize(surface, 2.0 / 255.0);
    let options = all_vector();
    let text = svg::encode(&list, &options);
    let bytes = pdf::encode(&list, &options);
    let reference = png::render(&list, 1.0).expect("png");
    let inside = compare(
        &reference,
        &render_svg(&text, list.size),
        Some(&interior(&list)),
    );
    eprintln!(
        "Phong sphere: {} projected -> {} vector triangles ({} skirt), SVG {} bytes, PDF {} bytes, SVG interior {inside:?}",
        surface.triangles.len(),
        vector.triangles.len(),
        vector.skirt,
        text.len(),
        bytes.len()
    );
    assert!(vector.triangles.len() > surface.triangles.len());
    assert!(inside.max <= 3 && inside.channel_mean <= 0.5, "{inside:?}");
}

/// Degenerate input (non-finite or huge positions, zero-area triangles, an empty list)
/// gives a valid document, never a panic. (Image mode is tried with large but not huge
/// positions: the rasterizer's fixed point overflows at 1e30, which lowering never
/// produces.)
#[test]
fn degenerate_surfaces_still_encode() {
    let broken = |far: f32| {
        let mut list = grid(4, 40.0, |p| vec3(p.x, p.y, 0.5));
        if let Some(Shape::Surface(s)) = list.shapes.first_mut() {
            s.vertices[0].screen = Vec2::new(f32::NAN, 3.0);
            s.vertices[1].screen = Vec2::new(far, -far);
            s.vertices[2].color = Vec3::splat(f32::NAN);
            s.objects[0].shading = ShadingMode::Phong;
            let first = s.triangles[5];
            s.triangles.push(SurfaceTriangle {
                vertices: [first.vertices[0]; 3],
                ..first
            });
        }
        list
    };
    let image = VectorOptions {
        surface: SurfaceMode::Image { dpi: 300.0 },
        max_color_error: 0.0,
    };
    for (list, options) in [
        (broken(1e30), VectorOptions::default()),
        (broken(1e5), image),
    ] {
        let text = svg::encode(&list, &options);
        assert!(resvg::usvg::Tree::from_str(&text, &resvg::usvg::Options::default()).is_ok());
        assert!(pdf::encode(&list, &options).starts_with(b"%PDF-"));
    }
    let empty = DisplayList::new(Vec2::new(10.0, 10.0), None);
    let text = svg::encode(&empty, &all_vector());
    assert!(text.ends_with("</svg>\n") && !text.contains("<rect"));
}

/// Two spheres that pass through each other, in different materials: painted back to
/// front, triangles of one would land on the other where they interpenetrate. The vector
/// surface leaves out what the depth buffer hides and cuts partly hidden triangles along
/// the edge of what it shows, so the SVG shows the same surface as the PNG at every
/// interior pixel but a few along the intersection curve.
#[test]
fn interpenetrating_meshes_show_what_the_depth_buffer_shows() {
    let sphere = |x: f32, material: &str| {
        Object::new(geometry::sphere(8, 16))
            .material(Material::preset(material).unwrap())
            .shading(ShadingMode::Gouraud)
            .transform(shadelab::geometry::Transform {
                translate: vec3(x, 0.0, 0.0),
                ..Default::default()
            })
    };
    let list = Figure::new(400.0, 300.0)
        .camera(Camera {
            eye: vec3(0.0, 1.5, 6.0),
            ..Camera::default()
        })
        .light(shadelab::lighting::Light::point(vec3(2.0, 4.0, 5.0)))
        .object(sphere(-0.55, "gold"))
        .object(sphere(0.55, "jade"))
        .display_list();
    let reference = png::render(&list, 1.0).expect("png");
    let mask = interior(&list);
    let back = render_svg(&svg::encode(&list, &all_vector()), list.size);
    let wrong = reference
        .pixels()
        .iter()
        .zip(back.pixels())
        .zip(&mask)
        .filter(|((p, q), inside)| {
            **inside
                && [
                    p.red().abs_diff(q.red()),
                    p.green().abs_diff(q.green()),
                    p.blue().abs_diff(q.blue()),
                ]
                .into_iter()
                .max()
                .unwrap_or(0)
                    > 24
        })
        .count();
    let inside = mask.iter().filter(|&&m| m).count();
    eprintln!(
        "interpenetrating spheres: {wrong} of {inside} interior pixels show the other surface"
    );
    assert!(wrong <= 40, "{wrong} pixels show the wrong surface");
}

/// The floor under the light-types figure's spot light is a smooth ramp up to the
/// cone's cutoff, where it drops to black along a straight line. The refinement makes
/// triangles with an edge along that line; their samples on the edge used to read the
/// black side, so the lit side next to the cutoff was split into fans of slivers painted
/// flat, up to 14/255 off (wedges that every SVG renderer showed).
#[test]
fn a_spot_floor_stays_smooth_up_to_its_cutoff() {
    let params = LightTypeParams {
        light: ShownLight::Spot {
            exponent: 8.0,
            cutoff_deg: 35.0,
        },
        height: 1.1,
        ..LightTypeParams::default()
    };
    let list = light_type(&params, Vec2::new(840.0, 640.0));
    let reference = png::render(&list, 1.0).expect("png");
    let text = svg::encode(&list, &all_vector());
    let back = render_svg(&text, list.size);
    // The interior, without the pixels at the cutoff (whose colour depends on where in
    // the pixel the jump falls: the PNG takes the centre's, a renderer blends).
    let mut mask = interior(&list);
    let w = reference.width() as usize;
    let grey = |i: usize| reference.pixels()[i].demultiply().red();
    for (i, m) in mask.iter_mut().enumerate() {
        if *m
            && (i % w == 0
                || i % w == w - 1
                || [i - 1, i + 1]
                    .iter()
                    .any(|&j| grey(j).abs_diff(grey(i)) > 8))
        {
            *m = false;
        }
    }
    let floor = compare(&reference, &back, Some(&mask));
    let vector = vectorize(surface(&list), 2.0 / 255.0);
    eprintln!(
        "spot floor: {} vector triangles, SVG {} bytes, interior {floor:?}",
        vector.triangles.len(),
        text.len()
    );
    assert!(floor.count > 10_000, "{floor:?}");
    assert!(floor.max <= 3, "{floor:?}");
}

/// A sheet of three panels side by side: Phong gold, Blinn-Phong silver and toon bands.
fn three_panel_list() -> DisplayList {
    let panel = |x: f32, figure: Figure| shadelab::PlacedPanel {
        origin: Vec2::new(x, 0.0),
        figure,
    };
    let silver = sphere_figure(10, ShadingMode::Phong, Illumination::default());
    let silver = Figure {
        objects: silver
            .objects
            .into_iter()
            .map(|o| o.material(Material::preset("silver").expect("silver")))
            .collect(),
        ..silver
    };
    shadelab::Sheet {
        size: Vec2::new(1800.0, 400.0),
        background: Some(Color::WHITE),
        panels: vec![
            panel(
                0.0,
                sphere_figure(12, ShadingMode::Phong, Illumination::default()),
            ),
            panel(600.0, silver),
            panel(
                1200.0,
                sphere_figure(
                    12,
                    ShadingMode::Phong,
                    Illumination::ToonBands { levels: 4 },
                ),
            ),
        ],
        labels: Vec::new(),
    }
    .display_list()
}

/// `work` run in a `rayon-core` pool of `threads` threads, where the backends take their
/// threads from.
fn on_threads<T: Send>(threads: usize, work: impl FnOnce() -> T + Send) -> T {
    rayon_core::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("a pool")
        .install(work)
}

#[test]
fn surfaces_vectorized_together_are_the_ones_vectorized_one_by_one() {
    let list = three_panel_list();
    let one_by_one = VectorFigure::new(&list, &all_vector());
    let together = VectorFigure::new(&list, &all_vector());
    on_threads(3, || together.vectorize_all());
    let surfaces: Vec<usize> = (0..list.shapes.len())
        .filter(|&i| matches!(list.shapes[i], Shape::Surface(_)))
        .collect();
    assert_eq!(surfaces.len(), 3);
    for i in surfaces {
        let alone = one_by_one.surface(i).expect("a surface");
        assert!(alone.triangles.len() > 100, "Phong panels are refined");
        assert_eq!(together.surface(i), Some(alone), "shape {i}");
    }
}

#[test]
fn documents_do_not_depend_on_how_many_threads_draw_their_surfaces() {
    let list = three_panel_list();
    let images = VectorOptions {
        surface: SurfaceMode::Image { dpi: 144.0 },
        ..all_vector()
    };
    for options in [all_vector(), images, VectorOptions::default()] {
        let svg = on_threads(1, || svg::encode(&list, &options));
        assert_eq!(on_threads(3, || svg::encode(&list, &options)), svg);
        let pdf = on_threads(1, || pdf::encode(&list, &options));
        assert_eq!(on_threads(3, || pdf::encode(&list, &options)), pdf);
    }
    let text = svg::encode(&list, &images);
    assert_eq!(text.matches("<image ").count(), 3, "one image a panel");
}

#[test]
fn a_lowered_figure_names_its_scene_surface_and_no_other() {
    let lit = sphere_figure(8, ShadingMode::Phong, Illumination::default()).lower();
    let surface = lit.surface().expect("the sphere is drawn");
    assert!(matches!(&lit.display_list.shapes[0], Shape::Surface(s) if **s == *surface));
    // A light-type diagram draws a floor as a surface of its own, which is not the scene's.
    let mut diagram = Figure::new(840.0, 640.0);
    diagram.explain = Some(shadelab::explain::Primitive::LightType(
        LightTypeParams::default(),
    ));
    let lowered = diagram.lower();
    assert!(
        (lowered.display_list.shapes.iter()).any(|s| matches!(s, Shape::Surface(_))),
        "the floor is a surface"
    );
    assert_eq!(lowered.surface(), None, "no object, no scene surface");
}
