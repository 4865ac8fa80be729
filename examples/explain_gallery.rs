//! Renders every explanatory primitive of `shadelab::explain` to PNG.
//!
//! `cargo run --example explain_gallery -- OUT_DIR` writes one PNG per primitive into
//! `OUT_DIR` and prints each path.

use glam::Vec2;
use shadelab::display::DisplayList;
use shadelab::explain::{self, *};
use shadelab::lighting::Reflection;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args()
        .nth(1)
        .ok_or("usage: explain_gallery OUT_DIR")?;
    std::fs::create_dir_all(&out)?;
    let panel = Vec2::new(600.0, 420.0);
    let wide = Vec2::new(900.0, 380.0);
    let mut figures: Vec<(&str, DisplayList)> = vec![
        (
            "vector_diagram",
            vector_diagram(&VectorDiagramParams::default(), panel),
        ),
        (
            "vector_diagram_blinn",
            vector_diagram(
                &VectorDiagramParams {
                    alpha: false,
                    psi: true,
                    surface: VectorSurface::Flat,
                    ..VectorDiagramParams::default()
                },
                panel,
            ),
        ),
        (
            "reflection_lobes",
            reflection_lobes(&LobeParams::default(), panel),
        ),
        (
            "reflection_types",
            reflection_types(&ReflectionTypesParams::default(), wide),
        ),
        (
            "scanline",
            scanline_interpolation(&ScanlineParams::default(), panel),
        ),
        (
            "normal_transform",
            normal_transform(&NormalTransformParams::default(), wide),
        ),
        (
            "normal_transform_line",
            normal_transform(
                &NormalTransformParams {
                    shape: SurfaceShape::Line { angle_deg: 45.0 },
                    at: 0.0,
                    ..NormalTransformParams::default()
                },
                wide,
            ),
        ),
        (
            "face_vs_vertex_normals",
            face_vs_vertex_normals(&VertexNormalsParams::default(), wide),
        ),
        (
            "plot_cos_lobes",
            plot(
                &PlotParams {
                    title: Some("Phong highlight (R·V)ⁿ".to_owned()),
                    x_label: "angle between R and V (degrees)".to_owned(),
                    y_label: "specular term".to_owned(),
                    series: cos_lobe_series(&[1.0, 5.0, 20.0, 100.0], Reflection::Phong),
                    ..PlotParams::default()
                },
                panel,
            ),
        ),
        (
            "plot_attenuation",
            plot(
                &PlotParams {
                    title: Some("Distance attenuation".to_owned()),
                    x_label: "distance d".to_owned(),
                    y_label: "attenuation factor".to_owned(),
                    y_range: Some((0.0, 1.1)),
                    series: attenuation_series(
                        &[
                            (1.0, 0.0, 0.0),
                            (1.0, 0.5, 0.0),
                            (1.0, 0.0, 0.25),
                            (0.0, 0.0, 1.0),
                        ],
                        10.0,
                    ),
                    ..PlotParams::default()
                },
                panel,
            ),
        ),
        (
            "plot_spot_falloff",
            plot(
                &PlotParams {
                    title: Some("Spot falloff cosᵉ φ (cutoff 60°)".to_owned()),
                    x_label: "angle φ off the axis (degrees)".to_owned(),
                    y_label: "spot factor".to_owned(),
                    series: spot_falloff_series(&[1.0, 4.0, 16.0, 64.0], 60.0),
                    ..PlotParams::default()
                },
                panel,
            ),
        ),
    ];
    for (name, light) in [
        ("light_point", ShownLight::Point),
        (
            "light_spot",
            ShownLight::Spot {
                exponent: 8.0,
                cutoff_deg: 35.0,
            },
        ),
        (
            "light_directional",
            ShownLight::Directional { angle_deg: 30.0 },
        ),
        ("light_ambient", ShownLight::Ambient),
    ] {
        let params = explain::LightTypeParams {
            light,
            height: if name == "light_spot" { 1.1 } else { 0.8 },
            ..LightTypeParams::default()
        };
        figures.push((name, light_type(&params, panel)));
    }
    for (name, list) in &figures {
        let png = shadelab::backend::png::encode(list, 1.0).ok_or("empty figure")?;
        let path = std::path::Path::new(&out).join(format!("{name}.png"));
        std::fs::write(&path, png)?;
        println!("{}", path.display());
    }
    Ok(())
}
