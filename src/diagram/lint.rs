//! Warnings: a diagram that resolves and draws, but probably not as its author meant.
//!
//! - a probe whose ray misses every surface (it draws no arrows);
//! - a label that reaches outside the canvas (it is cut off);
//! - a sweep axis with fewer (or more) `labels` than `values`;
//! - a light that lights nothing visible: its diffuse and specular terms stay below half
//!   a colour level on every front-facing surface in view;
//! - a light whose `glyph` is not drawn: it is behind the camera or off the canvas, or
//!   (a point light) the surface hides it;
//! - a label of a one-figure diagram that names an object's shading mode or material
//!   preset but does not say it `describes` it: an edit in the app would leave it
//!   naming the old value.
//!
//! Each warning is reported once, at the key in the file, and says in which panels it
//! holds when a sheet has several.

use std::path::Path;

use glam::{Vec2, Vec3};

use super::error::{Diagnostic, Location};
use super::format::{Diagram, MaterialSpec};
use super::messages::{and_list, count, number32};
use super::resolve::Key;
use super::span_of;
use crate::display::{PathCommand, ShadingMode, Shape, Surface, SurfaceTriangle};
use crate::figure::Figure;
use crate::lighting::{Illumination, LightKind, SurfacePoint, light_terms};
use crate::shading::Lowered;
use crate::sheet::Sheet;

/// The warnings for a resolved `sheet` of `diagram` (whose text is `source`).
pub fn lint(diagram: &Diagram, sheet: &Sheet, source: &str, path: &Path) -> Vec<Diagnostic> {
    let lowered = sheet.lower_panels(&crate::workers::OneThread);
    lint_lowered(diagram, sheet, &lowered, source, path)
}

/// [`lint`] for a sheet whose panels are lowered already (`lowered`, one per panel, in
/// order).
pub(crate) fn lint_lowered(
    diagram: &Diagram,
    sheet: &Sheet,
    lowered: &[Lowered],
    source: &str,
    path: &Path,
) -> Vec<Diagnostic> {
    let at = |keys: &[Key], message: String| {
        Diagnostic::located(
            Location::at(path, source, span_of(source, keys).unwrap_or(0..0)),
            message,
        )
        .warning()
        .with_field(super::dotted(keys))
    };
    let mut warnings = Vec::new();
    if let Some(sweep) = &diagram.sweep {
        for (name, axis) in [("columns", &sweep.columns), ("rows", &sweep.rows)] {
            let Some(axis) = axis else { continue };
            let Some(labels) = &axis.labels else { continue };
            let (labels_n, values_n) = (labels.len(), axis.values.len());
            if labels_n != values_n {
                let consequence = if labels_n < values_n {
                    "the rest are headed by their values"
                } else {
                    "the extra labels are not shown"
                };
                warnings.push(
                    at(
                        &[Key::Name("sweep"), Key::Name(name), Key::Name("labels")],
                        format!(
                            "{} for {}: {consequence}",
                            count(labels_n, "label", "labels"),
                            count(values_n, "value", "values")
                        ),
                    )
                    .with_help(Some("give one label per value".to_owned())),
                );
            }
        }
    }
    let figures: Vec<&Figure> = sheet.panels.iter().map(|p| &p.figure).collect();
    let panels = figures.len();
    let which = |hits: &[usize]| -> String {
        if panels <= 1 {
            String::new()
        } else if hits.len() == panels {
            " in every panel".to_owned()
        } else {
            let names: Vec<String> = hits.iter().map(|i| (i + 1).to_string()).collect();
            format!(
                " in panel{} {}",
                if hits.len() == 1 { "" } else { "s" },
                and_list(&names)
            )
        }
    };
    let probes = figures.iter().map(|f| f.probes.len()).max().unwrap_or(0);
    let readouts: Vec<Vec<bool>> = lowered
        .iter()
        .map(|l| l.probes.iter().map(Option::is_some).collect())
        .collect();
    for probe in 0..probes {
        let misses: Vec<usize> = (0..panels)
            .filter(|&p| readouts[p].get(probe) == Some(&false))
            .collect();
        if !misses.is_empty() {
            warnings.push(
                at(
                    &[Key::Name("probes"), Key::Index(probe), Key::Name("at")],
                    format!(
                        "the probe misses every surface{}, so it draws no vectors",
                        which(&misses)
                    ),
                )
                .with_help(Some(
                    "move `at` onto an object (canvas units, from the top left)".to_owned(),
                )),
            );
        }
    }
    let labels = figures.iter().map(|f| f.labels.len()).max().unwrap_or(0);
    for label in 0..labels {
        let outside: Vec<(usize, [Vec2; 2], Vec2)> = figures
            .iter()
            .enumerate()
            .filter_map(|(p, f)| {
                let bounds = f.labels.get(label).and_then(label_bounds)?;
                let inside =
                    bounds[0].cmpge(Vec2::splat(-0.5)).all() && bounds[1].cmple(f.size + 0.5).all();
                (!inside).then_some((p, bounds, f.size))
            })
            .collect();
        if let Some(&(_, [min, max], size)) = outside.first() {
            let hits: Vec<usize> = outside.iter().map(|o| o.0).collect();
            warnings.push(
                at(
                    &[Key::Name("labels"), Key::Index(label), Key::Name("at")],
                    format!(
                        "the label reaches outside the canvas{}: it spans x {} to {}, y {} to {} \
                         on a canvas {} × {}, so it is cut off",
                        which(&hits),
                        number32(min.x.round()),
                        number32(max.x.round()),
                        number32(min.y.round()),
                        number32(max.y.round()),
                        number32(size.x),
                        number32(size.y)
                    ),
                )
                .with_help(Some("move `at`, or change `anchor` or `size`".to_owned())),
            );
        }
    }
    let lights = figures.iter().map(|f| f.lights.len()).max().unwrap_or(0);
    let lit: Vec<Vec<bool>> = (figures.iter().zip(lowered))
        .map(|(f, l)| lights_reaching_view(f, l))
        .collect();
    for light in 0..lights {
        let dark: Vec<usize> = (0..panels)
            .filter(|&p| lit[p].get(light) == Some(&false))
            .collect();
        if !dark.is_empty() {
            warnings.push(
                at(
                    &[Key::Name("lights"), Key::Index(light)],
                    format!(
                        "the light lights nothing visible{}: no surface facing the camera \
                         gets diffuse or specular light from it",
                        which(&dark)
                    ),
                )
                .with_help(Some(
                    "check its `position` or `direction` (the way the light travels) and, \
                     for a spot, `cutoff`"
                        .to_owned(),
                )),
            );
        }
    }
    warnings.extend(glyphs_left_out(diagram, &figures, lowered, &at, &which));
    warnings.extend(undeclared_value_labels(diagram, &at));
    warnings
}

/// A warning for each light with `glyph = true` whose glyph some panel does not draw.
fn glyphs_left_out(
    diagram: &Diagram,
    figures: &[&Figure],
    lowered: &[Lowered],
    at: &dyn Fn(&[Key], String) -> Diagnostic,
    which: &dyn Fn(&[usize]) -> String,
) -> Vec<Diagnostic> {
    let mut warnings = Vec::new();
    for (index, spec) in diagram.lights.iter().enumerate() {
        if !spec.glyph {
            continue;
        }
        // Panels may replace the light; judge the light each panel draws.
        let (mut outside, mut hidden) = (Vec::new(), Vec::new());
        for (panel, (figure, lowered)) in figures.iter().zip(lowered).enumerate() {
            if !figure.light_glyphs.contains(&index) {
                continue;
            }
            match lowered.glyphs.iter().find(|g| g.light == index) {
                None => outside.push(panel),
                Some(g)
                    if g.hidden && matches!(figure.lights[index].kind, LightKind::Point { .. }) =>
                {
                    hidden.push(panel);
                }
                Some(_) => {}
            }
        }
        let keys = [Key::Name("lights"), Key::Index(index), Key::Name("glyph")];
        if !outside.is_empty() {
            let why = match figures[outside[0]].lights[index].kind {
                LightKind::Directional { .. } => "its rays do not enter the frame",
                LightKind::Spot { .. } => "the light is behind the camera",
                _ => "the light is behind the camera or off the canvas",
            };
            warnings.push(
                at(
                    &keys,
                    format!("the light's glyph is not drawn{}: {why}", which(&outside)),
                )
                .with_help(Some(
                    "move the light into the camera's view, or widen the view (`camera.eye`, \
                     `fov_y`)"
                        .to_owned(),
                )),
            );
        }
        if !hidden.is_empty() {
            warnings.push(
                at(
                    &keys,
                    format!(
                        "the light's glyph is not drawn{}: the surface hides the light",
                        which(&hidden)
                    ),
                )
                .with_help(Some(
                    "move the light or the camera so the light is in front of the surface"
                        .to_owned(),
                )),
            );
        }
    }
    warnings
}

/// The box a label's glyph outlines cover, if it has any.
fn label_bounds(label: &crate::Label) -> Option<[Vec2; 2]> {
    let Shape::Text(text) = label.to_shape() else {
        return None;
    };
    let mut points = text.outline.commands.iter().flat_map(|c| match *c {
        PathCommand::MoveTo(p) | PathCommand::LineTo(p) => vec![p],
        PathCommand::QuadTo(a, p) => vec![a, p],
        PathCommand::CubicTo(a, b, p) => vec![a, b, p],
        PathCommand::Close => vec![],
    });
    let first = points.next()?;
    Some(points.fold([first, first], |[lo, hi], p| [lo.min(p), hi.max(p)]))
}

/// For each light of `figure`: whether it lights some front-facing surface in view.
/// Ambient lights always count as lighting. Each triangle is sampled on a barycentric
/// grid about 6 canvas units apart (at least its corners and centre), so a narrow spot
/// inside one large triangle is found.
fn lights_reaching_view(figure: &Figure, lowered: &Lowered) -> Vec<bool> {
    let mut lit: Vec<bool> = (figure.lights.iter())
        .map(|l| matches!(l.kind, LightKind::Ambient))
        .collect();
    let Some(surface) = lowered.surface() else {
        return lit;
    };
    for triangle in &surface.triangles {
        if lit.iter().all(|&l| l) {
            break;
        }
        let area = surface.signed_area(triangle).abs() * 0.5;
        let steps = ((area.sqrt() / 6.0).ceil() as usize).clamp(2, 32);
        for i in 0..=steps {
            for j in 0..=steps - i {
                let screen = Vec3::new(
                    i as f32 / steps as f32,
                    j as f32 / steps as f32,
                    (steps - i - j) as f32 / steps as f32,
                );
                let point = sample(surface, triangle, screen);
                let object = &surface.objects[triangle.object as usize];
                for (index, light) in surface.lights.iter().enumerate() {
                    if lit[index] {
                        continue;
                    }
                    let terms = light_terms(light, &object.material, object.illumination, &point);
                    lit[index] = match object.illumination {
                        Illumination::ToonTwoTone { threshold, .. } => {
                            terms.n_dot_l > threshold && terms.attenuation * terms.spot > 0.0
                        }
                        _ => (terms.diffuse + terms.specular).max_element() * 255.0 >= 0.5,
                    };
                }
            }
        }
    }
    lit
}

/// The surface point at screen barycentrics `screen` of `triangle`, with the normal and
/// position its shading mode lights it with.
fn sample(surface: &Surface, triangle: &SurfaceTriangle, screen: Vec3) -> SurfacePoint {
    let object = &surface.objects[triangle.object as usize];
    match object.shading {
        ShadingMode::Flat => SurfacePoint {
            position: triangle.face_centroid,
            normal: triangle.face_normal,
            to_viewer: surface.to_viewer(triangle.face_centroid),
        },
        ShadingMode::Gouraud | ShadingMode::Phong => {
            let bary = surface.perspective_correct(triangle, screen);
            surface.interpolate(triangle, bary)
        }
    }
}

/// Labels that name an object's shading mode (`"Gouraud: vertex colours"`) or material
/// preset (`"Gold"`) without `describes`, in a diagram without panels (a sheet's labels
/// cannot describe what its panels set, and the value named may be a panel's).
fn undeclared_value_labels(
    diagram: &Diagram,
    at: &impl Fn(&[Key], String) -> Diagnostic,
) -> Vec<Diagnostic> {
    if !diagram.panels.is_empty() || diagram.sweep.is_some() {
        return Vec::new();
    }
    // (object, key, name) for every value a label might name, in object order.
    let mut named_values: Vec<(usize, &str, String)> = Vec::new();
    for (j, o) in diagram.objects.iter().enumerate() {
        if let Ok(toml::Value::String(mode)) = toml::Value::try_from(o.shading) {
            named_values.push((j, "shading", mode));
        }
        let preset = match &o.material {
            MaterialSpec::Preset(name) => Some(name),
            MaterialSpec::PresetWith(p) => Some(&p.preset),
            MaterialSpec::Custom(_) => None,
        };
        if let Some(name) = preset {
            named_values.push((j, "material", name.to_lowercase()));
        }
    }
    let mut found = Vec::new();
    for (i, label) in diagram.labels.iter().enumerate() {
        if label.describes.is_some() {
            continue;
        }
        let text = label.text.to_lowercase();
        let Some((object, key, name)) = named_values.iter().find(|(_, _, n)| names(&text, n))
        else {
            continue;
        };
        found.push(
            at(
                &[Key::Name("labels"), Key::Index(i), Key::Name("text")],
                format!(
                    "the label names `{name}`, the {key} of object {}, but does not say it \
                     describes it: changed in the app, the {key} would be drawn under the \
                     old name",
                    object + 1
                ),
            )
            .with_help(Some(format!(
                "add `describes = \"objects.{object}.{key}\"`"
            ))),
        );
    }
    found
}

/// Whether `text` holds `name` as words of its own: not inside a longer word
/// (`"flat"` is not named by `"flatten"`).
fn names(text: &str, name: &str) -> bool {
    let part_of_word = |c: Option<char>| c.is_some_and(|c| c.is_alphanumeric() || c == '-');
    text.match_indices(name).any(|(at, _)| {
        !part_of_word(text[..at].chars().next_back())
            && !part_of_word(text[at + name.len()..].chars().next())
    })
}
