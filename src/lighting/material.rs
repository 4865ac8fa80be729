//! Surface materials: the Phong coefficients and the classic OpenGL preset table.

use glam::vec3;

use super::Rgb;

/// Reflection coefficients of a surface, per RGB channel.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Material {
    /// `ka`: fraction of ambient light reflected.
    pub ambient: Rgb,
    /// `kd`: fraction of light scattered diffusely (Lambert).
    pub diffuse: Rgb,
    /// `ks`: fraction of light reflected specularly.
    pub specular: Rgb,
    /// The specular exponent `n` (the lecture's `alpha`); larger is a tighter highlight.
    pub shininess: f32,
}

impl Material {
    /// A grey plastic-like material, the default when a figure names none.
    pub const DEFAULT: Self = Self {
        ambient: vec3(0.2, 0.2, 0.2),
        diffuse: vec3(0.8, 0.8, 0.8),
        specular: vec3(0.5, 0.5, 0.5),
        shininess: 32.0,
    };

    /// The preset with this name (case-insensitive; spaces, `-` and `_` are interchangeable).
    pub fn preset(name: &str) -> Option<Self> {
        let wanted = normalize_name(name);
        PRESETS
            .iter()
            .find(|p| normalize_name(p.name) == wanted)
            .map(|p| p.material)
    }
}

impl Default for Material {
    fn default() -> Self {
        Self::DEFAULT
    }
}

fn normalize_name(name: &str) -> String {
    name.trim()
        .chars()
        .map(|c| {
            if c == ' ' || c == '-' {
                '_'
            } else {
                c.to_ascii_lowercase()
            }
        })
        .collect()
}

/// A named entry of the preset table.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MaterialPreset {
    /// The name used in diagram files, lowercase with `_` between words.
    pub name: &'static str,
    /// Its coefficients.
    pub material: Material,
}

const fn preset(
    name: &'static str,
    ambient: [f32; 3],
    diffuse: [f32; 3],
    specular: [f32; 3],
    table_shininess: f32,
) -> MaterialPreset {
    MaterialPreset {
        name,
        material: Material {
            ambient: vec3(ambient[0], ambient[1], ambient[2]),
            diffuse: vec3(diffuse[0], diffuse[1], diffuse[2]),
            specular: vec3(specular[0], specular[1], specular[2]),
            shininess: table_shininess * 128.0,
        },
    }
}

/// The classic OpenGL material table (as collected from the OpenGL "Teapots" demo and widely
/// reprinted). The table lists shininess as a fraction of 128; the exponents here are that
/// value × 128, so Gold's is 51.2 as in the lecture.
// The values are the published table, digit for digit.
#[rustfmt::skip]
#[allow(clippy::excessive_precision)]
pub const PRESETS: &[MaterialPreset] = &[
    preset("emerald", [0.0215, 0.1745, 0.0215], [0.07568, 0.61424, 0.07568], [0.633, 0.727811, 0.633], 0.6),
    preset("jade", [0.135, 0.2225, 0.1575], [0.54, 0.89, 0.63], [0.316228, 0.316228, 0.316228], 0.1),
    preset("obsidian", [0.05375, 0.05, 0.06625], [0.18275, 0.17, 0.22525], [0.332741, 0.328634, 0.346435], 0.3),
    preset("pearl", [0.25, 0.20725, 0.20725], [1.0, 0.829, 0.829], [0.296648, 0.296648, 0.296648], 0.088),
    preset("ruby", [0.1745, 0.01175, 0.01175], [0.61424, 0.04136, 0.04136], [0.727811, 0.626959, 0.626959], 0.6),
    preset("turquoise", [0.1, 0.18725, 0.1745], [0.396, 0.74151, 0.69102], [0.297254, 0.30829, 0.306678], 0.1),
    preset("brass", [0.329412, 0.223529, 0.027451], [0.780392, 0.568627, 0.113725], [0.992157, 0.941176, 0.807843], 0.21794872),
    preset("bronze", [0.2125, 0.1275, 0.054], [0.714, 0.4284, 0.18144], [0.393548, 0.271906, 0.166721], 0.2),
    preset("chrome", [0.25, 0.25, 0.25], [0.4, 0.4, 0.4], [0.774597, 0.774597, 0.774597], 0.6),
    preset("copper", [0.19125, 0.0735, 0.0225], [0.7038, 0.27048, 0.0828], [0.256777, 0.137622, 0.086014], 0.1),
    preset("gold", [0.24725, 0.1995, 0.0745], [0.75164, 0.60648, 0.22648], [0.628281, 0.555802, 0.366065], 0.4),
    preset("silver", [0.19225, 0.19225, 0.19225], [0.50754, 0.50754, 0.50754], [0.508273, 0.508273, 0.508273], 0.4),
    preset("black_plastic", [0.0, 0.0, 0.0], [0.01, 0.01, 0.01], [0.5, 0.5, 0.5], 0.25),
    preset("cyan_plastic", [0.0, 0.1, 0.06], [0.0, 0.50980392, 0.50980392], [0.50196078, 0.50196078, 0.50196078], 0.25),
    preset("green_plastic", [0.0, 0.0, 0.0], [0.1, 0.35, 0.1], [0.45, 0.55, 0.45], 0.25),
    preset("red_plastic", [0.0, 0.0, 0.0], [0.5, 0.0, 0.0], [0.7, 0.6, 0.6], 0.25),
    preset("white_plastic", [0.0, 0.0, 0.0], [0.55, 0.55, 0.55], [0.7, 0.7, 0.7], 0.25),
    preset("yellow_plastic", [0.0, 0.0, 0.0], [0.5, 0.5, 0.0], [0.6, 0.6, 0.5], 0.25),
    preset("black_rubber", [0.02, 0.02, 0.02], [0.01, 0.01, 0.01], [0.4, 0.4, 0.4], 0.078125),
    preset("cyan_rubber", [0.0, 0.05, 0.05], [0.4, 0.5, 0.5], [0.04, 0.7, 0.7], 0.078125),
    preset("green_rubber", [0.0, 0.05, 0.0], [0.4, 0.5, 0.4], [0.04, 0.7, 0.04], 0.078125),
    preset("red_rubber", [0.05, 0.0, 0.0], [0.5, 0.4, 0.4], [0.7, 0.04, 0.04], 0.078125),
    preset("white_rubber", [0.05, 0.05, 0.05], [0.5, 0.5, 0.5], [0.7, 0.7, 0.7], 0.078125),
    preset("yellow_rubber", [0.05, 0.05, 0.0], [0.5, 0.5, 0.4], [0.7, 0.7, 0.04], 0.078125),
];
