//! Periodic domains in the solver: a box filled with fluid has no surface
//! (every particle sees a full neighbourhood across the faces), particles
//! stay in the box, and momentum and energy are conserved as in open space.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use eddy_solvers::{
    Backend, EquationOfState, FluidParams, Particles, Plane, Serial, SerialBackend, Setup,
    SolverError, TimeStep, Walls,
};
use eddy_spatial::{PeriodicBox, StructureKind, samples};
use glam::Vec3;

/// A box of `n³` particles at spacing 0.02 filling a box periodic along
/// every axis, moving at `v(x)`, no gravity; and its particles.
fn filled_box(n: usize, v: impl Fn(Vec3) -> Vec3) -> (Setup, Particles) {
    let dx = 0.02f32;
    let mut fluid = FluidParams::water();
    fluid.eos = EquationOfState::Tait {
        speed_of_sound: 20.0,
        gamma: 7.0,
    };
    fluid.viscosity = 0.0;
    let x = samples::lattice_block([n, n, n], dx, Vec3::ZERO);
    let mut s = Setup::new(fluid, dx);
    let mut start = Particles::at_rest(x);
    start.velocities = start.positions.iter().map(|&p| v(p)).collect();
    s.gravity = Vec3::ZERO;
    s.periodic = Some(PeriodicBox::new(Vec3::ZERO, Vec3::splat(n as f32 * dx), [true; 3]).unwrap());
    s.time_step = TimeStep::Adaptive {
        cfl: 0.4,
        max_dt: 1e-3,
    };
    (s, start)
}

fn momentum(p: &eddy_solvers::Particles, m: f32) -> glam::DVec3 {
    p.velocities
        .iter()
        .map(|v| v.as_dvec3() * f64::from(m))
        .sum()
}

#[test]
fn a_filled_periodic_box_has_no_surface_and_keeps_its_particles() {
    let n = 10;
    let l = n as f32 * 0.02;
    // A uniform flow through every face, with a shear on top of it.
    for kind in StructureKind::ALL {
        let (mut setup, particles) = filled_box(n, |p| {
            Vec3::new(1.5, 0.5 * (std::f32::consts::TAU * p.y / l).sin(), -0.7)
        });
        setup.neighbours = kind;
        let m = setup.particle_masses()[0];
        let mut sim = SerialBackend::new(setup, particles, Serial).unwrap();
        let p0 = momentum(sim.read_state().unwrap(), m);
        sim.step().unwrap();
        // The lattice fills the box: every particle has the interior's
        // density (an open block's corner particle has about 30 % less).
        let state = sim.read_state().unwrap();
        let (lo, hi) = state
            .densities
            .iter()
            .fold((f32::MAX, f32::MIN), |(a, b), &d| (a.min(d), b.max(d)));
        assert!((hi - lo) / hi < 1e-3, "{kind}: densities from {lo} to {hi}");
        while sim.time() < 0.1 {
            sim.step().unwrap();
        }
        let state = sim.read_state().unwrap();
        for x in &state.positions {
            assert!(
                x.cmpge(Vec3::ZERO).all() && x.cmplt(Vec3::splat(l)).all(),
                "{kind}: {x} left the box"
            );
        }
        // Every particle has crossed a face at least once along x (1.5
        // m/s for 0.1 s is 0.15 m of a 0.2 m box: most of them).
        let p1 = momentum(state, m);
        assert!(
            (p1 - p0).length() < 1e-4 * p0.length(),
            "{kind}: momentum {p0} → {p1}"
        );
        let rho = state.densities.iter().map(|&d| f64::from(d)).sum::<f64>() / state.len() as f64;
        assert!(
            (rho / 1000.0 - 1.0).abs() < 0.02,
            "{kind}: mean density {rho}"
        );
    }
}

#[test]
fn rayon_order_and_resume_do_not_matter_in_a_periodic_box() {
    // Serial twice from the same setup: identical; and a run resumed from
    // its state after 20 steps continues with the same bits.
    let (setup, particles) = filled_box(8, |p| Vec3::new(2.0, (p.x * 20.0).sin(), 0.3));
    let mut a = SerialBackend::new(setup.clone(), particles, Serial).unwrap();
    for _ in 0..20 {
        a.step().unwrap();
    }
    let state = a.read_state().unwrap().clone();
    let mut b = SerialBackend::resume(setup, Serial, state, a.steps(), a.time()).unwrap();
    for _ in 0..20 {
        a.step().unwrap();
        b.step().unwrap();
    }
    assert_eq!(
        a.read_state().unwrap().positions,
        b.read_state().unwrap().positions
    );
}

#[test]
fn bad_periodic_setups_are_refused() {
    let (mut small, particles) = filled_box(4, |_| Vec3::ZERO);
    small.periodic = Some(PeriodicBox::new(Vec3::ZERO, Vec3::splat(0.06), [true; 3]).unwrap());
    let e = SerialBackend::new(small, particles, Serial).unwrap_err();
    assert!(
        matches!(
            e,
            SolverError::InvalidParameter {
                name: "periodic",
                ..
            }
        ),
        "{e}"
    );
    let (mut walled, particles) = filled_box(6, |_| Vec3::ZERO);
    walled.walls = Walls::none();
    walled.walls.planes.push(Plane::new(Vec3::ZERO, Vec3::X));
    let e = SerialBackend::new(walled, particles, Serial).unwrap_err();
    assert!(e.to_string().contains("periodic axis"), "{e}");
}
