//! The `shadelab` binary end to end: outputs, exit codes and diagnostics.

use std::path::{Path, PathBuf};
use std::process::Command;

fn shadelab() -> Command {
    Command::new(env!("CARGO_BIN_EXE_shadelab"))
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("shadelab-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

const GOOD: &str = r##"
[canvas]
width = 64
height = 48
[[lights]]
type = "directional"
direction = [0, 0, -1]
[[objects]]
mesh = "cube"
transform = { rotate_deg = [30, 40, 0] }
"##;

fn files_in(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .map(|d| {
            d.filter_map(|e| e.ok())
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default();
    names.sort();
    names
}

#[test]
fn renders_a_diagram_and_says_what_it_wrote() {
    let dir = scratch("good");
    std::fs::write(dir.join("cube.toml"), GOOD).unwrap();
    let out = dir.join("out");
    let run = shadelab()
        .args(["render"])
        .arg(dir.join("cube.toml"))
        .arg("-o")
        .arg(&out)
        .arg("--scale")
        .arg("2")
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    assert!(String::from_utf8_lossy(&run.stdout).contains("cube.png"));
    let png = tiny_skia::Pixmap::load_png(out.join("cube.png")).expect("a PNG");
    assert_eq!(
        (png.width(), png.height()),
        (128, 96),
        "--scale 2 doubles the pixels"
    );
    assert_eq!(
        files_in(&out),
        ["cube.pdf", "cube.png", "cube.svg"],
        "all three formats by default"
    );
    let svg = std::fs::read_to_string(out.join("cube.svg")).unwrap();
    assert!(svg.contains("<svg"), "an SVG document");
    assert!(
        std::fs::read(out.join("cube.pdf"))
            .unwrap()
            .starts_with(b"%PDF-")
    );
}

#[test]
fn format_picks_the_outputs() {
    let dir = scratch("formats");
    std::fs::write(dir.join("cube.toml"), GOOD).unwrap();
    let out = dir.join("out");
    let run = shadelab()
        .arg("render")
        .arg(dir.join("cube.toml"))
        .args(["--format", "svg"])
        .arg("-o")
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    assert_eq!(files_in(&out), ["cube.svg"]);
    let run = shadelab()
        .arg("render")
        .arg(dir.join("cube.toml"))
        .args(["--format", "gif"])
        .output()
        .unwrap();
    assert_eq!(run.status.code(), Some(2), "clap rejects unknown formats");
}

#[test]
fn a_bad_diagram_exits_non_zero_names_the_position_and_writes_nothing() {
    let dir = scratch("bad");
    std::fs::write(
        dir.join("bad.toml"),
        GOOD.replace("width = 64", "width = -3"),
    )
    .unwrap();
    let out = dir.join("out");
    let run = shadelab()
        .arg("render")
        .arg(dir.join("bad.toml"))
        .arg("-o")
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(run.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(stderr.contains("bad.toml:3:9"), "{stderr}");
    assert!(
        stderr.contains("width = -3") && stderr.contains('^'),
        "{stderr}"
    );
    assert!(
        files_in(&out).is_empty(),
        "no output, not even a partial file: {:?}",
        files_in(&out)
    );
}

#[test]
fn one_bad_file_does_not_stop_the_others() {
    let dir = scratch("mixed");
    std::fs::write(dir.join("a.toml"), GOOD).unwrap();
    std::fs::write(dir.join("b.toml"), "[canvas\n").unwrap();
    std::fs::write(dir.join("c.toml"), [0xff, 0xfe, 0x00, 0x41]).unwrap();
    let out = dir.join("out");
    let run = shadelab()
        .arg("render")
        .arg(&dir)
        .arg("-o")
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(run.status.code(), Some(1));
    assert_eq!(files_in(&out), ["a.pdf", "a.png", "a.svg"]);
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(
        stderr.contains("b.toml:1:") && stderr.contains("c.toml"),
        "{stderr}"
    );
    assert!(stderr.contains("2 of 3 diagrams failed"), "{stderr}");
}

#[test]
fn rejects_absurd_scales_and_missing_inputs() {
    let run = shadelab()
        .args(["render", "--scale", "NaN", "diagrams"])
        .output()
        .unwrap();
    assert_eq!(run.status.code(), Some(1));
    let run = shadelab()
        .args(["render", "no/such/file.toml"])
        .output()
        .unwrap();
    assert_eq!(run.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&run.stderr).contains("no/such/file.toml"));
}

#[test]
fn materials_prints_the_preset_table() {
    let run = shadelab().arg("materials").output().unwrap();
    assert!(run.status.success());
    let text = String::from_utf8_lossy(&run.stdout);
    let gold = text
        .lines()
        .find(|l| l.starts_with("gold"))
        .expect("a gold row");
    assert!(
        gold.contains("0.247250 0.199500 0.074500") && gold.contains("51.200"),
        "{gold}"
    );
    assert_eq!(text.lines().count(), 26, "header, default and 24 presets");
    assert!(
        text.lines().nth(1).unwrap().starts_with("default "),
        "{text}"
    );
}

/// Every preset an error message offers is in `shadelab materials`.
#[test]
fn the_presets_an_error_offers_are_the_materials_table() {
    let dir = scratch("presets");
    let file = dir.join("bad.toml");
    std::fs::write(&file, format!("{GOOD}material = \"unobtainium\"\n")).unwrap();
    let run = shadelab().arg("check").arg(&file).output().unwrap();
    let stderr = String::from_utf8_lossy(&run.stderr);
    let offered = stderr
        .split("lists the presets: ")
        .nth(1)
        .unwrap_or_else(|| panic!("{stderr}"))
        .lines()
        .next()
        .unwrap();
    let table = shadelab().arg("materials").output().unwrap();
    let names: Vec<String> = String::from_utf8_lossy(&table.stdout)
        .lines()
        .skip(1)
        .map(|l| l.split_whitespace().next().unwrap().to_owned())
        .collect();
    let offered: Vec<&str> = offered.split(", ").collect();
    assert_eq!(offered, names);
}

const WARNS: &str = r##"
[canvas]
width = 64
height = 48
[[lights]]
type = "directional"
direction = [0, 0, -1]
[[objects]]
mesh = "cube"
[[probes]]
at = [2, 2]
"##;

#[test]
fn check_validates_without_rendering_and_counts_problems() {
    let dir = scratch("check");
    std::fs::write(dir.join("a.toml"), GOOD).unwrap();
    std::fs::write(dir.join("b.toml"), GOOD.replace("\"cube\"", "\"cubee\"")).unwrap();
    std::fs::write(dir.join("c.toml"), WARNS).unwrap();
    let run = shadelab().arg("check").arg(&dir).output().unwrap();
    assert_eq!(run.status.code(), Some(1), "an error fails the check");
    let stdout = String::from_utf8_lossy(&run.stdout);
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(
        stdout.contains("checked 3 diagrams: 1 error, 1 warning"),
        "{stdout}"
    );
    assert!(
        stderr.contains("b.toml:9:8") && stderr.contains("did you mean `cube`?"),
        "{stderr}"
    );
    assert!(
        stderr.contains("warning: probes.0.at") && stderr.contains("c.toml:11:6"),
        "{stderr}"
    );
    assert_eq!(
        files_in(&dir),
        ["a.toml", "b.toml", "c.toml"],
        "writes nothing"
    );
    let run = shadelab()
        .arg("check")
        .arg(dir.join("c.toml"))
        .output()
        .unwrap();
    assert_eq!(run.status.code(), Some(0), "warnings alone pass");
    let run = shadelab()
        .args(["check", "--deny-warnings"])
        .arg(dir.join("c.toml"))
        .output()
        .unwrap();
    assert_eq!(run.status.code(), Some(1), "unless denied");
}

#[test]
fn render_prints_warnings_and_deny_warnings_fails_without_writing() {
    let dir = scratch("deny");
    std::fs::write(dir.join("w.toml"), WARNS).unwrap();
    let out = dir.join("out");
    let run = shadelab()
        .arg("render")
        .arg(dir.join("w.toml"))
        .arg("-o")
        .arg(&out)
        .output()
        .unwrap();
    assert!(run.status.success());
    assert!(String::from_utf8_lossy(&run.stderr).contains("warning: probes.0.at"));
    assert_eq!(files_in(&out).len(), 3);
    let out = dir.join("denied");
    let run = shadelab()
        .args(["render", "--deny-warnings"])
        .arg(dir.join("w.toml"))
        .arg("-o")
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(run.status.code(), Some(1));
    assert!(files_in(&out).is_empty(), "{:?}", files_in(&out));
}

/// Lines a child prints, read on a thread; waiting is bounded only as a guard against a
/// hang, never as a measure of speed.
struct Lines(std::sync::mpsc::Receiver<String>);

impl Lines {
    fn of(child: &mut std::process::Child) -> Self {
        use std::io::BufRead as _;
        let stdout = child.stdout.take().unwrap();
        let (send, receive) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            for line in std::io::BufReader::new(stdout).lines() {
                let Ok(line) = line else { break };
                if send.send(line).is_err() {
                    break;
                }
            }
        });
        Self(receive)
    }

    /// Waits for a line starting with `prefix`, returning every line seen.
    fn until(&self, prefix: &str) -> Vec<String> {
        let mut seen = Vec::new();
        loop {
            match self.0.recv_timeout(std::time::Duration::from_secs(120)) {
                Ok(line) => {
                    let done = line.starts_with(prefix);
                    seen.push(line);
                    if done {
                        return seen;
                    }
                }
                Err(e) => panic!("no `{prefix}` line ({e}); saw {seen:?}"),
            }
        }
    }
}

/// Replaces a file the way editors save: a new file renamed over the old one.
fn save(path: &Path, text: &str) {
    let temporary = path.with_extension("saving");
    std::fs::write(&temporary, text).unwrap();
    std::fs::rename(&temporary, path).unwrap();
}

#[test]
fn watch_renders_again_when_the_diagram_or_its_obj_changes() {
    let dir = scratch("watch");
    let triangle = |z: f32| format!("v -1 -1 {z}\nv 1 -1 {z}\nv 0 1 {z}\nf 1 2 3\n");
    save(&dir.join("shape.obj"), &triangle(0.0));
    let diagram = GOOD.replace("\"cube\"", "{ obj = \"shape.obj\" }");
    save(&dir.join("w.toml"), &diagram);
    let out = dir.join("out");
    let mut child = shadelab()
        .args(["render", "--watch", "--format", "svg"])
        .arg(dir.join("w.toml"))
        .arg("-o")
        .arg(&out)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let lines = Lines::of(&mut child);
    let svg = || std::fs::read_to_string(out.join("w.svg")).unwrap_or_default();
    let first = lines.until("watching");
    assert!(first.iter().any(|l| l.starts_with("wrote")), "{first:?}");
    assert!(
        svg().contains("width=\"64\""),
        "{}",
        &svg()[..200.min(svg().len())]
    );
    // The diagram changes: wait until a render shows it.
    save(
        &dir.join("w.toml"),
        &diagram.replace("width = 64", "width = 80"),
    );
    while !svg().contains("width=\"80\"") {
        lines.until("wrote");
    }
    // The OBJ changes: the triangle moves, and the figure is drawn again.
    let before = svg();
    save(&dir.join("shape.obj"), &triangle(1.5));
    while svg() == before {
        lines.until("wrote");
    }
    child.kill().unwrap();
    child.wait().unwrap();
}

/// By default an SVG whose vector form would pass 2 MB gets image surfaces, and the CLI
/// says so; `--surface vector` keeps the vectors.
#[test]
fn large_svgs_get_image_surfaces_unless_asked_for_vectors() {
    let dir = scratch("auto");
    let diagram = Path::new(env!("CARGO_MANIFEST_DIR")).join("diagrams/multiple-lights.toml");
    let render = |surface: Option<&str>, out: &Path| {
        let mut command = shadelab();
        command
            .arg("render")
            .arg(&diagram)
            .args(["--format", "svg", "-o"])
            .arg(out);
        if let Some(surface) = surface {
            command.args(["--surface", surface]);
        }
        let run = command.output().unwrap();
        assert!(
            run.status.success(),
            "{}",
            String::from_utf8_lossy(&run.stderr)
        );
        let svg = std::fs::read_to_string(out.join("multiple-lights.svg")).unwrap();
        (String::from_utf8_lossy(&run.stdout).into_owned(), svg)
    };
    let (said, svg) = render(None, &dir.join("auto"));
    assert!(
        said.contains("surfaces as 288 dpi images") && said.contains("--surface vector"),
        "{said}"
    );
    assert!(svg.contains("data:image/png;base64,") && svg.len() < 2_000_000);
    let (said, svg) = render(Some("vector"), &dir.join("vector"));
    assert!(!said.contains("images"), "{said}");
    assert!(!svg.contains("<image") && svg.len() > 2_000_000);
}

/// An SVG whose shaded surfaces rely on blend modes comes with a note naming the tools
/// that drop them and what to use there; flat faces and `--surface image` need none.
#[test]
fn svgs_that_rely_on_blend_modes_come_with_a_note() {
    let dir = scratch("blend");
    let render = |name: &str, shading: &str, extra: &[&str]| {
        let diagram = dir.join(format!("{name}.toml"));
        std::fs::write(
            &diagram,
            GOOD.replace(
                "mesh = \"cube\"",
                &format!(
                    "mesh = {{ sphere = {{ stacks = 6, slices = 12 }} }}\nshading = \"{shading}\""
                ),
            ),
        )
        .unwrap();
        let run = shadelab()
            .arg("render")
            .arg(&diagram)
            .args(["--format", "svg", "-o"])
            .arg(dir.join("out"))
            .args(extra)
            .output()
            .unwrap();
        assert!(
            run.status.success(),
            "{}",
            String::from_utf8_lossy(&run.stderr)
        );
        String::from_utf8_lossy(&run.stdout).into_owned()
    };
    let said = render("gouraud", "gouraud", &[]);
    assert!(
        said.contains("1 SVG draws shaded surfaces with blend modes")
            && said.contains("PowerPoint, Keynote and LibreOffice")
            && said.contains("--surface image"),
        "{said}"
    );
    assert!(
        !said.contains("blend modes") || said.lines().count() == 2,
        "{said}"
    );
    let said = render("image", "gouraud", &["--surface", "image"]);
    assert!(!said.contains("blend modes"), "{said}");
    let said = render("flat", "flat", &[]);
    assert!(!said.contains("blend modes"), "{said}");
}

#[test]
fn bench_times_each_stage_and_ends_with_the_total() {
    let dir = scratch("bench");
    let diagram = dir.join("cube.toml");
    std::fs::write(&diagram, GOOD).unwrap();
    for (format, stages) in [
        ("raster", &["parse+resolve", "lower", "rasterize"][..]),
        ("png", &["parse+resolve", "lower", "rasterize", "encode"]),
        ("svg", &["parse+resolve", "lower", "encode"]),
        ("pdf", &["parse+resolve", "lower", "encode"]),
    ] {
        let run = shadelab()
            .args(["bench", "--runs", "3", "--threads", "2", "--format", format])
            .arg(&diagram)
            .output()
            .unwrap();
        let stdout = String::from_utf8_lossy(&run.stdout);
        assert!(
            run.status.success(),
            "{format}: {stdout}{}",
            String::from_utf8_lossy(&run.stderr)
        );
        let lines: Vec<&str> = stdout.lines().collect();
        // The median and minimum of each stage, in milliseconds.
        let row = |name: &str| -> Option<(f64, f64)> {
            let line = lines
                .iter()
                .find(|l| l.split_whitespace().next() == Some(name))?;
            let numbers: Vec<f64> = line
                .split_whitespace()
                .skip(1)
                .map(|v| v.parse().unwrap())
                .collect();
            Some((numbers[0], numbers[1]))
        };
        for stage in ["parse+resolve", "lower", "rasterize", "encode"] {
            assert_eq!(
                row(stage).is_some(),
                stages.contains(&stage),
                "{format}: {stage}\n{stdout}"
            );
            if let Some((median, min)) = row(stage) {
                assert!(min > 0.0 && min <= median, "{format}: {stage}\n{stdout}");
            }
        }
        let (frame_median, _) = row("frame").expect("a frame row");
        let last = lines.last().unwrap();
        let expected_tail = " ms per frame (3 runs, 2 threads)";
        let total = last
            .strip_prefix("total: ")
            .and_then(|rest| rest.strip_suffix(expected_tail))
            .unwrap_or_else(|| panic!("{format}: last line {last:?}"));
        let total: f64 = total.parse().unwrap();
        assert!((total - frame_median).abs() < 1e-3, "{format}\n{stdout}");
        // A frame is its stages: the median total is at least the largest stage median.
        let largest = stages.iter().map(|s| row(s).unwrap().0).fold(0.0, f64::max);
        assert!(total >= largest, "{format}\n{stdout}");
    }
    for bad in [&["--runs", "0"][..], &["--threads", "0"], &["--scale", "0"]] {
        let run = shadelab()
            .arg("bench")
            .args(bad)
            .arg(&diagram)
            .output()
            .unwrap();
        assert!(!run.status.success(), "{bad:?}");
        assert!(
            String::from_utf8_lossy(&run.stderr).contains("must be"),
            "{bad:?}"
        );
    }
    let broken = dir.join("broken.toml");
    std::fs::write(&broken, "[canvas]\nwidth = \"wide\"\n").unwrap();
    let run = shadelab().arg("bench").arg(&broken).output().unwrap();
    assert!(!run.status.success());
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(stderr.contains("broken.toml:2:"), "{stderr}");
}

/// `--jobs` renders diagrams side by side; the files, the messages and their order are
/// the same as one at a time, a failing diagram included.
#[test]
fn diagrams_rendered_at_once_write_and_say_the_same() {
    let dir = scratch("jobs");
    let inputs = dir.join("diagrams");
    std::fs::create_dir_all(&inputs).unwrap();
    for (i, shading) in ["flat", "gouraud", "phong", "phong", "gouraud"]
        .iter()
        .enumerate()
    {
        let diagram = GOOD
            .replace("[30, 40, 0]", &format!("[{}, 40, 0]", 20 * i))
            .replace(
                "mesh = \"cube\"",
                &format!(
                    "mesh = {{ sphere = {{ stacks = 8, slices = 12 }} }}\nshading = \"{shading}\""
                ),
            );
        std::fs::write(inputs.join(format!("d{i}.toml")), diagram).unwrap();
    }
    std::fs::write(
        inputs.join("d2-broken.toml"),
        "[canvas]\nwidth = \"wide\"\n",
    )
    .unwrap();
    let render = |jobs: &str| {
        let out = dir.join(format!("out-{jobs}"));
        let run = shadelab()
            .arg("render")
            .arg(&inputs)
            .arg("-o")
            .arg(&out)
            .args(["--jobs", jobs])
            .output()
            .unwrap();
        let said = |bytes: &[u8]| {
            String::from_utf8_lossy(bytes).replace(&out.display().to_string(), "OUT")
        };
        let files: Vec<(String, Vec<u8>)> = files_in(&out)
            .into_iter()
            .map(|name| {
                let bytes = std::fs::read(out.join(&name)).unwrap();
                (name, bytes)
            })
            .collect();
        (
            run.status.code(),
            said(&run.stdout),
            said(&run.stderr),
            files,
        )
    };
    let one = render("1");
    assert_eq!(one.0, Some(1), "the broken diagram fails the run");
    assert_eq!(
        one.3.len(),
        15,
        "{:?}",
        one.3.iter().map(|f| &f.0).collect::<Vec<_>>()
    );
    assert!(one.2.contains("d2-broken.toml"), "{}", one.2);
    assert_eq!(render("3"), one);
}

/// Runs `command` with the read end of its stdout closed before it writes its first line
/// (as `| head -0` would close it), and asserts that it succeeds without a panic.
fn with_stdout_closed(command: &mut Command) {
    let mut child = command
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let run = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.success(), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
}

#[test]
fn a_reader_that_stops_reading_ends_nothing_early() {
    let dir = scratch("closed-stdout");
    let inputs = dir.join("diagrams");
    std::fs::create_dir_all(&inputs).unwrap();
    for i in 0..3 {
        std::fs::write(inputs.join(format!("d{i}.toml")), GOOD).unwrap();
    }
    let out = dir.join("out");
    // With one job, output lost after the first diagram would show.
    with_stdout_closed(
        shadelab()
            .arg("render")
            .arg(&inputs)
            .arg("-o")
            .arg(&out)
            .args(["--jobs", "1"]),
    );
    assert_eq!(files_in(&out).len(), 9, "{:?}", files_in(&out));
    let png = std::fs::read(out.join("d2.png")).unwrap();
    assert_eq!(
        &png[png.len() - 8..png.len() - 4],
        b"IEND",
        "the last PNG is whole"
    );

    with_stdout_closed(
        shadelab()
            .arg("bench")
            .arg(inputs.join("d0.toml"))
            .args(["--runs", "2"]),
    );

    // Output lost for another reason fails the run.
    if Path::new("/dev/full").exists() {
        let run = shadelab()
            .arg("materials")
            .stdout(std::fs::File::create("/dev/full").unwrap())
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&run.stderr);
        assert_eq!(run.status.code(), Some(1), "{stderr}");
        assert!(stderr.contains("cannot write to stdout"), "{stderr}");
    }
}
