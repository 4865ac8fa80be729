//! The diagrams of the repository's `diagrams/` folder and the models they use, built into
//! the library, so the browser build opens them (`#diagram=toon-sphere`) without a file
//! system or a server round trip.
//!
//! A test checks this list against the folder: a new diagram file must be added here.

use std::path::Path;

use super::FileSource;

/// The folder the bundled files are read from in the repository, and the folder their
/// paths start with in [`Bundled`] (so `diagrams/lit-obj-teapot.toml` finds
/// `diagrams/models/teapot.obj` as the CLI does).
pub const FOLDER: &str = "diagrams";

macro_rules! bundle {
    ($($path:literal,)*) => {
        &[$(($path, include_str!(concat!("../../diagrams/", $path))),)*]
    };
}

/// Every bundled file: its path inside [`FOLDER`] and its text.
pub const FILES: &[(&str, &str)] = bundle![
    "ambient-ka.toml",
    "attenuation-floor.toml",
    "attenuation.toml",
    "cube-vertex-normals.toml",
    "diffuse-only.toml",
    "face-vs-vertex-normals-3d.toml",
    "face-vs-vertex-normals.toml",
    "flat-gouraud-phong.toml",
    "gold-sphere-vectors.toml",
    "gouraud-mesh-resolution.toml",
    "gouraud-misses-highlight.toml",
    "gouraud-wireframe.toml",
    "light-types.toml",
    "lit-obj-teapot.toml",
    "lobes-phong-vs-blinn.toml",
    "materials-lecture.toml",
    "materials-table.toml",
    "multiple-lights.toml",
    "normal-transform.toml",
    "obj-soccer-ball.toml",
    "phong-light-and-shininess.toml",
    "phong-vs-blinn-vectors.toml",
    "phong-vs-blinn.toml",
    "probe-side-view.toml",
    "reflection-types.toml",
    "scanline.toml",
    "specular-exponent-plot.toml",
    "spot-cone.toml",
    "spot-exponent.toml",
    "spot-floor.toml",
    "toon-levels.toml",
    "toon-outlines.toml",
    "toon-sphere.toml",
    "vector-diagram.toml",
    "models/soccer_ball.obj",
    "models/teapot.obj",
];

/// The names of the bundled diagrams (file names without `.toml`), sorted.
pub fn names() -> impl Iterator<Item = &'static str> {
    FILES
        .iter()
        .filter_map(|(path, _)| path.strip_suffix(".toml"))
}

/// The path (`diagrams/<name>.toml`) and text of the bundled diagram `name`.
pub fn diagram(name: &str) -> Option<(String, &'static str)> {
    let file = format!("{name}.toml");
    FILES
        .iter()
        .find(|(path, _)| *path == file)
        .map(|(path, text)| (format!("{FOLDER}/{path}"), *text))
}

/// The text of the bundled file at `path` (`diagrams/models/teapot.obj`), if there is one.
pub fn file(path: &Path) -> Option<&'static str> {
    let inside = path.strip_prefix(FOLDER).ok()?;
    FILES
        .iter()
        .find(|(p, _)| Path::new(p) == inside)
        .map(|(_, text)| *text)
}

/// Reads the bundled files under their `diagrams/…` paths.
pub struct Bundled;

impl FileSource for Bundled {
    fn read(&self, path: &Path) -> Result<String, String> {
        file(path)
            .map(str::to_owned)
            .ok_or_else(|| format!("{} is not a bundled file", path.display()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diagram::{self, Disk};

    /// Files under `diagrams/` in the repository, as paths inside it, sorted.
    fn on_disk() -> Vec<String> {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join(FOLDER);
        let mut found = Vec::new();
        let mut folders = vec![root.clone()];
        while let Some(folder) = folders.pop() {
            for entry in std::fs::read_dir(&folder).unwrap() {
                let path = entry.unwrap().path();
                if path.is_dir() {
                    folders.push(path);
                } else {
                    let inside = path.strip_prefix(&root).unwrap();
                    found.push(inside.to_str().unwrap().replace('\\', "/"));
                }
            }
        }
        found.sort();
        found
    }

    #[test]
    fn the_list_is_the_diagrams_folder() {
        let mut listed: Vec<String> = FILES.iter().map(|(p, _)| (*p).to_owned()).collect();
        listed.sort();
        assert_eq!(
            listed,
            on_disk(),
            "src/diagram/bundled.rs must list every file in diagrams/"
        );
        for (path, text) in FILES {
            let disk = std::fs::read_to_string(Path::new(FOLDER).join(path)).unwrap();
            assert_eq!(*text, disk, "{path}");
        }
    }

    #[test]
    fn bundled_diagrams_resolve_as_they_do_from_disk() {
        let names: Vec<&str> = names().collect();
        assert!(names.contains(&"gold-sphere-vectors") && names.contains(&"lit-obj-teapot"));
        for name in names {
            let (path, text) = diagram(name).unwrap();
            let path = Path::new(&path);
            let doc = diagram::parse(text, path).unwrap();
            let bundled = diagram::resolve_sheet(&doc, text, path, &Bundled).unwrap();
            let disk = diagram::resolve_sheet(&doc, text, path, &Disk).unwrap();
            assert!(bundled == disk, "{name}");
        }
        assert_eq!(diagram("no-such-diagram"), None);
        assert!(
            Bundled
                .read(Path::new("diagrams/models/teapot.obj"))
                .is_ok()
        );
        assert!(Bundled.read(Path::new("models/teapot.obj")).is_err());
    }
}
