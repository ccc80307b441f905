//! What "the GPU computes the same physics as the CPU" means, in numbers:
//! the comparisons and their stated f32 tolerances, used by the wgpu
//! backend's tests and by `cargo xtask conformance` alike (harness code:
//! here, not in the backend).
//!
//! - After **one step** from the same state, every particle's density and
//!   acceleration, matched by id: the sums run in another order and the
//!   GPU may fuse multiply-adds, so each differs by a few ulp of its terms.
//!   The equation of state amplifies a density round-off `δ` into an
//!   acceleration difference of about `c² δ / h`
//!   ([`Setup::acceleration_round_off`]), which in a calm, stiff scene
//!   (swirl: `c = 15 m/s`, `h = 0.02 m`, largest acceleration 11 m/s²) is
//!   1e-4 of the largest acceleration. Measured on lavapipe over every
//!   built-in scene and structure: density ≤ 3.1e-7 relative, acceleration
//!   at most 1/20 of the tolerance below (worst: tank-at-rest, 5.4e-3 m/s²
//!   against 0.11).
//! - After **100 steps** only whole-fluid quantities: SPH amplifies those
//!   ulp differences particle by particle (chaotically), but not mass,
//!   momentum, energy or mean density. Measured on lavapipe: mass exact,
//!   momentum ≤ 1.9e-3 of `M v_rms`, kinetic energy ≤ 3.5e-3 relative,
//!   mean density ≤ 1.2e-5 relative, no drops.
//!
//! The tolerances below leave a margin of 3–40× over those measurements.

use eddy_solvers::{Aggregates, LastStep, Particles, Setup};

/// One comparison: what, how far apart, and how far is allowed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Check {
    /// The quantity compared, with its unit or normalisation.
    pub quantity: &'static str,
    /// The difference found.
    pub error: f64,
    /// The most allowed.
    pub tolerance: f64,
}

impl Check {
    /// Whether the difference is within tolerance (NaN never is).
    pub fn pass(&self) -> bool {
        self.error <= self.tolerance
    }
}

/// Relative density tolerance after one step.
pub const DENSITY_RELATIVE: f64 = 1e-5;
/// Acceleration tolerance after one step: this fraction of the largest
/// acceleration of the reference state (the terms' own round-off) ...
pub const ACCELERATION_OF_LARGEST: f64 = 2e-5;
/// ... plus the acceleration that a relative density difference of this
/// much makes through the equation of state (see
/// [`Setup::acceleration_round_off`]); 4× the 2.4e-7 measured.
pub const DENSITY_ROUND_OFF: f32 = 1e-6;
/// Momentum tolerance after 100 steps, as a fraction of `M v_rms`.
pub const MOMENTUM_OF_SCALE: f64 = 1e-2;
/// Relative kinetic-energy tolerance after 100 steps.
pub const KINETIC_ENERGY_RELATIVE: f64 = 1e-2;
/// Total-energy tolerance after 100 steps, as a fraction of the energy's
/// scale (kinetic + |potential| + internal).
pub const ENERGY_OF_SCALE: f64 = 1e-3;
/// Relative mean-density tolerance after 100 steps.
pub const MEAN_DENSITY_RELATIVE: f64 = 1e-4;
/// Relative mass tolerance (f64 sums of equal masses in another order).
pub const MASS_RELATIVE: f64 = 1e-12;
/// Steps of the aggregate comparison.
pub const AGGREGATE_STEPS: usize = 100;

/// Per-particle checks after one step (`reference` from the serial
/// backend) of `setup`. A state with other ids fails every check.
pub fn one_step(setup: &Setup, reference: &Particles, gpu: &Particles) -> [Check; 2] {
    let d = reference.difference_by_id(gpu, setup.periodic.as_ref());
    let (rho, acc, largest) = d.map_or((f64::INFINITY, f64::INFINITY, 0.0), |d| {
        (d.density_relative, d.acceleration, d.largest_acceleration)
    });
    let round_off = f64::from(setup.acceleration_round_off(DENSITY_ROUND_OFF));
    [
        Check {
            quantity: "density, relative",
            error: rho,
            tolerance: DENSITY_RELATIVE,
        },
        Check {
            quantity: "acceleration, m/s²",
            error: acc,
            tolerance: ACCELERATION_OF_LARGEST * largest + round_off,
        },
    ]
}

/// The energy budget after [`AGGREGATE_STEPS`] steps: the GPU state's
/// total energy (computed as every backend's is, by
/// [`Energy::of`](eddy_solvers::Energy::of) on its state, with the step
/// that left it) against the CPU's.
pub fn energy(
    setup: &Setup,
    masses: &[f32],
    reference: (&Particles, LastStep),
    gpu: (&Particles, LastStep),
) -> Check {
    let fluids = setup.fluids();
    let of = |(p, last): (&Particles, LastStep)| {
        eddy_solvers::Energy::of(p, masses, &fluids, setup.potential_gravity(), last)
    };
    let (a, b) = (of(reference), of(gpu));
    let scale = (a.kinetic + a.potential.abs() + a.internal).max(1e-30);
    Check {
        quantity: "total energy, of its scale",
        error: (a.total() - b.total()).abs() / scale,
        tolerance: ENERGY_OF_SCALE,
    }
}

/// Whole-fluid checks after [`AGGREGATE_STEPS`] steps, with each
/// backend's drop count.
pub fn aggregates(reference: &Aggregates, gpu: &Aggregates, drops: (usize, usize)) -> [Check; 5] {
    let relative = |a: f64, b: f64| {
        if a == b {
            0.0
        } else {
            (a - b).abs() / a.abs().max(1e-30)
        }
    };
    let m = reference.mass;
    let v_rms = (2.0 * reference.kinetic_energy / m.max(1e-30)).sqrt();
    let momentum = (reference.momentum - gpu.momentum).length();
    let count = reference.particles.max(gpu.particles);
    [
        Check {
            quantity: "mass, relative",
            error: if reference.particles == gpu.particles {
                relative(m, gpu.mass)
            } else {
                f64::INFINITY
            },
            tolerance: MASS_RELATIVE,
        },
        Check {
            quantity: "momentum, of M v_rms",
            error: if momentum == 0.0 {
                0.0
            } else {
                momentum / (m * v_rms).max(1e-30)
            },
            tolerance: MOMENTUM_OF_SCALE,
        },
        Check {
            quantity: "kinetic energy, relative",
            error: relative(reference.kinetic_energy, gpu.kinetic_energy),
            tolerance: KINETIC_ENERGY_RELATIVE,
        },
        Check {
            quantity: "mean density, relative",
            error: relative(reference.mean_density, gpu.mean_density),
            tolerance: MEAN_DENSITY_RELATIVE,
        },
        Check {
            quantity: "drops, particles",
            error: drops.0.abs_diff(drops.1) as f64,
            // Orders differ after the first step, so which particles a full
            // voxel keeps can differ: 1 % of the particles, at least one.
            tolerance: (count / 100).max(1) as f64,
        },
    ]
}

/// Setups for what the built-in scenes do not cover: leap-frog and
/// explicit Euler, the linear equation of state, Monaghan's plain form with
/// Müller's viscosity, a
/// uniform field, Müller walls with leap-frog, two fluids (different
/// density, viscosity and surface tension) at once, and the kernels and
/// walls the default (consistent preset, cubic spline, wall-pressure
/// walls) does not use: the `muller2003` preset with Harada's push-back,
/// Wendland C2, spiky density with a poly6 gradient, no-slip walls, and a
/// periodic channel with particle shifting. Compared like the
/// built-in scenes, by the tests and by `cargo xtask conformance`.
pub fn variants() -> Vec<(&'static str, Setup, Particles)> {
    use eddy_solvers::{
        BoundaryModel, EquationOfState, FluidParams, ForceField, Integrator, PressureForce,
        TimeStep, Walls,
    };
    use glam::Vec3;
    let dx = 0.02;
    let block = |n: [usize; 3]| eddy_spatial::samples::lattice_block(n, dx, Vec3::splat(0.05));
    let tank = |model| {
        Walls::new(
            eddy_solvers::Plane::tank(Vec3::ZERO, Vec3::new(0.4, 0.5, 0.3)),
            model,
        )
    };
    let mut out = Vec::new();

    let mut s = Setup::new(FluidParams::water(), dx);
    let p = Particles::at_rest(block([8, 10, 6]));
    s.integrator = Integrator::LeapFrog;
    s.walls = tank(BoundaryModel::Muller { restitution: 0.5 });
    s.fields = vec![ForceField::Uniform {
        acceleration: Vec3::new(2.0, 0.0, -1.0),
    }];
    s.fluid.viscosity = 0.1;
    // No-slip floor and x walls without a wall density table.
    for p in &mut s.walls.planes {
        p.no_slip = p.normal.z == 0.0;
    }
    out.push((
        "leap-frog, Müller walls (no-slip but z), uniform field",
        s,
        p,
    ));

    let mut fluid = FluidParams::water();
    fluid.eos = EquationOfState::Linear { stiffness: 400.0 };
    fluid.viscosity = 0.5;
    let mut s = Setup::new(fluid, dx);
    let p = Particles::at_rest(block([8, 10, 6]));
    s.model.pressure_force = PressureForce::Monaghan;
    s.model.viscous_form = eddy_solvers::ViscousForm::Muller;
    // Explicit Euler gains energy every step: small steps keep it bounded
    // over the 100 compared.
    s.integrator = Integrator::ExplicitEuler;
    s.walls = tank(BoundaryModel::Harada {
        push_distance: 0.5 * dx,
    });
    s.time_step = TimeStep::Fixed(1e-4);
    out.push((
        "explicit Euler, linear EOS, Monaghan, Müller viscosity",
        s,
        p,
    ));

    let mut fluid = FluidParams::water();
    fluid.surface_tension = 0.05;
    fluid.viscosity = 0.2;
    let mut light = fluid;
    light.rest_density = 600.0;
    light.viscosity = 0.05;
    light.surface_tension = 0.02;
    let mut s = Setup::new(fluid, dx);
    let p = Particles::at_rest(block([8, 10, 6]));
    s.model.pressure_force = PressureForce::MonaghanRenormalised;
    let mut p = p;
    s.more_fluids = vec![light];
    p.phases = (0..p.len()).map(|k| u8::from(k % 3 == 0)).collect();
    s.walls = tank(BoundaryModel::Harada {
        push_distance: 0.5 * dx,
    });
    out.push(("two fluids, surface tension, renormalised", s, p));

    let mut s = Setup::new(FluidParams::water(), dx);
    let p = Particles::at_rest(block([8, 10, 6]));
    s.model = eddy_solvers::ModelPreset::Muller2003.model();
    s.walls = tank(BoundaryModel::Harada {
        push_distance: 0.5 * dx,
    });
    out.push(("muller2003 preset, Harada push-back", s, p));

    let mut s = Setup::new(FluidParams::water(), dx);
    let p = Particles::at_rest(block([8, 10, 6]));
    s.model = eddy_solvers::Model {
        density_kernel: eddy_solvers::eddy_kernels::KernelKind::WendlandC2,
        gradient_kernel: eddy_solvers::eddy_kernels::KernelKind::WendlandC2,
        ..eddy_solvers::Model::default()
    };
    s.fluid.viscosity = 0.05;
    s.walls = tank(BoundaryModel::WallPressure { restitution: 0.3 });
    for p in &mut s.walls.planes {
        p.no_slip = true;
    }
    out.push(("Wendland C2, no-slip wall-pressure walls", s, p));

    let mut s = Setup::new(FluidParams::water(), dx);
    let p = Particles::at_rest(block([8, 10, 6]));
    s.model = eddy_solvers::Model {
        density_kernel: eddy_solvers::eddy_kernels::KernelKind::Spiky,
        gradient_kernel: eddy_solvers::eddy_kernels::KernelKind::Poly6,
        ..eddy_solvers::Model::default()
    };
    s.walls = tank(BoundaryModel::WallPressure { restitution: 0.0 });
    out.push(("spiky density, poly6 gradient", s, p));

    // Mirror walls from the first step: a block in the tank's corner, so
    // that every image (faces, edges, the corner) is summed.
    let mut s = Setup::new(FluidParams::water(), dx);
    let p = Particles::at_rest(eddy_spatial::samples::lattice_block(
        [8, 10, 6],
        dx,
        Vec3::ZERO,
    ));
    s.fluid.viscosity = 0.1;
    s.walls = tank(BoundaryModel::Mirror { restitution: 0.0 });
    out.push(("mirror walls, a block in the corner", s, p));

    // A channel: periodic along x and z, a no-slip floor, driven along x.
    let mut s = Setup::new(FluidParams::water(), dx);
    let p = Particles::at_rest(eddy_spatial::samples::lattice_block(
        [10, 8, 8],
        dx,
        Vec3::ZERO,
    ));
    s.fluid.viscosity = 0.1;
    s.gravity = Vec3::new(2.0, -9.81, 0.0);
    s.walls = Walls::new(
        vec![eddy_solvers::Plane::new(Vec3::ZERO, Vec3::Y).with_no_slip(true)],
        BoundaryModel::WallPressure { restitution: 0.0 },
    );
    // (A valid box: `ok` only for the types.)
    s.periodic =
        eddy_spatial::PeriodicBox::new(Vec3::ZERO, Vec3::new(0.2, 0.0, 0.16), [true, false, true])
            .ok();
    // Particle shifting, which the floor's layers (short of a full
    // neighbourhood) skip.
    s.particle_shifting = 2.0;
    out.push((
        "periodic in x and z, no-slip floor, driven along x, particle shifting",
        s,
        p,
    ));
    out
}
