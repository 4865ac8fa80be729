//! The app's frame time: one `app::render::render` call (resolve the document as a sheet,
//! lower, rasterize with `backend::png::render`, convert to an egui image) at the sizes
//! the view shows. The view renders the figure at the size it is shown: the default
//! scene (600×440 canvas) fills 678×497 px of a 1400×860 window (scale 1.13) and about
//! 1680×1232 px of a 2400×1350 one (scale 2.8); while a drag goes on it draws half
//! resolution previews. A 24-panel sheet (the material table) is shown at scale 0.7 in
//! a 1400×860 window, the OBJ teapot's sweep over three materials at 1.13. 33 ms is the
//! budget for 30 frames per second.

use criterion::{Criterion, criterion_group, criterion_main};
use shadelab::app::edit::{default_diagram, set_shading};
use shadelab::app::files::Files;
use shadelab::app::render::FrameCache;
use shadelab::app::render::{Request, render};
use shadelab::diagram::{Diagram, ShadingSpec};

fn request(doc: Diagram, scale: f32, preview: bool) -> Request {
    Request {
        generation: 1,
        documents: vec![doc],
        path: "shadelab.toml".into(),
        files: Files::platform(),
        scale,
        preview,
        anchors: Vec::new(),
    }
}

fn benches(c: &mut Criterion) {
    // One cache throughout, as the app's render thread keeps one.
    let mut cache = FrameCache::new();
    for (name, shading) in [
        ("flat", ShadingSpec::Flat),
        ("gouraud", ShadingSpec::Gouraud),
        ("phong", ShadingSpec::Phong),
    ] {
        let mut doc = default_diagram();
        set_shading(&mut doc.objects[0], shading);
        for (window, scale) in [("1400x860", 1.13), ("2400x1350", 2.8)] {
            let full = request(doc.clone(), scale, false);
            assert!(render(&full, &mut cache).images.is_ok());
            c.bench_function(&format!("app_frame/{name}/{window}"), |b| {
                b.iter(|| render(&full, &mut cache))
            });
            let preview = request(doc.clone(), scale * 0.5, true);
            c.bench_function(&format!("app_preview/{name}/{window}"), |b| {
                b.iter(|| render(&preview, &mut cache))
            });
        }
    }
    // A 24-panel sheet, and a sweep over an OBJ model (parsed once, in the first frame).
    for (name, scale) in [("materials-table", 0.7), ("lit-obj-teapot", 1.13)] {
        let path =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("diagrams/{name}.toml"));
        let text = std::fs::read_to_string(&path).unwrap();
        let mut full = request(
            shadelab::diagram::parse(&text, &path).unwrap(),
            scale,
            false,
        );
        full.path = path;
        assert!(render(&full, &mut cache).images.is_ok());
        c.bench_function(&format!("app_frame/{name}/1400x860"), |b| {
            b.iter(|| render(&full, &mut cache))
        });
    }
}

criterion_group! {
    name = app;
    config = Criterion::default().sample_size(10).measurement_time(std::time::Duration::from_secs(3));
    targets = benches
}
criterion_main!(app);
