//! Transcendental functions that give the same bits on every platform.
//!
//! `f32::sin` and the like call the platform's C library natively and Rust's port of musl
//! on wasm32, and the two differ in the last bit now and then. That bit shows in the
//! numbers an SVG or PDF prints (a sphere's outline at `322.56497` natively, `322.5649` in
//! the browser), and exports made in the browser must be byte for byte the native ones. So
//! the pipeline calls these, which are the `libm` crate's (one implementation, compiled the
//! same everywhere), and glam is built with its `libm` feature. Basic arithmetic and
//! `sqrt` are exact in IEEE 754 and need nothing.

/// Sine (radians).
#[inline]
pub fn sin(x: f32) -> f32 {
    libm::sinf(x)
}

/// Cosine (radians).
#[inline]
pub fn cos(x: f32) -> f32 {
    libm::cosf(x)
}

/// Arc cosine (radians).
#[inline]
pub fn acos(x: f32) -> f32 {
    libm::acosf(x)
}

/// Arc sine (radians).
#[inline]
pub fn asin(x: f32) -> f32 {
    libm::asinf(x)
}

/// The angle of `(x, y)` from the x axis (radians), as `f32::atan2` on `y`.
#[inline]
pub fn atan2(y: f32, x: f32) -> f32 {
    libm::atan2f(y, x)
}

/// `x` to the power `y`.
#[inline]
pub fn powf(x: f32, y: f32) -> f32 {
    libm::powf(x, y)
}

/// Base-10 logarithm.
#[inline]
pub fn log10(x: f32) -> f32 {
    libm::log10f(x)
}

/// Base-10 logarithm in double precision.
#[inline]
pub fn log10_f64(x: f64) -> f64 {
    libm::log10(x)
}

#[cfg(test)]
mod tests {
    #[test]
    fn agree_with_std_to_an_ulp() {
        for i in -200..=200 {
            let x = i as f32 * 0.0371;
            let close = |a: f32, b: f32| (a - b).abs() <= 2.0 * f32::EPSILON * a.abs().max(1.0);
            assert!(close(super::sin(x), x.sin()), "sin {x}");
            assert!(close(super::cos(x), x.cos()), "cos {x}");
            assert!(close(super::atan2(x, 0.7), x.atan2(0.7)), "atan2 {x}");
            let u = (x / 7.5).clamp(-1.0, 1.0);
            assert!(
                close(super::acos(u), u.acos()) && close(super::asin(u), u.asin()),
                "{u}"
            );
            let p = (x.abs() / 7.5).min(1.0) + 0.01;
            assert!(close(super::powf(p, 51.2), p.powf(51.2)), "powf {p}");
            assert!(close(super::log10(p), p.log10()), "log10 {p}");
            assert!((super::log10_f64(f64::from(p)) - f64::from(p).log10()).abs() < 1e-15);
        }
    }
}
