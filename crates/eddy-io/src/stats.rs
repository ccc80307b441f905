use eddy_solvers::{DtLimit, Energy, FluidParams, LastStep, Particles, StepReport};
use glam::Vec3;

/// The statistics of one frame (a row of the CSV).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameStats {
    /// Simulated time, s.
    pub time: f64,
    /// The last step's dt, s.
    pub dt: f32,
    /// The last step's CFL number.
    pub cfl: f32,
    /// Which bound decided the last step's dt (`None` before any step).
    pub dt_limit: Option<DtLimit>,
    /// The energy budget: kinetic, potential, internal (their sum is
    /// [`Energy::total`]).
    pub energy: Energy,
    /// Mean `|ρ/ρ0 − 1|`.
    pub mean_density_error: f64,
    /// Largest `|ρ/ρ0 − 1|`.
    pub max_density_error: f64,
    /// Largest speed, m/s.
    pub max_speed: f32,
    /// Particles.
    pub particles: usize,
    /// Particles the neighbour structure dropped (bucket overflow).
    pub drops: usize,
}

impl FrameStats {
    /// Statistics of `particles` (particle mass and parameters of each
    /// fluid in `masses` and `fluids`, fluid 0 first) under `gravity` at
    /// `time`, after the step `last` (`None` before the first, and on a
    /// resumed run's first frame), the energy read at that step's start
    /// ([`Energy::of`]).
    pub fn of(
        particles: &Particles,
        masses: &[f32],
        fluids: &[FluidParams],
        gravity: Vec3,
        time: f64,
        last: Option<&StepReport>,
        drops: usize,
    ) -> Self {
        let n = particles.len();
        let errors = (0..n).map(|k| {
            let rho0 = fluids[usize::from(particles.phases[k])].rest_density;
            f64::from((particles.densities[k] / rho0 - 1.0).abs())
        });
        let (sum, max) = errors.fold((0.0, 0.0f64), |(s, m), e| (s + e, m.max(e)));
        FrameStats {
            time,
            dt: last.map_or(0.0, |r| r.dt),
            cfl: last.map_or(0.0, |r| r.cfl),
            dt_limit: last.map(|r| r.limit),
            energy: Energy::of(
                particles,
                masses,
                fluids,
                gravity,
                last.map_or(LastStep::NONE, LastStep::from),
            ),
            mean_density_error: if n > 0 { sum / n as f64 } else { 0.0 },
            max_density_error: max,
            max_speed: particles
                .velocities
                .iter()
                .map(|v| v.length())
                .fold(0.0, f32::max),
            particles: n,
            drops,
        }
    }
}
