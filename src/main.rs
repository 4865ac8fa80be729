//! The `shadelab` command: render diagram files to figures, list materials, run the app.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Parser, Subcommand};

use shadelab::backend::{AUTO_MAX_SVG_BYTES, SurfaceMode, VectorOptions};
use shadelab::diagram::{self, Diagnostic};
use shadelab::lighting::{Material, PRESETS};

/// `println!` for output a reader may stop reading (`shadelab bench … | head -3`): once
/// stdout is closed, later lines are dropped and the work goes on, so every file being
/// written is finished. Other failures to write (a full disk) are reported once on
/// stderr, and the process then exits non-zero ([`stdout_failed`]).
macro_rules! outln {
    ($($arg:tt)*) => {
        $crate::write_line(format_args!($($arg)*))
    };
}

/// Whether writing to stdout has failed: closed by its reader, or for any other reason.
static STDOUT_CLOSED: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);
/// Whether writing to stdout has failed for a reason other than a closed pipe.
static STDOUT_FAILED: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// Writes one line of [`outln!`] to stdout, unless writing to it has failed before.
fn write_line(line: std::fmt::Arguments) {
    use std::io::Write as _;
    use std::sync::atomic::Ordering;
    if STDOUT_CLOSED.load(Ordering::Relaxed) {
        return;
    }
    if let Err(e) = writeln!(std::io::stdout().lock(), "{line}")
        && !STDOUT_CLOSED.swap(true, Ordering::Relaxed)
        && e.kind() != std::io::ErrorKind::BrokenPipe
    {
        STDOUT_FAILED.store(true, Ordering::Relaxed);
        eprintln!("error: cannot write to stdout: {e}");
    }
}

/// Whether some output was lost to an error other than a closed pipe.
fn stdout_failed() -> bool {
    STDOUT_FAILED.load(std::sync::atomic::Ordering::Relaxed)
}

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
    /// Check diagram files (or folders of them) without rendering: errors and warnings,
    /// for the CI of course material.
    Check(CheckArgs),
    /// Print the material preset table.
    Materials,
    /// Render one diagram many times in-process and print the median and minimum time of
    /// each stage (parse+resolve, lower, rasterize, encode) and of the whole frame.
    Bench(BenchArgs),
    /// Open the interactive explainer app.
    #[cfg(feature = "app")]
    App(AppArgs),
}

#[cfg(feature = "app")]
#[derive(clap::Args)]
struct AppArgs {
    /// A diagram file to open (default: the document of the last session).
    diagram: Option<PathBuf>,
    /// Render a few frames, save a screenshot of the window to this PNG file and exit. The
    /// app starts as on a new machine: nothing of earlier sessions is read or kept.
    #[arg(long, value_name = "FILE")]
    screenshot: Option<PathBuf>,
    /// The window's size in points, e.g. `1100x750` (default: as the last session left it,
    /// else 1400x860).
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
    /// Fail (exit 1, write nothing) for a diagram with warnings.
    #[arg(long)]
    deny_warnings: bool,
    /// After rendering, keep running and render a diagram again whenever it or an OBJ file
    /// it loads changes.
    #[arg(long)]
    watch: bool,
    /// Diagrams rendered at once, each on a thread of its own (default: one per core).
    /// The files and messages are the same for every number.
    #[arg(short, long)]
    jobs: Option<usize>,
}

#[derive(clap::Args)]
struct CheckArgs {
    /// Diagram files or folders (default: `diagrams/`).
    paths: Vec<PathBuf>,
    /// Exit 1 when any diagram has warnings, not only for errors.
    #[arg(long)]
    deny_warnings: bool,
}

#[derive(clap::Args)]
struct BenchArgs {
    /// The diagram file (its first panel's sheet, as `render` draws it).
    file: PathBuf,
    /// Timed runs, after one warm-up run.
    #[arg(long, default_value_t = 20)]
    runs: usize,
    /// Threads that rasterize surfaces (default: one per core).
    #[arg(long)]
    threads: Option<usize>,
    /// What a frame ends with: pixels in memory (`raster`: the work of an OpenGL frame),
    /// or an encoded file's bytes in memory.
    #[arg(long, value_enum, default_value_t = BenchFormat::Raster)]
    format: BenchFormat,
    /// Pixels per canvas unit for `raster` and `png`.
    #[arg(long, default_value_t = 1.0)]
    scale: f32,
}

/// What a benchmarked frame produces.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
enum BenchFormat {
    /// RGBA pixels in memory, as `png` draws them, not encoded.
    Raster,
    /// A PNG file's bytes.
    Png,
    /// An SVG document (surfaces as `render` draws them by default).
    Svg,
    /// A PDF document.
    Pdf,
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
    heap::keep_freed_memory();
    let cli = Cli::parse();
    let code = match cli.command {
        Some(Command::Materials) => {
            print_materials();
            ExitCode::SUCCESS
        }
        Some(Command::Render(args)) => render(args),
        Some(Command::Check(args)) => check(args),
        Some(Command::Bench(args)) => bench::run(args),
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
    };
    if stdout_failed() {
        ExitCode::FAILURE
    } else {
        code
    }
}

fn print_materials() {
    outln!(
        "{:<15} {:<26} {:<26} {:<26} {:>9}",
        "name",
        "ambient (ka)",
        "diffuse (kd)",
        "specular (ks)",
        "shininess"
    );
    let triple = |v: glam::Vec3| format!("{:.6} {:.6} {:.6}", v.x, v.y, v.z);
    // `default` is what an object without `material` gets; files may name it too.
    let rows = std::iter::once(("default", Material::DEFAULT))
        .chain(PRESETS.iter().map(|p| (p.name, p.material)));
    for (name, m) in rows {
        outln!(
            "{:<15} {:<26} {:<26} {:<26} {:>9.3}",
            name,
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
    let mut blended_svgs = 0;
    let mut rendered = Vec::with_capacity(files.len());
    let jobs = args
        .jobs
        .unwrap_or_else(shadelab::backend::png::default_threads);
    render_all(&files, &args, jobs, |file, report| {
        report.print();
        failures += usize::from(!report.ok);
        blended_svgs += report.blended_svgs;
        rendered.push((file.to_owned(), report.objs));
    });
    if blended_svgs > 0 {
        let which = match blended_svgs {
            1 => "1 SVG draws".to_string(),
            n => format!("{n} SVGs draw"),
        };
        outln!(
            "note: {which} shaded surfaces with blend modes, which PowerPoint, Keynote and \
             LibreOffice drop: use the PDF there, or an SVG with --surface image"
        );
    }
    if args.watch {
        return watch::run(&inputs, rendered, &args);
    }
    if failures > 0 {
        eprintln!("error: {failures} of {} diagrams failed", files.len());
        ExitCode::FAILURE
    } else {
        ExitCode::SUCCESS
    }
}

/// Renders `files` on up to `jobs` threads at once and hands each one's report to `done`
/// in the order of `files`, as soon as it and all before it are finished. What is
/// written and printed does not depend on `jobs`.
///
/// The threads are a `rayon-core` pool: a diagram's surfaces are vectorized and turned
/// into images as jobs of the same pool, so a thread with no diagram left takes surfaces
/// of the ones still being rendered.
fn render_all(
    files: &[PathBuf],
    args: &RenderArgs,
    jobs: usize,
    mut done: impl FnMut(&Path, Report),
) {
    let jobs = jobs.clamp(1, files.len().max(1));
    // The cores are shared between the diagrams rendered at once.
    let threads = (shadelab::backend::png::default_threads() / jobs).max(1);
    let pool = (jobs > 1)
        .then(|| {
            rayon_core::ThreadPoolBuilder::new()
                .num_threads(jobs)
                .build()
                .ok()
        })
        .flatten();
    let Some(pool) = pool else {
        for file in files {
            done(file, render_report(file, args, threads));
        }
        return;
    };
    let next = std::sync::atomic::AtomicUsize::new(0);
    let (sender, reports) = std::sync::mpsc::channel();
    pool.in_place_scope(|scope| {
        // One task per thread, each taking the next diagram, rather than one per diagram:
        // a thread waiting for a diagram's surfaces then takes only surfaces, never a
        // whole diagram that would hold the one it waits for.
        for _ in 0..jobs {
            let (next, sender) = (&next, sender.clone());
            scope.spawn(move |_| {
                loop {
                    let index = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                    let Some(file) = files.get(index) else { break };
                    if sender
                        .send((index, render_report(file, args, threads)))
                        .is_err()
                    {
                        break;
                    }
                }
            });
        }
        drop(sender);
        let mut waiting = std::collections::BTreeMap::new();
        let mut printed = 0;
        for (index, report) in reports {
            waiting.insert(index, report);
            while let Some(report) = waiting.remove(&printed) {
                done(&files[printed], report);
                printed += 1;
            }
        }
    });
}

/// What rendering one diagram did, to be printed in the order of the diagrams.
struct Report {
    /// Lines for stdout (`false`) and stderr (`true`), in the order they are printed.
    lines: Vec<(bool, String)>,
    /// Whether every format was written.
    ok: bool,
    /// The OBJ files the diagram read (also when it failed).
    objs: Vec<PathBuf>,
    /// How many of its SVGs rely on blend modes.
    blended_svgs: usize,
}

impl Report {
    fn print(&self) {
        for (error, line) in &self.lines {
            if *error {
                eprintln!("{line}");
            } else {
                outln!("{line}");
            }
        }
    }
}

/// Renders one diagram, rasterizing on `threads` threads: what it wrote, its warnings and
/// errors.
fn render_report(file: &Path, args: &RenderArgs, threads: usize) -> Report {
    let files = RecordingDisk::default();
    let mut report = Report {
        lines: Vec::new(),
        ok: false,
        objs: Vec::new(),
        blended_svgs: 0,
    };
    match render_file(file, args, threads, &files, &mut report) {
        Ok(written) => {
            for (path, note) in written {
                report.lines.push((
                    false,
                    match note {
                        Some(note) => format!("wrote {} ({note})", path.display()),
                        None => format!("wrote {}", path.display()),
                    },
                ));
            }
            report.ok = true;
        }
        Err(e) => report.lines.push((true, format!("{e}\n"))),
    }
    report.objs = files.read.into_inner();
    report
}

/// Reads OBJ files from disk and remembers which (for `--watch`).
#[derive(Default)]
struct RecordingDisk {
    read: std::cell::RefCell<Vec<PathBuf>>,
}

impl diagram::FileSource for RecordingDisk {
    fn read(&self, path: &Path) -> Result<String, String> {
        self.read.borrow_mut().push(path.to_owned());
        diagram::Disk.read(path)
    }

    fn file_names(&self, folder: &Path) -> Vec<String> {
        diagram::Disk.file_names(folder)
    }
}

fn check(args: CheckArgs) -> ExitCode {
    let inputs = if args.paths.is_empty() {
        vec![PathBuf::from("diagrams")]
    } else {
        args.paths
    };
    let files = match collect_diagrams(&inputs) {
        Ok(files) => files,
        Err(e) => {
            eprintln!("{e}");
            return ExitCode::FAILURE;
        }
    };
    let (mut errors, mut warnings) = (0, 0);
    for file in &files {
        match diagram::load_checked(file, &diagram::Disk) {
            Ok(checked) => {
                for w in &checked.warnings {
                    eprintln!("{w}\n");
                }
                warnings += checked.warnings.len();
            }
            Err(e) => {
                eprintln!("{e}\n");
                errors += 1;
            }
        }
    }
    let plural =
        |n: usize, one: &str, many: &str| format!("{n} {}", if n == 1 { one } else { many });
    outln!(
        "checked {}: {}, {}",
        plural(files.len(), "diagram", "diagrams"),
        plural(errors, "error", "errors"),
        plural(warnings, "warning", "warnings")
    );
    if errors > 0 || (args.deny_warnings && warnings > 0) {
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
/// for the user when its surfaces were drawn differently than asked, and adds the
/// diagram's warnings and SVGs that rely on blend modes to `report`.
fn render_file(
    file: &Path,
    args: &RenderArgs,
    threads: usize,
    files: &dyn diagram::FileSource,
    report: &mut Report,
) -> Result<Vec<(PathBuf, Option<String>)>, Diagnostic> {
    let checked = diagram::load_checked(file, files)?;
    for w in &checked.warnings {
        report.lines.push((true, format!("{w}\n")));
    }
    if args.deny_warnings && !checked.warnings.is_empty() {
        return Err(Diagnostic::whole_file(
            file,
            format!(
                "{} with --deny-warnings: nothing written",
                if checked.warnings.len() == 1 {
                    "1 warning".to_owned()
                } else {
                    format!("{} warnings", checked.warnings.len())
                }
            ),
        ));
    }
    let list = checked.display_list();
    let stem = file.file_stem().unwrap_or_default();
    let mut formats = args.format.clone();
    formats.dedup();
    let vector_options = args.vector_options();
    // The SVG and the PDF vectorize each surface once between them. A PDF draws every
    // surface as vectors, so they are all vectorized first, several at once.
    let figure = shadelab::backend::vector::VectorFigure::new(&list, &vector_options);
    if formats.contains(&Format::Pdf) {
        figure.vectorize_all();
    }
    let mut written = Vec::new();
    for format in formats {
        let mut note = None;
        let (extension, bytes) = match format {
            Format::Png => {
                let bytes = shadelab::backend::png::render_with_threads(&list, args.scale, threads)
                    .and_then(|pixmap| shadelab::backend::png::encode_pixmap(&pixmap))
                    .ok_or_else(|| {
                        let [w, h] =
                            [list.size.x, list.size.y].map(|side| (side * args.scale).round());
                        Diagnostic::whole_file(
                            file,
                            format!(
                                "at --scale {} the image would be {w} × {h} pixels; each side must \
                             be 1 to {} pixels, and the whole at most {} pixels",
                                args.scale,
                                shadelab::backend::png::MAX_SIDE,
                                shadelab::backend::png::MAX_PIXELS
                            ),
                        )
                    })?;
                ("png", bytes)
            }
            Format::Svg => {
                let svg = shadelab::backend::svg::encode_figure(&figure);
                if svg.vector_over_limit {
                    note = Some(format!(
                        "surfaces as {} dpi images: as vectors it would be over {:.1} MB; \
                         --surface vector keeps them",
                        args.dpi,
                        AUTO_MAX_SVG_BYTES as f64 / 1e6
                    ));
                }
                report.blended_svgs += svg.blend_modes as usize;
                ("svg", svg.text.into_bytes())
            }
            Format::Pdf => ("pdf", shadelab::backend::pdf::encode_figure(&figure)),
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

/// The one `unsafe` of the package, outside the library (which forbids it).
mod heap {
    /// Asks glibc to keep freed memory for the next frame instead of handing it back to
    /// the kernel. By default, blocks above a dynamic threshold are mapped afresh and the
    /// heap's free top is trimmed, so each frame's vectors (a mesh, its projection, the
    /// outline's tables) were page-faulted and zeroed again: a 200 k-triangle frame took
    /// about 3,500 page faults and spent a fifth of its time in the kernel. With blocks up
    /// to 32 MiB from the heap and up to 256 MiB of free heap kept, it takes none after the
    /// first (`perf stat -e page-faults shadelab bench …`; BENCHMARKS.md).
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    pub fn keep_freed_memory() {
        // SAFETY: `mallopt` only sets two of the allocator's parameters; it is called
        // before any other thread exists.
        #[allow(unsafe_code)]
        unsafe {
            libc::mallopt(libc::M_MMAP_THRESHOLD, 32 << 20);
            libc::mallopt(libc::M_TRIM_THRESHOLD, 256 << 20);
        }
    }

    /// Other allocators keep freed memory on their own.
    #[cfg(not(all(target_os = "linux", target_env = "gnu")))]
    pub fn keep_freed_memory() {}
}

/// `render --watch`: renders a diagram again when it or an OBJ file it loads changes.
mod watch {
    use std::collections::BTreeSet;
    use std::io::Write as _;
    use std::path::{Path, PathBuf};
    use std::process::ExitCode;
    use std::sync::mpsc;
    use std::time::Duration;

    use notify::{EventKind, RecursiveMode, Watcher as _};

    use super::{RenderArgs, collect_diagrams, render_report};

    /// How long to wait for further events after one: one save by an editor is often
    /// several (write, rename, metadata), and they are rendered once.
    const SETTLE: Duration = Duration::from_millis(200);

    /// Watches the folders holding the diagrams and their OBJ files (editors replace a
    /// file by renaming a new one over it, which a watch on the file itself would miss).
    /// `rendered` holds each diagram with the OBJ files it read. Runs until interrupted.
    pub fn run(
        inputs: &[PathBuf],
        rendered: Vec<(PathBuf, Vec<PathBuf>)>,
        args: &RenderArgs,
    ) -> ExitCode {
        let (sender, events) = mpsc::channel();
        let mut watcher = match notify::recommended_watcher(sender) {
            Ok(w) => w,
            Err(e) => {
                eprintln!("error: cannot watch files: {e}");
                return ExitCode::FAILURE;
            }
        };
        let absolute = |p: &Path| std::path::absolute(p).unwrap_or_else(|_| p.to_owned());
        let mut diagrams: Vec<(PathBuf, Vec<PathBuf>)> = rendered
            .into_iter()
            .map(|(d, objs)| (d, objs.iter().map(|o| absolute(o)).collect()))
            .collect();
        let mut watched: BTreeSet<PathBuf> = BTreeSet::new();
        loop {
            let mut folders: BTreeSet<PathBuf> = inputs
                .iter()
                .filter(|i| i.is_dir())
                .map(|i| absolute(i))
                .collect();
            for (diagram, objs) in &diagrams {
                for file in std::iter::once(&absolute(diagram)).chain(objs) {
                    if let Some(parent) = file.parent() {
                        folders.insert(parent.to_owned());
                    }
                }
            }
            for folder in folders.difference(&watched.clone()) {
                match watcher.watch(folder, RecursiveMode::NonRecursive) {
                    Ok(()) => {
                        watched.insert(folder.clone());
                    }
                    Err(e) => eprintln!("warning: cannot watch `{}`: {e}", folder.display()),
                }
            }
            let files: usize = diagrams.iter().map(|(_, objs)| 1 + objs.len()).sum();
            outln!(
                "watching {files} file{}; save one to render again (Ctrl-C stops)",
                if files == 1 { "" } else { "s" }
            );
            let _ = std::io::stdout().flush();
            let mut changed = BTreeSet::new();
            let mut collect = |event: notify::Result<notify::Event>| {
                if let Ok(event) = event
                    && matches!(
                        event.kind,
                        EventKind::Create(_) | EventKind::Modify(_) | EventKind::Remove(_)
                    )
                {
                    changed.extend(event.paths);
                }
            };
            match events.recv() {
                Ok(event) => collect(event),
                Err(_) => return ExitCode::FAILURE,
            }
            while let Ok(event) = events.recv_timeout(SETTLE) {
                collect(event);
            }
            let current = match collect_diagrams(inputs) {
                Ok(files) => files,
                Err(e) => {
                    eprintln!("{e}");
                    continue;
                }
            };
            let mut next = Vec::with_capacity(current.len());
            for file in current {
                let known = diagrams.iter().find(|(d, _)| *d == file);
                let affected = match known {
                    None => true,
                    Some((d, objs)) => {
                        changed.contains(&absolute(d)) || objs.iter().any(|o| changed.contains(o))
                    }
                };
                if affected {
                    let report =
                        render_report(&file, args, shadelab::backend::png::default_threads());
                    report.print();
                    next.push((file, report.objs.iter().map(|o| absolute(o)).collect()));
                } else if let Some(known) = known {
                    next.push(known.clone());
                }
            }
            diagrams = next;
        }
    }
}

/// `shadelab bench`: one diagram rendered again and again in-process, timed per stage.
mod bench {
    use std::cell::RefCell;
    use std::collections::HashMap;
    use std::path::{Path, PathBuf};
    use std::process::ExitCode;
    use std::time::Instant;

    use shadelab::backend::VectorOptions;
    use shadelab::diagram::{self, Diagnostic, FileSource};
    use shadelab::display::{DisplayList, Shape};

    use super::{BenchArgs, BenchFormat};

    /// OBJ files read from disk once and kept, so that runs time no file I/O.
    #[derive(Default)]
    struct Cached {
        files: RefCell<HashMap<PathBuf, Result<String, String>>>,
    }

    impl FileSource for Cached {
        fn read(&self, path: &Path) -> Result<String, String> {
            self.files
                .borrow_mut()
                .entry(path.to_owned())
                .or_insert_with(|| diagram::Disk.read(path))
                .clone()
        }

        fn file_names(&self, folder: &Path) -> Vec<String> {
            diagram::Disk.file_names(folder)
        }
    }

    /// The stages of a frame, in order.
    const STAGES: [&str; 4] = ["parse+resolve", "lower", "rasterize", "encode"];

    /// The time of each stage of one frame, in milliseconds, and what the frame made.
    struct Frame {
        stages: [Option<f64>; 4],
        list: DisplayList,
        bytes: usize,
    }

    pub fn run(args: BenchArgs) -> ExitCode {
        match bench(&args) {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => {
                eprintln!("{e}");
                ExitCode::FAILURE
            }
        }
    }

    fn bench(args: &BenchArgs) -> Result<(), Diagnostic> {
        let file = &args.file;
        if args.runs == 0 {
            return Err(Diagnostic::whole_file(file, "--runs must be at least 1"));
        }
        if !(args.scale.is_finite() && args.scale > 0.0 && args.scale <= 8.0) {
            return Err(Diagnostic::whole_file(
                file,
                format!(
                    "--scale must be more than 0 and at most 8 (got {})",
                    args.scale
                ),
            ));
        }
        let threads = match args.threads {
            Some(0) => return Err(Diagnostic::whole_file(file, "--threads must be at least 1")),
            Some(n) => n,
            None => shadelab::backend::png::default_threads(),
        };
        let source = diagram::read(file)?;
        let files = Cached::default();
        // The warm-up run also reports errors in the diagram before anything is timed.
        // One renderer for every run, as the app keeps one: buffers are reused.
        let mut renderer = shadelab::backend::png::Renderer::new();
        let first = frame(args, threads, &source, &files, &mut renderer)?;
        let mut frames = Vec::with_capacity(args.runs);
        for _ in 0..args.runs {
            frames.push(frame(args, threads, &source, &files, &mut renderer)?.stages);
        }
        let surfaces: Vec<_> = first
            .list
            .shapes
            .iter()
            .filter_map(|s| match s {
                Shape::Surface(surface) => Some(surface.triangles.len()),
                _ => None,
            })
            .collect();
        outln!(
            "{}: {} × {} canvas at scale {}, {} surface{} with {} triangles, {}",
            file.display(),
            first.list.size.x,
            first.list.size.y,
            args.scale,
            surfaces.len(),
            if surfaces.len() == 1 { "" } else { "s" },
            surfaces.iter().sum::<usize>(),
            match args.format {
                BenchFormat::Raster => format!("{} bytes of pixels", first.bytes),
                _ => format!("{} bytes of {:?}", first.bytes, args.format).to_lowercase(),
            }
        );
        outln!("{:<15} {:>10} {:>10}", "stage (ms)", "median", "min");
        for (k, name) in STAGES.iter().enumerate() {
            let mut times: Vec<f64> = frames.iter().filter_map(|f| f[k]).collect();
            if times.is_empty() {
                continue;
            }
            let (median, min) = median_and_min(&mut times);
            outln!("{name:<15} {median:>10.3} {min:>10.3}");
        }
        let mut totals: Vec<f64> = frames.iter().map(|f| f.iter().flatten().sum()).collect();
        let (median, min) = median_and_min(&mut totals);
        outln!("{:<15} {median:>10.3} {min:>10.3}", "frame");
        outln!(
            "total: {median:.3} ms per frame ({} runs, {threads} threads)",
            args.runs
        );
        Ok(())
    }

    /// The median (the mean of the middle two for an even count) and the minimum.
    fn median_and_min(times: &mut [f64]) -> (f64, f64) {
        times.sort_by(f64::total_cmp);
        let n = times.len();
        let median = if n % 2 == 1 {
            times[n / 2]
        } else {
            (times[n / 2 - 1] + times[n / 2]) / 2.0
        };
        (median, times[0])
    }

    /// One frame from the diagram's text.
    fn frame(
        args: &BenchArgs,
        threads: usize,
        source: &str,
        files: &Cached,
        renderer: &mut shadelab::backend::png::Renderer,
    ) -> Result<Frame, Diagnostic> {
        let file = &args.file;
        let mut stages = [None; 4];
        let mut clock = Instant::now();
        let mut lap = |stage: usize, clock: &mut Instant| {
            let now = Instant::now();
            let time = stages[stage].unwrap_or(0.0) + (now - *clock).as_secs_f64() * 1e3;
            stages[stage] = Some(time);
            *clock = now;
        };
        let document = diagram::parse(source, file)?;
        let sheet = diagram::resolve_sheet(&document, source, file, files)?;
        lap(0, &mut clock);
        // Lowering and drawing run on the renderer's threads, as the app's do: handing the
        // work to them counts as lowering, handing the result back as the last stage.
        let (list, bytes) = shadelab::backend::png::run_frame(threads, || {
            let (list, _) = sheet.lower_with(&shadelab::backend::png::Threads(threads));
            lap(1, &mut clock);
            let too_large = || {
                Diagnostic::whole_file(
                    file,
                    format!("at --scale {} the image is empty or too large", args.scale),
                )
            };
            let bytes = match args.format {
                BenchFormat::Raster | BenchFormat::Png => {
                    let pixmap = renderer
                        .draw(&list, args.scale, threads)
                        .ok_or_else(too_large)?;
                    lap(2, &mut clock);
                    if args.format == BenchFormat::Png {
                        let png = shadelab::backend::png::encode_pixmap(pixmap)
                            .ok_or_else(|| Diagnostic::whole_file(file, "cannot encode PNG"))?;
                        lap(3, &mut clock);
                        png.len()
                    } else {
                        pixmap.data().len()
                    }
                }
                BenchFormat::Svg => {
                    let svg = shadelab::backend::svg::encode(&list, &VectorOptions::default());
                    lap(3, &mut clock);
                    svg.len()
                }
                BenchFormat::Pdf => {
                    let pdf = shadelab::backend::pdf::encode(&list, &VectorOptions::default());
                    lap(3, &mut clock);
                    pdf.len()
                }
            };
            Ok::<_, Diagnostic>((list, bytes))
        })?;
        let last = if args.format == BenchFormat::Raster {
            2
        } else {
            3
        };
        lap(last, &mut clock);
        Ok(Frame {
            stages,
            list,
            bytes,
        })
    }
}
