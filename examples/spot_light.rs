//! A spot light on a floor: the cone's edge and its cos^e falloff, built in code, with the
//! probe readout printed from the same lighting call that coloured the pixel.
//!
//! `cargo run --example spot_light` writes `spot_light.png`.

use glam::{Vec2, vec3};
use shadelab::camera::Camera;
use shadelab::geometry::{self, Transform};
use shadelab::lighting::{Light, Material};
use shadelab::{Figure, Object};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let floor = Object::new(geometry::plane(32))
        .transform(Transform {
            scale: vec3(3.0, 1.0, 3.0),
            ..Transform::default()
        })
        .material(Material::preset("white plastic").ok_or("no preset")?);
    let figure = Figure::new(500.0, 360.0)
        .camera(Camera {
            eye: vec3(0.0, 4.0, 6.0),
            ..Camera::default()
        })
        .light(Light::spot(
            vec3(0.0, 2.5, 0.0),
            vec3(0.2, -1.0, 0.0),
            12.0,
            28.0,
        ))
        .object(floor)
        .title("Spot light: cos^e φ inside a 28° cone");
    if let Some(readout) = figure.probe_at(Vec2::new(250.0, 200.0)) {
        let terms = &readout.explanation.lights[0];
        println!(
            "spot factor {:.3}, N·L {:.3}, colour {:?}",
            terms.spot, terms.n_dot_l, readout.displayed
        );
    }
    let png =
        shadelab::backend::png::encode(&figure.display_list(), 1.0).ok_or("nothing to draw")?;
    std::fs::write("spot_light.png", png)?;
    Ok(())
}
