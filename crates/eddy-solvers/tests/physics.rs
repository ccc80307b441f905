//! The solver against independent truth: conservation laws, kinematics,
//! the wall weight function's direct sum, agreement across neighbour
//! structures, divergence reporting, and the pipeline a setup runs (the
//! same-bits checks of lists and SIMD lanes are in `same_bits.rs`).

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use eddy_solvers::{
    Backend, BoundaryModel, EquationOfState, FluidParams, ForceField, Integrator, Particles, Pass,
    PressureForce, Serial, SerialBackend, Setup, SolverError, TimeStep, ViscousForm,
    WallWeightTable, Walls,
};
use eddy_spatial::{StructureKind, samples};
use glam::Vec3;

mod common;
use common::dam_break;

/// Water at spacing `dx`, and a block of `n` lattice cells at rest.
fn block_setup(n: [usize; 3], dx: f32) -> (Setup, Particles) {
    let positions = samples::lattice_block(n, dx, Vec3::splat(0.1));
    (
        Setup::new(FluidParams::water(), dx),
        Particles::at_rest(positions),
    )
}

#[test]
fn pipeline_runs_only_what_the_setup_needs() {
    let dx = 0.02;
    let (bare, bare_particles) = block_setup([3, 3, 3], dx);
    let core = [
        Pass::Neighbours,
        Pass::Density,
        Pass::Pressure,
        Pass::Forces,
        Pass::TimeStep,
        Pass::Integrate,
    ];
    assert_eq!(eddy_solvers::Pass::plan(&bare), core);

    let mut harada = bare.clone();
    harada.walls = Walls::new(
        eddy_solvers::Plane::tank(Vec3::ZERO, Vec3::ONE),
        BoundaryModel::Harada {
            push_distance: 0.01,
        },
    );
    let plan = eddy_solvers::Pass::plan(&harada);
    assert!(plan.contains(&Pass::WallDensity) && plan.contains(&Pass::WallPushBack));
    assert!(!plan.contains(&Pass::WallCollision));

    let mut muller = bare.clone();
    muller.walls.planes = eddy_solvers::Plane::tank(Vec3::ZERO, Vec3::ONE);
    let plan = eddy_solvers::Pass::plan(&muller);
    assert!(plan.contains(&Pass::WallCollision) && !plan.contains(&Pass::WallDensity));

    let mut pressure = harada.clone();
    pressure.walls.model = BoundaryModel::WallPressure { restitution: 0.0 };
    let plan = eddy_solvers::Pass::plan(&pressure);
    for pass in [Pass::WallDensity, Pass::WallPressure, Pass::WallCollision] {
        assert!(plan.contains(&pass), "{pass:?}");
    }
    assert!(!plan.contains(&Pass::WallPushBack));
    let mut sim = SerialBackend::new(pressure, bare_particles.clone(), Serial).unwrap();
    sim.step().unwrap();
    let ran: Vec<Pass> = sim.timings().entries().iter().map(|(p, ..)| *p).collect();
    assert_eq!(ran, plan);

    let mut everything = harada.clone();
    everything.fluid.surface_tension = 0.07;
    everything.fields.push(ForceField::Uniform {
        acceleration: Vec3::X,
    });
    let plan = eddy_solvers::Pass::plan(&everything);
    assert!(plan.contains(&Pass::SurfaceTension) && plan.contains(&Pass::ExternalFields));
    // All but Müller's collision pass, the wall-pressure pass, the no-slip
    // walls' viscosity, particle shifting and emission.
    assert_eq!(plan.len(), Pass::ALL.len() - 5);

    // The simulation runs exactly the planned passes.
    let mut sim = SerialBackend::new(everything, bare_particles.clone(), Serial).unwrap();
    sim.step().unwrap();
    let ran: Vec<Pass> = sim.timings().entries().iter().map(|(p, ..)| *p).collect();
    assert_eq!(ran, plan);
}

/// A free blob (no walls, no gravity) with random velocities, of two
/// fluids (the second half as dense and twice as viscous).
fn free_blob(integrator: Integrator, kind: StructureKind) -> (Setup, Particles) {
    let dx = 0.02;
    let (mut setup, mut particles) = block_setup([7, 7, 7], dx);
    setup.gravity = Vec3::ZERO;
    setup.fluid.viscosity = 0.5;
    setup.integrator = integrator;
    setup.neighbours = kind;
    let mut light = setup.fluid;
    light.rest_density = 500.0;
    light.viscosity = 1.0;
    setup.more_fluids.push(light);
    let n = particles.positions.len();
    particles.phases = (0..n).map(|k| u8::from(k >= n / 2)).collect();
    let mut seed = 12345u32;
    for v in &mut particles.velocities {
        let mut next = || {
            seed = seed.wrapping_mul(1_103_515_245).wrapping_add(12345);
            (seed >> 8) as f32 / (1u32 << 24) as f32 - 0.5
        };
        *v = Vec3::new(next(), next(), next()) * 0.5;
    }
    (setup, particles)
}

#[test]
fn mass_is_exact_and_momentum_is_conserved_with_two_fluids() {
    for (integrator, form) in [
        (Integrator::SymplecticEuler, PressureForce::Muller),
        (Integrator::ExplicitEuler, PressureForce::Monaghan),
        (Integrator::LeapFrog, PressureForce::MonaghanRenormalised),
        (
            Integrator::SymplecticEuler,
            PressureForce::MonaghanRenormalised,
        ),
    ] {
        let (mut setup, particles) = free_blob(integrator, StructureKind::Uniform);
        setup.model.pressure_force = form;
        let n = particles.positions.len();
        let mut sim = SerialBackend::new(setup, particles, Serial).unwrap();
        let masses = sim.particle_masses().to_vec();
        assert_eq!(masses.len(), 2);
        assert!((masses[1] / masses[0] - 0.5).abs() < 1e-6);
        let start = sim.read_state().unwrap().momentum(&masses);
        let mut scale = 0.0f64;
        for _ in 0..200 {
            sim.step().unwrap();
            let state = sim.read_state().unwrap();
            let total: f64 = (0..state.len())
                .map(|k| f64::from(state.mass(&masses, k) * state.velocities[k].length()))
                .sum();
            scale = scale.max(total);
        }
        let state = sim.read_state().unwrap();
        // Mass: every particle is still there, once.
        let mut ids = state.ids.clone();
        ids.sort_unstable();
        assert_eq!(ids, (0..n as u32).collect::<Vec<_>>());
        let drift = (state.momentum(&masses) - start).length();
        // f32 round-off: a few ulp of the momentum magnitudes involved.
        assert!(
            drift <= 1e-5 * scale,
            "{integrator:?}, {form:?}: momentum drifted {drift:e} (scale {scale:e})"
        );
    }
}

#[test]
fn free_fall_matches_kinematics() {
    // One particle, no neighbours: only gravity. Leap-frog is exact for a
    // constant acceleration; the Euler schemes are off by g t dt / 2.
    let (g, dt, steps) = (9.81f64, 4e-4f32, 1000);
    for integrator in [
        Integrator::LeapFrog,
        Integrator::SymplecticEuler,
        Integrator::ExplicitEuler,
    ] {
        let mut setup = Setup::new(FluidParams::water(), 0.02);
        let particles = Particles::at_rest(vec![Vec3::new(0.0, 10.0, 0.0)]);
        setup.integrator = integrator;
        setup.time_step = TimeStep::Fixed(dt);
        let mut sim = SerialBackend::new(setup, particles, Serial).unwrap();
        for _ in 0..steps {
            sim.step().unwrap();
        }
        let t = f64::from(dt) * f64::from(steps);
        let y = f64::from(sim.read_state().unwrap().positions[0].y);
        let exact = 10.0 - 0.5 * g * t * t;
        let euler_error = 0.5 * g * t * f64::from(dt);
        let error = (y - exact).abs();
        match integrator {
            Integrator::LeapFrog => assert!(error < 1e-4, "leap-frog: {error}"),
            _ => {
                assert!(
                    (error - euler_error).abs() < 0.05 * euler_error,
                    "{integrator:?}: {error} vs {euler_error}"
                );
            }
        }
    }
}

#[test]
fn wall_weight_table_matches_direct_sum() {
    let (h, dx) = (0.04f32, 0.02f32);
    let mass = 1000.0 * dx * dx * dx;
    let table = WallWeightTable::new(eddy_kernels::KernelKind::Poly6, h, dx, mass).unwrap();
    let kernel = eddy_kernels::Poly6::new(h).unwrap();
    let cubic = WallWeightTable::new(eddy_kernels::KernelKind::CubicSpline, h, dx, mass).unwrap();
    let cubic_kernel = eddy_kernels::CubicSpline::new(h).unwrap();
    for k in 0..40 {
        let d = k as f32 * 0.001 + 0.0003;
        let direct = WallWeightTable::direct_sum(&cubic_kernel, dx, mass, d);
        let got = cubic.value(d);
        assert!(
            (got - direct).abs() <= 2e-3 * cubic.value(0.0),
            "cubic spline, d = {d}: {got} vs {direct}"
        );
        // The slope is the interpolation's: a central difference of it.
        if d + 1e-4 < h && d > 1e-4 {
            let fd = (cubic.value(d + 1e-5) - cubic.value(d - 1e-5)) / 2e-5;
            let slope = cubic.slope(d);
            assert!(
                (fd - slope).abs() <= 0.02 * slope.abs() + 1e-3 * cubic.value(0.0) / h,
                "slope at {d}: {slope} vs {fd}"
            );
        }
        let direct = WallWeightTable::direct_sum(&kernel, dx, mass, d);
        let got = table.value(d);
        assert!(
            (got - direct).abs() <= 2e-3 * table.value(0.0),
            "d = {d}: {got} vs {direct}"
        );
    }
    assert_eq!(table.value(h), 0.0);
    assert_eq!(table.value(-0.01), table.value(0.0));
}

#[test]
fn wall_density_completes_the_density_next_to_a_wall() {
    // A lattice resting on a Harada floor: the first layer's density with
    // the wall term matches that of an interior particle within 2 %.
    let dx = 0.02;
    let mut setup = Setup::new(FluidParams::water(), dx);
    let particles = Particles::at_rest(samples::lattice_block([10, 10, 10], dx, Vec3::ZERO));
    setup.walls = Walls::new(
        vec![eddy_solvers::Plane::new(Vec3::ZERO, Vec3::Y)],
        BoundaryModel::Harada {
            push_distance: 0.5 * dx,
        },
    );
    setup.time_step = TimeStep::Fixed(1e-5);
    let mut sim = SerialBackend::new(setup, particles, Serial).unwrap();
    sim.step().unwrap();
    let state = sim.read_state().unwrap();
    let at = |x: f32, y: f32, z: f32| {
        let target = Vec3::new(x, y, z);
        let k = (0..state.len())
            .min_by(|&a, &b| {
                state.positions[a]
                    .distance(target)
                    .total_cmp(&state.positions[b].distance(target))
            })
            .unwrap();
        state.densities[k]
    };
    let interior = at(0.1, 0.1, 0.1);
    let bottom = at(0.1, 0.01, 0.1);
    assert!(
        (bottom / interior - 1.0).abs() < 0.02,
        "bottom {bottom}, interior {interior}"
    );
}

#[test]
fn every_structure_gives_the_same_physics() {
    let dx = 0.02;
    let mut results = Vec::new();
    for kind in StructureKind::ALL {
        let (mut setup, particles) = dam_break(8, dx);
        setup.neighbours = kind;
        let mut sim = SerialBackend::new(setup, particles, Serial).unwrap();
        sim.step().unwrap();
        let state = sim.read_state().unwrap().clone();
        let slots = state.slots_by_id();
        let by_id: Vec<(f32, Vec3)> = slots
            .iter()
            .map(|&k| (state.densities[k], state.accelerations[k]))
            .collect();
        results.push((kind, by_id));
    }
    // Summation order differs between structures, so densities agree to
    // f32 round-off (1e-5 relative here); the stiff equation of state turns
    // a density difference δρ into a pressure difference c²δρ, and so an
    // acceleration difference of about c² (δρ/ρ) / h (`acceleration_round_off`):
    // with c = 40 m/s, h = 0.04 m and δρ/ρ = 2e-6 that is 0.08 m/s². A lost neighbour would
    // move the density by percents and the acceleration by hundreds.
    let accel_tolerance = dam_break(8, dx).0.acceleration_round_off(2e-6);
    let (_, reference) = &results[0];
    for (kind, values) in &results[1..] {
        for (id, ((rho, a), (rho_ref, a_ref))) in values.iter().zip(reference).enumerate() {
            assert!(
                (rho - rho_ref).abs() <= 1e-5 * rho_ref,
                "{kind}: density of id {id}: {rho} vs {rho_ref}"
            );
            assert!(
                (*a - *a_ref).length() <= accel_tolerance,
                "{kind}: acceleration of id {id}: {a} vs {a_ref}"
            );
        }
    }
}

fn all_finite(sim: &mut SerialBackend) -> bool {
    sim.read_state()
        .unwrap()
        .positions
        .iter()
        .all(|p| p.is_finite())
}

#[test]
fn a_stiff_setup_with_a_large_fixed_dt_is_reported_not_nan() {
    let dx = 0.02;
    let (mut setup, particles) = dam_break(6, dx);
    setup.fluid.eos = EquationOfState::Linear { stiffness: 1.0e6 };
    setup.time_step = TimeStep::Fixed(5e-3);
    let mut sim = SerialBackend::new(setup.clone(), particles.clone(), Serial).unwrap();
    let err = sim.step().unwrap_err();
    let d = err.divergence().expect("a divergence report");
    assert_eq!(d.step, 1);
    let text = err.to_string();
    assert!(
        text.contains("step 1") && text.contains("particle id") && text.contains("smaller dt"),
        "{text}"
    );
    assert!(all_finite(&mut sim));

    // With the CFL check out of the way, the blow-up itself is caught:
    // by the density ratio or as a non-finite number, never returned as NaN.
    setup.limits.max_cfl = f32::MAX;
    let mut sim = SerialBackend::new(setup, particles, Serial).unwrap();
    let mut outcome = None;
    for _ in 0..200 {
        if let Err(e) = sim.step() {
            outcome = Some(e);
            break;
        }
        assert!(all_finite(&mut sim));
    }
    // Diverged, or the particles flew so far apart that the grid refused
    // them: an error either way, with finite positions.
    let err = outcome.expect("the stiff setup fails within 200 steps");
    assert!(
        matches!(err, SolverError::Diverged(_) | SolverError::Spatial(_)),
        "{err}"
    );
}

/// A position that overflows in the integration is reported at its step,
/// for the first particle (in slot order) it happened to, and left in the
/// state for inspection.
#[test]
fn an_overflowing_position_is_reported_for_its_particle() {
    let (mut setup, particles) = block_setup([5, 5, 5], 0.02);
    // Gravity alone over an absurd step: v = g dt, then x = v dt = inf.
    setup.time_step = TimeStep::Fixed(1e30);
    setup.limits.max_cfl = f32::MAX;
    setup.integrator = Integrator::SymplecticEuler;
    let mut sim = SerialBackend::new(setup, particles, Serial).unwrap();
    let err = sim.step().unwrap_err();
    let d = err.divergence().expect("a divergence report");
    assert_eq!(d.step, 1);
    assert!(err.to_string().contains("position"), "{err}");
    let state = sim.read_state().unwrap();
    let first = state.positions.iter().position(|x| !x.is_finite()).unwrap();
    assert_eq!(d.particle, state.ids[first]);
}

/// The maxima each step reports are the state's own: the largest speed at
/// the step's start, and the largest acceleration (no walls here, so no
/// push-back) and density ratio of the step, on 125 particles (not a
/// whole number of clusters) of two fluids.
#[test]
fn the_step_reports_the_states_maxima() {
    let (mut setup, mut particles) = free_blob(Integrator::LeapFrog, StructureKind::Uniform);
    setup.gravity = Vec3::new(0.0, -9.81, 0.0);
    particles.positions.truncate(125);
    particles.velocities.truncate(125);
    particles.phases.truncate(125);
    particles.phases[..60].fill(1);
    // Summed: under the continuity density the first step's guard reads
    // the summed density on purpose (tests/guards.rs), not the state's.
    setup.model.density_form = eddy_solvers::DensityForm::Summation;
    let mut sim = SerialBackend::new(setup, particles, Serial).unwrap();
    let rest = [1000.0f32, 500.0];
    for _ in 0..20 {
        let before = sim.read_state().unwrap().clone();
        let largest = |v: &mut dyn Iterator<Item = f32>| v.fold(f32::NEG_INFINITY, f32::max);
        let speed = largest(&mut before.velocities.iter().map(|v| v.length()));
        let report = sim.step().unwrap();
        let after = sim.read_state().unwrap();
        let accel = largest(&mut after.accelerations.iter().map(|a| a.length()));
        let ratio = largest(
            &mut (0..after.len()).map(|k| after.densities[k] / rest[usize::from(after.phases[k])]),
        );
        assert_eq!(report.max_speed.to_bits(), speed.to_bits());
        assert_eq!(report.max_acceleration.to_bits(), accel.to_bits());
        assert_eq!(report.max_density_ratio.to_bits(), ratio.to_bits());
    }
}

#[test]
fn bad_setups_are_errors() {
    let dx = 0.02;
    let (mut bad, bad_particles) = block_setup([2, 2, 2], dx);
    bad.h = -1.0;
    assert!(matches!(
        SerialBackend::new(bad, bad_particles, Serial),
        Err(SolverError::InvalidParameter { name: "h", .. })
    ));
    let (mut bad, bad_particles) = block_setup([2, 2, 2], dx);
    bad.h = 20.0 * dx;
    assert!(SerialBackend::new(bad, bad_particles, Serial).is_err());
    let (bad, mut bad_particles) = block_setup([2, 2, 2], dx);
    bad_particles.positions[3].x = f32::NAN;
    assert!(matches!(
        SerialBackend::new(bad, bad_particles, Serial),
        Err(SolverError::Spatial(_))
    ));
    let (bad, mut bad_particles) = block_setup([2, 2, 2], dx);
    bad_particles.velocities.pop();
    assert!(matches!(
        SerialBackend::new(bad, bad_particles, Serial),
        Err(SolverError::LengthMismatch { .. })
    ));
    let (bad, mut bad_particles) = block_setup([2, 2, 2], dx);
    bad_particles.positions.clear();
    bad_particles.velocities.clear();
    assert!(matches!(
        SerialBackend::new(bad, bad_particles, Serial),
        Err(SolverError::NoParticles)
    ));
    let (mut bad, bad_particles) = block_setup([2, 2, 2], dx);
    bad.time_step = TimeStep::Fixed(0.0);
    assert!(SerialBackend::new(bad, bad_particles, Serial).is_err());
    let (mut bad, bad_particles) = block_setup([2, 2, 2], dx);
    bad.walls.model = BoundaryModel::Muller { restitution: 1.5 };
    assert!(SerialBackend::new(bad, bad_particles, Serial).is_err());
}

#[test]
fn emitters_pour_at_their_rate_on_a_time_schedule() {
    let dx = 0.02;
    let mut setup = Setup::new(FluidParams::water(), dx);
    let particles = Particles::at_rest(Vec::new());
    let emitter = eddy_solvers::Emitter {
        position: Vec3::new(0.2, 0.5, 0.2),
        direction: Vec3::new(0.0, -1.0, 0.0),
        speed: 1.0,
        radius: 0.03,
        start: 0.01,
        duration: 0.1,
        phase: 0,
    };
    setup.emitters.push(emitter);
    setup.walls.planes = eddy_solvers::Plane::tank(Vec3::ZERO, Vec3::new(0.4, 1.0, 0.4));
    setup.time_step = TimeStep::Fixed(5e-4);
    assert!(eddy_solvers::Pass::plan(&setup).contains(&Pass::Emit));
    let layer = emitter.layer(dx).len();
    assert!(layer >= 9, "a disc of radius 1.5 dx holds {layer}");
    let mut sim = SerialBackend::new(setup.clone(), particles.clone(), Serial).unwrap();
    assert_eq!(sim.particles().len(), 0, "nothing before the start time");
    let mut resumed = None;
    for step in 0..300 {
        if step == 100 {
            // Save the state here and continue a second run from it.
            let p = sim.particles().clone();
            resumed = Some(
                eddy_solvers::Simulation::resume(setup.clone(), Serial, p, sim.steps(), sim.time())
                    .unwrap(),
            );
        }
        sim.step().unwrap();
        if let Some(r) = resumed.as_mut() {
            r.step().unwrap();
            assert_eq!(
                r.particles(),
                sim.particles(),
                "resumed run differs at step {step}"
            );
        }
        let t = sim.time();
        let expected = emitter.layers_due(dx, t) as usize * layer;
        assert_eq!(sim.particles().len(), expected, "at t = {t}");
    }
    // 0.1 s at one layer per dx / speed = 0.02 s: 5 layers (plus the first).
    assert_eq!(sim.particles().len(), 6 * layer);
    let state = sim.particles();
    let mut ids = state.ids.clone();
    ids.sort_unstable();
    assert_eq!(ids, (0..state.len() as u32).collect::<Vec<_>>());

    // An emitter that starts at once has its first layer out when the
    // simulation is made, and the step driver counts it once.
    let mut early = setup;
    early.emitters[0].start = 0.0;
    let mut sim = SerialBackend::new(early, particles, Serial).unwrap();
    assert_eq!(sim.len(), layer, "the layer due at t = 0");
    sim.step().unwrap();
    assert_eq!(sim.len(), layer, "no layer twice");
}

#[test]
fn the_time_step_says_which_bound_decided_it() {
    use eddy_solvers::DtLimit;
    let adaptive = TimeStep::Adaptive {
        cfl: 0.4,
        max_dt: 1e-3,
    };
    let h = 0.04;
    // (c, |v|, |a|, ν) → the bound that must decide.
    for (c, v, a, nu, limit) in [
        (25.0, 0.0, 0.0, 0.0, DtLimit::Cfl),
        (1.0, 0.0, 0.0, 0.0, DtLimit::MaxDt),
        (25.0, 0.0, 1e5, 0.0, DtLimit::Force),
        (25.0, 0.0, 0.0, 10.0, DtLimit::Viscous),
        (25.0, 0.0, 0.0, 0.1, DtLimit::Cfl),
    ] {
        let (dt, got) = adaptive.choose_with_limit(h, c, v, a, nu);
        assert_eq!(got, limit, "c {c}, a {a}, ν {nu}: dt {dt}");
        let expected = match limit {
            DtLimit::Cfl => 0.4 * h / (c + v),
            DtLimit::MaxDt => 1e-3,
            DtLimit::Force => 0.25 * (h / a).sqrt(),
            DtLimit::Viscous => 0.125 * h * h / nu,
            DtLimit::Fixed | DtLimit::Frame => unreachable!(),
        };
        assert_eq!(dt, expected);
    }
    assert_eq!(
        TimeStep::Fixed(1e-4).choose_with_limit(h, 25.0, 3.0, 1e6, 10.0),
        (1e-4, DtLimit::Fixed)
    );

    // Through a simulation: honey-like viscosity sets dt, four times
    // shorter for Morris's Laplacian (it acts over the smoothing length,
    // half the support) than for Müller's kernel's.
    let dx = 0.02;
    let mut fluid = FluidParams::water();
    fluid.viscosity = 2000.0;
    for (form, stiffness) in [(ViscousForm::Muller, 1.0), (ViscousForm::Morris, 4.0)] {
        let mut setup = Setup::new(fluid, dx);
        setup.model.viscous_form = form;
        assert_eq!(form.stiffness(), stiffness);
        let mut sim = SerialBackend::new(
            setup,
            Particles::at_rest(samples::lattice_block([4, 4, 4], dx, Vec3::ZERO)),
            Serial,
        )
        .unwrap();
        let report = sim.step().unwrap();
        assert_eq!(report.limit, DtLimit::Viscous);
        assert_eq!(
            report.dt,
            0.125 * (2.0 * dx) * (2.0 * dx) / (2000.0 / 1000.0 * stiffness),
            "{form:?}"
        );
    }
}

/// The internal energy is the integral of `p/ρ²`: its derivative by
/// central differences is the pressure the solver applies over `ρ²`, for
/// each equation of state, with and without the clamp and a background
/// pressure.
#[test]
fn internal_energy_is_the_integral_of_the_applied_pressure() {
    let mut fluids = Vec::new();
    for eos in [
        EquationOfState::Linear { stiffness: 400.0 },
        EquationOfState::Tait {
            speed_of_sound: 20.0,
            gamma: 7.0,
        },
        EquationOfState::Tait {
            speed_of_sound: 20.0,
            gamma: 1.0,
        },
    ] {
        for clamp in [true, false] {
            for background in [0.0, 5_000.0] {
                let mut f = FluidParams::water();
                f.eos = eos;
                f.clamp_negative_pressure = clamp;
                f.background_pressure = background;
                fluids.push(f);
            }
        }
    }
    for f in fluids {
        assert_eq!(f.internal_energy(1000.0), 0.0, "{f:?}: zero at rest");
        for rho in [900.0f32, 990.0, 1010.0, 1100.0] {
            let d = 0.01f32;
            let de = (f.internal_energy(rho + d) - f.internal_energy(rho - d)) / f64::from(2.0 * d);
            let p = f64::from(f.pressure(rho)) / f64::from(rho).powi(2);
            assert!(
                (de - p).abs() <= 1e-3 * p.abs().max(1e-3),
                "{f:?} at {rho}: de/dρ {de}, p/ρ² {p}"
            );
        }
    }
}
