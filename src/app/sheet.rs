//! Editing one panel of a sheet. A diagram with `[[panels]]` or a `[sweep]` is a base
//! document plus, per panel, a few replaced keys ([`diagram::panel_documents`]). The
//! controls edit one panel's whole document; [`write_back`] turns that edit into an edit
//! of the file: a key the panel replaces changes in the panel's `set` table (or the
//! sweep's value for that panel), every other key changes in the base document, so in
//! every panel that does not replace it. A one-panel diagram is simply replaced. Headers
//! and captions written for values the edit changed are replaced by text that names the
//! new values ([`diagram::replace_stale_texts`]).

use serde::Deserialize;
use toml::Value;

use crate::diagram::{self, Diagram, Key, PanelDocument};

/// One step of a key path: a table key or an array index.
#[derive(Clone, Debug, PartialEq)]
enum Step {
    Key(String),
    Index(usize),
}

/// The documents of `doc`'s panels (see [`diagram::panel_documents`]).
pub fn panels(doc: &Diagram) -> Result<Vec<PanelDocument>, String> {
    diagram::panel_documents(doc)
}

/// Whether `doc` has several panels (or a sweep).
pub fn is_sheet(doc: &Diagram) -> bool {
    !doc.panels.is_empty() || doc.sweep.is_some()
}

/// The sheet document after `panel` (one of [`panels`] of `doc`) was edited into
/// `edited` (see the module docs). Fails, leaving `doc` as it was, when the edit cannot
/// be written so that the panel reads back as `edited`.
pub fn write_back(
    doc: &Diagram,
    panel: &PanelDocument,
    edited: &Diagram,
) -> Result<Diagram, String> {
    let keep_sheet = |mut base: Diagram, sheet: &Diagram| {
        base.title = sheet.title.clone();
        base.layout = sheet.layout.clone();
        base.panels = sheet.panels.clone();
        base.sweep = sheet.sweep.clone();
        base
    };
    if !is_sheet(doc) {
        let mut result = keep_sheet(edited.clone(), doc);
        diagram::replace_stale_texts(doc, &mut result, [&[], &[]])?;
        return Ok(result);
    }
    let to_value = |d: &Diagram| Value::try_from(d).map_err(|e| e.to_string());
    let old = to_value(&panel.document)?;
    let new = to_value(edited)?;
    let mut changes = Vec::new();
    diff(&old, &new, &mut Vec::new(), &mut changes);
    let base_before = to_value(&Diagram {
        title: None,
        layout: None,
        panels: Vec::new(),
        sweep: None,
        ..doc.clone()
    })?;
    let mut base = base_before.clone();
    let mut sheet = doc.clone();
    for (path, value) in changes {
        let dotted = dotted(&path);
        let covering = panel
            .overrides
            .iter()
            .find(|o| dotted == o.key || dotted.starts_with(&format!("{}.", o.key)));
        if let Some(o) = covering {
            match lookup(&new, &o.key) {
                Some(v) => set_override(&mut sheet, &o.written_at, v.clone())?,
                None => remove_override(&mut sheet, &o.written_at, &o.key)?,
            }
            continue;
        }
        let mut value = value;
        if let Some(v) = &mut value {
            // The new value replaces a whole table or list that holds keys this panel
            // replaces: those keep the base's values (the panel's stay in its overrides).
            for o in &panel.overrides {
                if let Some(rest) = o.key.strip_prefix(&format!("{dotted}.")) {
                    let original = lookup(&base_before, &o.key).cloned();
                    set_dotted(v, rest, original)?;
                }
            }
        }
        set_path(&mut base, &path, value)?;
    }
    let base = Diagram::deserialize(base).map_err(|e| e.message().to_owned())?;
    let mut result = keep_sheet(base, &sheet);
    let (before, after) = (panels(doc)?, panels(&result)?);
    let index = before
        .iter()
        .position(|p| p == panel)
        .ok_or("the panel is not one of this sheet's")?;
    match after.get(index) {
        Some(p) if &p.document == edited => {}
        _ => return Err("this change cannot be written into the sheet's panels".to_owned()),
    }
    diagram::replace_stale_texts(doc, &mut result, [&before, &after])?;
    Ok(result)
}

/// The changes from `old` to `new` as key paths with the new value (`None`: removed).
/// Lists of different lengths change as a whole.
fn diff(old: &Value, new: &Value, path: &mut Vec<Step>, out: &mut Vec<(Vec<Step>, Option<Value>)>) {
    match (old, new) {
        (Value::Table(a), Value::Table(b)) => {
            for (key, va) in a {
                path.push(Step::Key(key.clone()));
                match b.get(key) {
                    Some(vb) => diff(va, vb, path, out),
                    None => out.push((path.clone(), None)),
                }
                path.pop();
            }
            for (key, vb) in b {
                if !a.contains_key(key) {
                    path.push(Step::Key(key.clone()));
                    out.push((path.clone(), Some(vb.clone())));
                    path.pop();
                }
            }
        }
        (Value::Array(a), Value::Array(b)) if a.len() == b.len() => {
            for (i, (va, vb)) in a.iter().zip(b).enumerate() {
                path.push(Step::Index(i));
                diff(va, vb, path, out);
                path.pop();
            }
        }
        _ if old != new => out.push((path.clone(), Some(new.clone()))),
        _ => {}
    }
}

/// `objects.0.material` for a key path.
fn dotted(path: &[Step]) -> String {
    path.iter()
        .map(|s| match s {
            Step::Key(k) => k.clone(),
            Step::Index(i) => i.to_string(),
        })
        .collect::<Vec<_>>()
        .join(".")
}

/// The value at a dotted key path.
fn lookup<'a>(value: &'a Value, dotted: &str) -> Option<&'a Value> {
    dotted.split('.').try_fold(value, |v, part| match v {
        Value::Table(t) => t.get(part),
        Value::Array(a) => a.get(part.parse::<usize>().ok()?),
        _ => None,
    })
}

/// Sets (or with `None` removes) the value at a key path, creating missing tables.
fn set_path(root: &mut Value, path: &[Step], value: Option<Value>) -> Result<(), String> {
    let Some((last, walk)) = path.split_last() else {
        return Err("empty key path".to_owned());
    };
    let mut current = root;
    for step in walk {
        current = match (current, step) {
            (Value::Table(t), Step::Key(k)) => t
                .entry(k.clone())
                .or_insert_with(|| Value::Table(toml::Table::new())),
            (Value::Array(a), Step::Index(i)) => a
                .get_mut(*i)
                .ok_or_else(|| format!("`{}`: no such entry", dotted(path)))?,
            _ => return Err(format!("`{}` does not fit the document", dotted(path))),
        };
    }
    match (current, last, value) {
        (Value::Table(t), Step::Key(k), Some(v)) => {
            t.insert(k.clone(), v);
        }
        (Value::Table(t), Step::Key(k), None) => {
            t.remove(k);
        }
        (Value::Array(a), Step::Index(i), Some(v)) if *i < a.len() => a[*i] = v,
        _ => return Err(format!("`{}` cannot be changed there", dotted(path))),
    }
    Ok(())
}

/// [`set_path`] for a dotted key path inside `root` (numbers index lists).
fn set_dotted(root: &mut Value, dotted: &str, value: Option<Value>) -> Result<(), String> {
    let mut path = Vec::new();
    let mut current = Some(&*root);
    for part in dotted.split('.') {
        let step = match (current, part.parse::<usize>()) {
            (Some(Value::Array(_)), Ok(i)) => Step::Index(i),
            _ => Step::Key(part.to_owned()),
        };
        current = current.and_then(|v| match (v, &step) {
            (Value::Table(t), Step::Key(k)) => t.get(k),
            (Value::Array(a), Step::Index(i)) => a.get(*i),
            _ => None,
        });
        path.push(step);
    }
    if value.is_none() && current.is_none() {
        return Ok(());
    }
    set_path(root, &path, value)
}

/// Writes a panel's replaced value where the file holds it.
fn set_override(sheet: &mut Diagram, written_at: &[Key], value: Value) -> Result<(), String> {
    match written_at {
        [
            Key::Name("panels"),
            Key::Index(i),
            Key::Name("set"),
            Key::Text(key),
        ] => {
            let panel = sheet.panels.get_mut(*i).ok_or("no such panel")?;
            panel.set.insert(key.clone(), value);
        }
        [
            Key::Name("sweep"),
            Key::Name(axis),
            Key::Name("values"),
            Key::Index(i),
        ] => {
            let sweep = sheet.sweep.as_mut().ok_or("no sweep")?;
            let axis = match *axis {
                "columns" => sweep.columns.as_mut(),
                _ => sweep.rows.as_mut(),
            }
            .ok_or("no such sweep axis")?;
            *axis.values.get_mut(*i).ok_or("no such sweep value")? = value;
        }
        _ => return Err("the panel's key is written in an unknown place".to_owned()),
    }
    Ok(())
}

/// Drops a panel's replaced key (a `set` entry; a sweep value cannot be dropped).
fn remove_override(sheet: &mut Diagram, written_at: &[Key], key: &str) -> Result<(), String> {
    match written_at {
        [
            Key::Name("panels"),
            Key::Index(i),
            Key::Name("set"),
            Key::Text(k),
        ] => {
            if let Some(panel) = sheet.panels.get_mut(*i) {
                panel.set.remove(k);
            }
            Ok(())
        }
        _ => Err(format!(
            "`{key}` is what the sweep varies; it cannot be removed from one panel"
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diagram::parse;
    use std::path::Path;

    const SWEEP: &str = r#"
[canvas]
width = 200
height = 150
[[lights]]
type = "point"
position = [2.0, 2.0, 4.0]
[[objects]]
mesh = { sphere = { stacks = 8, slices = 16 } }
material = { ambient = [0.1, 0.1, 0.1], diffuse = [0.7, 0.5, 0.2], specular = [0.5, 0.5, 0.5], shininess = 10.0 }
[sweep.columns]
set = "objects.0.material.shininess"
values = [5, 20, 80]
label = "n = {}"
"#;

    fn sweep() -> Diagram {
        parse(SWEEP, Path::new("sweep.toml")).unwrap()
    }

    #[test]
    fn a_swept_key_changes_only_that_panels_value() {
        let doc = sweep();
        let panels = panels(&doc).unwrap();
        assert_eq!(panels.len(), 3);
        let mut edited = panels[1].document.clone();
        let crate::diagram::MaterialSpec::Custom(material) = &mut edited.objects[0].material else {
            panic!("{:?}", edited.objects[0].material);
        };
        assert_eq!(material.shininess, 20.0);
        material.shininess = 33.0;
        let written = write_back(&doc, &panels[1], &edited).unwrap();
        let values = &written
            .sweep
            .as_ref()
            .unwrap()
            .columns
            .as_ref()
            .unwrap()
            .values;
        assert_eq!(values[1].as_float(), Some(33.0));
        assert_eq!(values[0].as_integer(), Some(5));
        assert_eq!(written.objects, doc.objects, "the base is untouched");
    }

    #[test]
    fn a_shared_key_changes_in_the_base_and_every_panel() {
        let doc = sweep();
        let panels = panels(&doc).unwrap();
        let mut edited = panels[2].document.clone();
        edited.lights[0].position = Some([-1.0, 0.5, 3.0]);
        edited.camera.eye = [0.0, 1.0, 5.0];
        let written = write_back(&doc, &panels[2], &edited).unwrap();
        assert_eq!(written.lights[0].position, Some([-1.0, 0.5, 3.0]));
        assert_eq!(written.camera.eye, [0.0, 1.0, 5.0]);
        assert_eq!(written.sweep, doc.sweep);
        for p in super::panels(&written).unwrap() {
            assert_eq!(p.document.lights[0].position, Some([-1.0, 0.5, 3.0]));
        }
    }

    #[test]
    fn adding_a_light_keeps_the_other_panels_replacements() {
        let text = r#"
[[lights]]
type = "point"
position = [2.0, 2.0, 4.0]
[[objects]]
mesh = "cube"
[[panels]]
caption = "red"
set = { "lights.0.diffuse" = [1.0, 0.0, 0.0] }
[[panels]]
caption = "white"
"#;
        let doc = parse(text, Path::new("panels.toml")).unwrap();
        let panels = panels(&doc).unwrap();
        let mut edited = panels[0].document.clone();
        let mut light = edited.lights[0].clone();
        light.position = Some([-2.0, 2.0, 4.0]);
        light.diffuse = None;
        edited.lights.push(light);
        let written = write_back(&doc, &panels[0], &edited).unwrap();
        assert_eq!(written.lights.len(), 2);
        assert_eq!(
            written.lights[0].diffuse, None,
            "panel 1's red stays its own"
        );
        assert_eq!(written.panels, doc.panels);
        let again = super::panels(&written).unwrap();
        assert_eq!(again[1].document.lights[0].diffuse, None);
        assert_eq!(again[0].document.lights[0].diffuse, Some([1.0, 0.0, 0.0]));
    }

    #[test]
    fn removing_a_swept_key_is_refused() {
        let text = SWEEP
            .replace(
                "set = \"objects.0.material.shininess\"\nvalues = [5, 20, 80]",
                "set = \"objects.0.levels\"\nvalues = [2, 3, 4]",
            )
            .replace("[sweep.columns]", "shading = \"toon\"\n[sweep.columns]");
        let doc = parse(&text, Path::new("toon.toml")).unwrap();
        let panels = panels(&doc).unwrap();
        let mut edited = panels[0].document.clone();
        crate::app::edit::set_shading(&mut edited.objects[0], crate::diagram::ShadingSpec::Phong);
        assert!(write_back(&doc, &panels[0], &edited).is_err());
    }

    /// The texts a sheet draws (its title, headers and captions), when it resolves.
    fn try_sheet_texts(doc: &Diagram) -> Option<Vec<String>> {
        let source = toml::to_string(doc).unwrap();
        let path = Path::new("diagrams/edited.toml");
        let sheet =
            crate::diagram::resolve_sheet(doc, &source, path, &crate::diagram::bundled::Bundled);
        Some(sheet.ok()?.labels.into_iter().map(|l| l.text).collect())
    }

    fn sheet_texts(doc: &Diagram) -> Vec<String> {
        try_sheet_texts(doc).unwrap()
    }

    /// `panel`'s document with `key` set to `value`.
    fn edited(panel: &PanelDocument, key: &str, value: Value) -> Diagram {
        let mut table = Value::try_from(&panel.document).unwrap();
        set_dotted(&mut table, key, Some(value)).unwrap();
        Diagram::deserialize(table).unwrap()
    }

    fn bundled(name: &str) -> Diagram {
        let (path, source) = crate::diagram::bundled::diagram(name).unwrap();
        parse(source, Path::new(&path)).unwrap()
    }

    #[test]
    fn an_edited_sweep_value_is_headed_by_the_new_value() {
        let doc = bundled("gouraud-mesh-resolution");
        let panels = panels(&doc).unwrap();
        let mesh = toml::toml! { sphere = { stacks = 110, slices = 12 } };
        let written = write_back(
            &doc,
            &panels[0],
            &edited(&panels[0], "objects.0.mesh", Value::Table(mesh)),
        )
        .unwrap();
        let texts = sheet_texts(&written);
        assert!(
            texts.contains(&"mesh = sphere (slices = 12, stacks = 110)".to_owned()),
            "{texts:?}"
        );
        assert!(!texts.contains(&"6 × 12".to_owned()), "{texts:?}");
        for kept in ["12 × 24", "24 × 48", "96 × 192"] {
            assert!(texts.contains(&kept.to_owned()), "{kept} in {texts:?}");
        }
    }

    #[test]
    fn a_dragged_swept_light_is_headed_by_its_direction() {
        let doc = bundled("diffuse-only");
        let panels = panels(&doc).unwrap();
        let mut moved = panels[2].document.clone();
        moved.lights[0].direction = Some([0.25, -0.5, -0.75]);
        let written = write_back(&doc, &panels[2], &moved).unwrap();
        let texts = sheet_texts(&written);
        assert!(
            texts.contains(&"direction = [0.25, -0.5, -0.75]".to_owned()),
            "{texts:?}"
        );
        assert!(texts.contains(&"light upper right".to_owned()), "{texts:?}");
        assert!(!texts.contains(&"light behind, from the left".to_owned()));
    }

    #[test]
    fn a_panel_whose_caption_names_an_edited_value_is_captioned_anew() {
        let doc = bundled("materials-lecture");
        let panels = panels(&doc).unwrap();
        let gold = &panels[0];
        assert!(gold.overrides.is_empty(), "Gold is the base's material");
        let written = write_back(
            &doc,
            gold,
            &edited(gold, "objects.0.material", Value::from("silver")),
        )
        .unwrap();
        assert_eq!(
            written.panels[0].caption.as_deref(),
            Some("material = silver")
        );
        assert_eq!(written.panels[1..], doc.panels[1..]);
        let texts = sheet_texts(&written);
        assert!(!texts.contains(&"Gold".to_owned()), "{texts:?}");
        assert!(texts.contains(&"Copper".to_owned()), "{texts:?}");
    }

    #[test]
    fn a_label_that_describes_an_edited_value_names_the_new_value() {
        let doc = bundled("flat-gouraud-phong");
        let panels = panels(&doc).unwrap();
        let texts = |d: &Diagram| d.labels.iter().map(|l| l.text.clone()).collect::<Vec<_>>();
        let mut moved = panels[0].document.clone();
        moved.lights[1].position = Some([-2.0, 1.0, 8.0]);
        let written = write_back(&doc, &panels[0], &moved).unwrap();
        assert_eq!(
            texts(&written),
            texts(&doc),
            "the light is not what they describe"
        );
        let written = write_back(
            &doc,
            &panels[0],
            &edited(&panels[0], "objects.1.shading", Value::from("phong")),
        )
        .unwrap();
        assert_eq!(
            texts(&written),
            [
                "flat: one colour per face",
                "shading = phong",
                "Phong: lit at every pixel"
            ]
        );
        let figure = crate::diagram::resolve(
            &written,
            Path::new("diagrams"),
            &crate::diagram::bundled::Bundled,
        )
        .unwrap();
        assert_eq!(
            figure.objects[1].shading,
            crate::display::ShadingMode::Phong
        );
        assert_eq!(figure.labels[1].text, "shading = phong");
    }

    #[test]
    fn edits_of_what_no_panel_varies_keep_every_text() {
        for name in ["ambient-ka", "diffuse-only", "gouraud-mesh-resolution"] {
            let doc = bundled(name);
            let panels = panels(&doc).unwrap();
            let mut moved = panels[1].document.clone();
            moved.camera.eye[0] += 0.5;
            let written = write_back(&doc, &panels[1], &moved).unwrap();
            assert_eq!(written.panels, doc.panels, "{name}");
            assert_eq!(written.sweep, doc.sweep, "{name}");
        }
    }

    /// Every bundled sheet, every panel, every key it replaces: set to another panel's
    /// value, exactly the header or caption over that panel changes (none when it has
    /// none), and it names the key.
    #[test]
    fn editing_any_panels_value_rewrites_exactly_the_text_written_for_it() {
        let mut edits = 0;
        for name in crate::diagram::bundled::names() {
            let doc = bundled(name);
            if !is_sheet(&doc) {
                continue;
            }
            let templated = doc.sweep.as_ref().is_some_and(|s| {
                [&s.columns, &s.rows]
                    .into_iter()
                    .flatten()
                    .any(|a| a.labels.is_none())
            });
            let before = sheet_texts(&doc);
            let panels = panels(&doc).unwrap();
            for (i, panel) in panels.iter().enumerate() {
                for o in &panel.overrides {
                    let mine = lookup(&Value::try_from(&panel.document).unwrap(), &o.key).cloned();
                    let Some(other) = panels.iter().find_map(|p| {
                        let v = lookup(&Value::try_from(&p.document).unwrap(), &o.key).cloned();
                        (v != mine).then_some(v).flatten()
                    }) else {
                        continue;
                    };
                    let written = write_back(&doc, panel, &edited(panel, &o.key, other)).unwrap();
                    let Some(after) = try_sheet_texts(&written) else {
                        // Another panel's value does not fit this one (a spot's exponent
                        // on a point light): the app shows the error instead.
                        continue;
                    };
                    assert_eq!(before.len(), after.len(), "{name} panel {i} {}", o.key);
                    let changed: Vec<_> =
                        before.iter().zip(&after).filter(|(b, a)| b != a).collect();
                    let texts_written = doc.sweep.is_some() || doc.panels[i].caption.is_some();
                    assert_eq!(
                        changed.len(),
                        usize::from(texts_written),
                        "{name} panel {i} {}: {changed:?}",
                        o.key
                    );
                    if !texts_written {
                        continue;
                    }
                    let leaf = o.key.rsplit('.').find(|p| p.parse::<usize>().is_err());
                    if !templated {
                        assert!(
                            // Long headers are wrapped at spaces.
                            (changed[0].1.replace('\n', " "))
                                .contains(&format!("{} = ", leaf.unwrap())),
                            "{name} panel {i}: {changed:?}"
                        );
                    }
                    edits += 1;
                }
            }
        }
        assert!(edits > 40, "{edits} edits");
    }
}
