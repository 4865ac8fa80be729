//! Multi-panel diagrams: `[[panels]]` and `[sweep]` expand into one document per panel
//! (the base document with some keys replaced), each resolved into a figure and placed on
//! a [`Sheet`] with captions and headers.
//!
//! A sheet cannot contradict its headers: a key that one axis (or panel) sets and another
//! replaces, in whole or in part, is an error naming both places; and every replaced value
//! is read back from the document each panel resolves, so what a header says is what the
//! panel was drawn from.

use std::path::Path;

use glam::Vec2;
use serde::Deserialize;

use super::error::{Diagnostic, Location};
use super::format::{Diagram, Layout, SweepAxis};
use super::messages::{count, parse_message};
use super::resolve::{FileSource, Key, MeshCache, resolve_cached};
use super::schema::{schema, schema_path};
use super::{dotted, span_of};
use crate::display::{Anchor, Color, FontStyle, LINE_PITCH, text_width};
use crate::figure::Label;
use crate::sheet::{PlacedPanel, Sheet};

/// Largest number of panels in one diagram.
pub const MAX_PANELS: usize = 256;

/// Top-level keys that belong to the whole sheet; a panel cannot replace them.
pub(super) const SHEET_KEYS: [&str; 3] = ["layout", "panels", "sweep"];

/// How to write a dotted key path, for the errors about one.
pub(super) const KEY_PATH_HELP: &str = "write the keys from the top of the file, joined by \
    dots and with list indices from 0: \"objects.0.material.shininess\"";

/// One replaced key of a panel and where in the file it was written.
#[derive(Clone)]
struct Override {
    key: String,
    value: toml::Value,
    /// The value in the file.
    written_at: Vec<Key>,
    /// Where the key is named (`set = …`), and who names it ("the columns").
    declared_at: Vec<Key>,
    owner: String,
}

/// A panel to build: its replacements and texts.
struct PanelPlan {
    overrides: Vec<Override>,
    caption: Option<String>,
    title: Option<String>,
}

/// The panels, the grid's width and the header texts above the columns and left of the
/// rows.
struct Plan {
    panels: Vec<PanelPlan>,
    columns: usize,
    column_headers: Vec<String>,
    row_headers: Vec<String>,
}

/// Places in one file, for diagnostics.
struct Places<'a> {
    source: &'a str,
    path: &'a Path,
}

impl Places<'_> {
    fn location(&self, keys: &[Key]) -> Location {
        Location::at(
            self.path,
            self.source,
            span_of(self.source, keys).unwrap_or(0..0),
        )
    }

    fn error(&self, keys: &[Key], message: impl Into<String>) -> Diagnostic {
        Diagnostic::located(self.location(keys), message)
    }
}

/// One panel of a diagram as the document it stands for, for editors (the app): the base
/// document with the panel's keys replaced, and where each replaced key is written.
#[derive(Clone, Debug, PartialEq)]
pub struct PanelDocument {
    /// The panel's document: no title, layout, panels or sweep of its own.
    pub document: Diagram,
    /// The title the panel's figure gets.
    pub title: Option<String>,
    /// The dotted keys this panel replaces, in the order they are applied.
    pub overrides: Vec<PanelOverride>,
}

/// A key a panel replaces and the place in the file that holds its value.
#[derive(Clone, Debug, PartialEq)]
pub struct PanelOverride {
    /// Dotted key path, e.g. `objects.0.material.shininess`.
    pub key: String,
    /// Where the value is written: `panels[i].set."key"` or `sweep.columns.values[i]`
    /// (or `rows`).
    pub written_at: Vec<Key>,
}

/// The documents of a diagram's panels, in sheet order (one, the diagram itself, when it
/// has neither `[[panels]]` nor `[sweep]`), the same ones [`resolve_sheet`] resolves.
///
/// The diagram may have no file behind it (an editor's document), so an error is the
/// message alone, without a place.
pub fn panel_documents(diagram: &Diagram) -> Result<Vec<PanelDocument>, String> {
    let base = Diagram {
        title: None,
        layout: None,
        panels: Vec::new(),
        sweep: None,
        ..diagram.clone()
    };
    if diagram.panels.is_empty() && diagram.sweep.is_none() {
        return Ok(vec![PanelDocument {
            document: base,
            title: diagram.title.clone(),
            overrides: Vec::new(),
        }]);
    }
    let source = toml::to_string(diagram).map_err(|e| e.to_string())?;
    let places = Places {
        source: &source,
        path: Path::new("diagram"),
    };
    let base_table = toml::Table::try_from(&base).map_err(|e| e.to_string())?;
    let layout = diagram.layout.clone().unwrap_or_default();
    let plan = plan(diagram, &layout, &places).map_err(|e| e.message)?;
    plan.panels
        .into_iter()
        .map(|panel| {
            check_overlaps(&panel.overrides, &places).map_err(|e| e.message)?;
            let document =
                panel_document(&base_table, &panel.overrides, &places).map_err(|e| e.message)?;
            Ok(PanelDocument {
                document,
                title: panel.title,
                overrides: panel
                    .overrides
                    .into_iter()
                    .map(|o| PanelOverride {
                        key: o.key,
                        written_at: o.written_at,
                    })
                    .collect(),
            })
        })
        .collect()
}

/// Replaces the header and caption texts of `after` that the file wrote for values
/// which differ from `before`'s, with text generated from the new values, so that an
/// edited sheet (the app's) never heads a panel with a value it no longer draws.
///
/// Written texts cannot be read, so a text is taken to be about the values that vary
/// across the sheet: a sweep header about its axis's value at that position (a `label`
/// template already follows the value; `labels` are replaced), a panel's caption and
/// title about the keys any panel sets. When a panel's value of such a key changed, its
/// caption (or, without one, its title) becomes the names and values of its keys; a
/// panel with neither gets that caption when the grid has headers, which no longer hold
/// for it. A `[[labels]]` text says which values it is about (`describes`); when one of
/// them changed, it becomes their names and values.
///
/// `documents` are [`panel_documents`] of `before` and of `after`, which an editor has
/// worked out already (texts are not part of them).
pub fn replace_stale_texts(
    before: &Diagram,
    after: &mut Diagram,
    documents: [&[PanelDocument]; 2],
) -> Result<(), String> {
    replace_described(before, after)?;
    if let (Some(old), Some(new)) = (&before.sweep, &mut after.sweep) {
        for (old, new) in [(&old.columns, &mut new.columns), (&old.rows, &mut new.rows)] {
            if let (Some(old), Some(new)) = (old, new) {
                replace_stale_labels(old, new);
            }
        }
    }
    if after.panels.is_empty() {
        return Ok(());
    }
    let mut varied: Vec<&String> = Vec::new();
    for key in after.panels.iter().flat_map(|p| p.set.keys()) {
        if !varied.contains(&key) {
            varied.push(key);
        }
    }
    let tables = |documents: &[PanelDocument]| -> Result<Vec<toml::Table>, String> {
        documents
            .iter()
            .map(|p| toml::Table::try_from(&p.document).map_err(|e| e.to_string()))
            .collect()
    };
    let (old_tables, new_tables) = (tables(documents[0])?, tables(documents[1])?);
    let mut captions = Vec::new();
    for (i, (old, new)) in old_tables.iter().zip(&new_tables).enumerate() {
        let changed: Vec<&String> = varied
            .iter()
            .copied()
            .filter(|k| get_dotted(old, k) != get_dotted(new, k))
            .collect();
        if changed.is_empty() {
            continue;
        }
        let panel = &after.panels[i];
        let mut named: Vec<&String> = panel.set.keys().collect();
        named.extend(changed.into_iter().filter(|k| !panel.set.contains_key(*k)));
        let text = named
            .iter()
            .map(|k| key_value_text(k, get_dotted(new, k)))
            .collect::<Vec<_>>()
            .join(", ");
        captions.push((i, text));
    }
    let layout = after.layout.as_ref();
    let headed = layout.is_some_and(|l| l.column_headers.is_some() || l.row_headers.is_some());
    for (i, text) in captions {
        let panel = &mut after.panels[i];
        if panel.caption.is_some() || (panel.title.is_none() && headed) {
            panel.caption = Some(text);
            panel.title = None;
        } else if panel.title.is_some() {
            panel.title = Some(text);
        }
    }
    Ok(())
}

/// Replaces the text of every label whose `describes` values differ from `before`'s.
/// (Labels of a sheet cannot describe what its panels replace, so the values are the
/// base document's.)
fn replace_described(before: &Diagram, after: &mut Diagram) -> Result<(), String> {
    if after.labels.iter().all(|l| l.describes.is_none()) {
        return Ok(());
    }
    let table = |d: &Diagram| toml::Table::try_from(d).map_err(|e| e.to_string());
    let (old, new) = (table(before)?, table(after)?);
    for label in &mut after.labels {
        let Some(keys) = &label.describes else {
            continue;
        };
        let keys = keys.paths();
        if keys
            .iter()
            .any(|k| get_dotted(&old, k) != get_dotted(&new, k))
        {
            label.text = keys
                .iter()
                .map(|k| key_value_text(k, get_dotted(&new, k)))
                .collect::<Vec<_>>()
                .join(", ");
        }
    }
    Ok(())
}

/// Replaces an axis's written header wherever its value differs from `old`'s.
fn replace_stale_labels(old: &SweepAxis, new: &mut SweepAxis) {
    let Some(mut labels) = new.labels.take() else {
        return;
    };
    for (i, label) in labels.iter_mut().enumerate() {
        if let Some(value) = new.values.get(i)
            && old.values.get(i) != Some(value)
        {
            *label = match (&new.label, &new.set, value) {
                (Some(_), _, _) => header_text(new, value),
                (None, super::SweepKeys::Many(keys), toml::Value::Array(parts)) => keys
                    .iter()
                    .zip(parts)
                    .map(|(k, v)| key_value_text(k, Some(v)))
                    .collect::<Vec<_>>()
                    .join(", "),
                (None, super::SweepKeys::Many(_), _) => value_text(value),
                (None, super::SweepKeys::One(key), _) => key_value_text(key, Some(value)),
            };
        }
    }
    new.labels = Some(labels);
}

/// `shininess = 80` for `objects.0.material.shininess`: the last name of the key path
/// and the value.
fn key_value_text(key: &str, value: Option<&toml::Value>) -> String {
    let name = key
        .rsplit('.')
        .find(|part| part.parse::<usize>().is_err())
        .unwrap_or(key);
    match value {
        Some(v) => format!("{name} = {}", value_text(v)),
        None => format!("{name}: default"),
    }
}

/// A value as a header shows it: strings without quotes, numbers as a person writes
/// them, lists in brackets, tables as `name = value` pairs (a table inside a table in
/// parentheses after its name: `sphere (stacks = 6, slices = 12)`).
fn value_text(value: &toml::Value) -> String {
    match value {
        toml::Value::String(s) => s.clone(),
        toml::Value::Float(f) => super::messages::number(*f),
        toml::Value::Array(items) => format!(
            "[{}]",
            items.iter().map(value_text).collect::<Vec<_>>().join(", ")
        ),
        toml::Value::Table(table) => table
            .iter()
            .map(|(k, v)| match v {
                toml::Value::Table(_) => format!("{k} ({})", value_text(v)),
                _ => format!("{k} = {}", value_text(v)),
            })
            .collect::<Vec<_>>()
            .join(", "),
        other => other.to_string(),
    }
}

/// Resolves a diagram with or without panels into a sheet.
pub fn resolve_sheet(
    diagram: &Diagram,
    source: &str,
    path: &Path,
    files: &dyn FileSource,
) -> Result<Sheet, Diagnostic> {
    resolve_sheet_cached(diagram, source, path, files, &mut MeshCache::default())
}

/// [`resolve_sheet`] with meshes from and into `meshes`: panels that describe the same
/// mesh share it, and so do the frames of an app that keeps the cache (see
/// [`MeshCache`]).
pub fn resolve_sheet_cached(
    diagram: &Diagram,
    source: &str,
    path: &Path,
    files: &dyn FileSource,
    meshes: &mut MeshCache,
) -> Result<Sheet, Diagnostic> {
    let places = Places { source, path };
    if diagram.panels.is_empty() && diagram.sweep.is_none() {
        if diagram.layout.is_some() {
            return Err(places.error(
                &[Key::Name("layout")],
                "`[layout]` arranges panels; add `[[panels]]` or a `[sweep]`",
            ));
        }
        return super::resolve_source_cached(diagram, source, path, files, meshes)
            .map(Sheet::single);
    }
    if !diagram.panels.is_empty() && diagram.sweep.is_some() {
        return Err(places.error(
            &[Key::Name("sweep")],
            "use either `[[panels]]` or `[sweep]`, not both",
        ));
    }
    let layout = diagram.layout.clone().unwrap_or_default();
    let base = Diagram {
        title: None,
        layout: None,
        panels: Vec::new(),
        sweep: None,
        ..diagram.clone()
    };
    let base_table =
        toml::Table::try_from(&base).map_err(|e| Diagnostic::whole_file(path, e.to_string()))?;
    let plan = plan(diagram, &layout, &places)?;
    if plan.panels.len() > MAX_PANELS {
        let key = if diagram.sweep.is_some() {
            "sweep"
        } else {
            "panels"
        };
        return Err(places.error(
            &[Key::Name(key)],
            format!("{} panels; the limit is {MAX_PANELS}", plan.panels.len()),
        ));
    }
    for panel in &plan.panels {
        check_overlaps(&panel.overrides, &places)?;
        check_described(diagram, &panel.overrides, &places)?;
    }
    let base_dir = path.parent().unwrap_or(Path::new(""));
    let mut figures = Vec::with_capacity(plan.panels.len());
    for panel in &plan.panels {
        let doc = panel_document(&base_table, &panel.overrides, &places)?;
        let mut figure = resolve_cached(&doc, base_dir, files, meshes)
            .map_err(|e| panel_error(e, &panel.overrides, &places))?;
        if panel.title.is_some() {
            figure.title = panel.title.clone();
        }
        figures.push(figure);
    }
    Ok(arrange(diagram, &layout, figures, &plan))
}

/// The base document with a panel's replacements, each read back from the result.
fn panel_document(
    base: &toml::Table,
    overrides: &[Override],
    places: &Places<'_>,
) -> Result<Diagram, Diagnostic> {
    let mut table = base.clone();
    for o in overrides {
        set_dotted(&mut table, &o.key, o.value.clone())
            .map_err(|m| places.error(&o.written_at, m).with_field(o.key.clone()))?;
        // Each replacement is checked as it is applied, so that an error points at the
        // value that caused it.
        if let Err(e) = Diagram::deserialize(toml::Value::Table(table.clone())) {
            let key_path = schema_path(o.key.split('.'));
            let (message, help) = parse_message(e.message(), &key_path);
            return Err(places
                .error(&o.written_at, message)
                .with_field(o.key.clone())
                .with_help(help));
        }
    }
    let doc = Diagram::deserialize(toml::Value::Table(table))
        .map_err(|e| Diagnostic::whole_file(places.path, e.message().to_owned()))?;
    let read_back = toml::Table::try_from(&doc).ok();
    for o in overrides {
        let found = read_back.as_ref().and_then(|t| get_dotted(t, &o.key));
        let reaches = match found {
            Some(found) => same_value(&o.value, found),
            None => matches!(&o.value, toml::Value::Array(a) if a.is_empty()),
        };
        if !reaches {
            return Err(places
                .error(
                    &o.written_at,
                    "this value does not reach the panel's figure; another key replaces it",
                )
                .with_field(o.key.clone()));
        }
    }
    Ok(doc)
}

/// A resolve error of one panel, at the replacement that caused it when there is one.
fn panel_error(e: super::ResolveError, overrides: &[Override], places: &Places<'_>) -> Diagnostic {
    let dotted_path = dotted(&e.path);
    let replaced = overrides
        .iter()
        .rev()
        .find(|o| is_within(&dotted_path, &o.key) || is_within(&o.key, &dotted_path));
    let here = match replaced {
        Some(o) => places.location(&o.written_at),
        None => places.location(&e.path),
    };
    let diagnostic = match e.external {
        Some(ext) => Diagnostic::located(
            Location::at_line(&ext.path, &ext.source, ext.line, ext.column),
            e.message,
        )
        .with_note("loaded by", Some(here)),
        None => Diagnostic::located(here, e.message).with_field(dotted_path),
    };
    let diagnostic = diagnostic.with_help(e.help);
    match replaced {
        Some(o) => diagnostic.with_note(format!("the value is set by {}", o.owner), None),
        None => diagnostic,
    }
}

/// Whether dotted path `inner` is `outer` or lies inside it (`objects.0.shading` is
/// within `objects.0`; `objects.10` is not within `objects.1`).
fn is_within(inner: &str, outer: &str) -> bool {
    inner == outer
        || inner
            .strip_prefix(outer)
            .is_some_and(|rest| rest.starts_with('.'))
}

/// Two replacements of one panel where one replaces (part of) the other: the figure
/// would not show what one of them says.
fn check_overlaps(overrides: &[Override], places: &Places<'_>) -> Result<(), Diagnostic> {
    for (i, a) in overrides.iter().enumerate() {
        for b in &overrides[i + 1..] {
            let (outer, inner) = if is_within(&b.key, &a.key) {
                (a, b)
            } else if is_within(&a.key, &b.key) {
                (b, a)
            } else {
                continue;
            };
            let message = if outer.key == inner.key {
                if outer.owner == inner.owner {
                    format!("`{}` is set twice", outer.key)
                } else {
                    format!(
                        "`{}` is set by both {} and {}; one would hide the other's values",
                        outer.key, inner.owner, outer.owner
                    )
                }
            } else {
                format!(
                    "{} replace all of `{}`, and {} set `{}` inside it: one would throw the \
                     other's values away, and the headers would not match the pixels",
                    outer.owner, outer.key, inner.owner, inner.key
                )
            };
            return Err(places
                .error(&outer.declared_at, message)
                .with_field(outer.key.clone())
                .with_help(Some(format!(
                    "set separate keys, such as `{}` and a sibling of it, or move both into \
                     one axis with `set = [\"…\", \"…\"]`",
                    inner.key
                )))
                .with_note(
                    format!("`{}` is set by {} at", inner.key, inner.owner),
                    Some(places.location(&inner.declared_at)),
                ));
        }
    }
    Ok(())
}

/// A label is drawn in every panel, with one text: it cannot describe a value that
/// panels replace (an editor would have to give it a text per panel).
fn check_described(
    diagram: &Diagram,
    overrides: &[Override],
    places: &Places<'_>,
) -> Result<(), Diagnostic> {
    for (i, label) in diagram.labels.iter().enumerate() {
        let Some(keys) = &label.describes else {
            continue;
        };
        for key in keys.paths() {
            let Some(o) = overrides
                .iter()
                .find(|o| is_within(key, &o.key) || is_within(&o.key, key))
            else {
                continue;
            };
            let at = [Key::Name("labels"), Key::Index(i), Key::Name("describes")];
            return Err(places
                .error(
                    &at,
                    format!(
                        "this label is drawn in every panel, and `{}` is set by {}: one \
                         text cannot describe each panel's value",
                        o.key, o.owner
                    ),
                )
                .with_help(Some(
                    "describe a key the panels share, or caption the panels instead".to_owned(),
                ))
                .with_note(
                    format!("`{}` is set by {} at", o.key, o.owner),
                    Some(places.location(&o.declared_at)),
                ));
        }
    }
    Ok(())
}

/// The panels to build and the headers of a grid.
fn plan(diagram: &Diagram, layout: &Layout, places: &Places<'_>) -> Result<Plan, Diagnostic> {
    if let Some(sweep) = &diagram.sweep {
        for (name, present) in [
            ("column_headers", layout.column_headers.is_some()),
            ("row_headers", layout.row_headers.is_some()),
        ] {
            if present {
                return Err(places.error(
                    &[Key::Name("layout"), Key::Name(name)],
                    format!(
                        "`{name}` heads the rows and columns of `[[panels]]`; a sweep's \
                         headers are its axes' `label` or `labels`"
                    ),
                ));
            }
        }
        let columns = match &sweep.columns {
            Some(axis) => axis_overrides(axis, "columns", places)?,
            None => vec![Vec::new()],
        };
        let rows = match &sweep.rows {
            Some(axis) => axis_overrides(axis, "rows", places)?,
            None => vec![Vec::new()],
        };
        let mut panels = Vec::with_capacity(columns.len() * rows.len());
        for row in &rows {
            for column in &columns {
                panels.push(PanelPlan {
                    overrides: column.iter().chain(row).cloned().collect(),
                    caption: None,
                    title: None,
                });
            }
        }
        let column_headers = sweep.columns.as_ref().map(axis_headers).unwrap_or_default();
        let row_headers = sweep.rows.as_ref().map(axis_headers).unwrap_or_default();
        let sweep_columns = columns.len();
        let wanted = layout.columns.map(|c| c.max(1) as usize);
        if sweep.rows.is_none()
            && let Some(wanted) = wanted
            && wanted < sweep_columns
        {
            // One axis wrapped onto several rows: each panel is captioned instead.
            for (panel, text) in panels.iter_mut().zip(column_headers) {
                panel.caption = Some(text);
            }
            return Ok(Plan {
                panels,
                columns: wanted,
                column_headers: Vec::new(),
                row_headers: Vec::new(),
            });
        }
        if sweep.rows.is_some()
            && let Some(wanted) = wanted
            && wanted != sweep_columns
        {
            return Err(places.error(
                &[Key::Name("layout"), Key::Name("columns")],
                format!(
                    "the sweep has {}, so its grid is {sweep_columns} wide; `columns = \
                     {wanted}` would put panels under the wrong headers",
                    count(sweep_columns, "column", "columns")
                ),
            ));
        }
        return Ok(Plan {
            panels,
            columns: wanted.unwrap_or(sweep_columns).max(sweep_columns),
            column_headers,
            row_headers,
        });
    }
    let mut panels = Vec::with_capacity(diagram.panels.len());
    for (i, p) in diagram.panels.iter().enumerate() {
        let mut overrides = Vec::with_capacity(p.set.len());
        for (key, value) in &p.set {
            let at = vec![
                Key::Name("panels"),
                Key::Index(i),
                Key::Name("set"),
                Key::Text(key.clone()),
            ];
            check_key(key, places, &at)?;
            overrides.push(Override {
                key: key.clone(),
                value: value.clone(),
                written_at: at.clone(),
                declared_at: at,
                owner: format!("panel {}", i + 1),
            });
        }
        panels.push(PanelPlan {
            overrides,
            caption: p.caption.clone(),
            title: p.title.clone(),
        });
    }
    let columns = layout
        .columns
        .map_or(panels.len(), |c| c.max(1) as usize)
        .max(1);
    let rows = panels.len().div_ceil(columns);
    let headers = |name: &'static str, texts: &Option<Vec<String>>, n: usize, what: &str| {
        let texts = texts.clone().unwrap_or_default();
        if texts.is_empty() || texts.len() == n {
            Ok(texts)
        } else {
            Err(places.error(
                &[Key::Name("layout"), Key::Name(name)],
                format!(
                    "{} for {}",
                    count(texts.len(), "header", "headers"),
                    count(n, what, &format!("{what}s"))
                ),
            ))
        }
    };
    Ok(Plan {
        columns,
        column_headers: headers("column_headers", &layout.column_headers, columns, "column")?,
        row_headers: headers("row_headers", &layout.row_headers, rows, "row")?,
        panels,
    })
}

/// A `set` key must be a dotted path into a panel's own document.
fn check_key(key: &str, places: &Places<'_>, at: &[Key]) -> Result<(), Diagnostic> {
    if key.is_empty() || key.split('.').any(str::is_empty) {
        return Err(places
            .error(at, format!("`{key}` is not a dotted key path"))
            .with_help(Some(KEY_PATH_HELP.to_owned())));
    }
    let first = key.split('.').next().unwrap_or("");
    if SHEET_KEYS.contains(&first) || (first == "title" && key != "title") {
        return Err(places.error(
            at,
            format!("`{first}` belongs to the whole sheet; a panel cannot set it"),
        ));
    }
    Ok(())
}

/// The replacements of each value of a sweep axis.
fn axis_overrides(
    axis: &SweepAxis,
    name: &'static str,
    places: &Places<'_>,
) -> Result<Vec<Vec<Override>>, Diagnostic> {
    let keys = axis.set.paths();
    let set_at = |j: Option<usize>| {
        let mut at = vec![Key::Name("sweep"), Key::Name(name), Key::Name("set")];
        at.extend(j.map(Key::Index));
        at
    };
    let several = matches!(axis.set, super::SweepKeys::Many(_));
    if keys.is_empty() {
        return Err(places.error(&set_at(None), "name at least one key to set"));
    }
    for (j, key) in keys.iter().enumerate() {
        check_key(key, places, &set_at(several.then_some(j)))?;
    }
    if axis.values.is_empty() {
        return Err(places.error(
            &[Key::Name("sweep"), Key::Name(name), Key::Name("values")],
            "give at least one value",
        ));
    }
    let owner = format!("the {name}");
    axis.values
        .iter()
        .enumerate()
        .map(|(i, value)| {
            let value_at = vec![
                Key::Name("sweep"),
                Key::Name(name),
                Key::Name("values"),
                Key::Index(i),
            ];
            if !several {
                return Ok(vec![Override {
                    key: keys[0].clone(),
                    value: value.clone(),
                    written_at: value_at,
                    declared_at: set_at(None),
                    owner: owner.clone(),
                }]);
            }
            match value {
                toml::Value::Array(parts) if parts.len() == keys.len() => Ok(keys
                    .iter()
                    .zip(parts)
                    .enumerate()
                    .map(|(j, (key, part))| {
                        let mut written_at = value_at.clone();
                        written_at.push(Key::Index(j));
                        Override {
                            key: key.clone(),
                            value: part.clone(),
                            written_at,
                            declared_at: set_at(Some(j)),
                            owner: owner.clone(),
                        }
                    })
                    .collect()),
                other => {
                    let found = match other {
                        toml::Value::Array(parts) => {
                            format!("a list of {}", count(parts.len(), "value", "values"))
                        }
                        _ => "1 value".to_owned(),
                    };
                    Err(places
                        .error(
                            &value_at,
                            format!(
                                "`set` names {} keys, so each value is a list of {} values, \
                                 one per key; this is {found}",
                                keys.len(),
                                keys.len()
                            ),
                        )
                        .with_field(format!("sweep.{name}.values.{i}")))
                }
            }
        })
        .collect()
}

/// Places the panels on a grid with the sheet title, captions and headers.
fn arrange(diagram: &Diagram, layout: &Layout, figures: Vec<crate::Figure>, plan: &Plan) -> Sheet {
    let panel = figures.first().map_or(Vec2::ONE, |f| f.size);
    let background = figures.first().and_then(|f| f.background);
    let columns = plan.columns.max(1);
    let rows = figures.len().div_ceil(columns);
    let caption_size = layout.caption_size.clamp(4.0, 200.0) as f32;
    let gap = layout.gap.clamp(0.0, 1000.0) as f32;
    let text = Color::rgb(0x22, 0x22, 0x22);
    let column_headers = &plan.column_headers;
    let row_headers = &plan.row_headers;
    let title_height = if diagram.title.is_some() {
        caption_size * 2.4
    } else {
        0.0
    };
    let header_height = if column_headers.is_empty() {
        0.0
    } else {
        caption_size * 1.8
    };
    // Row headers widen the grid, up to a limit: a longer one (an edited value's, which
    // changes as a light is dragged) is set smaller, so the panels do not move.
    let row_header_limit = panel.x * 0.75;
    let row_header_space = row_headers
        .iter()
        .map(|t| text_width(t, FontStyle::Sans, caption_size))
        .fold(0.0, f32::max)
        .min(row_header_limit);
    let row_header_width = row_header_space
        + if row_headers.is_empty() {
            0.0
        } else {
            caption_size
        };
    let caption_height = if plan.panels.iter().any(|p| p.caption.is_some()) {
        caption_size * 1.9
    } else {
        0.0
    };
    let cell = Vec2::new(panel.x + gap, panel.y + caption_height + gap);
    let grid_width = row_header_width + cell.x * columns as f32 + gap;
    let title_size = caption_size * 1.25;
    let title_width = diagram.title.as_deref().map_or(0.0, |t| {
        text_width(t, FontStyle::SansBold, title_size) + 4.0 * gap
    });
    // A title wider than the grid widens the sheet; the grid stays centred.
    let indent = ((title_width - grid_width) * 0.5).max(0.0);
    let grid_origin = Vec2::new(
        indent + gap + row_header_width,
        gap + title_height + header_height,
    );
    let size = grid_origin + Vec2::new(cell.x * columns as f32 + indent, cell.y * rows as f32);
    let mut labels = Vec::new();
    let label = |text_: &str, at: Vec2, font: FontStyle, size: f32, anchor: Anchor| Label {
        text: text_.to_owned(),
        at,
        size,
        font,
        anchor,
        color: text,
    };
    // Headers and captions are set smaller where they would be wider than their space.
    let fitted = |text_: &str, space: f32| {
        let width = text_width(text_, FontStyle::Sans, caption_size);
        if width > space {
            caption_size * space / width
        } else {
            caption_size
        }
    };
    if let Some(title) = &diagram.title {
        labels.push(label(
            title,
            Vec2::new(size.x * 0.5, gap + caption_size * 1.6),
            FontStyle::SansBold,
            caption_size * 1.25,
            Anchor::BaselineCenter,
        ));
    }
    for (c, h) in column_headers.iter().enumerate().take(columns) {
        let x = grid_origin.x + cell.x * c as f32 + panel.x * 0.5;
        labels.push(label(
            h,
            Vec2::new(x, grid_origin.y - caption_size * 0.6),
            FontStyle::Sans,
            fitted(h, panel.x + gap),
            Anchor::BaselineCenter,
        ));
    }
    for (r, h) in row_headers.iter().enumerate().take(rows) {
        let y = grid_origin.y + cell.y * r as f32 + panel.y * 0.5;
        let lines = panel.y / (caption_size * LINE_PITCH);
        let h = wrapped(h, row_header_space, caption_size, lines);
        labels.push(label(
            &h,
            Vec2::new(grid_origin.x - caption_size * 0.5, y),
            FontStyle::Sans,
            fitted(&h, row_header_space),
            Anchor::CenterRight,
        ));
    }
    let mut panels = Vec::with_capacity(figures.len());
    for (i, (figure, plan)) in figures.into_iter().zip(&plan.panels).enumerate() {
        let origin =
            grid_origin + Vec2::new(cell.x * (i % columns) as f32, cell.y * (i / columns) as f32);
        if let Some(caption) = &plan.caption {
            let at = origin + Vec2::new(panel.x * 0.5, panel.y + caption_size * 1.3);
            labels.push(label(
                caption,
                at,
                FontStyle::Sans,
                fitted(caption, panel.x + gap),
                Anchor::BaselineCenter,
            ));
        }
        panels.push(PlacedPanel { origin, figure });
    }
    Sheet {
        size,
        background,
        panels,
        labels,
    }
}

/// A row header that would be set smaller than [`WRAP_BELOW`] of `size` to fit `space`,
/// broken at spaces onto at most [`MAX_HEADER_LINES`] lines and at most `lines`: lines as
/// wide as `space` if that is enough, else as narrow as the number of lines allows. An
/// edited value's header, such as `direction = [-0.059, -0.144, -0.988]`, then keeps a
/// readable size.
fn wrapped(text: &str, space: f32, size: f32, lines: f32) -> String {
    let width = |t: &str| text_width(t, FontStyle::Sans, size);
    let whole = width(text);
    let most = (lines.floor() as usize).min(MAX_HEADER_LINES);
    if whole * WRAP_BELOW <= space || most < 2 || !text.contains(' ') {
        return text.to_owned();
    }
    // Greedy lines no wider than `limit` (a word wider than that gets one of its own).
    let wrap = |limit: f32| {
        let mut out: Vec<String> = Vec::new();
        for word in text.split(' ') {
            match out.last_mut() {
                Some(line) if width(&format!("{line} {word}")) <= limit => {
                    line.push(' ');
                    line.push_str(word);
                }
                _ => out.push(word.to_owned()),
            }
        }
        out
    };
    // Wider lines until they are few enough: at the whole text's width there is one.
    let mut limit = space.max(whole / 64.0);
    loop {
        let out = wrap(limit);
        if out.len() <= most || limit >= whole {
            return out.join("\n");
        }
        limit = (limit * 1.05).min(whole);
    }
}

/// How much smaller than the caption size a row header may be set before it is wrapped.
const WRAP_BELOW: f32 = 0.8;

/// The most lines a row header is wrapped onto.
const MAX_HEADER_LINES: usize = 3;

/// The header of each value of an axis: its `labels` entry, or `label` with `{}` filled.
pub(super) fn axis_headers(axis: &SweepAxis) -> Vec<String> {
    axis.values
        .iter()
        .enumerate()
        .map(|(i, v)| {
            axis.labels
                .as_ref()
                .and_then(|l| l.get(i).cloned())
                .unwrap_or_else(|| header_text(axis, v))
        })
        .collect()
}

/// `label` with `{}` replaced by the value (all values, with several keys) and `{0}`,
/// `{1}`, … by each value of a several-key axis.
fn header_text(axis: &SweepAxis, value: &toml::Value) -> String {
    let template = axis.label.as_deref().unwrap_or("{}");
    match (&axis.set, value) {
        (super::SweepKeys::Many(_), toml::Value::Array(parts)) => {
            let mut text = template.replace(
                "{}",
                &parts.iter().map(value_text).collect::<Vec<_>>().join(", "),
            );
            for (j, part) in parts.iter().enumerate() {
                text = text.replace(&format!("{{{j}}}"), &value_text(part));
            }
            text
        }
        _ => template.replace("{}", &value_text(value)),
    }
}

/// The value at a dotted path of a table, if there is one.
fn get_dotted<'t>(table: &'t toml::Table, key: &str) -> Option<&'t toml::Value> {
    let mut parts = key.split('.');
    let mut current = table.get(parts.next()?)?;
    for part in parts {
        current = match current {
            toml::Value::Table(t) => t.get(part)?,
            toml::Value::Array(a) => a.get(part.parse::<usize>().ok()?)?,
            _ => return None,
        };
    }
    Some(current)
}

/// Whether the value read back is the value set: numbers by value (5 and 5.0 agree),
/// tables by the keys that were set.
fn same_value(set: &toml::Value, read: &toml::Value) -> bool {
    use toml::Value::{Array, Float, Integer, Table};
    match (set, read) {
        (Integer(a), Float(b)) | (Float(b), Integer(a)) => (*a as f64) == *b,
        (Float(a), Float(b)) => a == b || (a.is_nan() && b.is_nan()),
        (Array(a), Array(b)) => {
            a.len() == b.len() && a.iter().zip(b).all(|(x, y)| same_value(x, y))
        }
        (Table(a), Table(b)) => a
            .iter()
            .all(|(k, v)| b.get(k).is_some_and(|w| same_value(v, w))),
        // A preset name reached into becomes `{ preset = name }`.
        (toml::Value::String(name), Table(b)) => {
            b.get("preset").and_then(toml::Value::as_str) == Some(name)
        }
        (a, b) => a == b,
    }
}

/// Replaces the value at a dotted path (`objects.0.material.shininess`). Missing table
/// keys are created; list elements must exist. A preset name on the way
/// (`material = "gold"`) becomes `{ preset = "gold" }`, so its fields can be set.
fn set_dotted(table: &mut toml::Table, key: &str, value: toml::Value) -> Result<(), String> {
    let parts: Vec<&str> = key.split('.').collect();
    let (last, walk) = parts
        .split_last()
        .ok_or_else(|| "empty key path".to_owned())?;
    let mut current = TableOrArray::Table(table);
    let mut so_far: Vec<&str> = Vec::new();
    for part in walk {
        so_far.push(part);
        current = current.child(part, &so_far)?;
    }
    so_far.push(last);
    current.assign(last, value, &so_far)
}

enum TableOrArray<'a> {
    Table(&'a mut toml::Table),
    Array(&'a mut Vec<toml::Value>),
}

/// The element at `part` of a list, or why there is none.
fn element<'v>(
    list: &'v mut [toml::Value],
    part: &str,
    so_far: &[&str],
) -> Result<&'v mut toml::Value, String> {
    let here = so_far.join(".");
    let parent = so_far[..so_far.len() - 1].join(".");
    let len = list.len();
    let index: usize = part.parse().map_err(|_| {
        format!("`{parent}` is a list: give an index from 0, such as `{parent}.0`, not `{part}`")
    })?;
    list.get_mut(index).ok_or_else(|| {
        let name = parent.rsplit('.').next().unwrap_or(&parent);
        let what = match name.strip_suffix('s') {
            Some(one) if !one.is_empty() => count(len, one, name),
            _ => count(len, "entry", "entries"),
        };
        let valid = match len {
            0 => String::new(),
            1 => format!(" (`{parent}.0`)"),
            n => format!(" (`{parent}.0` to `{parent}.{}`)", n - 1),
        };
        format!("there is no `{here}`: `{parent}` has {what}{valid}")
    })
}

impl<'a> TableOrArray<'a> {
    fn child(self, part: &str, so_far: &[&str]) -> Result<TableOrArray<'a>, String> {
        let value = match self {
            Self::Table(t) => t
                .entry(part.to_owned())
                .or_insert_with(|| toml::Value::Table(toml::Table::new())),
            Self::Array(a) => element(a, part, so_far)?,
        };
        if let toml::Value::String(name) = value
            && schema()
                .fields(&schema_path(so_far.iter().copied()))
                .contains(&"preset")
        {
            let mut table = toml::Table::new();
            table.insert("preset".to_owned(), toml::Value::String(name.clone()));
            *value = toml::Value::Table(table);
        }
        match value {
            toml::Value::Table(t) => Ok(Self::Table(t)),
            toml::Value::Array(a) => Ok(Self::Array(a)),
            _ => Err(format!(
                "`{}` is a single value, not a table or list; set it whole",
                so_far.join(".")
            )),
        }
    }

    fn assign(self, last: &str, value: toml::Value, so_far: &[&str]) -> Result<(), String> {
        match self {
            Self::Table(t) => {
                t.insert(last.to_owned(), value);
                Ok(())
            }
            Self::Array(a) => {
                *element(a, last, so_far)? = value;
                Ok(())
            }
        }
    }
}
