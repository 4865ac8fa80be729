//! SIMD lanes: [`LANES`] values side by side, for the per-pixel shading kernel.
//!
//! Kernels are written once, generic over an instruction set ([`Isa`]), with the lane
//! types [`F32s`], [`I32s`], [`Mask`] and [`Vec3s`] and their operators:
//!
//! - [`Avx2`] (x86-64): one 256-bit register per lane set, through the `pulp` crate's
//!   safe wrappers of the AVX2 intrinsics. A value of [`Avx2`] exists only when the CPU
//!   has AVX2 ([`Avx2::detect`]), and [`Avx2::run`] compiles the kernel it runs for AVX2.
//!   So one portable binary uses AVX2 where the CPU has it.
//! - [`Portable`] (everywhere): each operation a plain loop over the lanes, stored as the
//!   target's vector type (`__m256` on x86-64, two `v128` on wasm32), which LLVM turns
//!   into two SSE2 instructions, or scalar code. In the browser, whose build enables
//!   `simd128` (`-C target-feature=+simd128`), each operation is written out as two
//!   `simd128` instructions instead.
//!
//! Only IEEE-exact operations are used (add, subtract, multiply, divide, square root,
//! comparisons, integer and bit operations; no fused multiply-add, no approximate
//! reciprocals), and [`Avx2`] and [`Portable`] define `min`, `max` and comparisons of
//! NaN the same way, so every instruction set computes bit-identical results.
//!
//! Why not portable code alone: LLVM vectorizes loops over `[f32; 8]` well for plain
//! arithmetic, but masks combined with `&` or branched on are legalized through 16-bit
//! lanes, and parts of large kernels come out 128-bit or scalar; BENCHMARKS.md compares
//! the explicit AVX2 path with the portable one. Why not the `wide` crate: its `f32x8`
//! picks its implementation when `wide` itself is compiled, so on the SSE2 baseline it
//! stays two SSE halves even inside a function compiled for AVX2 (seen with
//! `--emit asm`).

use std::ops::{Add, BitAnd, BitOr, BitXor, Div, Mul, Neg, Not, Sub};

/// How many values are processed together.
pub const LANES: usize = 8;

/// An instruction set for the lane types: their storage and primitive operations. Masks
/// are integer lane sets whose lanes are all ones (true) or all zeros (false).
pub trait Isa: Copy + Send + Sync + 'static {
    /// [`LANES`] `f32` values.
    type F: Copy;
    /// [`LANES`] `i32` values.
    type I: Copy;

    /// Lanes from an array.
    fn f_load(self, values: [f32; LANES]) -> Self::F;
    /// Lanes to an array.
    fn f_store(self, v: Self::F) -> [f32; LANES];
    /// Lanes from an array.
    fn i_load(self, values: [i32; LANES]) -> Self::I;
    /// Lanes to an array.
    fn i_store(self, v: Self::I) -> [i32; LANES];
    /// Every lane `v`.
    fn f_splat(self, v: f32) -> Self::F;
    /// Every lane `v`.
    fn i_splat(self, v: i32) -> Self::I;
    /// `a + b`.
    fn f_add(self, a: Self::F, b: Self::F) -> Self::F;
    /// `a − b`.
    fn f_sub(self, a: Self::F, b: Self::F) -> Self::F;
    /// `a · b`.
    fn f_mul(self, a: Self::F, b: Self::F) -> Self::F;
    /// `a / b`.
    fn f_div(self, a: Self::F, b: Self::F) -> Self::F;
    /// `√a`, correctly rounded.
    fn f_sqrt(self, a: Self::F) -> Self::F;
    /// `if a < b { a } else { b }`.
    fn f_min(self, a: Self::F, b: Self::F) -> Self::F;
    /// `if a > b { a } else { b }`.
    fn f_max(self, a: Self::F, b: Self::F) -> Self::F;
    /// `a < b` (false with NaN).
    fn f_lt(self, a: Self::F, b: Self::F) -> Self::I;
    /// `a <= b` (false with NaN).
    fn f_le(self, a: Self::F, b: Self::F) -> Self::I;
    /// `a == b` (false with NaN).
    fn f_eq(self, a: Self::F, b: Self::F) -> Self::I;
    /// The bit patterns.
    fn f_bits(self, a: Self::F) -> Self::I;
    /// Floats with these bit patterns.
    fn i_bits(self, a: Self::I) -> Self::F;
    /// `a as f32`.
    fn i_to_f(self, a: Self::I) -> Self::F;
    /// `a` rounded towards zero, for `a` in the `i32` range (elsewhere each instruction set
    /// gives its own value).
    fn f_to_i_truncated(self, a: Self::F) -> Self::I;
    /// `a + b`, wrapping.
    fn i_add(self, a: Self::I, b: Self::I) -> Self::I;
    /// `a − b`, wrapping.
    fn i_sub(self, a: Self::I, b: Self::I) -> Self::I;
    /// `a · b`, wrapping (the low 32 bits of the product).
    fn i_mul(self, a: Self::I, b: Self::I) -> Self::I;
    /// `a & b`.
    fn i_and(self, a: Self::I, b: Self::I) -> Self::I;
    /// `a | b`.
    fn i_or(self, a: Self::I, b: Self::I) -> Self::I;
    /// `a ^ b`.
    fn i_xor(self, a: Self::I, b: Self::I) -> Self::I;
    /// The smaller.
    fn i_min(self, a: Self::I, b: Self::I) -> Self::I;
    /// `a << N`.
    fn i_shl<const N: i32>(self, a: Self::I) -> Self::I;
    /// `a >> N`, filling with zeros.
    fn i_shr<const N: i32>(self, a: Self::I) -> Self::I;
    /// `a == b`.
    fn i_eq(self, a: Self::I, b: Self::I) -> Self::I;
    /// `a > b`.
    fn i_gt(self, a: Self::I, b: Self::I) -> Self::I;
    /// `a` where the mask is true, `b` elsewhere.
    fn f_select(self, mask: Self::I, a: Self::F, b: Self::F) -> Self::F;
    /// `a` where the mask is true, `b` elsewhere.
    fn i_select(self, mask: Self::I, a: Self::I, b: Self::I) -> Self::I;
    /// Whether any lane of the mask is true.
    fn any(self, mask: Self::I) -> bool;
    /// One bit per lane of the mask (bit i for lane i).
    fn bits(self, mask: Self::I) -> u32;
    /// The largest lane.
    fn i_max_lane(self, a: Self::I) -> i32;
}

/// The lane types' storage for [`Portable`]: a vector type of the target where there is
/// one, so that LLVM keeps lane sets whole in vector registers.
#[cfg(target_arch = "x86_64")]
type Bits = std::arch::x86_64::__m256;
#[cfg(target_arch = "wasm32")]
type Bits = [std::arch::wasm32::v128; 2];
#[cfg(not(any(target_arch = "x86_64", target_arch = "wasm32")))]
type Bits = [u32; LANES];

/// Plain loops over the lanes, for any target (see the module docs).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Portable;

/// A computation written once over the lanes of any instruction set, for [`run`] and
/// [`Avx2::run`]. `run_with` must be `#[inline(always)]`, as must everything it calls with
/// lane types, so that under [`Avx2::run`] it is compiled for AVX2.
pub trait Kernel {
    /// What it returns.
    type Output;
    /// Runs it on `isa`'s lanes.
    fn run_with<S: Isa>(self, isa: S) -> Self::Output;
}

/// Runs `kernel` with AVX2 where the CPU has it, else with [`Portable`] lanes.
#[inline(always)]
pub fn run<K: Kernel>(kernel: K) -> K::Output {
    #[cfg(target_arch = "x86_64")]
    if let Some(isa) = Avx2::detect() {
        return isa.run(kernel);
    }
    kernel.run_with(Portable)
}

/// Lanes strictly between 0 and infinity (NaN is neither): positive finite floats are
/// exactly the bit patterns 1 ..= 0x7f7f_ffff, one unsigned comparison (as the scalar
/// model tests them).
#[inline(always)]
pub(crate) fn finite_positive<S: Isa>(x: F32s<S>) -> Mask<S> {
    let isa = x.isa();
    let flip = isa.i(i32::MIN);
    let shifted = (x.to_bits() - isa.i(1)) ^ flip;
    isa.i(f32::MAX.to_bits() as i32 ^ i32::MIN).gt(shifted)
}

/// Lanes that are neither infinite nor NaN (`0·x` is ±0 exactly for them).
#[inline(always)]
pub(crate) fn finite<S: Isa>(x: F32s<S>) -> Mask<S> {
    let zero = x.isa().f(0.0);
    (x * zero).eq(zero)
}

#[cfg(not(all(target_arch = "wasm32", target_feature = "simd128")))]
impl Portable {
    #[inline(always)]
    fn f(a: Bits) -> [f32; LANES] {
        bytemuck::cast(a)
    }

    #[inline(always)]
    fn i(a: Bits) -> [i32; LANES] {
        bytemuck::cast(a)
    }

    #[inline(always)]
    fn ff(a: Bits, b: Bits, op: impl Fn(f32, f32) -> f32) -> Bits {
        let (a, b) = (Self::f(a), Self::f(b));
        bytemuck::cast::<[f32; LANES], Bits>(std::array::from_fn(|k| op(a[k], b[k])))
    }

    #[inline(always)]
    fn fm(a: Bits, b: Bits, op: impl Fn(f32, f32) -> bool) -> Bits {
        let (a, b) = (Self::f(a), Self::f(b));
        bytemuck::cast::<[i32; LANES], Bits>(std::array::from_fn(|k| -i32::from(op(a[k], b[k]))))
    }

    #[inline(always)]
    fn ii(a: Bits, b: Bits, op: impl Fn(i32, i32) -> i32) -> Bits {
        let (a, b) = (Self::i(a), Self::i(b));
        bytemuck::cast::<[i32; LANES], Bits>(std::array::from_fn(|k| op(a[k], b[k])))
    }
}

/// The members of [`Portable`]'s [`Isa`] implementations (plain loops, or `simd128` in the
/// browser) that only move lanes between arrays and [`Bits`], or reinterpret them.
macro_rules! portable_storage {
    () => {
        type F = Bits;
        type I = Bits;

        #[inline(always)]
        fn f_load(self, values: [f32; LANES]) -> Bits {
            bytemuck::cast(values)
        }
        #[inline(always)]
        fn f_store(self, v: Bits) -> [f32; LANES] {
            bytemuck::cast(v)
        }
        #[inline(always)]
        fn i_load(self, values: [i32; LANES]) -> Bits {
            bytemuck::cast(values)
        }
        #[inline(always)]
        fn i_store(self, v: Bits) -> [i32; LANES] {
            bytemuck::cast(v)
        }
        #[inline(always)]
        fn f_bits(self, a: Bits) -> Bits {
            a
        }
        #[inline(always)]
        fn i_bits(self, a: Bits) -> Bits {
            a
        }
    };
}

#[cfg(not(all(target_arch = "wasm32", target_feature = "simd128")))]
impl Isa for Portable {
    portable_storage!();

    #[inline(always)]
    fn f_splat(self, v: f32) -> Bits {
        self.f_load([v; LANES])
    }
    #[inline(always)]
    fn i_splat(self, v: i32) -> Bits {
        self.i_load([v; LANES])
    }
    #[inline(always)]
    fn f_add(self, a: Bits, b: Bits) -> Bits {
        Self::ff(a, b, |a, b| a + b)
    }
    #[inline(always)]
    fn f_sub(self, a: Bits, b: Bits) -> Bits {
        Self::ff(a, b, |a, b| a - b)
    }
    #[inline(always)]
    fn f_mul(self, a: Bits, b: Bits) -> Bits {
        Self::ff(a, b, |a, b| a * b)
    }
    #[inline(always)]
    fn f_div(self, a: Bits, b: Bits) -> Bits {
        Self::ff(a, b, |a, b| a / b)
    }
    #[inline(always)]
    fn f_sqrt(self, a: Bits) -> Bits {
        self.f_load(Self::f(a).map(f32::sqrt))
    }
    #[inline(always)]
    fn f_min(self, a: Bits, b: Bits) -> Bits {
        Self::ff(a, b, |a, b| if a < b { a } else { b })
    }
    #[inline(always)]
    fn f_max(self, a: Bits, b: Bits) -> Bits {
        Self::ff(a, b, |a, b| if a > b { a } else { b })
    }
    #[inline(always)]
    fn f_lt(self, a: Bits, b: Bits) -> Bits {
        Self::fm(a, b, |a, b| a < b)
    }
    #[inline(always)]
    fn f_le(self, a: Bits, b: Bits) -> Bits {
        Self::fm(a, b, |a, b| a <= b)
    }
    #[inline(always)]
    fn f_eq(self, a: Bits, b: Bits) -> Bits {
        Self::fm(a, b, |a, b| a == b)
    }
    #[inline(always)]
    fn i_to_f(self, a: Bits) -> Bits {
        self.f_load(Self::i(a).map(|v| v as f32))
    }
    #[inline(always)]
    fn f_to_i_truncated(self, a: Bits) -> Bits {
        self.i_load(Self::f(a).map(|v| v as i32))
    }
    #[inline(always)]
    fn i_add(self, a: Bits, b: Bits) -> Bits {
        Self::ii(a, b, i32::wrapping_add)
    }
    #[inline(always)]
    fn i_sub(self, a: Bits, b: Bits) -> Bits {
        Self::ii(a, b, i32::wrapping_sub)
    }
    #[inline(always)]
    fn i_mul(self, a: Bits, b: Bits) -> Bits {
        Self::ii(a, b, i32::wrapping_mul)
    }
    #[inline(always)]
    fn i_and(self, a: Bits, b: Bits) -> Bits {
        Self::ii(a, b, |a, b| a & b)
    }
    #[inline(always)]
    fn i_or(self, a: Bits, b: Bits) -> Bits {
        Self::ii(a, b, |a, b| a | b)
    }
    #[inline(always)]
    fn i_xor(self, a: Bits, b: Bits) -> Bits {
        Self::ii(a, b, |a, b| a ^ b)
    }
    #[inline(always)]
    fn i_min(self, a: Bits, b: Bits) -> Bits {
        Self::ii(a, b, i32::min)
    }
    #[inline(always)]
    fn i_shl<const N: i32>(self, a: Bits) -> Bits {
        self.i_load(Self::i(a).map(|v| v << N))
    }
    #[inline(always)]
    fn i_shr<const N: i32>(self, a: Bits) -> Bits {
        self.i_load(Self::i(a).map(|v| ((v as u32) >> N) as i32))
    }
    #[inline(always)]
    fn i_eq(self, a: Bits, b: Bits) -> Bits {
        Self::ii(a, b, |a, b| -i32::from(a == b))
    }
    #[inline(always)]
    fn i_gt(self, a: Bits, b: Bits) -> Bits {
        Self::ii(a, b, |a, b| -i32::from(a > b))
    }
    #[inline(always)]
    fn f_select(self, mask: Bits, a: Bits, b: Bits) -> Bits {
        self.i_select(mask, a, b)
    }
    #[inline(always)]
    fn i_select(self, mask: Bits, a: Bits, b: Bits) -> Bits {
        let (m, a, b) = (Self::i(mask), Self::i(a), Self::i(b));
        self.i_load(std::array::from_fn(|k| (m[k] & a[k]) | (!m[k] & b[k])))
    }
    #[inline(always)]
    fn any(self, mask: Bits) -> bool {
        Self::i(mask).iter().fold(0, |a, &v| a | v) != 0
    }
    #[inline(always)]
    fn bits(self, mask: Bits) -> u32 {
        let m = Self::i(mask);
        (0..LANES).fold(0, |b, k| b | (((m[k] as u32) >> 31) << k))
    }
    #[inline(always)]
    fn i_max_lane(self, a: Bits) -> i32 {
        Self::i(a).iter().fold(i32::MIN, |m, &v| m.max(v))
    }
}

/// [`Portable`] in the browser: each operation two `simd128` instructions, written out.
/// LLVM turns the plain loops into them for most operations, but not `min` and `max`
/// (whose lane rule, the first operand where the second is not larger, is `pmin`/`pmax`
/// with the operands swapped), the lane masks' bits, `any` and the largest lane, which it
/// left as lane extractions, scalar selects and insertions (the rasterizer's strip
/// function had 556 extractions and 601 scalar selects; written out, 1 and 12, and the
/// gold frame took half the time: BENCHMARKS.md).
#[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
mod simd128 {
    use std::arch::wasm32::{self as w, v128};

    use super::{Bits, Isa, LANES, Portable};

    #[inline(always)]
    fn both(a: Bits, b: Bits, op: impl Fn(v128, v128) -> v128) -> Bits {
        [op(a[0], b[0]), op(a[1], b[1])]
    }

    #[inline(always)]
    fn each(a: Bits, op: impl Fn(v128) -> v128) -> Bits {
        [op(a[0]), op(a[1])]
    }

    impl Isa for Portable {
        portable_storage!();

        #[inline(always)]
        fn f_splat(self, v: f32) -> Bits {
            [w::f32x4_splat(v); 2]
        }
        #[inline(always)]
        fn i_splat(self, v: i32) -> Bits {
            [w::i32x4_splat(v); 2]
        }
        #[inline(always)]
        fn f_add(self, a: Bits, b: Bits) -> Bits {
            both(a, b, |x, y| w::f32x4_add(x, y))
        }
        #[inline(always)]
        fn f_sub(self, a: Bits, b: Bits) -> Bits {
            both(a, b, |x, y| w::f32x4_sub(x, y))
        }
        #[inline(always)]
        fn f_mul(self, a: Bits, b: Bits) -> Bits {
            both(a, b, |x, y| w::f32x4_mul(x, y))
        }
        #[inline(always)]
        fn f_div(self, a: Bits, b: Bits) -> Bits {
            both(a, b, |x, y| w::f32x4_div(x, y))
        }
        #[inline(always)]
        fn f_sqrt(self, a: Bits) -> Bits {
            each(a, |x| w::f32x4_sqrt(x))
        }
        // `pmin(x, y)` is `if y < x { y } else { x }`, `pmax(x, y)` is
        // `if x < y { y } else { x }`.
        #[inline(always)]
        fn f_min(self, a: Bits, b: Bits) -> Bits {
            both(b, a, |x, y| w::f32x4_pmin(x, y))
        }
        #[inline(always)]
        fn f_max(self, a: Bits, b: Bits) -> Bits {
            both(b, a, |x, y| w::f32x4_pmax(x, y))
        }
        #[inline(always)]
        fn f_lt(self, a: Bits, b: Bits) -> Bits {
            both(a, b, |x, y| w::f32x4_lt(x, y))
        }
        #[inline(always)]
        fn f_le(self, a: Bits, b: Bits) -> Bits {
            both(a, b, |x, y| w::f32x4_le(x, y))
        }
        #[inline(always)]
        fn f_eq(self, a: Bits, b: Bits) -> Bits {
            both(a, b, |x, y| w::f32x4_eq(x, y))
        }
        #[inline(always)]
        fn i_to_f(self, a: Bits) -> Bits {
            each(a, |x| w::f32x4_convert_i32x4(x))
        }
        #[inline(always)]
        fn f_to_i_truncated(self, a: Bits) -> Bits {
            each(a, |x| w::i32x4_trunc_sat_f32x4(x))
        }
        #[inline(always)]
        fn i_add(self, a: Bits, b: Bits) -> Bits {
            both(a, b, |x, y| w::i32x4_add(x, y))
        }
        #[inline(always)]
        fn i_sub(self, a: Bits, b: Bits) -> Bits {
            both(a, b, |x, y| w::i32x4_sub(x, y))
        }
        #[inline(always)]
        fn i_mul(self, a: Bits, b: Bits) -> Bits {
            both(a, b, |x, y| w::i32x4_mul(x, y))
        }
        #[inline(always)]
        fn i_and(self, a: Bits, b: Bits) -> Bits {
            both(a, b, |x, y| w::v128_and(x, y))
        }
        #[inline(always)]
        fn i_or(self, a: Bits, b: Bits) -> Bits {
            both(a, b, |x, y| w::v128_or(x, y))
        }
        #[inline(always)]
        fn i_xor(self, a: Bits, b: Bits) -> Bits {
            both(a, b, |x, y| w::v128_xor(x, y))
        }
        #[inline(always)]
        fn i_min(self, a: Bits, b: Bits) -> Bits {
            both(a, b, |x, y| w::i32x4_min(x, y))
        }
        #[inline(always)]
        fn i_shl<const N: i32>(self, a: Bits) -> Bits {
            each(a, |a| w::i32x4_shl(a, N as u32))
        }
        #[inline(always)]
        fn i_shr<const N: i32>(self, a: Bits) -> Bits {
            each(a, |a| w::u32x4_shr(a, N as u32))
        }
        #[inline(always)]
        fn i_eq(self, a: Bits, b: Bits) -> Bits {
            both(a, b, |x, y| w::i32x4_eq(x, y))
        }
        #[inline(always)]
        fn i_gt(self, a: Bits, b: Bits) -> Bits {
            both(a, b, |x, y| w::i32x4_gt(x, y))
        }
        #[inline(always)]
        fn f_select(self, mask: Bits, a: Bits, b: Bits) -> Bits {
            self.i_select(mask, a, b)
        }
        #[inline(always)]
        fn i_select(self, mask: Bits, a: Bits, b: Bits) -> Bits {
            [
                w::v128_bitselect(a[0], b[0], mask[0]),
                w::v128_bitselect(a[1], b[1], mask[1]),
            ]
        }
        #[inline(always)]
        fn any(self, mask: Bits) -> bool {
            w::v128_any_true(w::v128_or(mask[0], mask[1]))
        }
        #[inline(always)]
        fn bits(self, mask: Bits) -> u32 {
            u32::from(w::i32x4_bitmask(mask[0])) | u32::from(w::i32x4_bitmask(mask[1])) << 4
        }
        #[inline(always)]
        fn i_max_lane(self, a: Bits) -> i32 {
            let m = w::i32x4_max(a[0], a[1]);
            let m = w::i32x4_max(m, w::i32x4_shuffle::<2, 3, 0, 1>(m, m));
            let m = w::i32x4_max(m, w::i32x4_shuffle::<1, 0, 3, 2>(m, m));
            w::i32x4_extract_lane::<0>(m)
        }
    }
}

#[cfg(target_arch = "x86_64")]
pub use avx2::Avx2;

#[cfg(target_arch = "x86_64")]
mod avx2 {
    use std::arch::x86_64::{__m256, __m256i};

    use super::{Isa, Kernel, LANES};

    /// AVX2, one 256-bit register per lane set: a token that exists only where the CPU
    /// has AVX2 (see the module docs).
    #[derive(Clone, Copy, Debug)]
    pub struct Avx2(pulp::x86::V3);

    struct Op<K> {
        isa: Avx2,
        kernel: K,
    }

    impl<K: Kernel> pulp::WithSimd for Op<K> {
        type Output = K::Output;
        #[inline(always)]
        fn with_simd<S: pulp::Simd>(self, _: S) -> K::Output {
            self.kernel.run_with(self.isa)
        }
    }

    impl Avx2 {
        /// The token, if the CPU has AVX2 (and the rest of x86-64-v3); detected once.
        pub fn detect() -> Option<Self> {
            pulp::x86::V3::try_new().map(Self)
        }

        /// Runs `kernel` inside a function compiled with AVX2 enabled.
        #[inline(always)]
        pub fn run<K: Kernel>(self, kernel: K) -> K::Output {
            pulp::Simd::vectorize(self.0, Op { isa: self, kernel })
        }
    }

    /// `_CMP_LT_OQ`, `_CMP_LE_OQ`, `_CMP_EQ_OQ`: ordered, quiet, as Rust compares floats.
    const LT: i32 = 0x11;
    const LE: i32 = 0x12;
    const EQ: i32 = 0x00;

    impl Isa for Avx2 {
        type F = __m256;
        type I = __m256i;

        #[inline(always)]
        fn f_load(self, values: [f32; LANES]) -> __m256 {
            bytemuck::cast(values)
        }
        #[inline(always)]
        fn f_store(self, v: __m256) -> [f32; LANES] {
            bytemuck::cast(v)
        }
        #[inline(always)]
        fn i_load(self, values: [i32; LANES]) -> __m256i {
            bytemuck::cast(values)
        }
        #[inline(always)]
        fn i_store(self, v: __m256i) -> [i32; LANES] {
            bytemuck::cast(v)
        }
        #[inline(always)]
        fn f_splat(self, v: f32) -> __m256 {
            self.0.avx._mm256_set1_ps(v)
        }
        #[inline(always)]
        fn i_splat(self, v: i32) -> __m256i {
            self.0.avx._mm256_set1_epi32(v)
        }
        #[inline(always)]
        fn f_add(self, a: __m256, b: __m256) -> __m256 {
            self.0.avx._mm256_add_ps(a, b)
        }
        #[inline(always)]
        fn f_sub(self, a: __m256, b: __m256) -> __m256 {
            self.0.avx._mm256_sub_ps(a, b)
        }
        #[inline(always)]
        fn f_mul(self, a: __m256, b: __m256) -> __m256 {
            self.0.avx._mm256_mul_ps(a, b)
        }
        #[inline(always)]
        fn f_div(self, a: __m256, b: __m256) -> __m256 {
            self.0.avx._mm256_div_ps(a, b)
        }
        #[inline(always)]
        fn f_sqrt(self, a: __m256) -> __m256 {
            self.0.avx._mm256_sqrt_ps(a)
        }
        // MINPS and MAXPS return the second operand when the first is not smaller
        // (larger), NaN included: exactly `if a < b { a } else { b }`.
        #[inline(always)]
        fn f_min(self, a: __m256, b: __m256) -> __m256 {
            self.0.avx._mm256_min_ps(a, b)
        }
        #[inline(always)]
        fn f_max(self, a: __m256, b: __m256) -> __m256 {
            self.0.avx._mm256_max_ps(a, b)
        }
        #[inline(always)]
        fn f_lt(self, a: __m256, b: __m256) -> __m256i {
            self.f_bits(self.0.avx._mm256_cmp_ps::<LT>(a, b))
        }
        #[inline(always)]
        fn f_le(self, a: __m256, b: __m256) -> __m256i {
            self.f_bits(self.0.avx._mm256_cmp_ps::<LE>(a, b))
        }
        #[inline(always)]
        fn f_eq(self, a: __m256, b: __m256) -> __m256i {
            self.f_bits(self.0.avx._mm256_cmp_ps::<EQ>(a, b))
        }
        #[inline(always)]
        fn f_bits(self, a: __m256) -> __m256i {
            self.0.avx._mm256_castps_si256(a)
        }
        #[inline(always)]
        fn i_bits(self, a: __m256i) -> __m256 {
            self.0.avx._mm256_castsi256_ps(a)
        }
        #[inline(always)]
        fn i_to_f(self, a: __m256i) -> __m256 {
            self.0.avx._mm256_cvtepi32_ps(a)
        }
        #[inline(always)]
        fn f_to_i_truncated(self, a: __m256) -> __m256i {
            self.0.avx._mm256_cvttps_epi32(a)
        }
        #[inline(always)]
        fn i_add(self, a: __m256i, b: __m256i) -> __m256i {
            self.0.avx2._mm256_add_epi32(a, b)
        }
        #[inline(always)]
        fn i_sub(self, a: __m256i, b: __m256i) -> __m256i {
            self.0.avx2._mm256_sub_epi32(a, b)
        }
        #[inline(always)]
        fn i_mul(self, a: __m256i, b: __m256i) -> __m256i {
            self.0.avx2._mm256_mullo_epi32(a, b)
        }
        #[inline(always)]
        fn i_and(self, a: __m256i, b: __m256i) -> __m256i {
            self.0.avx2._mm256_and_si256(a, b)
        }
        #[inline(always)]
        fn i_or(self, a: __m256i, b: __m256i) -> __m256i {
            self.0.avx2._mm256_or_si256(a, b)
        }
        #[inline(always)]
        fn i_xor(self, a: __m256i, b: __m256i) -> __m256i {
            self.0.avx2._mm256_xor_si256(a, b)
        }
        #[inline(always)]
        fn i_min(self, a: __m256i, b: __m256i) -> __m256i {
            self.0.avx2._mm256_min_epi32(a, b)
        }
        #[inline(always)]
        fn i_shl<const N: i32>(self, a: __m256i) -> __m256i {
            self.0.avx2._mm256_slli_epi32::<N>(a)
        }
        #[inline(always)]
        fn i_shr<const N: i32>(self, a: __m256i) -> __m256i {
            self.0.avx2._mm256_srli_epi32::<N>(a)
        }
        #[inline(always)]
        fn i_eq(self, a: __m256i, b: __m256i) -> __m256i {
            self.0.avx2._mm256_cmpeq_epi32(a, b)
        }
        #[inline(always)]
        fn i_gt(self, a: __m256i, b: __m256i) -> __m256i {
            self.0.avx2._mm256_cmpgt_epi32(a, b)
        }
        #[inline(always)]
        fn f_select(self, mask: __m256i, a: __m256, b: __m256) -> __m256 {
            self.0.avx._mm256_blendv_ps(b, a, self.i_bits(mask))
        }
        #[inline(always)]
        fn i_select(self, mask: __m256i, a: __m256i, b: __m256i) -> __m256i {
            self.f_bits(self.f_select(mask, self.i_bits(a), self.i_bits(b)))
        }
        #[inline(always)]
        fn any(self, mask: __m256i) -> bool {
            self.0.avx._mm256_testz_si256(mask, mask) == 0
        }
        #[inline(always)]
        fn bits(self, mask: __m256i) -> u32 {
            self.0.avx._mm256_movemask_ps(self.i_bits(mask)) as u32
        }
        #[inline(always)]
        fn i_max_lane(self, a: __m256i) -> i32 {
            let avx2 = self.0.avx2;
            let a = avx2._mm256_max_epi32(a, avx2._mm256_permute2x128_si256::<1>(a, a));
            let a = avx2._mm256_max_epi32(a, avx2._mm256_shuffle_epi32::<0b01_00_11_10>(a));
            let a = avx2._mm256_max_epi32(a, avx2._mm256_shuffle_epi32::<0b10_11_00_01>(a));
            avx2._mm256_cvtsi256_si32(a)
        }
    }
}

/// [`LANES`] `f32` values.
#[derive(Clone, Copy)]
pub struct F32s<S: Isa> {
    v: S::F,
    isa: S,
}

/// [`LANES`] `i32` values.
#[derive(Clone, Copy)]
pub struct I32s<S: Isa> {
    v: S::I,
    isa: S,
}

/// [`LANES`] booleans (see [`Isa`]).
#[derive(Clone, Copy)]
pub struct Mask<S: Isa> {
    v: S::I,
    isa: S,
}

/// Lane sets of an instruction set from scalars.
pub trait Lanes: Isa {
    /// Every lane `v`.
    #[inline(always)]
    fn f(self, v: f32) -> F32s<Self> {
        F32s {
            v: self.f_splat(v),
            isa: self,
        }
    }

    /// Every lane `v`.
    #[inline(always)]
    fn i(self, v: i32) -> I32s<Self> {
        I32s {
            v: self.i_splat(v),
            isa: self,
        }
    }

    /// The lanes of an array.
    #[inline(always)]
    fn f_array(self, values: [f32; LANES]) -> F32s<Self> {
        F32s {
            v: self.f_load(values),
            isa: self,
        }
    }

    /// The lanes of an array.
    #[inline(always)]
    fn i_array(self, values: [i32; LANES]) -> I32s<Self> {
        I32s {
            v: self.i_load(values),
            isa: self,
        }
    }

    /// `start`, `start + 1`, … in consecutive lanes.
    #[inline(always)]
    fn ramp(self, start: i32) -> I32s<Self> {
        self.i_array(std::array::from_fn(|k| start + k as i32))
    }

    /// The same vector in every lane.
    #[inline(always)]
    fn vec3(self, v: glam::Vec3) -> Vec3s<Self> {
        Vec3s {
            x: self.f(v.x),
            y: self.f(v.y),
            z: self.f(v.z),
        }
    }

    /// Every lane `v`.
    #[inline(always)]
    fn mask(self, v: bool) -> Mask<Self> {
        Mask {
            v: self.i_splat(-i32::from(v)),
            isa: self,
        }
    }

    /// True in the lanes whose bit is set (bit i for lane i).
    #[inline(always)]
    fn mask_bits(self, bits: u32) -> Mask<Self> {
        let lanes = self.i_array(std::array::from_fn(|k| 1 << k));
        (lanes & self.i(bits as i32)).eq(lanes)
    }
}

impl<S: Isa> Lanes for S {}

impl<S: Isa> F32s<S> {
    /// The instruction set.
    #[inline(always)]
    pub fn isa(self) -> S {
        self.isa
    }

    /// The lanes as an array.
    #[inline(always)]
    pub fn to_array(self) -> [f32; LANES] {
        self.isa.f_store(self.v)
    }

    #[inline(always)]
    fn with(self, v: S::F) -> Self {
        Self { v, isa: self.isa }
    }

    #[inline(always)]
    fn mask(self, v: S::I) -> Mask<S> {
        Mask { v, isa: self.isa }
    }

    /// Square root (correctly rounded, like `f32::sqrt`).
    #[inline(always)]
    pub fn sqrt(self) -> Self {
        self.with(self.isa.f_sqrt(self.v))
    }

    /// The smaller of the two; `other` where `self` is NaN.
    #[inline(always)]
    pub fn min(self, other: Self) -> Self {
        self.with(self.isa.f_min(self.v, other.v))
    }

    /// The larger of the two; `other` where `self` is NaN.
    #[inline(always)]
    pub fn max(self, other: Self) -> Self {
        self.with(self.isa.f_max(self.v, other.v))
    }

    /// Clamped to [`lo`, `hi`]; NaN becomes `lo`.
    #[inline(always)]
    pub fn clamp(self, lo: f32, hi: f32) -> Self {
        self.max(self.isa.f(lo)).min(self.isa.f(hi))
    }

    /// Lanes where `self < other`.
    #[inline(always)]
    pub fn lt(self, other: Self) -> Mask<S> {
        self.mask(self.isa.f_lt(self.v, other.v))
    }

    /// Lanes where `self <= other`.
    #[inline(always)]
    pub fn le(self, other: Self) -> Mask<S> {
        self.mask(self.isa.f_le(self.v, other.v))
    }

    /// Lanes where `self > other`.
    #[inline(always)]
    pub fn gt(self, other: Self) -> Mask<S> {
        other.lt(self)
    }

    /// Lanes where `self >= other`.
    #[inline(always)]
    pub fn ge(self, other: Self) -> Mask<S> {
        other.le(self)
    }

    /// Lanes where `self == other`.
    #[inline(always)]
    pub fn eq(self, other: Self) -> Mask<S> {
        self.mask(self.isa.f_eq(self.v, other.v))
    }

    /// The bit patterns.
    #[inline(always)]
    pub fn to_bits(self) -> I32s<S> {
        I32s {
            v: self.isa.f_bits(self.v),
            isa: self.isa,
        }
    }

    /// Rounded to the nearest integer, ties to even, for |v| ≤ 2²²: adding 1.5·2²³ leaves
    /// exactly the integer in the low mantissa bits (a saturating `as i32` conversion would
    /// not vectorize).
    #[inline(always)]
    pub fn round_even(self) -> Self {
        (self + ROUNDING) - self.isa.f(ROUNDING)
    }

    /// Rounded towards zero, as integers, for values in the `i32` range (outside it,
    /// instruction sets differ).
    #[inline(always)]
    pub fn truncate_i32(self) -> I32s<S> {
        I32s {
            v: self.isa.f_to_i_truncated(self.v),
            isa: self.isa,
        }
    }

    /// [`F32s::round_even`] as integers, for |v| ≤ 2²².
    #[inline(always)]
    pub fn round_even_i32(self) -> I32s<S> {
        (self + ROUNDING).to_bits() - self.isa.i(ROUNDING.to_bits() as i32)
    }

    /// The smallest integer not below each lane, for |v| ≤ 2²² (as `f32::ceil` there).
    #[inline(always)]
    pub fn ceil(self) -> Self {
        let rounded = self.round_even();
        rounded.lt(self).select(rounded + 1.0, rounded)
    }

    /// The largest integer not above each lane, for |v| ≤ 2²² (as `f32::floor` there).
    #[inline(always)]
    pub fn floor(self) -> Self {
        let rounded = self.round_even();
        rounded.gt(self).select(rounded + -1.0, rounded)
    }
}

/// 1.5·2²³: a float in [2²³, 2²⁴) has unit spacing, and this one is in the middle.
const ROUNDING: f32 = 12_582_912.0;

impl<S: Isa> I32s<S> {
    /// The lanes as an array.
    #[inline(always)]
    pub fn to_array(self) -> [i32; LANES] {
        self.isa.i_store(self.v)
    }

    #[inline(always)]
    fn with(self, v: S::I) -> Self {
        Self { v, isa: self.isa }
    }

    /// As floats.
    #[inline(always)]
    pub fn to_f32(self) -> F32s<S> {
        F32s {
            v: self.isa.i_to_f(self.v),
            isa: self.isa,
        }
    }

    /// Floats with these bit patterns.
    #[inline(always)]
    pub fn to_float_bits(self) -> F32s<S> {
        F32s {
            v: self.isa.i_bits(self.v),
            isa: self.isa,
        }
    }

    /// Shifted left by `N` bits.
    #[inline(always)]
    pub fn shl<const N: i32>(self) -> Self {
        self.with(self.isa.i_shl::<N>(self.v))
    }

    /// Shifted right by `N` bits, filling with zeros.
    #[inline(always)]
    pub fn shr<const N: i32>(self) -> Self {
        self.with(self.isa.i_shr::<N>(self.v))
    }

    /// The smaller of the two.
    #[inline(always)]
    pub fn min(self, other: Self) -> Self {
        self.with(self.isa.i_min(self.v, other.v))
    }

    /// Lanes where `self == other`.
    #[inline(always)]
    pub fn eq(self, other: Self) -> Mask<S> {
        Mask {
            v: self.isa.i_eq(self.v, other.v),
            isa: self.isa,
        }
    }

    /// Lanes where `self > other`.
    #[inline(always)]
    pub fn gt(self, other: Self) -> Mask<S> {
        Mask {
            v: self.isa.i_gt(self.v, other.v),
            isa: self.isa,
        }
    }

    /// The largest lane.
    #[inline(always)]
    pub fn max_lane(self) -> i32 {
        self.isa.i_max_lane(self.v)
    }
}

impl<S: Isa> Mask<S> {
    /// One bit per lane (bit i for lane i).
    #[inline(always)]
    pub fn bits(self) -> u32 {
        self.isa.bits(self.v)
    }

    /// Whether any lane is true.
    #[inline(always)]
    pub fn any(self) -> bool {
        self.isa.any(self.v)
    }

    /// Whether every lane is true.
    #[inline(always)]
    pub fn all(self) -> bool {
        !(!self).any()
    }

    /// `a` in true lanes, `b` in the others.
    #[inline(always)]
    pub fn select(self, a: F32s<S>, b: F32s<S>) -> F32s<S> {
        a.with(self.isa.f_select(self.v, a.v, b.v))
    }

    /// `a` in true lanes, `b` in the others.
    #[inline(always)]
    pub fn select_i32(self, a: I32s<S>, b: I32s<S>) -> I32s<S> {
        a.with(self.isa.i_select(self.v, a.v, b.v))
    }
}

macro_rules! operator {
    ($type:ident, $trait:ident, $method:ident, $op:ident) => {
        impl<S: Isa> $trait for $type<S> {
            type Output = Self;
            #[inline(always)]
            fn $method(self, rhs: Self) -> Self {
                Self {
                    v: self.isa.$op(self.v, rhs.v),
                    isa: self.isa,
                }
            }
        }
    };
}

operator!(F32s, Add, add, f_add);
operator!(F32s, Sub, sub, f_sub);
operator!(F32s, Mul, mul, f_mul);
operator!(F32s, Div, div, f_div);
operator!(I32s, Add, add, i_add);
operator!(I32s, Sub, sub, i_sub);
operator!(I32s, Mul, mul, i_mul);
operator!(I32s, BitAnd, bitand, i_and);
operator!(I32s, BitOr, bitor, i_or);
operator!(I32s, BitXor, bitxor, i_xor);
operator!(Mask, BitAnd, bitand, i_and);
operator!(Mask, BitOr, bitor, i_or);

impl<S: Isa> Mul<f32> for F32s<S> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, rhs: f32) -> Self {
        self * self.isa.f(rhs)
    }
}

impl<S: Isa> Add<f32> for F32s<S> {
    type Output = Self;
    #[inline(always)]
    fn add(self, rhs: f32) -> Self {
        self + self.isa.f(rhs)
    }
}

impl<S: Isa> Neg for F32s<S> {
    type Output = Self;
    /// Flips the sign bit, as `-v` does.
    #[inline(always)]
    fn neg(self) -> Self {
        (self.to_bits() ^ self.isa.i(i32::MIN)).to_float_bits()
    }
}

impl<S: Isa> Not for Mask<S> {
    type Output = Self;
    #[inline(always)]
    fn not(self) -> Self {
        Self {
            v: self.isa.i_xor(self.v, self.isa.i_splat(-1)),
            isa: self.isa,
        }
    }
}

impl<S: Isa> std::fmt::Debug for F32s<S> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.to_array().fmt(f)
    }
}

impl<S: Isa> std::fmt::Debug for I32s<S> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.to_array().fmt(f)
    }
}

impl<S: Isa> std::fmt::Debug for Mask<S> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Mask({:#010b})", self.bits())
    }
}

/// A vector of three lane sets (x, y and z of [`LANES`] vectors).
#[derive(Clone, Copy, Debug)]
pub struct Vec3s<S: Isa> {
    /// x components.
    pub x: F32s<S>,
    /// y components.
    pub y: F32s<S>,
    /// z components.
    pub z: F32s<S>,
}

impl<S: Isa> Vec3s<S> {
    /// `x·x' + y·y' + z·z'`, summed in that order.
    #[inline(always)]
    pub fn dot(self, other: Self) -> F32s<S> {
        self.x * other.x + self.y * other.y + self.z * other.z
    }

    /// Every component times `s`.
    #[inline(always)]
    pub fn scale(self, s: F32s<S>) -> Self {
        Self {
            x: self.x * s,
            y: self.y * s,
            z: self.z * s,
        }
    }

    /// `a` in true lanes, `b` in the others.
    #[inline(always)]
    pub fn select(mask: Mask<S>, a: Self, b: Self) -> Self {
        Self {
            x: mask.select(a.x, b.x),
            y: mask.select(a.y, b.y),
            z: mask.select(a.z, b.z),
        }
    }
}

impl<S: Isa> Add for Vec3s<S> {
    type Output = Self;
    #[inline(always)]
    fn add(self, rhs: Self) -> Self {
        Self {
            x: self.x + rhs.x,
            y: self.y + rhs.y,
            z: self.z + rhs.z,
        }
    }
}

impl<S: Isa> Sub for Vec3s<S> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, rhs: Self) -> Self {
        Self {
            x: self.x - rhs.x,
            y: self.y - rhs.y,
            z: self.z - rhs.z,
        }
    }
}

impl<S: Isa> Neg for Vec3s<S> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        Self {
            x: -self.x,
            y: -self.y,
            z: -self.z,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rounding_helpers_match_std<S: Isa>(isa: S) {
        let values = [
            -2.5f32, -1.0, -0.75, -0.0, 0.0, 0.25, 1.0, 1.5, 7.999, 1e6, -4e6, 0.5,
        ];
        for chunk in values.chunks(LANES) {
            let mut lanes = [0.0; LANES];
            lanes[..chunk.len()].copy_from_slice(chunk);
            let v = isa.f_array(lanes);
            let (ceil, floor) = (v.ceil().to_array(), v.floor().to_array());
            let rounded = v.round_even_i32().to_array();
            let truncated = v.truncate_i32().to_array();
            for (i, &x) in chunk.iter().enumerate() {
                assert_eq!(truncated[i], x as i32, "truncate {x}");
                assert_eq!(ceil[i], x.ceil(), "ceil {x}");
                assert_eq!(floor[i], x.floor(), "floor {x}");
                assert_eq!(rounded[i], x.round_ties_even() as i32, "round {x}");
            }
        }
    }

    fn masks_select_and_count_lanes<S: Isa>(isa: S) {
        let a = isa.ramp(0).to_f32();
        let m = a.lt(isa.f(3.0));
        assert_eq!(m.bits(), 0b111);
        assert_eq!(isa.mask_bits(0b101).bits(), 0b101);
        let picked = m.select(isa.f(-1.0), a);
        assert_eq!(
            picked.to_array(),
            [-1.0, -1.0, -1.0, 3.0, 4.0, 5.0, 6.0, 7.0]
        );
        assert!(!isa.mask(false).any());
        assert!(isa.mask(true).all());
        assert_eq!((!m & isa.mask(true)).bits(), 0b1111_1000);
        let nan = isa.f(f32::NAN);
        assert_eq!(nan.clamp(0.0, 1.0).to_array(), [0.0; LANES]);
        assert_eq!(isa.ramp(3).max_lane(), 10);
        assert_eq!((-isa.f(0.0)).to_array()[0].to_bits(), (-0.0f32).to_bits());
    }

    fn integer_products_wrap<S: Isa>(isa: S) {
        let a = [0, 1, -7, 46_341, i32::MAX, i32::MIN, 65_536, -3];
        let b = [5, -1, 9, 46_341, 2, -1, 65_536, i32::MIN];
        let product = (isa.i_array(a) * isa.i_array(b)).to_array();
        for k in 0..LANES {
            assert_eq!(product[k], a[k].wrapping_mul(b[k]), "{} · {}", a[k], b[k]);
        }
    }

    #[test]
    fn portable_lanes() {
        rounding_helpers_match_std(Portable);
        masks_select_and_count_lanes(Portable);
        integer_products_wrap(Portable);
    }

    #[cfg(target_arch = "x86_64")]
    #[test]
    fn avx2_lanes_where_the_cpu_has_them() {
        if let Some(isa) = Avx2::detect() {
            rounding_helpers_match_std(isa);
            masks_select_and_count_lanes(isa);
            integer_products_wrap(isa);
        }
    }
}
