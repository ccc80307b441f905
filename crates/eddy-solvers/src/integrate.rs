//! Time integration of one particle.

use glam::Vec3;

/// The time integration scheme.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Integrator {
    /// Explicit (forward) Euler, as in Harada 2007: `x += v dt; v += a dt`.
    ExplicitEuler,
    /// Symplectic (semi-implicit) Euler: `v += a dt; x += v dt`. The default:
    /// first order, but it keeps energy bounded.
    #[default]
    SymplecticEuler,
    /// Leap-frog, as in Müller 2003: velocities at half steps,
    /// `v(t+dt/2) = v(t−dt/2) + a dt; x += v(t+dt/2) dt`; second order.
    LeapFrog,
}

impl Integrator {
    /// Every scheme.
    pub const ALL: [Integrator; 3] = [
        Integrator::SymplecticEuler,
        Integrator::ExplicitEuler,
        Integrator::LeapFrog,
    ];

    /// The scheme's name in scene files and reports.
    pub const fn name(self) -> &'static str {
        match self {
            Integrator::ExplicitEuler => "explicit-euler",
            Integrator::SymplecticEuler => "symplectic-euler",
            Integrator::LeapFrog => "leap-frog",
        }
    }

    /// The scheme named `name`.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|i| i.name() == name)
    }

    /// Advances one particle by `dt` under acceleration `a`.
    ///
    /// `v` is the velocity at the step's start (the one forces saw); `half`
    /// is leap-frog's half-step velocity `v(t − dt/2)`, `None` on the first
    /// step (it is then started with half a step). On return `v` estimates
    /// the velocity at the new time and `half` holds `v(t + dt/2)`.
    #[inline]
    pub fn advance(
        self,
        dt: f32,
        a: Vec3,
        x: &mut Vec3,
        v: &mut Vec3,
        half: &mut Vec3,
        started: bool,
    ) {
        match self {
            Integrator::ExplicitEuler => {
                *x += *v * dt;
                *v += a * dt;
            }
            Integrator::SymplecticEuler => {
                *v += a * dt;
                *x += *v * dt;
            }
            Integrator::LeapFrog => {
                let previous = if started { *half } else { *v - a * (0.5 * dt) };
                *half = previous + a * dt;
                *x += *half * dt;
                *v = *half + a * (0.5 * dt);
            }
        }
    }
}
