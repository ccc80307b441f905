//! The backend seam: what every backend (serial, rayon, wgpu) offers.

use std::time::Duration;

use crate::SolverError;
use crate::clock::Clock;
use crate::pipeline::Pass;
use crate::state::Particles;

/// What one step did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepReport {
    /// The step number (the first step is 1).
    pub step: u64,
    /// Simulated time after the step, s.
    pub time: f64,
    /// The step's `dt`, s.
    pub dt: f32,
    /// Its CFL number `dt (c + |v|max) / h`.
    pub cfl: f32,
    /// Largest speed at the step's start, m/s.
    pub max_speed: f32,
    /// Largest acceleration, m/s² (wall push-back excluded).
    pub max_acceleration: f32,
    /// Largest `ρ / ρ0`.
    pub max_density_ratio: f32,
    /// Which bound decided `dt`.
    pub limit: crate::timestep::DtLimit,
    /// The scheme that takes it.
    pub integrator: crate::Integrator,
}

/// Time spent per pass, summed over steps.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PassTimings {
    entries: Vec<(Pass, Duration, u64)>,
}

impl PassTimings {
    /// Adds `elapsed` to `pass`.
    pub fn record(&mut self, pass: Pass, elapsed: Duration) {
        match self.entries.iter_mut().find(|(p, ..)| *p == pass) {
            Some((_, total, calls)) => {
                *total += elapsed;
                *calls += 1;
            }
            None => self.entries.push((pass, elapsed, 1)),
        }
    }

    /// `(pass, total time, calls)` in first-run order.
    pub fn entries(&self) -> &[(Pass, Duration, u64)] {
        &self.entries
    }

    /// Total time in the neighbour pass.
    pub fn neighbours(&self) -> Duration {
        self.entries
            .iter()
            .filter(|(p, ..)| *p == Pass::Neighbours)
            .map(|(_, d, _)| *d)
            .sum()
    }

    /// Total time in every other pass.
    pub fn physics(&self) -> Duration {
        self.entries
            .iter()
            .filter(|(p, ..)| *p != Pass::Neighbours)
            .map(|(_, d, _)| *d)
            .sum()
    }

    /// Forgets everything (e.g. after warm-up steps).
    pub fn clear(&mut self) {
        self.entries.clear();
    }
}

/// A simulation backend: steps a validated setup and reports how.
///
/// A backend supplies its state and [`run_pass`](Self::run_pass); the
/// step driver ([`step`](Self::step), in `clock.rs`) and the
/// bookkeeping ([`Clock`]) are shared, so every backend counts steps,
/// time, emission and timings alike.
pub trait Backend {
    /// The backend's name, e.g. `"serial"`.
    fn name(&self) -> &str;

    /// The run's bookkeeping: passes, step, time, emission, timings.
    fn clock(&self) -> &Clock;

    /// [`clock`](Self::clock), to update.
    fn clock_mut(&mut self) -> &mut Clock;

    /// Runs one pass of the step under way. `report` is `None` until the
    /// [`Pass::TimeStep`] pass has chosen `dt`; the passes after it read it.
    /// Called by [`step`](Self::step), in the order of [`passes`](Self::passes).
    ///
    /// # Errors
    /// [`SolverError::Diverged`] when a check fails, or the backend's own
    /// failure.
    fn run_pass(&mut self, pass: Pass, report: &mut Option<StepReport>) -> Result<(), SolverError>;

    /// Particles now (no read-back).
    fn len(&self) -> usize;

    /// Whether there are no particles now.
    fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Advances one step: every planned pass in order, each timed (see
    /// `clock.rs`).
    ///
    /// # Errors
    /// [`SolverError::Diverged`] when a check fails; the state is then that
    /// of the step's start (for NaN in the new positions, and for a gain
    /// of energy past [`Limits::max_energy_gain`](crate::Limits), of its
    /// end).
    fn step(&mut self) -> Result<StepReport, SolverError> {
        crate::clock::step(self)
    }

    /// [`step`](Self::step), never past `until`: where the time-step
    /// policy's `dt` would pass `until`, the step is shortened to end on it
    /// exactly ([`DtLimit::Frame`](crate::DtLimit::Frame)); where it would
    /// leave less than one more full step, it takes half the way, so no
    /// sliver of a step is left. Calling it until `time() == until` lands
    /// on `until` to the bit (frames at their times).
    ///
    /// # Errors
    /// As [`step`](Self::step).
    fn step_until(&mut self, until: f64) -> Result<StepReport, SolverError> {
        self.clock_mut().landing = Some(until);
        let report = self.step();
        self.clock_mut().landing = None;
        report
    }

    /// The current state (GPU backends read it back first).
    ///
    /// # Errors
    /// If reading back fails.
    fn read_state(&mut self) -> Result<&Particles, SolverError>;

    /// Time per pass so far.
    fn timings(&self) -> &PassTimings {
        &self.clock().timings
    }

    /// Forgets the timings so far.
    fn reset_timings(&mut self) {
        self.clock_mut().timings.clear();
    }

    /// The passes each step runs.
    fn passes(&self) -> &[Pass] {
        &self.clock().passes
    }

    /// Simulated time, s.
    fn time(&self) -> f64 {
        self.clock().time
    }

    /// Steps taken.
    fn steps(&self) -> u64 {
        self.clock().step
    }

    /// The step that left the current state ([`LastStep::NONE`](crate::LastStep::NONE)
    /// before the first, and after a resume): what
    /// [`Energy::of`](crate::Energy::of) needs.
    fn last_step(&self) -> crate::LastStep {
        self.clock().last_step
    }

    /// Particles the neighbour structure dropped in the last step (only
    /// Harada's buckets drop: a full voxel has no slot left).
    fn dropped(&self) -> usize {
        0
    }

    /// Particle mass of each fluid, kg (fluid 0 first).
    fn particle_masses(&self) -> &[f32];

    /// Particle mass of fluid 0, kg: the mass of every particle in a
    /// single-fluid setup.
    fn particle_mass(&self) -> f32 {
        self.particle_masses().first().copied().unwrap_or(0.0)
    }
}
