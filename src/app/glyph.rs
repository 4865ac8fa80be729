//! Light handles in the view: where each light's handle goes on screen (kept inside the
//! panel and off its title, with an arrow towards a light that lies outside that), what
//! it shows (a spot light's axis and cone, a directional light's direction) and how it is
//! drawn (hidden behind a surface: faded and dashed). [`draw`] is the one place that
//! paints them, so it can later paint the display list's light glyphs instead.

use eframe::egui::{self, Color32, Painter, Pos2, Rect, Stroke, Vec2, vec2};
use glam::DVec3;

use super::edit;
use crate::Figure;
use crate::diagram::{CameraSpec, LightSpec, LightType};

/// Radius of a light handle in points.
pub const HANDLE_RADIUS: f32 = 8.0;

/// What a light's handle shows besides its place.
#[derive(Clone, Debug, PartialEq)]
pub enum Extent {
    /// A point light: just the handle.
    Point,
    /// A spot light: the axis from the light to `axis_end` and the cone's outline, its
    /// rim and the two lines from the apex to the rim's sides.
    Spot {
        /// Where the drawn axis ends.
        axis_end: Pos2,
        /// The cone's rim around `axis_end`.
        rim: Vec<Pos2>,
        /// The two outline lines' ends on the rim.
        sides: [Pos2; 2],
    },
    /// A directional light: the way its light travels, drawn from the handle to `to`.
    Directional {
        /// Where the direction arrow ends.
        to: Pos2,
    },
}

/// One light's handle as the view draws it.
#[derive(Clone, Debug, PartialEq)]
pub struct Handle {
    /// Index of the light.
    pub light: usize,
    /// Where the handle is drawn (inside the panel, below its title).
    pub at: Pos2,
    /// Where the light itself projects, if in front of the camera (a spot cone or a
    /// direction starts there, even when the handle had to move to the panel's edge).
    pub projected: Option<Pos2>,
    /// For a light outside the panel, over its title or behind the camera: the screen
    /// direction towards it; the handle sits on the edge of the panel below the title.
    pub outside: Option<Vec2>,
    /// A surface lies between the camera and the light.
    pub hidden: bool,
    /// What it shows besides its place.
    pub extent: Extent,
}

/// The handle of light `index` of a panel drawn in `rect` (screen points) whose figure is
/// `figure`; `None` for ambient lights. The light's settings come from the document (they
/// move at once while dragged), the projection from the figure drawn.
pub fn handle(
    index: usize,
    light: &LightSpec,
    camera: &CameraSpec,
    figure: &Figure,
    rect: Rect,
    hidden: bool,
) -> Option<Handle> {
    let world = edit::light_handle(light, camera)?;
    let per_unit = rect.width() / figure.size.x;
    let to_screen = |p: DVec3| {
        figure
            .world_to_screen(p.as_vec3())
            .map(|s| rect.min + vec2(s.x, s.y) * per_unit)
    };
    // Below the title's band: a light that projects onto the title is shown at the band's
    // edge, pointing to it, as one outside the panel is.
    let (below_title, _) = crate::shading::explain_area(figure);
    let scene = Rect::from_min_max(rect.min + vec2(0.0, below_title.y * per_unit), rect.max);
    let inner = scene.shrink(HANDLE_RADIUS + 6.0);
    let projected = to_screen(world);
    let (at, outside) = match projected {
        Some(p) if inner.contains(p) => (p, None),
        Some(p) => {
            let direction = (p - scene.center()).normalized();
            (edge_point(inner, direction), Some(direction))
        }
        None => {
            // Behind the camera: point the way it lies in eye space.
            let eye = figure
                .camera
                .view_matrix()
                .transform_point3(world.as_vec3());
            let direction = vec2(eye.x, -eye.y);
            let direction = if direction.length() > 1e-6 {
                direction.normalized()
            } else {
                -Vec2::Y
            };
            (edge_point(inner, direction), Some(direction))
        }
    };
    let extent = match light.kind {
        LightType::Spot => spot_extent(light, camera, &to_screen, world).unwrap_or(Extent::Point),
        LightType::Directional => light
            .direction
            .and_then(|d| DVec3::from(d).try_normalize())
            .and_then(|d| to_screen(world + d * 0.9))
            .map_or(Extent::Point, |to| Extent::Directional { to }),
        _ => Extent::Point,
    };
    Some(Handle {
        light: index,
        at,
        projected,
        outside,
        hidden: hidden && outside.is_none(),
        extent,
    })
}

/// Where a ray from the centre of `rect` in `direction` leaves it.
fn edge_point(rect: Rect, direction: Vec2) -> Pos2 {
    let half = rect.size() * 0.5;
    let tx = if direction.x.abs() > 1e-6 {
        half.x / direction.x.abs()
    } else {
        f32::INFINITY
    };
    let ty = if direction.y.abs() > 1e-6 {
        half.y / direction.y.abs()
    } else {
        f32::INFINITY
    };
    rect.center() + direction * tx.min(ty)
}

/// A spot light's axis and cone: drawn as far along the axis as the camera target lies
/// (three quarters of it), with the cone's half-angle `cutoff`.
fn spot_extent(
    light: &LightSpec,
    camera: &CameraSpec,
    to_screen: &dyn Fn(DVec3) -> Option<Pos2>,
    apex: DVec3,
) -> Option<Extent> {
    let axis = DVec3::from(light.direction?).try_normalize()?;
    let along = (DVec3::from(camera.target) - apex).dot(axis);
    let length = if along > 0.2 { along * 0.75 } else { 1.0 };
    let cutoff = light.cutoff.unwrap_or(45.0).clamp(1.0, 80.0).to_radians();
    let radius = length * cutoff.tan();
    let centre = apex + axis * length;
    let helper = if axis.x.abs() < 0.9 {
        DVec3::X
    } else {
        DVec3::Y
    };
    let u = axis.cross(helper).normalize();
    let v = axis.cross(u);
    let rim: Vec<Pos2> = (0..=48)
        .map(|i| {
            let angle = i as f64 / 48.0 * std::f64::consts::TAU;
            to_screen(centre + (u * angle.cos() + v * angle.sin()) * radius)
        })
        .collect::<Option<_>>()?;
    let apex_s = to_screen(apex)?;
    let axis_end = to_screen(centre)?;
    let across = (axis_end - apex_s).rot90().normalized();
    let side = |pick: fn(f32, f32) -> bool| {
        rim.iter()
            .copied()
            .reduce(|a, b| {
                if pick((b - apex_s).dot(across), (a - apex_s).dot(across)) {
                    b
                } else {
                    a
                }
            })
            .unwrap_or(axis_end)
    };
    let sides = [side(|b, a| b > a), side(|b, a| b < a)];
    Some(Extent::Spot {
        axis_end,
        rim,
        sides,
    })
}

/// The colour of light handles: the L arrow's.
fn light_colour() -> Color32 {
    super::explain::color32(crate::figure::Vector::L.color())
}

/// Paints a handle (see the module docs); `active` while it is being dragged. Its name
/// avoids the rectangles in `taken` where it can (the names drawn before it) and is added
/// to them.
pub fn draw(painter: &Painter, handle: &Handle, active: bool, taken: &mut Vec<Rect>) {
    let colour = light_colour();
    let ink = Color32::from_gray(40);
    let faded = |c: Color32| c.gamma_multiply(0.45);
    let (fill, outline) = if handle.hidden {
        (faded(colour), faded(ink))
    } else {
        (colour, ink)
    };
    let line = Stroke::new(1.5, colour.gamma_multiply(0.9));
    let start = handle.projected.unwrap_or(handle.at);
    match &handle.extent {
        Extent::Point => {}
        Extent::Spot {
            axis_end,
            rim,
            sides,
        } => {
            let cone = Stroke::new(1.2, colour.gamma_multiply(0.8));
            painter.add(egui::Shape::line(rim.clone(), cone));
            for side in sides {
                painter.line_segment([start, *side], cone);
            }
            painter.add(egui::Shape::dashed_line(
                &[start, *axis_end],
                line,
                6.0,
                4.0,
            ));
            painter.circle_filled(*axis_end, 2.5, colour);
        }
        Extent::Directional { to } => {
            let d = *to - start;
            if handle.outside.is_some() {
                // Held at the panel's edge: one short arrow from the handle, so a corner
                // does not fan lines across the figure.
                if d.length() > 4.0 {
                    painter.arrow(handle.at, d.normalized() * 36.0, line);
                }
            } else if d.length() > 4.0 {
                // Three parallel arrows: parallel rays.
                let across = d.rot90().normalized() * 9.0;
                for offset in [-across, Vec2::ZERO, across] {
                    painter.arrow(start + offset, d, line);
                }
            }
        }
    }
    if handle.hidden {
        let points: Vec<Pos2> = (0..=24)
            .map(|i| {
                let a = i as f32 / 24.0 * std::f32::consts::TAU;
                handle.at + vec2(a.cos(), a.sin()) * HANDLE_RADIUS
            })
            .collect();
        painter.circle_filled(handle.at, HANDLE_RADIUS, fill);
        painter.add(egui::Shape::dashed_line(
            &points,
            Stroke::new(1.5, outline),
            3.0,
            3.0,
        ));
    } else {
        painter.circle(
            handle.at,
            HANDLE_RADIUS,
            fill,
            Stroke::new(if active { 3.0 } else { 1.5 }, outline),
        );
    }
    if let Some(direction) = handle.outside {
        let tip = handle.at + direction * (HANDLE_RADIUS + 10.0);
        let back = handle.at + direction * (HANDLE_RADIUS + 1.0);
        let across = direction.rot90() * 6.0;
        painter.add(egui::Shape::convex_polygon(
            vec![tip, back + across, back - across],
            ink,
            Stroke::NONE,
        ));
    }
    let label = format!(
        "light {}{}",
        handle.light + 1,
        if handle.hidden { " (behind)" } else { "" }
    );
    // The name goes on the side facing into the panel, inside the painter's clip, and
    // off the names drawn before it.
    let inward = handle.outside.map_or(vec2(0.0, 1.0), |d| -d);
    let galley = painter.layout_no_wrap(label, egui::FontId::proportional(12.0), outline);
    let spot = name_rect(
        handle.at,
        galley.size(),
        inward.y >= 0.0,
        painter.clip_rect(),
        taken,
    );
    taken.push(spot);
    painter.galley(spot.min, galley, outline);
}

/// Where a handle at `at` puts a name of `size`: centred `below` it (or above), inside
/// `bounds`; on the other side when that overlaps one of `taken` and the other side does
/// not.
fn name_rect(at: Pos2, size: Vec2, below: bool, bounds: Rect, taken: &[Rect]) -> Rect {
    let place = |below: bool| {
        let gap = HANDLE_RADIUS + 2.0;
        let top = if below {
            at.y + gap
        } else {
            at.y - gap - size.y
        };
        keep_inside(
            Rect::from_min_size(Pos2::new(at.x - size.x * 0.5, top), size),
            bounds,
        )
    };
    let free = |r: &Rect| !taken.iter().any(|t| t.intersects(*r));
    let first = place(below);
    if free(&first) {
        return first;
    }
    let other = place(!below);
    if free(&other) { other } else { first }
}

/// `rect` moved the least to lie inside `bounds` (its top-left corner kept inside when it
/// is larger).
fn keep_inside(rect: Rect, bounds: Rect) -> Rect {
    let dx = (bounds.right() - rect.right())
        .min(0.0)
        .max(bounds.left() - rect.left());
    let dy = (bounds.bottom() - rect.bottom())
        .min(0.0)
        .max(bounds.top() - rect.top());
    rect.translate(vec2(dx, dy))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_handle_keeps_off_the_title_and_points_to_a_light_over_it() {
        let path =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("diagrams/toon-outlines.toml");
        let source = std::fs::read_to_string(&path).expect("the bundled diagram");
        let doc = crate::diagram::parse(&source, &path).expect("parses");
        let sheet = crate::diagram::load_sheet(&path).expect("resolves");
        let figure = &sheet.panels[0].figure;
        let rect = Rect::from_min_size(Pos2::ZERO, vec2(figure.size.x, figure.size.y));
        let band = crate::shading::explain_area(figure).0.y;
        assert!(band > 20.0, "the figure has a title: band {band}");
        let light = &doc.lights[1];
        assert_eq!(light.kind, LightType::Directional);
        let on_title = handle(1, light, &doc.camera, figure, rect, false).expect("a handle");
        let projected = on_title.projected.expect("in front of the camera");
        assert!(
            projected.y < band,
            "the light projects onto the title: {projected:?}"
        );
        assert!(
            on_title.at.y >= band + HANDLE_RADIUS,
            "the handle at {:?} keeps below the title's band ({band})",
            on_title.at
        );
        let towards = on_title.outside.expect("an arrow towards the light");
        assert!(
            towards.y < 0.0,
            "the arrow points up to the light: {towards:?}"
        );
        // A light that projects below the title is drawn where it projects.
        let mut lower = light.clone();
        lower.direction = Some([-0.5, -0.3, -0.8]);
        let below = handle(1, &lower, &doc.camera, figure, rect, false).expect("a handle");
        assert_eq!(Some(below.at), below.projected);
        assert!(below.outside.is_none() && below.at.y > band);
    }

    #[test]
    fn a_name_stays_inside_the_panel_and_off_the_names_before_it() {
        let bounds = Rect::from_min_max(Pos2::new(100.0, 50.0), Pos2::new(500.0, 400.0));
        let size = vec2(40.0, 14.0);
        // At the left edge: pushed right, still below.
        let edge = name_rect(Pos2::new(105.0, 200.0), size, true, bounds, &[]);
        assert_eq!(edge.left(), bounds.left());
        assert_eq!(edge.top(), 200.0 + HANDLE_RADIUS + 2.0);
        // At the bottom edge: pushed up into the panel.
        let low = name_rect(Pos2::new(300.0, 398.0), size, true, bounds, &[]);
        assert_eq!(low.bottom(), bounds.bottom());
        // A second handle next to the first: its name goes above.
        let first = name_rect(Pos2::new(300.0, 200.0), size, true, bounds, &[]);
        let second = name_rect(Pos2::new(310.0, 204.0), size, true, bounds, &[first]);
        assert!(!second.intersects(first), "{first:?} {second:?}");
        assert!(second.bottom() < 204.0);
        // Nowhere free: the preferred side.
        let above = Rect::from_center_size(Pos2::new(310.0, 180.0), vec2(200.0, 30.0));
        let crowded = name_rect(Pos2::new(310.0, 204.0), size, true, bounds, &[first, above]);
        assert_eq!(crowded.top(), 204.0 + HANDLE_RADIUS + 2.0);
    }
}
