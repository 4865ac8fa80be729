//! Renders every explanatory primitive of `shadelab::explain` to PNG.
//!
//! `cargo run --example explain_gallery -- OUT_DIR` writes one PNG per primitive into
//! `OUT_DIR` and prints each path.

use glam::Vec2;
use shadelab::explain::*;
use shadelab::lighting::Reflection;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args()
        .nth(1)
        .ok_or("usage: explain_gallery OUT_DIR")?;
    std::fs::create_dir_all(&out)?;
    let panel = Vec2::new(600.0, 420.0);
    let wide = Vec2::new(900.0, 380.0);
    let plot_of = |title: &str, x: &str, y: &str, series: Vec<Series>| PlotParams {
        title: Some(title.to_owned()),
        x_label: x.to_owned(),
        y_label: y.to_owned(),
        series,
        ..PlotParams::default()
    };
    let mut figures: Vec<(&str, Primitive, Vec2)> = vec![
        (
            "vector_diagram",
            Primitive::Vectors(VectorDiagramParams::default()),
            panel,
        ),
        (
            "vector_diagram_blinn",
            Primitive::Vectors(VectorDiagramParams {
                alpha: false,
                psi: true,
                surface: VectorSurface::Flat,
                ..VectorDiagramParams::default()
            }),
            panel,
        ),
        (
            "reflection_lobes",
            Primitive::Lobes(LobeParams::default()),
            panel,
        ),
        (
            "reflection_types",
            Primitive::ReflectionTypes(ReflectionTypesParams::default()),
            wide,
        ),
        (
            "scanline",
            Primitive::Scanline(ScanlineParams::default()),
            panel,
        ),
        (
            "normal_transform",
            Primitive::NormalTransform(NormalTransformParams::default()),
            wide,
        ),
        (
            "normal_transform_line",
            Primitive::NormalTransform(NormalTransformParams {
                shape: SurfaceShape::Line { angle_deg: 45.0 },
                at: 0.0,
                ..NormalTransformParams::default()
            }),
            wide,
        ),
        (
            "face_vs_vertex_normals",
            Primitive::FaceVsVertexNormals(VertexNormalsParams::default()),
            wide,
        ),
        (
            "plot_cos_lobes",
            Primitive::Plot(plot_of(
                "Phong highlight (R·V)ⁿ",
                "angle between R and V (degrees)",
                "specular term",
                cos_lobe_series(&[1.0, 5.0, 20.0, 100.0], Reflection::Phong),
            )),
            panel,
        ),
        (
            "plot_attenuation",
            Primitive::Plot(PlotParams {
                y_range: Some((0.0, 1.1)),
                ..plot_of(
                    "Distance attenuation",
                    "distance d",
                    "attenuation factor",
                    attenuation_series(
                        &[
                            (1.0, 0.0, 0.0),
                            (1.0, 0.5, 0.0),
                            (1.0, 0.0, 0.25),
                            (0.0, 0.0, 1.0),
                        ],
                        10.0,
                    ),
                )
            }),
            panel,
        ),
        (
            "plot_spot_falloff",
            Primitive::Plot(plot_of(
                "Spot falloff cosᵉ φ (cutoff 60°)",
                "angle φ off the axis (degrees)",
                "spot factor",
                spot_falloff_series(&[1.0, 4.0, 16.0, 64.0], 60.0),
            )),
            panel,
        ),
    ];
    for (name, light, height) in [
        ("light_point", ShownLight::Point, 0.8),
        (
            "light_spot",
            ShownLight::Spot {
                exponent: 8.0,
                cutoff_deg: 35.0,
            },
            1.1,
        ),
        (
            "light_directional",
            ShownLight::Directional { angle_deg: 30.0 },
            0.8,
        ),
        ("light_ambient", ShownLight::Ambient, 0.8),
    ] {
        let params = LightTypeParams {
            light,
            height,
            ..LightTypeParams::default()
        };
        figures.push((name, Primitive::LightType(params), panel));
    }
    for (name, primitive, size) in &figures {
        let list = primitive.display_list(*size);
        let png = shadelab::backend::png::encode(&list, 1.0).ok_or("empty figure")?;
        let path = std::path::Path::new(&out).join(format!("{name}.png"));
        std::fs::write(&path, png)?;
        println!("{}", path.display());
    }
    Ok(())
}
