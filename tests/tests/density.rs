//! Kernels and neighbour structures together: SPH density summation
//! `ρ_i = Σ_j m W_poly6(|x_i − x_j|)` through every structure against an
//! independent f64 sum over the lattice, and the SPH partition of unity
//! `Σ_j V W(x − x_j) → 1` in the interior of a lattice as h/dx grows.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use eddy_kernels::Poly6;
use eddy_spatial::{AnyStructure, NeighbourSearch, StructureKind, samples};
use glam::{DVec3, Vec3};
use proptest::prelude::*;

/// The density of particle `i` through a structure, self term included.
fn density(s: &AnyStructure, kernel: &Poly6, mass: f32, i: usize) -> f32 {
    let mut rho = mass * kernel.value_r2(0.0);
    s.for_each_neighbour(i, |n| rho += mass * kernel.value_r2(n.r2));
    rho
}

/// The same sum in f64 over every particle, with poly6 written out from
/// Müller's formula: no structure, no `eddy-kernels`.
fn reference_density(points: &[Vec3], mass: f64, h: f64, i: usize) -> f64 {
    let c = 315.0 / (64.0 * std::f64::consts::PI * h.powi(9));
    let xi = points[i].as_dvec3();
    points
        .iter()
        .map(|p| (xi - p.as_dvec3()).length_squared())
        .filter(|&r2| r2 < h * h)
        .map(|r2| mass * c * (h * h - r2).powi(3))
        .sum()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(12))]

    #[test]
    fn every_structure_sums_the_same_density(nx in 2usize..7, ratio in 1.6f32..3.0, jitter in 0.0f32..0.3) {
        let (dx, rho0) = (0.02f32, 1000.0f32);
        let h = ratio * dx;
        let mass = rho0 * dx * dx * dx;
        let kernel = Poly6::new(h).unwrap();
        // A jittered block: no two particles the same distance apart.
        let points: Vec<Vec3> = samples::dam_break_block(nx, dx)
            .into_iter()
            .enumerate()
            .map(|(i, p)| {
                let t = i as f32 * 0.618_034;
                p + Vec3::new(t.sin(), (1.7 * t).cos(), (2.3 * t).sin()) * (jitter * dx)
            })
            .collect();
        for kind in StructureKind::ALL {
            let mut s = AnyStructure::new(kind);
            s.build(&points, h).unwrap();
            if !s.dropped().is_empty() {
                continue; // Buckets overflowing is tested elsewhere.
            }
            for i in 0..points.len() {
                let got = f64::from(density(&s, &kernel, mass, i));
                let want = reference_density(&points, f64::from(mass), f64::from(h), i);
                prop_assert!((got - want).abs() <= 1e-4 * want, "{kind}: particle {i}: {got} vs {want}");
            }
        }
    }
}

/// `Σ_j V_j W(x − x_j)` at the centre of a large lattice, in f64.
fn partition_of_unity(h_over_dx: f64) -> f64 {
    let dx = 1.0;
    let h = h_over_dx * dx;
    let c = 315.0 / (64.0 * std::f64::consts::PI * h.powi(9));
    let reach = h.ceil() as i32 + 1;
    let centre = DVec3::splat(0.5); // a lattice site, at a cell centre
    let mut sum = 0.0;
    for i in -reach..=reach {
        for j in -reach..=reach {
            for k in -reach..=reach {
                let p = DVec3::new(f64::from(i), f64::from(j), f64::from(k)) + centre;
                let r2 = (p - centre).length_squared();
                if r2 < h * h {
                    sum += dx * dx * dx * c * (h * h - r2).powi(3);
                }
            }
        }
    }
    sum
}

#[test]
fn interior_density_converges_to_rest_density() {
    // The SPH interpolant of a constant is the constant only in the limit
    // h/dx → ∞; on a lattice the error falls fast as h/dx grows.
    let errors: Vec<f64> = [2.0, 3.0, 4.0, 6.0]
        .iter()
        .map(|&r| (partition_of_unity(r) - 1.0).abs())
        .collect();
    assert!(errors[0] < 0.05, "h = 2dx: {}", errors[0]);
    assert!(errors[2] < 0.005, "h = 4dx: {}", errors[2]);
    assert!(errors[3] < errors[1], "{errors:?}");

    // The f32 pipeline agrees with the f64 sum at the centre of a block.
    let (dx, h) = (0.02f32, 0.04f32);
    let points = samples::lattice_block([9, 9, 9], dx, Vec3::ZERO);
    let centre = 4 + 9 * (4 + 9 * 4);
    let kernel = Poly6::new(h).unwrap();
    let mut grid = AnyStructure::new(StructureKind::Uniform);
    grid.build(&points, h).unwrap();
    let rho = density(&grid, &kernel, 1000.0 * dx * dx * dx, centre);
    assert!(
        (f64::from(rho) / 1000.0 - partition_of_unity(2.0)).abs() < 1e-5,
        "{rho}"
    );
}
