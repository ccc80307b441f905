//! Kernel properties against independent truth: numerical quadrature for
//! normalisation, central finite differences for the gradient and
//! Laplacian, and the closed forms printed in Müller et al. 2003.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::f64::consts::PI;

use approx::assert_relative_eq;
use eddy_kernels::{
    CubicSpline, Dimension, KernelError, Poly6, Profile, Real, SmoothingKernel, Spiky, Viscosity,
    WendlandC2,
};
use glam::{Vec2, Vec3};
use proptest::prelude::*;

/// Composite 5-point Gauss–Legendre quadrature of `g` over `[a, b]` in f64.
/// 400 panels put a panel boundary on the cubic spline's knot at `h/2`, so
/// each panel integrates a polynomial piece exactly.
fn integrate(a: f64, b: f64, g: impl Fn(f64) -> f64) -> f64 {
    const NODES: [f64; 5] = [
        -0.906_179_845_938_664,
        -0.538_469_310_105_683,
        0.0,
        0.538_469_310_105_683,
        0.906_179_845_938_664,
    ];
    const WEIGHTS: [f64; 5] = [
        0.236_926_885_056_189,
        0.478_628_670_499_366,
        0.568_888_888_888_889,
        0.478_628_670_499_366,
        0.236_926_885_056_189,
    ];
    let panels = 400;
    let width = (b - a) / panels as f64;
    (0..panels)
        .map(|p| {
            let mid = a + (p as f64 + 0.5) * width;
            NODES
                .iter()
                .zip(WEIGHTS)
                .map(|(x, w)| w * g(mid + 0.5 * width * x))
                .sum::<f64>()
                * 0.5
                * width
        })
        .sum()
}

/// `∫ W dV` (3-D) or `∫ W dA` (2-D) over the support, as a radial integral.
fn volume_integral<P: Profile>(k: &SmoothingKernel<P>) -> f64 {
    let h = f64::from(k.support());
    integrate(0.0, h, |r| {
        let w = f64::from(k.value(r as f32));
        match k.dimension() {
            Dimension::Three => 4.0 * PI * r * r * w,
            Dimension::Two => 2.0 * PI * r * w,
        }
    })
}

fn check_normalised<P: Profile>(h: f32) {
    for dim in [Dimension::Two, Dimension::Three] {
        let k = SmoothingKernel::<P>::with_dimension(h, dim).expect("valid h");
        let integral = volume_integral(&k);
        assert!(
            (integral - 1.0).abs() < 1e-5,
            "{} {:?} h={h}: ∫W = {integral}",
            P::NAME,
            dim
        );
    }
}

/// A direction from three proptest numbers, normalised (never zero).
fn direction(a: f32, b: f32, c: f32) -> Vec3 {
    let v = Vec3::new(a, b, c);
    if v.length_squared() < 1e-6 {
        Vec3::X
    } else {
        v.normalize()
    }
}

/// Central difference of `f` along axis `axis`, divided by the step that
/// the f32 inputs really had.
fn central_difference<T>(f: impl Fn(Vec3) -> T, at: Vec3, axis: usize, step: f32) -> (T, T, f64) {
    let mut hi = at;
    let mut lo = at;
    hi[axis] += step;
    lo[axis] -= step;
    let real_step = f64::from(hi[axis]) - f64::from(lo[axis]);
    (f(hi), f(lo), real_step)
}

fn check_gradient_3d<P: Profile>(h: f32, q: f32, dir: Vec3) {
    let k = SmoothingKernel::<P>::new(h).expect("valid h");
    let r = dir * (q * h);
    let g = k.gradient(r);
    let scale = P::sigma(Dimension::Three) / f64::from(h).powi(4);
    for axis in 0..3 {
        let (hi, lo, step) = central_difference(|x| k.value(x.length()), r, axis, 1e-3 * h);
        let fd = (f64::from(hi) - f64::from(lo)) / step;
        let got = f64::from(g[axis]);
        let tol = 2e-3 * got.abs() + 2e-4 * scale;
        assert!(
            (fd - got).abs() <= tol,
            "{} grad[{axis}] at q={q}: analytic {got}, finite difference {fd}",
            P::NAME
        );
    }
    // The radial derivative is the gradient's magnitude along r̂.
    let along = f64::from(g.dot(dir));
    let dwdr = f64::from(k.derivative(q * h));
    assert!((along - dwdr).abs() <= 1e-4 * dwdr.abs() + 1e-6 * scale);
}

/// Whether `q` is within a finite-difference stencil of a point where the
/// profile's third derivative jumps (the cubic spline's knot at q = 1/2):
/// a central difference of the gradient there measures the jump, not the
/// Laplacian.
fn near_knot<P: Profile>(q: f32) -> bool {
    P::NAME == "cubic-spline" && (q - 0.5).abs() < 0.02
}

fn check_laplacian_3d<P: Profile>(h: f32, q: f32, dir: Vec3) {
    if near_knot::<P>(q) {
        return;
    }
    let k = SmoothingKernel::<P>::new(h).expect("valid h");
    let r = dir * (q * h);
    let lap = f64::from(k.laplacian(q * h));
    let mut divergence = 0.0;
    for axis in 0..3 {
        let (hi, lo, step) = central_difference(|x| k.gradient(x)[axis], r, axis, 1e-3 * h);
        divergence += (f64::from(hi) - f64::from(lo)) / step;
    }
    let scale = P::sigma(Dimension::Three) / f64::from(h).powi(5);
    let tol = 3e-3 * lap.abs() + 3e-3 * scale;
    assert!(
        (divergence - lap).abs() <= tol,
        "{} laplacian at q={q}: analytic {lap}, divergence of gradient {divergence}",
        P::NAME
    );
}

fn check_2d<P: Profile>(h: f32, q: f32, angle: f32) {
    let k = SmoothingKernel::<P>::new_2d(h).expect("valid h");
    let dir = Vec2::new(angle.cos(), angle.sin());
    let r = dir * (q * h);
    let g = k.gradient_2d(r);
    let step = 1e-3 * h;
    let grad_scale = P::sigma(Dimension::Two) / f64::from(h).powi(3);
    let lap_scale = grad_scale / f64::from(h);
    let mut divergence = 0.0;
    for axis in 0..2 {
        let mut hi = r;
        let mut lo = r;
        hi[axis] += step;
        lo[axis] -= step;
        let real = f64::from(hi[axis]) - f64::from(lo[axis]);
        let fd = (f64::from(k.value(hi.length())) - f64::from(k.value(lo.length()))) / real;
        let got = f64::from(g[axis]);
        assert!(
            (fd - got).abs() <= 2e-3 * got.abs() + 2e-4 * grad_scale,
            "{} 2-D grad[{axis}] at q={q}: {got} vs {fd}",
            P::NAME
        );
        divergence +=
            (f64::from(k.gradient_2d(hi)[axis]) - f64::from(k.gradient_2d(lo)[axis])) / real;
    }
    let lap = f64::from(k.laplacian(q * h));
    assert!(
        near_knot::<P>(q) || (divergence - lap).abs() <= 3e-3 * lap.abs() + 3e-3 * lap_scale,
        "{} 2-D laplacian at q={q}: {lap} vs {divergence}",
        P::NAME
    );
}

fn check_support_and_evenness<P: Profile>(h: f32, q: f32, dir: Vec3) {
    for dim in [Dimension::Two, Dimension::Three] {
        let k = SmoothingKernel::<P>::with_dimension(h, dim).expect("valid h");
        // Compact support: zero at and beyond h.
        let outside = h * (1.0 + q);
        assert_eq!(k.value(outside), 0.0);
        assert_eq!(k.value(h), 0.0);
        assert_eq!(k.value_r2(h * h), 0.0);
        assert_eq!(k.gradient(dir * outside), Vec3::ZERO);
        assert_eq!(k.laplacian(outside), 0.0);
        assert_eq!(k.derivative(outside), 0.0);
        // Inside: non-negative, and even (the gradient is odd).
        let r = dir * (q * h);
        assert!(k.value(r.length()) >= 0.0);
        assert_eq!(k.value(r.length()), k.value((-r).length()));
        assert_eq!(k.gradient(-r), -k.gradient(r));
        // value from r² agrees with value from r.
        let (a, b) = (k.value(q * h), k.value_r2((q * h) * (q * h)));
        assert!((a - b).abs() <= 1e-5 * a.abs().max(1e-30) + 1e-5 * k.value(0.5 * h));
    }
}

macro_rules! kernel_properties {
    ($module:ident, $profile:ty, $qmin:expr) => {
        mod $module {
            use super::*;

            proptest! {
                #![proptest_config(ProptestConfig::with_cases(48))]

                #[test]
                fn normalised(h in 1e-3f32..1e2) {
                    check_normalised::<$profile>(h);
                }

                #[test]
                fn gradient_is_finite_difference_of_value(
                    h in 1e-2f32..1e1, q in 0.1f32..0.9,
                    a in -1f32..1.0, b in -1f32..1.0, c in -1f32..1.0,
                ) {
                    check_gradient_3d::<$profile>(h, q, direction(a, b, c));
                }

                #[test]
                fn laplacian_is_divergence_of_gradient(
                    h in 1e-2f32..1e1, q in $qmin..0.9f32,
                    a in -1f32..1.0, b in -1f32..1.0, c in -1f32..1.0,
                ) {
                    check_laplacian_3d::<$profile>(h, q, direction(a, b, c));
                }

                #[test]
                fn two_dimensional_derivatives(h in 1e-2f32..1e1, q in $qmin..0.9f32, angle in 0f32..std::f32::consts::TAU) {
                    check_2d::<$profile>(h, q, angle);
                }

                #[test]
                fn compact_support_and_evenness(
                    h in 1e-3f32..1e2, q in 0.01f32..0.99,
                    a in -1f32..1.0, b in -1f32..1.0, c in -1f32..1.0,
                ) {
                    check_support_and_evenness::<$profile>(h, q, direction(a, b, c));
                }
            }
        }
    };
}

// The last argument is the smallest q the finite-difference Laplacian is
// checked at: the viscosity kernel's gradient grows like 1/q², so near the
// centre an f32 central difference of it measures round-off, not the kernel.
kernel_properties!(poly6, eddy_kernels::Poly6Profile, 0.1f32);
kernel_properties!(spiky, eddy_kernels::SpikyProfile, 0.1f32);
kernel_properties!(viscosity, eddy_kernels::ViscosityProfile, 0.35f32);
kernel_properties!(cubic_spline, eddy_kernels::CubicSplineProfile, 0.1f32);
kernel_properties!(wendland_c2, eddy_kernels::WendlandC2Profile, 0.1f32);

proptest! {
    /// The closed forms of Müller et al. 2003 (DESIGN.md, "kernel constants"),
    /// evaluated independently in f64.
    #[test]
    fn muller_closed_forms(h in 1e-2f32..1e1, q in 0.02f32..0.98) {
        let (hd, r) = (f64::from(h), f64::from(q * h));
        let r32 = q * h;
        let poly6 = Poly6::new(h).expect("valid h");
        let expected = 315.0 / (64.0 * PI * hd.powi(9)) * (hd * hd - r * r).powi(3);
        assert_relative_eq!(f64::from(poly6.value(r32)), expected, max_relative = 1e-4);
        let lap = -945.0 / (32.0 * PI * hd.powi(9)) * (hd * hd - r * r) * (3.0 * hd * hd - 7.0 * r * r);
        let scale = 945.0 / (32.0 * PI * hd.powi(5));
        prop_assert!((f64::from(poly6.laplacian(r32)) - lap).abs() <= 1e-4 * lap.abs() + 1e-5 * scale);

        let spiky = Spiky::new(h).expect("valid h");
        let g = spiky.gradient(Vec3::new(0.0, r32, 0.0));
        let expected = -45.0 / (PI * hd.powi(6)) * (hd - r).powi(2);
        assert_relative_eq!(f64::from(g.y), expected, max_relative = 1e-4);
        prop_assert_eq!(g.x, 0.0);

        let visc = Viscosity::new(h).expect("valid h");
        let expected = 45.0 / (PI * hd.powi(6)) * (hd - r);
        assert_relative_eq!(f64::from(visc.laplacian(r32)), expected, max_relative = 1e-4);
        prop_assert!(visc.laplacian(r32) > 0.0);
    }
}

#[test]
fn centre_values_and_singularities() {
    let h = 0.5;
    assert_eq!(Poly6::new(h).unwrap().gradient(Vec3::ZERO), Vec3::ZERO);
    assert_eq!(Spiky::new(h).unwrap().gradient(Vec3::ZERO), Vec3::ZERO);
    assert!(Viscosity::new(h).unwrap().value(0.0).is_infinite());
    assert!(Spiky::new(h).unwrap().laplacian(0.0) == f32::NEG_INFINITY);
    // Smooth kernels have a finite Laplacian at the centre (L'Hôpital).
    let poly6 = Poly6::new(h).unwrap();
    let centre = poly6.laplacian(0.0);
    let near = poly6.laplacian(1e-4 * h);
    assert_relative_eq!(centre, near, max_relative = 1e-4);
    for lap in [
        CubicSpline::new(h).unwrap().laplacian(0.0),
        WendlandC2::new(h).unwrap().laplacian(0.0),
    ] {
        assert!(lap.is_finite() && lap < 0.0);
    }
}

#[test]
fn cubic_spline_is_continuous_at_its_knot() {
    let k = CubicSpline::new(1.0).unwrap();
    let (below, above) = (k.value(0.5 - 1e-6), k.value(0.5 + 1e-6));
    assert_relative_eq!(below, above, max_relative = 1e-4);
    let (below, above) = (k.derivative(0.5 - 1e-6), k.derivative(0.5 + 1e-6));
    assert_relative_eq!(below, above, max_relative = 1e-4);
}

#[test]
fn bad_support_is_an_error() {
    for h in [0.0, -1.0, f32::NAN, f32::INFINITY, f32::NEG_INFINITY] {
        assert!(matches!(
            Poly6::new(h),
            Err(KernelError::InvalidSupport { .. })
        ));
        assert!(matches!(
            Spiky::new(h),
            Err(KernelError::InvalidSupport { .. })
        ));
        assert!(matches!(
            WendlandC2::new_2d(h),
            Err(KernelError::InvalidSupport { .. })
        ));
    }
    for h in [1e-30, 1e30] {
        let err = Poly6::new(h).unwrap_err();
        assert!(matches!(
            err,
            KernelError::SupportOutOfRange {
                kernel: "poly6",
                ..
            }
        ));
        assert!(err.to_string().contains("rescale"));
    }
}

/// Every lane of a SIMD evaluation (`V`, `N` lanes) has the bits of the
/// `f32` evaluation, for every profile and every method with a lane form.
fn lanes_match_scalar<P: Profile, V: Real + From<[f32; N]> + Into<[f32; N]>, const N: usize>(
    h: f32,
    fractions: [f32; N],
) {
    let k = SmoothingKernel::<P>::new(h).unwrap();
    let r2 = fractions.map(|f| f * h * h);
    let r = r2.map(f32::sqrt);
    let value: [f32; N] = k.value_r2_inside(V::from(r2)).into();
    let gradient: [f32; N] = k.gradient_factor_inside(V::from(r2)).into();
    let laplacian: [f32; N] = k.laplacian_inside(V::from(r)).into();
    let fused: [f32; N] = V::from(r2)
        .fused_mul_add(V::from(r), V::from(fractions))
        .into();
    for l in 0..N {
        assert_eq!(
            fused[l].to_bits(),
            r2[l].mul_add(r[l], fractions[l]).to_bits()
        );
        if r2[l] < h * h {
            assert_eq!(
                value[l].to_bits(),
                k.value_r2(r2[l]).to_bits(),
                "{}",
                P::NAME
            );
            assert_eq!(
                laplacian[l].to_bits(),
                k.laplacian(r[l]).to_bits(),
                "{}",
                P::NAME
            );
            if r2[l] > 0.0 {
                let scalar = k.gradient_factor(r2[l]);
                assert_eq!(gradient[l].to_bits(), scalar.to_bits(), "{}", P::NAME);
            }
        }
    }
}

/// `fused_mul_add` rounds once, in every lane and at every width:
/// `(1 + 2⁻¹²)² − (1 + 2⁻¹¹)` is 2⁻²⁴ fused, 0 with the product rounded.
#[test]
fn fused_mul_add_rounds_once() {
    use eddy_kernels::{f32x4, f32x8, f32x16};
    let a = 1.0 + 2f32.powi(-12);
    let c = -(1.0 + 2f32.powi(-11));
    assert_eq!(a * a + c, 0.0);
    let exact = 2f32.powi(-24);
    assert_eq!(a.fused_mul_add(a, c), exact);
    assert!(
        f32x4::splat(a)
            .fused_mul_add(f32x4::splat(a), f32x4::splat(c))
            .to_array()
            == [exact; 4]
    );
    assert!(
        f32x8::splat(a)
            .fused_mul_add(f32x8::splat(a), f32x8::splat(c))
            .to_array()
            == [exact; 8]
    );
    assert!(
        f32x16::splat(a)
            .fused_mul_add(f32x16::splat(a), f32x16::splat(c))
            .to_array()
            == [exact; 16]
    );
}

/// [`lanes_match_scalar`] for every profile, at 4, 8 and 16 lanes.
fn all_widths_match_scalar(h: f32, fractions: [f32; 16]) {
    use eddy_kernels::{f32x4, f32x8, f32x16};
    fn each<V: Real + From<[f32; N]> + Into<[f32; N]>, const N: usize>(h: f32, f: [f32; N]) {
        lanes_match_scalar::<eddy_kernels::Poly6Profile, V, N>(h, f);
        lanes_match_scalar::<eddy_kernels::SpikyProfile, V, N>(h, f);
        lanes_match_scalar::<eddy_kernels::ViscosityProfile, V, N>(h, f);
        lanes_match_scalar::<eddy_kernels::CubicSplineProfile, V, N>(h, f);
        lanes_match_scalar::<eddy_kernels::WendlandC2Profile, V, N>(h, f);
    }
    each::<f32x4, 4>(h, std::array::from_fn(|l| fractions[l]));
    each::<f32x8, 8>(h, std::array::from_fn(|l| fractions[l + 4]));
    each::<f32x16, 16>(h, fractions);
}

/// The gradient factor as a shape fraction times its constant is the
/// factor, to round-off; the denominator is `q = r/h`.
fn fraction_is_the_factor<P: Profile>(h: f32, fraction: f32) {
    let k = SmoothingKernel::<P>::new(h).unwrap();
    let r2 = fraction * h * h;
    let factor = k.gradient_factor(r2);
    let (shape, q) = k.gradient_shape_fraction_inside(r2);
    assert_relative_eq!(q, (r2 / (h * h)).sqrt(), max_relative = 2e-6);
    assert_relative_eq!(
        k.gradient_constant() * shape / q,
        factor,
        max_relative = 4e-6
    );
}

proptest! {
    #[test]
    fn gradient_fraction_is_the_gradient_factor(h in 0.01f32..2.0, fraction in 1e-4f32..1.0) {
        fraction_is_the_factor::<eddy_kernels::Poly6Profile>(h, fraction);
        fraction_is_the_factor::<eddy_kernels::SpikyProfile>(h, fraction);
        fraction_is_the_factor::<eddy_kernels::ViscosityProfile>(h, fraction);
        fraction_is_the_factor::<eddy_kernels::CubicSplineProfile>(h, fraction);
        fraction_is_the_factor::<eddy_kernels::WendlandC2Profile>(h, fraction);
    }

    #[test]
    fn lanes_give_the_scalar_bits(
        h in 0.01f32..2.0,
        fractions in prop::array::uniform16(0.0f32..1.0),
    ) {
        all_widths_match_scalar(h, fractions);
    }
}
