//! The continuity density ([`DensityForm::Continuity`]) against what it
//! must be: the summed density plus an offset per particle that makes
//! every particle read rest density at its first step, carried with its
//! particle through every reorder, on every CPU backend.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use eddy_solvers::{
    Backend, DensityForm, FluidParams, Particles, Serial, SerialBackend, Setup, TimeStep,
};
use eddy_spatial::samples;
use glam::Vec3;

/// A 6 × 6 × 6 block in free space moving as a rigid body (no gravity, no
/// walls), re-sorted every 3 steps.
fn moving_block(form: DensityForm) -> (Setup, Particles) {
    let dx = 0.02;
    let mut setup = Setup::new(FluidParams::water(), dx);
    setup.gravity = Vec3::ZERO;
    setup.model.density_form = form;
    setup.sort_every = 3;
    setup.time_step = TimeStep::Fixed(2e-4);
    let x = samples::lattice_block([6, 6, 6], dx, Vec3::ZERO);
    let v = vec![Vec3::new(1.0, -0.5, 0.25); x.len()];
    (setup, Particles::new(x, v))
}

/// Densities by id after `steps` steps.
fn densities_by_id(sim: &mut impl Backend, steps: usize) -> (Vec<f32>, Vec<f32>) {
    for _ in 0..steps {
        sim.step().unwrap();
    }
    let p = sim.read_state().unwrap();
    let mut rho = vec![0.0; p.len()];
    let mut offsets = vec![0.0; p.len()];
    for (k, &id) in p.ids.iter().enumerate() {
        rho[id as usize] = p.densities[k];
        offsets[id as usize] = p.density_offsets[k];
    }
    (rho, offsets)
}

/// A rigid motion changes no distance, so no summed density: under the
/// continuity form every particle, corners and faces included, reads rest
/// density step after step, which holds only if each offset travels with
/// its particle through the reorders. The summed form shows what the
/// offsets make up for: a corner particle lacks about 40 % of its
/// density.
#[test]
fn a_rigidly_moving_block_keeps_every_particle_at_rest_density() {
    let (setup, particles) = moving_block(DensityForm::Continuity);
    let rest = setup.fluid.rest_density;
    let mut serial = SerialBackend::new(setup, particles, Serial).unwrap();
    let (rho, offsets) = densities_by_id(&mut serial, 20);
    for (id, (&r, &o)) in rho.iter().zip(&offsets).enumerate() {
        assert!(
            ((r - rest) / rest).abs() < 1e-4,
            "particle {id}: {r} kg/m³ after 20 steps (offset {o})"
        );
        assert!(o.is_finite(), "particle {id} never anchored");
    }
    // The corner particle (id 0, at the lattice's first site) lacks the
    // most: its offset is most of the rest density.
    let largest = offsets.iter().copied().fold(f32::MIN, f32::max);
    assert!(offsets[0] > 0.999 * largest, "{} of {largest}", offsets[0]);
    assert!(largest > 0.3 * rest, "corner offset {largest}");
    // Interior particles lack nothing (the mass is calibrated on the
    // lattice).
    let interior = 2 * 36 + 2 * 6 + 2; // site (2, 2, 2)
    assert!(
        offsets[interior].abs() < 1e-3 * rest,
        "{}",
        offsets[interior]
    );

    // Summed: the corner and the faces read short.
    let (setup, particles) = moving_block(DensityForm::Summation);
    let mut summed = SerialBackend::new(setup, particles, Serial).unwrap();
    let (rho, offsets) = densities_by_id(&mut summed, 20);
    assert!(rho[0] < 0.7 * rest, "corner {}", rho[0]);
    assert!(
        offsets.iter().all(|&o| o == Particles::UNANCHORED),
        "the summed form sets no offsets"
    );
}

/// Under compression the continuity density rises exactly as the sum
/// does: its increase over the start is the summed density's.
#[test]
fn the_offsets_are_set_once_and_compression_raises_the_density() {
    let (mut setup, particles) = moving_block(DensityForm::Continuity);
    // Converging on the block's centre: every distance shrinks.
    let centre = Vec3::splat(0.05);
    let v: Vec<Vec3> = particles
        .positions
        .iter()
        .map(|&x| -5.0 * (x - centre))
        .collect();
    let particles = Particles::new(particles.positions.clone(), v);
    setup.fluid.viscosity = 0.0;
    let mut sim = SerialBackend::new(setup, particles, Serial).unwrap();
    sim.step().unwrap();
    let (first, offsets) = densities_by_id(&mut sim, 0);
    let (later, again) = densities_by_id(&mut sim, 3);
    assert_eq!(offsets, again, "offsets are set once");
    let rest = 1000.0;
    for (id, rho) in first.iter().enumerate() {
        assert!((rho - rest).abs() < 1e-3, "{id}: {rho}");
    }
    // Compressed (before pressure has turned the corners back): denser
    // than at the start, on the whole.
    let mean = |v: &[f32]| v.iter().sum::<f32>() / v.len() as f32;
    assert!(
        mean(&later) > rest + 1.0,
        "{} → {}",
        mean(&first),
        mean(&later)
    );
}
