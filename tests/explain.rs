//! The explanatory primitives draw what the model computes: geometry read back from the
//! display lists is checked against the lighting core, the geometry module and closed-form
//! values worked out independently here.

use glam::{Mat3, Vec2, Vec3};
use shadelab::display::{Color, DisplayList, PathCommand, Shape};
use shadelab::explain::*;
use shadelab::figure::Vector;
use shadelab::geometry::NormalWeighting;
use shadelab::lighting::{Illumination, Light, Material, Reflection, SurfacePoint, light_terms};

const PANEL: Vec2 = Vec2::new(600.0, 420.0);
const WIDE: Vec2 = Vec2::new(900.0, 380.0);

fn points(commands: &[PathCommand]) -> Vec<Vec2> {
    commands
        .iter()
        .filter_map(|c| match *c {
            PathCommand::MoveTo(p) | PathCommand::LineTo(p) => Some(p),
            PathCommand::QuadTo(_, p) | PathCommand::CubicTo(_, _, p) => Some(p),
            PathCommand::Close => None,
        })
        .collect()
}

/// Stroked paths of exactly this colour and width, as point lists.
fn strokes(list: &DisplayList, color: Color, width: f32) -> Vec<Vec<Vec2>> {
    list.shapes
        .iter()
        .filter_map(|s| match s {
            Shape::Path(p) => p
                .stroke
                .as_ref()
                .filter(|st| st.color == color && (st.width - width).abs() < 1e-4)
                .map(|_| points(&p.path.commands)),
            _ => None,
        })
        .collect()
}

/// Arrow shafts (width 3, the vector arrows) of a colour, as unit directions in the plane
/// (y up) with their start points.
fn arrows(list: &DisplayList, color: Color) -> Vec<(Vec2, Vec2)> {
    strokes(list, color, 3.0)
        .into_iter()
        .filter(|p| p.len() == 2)
        .map(|p| {
            let d = p[1] - p[0];
            (p[0], Vec2::new(d.x, -d.y).normalize())
        })
        .collect()
}

fn texts(list: &DisplayList) -> Vec<String> {
    list.shapes
        .iter()
        .filter_map(|s| match s {
            Shape::Text(t) => Some(t.text.clone()),
            _ => None,
        })
        .collect()
}

fn angle_deg(a: Vec2, b: Vec2) -> f32 {
    a.dot(b).clamp(-1.0, 1.0).acos().to_degrees()
}

#[test]
fn vector_diagram_draws_the_cores_vectors_with_r_the_mirror_of_l() {
    let params = VectorDiagramParams::default();
    let list = vector_diagram(&params, PANEL);
    let one = |v: Vector| {
        let a = arrows(&list, v.color());
        assert_eq!(a.len(), 1, "{v:?}");
        a[0]
    };
    let (o, n) = one(Vector::N);
    let (_, l) = one(Vector::L);
    let (_, r) = one(Vector::R);
    let (_, v) = one(Vector::V);
    let (_, h) = one(Vector::H);
    for (start, _) in [
        one(Vector::L),
        one(Vector::R),
        one(Vector::V),
        one(Vector::H),
    ] {
        assert!(start.distance(o) < 1e-3, "all arrows start at the point");
    }
    // Angles of incidence and reflection are equal, on opposite sides of N.
    assert!((angle_deg(n, l) - angle_deg(n, r)).abs() < 0.05);
    assert!(l.perp_dot(n) * r.perp_dot(n) < 0.0);
    assert!((r - (2.0 * n.dot(l) * n - l)).length() < 1e-3);
    // Against the configuration: light at (−3, 4), eye at (5, 2.2), N = +y.
    assert!(n.distance(Vec2::Y) < 1e-4);
    assert!(l.distance(Vec2::new(-3.0, 4.0).normalize()) < 1e-4);
    assert!(v.distance(Vec2::new(5.0, 2.2).normalize()) < 1e-4);
    assert!(h.distance((l + v).normalize()) < 1e-3);
    // θ = atan(3/4) = 36.87°, and α is the angle between the drawn R and V.
    let labels = texts(&list).join("|");
    assert!(labels.contains(" = 36.9°"), "{labels}");
    let alpha = angle_deg(r, v);
    assert!(labels.contains(&format!(" = {alpha:.1}°")), "{labels}");
}

#[test]
fn vector_diagram_matches_the_core_for_other_configurations() {
    for (light, eye) in [
        (Vec2::new(-1.0, 3.0), Vec2::new(2.0, 2.0)),
        (Vec2::new(2.0, 1.0), Vec2::new(-3.0, 2.0)),
    ] {
        let params = VectorDiagramParams {
            light,
            eye,
            psi: true,
            ..VectorDiagramParams::default()
        };
        let (_, terms) = vector_terms(&params);
        let list = vector_diagram(&params, PANEL);
        for (v, expected) in [
            (Vector::L, terms.to_light),
            (Vector::R, terms.reflected),
            (Vector::H, terms.halfway),
        ] {
            let (_, d) = arrows(&list, v.color())[0];
            assert!(d.distance(expected.truncate().normalize()) < 1e-4, "{v:?}");
        }
    }
}

fn lobe_model(incidence_deg: f32, reflection: Reflection, n: f32, phi: f32) -> f32 {
    let i = incidence_deg.to_radians();
    let light = Light::directional(Vec3::new(i.sin(), -i.cos(), 0.0));
    let material = Material {
        ambient: Vec3::ZERO,
        diffuse: Vec3::ONE,
        specular: Vec3::ONE,
        shininess: n,
    };
    let point = SurfacePoint {
        position: Vec3::ZERO,
        normal: Vec3::Y,
        to_viewer: Vec3::new(phi.sin(), phi.cos(), 0.0),
    };
    light_terms(&light, &material, Illumination::Phong(reflection), &point)
        .specular
        .x
}

#[test]
fn lobe_radius_is_the_models_value_at_every_sampled_angle() {
    let params = LobeParams {
        incidence_deg: 30.0,
        series: vec![
            LobeSeries::phong(5.0),
            LobeSeries::blinn_phong(5.0),
            LobeSeries::phong(60.0),
        ],
        ..LobeParams::default()
    };
    let list = reflection_lobes(&params, PANEL);
    let frame = lobe_frame(&params, PANEL);
    let palette = [PALETTE[0], PALETTE[1], PALETTE[2]];
    for (series, color) in params.series.iter().zip(palette) {
        let paths: Vec<Vec<Vec2>> = strokes(&list, color, 3.0)
            .into_iter()
            .filter(|p| p.len() > 100)
            .collect();
        assert_eq!(paths.len(), 1);
        let mut peak = (0.0f32, 0.0f32);
        for c in &paths[0] {
            let p = frame.to_plane(*c);
            let phi = p.x.atan2(p.y);
            let r = p.length();
            if r < 1e-4 {
                // At the centre the angle is undefined (the lobe is zero there).
                continue;
            }
            let model = lobe_model(30.0, series.reflection, series.shininess, phi);
            assert!(
                (r - model).abs() < 1e-3,
                "{series:?} at {phi}: {r} vs {model}"
            );
            if r > peak.0 {
                peak = (r, phi.to_degrees());
            }
        }
        // Both models peak (at 1) in the mirror direction, 30° to the right.
        assert!(
            (peak.0 - 1.0).abs() < 1e-3 && (peak.1 - 30.0).abs() < 0.3,
            "{peak:?}"
        );
    }
    // Blinn-Phong with the same n is the wider lobe: larger radius away from the peak.
    let at = 60f32.to_radians();
    assert!(
        lobe_model(30.0, Reflection::BlinnPhong, 5.0, at)
            > lobe_model(30.0, Reflection::Phong, 5.0, at)
    );
}

#[test]
fn diffuse_lobe_is_a_half_disc_of_radius_cos_i() {
    let params = LobeParams {
        incidence_deg: 60.0,
        ..LobeParams::default()
    };
    let list = reflection_lobes(&params, PANEL);
    let frame = lobe_frame(&params, PANEL);
    let grey = Color::rgb(0x88, 0x88, 0x88);
    let outline = strokes(&list, grey, 2.0)
        .into_iter()
        .find(|p| p.len() > 100)
        .expect("diffuse outline");
    for c in outline {
        assert!((frame.to_plane(c).length() - 0.5).abs() < 1e-3);
    }
}

#[test]
fn reflection_types_mirror_ray_is_the_mirror_of_the_incoming_ray() {
    let params = ReflectionTypesParams {
        incidence_deg: 35.0,
        ..ReflectionTypesParams::default()
    };
    let list = reflection_types(&params, WIDE);
    let third = WIDE.x / 3.0;
    let in_mirror = |(p, _): &(Vec2, Vec2)| p.x > third && p.x < 2.0 * third;
    let incoming: Vec<_> = arrows(&list, Vector::L.color())
        .into_iter()
        .filter(in_mirror)
        .collect();
    let outgoing: Vec<_> = arrows(&list, Vector::R.color())
        .into_iter()
        .filter(in_mirror)
        .collect();
    assert_eq!((incoming.len(), outgoing.len()), (1, 1));
    let towards_light = -incoming[0].1;
    let r = outgoing[0].1;
    assert!((angle_deg(towards_light, Vec2::Y) - 35.0).abs() < 0.05);
    assert!((angle_deg(r, Vec2::Y) - 35.0).abs() < 0.05);
    assert!(towards_light.x * r.x < 0.0);
}

#[test]
fn normal_matrix_arrow_is_perpendicular_and_the_naive_one_is_not() {
    for params in [
        NormalTransformParams::default(),
        NormalTransformParams {
            shape: SurfaceShape::Line { angle_deg: 45.0 },
            at: 0.3,
            scale: Vec2::new(0.5, 2.5),
            ..NormalTransformParams::default()
        },
    ] {
        let list = normal_transform(&params, WIDE);
        let tangents = strokes(&list, Color::rgb(0x55, 0x55, 0x55), 2.0);
        let normals = arrows(&list, Vector::N.color());
        assert_eq!((tangents.len(), normals.len()), (2, 2));
        for (k, (tangent, (_, n))) in tangents.iter().zip(&normals).enumerate() {
            let t = (tangent[1] - tangent[0]).normalize();
            let t = Vec2::new(t.x, -t.y);
            let cos = t.dot(*n).abs();
            if k == 0 {
                assert!(cos > 0.3, "M·n should not be perpendicular: cos = {cos}");
            } else {
                assert!(cos < 1e-4, "(M⁻¹)ᵀ·n must be perpendicular: cos = {cos}");
            }
        }
    }
    // Closed form for the ellipse x = 2cos u, y = 0.6 sin u at u = 40°: the normal is
    // (cos u / 2, sin u / 0.6).
    let v = normal_transform_vectors(&NormalTransformParams::default()).unwrap();
    let u = 40f32.to_radians();
    let expected = Vec2::new(u.cos() / 2.0, u.sin() / 0.6).normalize();
    assert!(v.right.distance(expected) < 1e-5);
    let m = Mat3::from_diagonal(Vec3::new(2.0, 0.6, 1.0));
    let naive = (m * Vec3::new(u.cos(), u.sin(), 0.0))
        .truncate()
        .normalize();
    assert!(v.wrong.distance(naive) < 1e-5);
}

#[test]
fn face_normals_are_perpendicular_and_vertex_normals_average_them() {
    for weighting in [NormalWeighting::Area, NormalWeighting::Angle] {
        let params = VertexNormalsParams {
            weighting,
            ..VertexNormalsParams::default()
        };
        let list = face_vs_vertex_normals(&params, WIDE);
        let profile = strokes(&list, Color::rgb(0x22, 0x22, 0x22), 2.5);
        assert_eq!(profile.len(), 2);
        let normals = arrows(&list, Vector::N.color());
        let n = params.profile.len();
        assert_eq!(normals.len(), (n - 1) + n);
        let plane = |c: Vec2| Vec2::new(c.x, -c.y);
        // Left panel: one normal per segment, at its middle, perpendicular to it.
        for (i, (start, d)) in normals[..n - 1].iter().enumerate() {
            let (a, b) = (profile[0][i], profile[0][i + 1]);
            assert!(start.distance((a + b) * 0.5) < 1e-3);
            let along = plane(b - a).normalize();
            assert!(along.dot(*d).abs() < 1e-4);
            assert!(along.perp_dot(*d) > 0.0, "points out of the material (up)");
        }
        // Right panel: per vertex, the (weighted) mean of the adjacent face normals.
        let right = &profile[1];
        for (i, (start, d)) in normals[n - 1..].iter().enumerate() {
            assert!(start.distance(right[i]) < 1e-3);
            let mut sum = Vec2::ZERO;
            for k in [i.checked_sub(1), (i + 1 < n).then_some(i)]
                .into_iter()
                .flatten()
            {
                let seg = plane(right[k + 1] - right[k]);
                let unit_normal = seg.normalize().perp();
                sum += match weighting {
                    // Length-weighted: a segment's perpendicular itself.
                    NormalWeighting::Area => seg.perp(),
                    NormalWeighting::Angle => unit_normal,
                };
            }
            assert!(
                d.distance(sum.normalize()) < 1e-3,
                "{weighting:?} vertex {i}"
            );
        }
    }
}

#[test]
fn scanline_values_follow_the_lectures_formulas_and_the_pixels() {
    let params = ScanlineParams::default();
    let s = scanline_values(&params, PANEL);
    let [i1, i2, i3] = params.intensities;
    let [v1, v2, v3] = s.vertices;
    let ys = s.a.y;
    // a on edge 1–2, b on edge 1–3 (vertex 1 is on top, 3 below the scan line).
    let i_a = i1 - (i1 - i2) * (v1.y - ys) / (v1.y - v2.y);
    let i_b = i1 - (i1 - i3) * (v1.y - ys) / (v1.y - v3.y);
    let i_p = i_b - (i_b - i_a) * (s.b.x - s.p.x) / (s.b.x - s.a.x);
    let (sa, sb, sp) = (s.i_a.unwrap(), s.i_b.unwrap(), s.i_p.unwrap());
    assert!((sa - i_a).abs() < 1e-4 && (sb - i_b).abs() < 1e-4 && (sp - i_p).abs() < 1e-4);
    assert!((sa - 0.575).abs() < 1e-4, "half way down edge 1–2");
    let list = scanline_interpolation(&params, PANEL);
    let labels = texts(&list).join("|");
    assert!(labels.contains(" = 0.575"), "{labels}");
    // The fill is the interpolation: a pixel near p (off the dot) shows I at its centre.
    let pixmap = shadelab::backend::png::render(&list, 1.0).unwrap();
    let q = Vec2::new(s.p.x.floor() + 0.5, s.p.y.floor() + 0.5 - 14.0);
    let pixel = pixmap.pixel(q.x as u32, q.y as u32).unwrap();
    let t1 = (v1.y - q.y) / (v1.y - v2.y);
    let t2 = (v1.y - q.y) / (v1.y - v3.y);
    let (xa, xb) = (v1.x + (v2.x - v1.x) * t1, v1.x + (v3.x - v1.x) * t2);
    let (ia, ib) = (i1 + (i2 - i1) * t1, i1 + (i3 - i1) * t2);
    let expected = ia + (ib - ia) * (q.x - xa) / (xb - xa);
    let byte = (expected * 255.0).round() as i32;
    assert!(
        (pixel.red() as i32 - byte).abs() <= 1,
        "{} vs {byte}",
        pixel.red()
    );
}

#[test]
fn point_light_floor_pixels_fall_off_as_the_core_says() {
    let params = LightTypeParams::default();
    let list = light_type(&params, PANEL);
    let frame = light_frame(&params, PANEL);
    let pixmap = shadelab::backend::png::render(&list, 1.0).unwrap();
    let h = params.height;
    for x in [-0.7f32, 0.0, 0.4, 0.9] {
        let c = frame.to_canvas(Vec2::new(x, 0.0)) + Vec2::new(0.0, 13.0);
        let (px, py) = (c.x.floor(), c.y.floor());
        let xc = frame.to_plane(Vec2::new(px + 0.5, 0.0)).x;
        // Lambert with inverse-square falloff: I·cos θ / d² with I = 0.85 h², cos θ = h/d.
        let d = (xc * xc + h * h).sqrt();
        let expected = 0.85 * h * h * (h / d) / (d * d);
        let pixel = pixmap.pixel(px as u32, py as u32).unwrap();
        let byte = (expected * 255.0).round() as i32;
        assert!(
            (pixel.red() as i32 - byte).abs() <= 1,
            "x = {x}: {} vs {byte}",
            pixel.red()
        );
    }
    let light = shown_light(&params);
    assert_eq!(
        (
            light.attenuation.constant,
            light.attenuation.linear,
            light.attenuation.quadratic
        ),
        (0.0, 0.0, 1.0),
        "the physical inverse-square law"
    );
}

#[test]
fn spot_and_lobe_series_are_the_closed_forms() {
    for s in spot_falloff_series(&[1.0, 8.0], 40.0) {
        let e: f32 = s.label.trim_start_matches("e = ").parse().unwrap();
        for p in &s.points {
            let expected = if p.x <= 40.0 + 1e-3 {
                p.x.to_radians().cos().powf(e)
            } else {
                0.0
            };
            assert!((p.y - expected).abs() < 1e-4, "e = {e}, φ = {}", p.x);
        }
    }
    for s in cos_lobe_series(&[3.0, 50.0], Reflection::Phong) {
        let n: f32 = s.label.trim_start_matches("n = ").parse().unwrap();
        for p in &s.points {
            assert!((p.y - p.x.to_radians().cos().powf(n)).abs() < 1e-4);
        }
    }
    for s in attenuation_series(&[(1.0, 0.5, 0.25)], 8.0) {
        for p in &s.points {
            assert!((p.y - 1.0 / (1.0 + 0.5 * p.x + 0.25 * p.x * p.x)).abs() < 1e-5);
        }
    }
}

#[test]
fn plot_ticks_are_monotone_nice_and_inside_the_axes() {
    assert_eq!(
        nice_ticks(0.0, 90.0, 5).0,
        (0..=9).map(|k| k as f32 * 10.0).collect::<Vec<_>>()
    );
    assert_eq!(
        nice_ticks(0.0, 1.0, 5),
        (vec![0.0, 0.2, 0.4, 0.6, 0.8, 1.0], 1)
    );
    assert!(nice_ticks(1.0, 1.0, 5).0.is_empty());
    let params = PlotParams {
        x_label: "distance".into(),
        y_label: "factor".into(),
        title: Some("Attenuation".into()),
        y_range: Some((0.0, 1.1)),
        series: attenuation_series(&[(0.0, 0.0, 1.0), (1.0, 0.3, 0.0)], 7.0),
        ..PlotParams::default()
    };
    let frame = plot_frame(&params, PANEL);
    for (ticks, lo, hi) in [
        (&frame.x_ticks, frame.x_range.0, frame.x_range.1),
        (&frame.y_ticks, frame.y_range.0, frame.y_range.1),
    ] {
        assert!(ticks.len() >= 3);
        assert!(ticks.windows(2).all(|w| w[1] > w[0]));
        assert!(ticks.iter().all(|&t| t >= lo - 1e-4 && t <= hi + 1e-4));
    }
    let list = plot(&params, PANEL);
    // Curves stay inside the axes even where 1/d² leaves the range.
    for color in [PALETTE[0], PALETTE[1]] {
        let curves = strokes(&list, color, 3.0);
        let curve = curves.iter().max_by_key(|c| c.len()).unwrap();
        assert!(curve.len() > 50);
        for p in curve {
            assert!(
                p.cmpge(frame.min - 1e-3).all() && p.cmple(frame.max + 1e-3).all(),
                "{p}"
            );
        }
    }
}

/// The box of every text shape, from its outline's points.
fn text_boxes(list: &DisplayList) -> Vec<(String, Vec2, Vec2)> {
    list.shapes
        .iter()
        .filter_map(|s| match s {
            Shape::Text(t) => {
                let pts = points(&t.outline.commands);
                let min = pts.iter().copied().reduce(Vec2::min)?;
                let max = pts.iter().copied().reduce(Vec2::max)?;
                Some((t.text.clone(), min, max))
            }
            _ => None,
        })
        .collect()
}

#[test]
fn no_label_is_clipped_and_labels_are_readable() {
    let lists = [
        (
            "vectors",
            vector_diagram(&VectorDiagramParams::default(), PANEL),
            PANEL,
        ),
        (
            "lobes",
            reflection_lobes(&LobeParams::default(), PANEL),
            PANEL,
        ),
        (
            "types",
            reflection_types(&ReflectionTypesParams::default(), WIDE),
            WIDE,
        ),
        (
            "scanline",
            scanline_interpolation(&ScanlineParams::default(), PANEL),
            PANEL,
        ),
        (
            "normals",
            normal_transform(&NormalTransformParams::default(), WIDE),
            WIDE,
        ),
        (
            "mesh",
            face_vs_vertex_normals(&VertexNormalsParams::default(), WIDE),
            WIDE,
        ),
        (
            "plot",
            plot(
                &PlotParams {
                    x_label: "angle".into(),
                    y_label: "value".into(),
                    title: Some("Lobes".into()),
                    series: cos_lobe_series(&[1.0, 10.0], Reflection::BlinnPhong),
                    ..PlotParams::default()
                },
                PANEL,
            ),
            PANEL,
        ),
        (
            "spot",
            light_type(
                &LightTypeParams {
                    light: ShownLight::Spot {
                        exponent: 4.0,
                        cutoff_deg: 30.0,
                    },
                    ..LightTypeParams::default()
                },
                PANEL,
            ),
            PANEL,
        ),
    ];
    for (name, list, size) in &lists {
        let boxes = text_boxes(list);
        assert!(!boxes.is_empty(), "{name}");
        for (text, min, max) in boxes {
            assert!(
                min.cmpge(Vec2::ZERO).all() && max.cmple(*size).all(),
                "{name}: {text:?} at {min}…{max} leaves the canvas"
            );
        }
        for shape in &list.shapes {
            if let Shape::Text(t) = shape {
                assert!(t.size >= 16.0, "{name}: {:?} at {}", t.text, t.size);
            }
        }
    }
}

#[test]
fn odd_parameters_never_panic() {
    let nan = f32::NAN;
    let sizes = [
        Vec2::new(600.0, 420.0),
        Vec2::new(40.0, 30.0),
        Vec2::new(1.0, 1.0),
    ];
    for size in sizes {
        let mut lists = vec![
            vector_diagram(
                &VectorDiagramParams {
                    light: Vec2::new(2.0, -1.0),
                    eye: Vec2::ZERO,
                    surface: VectorSurface::Arc { radius: 0.0 },
                    psi: true,
                    ..VectorDiagramParams::default()
                },
                size,
            ),
            vector_diagram(
                &VectorDiagramParams {
                    light: Vec2::new(nan, 1.0),
                    vectors: Vec::new(),
                    ..VectorDiagramParams::default()
                },
                size,
            ),
            reflection_lobes(
                &LobeParams {
                    incidence_deg: 95.0,
                    series: vec![LobeSeries::phong(0.0), LobeSeries::blinn_phong(nan)],
                    ..LobeParams::default()
                },
                size,
            ),
            reflection_types(
                &ReflectionTypesParams {
                    incidence_deg: -30.0,
                    glossy_shininess: 0.0,
                    ..ReflectionTypesParams::default()
                },
                size,
            ),
            scanline_interpolation(
                &ScanlineParams {
                    vertices: [Vec2::ZERO, Vec2::splat(0.5), Vec2::ONE],
                    intensities: [nan, 2.0, -1.0],
                    scanline: 7.0,
                    ..ScanlineParams::default()
                },
                size,
            ),
            normal_transform(
                &NormalTransformParams {
                    scale: Vec2::new(0.0, 1.0),
                    ..NormalTransformParams::default()
                },
                size,
            ),
            normal_transform(
                &NormalTransformParams {
                    scale: Vec2::new(-1.0, 3.0),
                    shape: SurfaceShape::Line { angle_deg: 90.0 },
                    at: 5.0,
                    ..NormalTransformParams::default()
                },
                size,
            ),
            face_vs_vertex_normals(
                &VertexNormalsParams {
                    profile: vec![Vec2::ZERO, Vec2::ZERO, Vec2::ONE],
                    ..VertexNormalsParams::default()
                },
                size,
            ),
            face_vs_vertex_normals(
                &VertexNormalsParams {
                    profile: vec![Vec2::ONE],
                    ..VertexNormalsParams::default()
                },
                size,
            ),
            plot(&PlotParams::default(), size),
            plot(
                &PlotParams {
                    x_range: Some((1.0, -1.0)),
                    y_range: Some((0.0, 0.0)),
                    series: vec![Series::new("nan", vec![Vec2::new(nan, 1.0), Vec2::ONE])],
                    ..PlotParams::default()
                },
                size,
            ),
        ];
        for light in [
            ShownLight::Point,
            ShownLight::Spot {
                exponent: nan,
                cutoff_deg: 180.0,
            },
            ShownLight::Directional { angle_deg: 90.0 },
            ShownLight::Ambient,
        ] {
            lists.push(light_type(
                &LightTypeParams {
                    light,
                    height: 0.0,
                    ..LightTypeParams::default()
                },
                size,
            ));
        }
        for list in &lists {
            assert_eq!(list.size, size);
            assert!(shadelab::backend::png::render(list, 1.0).is_some());
        }
    }
}
