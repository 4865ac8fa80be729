//! One frame of the render benchmark's scene, for instruction counts with callgrind (which
//! are repeatable where timings on a shared machine are not).
//!
//! `cargo build --release --example frame`, then
//! `valgrind --tool=callgrind target/release/examples/frame phong 800 raster`
//! (modes `flat | gouraud | phong`, any size, stages `lower | raster | raster-baseline | png`,
//! where `lower` stops after lowering so that its count can be subtracted and
//! `raster-baseline` rasterizes without AVX2; a fourth argument names a file the `png` stage
//! writes the image to).

use glam::vec3;
use shadelab::display::{ShadingMode, Shape};
use shadelab::lighting::{Light, Material};
use shadelab::raster::{PixelRect, Rasterizer, Simd};
use shadelab::{Figure, Object, geometry};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let arg = |i: usize, default: &str| args.get(i).cloned().unwrap_or_else(|| default.into());
    let shading = match arg(0, "phong").as_str() {
        "flat" => ShadingMode::Flat,
        "gouraud" => ShadingMode::Gouraud,
        "phong" => ShadingMode::Phong,
        other => return Err(format!("unknown mode {other}").into()),
    };
    let size: u32 = arg(1, "800").parse()?;
    let figure = Figure::new(size as f32, size as f32)
        .light(Light::ambient(vec3(0.2, 0.2, 0.2)))
        .light(Light::point(vec3(3.0, 3.0, 5.0)))
        .object(
            Object::new(geometry::sphere(64, 128))
                .material(Material::preset("gold").ok_or("no gold preset")?)
                .shading(shading),
        );
    let list = figure.display_list();
    let covered = match arg(2, "raster").as_str() {
        "lower" => list.shapes.len(),
        "raster" => {
            let Some(Shape::Surface(surface)) = list.shapes.first() else {
                return Err("the scene has no surface".into());
            };
            let image = shadelab::raster::rasterize(surface, size, size, 1.0);
            image.pixels.iter().filter(|p| p[3] == 255).count()
        }
        "raster-baseline" => {
            let Some(Shape::Surface(surface)) = list.shapes.first() else {
                return Err("the scene has no surface".into());
            };
            let mut pixels = vec![[0; 4]; size as usize * size as usize];
            Rasterizer::new().with_simd(Simd::Baseline).rasterize_into(
                surface,
                1.0,
                PixelRect::image(size, size),
                &mut pixels,
            );
            pixels.iter().filter(|p| p[3] == 255).count()
        }
        "png" => {
            let pixmap = shadelab::backend::png::render(&list, 1.0).ok_or("nothing drawn")?;
            if let Some(path) = args.get(3) {
                pixmap.save_png(path)?;
            }
            pixmap.pixels().iter().filter(|p| p.alpha() == 255).count()
        }
        other => return Err(format!("unknown stage {other}").into()),
    };
    println!("{covered}");
    Ok(())
}
