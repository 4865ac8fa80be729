//! A real window: `shadelab app --screenshot FILE` under Xvfb opens the app, renders a few
//! frames, saves a screenshot and exits; the screenshot must contain the default scene's
//! figure exactly as `backend::png` draws it (up to egui's ±1 dithering; the light handle
//! drawn over it is left out), not a blank window. Needs `Xvfb` and Mesa's GL; without Xvfb the test says so and passes, except
//! under CI (env `CI` set), where it fails.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use shadelab::app::edit::default_diagram;
use shadelab::diagram::{Disk, resolve};

/// Kills the child (Xvfb or the app) it holds when dropped, by its own pid.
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

/// Starts Xvfb on a free display; returns it and the display name.
fn start_xvfb(xvfb: &Path) -> (Reaped, String) {
    for number in (90 + std::process::id() % 50)..200 {
        let socket = PathBuf::from(format!("/tmp/.X11-unix/X{number}"));
        let lock = PathBuf::from(format!("/tmp/.X{number}-lock"));
        if socket.exists() || lock.exists() {
            continue;
        }
        let mut child = Reaped(
            Command::new(xvfb)
                .args([
                    &format!(":{number}"),
                    "-screen",
                    "0",
                    "1600x900x24",
                    "-nolisten",
                    "tcp",
                ])
                .stdout(Stdio::null())
                .stderr(Stdio::null())
                .spawn()
                .expect("Xvfb starts"),
        );
        let start = Instant::now();
        while start.elapsed() < Duration::from_secs(10) {
            if socket.exists() {
                return (child, format!(":{number}"));
            }
            if let Ok(Some(_)) = child.0.try_wait() {
                break;
            }
            std::thread::sleep(Duration::from_millis(50));
        }
    }
    panic!("could not start Xvfb on any display from :90 to :199");
}

#[test]
fn the_app_window_shows_the_scene() {
    let Some(xvfb) = find_xvfb() else {
        let message = "Xvfb is not installed (apt-get install xvfb libgl1-mesa-dri libegl-mesa0 \
                       libxkbcommon-x11-0): the real-window smoke test cannot run";
        if std::env::var_os("CI").is_some() {
            panic!("{message}");
        }
        eprintln!("SKIPPED: {message}");
        return;
    };
    let (_xvfb, display) = start_xvfb(&xvfb);
    let dir = std::env::temp_dir().join(format!("shadelab-window-test-{}", std::process::id()));
    let runtime = dir.join("xdg");
    std::fs::create_dir_all(&runtime).unwrap();
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(&runtime, std::fs::Permissions::from_mode(0o700)).unwrap();
    }
    let shot = dir.join("window.png");
    let mut app = Reaped(
        Command::new(env!("CARGO_BIN_EXE_shadelab"))
            .arg("app")
            .arg("--screenshot")
            .arg(&shot)
            .env("DISPLAY", &display)
            .env("XDG_RUNTIME_DIR", &runtime)
            .env("HOME", &dir)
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
            "the app did not exit within 120 s"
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
        "shadelab app --screenshot failed: {stderr}"
    );

    let png = std::fs::read(&shot).unwrap();
    let screen = tiny_skia::Pixmap::decode_png(&png).unwrap();
    let figure = resolve(&default_diagram(), Path::new("."), &Disk).unwrap();
    let expected = shadelab::backend::png::render(&figure.display_list(), 1.0).unwrap();
    // The light's handle and its name are drawn over the figure; leave that box out.
    let light = glam::DVec3::from(default_diagram().lights[1].position.unwrap()).as_vec3();
    let handle = figure.world_to_screen(light).expect("the light is in view");
    let overlay = |x: u32, y: u32| {
        let (dx, dy) = (x as f32 - handle.x, y as f32 - handle.y);
        (-32.0..=32.0).contains(&dx) && (-12.0..=32.0).contains(&dy)
    };
    let found = locate(&screen, &expected, overlay);
    let (x, y) = found.unwrap_or_else(|| {
        panic!(
            "the {}×{} screenshot does not contain the {}×{} figure (saved at {})",
            screen.width(),
            screen.height(),
            expected.width(),
            expected.height(),
            shot.display()
        )
    });
    eprintln!(
        "figure found at ({x}, {y}) in the {}×{} window",
        screen.width(),
        screen.height()
    );
    std::fs::remove_dir_all(&dir).unwrap();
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
