//! The energy budget: total energy (kinetic + gravitational + the equation
//! of state's internal energy) may fall, never rise, with the default
//! model; the paper's model is measured, not excused.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use eddy_rayon::{Rayon, RayonBackend};
use eddy_scene::{BUILTINS, Scene};
use eddy_solvers::{
    Backend, BoundaryModel, Energy, EquationOfState, FluidParams, ModelPreset, Particles, Setup,
    TimeStep, Walls, colliding_blocks,
};
use eddy_spatial::samples;
use glam::Vec3;

/// Runs `setup` from `particles` to `until` seconds, returning the time and
/// total energy after every `every` seconds (the first at t = 0; `every =
/// 0`: after every step).
fn history((setup, particles): (Setup, Particles), until: f64, every: f64) -> Vec<(f64, f64)> {
    let (fluids, gravity) = (setup.fluids(), setup.gravity);
    let mut sim = RayonBackend::new(setup, particles, Rayon::global()).unwrap();
    let masses = sim.particle_masses().to_vec();
    let mut out = Vec::new();
    let mut next = 0.0;
    loop {
        if sim.time() >= next {
            let last = sim.last_step();
            let time = sim.time();
            let e = Energy::of(sim.read_state().unwrap(), &masses, &fluids, gravity, last);
            out.push((time, e.total()));
            next += every;
        }
        if sim.time() >= until {
            return out;
        }
        sim.step().unwrap();
    }
}

/// [`history`]'s totals alone.
fn totals(run: (Setup, Particles), until: f64, every: f64) -> Vec<f64> {
    history(run, until, every)
        .into_iter()
        .map(|(_, e)| e)
        .collect()
}

/// The largest relative rise of total energy over any `window` seconds of
/// `history`: from every sample to each later one at least `window` after
/// it, so that no choice of frame times can miss a rise.
fn largest_rise_over(history: &[(f64, f64)], window: f64) -> f64 {
    let mut worst = f64::MIN;
    for (j, &(t, e)) in history.iter().enumerate() {
        for &(_, e0) in history[..j]
            .iter()
            .rev()
            .skip_while(|(t0, _)| t - t0 < window)
        {
            worst = worst.max((e - e0) / e0.abs());
        }
    }
    worst
}

/// Water at spacing 0.02 m with Tait c = 25 m/s and viscosity `mu`.
fn water(mu: f32) -> FluidParams {
    let mut fluid = FluidParams::water();
    fluid.eos = EquationOfState::Tait {
        speed_of_sound: 25.0,
        gamma: 7.0,
    };
    fluid.viscosity = mu;
    fluid
}

/// Two 10³ blocks at ±2 m/s along x in free space, with viscosity.
fn collision(viscosity: f32) -> (Setup, Particles) {
    let (mut setup, particles) = colliding_blocks(10);
    setup.fluid.viscosity = viscosity;
    (setup, particles)
}

fn rise(totals: &[f64]) -> f64 {
    let max = totals.iter().copied().fold(f64::MIN, f64::max);
    (max - totals[0]) / totals[0].abs()
}

/// Read at every step, not only at frames (a frame can miss the contact,
/// which lasts a few ms).
#[test]
fn colliding_blocks_conserve_energy_with_the_default_model() {
    let e = totals(collision(0.0), 0.3, 0.0);
    let drift: Vec<f64> = e.iter().map(|t| (t - e[0]) / e[0]).collect();
    let worst = drift.iter().copied().map(f64::abs).fold(0.0, f64::max);
    eprintln!("default, μ = 0: largest |ΔE|/E = {worst:.4}");
    // Measured: 0.24 % at the contact, read at each step's start (2.2 %
    // read with symplectic Euler's staggered velocity; with the summed
    // density 0.74 % and 3.5 %, which the frames every 10 ms had missed).
    assert!(worst < 0.01, "total energy drifts {worst}");
}

/// With viscosity, total energy never rises from one frame to the next,
/// frames 10 ms apart at any phase (every step against every step at
/// least 10 ms before it), within the time integration's error over the
/// stiff contact, which falls as `dt²`. Measured with frames read at each
/// step's start (rise over 10 ms at CFL 0.4 / 0.3 / 0.25 / 0.2): 0.16 /
/// 0.11 / 0.07 / 0.05 %; with the summed density 0.73 / 0.34 / 0.38 /
/// 0.08 % (frames at 10, 20, … ms missed it: 0.07 %). So at the default
/// CFL a 0.2 % bound, and at CFL 0.25 the round-off bound of 0.1 %: what is
/// left is the integrator's, and it goes with `dt`.
#[test]
fn viscosity_only_removes_energy() {
    for (cfl, bound) in [(TimeStep::DEFAULT_CFL, 2e-3), (0.25, 1e-3)] {
        let (mut setup, particles) = collision(0.05);
        setup.time_step = TimeStep::Adaptive {
            cfl,
            max_dt: TimeStep::DEFAULT_MAX_DT,
        };
        let h = history((setup, particles), 0.3, 0.0);
        let rise = largest_rise_over(&h, 0.01);
        eprintln!("CFL {cfl}: largest rise over 10 ms {:.3} %", 100.0 * rise);
        assert!(
            rise <= bound,
            "CFL {cfl}: total energy rose {rise} over 10 ms"
        );
        let (first, last) = (h[0].1, h[h.len() - 1].1);
        assert!(last < first, "viscosity removed nothing");
    }
}

#[test]
fn the_paper_model_gains_energy_and_that_is_recorded() {
    // Müller 2003 exactly: poly6 density, spiky gradient, (p_i + p_j)/2ρ_j.
    // Not asserted small: it is what the paper's model does. Measured
    // before kernels were a choice: kinetic energy +34 %.
    let (mut setup, particles) = collision(0.0);
    setup.model = ModelPreset::Muller2003.model();
    let gain = rise(&totals((setup, particles), 0.3, 0.01));
    eprintln!(
        "muller2003, μ = 0: total energy rises {:.1} %",
        100.0 * gain
    );
    assert!(gain > 0.05, "the paper model's gain changed: {gain}");
}

/// A 10 × 6 × 10 block 0.2 m above the floor of a closed tank.
fn drop_onto_floor(model: BoundaryModel) -> (Setup, Particles) {
    let x = samples::lattice_block([10, 6, 10], 0.02, Vec3::new(0.1, 0.2, 0.1));
    let mut setup = Setup::new(water(0.05), 0.02);
    setup.walls = Walls::new(
        eddy_solvers::Plane::tank(Vec3::ZERO, Vec3::new(0.4, 0.6, 0.4)),
        model,
    );
    (setup, Particles::at_rest(x))
}

/// Total energies every 10 ms over 0.6 s, and whether any particle was
/// ever behind a wall.
fn settle(model: BoundaryModel) -> (Vec<f64>, bool) {
    let (setup, particles) = drop_onto_floor(model);
    let (fluids, gravity, planes) = (setup.fluids(), setup.gravity, setup.walls.planes.clone());
    let mut sim = RayonBackend::new(setup, particles, Rayon::global()).unwrap();
    let masses = sim.particle_masses().to_vec();
    let (mut out, mut behind, mut next) = (Vec::new(), false, 0.0);
    while sim.time() < 0.6 {
        let (time, last) = (sim.time(), sim.last_step());
        let state = sim.read_state().unwrap();
        behind |= state
            .positions
            .iter()
            .any(|&x| planes.iter().any(|p| p.distance(x) < 0.0));
        if time >= next {
            out.push(Energy::of(state, &masses, &fluids, gravity, last).total());
            next += 0.01;
        }
        sim.step().unwrap();
    }
    (out, behind)
}

#[test]
fn walls_that_do_no_work_take_a_dropped_block_without_gaining_energy() {
    for model in [
        BoundaryModel::WallPressure { restitution: 0.0 },
        BoundaryModel::Mirror { restitution: 0.0 },
        BoundaryModel::Muller { restitution: 0.0 },
    ] {
        let (e, behind) = settle(model);
        let gain = rise(&e);
        eprintln!(
            "{model:?}: largest rise {:.2} %, end {:+.1} %",
            100.0 * gain,
            100.0 * (e[e.len() - 1] / e[0] - 1.0)
        );
        assert!(gain < 0.01, "{model:?}: total energy rose {gain}");
        // (All put a particle that crossed a wall back on it: the energy
        // above is what shows whether the walls held the fluid honestly.)
        assert!(!behind, "{model:?}: a particle got behind a wall");
    }
    // Harada's push-back as published, recorded rather than excused: it
    // leaves each particle it pushes with the velocity it gave it. Measured
    // with this (consistent, viscous) fluid: +11.4 % (+1.4 % with the
    // summed density), where the walls above never let the total rise at
    // all; with the paper's fluid model the issue that started this
    // measured +26 %.
    let (e, _) = settle(BoundaryModel::Harada {
        push_distance: 0.01,
    });
    let gain = rise(&e);
    eprintln!("Harada push-back: largest rise {:.1} %", 100.0 * gain);
    assert!(
        gain > 1e-3,
        "Harada's push-back no longer gains energy: {gain}"
    );
}

/// The power of force fields on the particles, `Σ m a_field(x)·v`, W.
fn field_power(
    state: &eddy_solvers::Particles,
    masses: &[f32],
    fields: &[eddy_solvers::ForceField],
) -> f64 {
    (0..state.len())
        .map(|k| {
            let a = eddy_solvers::hooks::field_acceleration(fields, state.positions[k]);
            f64::from(state.mass(masses, k)) * f64::from(a.dot(state.velocities[k]))
        })
        .sum()
}

/// Runs `scene` over its whole built-in run and checks, at every frame,
/// that its total energy is not above its start plus what emitters and
/// force fields brought in by more than 1 % of that: `Err` names the
/// first frame that is.
fn keeps_its_energy(name: &str, scene: &Scene) -> Result<(), String> {
    let setup = scene.setup.clone();
    let (fluids, gravity) = (setup.fluids(), setup.gravity);
    let (emitters, spacing) = (setup.emitters.clone(), setup.spacing);
    let fields = setup.fields.clone();
    let mut sim = RayonBackend::new(setup, scene.particles.clone(), Rayon::global()).unwrap();
    let masses = sim.particle_masses().to_vec();
    let energy = |sim: &mut RayonBackend| {
        let last = sim.last_step();
        Energy::of(sim.read_state().unwrap(), &masses, &fluids, gravity, last).total()
    };
    let start = energy(&mut sim);
    // What force fields (swirl's vortex) put in, counted like what
    // emitters bring: the power at each step's start times its dt.
    let mut worked = 0.0;
    let mut scale = start.abs();
    let frame = scene.output.frame_time;
    for k in 1..=scene.output.frames {
        let t = f64::from(k) * frame;
        while sim.time() < t {
            let power = if fields.is_empty() {
                0.0
            } else {
                field_power(sim.read_state().unwrap(), &masses, &fields)
            };
            worked += power * f64::from(sim.step_until(t).unwrap().dt);
        }
        let income =
            eddy_solvers::Energy::emitted(&emitters, spacing, &masses, gravity, sim.time())
                + worked;
        let now = energy(&mut sim);
        scale = scale.max(start.abs() + income.abs());
        let rise = (now - start - income) / scale;
        if rise > 0.01 {
            return Err(format!(
                "{name}: frame {k} (t = {:.3} s): total energy {now:.4} J, start {start:.4} J + emitted and worked {income:.4} J: {:+.2} %",
                sim.time(),
                100.0 * rise
            ));
        }
    }
    Ok(())
}

#[test]
fn every_builtin_scene_keeps_its_energy_over_its_whole_run() {
    for (name, _) in BUILTINS {
        keeps_its_energy(name, &Scene::load(name).unwrap()).unwrap();
    }
}

/// With the continuity density an emitter inserts each layer next to the
/// last, whose offsets were set while it stood alone: unless the offsets
/// give up what the new layer adds to their sums
/// (`physics::keep_continuity_on_insertion`), the stream's densities rise
/// with no force doing work (measured before: +7.6 % at the first frame).
#[test]
fn an_emitter_keeps_the_energy_under_the_continuity_density() {
    let mut scene = Scene::load("pour-into-tank").unwrap();
    scene.setup.model.density_form = eddy_solvers::DensityForm::Continuity;
    keeps_its_energy("pour-into-tank, continuity density", &scene).unwrap();
}

#[test]
fn internal_energy_is_the_integral_of_p_over_rho_squared() {
    // Against a midpoint quadrature of ∫ p/ρ² dρ from ρ0.
    for eos in [
        EquationOfState::Tait {
            speed_of_sound: 25.0,
            gamma: 7.0,
        },
        EquationOfState::Tait {
            speed_of_sound: 10.0,
            gamma: 1.0,
        },
        EquationOfState::Linear { stiffness: 400.0 },
    ] {
        let mut fluid = FluidParams::water();
        fluid.eos = eos;
        fluid.clamp_negative_pressure = false;
        for rho in [900.0f32, 990.0, 1000.0, 1010.0, 1100.0] {
            let n = 20_000;
            let (a, b) = (1000.0f64, f64::from(rho));
            let step = (b - a) / f64::from(n);
            let quadrature: f64 = (0..n)
                .map(|k| {
                    let r = a + (f64::from(k) + 0.5) * step;
                    f64::from(fluid.eos.pressure(r as f32, 1000.0)) / (r * r) * step
                })
                .sum();
            let closed = fluid.internal_energy(rho);
            assert!(
                (closed - quadrature).abs() <= 1e-4 * closed.abs() + 1e-9,
                "{eos:?} at {rho}: {closed} vs {quadrature}"
            );
            assert!(closed >= 0.0);
        }
        fluid.clamp_negative_pressure = true;
        assert_eq!(fluid.internal_energy(900.0), 0.0);
    }
}
