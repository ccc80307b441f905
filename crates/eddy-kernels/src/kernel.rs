use std::marker::PhantomData;

use glam::{Vec2, Vec3};

use crate::{KernelError, Real};

/// The number of spatial dimensions a kernel is normalised for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Dimension {
    /// Planar (2-D) SPH: `∫ W dA = 1`.
    Two,
    /// Volumetric (3-D) SPH: `∫ W dV = 1`. The default.
    #[default]
    Three,
}

impl Dimension {
    /// The number of dimensions, as a number.
    pub const fn count(self) -> u32 {
        match self {
            Dimension::Two => 2,
            Dimension::Three => 3,
        }
    }
}

/// The dimensionless radial shape of a kernel on unit support.
///
/// A profile is `f(q)` for `0 ≤ q ≤ 1`, with its first and second
/// derivatives, plus the constant `σ_d` that normalises `σ_d f(|x|)` to unit
/// integral over the unit ball in `d` dimensions. [`SmoothingKernel`] scales
/// it to a support radius `h`. Implement this trait to add a kernel; every
/// method except the defaults must be exact closed forms, since the tests
/// check them against quadrature and finite differences.
pub trait Profile: Copy + Send + Sync + 'static {
    /// A short human-readable name, e.g. `"poly6"`.
    const NAME: &'static str;

    /// The normalisation constant `σ_d`.
    fn sigma(dim: Dimension) -> f64;

    /// `f(q)` for `0 ≤ q < 1`.
    fn f<R: Real>(q: R) -> R;

    /// `f(q)` from `q²`, for kernels that avoid a square root
    /// (poly6 is evaluated this way in density sums).
    #[inline(always)]
    fn f_q2<R: Real>(q2: R) -> R {
        Self::f(q2.sqrt())
    }

    /// `df/dq` for `0 ≤ q < 1`.
    fn df<R: Real>(q: R) -> R;

    /// `d²f/dq²` for `0 ≤ q < 1`.
    fn d2f<R: Real>(q: R) -> R;

    /// The constant factor of `df/dq` that [`df_shape`](Self::df_shape)
    /// leaves out: `f' = DF_FACTOR · df_shape` (1 unless a profile's
    /// derivative is a constant times a simpler shape).
    const DF_FACTOR: f32 = 1.0;

    /// `df/dq` without its constant factor [`DF_FACTOR`](Self::DF_FACTOR),
    /// for a caller that folds the constant into factors of its own.
    #[inline(always)]
    fn df_shape<R: Real>(q: R) -> R {
        Self::df(q)
    }

    /// `(df/dq) / q`, which the gradient needs. Zero at `q = 0` by
    /// convention (the gradient vanishes there); profiles with a closed form
    /// that avoids the division override it.
    #[inline(always)]
    fn df_over_q<R: Real>(q: R) -> R {
        let zero = R::splat(0.0);
        R::select(q.gt(zero), Self::df(q) / q, zero)
    }

    /// The radial Laplacian shape `f'' + (d − 1) f'/q`. Profiles whose terms
    /// cancel analytically override it with the closed form.
    #[inline(always)]
    fn laplacian<R: Real>(q: R, dim: Dimension) -> R {
        let lateral = (dim.count() - 1) as f32;
        let slope = Self::df(0.0f32);
        let at_centre = if slope == 0.0 {
            // L'Hôpital: f'(q)/q → f''(0) as q → 0.
            Self::d2f(0.0f32)
        } else {
            // f'(0) ≠ 0: the Laplacian really is singular at the centre.
            slope * f32::INFINITY
        };
        let zero = R::splat(0.0);
        let over_q = R::select(q.gt(zero), Self::df_over_q(q), R::splat(at_centre));
        Self::d2f(q) + R::splat(lateral) * over_q
    }
}

/// A kernel's precomputed `f32` constants (see [`SmoothingKernel::scales`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KernelScales {
    /// `h²`.
    pub h2: f32,
    /// `1 / h`.
    pub inv_h: f32,
    /// `1 / h²`.
    pub inv_h2: f32,
    /// `σ / h^d`: scales the profile `f` to `W`.
    pub value: f32,
    /// `σ / h^(d+2)`: scales `f'/q` to `(dW/dr)/r`, and the profile
    /// Laplacian to `∇²W`.
    pub curvature: f32,
    /// `σ / h^(d+1)`: scales `f'` to `dW/dr`.
    pub derivative: f32,
}

/// A smoothing kernel: a [`Profile`] scaled to support radius `h` in a
/// [`Dimension`], with its constants precomputed.
///
/// Use the aliases ([`Poly6`](crate::Poly6), [`Spiky`](crate::Spiky), ...)
/// rather than naming this type directly.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SmoothingKernel<P: Profile> {
    h: f32,
    h2: f32,
    inv_h: f32,
    inv_h2: f32,
    dim: Dimension,
    /// `σ / h^d`: scales `f` to `W`.
    value_scale: f32,
    /// `σ / h^(d+2)`: scales `f'/q` to `(dW/dr)/r` (so `∇W = r` times
    /// that), and the profile Laplacian to `∇²W`.
    curvature_scale: f32,
    /// `σ / h^(d+1)`: scales `f'` to `dW/dr`.
    derivative_scale: f32,
    profile: PhantomData<P>,
}

impl<P: Profile> SmoothingKernel<P> {
    /// A 3-D kernel with support radius `h`.
    ///
    /// # Errors
    /// [`KernelError::InvalidSupport`] if `h` is not finite and positive,
    /// [`KernelError::SupportOutOfRange`] if the constants do not fit `f32`.
    pub fn new(h: f32) -> Result<Self, KernelError> {
        Self::with_dimension(h, Dimension::Three)
    }

    /// A 2-D kernel with support radius `h` (see [`new`](Self::new)).
    ///
    /// # Errors
    /// As [`new`](Self::new).
    pub fn new_2d(h: f32) -> Result<Self, KernelError> {
        Self::with_dimension(h, Dimension::Two)
    }

    /// A kernel with support radius `h` normalised in `dim` dimensions.
    ///
    /// # Errors
    /// As [`new`](Self::new).
    pub fn with_dimension(h: f32, dim: Dimension) -> Result<Self, KernelError> {
        if !(h.is_finite() && h > 0.0) {
            return Err(KernelError::InvalidSupport { h });
        }
        let hd = f64::from(h);
        let sigma = P::sigma(dim);
        let d = dim.count() as i32;
        let scale = |power: i32| sigma / hd.powi(power);
        let constants = [
            scale(d),
            scale(d + 2),
            scale(d + 1),
            1.0 / hd,
            1.0 / (hd * hd),
            hd * hd,
        ];
        let fits = |c: f64| {
            let c32 = c as f32;
            c32.is_finite() && c32.is_normal()
        };
        if !constants.iter().all(|&c| fits(c)) {
            return Err(KernelError::SupportOutOfRange { h, kernel: P::NAME });
        }
        Ok(Self {
            h,
            h2: constants[5] as f32,
            inv_h: constants[3] as f32,
            inv_h2: constants[4] as f32,
            dim,
            value_scale: constants[0] as f32,
            curvature_scale: constants[1] as f32,
            derivative_scale: constants[2] as f32,
            profile: PhantomData,
        })
    }

    /// The `f32` constants the kernel evaluates with, for code that must
    /// compute the same values elsewhere (a GPU shader).
    pub fn scales(&self) -> KernelScales {
        KernelScales {
            h2: self.h2,
            inv_h: self.inv_h,
            inv_h2: self.inv_h2,
            value: self.value_scale,
            curvature: self.curvature_scale,
            derivative: self.derivative_scale,
        }
    }

    /// The kernel's name, e.g. `"poly6"`.
    pub fn name(&self) -> &'static str {
        P::NAME
    }

    /// The support radius `h`: the kernel is zero for `r ≥ h`.
    pub fn support(&self) -> f32 {
        self.h
    }

    /// The dimension this kernel is normalised in.
    pub fn dimension(&self) -> Dimension {
        self.dim
    }

    /// `W(r)` for a distance `r ≥ 0`.
    #[inline]
    pub fn value(&self, r: f32) -> f32 {
        if r < self.h {
            self.value_scale * P::f(r * self.inv_h)
        } else {
            0.0
        }
    }

    /// `W(r)` from the squared distance `r²`: no square root for kernels
    /// whose profile is a polynomial in `q²` (poly6).
    #[inline]
    pub fn value_r2(&self, r2: f32) -> f32 {
        if r2 < self.h2 {
            self.value_r2_inside(r2)
        } else {
            0.0
        }
    }

    /// [`value_r2`](Self::value_r2) for `r² < h²`, lane by lane: outside
    /// the support the result is meaningless and the caller masks it.
    #[inline(always)]
    pub fn value_r2_inside<R: Real>(&self, r2: R) -> R {
        R::splat(self.value_scale) * P::f_q2(r2 * R::splat(self.inv_h2))
    }

    /// `dW/dr` at distance `r ≥ 0`.
    #[inline]
    pub fn derivative(&self, r: f32) -> f32 {
        if r < self.h {
            self.derivative_scale * P::df(r * self.inv_h)
        } else {
            0.0
        }
    }

    /// `∇W(r)` with respect to `r`, for the offset `r = x_i − x_j`.
    /// Zero at `r = 0` and for `|r| ≥ h`.
    #[inline]
    pub fn gradient(&self, r: Vec3) -> Vec3 {
        r * self.gradient_factor(r.length_squared())
    }

    /// The 2-D gradient, for planar simulations (see [`gradient`](Self::gradient)).
    #[inline]
    pub fn gradient_2d(&self, r: Vec2) -> Vec2 {
        r * self.gradient_factor(r.length_squared())
    }

    /// `(dW/dr) / r`: multiply an offset by it to get the gradient. Useful
    /// when the caller already has `r²` from a neighbour query.
    #[inline]
    pub fn gradient_factor(&self, r2: f32) -> f32 {
        if r2 < self.h2 && r2 > 0.0 {
            self.gradient_factor_inside(r2)
        } else {
            0.0
        }
    }

    /// [`gradient_factor`](Self::gradient_factor) for `0 < r² < h²`, lane
    /// by lane: elsewhere the result is meaningless and the caller masks it.
    #[inline(always)]
    pub fn gradient_factor_inside<R: Real>(&self, r2: R) -> R {
        R::splat(self.curvature_scale) * P::df_over_q((r2 * R::splat(self.inv_h2)).sqrt())
    }

    /// [`gradient_factor_inside`](Self::gradient_factor_inside) as a
    /// fraction with its constant apart: `(s, q)` with `q = r/h` and the
    /// factor [`gradient_constant`](Self::gradient_constant)` · s / q`, `s
    /// = f'(q) /` [`DF_FACTOR`](Profile::DF_FACTOR). A caller that divides
    /// and multiplies by per-particle factors anyway folds the division
    /// and the constant into them (the Müller pressure force: one division
    /// a pair, and the spiky gradient's `−3 σ/h⁵` no multiplication); the
    /// denominator is zero at `r = 0`, where the caller masks the result.
    #[inline(always)]
    pub fn gradient_shape_fraction_inside<R: Real>(&self, r2: R) -> (R, R) {
        let q = (r2 * R::splat(self.inv_h2)).sqrt();
        (P::df_shape(q), q)
    }

    /// The constant of [`gradient_shape_fraction_inside`](Self::gradient_shape_fraction_inside).
    pub fn gradient_constant(&self) -> f32 {
        self.curvature_scale * P::DF_FACTOR
    }

    /// `∇²W` at distance `r ≥ 0`.
    #[inline]
    pub fn laplacian(&self, r: f32) -> f32 {
        if r < self.h {
            self.laplacian_inside(r)
        } else {
            0.0
        }
    }

    /// [`laplacian`](Self::laplacian) for `r < h`, lane by lane: outside
    /// the support the result is meaningless and the caller masks it.
    #[inline(always)]
    pub fn laplacian_inside<R: Real>(&self, r: R) -> R {
        R::splat(self.curvature_scale) * P::laplacian(r * R::splat(self.inv_h), self.dim)
    }
}
