//! The reflection model itself, written once: the lecture's `phong()` function, its
//! Blinn-Phong variant and the two toon forms.

use glam::{Vec3, Vec3A};

use super::{Light, LightKind, Material, Rgb};
use crate::math;

/// How the specular term measures closeness to the mirror direction.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Reflection {
    /// `(R·V)^n` with `R = reflect(−L, N)`.
    #[default]
    Phong,
    /// `(N·H)^n` with `H = normalize(L + V)`.
    BlinnPhong,
}

/// The formula that turns light terms into a colour.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Illumination {
    /// Ambient + diffuse + specular, with the given specular form.
    Phong(Reflection),
    /// Ambient plus a diffuse term quantized to `levels` bands:
    /// `ceil(N·L·levels)/levels · kd·Ld`; no specular.
    ToonBands {
        /// Number of diffuse bands (at least 1).
        levels: u32,
    },
    /// Two flat colours: `lit` where `N·L > threshold` for some light, `unlit` elsewhere.
    ToonTwoTone {
        /// The `N·L` value that separates the two colours.
        threshold: f32,
        /// Colour where `N·L` exceeds the threshold.
        lit: Rgb,
        /// Colour elsewhere.
        unlit: Rgb,
    },
}

impl Default for Illumination {
    fn default() -> Self {
        Self::Phong(Reflection::Phong)
    }
}

/// A point being lit, in eye space.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfacePoint {
    /// Position `p`.
    pub position: Vec3,
    /// Unit surface normal `N`.
    pub normal: Vec3,
    /// Unit vector `V` from the point towards the viewer.
    pub to_viewer: Vec3,
}

/// What one light does at one point: the vectors, the dot products and the three terms.
///
/// Vectors that do not exist for a light (L of an ambient light) are zero, and so are the
/// dot products built from them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightTerms {
    /// Unit vector from the point to the light.
    pub to_light: Vec3,
    /// Mirror direction of L about N: `reflect(−L, N) = 2(N·L)N − L`.
    pub reflected: Vec3,
    /// Half vector `normalize(L + V)`.
    pub halfway: Vec3,
    /// `N·L` before clamping (negative: the light is behind the surface).
    pub n_dot_l: f32,
    /// `R·V` before clamping.
    pub r_dot_v: f32,
    /// `N·H` before clamping.
    pub n_dot_h: f32,
    /// Distance attenuation factor (1 for ambient and directional lights).
    pub attenuation: f32,
    /// Spot cone factor `max(0, −L·D)^e` inside the cone, 0 outside (1 for non-spots).
    pub spot: f32,
    /// `ka·La`.
    pub ambient: Rgb,
    /// `kd·Ld·(N·L)·attenuation·spot`, zero unless `N·L > 0`.
    pub diffuse: Rgb,
    /// `ks·Ls·max(0, R·V or N·H)^n·attenuation·spot`, zero unless `N·L > 0`.
    pub specular: Rgb,
}

impl LightTerms {
    /// The terms of an ambient light: no direction, only `ka·Ia`.
    fn ambient_only(ambient: Rgb) -> Self {
        Self {
            to_light: Vec3::ZERO,
            reflected: Vec3::ZERO,
            halfway: Vec3::ZERO,
            n_dot_l: 0.0,
            r_dot_v: 0.0,
            n_dot_h: 0.0,
            attenuation: 1.0,
            spot: 1.0,
            ambient,
            diffuse: Rgb::ZERO,
            specular: Rgb::ZERO,
        }
    }

    /// The light's whole contribution before the final clamp.
    pub fn total(&self) -> Rgb {
        self.ambient + self.diffuse + self.specular
    }
}

/// The terms of one light at one point. This is the only implementation of the model.
#[inline(always)]
pub fn light_terms(
    light: &Light,
    material: &Material,
    illumination: Illumination,
    point: &SurfacePoint,
) -> LightTerms {
    // SIMD vectors inside, plain ones in the result.
    let n = Vec3A::from(point.normal);
    let v = Vec3A::from(point.to_viewer);
    let p = Vec3A::from(point.position);
    let ambient = material.ambient * light.ambient;
    let (to_light, distance_factor, spot) = match light.kind {
        LightKind::Ambient => return LightTerms::ambient_only(ambient),
        LightKind::Directional { direction } => (-Vec3A::from(direction), 1.0, 1.0),
        LightKind::Point { position } => {
            let (l, distance) = direction_and_length(Vec3A::from(position) - p);
            (l, light.attenuation.factor(distance), 1.0)
        }
        LightKind::Spot {
            position,
            direction,
            exponent,
            cos_cutoff,
        } => {
            let (l, distance) = direction_and_length(Vec3A::from(position) - p);
            let cos_phi = (-l).dot(direction.into());
            let spot = if cos_phi >= cos_cutoff {
                math::powf(cos_phi.max(0.0), exponent)
            } else {
                0.0
            };
            (l, light.attenuation.factor(distance), spot)
        }
    };
    let n_dot_l = n.dot(to_light);
    let reflected = 2.0 * n_dot_l * n - to_light;
    let halfway = direction_or(to_light + v, Vec3A::ZERO);
    let r_dot_v = reflected.dot(v);
    let n_dot_h = n.dot(halfway);
    let falloff = distance_factor * spot;
    let (diffuse, specular) = match illumination {
        Illumination::Phong(reflection) if n_dot_l > 0.0 && falloff > 0.0 => {
            let closeness = match reflection {
                Reflection::Phong => r_dot_v,
                Reflection::BlinnPhong => n_dot_h,
            };
            let highlight = math::powf(closeness.max(0.0), material.shininess);
            (
                material.diffuse * light.diffuse * (n_dot_l * falloff),
                material.specular * light.specular * (highlight * falloff),
            )
        }
        Illumination::ToonBands { levels } => {
            let levels = levels.max(1) as f32;
            let band = (n_dot_l.max(0.0) * levels).ceil() / levels;
            (
                material.diffuse * light.diffuse * (band * falloff),
                Rgb::ZERO,
            )
        }
        Illumination::Phong(_) | Illumination::ToonTwoTone { .. } => (Rgb::ZERO, Rgb::ZERO),
    };
    LightTerms {
        to_light: to_light.into(),
        reflected: reflected.into(),
        halfway: halfway.into(),
        n_dot_l,
        r_dot_v,
        n_dot_h,
        attenuation: distance_factor,
        spot,
        ambient,
        diffuse,
        specular,
    }
}

/// `v / |v|`, or `fallback` when `|v|` is zero or not finite. The same value as glam's
/// `v.normalize_or(fallback)` with one comparison instead of classifying `1/|v|`.
#[inline(always)]
pub(crate) fn unit_or(v: Vec3, fallback: Vec3) -> Vec3 {
    direction_or(v.into(), fallback.into()).into()
}

/// `v / |v|` and `|v|` (the zero vector when `|v|` is zero or not finite), with one square
/// root for both.
#[inline(always)]
fn direction_and_length(v: Vec3A) -> (Vec3A, f32) {
    (direction_or(v, Vec3A::ZERO), v.length())
}

/// `v / |v|` for `|v|` strictly between 0 and infinity, else `fallback`. glam multiplies
/// by the reciprocal of the length as well, so the result is bit for bit glam's.
#[inline(always)]
fn direction_or(v: Vec3A, fallback: Vec3A) -> Vec3A {
    let squared = v.dot(v);
    // Computed unconditionally and selected, so that the compiler can drop it where the
    // caller does not use it (the half vector under Phong reflection).
    let unit = v * squared.sqrt().recip();
    // Positive finite floats are exactly the bit patterns 1 ..= 0x7f7f_ffff: one integer
    // comparison (LLVM turns `squared > 0.0 && squared < INFINITY` into a dozen).
    if squared.to_bits().wrapping_sub(1) < f32::MAX.to_bits() {
        unit
    } else {
        fallback
    }
}

/// The colour at a point: the sum over lights, clamped to [0, 1] per channel.
pub fn shade(
    material: &Material,
    lights: &[Light],
    illumination: Illumination,
    point: &SurfacePoint,
) -> Rgb {
    let mut sum = Rgb::ZERO;
    let mut any_lit = false;
    for light in lights {
        let terms = light_terms(light, material, illumination, point);
        sum += terms.total();
        any_lit |= is_lit_for_two_tone(light, &terms, illumination);
    }
    finish(sum, any_lit, illumination)
}

/// Everything [`shade`] computed at a point, for arrows, readouts and tests.
#[derive(Clone, Debug, PartialEq)]
pub struct Explanation {
    /// The point that was lit.
    pub point: SurfacePoint,
    /// The terms of each light, in the order of the lights given.
    pub lights: Vec<LightTerms>,
    /// The sum of all terms before clamping.
    pub unclamped: Rgb,
    /// The final colour, identical to what [`shade`] returns for the same inputs.
    pub color: Rgb,
}

/// The same evaluation as [`shade`], keeping every intermediate value.
pub fn explain(
    material: &Material,
    lights: &[Light],
    illumination: Illumination,
    point: &SurfacePoint,
) -> Explanation {
    let terms: Vec<LightTerms> = lights
        .iter()
        .map(|light| light_terms(light, material, illumination, point))
        .collect();
    let unclamped = terms.iter().map(LightTerms::total).sum();
    let any_lit = lights
        .iter()
        .zip(&terms)
        .any(|(light, t)| is_lit_for_two_tone(light, t, illumination));
    Explanation {
        point: *point,
        color: finish(unclamped, any_lit, illumination),
        lights: terms,
        unclamped,
    }
}

fn is_lit_for_two_tone(light: &Light, terms: &LightTerms, illumination: Illumination) -> bool {
    match illumination {
        Illumination::ToonTwoTone { threshold, .. } => {
            !matches!(light.kind, LightKind::Ambient)
                && terms.n_dot_l > threshold
                && terms.attenuation * terms.spot > 0.0
        }
        _ => false,
    }
}

fn finish(sum: Rgb, any_lit: bool, illumination: Illumination) -> Rgb {
    match illumination {
        Illumination::ToonTwoTone { lit, unlit, .. } => {
            if any_lit { lit } else { unlit }.clamp(Rgb::ZERO, Rgb::ONE)
        }
        _ => sum.clamp(Rgb::ZERO, Rgb::ONE),
    }
}

/// The 8-bit value of a clamped colour, `round(255·c)` per channel, as OpenGL writes it.
/// NaN channels become 0.
pub fn to_rgb8(color: Rgb) -> [u8; 3] {
    // 2^23: adding it to a value in [0, 255] rounds to an integer (ties to even), which is
    // then the low byte of the sum's bits. All three channels at once, without libm.
    const BIAS: f32 = 8_388_608.0;
    let scaled = Vec3A::from(color).clamp(Vec3A::ZERO, Vec3A::ONE) * 255.0;
    let even = (scaled + BIAS) - BIAS;
    // `round` takes ties away from zero: one more where the fraction was exactly ½.
    let tie = (scaled - even).cmpeq(Vec3A::splat(0.5));
    let rounded = even + Vec3A::select(tie, Vec3A::ONE, Vec3A::ZERO);
    (rounded + BIAS).to_array().map(|c| c.to_bits() as u8)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The definition `to_rgb8` implements without libm.
    fn reference(c: f32) -> u8 {
        (c.clamp(0.0, 1.0) * 255.0).round() as u8
    }

    #[test]
    fn to_rgb8_is_round_255c_for_every_kind_of_value() {
        let mut values = vec![f32::NAN, -0.0, -1.0, 2.0, f32::INFINITY, f32::NEG_INFINITY];
        // A fine sweep of [−0.01, 1.01] plus every tie k + ½ and its float neighbours.
        values.extend((-10_000..=1_010_000).map(|i| i as f32 * 1e-6));
        let mut exact_ties = 0;
        for k in 0..255 {
            let mut c = ((k as f32 + 0.5) / 255.0).next_down().next_down();
            for _ in 0..5 {
                values.push(c);
                exact_ties += usize::from(c * 255.0 == k as f32 + 0.5);
                c = c.next_up();
            }
        }
        assert!(
            exact_ties > 50,
            "only {exact_ties} values hit k + ½ exactly"
        );
        for v in values {
            assert_eq!(to_rgb8(Vec3::splat(v)), [reference(v); 3], "{v:e}");
        }
        assert_eq!(to_rgb8(Vec3::new(0.5, 1.5, -0.2)), [128, 255, 0]);
    }
}
