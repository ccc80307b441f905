//! What stops a run, and what it says: the energy watch, a blocked
//! emitter, positions f32 cannot resolve, a start that is already too
//! dense, and the densities a new run starts with.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use eddy_solvers::{
    Backend, BoundaryModel, DivergenceReason, Emitter, Energy, FluidParams, ModelPreset, Particles,
    Plane, Serial, SerialBackend, Setup, SolverError, Walls, colliding_blocks,
};
use eddy_spatial::samples;
use glam::Vec3;

/// Steps until `sim` fails or `steps` pass.
fn run(sim: &mut SerialBackend, steps: usize) -> Result<(), SolverError> {
    for _ in 0..steps {
        sim.step()?;
    }
    Ok(())
}

/// Müller's model gains energy in a collision (the energy issue's
/// measurement): with the watch at 1 % the run stops at a checked step,
/// naming the rise, the fastest particle and what to change; the
/// consistent model runs on under the same watch.
#[test]
fn the_energy_watch_stops_a_run_that_creates_energy() {
    let (mut paper, paper_particles) = colliding_blocks(6);
    paper.model = ModelPreset::Muller2003.model();
    paper.limits.max_energy_gain = Some(0.01);
    let mut sim = SerialBackend::new(paper, paper_particles, Serial).unwrap();
    let err = run(&mut sim, 400).expect_err("Müller's model gains more than 1 %");
    let d = err.divergence().expect("a divergence");
    assert_eq!(d.step % eddy_solvers::ENERGY_CHECK_EVERY, 0);
    let DivergenceReason::EnergyGain { gain, bound } = d.reason else {
        panic!("{err}");
    };
    assert!(gain > 0.01 && bound == 0.01, "{err}");
    let message = err.to_string();
    assert!(message.contains("model = \"consistent\""), "{message}");
    // The stopped run leaves its state readable, with the energy it holds.
    let state = sim.read_state().unwrap().clone();
    let masses = sim.particle_masses().to_vec();
    let e = Energy::of(
        &state,
        &masses,
        &[FluidParams::water()],
        Vec3::ZERO,
        sim.last_step(),
    );
    assert!(e.total() > 0.0);

    let (mut consistent, consistent_particles) = colliding_blocks(6);
    consistent.limits.max_energy_gain = Some(0.01);
    let mut sim = SerialBackend::new(consistent, consistent_particles, Serial).unwrap();
    run(&mut sim, 400).unwrap();
}

/// The watch is refused where forces do work it cannot count.
#[test]
fn the_energy_watch_refuses_driven_setups() {
    let (mut driven, driven_particles) = colliding_blocks(3);
    driven.fields = vec![eddy_solvers::ForceField::Uniform {
        acceleration: Vec3::X,
    }];
    driven.limits.max_energy_gain = Some(0.05);
    assert!(matches!(
        SerialBackend::new(driven, driven_particles, Serial),
        Err(SolverError::InvalidParameter {
            name: "max_energy_gain",
            ..
        })
    ));
}

/// A new run's state has the densities its positions give (the first
/// step's), so an energy budget taken at the start counts the internal
/// energy walls and compression hold from the outset.
#[test]
fn a_new_run_starts_with_its_densities() {
    let dx = 0.02;
    let mut setup = Setup::new(FluidParams::water(), dx);
    let particles = Particles::at_rest(samples::lattice_block([6, 6, 6], dx, Vec3::ZERO));
    setup.walls = Walls::new(
        Plane::tank(Vec3::ZERO, Vec3::splat(0.2)),
        BoundaryModel::WallPressure { restitution: 0.0 },
    );
    let mut sim = SerialBackend::new(setup, particles, Serial).unwrap();
    let start = sim.read_state().unwrap().clone();
    assert!(
        start.densities.iter().all(|&r| r > 500.0),
        "densities computed"
    );
    sim.step().unwrap();
    let after = sim.read_state().unwrap();
    // The first step's density pass saw the same positions: the same values.
    let by_id = |p: &eddy_solvers::Particles| {
        let mut v: Vec<(u32, u32)> = p
            .ids
            .iter()
            .zip(&p.densities)
            .map(|(&i, &r)| (i, r.to_bits()))
            .collect();
        v.sort_unstable();
        v
    };
    assert_eq!(by_id(&start), by_id(after));
}

/// An emitter pouring into a small closed tank stops the run once the
/// fluid reaches its nozzle, naming the emitter and a particle in the way.
#[test]
fn a_blocked_emitter_is_diagnosed() {
    let dx = 0.02;
    let mut setup = Setup::new(FluidParams::water(), dx);
    let particles = Particles::at_rest(Vec::new());
    setup.walls = Walls::new(
        Plane::tank(Vec3::ZERO, Vec3::splat(0.12)),
        BoundaryModel::WallPressure { restitution: 0.0 },
    );
    setup.emitters = vec![Emitter {
        position: Vec3::new(0.06, 0.1, 0.06),
        direction: Vec3::NEG_Y,
        speed: 1.0,
        radius: 0.05,
        start: 0.0,
        duration: f32::INFINITY,
        phase: 0,
    }];
    let mut sim = SerialBackend::new(setup, particles, Serial).unwrap();
    let err = run(&mut sim, 20_000).expect_err("the tank fills up");
    let d = err.divergence().expect("a divergence");
    assert_eq!(d.reason, DivergenceReason::EmitterBlocked { emitter: 0 });
    assert!((d.particle as usize) < sim.len());
    assert!(err.to_string().contains("duration"), "{err}");
}

/// Positions farther out than f32 resolves to 1/100 of the spacing are
/// refused before anything runs.
#[test]
fn positions_f32_cannot_resolve_are_refused() {
    let dx = 0.02;
    let far = Setup::farthest_position(dx);
    assert!((far - 0.01 * dx / f32::EPSILON).abs() < 1.0);
    let mut x = samples::lattice_block([3, 3, 3], dx, Vec3::ZERO);
    x.push(Vec3::new(2.0 * far, 0.0, 0.0));
    let mut setup = Setup::new(FluidParams::water(), dx);
    let particles = Particles::at_rest(x);
    setup.gravity = Vec3::ZERO;
    assert!(matches!(
        SerialBackend::new(setup, particles, Serial),
        Err(SolverError::InvalidParameter {
            name: "positions",
            ..
        })
    ));
}

/// Two blocks filled on top of each other are too dense at the first
/// step, and the advice says to check the initial positions (not to raise
/// the stiffness). Under either density form: the continuity density
/// reads rest density at the first step by construction, so the guard
/// measures the summed density then.
#[test]
fn a_start_too_dense_says_to_check_the_positions() {
    let dx = 0.02;
    let block = samples::lattice_block([5, 5, 5], dx, Vec3::ZERO);
    let mut x = block.clone();
    x.extend(block);
    for form in eddy_solvers::DensityForm::ALL {
        let mut setup = Setup::new(FluidParams::water(), dx);
        let particles = Particles::at_rest(x.clone());
        setup.gravity = Vec3::ZERO;
        setup.limits.max_density_ratio = 1.5;
        setup.model.density_form = form;
        let mut sim = SerialBackend::new(setup, particles, Serial).unwrap();
        let err = sim.step().expect_err("twice the density");
        let message = err.to_string();
        assert!(message.contains("at the start"), "{form:?}: {message}");
        assert!(
            message.contains("check the initial positions"),
            "{form:?}: {message}"
        );
    }
}

/// A saved state at a negative or non-finite time is not resumed.
#[test]
fn a_checkpoint_time_before_the_start_is_refused() {
    let (setup, particles) = colliding_blocks(3);
    for time in [-1e300, f64::NAN, f64::INFINITY] {
        assert!(
            eddy_solvers::Clock::resume(&setup, &particles, 10, time).is_err(),
            "{time}"
        );
    }
    assert!(eddy_solvers::Clock::resume(&setup, &particles, 10, 0.5).is_ok());
}
