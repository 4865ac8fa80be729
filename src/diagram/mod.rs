//! Diagram files: TOML text → [`Diagram`] document → resolved [`Figure`].
//!
//! Parsing (serde, unknown keys rejected) and resolution (every value checked) both report
//! [`Diagnostic`]s naming the file, line and column. A figure that resolved renders
//! without errors.

pub mod bundled;
mod error;
mod format;
pub mod link;
mod lint;
mod messages;
mod panels;
mod resolve;
pub mod schema;

use std::ops::Range;
use std::path::Path;

use toml::de::{DeTable, DeValue};

pub use error::{Context, Diagnostic, Location, Note, Severity};
pub use format::*;
pub use lint::lint;
pub use panels::{
    PanelDocument, PanelOverride, panel_documents, replace_stale_texts, resolve_sheet,
    resolve_sheet_cached,
};
pub use resolve::{
    Disk, FileSource, Key, MAX_CANVAS, MAX_TRIANGLES, MeshCache, ResolveError, resolve,
    resolve_cached,
};

use crate::Figure;

/// Largest diagram file accepted, in bytes.
pub const MAX_FILE_SIZE: usize = 4 << 20;

/// Reads, parses and resolves the one-panel diagram file at `path` (OBJ files relative
/// to it). Files with panels are rejected; use [`load_sheet`] for them.
pub fn load(path: &Path) -> Result<Figure, Diagnostic> {
    let source = read(path)?;
    let diagram = parse(&source, path)?;
    resolve_source(&diagram, &source, path, &Disk)
}

/// Reads, parses and resolves a diagram file that may have panels or a sweep.
pub fn load_sheet(path: &Path) -> Result<crate::Sheet, Diagnostic> {
    let source = read(path)?;
    let diagram = parse(&source, path)?;
    resolve_sheet(&diagram, &source, path, &Disk)
}

/// A diagram file ready to draw, with what [`lint`] found in it.
#[derive(Clone, Debug)]
pub struct Checked {
    /// The resolved panels.
    pub sheet: crate::Sheet,
    /// Warnings (the sheet draws, but probably not as meant).
    pub warnings: Vec<Diagnostic>,
    /// The panels lowered (one per panel, in order): [`lint`] looks at what they draw,
    /// and [`Checked::display_list`] places them.
    pub lowered: Vec<crate::shading::Lowered>,
}

impl Checked {
    /// The sheet's display list, as [`crate::Sheet::display_list`] gives it, from the
    /// panels lowered already.
    pub fn display_list(self) -> crate::display::DisplayList {
        self.sheet.assemble(self.lowered).0
    }
}

/// Reads, parses, resolves and lints the diagram file at `path`; OBJ files are read
/// through `files` (relative to the diagram).
pub fn load_checked(path: &Path, files: &dyn FileSource) -> Result<Checked, Diagnostic> {
    let source = read(path)?;
    let diagram = parse(&source, path)?;
    let sheet = resolve_sheet(&diagram, &source, path, files)?;
    let lowered = sheet.lower_panels(&crate::workers::OneThread);
    let warnings = lint::lint_lowered(&diagram, &sheet, &lowered, &source, path);
    Ok(Checked {
        sheet,
        warnings,
        lowered,
    })
}

/// Reads a diagram file's text, refusing files larger than [`MAX_FILE_SIZE`].
pub fn read(path: &Path) -> Result<String, Diagnostic> {
    let metadata = std::fs::metadata(path)
        .map_err(|e| Diagnostic::whole_file(path, format!("cannot read: {e}")))?;
    if metadata.len() > MAX_FILE_SIZE as u64 {
        return Err(Diagnostic::whole_file(
            path,
            format!(
                "file is {} bytes; the limit is {MAX_FILE_SIZE}",
                metadata.len()
            ),
        ));
    }
    std::fs::read_to_string(path)
        .map_err(|e| Diagnostic::whole_file(path, format!("cannot read: {e}")))
}

/// Parses diagram text; `path` is used in messages only.
pub fn parse(source: &str, path: &Path) -> Result<Diagram, Diagnostic> {
    if source.len() > MAX_FILE_SIZE {
        return Err(Diagnostic::whole_file(
            path,
            format!(
                "file is {} bytes; the limit is {MAX_FILE_SIZE}",
                source.len()
            ),
        ));
    }
    let diagram: Diagram = toml::from_str(source).map_err(|e| {
        let span = e.span().unwrap_or(0..0);
        let keys = keys_at(source, span.start);
        let (message, help) = messages::parse_message(
            e.message(),
            &schema::schema_path(keys.iter().map(String::as_str)),
        );
        Diagnostic::at(path, source, span, message)
            .with_field(keys.join("."))
            .with_help(help)
    })?;
    check_list_lengths(&diagram, source, path)?;
    Ok(diagram)
}

/// Resolves a parsed diagram, mapping errors to positions in `source`.
pub fn resolve_source(
    diagram: &Diagram,
    source: &str,
    path: &Path,
    files: &dyn FileSource,
) -> Result<Figure, Diagnostic> {
    resolve_source_cached(diagram, source, path, files, &mut MeshCache::default())
}

/// [`resolve_source`] with meshes from and into `meshes` (see [`resolve_cached`]).
pub fn resolve_source_cached(
    diagram: &Diagram,
    source: &str,
    path: &Path,
    files: &dyn FileSource,
    meshes: &mut MeshCache,
) -> Result<Figure, Diagnostic> {
    let base = path.parent().unwrap_or(Path::new(""));
    resolve_cached(diagram, base, files, meshes).map_err(|e| diagnostic(e, source, path))
}

/// A resolve error as a diagnostic in `source`: at the value it names, or for an error
/// inside an OBJ file at that file's line, with a note at the diagram line that loads it.
fn diagnostic(e: ResolveError, source: &str, path: &Path) -> Diagnostic {
    let span = span_of(source, &e.path).unwrap_or(0..0);
    let here = Location::at(path, source, span);
    match e.external {
        Some(ext) => Diagnostic::located(
            Location::at_line(&ext.path, &ext.source, ext.line, ext.column),
            e.message,
        )
        .with_help(e.help)
        .with_note("loaded by", Some(here)),
        None => Diagnostic::located(here, e.message)
            .with_field(dotted(&e.path))
            .with_help(e.help),
    }
}

/// `objects.0.material` for a key path: the form a panel's `set` takes.
pub(crate) fn dotted(path: &[Key]) -> String {
    path.iter()
        .map(|k| match k {
            Key::Name(n) => (*n).to_owned(),
            Key::Text(n) => n.clone(),
            Key::Index(i) => i.to_string(),
        })
        .collect::<Vec<_>>()
        .join(".")
}

/// Serializes a document as TOML (the app's "save as diagram").
pub fn to_toml(diagram: &Diagram) -> String {
    toml::to_string_pretty(diagram).unwrap_or_default()
}

/// The key path (names, and indices as digits) of the innermost key or value of `source`
/// that holds byte `offset`. Every table is searched: the span of a `[table]` covers only
/// its header, not its keys.
fn keys_at(source: &str, offset: usize) -> Vec<String> {
    fn search(value: &DeValue<'_>, keys: &mut Vec<String>, offset: usize, best: &mut Vec<String>) {
        let mut visit = |key: String,
                         key_span: Option<Range<usize>>,
                         v: &toml::Spanned<DeValue<'_>>| {
            keys.push(key);
            let holds = key_span.is_some_and(|s| s.contains(&offset)) || v.span().contains(&offset);
            if holds && keys.len() > best.len() {
                *best = keys.clone();
            }
            search(v.get_ref(), keys, offset, best);
            keys.pop();
        };
        match value {
            DeValue::Table(t) => {
                for (k, v) in t.iter() {
                    visit(k.get_ref().to_string(), Some(k.span()), v);
                }
            }
            DeValue::Array(a) => {
                for (i, v) in a.iter().enumerate() {
                    visit(i.to_string(), None, v);
                }
            }
            _ => {}
        }
    }
    let Ok(root) = DeTable::parse(source) else {
        return Vec::new();
    };
    let mut best = Vec::new();
    search(
        &DeValue::Table(root.get_ref().clone()),
        &mut Vec::new(),
        offset,
        &mut best,
    );
    best
}

/// Lists longer than the type holds (`position = [1, 2, 3, 4]`) pass serde; the document
/// read back has the shorter list, so compare each list of the source with it.
fn check_list_lengths(diagram: &Diagram, source: &str, path: &Path) -> Result<(), Diagnostic> {
    let (Ok(root), Ok(read)) = (DeTable::parse(source), toml::Table::try_from(diagram)) else {
        return Ok(());
    };
    fn walk(
        written: &DeValue<'_>,
        read: &toml::Value,
        keys: &mut Vec<String>,
    ) -> Option<(Vec<String>, Range<usize>, usize, usize)> {
        // The written children that the document read back also has, with their keys.
        let children: Vec<(String, &DeValue<'_>, &toml::Value)> = match (written, read) {
            (DeValue::Table(w), toml::Value::Table(r)) => w
                .iter()
                .filter_map(|(k, v)| {
                    let name = k.get_ref().to_string();
                    let rv = r.get(&name)?;
                    Some((name, v.get_ref(), rv))
                })
                .collect(),
            (DeValue::Array(w), toml::Value::Array(r)) => w
                .iter()
                .zip(r)
                .enumerate()
                .map(|(i, (v, rv))| (i.to_string(), v.get_ref(), rv))
                .collect(),
            _ => return None,
        };
        for (name, v, rv) in children {
            keys.push(name);
            if let DeValue::Array(a) = v
                && let toml::Value::Array(ra) = rv
                && a.len() > ra.len()
            {
                return Some((keys.clone(), a[ra.len()].span(), a.len(), ra.len()));
            }
            if let Some(found) = walk(v, rv, keys) {
                return Some(found);
            }
            keys.pop();
        }
        None
    }
    let written = DeValue::Table(root.get_ref().clone());
    match walk(&written, &toml::Value::Table(read), &mut Vec::new()) {
        Some((keys, span, found, _)) => {
            let schema_path = schema::schema_path(keys.iter().map(String::as_str));
            let expected = schema::schema()
                .describe(&schema_path)
                .unwrap_or_else(|| "a shorter list".to_owned());
            Err(Diagnostic::at(
                path,
                source,
                span,
                format!("expected {expected}, found a list of {found}"),
            )
            .with_field(keys.join(".")))
        }
        None => Ok(()),
    }
}

/// The byte range of the value at `path`, or of the deepest existing table on the way
/// (a missing key points at the table that lacks it).
fn span_of(source: &str, path: &[Key]) -> Option<Range<usize>> {
    let root = DeTable::parse(source).ok()?;
    let mut span = root.span();
    let mut table: Option<&DeTable<'_>> = Some(root.get_ref());
    let mut array: Option<&[toml::Spanned<DeValue<'_>>]> = None;
    for key in path {
        let value = match (key, table, array) {
            (Key::Name(_) | Key::Text(_), Some(t), _) => {
                let name = match key {
                    Key::Name(n) => *n,
                    Key::Text(n) => n.as_str(),
                    Key::Index(_) => "",
                };
                t.iter()
                    .find(|(k, _)| k.get_ref().as_ref() == name)
                    .map(|(_, v)| v)
            }
            (Key::Index(i), _, Some(a)) => a.get(*i),
            _ => None,
        };
        let Some(value) = value else { break };
        span = value.span();
        (table, array) = match value.get_ref() {
            DeValue::Table(t) => (Some(t), None),
            DeValue::Array(a) => (None, Some(&a[..])),
            _ => (None, None),
        };
    }
    Some(span)
}
