//! Smoothing kernels for Smoothed Particle Hydrodynamics (SPH): values,
//! gradients and Laplacians, scalar and in SIMD lanes. It knows nothing of
//! particles, neighbours or fluids.
//!
//! Every kernel here is radial and has compact support: it is zero at and
//! beyond the **support radius `h`** (the convention of Müller, Charypar &
//! Gross 2003, where `h` is where the kernel ends, not a "smoothing length"
//! half that size). Each kernel is built once for one `h` and one spatial
//! [`Dimension`]; its normalisation constants are computed then, in `f64`, so
//! that the hot per-pair calls are a handful of `f32` multiplies.
//!
//! | kernel | profile `f(q)`, `q = r/h` | 3-D `σ` | 2-D `σ` | source |
//! |---|---|---|---|---|
//! | [`Poly6`] | `(1 − q²)³` | `315/(64π)` | `4/π` | Müller 2003, eq. 20 |
//! | [`Spiky`] | `(1 − q)³` | `15/π` | `10/π` | Müller 2003, eq. 21 (Desbrun & Gascuel 1996) |
//! | [`Viscosity`] | `−q³/2 + q² + 1/(2q) − 1` | `15/(2π)` | `10/(3π)` | Müller 2003, eq. 22 |
//! | [`CubicSpline`] | `6(q³ − q²) + 1` (q ≤ ½), `2(1 − q)³` (q ≤ 1) | `8/π` | `40/(7π)` | Monaghan 1992, rescaled to support `h` |
//! | [`WendlandC2`] | `(1 − q)⁴ (1 + 4q)` | `21/(2π)` | `7/π` | Wendland 1995; Dehnen & Aly 2012 |
//!
//! The kernel is `W(r) = σ / h^d · f(r/h)` for `r < h` and `0` otherwise, so
//! `∫ W dV = 1` in `d` dimensions. The gradient is `∇W = (dW/dr) r̂` and the
//! Laplacian `∇²W = d²W/dr² + (d − 1)/r · dW/dr`; each profile supplies its
//! derivatives in closed form, and overrides a combination where the general
//! formula would cancel catastrophically (the viscosity Laplacian in 3-D is
//! Müller's `45/(π h⁶) (h − r)`).
//!
//! [`KernelKind`] names the four that a density sum or a pressure gradient
//! can use, for code that lets its user choose at run time.
//!
//! Singular points follow the papers: the viscosity kernel's value is
//! infinite at `r = 0`, and the spiky and viscosity Laplacians are infinite
//! there. Every gradient is defined as zero at `r = 0`, where its direction
//! is undefined and symmetric sums must not pick one.
//!
//! # Example
//!
//! ```
//! use eddy_kernels::{Poly6, Spiky, Viscosity};
//! use glam::Vec3;
//!
//! let h = 0.04;
//! let poly6 = Poly6::new(h)?;
//! let spiky = Spiky::new(h)?;
//! let visc = Viscosity::new(h)?;
//!
//! let r = Vec3::new(0.01, 0.0, 0.0); // x_i − x_j
//! let density_weight = poly6.value_r2(r.length_squared());
//! let pressure_grad = spiky.gradient(r);
//! let visc_weight = visc.laplacian(r.length());
//!
//! assert!(density_weight > 0.0);
//! assert!(pressure_grad.x < 0.0); // dW/dr < 0: ∇W points back towards j
//! assert!((visc_weight - 45.0 / (std::f32::consts::PI * h.powi(6)) * (h - 0.01)).abs()
//!     < 1e-4 * visc_weight);
//! assert_eq!(poly6.value(h), 0.0); // compact support
//! # Ok::<(), eddy_kernels::KernelError>(())
//! ```

mod error;
mod kernel;
mod kind;
mod profiles;
mod real;

pub use error::KernelError;
pub use kernel::{Dimension, KernelScales, Profile, SmoothingKernel};
pub use kind::KernelKind;
pub use profiles::{
    CubicSpline, CubicSplineProfile, Poly6, Poly6Profile, Spiky, SpikyProfile, Viscosity,
    ViscosityProfile, WendlandC2, WendlandC2Profile,
};
pub use real::{Lanes, Real};
/// The SIMD vectors [`Real`] is implemented for (4, 8 and 16 lanes).
pub use wide::{f32x4, f32x8, f32x16};
