//! Time-step control: fixed, or adaptive from the CFL and force criteria.

use crate::SolverError;
use crate::params::positive;

/// How each step's `dt` is chosen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TimeStep {
    /// The same `dt` every step, in seconds.
    Fixed(f32),
    /// `dt = min(max_dt, λ h / (c + |v|max), 0.25 √(h / |a|max))`: the CFL
    /// condition with the speed of sound `c`, and the force criterion.
    Adaptive {
        /// The CFL factor `λ` (0.4 is usual).
        cfl: f32,
        /// The largest step allowed, in seconds.
        max_dt: f32,
    },
}

impl TimeStep {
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

    /// This step's `dt` from the support radius, speed of sound and the
    /// largest speed and acceleration now.
    pub fn choose(&self, h: f32, c: f32, max_speed: f32, max_accel: f32) -> f32 {
        match *self {
            TimeStep::Fixed(dt) => dt,
            TimeStep::Adaptive { cfl, max_dt } => {
                let courant = cfl * h / (c + max_speed);
                let force = if max_accel > 0.0 {
                    0.25 * (h / max_accel).sqrt()
                } else {
                    f32::INFINITY
                };
                max_dt.min(courant).min(force)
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
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_density_ratio: 2.0,
            max_cfl: 1.0,
        }
    }
}
