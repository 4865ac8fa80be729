//! Multi-panel diagrams: `[[panels]]` and `[sweep]` expand into one document per panel
//! (the base document with some keys replaced), each resolved into a figure and placed on
//! a [`Sheet`] with captions and headers.

use std::path::Path;

use glam::Vec2;
use serde::Deserialize;

use super::error::Diagnostic;
use super::format::{Diagram, Layout, SweepAxis};
use super::resolve::{FileSource, Key, resolve};
use super::span_of;
use crate::display::{Anchor, Color, FontStyle, text_width};
use crate::figure::Label;
use crate::sheet::{PlacedPanel, Sheet};

/// Largest number of panels in one diagram.
pub const MAX_PANELS: usize = 256;

/// One replaced key of a panel and where in the file it was written.
struct Override {
    key: String,
    value: toml::Value,
    written_at: Vec<Key>,
}

/// A panel to build: its replacements and texts.
struct PanelPlan {
    overrides: Vec<Override>,
    caption: Option<String>,
    title: Option<String>,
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
    let base_table = toml::Table::try_from(&base).map_err(|e| e.to_string())?;
    let (plans, _, _) = plan(diagram);
    plans
        .into_iter()
        .map(|plan| {
            let mut table = base_table.clone();
            for o in &plan.overrides {
                set_dotted(&mut table, &o.key, o.value.clone())?;
            }
            let document = Diagram::deserialize(toml::Value::Table(table))
                .map_err(|e| format!("after replacing keys: {}", e.message()))?;
            Ok(PanelDocument {
                document,
                title: plan.title,
                overrides: plan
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

/// Resolves a diagram with or without panels into a sheet.
pub fn resolve_sheet(
    diagram: &Diagram,
    source: &str,
    path: &Path,
    files: &dyn FileSource,
) -> Result<Sheet, Diagnostic> {
    let at = |keys: &[Key], message: String| {
        Diagnostic::at(path, source, span_of(source, keys).unwrap_or(0..0), message)
    };
    if diagram.panels.is_empty() && diagram.sweep.is_none() {
        if diagram.layout.is_some() {
            return Err(at(
                &[Key::Name("layout")],
                "`[layout]` arranges panels; add `[[panels]]` or a `[sweep]`".into(),
            ));
        }
        return super::resolve_source(diagram, source, path, files).map(Sheet::single);
    }
    if !diagram.panels.is_empty() && diagram.sweep.is_some() {
        return Err(at(
            &[Key::Name("sweep")],
            "use either `[[panels]]` or `[sweep]`, not both".into(),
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
    let (plans, columns_axis, rows_axis) = plan(diagram);
    if plans.len() > MAX_PANELS {
        let key = if diagram.sweep.is_some() {
            "sweep"
        } else {
            "panels"
        };
        return Err(at(
            &[Key::Name(key)],
            format!("{} panels; the limit is {MAX_PANELS}", plans.len()),
        ));
    }
    let base_dir = path.parent().unwrap_or(Path::new(""));
    let mut figures = Vec::with_capacity(plans.len());
    for plan in &plans {
        let mut table = base_table.clone();
        for o in &plan.overrides {
            set_dotted(&mut table, &o.key, o.value.clone()).map_err(|m| at(&o.written_at, m))?;
        }
        let first_written = plan
            .overrides
            .first()
            .map_or(&[][..], |o| &o.written_at[..]);
        let doc = Diagram::deserialize(toml::Value::Table(table)).map_err(|e| {
            at(
                first_written,
                format!("after replacing keys: {}", e.message()),
            )
        })?;
        let mut figure = resolve(&doc, base_dir, files).map_err(|e| {
            if let Some(ext) = &e.external {
                return Diagnostic::at_line(
                    &ext.path,
                    &ext.source,
                    ext.line,
                    ext.column,
                    e.message.clone(),
                );
            }
            let dotted = dotted_path(&e.path);
            let replaced = plan
                .overrides
                .iter()
                .find(|o| dotted.starts_with(&o.key) || o.key.starts_with(&dotted));
            match replaced {
                Some(o) => at(&o.written_at, format!("in this panel: {}", e.message)),
                None => at(&e.path, e.message.clone()),
            }
        })?;
        figure.title = plan.title.clone();
        figures.push(figure);
    }
    Ok(arrange(
        diagram,
        &layout,
        figures,
        &plans,
        columns_axis,
        rows_axis,
    ))
}

/// The panels to build, and the sweep axes whose values become column and row headers.
/// A sweep with only columns that wraps onto several rows labels each panel instead.
fn plan(diagram: &Diagram) -> (Vec<PanelPlan>, Option<&SweepAxis>, Option<&SweepAxis>) {
    if let Some(sweep) = &diagram.sweep {
        let column_values = sweep.columns.as_ref().map_or(1, |a| a.values.len().max(1));
        let row_values = sweep.rows.as_ref().map_or(1, |a| a.values.len().max(1));
        let mut plans = Vec::new();
        for r in 0..row_values {
            for c in 0..column_values {
                let mut overrides = Vec::new();
                for (axis, index, name) in
                    [(&sweep.columns, c, "columns"), (&sweep.rows, r, "rows")]
                {
                    if let Some(axis) = axis
                        && let Some(value) = axis.values.get(index)
                    {
                        overrides.push(Override {
                            key: axis.set.clone(),
                            value: value.clone(),
                            written_at: vec![
                                Key::Name("sweep"),
                                Key::Name(name),
                                Key::Name("values"),
                                Key::Index(index),
                            ],
                        });
                    }
                }
                plans.push(PanelPlan {
                    overrides,
                    caption: None,
                    title: None,
                });
            }
        }
        let wraps = sweep.rows.is_none()
            && diagram
                .layout
                .as_ref()
                .and_then(|l| l.columns)
                .is_some_and(|c| (c as usize) < column_values);
        if let (true, Some(axis)) = (wraps, &sweep.columns) {
            for (plan, text) in plans.iter_mut().zip(axis_headers(axis)) {
                plan.caption = Some(text);
            }
            return (plans, None, None);
        }
        return (plans, sweep.columns.as_ref(), sweep.rows.as_ref());
    }
    let plans = diagram
        .panels
        .iter()
        .enumerate()
        .map(|(i, p)| PanelPlan {
            overrides: p
                .set
                .iter()
                .map(|(key, value)| Override {
                    key: key.clone(),
                    value: value.clone(),
                    written_at: vec![
                        Key::Name("panels"),
                        Key::Index(i),
                        Key::Name("set"),
                        Key::Text(key.clone()),
                    ],
                })
                .collect(),
            caption: p.caption.clone(),
            title: p.title.clone(),
        })
        .collect();
    (plans, None, None)
}

/// Places the panels on a grid with the sheet title, captions and sweep headers.
fn arrange(
    diagram: &Diagram,
    layout: &Layout,
    figures: Vec<crate::Figure>,
    plans: &[PanelPlan],
    columns_axis: Option<&SweepAxis>,
    rows_axis: Option<&SweepAxis>,
) -> Sheet {
    let panel = figures.first().map_or(Vec2::ONE, |f| f.size);
    let background = figures.first().and_then(|f| f.background);
    let columns = layout
        .columns
        .map(|c| c.max(1) as usize)
        .or(columns_axis.map(|a| a.values.len().max(1)))
        .unwrap_or(figures.len())
        .max(1);
    let rows = figures.len().div_ceil(columns);
    let caption_size = layout.caption_size.clamp(4.0, 200.0) as f32;
    let gap = layout.gap.clamp(0.0, 1000.0) as f32;
    let text = Color::rgb(0x22, 0x22, 0x22);
    let header = |axis: Option<&SweepAxis>| -> Vec<String> {
        axis.map(|a| {
            a.values
                .iter()
                .enumerate()
                .map(|(i, v)| {
                    a.labels
                        .as_ref()
                        .and_then(|l| l.get(i).cloned())
                        .unwrap_or_else(|| header_text(a, v))
                })
                .collect()
        })
        .unwrap_or_default()
    };
    let column_headers = header(columns_axis);
    let row_headers = header(rows_axis);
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
    let row_header_width = row_headers
        .iter()
        .map(|t| text_width(t, FontStyle::Sans, caption_size))
        .fold(0.0, f32::max)
        + if row_headers.is_empty() {
            0.0
        } else {
            caption_size
        };
    let caption_height = if plans.iter().any(|p| p.caption.is_some()) {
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
            caption_size,
            Anchor::BaselineCenter,
        ));
    }
    for (r, h) in row_headers.iter().enumerate().take(rows) {
        let y = grid_origin.y + cell.y * r as f32 + panel.y * 0.5;
        labels.push(label(
            h,
            Vec2::new(grid_origin.x - caption_size * 0.5, y),
            FontStyle::Sans,
            caption_size,
            Anchor::CenterRight,
        ));
    }
    let mut panels = Vec::with_capacity(figures.len());
    for (i, (figure, plan)) in figures.into_iter().zip(plans).enumerate() {
        let origin =
            grid_origin + Vec2::new(cell.x * (i % columns) as f32, cell.y * (i / columns) as f32);
        if let Some(caption) = &plan.caption {
            let at = origin + Vec2::new(panel.x * 0.5, panel.y + caption_size * 1.3);
            labels.push(label(
                caption,
                at,
                FontStyle::Sans,
                caption_size,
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

/// The header of each value of an axis: its `labels` entry, or `label` with `{}` filled.
fn axis_headers(axis: &SweepAxis) -> Vec<String> {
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

fn header_text(axis: &SweepAxis, value: &toml::Value) -> String {
    let shown = match value {
        toml::Value::String(s) => s.clone(),
        toml::Value::Float(f) => format!("{f}"),
        other => other.to_string(),
    };
    axis.label.as_deref().unwrap_or("{}").replace("{}", &shown)
}

/// `objects.0.material` for a key path.
fn dotted_path(path: &[Key]) -> String {
    path.iter()
        .map(|k| match k {
            Key::Name(n) => (*n).to_owned(),
            Key::Text(n) => n.clone(),
            Key::Index(i) => i.to_string(),
        })
        .collect::<Vec<_>>()
        .join(".")
}

/// Replaces the value at a dotted path (`objects.0.material.shininess`). Missing table
/// keys are created; array elements must exist.
fn set_dotted(table: &mut toml::Table, key: &str, value: toml::Value) -> Result<(), String> {
    let parts: Vec<&str> = key.split('.').collect();
    if parts.iter().any(|p| p.is_empty()) {
        return Err(format!(
            "`{key}` is not a dotted key path such as \"objects.0.shading\""
        ));
    }
    let (last, walk) = parts
        .split_last()
        .ok_or_else(|| "empty key path".to_owned())?;
    let mut current = TableOrArray::Table(table);
    let mut so_far = String::new();
    for part in walk {
        if !so_far.is_empty() {
            so_far.push('.');
        }
        so_far.push_str(part);
        current = current.child(part, &so_far)?;
    }
    current.assign(last, value, key)
}

enum TableOrArray<'a> {
    Table(&'a mut toml::Table),
    Array(&'a mut Vec<toml::Value>),
}

impl<'a> TableOrArray<'a> {
    fn child(self, part: &str, so_far: &str) -> Result<TableOrArray<'a>, String> {
        let value = match self {
            Self::Table(t) => t
                .entry(part.to_owned())
                .or_insert_with(|| toml::Value::Table(toml::Table::new())),
            Self::Array(a) => {
                let len = a.len();
                let index: usize = part
                    .parse()
                    .map_err(|_| format!("`{so_far}`: expected an index into a list"))?;
                a.get_mut(index)
                    .ok_or_else(|| format!("`{so_far}`: the list has only {len} entries"))?
            }
        };
        match value {
            toml::Value::Table(t) => Ok(Self::Table(t)),
            toml::Value::Array(a) => Ok(Self::Array(a)),
            _ => Err(format!(
                "`{so_far}` is a single value, not a table; replace it whole"
            )),
        }
    }

    fn assign(self, last: &str, value: toml::Value, key: &str) -> Result<(), String> {
        match self {
            Self::Table(t) => {
                t.insert(last.to_owned(), value);
                Ok(())
            }
            Self::Array(a) => {
                let len = a.len();
                let index: usize = last
                    .parse()
                    .map_err(|_| format!("`{key}`: expected an index into a list"))?;
                *a.get_mut(index)
                    .ok_or_else(|| format!("`{key}`: the list has only {len} entries"))? = value;
                Ok(())
            }
        }
    }
}
