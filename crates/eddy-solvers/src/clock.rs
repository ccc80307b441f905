//! The step driver every backend shares: the step count, simulated time,
//! whether the integrator has started, the emission schedule, the pass
//! timings and the pass loop. A backend supplies only its state and "run
//! this pass" ([`Backend::run_pass`]); [`Backend::step`] is written here,
//! once.

use std::time::Instant;

use glam::Vec3;

use crate::backend::{Backend, PassTimings, StepReport};
use crate::emitter::Emitter;
use crate::energy::{Energy, LastStep};
use crate::error::{Divergence, DivergenceReason, SolverError};
use crate::params::FluidParams;
use crate::pipeline::Pass;
use crate::setup::Setup;
use crate::state::Particles;

/// A run's bookkeeping, apart from its particles.
#[derive(Debug, Clone, PartialEq)]
pub struct Clock {
    /// The passes each step runs ([`Pass::plan`]).
    pub passes: Vec<Pass>,
    /// Steps taken.
    pub step: u64,
    /// Simulated time, s.
    pub time: f64,
    /// Whether the integrator has taken its first step (leap-frog starts
    /// with a half kick).
    pub started: bool,
    /// Layers each emitter has emitted.
    pub emitted: Vec<u64>,
    /// Time per pass so far.
    pub timings: PassTimings,
    /// The total-energy watch of [`Limits::max_energy_gain`](crate::Limits), if set.
    pub energy_guard: Option<EnergyGuard>,
    /// A time the step under way must not pass (set by
    /// [`Backend::step_until`](crate::Backend::step_until) for its one
    /// step): the time-step pass shortens `dt` to land on it.
    pub landing: Option<f64>,
    /// The step that left the state ([`LastStep::NONE`] before the
    /// first step of this run or of its resumption).
    pub last_step: LastStep,
}

/// Steps between two checks of an [`EnergyGuard`] (each reads the state
/// back, which on a GPU is a copy of every particle).
pub const ENERGY_CHECK_EVERY: u64 = 10;

/// Stops a run whose total energy rises past a bound with nothing adding
/// it: every [`ENERGY_CHECK_EVERY`] steps the state's total energy
/// against the start's, emitters' income counted
/// ([`Energy::relative_change`]).
#[derive(Debug, Clone, PartialEq)]
pub struct EnergyGuard {
    bound: f32,
    masses: Vec<f32>,
    fluids: Vec<FluidParams>,
    gravity: Vec3,
    emitters: Vec<Emitter>,
    spacing: f32,
    /// The energy at the start, and when that was.
    start: Option<(Energy, f64)>,
}

impl EnergyGuard {
    fn new(setup: &Setup) -> Option<Self> {
        let bound = setup.limits.max_energy_gain?;
        Some(EnergyGuard {
            bound,
            masses: setup.particle_masses(),
            fluids: setup.fluids(),
            gravity: setup.potential_gravity(),
            emitters: setup.emitters.clone(),
            spacing: setup.spacing,
            start: None,
        })
    }

    fn energy(&self, p: &Particles, last: LastStep) -> Energy {
        Energy::of(p, &self.masses, &self.fluids, self.gravity, last)
    }

    /// Takes `p` at `time`, left by `last`, as the start.
    fn begin(&mut self, p: &Particles, time: f64, last: LastStep) {
        self.start = Some((self.energy(p, last), time));
    }

    /// The reason to stop at `p`, which the step `last` left at `time`, if
    /// its energy is past the bound. Read at the step's start
    /// ([`Energy::of`]): read with symplectic Euler's staggered velocity,
    /// `E` oscillates by `O(dt)` of the energy in the fastest motion,
    /// percents at a violent rebound, without drifting, and the watch is
    /// there to stop energy being created, not that.
    fn check(&self, p: &Particles, time: f64, last: LastStep) -> Option<(u32, DivergenceReason)> {
        let (start, t0) = self.start?;
        let emitted =
            |t| Energy::emitted(&self.emitters, self.spacing, &self.masses, self.gravity, t);
        let now = self.energy(p, last);
        let gain = now.relative_change(&start, emitted(time) - emitted(t0));
        if gain <= f64::from(self.bound) {
            return None;
        }
        let fastest = (0..p.len())
            .max_by(|&a, &b| {
                p.velocities[a]
                    .length_squared()
                    .total_cmp(&p.velocities[b].length_squared())
            })
            .map_or(0, |k| p.ids[k]);
        Some((
            fastest,
            DivergenceReason::EnergyGain {
                gain,
                bound: self.bound,
            },
        ))
    }
}

impl Clock {
    /// A run of `setup` at its start: nothing emitted yet (the layers due
    /// at time 0 are emitted when the backend is made).
    pub fn new(setup: &Setup) -> Self {
        Clock {
            emitted: vec![0; setup.emitters.len()],
            ..Clock::resumed(setup, 0, 0.0)
        }
    }

    /// A run of `setup` continued after `steps` steps at simulated `time`:
    /// the emitters' layers due by then count as emitted (emission is a
    /// function of time alone, so a resumed run emits exactly what the
    /// uninterrupted one would).
    fn resumed(setup: &Setup, steps: u64, time: f64) -> Self {
        Clock {
            passes: Pass::plan(setup),
            step: steps,
            time,
            started: steps > 0,
            emitted: crate::emitter::layers_emitted(&setup.emitters, setup.spacing, time),
            timings: PassTimings::default(),
            energy_guard: EnergyGuard::new(setup),
            landing: None,
            last_step: LastStep::NONE,
        }
    }

    /// The clock of a run of `setup` resumed from a saved state (a
    /// checkpoint): `particles` after `steps` steps at simulated `time`,
    /// checked in place against the setup ([`Setup::validate`]) and
    /// for consistency ([`Particles::check_resumable`]).
    ///
    /// # Errors
    /// The first problem with the setup or the state.
    pub fn resume(
        setup: &Setup,
        particles: &Particles,
        steps: u64,
        time: f64,
    ) -> Result<Self, SolverError> {
        particles.check_resumable(time)?;
        setup.validate(particles)?;
        let mut clock = Clock::resumed(setup, steps, time);
        if let Some(guard) = &mut clock.energy_guard {
            guard.begin(particles, time, LastStep::NONE);
        }
        Ok(clock)
    }

    /// Whether an emitter owes a layer at the current time.
    pub fn emission_due(&self, setup: &Setup) -> bool {
        crate::emitter::any_due(&setup.emitters, setup.spacing, self.time, &self.emitted)
    }

    /// Every particle the emitters owe by the current time (position,
    /// velocity, fluid), counted as emitted; `existing` (positions) and
    /// `ids` are the particles there already.
    ///
    /// # Errors
    /// A divergence ([`DivergenceReason::EmitterBlocked`], naming the
    /// particle in the way) where a new particle would land on one.
    pub fn emit_due(
        &mut self,
        setup: &Setup,
        existing: &[Vec3],
        ids: &[u32],
    ) -> Result<Vec<crate::emitter::NewParticle>, SolverError> {
        crate::emitter::emit_due(
            &setup.emitters,
            setup.spacing,
            self.time,
            &mut self.emitted,
            existing,
        )
        .map_err(|(emitter, k)| {
            let id = ids.get(k).copied().unwrap_or(k as u32);
            self.diverged(id, DivergenceReason::EmitterBlocked { emitter })
        })
    }

    /// The divergence of the step under way at `particle` (an id).
    pub fn diverged(&self, particle: u32, reason: DivergenceReason) -> SolverError {
        SolverError::Diverged(Box::new(Divergence {
            step: self.step + 1,
            time: self.time,
            particle,
            reason,
        }))
    }
}

/// Gives a new run's state the densities and pressures its positions
/// have, before the first step: the planned neighbour, density, wall
/// density and pressure passes, run once (the first step runs them again
/// on the same positions and gets the same values). Without this the
/// start state holds zeros there, and an energy budget taken at the start
/// would miss the internal energy that compression and walls hold from
/// the outset (an apparent gain that grows with the stiffness).
pub fn prime<B: Backend + ?Sized>(backend: &mut B) -> Result<(), SolverError> {
    if !backend.is_empty() {
        let mut report = None;
        for k in 0..backend.clock().passes.len() {
            let pass = backend.clock().passes[k];
            if matches!(
                pass,
                Pass::Neighbours | Pass::Density | Pass::WallDensity | Pass::Pressure
            ) {
                backend.run_pass(pass, &mut report)?;
            }
        }
    }
    // Out of the clock for the read-back (which needs the backend).
    if let Some(mut guard) = backend.clock_mut().energy_guard.take() {
        let time = backend.time();
        let last = backend.last_step();
        let read = backend
            .read_state()
            .map(|state| guard.begin(state, time, last));
        backend.clock_mut().energy_guard = Some(guard);
        read?;
    }
    Ok(())
}

/// The energy watch, at the end of a step: the state read at the step's
/// start ([`Energy::of`] with the step just taken), where positions,
/// velocities, densities and accelerations all agree. (The step count has
/// not advanced yet, so a stop names the step under way.)
fn watch_energy<B: Backend + ?Sized>(backend: &mut B, time: f64) -> Result<(), SolverError> {
    let last = backend.last_step();
    // Out of the clock for the read-back (which needs the backend).
    let guard = backend.clock_mut().energy_guard.take();
    let found = match &guard {
        Some(g) => backend.read_state().map(|state| g.check(state, time, last)),
        None => Ok(None),
    };
    backend.clock_mut().energy_guard = guard;
    match found? {
        Some((particle, reason)) => Err(backend.clock().diverged(particle, reason)),
        None => Ok(()),
    }
}

/// One step of `backend`: every planned pass in order, each timed; with no
/// particles only the time step and emission run (there is nothing else to
/// compute, and emitters may bring the first particles). Then the step
/// count and time advance to the time step's report.
pub(crate) fn step<B: Backend + ?Sized>(backend: &mut B) -> Result<StepReport, SolverError> {
    let mut report = None;
    let watch = backend.clock().energy_guard.is_some()
        && (backend.clock().step + 1).is_multiple_of(ENERGY_CHECK_EVERY)
        && !backend.is_empty();
    for k in 0..backend.clock().passes.len() {
        let pass = backend.clock().passes[k];
        let start = Instant::now();
        if !backend.is_empty() || matches!(pass, Pass::TimeStep | Pass::Emit) {
            backend.run_pass(pass, &mut report)?;
        }
        backend.clock_mut().timings.record(pass, start.elapsed());
    }
    let report = report.ok_or(SolverError::NoParticles)?;
    backend.clock_mut().last_step = LastStep::from(&report);
    if watch {
        watch_energy(backend, report.time)?;
    }
    let clock = backend.clock_mut();
    clock.step += 1;
    clock.time = report.time;
    Ok(report)
}
