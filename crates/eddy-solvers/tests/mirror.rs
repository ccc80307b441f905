//! Mirror walls against what they promise: a lattice against mirror
//! walls is the unbounded lattice (so its density is the bulk's next to a
//! wall, an edge and a corner), and the force is the exact gradient of
//! the internal energy of fluid and images (central differences).

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use eddy_solvers::{
    Backend, BoundaryModel, DensityForm, EquationOfState, FluidParams, Particles, Plane, Serial,
    SerialBackend, Setup, TimeStep, Walls,
};
use eddy_spatial::samples;
use glam::Vec3;

const DX: f32 = 0.02;

/// A block of `n` lattice cells in the corner of a tank, mirror walls.
fn corner_block(n: [usize; 3], spacing: f32, fluid: FluidParams) -> (Setup, Particles) {
    let mut setup = Setup::new(fluid, DX);
    let particles = Particles::at_rest(samples::lattice_block(n, spacing, Vec3::ZERO));
    setup.walls = Walls::new(
        Plane::tank(Vec3::ZERO, Vec3::splat(1.0)),
        BoundaryModel::Mirror { restitution: 0.0 },
    );
    (setup, particles)
}

#[test]
fn a_lattice_against_mirror_walls_has_the_bulk_density_at_faces_edges_and_corners() {
    // Six cells from the corner is beyond the support (2 spacings) of the
    // walls and of the block's free faces: the bulk.
    let (setup, particles) = corner_block([10, 10, 10], DX, FluidParams::water());
    let sim = SerialBackend::new(setup, particles, Serial).unwrap();
    let p = sim.particles();
    let density_at = |cell: [usize; 3]| {
        let x = (Vec3::from_array(cell.map(|c| c as f32)) + 0.5) * DX;
        let k = (0..p.len())
            .min_by(|&a, &b| {
                p.positions[a]
                    .distance(x)
                    .total_cmp(&p.positions[b].distance(x))
            })
            .unwrap();
        p.densities[k]
    };
    let bulk = density_at([4, 4, 4]);
    assert!((bulk / 1000.0 - 1.0).abs() < 1e-3, "bulk {bulk}");
    // The floor, an edge, the corner, and the layer above each.
    for cell in [
        [4, 0, 4],
        [4, 1, 4],
        [0, 0, 4],
        [1, 0, 4],
        [0, 0, 0],
        [1, 1, 1],
    ] {
        let rho = density_at(cell);
        assert!(
            (rho / bulk - 1.0).abs() < 1e-5,
            "cell {cell:?}: {rho} against the bulk's {bulk}"
        );
    }
}

/// `Σ m e(ρ)` of a state's densities, f64.
fn internal_energy(sim: &SerialBackend, fluid: &FluidParams) -> f64 {
    let m = f64::from(sim.particle_masses()[0]);
    sim.particles()
        .densities
        .iter()
        .map(|&rho| m * fluid.internal_energy(rho))
        .sum()
}

#[test]
fn the_mirror_force_is_the_gradient_of_the_internal_energy() {
    // A compressed block in the corner (spacing 0.97 of the mass's), no
    // gravity, no viscosity: the acceleration is the pressure force alone,
    // and m a_k = −∂E/∂x_k for every particle k, its images' pressures
    // included. Checked for particles on the floor, on an edge and in the
    // corner, along every axis, by central differences of E.
    let mut fluid = FluidParams::water();
    fluid.eos = EquationOfState::Tait {
        speed_of_sound: 20.0,
        gamma: 7.0,
    };
    fluid.viscosity = 0.0;
    let positions = |moved: Option<(usize, usize, f32)>| {
        let mut x = samples::lattice_block([5, 5, 5], 0.97 * DX, Vec3::ZERO);
        // Jittered by up to ±0.05 spacing (a fixed sequence), so that the
        // forces are not zero by symmetry; still on the fluid side.
        let mut seed = 7u32;
        for x in &mut x {
            for axis in 0..3 {
                seed = seed.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
                x[axis] += (f32::from((seed >> 16) as u16) / 65535.0 - 0.5) * 0.1 * DX;
            }
        }
        if let Some((k, axis, by)) = moved {
            x[k][axis] += by;
        }
        x
    };
    let (mut setup, _) = corner_block([1, 1, 1], DX, fluid);
    setup.gravity = Vec3::ZERO;
    setup.time_step = TimeStep::Fixed(1e-9);
    setup.sort_every = 0;
    // Summed: each moved state below is a new run, which the continuity
    // density would start at rest density. Its density is the sum plus a
    // constant per particle, so the gradient checked is the same.
    setup.model.density_form = DensityForm::Summation;
    let sim_of =
        |x: Vec<Vec3>| SerialBackend::new(setup.clone(), Particles::at_rest(x), Serial).unwrap();
    let mut sim = sim_of(positions(None));
    // One step of 1 ns: the accelerations of the start positions.
    sim.step().unwrap();
    let a = sim.particles().accelerations.clone();
    let m = f64::from(sim.particle_masses()[0]);
    let lattice = positions(None);
    let eps = 1e-3 * DX;
    for k in [0usize, 2, 12, 62] {
        for axis in 0..3 {
            let e = |by: f32| internal_energy(&sim_of(positions(Some((k, axis, by)))), &fluid);
            let gradient = (e(eps) - e(-eps)) / f64::from(2.0 * eps);
            let force = m * f64::from(a[k][axis]);
            let scale = m * f64::from(a[k].length());
            eprintln!(
                "particle {k}, axis {axis}: m a = {force:.6}, −∂E/∂x = {:.6}",
                -gradient
            );
            assert!(
                (force + gradient).abs() < 0.01 * scale,
                "particle {k} at {}, axis {axis}: m a = {force}, −∂E/∂x = {}",
                lattice[k],
                -gradient
            );
        }
    }
}
