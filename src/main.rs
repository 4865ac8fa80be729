//! The `shadelab` command: render diagram files to figures, list materials, run the app.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Parser, Subcommand};

use shadelab::backend::{AUTO_MAX_SVG_BYTES, SurfaceMode, VectorOptions};
use shadelab::diagram::{self, Diagnostic};
use shadelab::lighting::PRESETS;

/// Correctly lit shading and illumination figures for teaching.
#[derive(Parser)]
#[command(version, about)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Render diagram files (or folders of them) to figures.
    Render(RenderArgs),
    /// Print the material preset table.
    Materials,
    /// Open the interactive explainer app.
    #[cfg(feature = "app")]
    App(AppArgs),
}

#[cfg(feature = "app")]
#[derive(clap::Args)]
struct AppArgs {
    /// A diagram file to open (default: the document of the last session).
    diagram: Option<PathBuf>,
    /// Render a few frames, save a screenshot of the window to this PNG file and exit.
    #[arg(long, value_name = "FILE")]
    screenshot: Option<PathBuf>,
    /// The window's size in points, e.g. `1100x750` (default 1400x860).
    #[arg(long, value_name = "WxH", value_parser = parse_size)]
    size: Option<[f32; 2]>,
}

/// `1100x750` as a window size.
#[cfg(feature = "app")]
fn parse_size(text: &str) -> Result<[f32; 2], String> {
    let (w, h) = text
        .split_once(['x', 'X', '×'])
        .ok_or_else(|| format!("`{text}` is not WIDTHxHEIGHT, e.g. 1100x750"))?;
    let number = |s: &str| {
        s.trim()
            .parse::<f32>()
            .ok()
            .filter(|v| (200.0..=16384.0).contains(v))
            .ok_or_else(|| format!("`{s}` is not a window size from 200 to 16384"))
    };
    Ok([number(w)?, number(h)?])
}

#[derive(clap::Args, Clone)]
struct RenderArgs {
    /// Diagram files or folders (default: `diagrams/`).
    paths: Vec<PathBuf>,
    /// Output folder.
    #[arg(short, long, default_value = "figures")]
    output: PathBuf,
    /// Pixels per canvas unit for PNG output (2 for @2x slides).
    #[arg(long, default_value_t = 1.0)]
    scale: f32,
    /// Output formats, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "png,svg,pdf")]
    format: Vec<Format>,
    /// How SVG and PDF draw lit surfaces: as vector shapes, as an embedded raster image
    /// under vector overlays, or (auto) as vectors unless an SVG would pass 2 MB.
    #[arg(long, value_enum, default_value_t = SurfaceArg::Auto)]
    surface: SurfaceArg,
    /// Resolution of embedded images (`--surface image`, and `auto` when it falls back), in
    /// pixels per inch (one canvas unit is one point).
    #[arg(long, default_value_t = 288.0)]
    dpi: f32,
}

/// A figure file format.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
enum Format {
    /// Raster image (tiny-skia).
    Png,
    /// Scalable vector graphics.
    Svg,
    /// Portable document format.
    Pdf,
}

/// How vector formats draw surfaces.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
enum SurfaceArg {
    /// Vector, except SVG documents that would be over 2 MB: their surfaces become images.
    Auto,
    /// Vector triangles and gradients.
    Vector,
    /// An embedded raster image.
    Image,
}

impl RenderArgs {
    fn vector_options(&self) -> VectorOptions {
        let surface = match self.surface {
            SurfaceArg::Auto => SurfaceMode::Auto {
                dpi: self.dpi,
                max_svg_bytes: AUTO_MAX_SVG_BYTES,
            },
            SurfaceArg::Vector => SurfaceMode::Vector,
            SurfaceArg::Image => SurfaceMode::Image { dpi: self.dpi },
        };
        VectorOptions {
            surface,
            ..VectorOptions::default()
        }
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Some(Command::Materials) => {
            print_materials();
            ExitCode::SUCCESS
        }
        Some(Command::Render(args)) => render(args),
        #[cfg(feature = "app")]
        Some(Command::App(args)) => match shadelab::app::run(shadelab::app::RunOptions {
            file: args.diagram,
            screenshot: args.screenshot,
            size: args.size,
        }) {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => {
                eprintln!("error: {e}");
                ExitCode::FAILURE
            }
        },
        None => match Cli::parse_from(["shadelab", "render"]).command {
            Some(Command::Render(defaults)) => render(defaults),
            _ => unreachable!("`shadelab render` parses as the render command"),
        },
    }
}

fn print_materials() {
    println!(
        "{:<15} {:<26} {:<26} {:<26} {:>9}",
        "name", "ambient (ka)", "diffuse (kd)", "specular (ks)", "shininess"
    );
    let triple = |v: glam::Vec3| format!("{:.6} {:.6} {:.6}", v.x, v.y, v.z);
    for preset in PRESETS {
        let m = preset.material;
        println!(
            "{:<15} {:<26} {:<26} {:<26} {:>9.3}",
            preset.name,
            triple(m.ambient),
            triple(m.diffuse),
            triple(m.specular),
            m.shininess
        );
    }
}

fn render(args: RenderArgs) -> ExitCode {
    if !(args.scale.is_finite() && args.scale > 0.0 && args.scale <= 8.0) {
        eprintln!(
            "error: --scale must be more than 0 and at most 8 (got {})",
            args.scale
        );
        return ExitCode::FAILURE;
    }
    let inputs = if args.paths.is_empty() {
        vec![PathBuf::from("diagrams")]
    } else {
        args.paths.clone()
    };
    let files = match collect_diagrams(&inputs) {
        Ok(files) => files,
        Err(e) => {
            eprintln!("{e}");
            return ExitCode::FAILURE;
        }
    };
    if let Err(e) = std::fs::create_dir_all(&args.output) {
        eprintln!(
            "error: cannot create output folder `{}`: {e}",
            args.output.display()
        );
        return ExitCode::FAILURE;
    }
    let mut failures = 0;
    for file in &files {
        match render_file(file, &args) {
            Ok(written) => {
                for (path, note) in written {
                    match note {
                        Some(note) => println!("wrote {} ({note})", path.display()),
                        None => println!("wrote {}", path.display()),
                    }
                }
            }
            Err(e) => {
                eprintln!("{e}\n");
                failures += 1;
            }
        }
    }
    if failures > 0 {
        eprintln!("error: {failures} of {} diagrams failed", files.len());
        ExitCode::FAILURE
    } else {
        ExitCode::SUCCESS
    }
}

/// Expands folders into the `.toml` files they contain, sorted by name.
fn collect_diagrams(inputs: &[PathBuf]) -> Result<Vec<PathBuf>, Diagnostic> {
    let mut files = Vec::new();
    for input in inputs {
        if input.is_dir() {
            let entries = std::fs::read_dir(input)
                .map_err(|e| Diagnostic::whole_file(input, format!("cannot read folder: {e}")))?;
            let mut found: Vec<PathBuf> = entries
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.extension().is_some_and(|x| x == "toml"))
                .collect();
            found.sort();
            files.extend(found);
        } else if input.exists() {
            files.push(input.clone());
        } else {
            return Err(Diagnostic::whole_file(input, "no such file or folder"));
        }
    }
    Ok(files)
}

/// Renders one diagram in every requested format; returns each file written, with a note
/// for the user when its surfaces were drawn differently than asked.
fn render_file(
    file: &Path,
    args: &RenderArgs,
) -> Result<Vec<(PathBuf, Option<String>)>, Diagnostic> {
    let sheet = diagram::load_sheet(file)?;
    let list = sheet.display_list();
    let stem = file.file_stem().unwrap_or_default();
    let mut formats = args.format.clone();
    formats.dedup();
    let mut written = Vec::new();
    for format in formats {
        let mut note = None;
        let (extension, bytes) = match format {
            Format::Png => {
                let bytes = shadelab::backend::png::encode(&list, args.scale).ok_or_else(|| {
                    Diagnostic::whole_file(
                        file,
                        format!("the image at scale {} is too large to draw", args.scale),
                    )
                })?;
                ("png", bytes)
            }
            Format::Svg => {
                let svg = shadelab::backend::svg::encode_with_report(&list, &args.vector_options());
                if let Some(bytes) = svg.vector_bytes_over_limit {
                    note = Some(format!(
                        "surfaces as {} dpi images: as vectors it would be {:.1} MB; \
                         --surface vector keeps them",
                        args.dpi,
                        bytes as f64 / 1e6
                    ));
                }
                ("svg", svg.text.into_bytes())
            }
            Format::Pdf => (
                "pdf",
                shadelab::backend::pdf::encode(&list, &args.vector_options()),
            ),
        };
        let target = args.output.join(stem).with_extension(extension);
        write_atomically(&target, &bytes)
            .map_err(|e| Diagnostic::whole_file(&target, format!("cannot write: {e}")))?;
        written.push((target, note));
    }
    Ok(written)
}

/// Writes through a temporary file in the same folder and renames it into place, so an
/// interrupted run never leaves a half-written figure.
fn write_atomically(target: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let name = target.file_name().unwrap_or_default().to_string_lossy();
    let temporary = target.with_file_name(format!(".{name}.partial"));
    std::fs::write(&temporary, bytes)?;
    std::fs::rename(&temporary, target).inspect_err(|_| {
        let _ = std::fs::remove_file(&temporary);
    })
}
