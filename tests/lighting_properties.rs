//! Property tests of the lighting core (proptest): for any valid light, material and
//! surface point the colour is finite and in [0, 1]; R is a unit vector with N·R = N·L;
//! Phong and Blinn-Phong agree where the viewer sits in the mirror direction.

use glam::Vec3;
use proptest::prelude::*;
use shadelab::lighting::{
    Illumination, Light, LightKind, Material, Reflection, SurfacePoint, explain, light_terms, shade,
};

/// A unit vector, uniformly spread over directions.
fn unit() -> impl Strategy<Value = Vec3> {
    (-1.0f32..=1.0, 0.0f32..std::f32::consts::TAU).prop_map(|(z, phi)| {
        let r = (1.0 - z * z).max(0.0).sqrt();
        Vec3::new(r * phi.cos(), r * phi.sin(), z).normalize()
    })
}

fn point3(range: f32) -> impl Strategy<Value = Vec3> {
    (-range..=range, -range..=range, -range..=range).prop_map(|(x, y, z)| Vec3::new(x, y, z))
}

fn rgb(max: f32) -> impl Strategy<Value = Vec3> {
    (0.0..=max, 0.0..=max, 0.0..=max).prop_map(|(r, g, b)| Vec3::new(r, g, b))
}

/// Any light the resolver accepts: the four types, colours up to 4 (over-exposure),
/// attenuation with non-negative terms not all zero, spot exponents and cutoffs in range.
fn light() -> impl Strategy<Value = Light> {
    let kind = prop_oneof![
        rgb(2.0).prop_map(Light::ambient),
        unit().prop_map(Light::directional),
        point3(20.0).prop_map(Light::point),
        (point3(20.0), unit(), 0.0f32..=128.0, 0.5f32..=90.0)
            .prop_map(|(p, d, e, cutoff)| Light::spot(p, d, e, cutoff)),
    ];
    (kind, rgb(1.0), rgb(4.0), rgb(4.0), rgb(2.0)).prop_map(|(light, a, d, s, k)| {
        if matches!(light.kind, LightKind::Ambient) {
            return light;
        }
        let k = if k.max_element() == 0.0 { Vec3::X } else { k };
        light.with_colors(a, d, s).with_attenuation(k.x, k.y, k.z)
    })
}

fn material() -> impl Strategy<Value = Material> {
    (rgb(1.0), rgb(1.0), rgb(1.0), 0.0f32..=10_000.0).prop_map(|(ambient, diffuse, specular, n)| {
        Material {
            ambient,
            diffuse,
            specular,
            shininess: n,
        }
    })
}

fn illumination() -> impl Strategy<Value = Illumination> {
    prop_oneof![
        Just(Illumination::Phong(Reflection::Phong)),
        Just(Illumination::Phong(Reflection::BlinnPhong)),
        (1u32..=256).prop_map(|levels| Illumination::ToonBands { levels }),
        (-1.0f32..=1.0, rgb(1.0), rgb(1.0)).prop_map(|(threshold, lit, unlit)| {
            Illumination::ToonTwoTone {
                threshold,
                lit,
                unlit,
            }
        }),
    ]
}

fn surface_point() -> impl Strategy<Value = SurfacePoint> {
    (point3(20.0), unit(), unit()).prop_map(|(position, normal, to_viewer)| SurfacePoint {
        position,
        normal,
        to_viewer,
    })
}

fn in_unit_range(c: Vec3) -> bool {
    c.is_finite() && c.cmpge(Vec3::ZERO).all() && c.cmple(Vec3::ONE).all()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(4096))]

    #[test]
    fn colours_are_finite_and_in_the_unit_range(
        lights in prop::collection::vec(light(), 0..4),
        material in material(),
        illumination in illumination(),
        point in surface_point(),
    ) {
        let color = shade(&material, &lights, illumination, &point);
        prop_assert!(in_unit_range(color), "{color:?}");
        let explained = explain(&material, &lights, illumination, &point);
        prop_assert_eq!(explained.color, color, "explain and shade agree");
        for terms in &explained.lights {
            for term in [terms.ambient, terms.diffuse, terms.specular] {
                prop_assert!(term.is_finite() && term.min_element() >= 0.0, "{terms:?}");
            }
        }
    }

    #[test]
    fn r_is_a_unit_vector_with_the_same_angle_to_n_as_l(
        light in light(),
        material in material(),
        point in surface_point(),
    ) {
        let terms = light_terms(&light, &material, Illumination::default(), &point);
        if terms.to_light != Vec3::ZERO {
            prop_assert!((terms.reflected.length() - 1.0).abs() < 1e-5, "|R| = {}", terms.reflected.length());
            let n_dot_r = point.normal.dot(terms.reflected);
            prop_assert!((n_dot_r - terms.n_dot_l).abs() < 1e-5, "N·R = {n_dot_r}, N·L = {}", terms.n_dot_l);
            // R lies in the plane of N and L, on the other side of N.
            let in_plane = terms.reflected.dot(point.normal.cross(terms.to_light));
            prop_assert!(in_plane.abs() < 1e-4, "{in_plane}");
        }
    }

    #[test]
    fn phong_equals_blinn_phong_in_the_mirror_direction(
        light in light(),
        material in material(),
        point in surface_point(),
    ) {
        let probe = light_terms(&light, &material, Illumination::default(), &point);
        if probe.to_light == Vec3::ZERO || probe.n_dot_l.abs() < 1e-3 {
            return Ok(());
        }
        // The surface faces the light, and the viewer looks back along R: then R·V = 1
        // and H = N.
        let normal = point.normal * probe.n_dot_l.signum();
        let facing = SurfacePoint { normal, ..point };
        let probe = light_terms(&light, &material, Illumination::default(), &facing);
        let mirror = SurfacePoint { to_viewer: probe.reflected, ..facing };
        let phong = light_terms(&light, &material, Illumination::Phong(Reflection::Phong), &mirror);
        let blinn = light_terms(&light, &material, Illumination::Phong(Reflection::BlinnPhong), &mirror);
        prop_assert!((phong.r_dot_v - 1.0).abs() < 1e-5, "R·V = {}", phong.r_dot_v);
        prop_assert!((blinn.n_dot_h - 1.0).abs() < 1e-5, "N·H = {}", blinn.n_dot_h);
        // (1 − ε)ⁿ: a relative tolerance that grows with the exponent.
        let tolerance = 1e-4 * (1.0 + material.shininess) * phong.specular.max_element().max(1e-6);
        prop_assert!(
            (phong.specular - blinn.specular).abs().max_element() <= tolerance,
            "{:?} vs {:?} at n = {}", phong.specular, blinn.specular, material.shininess
        );
        prop_assert_eq!(phong.diffuse, blinn.diffuse);
    }
}

/// A point light exactly on the surface point: no direction, no NaN.
#[test]
fn a_light_on_the_surface_point_gives_finite_colours() {
    let point = SurfacePoint {
        position: Vec3::new(1.0, 2.0, 3.0),
        normal: Vec3::Z,
        to_viewer: Vec3::Z,
    };
    for light in [
        Light::point(point.position).with_attenuation(0.0, 0.0, 1.0),
        Light::spot(point.position, Vec3::NEG_Z, 4.0, 30.0),
    ] {
        let c = shade(
            &Material::DEFAULT,
            &[light],
            Illumination::default(),
            &point,
        );
        assert!(in_unit_range(c), "{c:?}");
    }
}
