//! Resolution of the `[explain]` table into an [`explain::Primitive`].
//!
//! A key left out takes the primitive's `Default` (or, for values the default does not
//! hold, the value documented on [`ExplainSpec`]); a key that the kind does not use is
//! an error, so that a misplaced key never silently does nothing.

use glam::Vec2;

use super::{Key, Resolver, Result};
use crate::diagram::format::*;
use crate::diagram::messages::number;
use crate::display::Color;
use crate::explain::{
    self, LegendPosition, LightTypeParams, LobeParams, LobeSeries, NormalTransformParams, PALETTE,
    PlotParams, Primitive, ReflectionTypesParams, ScanlineParams, ShownLight, SurfaceShape,
    VectorDiagramParams, VectorSurface, VertexNormalsParams,
};
use crate::figure::Vector;
use crate::geometry::NormalWeighting;
use crate::lighting::Reflection;

/// Most curves (or lobe exponents) one diagram shows: one per distinct palette colour.
const MAX_SERIES: usize = PALETTE.len();
/// Most vertices of a face-vs-vertex-normals profile.
const MAX_PROFILE: usize = 32;

impl ExplainKind {
    /// The name written in files.
    fn name(self) -> &'static str {
        match self {
            Self::Vectors => "vectors",
            Self::Lobes => "lobes",
            Self::ReflectionTypes => "reflection-types",
            Self::LightType => "light-type",
            Self::Scanline => "scanline",
            Self::NormalTransform => "normal-transform",
            Self::FaceVsVertexNormals => "face-vs-vertex-normals",
            Self::Plot => "plot",
        }
    }

    /// The keys (besides `kind`) that this kind reads.
    fn keys(self) -> &'static [&'static str] {
        match self {
            Self::Vectors => &[
                "light_position",
                "eye_position",
                "surface",
                "radius",
                "vectors",
                "theta",
                "alpha",
                "psi",
                "values",
            ],
            Self::Lobes => &["incidence", "exponents", "models", "diffuse"],
            Self::ReflectionTypes => &["incidence", "shininess"],
            Self::LightType => &["light", "exponent", "cutoff", "angle", "height", "caption"],
            Self::Scanline => &["vertices", "intensities", "scanline", "p", "values"],
            Self::NormalTransform => &["scale", "shape", "angle", "at"],
            Self::FaceVsVertexNormals => &["profile", "weighting"],
            Self::Plot => &[
                "curves",
                "exponents",
                "model",
                "coefficients",
                "max_distance",
                "cutoff",
                "title",
                "x_label",
                "y_label",
                "x_range",
                "y_range",
                "legend",
            ],
        }
    }
}

fn reflection(spec: ReflectionSpec) -> Reflection {
    match spec {
        ReflectionSpec::Phong => Reflection::Phong,
        ReflectionSpec::BlinnPhong => Reflection::BlinnPhong,
    }
}

impl Resolver<'_> {
    /// Resolves `[explain]`; the primitive is drawn on `background` (the canvas's).
    pub(super) fn explain(
        &mut self,
        e: &ExplainSpec,
        background: Option<Color>,
    ) -> Result<Primitive> {
        self.only_kind_keys(e)?;
        Ok(match e.kind {
            ExplainKind::Vectors => Primitive::Vectors(VectorDiagramParams {
                background,
                ..self.vectors(e)?
            }),
            ExplainKind::Lobes => Primitive::Lobes(LobeParams {
                background,
                ..self.lobes(e)?
            }),
            ExplainKind::ReflectionTypes => {
                let d = ReflectionTypesParams::default();
                Primitive::ReflectionTypes(ReflectionTypesParams {
                    incidence_deg: self.incidence(e.incidence, d.incidence_deg)?,
                    glossy_shininess: self.optional(
                        "shininess",
                        e.shininess,
                        d.glossy_shininess,
                        |r, v| Ok(r.above_up_to(v, 0.0, 10_000.0)? as f32),
                    )?,
                    background,
                })
            }
            ExplainKind::LightType => Primitive::LightType(LightTypeParams {
                background,
                ..self.light_type(e)?
            }),
            ExplainKind::Scanline => Primitive::Scanline(ScanlineParams {
                background,
                ..self.scanline(e)?
            }),
            ExplainKind::NormalTransform => Primitive::NormalTransform(NormalTransformParams {
                background,
                ..self.normal_transform(e)?
            }),
            ExplainKind::FaceVsVertexNormals => {
                let d = VertexNormalsParams::default();
                Primitive::FaceVsVertexNormals(VertexNormalsParams {
                    profile: self.optional("profile", e.profile.as_ref(), d.profile, |r, p| {
                        r.profile(p)
                    })?,
                    weighting: match e.weighting {
                        Some(NormalsSpec::Area) => NormalWeighting::Area,
                        Some(NormalsSpec::Angle) => NormalWeighting::Angle,
                        None => d.weighting,
                    },
                    background,
                })
            }
            ExplainKind::Plot => Primitive::Plot(PlotParams {
                background,
                ..self.plot(e)?
            }),
        })
    }

    /// Rejects keys that `e.kind` does not read.
    fn only_kind_keys(&mut self, e: &ExplainSpec) -> Result<()> {
        let Ok(table) = toml::Table::try_from(e) else {
            return self.error("the `[explain]` table cannot be read back");
        };
        let allowed = e.kind.keys();
        match table
            .keys()
            .find(|k| k.as_str() != "kind" && !allowed.contains(&k.as_str()))
        {
            Some(key) => self.at(Key::Text(key.clone()), |r| {
                r.error(format!(
                    "`{key}` does not apply to kind = \"{}\"; it takes {}",
                    e.kind.name(),
                    allowed
                        .iter()
                        .map(|k| format!("`{k}`"))
                        .collect::<Vec<_>>()
                        .join(", ")
                ))
            }),
            None => Ok(()),
        }
    }

    /// `f(value)` at key `name` if the key is present, else `default`.
    fn optional<T, U>(
        &mut self,
        name: &'static str,
        value: Option<T>,
        default: U,
        f: impl FnOnce(&mut Self, T) -> Result<U>,
    ) -> Result<U> {
        match value {
            Some(v) => self.field(name, |r| f(r, v)),
            None => Ok(default),
        }
    }

    /// An error at key `name` if `present`.
    fn forbid(&mut self, present: bool, name: &'static str, why: &str) -> Result<()> {
        if present {
            self.field(name, |r| r.error(format!("`{name}` {why}")))
        } else {
            Ok(())
        }
    }

    fn incidence(&mut self, value: Option<f64>, default: f32) -> Result<f32> {
        self.optional("incidence", value, default, |r, v| {
            Ok(r.range(v, 0.0, 89.0)? as f32)
        })
    }

    /// A plane point `[x, y]` of a vector diagram: within ±100 and above the surface.
    fn above_surface(&mut self, v: [f64; 2]) -> Result<Vec2> {
        for c in v {
            self.range(c, -100.0, 100.0)?;
        }
        if v[1] <= 0.0 {
            return self.error("the position must be above the surface (y > 0)");
        }
        Ok(Vec2::new(v[0] as f32, v[1] as f32))
    }

    /// `[x, y]` with both coordinates in `min..=max`.
    fn point2(&mut self, v: [f64; 2], min: f64, max: f64) -> Result<Vec2> {
        let x = self.range(v[0], min, max)?;
        let y = self.range(v[1], min, max)?;
        Ok(Vec2::new(x as f32, y as f32))
    }

    fn vectors(&mut self, e: &ExplainSpec) -> Result<VectorDiagramParams> {
        let d = VectorDiagramParams::default();
        let light = self.optional("light_position", e.light_position, d.light, |r, v| {
            r.above_surface(v)
        })?;
        let eye = self.optional("eye_position", e.eye_position, d.eye, |r, v| {
            r.above_surface(v)
        })?;
        let default_radius = match d.surface {
            VectorSurface::Arc { radius } => radius,
            VectorSurface::Flat => 3.0,
        };
        let radius = self.optional("radius", e.radius, default_radius, |r, v| {
            Ok(r.range(v, 1.0, 1000.0)? as f32)
        })?;
        let surface = match e.surface {
            Some(VectorSurfaceSpec::Flat) => {
                self.forbid(
                    e.radius.is_some(),
                    "radius",
                    "applies only to `surface = \"arc\"`",
                )?;
                VectorSurface::Flat
            }
            Some(VectorSurfaceSpec::Arc) => VectorSurface::Arc { radius },
            None if e.radius.is_some() => VectorSurface::Arc { radius },
            None => d.surface,
        };
        let vectors = self.optional("vectors", e.vectors.as_ref(), d.vectors, |r, names| {
            r.vector_names(names)
        })?;
        Ok(VectorDiagramParams {
            light,
            eye,
            surface,
            vectors,
            theta: e.theta.unwrap_or(d.theta),
            alpha: e.alpha.unwrap_or(d.alpha),
            psi: e.psi.unwrap_or(d.psi),
            values: e.values.unwrap_or(d.values),
            background: d.background,
        })
    }

    fn vector_names(&mut self, names: &[String]) -> Result<Vec<Vector>> {
        if names.is_empty() {
            return self.error("name at least one of \"N\", \"L\", \"V\", \"R\", \"H\"");
        }
        let mut vectors = Vec::with_capacity(names.len());
        for (i, n) in names.iter().enumerate() {
            let v = self.at(Key::Index(i), |r| {
                match Vector::ALL
                    .into_iter()
                    .find(|v| v.letter().eq_ignore_ascii_case(n))
                {
                    Some(v) if vectors.contains(&v) => r.error(format!("`{n}` is listed twice")),
                    Some(v) => Ok(v),
                    None => r.error(format!("unknown vector `{n}`; use N, L, V, R or H")),
                }
            })?;
            vectors.push(v);
        }
        Ok(vectors)
    }

    /// 1 to [`MAX_SERIES`] exponents, each above `min` (`open`) or at least `min`, and at
    /// most 10 000.
    fn exponents(&mut self, values: &[f64], min: f64, open: bool) -> Result<Vec<f32>> {
        if values.is_empty() || values.len() > MAX_SERIES {
            return self.error(format!("give 1 to {MAX_SERIES} exponents"));
        }
        values
            .iter()
            .enumerate()
            .map(|(i, &v)| {
                self.at(Key::Index(i), |r| {
                    let v = if open {
                        r.above_up_to(v, min, 10_000.0)?
                    } else {
                        r.range(v, min, 10_000.0)?
                    };
                    Ok(v as f32)
                })
            })
            .collect()
    }

    fn lobes(&mut self, e: &ExplainSpec) -> Result<LobeParams> {
        let d = LobeParams::default();
        let incidence_deg = self.incidence(e.incidence, d.incidence_deg)?;
        let mut default_exponents: Vec<f32> = Vec::new();
        let mut default_models: Vec<Reflection> = Vec::new();
        for s in &d.series {
            if !default_exponents.contains(&s.shininess) {
                default_exponents.push(s.shininess);
            }
            if !default_models.contains(&s.reflection) {
                default_models.push(s.reflection);
            }
        }
        let exponents = self.optional(
            "exponents",
            e.exponents.as_deref(),
            default_exponents,
            |r, v| r.exponents(v, 0.0, true),
        )?;
        let models = self.optional("models", e.models.as_deref(), default_models, |r, m| {
            if m.is_empty() || m.len() > 2 || (m.len() == 2 && m[0] == m[1]) {
                return r.error("give \"phong\", \"blinn-phong\" or both");
            }
            Ok(m.iter().map(|&s| reflection(s)).collect())
        })?;
        // Each exponent has one colour (every other palette entry, so neighbours contrast);
        // Blinn-Phong is dashed.
        let series = exponents
            .iter()
            .enumerate()
            .flat_map(|(i, &n)| {
                models.iter().map(move |&model| {
                    let lobe = match model {
                        Reflection::Phong => LobeSeries::phong(n),
                        Reflection::BlinnPhong => LobeSeries::blinn_phong(n),
                    };
                    LobeSeries {
                        color: Some(PALETTE[(i * 2) % PALETTE.len()]),
                        ..lobe
                    }
                })
            })
            .collect();
        Ok(LobeParams {
            incidence_deg,
            series,
            diffuse: e.diffuse.unwrap_or(d.diffuse),
            background: d.background,
        })
    }

    fn light_type(&mut self, e: &ExplainSpec) -> Result<LightTypeParams> {
        let d = LightTypeParams::default();
        let kind = e.light.unwrap_or(match d.light {
            ShownLight::Point => LightType::Point,
            ShownLight::Spot { .. } => LightType::Spot,
            ShownLight::Directional { .. } => LightType::Directional,
            ShownLight::Ambient => LightType::Ambient,
        });
        let is_spot = kind == LightType::Spot;
        self.forbid(
            e.exponent.is_some() && !is_spot,
            "exponent",
            "applies only to `light = \"spot\"`",
        )?;
        self.forbid(
            e.cutoff.is_some() && !is_spot,
            "cutoff",
            "applies only to `light = \"spot\"`",
        )?;
        self.forbid(
            e.angle.is_some() && kind != LightType::Directional,
            "angle",
            "applies only to `light = \"directional\"`",
        )?;
        self.forbid(
            e.height.is_some() && !matches!(kind, LightType::Point | LightType::Spot),
            "height",
            "applies only to point and spot lights",
        )?;
        let light = match kind {
            LightType::Point => ShownLight::Point,
            LightType::Ambient => ShownLight::Ambient,
            LightType::Spot => ShownLight::Spot {
                exponent: self.optional("exponent", e.exponent, 8.0, |r, v| {
                    Ok(r.range(v, 0.0, 10_000.0)? as f32)
                })?,
                cutoff_deg: self.optional("cutoff", e.cutoff, 35.0, |r, v| {
                    Ok(r.above_up_to(v, 0.0, 90.0)? as f32)
                })?,
            },
            LightType::Directional => ShownLight::Directional {
                angle_deg: self.optional("angle", e.angle, 30.0, |r, v| {
                    Ok(r.range(v, -80.0, 80.0)? as f32)
                })?,
            },
        };
        Ok(LightTypeParams {
            light,
            height: self.optional("height", e.height, d.height, |r, v| {
                Ok(r.range(v, 0.1, 5.0)? as f32)
            })?,
            caption: e.caption.unwrap_or(d.caption),
            background: d.background,
        })
    }

    fn scanline(&mut self, e: &ExplainSpec) -> Result<ScanlineParams> {
        let d = ScanlineParams::default();
        let vertices = self.optional("vertices", e.vertices, d.vertices, |r, v| {
            let mut out = [Vec2::ZERO; 3];
            for (i, p) in v.into_iter().enumerate() {
                out[i] = r.at(Key::Index(i), |r| r.point2(p, 0.0, 1.0))?;
            }
            if (out[1] - out[0]).perp_dot(out[2] - out[0]).abs() < 0.01 {
                return r.error("the three vertices must span a triangle, not lie on one line");
            }
            Ok(out)
        })?;
        let intensities = self.optional("intensities", e.intensities, d.intensities, |r, v| {
            let mut out = [0.0f32; 3];
            for (i, c) in v.into_iter().enumerate() {
                out[i] = r.at(Key::Index(i), |r| r.range(c, 0.0, 1.0))? as f32;
            }
            Ok(out)
        })?;
        Ok(ScanlineParams {
            vertices,
            intensities,
            scanline: self.optional("scanline", e.scanline, d.scanline, |r, v| {
                Ok(r.open_range(v, 0.0, 1.0)? as f32)
            })?,
            p: self.optional("p", e.p, d.p, |r, v| Ok(r.range(v, 0.0, 1.0)? as f32))?,
            values: e.values.unwrap_or(d.values),
            background: d.background,
        })
    }

    fn normal_transform(&mut self, e: &ExplainSpec) -> Result<NormalTransformParams> {
        let d = NormalTransformParams::default();
        let scale = self.optional("scale", e.scale, d.scale, |r, v| r.point2(v, 0.1, 10.0))?;
        let line = match e.shape {
            Some(ShapeSpec::Line) => true,
            Some(ShapeSpec::Circle) => false,
            None => matches!(d.shape, SurfaceShape::Line { .. }),
        };
        self.forbid(
            e.angle.is_some() && !line,
            "angle",
            "applies only to `shape = \"line\"`",
        )?;
        let (shape, at) = if line {
            let angle_deg = self.optional("angle", e.angle, 45.0, |r, v| {
                Ok(r.range(v, -180.0, 180.0)? as f32)
            })?;
            let at = self.optional("at", e.at, 0.0, |r, v| Ok(r.range(v, -1.0, 1.0)? as f32))?;
            (SurfaceShape::Line { angle_deg }, at)
        } else {
            let at = self.optional("at", e.at, d.at, |r, v| {
                Ok(r.range(v, -360.0, 360.0)? as f32)
            })?;
            (SurfaceShape::Circle, at)
        };
        Ok(NormalTransformParams {
            scale,
            shape,
            at,
            background: d.background,
        })
    }

    fn profile(&mut self, points: &[[f64; 2]]) -> Result<Vec<Vec2>> {
        if !(2..=MAX_PROFILE).contains(&points.len()) {
            return self.error(format!("a profile has 2 to {MAX_PROFILE} vertices"));
        }
        let mut out: Vec<Vec2> = Vec::with_capacity(points.len());
        for (i, &p) in points.iter().enumerate() {
            let v = self.at(Key::Index(i), |r| {
                let v = r.point2(p, 0.0, 1.0)?;
                match out.last() {
                    Some(prev) if v.x <= prev.x + 1e-3 => {
                        r.error("the vertices must go from left to right (x increasing)")
                    }
                    _ => Ok(v),
                }
            })?;
            out.push(v);
        }
        Ok(out)
    }

    fn range2(&mut self, v: [f64; 2]) -> Result<(f32, f32)> {
        let lo = self.at(Key::Index(0), |r| r.range(v[0], -1e6, 1e6))?;
        let hi = self.at(Key::Index(1), |r| r.range(v[1], -1e6, 1e6))?;
        if hi <= lo {
            return self.at(Key::Index(1), |r| {
                r.error(format!(
                    "the range must increase: {} is not above {}",
                    number(hi),
                    number(lo)
                ))
            });
        }
        Ok((lo as f32, hi as f32))
    }

    fn plot(&mut self, e: &ExplainSpec) -> Result<PlotParams> {
        let d = PlotParams::default();
        let Some(curves) = e.curves else {
            return self.error(
                "a plot needs `curves = \"cos-lobe\"`, `\"attenuation\"` or `\"spot-falloff\"`",
            );
        };
        let not_for = |curve: &str| format!("does not apply to `curves = \"{curve}\"`");
        let (series, x_label, y_label, default_y) = match curves {
            CurvesSpec::CosLobe => {
                for (present, name) in [
                    (e.coefficients.is_some(), "coefficients"),
                    (e.max_distance.is_some(), "max_distance"),
                    (e.cutoff.is_some(), "cutoff"),
                ] {
                    self.forbid(present, name, &not_for("cos-lobe"))?;
                }
                let exponents = self.optional(
                    "exponents",
                    e.exponents.as_deref(),
                    vec![1.0, 5.0, 20.0, 100.0],
                    |r, v| r.exponents(v, 0.0, true),
                )?;
                let model = reflection(e.model.unwrap_or_default());
                (
                    explain::cos_lobe_series(&exponents, model),
                    "angle between R and V (degrees)",
                    "specular term",
                    None,
                )
            }
            CurvesSpec::Attenuation => {
                for (present, name) in [
                    (e.exponents.is_some(), "exponents"),
                    (e.model.is_some(), "model"),
                    (e.cutoff.is_some(), "cutoff"),
                ] {
                    self.forbid(present, name, &not_for("attenuation"))?;
                }
                let sets = self.optional(
                    "coefficients",
                    e.coefficients.as_deref(),
                    vec![
                        (1.0, 0.0, 0.0),
                        (1.0, 0.5, 0.0),
                        (1.0, 0.0, 0.25),
                        (0.0, 0.0, 1.0),
                    ],
                    |r, sets| r.attenuation_sets(sets),
                )?;
                let max_distance =
                    self.optional("max_distance", e.max_distance, 10.0, |r, v| {
                        Ok(r.open_range(v, 0.0, 1e4)? as f32)
                    })?;
                // Without a constant term the factor is unbounded near the light; show
                // the range of the bounded curves then.
                let unbounded = sets.iter().any(|&(kc, _, _)| kc <= 0.0);
                (
                    explain::attenuation_series(&sets, max_distance),
                    "distance d",
                    "attenuation factor",
                    unbounded.then_some((0.0, 1.1)),
                )
            }
            CurvesSpec::SpotFalloff => {
                for (present, name) in [
                    (e.model.is_some(), "model"),
                    (e.coefficients.is_some(), "coefficients"),
                    (e.max_distance.is_some(), "max_distance"),
                ] {
                    self.forbid(present, name, &not_for("spot-falloff"))?;
                }
                let exponents = self.optional(
                    "exponents",
                    e.exponents.as_deref(),
                    vec![1.0, 4.0, 16.0, 64.0],
                    |r, v| r.exponents(v, 0.0, false),
                )?;
                let cutoff = self.optional("cutoff", e.cutoff, 60.0, |r, v| {
                    Ok(r.above_up_to(v, 0.0, 90.0)? as f32)
                })?;
                (
                    explain::spot_falloff_series(&exponents, cutoff),
                    "angle φ off the axis (degrees)",
                    "spot factor",
                    None,
                )
            }
        };
        let x_range = self.optional("x_range", e.x_range, d.x_range, |r, v| {
            r.range2(v).map(Some)
        })?;
        let y_range = self.optional("y_range", e.y_range, default_y.or(d.y_range), |r, v| {
            r.range2(v).map(Some)
        })?;
        Ok(PlotParams {
            title: e.title.clone().or(d.title),
            x_label: e.x_label.clone().unwrap_or_else(|| x_label.to_owned()),
            y_label: e.y_label.clone().unwrap_or_else(|| y_label.to_owned()),
            x_range,
            y_range,
            series,
            legend: match e.legend {
                Some(LegendSpec::Auto) => LegendPosition::Auto,
                Some(LegendSpec::TopRight) => LegendPosition::TopRight,
                Some(LegendSpec::TopLeft) => LegendPosition::TopLeft,
                Some(LegendSpec::BottomRight) => LegendPosition::BottomRight,
                Some(LegendSpec::BottomLeft) => LegendPosition::BottomLeft,
                Some(LegendSpec::Hidden) => LegendPosition::Hidden,
                None => d.legend,
            },
            background: d.background,
        })
    }

    fn attenuation_sets(&mut self, sets: &[[f64; 3]]) -> Result<Vec<(f32, f32, f32)>> {
        if sets.is_empty() || sets.len() > MAX_SERIES {
            return self.error(format!("give 1 to {MAX_SERIES} sets [kc, kl, kq]"));
        }
        sets.iter()
            .enumerate()
            .map(|(i, &set)| {
                self.at(Key::Index(i), |r| {
                    let mut k = [0.0f32; 3];
                    for (j, c) in set.into_iter().enumerate() {
                        k[j] = r.at(Key::Index(j), |r| r.range(c, 0.0, 1e4))? as f32;
                    }
                    if k.iter().all(|&c| c == 0.0) {
                        return r.error("attenuation [kc, kl, kq] must not be all zero");
                    }
                    Ok((k[0], k[1], k[2]))
                })
            })
            .collect()
    }
}
