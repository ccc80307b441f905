//! [`Real`]: the arithmetic a kernel profile is written in, so that one
//! closed form serves a single `f32` and a SIMD vector of them.

use std::ops::{Add, AddAssign, BitAnd, Div, Mul, Neg, Sub, SubAssign};

use wide::{CmpGt, CmpLe, CmpLt, f32x4};

/// A number, or a vector of numbers computed lane by lane: `f32`, or
/// [`wide::f32x4`] (four lanes). Every operation rounds each lane exactly as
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
}

impl Real for f32x4 {
    const LANES: usize = 4;
    type Mask = f32x4;

    #[inline(always)]
    fn splat(x: f32) -> Self {
        f32x4::splat(x)
    }

    #[inline(always)]
    fn sqrt(self) -> Self {
        f32x4::sqrt(self)
    }

    #[inline(always)]
    fn lt(self, other: Self) -> f32x4 {
        self.cmp_lt(other)
    }

    #[inline(always)]
    fn le(self, other: Self) -> f32x4 {
        self.cmp_le(other)
    }

    #[inline(always)]
    fn gt(self, other: Self) -> f32x4 {
        self.cmp_gt(other)
    }

    #[inline(always)]
    fn select(mask: f32x4, then: Self, otherwise: Self) -> Self {
        mask.blend(then, otherwise)
    }
}
