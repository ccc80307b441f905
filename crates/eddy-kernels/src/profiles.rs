//! The five kernel profiles. Each is `f(q)` on unit support with its exact
//! derivatives; see the table in the crate documentation for sources.

use std::f64::consts::PI;

use crate::{Dimension, Profile, Real, SmoothingKernel};

/// Müller 2003 poly6 profile, `(1 − q²)³`: smooth, cheap from `r²`; used
/// for density and the colour field.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Poly6Profile;

/// Müller 2003 poly6 kernel: `W = 315/(64π h⁹) (h² − r²)³` in 3-D.
pub type Poly6 = SmoothingKernel<Poly6Profile>;

impl Profile for Poly6Profile {
    const NAME: &'static str = "poly6";

    fn sigma(dim: Dimension) -> f64 {
        match dim {
            Dimension::Two => 4.0 / PI,
            Dimension::Three => 315.0 / (64.0 * PI),
        }
    }

    #[inline]
    fn f<R: Real>(q: R) -> R {
        Self::f_q2(q * q)
    }

    #[inline]
    fn f_q2<R: Real>(q2: R) -> R {
        let a = R::splat(1.0) - q2;
        a * a * a
    }

    #[inline]
    fn df<R: Real>(q: R) -> R {
        q * Self::df_over_q(q)
    }

    #[inline]
    fn d2f<R: Real>(q: R) -> R {
        let q2 = q * q;
        let one = R::splat(1.0);
        R::splat(-6.0) * (one - q2) * (one - R::splat(5.0) * q2)
    }

    #[inline]
    fn df_over_q<R: Real>(q: R) -> R {
        let a = R::splat(1.0) - q * q;
        R::splat(-6.0) * a * a
    }
}

/// Müller 2003 spiky profile, `(1 − q)³`: its gradient does not vanish at
/// the centre, so pressure keeps particles apart.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct SpikyProfile;

/// Müller 2003 spiky kernel: `W = 15/(π h⁶) (h − r)³` in 3-D, gradient
/// `−45/(π h⁶) (h − r)² r̂`.
pub type Spiky = SmoothingKernel<SpikyProfile>;

impl Profile for SpikyProfile {
    const NAME: &'static str = "spiky";

    fn sigma(dim: Dimension) -> f64 {
        match dim {
            Dimension::Two => 10.0 / PI,
            Dimension::Three => 15.0 / PI,
        }
    }

    #[inline]
    fn f<R: Real>(q: R) -> R {
        let a = R::splat(1.0) - q;
        a * a * a
    }

    #[inline]
    fn df<R: Real>(q: R) -> R {
        let a = R::splat(1.0) - q;
        R::splat(-3.0) * a * a
    }

    const DF_FACTOR: f32 = -3.0;

    #[inline(always)]
    fn df_shape<R: Real>(q: R) -> R {
        let a = R::splat(1.0) - q;
        a * a
    }

    #[inline]
    fn d2f<R: Real>(q: R) -> R {
        R::splat(6.0) * (R::splat(1.0) - q)
    }
}

/// Müller 2003 viscosity profile, `−q³/2 + q² + 1/(2q) − 1`: its 3-D
/// Laplacian is positive everywhere, so viscosity only ever damps.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ViscosityProfile;

/// Müller 2003 viscosity kernel: `W = 15/(2π h³) (−r³/(2h³) + r²/h² + h/(2r) − 1)`
/// in 3-D, Laplacian `45/(π h⁶) (h − r)`. Infinite at `r = 0`; use its
/// Laplacian, as the paper does.
pub type Viscosity = SmoothingKernel<ViscosityProfile>;

impl Profile for ViscosityProfile {
    const NAME: &'static str = "viscosity";

    fn sigma(dim: Dimension) -> f64 {
        match dim {
            Dimension::Two => 10.0 / (3.0 * PI),
            Dimension::Three => 15.0 / (2.0 * PI),
        }
    }

    #[inline]
    fn f<R: Real>(q: R) -> R {
        let q2 = q * q;
        let half = R::splat(0.5);
        -half * q2 * q + q2 + half / q - R::splat(1.0)
    }

    #[inline]
    fn df<R: Real>(q: R) -> R {
        R::splat(-1.5) * q * q + R::splat(2.0) * q - R::splat(0.5) / (q * q)
    }

    #[inline]
    fn d2f<R: Real>(q: R) -> R {
        R::splat(-3.0) * q + R::splat(2.0) + R::splat(1.0) / (q * q * q)
    }

    #[inline]
    fn laplacian<R: Real>(q: R, dim: Dimension) -> R {
        match dim {
            // The 1/q³ terms of f'' and 2f'/q cancel exactly; the closed form
            // avoids the cancellation (and the infinity at q = 0).
            Dimension::Three => R::splat(6.0) * (R::splat(1.0) - q),
            Dimension::Two => R::splat(-4.5) * q + R::splat(4.0) + R::splat(0.5) / (q * q * q),
        }
    }
}

/// Cubic B-spline profile (Monaghan 1992), rescaled so that its support is
/// `h` rather than twice the smoothing length.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct CubicSplineProfile;

/// Cubic spline kernel: `W = 8/(π h³) {6(q³ − q²) + 1 for q ≤ ½; 2(1 − q)³ for q ≤ 1}`
/// in 3-D, `q = r/h`.
pub type CubicSpline = SmoothingKernel<CubicSplineProfile>;

impl Profile for CubicSplineProfile {
    const NAME: &'static str = "cubic-spline";

    fn sigma(dim: Dimension) -> f64 {
        match dim {
            Dimension::Two => 40.0 / (7.0 * PI),
            Dimension::Three => 8.0 / PI,
        }
    }

    #[inline]
    fn f<R: Real>(q: R) -> R {
        let a = R::splat(1.0) - q;
        R::select(
            q.le(R::splat(0.5)),
            R::splat(6.0) * (q * q * q - q * q) + R::splat(1.0),
            R::splat(2.0) * a * a * a,
        )
    }

    #[inline]
    fn df<R: Real>(q: R) -> R {
        let a = R::splat(1.0) - q;
        R::select(
            q.le(R::splat(0.5)),
            q * Self::df_over_q(q),
            R::splat(-6.0) * a * a,
        )
    }

    #[inline]
    fn d2f<R: Real>(q: R) -> R {
        R::select(
            q.le(R::splat(0.5)),
            R::splat(36.0) * q - R::splat(12.0),
            R::splat(12.0) * (R::splat(1.0) - q),
        )
    }

    #[inline]
    fn df_over_q<R: Real>(q: R) -> R {
        let a = R::splat(1.0) - q;
        R::select(
            q.le(R::splat(0.5)),
            R::splat(18.0) * q - R::splat(12.0),
            R::splat(-6.0) * a * a / q,
        )
    }
}

/// Wendland C2 profile, `(1 − q)⁴ (1 + 4q)`: positive-definite, so it
/// resists the pairing instability of the spline kernels.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct WendlandC2Profile;

/// Wendland C2 kernel: `W = 21/(2π h³) (1 − q)⁴ (1 + 4q)` in 3-D, `q = r/h`.
pub type WendlandC2 = SmoothingKernel<WendlandC2Profile>;

impl Profile for WendlandC2Profile {
    const NAME: &'static str = "wendland-c2";

    fn sigma(dim: Dimension) -> f64 {
        match dim {
            Dimension::Two => 7.0 / PI,
            Dimension::Three => 21.0 / (2.0 * PI),
        }
    }

    #[inline]
    fn f<R: Real>(q: R) -> R {
        let a = R::splat(1.0) - q;
        let a2 = a * a;
        a2 * a2 * (R::splat(1.0) + R::splat(4.0) * q)
    }

    #[inline]
    fn df<R: Real>(q: R) -> R {
        q * Self::df_over_q(q)
    }

    #[inline]
    fn d2f<R: Real>(q: R) -> R {
        let a = R::splat(1.0) - q;
        R::splat(20.0) * a * a * (R::splat(4.0) * q - R::splat(1.0))
    }

    #[inline]
    fn df_over_q<R: Real>(q: R) -> R {
        let a = R::splat(1.0) - q;
        R::splat(-20.0) * a * a * a
    }
}
