//! The wgpu backend against the serial reference, for every built-in scene
//! and every neighbour structure: per particle (by id) after one step,
//! whole-fluid quantities after 100 steps, within the tolerances stated in
//! `eddy_bench::conformance`. Also: divergence is an error, resume gives the
//! same bits, too many particles is a clear error.
//!
//! Without a GPU adapter these tests print that they skipped; with
//! `EDDY_REQUIRE_GPU=1` (CI, on Mesa's lavapipe) a missing adapter fails.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use eddy_bench::conformance;
use eddy_scene::{BUILTINS, Scene};
use eddy_solvers::{
    Backend, DivergenceReason, EquationOfState, Particles, Serial, SerialBackend, Setup,
    SolverError, TimeStep,
};
use eddy_spatial::StructureKind;
use eddy_wgpu::{GpuBackend, GpuContext, GpuError};

fn gpu() -> Option<GpuContext> {
    let gpu = eddy_wgpu::context_or_skip("the wgpu backend tests").unwrap()?;
    eprintln!("GPU tests on: {}", gpu.adapter_name());
    Some(gpu)
}

fn setups() -> Vec<(String, Setup, Particles)> {
    let mut out = Vec::new();
    for (name, _) in BUILTINS {
        let scene = Scene::load(name).unwrap();
        for kind in StructureKind::ALL.into_iter().filter(|k| k.on_gpu()) {
            let mut setup = scene.setup.clone();
            setup.neighbours = kind;
            out.push((
                format!("{name} / {}", kind.name()),
                setup,
                scene.particles.clone(),
            ));
        }
    }
    out
}

/// The GPU backend for `setup`, or `None`, said loudly, where lavapipe's
/// loop limit makes it refuse brute force (GpuError::LoopLimit: results
/// would be silently wrong there; hardware GPUs run every combination).
fn gpu_backend(what: &str, setup: &Setup, particles: &Particles) -> Option<GpuBackend> {
    match GpuBackend::new(setup.clone(), particles.clone(), GpuContext::new().unwrap()) {
        Err(e @ GpuError::LoopLimit { .. }) => {
            eprintln!("SKIPPED {what} on this adapter: {e}");
            None
        }
        other => Some(other.unwrap()),
    }
}

fn assert_checks(what: &str, checks: &[conformance::Check]) {
    for c in checks {
        assert!(
            c.pass(),
            "{what}: {} differs by {:e} (tolerance {:e})",
            c.quantity,
            c.error,
            c.tolerance
        );
    }
}

#[test]
fn one_step_matches_the_serial_backend_particle_by_particle() {
    let Some(_) = gpu() else { return };
    for (what, setup, particles) in setups() {
        let mut cpu = SerialBackend::new(setup.clone(), particles.clone(), Serial).unwrap();
        let Some(mut wgpu) = gpu_backend(&what, &setup, &particles) else {
            continue;
        };
        cpu.step().unwrap();
        wgpu.step().unwrap();
        let (a, b) = (
            cpu.read_state().unwrap().clone(),
            wgpu.read_state().unwrap(),
        );
        assert_eq!(a.len(), b.len(), "{what}");
        assert_checks(&what, &conformance::one_step(&setup, &a, b));
        assert_eq!(cpu.dropped(), wgpu.dropped(), "{what}: drops");
    }
}

#[test]
fn aggregates_after_100_steps_match_the_serial_backend() {
    let Some(_) = gpu() else { return };
    for (what, setup, particles) in setups() {
        let mut cpu = SerialBackend::new(setup.clone(), particles.clone(), Serial).unwrap();
        let Some(mut wgpu) = gpu_backend(&what, &setup, &particles) else {
            continue;
        };
        for _ in 0..conformance::AGGREGATE_STEPS {
            cpu.step().unwrap();
            wgpu.step().unwrap();
        }
        let masses = cpu.particle_masses().to_vec();
        assert_eq!(wgpu.particle_masses(), masses, "{what}");
        let a = cpu.read_state().unwrap().aggregates(&masses);
        let b = wgpu.read_state().unwrap().aggregates(&masses);
        let drops = (cpu.dropped(), wgpu.dropped());
        assert_checks(&what, &conformance::aggregates(&a, &b, drops));
        let steps = (cpu.last_step(), wgpu.last_step());
        let (c, g) = (cpu.read_state().unwrap(), wgpu.read_state().unwrap());
        let energy = conformance::energy(&setup, &masses, (c, steps.0), (g, steps.1));
        assert_checks(&what, &[energy]);
        // Adaptive dt follows the (slightly different) maxima.
        let drift = (cpu.time() - wgpu.time()).abs() / cpu.time();
        assert!(
            drift < 1e-3,
            "{what}: time {} vs {}",
            cpu.time(),
            wgpu.time()
        );
    }
}

#[test]
fn the_same_passes_run_as_on_the_cpu() {
    let Some(gpu) = gpu() else { return };
    let scene = Scene::load("swirl").unwrap();
    let cpu = SerialBackend::new(scene.setup.clone(), scene.particles.clone(), Serial).unwrap();
    let wgpu = GpuBackend::new(scene.setup, scene.particles, gpu).unwrap();
    assert_eq!(cpu.passes(), wgpu.passes());
}

#[test]
fn resuming_from_a_read_back_state_gives_the_same_bits() {
    let Some(gpu) = gpu() else { return };
    let scene = Scene::load("dam-break").unwrap();
    let setup = scene.setup;
    let mut whole = GpuBackend::new(setup.clone(), scene.particles, gpu).unwrap();
    for _ in 0..10 {
        whole.step().unwrap();
    }
    let saved = whole.read_state().unwrap().clone();
    let mut resumed = GpuBackend::resume(
        setup,
        GpuContext::new().unwrap(),
        saved,
        whole.steps(),
        whole.time(),
    )
    .unwrap();
    for _ in 0..10 {
        whole.step().unwrap();
        resumed.step().unwrap();
    }
    assert_eq!(whole.read_state().unwrap(), resumed.read_state().unwrap());
    assert_eq!(whole.time(), resumed.time());
}

/// Runs both backends on `setup` from the dam break's particles until they fail; returns both errors and the GPU's
/// steps done.
fn fail_both(setup: Setup, gpu: GpuContext, steps: usize) -> (SolverError, SolverError, u64) {
    let particles = Scene::load("dam-break").unwrap().particles;
    let mut cpu = SerialBackend::new(setup.clone(), particles.clone(), Serial).unwrap();
    let mut wgpu = GpuBackend::new(setup, particles, gpu).unwrap();
    let cpu_err = (0..steps)
        .find_map(|_| cpu.step().err())
        .expect("the CPU run should diverge");
    let gpu_err = (0..steps)
        .find_map(|_| match wgpu.step() {
            Ok(_) => {
                let state = wgpu.read_state().unwrap();
                assert!(state.positions.iter().all(|p| p.is_finite()), "NaN output");
                None
            }
            Err(e) => Some(e),
        })
        .expect("the GPU run should diverge");
    (cpu_err, gpu_err, wgpu.steps())
}

#[test]
fn a_stiff_setup_with_a_large_step_is_reported_never_nan() {
    let Some(gpu) = gpu() else { return };
    let mut setup = Scene::load("dam-break").unwrap().setup;
    setup.fluid.eos = EquationOfState::Linear { stiffness: 1.0e6 };
    setup.time_step = TimeStep::Fixed(5e-3);
    // First the CFL check stops it, at step 1, as on the CPU.
    let (cpu, wgpu, _) = fail_both(setup.clone(), GpuContext::new().unwrap(), 1);
    let (a, b) = (cpu.divergence().unwrap(), wgpu.divergence().unwrap());
    assert_eq!((a.step, a.reason), (b.step, b.reason));
    assert!(b.to_string().contains("smaller dt"), "{b}");
    // With the CFL check out of the way the blow-up itself is caught (by
    // the density ratio, as a non-finite number, or by the grid refusing
    // particles flown too far apart): an error either way, never NaN.
    setup.limits.max_cfl = f32::MAX;
    let (cpu, wgpu, done) = fail_both(setup, gpu, 200);
    for err in [&cpu, &wgpu] {
        assert!(
            matches!(err, SolverError::Diverged(_) | SolverError::Spatial(_)),
            "{err}"
        );
    }
    if let Some(d) = wgpu.divergence() {
        assert_eq!(d.step, done + 1);
    }
}

#[test]
fn a_non_finite_acceleration_is_an_error_naming_the_particle() {
    let Some(gpu) = gpu() else { return };
    let mut setup = Scene::load("dam-break").unwrap().setup;
    // Pressures near f32::MAX: neighbour sums overflow to ±inf, then NaN.
    setup.fluid.eos = EquationOfState::Linear { stiffness: 1e38 };
    setup.fluid.clamp_negative_pressure = false;
    setup.time_step = TimeStep::Fixed(1e-4);
    setup.limits.max_cfl = 1e30;
    let n = Scene::load("dam-break").unwrap().particles.len() as u32;
    let (cpu, wgpu, _) = fail_both(setup, gpu, 10);
    let (a, b) = (cpu.divergence().unwrap(), wgpu.divergence().unwrap());
    assert_eq!((a.step, a.reason), (b.step, b.reason), "{a} / {b}");
    assert!(
        matches!(b.reason, DivergenceReason::NonFinite { .. }),
        "{b}"
    );
    assert!(b.particle < n);
}

#[test]
fn too_many_particles_is_an_error_that_names_the_largest_count() {
    let Some(gpu) = gpu() else { return };
    let max = GpuBackend::max_particles(&gpu);
    assert!(max >= 1 << 20, "{max}");
    GpuBackend::check_particles(&gpu, max as usize).unwrap();
    let err = GpuBackend::check_particles(&gpu, max as usize + 1).unwrap_err();
    assert!(matches!(err, GpuError::TooManyParticles { max: m, .. } if m == max));
    let message = err.to_string();
    assert!(message.contains(&max.to_string()), "{message}");
    assert!(message.contains("--backend rayon"), "{message}");
}

#[test]
fn a_structure_with_no_gpu_version_is_refused_by_name() {
    let Some(gpu) = gpu() else { return };
    let scene = Scene::load("dam-break").unwrap();
    let mut setup = scene.setup.clone();
    setup.neighbours = StructureKind::Compact;
    let Err(err) = GpuBackend::new(setup, scene.particles.clone(), gpu) else {
        panic!("the compact hashed grid ran on the GPU");
    };
    assert!(matches!(err, GpuError::NotOnGpu(StructureKind::Compact)));
    let message = err.to_string();
    assert!(
        message.contains("compact hashed grid") && message.contains("--backend rayon"),
        "{message}"
    );
}

#[test]
fn no_adapter_suggests_the_rayon_backend() {
    let message = GpuError::NoAdapter("none".into()).to_string();
    assert!(message.contains("--backend rayon"), "{message}");
}

#[test]
fn batched_passes_give_the_same_bits_as_waiting_after_each() {
    let Some(gpu) = gpu() else { return };
    let Scene {
        mut setup,
        particles,
        ..
    } = Scene::load("swirl").unwrap();
    setup.neighbours = StructureKind::Sliced;
    let mut waiting = GpuBackend::new(setup.clone(), particles.clone(), gpu.clone()).unwrap();
    let mut batched = GpuBackend::new(setup, particles, gpu).unwrap();
    batched.set_pass_waits(false);
    assert_eq!(batched.name(), "wgpu (batched)");
    for _ in 0..20 {
        assert_eq!(waiting.step().unwrap(), batched.step().unwrap());
    }
    assert_eq!(waiting.read_state().unwrap(), batched.read_state().unwrap());
}

#[test]
fn every_integrator_equation_of_state_and_fluid_mix_matches_the_cpu() {
    let Some(gpu) = gpu() else { return };
    for (what, base, particles) in conformance::variants() {
        for kind in [StructureKind::Uniform, StructureKind::Buckets] {
            let mut setup = base.clone();
            setup.neighbours = kind;
            let what = format!("{what} / {}", kind.name());
            let mut cpu = SerialBackend::new(setup.clone(), particles.clone(), Serial).unwrap();
            let mut wgpu = GpuBackend::new(setup.clone(), particles.clone(), gpu.clone()).unwrap();
            assert_eq!(cpu.passes(), wgpu.passes(), "{what}");
            cpu.step().unwrap();
            wgpu.step().unwrap();
            let reference = cpu.read_state().unwrap().clone();
            assert_checks(
                &what,
                &conformance::one_step(&setup, &reference, wgpu.read_state().unwrap()),
            );
            for _ in 1..conformance::AGGREGATE_STEPS {
                cpu.step().unwrap();
                wgpu.step().unwrap();
            }
            let masses = cpu.particle_masses().to_vec();
            let a = cpu.read_state().unwrap().aggregates(&masses);
            let b = wgpu.read_state().unwrap().aggregates(&masses);
            let drops = (cpu.dropped(), wgpu.dropped());
            assert_checks(&what, &conformance::aggregates(&a, &b, drops));
            let steps = (cpu.last_step(), wgpu.last_step());
            let (c, g) = (cpu.read_state().unwrap(), wgpu.read_state().unwrap());
            let energy = conformance::energy(&setup, &masses, (c, steps.0), (g, steps.1));
            assert_checks(&what, &[energy]);
        }
    }
}

#[test]
fn brute_force_past_lavapipes_loop_limit_is_refused_there() {
    let Some(gpu) = gpu() else { return };
    let Scene {
        mut setup,
        particles,
        ..
    } = Scene::load("tank-at-rest").unwrap();
    setup.neighbours = StructureKind::BruteForce;
    let result = GpuBackend::new(setup, particles, gpu.clone());
    if gpu.is_lavapipe() {
        let Err(e) = result else {
            panic!("brute force past the loop limit ran on lavapipe")
        };
        let message = e.to_string();
        assert!(message.contains("lavapipe"), "{message}");
        assert!(message.contains("uniform"), "{message}");
    } else {
        assert!(result.is_ok(), "a hardware GPU runs it");
    }
}

/// `setup` from `particles` run `steps` steps on the serial CPU backend
/// and on `gpu`: each particle's density and continuity offset, by id, on
/// the CPU and on the GPU.
#[allow(clippy::type_complexity)]
fn densities_and_offsets_after(
    setup: &Setup,
    particles: Particles,
    gpu: GpuContext,
    steps: usize,
) -> (Vec<(f32, f32)>, Vec<(f32, f32)>) {
    let mut cpu = SerialBackend::new(setup.clone(), particles.clone(), Serial).unwrap();
    let mut wgpu = GpuBackend::new(setup.clone(), particles, gpu).unwrap();
    for _ in 0..steps {
        cpu.step().unwrap();
        wgpu.step().unwrap();
    }
    let by_id = |p: &Particles| {
        let mut out = vec![(0.0f32, 0.0f32); p.len()];
        for (k, &id) in p.ids.iter().enumerate() {
            out[id as usize] = (p.densities[k], p.density_offsets[k]);
        }
        out
    };
    (
        by_id(cpu.read_state().unwrap()),
        by_id(wgpu.read_state().unwrap()),
    )
}

/// The continuity density on the GPU: a block moving rigidly through
/// several reorders keeps every particle at rest density (the offsets are
/// gathered with their particles), its offsets as the CPU sets them; and a
/// start with particles on top of each other is refused at step 1 on both
/// backends, the summed density being measured then.
#[test]
fn the_continuity_density_travels_with_its_particles_and_guards_the_start() {
    let Some(gpu) = gpu() else { return };
    let dx = 0.02;
    let x = eddy_spatial::samples::lattice_block([6, 6, 6], dx, glam::Vec3::ZERO);
    let v = vec![glam::Vec3::new(1.0, -0.5, 0.25); x.len()];
    let mut setup = Setup::new(eddy_solvers::FluidParams::water(), dx);
    setup.gravity = glam::Vec3::ZERO;
    setup.model.density_form = eddy_solvers::DensityForm::Continuity;
    setup.sort_every = 3;
    setup.time_step = TimeStep::Fixed(2e-4);
    let particles = Particles::new(x.clone(), v);
    let (c, g) = densities_and_offsets_after(&setup, particles, gpu, 20);
    for (id, ((rho_c, off_c), (rho_g, off_g))) in c.iter().zip(&g).enumerate() {
        assert!((rho_g - 1000.0).abs() < 0.1, "particle {id}: {rho_g} kg/m³");
        assert!(
            (rho_g - rho_c).abs() < 0.05,
            "particle {id}: {rho_g} vs {rho_c}"
        );
        assert!(
            (off_g - off_c).abs() < 0.05,
            "particle {id}: offset {off_g} vs {off_c}"
        );
    }
    // Two blocks filled on top of each other.
    let mut doubled = x.clone();
    doubled.extend(x);
    setup.limits.max_density_ratio = 1.5;
    setup.fluid.viscosity = 0.0;
    let start = Particles::at_rest(doubled);
    let mut cpu = SerialBackend::new(setup.clone(), start.clone(), Serial).unwrap();
    let mut wgpu = GpuBackend::new(setup, start, GpuContext::new().unwrap()).unwrap();
    let (a, b) = (cpu.step().unwrap_err(), wgpu.step().unwrap_err());
    let (a, b) = (a.divergence().unwrap(), b.divergence().unwrap());
    // (The ratio itself may differ in its last bit.)
    assert_eq!((a.step, a.particle), (b.step, b.particle), "{a} / {b}");
    assert!(
        matches!(b.reason, DivergenceReason::DensityRatio { ratio, .. } if ratio > 1.9),
        "{b}"
    );
    assert!(b.to_string().contains("check the initial positions"), "{b}");
}

/// An emitter's stream under the continuity density: each new layer is
/// inserted within a support of the last one, whose offsets were set
/// while it stood alone, and the offsets give up what the new layer adds
/// (`physics::keep_continuity_on_insertion`, the same code on both
/// backends), so a uniform stream in free space stays at rest density
/// layer after layer (without it the older layers read up to tens of
/// percent high); the GPU's offsets are the CPU's.
#[test]
fn an_emitters_stream_keeps_rest_density_under_the_continuity_density() {
    let Some(gpu) = gpu() else { return };
    let dx = 0.02;
    let mut setup = Setup::new(eddy_solvers::FluidParams::water(), dx);
    setup.gravity = glam::Vec3::ZERO;
    setup.fluid.viscosity = 0.0;
    setup.model.density_form = eddy_solvers::DensityForm::Continuity;
    setup.time_step = TimeStep::Fixed(4e-4);
    setup.emitters.push(eddy_solvers::Emitter {
        position: glam::Vec3::ZERO,
        direction: glam::Vec3::X,
        speed: 2.0,
        radius: 0.05,
        start: 0.0,
        duration: 0.2,
        phase: 0,
    });
    let (c, g) = densities_and_offsets_after(&setup, Particles::default(), gpu, 300);
    assert_eq!(c.len(), g.len());
    assert!(c.len() > 150, "{} particles emitted", c.len());
    for (id, ((rho_c, off_c), (rho_g, off_g))) in c.iter().zip(&g).enumerate() {
        assert!(
            (rho_c - 1000.0).abs() < 0.5,
            "CPU particle {id}: {rho_c} kg/m³"
        );
        assert!(
            (rho_g - 1000.0).abs() < 0.5,
            "GPU particle {id}: {rho_g} kg/m³"
        );
        assert!(
            (off_g - off_c).abs() < 0.05,
            "particle {id}: offset {off_g} vs {off_c}"
        );
    }
}
