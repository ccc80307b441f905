//! The rayon backend is the serial backend, scheduled differently: every
//! bit of the state agrees after 50 dam-break steps, for 1, 2 and 4
//! threads, and with every neighbour structure.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use eddy_rayon::{Rayon, RayonBackend};
use eddy_solvers::{Backend, Particles, Serial, SerialBackend, Setup, dam_break_benchmark};
use eddy_spatial::StructureKind;

/// A dam break big enough that every pass runs in parallel (over the
/// executor's serial cut-off), with viscosity and surface tension on so
/// that every force pass is exercised.
fn scene(kind: StructureKind) -> Setup {
    let (mut setup, _) = dam_break_benchmark(12);
    setup.neighbours = kind;
    setup.fluid.viscosity = 0.1;
    setup.fluid.surface_tension = 0.0728;
    setup
}

/// The particles the dam break starts from (3,456).
fn start() -> Particles {
    dam_break_benchmark(12).1
}

fn run(mut backend: impl Backend, steps: usize) -> Particles {
    for _ in 0..steps {
        backend.step().unwrap();
    }
    backend.read_state().unwrap().clone()
}

fn assert_bitwise(a: &Particles, b: &Particles, what: &str) {
    let bits = |v: &[glam::Vec3]| {
        v.iter()
            .flat_map(|p| p.to_array().map(f32::to_bits))
            .collect::<Vec<_>>()
    };
    assert_eq!(a.ids, b.ids, "{what}: ids");
    assert_eq!(bits(&a.positions), bits(&b.positions), "{what}: positions");
    assert_eq!(
        bits(&a.velocities),
        bits(&b.velocities),
        "{what}: velocities"
    );
    assert_eq!(
        bits(&a.accelerations),
        bits(&b.accelerations),
        "{what}: accelerations"
    );
    let scalar = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(
        scalar(&a.densities),
        scalar(&b.densities),
        "{what}: densities"
    );
    assert_eq!(
        scalar(&a.pressures),
        scalar(&b.pressures),
        "{what}: pressures"
    );
    assert_eq!(
        scalar(&a.density_offsets),
        scalar(&b.density_offsets),
        "{what}: density offsets"
    );
}

#[test]
fn rayon_is_bitwise_identical_to_serial_for_any_thread_count() {
    let serial = run(
        SerialBackend::new(scene(StructureKind::Uniform), start(), Serial).unwrap(),
        50,
    );
    for threads in [1, 2, 4] {
        let exec = Rayon::with_threads(threads).unwrap();
        let parallel = run(
            RayonBackend::new(scene(StructureKind::Uniform), start(), exec).unwrap(),
            50,
        );
        assert_bitwise(&serial, &parallel, &format!("{threads} threads"));
    }
}

#[test]
fn every_structure_is_bitwise_identical_across_backends() {
    for kind in StructureKind::ALL {
        if kind == StructureKind::BruteForce {
            continue; // O(n²) at this size; the serial tests cover it.
        }
        let serial = run(
            SerialBackend::new(scene(kind), start(), Serial).unwrap(),
            10,
        );
        let parallel = run(
            RayonBackend::new(scene(kind), start(), Rayon::with_threads(3).unwrap()).unwrap(),
            10,
        );
        assert_bitwise(&serial, &parallel, kind.name());
    }
}

#[test]
fn every_kernel_pressure_viscous_and_density_form_is_bitwise_identical_across_backends() {
    use eddy_solvers::eddy_kernels::KernelKind;
    use eddy_solvers::{BoundaryModel, Model, PressureForce};
    let forms = [
        PressureForce::Muller,
        PressureForce::Monaghan,
        PressureForce::MonaghanRenormalised,
    ];
    for (k, kernel) in KernelKind::ALL.into_iter().enumerate() {
        let mut setup = scene(StructureKind::Uniform);
        // Each kernel for density and (the next one) for the gradient, each
        // pressure form and wall model in turn.
        setup.model = Model {
            density_kernel: kernel,
            gradient_kernel: KernelKind::ALL[(k + 1) % KernelKind::ALL.len()],
            ..Model::default()
        };
        setup.model.pressure_force = forms[k % forms.len()];
        setup.model.viscous_form = eddy_solvers::ViscousForm::ALL[k % 2];
        setup.model.density_form = eddy_solvers::DensityForm::ALL[(k / 2) % 2];
        if k % 2 == 1 {
            setup.walls.model = BoundaryModel::Harada {
                push_distance: 0.5 * setup.spacing,
            };
        }
        let serial = run(
            SerialBackend::new(setup.clone(), start(), Serial).unwrap(),
            10,
        );
        let parallel = run(
            RayonBackend::new(setup, start(), Rayon::with_threads(3).unwrap()).unwrap(),
            10,
        );
        assert_bitwise(&serial, &parallel, kernel.name());
    }
}

#[test]
fn a_periodic_box_is_bitwise_identical_across_backends() {
    use eddy_spatial::PeriodicBox;
    use glam::Vec3;
    for kind in [
        StructureKind::Uniform,
        StructureKind::Hashed,
        StructureKind::Sliced,
    ] {
        // The dam break, periodic across its z walls (which go).
        let mut setup = scene(kind);
        let z: Vec<f32> = setup
            .walls
            .planes
            .iter()
            .filter(|p| p.normal.z != 0.0)
            .map(|p| p.point.z)
            .collect();
        let (lo, hi) = (
            z.iter().copied().fold(f32::MAX, f32::min),
            z.iter().copied().fold(f32::MIN, f32::max),
        );
        setup.walls.planes.retain(|p| p.normal.z == 0.0);
        // Particle shifting gathers from the neighbours too.
        if kind == StructureKind::Hashed {
            setup.particle_shifting = 2.0;
        }
        setup.periodic = Some(
            PeriodicBox::new(
                Vec3::new(0.0, 0.0, lo),
                Vec3::new(0.0, 0.0, hi),
                [false, false, true],
            )
            .unwrap(),
        );
        let serial = run(
            SerialBackend::new(setup.clone(), start(), Serial).unwrap(),
            30,
        );
        let parallel = run(
            RayonBackend::new(setup, start(), Rayon::with_threads(3).unwrap()).unwrap(),
            30,
        );
        assert_bitwise(&serial, &parallel, &format!("periodic, {}", kind.name()));
    }
}
