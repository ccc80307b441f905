//! [`Real`]: the arithmetic a kernel profile is written in, so that one
//! closed form serves a single `f32` and a SIMD vector of them.

use std::ops::{Add, AddAssign, BitAnd, Div, Mul, Neg, Sub, SubAssign};

use wide::{f32x4, f32x8, f32x16};

/// A number, or a vector of numbers computed lane by lane: `f32`, or
/// [`wide::f32x4`], [`wide::f32x8`], [`wide::f32x16`] (4, 8, 16 lanes). Every operation rounds each lane exactly as
/// the `f32` operation does (IEEE `+ − × ÷ √`), so a formula written once
/// against `Real` gives the same bits in every lane as it gives for `f32`.
/// Comparisons give a [`Mask`](Real::Mask); [`select`](Real::select)
/// evaluates both sides and picks per lane, so branches in a profile are
/// written as selects.
pub trait Real:
    Copy
    + Send
    + Sync
    + 'static
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
{
    /// Lanes a value carries: 1 for `f32`.
    const LANES: usize;

    /// The result of a comparison, one truth value per lane.
    type Mask: Copy + BitAnd<Output = Self::Mask>;

    /// `x` in every lane.
    fn splat(x: f32) -> Self;

    /// The correctly rounded square root, per lane.
    fn sqrt(self) -> Self;

    /// `self < other`, per lane.
    fn lt(self, other: Self) -> Self::Mask;

    /// `self <= other`, per lane.
    fn le(self, other: Self) -> Self::Mask;

    /// `self > other`, per lane.
    fn gt(self, other: Self) -> Self::Mask;

    /// `then` where `mask` holds, else `otherwise`, per lane.
    fn select(mask: Self::Mask, then: Self, otherwise: Self) -> Self;

    /// `self × a + b` rounded once (fused), per lane: the bits of
    /// `f32::mul_add` in every lane, on any target (where the build has no
    /// FMA the vectors compute it lane by lane, as `f32::mul_add` then
    /// does, in software: exact, but slow).
    fn fused_mul_add(self, a: Self, b: Self) -> Self;

    /// Whether `mask` holds in any lane (so a caller can skip work whose
    /// every lane would be masked away).
    fn any(mask: Self::Mask) -> bool;

    /// `f32::powf` per lane (lane by lane for vectors: no SIMD form gives
    /// its bits).
    fn powf(self, exponent: f32) -> Self;
}

impl Real for f32 {
    const LANES: usize = 1;
    type Mask = bool;

    #[inline(always)]
    fn splat(x: f32) -> Self {
        x
    }

    #[inline(always)]
    fn sqrt(self) -> Self {
        f32::sqrt(self)
    }

    #[inline(always)]
    fn lt(self, other: Self) -> bool {
        self < other
    }

    #[inline(always)]
    fn le(self, other: Self) -> bool {
        self <= other
    }

    #[inline(always)]
    fn gt(self, other: Self) -> bool {
        self > other
    }

    #[inline(always)]
    fn select(mask: bool, then: Self, otherwise: Self) -> Self {
        if mask { then } else { otherwise }
    }

    #[inline(always)]
    fn fused_mul_add(self, a: Self, b: Self) -> Self {
        self.mul_add(a, b)
    }

    #[inline(always)]
    fn any(mask: bool) -> bool {
        mask
    }

    #[inline(always)]
    fn powf(self, exponent: f32) -> Self {
        f32::powf(self, exponent)
    }
}

/// [`Real`] for a `wide` vector type of `$lanes` lanes.
macro_rules! real_vector {
    ($t:ident, $lanes:literal) => {
        impl Real for $t {
            const LANES: usize = $lanes;
            type Mask = $t;

            #[inline(always)]
            fn splat(x: f32) -> Self {
                $t::splat(x)
            }

            #[inline(always)]
            fn sqrt(self) -> Self {
                $t::sqrt(self)
            }

            #[inline(always)]
            fn lt(self, other: Self) -> $t {
                self.simd_lt(other)
            }

            #[inline(always)]
            fn le(self, other: Self) -> $t {
                self.simd_le(other)
            }

            #[inline(always)]
            fn gt(self, other: Self) -> $t {
                self.simd_gt(other)
            }

            #[inline(always)]
            fn select(mask: $t, then: Self, otherwise: Self) -> Self {
                mask.select(then, otherwise)
            }

            #[inline(always)]
            fn fused_mul_add(self, a: Self, b: Self) -> Self {
                // `wide` fuses only where the build has FMA, and otherwise
                // multiplies and adds (two roundings).
                #[cfg(target_feature = "fma")]
                {
                    $t::mul_add(self, a, b)
                }
                #[cfg(not(target_feature = "fma"))]
                {
                    let (x, a, b) = (self.to_array(), a.to_array(), b.to_array());
                    let mut out = [0.0f32; $lanes];
                    for (k, o) in out.iter_mut().enumerate() {
                        *o = x[k].mul_add(a[k], b[k]);
                    }
                    $t::from(out)
                }
            }

            #[inline(always)]
            fn any(mask: $t) -> bool {
                mask.any()
            }

            #[inline(always)]
            fn powf(self, exponent: f32) -> Self {
                $t::from(self.to_array().map(|x| x.powf(exponent)))
            }
        }
    };
}

real_vector!(f32x4, 4);
real_vector!(f32x8, 8);
real_vector!(f32x16, 16);

/// The SIMD vector the workspace computes in, one lane per particle of a
/// cluster: eight lanes where the build targets AVX (one 256-bit register;
/// `-C target-cpu=native`, as this workspace's `.cargo/config.toml` sets,
/// on any AVX machine), four on baseline x86-64 and other targets. Eight
/// lanes list ~97 neighbour candidates per cluster where four list ~68
/// (12 per member instead of 17); on SSE2 an eight-lane vector would take
/// two registers and gain nothing, and sixteen AVX-512 lanes (~142
/// candidates) measured slower: the divisions and roots of the force loop
/// cost per lane.
#[cfg(target_feature = "avx")]
pub type Lanes = wide::f32x8;

/// The SIMD vector the workspace computes in (see the AVX build's
/// documentation: eight lanes there, four here).
#[cfg(not(target_feature = "avx"))]
pub type Lanes = wide::f32x4;
