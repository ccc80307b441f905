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

    /// One particle's position and velocity at the start of the step of
    /// `dt` that [`advance`](Self::advance) just took, from what it left
    /// (`x`, `v`, `half`) and the acceleration `a` it used: the step's
    /// start is the last time at which a backend's state agrees with
    /// itself (its densities and accelerations are those of the step's
    /// start positions). The velocity is the synchronised one: for the two
    /// staggered schemes the mean of the half-step velocities on either
    /// side of the start, `v(t − dt/2) + a dt/2`, second order where the
    /// staggered velocity itself (what symplectic Euler's `v` holds) is
    /// first order; for explicit Euler `v(t)` exactly. Read with the
    /// staggered velocity, a run's total energy wobbles by `O(dt)` of the
    /// energy changing form (percents at a violent contact, in proportion
    /// to `dt`); read here, by `O(dt²)`. With `dt = 0` (a state before its
    /// first step) it returns `x` and `v` as they are.
    #[inline]
    pub fn at_step_start(self, dt: f32, a: Vec3, x: Vec3, v: Vec3, half: Vec3) -> (Vec3, Vec3) {
        if dt == 0.0 {
            return (x, v);
        }
        match self {
            Integrator::ExplicitEuler => {
                let start = v - a * dt;
                (x - start * dt, start)
            }
            Integrator::SymplecticEuler => (x - v * dt, v - a * (0.5 * dt)),
            Integrator::LeapFrog => (x - half * dt, half - a * (0.5 * dt)),
        }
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

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]
    use super::*;

    /// Under a constant acceleration both staggered schemes move a
    /// particle along an exact parabola, whose velocity at the step's start
    /// is what [`Integrator::at_step_start`] returns: read there, the
    /// energy `½|v|² − a·x` of a falling particle stays put to round-off,
    /// step after step and whatever `dt`, where the staggered velocity's
    /// reading of symplectic Euler's state drifts by `a·v dt/2` (it grows as
    /// the particle speeds up).
    #[test]
    fn a_falling_particle_keeps_its_energy_read_at_the_step_start() {
        let a = Vec3::new(0.0, -9.81, 0.0);
        let energy = |x: Vec3, v: Vec3| 0.5 * f64::from(v.length_squared()) - f64::from(a.dot(x));
        for scheme in [Integrator::SymplecticEuler, Integrator::LeapFrog] {
            for dt in [1e-3f32, 1e-2] {
                let (mut x, mut v, mut half) = (Vec3::new(0.0, 10.0, 0.0), Vec3::X, Vec3::ZERO);
                let start = energy(x, v);
                let (mut worst, mut staggered) = (0.0f64, 0.0f64);
                for k in 0..100 {
                    scheme.advance(dt, a, &mut x, &mut v, &mut half, k > 0);
                    let (x0, v0) = scheme.at_step_start(dt, a, x, v, half);
                    worst = worst.max((energy(x0, v0) - start).abs());
                    staggered = staggered.max((energy(x, v) - start).abs());
                }
                // f32 round-off of x ≈ 10 m, times g, over 100 steps: up
                // to ~1e-3 J/kg, against a staggered drift of 7e-3 (dt 1
                // ms) and 0.5 J/kg (10 ms).
                assert!(worst < 3e-3, "{scheme:?}, dt {dt}: off by {worst} J/kg");
                // Leap-frog's `v` is synchronised already (exactly, for a
                // constant `a`); symplectic Euler's is the staggered one.
                if scheme == Integrator::SymplecticEuler {
                    assert!(staggered > 2.0 * worst.max(1e-3), "dt {dt}: {staggered}");
                }
            }
        }
    }

    /// Taken back from the step's end, the start position is where the
    /// step began (to round-off), for every scheme.
    #[test]
    fn the_step_start_is_where_the_step_began() {
        let a = Vec3::new(3.0, -9.81, 1.0);
        for scheme in Integrator::ALL {
            let (x0, v0) = (Vec3::new(0.5, 1.0, -0.25), Vec3::new(2.0, 0.0, -1.0));
            let (mut x, mut v, mut half) = (x0, v0, v0 - a * 5e-4);
            scheme.advance(1e-3, a, &mut x, &mut v, &mut half, true);
            let (back, _) = scheme.at_step_start(1e-3, a, x, v, half);
            assert!(
                (back - x0).length() < 1e-6,
                "{scheme:?}: {back} against {x0}"
            );
            assert_eq!(scheme.at_step_start(0.0, a, x, v, half), (x, v));
        }
    }
}
