//! The per-particle physics of Müller et al. 2003, written once. Every CPU
//! backend calls these functions; they differ only in how they schedule
//! them (see [`Executor`](crate::Executor)). Each function gathers from the
//! neighbours of one particle and writes nothing else, so any schedule
//! gives the same bits.

use eddy_kernels::{Poly6, Spiky, Viscosity};
use eddy_spatial::Neighbours;
use glam::Vec3;

use crate::SolverError;
use crate::params::{FluidParams, PressureForce};

/// The three kernels of Müller 2003, built once for `h`.
#[derive(Debug, Clone, Copy)]
pub struct Kernels {
    /// Density and colour field.
    pub poly6: Poly6,
    /// Pressure gradient.
    pub spiky: Spiky,
    /// Viscosity Laplacian.
    pub viscosity: Viscosity,
}

impl Kernels {
    /// The kernels for support radius `h`.
    ///
    /// # Errors
    /// If `h` is out of range for `f32` constants.
    pub fn new(h: f32) -> Result<Self, SolverError> {
        Ok(Kernels {
            poly6: Poly6::new(h)?,
            spiky: Spiky::new(h)?,
            viscosity: Viscosity::new(h)?,
        })
    }
}

/// Which fluid each particle is, and each fluid's mass and parameters.
#[derive(Debug, Clone, Copy)]
pub struct Phases<'a> {
    /// Fluid index of each particle.
    pub of: &'a [u8],
    /// Particle mass of each fluid.
    pub mass: &'a [f32],
    /// Parameters of each fluid.
    pub fluids: &'a [FluidParams],
}

impl Phases<'_> {
    /// Mass of particle `i`.
    #[inline(always)]
    pub fn mass_of(&self, i: usize) -> f32 {
        self.mass[usize::from(self.of[i])]
    }

    /// Parameters of particle `i`'s fluid.
    #[inline(always)]
    pub fn fluid_of(&self, i: usize) -> &FluidParams {
        &self.fluids[usize::from(self.of[i])]
    }
}

/// The smallest gradient renormalisation `κ` used (see
/// [`PressureForce::MonaghanRenormalised`]).
pub const MIN_RENORMALISATION: f32 = 0.5;

/// `1 / κ_i` for [`PressureForce::MonaghanRenormalised`]: `κ_i = −⅓ Σ_j
/// (m_j/ρ0_j) r_ij·∇W_spiky(r_ij)`, floored at [`MIN_RENORMALISATION`].
#[inline]
pub fn inverse_renormalisation(
    s: &impl Neighbours,
    kernels: &Kernels,
    phases: Phases<'_>,
    i: usize,
) -> f32 {
    let mut sum = 0.0;
    s.for_each_neighbour(i, |n| {
        let fluid = phases.fluid_of(n.index);
        let volume = phases.mass_of(n.index) / fluid.rest_density;
        sum += volume * n.r2 * kernels.spiky.gradient_factor(n.r2);
    });
    1.0 / (-sum / 3.0).max(MIN_RENORMALISATION)
}

/// The per-particle arrays a force evaluation reads.
#[derive(Debug, Clone, Copy)]
pub struct Fields<'a> {
    /// Densities.
    pub densities: &'a [f32],
    /// Pressures.
    pub pressures: &'a [f32],
    /// Velocities.
    pub velocities: &'a [Vec3],
    /// `1 / κ` per particle, for [`PressureForce::MonaghanRenormalised`]
    /// (empty otherwise).
    pub inverse_kappa: &'a [f32],
}

/// `ρ_i = Σ_j m_j W_poly6(r_ij)`, the particle itself included (Müller
/// eq. 3; with several fluids each neighbour brings its own mass).
#[inline]
pub fn density(s: &impl Neighbours, kernels: &Kernels, phases: Phases<'_>, i: usize) -> f32 {
    let w0 = kernels.poly6.value_r2(0.0);
    if phases.mass.len() == 1 {
        let mut sum = w0;
        s.for_each_neighbour(i, |n| sum += kernels.poly6.value_r2(n.r2));
        return phases.mass[0] * sum;
    }
    let mut rho = phases.mass_of(i) * w0;
    s.for_each_neighbour(i, |n| {
        rho += phases.mass_of(n.index) * kernels.poly6.value_r2(n.r2)
    });
    rho
}

/// Acceleration from pressure and viscosity, plus gravity:
/// `a_i = (f_pressure + f_viscosity) / ρ_i + g` with
/// `f_pressure = −Σ_j m (p_i + p_j) / (2 ρ_j) ∇W_spiky(r_ij)` (Müller eq. 10,
/// with the 2 the source summary drops; or Monaghan's form, see
/// [`PressureForce`]) and
/// `f_viscosity = μ Σ_j m (v_j − v_i) / ρ_j ∇²W_viscosity(r_ij)` (eq. 14,
/// the velocity difference, not the summary's sum). With several fluids
/// `m` is the neighbour's mass and the viscosity the mean of the pair's.
/// Both sums are antisymmetric in `i, j`, so total momentum is conserved.
/// The pressure-force form is fluid 0's.
#[inline]
pub fn forces(
    s: &impl Neighbours,
    kernels: &Kernels,
    phases: Phases<'_>,
    gravity: Vec3,
    f: Fields<'_>,
    i: usize,
) -> Vec3 {
    let (rho_i, p_i, v_i) = (f.densities[i], f.pressures[i], f.velocities[i]);
    let mut pressure = Vec3::ZERO;
    let mut viscous = Vec3::ZERO;
    let single = phases.mass.len() == 1;
    let mu_i = phases.fluid_of(i).viscosity;
    let any_viscosity = phases.fluids.iter().any(|f| f.viscosity > 0.0);
    let form = phases.fluids[0].pressure_force;
    let monaghan = form != PressureForce::Muller;
    let renormalised = form == PressureForce::MonaghanRenormalised;
    let inv_kappa_i = if renormalised {
        f.inverse_kappa[i]
    } else {
        1.0
    };
    let own = p_i / (rho_i * rho_i);
    s.for_each_neighbour(i, |n| {
        let j = n.index;
        let rho_j = f.densities[j];
        // Both forms are summed as coefficient × ∇W, then scaled by m / ρ_i.
        let shared = if renormalised {
            rho_i
                * (own + f.pressures[j] / (rho_j * rho_j))
                * (0.5 * (inv_kappa_i + f.inverse_kappa[j]))
        } else if monaghan {
            rho_i * (own + f.pressures[j] / (rho_j * rho_j))
        } else {
            (p_i + f.pressures[j]) / (2.0 * rho_j)
        };
        let m_j = if single {
            phases.mass[0]
        } else {
            phases.mass_of(j)
        };
        pressure -= n.r * (m_j * shared * kernels.spiky.gradient_factor(n.r2));
        if any_viscosity {
            let mu = if single {
                mu_i
            } else {
                0.5 * (mu_i + phases.fluid_of(j).viscosity)
            };
            let lap = kernels.viscosity.laplacian(n.r2.sqrt());
            viscous += (f.velocities[j] - v_i) * (m_j * mu * lap / rho_j);
        }
    });
    (pressure + viscous) / rho_i + gravity
}

/// Colour-field surface tension (Müller §4.4): `c = Σ_j m/ρ_j W_poly6`,
/// `n = ∇c`, and where `|n|` exceeds the threshold the acceleration
/// `−σ ∇²c n/|n| / ρ_i` (σ and the threshold of particle `i`'s fluid).
#[inline]
pub fn surface_tension(
    s: &impl Neighbours,
    kernels: &Kernels,
    phases: Phases<'_>,
    densities: &[f32],
    i: usize,
) -> Vec3 {
    let rho_i = densities[i];
    let fluid = phases.fluid_of(i);
    let mut normal = Vec3::ZERO;
    let mut curvature = phases.mass_of(i) * kernels.poly6.laplacian(0.0) / rho_i;
    s.for_each_neighbour(i, |n| {
        let weight = phases.mass_of(n.index) / densities[n.index];
        normal += n.r * (weight * kernels.poly6.gradient_factor(n.r2));
        curvature += weight * kernels.poly6.laplacian(n.r2.sqrt());
    });
    let length = normal.length();
    if length > fluid.surface_threshold {
        normal * (-fluid.surface_tension * curvature / (length * rho_i))
    } else {
        Vec3::ZERO
    }
}
