//! Diagram files: TOML text → [`Diagram`] document → resolved [`Figure`].
//!
//! Parsing (serde, unknown keys rejected) and resolution (every value checked) both report
//! [`Diagnostic`]s naming the file, line and column. A figure that resolved renders
//! without errors.

pub mod bundled;
mod error;
mod format;
pub mod link;
mod panels;
mod resolve;

use std::ops::Range;
use std::path::Path;

use toml::de::{DeTable, DeValue};

pub use error::Diagnostic;
pub use format::*;
pub use panels::{PanelDocument, PanelOverride, panel_documents, resolve_sheet};
pub use resolve::{Disk, FileSource, Key, MAX_CANVAS, MAX_TRIANGLES, ResolveError, resolve};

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
    toml::from_str(source).map_err(|e| {
        let span = e.span().unwrap_or(0..0);
        Diagnostic::at(path, source, span, friendly(e.message()))
    })
}

/// Resolves a parsed diagram, mapping errors to positions in `source`.
pub fn resolve_source(
    diagram: &Diagram,
    source: &str,
    path: &Path,
    files: &dyn FileSource,
) -> Result<Figure, Diagnostic> {
    let base = path.parent().unwrap_or(Path::new(""));
    resolve(diagram, base, files).map_err(|e| match e.external {
        Some(ext) => Diagnostic::at_line(&ext.path, &ext.source, ext.line, ext.column, e.message),
        None => {
            let span = span_of(source, &e.path).unwrap_or(0..0);
            Diagnostic::at(path, source, span, e.message)
        }
    })
}

/// Serializes a document as TOML (the app's "save as diagram").
pub fn to_toml(diagram: &Diagram) -> String {
    toml::to_string_pretty(diagram).unwrap_or_default()
}

/// serde's messages for our untagged and tagged enums, said in the file's terms.
fn friendly(message: &str) -> String {
    let message = message.trim_end();
    if message.contains("untagged enum MaterialSpec") {
        "expected a material preset name such as \"gold\", or a table \
         { ambient = [..], diffuse = [..], specular = [..], shininess = .. }"
            .to_owned()
    } else {
        message.replace("variant", "value")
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
