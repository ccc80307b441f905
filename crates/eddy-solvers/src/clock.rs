//! The step driver every backend shares: the step count, simulated time,
//! whether the integrator has started, the emission schedule, the pass
//! timings and the pass loop. A backend supplies only its state and "run
//! this pass" ([`Backend::run_pass`]); [`Backend::step`] is written here,
//! once.

use std::time::Instant;

use glam::Vec3;

use crate::backend::{Backend, PassTimings, StepReport};
use crate::error::{Divergence, DivergenceReason, SolverError};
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
        }
    }

    /// The clock of a run of `setup` resumed from a saved state (a
    /// checkpoint): `particles` after `steps` steps at simulated `time`,
    /// checked in place against the setup ([`Setup::validate_for`]) and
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
        setup.validate_for(
            &particles.positions,
            &particles.velocities,
            &particles.phases,
        )?;
        Ok(Clock::resumed(setup, steps, time))
    }

    /// Hands `push` every particle the emitters owe by the current time
    /// (position, velocity, fluid), and counts them as emitted.
    pub fn emit_due(&mut self, setup: &Setup, push: impl FnMut(Vec3, Vec3, u8)) {
        crate::emitter::emit_due(
            &setup.emitters,
            setup.spacing,
            self.time,
            &mut self.emitted,
            push,
        );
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

/// One step of `backend`: every planned pass in order, each timed; with no
/// particles only the time step and emission run (there is nothing else to
/// compute, and emitters may bring the first particles). Then the step
/// count and time advance to the time step's report.
pub(crate) fn step<B: Backend + ?Sized>(backend: &mut B) -> Result<StepReport, SolverError> {
    let mut report = None;
    for k in 0..backend.clock().passes.len() {
        let pass = backend.clock().passes[k];
        let start = Instant::now();
        if !backend.is_empty() || matches!(pass, Pass::TimeStep | Pass::Emit) {
            backend.run_pass(pass, &mut report)?;
        }
        backend.clock_mut().timings.record(pass, start.elapsed());
    }
    let report = report.ok_or(SolverError::NoParticles)?;
    let clock = backend.clock_mut();
    clock.step += 1;
    clock.time = report.time;
    Ok(report)
}
