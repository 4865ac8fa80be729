//! The reflection model for [`LANES`](crate::lanes::LANES) points at once: the per-pixel kernel of the
//! rasterizer and of the vector refinement, and what lights flat faces and Gouraud
//! vertices when a mesh is lowered.
//!
//! [`light_terms`](super::light_terms) stays the definition; this is the same model
//! arranged for throughput, and a test holds it to the scalar [`shade`](super::shade)
//! within 1/255 on random scenes. What differs is only how it is computed:
//!
//! - everything per light and material that does not depend on the point (`kd·Ld`,
//!   `ks·Ls`, the sum of the ambient terms, whether attenuation is the identity) is taken
//!   once per object, in [`LaneShader::new`];
//! - `x^n` is `2^(n·log2 x)` with short polynomials (relative error below 4·10⁻⁶, far below
//!   what an 8-bit channel shows) instead of `powf`;
//! - lanes that are not lit compute the same formulas and are masked off, so there is no
//!   branch per point, only per light and lane set: a set with no lit point skips the
//!   light (exactly: its terms are 0), and one whose highlights are all below 2⁻²⁴ skips
//!   the power (far below the power's own error).

use glam::Vec3;

use super::{Attenuation, Illumination, Light, LightKind, Material, Reflection, Rgb};
use crate::lanes::{F32s, I32s, Isa, Lanes, Vec3s, finite_positive};

/// [`LANES`](crate::lanes::LANES) points being lit, in eye space (the lanes of a
/// [`SurfacePoint`](super::SurfacePoint)).
#[derive(Clone, Copy, Debug)]
pub struct SurfacePoints<S: Isa> {
    /// Positions `p`, each times its [`inv_w`](Self::inv_w): `p/w` as a rasterizer
    /// interpolates it, or `p` itself where `inv_w` is 1.
    pub position_w: Vec3s<S>,
    /// Positive `1/w` factors of [`position_w`](Self::position_w). Directions from the
    /// points need no division by them (`light·(1/w) − p/w` points the way `light − p`
    /// does); only distances do.
    pub inv_w: F32s<S>,
    /// Unit normals `N`.
    pub normal: Vec3s<S>,
    /// Unit vectors `V` towards the viewer.
    pub to_viewer: Vec3s<S>,
}

impl<S: Isa> SurfacePoints<S> {
    /// The points at `position_w / inv_w`, with the interpolated `normal` made unit (the
    /// `fallback` normals where it vanishes; they are built only then, which is rare) and
    /// V towards an eye at the origin, or the constant (0, 0, 1) when `orthographic`: what
    /// both the rasterizer and the vector refinement light at a Phong-shaded point.
    #[inline(always)]
    pub(crate) fn interpolated(
        position_w: Vec3s<S>,
        inv_w: F32s<S>,
        normal: Vec3s<S>,
        fallback: impl FnOnce() -> Vec3s<S>,
        orthographic: bool,
    ) -> Self {
        let isa = inv_w.isa();
        let squared = normal.dot(normal);
        let unit = normal.scale(isa.f(1.0) / squared.sqrt());
        let usable = finite_positive(squared);
        let normal = if usable.all() {
            unit
        } else {
            Vec3s::select(usable, unit, fallback())
        };
        let to_viewer = if orthographic {
            isa.vec3(Vec3::Z)
        } else {
            direction_or(-position_w, isa.vec3(Vec3::Z))
        };
        Self {
            position_w,
            inv_w,
            normal,
            to_viewer,
        }
    }
}

/// The model's settings for one object, prepared for [`LaneShader::shade`].
#[derive(Clone, Debug, PartialEq)]
pub struct LaneShader {
    /// `Σ ka·La` over all lights: the ambient terms do not depend on the point.
    ambient: Rgb,
    /// The lights that have a direction (ambient lights only add to `ambient`).
    lights: Vec<LaneLight>,
    form: Form,
}

/// What the object's formula needs per point.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Form {
    Phong {
        blinn: bool,
        shininess: f32,
    },
    ToonBands {
        levels: f32,
    },
    TwoTone {
        threshold: f32,
        lit: Rgb,
        unlit: Rgb,
    },
}

/// One light with the material's coefficients multiplied in.
#[derive(Clone, Copy, Debug, PartialEq)]
struct LaneLight {
    kind: LaneLightKind,
    /// `kd·Ld`.
    diffuse: Rgb,
    /// `ks·Ls`.
    specular: Rgb,
    /// `None` when the factor is 1 at every distance.
    attenuation: Option<Attenuation>,
    /// The closeness (`R·V` or `N·H`) below which this light's specular term is under
    /// [`NEGLIGIBLE`] in every channel, whatever the point: a set of points all below it
    /// skips the power.
    faint_highlight: f32,
}

/// A term this small changes no 8-bit channel: it is 2⁶ times smaller than the error
/// of the lanes' `x^n` itself (relative 4·10⁻⁶, see [`pow_unit`]).
const NEGLIGIBLE: f32 = 1.0 / (1 << 24) as f32;

#[derive(Clone, Copy, Debug, PartialEq)]
enum LaneLightKind {
    Directional {
        to_light: Vec3,
    },
    Point {
        position: Vec3,
    },
    Spot {
        position: Vec3,
        direction: Vec3,
        exponent: f32,
        cos_cutoff: f32,
    },
}

impl LaneShader {
    /// Prepares `material` under `lights` with `illumination`.
    pub fn new(material: &Material, lights: &[Light], illumination: Illumination) -> Self {
        let mut shader = Self {
            ambient: Rgb::ZERO,
            lights: Vec::with_capacity(lights.len()),
            form: Form::ToonBands { levels: 1.0 },
        };
        shader.prepare(material, lights, illumination);
        shader
    }

    /// [`LaneShader::new`] in place, reusing this shader's storage.
    pub fn prepare(&mut self, material: &Material, lights: &[Light], illumination: Illumination) {
        self.ambient = lights.iter().fold(Rgb::ZERO, |sum, light| {
            sum + material.ambient * light.ambient
        });
        self.lights.clear();
        self.lights.extend(lights.iter().filter_map(|light| {
            let kind = match light.kind {
                LightKind::Ambient => return None,
                LightKind::Directional { direction } => LaneLightKind::Directional {
                    to_light: -direction,
                },
                LightKind::Point { position } => LaneLightKind::Point { position },
                LightKind::Spot {
                    position,
                    direction,
                    exponent,
                    cos_cutoff,
                } => LaneLightKind::Spot {
                    position,
                    direction,
                    exponent,
                    cos_cutoff,
                },
            };
            let specular = material.specular * light.specular;
            let attenuation = (light.attenuation != Attenuation::NONE).then_some(light.attenuation);
            Some(LaneLight {
                kind,
                diffuse: material.diffuse * light.diffuse,
                specular,
                attenuation,
                faint_highlight: faint_highlight(specular, attenuation, material.shininess),
            })
        }));
        self.form = match illumination {
            Illumination::Phong(reflection) => Form::Phong {
                blinn: reflection == Reflection::BlinnPhong,
                shininess: material.shininess,
            },
            // Beyond 2²⁰ bands are finer than any 8-bit step (and the lane `ceil` needs
            // values below 2²²).
            Illumination::ToonBands { levels } => Form::ToonBands {
                levels: levels.clamp(1, 1 << 20) as f32,
            },
            Illumination::ToonTwoTone {
                threshold,
                lit,
                unlit,
            } => Form::TwoTone {
                threshold,
                lit,
                unlit,
            },
        };
    }

    /// The colours at `points`, clamped to [0, 1] per channel, as [`shade`](super::shade)
    /// computes them one point at a time.
    #[inline(always)]
    pub fn shade<S: Isa>(&self, points: &SurfacePoints<S>) -> Vec3s<S> {
        let n = points.normal;
        let v = points.to_viewer;
        let (p_w, inv_w) = (points.position_w, points.inv_w);
        let isa = inv_w.isa();
        let mut sum = isa.vec3(self.ambient);
        let mut any_lit = isa.f(0.0);
        for light in &self.lights {
            let (l, distance_factor, spot) = match light.kind {
                LaneLightKind::Directional { to_light } => (isa.vec3(to_light), isa.f(1.0), None),
                LaneLightKind::Point { position } => {
                    let (l, distance_w) =
                        direction_and_length(isa.vec3(position).scale(inv_w) - p_w);
                    (l, attenuation(light.attenuation, distance_w, inv_w), None)
                }
                LaneLightKind::Spot {
                    position,
                    direction,
                    exponent,
                    cos_cutoff,
                } => {
                    let (l, distance_w) =
                        direction_and_length(isa.vec3(position).scale(inv_w) - p_w);
                    let cos_phi = (-l).dot(isa.vec3(direction));
                    let inside = cos_phi.ge(isa.f(cos_cutoff));
                    let cone = pow_unit(cos_phi.max(isa.f(0.0)), exponent);
                    let spot = inside.select(cone, isa.f(0.0));
                    (
                        l,
                        attenuation(light.attenuation, distance_w, inv_w),
                        Some(spot),
                    )
                }
            };
            let falloff = match spot {
                Some(spot) => distance_factor * spot,
                None => distance_factor,
            };
            let n_dot_l = n.dot(l);
            match self.form {
                Form::Phong { blinn, shininess } => {
                    // The model's condition is `N·L > 0` and a positive falloff; the
                    // falloff is never negative or NaN, and where it is 0 both terms
                    // below are 0 anyway. (One compare: LLVM handles masks combined with
                    // `&` badly, through 16-bit lanes.)
                    let lit = n_dot_l.gt(isa.f(0.0));
                    // No lit point: both terms are 0, and adding 0 changes nothing.
                    if !lit.any() {
                        continue;
                    }
                    let zero = isa.f(0.0);
                    let diffuse = lit.select(n_dot_l * falloff, zero);
                    sum = sum + isa.vec3(light.diffuse).scale(diffuse);
                    let closeness = if blinn {
                        n.dot(direction_or_zero(l + v))
                    } else {
                        let reflected = n.scale(n_dot_l * 2.0) - l;
                        reflected.dot(v)
                    };
                    // Faint lanes get no term even when others are bright, so that a
                    // point's colour never depends on the points beside it in the lanes.
                    let bright = closeness.ge(isa.f(light.faint_highlight));
                    if bright.bits() & lit.bits() != 0 {
                        let highlight = pow_unit(closeness.max(zero), shininess);
                        let specular = lit.select(bright.select(highlight * falloff, zero), zero);
                        sum = sum + isa.vec3(light.specular).scale(specular);
                    }
                }
                Form::ToonBands { levels } => {
                    // Unlit everywhere: every band is 0.
                    if !n_dot_l.gt(isa.f(0.0)).any() {
                        continue;
                    }
                    let band = (n_dot_l.max(isa.f(0.0)) * levels).ceil() / isa.f(levels);
                    sum = sum + isa.vec3(light.diffuse).scale(band * falloff);
                }
                Form::TwoTone { threshold, .. } => {
                    // Lit where `N·L > threshold` with a positive falloff: the largest
                    // such falloff is positive.
                    let lit = n_dot_l.gt(isa.f(threshold));
                    any_lit = any_lit.max(lit.select(falloff, isa.f(0.0)));
                }
            }
        }
        let color = match self.form {
            Form::TwoTone { lit, unlit, .. } => {
                Vec3s::select(any_lit.gt(isa.f(0.0)), isa.vec3(lit), isa.vec3(unlit))
            }
            _ => sum,
        };
        Vec3s {
            x: color.x.clamp(0.0, 1.0),
            y: color.y.clamp(0.0, 1.0),
            z: color.z.clamp(0.0, 1.0),
        }
    }
}

/// `v / |v|` and `|v|`; the direction is zero where `|v|` is zero or not finite (as the
/// scalar model's `direction_and_length`).
#[inline(always)]
fn direction_and_length<S: Isa>(v: Vec3s<S>) -> (Vec3s<S>, F32s<S>) {
    let isa = v.x.isa();
    let squared = v.dot(v);
    let length = squared.sqrt();
    let unit = v.scale(isa.f(1.0) / length);
    (
        Vec3s::select(finite_positive(squared), unit, isa.vec3(Vec3::ZERO)),
        length,
    )
}

/// `v / |v|`, zero where `|v|` is zero or not finite.
#[inline(always)]
fn direction_or_zero<S: Isa>(v: Vec3s<S>) -> Vec3s<S> {
    direction_or(v, v.x.isa().vec3(Vec3::ZERO))
}

/// `v / |v|`, `fallback` where `|v|` is zero or not finite.
#[inline(always)]
fn direction_or<S: Isa>(v: Vec3s<S>, fallback: Vec3s<S>) -> Vec3s<S> {
    let isa = v.x.isa();
    let squared = v.dot(v);
    let unit = v.scale(isa.f(1.0) / squared.sqrt());
    Vec3s::select(finite_positive(squared), unit, fallback)
}

/// [`LaneLight::faint_highlight`] for a light of `specular` colour (`ks·Ls`) and
/// `attenuation` on a material of exponent `shininess`: where `x^n · peak` is below
/// [`NEGLIGIBLE`], `peak` being the largest channel times the largest falloff (spot
/// factors are at most 1; `1/kc` bounds an attenuation without negative terms).
fn faint_highlight(specular: Rgb, attenuation: Option<Attenuation>, shininess: f32) -> f32 {
    let falloff = match attenuation {
        None => 1.0,
        Some(a) if a.constant > 0.0 && a.linear >= 0.0 && a.quadratic >= 0.0 => 1.0 / a.constant,
        Some(_) => f32::INFINITY,
    };
    let peak = specular.max_element() * falloff;
    if shininess.is_nan() || shininess <= 0.0 || peak.is_nan() || peak < 0.0 {
        // `x^0` is 1 everywhere, and the rest gives no bound.
        f32::NEG_INFINITY
    } else if peak == 0.0 {
        // No specular colour: the term is 0 at every point.
        f32::INFINITY
    } else if peak.is_infinite() {
        // Only `x ≤ 0` is known to give 0.
        0.0
    } else {
        (NEGLIGIBLE / peak).powf(1.0 / shininess)
    }
}

/// `1 / (kc + kl·d + kq·d²)` at distances `d = distance_w / inv_w`, 0 where the
/// denominator is not positive.
#[inline(always)]
fn attenuation<S: Isa>(
    attenuation: Option<Attenuation>,
    distance_w: F32s<S>,
    inv_w: F32s<S>,
) -> F32s<S> {
    let isa = inv_w.isa();
    let Some(a) = attenuation else {
        return isa.f(1.0);
    };
    let d = distance_w / inv_w;
    let denominator = isa.f(a.constant) + d * a.linear + d * a.quadratic * d;
    let positive = denominator.gt(isa.f(0.0));
    positive.select(isa.f(1.0) / denominator, isa.f(0.0))
}

/// `x^n` for `x` in [0, 1] (slightly above 1 is fine) and `n ≥ 0`, as `x.powf(n)` there:
/// `2^(n·log2 x)`, with `0^n = 0` for `n > 0` and `x^0 = 1`. Relative error below 4·10⁻⁶
/// where the result is above 10⁻⁶.
#[inline(always)]
fn pow_unit<S: Isa>(x: F32s<S>, n: f32) -> F32s<S> {
    let isa = x.isa();
    if n == 0.0 {
        return isa.f(1.0);
    }
    let result = exp2(log2(x) * n);
    // log2 is not evaluated for zero (and subnormals, whose powers vanish for any n worth
    // drawing); x^n is 0 there for n > 0 and infinite for n < 0.
    let zero_power = if n > 0.0 { 0.0 } else { f32::INFINITY };
    x.ge(isa.f(f32::MIN_POSITIVE))
        .select(result, isa.f(zero_power))
}

/// `log2 x` for normal positive `x`: the exponent plus `log2 m` of the mantissa, scaled
/// into [√½, √2), from the series `log m = 2·atanh((m−1)/(m+1))` (five terms; the next is
/// below 10⁻⁹).
#[inline(always)]
fn log2<S: Isa>(x: F32s<S>) -> F32s<S> {
    const C1: f32 = 2.0 * std::f32::consts::LOG2_E;
    let isa = x.isa();
    let bits = x.to_bits();
    let exponent = (bits.shr::<23>() & isa.i(0xff)) - isa.i(127);
    let mantissa = ((bits & isa.i(0x007f_ffff)) | isa.i(0x3f80_0000)).to_float_bits();
    let big = mantissa.gt(isa.f(std::f32::consts::SQRT_2));
    let mantissa = big.select(mantissa * 0.5, mantissa);
    let exponent = exponent.to_f32() + big.select(isa.f(1.0), isa.f(0.0));
    let t = (mantissa + -1.0) / (mantissa + 1.0);
    let t2 = t * t;
    let t4 = t2 * t2;
    // Grouped in pairs (Estrin's scheme) rather than nested (Horner's): the same terms
    // with a shorter chain of dependent operations, which is what a lane set waits on.
    let low = t2 * (C1 / 3.0) + C1;
    let high = t2 * (C1 / 7.0) + C1 / 5.0 + t4 * (C1 / 9.0);
    let series = low + t4 * high;
    exponent + t * series
}

/// `2^y`: an integer power set in the exponent bits times `e^(f·ln 2)` for the remaining
/// `f` in [−½, ½], by its Taylor series to the sixth power (error below 1.3·10⁻⁷). Below
/// 2⁻¹²⁵ the result is 0, above 2¹²⁷ infinite.
#[inline(always)]
fn exp2<S: Isa>(y: F32s<S>) -> F32s<S> {
    let isa = y.isa();
    let clamped = y.clamp(-126.0, 127.0);
    let whole = clamped.round_even();
    let u = (clamped - whole) * std::f32::consts::LN_2;
    // Estrin's scheme, as in `log2`: (1 + u) + u²·(½ + u/6) + u⁴·(1/24 + u/120 + u²/720).
    let u2 = u * u;
    let u4 = u2 * u2;
    let low = u + 1.0 + u2 * (u * (1.0 / 6.0) + 0.5);
    let high = u * (1.0 / 120.0) + 1.0 / 24.0 + u2 * (1.0 / 720.0);
    let series = low + u4 * high;
    let scaled = (series.to_bits() + clamped.round_even_i32().shl::<23>()).to_float_bits();
    let tiny = y.lt(isa.f(-125.0));
    let huge = y.gt(isa.f(127.0));
    let result = tiny.select(isa.f(0.0), scaled);
    huge.select(isa.f(f32::INFINITY), result)
}

/// ½ − 2⁻²⁵, the float just below ½. For a float `x` in [0, 2²²], `x + ROUND_UP` rounded
/// (to nearest, ties to even, as every float addition is) and then truncated is `x`
/// rounded with ties away from zero (`f32::round`): below a half the sum stays below the
/// next integer, because it is closer to the float below that integer than to it; at a
/// half or above it reaches the next integer. (Adding ½ instead is wrong at the float
/// below ½, whose sum ties up to 1.)
const ROUND_UP: f32 = f32::from_bits(0x3eff_ffff);

/// The 8-bit values of colours clamped to [0, 1], `round(255·c)` per channel as
/// [`to_rgb8`](super::to_rgb8) gives them (by other steps, which are fewer in lanes),
/// packed as little-endian RGBA words with alpha 255.
#[inline(always)]
pub(crate) fn to_rgba8<S: Isa>(color: Vec3s<S>) -> I32s<S> {
    unit_to_rgba8(Vec3s {
        x: color.x.clamp(0.0, 1.0),
        y: color.y.clamp(0.0, 1.0),
        z: color.z.clamp(0.0, 1.0),
    })
}

/// [`to_rgba8`] of colours already in [0, 1] (not NaN), such as
/// [`LaneShader::shade`] gives: clamping them again changes no bit.
#[inline(always)]
pub(crate) fn unit_to_rgba8<S: Isa>(color: Vec3s<S>) -> I32s<S> {
    let (r, g, b) = (byte(color.x), byte(color.y), byte(color.z));
    r | g.shl::<8>() | b.shl::<16>() | color.x.isa().i(0xff00_0000_u32 as i32)
}

/// `round(255·c)` in each lane, for `c` in [0, 1]. (A function, not a closure in
/// [`unit_to_rgba8`]: closures are not inlined for certain, and one compiled on its own
/// has no AVX2, so each lane operation in it became a call.)
#[inline(always)]
fn byte<S: Isa>(c: F32s<S>) -> I32s<S> {
    (c * 255.0 + ROUND_UP).truncate_i32()
}

/// Random lights, materials and formulas for the tests that hold the lane kernel (and the
/// rasterizer built on it) to the scalar model.
#[cfg(test)]
pub(crate) mod random {
    use glam::{Vec3, vec3};

    use crate::lighting::{Illumination, Light, Material, PRESETS, Reflection, Rgb};

    /// A small deterministic generator (xorshift64*), so failures reproduce.
    pub struct Rng(u64);

    impl Rng {
        pub fn new(seed: u64) -> Self {
            Self(seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1)
        }

        pub fn next(&mut self) -> u64 {
            self.0 ^= self.0 >> 12;
            self.0 ^= self.0 << 25;
            self.0 ^= self.0 >> 27;
            self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
        }

        /// Uniform in [lo, hi).
        pub fn range(&mut self, lo: f32, hi: f32) -> f32 {
            lo + (hi - lo) * ((self.next() >> 40) as f32 / (1u64 << 24) as f32)
        }

        /// Uniform in 0..n.
        pub fn below(&mut self, n: usize) -> usize {
            (self.next() % n as u64) as usize
        }

        pub fn color(&mut self, hi: f32) -> Rgb {
            vec3(
                self.range(0.0, hi),
                self.range(0.0, hi),
                self.range(0.0, hi),
            )
        }

        /// A unit vector, uniform on the sphere.
        pub fn direction(&mut self) -> Vec3 {
            loop {
                let v = vec3(
                    self.range(-1.0, 1.0),
                    self.range(-1.0, 1.0),
                    self.range(-1.0, 1.0),
                );
                let length = v.length();
                if (0.1..=1.0).contains(&length) {
                    return v / length;
                }
            }
        }
    }

    /// A light of kind `kind % 4` (ambient, directional, point, spot), near `centre`, with
    /// random colours and, for point and spot lights, attenuation half of the time.
    pub fn light(rng: &mut Rng, kind: usize, centre: Vec3) -> Light {
        let position = centre + rng.direction() * rng.range(1.5, 6.0);
        let light = match kind % 4 {
            0 => return Light::ambient(rng.color(0.6)),
            1 => Light::directional(rng.direction()),
            2 => Light::point(position),
            _ => {
                let aim = (centre + rng.direction() * rng.range(0.0, 0.8) - position)
                    .normalize_or(Vec3::NEG_Z);
                let exponent = [0.0, 1.0, rng.range(0.0, 64.0)][rng.below(3)];
                Light::spot(position, aim, exponent, rng.range(5.0, 90.0))
            }
        };
        let light = light.with_colors(rng.color(0.3), rng.color(1.0), rng.color(1.0));
        if kind % 4 >= 2 && rng.below(2) == 0 {
            light.with_attenuation(
                rng.range(0.0, 1.0),
                rng.range(0.0, 0.5),
                rng.range(0.0, 0.3),
            )
        } else {
            light
        }
    }

    /// One of the presets, or random coefficients (shininess 0 to 1000).
    pub fn material(rng: &mut Rng) -> Material {
        if rng.below(2) == 0 {
            return PRESETS[rng.below(PRESETS.len())].material;
        }
        Material {
            ambient: rng.color(1.0),
            diffuse: rng.color(1.0),
            specular: rng.color(1.0),
            shininess: [0.0, 1.0, rng.range(0.0, 200.0), rng.range(0.0, 1000.0)][rng.below(4)],
        }
    }

    /// Formula `kind % 4`: Phong, Blinn-Phong, toon bands, two-tone toon.
    pub fn illumination(rng: &mut Rng, kind: usize) -> Illumination {
        match kind % 4 {
            0 => Illumination::Phong(Reflection::Phong),
            1 => Illumination::Phong(Reflection::BlinnPhong),
            2 => Illumination::ToonBands {
                levels: 1 + rng.below(6) as u32,
            },
            _ => Illumination::ToonTwoTone {
                threshold: rng.range(-0.2, 0.8),
                lit: rng.color(1.0),
                unlit: rng.color(0.5),
            },
        }
    }

    /// Up to four lights of random kinds, always including one of kind `kind`.
    pub fn lights(rng: &mut Rng, kind: usize, centre: Vec3) -> Vec<Light> {
        let mut lights = vec![light(rng, kind, centre)];
        for _ in 0..rng.below(4) {
            let other = rng.below(4);
            lights.push(light(rng, other, centre));
        }
        lights
    }
}

#[cfg(test)]
mod tests {
    use super::random::{self, Rng};
    use super::*;

    use crate::lanes::{LANES, Portable};
    use crate::lighting::{SurfacePoint, shade, to_rgb8};

    /// Random points around the origin, seen from a camera at +z (or orthographically).
    fn points(rng: &mut Rng, orthographic: bool) -> [SurfacePoint; LANES] {
        std::array::from_fn(|_| {
            let position = rng.direction() * rng.range(0.0, 1.5) - Vec3::Z * rng.range(2.0, 8.0);
            let to_viewer = if orthographic {
                Vec3::Z
            } else {
                (-position).normalize()
            };
            // Mostly facing the viewer, some facing away.
            let normal = (rng.direction() + to_viewer * rng.range(0.0, 1.5)).normalize();
            SurfacePoint {
                position,
                normal,
                to_viewer,
            }
        })
    }

    /// Scene `scene`'s random lights, material and illumination (see [`random`]).
    fn random_model(rng: &mut Rng, scene: usize) -> (Vec<Light>, Material, Illumination) {
        let lights = random::lights(rng, scene, Vec3::NEG_Z * 5.0);
        let material = random::material(rng);
        (lights, material, random::illumination(rng, scene / 4))
    }

    /// The lanes of `points`, their positions given as `p·(1/w)` with the `inv_w` of each
    /// (1 for a position as it is).
    fn lanes<S: Isa>(
        isa: S,
        points: &[SurfacePoint; LANES],
        inv_w: [f32; LANES],
    ) -> SurfacePoints<S> {
        let vectors = |f: &dyn Fn(usize) -> Vec3| Vec3s {
            x: isa.f_array(std::array::from_fn(|k| f(k).x)),
            y: isa.f_array(std::array::from_fn(|k| f(k).y)),
            z: isa.f_array(std::array::from_fn(|k| f(k).z)),
        };
        SurfacePoints {
            position_w: vectors(&|k| points[k].position * inv_w[k]),
            inv_w: isa.f_array(inv_w),
            normal: vectors(&|k| points[k].normal),
            to_viewer: vectors(&|k| points[k].to_viewer),
        }
    }

    /// The packed colours the lane kernel gives with every instruction set the CPU has;
    /// they must agree bit for bit.
    fn kernel_colors(
        shader: &LaneShader,
        points: &[SurfacePoint; LANES],
        inv_w: [f32; LANES],
    ) -> [i32; LANES] {
        let portable = to_rgba8(shader.shade(&lanes(Portable, points, inv_w))).to_array();
        #[cfg(target_arch = "x86_64")]
        if let Some(isa) = crate::lanes::Avx2::detect() {
            struct Shade<'a>(&'a LaneShader, &'a [SurfacePoint; LANES], [f32; LANES]);
            impl crate::lanes::Kernel for Shade<'_> {
                type Output = [i32; LANES];
                #[inline(always)]
                fn run_with<S: Isa>(self, isa: S) -> [i32; LANES] {
                    to_rgba8(self.0.shade(&lanes(isa, self.1, self.2))).to_array()
                }
            }
            assert_eq!(
                isa.run(Shade(shader, points, inv_w)),
                portable,
                "AVX2 and portable"
            );
        }
        portable
    }

    #[test]
    fn lanes_agree_with_the_scalar_model_within_one_step() {
        let mut rng = Rng::new(11);
        let mut worst = 0;
        let mut lit = 0;
        for scene in 0..4000 {
            let (lights, material, illumination) = random_model(&mut rng, scene);
            let shader = LaneShader::new(&material, &lights, illumination);
            let points = points(&mut rng, scene % 3 == 0);
            // Positions as they are, or times a `1/w` as the rasterizer gives them.
            let inv_w = std::array::from_fn(|_| {
                if scene % 2 == 0 {
                    1.0
                } else {
                    rng.range(0.05, 4.0)
                }
            });
            let colors = kernel_colors(&shader, &points, inv_w);
            for (point, color) in points.iter().zip(colors) {
                let [r, g, b] = to_rgb8(shade(&material, &lights, illumination, point));
                let lanes = (color as u32).to_le_bytes();
                assert_eq!(lanes[3], 255);
                for (lane, scalar) in lanes.into_iter().zip([r, g, b]) {
                    let difference = lane.abs_diff(scalar);
                    assert!(
                        difference <= 1,
                        "scene {scene}: {lanes:?} for {:?}\n{lights:?}\n{material:?}\n\
                         {illumination:?}\n{point:?}",
                        [r, g, b]
                    );
                    worst = worst.max(difference);
                }
                lit += usize::from([r, g, b] != [0; 3]);
            }
        }
        // The scenes are not all black.
        assert!(lit > 20_000, "{lit} lit points");
        assert!(worst <= 1);
    }

    #[test]
    fn a_points_colour_does_not_depend_on_the_other_lanes() {
        let mut rng = Rng::new(23);
        for scene in 0..2000 {
            let (lights, material, illumination) = random_model(&mut rng, scene);
            let shader = LaneShader::new(&material, &lights, illumination);
            let points = points(&mut rng, scene % 3 == 0);
            let inv_w: [f32; LANES] = std::array::from_fn(|_| rng.range(0.05, 4.0));
            // The unrounded colours, bit for bit.
            let colors = |points: &[SurfacePoint; LANES], inv_w| {
                let c = shader.shade(&lanes(Portable, points, inv_w));
                [c.x, c.y, c.z].map(|channel| channel.to_array().map(f32::to_bits))
            };
            let together = colors(&points, inv_w);
            for (k, point) in points.iter().enumerate() {
                let alone = colors(&[*point; LANES], [inv_w[k]; LANES]);
                assert_eq!(
                    together.map(|channel| channel[k]),
                    alone.map(|channel| channel[0]),
                    "scene {scene}, lane {k}"
                );
            }
        }
    }

    #[test]
    fn pow_unit_follows_powf() {
        let mut worst: f32 = 0.0;
        for n in [0.5f32, 1.0, 2.0, 10.0, 32.0, 51.2, 128.0, 1000.0] {
            for k in 0..=4096 {
                let x = k as f32 / 4096.0;
                let lanes = pow_unit(Portable.f(x), n).to_array()[0];
                let exact = (x as f64).powf(n as f64) as f32;
                if exact > 1e-6 {
                    worst = worst.max(((lanes - exact) / exact).abs());
                } else {
                    assert!(lanes <= 2e-6, "{x}^{n}: {lanes} for {exact}");
                }
            }
        }
        assert!(worst < 4e-6, "worst relative error {worst:e}");
        assert_eq!(pow_unit(Portable.f(0.0), 0.0).to_array()[0], 1.0);
        assert_eq!(pow_unit(Portable.f(0.0), 3.0).to_array()[0], 0.0);
        assert_eq!(pow_unit(Portable.f(1.0), 1e4).to_array()[0], 1.0);
    }

    #[test]
    fn highlights_below_the_faint_threshold_are_negligible() {
        let attenuations = [
            None,
            Some(Attenuation {
                constant: 0.25,
                linear: 0.1,
                quadratic: 0.02,
            }),
        ];
        for specular in [Rgb::splat(0.01), Rgb::new(0.2, 0.9, 0.4), Rgb::splat(3.0)] {
            for attenuation in attenuations {
                let falloff = attenuation.map_or(1.0, |a| 1.0 / a.constant);
                for n in [0.5f32, 1.0, 8.0, 51.2, 128.0, 1000.0] {
                    let faint = faint_highlight(specular, attenuation, n);
                    assert!(faint > 0.0 && faint < 1.0, "{faint} for n = {n}");
                    // The largest term a skipped point can have (the lanes' power just
                    // below the threshold, at the brightest falloff).
                    let below = f32::from_bits(faint.to_bits() - 1);
                    let power = pow_unit(Portable.f(below), n).to_array()[0];
                    let term = power * specular.max_element() * falloff;
                    assert!(term < NEGLIGIBLE * 1.0001, "{term:e} for n = {n}");
                    // And not far below it: the threshold skips what it can.
                    let at = pow_unit(Portable.f(faint), n).to_array()[0];
                    assert!(at * specular.max_element() * falloff > NEGLIGIBLE * 0.999);
                }
            }
        }
        // No specular colour: always skipped; no exponent: never; an unbounded falloff:
        // only where the power is 0 anyway.
        assert_eq!(faint_highlight(Rgb::ZERO, None, 32.0), f32::INFINITY);
        assert_eq!(faint_highlight(Rgb::ONE, None, 0.0), f32::NEG_INFINITY);
        let inverse_square = Attenuation {
            constant: 0.0,
            linear: 0.0,
            quadratic: 1.0,
        };
        assert_eq!(faint_highlight(Rgb::ONE, Some(inverse_square), 8.0), 0.0);
    }

    #[test]
    fn adding_round_up_then_truncating_rounds_ties_away_from_zero() {
        let round = |x: f32| (x + ROUND_UP) as u32;
        // Every float in [0.25, 0.75] (where adding ½ itself goes wrong), and every float
        // within 8 units in the last place of each k + ½ and each k up to 256.
        let dense = (0.25f32.to_bits()..=0.75f32.to_bits()).map(f32::from_bits);
        let near = (0..=256u32).flat_map(|k| {
            [k as f32, k as f32 + 0.5].into_iter().flat_map(|centre| {
                let bits = centre.to_bits();
                (bits.saturating_sub(8)..=bits + 8).map(f32::from_bits)
            })
        });
        let mut checked = 0;
        for x in dense.chain(near) {
            assert_eq!(round(x), x.round() as u32, "{x:e}");
            checked += 1;
        }
        assert!(checked > 8_000_000, "{checked}");
        assert_eq!(round(0.5f32.next_down()), 0, "adding ½ gives 1 here");
    }

    #[test]
    fn to_rgba8_is_to_rgb8_lane_by_lane() {
        for k in -20..=2600 {
            let c = k as f32 / 2550.0 + 1e-7 * (k % 7) as f32;
            let lanes =
                to_rgba8(Portable.vec3(Vec3::new(c, 1.0 - c, c * 0.5))).to_array()[3] as u32;
            let [r, g, b] = super::super::to_rgb8(Vec3::new(c, 1.0 - c, c * 0.5));
            assert_eq!(lanes.to_le_bytes(), [r, g, b, 255], "{c}");
            if (0.0..=1.0).contains(&c) {
                let unit = unit_to_rgba8(Portable.vec3(Vec3::new(c, 1.0 - c, c * 0.5)));
                assert_eq!(unit.to_array()[3] as u32, lanes, "{c}");
            }
        }
        let nan = to_rgba8(Portable.vec3(Vec3::NAN)).to_array()[0] as u32;
        assert_eq!(nan.to_le_bytes(), [0, 0, 0, 255]);
    }
}
