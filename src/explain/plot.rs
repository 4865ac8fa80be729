//! A plot of 1D curves with axes, numbered ticks and a legend, plus the lighting curves
//! of the lecture (cosⁿ lobes, distance attenuation, spot falloff) sampled from the core.

use glam::{Vec2, Vec3};

use super::draw::{
    GRID, INK, MUTED, PALETTE, SMALL_SIZE, dashed_path, format_number, stroke_path, text,
};
use crate::display::{
    Anchor, Color, DisplayList, FontStyle, Path, PathCommand, PathShape, Shape, Stroke, TextShape,
    text_width,
};
use crate::lighting::{Illumination, Light, Material, Reflection, SurfacePoint, light_terms};
use crate::math;

/// One curve.
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    /// Legend text (empty: not listed).
    pub label: String,
    /// Data points `(x, y)`, drawn as a polyline in this order.
    pub points: Vec<Vec2>,
    /// Line colour; `None` takes the next [`PALETTE`](super::PALETTE) colour.
    pub color: Option<Color>,
    /// Draw dashed.
    pub dashed: bool,
}

impl Series {
    /// A solid series in the next palette colour.
    pub fn new(label: &str, points: Vec<Vec2>) -> Self {
        Self {
            label: label.to_owned(),
            points,
            color: None,
            dashed: false,
        }
    }
}

/// Where the legend goes, inside the plot area.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum LegendPosition {
    /// The corner (or, failing that, edge middle) that covers the fewest data points.
    #[default]
    Auto,
    /// Top right corner.
    TopRight,
    /// Top left corner.
    TopLeft,
    /// Bottom right corner.
    BottomRight,
    /// Bottom left corner.
    BottomLeft,
    /// No legend.
    Hidden,
}

/// Parameters of [`plot`].
#[derive(Clone, Debug, PartialEq)]
pub struct PlotParams {
    /// Title above the plot.
    pub title: Option<String>,
    /// Label under the x axis.
    pub x_label: String,
    /// Label left of the y axis (drawn rotated).
    pub y_label: String,
    /// x range; `None` is the data's range.
    pub x_range: Option<(f32, f32)>,
    /// y range; `None` is the data's range widened to ticks and to include 0.
    pub y_range: Option<(f32, f32)>,
    /// The curves.
    pub series: Vec<Series>,
    /// Legend placement.
    pub legend: LegendPosition,
    /// Background colour; `None` is transparent.
    pub background: Option<Color>,
}

impl Default for PlotParams {
    fn default() -> Self {
        Self {
            title: None,
            x_label: String::new(),
            y_label: String::new(),
            x_range: None,
            y_range: None,
            series: Vec::new(),
            legend: LegendPosition::Auto,
            background: Some(Color::WHITE),
        }
    }
}

/// The resolved layout of a plot: data ranges, ticks and the axes' rectangle.
#[derive(Clone, Debug, PartialEq)]
pub struct PlotFrame {
    /// Top-left corner of the plot area (canvas).
    pub min: Vec2,
    /// Bottom-right corner of the plot area (canvas).
    pub max: Vec2,
    /// Data x range mapped to `min.x..max.x`.
    pub x_range: (f32, f32),
    /// Data y range mapped to `max.y..min.y`.
    pub y_range: (f32, f32),
    /// x tick values, increasing.
    pub x_ticks: Vec<f32>,
    /// y tick values, increasing.
    pub y_ticks: Vec<f32>,
    /// Decimals shown on x tick labels.
    pub x_decimals: usize,
    /// Decimals shown on y tick labels.
    pub y_decimals: usize,
}

impl PlotFrame {
    /// The canvas point of data point `p`.
    pub fn to_canvas(&self, p: Vec2) -> Vec2 {
        let t = Vec2::new(
            (p.x - self.x_range.0) / (self.x_range.1 - self.x_range.0),
            (p.y - self.y_range.0) / (self.y_range.1 - self.y_range.0),
        );
        Vec2::new(
            self.min.x + t.x * (self.max.x - self.min.x),
            self.max.y - t.y * (self.max.y - self.min.y),
        )
    }
}

/// "Nice" tick values (1, 2 or 5 times a power of ten apart) covering `lo..=hi` with
/// about `count` ticks, and the decimals needed to print them. An empty or non-finite
/// range gives no ticks.
pub fn nice_ticks(lo: f32, hi: f32, count: usize) -> (Vec<f32>, usize) {
    let span = hi - lo;
    if !(span.is_finite() && span > 0.0) {
        return (Vec::new(), 0);
    }
    // Prefer a step that lands on both ends of the range (0…90 in tens, not twenties).
    let count = count.max(2);
    let divides = |step: f32| {
        let on = |v: f32| ((v / step) - (v / step).round()).abs() < 1e-3;
        on(lo) && on(hi)
    };
    let step = (count..=count * 2)
        .map(|c| nice_step(span / c as f32))
        .find(|&s| divides(s))
        .unwrap_or_else(|| nice_step(span / count as f32));
    let first = (lo / step - 1e-4).ceil() as i64;
    let last = (hi / step + 1e-4).floor() as i64;
    let ticks = (first..=last).map(|k| k as f32 * step).collect();
    let decimals = (-math::log10(step).floor()).max(0.0) as usize;
    (ticks, decimals)
}

fn nice_step(raw: f32) -> f32 {
    let power = math::powf(10.0, math::log10(raw).floor());
    let f = raw / power;
    let nice = if f <= 1.0 {
        1.0
    } else if f <= 2.0 {
        2.0
    } else if f <= 5.0 {
        5.0
    } else {
        10.0
    };
    nice * power
}

fn data_range(params: &PlotParams, axis: impl Fn(Vec2) -> f32) -> (f32, f32) {
    let mut lo = f32::INFINITY;
    let mut hi = f32::NEG_INFINITY;
    for p in params.series.iter().flat_map(|s| &s.points) {
        let v = axis(*p);
        if v.is_finite() {
            lo = lo.min(v);
            hi = hi.max(v);
        }
    }
    if lo > hi {
        (0.0, 1.0)
    } else if hi - lo < 1e-6 {
        (lo - 0.5, hi + 0.5)
    } else {
        (lo, hi)
    }
}

/// The layout [`plot`] uses for `params` on a canvas of `size`.
pub fn plot_frame(params: &PlotParams, size: Vec2) -> PlotFrame {
    let x_range = params
        .x_range
        .unwrap_or_else(|| data_range(params, |p| p.x));
    let y_range = params.y_range.unwrap_or_else(|| {
        let (lo, hi) = data_range(params, |p| p.y);
        let (lo, hi) = (lo.min(0.0), hi.max(0.0));
        // A little headroom, so that a curve never runs along the frame; the axis may end
        // between ticks.
        let (lo, hi) = (
            if lo < 0.0 { lo - (hi - lo) * 0.04 } else { lo },
            if hi > 0.0 { hi + (hi - lo) * 0.04 } else { hi },
        );
        (lo, hi)
    });
    let x_count = ((size.x / 110.0) as usize).clamp(3, 10);
    let y_count = ((size.y / 70.0) as usize).clamp(3, 10);
    let (x_ticks, x_decimals) = nice_ticks(x_range.0, x_range.1, x_count);
    let (y_ticks, y_decimals) = nice_ticks(y_range.0, y_range.1, y_count);
    let tick_width = y_ticks
        .iter()
        .map(|&v| text_width(&format_number(v, y_decimals), FontStyle::Sans, SMALL_SIZE))
        .fold(0.0, f32::max);
    let last_x = x_ticks
        .last()
        .map(|&v| text_width(&format_number(v, x_decimals), FontStyle::Sans, SMALL_SIZE))
        .unwrap_or(0.0);
    let y_label_room = if params.y_label.is_empty() {
        0.0
    } else {
        SMALL_SIZE * 1.6
    };
    let x_label_room = if params.x_label.is_empty() {
        0.0
    } else {
        SMALL_SIZE * 1.6
    };
    let top = if params.title.is_some() {
        SMALL_SIZE * 2.6
    } else {
        SMALL_SIZE * 0.8
    };
    let min = Vec2::new(12.0 + y_label_room + tick_width + 10.0, top);
    let max = Vec2::new(
        size.x - (last_x * 0.5).max(12.0) - 6.0,
        size.y - 10.0 - x_label_room - SMALL_SIZE * 1.5,
    );
    PlotFrame {
        min,
        max: max.max(min + Vec2::ONE),
        x_range,
        y_range,
        x_ticks,
        y_ticks,
        x_decimals,
        y_decimals,
    }
}

/// A plot of `params.series` (see [`PlotParams`]).
pub fn plot(params: &PlotParams, size: Vec2) -> DisplayList {
    let mut list = DisplayList::new(size, params.background);
    let frame = plot_frame(params, size);
    let (min, max) = (frame.min, frame.max);

    for &x in &frame.x_ticks {
        let c = frame.to_canvas(Vec2::new(x, frame.y_range.0)).x;
        stroke_path(
            &mut list,
            Path::polyline(&[Vec2::new(c, min.y), Vec2::new(c, max.y)]),
            1.0,
            GRID,
        );
        stroke_path(
            &mut list,
            Path::polyline(&[Vec2::new(c, max.y), Vec2::new(c, max.y + 6.0)]),
            1.5,
            INK,
        );
        text(
            &mut list,
            &format_number(x, frame.x_decimals),
            FontStyle::Sans,
            SMALL_SIZE,
            INK,
            Vec2::new(c, max.y + 8.0 + SMALL_SIZE),
            Anchor::BaselineCenter,
        );
    }
    for &y in &frame.y_ticks {
        let c = frame.to_canvas(Vec2::new(frame.x_range.0, y)).y;
        stroke_path(
            &mut list,
            Path::polyline(&[Vec2::new(min.x, c), Vec2::new(max.x, c)]),
            1.0,
            GRID,
        );
        stroke_path(
            &mut list,
            Path::polyline(&[Vec2::new(min.x - 6.0, c), Vec2::new(min.x, c)]),
            1.5,
            INK,
        );
        text(
            &mut list,
            &format_number(y, frame.y_decimals),
            FontStyle::Sans,
            SMALL_SIZE,
            INK,
            Vec2::new(min.x - 9.0, c),
            Anchor::CenterRight,
        );
    }
    stroke_path(
        &mut list,
        Path::polyline(&[
            Vec2::new(min.x, min.y),
            Vec2::new(min.x, max.y),
            Vec2::new(max.x, max.y),
        ]),
        1.8,
        INK,
    );

    let colors: Vec<Color> = params
        .series
        .iter()
        .enumerate()
        .map(|(i, s)| s.color.unwrap_or(PALETTE[i % PALETTE.len()]))
        .collect();
    for (series, &color) in params.series.iter().zip(&colors) {
        let path = clipped_polyline(&series.points, &frame);
        if series.dashed {
            dashed_path(&mut list, path, 3.0, color);
        } else {
            stroke_path(&mut list, path, 3.0, color);
        }
    }

    if let Some(title) = &params.title {
        text(
            &mut list,
            title,
            FontStyle::SansBold,
            SMALL_SIZE * 1.15,
            INK,
            Vec2::new((min.x + max.x) * 0.5, SMALL_SIZE * 1.5),
            Anchor::BaselineCenter,
        );
    }
    if !params.x_label.is_empty() {
        text(
            &mut list,
            &params.x_label,
            FontStyle::Sans,
            SMALL_SIZE,
            INK,
            Vec2::new((min.x + max.x) * 0.5, size.y - 10.0),
            Anchor::BaselineCenter,
        );
    }
    if !params.y_label.is_empty() {
        let mut label = TextShape::new(
            &params.y_label,
            FontStyle::Sans,
            SMALL_SIZE,
            INK,
            Vec2::ZERO,
            Anchor::Center,
        );
        rotate_quarter(&mut label.outline);
        label.translate(Vec2::new(12.0 + SMALL_SIZE * 0.5, (min.y + max.y) * 0.5));
        list.push(Shape::Text(label));
    }
    legend(&mut list, params, &colors, &frame);
    list
}

/// Rotates a path a quarter turn counter-clockwise on the canvas (reading bottom to top)
/// about the origin.
fn rotate_quarter(path: &mut Path) {
    let r = |p: &mut Vec2| *p = Vec2::new(p.y, -p.x);
    for c in &mut path.commands {
        match c {
            PathCommand::MoveTo(p) | PathCommand::LineTo(p) => r(p),
            PathCommand::QuadTo(a, p) => {
                r(a);
                r(p);
            }
            PathCommand::CubicTo(a, b, p) => {
                r(a);
                r(b);
                r(p);
            }
            PathCommand::Close => {}
        }
    }
}

/// The polyline through `points`, cut to the plot area (Liang–Barsky per segment).
fn clipped_polyline(points: &[Vec2], frame: &PlotFrame) -> Path {
    let canvas: Vec<Vec2> = points
        .iter()
        .filter(|p| p.is_finite())
        .map(|&p| frame.to_canvas(p))
        .collect();
    let mut path = Path::new();
    let mut pen: Option<Vec2> = None;
    for w in canvas.windows(2) {
        let Some((a, b)) = clip_segment(w[0], w[1], frame.min, frame.max) else {
            pen = None;
            continue;
        };
        if pen.is_none_or(|p| p.distance(a) > 1e-3) {
            path.move_to(a);
        }
        path.line_to(b);
        pen = Some(b);
    }
    path
}

fn clip_segment(a: Vec2, b: Vec2, min: Vec2, max: Vec2) -> Option<(Vec2, Vec2)> {
    let d = b - a;
    let (mut t0, mut t1) = (0.0f32, 1.0f32);
    for (p, q) in [
        (-d.x, a.x - min.x),
        (d.x, max.x - a.x),
        (-d.y, a.y - min.y),
        (d.y, max.y - a.y),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let t = q / p;
            if p < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
        }
    }
    (t0 <= t1).then(|| (a + d * t0, a + d * t1))
}

fn legend(list: &mut DisplayList, params: &PlotParams, colors: &[Color], frame: &PlotFrame) {
    let entries: Vec<(&Series, Color)> = params
        .series
        .iter()
        .zip(colors.iter().copied())
        .filter(|(s, _)| !s.label.is_empty())
        .collect();
    if entries.is_empty() || params.legend == LegendPosition::Hidden {
        return;
    }
    let line = 30.0;
    let row = SMALL_SIZE * 1.45;
    let pad = 9.0;
    let width = entries
        .iter()
        .map(|(s, _)| text_width(&s.label, FontStyle::Sans, SMALL_SIZE))
        .fold(0.0, f32::max)
        + line
        + 8.0
        + pad * 2.0;
    let height = row * entries.len() as f32 + pad * 2.0 - (row - SMALL_SIZE);
    let inset = 10.0;
    // Where the box sits, as fractions (0 left/top … 1 right/bottom) of the free range.
    let place = |fx: f32, fy: f32| {
        let left = frame.min.x + inset + (frame.max.x - frame.min.x - 2.0 * inset - width) * fx;
        let top = frame.min.y + inset + (frame.max.y - frame.min.y - 2.0 * inset - height) * fy;
        (left, top)
    };
    let covered = |(left, top): (f32, f32)| {
        params
            .series
            .iter()
            .flat_map(|s| &s.points)
            .map(|&p| frame.to_canvas(p))
            .filter(|c| {
                c.x >= left - 4.0
                    && c.x <= left + width + 4.0
                    && c.y >= top - 4.0
                    && c.y <= top + height + 4.0
            })
            .count()
    };
    let (left, top) = match params.legend {
        LegendPosition::TopRight => place(1.0, 0.0),
        LegendPosition::TopLeft => place(0.0, 0.0),
        LegendPosition::BottomRight => place(1.0, 1.0),
        LegendPosition::BottomLeft => place(0.0, 1.0),
        // Corners first, then edge middles and the centre; the first that covers the
        // fewest data points wins.
        LegendPosition::Auto | LegendPosition::Hidden => [
            (1.0, 0.0),
            (0.0, 0.0),
            (1.0, 1.0),
            (0.0, 1.0),
            (1.0, 0.5),
            (0.0, 0.5),
            (0.5, 0.0),
            (0.5, 1.0),
            (0.5, 0.5),
        ]
        .into_iter()
        .map(|(fx, fy)| place(fx, fy))
        .min_by_key(|&p| covered(p))
        .unwrap_or_else(|| place(1.0, 0.0)),
    };
    list.push(Shape::Path(PathShape {
        path: Path::polygon(&[
            Vec2::new(left, top),
            Vec2::new(left + width, top),
            Vec2::new(left + width, top + height),
            Vec2::new(left, top + height),
        ]),
        fill: Some(Color::WHITE.with_alpha(235)),
        stroke: Some(Stroke::new(1.0, MUTED)),
    }));
    for (i, (series, color)) in entries.iter().enumerate() {
        let y = top + pad + SMALL_SIZE * 0.5 + row * i as f32;
        let sample = Path::polyline(&[Vec2::new(left + pad, y), Vec2::new(left + pad + line, y)]);
        if series.dashed {
            dashed_path(list, sample, 3.0, *color);
        } else {
            stroke_path(list, sample, 3.0, *color);
        }
        text(
            list,
            &series.label,
            FontStyle::Sans,
            SMALL_SIZE,
            INK,
            Vec2::new(left + pad + line + 8.0, y),
            Anchor::CenterLeft,
        );
    }
}

/// The specular term `ks·(R·V)ⁿ` (or `(N·H)ⁿ`) of the core against the angle α in degrees
/// between the viewer and the mirror direction, for light arriving along the normal
/// (so R = N) and `ks = Ls = 1`; one series per exponent, sampled every half degree over
/// 0°–90°.
pub fn cos_lobe_series(exponents: &[f32], reflection: Reflection) -> Vec<Series> {
    let light = Light::directional(Vec3::NEG_Y);
    exponents
        .iter()
        .map(|&n| {
            let material = Material {
                specular: Vec3::ONE,
                shininess: n,
                ..Material::DEFAULT
            };
            let points = (0..=180)
                .map(|i| {
                    let alpha = i as f32 * 0.5;
                    let v = Vec3::new(
                        math::sin(alpha.to_radians()),
                        math::cos(alpha.to_radians()),
                        0.0,
                    );
                    let point = SurfacePoint {
                        position: Vec3::ZERO,
                        normal: Vec3::Y,
                        to_viewer: v,
                    };
                    let t = light_terms(&light, &material, Illumination::Phong(reflection), &point);
                    Vec2::new(alpha, t.specular.x)
                })
                .collect();
            Series::new(&format!("n = {}", format_number(n, 1)), points)
        })
        .collect()
}

/// The core's distance attenuation `1/(kc + kl·d + kq·d²)` of a point light against the
/// distance d over `0..=max_distance`, one series per `(kc, kl, kq)`. Without a constant
/// term the factor is unbounded near d = 0, so sampling starts at `max_distance / 200`.
pub fn attenuation_series(coefficients: &[(f32, f32, f32)], max_distance: f32) -> Vec<Series> {
    coefficients
        .iter()
        .map(|&(kc, kl, kq)| {
            let first = usize::from(kc <= 0.0);
            let points = (first..=200)
                .map(|i| {
                    let d = max_distance * i as f32 / 200.0;
                    let light = Light::point(Vec3::new(0.0, d, 0.0)).with_attenuation(kc, kl, kq);
                    let t = light_terms(
                        &light,
                        &Material::DEFAULT,
                        Illumination::default(),
                        &up_point(),
                    );
                    Vec2::new(d, t.attenuation)
                })
                .collect();
            let label = format!(
                "kc = {}, kl = {}, kq = {}",
                format_number(kc, 3),
                format_number(kl, 3),
                format_number(kq, 3)
            );
            Series::new(&label, points)
        })
        .collect()
}

/// The core's spot factor `cos^e φ` against the angle φ in degrees off the spot's axis,
/// over 0°–90° (zero outside the cone of half-angle `cutoff_deg`), one series per `e`.
pub fn spot_falloff_series(exponents: &[f32], cutoff_deg: f32) -> Vec<Series> {
    exponents
        .iter()
        .map(|&e| {
            let light = Light::spot(Vec3::new(0.0, 1.0, 0.0), Vec3::NEG_Y, e, cutoff_deg);
            let points = (0..=180)
                .map(|i| {
                    let phi = i as f32 * 0.5;
                    let r = phi.to_radians();
                    let point = SurfacePoint {
                        position: Vec3::new(math::sin(r), 1.0 - math::cos(r), 0.0),
                        ..up_point()
                    };
                    let t =
                        light_terms(&light, &Material::DEFAULT, Illumination::default(), &point);
                    Vec2::new(phi, t.spot)
                })
                .collect();
            Series::new(&format!("e = {}", format_number(e, 1)), points)
        })
        .collect()
}

fn up_point() -> SurfacePoint {
    SurfacePoint {
        position: Vec3::ZERO,
        normal: Vec3::Y,
        to_viewer: Vec3::Y,
    }
}
