//! The app's file I/O: what it reads documents and models from, where it writes, and
//! scene links. (Which file the user means is [`super::dialogs`]' business.)
//!
//! Reading: [`Files`] holds files in memory in front of a fallback: the disk natively,
//! the [bundled](crate::diagram::bundled) diagrams and models in the browser, where files
//! opened with the file picker, dropped on the page or carried by a scene link live in
//! memory. Opening, rendering, exporting and making a link all read through the same
//! [`Files`], so an export in the browser is the file `shadelab render` writes natively.
//! Natively the bundled files stand behind the disk for their own paths
//! (`diagrams/…`), so the lecture diagrams open from any working folder.
//!
//! Writing: [`write`] puts a file on disk natively (all or nothing) and hands it to the
//! browser as a download on the web.

use std::cell::RefCell;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use crate::diagram::{self, Diagram, FileSource, bundled, link};

/// Where [`Files`] reads what it does not hold in memory.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fallback {
    /// The file system, then the bundled files for a bundled path the disk lacks
    /// (native).
    Disk,
    /// The bundled diagrams and models under `diagrams/…` (the browser).
    Bundled,
}

/// Files in memory in front of a [`Fallback`] (see the module docs). Cheap to clone;
/// clones compare equal until one of them changes.
#[derive(Clone, Debug)]
pub struct Files {
    memory: Arc<BTreeMap<PathBuf, String>>,
    fallback: Fallback,
    version: u64,
}

impl PartialEq for Files {
    fn eq(&self, other: &Self) -> bool {
        self.version == other.version
            && self.fallback == other.fallback
            && Arc::ptr_eq(&self.memory, &other.memory)
    }
}

impl Files {
    /// No files in memory, reading the rest from `fallback`.
    pub fn new(fallback: Fallback) -> Self {
        Self {
            memory: Arc::default(),
            fallback,
            version: 0,
        }
    }

    /// The platform's files: the disk natively, the bundled files in the browser.
    pub fn platform() -> Self {
        Self::new(if cfg!(target_arch = "wasm32") {
            Fallback::Bundled
        } else {
            Fallback::Disk
        })
    }

    /// Where files not in memory come from.
    pub fn fallback(&self) -> Fallback {
        self.fallback
    }

    /// Holds `text` as the file at `path`, replacing what was there.
    pub fn insert(&mut self, path: PathBuf, text: String) {
        Arc::make_mut(&mut self.memory).insert(path, text);
        self.version += 1;
    }

    /// The text of a diagram file, from memory or the fallback, with the size limit of
    /// [`diagram::read`].
    pub fn read_diagram(&self, path: &Path) -> Result<String, String> {
        match (self.memory.get(path), self.fallback) {
            (Some(text), _) => Ok(text.clone()),
            (None, Fallback::Disk) => diagram::read(path)
                .map_err(|e| e.to_string())
                .or_else(|error| bundled::file(path).map(str::to_owned).ok_or(error)),
            (None, Fallback::Bundled) => self.read(path),
        }
    }
}

impl FileSource for Files {
    fn read(&self, path: &Path) -> Result<String, String> {
        if let Some(text) = self.memory.get(path) {
            return Ok(text.clone());
        }
        match self.fallback {
            Fallback::Disk => diagram::Disk
                .read(path)
                .or_else(|error| bundled::file(path).map(str::to_owned).ok_or(error)),
            Fallback::Bundled => bundled::file(path).map(str::to_owned).ok_or_else(|| {
                let name = path.file_name().unwrap_or_default().to_string_lossy();
                format!("{name} is not open here: open it too, or drop it on the page")
            }),
        }
    }
}

/// Writes `bytes` as the file at `path`, replacing it: natively through a temporary file
/// in the same folder renamed into place, so a failed write never leaves half a file.
#[cfg(not(target_arch = "wasm32"))]
pub fn write(path: &Path, bytes: &[u8]) -> Result<(), String> {
    let fail = |e: std::io::Error| format!("cannot write {}: {e}", path.display());
    let name = path.file_name().unwrap_or_default().to_string_lossy();
    let temporary = path.with_file_name(format!(".{name}.partial"));
    std::fs::write(&temporary, bytes).map_err(fail)?;
    std::fs::rename(&temporary, path).map_err(|e| {
        let _ = std::fs::remove_file(&temporary);
        fail(e)
    })
}

/// Hands `bytes` to the browser as a download named as the file at `path` is.
#[cfg(target_arch = "wasm32")]
pub fn write(path: &Path, bytes: &[u8]) -> Result<(), String> {
    let name = path.file_name().map_or_else(
        || "shadelab".to_owned(),
        |n| n.to_string_lossy().into_owned(),
    );
    let mime = match path.extension().and_then(|e| e.to_str()) {
        Some("png") => "image/png",
        Some("svg") => "image/svg+xml",
        Some("pdf") => "application/pdf",
        Some("toml") => "application/toml",
        _ => "application/octet-stream",
    };
    download(&name, bytes, mime)
}

/// Hands `bytes` to the browser as a download named `name`.
#[cfg(target_arch = "wasm32")]
fn download(name: &str, bytes: &[u8], mime: &str) -> Result<(), String> {
    use wasm_bindgen::JsCast as _;
    use wasm_bindgen::prelude::*;

    let failed = |e: JsValue| e.as_string().unwrap_or_else(|| format!("{e:?}"));
    let window = web_sys::window().ok_or("no window")?;
    let document = window.document().ok_or("no document")?;
    let parts = js_sys::Array::of1(&js_sys::Uint8Array::from(bytes));
    let options = web_sys::BlobPropertyBag::new();
    options.set_type(mime);
    let blob =
        web_sys::Blob::new_with_u8_array_sequence_and_options(&parts, &options).map_err(failed)?;
    let url = web_sys::Url::create_object_url_with_blob(&blob).map_err(failed)?;
    let anchor = document
        .create_element("a")
        .map_err(failed)?
        .dyn_into::<web_sys::HtmlAnchorElement>()
        .map_err(|_| "no anchor element")?;
    anchor.set_href(&url);
    anchor.set_download(name);
    anchor.click();
    // Released a while later: some browsers read the blob after `click` returns.
    let release = Closure::once_into_js(move || {
        let _ = web_sys::Url::revoke_object_url(&url);
    });
    window
        .set_timeout_with_callback_and_timeout_and_arguments_0(release.unchecked_ref(), 60_000)
        .map_err(failed)?;
    Ok(())
}

/// What [`write`] does, for messages: `saved`/`exported` files natively, downloads in the
/// browser.
pub fn written(natively: &'static str) -> &'static str {
    if cfg!(target_arch = "wasm32") {
        "downloaded"
    } else {
        natively
    }
}

/// Records every file a resolution reads (for the files a scene link must carry).
struct Recorder<'a> {
    files: &'a Files,
    read: RefCell<Vec<(PathBuf, String)>>,
}

impl FileSource for Recorder<'_> {
    fn read(&self, path: &Path) -> Result<String, String> {
        let text = self.files.read(path)?;
        let mut read = self.read.borrow_mut();
        if !read.iter().any(|(p, _)| p == path) {
            read.push((path.to_owned(), text.clone()));
        }
        Ok(text)
    }
}

/// The link fragment (without `#`) that reopens `doc`, opened under `name` with `files`.
///
/// An unchanged bundled diagram gets the short `diagram=<name>` form. Otherwise the link
/// carries the document's text and every file its resolution reads that is not a bundled
/// file with the same text (an OBJ opened in the browser or read from disk).
pub fn link_fragment(doc: &Diagram, name: &Path, files: &Files) -> String {
    let text = diagram::to_toml(doc);
    if let Some(short) = bundled_name(name)
        && let Some((path, source)) = bundled::diagram(short)
        && diagram::parse(source, Path::new(&path)).as_ref() == Ok(doc)
    {
        return link::fragment(&link::Link::Bundled(short.to_owned()));
    }
    let recorder = Recorder {
        files,
        read: RefCell::default(),
    };
    // A document that does not resolve still gets a link: the files read until the
    // error go with it, and the reader sees the same error.
    let _ = diagram::resolve_sheet(doc, &text, name, &recorder);
    let carried = recorder
        .read
        .into_inner()
        .into_iter()
        .filter(|(path, text)| bundled::file(path) != Some(text.as_str()))
        .map(|(path, text)| (slashed(&path), text))
        .collect();
    link::fragment(&link::Link::Scene(link::Scene {
        name: slashed(name),
        text,
        files: carried,
    }))
}

/// Serves the OBJ files of `models` by file name wherever the document asks for them.
struct ByName<'a> {
    files: &'a Files,
    models: &'a [(String, String)],
    placed: RefCell<Vec<(PathBuf, String)>>,
}

impl FileSource for ByName<'_> {
    fn read(&self, path: &Path) -> Result<String, String> {
        self.files.read(path).or_else(|error| {
            let name = path.file_name().unwrap_or_default();
            let (_, text) = self
                .models
                .iter()
                .find(|(n, _)| Path::new(n).file_name() == Some(name))
                .ok_or(error)?;
            let mut placed = self.placed.borrow_mut();
            if !placed.iter().any(|(p, _)| p == path) {
                placed.push((path.to_owned(), text.clone()));
            }
            Ok(text.clone())
        })
    }
}

/// Where OBJ files opened together with the diagram `doc` (at `path`) belong: each model
/// goes to every path the document reads that `files` cannot, and that ends in the
/// model's file name (`models/teapot.obj` in the document, `teapot.obj` dropped).
pub fn place_models(
    doc: &Diagram,
    path: &Path,
    files: &Files,
    models: &[(String, String)],
) -> Vec<(PathBuf, String)> {
    let source = ByName {
        files,
        models,
        placed: RefCell::default(),
    };
    let _ = diagram::resolve_sheet(doc, &diagram::to_toml(doc), path, &source);
    source.placed.into_inner()
}

/// What a link opens: the document, the name it opens under (its folder is where relative
/// OBJ paths start), and the files to hold in memory for it.
#[derive(Clone, Debug, PartialEq)]
pub struct LinkedScene {
    /// The document.
    pub doc: Diagram,
    /// The path it opens under.
    pub name: PathBuf,
    /// Files it refers to, to insert into [`Files`].
    pub files: Vec<(PathBuf, String)>,
}

/// Opens the URL fragment `fragment`: `Ok(None)` when it asks for no scene, an error
/// message (saying what is wrong with the link) when it cannot be opened.
pub fn open_fragment(fragment: &str) -> Result<Option<LinkedScene>, String> {
    let described = |e: link::LinkError| format!("This link cannot be opened: {e}.");
    let Some(target) = link::parse_fragment(fragment).map_err(described)? else {
        return Ok(None);
    };
    let (name, text, files) = match target {
        link::Link::Bundled(short) => {
            let (path, text) = bundled::diagram(&short)
                .ok_or_else(|| described(link::LinkError::UnknownDiagram(short)))?;
            (path, text.to_owned(), Vec::new())
        }
        link::Link::Scene(scene) => (scene.name, scene.text, scene.files),
    };
    let doc = diagram::parse(&text, Path::new(&name))
        .map_err(|e| format!("This link's scene is not a valid diagram:\n{e}"))?;
    Ok(Some(LinkedScene {
        doc,
        name: PathBuf::from(name),
        files: files
            .into_iter()
            .map(|(path, text)| (PathBuf::from(path), text))
            .collect(),
    }))
}

/// `diagrams/<name>.toml` → `<name>`.
fn bundled_name(path: &Path) -> Option<&str> {
    let inside = path.strip_prefix(bundled::FOLDER).ok()?;
    if inside.parent() != Some(Path::new("")) {
        return None;
    }
    inside.to_str()?.strip_suffix(".toml")
}

/// A path with `/` between its parts on every platform (links are read everywhere).
fn slashed(path: &Path) -> String {
    let parts: Vec<_> = path.iter().map(|p| p.to_string_lossy()).collect();
    if path.has_root() && parts.first().is_some_and(|p| p == "/") {
        format!("/{}", parts[1..].join("/"))
    } else {
        parts.join("/")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bundled_doc(name: &str) -> (PathBuf, Diagram) {
        let (path, text) = bundled::diagram(name).unwrap();
        let doc = diagram::parse(text, Path::new(&path)).unwrap();
        (PathBuf::from(path), doc)
    }

    #[test]
    fn unchanged_bundled_diagrams_get_short_links() {
        let (path, doc) = bundled_doc("lit-obj-teapot");
        let files = Files::new(Fallback::Bundled);
        assert_eq!(link_fragment(&doc, &path, &files), "diagram=lit-obj-teapot");
        let opened = open_fragment("#diagram=lit-obj-teapot").unwrap().unwrap();
        assert_eq!((opened.doc, opened.name), (doc, path));
    }

    #[test]
    fn changed_scenes_carry_the_files_a_reader_lacks() {
        let (path, mut doc) = bundled_doc("obj-soccer-ball");
        doc.title = Some("changed".to_owned());
        let mut files = Files::new(Fallback::Bundled);
        let fragment = link_fragment(&doc, &path, &files);
        assert!(fragment.starts_with("scene="), "{fragment}");
        let opened = open_fragment(&fragment).unwrap().unwrap();
        assert_eq!((&opened.doc, &opened.name), (&doc, &path));
        assert!(opened.files.is_empty(), "the bundled model is not carried");

        let mine = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n".to_owned();
        files.insert(PathBuf::from("diagrams/mine.obj"), mine.clone());
        doc.objects[0].mesh = diagram::MeshSpec::Obj("mine.obj".to_owned());
        let opened = open_fragment(&link_fragment(&doc, &path, &files))
            .unwrap()
            .unwrap();
        assert_eq!(opened.doc, doc);
        assert_eq!(
            opened.files,
            vec![(PathBuf::from("diagrams/mine.obj"), mine)]
        );
    }

    #[test]
    fn broken_links_say_why() {
        let error = open_fragment("#scene=AQ").unwrap_err();
        assert!(error.contains("cut short"), "{error}");
        let error = open_fragment("#diagram=nope").unwrap_err();
        assert!(error.contains("no bundled diagram named `nope`"), "{error}");
        let not_toml = link::fragment(&link::Link::Scene(link::Scene {
            name: "x.toml".to_owned(),
            text: "[canvas\n".to_owned(),
            files: Vec::new(),
        }));
        let error = open_fragment(&not_toml).unwrap_err();
        assert!(
            error.contains("not a valid diagram") && error.contains("x.toml"),
            "{error}"
        );
        assert_eq!(open_fragment("#top"), Ok(None));
    }

    #[test]
    fn models_opened_with_a_diagram_go_where_it_reads_them() {
        let (_, doc) = bundled_doc("obj-soccer-ball");
        let path = Path::new("mine.toml");
        let ball = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n".to_owned();
        let models = [("soccer_ball.obj".to_owned(), ball.clone())];
        let files = Files::new(Fallback::Bundled);
        assert_eq!(
            place_models(&doc, path, &files, &models),
            vec![(PathBuf::from("models/soccer_ball.obj"), ball)]
        );
        let other = [("teapot.obj".to_owned(), String::new())];
        assert!(place_models(&doc, path, &files, &other).is_empty());
    }

    #[test]
    fn memory_comes_before_the_fallback() {
        let mut files = Files::new(Fallback::Bundled);
        let teapot = Path::new("diagrams/models/teapot.obj");
        assert!(files.read(teapot).unwrap().starts_with('#'));
        let before = files.clone();
        files.insert(teapot.to_owned(), "v 0 0 0\n".to_owned());
        assert_ne!(files, before);
        assert_eq!(files.read(teapot).unwrap(), "v 0 0 0\n");
        let error = files.read(Path::new("elsewhere/x.obj")).unwrap_err();
        assert!(error.starts_with("x.obj is not open here"), "{error}");
        assert_eq!(slashed(Path::new("/a/b.obj")), "/a/b.obj");
        assert_eq!(slashed(Path::new("a/b.obj")), "a/b.obj");
    }
}
