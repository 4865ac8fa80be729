//! Light sources: the lecture's four types, with OpenGL's attenuation and spot cone.

use glam::{Mat4, Vec3};

use super::Rgb;
use crate::math;

/// Where a light is and which way it shines. Positions and directions are in the space of
/// the light's owner: world space in a figure, eye space once [`Light::to_eye`] has run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LightKind {
    /// Uniform light everywhere; contributes only `ka·Ia`.
    Ambient,
    /// A light at infinity; `direction` is the way its light travels (unit length).
    Directional {
        /// Travel direction of the light, unit length.
        direction: Vec3,
    },
    /// A point source radiating equally in all directions.
    Point {
        /// Location of the source.
        position: Vec3,
    },
    /// A point source restricted to a cone around `direction`, falling off as `cos^e φ`.
    Spot {
        /// Location of the source.
        position: Vec3,
        /// Axis of the cone, the way the light travels (unit length).
        direction: Vec3,
        /// Falloff exponent `e` in `cos^e φ`.
        exponent: f32,
        /// Cosine of the cone's half-angle; points with `cos φ` below it are unlit.
        cos_cutoff: f32,
    },
}

/// Distance attenuation `1 / (kc + kl·d + kq·d²)` of point and spot lights.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Attenuation {
    /// Constant term `kc`.
    pub constant: f32,
    /// Linear term `kl`.
    pub linear: f32,
    /// Quadratic term `kq`; `(0, 0, 1)` is the physical inverse-square law.
    pub quadratic: f32,
}

impl Attenuation {
    /// No attenuation: factor 1 at every distance.
    pub const NONE: Self = Self {
        constant: 1.0,
        linear: 0.0,
        quadratic: 0.0,
    };

    /// The factor at distance `d`. A denominator of zero or less (a light placed exactly on
    /// a surface with `kc = 0`) gives 0 rather than infinity.
    pub fn factor(&self, d: f32) -> f32 {
        let denominator = self.constant + self.linear * d + self.quadratic * d * d;
        if denominator > 0.0 {
            1.0 / denominator
        } else {
            0.0
        }
    }
}

/// One light source: its kind and the three intensities of the Phong model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Light {
    /// Type and placement.
    pub kind: LightKind,
    /// `La` (for [`LightKind::Ambient`], the scene's `Ia`).
    pub ambient: Rgb,
    /// `Ld`, scaled by `kd·(N·L)`.
    pub diffuse: Rgb,
    /// `Ls`, scaled by `ks·(R·V)^n` or `ks·(N·H)^n`.
    pub specular: Rgb,
    /// Distance falloff; ignored by ambient and directional lights.
    pub attenuation: Attenuation,
}

impl Light {
    /// An ambient light of intensity `Ia`.
    pub fn ambient(intensity: Rgb) -> Self {
        Self {
            kind: LightKind::Ambient,
            ambient: intensity,
            diffuse: Rgb::ZERO,
            specular: Rgb::ZERO,
            attenuation: Attenuation::NONE,
        }
    }

    /// A white point light with no ambient part and no attenuation.
    pub fn point(position: Vec3) -> Self {
        Self {
            kind: LightKind::Point { position },
            ambient: Rgb::ZERO,
            diffuse: Rgb::ONE,
            specular: Rgb::ONE,
            attenuation: Attenuation::NONE,
        }
    }

    /// A white directional light travelling along `direction` (normalized here).
    pub fn directional(direction: Vec3) -> Self {
        Self {
            kind: LightKind::Directional {
                direction: direction.normalize_or(Vec3::NEG_Z),
            },
            ..Self::point(Vec3::ZERO)
        }
    }

    /// A white spot light with exponent `e` and half-angle `cutoff_deg` in degrees.
    pub fn spot(position: Vec3, direction: Vec3, exponent: f32, cutoff_deg: f32) -> Self {
        Self {
            kind: LightKind::Spot {
                position,
                direction: direction.normalize_or(Vec3::NEG_Z),
                exponent,
                cos_cutoff: math::cos(cutoff_deg.to_radians()),
            },
            ..Self::point(Vec3::ZERO)
        }
    }

    /// The same light with its ambient, diffuse and specular intensities replaced.
    pub fn with_colors(mut self, ambient: Rgb, diffuse: Rgb, specular: Rgb) -> Self {
        self.ambient = ambient;
        self.diffuse = diffuse;
        self.specular = specular;
        self
    }

    /// The same light with attenuation `(kc, kl, kq)`.
    pub fn with_attenuation(mut self, constant: f32, linear: f32, quadratic: f32) -> Self {
        self.attenuation = Attenuation {
            constant,
            linear,
            quadratic,
        };
        self
    }

    /// The light moved into the space that `view` maps to (positions as points, directions
    /// as vectors; `view` is a rigid look-at matrix, so directions stay unit length).
    pub fn to_eye(&self, view: Mat4) -> Self {
        let kind = match self.kind {
            LightKind::Ambient => LightKind::Ambient,
            LightKind::Directional { direction } => LightKind::Directional {
                direction: view.transform_vector3(direction).normalize_or(Vec3::NEG_Z),
            },
            LightKind::Point { position } => LightKind::Point {
                position: view.transform_point3(position),
            },
            LightKind::Spot {
                position,
                direction,
                exponent,
                cos_cutoff,
            } => LightKind::Spot {
                position: view.transform_point3(position),
                direction: view.transform_vector3(direction).normalize_or(Vec3::NEG_Z),
                exponent,
                cos_cutoff,
            },
        };
        Self { kind, ..*self }
    }

    /// Where the light sits, if it has a position (point and spot lights).
    pub fn position(&self) -> Option<Vec3> {
        match self.kind {
            LightKind::Point { position } | LightKind::Spot { position, .. } => Some(position),
            LightKind::Ambient | LightKind::Directional { .. } => None,
        }
    }
}
