//! The stiff and extreme cases of `cargo xtask stability`, each a setup
//! and how long to run it. Every case may end either way the suite
//! accepts: it survives (finite, energy bounded, no leak) or the solver
//! diagnoses it (a `SolverError` naming what is wrong); never anything
//! else.

use eddy_solvers::{
    BoundaryModel, Emitter, EquationOfState, FluidParams, Integrator, Particles, Plane, Setup,
    TimeStep, Walls, colliding_blocks,
};
use eddy_spatial::{StructureKind, samples};
use glam::Vec3;

use crate::validate::dam_break_setup;

/// One case: what to run and for how long.
pub struct Case {
    /// A short name, unique in the suite.
    pub name: String,
    /// Its family in the report.
    pub group: &'static str,
    /// The setup (the model preset is set by the runner).
    pub setup: Setup,
    /// The particles it starts from.
    pub particles: Particles,
    /// Simulated seconds to run.
    pub duration: f64,
}

/// The dam break every stiffness and step case starts from: a column
/// `a × 2a` of side `a = 0.1 m` at spacing 0.01 m, 4 spacings deep,
/// wall-pressure walls, adaptive steps (c = 20 √(2 g a) ≈ 28 m/s).
pub fn dam_break() -> (Setup, Particles) {
    dam_break_setup(0.1, 0.01)
}

/// The dam break's speed of sound.
fn sound(setup: &Setup) -> f32 {
    setup.max_speed_of_sound()
}

fn with_sound(mut setup: Setup, c: f32) -> Setup {
    if let EquationOfState::Tait { gamma, .. } = setup.fluid.eos {
        setup.fluid.eos = EquationOfState::Tait {
            speed_of_sound: c,
            gamma,
        };
    }
    setup
}

/// The longest step the CFL condition allows at rest, `λ h / c` with the
/// usual `λ = 0.4`.
pub fn cfl_limit(setup: &Setup) -> f32 {
    TimeStep::DEFAULT_CFL * setup.h / sound(setup)
}

/// Stiffness: the speed of sound ×10 and ×100 (adaptive `dt` must follow;
/// the report gives the cost), and too low (c below 3 |v|max: density
/// errors of several percent, which the report shows as the Mach number).
pub fn stiffness(quick: bool) -> Vec<Case> {
    let (base, particles) = dam_break();
    let c = sound(&base);
    let duration = if quick { 0.02 } else { 0.2 };
    let mut cases = vec![Case {
        name: "dam break, c as set".into(),
        group: "stiffness",
        setup: base.clone(),
        particles: particles.clone(),
        duration,
    }];
    // With mirror walls too: their lattice start is exactly at rest
    // density next to walls, edges and corners, where the wall table's
    // lateral average leaves it 1–2 % over (energy a stiff c magnifies).
    for mirror in [false, true] {
        for (factor, label) in [(10.0, "c ×10"), (100.0, "c ×100")] {
            let mut setup = with_sound(base.clone(), c * factor);
            if mirror {
                setup.walls.model = BoundaryModel::Mirror { restitution: 0.0 };
            }
            cases.push(Case {
                name: format!(
                    "dam break, {label}{}",
                    if mirror { ", mirror walls" } else { "" }
                ),
                group: "stiffness",
                setup,
                particles: particles.clone(),
                duration: if quick {
                    0.004
                } else {
                    duration / factor as f64 * 10.0
                },
            });
        }
    }
    cases.push(Case {
        name: "dam break, c = 4 m/s (below 3 × the fastest flow)".into(),
        group: "stiffness",
        setup: with_sound(base, 4.0),
        particles,
        duration: if quick { 0.1 } else { 0.4 },
    });
    cases
}

/// Fixed steps at 0.5, 1, 2 and 5 times the CFL limit, for every
/// integrator.
pub fn fixed_steps(quick: bool) -> Vec<Case> {
    let (base, particles) = dam_break();
    let limit = cfl_limit(&base);
    let integrators: &[Integrator] = if quick {
        &[Integrator::SymplecticEuler]
    } else {
        &Integrator::ALL
    };
    let mut cases = Vec::new();
    for &integrator in integrators {
        for factor in [0.5f32, 1.0, 2.0, 5.0] {
            let mut setup = base.clone();
            setup.integrator = integrator;
            setup.time_step = TimeStep::Fixed(factor * limit);
            cases.push(Case {
                name: format!("fixed dt = {factor} × CFL limit, {}", integrator.name()),
                group: "time step",
                setup,
                particles: particles.clone(),
                duration: if quick { 0.03 } else { 0.2 },
            });
        }
    }
    cases
}

/// A tank `[0, side]³` with wall-pressure walls.
fn tank(side: f32) -> Walls {
    Walls::new(
        Plane::tank(Vec3::ZERO, Vec3::splat(side)),
        BoundaryModel::WallPressure { restitution: 0.0 },
    )
}

/// The extreme scenes.
pub fn extreme(quick: bool) -> Vec<Case> {
    let dx = 0.02f32;
    let short = |full: f64| if quick { full / 5.0 } else { full };
    let mut cases = Vec::new();

    // A drop hitting a pool at 20 m/s (c = 40 m/s: Mach 0.5).
    {
        let mut x = samples::lattice_block([20, 6, 20], dx, Vec3::ZERO);
        let pool = x.len();
        x.extend(samples::lattice_block(
            [6, 6, 6],
            dx,
            Vec3::new(0.14, 0.3, 0.14),
        ));
        let mut setup = Setup::new(FluidParams::water(), dx);
        let velocities = (0..x.len())
            .map(|k| {
                if k < pool {
                    Vec3::ZERO
                } else {
                    Vec3::new(0.0, -20.0, 0.0)
                }
            })
            .collect();
        let particles = Particles::new(x, velocities);
        setup.walls = tank(0.4);
        cases.push(Case {
            name: "a drop hits a pool at 20 m/s".into(),
            group: "extreme",
            setup,
            particles,
            duration: short(0.05),
        });
    }
    // Two blocks colliding at 50 m/s (±25 m/s, c = 25 m/s: Mach 1 each).
    {
        let (setup, mut particles) = colliding_blocks(8);
        for v in &mut particles.velocities {
            *v *= 12.5;
        }
        cases.push(Case {
            name: "two blocks collide at 50 m/s".into(),
            group: "extreme",
            setup,
            particles,
            duration: short(0.02),
        });
    }
    // Water under air-like fluid of a thousandth its density.
    {
        let mut x = samples::lattice_block([10, 5, 10], dx, Vec3::ZERO);
        let water = x.len();
        x.extend(samples::lattice_block(
            [10, 5, 10],
            dx,
            Vec3::new(0.0, 0.1, 0.0),
        ));
        let mut setup = Setup::new(FluidParams::water(), dx);
        let mut air = FluidParams::water();
        air.rest_density = 1.0;
        setup.more_fluids = vec![air];
        let mut particles = Particles::at_rest(x);
        particles.phases = (0..particles.len()).map(|k| u8::from(k >= water)).collect();
        setup.walls = tank(0.2);
        cases.push(Case {
            name: "two fluids, density ratio 1 : 1000".into(),
            group: "extreme",
            setup,
            particles,
            duration: short(0.1),
        });
    }
    // Viscosity high enough that the viscous limit sets dt.
    {
        let mut fluid = FluidParams::water();
        fluid.viscosity = 1000.0;
        let mut setup = Setup::new(fluid, dx);
        let particles = Particles::at_rest(samples::lattice_block([10, 10, 10], dx, Vec3::ZERO));
        setup.walls = tank(0.4);
        cases.push(Case {
            name: "viscosity 1000 Pa·s (the viscous limit sets dt)".into(),
            group: "extreme",
            setup,
            particles,
            duration: short(0.02),
        });
    }
    // All particles at one point.
    {
        let mut setup = Setup::new(FluidParams::water(), dx);
        let particles = Particles::at_rest(vec![Vec3::splat(0.1); 64]);
        setup.walls = tank(0.2);
        cases.push(Case {
            name: "64 particles at one point".into(),
            group: "extreme",
            setup,
            particles,
            duration: short(0.05),
        });
    }
    // Exactly overlapping blocks.
    {
        let block = samples::lattice_block([6, 6, 6], dx, Vec3::splat(0.04));
        let mut x = block.clone();
        x.extend(block);
        let mut setup = Setup::new(FluidParams::water(), dx);
        let particles = Particles::at_rest(x);
        setup.walls = tank(0.2);
        cases.push(Case {
            name: "two blocks exactly overlapping".into(),
            group: "extreme",
            setup,
            particles,
            duration: short(0.05),
        });
    }
    // One particle, and none.
    {
        let mut setup = Setup::new(FluidParams::water(), dx);
        let particles = Particles::at_rest(vec![Vec3::splat(0.1)]);
        setup.walls = tank(0.2);
        cases.push(Case {
            name: "one particle".into(),
            group: "extreme",
            setup,
            particles,
            duration: short(0.2),
        });
        let mut none = Setup::new(FluidParams::water(), dx);
        let particles = Particles::at_rest(Vec::new());
        none.walls = tank(0.2);
        cases.push(Case {
            name: "zero particles".into(),
            group: "extreme",
            setup: none,
            particles,
            duration: short(0.05),
        });
    }
    // A sparse scene 10⁵ m wide, with every structure (no gravity: two
    // blocks at rest, far apart).
    for kind in StructureKind::ALL {
        let mut x = samples::lattice_block([5, 5, 5], dx, Vec3::ZERO);
        x.extend(samples::lattice_block(
            [5, 5, 5],
            dx,
            Vec3::new(1e5, 0.0, 0.0),
        ));
        let mut setup = Setup::new(FluidParams::water(), dx);
        let particles = Particles::at_rest(x);
        setup.gravity = Vec3::ZERO;
        setup.neighbours = kind;
        cases.push(Case {
            name: format!("sparse, 10⁵ m wide, {}", kind.name()),
            group: "extreme",
            setup,
            particles,
            duration: short(0.02),
        });
    }
    // Sparse within f32's reach: two blocks 1 km apart along the diagonal,
    // which dense structures cannot cover within their memory budget.
    for kind in StructureKind::ALL {
        let mut x = samples::lattice_block([5, 5, 5], dx, Vec3::ZERO);
        x.extend(samples::lattice_block([5, 5, 5], dx, Vec3::splat(1000.0)));
        let mut setup = Setup::new(FluidParams::water(), dx);
        let particles = Particles::at_rest(x);
        setup.gravity = Vec3::ZERO;
        setup.neighbours = kind;
        cases.push(Case {
            name: format!("sparse, 1 km apart, {}", kind.name()),
            group: "extreme",
            setup,
            particles,
            duration: short(0.02),
        });
    }
    // An emitter that fills a small tank to the lid.
    {
        let mut setup = Setup::new(FluidParams::water(), dx);
        let particles = Particles::at_rest(Vec::new());
        setup.walls = tank(0.16);
        setup.emitters = vec![Emitter {
            position: Vec3::new(0.08, 0.14, 0.08),
            direction: Vec3::NEG_Y,
            speed: 1.5,
            radius: 0.05,
            start: 0.0,
            duration: f32::INFINITY,
            phase: 0,
        }];
        cases.push(Case {
            name: "an emitter fills the tank to the lid".into(),
            group: "extreme",
            setup,
            particles,
            duration: if quick { 0.3 } else { 1.5 },
        });
    }
    // The tank at rest for 10 s: drift, creep, leaks.
    {
        let mut setup = Setup::new(FluidParams::water(), dx);
        let particles = Particles::at_rest(samples::lattice_block([8, 8, 8], dx, Vec3::ZERO));
        setup.walls = tank(0.16);
        cases.push(Case {
            name: "tank at rest".into(),
            group: "extreme",
            setup,
            particles,
            duration: if quick { 0.5 } else { 10.0 },
        });
    }
    // Tension with negative pressure kept: a block spread 10 % wider than
    // its spacing, in free space, pulls together; the tensile instability
    // would clump particles in pairs (the report gives the closest pair).
    {
        let mut fluid = FluidParams::water();
        fluid.clamp_negative_pressure = false;
        let mut setup = Setup::new(fluid, dx);
        let particles = Particles::at_rest(samples::lattice_block([8, 8, 8], 1.1 * dx, Vec3::ZERO));
        setup.gravity = Vec3::ZERO;
        cases.push(Case {
            name: "negative pressure kept (tensile instability)".into(),
            group: "extreme",
            setup,
            particles,
            duration: short(0.1),
        });
    }
    cases
}
