//! A real window: `shadelab app --screenshot FILE` under Xvfb opens the app, renders a few
//! frames, saves a screenshot and exits. At two window sizes the screenshot must contain
//! the default scene's figure exactly as `backend::png` draws it at the scale the view
//! shows it (up to egui's ±1 dithering; the light handle drawn over it is left out), where
//! the app says it drew it; and every bundled diagram must open and finish (also from a
//! folder without the repository's `diagrams/`: they are built in). Needs `Xvfb`
//! and Mesa's GL; without Xvfb the test says so and passes, except under CI (env `CI`
//! set), where it fails.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use shadelab::app::edit::default_diagram;
use shadelab::diagram::{Disk, resolve};

/// Kills the child (the app) it holds when dropped, by its own pid.
struct Reaped(Child);

impl Drop for Reaped {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

fn find_xvfb() -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .map(|dir| dir.join("Xvfb"))
        .find(|p| p.is_file())
}

/// A running Xvfb. Dropping it asks the server to stop (SIGTERM through `kill`) so that it
/// removes its lock file and socket, and kills it if it has not stopped within 5 s.
struct XServer(Child);

impl Drop for XServer {
    fn drop(&mut self) {
        let asked = Command::new("kill")
            .args(["-TERM", &self.0.id().to_string()])
            .stderr(Stdio::null())
            .status()
            .is_ok_and(|s| s.success());
        let start = Instant::now();
        while asked && start.elapsed() < Duration::from_secs(5) {
            if let Ok(Some(_)) = self.0.try_wait() {
                return;
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// Starts Xvfb on a display it chooses itself (`-displayfd`: it skips displays in use and
/// takes over the lock files of servers that died); returns it and the display name.
/// The server's own messages go to `log`, and are quoted when it does not start.
fn start_xvfb(xvfb: &Path, log: &Path) -> (XServer, String) {
    use std::io::BufRead;
    let mut server = XServer(
        Command::new(xvfb)
            .args([
                "-displayfd",
                "1",
                "-screen",
                "0",
                "1600x900x24",
                "-nolisten",
                "tcp",
            ])
            .stdout(Stdio::piped())
            .stderr(std::fs::File::create(log).unwrap())
            .spawn()
            .expect("Xvfb starts"),
    );
    let stdout = server.0.stdout.take().unwrap();
    let (sender, receiver) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let mut line = String::new();
        let _ = std::io::BufReader::new(stdout).read_line(&mut line);
        let _ = sender.send(line);
    });
    let number = receiver
        .recv_timeout(Duration::from_secs(30))
        .ok()
        .and_then(|line| line.trim().parse::<u32>().ok());
    match number {
        Some(number) => (server, format!(":{number}")),
        None => panic!(
            "Xvfb did not start: {}",
            std::fs::read_to_string(log).unwrap_or_default()
        ),
    }
}

/// One Xvfb and app at a time: on two cores, the two tests' apps would slow each other
/// towards their time limit.
static ONE_AT_A_TIME: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// A private XDG runtime folder and the environment the app runs in.
struct Session {
    dir: PathBuf,
    display: String,
    _xvfb: XServer,
    _turn: std::sync::MutexGuard<'static, ()>,
}

impl Session {
    /// Starts Xvfb, or `None` (skipped) when it is missing outside CI.
    fn start(name: &str) -> Option<Self> {
        let turn = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
        let Some(xvfb) = find_xvfb() else {
            let message = "Xvfb is not installed (apt-get install xvfb libgl1-mesa-dri \
                           libegl-mesa0 libxkbcommon-x11-0): the real-window test cannot run";
            if std::env::var_os("CI").is_some() {
                panic!("{message}");
            }
            eprintln!("SKIPPED: {message}");
            return None;
        };
        let dir = std::env::temp_dir().join(format!("shadelab-{name}-{}", std::process::id()));
        let runtime = dir.join("xdg");
        std::fs::create_dir_all(&runtime).unwrap();
        let (xvfb, display) = start_xvfb(&xvfb, &dir.join("xvfb.log"));
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            std::fs::set_permissions(&runtime, std::fs::Permissions::from_mode(0o700)).unwrap();
        }
        Some(Self {
            dir,
            display,
            _xvfb: xvfb,
            _turn: turn,
        })
    }

    /// Runs `shadelab app ARGS --screenshot FILE`; returns the screenshot and the app's
    /// report of where it drew the view (stderr).
    fn screenshot(&self, args: &[&str], name: &str) -> (tiny_skia::Pixmap, String, PathBuf) {
        self.screenshot_in(Path::new(env!("CARGO_MANIFEST_DIR")), args, name)
    }

    /// [`Self::screenshot`] with `folder` as the working folder.
    fn screenshot_in(
        &self,
        folder: &Path,
        args: &[&str],
        name: &str,
    ) -> (tiny_skia::Pixmap, String, PathBuf) {
        let shot = self.dir.join(format!("{name}.png"));
        let mut app = Reaped(
            Command::new(env!("CARGO_BIN_EXE_shadelab"))
                .arg("app")
                .args(args)
                .arg("--screenshot")
                .arg(&shot)
                .current_dir(folder)
                .env("DISPLAY", &self.display)
                .env("XDG_RUNTIME_DIR", self.dir.join("xdg"))
                .env("XDG_DATA_HOME", self.dir.join("data"))
                .env("HOME", &self.dir)
                .env_remove("WAYLAND_DISPLAY")
                .stderr(Stdio::piped())
                .spawn()
                .unwrap(),
        );
        let start = Instant::now();
        let status = loop {
            if let Some(status) = app.0.try_wait().unwrap() {
                break status;
            }
            assert!(
                start.elapsed() < Duration::from_secs(120),
                "shadelab app {args:?} did not exit within 120 s"
            );
            std::thread::sleep(Duration::from_millis(100));
        };
        let mut stderr = String::new();
        if let Some(mut pipe) = app.0.stderr.take() {
            use std::io::Read;
            let _ = pipe.read_to_string(&mut stderr);
        }
        assert!(
            status.success(),
            "shadelab app {args:?} --screenshot failed: {stderr}"
        );
        let png = std::fs::read(&shot).unwrap();
        (tiny_skia::Pixmap::decode_png(&png).unwrap(), stderr, shot)
    }
}

impl Drop for Session {
    fn drop(&mut self) {
        if !std::thread::panicking() {
            let _ = std::fs::remove_dir_all(&self.dir);
        }
    }
}

/// The app's report of image 0: position, size and scale.
fn reported_view(stderr: &str) -> ((u32, u32), (u32, u32), f32) {
    let line = stderr
        .lines()
        .find(|l| l.starts_with("shadelab: image 0 at"))
        .unwrap_or_else(|| panic!("no view report in: {stderr}"));
    let numbers: Vec<f32> = line
        .split(|c: char| !(c.is_ascii_digit() || c == '.'))
        .filter(|s| !s.is_empty() && *s != ".")
        .filter_map(|s| s.parse().ok())
        .collect();
    // image 0 at (x, y) px, w×h px, scale s
    let [_, x, y, w, h, scale] = numbers[..] else {
        panic!("cannot read {line}");
    };
    ((x as u32, y as u32), (w as u32, h as u32), scale)
}

#[test]
fn the_app_window_shows_the_scene_at_the_size_shown() {
    let Some(session) = Session::start("window") else {
        return;
    };
    // What eframe keeps of an earlier session that left the window at 700 × 500: neither
    // that size nor anything else of it may show in a screenshot, which writes nothing.
    let kept = session.dir.join("data").join("shadelab").join("app.ron");
    std::fs::create_dir_all(kept.parent().unwrap()).unwrap();
    let earlier = r#"{
    "window": "(normal_geometry:(outer_position_pixels:Some((x:0.0,y:0.0)),scale_factor:1.0,inner_size_points:(x:700.0,y:500.0)),fullscreen:false,maximized:false)",
}"#;
    std::fs::write(&kept, earlier).unwrap();
    for (size, name) in [("1400x860", "wide"), ("1100x750", "smaller")] {
        let (screen, stderr, shot) = session.screenshot(&["--size", size], name);
        let ((x, y), (w, h), scale) = reported_view(&stderr);
        let window_width: u32 = size.split('x').next().unwrap().parse().unwrap();
        assert_eq!(screen.width(), window_width, "{size}");
        assert!(
            w > window_width * 2 / 5,
            "{size}: the scene is the largest thing ({w} px)"
        );
        let figure = resolve(&default_diagram(), Path::new("."), &Disk).unwrap();
        let expected = shadelab::backend::png::render(&figure.display_list(), scale).unwrap();
        assert_eq!(
            (expected.width(), expected.height()),
            (w, h),
            "{size}: drawn 1:1"
        );
        // The light's handle and its name are drawn over the figure; leave that box out.
        let light = glam::DVec3::from(default_diagram().lights[1].position.unwrap()).as_vec3();
        let handle = figure.world_to_screen(light).expect("the light is in view") * scale;
        let overlay = |px: u32, py: u32| {
            let (dx, dy) = (px as f32 - handle.x, py as f32 - handle.y);
            (-36.0..=36.0).contains(&dx) && (-14.0..=34.0).contains(&dy)
        };
        let found = locate(&screen, &expected, overlay);
        assert_eq!(
            found,
            Some((x, y)),
            "{size}: the screenshot ({}) shows the figure where the app says",
            shot.display()
        );
    }
    assert_eq!(std::fs::read_to_string(&kept).unwrap(), earlier);
}

#[test]
fn every_bundled_diagram_opens_in_a_real_window() {
    let Some(session) = Session::start("diagrams") else {
        return;
    };
    let folder = Path::new(env!("CARGO_MANIFEST_DIR")).join("diagrams");
    let files: Vec<_> = shadelab::diagram::bundled::names()
        .map(|name| folder.join(format!("{name}.toml")))
        .collect();
    assert_eq!(files.len(), 34);
    for file in files {
        let name = file.file_stem().unwrap().to_string_lossy().into_owned();
        let (screen, stderr, _) = session.screenshot(&[&file.display().to_string()], &name);
        let (_, (w, h), _) = reported_view(&stderr);
        assert!(w > 300 && h > 100, "{name}: a {w}×{h} view");
        // Not a blank window: the view holds more than its background.
        let colours: std::collections::HashSet<[u8; 3]> = (0..screen.height())
            .step_by(7)
            .flat_map(|y| (0..screen.width()).step_by(7).map(move |x| (x, y)))
            .map(|(x, y)| rgb(&screen, x, y))
            .collect();
        assert!(colours.len() > 50, "{name}: {} colours", colours.len());
    }
    // Outside the repository the lecture diagrams and their models are built in.
    let elsewhere = session.dir.join("elsewhere");
    std::fs::create_dir_all(&elsewhere).unwrap();
    let (_, stderr, _) =
        session.screenshot_in(&elsewhere, &["diagrams/lit-obj-teapot.toml"], "elsewhere");
    let (_, (w, h), _) = reported_view(&stderr);
    assert!(w > 300 && h > 100, "built in: a {w}×{h} view");
}

fn rgb(p: &tiny_skia::Pixmap, x: u32, y: u32) -> [u8; 3] {
    let c = p.pixel(x, y).unwrap();
    [c.red(), c.green(), c.blue()]
}

fn close(a: [u8; 3], b: [u8; 3]) -> bool {
    a.iter().zip(b).all(|(&a, b)| a.abs_diff(b) <= 2)
}

/// Where `figure` appears in `screen` with every pixel outside `skip` within ±2 per
/// channel (egui dithers its output by up to one level), searching from a distinctive
/// pixel.
fn locate(
    screen: &tiny_skia::Pixmap,
    figure: &tiny_skia::Pixmap,
    skip: impl Fn(u32, u32) -> bool,
) -> Option<(u32, u32)> {
    let (fw, fh) = (figure.width(), figure.height());
    let (cx, cy) = (fw / 2, fh / 2);
    let key = rgb(figure, cx, cy);
    for sy in cy..screen.height().saturating_sub(fh - cy) {
        for sx in cx..screen.width().saturating_sub(fw - cx) {
            if !close(rgb(screen, sx, sy), key) {
                continue;
            }
            let (ox, oy) = (sx - cx, sy - cy);
            let matches = (0..fh).all(|y| {
                (0..fw).all(|x| skip(x, y) || close(rgb(screen, ox + x, oy + y), rgb(figure, x, y)))
            });
            if matches {
                return Some((ox, oy));
            }
        }
    }
    None
}
