//! The shader panel's text: the GLSL ES 3.0 vertex/fragment pair that implements the
//! current shading mode, written as in the lecture, with the current uniform values.

use std::fmt::Write;

use crate::Figure;
use crate::camera::Viewport;
use crate::display::ShadingMode;
use crate::lighting::{Illumination, LightKind, Reflection};

/// The vertex and fragment shader for object `object` of `figure`, with a comment block
/// listing every uniform's current value (eye-space light positions).
pub fn glsl(figure: &Figure, object: usize) -> Option<(String, String)> {
    let obj = figure.objects.get(object)?;
    let viewport = Viewport::new(&figure.camera, figure.size);
    let mut values = String::from("// Current uniform values (eye space):\n");
    let m = obj.material;
    let v4 = |v: glam::Vec3| format!("vec4({:.4}, {:.4}, {:.4}, 1.0)", v.x, v.y, v.z);
    let _ = writeln!(values, "//   Ka = {}", v4(m.ambient));
    let _ = writeln!(values, "//   Kd = {}", v4(m.diffuse));
    let _ = writeln!(values, "//   Ks = {}", v4(m.specular));
    let _ = writeln!(values, "//   alfa = {:.4}", m.shininess);
    let eye_lights: Vec<_> = figure
        .lights
        .iter()
        .map(|l| l.to_eye(viewport.view))
        .collect();
    let ambient: glam::Vec3 = eye_lights.iter().map(|l| l.ambient).sum();
    let _ = writeln!(
        values,
        "//   La = {}  (the ambient parts of all lights)",
        v4(ambient)
    );
    let shaded = eye_lights
        .iter()
        .position(|l| !matches!(l.kind, LightKind::Ambient));
    if let Some(i) = shaded {
        let eye = &eye_lights[i];
        let lp = match eye.kind {
            LightKind::Directional { direction } => format!(
                "vec4({:.4}, {:.4}, {:.4}, 0.0)  // w = 0: towards the light",
                -direction.x, -direction.y, -direction.z
            ),
            LightKind::Point { position } | LightKind::Spot { position, .. } => format!(
                "vec4({:.4}, {:.4}, {:.4}, 1.0)",
                position.x, position.y, position.z
            ),
            LightKind::Ambient => String::new(),
        };
        let _ = writeln!(values, "//   Lp = {lp}  (light {})", i + 1);
        let _ = writeln!(values, "//   Ld = {}", v4(eye.diffuse));
        let _ = writeln!(values, "//   Ls = {}", v4(eye.specular));
        let a = eye.attenuation;
        if (a.constant, a.linear, a.quadratic) != (1.0, 0.0, 0.0) {
            let _ = writeln!(
                values,
                "//   not in this shader: attenuation kc = {:.4}, kl = {:.4}, kq = {:.4}",
                a.constant, a.linear, a.quadratic
            );
        }
        if let LightKind::Spot {
            exponent,
            cos_cutoff,
            ..
        } = eye.kind
        {
            let _ = writeln!(
                values,
                "//   not in this shader: spot exponent {exponent:.2}, cos cutoff {cos_cutoff:.4}"
            );
        }
    }
    let others: Vec<String> = eye_lights
        .iter()
        .enumerate()
        .filter(|&(i, l)| Some(i) != shaded && !matches!(l.kind, LightKind::Ambient))
        .map(|(i, _)| (i + 1).to_string())
        .collect();
    if !others.is_empty() {
        let _ = writeln!(
            values,
            "// Lights {} add their own phong() terms the same way.",
            others.join(", ")
        );
    }
    if let Illumination::ToonBands { levels } = obj.illumination {
        let _ = writeln!(values, "//   levels = {levels}.0");
    }
    if let Illumination::ToonTwoTone {
        threshold,
        lit,
        unlit,
    } = obj.illumination
    {
        let _ = writeln!(values, "//   threshold = {threshold:.4}");
        let _ = writeln!(values, "//   litColor = {}", v4(lit));
        let _ = writeln!(values, "//   unlitColor = {}", v4(unlit));
    }
    let reflection = match obj.illumination {
        Illumination::Phong(Reflection::BlinnPhong) => BLINN,
        _ => PHONG,
    };
    let (vertex, fragment) = match (obj.shading, obj.illumination) {
        (_, Illumination::ToonBands { .. }) => (PHONG_VERTEX.to_owned(), toon_fragment()),
        (_, Illumination::ToonTwoTone { .. }) => (PHONG_VERTEX.to_owned(), two_tone_fragment()),
        (ShadingMode::Gouraud, _) => (
            format!("{GOURAUD_VERTEX_HEAD}{reflection}{GOURAUD_VERTEX_MAIN}"),
            GOURAUD_FRAGMENT.to_owned(),
        ),
        (ShadingMode::Flat, _) => (
            FLAT_VERTEX.to_owned(),
            format!("{PHONG_FRAGMENT_HEAD}{reflection}{FLAT_FRAGMENT_MAIN}"),
        ),
        (ShadingMode::Phong, _) => (
            PHONG_VERTEX.to_owned(),
            format!("{PHONG_FRAGMENT_HEAD}{reflection}{PHONG_FRAGMENT_MAIN}"),
        ),
    };
    Some((vertex, format!("{values}\n{fragment}")))
}

const PHONG: &str = r#"
// N, L and V are normalized
vec4 phong(vec3 N, vec3 L, vec3 V) {
    vec4  ambient  = Ka * La;
    vec4  diffuse  = vec4(0.0);
    vec4  specular = vec4(0.0);
    float NdotL    = dot(N, L);
    if (NdotL > 0.0) {
        vec3  R       = reflect(-L, N);
        float RdotV_n = pow(max(0.0, dot(R, V)), alfa);
        diffuse  = NdotL * (Ld * Kd);
        specular = RdotV_n * (Ls * Ks);
    }
    return ambient + diffuse + specular;
}
"#;

const BLINN: &str = r#"
// Blinn-Phong: the halfway vector H replaces R·V by N·H
vec4 phong(vec3 N, vec3 L, vec3 V) {
    vec4  ambient  = Ka * La;
    vec4  diffuse  = vec4(0.0);
    vec4  specular = vec4(0.0);
    float NdotL    = dot(N, L);
    if (NdotL > 0.0) {
        vec3  H       = normalize(L + V);
        float NdotH_n = pow(max(0.0, dot(N, H)), alfa);
        diffuse  = NdotL * (Ld * Kd);
        specular = NdotH_n * (Ls * Ks);
    }
    return ambient + diffuse + specular;
}
"#;

const GOURAUD_VERTEX_HEAD: &str = r#"#version 300 es // Vertex Shader ----- Gouraud
uniform mat4  projectionMatrix, modelViewMatrix;
uniform mat3  normalMatrix;
uniform vec4  Ka, Kd, Ks;          // material
uniform float alfa;
uniform vec4  Lp, La, Ld, Ls;      // light source
in   vec3 vertexPosition, vertexNormal;
out  vec4 myColor;
"#;

const GOURAUD_VERTEX_MAIN: &str = r#"
void main() {
    vec4 ecPosition = modelViewMatrix * vec4(vertexPosition, 1.0);
    vec3 N = normalize(normalMatrix * vertexNormal);
    vec3 L = normalize(vec3(Lp - ecPosition * Lp.w));
    vec3 V = normalize(vec3(-ecPosition));
    myColor = phong(N, L, V);
    gl_Position = projectionMatrix * ecPosition;
}
"#;

const GOURAUD_FRAGMENT: &str = r#"#version 300 es // Fragment Shader ----- Gouraud
precision mediump float;
in  vec4 myColor;
out vec4 fragmentColor;

void main() {
    fragmentColor = myColor;
}
"#;

const PHONG_VERTEX: &str = r#"#version 300 es // Vertex Shader ----- per-fragment lighting
uniform mat4 projectionMatrix, modelViewMatrix;
uniform mat3 normalMatrix;
in  vec3 vertexPosition, vertexNormal;
out vec3 Position, N;

void main() {
    vec4 ecPosition = modelViewMatrix * vec4(vertexPosition, 1.0);
    Position = vec3(ecPosition);
    N        = normalize(normalMatrix * vertexNormal);
    gl_Position = projectionMatrix * ecPosition;
}
"#;

const FLAT_VERTEX: &str = r#"#version 300 es // Vertex Shader ----- flat
uniform mat4 projectionMatrix, modelViewMatrix;
in  vec3 vertexPosition;
out vec3 Position;

void main() {
    vec4 ecPosition = modelViewMatrix * vec4(vertexPosition, 1.0);
    Position = vec3(ecPosition);
    gl_Position = projectionMatrix * ecPosition;
}
"#;

const PHONG_FRAGMENT_HEAD: &str = r#"#version 300 es // Fragment Shader
precision mediump float;
uniform vec4  Ka, Kd, Ks;          // material
uniform float alfa;
uniform vec4  Lp, La, Ld, Ls;      // light source
in  vec3 Position, N;
out vec4 fragmentColor;
"#;

const PHONG_FRAGMENT_MAIN: &str = r#"
void main() {
    vec3 n = normalize(N);
    vec3 L = normalize(vec3(Lp) - Position * Lp.w);
    vec3 V = normalize(-Position);
    fragmentColor = phong(n, L, V);
}
"#;

const FLAT_FRAGMENT_MAIN: &str = r#"
void main() {
    // one normal per face: the derivative of the position across the triangle
    vec3 n = normalize(cross(dFdx(Position), dFdy(Position)));
    vec3 L = normalize(vec3(Lp) - Position * Lp.w);
    vec3 V = normalize(-Position);
    fragmentColor = phong(n, L, V);
}
"#;

fn toon_fragment() -> String {
    r#"#version 300 es // Fragment Shader ----- toon bands
precision mediump float;
uniform vec4  Ka, Kd;              // material
uniform vec4  Lp, La, Ld;          // light source
uniform float levels;
in  vec3 Position, N;
out vec4 fragmentColor;

void main() {
    vec3  n     = normalize(N);
    vec3  L     = normalize(vec3(Lp) - Position * Lp.w);
    float band  = ceil(max(0.0, dot(n, L)) * levels) / levels;
    fragmentColor = Ka * La + band * (Ld * Kd);
}
"#
    .to_owned()
}

fn two_tone_fragment() -> String {
    r#"#version 300 es // Fragment Shader ----- two-tone
precision mediump float;
uniform vec4  Lp;                  // light source
uniform float threshold;
uniform vec4  litColor, unlitColor;
in  vec3 Position, N;
out vec4 fragmentColor;

void main() {
    vec3 n = normalize(N);
    vec3 L = normalize(vec3(Lp) - Position * Lp.w);
    fragmentColor = dot(n, L) > threshold ? litColor : unlitColor;
}
"#
    .to_owned()
}

#[cfg(test)]
mod tests {
    use super::glsl;
    use crate::app::edit::{default_diagram, set_shading};
    use crate::diagram::{Disk, ReflectionSpec, ShadingSpec, resolve};

    fn shaders(shading: ShadingSpec, reflection: ReflectionSpec) -> (String, String) {
        let mut doc = default_diagram();
        set_shading(&mut doc.objects[0], shading);
        doc.objects[0].reflection = reflection;
        let figure = resolve(&doc, std::path::Path::new("."), &Disk).unwrap();
        glsl(&figure, 0).unwrap()
    }

    #[test]
    fn phong_shading_lights_per_fragment_with_the_current_values() {
        let (vertex, fragment) = shaders(ShadingSpec::Phong, ReflectionSpec::Phong);
        assert!(vertex.contains("out vec3 Position, N;"));
        assert!(fragment.contains("//   Ka = vec4(0.2473, 0.1995, 0.0745, 1.0)"));
        assert!(fragment.contains("//   alfa = 51.2000"));
        // The light at (-1.5, 1.4, 1.0) seen from (0, 0, 4.5) looking at (0, 0.35, 0).
        assert!(fragment.contains("//   Lp = vec4(-1.5000, 1.1244, -3.5980, 1.0)  (light 2)"));
        assert!(fragment.contains("//   La = vec4(0.3000, 0.3000, 0.3000, 1.0)"));
        assert!(fragment.contains("vec3  R       = reflect(-L, N);"));
        assert!(fragment.contains("fragmentColor = phong(n, L, V);"));
    }

    #[test]
    fn each_mode_gets_its_own_pair() {
        let (_, blinn) = shaders(ShadingSpec::Phong, ReflectionSpec::BlinnPhong);
        assert!(blinn.contains("vec3  H       = normalize(L + V);"));
        let (vertex, fragment) = shaders(ShadingSpec::Gouraud, ReflectionSpec::Phong);
        assert!(vertex.contains("myColor = phong(N, L, V);"));
        assert!(fragment.contains("fragmentColor = myColor;"));
        let (_, flat) = shaders(ShadingSpec::Flat, ReflectionSpec::Phong);
        assert!(flat.contains("cross(dFdx(Position), dFdy(Position))"));
        let (_, toon) = shaders(ShadingSpec::Toon, ReflectionSpec::Phong);
        assert!(toon.contains("ceil(max(0.0, dot(n, L)) * levels) / levels"));
        assert!(toon.contains("//   levels = 3.0"));
        let (_, two_tone) = shaders(ShadingSpec::TwoTone, ReflectionSpec::Phong);
        assert!(two_tone.contains("dot(n, L) > threshold ? litColor : unlitColor"));
    }
}
