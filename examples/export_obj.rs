//! Writes a generated mesh as an OBJ file, e.g. the teapot bundled for the OBJ diagram:
//!
//! `cargo run --example export_obj -- diagrams/models/teapot.obj`

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let output = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "teapot.obj".into());
    let mesh = shadelab::geometry::teapot(6);
    let comment = "The Utah teapot (Martin Newell, 1975), from its 32 public Bézier patches,\n\
                   evaluated on 6 × 6 grids by shadelab (examples/export_obj.rs).";
    std::fs::write(&output, shadelab::obj::write_obj(&mesh, comment))?;
    println!(
        "wrote {output}: {} vertices, {} triangles",
        mesh.positions.len(),
        mesh.triangles.len()
    );
    Ok(())
}
