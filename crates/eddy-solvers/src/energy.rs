//! The energy budget of a state: kinetic, gravitational potential and the
//! equation of state's internal energy. Their sum is the first diagnostic
//! of every run: without emitters, and with walls that do no work, it may
//! fall (viscosity, wall restitution), never rise.

use glam::Vec3;

use crate::integrate::Integrator;
use crate::params::{EquationOfState, FluidParams};
use crate::state::Particles;

/// The step that left a state, which [`Energy::of`] needs to read the
/// state's energy at that step's start
/// ([`Integrator::at_step_start`]); [`Backend::last_step`](crate::Backend::last_step)
/// gives it.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LastStep {
    /// The scheme that took it.
    pub integrator: Integrator,
    /// Its `dt`, s: 0 where there was none (a run's start, or a state
    /// resumed from a checkpoint, whose step is not saved), and the state
    /// is read as it stands.
    pub dt: f32,
}

impl LastStep {
    /// No step: the state is read as it stands.
    pub const NONE: LastStep = LastStep {
        integrator: Integrator::SymplecticEuler,
        dt: 0.0,
    };
}

impl From<&crate::StepReport> for LastStep {
    fn from(r: &crate::StepReport) -> Self {
        LastStep {
            integrator: r.integrator,
            dt: r.dt,
        }
    }
}

/// The energy of a state, J, summed in f64.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Energy {
    /// `Σ ½ m |v|²`.
    pub kinetic: f64,
    /// `Σ −m g·x`: gravitational potential energy relative to the origin.
    pub potential: f64,
    /// `Σ m e(ρ)`, with `e(ρ) = ∫_{ρ0}^{ρ} p(ρ')/ρ'² dρ'` the specific
    /// internal energy of the equation of state
    /// ([`FluidParams::internal_energy`]).
    pub internal: f64,
}

impl Energy {
    /// The energy emitters have brought in by time `t`, J: each
    /// particle's `½ m |v|² − m g·x` as its layer leaves the nozzle
    /// (emission depends on time alone, so this is a function of `t`).
    /// What a run's total energy may gain from emitters.
    pub fn emitted(
        emitters: &[crate::Emitter],
        spacing: f32,
        masses: &[f32],
        gravity: Vec3,
        t: f64,
    ) -> f64 {
        let g = gravity.as_dvec3();
        emitters
            .iter()
            .map(|e| {
                let m = f64::from(masses.get(usize::from(e.phase)).copied().unwrap_or(0.0));
                let speed = f64::from(e.speed);
                let layer = e.layer(spacing);
                (0..e.layers_due(spacing, t))
                    .map(|k| {
                        let born = f64::from(e.start) + k as f64 * e.period(spacing);
                        e.layer_positions(spacing, k, born, &layer)
                            .iter()
                            .map(|x| m * (0.5 * speed * speed - g.dot(x.as_dvec3())))
                            .sum::<f64>()
                    })
                    .sum::<f64>()
            })
            .sum()
    }

    /// The energy of `particles` at the start of the step `last` that
    /// left them: each fluid's particle mass in `masses` and parameters in
    /// `fluids` (fluid 0 first), under `gravity`. The densities a state
    /// holds are those of its last step's start positions (what its
    /// pressures and accelerations were computed from), so the positions
    /// and velocities are taken back to that time too
    /// ([`Integrator::at_step_start`]): read otherwise, the total wobbles
    /// in proportion to `dt` wherever energy changes form quickly. (Müller
    /// walls' reflection and particle shifting move a particle after its
    /// step, which that rewinding does not undo: an error of their
    /// displacement's potential energy.)
    pub fn of(
        particles: &Particles,
        masses: &[f32],
        fluids: &[FluidParams],
        gravity: Vec3,
        last: LastStep,
    ) -> Self {
        let g = gravity.as_dvec3();
        let mut e = Energy::default();
        for k in 0..particles.len() {
            let phase = usize::from(particles.phases[k]);
            let m = f64::from(masses[phase]);
            let (x, v) = last.integrator.at_step_start(
                last.dt,
                particles.accelerations[k],
                particles.positions[k],
                particles.velocities[k],
                particles.half_velocities[k],
            );
            e.kinetic += 0.5 * m * v.as_dvec3().length_squared();
            e.potential -= m * g.dot(x.as_dvec3());
            e.internal += m * fluids[phase].internal_energy(particles.densities[k]);
        }
        e
    }

    /// Kinetic + potential + internal.
    pub fn total(&self) -> f64 {
        self.kinetic + self.potential + self.internal
    }

    /// The change of total energy from `start` to `self` beyond `income`
    /// (what emitters brought in meanwhile), as a fraction of what the run
    /// started with and was given: the start's total (or, where that is
    /// near zero, the sum of its parts' sizes) plus `|income|`. Physically
    /// it can only be zero or negative where nothing else does work.
    pub fn relative_change(&self, start: &Energy, income: f64) -> f64 {
        let size = start
            .total()
            .abs()
            .max(start.kinetic + start.potential.abs() + start.internal);
        let scale = (size + income.abs()).max(1e-30);
        (self.total() - start.total() - income) / scale
    }
}

impl EquationOfState {
    /// The specific internal energy `e(ρ) = ∫_{ρ0}^{ρ} p(ρ')/ρ'² dρ'`, J/kg,
    /// in closed form in f64: the work done compressing a unit mass from
    /// rest density to `ρ` (never negative: `p` has the sign of `ρ − ρ0`).
    /// Linear, `p = k (ρ − ρ0)`: `k (ln(ρ/ρ0) + ρ0/ρ − 1)`. Tait, `p = B
    /// ((ρ/ρ0)^γ − 1)`: `B (((ρ/ρ0)^(γ−1) − 1) / ((γ−1) ρ0) + 1/ρ − 1/ρ0)`
    /// (`γ = 1`: `B (ln(ρ/ρ0)/ρ0 + 1/ρ − 1/ρ0)`).
    pub fn internal_energy(&self, rho: f64, rho0: f64) -> f64 {
        if rho.is_nan() || rho <= 0.0 {
            return 0.0;
        }
        let ratio = rho / rho0;
        match *self {
            EquationOfState::Linear { stiffness } => {
                f64::from(stiffness) * (ratio.ln() + 1.0 / ratio - 1.0)
            }
            EquationOfState::Tait {
                speed_of_sound,
                gamma,
            } => {
                let (c, gamma) = (f64::from(speed_of_sound), f64::from(gamma));
                let b = rho0 * c * c / gamma;
                let compression = if (gamma - 1.0).abs() < 1e-9 {
                    ratio.ln() / rho0
                } else {
                    (ratio.powf(gamma - 1.0) - 1.0) / ((gamma - 1.0) * rho0)
                };
                b * (compression + 1.0 / rho - 1.0 / rho0)
            }
        }
    }
}

impl FluidParams {
    /// The specific internal energy at density `rho`, J/kg, of the pressure
    /// this fluid actually applies: [`EquationOfState::internal_energy`],
    /// and zero below rest density where negative pressure is clamped
    /// (the clamped pressure does no work there), plus the background
    /// pressure's `p_b (1/ρ0 − 1/ρ)`.
    pub fn internal_energy(&self, rho: f32) -> f64 {
        let (r, r0) = (f64::from(rho), f64::from(self.rest_density));
        let background = if self.background_pressure == 0.0 || r.is_nan() || r <= 0.0 {
            0.0
        } else {
            f64::from(self.background_pressure) * (1.0 / r0 - 1.0 / r)
        };
        if self.clamp_negative_pressure && rho <= self.rest_density {
            return background;
        }
        self.eos.internal_energy(r, r0) + background
    }
}
