//! The smallest use: render one diagram file to a PNG.
//!
//! `cargo run --example minimal -- diagrams/toon-sphere.toml toon.png`

use std::path::PathBuf;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let input = PathBuf::from(
        args.next()
            .unwrap_or_else(|| "diagrams/gold-sphere-vectors.toml".into()),
    );
    let output = args.next().unwrap_or_else(|| "minimal.png".into());
    let figure = shadelab::diagram::load(&input)?;
    let png =
        shadelab::backend::png::encode(&figure.display_list(), 1.0).ok_or("nothing to draw")?;
    std::fs::write(&output, png)?;
    println!("wrote {output}");
    Ok(())
}
