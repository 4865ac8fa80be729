//! The app's frame time: one `app::render::render` call (resolve the document, lower,
//! rasterize with `backend::png::render`, convert to an egui image) for the default
//! scene at 800×800 in each shading mode, at full resolution and as the half-resolution
//! preview drawn while dragging. 33 ms is the budget for 30 frames per second.

use criterion::{Criterion, criterion_group, criterion_main};
use shadelab::app::edit::{default_diagram, set_shading};
use shadelab::app::files::Files;
use shadelab::app::render::{Request, render};
use shadelab::diagram::ShadingSpec;

fn benches(c: &mut Criterion) {
    for (name, shading) in [
        ("flat", ShadingSpec::Flat),
        ("gouraud", ShadingSpec::Gouraud),
        ("phong", ShadingSpec::Phong),
    ] {
        let mut doc = default_diagram();
        doc.canvas.width = 800.0;
        doc.canvas.height = 800.0;
        set_shading(&mut doc.objects[0], shading);
        let request = Request {
            generation: 1,
            documents: vec![doc],
            base_dir: ".".into(),
            files: Files::platform(),
            scale: 1.0,
            preview: false,
        };
        assert!(render(&request).panels.is_ok());
        c.bench_function(&format!("app_frame/{name}/800"), |b| {
            b.iter(|| render(&request))
        });
        let preview = Request {
            scale: 0.5,
            preview: true,
            ..request
        };
        c.bench_function(&format!("app_preview/{name}/800"), |b| {
            b.iter(|| render(&preview))
        });
    }
}

criterion_group! {
    name = app;
    config = Criterion::default().sample_size(10).measurement_time(std::time::Duration::from_secs(3));
    targets = benches
}
criterion_main!(app);
