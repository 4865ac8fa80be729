//! The cost of the 3D overlays on top of lowering, at the app's view size (800²): a toon
//! teapot's outlines, a dense sphere's wireframe, vertex normals and a spot light's cone.

use criterion::{Criterion, criterion_group, criterion_main};
use glam::vec3;
use shadelab::camera::Camera;
use shadelab::display::ShadingMode;
use shadelab::figure::{Edges, NormalArrows, NormalsAt, Wireframe};
use shadelab::lighting::{Illumination, Light, Rgb};
use shadelab::{Figure, Object, geometry};

fn figure(object: Object) -> Figure {
    Figure::new(800.0, 800.0)
        .camera(Camera {
            eye: vec3(2.5, 2.0, 4.0),
            ..Camera::default()
        })
        .light(Light::ambient(Rgb::splat(0.2)))
        .light(Light::spot(
            vec3(0.0, 2.0, 0.0),
            vec3(0.0, -1.0, 0.0),
            10.0,
            30.0,
        ))
        .object(object)
}

fn benches(c: &mut Criterion) {
    let teapot =
        || Object::new(geometry::teapot(12)).illumination(Illumination::ToonBands { levels: 3 });
    let sphere = || Object::new(geometry::sphere(64, 128)).shading(ShadingMode::Gouraud);
    let cases = [
        ("teapot/plain", figure(teapot())),
        ("teapot/outlines", figure(teapot().edges(Edges::outlines()))),
        ("sphere/plain", figure(sphere())),
        (
            "sphere/wireframe",
            figure(sphere().edges(Edges::wireframe(Wireframe::Triangles))),
        ),
        (
            "sphere/vertex-normals",
            figure(sphere().normals(NormalArrows::new(NormalsAt::Vertex))),
        ),
        (
            "plane/spot-glyph",
            figure(Object::new(geometry::plane(48))).light_glyph(1),
        ),
    ];
    for (name, f) in &cases {
        c.bench_function(&format!("lower/{name}"), |b| b.iter(|| f.display_list()));
    }
}

criterion_group! {
    name = overlays;
    config = Criterion::default().sample_size(10).measurement_time(std::time::Duration::from_secs(2));
    targets = benches
}
criterion_main!(overlays);
