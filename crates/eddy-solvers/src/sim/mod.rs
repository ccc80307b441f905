//! The step loop, generic over the [`Executor`]: the serial reference
//! backend is `Simulation<Serial>`, the rayon backend `Simulation<Rayon>`.

use std::sync::atomic::{AtomicBool, Ordering};

use eddy_spatial::{AnyStructure, CLUSTER, Lanes, NeighbourSearch, VerletLists};
use glam::Vec3;

use crate::SolverError;
use crate::backend::{Backend, StepReport};
use crate::boundary::{self, BoundaryModel, WallWeightTable};
use crate::clock::Clock;
use crate::error::DivergenceReason;
use crate::exec::Executor;
use crate::fields::field_acceleration;
use crate::physics::{self, Cluster, Fields, Kernels, Phases, store, store3};
use crate::pipeline::Pass;
use crate::setup::Setup;
use crate::state::Particles;
use crate::timestep::{StepMaxima, assess};

mod lists;

/// A running simulation.
#[derive(Debug)]
pub struct Simulation<E: Executor> {
    exec: E,
    setup: Setup,
    particles: Particles,
    structure: AnyStructure,
    /// Where a sort step finds the cell order: `structure` must stay the
    /// one the lists were built from while they hold (see
    /// [`VerletLists::holds_for_pairs`]).
    sorter: AnyStructure,
    /// Every particle's neighbours within `h (1 + skin)`, from `structure`.
    lists: VerletLists,
    /// The step the lists were built at.
    lists_step: u64,
    kernels: Kernels,
    wall_table: Option<WallWeightTable>,
    /// The no-slip walls' `V(d)` ([`Setup::no_slip_table`]).
    no_slip_table: Option<WallWeightTable>,
    /// Step, time, emission, timings: the shared driver's.
    clock: Clock,
    /// Every fluid, fluid 0 first, and the particle mass of each.
    fluids: Vec<crate::FluidParams>,
    masses: Vec<f32>,
    rest_densities: Vec<f32>,
    /// `1 / κ` per particle (slot order), when the pressure force is renormalised.
    inverse_kappa: Vec<f32>,
    /// [`physics::muller_terms`] per particle (slot order), for Müller's
    /// pressure force.
    muller_terms: Vec<[f32; 2]>,
    /// `p / ρ²` per particle (slot order), for the Monaghan forms.
    pressure_terms: Vec<f32>,
    sound: f32,
}

impl<E: Executor> Simulation<E> {
    /// Validates `setup` and prepares the first step.
    ///
    /// # Errors
    /// The first problem with the setup.
    pub fn new(mut setup: Setup, exec: E) -> Result<Self, SolverError> {
        setup.validate()?;
        let particles = setup.take_particles();
        let clock = Clock::new(&setup);
        let mut sim = Self::with_particles(setup, exec, particles, clock)?;
        sim.emit();
        Ok(sim)
    }

    /// The simulation of a validated `setup` (whose particle arrays are
    /// dropped) from `particles` and `clock`.
    fn with_particles(
        mut setup: Setup,
        exec: E,
        particles: Particles,
        clock: Clock,
    ) -> Result<Self, SolverError> {
        drop(setup.take_particles());
        let fluid = setup.fluid;
        let fluids = setup.fluids();
        let masses = setup.particle_masses();
        let wall_table = setup.wall_table(masses[0])?;
        let no_slip_table = setup.no_slip_table(masses[0])?;
        let mut structure = AnyStructure::new(setup.neighbours);
        // Fails early on bad positions or a grid over budget.
        exec.build(
            &mut structure,
            &particles.positions,
            fluid.h * (1.0 + setup.effective_skin()),
        )?;
        Ok(Simulation {
            clock,
            kernels: Kernels::new(fluid.h, setup.model)?,
            sound: setup.max_speed_of_sound(),
            rest_densities: fluids.iter().map(|f| f.rest_density).collect(),
            inverse_kappa: Vec::new(),
            muller_terms: Vec::new(),
            pressure_terms: Vec::new(),
            fluids,
            masses,
            exec,
            setup,
            particles,
            sorter: AnyStructure::new(structure.kind()),
            structure,
            lists: VerletLists::default(),
            lists_step: 0,
            wall_table,
            no_slip_table,
        })
    }

    /// Emits every layer due by the current time (a function of time
    /// alone, so a resumed run continues the same schedule).
    fn emit(&mut self) {
        let p = &mut self.particles;
        self.clock
            .emit_due(&self.setup, |x, v, phase| p.push(x, v, phase));
    }

    /// Continues a run from a saved state (a checkpoint): `particles` after
    /// `steps` steps at simulated `time`. The setup's own particle arrays
    /// are ignored. Stepping on gives the same bits as the run that saved
    /// the state would have.
    ///
    /// # Errors
    /// As [`new`](Self::new), and [`SolverError::InvalidParameter`] if the
    /// ids are not a permutation of `0..n` or the arrays differ in length.
    pub fn resume(
        setup: Setup,
        exec: E,
        particles: Particles,
        steps: u64,
        time: f64,
    ) -> Result<Self, SolverError> {
        particles.check_resumable(time)?;
        setup.validate_for(
            &particles.positions,
            &particles.velocities,
            &particles.phases,
        )?;
        let clock = Clock::resumed(&setup, steps, time);
        Self::with_particles(setup, exec, particles, clock)
    }

    /// The neighbour structure the Verlet lists were last built from: built
    /// with support `h (1 + skin)` (see [`Setup::neighbour_skin`]) on the
    /// particles as they were then (the lists' reference positions), in
    /// their current slot order.
    pub fn structure(&self) -> &AnyStructure {
        &self.structure
    }

    /// The Verlet lists the step's neighbour passes read.
    pub fn lists(&self) -> &VerletLists {
        &self.lists
    }

    /// The state, without a read-back.
    pub fn particles(&self) -> &Particles {
        &self.particles
    }

    /// The setup (its particle arrays are empty: they moved into the state).
    pub fn setup(&self) -> &Setup {
        &self.setup
    }

    fn diverged(&self, slot: usize, reason: DivergenceReason) -> SolverError {
        let id = self.particles.ids.get(slot).copied().unwrap_or(u32::MAX);
        self.clock.diverged(id, reason)
    }

    /// Measures the step's maxima and lets [`assess`](crate::timestep::assess)
    /// choose `dt` and run the divergence checks.
    fn time_step(&self) -> Result<StepReport, SolverError> {
        let p = &self.particles;
        let n = p.len();
        let maxima = (n > 0).then(|| {
            let rest = &self.rest_densities;
            // One pass for the three maxima, a cluster's lanes at once; the
            // roots of the largest squares, once (`sqrt` is monotonic and
            // correctly rounded: the same values as the largest lengths).
            let [(ratio, at), (accel2, ai), (speed2, vi)] = self.exec.max_each_lanes(n, |c| {
                let rho = physics::cluster_lanes(n, c, |i| p.densities[i]);
                let rest = match rest.as_slice() {
                    [rest] => Lanes::splat(*rest),
                    _ => physics::cluster_lanes(n, c, |i| rest[usize::from(p.phases[i])]),
                };
                [
                    rho / rest,
                    finite_length2(physics::cluster_positions(&p.accelerations, c)),
                    finite_length2(physics::cluster_positions(&p.velocities, c)),
                ]
            });
            let (accel, speed) = (accel2.sqrt(), speed2.sqrt());
            // A non-finite pressure where the density peaks counts as a
            // non-finite density.
            let ratio = if p.pressures[at].is_finite() {
                ratio
            } else {
                f32::NAN
            };
            StepMaxima {
                density_ratio: (ratio, p.ids[at]),
                acceleration: (accel, p.ids[ai]),
                speed: (speed, p.ids[vi]),
            }
        });
        assess(
            &self.setup,
            self.sound,
            self.clock.step,
            self.clock.time,
            maxima,
        )
    }

    fn execute(&mut self, pass: Pass, report: &mut Option<StepReport>) -> Result<(), SolverError> {
        if pass == Pass::Neighbours {
            return self.neighbours();
        }
        let (k, exec) = (&self.kernels, &self.exec);
        let p = &mut self.particles;
        let s = self.lists.query(&p.positions);
        let s = &s;
        let (fluids, masses) = (&self.fluids, &self.masses);
        match pass {
            // Run above: it rebuilds what `s` borrows.
            Pass::Neighbours => {}
            Pass::Density => {
                let phases = Phases {
                    of: &p.phases,
                    mass: masses,
                    fluids,
                };
                exec.for_each_chunk(&mut p.densities, CLUSTER, |c, out| {
                    store(out, physics::density_of(&Cluster { q: s, c }, k, phases))
                });
                if fluids[0].pressure_force == crate::PressureForce::MonaghanRenormalised {
                    // Positions are fixed for the step: computed with the densities.
                    self.inverse_kappa.resize(p.len(), 1.0);
                    exec.for_each_chunk(&mut self.inverse_kappa, CLUSTER, |c, out| {
                        let g = Cluster { q: s, c };
                        store(out, physics::inverse_renormalisation_of(&g, k, phases))
                    });
                }
            }
            Pass::WallDensity => {
                if let Some(table) = &self.wall_table {
                    // The table is for fluid 0's mass; a wall of another
                    // fluid's particles weighs in proportion.
                    let (planes, x, of) = (&self.setup.walls.planes, &p.positions, &p.phases);
                    let scales: Vec<f32> = masses.iter().map(|m| m / masses[0]).collect();
                    exec.for_each_chunk(&mut p.densities, CLUSTER, |c, out| {
                        // Beyond `h` of every wall the table adds exact
                        // zeros to a positive density: skipped, same bits.
                        let lanes = physics::cluster_positions(x, c);
                        if let Some(wall) = table.density_lanes(planes, lanes) {
                            for (l, (rho, wall)) in out.iter_mut().zip(wall).enumerate() {
                                let scale = scales[usize::from(of[c * CLUSTER + l])];
                                *rho += scale * wall;
                            }
                        }
                    });
                }
            }
            Pass::Pressure => {
                let (rho, of, n) = (&p.densities, &p.phases, p.len());
                // A cluster's lanes at once where there is one fluid (the
                // same bits), else particle by particle.
                let pressure = |c: usize| match fluids.as_slice() {
                    [fluid] => fluid.pressure(physics::cluster_lanes(n, c, |i| rho[i])),
                    _ => physics::cluster_lanes(n, c, |i| {
                        fluids[usize::from(of[i])].pressure(rho[i])
                    }),
                };
                if fluids[0].pressure_force == crate::PressureForce::Muller {
                    // Müller's per-particle terms with the pressures.
                    self.muller_terms.resize(n, [0.0; 2]);
                    let terms = &mut self.muller_terms;
                    exec.for_each_chunk2(&mut p.pressures, terms, CLUSTER, |c, pr, terms| {
                        let m = match masses.as_slice() {
                            [m] => Lanes::splat(*m),
                            _ => physics::cluster_lanes(n, c, |i| masses[usize::from(of[i])]),
                        };
                        let (rho, pressure) =
                            (physics::cluster_lanes(n, c, |i| rho[i]), pressure(c));
                        store(pr, pressure);
                        let [a, b] =
                            physics::muller_terms(k, m, rho, pressure).map(|v| v.to_array());
                        for (l, t) in terms.iter_mut().enumerate() {
                            *t = [a[l], b[l]];
                        }
                    });
                } else {
                    // Monaghan's per-particle `p / ρ²` with the pressures.
                    self.pressure_terms.resize(n, 0.0);
                    let terms = &mut self.pressure_terms;
                    exec.for_each_chunk2(&mut p.pressures, terms, CLUSTER, |c, pr, terms| {
                        let (rho, pressure) =
                            (physics::cluster_lanes(n, c, |i| rho[i]), pressure(c));
                        store(pr, pressure);
                        store(terms, pressure / (rho * rho));
                    });
                }
            }
            Pass::Forces => {
                let g = self.setup.gravity;
                let f = Fields {
                    densities: &p.densities,
                    pressures: &p.pressures,
                    velocities: &p.velocities,
                    inverse_kappa: &self.inverse_kappa,
                    muller_terms: &self.muller_terms,
                    pressure_terms: &self.pressure_terms,
                };
                let phases = Phases {
                    of: &p.phases,
                    mass: masses,
                    fluids,
                };
                exec.for_each_chunk(&mut p.accelerations, CLUSTER, |c, out| {
                    store3(
                        out,
                        physics::forces_of(&Cluster { q: s, c }, k, phases, g, f),
                    )
                });
            }
            Pass::WallPressure => {
                if let Some(table) = &self.wall_table {
                    let (planes, x, of) = (&self.setup.walls.planes, &p.positions, &p.phases);
                    let (rho, pr) = (&p.densities, &p.pressures);
                    let reach = table.support();
                    exec.for_each_chunk(&mut p.accelerations, CLUSTER, |c, out| {
                        // A cluster whose lanes are all `h` from every wall
                        // has no wall term: skipped.
                        let lanes = physics::cluster_positions(x, c);
                        if !Lanes::any(!boundary::beyond_of(planes, reach, lanes)) {
                            return;
                        }
                        for (l, a) in out.iter_mut().enumerate() {
                            let i = c * CLUSTER + l;
                            let scale = masses[usize::from(of[i])] / masses[0];
                            *a += table.pressure_acceleration(planes, x[i], pr[i], rho[i], scale);
                        }
                    });
                }
            }
            Pass::WallViscosity => {
                if let Some(table) = &self.no_slip_table {
                    let (planes, x, v, of) = (
                        &self.setup.walls.planes,
                        &p.positions,
                        &p.velocities,
                        &p.phases,
                    );
                    let (rho, fluids) = (&p.densities, &self.fluids);
                    let reach = table.support();
                    exec.for_each_chunk(&mut p.accelerations, CLUSTER, |c, out| {
                        // As for the wall pressure: far clusters skipped.
                        let lanes = physics::cluster_positions(x, c);
                        if !Lanes::any(!boundary::beyond_of(planes, reach, lanes)) {
                            return;
                        }
                        for (l, a) in out.iter_mut().enumerate() {
                            let i = c * CLUSTER + l;
                            let mu = fluids[usize::from(of[i])].viscosity;
                            *a += table.viscous_acceleration(planes, x[i], v[i], rho[i], mu);
                        }
                    });
                }
            }
            Pass::SurfaceTension => {
                let rho = &p.densities;
                let phases = Phases {
                    of: &p.phases,
                    mass: masses,
                    fluids,
                };
                exec.for_each_chunk(&mut p.accelerations, CLUSTER, |c, out| {
                    let g = Cluster { q: s, c };
                    let [x, y, z] =
                        physics::surface_tension_of(&g, k, phases, rho).map(|v| v.to_array());
                    for (l, a) in out.iter_mut().enumerate() {
                        *a += Vec3::new(x[l], y[l], z[l]);
                    }
                });
            }
            Pass::ExternalFields => {
                let (fields, x) = (&self.setup.fields, &p.positions);
                exec.for_each(&mut p.accelerations, |i, a| {
                    *a += field_acceleration(fields, x[i])
                });
            }
            Pass::TimeStep => *report = Some(self.time_step()?),
            Pass::WallPushBack => {
                if let (BoundaryModel::Harada { push_distance }, Some(r)) =
                    (self.setup.walls.model, report)
                {
                    let (planes, x, dt) = (&self.setup.walls.planes, &p.positions, r.dt);
                    // A cluster's lanes at once: the same bits as `push_back`.
                    exec.for_each_chunk(&mut p.accelerations, CLUSTER, |c, out| {
                        let lanes = physics::cluster_positions(x, c);
                        let push = boundary::push_back_of(planes, push_distance, dt, lanes);
                        let [px, py, pz] = push.map(|v| v.to_array());
                        for (l, a) in out.iter_mut().enumerate() {
                            *a += Vec3::new(px[l], py[l], pz[l]);
                        }
                    });
                }
            }
            Pass::Integrate => {
                let Some(r) = report else { return Ok(()) };
                let (dt, scheme, started) = (r.dt, self.setup.integrator, self.clock.started);
                let a = &p.accelerations;
                // Set by any particle whose new position is not finite;
                // which one is reported is then found by a scan (the
                // first), whatever the schedule.
                let broken = AtomicBool::new(false);
                exec.for_each3(
                    &mut p.positions,
                    &mut p.velocities,
                    &mut p.half_velocities,
                    |i, x, v, half| {
                        scheme.advance(dt, a[i], x, v, half, started);
                        if !x.is_finite() {
                            broken.store(true, Ordering::Relaxed);
                        }
                    },
                );
                self.clock.started = true;
                if broken.into_inner() {
                    let x = &p.positions;
                    let (_, at) = self
                        .exec
                        .max(x.len(), |i| if x[i].is_finite() { 0.0 } else { f32::NAN });
                    return Err(self.diverged(
                        at,
                        DivergenceReason::NonFinite {
                            quantity: "position",
                        },
                    ));
                }
            }
            Pass::Emit => {
                // Runs after the step's time is known: emit at the new time.
                if let Some(r) = report {
                    self.clock.time = r.time;
                    self.emit();
                }
            }
            Pass::WallCollision => {
                if let Some(restitution) = self.setup.walls.model.collision_restitution() {
                    let planes = &self.setup.walls.planes;
                    exec.for_each2(&mut p.positions, &mut p.velocities, |_, x, v| {
                        boundary::collide(planes, restitution, x, v);
                    });
                }
            }
        }
        Ok(())
    }
}

/// `|v|²` per lane (`Vec3::length_squared`'s sum, `x² + y² + z²` in that
/// order), NaN where a component is not finite.
#[inline(always)]
fn finite_length2([x, y, z]: [Lanes; 3]) -> Lanes {
    let finite = x.is_finite() & y.is_finite() & z.is_finite();
    Lanes::select(finite, x * x + y * y + z * z, Lanes::splat(f32::NAN))
}

impl<E: Executor> Backend for Simulation<E> {
    fn name(&self) -> &str {
        self.exec.name()
    }

    fn clock(&self) -> &Clock {
        &self.clock
    }

    fn clock_mut(&mut self) -> &mut Clock {
        &mut self.clock
    }

    fn run_pass(&mut self, pass: Pass, report: &mut Option<StepReport>) -> Result<(), SolverError> {
        self.execute(pass, report)
    }

    fn len(&self) -> usize {
        self.particles.len()
    }

    fn read_state(&mut self) -> Result<&Particles, SolverError> {
        Ok(&self.particles)
    }

    fn dropped(&self) -> usize {
        self.structure.dropped().len()
    }

    fn particle_masses(&self) -> &[f32] {
        &self.masses
    }
}
