//! Frame times of the lighting pipeline: lowering a figure and rasterizing it, per shading
//! mode, at the app's view size (800²) and at 1024²; and the silhouette outline that
//! anti-aliases a surface's edge, for the gold sphere's 16k triangles and for 200k.

use criterion::{Criterion, criterion_group, criterion_main};
use glam::vec3;
use shadelab::display::{ShadingMode, Shape};
use shadelab::lighting::{Light, Material};
use shadelab::{Figure, Object, geometry};

fn figure(size: f32, shading: ShadingMode) -> Figure {
    Figure::new(size, size)
        .light(Light::ambient(vec3(0.2, 0.2, 0.2)))
        .light(Light::point(vec3(3.0, 3.0, 5.0)))
        .object(
            Object::new(geometry::sphere(64, 128))
                .material(Material::preset("gold").expect("preset"))
                .shading(shading),
        )
}

fn benches(c: &mut Criterion) {
    for (name, shading) in [
        ("flat", ShadingMode::Flat),
        ("gouraud", ShadingMode::Gouraud),
        ("phong", ShadingMode::Phong),
    ] {
        for size in [800u32, 1024] {
            let f = figure(size as f32, shading);
            c.bench_function(&format!("lower/{name}/{size}"), |b| {
                b.iter(|| f.display_list())
            });
            let list = f.display_list();
            let Some(Shape::Surface(surface)) = list.shapes.first() else {
                panic!("a surface")
            };
            c.bench_function(&format!("rasterize/{name}/{size}"), |b| {
                b.iter(|| shadelab::raster::rasterize(surface, size, size, 1.0))
            });
            c.bench_function(&format!("png_render/{name}/{size}"), |b| {
                b.iter(|| shadelab::backend::png::render(&list, 1.0))
            });
        }
    }
    for (name, stacks) in [("16k", 64), ("200k", 224)] {
        let f = Figure::new(1024.0, 1024.0)
            .light(Light::point(vec3(3.0, 3.0, 5.0)))
            .object(Object::new(geometry::sphere(stacks, 2 * stacks)).shading(ShadingMode::Flat));
        let list = f.display_list();
        let Some(Shape::Surface(surface)) = list.shapes.first() else {
            panic!("a surface")
        };
        c.bench_function(&format!("outline/{name}"), |b| b.iter(|| surface.outline()));
    }
}

criterion_group! {
    name = render;
    config = Criterion::default().sample_size(10).measurement_time(std::time::Duration::from_secs(2));
    targets = benches
}
criterion_main!(render);
