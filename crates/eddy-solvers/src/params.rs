//! The fluid's physical parameters and its equation of state.

use eddy_kernels::Real;

use crate::SolverError;

/// How pressure follows density.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum EquationOfState {
    /// Müller 2003, eq. 12: `p = k (ρ − ρ0)`, `k` the gas constant in
    /// m²/s²; the speed of sound is `√k`.
    Linear {
        /// Stiffness `k`.
        stiffness: f32,
    },
    /// Tait (Monaghan 1994; Becker & Teschner 2007), for low
    /// compressibility: `p = B ((ρ/ρ0)^γ − 1)` with `B = ρ0 c² / γ`.
    Tait {
        /// Speed of sound `c`, in m/s (about 10 × the fastest flow speed
        /// keeps density within about 1 % of rest).
        speed_of_sound: f32,
        /// Exponent `γ`, usually 7.
        gamma: f32,
    },
}

impl EquationOfState {
    /// Pressure at density `rho` for rest density `rho0`, per lane for a
    /// SIMD `R` (the same bits in every lane as for `f32`).
    #[inline]
    pub fn pressure<R: Real>(&self, rho: R, rho0: f32) -> R {
        match *self {
            EquationOfState::Linear { stiffness } => R::splat(stiffness) * (rho - R::splat(rho0)),
            EquationOfState::Tait {
                speed_of_sound,
                gamma,
            } => {
                let b = rho0 * speed_of_sound * speed_of_sound / gamma;
                R::splat(b) * (power(rho / R::splat(rho0), gamma) - R::splat(1.0))
            }
        }
    }

    /// The speed of sound at rest density, `√(dp/dρ)`.
    pub fn speed_of_sound(&self) -> f32 {
        match *self {
            EquationOfState::Linear { stiffness } => stiffness.sqrt(),
            EquationOfState::Tait { speed_of_sound, .. } => speed_of_sound,
        }
    }
}

/// `x^γ`: by binary exponentiation for whole `γ` from 1 to 16 (a few ulp,
/// and about twenty times faster than `powf`; Tait's γ is 7), else `powf`.
/// The GPU's `power` in `shaders/density.wgsl` is the same sequence of
/// multiplications, so both give the same bits.
#[inline]
pub fn power<R: Real>(x: R, gamma: f32) -> R {
    let whole = gamma.round();
    if whole == gamma && (1.0..=16.0).contains(&gamma) {
        let (mut result, mut base, mut e) = (R::splat(1.0), x, whole as u32);
        loop {
            if e & 1 != 0 {
                result = result * base;
            }
            e >>= 1;
            if e == 0 {
                return result;
            }
            base = base * base;
        }
    }
    x.powf(gamma)
}

/// How pressure becomes force.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PressureForce {
    /// Müller 2003, eq. 10: `f_i = −Σ_j m (p_i + p_j) / (2 ρ_j) ∇W_ij`.
    /// Symmetric, so momentum is conserved, but in a full neighbourhood
    /// `Σ_j V_j ∇W_ij ≈ 0` and the sum estimates only **half** the pressure
    /// gradient: at rest the pressure settles at twice the hydrostatic
    /// `ρ0 g (H − y)` (a tank test shows it). Harmless for Müller's
    /// interactive use, where the gas constant is tuned by eye.
    #[default]
    Muller,
    /// Monaghan 1992: `f_i = −ρ_i Σ_j m (p_i/ρ_i² + p_j/ρ_j²) ∇W_ij`.
    /// Symmetric and consistent in the continuum: it estimates the whole
    /// gradient. On ~30 neighbours the spiky gradient sum still
    /// underestimates it (by 5 % on a perfect lattice with `h = 2 dx`,
    /// more once particles settle out of it), so a tank at rest settles
    /// about 12 % above hydrostatic pressure.
    Monaghan,
    /// Monaghan's form with each particle's gradient renormalised: `κ_i =
    /// −⅓ Σ_j (m_j/ρ0_j) r_ij·∇W_ij` (1 for an exact gradient; the trace
    /// of Bonet & Lok's 1999 correction matrix) measures how much the sum
    /// underestimates a linear field's gradient around particle `i`, and
    /// pair `ij` is scaled by `(1/κ_i + 1/κ_j)/2` — symmetric, so momentum
    /// is still conserved. `κ` is floored at ½ so that free-surface
    /// particles, with half a neighbourhood, are not over-corrected.
    MonaghanRenormalised,
}

impl PressureForce {
    /// Every form.
    pub const ALL: [PressureForce; 3] = [
        PressureForce::Muller,
        PressureForce::Monaghan,
        PressureForce::MonaghanRenormalised,
    ];

    /// The form's name in scene files and reports.
    pub const fn name(self) -> &'static str {
        match self {
            PressureForce::Muller => "muller",
            PressureForce::Monaghan => "monaghan",
            PressureForce::MonaghanRenormalised => "monaghan-renormalised",
        }
    }

    /// The form named `name`.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|f| f.name() == name)
    }
}

/// How a particle's density follows from the particles around it.
///
/// Both are functions of the positions alone, so with one kernel for
/// density and gradient and Monaghan's force the pressure force is exactly
/// the gradient of the internal energy either defines and total energy is
/// conserved (docs/architecture.md, "Models").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum DensityForm {
    /// `ρ_i = Σ_j m_j W(r_ij)` (Müller 2003, eq. 3), `muller2003`'s. A
    /// particle at a free surface misses the fluid beyond it and reads
    /// 15–20 % below rest density at rest (its pressure clamped to zero):
    /// the top layer then carries none of its own weight, and on a lattice
    /// the layers below settle in equal pairs, the odd and even layers half
    /// a layer's weight apart (docs/validation.md).
    Summation,
    /// The continuity equation `dρ_i/dt = Σ_j m_j (v_i − v_j)·∇W(r_ij)`
    /// (Monaghan 1992, eq. 2.10), integrated exactly: for a kernel of fixed
    /// support its right side is the time derivative of the sum, so `ρ_i(t)
    /// = Σ_j m_j W(r_ij(t)) + (ρ0 − Σ_j m_j W(r_ij(t_0)))`, each particle
    /// starting at its fluid's rest density at its first step `t_0`. The
    /// bracket is [`Particles::density_offsets`](crate::Particles::density_offsets),
    /// fixed per particle: a free surface then reads rest density at rest,
    /// and a settled tank's RMS pressure error over its layers falls from
    /// 5.0 % to 0.6 % at 32 particles per unit (0.35 % with mirror walls'
    /// hydrostatic images; docs/accuracy.md). No time-integration drift (the
    /// density is never integrated step by step) and no extra pass: one
    /// addition per particle. The default (the `consistent` preset's).
    ///
    /// As with any continuity density, a particle keeps the offset of
    /// where it started: a surface particle carried into the bulk reads
    /// high and claims more room (up to the 15–20 % it lacked at the
    /// start), which conserves energy but is not diffused away. Two free
    /// surfaces that meet (colliding blocks, a stream landing in a pool)
    /// each bring their deficit as an offset and read up to 20 % above rest
    /// density on contact: they repel a little where water would merge.
    /// Measured: the colliding blocks' total energy, read at each step's
    /// start, stays within 0.24 % of its start at every step (0.74 % with
    /// the summed density: its contact is the more violent one), and the
    /// dam break's front no longer depends on the speed of sound
    /// (docs/validation.md). An emitter's new layer does not raise its
    /// neighbours' densities
    /// ([`physics::keep_continuity_on_insertion`](crate::physics::keep_continuity_on_insertion)).
    /// δ-SPH's density diffusion (Molteni & Colagrossi 2009) would relax
    /// the offsets and is not implemented.
    #[default]
    Continuity,
}

impl DensityForm {
    /// Every form.
    pub const ALL: [DensityForm; 2] = [DensityForm::Summation, DensityForm::Continuity];

    /// The form's name in scene files and reports.
    pub const fn name(self) -> &'static str {
        match self {
            DensityForm::Summation => "summation",
            DensityForm::Continuity => "continuity",
        }
    }

    /// The form named `name`.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|f| f.name() == name)
    }
}

/// How viscosity becomes force: which discrete Laplacian of the velocity
/// the viscous term `(μ/ρ_i) Σ_j V_j L(r_ij) (v_j − v_i)` uses. Both are
/// pairwise symmetric with `L ≥ 0`, so they conserve momentum and only
/// remove kinetic energy.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ViscousForm {
    /// Müller 2003, eq. 14: `L = ∇²W_viscosity(r)`, the Laplacian of
    /// Müller's viscosity kernel. Cheap and smooth, but summed over ~30
    /// neighbours it is a rough estimate of `∇²v`: a channel flow's steady
    /// profile comes out several percent fast, and the error shrinks
    /// slowly with resolution (docs/accuracy.md).
    #[default]
    Muller,
    /// Morris, Fox & Zhu 1997, eq. 8: `L = −2 r·∇W(r) / (r² + η²)` with the
    /// model's gradient kernel and `η = 0.05 h` (a tenth of the cubic
    /// spline's smoothing length, as they have it). Its continuum limit is
    /// exactly `∇²v` in any dimension (Brookshaw 1985), and it reproduces
    /// Poiseuille flow within 2 % on 40 particles across the channel. It
    /// acts over the smoothing length `h/2`, not `h`, so its explicit
    /// time-step limit is four times tighter ([`ViscousForm::stiffness`]).
    Morris,
}

impl ViscousForm {
    /// Every form.
    pub const ALL: [ViscousForm; 2] = [ViscousForm::Muller, ViscousForm::Morris];

    /// The form's name in scene files and reports.
    pub const fn name(self) -> &'static str {
        match self {
            ViscousForm::Muller => "muller",
            ViscousForm::Morris => "morris",
        }
    }

    /// The form named `name`.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|f| f.name() == name)
    }

    /// How much faster than Müller's it diffuses the shortest waves the
    /// particles carry: the viscous time-step limit is `0.125 h² / (ν
    /// stiffness)`. Morris's is the textbook `0.125 ℓ²/ν` on the smoothing
    /// length `ℓ = h/2`, hence 4 (at Müller's limit it goes unstable on a
    /// fine channel flow: measured, docs/accuracy.md).
    pub const fn stiffness(self) -> f32 {
        match self {
            ViscousForm::Muller => 1.0,
            ViscousForm::Morris => 4.0,
        }
    }

    /// Morris's `η² / h²`: keeps `L` finite for particles that meet.
    pub const MORRIS_ETA2: f32 = 0.0025;
}

/// The parameters of one fluid: a material. The resolution (`h`, the
/// spacing) and the model (kernels, pressure force) are the simulation's,
/// one for every fluid ([`Setup`](crate::Setup)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FluidParams {
    /// Rest density `ρ0`, kg/m³.
    pub rest_density: f32,
    /// Equation of state.
    pub eos: EquationOfState,
    /// Dynamic viscosity `μ` of Müller's viscosity force, Pa·s (0 = none).
    pub viscosity: f32,
    /// Surface tension coefficient `σ`, N/m (0 = none, and no colour-field pass).
    pub surface_tension: f32,
    /// `|n|` above which surface tension acts (Müller's `l`), 1/m.
    pub surface_threshold: f32,
    /// Treat negative pressures (density below rest, at free surfaces) as
    /// zero. On by default: negative pressure pulls particles together
    /// into clumps (the tensile instability).
    pub clamp_negative_pressure: bool,
    /// A background pressure `p_b`, Pa, added to every particle's
    /// pressure (after the clamp; 0 = none). For confined flows (a
    /// periodic box, a closed tank): a pressure that stays positive keeps
    /// particles from pairing where the flow's own pressure falls below
    /// the mean (the Taylor–Green vortex's cores); at a free surface it
    /// would push the fluid apart.
    pub background_pressure: f32,
}

impl Default for FluidParams {
    /// [`FluidParams::water`].
    fn default() -> Self {
        FluidParams::water()
    }
}

impl FluidParams {
    /// Water-like defaults: ρ0 = 1000, Tait with c = 40 m/s and γ = 7, no
    /// viscosity or surface tension, negative pressure clamped.
    pub const fn water() -> Self {
        FluidParams {
            rest_density: 1000.0,
            eos: EquationOfState::Tait {
                speed_of_sound: 40.0,
                gamma: 7.0,
            },
            viscosity: 0.0,
            surface_tension: 0.0,
            surface_threshold: 7.065,
            clamp_negative_pressure: true,
            background_pressure: 0.0,
        }
    }

    /// The mass of one particle for a **poly6** density sum with support
    /// `h` on a lattice of `spacing` (see
    /// [`physics::particle_mass`](crate::physics::particle_mass) for any
    /// kernel): `ρ0` divided by the poly6 sum `Σ_k W(|k| dx)` over a cubic
    /// lattice of spacing `dx`, so that a particle inside a lattice at rest
    /// has exactly the rest density (with `m = ρ0 dx³` it would be a few
    /// percent off for `h = 2 dx`, and the fluid would start under
    /// tension). Summed in f64.
    pub fn particle_mass(&self, h: f32, spacing: f32) -> f32 {
        let h64 = f64::from(h);
        let c = 315.0 / (64.0 * std::f64::consts::PI * h64.powi(9));
        let sum = lattice_sum(h, spacing, |r2| {
            if r2 < h64 * h64 {
                c * (h64 * h64 - r2).powi(3)
            } else {
                0.0
            }
        });
        (f64::from(self.rest_density) / sum) as f32
    }

    /// Pressure at density `rho`, with the clamp applied, plus the
    /// background pressure; per lane for a SIMD `R`.
    #[inline]
    pub fn pressure<R: Real>(&self, rho: R) -> R {
        let p = self.eos.pressure(rho, self.rest_density);
        let p = if self.clamp_negative_pressure {
            // `f32::max(p, 0)`: zero for NaN `p` too.
            let zero = R::splat(0.0);
            R::select(p.gt(zero), p, zero)
        } else {
            p
        };
        if self.background_pressure == 0.0 {
            // No addition: the same bits as without the option.
            p
        } else {
            p + R::splat(self.background_pressure)
        }
    }

    /// Checks every value.
    ///
    /// # Errors
    /// [`SolverError::InvalidParameter`] naming the first bad value.
    pub fn validate(&self) -> Result<(), SolverError> {
        positive("rest_density", self.rest_density)?;
        non_negative("viscosity", self.viscosity)?;
        non_negative("surface_tension", self.surface_tension)?;
        non_negative("surface_threshold", self.surface_threshold)?;
        non_negative("background_pressure", self.background_pressure)?;
        match self.eos {
            EquationOfState::Linear { stiffness } => positive("stiffness", stiffness),
            EquationOfState::Tait {
                speed_of_sound,
                gamma,
            } => {
                positive("speed_of_sound", speed_of_sound)?;
                if gamma.is_finite() && gamma >= 1.0 {
                    Ok(())
                } else {
                    Err(SolverError::InvalidParameter {
                        name: "gamma",
                        value: gamma.to_string(),
                        expected: "a finite number, at least 1 (7 for water)",
                    })
                }
            }
        }
    }
}

/// `Σ_k w(|k|² dx²)` over the cubic lattice of `spacing` within `h` of a
/// particle (itself included), in f64: what the particle mass of a density
/// kernel `w` (of `r²`) is calibrated by.
pub(crate) fn lattice_sum(h: f32, spacing: f32, w: impl Fn(f64) -> f64) -> f64 {
    let (h, dx) = (f64::from(h), f64::from(spacing));
    let reach = (h / dx).ceil() as i64;
    let mut sum = 0.0;
    for i in -reach..=reach {
        for j in -reach..=reach {
            for k in -reach..=reach {
                sum += w((i * i + j * j + k * k) as f64 * dx * dx);
            }
        }
    }
    sum
}

/// `value` must be finite and > 0.
pub(crate) fn positive(name: &'static str, value: f32) -> Result<(), SolverError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(SolverError::InvalidParameter {
            name,
            value: value.to_string(),
            expected: "a finite number greater than zero",
        })
    }
}

/// `value` must be finite and ≥ 0.
pub(crate) fn non_negative(name: &'static str, value: f32) -> Result<(), SolverError> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(SolverError::InvalidParameter {
            name,
            value: value.to_string(),
            expected: "a finite number, zero or more",
        })
    }
}

#[cfg(test)]
mod tests {
    use super::power;

    /// Binary exponentiation against `f64` powers: within a few ulp.
    #[test]
    fn power_matches_f64_pow() {
        for gamma in [1.0f32, 2.0, 3.0, 7.0, 16.0, 7.5, 0.5] {
            for k in 0..=200 {
                let x = 0.5 + k as f32 * 0.0075;
                let truth = f64::from(x).powf(f64::from(gamma));
                let got = f64::from(power(x, gamma));
                assert!(
                    ((got - truth) / truth).abs() < 1e-6,
                    "{x}^{gamma}: {got} vs {truth}"
                );
            }
        }
    }
}
