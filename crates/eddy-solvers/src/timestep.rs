//! Time-step control: fixed, or adaptive from the CFL and force criteria.

use crate::SolverError;
use crate::params::positive;

/// How each step's `dt` is chosen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TimeStep {
    /// The same `dt` every step, in seconds.
    Fixed(f32),
    /// `dt = min(max_dt, λ h / (c + |v|max), 0.25 √(h / |a|max), 0.125 h²
    /// / ν)`: the CFL condition with the speed of sound `c`, the force
    /// criterion, and the viscous limit (Monaghan 1992; Morris et al.
    /// 1997) with `ν` the largest kinematic viscosity `μ / ρ0` times the
    /// viscous form's stiffness ([`Setup::viscous_diffusivity`](crate::Setup::viscous_diffusivity)).
    Adaptive {
        /// The CFL factor `λ` (0.4 is usual).
        cfl: f32,
        /// The largest step allowed, in seconds.
        max_dt: f32,
    },
}

/// Which bound decided a step's `dt`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum DtLimit {
    /// A fixed time step.
    Fixed,
    /// The adaptive policy's `max_dt`.
    MaxDt,
    /// The CFL condition on `c + |v|max`.
    Cfl,
    /// The force criterion `0.25 √(h / |a|max)`.
    Force,
    /// The viscous limit `0.125 h² / ν` (`ν`: see [`TimeStep::Adaptive`]).
    Viscous,
    /// Shortened to land on a frame's time
    /// ([`Backend::step_until`](crate::Backend::step_until)).
    Frame,
}

impl DtLimit {
    /// A short name, as `stats.csv` writes it.
    pub const fn name(self) -> &'static str {
        match self {
            DtLimit::Fixed => "fixed",
            DtLimit::MaxDt => "max_dt",
            DtLimit::Cfl => "cfl",
            DtLimit::Force => "force",
            DtLimit::Viscous => "viscous",
            DtLimit::Frame => "frame",
        }
    }
}

impl Default for TimeStep {
    /// Adaptive, with [`TimeStep::DEFAULT_CFL`] and [`TimeStep::DEFAULT_MAX_DT`].
    fn default() -> Self {
        TimeStep::Adaptive {
            cfl: TimeStep::DEFAULT_CFL,
            max_dt: TimeStep::DEFAULT_MAX_DT,
        }
    }
}

impl TimeStep {
    /// The adaptive policy's default CFL factor.
    pub const DEFAULT_CFL: f32 = 0.4;

    /// The adaptive policy's default largest step, s.
    pub const DEFAULT_MAX_DT: f32 = 1e-3;

    /// Checks the values.
    ///
    /// # Errors
    /// [`SolverError::InvalidParameter`].
    pub fn validate(&self) -> Result<(), SolverError> {
        match *self {
            TimeStep::Fixed(dt) => positive("dt", dt),
            TimeStep::Adaptive { cfl, max_dt } => {
                positive("cfl", cfl)?;
                positive("max_dt", max_dt)
            }
        }
    }

    /// This step's `dt` from the support radius, speed of sound, the
    /// largest speed and acceleration now and the viscous diffusivity `ν`
    /// (m²/s, 0 for none; [`Setup::viscous_diffusivity`](crate::Setup::viscous_diffusivity)).
    pub fn choose(&self, h: f32, c: f32, max_speed: f32, max_accel: f32, nu: f32) -> f32 {
        self.choose_with_limit(h, c, max_speed, max_accel, nu).0
    }

    /// [`choose`](Self::choose), and which bound decided (ties go to the
    /// first of max_dt, CFL, force, viscous).
    pub fn choose_with_limit(
        &self,
        h: f32,
        c: f32,
        max_speed: f32,
        max_accel: f32,
        nu: f32,
    ) -> (f32, DtLimit) {
        match *self {
            TimeStep::Fixed(dt) => (dt, DtLimit::Fixed),
            TimeStep::Adaptive { cfl, max_dt } => {
                let courant = cfl * h / (c + max_speed);
                let force = if max_accel > 0.0 {
                    0.25 * (h / max_accel).sqrt()
                } else {
                    f32::INFINITY
                };
                let viscous = if nu > 0.0 {
                    0.125 * h * h / nu
                } else {
                    f32::INFINITY
                };
                let mut best = (max_dt, DtLimit::MaxDt);
                for (dt, limit) in [
                    (courant, DtLimit::Cfl),
                    (force, DtLimit::Force),
                    (viscous, DtLimit::Viscous),
                ] {
                    // `min` as before: NaN never wins.
                    if dt < best.0 {
                        best = (dt, limit);
                    }
                }
                best
            }
        }
    }
}

/// The CFL number of a step: `dt (c + |v|max) / h`.
pub fn cfl_number(dt: f32, h: f32, c: f32, max_speed: f32) -> f32 {
    dt * (c + max_speed) / h
}

/// Bounds past which a step is reported as diverged.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// Largest `ρ / ρ0` allowed.
    pub max_density_ratio: f32,
    /// Largest CFL number allowed.
    pub max_cfl: f32,
    /// Largest rise of total energy allowed, as a fraction of what the run
    /// started with and was given (emitters' income counted), checked every
    /// [`ENERGY_CHECK_EVERY`](crate::ENERGY_CHECK_EVERY) steps; `None` (the
    /// default) does not watch. Not for setups with force fields or
    /// gravity along a periodic axis, which do work no budget counts.
    pub max_energy_gain: Option<f32>,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_density_ratio: 2.0,
            max_cfl: 1.0,
            max_energy_gain: None,
        }
    }
}

/// The maxima a backend measures at the time-step pass, each with the id
/// of a particle that has it. A value is NaN (or infinite) when some
/// particle's quantity is not finite, and the id is then that particle's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepMaxima {
    /// Largest `ρ / ρ0` (NaN if a density, or the pressure where the
    /// density peaks, is not finite).
    pub density_ratio: (f32, u32),
    /// Largest `|a|`, m/s².
    pub acceleration: (f32, u32),
    /// Largest `|v|`, m/s.
    pub speed: (f32, u32),
}

/// `dt` (decided by `limit`) from `time`, shortened so as not to pass
/// `landing`: the step that reaches it ends on it exactly (the returned end
/// time is `landing` itself; the `f32` step differs from it by round-off
/// only); one that would leave less than a full step before it goes half
/// the way. A step within 1/10,000 of landing keeps its `dt` to the bit
/// (a fixed step that divides the frame time stays the same step, though
/// its `f32` value and the frame time differ in their last digits).
fn land(time: f64, dt: f32, limit: DtLimit, landing: Option<f64>) -> (f32, DtLimit, f64) {
    let full = f64::from(dt);
    let Some(target) = landing.filter(|&t| t > time) else {
        return (dt, limit, time + full);
    };
    let (left, round_off) = (target - time, 1e-4 * full);
    if (left - full).abs() <= round_off {
        (dt, limit, target)
    } else if left < full {
        (left as f32, DtLimit::Frame, target)
    } else if left < 2.0 * full - round_off {
        let half = (0.5 * left) as f32;
        (half, DtLimit::Frame, time + f64::from(half))
    } else {
        (dt, limit, time + full)
    }
}

/// The time-step pass, shared by every backend: from the maxima of the
/// state (`None`: no particles yet) chooses `dt` by the setup's policy and
/// runs the divergence checks in a fixed order (non-finite density,
/// acceleration, velocity; CFL number; density ratio), at the `clock`'s
/// step and time, shortening `dt` to land on its
/// [`landing`](crate::Clock::landing) time if it has one.
///
/// # Errors
/// [`SolverError::Diverged`] naming the step, time, particle and check.
pub fn assess(
    setup: &crate::Setup,
    sound: f32,
    clock: &crate::Clock,
    maxima: Option<StepMaxima>,
) -> Result<crate::StepReport, SolverError> {
    use crate::{Divergence, DivergenceReason};
    let (step, time) = (clock.step, clock.time);
    let h = setup.h;
    let nu = setup.viscous_diffusivity();
    let diverged = |particle: u32, reason: DivergenceReason| {
        SolverError::Diverged(Box::new(Divergence {
            step: step + 1,
            time,
            particle,
            reason,
        }))
    };
    let Some(m) = maxima else {
        // Nothing to move yet (emitters not started): the policy's dt.
        let (dt, limit) = setup.time_step.choose_with_limit(h, sound, 0.0, 0.0, nu);
        let (dt, limit, end) = land(time, dt, limit, clock.landing);
        return Ok(crate::StepReport {
            limit,
            integrator: setup.integrator,
            step: step + 1,
            time: end,
            dt,
            cfl: cfl_number(dt, h, sound, 0.0),
            max_speed: 0.0,
            max_acceleration: 0.0,
            max_density_ratio: 0.0,
        });
    };
    let (ratio, at) = m.density_ratio;
    let (accel, ai) = m.acceleration;
    let (speed, vi) = m.speed;
    for (value, id, quantity) in [
        (ratio, at, "density"),
        (accel, ai, "acceleration"),
        (speed, vi, "velocity"),
    ] {
        if !value.is_finite() {
            return Err(diverged(id, DivergenceReason::NonFinite { quantity }));
        }
    }
    let (dt, limit) = setup
        .time_step
        .choose_with_limit(h, sound, speed, accel, nu);
    let (dt, limit, end) = land(time, dt, limit, clock.landing);
    let cfl = cfl_number(dt, h, sound, speed);
    let limits = setup.limits;
    if cfl > limits.max_cfl {
        let bound = limits.max_cfl;
        return Err(diverged(vi, DivergenceReason::Cfl { cfl, bound, dt }));
    }
    if ratio > limits.max_density_ratio {
        let bound = limits.max_density_ratio;
        return Err(diverged(
            at,
            DivergenceReason::DensityRatio { ratio, bound },
        ));
    }
    Ok(crate::StepReport {
        limit,
        integrator: setup.integrator,
        step: step + 1,
        time: end,
        dt,
        cfl,
        max_speed: speed,
        max_acceleration: accel,
        max_density_ratio: ratio,
    })
}
