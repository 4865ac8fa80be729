//! A Phong-shaded gold sphere with the N, L, V, R and H vectors at one point.
//!
//! `cargo run --example probe_vectors` writes `probe_vectors.png`.

use glam::{Vec2, vec3};
use shadelab::camera::Camera;
use shadelab::lighting::{Light, Material};
use shadelab::{Figure, Object, Probe, geometry};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let camera = Camera {
        eye: vec3(1.5, 1.0, 5.0),
        ..Camera::default()
    };
    let figure = Figure::new(600.0, 400.0)
        .camera(camera)
        .light(Light::ambient(vec3(0.2, 0.2, 0.2)))
        .light(Light::point(vec3(3.0, 3.0, 5.0)))
        .object(
            Object::new(geometry::sphere(32, 64))
                .material(Material::preset("gold").ok_or("no gold")?),
        )
        .probe(Probe {
            light: 1,
            ..Probe::new(Vec2::new(330.0, 170.0))
        })
        .title("Phong reflection at one point");
    let png = shadelab::backend::png::encode(&figure.display_list(), 1.0).ok_or("empty figure")?;
    std::fs::write("probe_vectors.png", png)?;
    Ok(())
}
