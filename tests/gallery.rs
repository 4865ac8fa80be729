//! The tracked gallery is the reference: every diagram in `diagrams/` rendered to PNG must
//! match its image in `gallery/`, which was reviewed by eye, and the gallery holds nothing
//! else. The gallery cannot rot, and any visible change to a figure shows up here.
//!
//! Tolerance: every channel of every pixel within 2 levels, except at most 0.2 % of the
//! pixels (anti-aliased edges may differ with CPUs' float rounding). On failure a
//! three-panel image (expected | difference ×8 | actual) is written to
//! `target/gallery-diffs/`. After a reviewed change, regenerate the gallery with
//! `cargo run --release -- render --format png -o gallery` (or `UPDATE_GALLERY=1 cargo test
//! --test gallery`).

use std::path::{Path, PathBuf};

use tiny_skia::{IntSize, Pixmap};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The stems of all bundled diagrams, sorted.
fn diagrams() -> Vec<String> {
    let mut stems: Vec<String> = std::fs::read_dir(root().join("diagrams"))
        .expect("diagrams/ exists")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .filter_map(|p| p.file_stem().map(|s| s.to_string_lossy().into_owned()))
        .collect();
    stems.sort();
    stems
}

/// A bundled diagram's display list.
fn display_list(stem: &str) -> shadelab::display::DisplayList {
    let path = root().join("diagrams").join(format!("{stem}.toml"));
    let sheet = shadelab::diagram::load_sheet(&path).unwrap_or_else(|e| panic!("{e}"));
    sheet.display_list()
}

/// What `shadelab render --format png` writes for a diagram, decoded.
fn render(stem: &str) -> Pixmap {
    let png = shadelab::backend::png::encode(&display_list(stem), 1.0).expect("renders");
    Pixmap::decode_png(&png).expect("valid PNG")
}

fn diff_image(expected: &Pixmap, actual: &Pixmap) -> Option<Pixmap> {
    let (w, h) = (expected.width(), expected.height());
    let mut data = Vec::with_capacity((w * 3 * h * 4) as usize);
    for y in 0..h {
        for panel in 0..3 {
            for x in 0..w {
                let e = expected.pixel(x, y)?;
                let a = actual.pixel(x, y)?;
                let rgba = match panel {
                    0 => [e.red(), e.green(), e.blue(), 255],
                    2 => [a.red(), a.green(), a.blue(), 255],
                    _ => {
                        let d = e
                            .red()
                            .abs_diff(a.red())
                            .max(e.green().abs_diff(a.green()))
                            .max(e.blue().abs_diff(a.blue()));
                        let v = 255 - d.saturating_mul(8);
                        [255, v, v, 255]
                    }
                };
                data.extend_from_slice(&rgba);
            }
        }
    }
    Pixmap::from_vec(data, IntSize::from_wh(w * 3, h)?)
}

fn compare(stem: &str, reference: &Path) -> Result<(), String> {
    let actual = render(stem);
    if std::env::var_os("UPDATE_GALLERY").is_some() {
        actual.save_png(reference).map_err(|e| e.to_string())?;
        return Ok(());
    }
    let expected = Pixmap::load_png(reference).map_err(|e| {
        format!(
            "{}: {e}; regenerate the gallery (see the top of tests/gallery.rs)",
            reference.display()
        )
    })?;
    if (expected.width(), expected.height()) != (actual.width(), actual.height()) {
        return Err(format!("{stem}: size changed"));
    }
    let mut over = 0usize;
    let mut worst = 0u8;
    for (e, a) in expected.pixels().iter().zip(actual.pixels()) {
        let d = [
            e.red().abs_diff(a.red()),
            e.green().abs_diff(a.green()),
            e.blue().abs_diff(a.blue()),
            e.alpha().abs_diff(a.alpha()),
        ];
        let d = d.into_iter().max().unwrap_or(0);
        worst = worst.max(d);
        if d > 2 {
            over += 1;
        }
    }
    let allowed = expected.pixels().len() / 500;
    if over > allowed {
        let dir = root().join("target").join("gallery-diffs");
        std::fs::create_dir_all(&dir).map_err(|e| e.to_string())?;
        let out = dir.join(format!("{stem}.diff.png"));
        if let Some(diff) = diff_image(&expected, &actual) {
            diff.save_png(&out).map_err(|e| e.to_string())?;
        }
        return Err(format!(
            "{stem}: {over} pixels differ by more than 2 (max {worst}); see {}",
            out.display()
        ));
    }
    Ok(())
}

#[test]
fn every_diagram_matches_its_gallery_image() {
    let stems = diagrams();
    assert!(stems.len() >= 10, "the figure set is bundled");
    let failures: Vec<String> = stems
        .iter()
        .filter_map(|stem| compare(stem, &root().join("gallery").join(format!("{stem}.png"))).err())
        .collect();
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// Threads take a surface's strips from a queue, and the background and the silhouette are
/// drawn while they rasterize; a sheet's surfaces are rasterized side by side, one per
/// thread: which thread does what must not change a byte.
#[test]
fn every_diagram_draws_the_same_pixels_on_any_number_of_threads() {
    for stem in diagrams() {
        let list = display_list(&stem);
        let draw = |threads| shadelab::backend::png::render_with_threads(&list, 1.0, threads);
        let one = draw(1).expect("renders");
        for threads in [2, 3] {
            let many = draw(threads).expect("renders");
            assert!(one.data() == many.data(), "{stem} on {threads} threads");
        }
    }
}

/// A sheet's panels are drawn side by side on several threads, and shapes that share no
/// pixel with what comes before them are painted first. Three opaque squares appended to
/// the 12-panel sheet keep the bytes of one thread: a bar from inside the first panel out
/// into the margin (it must wait for the panel), a square that only overlaps the bar's end
/// in the margin (it must wait for the bar), and one clear of both.
#[test]
fn shapes_over_panels_or_over_shapes_that_wait_keep_their_order_on_several_threads() {
    use glam::Vec2;
    use shadelab::display::{Color, Path as Outline, Shape};
    let mut list = display_list("phong-light-and-shininess");
    let first = list
        .shapes
        .iter()
        .find_map(|shape| match shape {
            Shape::Surface(surface) => Some(surface),
            _ => None,
        })
        .expect("a panel");
    let (low, high) = first
        .vertices
        .iter()
        .fold((Vec2::INFINITY, Vec2::NEG_INFINITY), |(low, high), v| {
            (low.min(v.screen), high.max(v.screen))
        });
    assert!(low.x > 12.0, "the first panel leaves a margin ({low})");
    let y = (low.y + high.y) * 0.5;
    let square = |x0: f32, y0: f32, x1: f32, y1: f32| {
        Outline::polygon(&[
            Vec2::new(x0, y0),
            Vec2::new(x1, y0),
            Vec2::new(x1, y1),
            Vec2::new(x0, y1),
        ])
    };
    let opaque = |r, g, b| Some(Color::rgb(r, g, b));
    list.path(
        square(2.0, y, (low.x + high.x) * 0.5, y + 8.0),
        opaque(230, 25, 25),
        None,
    );
    list.path(
        square(1.0, y - 3.0, 6.0, y + 3.0),
        opaque(25, 230, 25),
        None,
    );
    let corner = list.size - Vec2::splat(6.0);
    list.path(
        square(corner.x, corner.y, corner.x + 4.0, corner.y + 4.0),
        opaque(25, 25, 230),
        None,
    );
    let draw = |threads| shadelab::backend::png::render_with_threads(&list, 1.0, threads);
    let one = draw(1).expect("renders");
    for threads in [2, 3] {
        let many = draw(threads).expect("renders");
        assert!(one.data() == many.data(), "on {threads} threads");
    }
}

#[test]
fn the_gallery_holds_only_the_diagrams_figures() {
    let stems = diagrams();
    let extra: Vec<String> = std::fs::read_dir(root().join("gallery"))
        .expect("gallery/ exists")
        .filter_map(|e| e.ok().map(|e| e.file_name().to_string_lossy().into_owned()))
        .filter(|name| !stems.iter().any(|s| format!("{s}.png") == *name))
        .collect();
    assert!(
        extra.is_empty(),
        "gallery files without a diagram: {extra:?}"
    );
}

#[test]
fn a_changed_image_is_detected_and_a_diff_is_written() {
    let stem = "gold-sphere-vectors";
    let reference = root().join("gallery").join(format!("{stem}.png"));
    let mut altered = Pixmap::load_png(&reference).expect("reference exists");
    for p in altered.pixels_mut().iter_mut().take(5000) {
        *p = tiny_skia::PremultipliedColorU8::from_rgba(0, 0, 0, 255).expect("valid");
    }
    let path = std::env::temp_dir().join(format!("shadelab-altered-{}.png", std::process::id()));
    altered.save_png(&path).expect("writes");
    let result = if std::env::var_os("UPDATE_GALLERY").is_some() {
        Err(String::new())
    } else {
        compare(stem, &path)
    };
    let _ = std::fs::remove_file(&path);
    assert!(
        result.is_err(),
        "5000 black pixels must fail the comparison"
    );
}

#[test]
fn the_readme_shows_every_gallery_image() {
    let readme = std::fs::read_to_string(root().join("README.md")).expect("README.md");
    let missing: Vec<String> = diagrams()
        .into_iter()
        .filter(|stem| !readme.contains(&format!("gallery/{stem}.png")))
        .collect();
    assert!(missing.is_empty(), "README.md's gallery lacks {missing:?}");
}
