//! The lighting core against the lecture's formulas, written out independently here.

use glam::{Vec3, vec3};
use shadelab::lighting::{
    Illumination, Light, Material, Reflection, SurfacePoint, explain, light_terms, shade, to_rgb8,
};

fn point(position: Vec3, normal: Vec3, to_viewer: Vec3) -> SurfacePoint {
    SurfacePoint {
        position,
        normal: normal.normalize(),
        to_viewer: to_viewer.normalize(),
    }
}

fn close(a: Vec3, b: Vec3, eps: f32) -> bool {
    (a - b).abs().max_element() <= eps
}

#[test]
fn reflected_vector_is_the_mirror_of_l_about_n() {
    let p = point(Vec3::ZERO, vec3(0.2, 1.0, 0.1), vec3(0.3, 0.4, 1.0));
    for l in [
        vec3(1.0, 1.0, 0.0),
        vec3(-0.3, 0.8, 0.5),
        vec3(0.0, 1.0, 0.0),
    ] {
        let light = Light::directional(-l);
        let t = light_terms(&light, &Material::DEFAULT, Illumination::default(), &p);
        let n = p.normal;
        let l = l.normalize();
        // Same angle to N on the other side, in the plane of N and L, unit length.
        assert!((t.reflected.dot(n) - l.dot(n)).abs() < 1e-6);
        assert!(
            t.reflected.cross(l).dot(n).abs() < 1e-6,
            "R, L and N are coplanar"
        );
        assert!((t.reflected.length() - 1.0).abs() < 1e-6);
        assert!(
            close(t.reflected + l, 2.0 * l.dot(n) * n, 1e-6),
            "R + L = 2(N·L)N"
        );
    }
}

#[test]
fn halfway_vector_bisects_l_and_v() {
    let p = point(Vec3::ZERO, Vec3::Y, vec3(0.5, 1.0, 0.2));
    let light = Light::directional(vec3(0.3, -1.0, 0.4));
    let t = light_terms(&light, &Material::DEFAULT, Illumination::default(), &p);
    assert!((t.halfway.length() - 1.0).abs() < 1e-6);
    assert!((t.halfway.dot(t.to_light) - t.halfway.dot(p.to_viewer)).abs() < 1e-6);
    // In the mirror configuration (V = R), H = N and both specular forms give 1.
    let mirror = point(Vec3::ZERO, Vec3::Y, t.reflected);
    let m = light_terms(&light, &Material::DEFAULT, Illumination::default(), &mirror);
    assert!(close(m.halfway, Vec3::Y, 1e-5));
    assert!((m.r_dot_v - 1.0).abs() < 1e-5 && (m.n_dot_h - 1.0).abs() < 1e-5);
}

#[test]
fn phong_terms_match_the_lecture_equation() {
    let material = Material {
        ambient: vec3(0.1, 0.2, 0.3),
        diffuse: vec3(0.5, 0.6, 0.7),
        specular: vec3(0.4, 0.4, 0.4),
        shininess: 10.0,
    };
    let light = Light::point(vec3(1.0, 2.0, 2.0)).with_colors(
        vec3(0.2, 0.2, 0.2),
        vec3(1.0, 0.9, 0.8),
        Vec3::ONE,
    );
    let p = point(Vec3::ZERO, Vec3::Z, vec3(0.0, 0.6, 0.8));
    let l = vec3(1.0, 2.0, 2.0) / 3.0;
    let n_dot_l = l.z;
    let r = 2.0 * n_dot_l * Vec3::Z - l;
    let r_dot_v = r.dot(p.to_viewer).max(0.0);
    let expected = material.ambient * light.ambient
        + material.diffuse * light.diffuse * n_dot_l
        + material.specular * light.specular * r_dot_v.powf(10.0);
    let got = shade(
        &material,
        &[light],
        Illumination::Phong(Reflection::Phong),
        &p,
    );
    assert!(
        close(got, expected.clamp(Vec3::ZERO, Vec3::ONE), 1e-6),
        "{got} vs {expected}"
    );

    let h = (l + p.to_viewer).normalize();
    let blinn = material.ambient * light.ambient
        + material.diffuse * light.diffuse * n_dot_l
        + material.specular * light.specular * h.z.max(0.0).powf(10.0);
    let got = shade(
        &material,
        &[light],
        Illumination::Phong(Reflection::BlinnPhong),
        &p,
    );
    assert!(close(got, blinn, 1e-6), "{got} vs {blinn}");
}

#[test]
fn no_diffuse_or_specular_when_the_light_is_behind() {
    let light = Light::directional(vec3(0.0, 0.0, 1.0)).with_colors(
        vec3(0.3, 0.3, 0.3),
        Vec3::ONE,
        Vec3::ONE,
    );
    let p = point(Vec3::ZERO, Vec3::Z, Vec3::Z);
    let t = light_terms(&light, &Material::DEFAULT, Illumination::default(), &p);
    assert_eq!(t.n_dot_l, -1.0);
    assert_eq!(t.diffuse, Vec3::ZERO);
    assert_eq!(t.specular, Vec3::ZERO);
    assert!(
        close(t.ambient, Material::DEFAULT.ambient * 0.3, 1e-7),
        "ambient is always added"
    );
}

#[test]
fn attenuation_divides_diffuse_and_specular_but_not_ambient() {
    let light = Light::point(vec3(0.0, 0.0, 4.0))
        .with_colors(vec3(0.5, 0.5, 0.5), Vec3::ONE, Vec3::ONE)
        .with_attenuation(1.0, 0.5, 0.25);
    let p = point(Vec3::ZERO, Vec3::Z, Vec3::Z);
    let t = light_terms(&light, &Material::DEFAULT, Illumination::default(), &p);
    let factor = 1.0 / (1.0 + 0.5 * 4.0 + 0.25 * 16.0);
    assert!((t.attenuation - factor).abs() < 1e-7);
    assert!(close(t.diffuse, Material::DEFAULT.diffuse * factor, 1e-6));
    assert!(close(t.specular, Material::DEFAULT.specular * factor, 1e-6));
    assert!(close(t.ambient, Material::DEFAULT.ambient * 0.5, 1e-7));
}

#[test]
fn spot_factor_is_cos_to_the_e_inside_the_cone_and_zero_outside() {
    let spot = Light::spot(vec3(0.0, 0.0, 1.0), vec3(0.0, 0.0, -1.0), 8.0, 30.0);
    let material = Material::DEFAULT;
    for (x, inside) in [
        (0.0, true),
        (0.5, true),
        (0.57, true),
        (0.58, false),
        (1.0, false),
    ] {
        let p = point(vec3(x, 0.0, 0.0), Vec3::Z, Vec3::Z);
        let t = light_terms(&spot, &material, Illumination::default(), &p);
        let cos_phi = 1.0 / (1.0 + x * x).sqrt();
        assert_eq!(cos_phi >= 30f32.to_radians().cos(), inside, "x = {x}");
        let expected = if inside { cos_phi.powf(8.0) } else { 0.0 };
        assert!(
            (t.spot - expected).abs() < 1e-6,
            "x = {x}: {} vs {expected}",
            t.spot
        );
        assert!(close(
            t.diffuse,
            material.diffuse * t.n_dot_l * expected,
            1e-6
        ));
    }
}

#[test]
fn lights_sum_and_the_result_is_clamped() {
    let material = Material {
        ambient: Vec3::ONE,
        diffuse: Vec3::ONE,
        specular: Vec3::ZERO,
        shininess: 1.0,
    };
    let lights = [
        Light::ambient(vec3(0.3, 0.3, 0.3)),
        Light::directional(Vec3::NEG_Z),
        Light::directional(Vec3::NEG_Z),
    ];
    let p = point(Vec3::ZERO, Vec3::Z, Vec3::Z);
    let e = explain(&material, &lights, Illumination::default(), &p);
    assert!(close(e.unclamped, Vec3::splat(2.3), 1e-6));
    assert_eq!(e.color, Vec3::ONE);
    assert_eq!(
        shade(&material, &lights, Illumination::default(), &p),
        e.color
    );
    assert_eq!(to_rgb8(vec3(0.5, 1.5, -0.2)), [128, 255, 0]);
}

#[test]
fn toon_bands_quantize_diffuse_with_ceil() {
    let material = Material {
        ambient: Vec3::splat(0.1),
        diffuse: Vec3::ONE,
        specular: Vec3::ONE,
        shininess: 5.0,
    };
    let lights = [
        Light::ambient(Vec3::ONE),
        Light::directional(vec3(0.0, -(1.0f32 - 0.5625).sqrt(), -0.75)),
    ];
    let p = point(Vec3::ZERO, Vec3::Z, Vec3::Z);
    // N·L = 0.75 → ceil(2.25)/3 = 1; levels 10 → ceil(7.5)/10 = 0.8; no specular.
    let three = shade(
        &material,
        &lights,
        Illumination::ToonBands { levels: 3 },
        &p,
    );
    assert!(close(three, Vec3::splat((0.1 + 1.0f32).min(1.0)), 1e-6));
    let ten = shade(
        &material,
        &lights,
        Illumination::ToonBands { levels: 10 },
        &p,
    );
    assert!(close(ten, Vec3::splat(0.1 + 0.8), 1e-6), "{ten}");
    let two = Illumination::ToonTwoTone {
        threshold: 0.5,
        lit: vec3(1.0, 1.0, 0.0),
        unlit: vec3(1.0, 0.0, 0.0),
    };
    assert_eq!(shade(&material, &lights, two, &p), vec3(1.0, 1.0, 0.0));
    let turned_away = point(Vec3::ZERO, vec3(0.0, -1.0, 0.0), Vec3::Z);
    assert_eq!(
        shade(&material, &lights, two, &turned_away),
        vec3(1.0, 0.0, 0.0)
    );
}

#[test]
fn gold_preset_is_the_lecture_gold() {
    let gold = Material::preset("Gold").expect("gold exists");
    assert_eq!(gold.ambient, vec3(0.24725, 0.1995, 0.0745));
    assert_eq!(gold.diffuse, vec3(0.75164, 0.60648, 0.22648));
    assert_eq!(gold.specular, vec3(0.628281, 0.555802, 0.366065));
    assert_eq!(gold.shininess, 51.2);
    assert_eq!(shadelab::lighting::PRESETS.len(), 24);
    assert!(
        Material::preset("black rubber").is_some() && Material::preset("unobtainium").is_none()
    );
}
