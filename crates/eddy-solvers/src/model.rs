//! The SPH model: which kernels the density sum and the pressure gradient
//! use, which discrete pressure force, and the named presets that fix them
//! together.

use eddy_kernels::KernelKind;

use crate::params::{DensityForm, PressureForce, ViscousForm};

/// The model of one simulation (one neighbour structure, one `h`, so one
/// choice for every fluid).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Model {
    /// The kernel of the density sum `ρ_i = Σ_j m_j W(r_ij)`, of the
    /// particle mass that makes a lattice at rest exactly `ρ0`, and of
    /// Harada's wall weight table.
    pub density_kernel: KernelKind,
    /// The kernel whose gradient the pressure force (and the gradient
    /// renormalisation) sums.
    pub gradient_kernel: KernelKind,
    /// The discrete pressure force, for every pair.
    pub pressure_force: PressureForce,
    /// The discrete viscous force (Morris's uses `gradient_kernel`).
    pub viscous_form: ViscousForm,
    /// The density: the plain sum, or the continuity equation's exact
    /// integral (the sum plus each particle's offset from its start).
    pub density_form: DensityForm,
}

impl Default for Model {
    /// [`ModelPreset::Consistent`].
    fn default() -> Self {
        ModelPreset::Consistent.model()
    }
}

impl Model {
    /// Whether the pressure force can be the gradient of the energy the
    /// density sum defines: one kernel for both (with
    /// [`PressureForce::Monaghan`] it is).
    pub fn is_consistent(&self) -> bool {
        self.density_kernel == self.gradient_kernel
    }

    /// Whether the pressure force is the gradient of the internal energy
    /// the density sum defines: one kernel for density and gradient, and
    /// Monaghan's (plain) force.
    pub fn is_conservative(&self) -> bool {
        self.is_consistent() && self.pressure_force == PressureForce::Monaghan
    }
}

/// Named model presets.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ModelPreset {
    /// One kernel (the cubic spline) for density and pressure gradient and
    /// Monaghan's symmetric pressure force `−m_i Σ_j m_j (p_i/ρ_i² +
    /// p_j/ρ_j²) ∇W_ij`: exactly `−∂E/∂x_i` of the internal energy `E =
    /// Σ m e(ρ_i)` that the density sum defines (Monaghan 1992; Price
    /// 2012), so pressure does no net work and total energy is conserved
    /// up to time-integration error. Viscosity is Morris et al. 1997's
    /// Laplacian ([`ViscousForm::Morris`]: pairwise symmetric, never
    /// negative, so it only removes energy, and a consistent estimate of
    /// `∇²v`, where Müller's kernel Laplacian is several percent off on a
    /// channel flow). The cubic spline because, with the mass calibrated on the
    /// lattice by the same kernel, its gradient sum is the closest of the
    /// four to exact on `h = 2 dx` (a linear field's gradient 2 % high;
    /// Wendland C2 5 % low, spiky 23 % low, poly6 5 % high, whose gradient
    /// also vanishes at the centre and lets particles pair up). The density
    /// is the continuity equation's ([`DensityForm::Continuity`]): every
    /// particle starts at rest density, free surfaces included, so a
    /// resting tank's top layer carries its own weight (free surfaces that
    /// meet repel a little under it: see there).
    #[default]
    Consistent,
    /// Müller, Charypar & Gross 2003 exactly: poly6 density, spiky pressure
    /// gradient, Müller's pressure force `(p_i + p_j)/(2 ρ_j)`, Müller's
    /// viscosity-kernel Laplacian, summed density. Not the
    /// gradient of any energy: colliding fluid gains kinetic energy (see
    /// docs/validation.md for what it measures).
    Muller2003,
}

impl ModelPreset {
    /// Every preset.
    pub const ALL: [ModelPreset; 2] = [ModelPreset::Consistent, ModelPreset::Muller2003];

    /// The preset's name in scene files and on the command line.
    pub const fn name(self) -> &'static str {
        match self {
            ModelPreset::Consistent => "consistent",
            ModelPreset::Muller2003 => "muller2003",
        }
    }

    /// The preset named `name`.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|p| p.name() == name)
    }

    /// Its kernels and pressure force.
    pub const fn model(self) -> Model {
        match self {
            ModelPreset::Consistent => Model {
                density_kernel: KernelKind::CubicSpline,
                gradient_kernel: KernelKind::CubicSpline,
                pressure_force: PressureForce::Monaghan,
                viscous_form: ViscousForm::Morris,
                density_form: DensityForm::Continuity,
            },
            ModelPreset::Muller2003 => Model {
                density_kernel: KernelKind::Poly6,
                gradient_kernel: KernelKind::Spiky,
                pressure_force: PressureForce::Muller,
                viscous_form: ViscousForm::Muller,
                density_form: DensityForm::Summation,
            },
        }
    }
}
