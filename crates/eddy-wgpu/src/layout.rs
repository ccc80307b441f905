//! Host-side copies of the structs the SPH shaders read. Each is
//! `#[repr(C)]` + `Pod` and mirrors the WGSL struct of the same name in
//! `shaders/sph_prelude.wgsl`, field for field; `tests/layout.rs` checks
//! with naga that sizes and offsets agree.

use bytemuck::{Pod, Zeroable};
use eddy_solvers::{DensityForm, EquationOfState, Integrator, PressureForce, ViscousForm};

/// The codes the host writes for the shaders' choices, named as the
/// constants of `shaders/sph_prelude.wgsl` are (`tests/layout.rs` checks
/// each pair with naga).
pub mod code {
    use super::*;

    /// Müller's pressure force `(p_i + p_j)/(2 ρ_j)`.
    pub const PRESSURE_MULLER: u32 = 0;
    /// Monaghan's symmetric force.
    pub const PRESSURE_MONAGHAN: u32 = 1;
    /// Monaghan's force with the gradient renormalised.
    pub const PRESSURE_RENORMALISED: u32 = 2;
    /// Müller's viscosity-kernel Laplacian.
    pub const VISCOUS_MULLER: u32 = 0;
    /// Morris et al.'s Laplacian.
    pub const VISCOUS_MORRIS: u32 = 1;
    /// The plain density sum.
    pub const DENSITY_SUMMATION: u32 = 0;
    /// The continuity equation's exact integral.
    pub const DENSITY_CONTINUITY: u32 = 1;
    /// Explicit Euler.
    pub const INTEGRATOR_EXPLICIT_EULER: u32 = 0;
    /// Symplectic Euler.
    pub const INTEGRATOR_SYMPLECTIC_EULER: u32 = 1;
    /// Leap-frog.
    pub const INTEGRATOR_LEAP_FROG: u32 = 2;
    /// The linear equation of state.
    pub const EOS_LINEAR: u32 = 0;
    /// Tait's equation of state.
    pub const EOS_TAIT: u32 = 1;
    /// A uniform acceleration field.
    pub const FIELD_UNIFORM: u32 = 0;
    /// A vortex field.
    pub const FIELD_VORTEX: u32 = 1;

    /// The code of a pressure force (the `PRESSURE_FORM` pipeline constant).
    pub const fn pressure_force(f: PressureForce) -> u32 {
        match f {
            PressureForce::Muller => PRESSURE_MULLER,
            PressureForce::Monaghan => PRESSURE_MONAGHAN,
            PressureForce::MonaghanRenormalised => PRESSURE_RENORMALISED,
        }
    }

    /// The code of a viscous form (the `VISCOUS_FORM` pipeline constant).
    pub const fn viscous_form(f: ViscousForm) -> u32 {
        match f {
            ViscousForm::Muller => VISCOUS_MULLER,
            ViscousForm::Morris => VISCOUS_MORRIS,
        }
    }

    /// The code of a density form (the `DENSITY_FORM` pipeline constant).
    pub const fn density_form(f: DensityForm) -> u32 {
        match f {
            DensityForm::Summation => DENSITY_SUMMATION,
            DensityForm::Continuity => DENSITY_CONTINUITY,
        }
    }

    /// The code of an integrator (`Params::integrator`).
    pub const fn integrator(i: Integrator) -> u32 {
        match i {
            Integrator::ExplicitEuler => INTEGRATOR_EXPLICIT_EULER,
            Integrator::SymplecticEuler => INTEGRATOR_SYMPLECTIC_EULER,
            Integrator::LeapFrog => INTEGRATOR_LEAP_FROG,
        }
    }

    /// The code of an equation of state (`Fluid::eos`).
    pub const fn eos(e: EquationOfState) -> u32 {
        match e {
            EquationOfState::Linear { .. } => EOS_LINEAR,
            EquationOfState::Tait { .. } => EOS_TAIT,
        }
    }
}

/// Mirrors WGSL `Params`: everything a pass needs beyond the buffers.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct Params {
    /// Particles.
    pub n: u32,
    /// Fluids in the `fluids` buffer.
    pub fluid_count: u32,
    /// Walls in the `planes` buffer.
    pub plane_count: u32,
    /// Fields in the `fields` buffer.
    pub field_count: u32,
    /// Cells (voxels for buckets) of the structure's last build.
    pub cells: u32,
    /// Slices of the sliced grid.
    pub slice_count: u32,
    /// Slots per bucket voxel.
    pub slots: u32,
    /// The sliced grid's axis (0 = x, 1 = y, 2 = z).
    pub axis: u32,
    /// Where cell (0, 0, 0) starts.
    pub origin: [f32; 3],
    /// Cell side.
    pub cell: f32,
    /// Cells per axis (dense grids), or the hash table's size per axis.
    pub dims: [i32; 3],
    /// `1 / cell`.
    pub inv_cell: f32,
    /// Gravity, m/s².
    pub gravity: [f32; 3],
    /// Support radius.
    pub h: f32,
    /// `h²`.
    pub h2: f32,
    /// `1 / h`.
    pub inv_h: f32,
    /// `1 / h²`.
    pub inv_h2: f32,
    /// Poly6 `σ / h³`.
    pub poly6_value: f32,
    /// Poly6 `σ / h⁵`.
    pub poly6_curvature: f32,
    /// The pressure-gradient kernel's `σ / h⁵`.
    pub gradient_curvature: f32,
    /// Viscosity-kernel `σ / h⁵`.
    pub viscosity_curvature: f32,
    /// This step's `dt`.
    pub dt: f32,
    /// The integrator's [`code`].
    pub integrator: u32,
    /// Whether leap-frog's half-step velocities exist yet.
    pub started: u32,
    /// Whether any fluid is viscous.
    pub any_viscosity: u32,
    /// Müller walls' restitution.
    pub restitution: f32,
    /// Harada walls' push-back distance.
    pub push_distance: f32,
    /// Distance between wall-weight table entries.
    pub table_step: f32,
    /// Entries in the wall-weight table.
    pub table_len: u32,
    /// The density kernel's `σ / h³`.
    pub density_value: f32,
    /// The periodic box's axes: bit `a` set where axis `a` is periodic (0: open space).
    pub periodic: u32,
    /// Particle shifting's `−C |v|max dt h` for this step (see
    /// `eddy_solvers::physics::shift`).
    pub shift_scale: f32,
    /// `1 / W(dx)` of the gradient kernel's profile (its value at `dx`
    /// over its value at 0), for shifting's tensile term.
    pub shift_inv_w_dx: f32,
    /// Aligns `box_min` as WGSL does.
    pub pad: u32,
    /// The periodic box's lower corner (w unused).
    pub box_min: [f32; 4],
    /// The periodic box's size (w unused).
    pub box_size: [f32; 4],
}

/// Mirrors WGSL `Fluid`: one fluid's parameters and particle mass.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct Fluid {
    /// Particle mass, kg.
    pub mass: f32,
    /// Rest density.
    pub rest_density: f32,
    /// 0 linear, 1 Tait.
    pub eos: u32,
    /// `k` (linear) or `B = ρ0 c² / γ` (Tait).
    pub stiffness: f32,
    /// Tait exponent.
    pub gamma: f32,
    /// Dynamic viscosity.
    pub viscosity: f32,
    /// Surface tension coefficient.
    pub surface_tension: f32,
    /// Colour-field threshold.
    pub surface_threshold: f32,
    /// Whether negative pressure is clamped to zero.
    pub clamp_negative: u32,
    /// Background pressure, Pa, added after the clamp.
    pub background_pressure: f32,
    /// Padding to WGSL's 16-byte struct alignment.
    pub pad: [u32; 2],
}

/// Mirrors WGSL `Plane`: a wall.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct Plane {
    /// A point on the wall (w unused).
    pub point: [f32; 4],
    /// Unit normal into the fluid (w unused).
    pub normal: [f32; 4],
}

/// Mirrors WGSL `Field`: an external force field.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct Field {
    /// 0 uniform, 1 vortex.
    pub kind: u32,
    /// Vortex strength.
    pub strength: f32,
    /// Vortex radius.
    pub radius: f32,
    /// Padding.
    pub pad: u32,
    /// Uniform: the acceleration; vortex: the centre.
    pub a: [f32; 4],
    /// Vortex: the axis.
    pub b: [f32; 4],
}

/// Indices into the `stats` buffer (the `STAT_*` constants of the prelude).
pub mod stat {
    /// Largest `ρ/ρ0`, as f32 bits.
    pub const RATIO: usize = 0;
    /// Largest `|a|`, as f32 bits.
    pub const ACCEL: usize = 1;
    /// Largest `|v|`, as f32 bits.
    pub const SPEED: usize = 2;
    /// Lowest id with the largest ratio.
    pub const RATIO_ID: usize = 3;
    /// Lowest id with the largest acceleration.
    pub const ACCEL_ID: usize = 4;
    /// Lowest id with the largest speed.
    pub const SPEED_ID: usize = 5;
    /// Lowest id with a non-finite density or pressure.
    pub const BAD_DENSITY: usize = 6;
    /// Lowest id with a non-finite acceleration.
    pub const BAD_ACCEL: usize = 7;
    /// Lowest id with a non-finite velocity.
    pub const BAD_SPEED: usize = 8;
    /// Particles the buckets dropped.
    pub const DROPPED: usize = 9;
    /// Bounding box minimum (3 ordered-bit values).
    pub const MIN: usize = 10;
    /// Bounding box maximum (3 ordered-bit values).
    pub const MAX: usize = 13;
    /// Lowest id with a non-finite position.
    pub const BAD_POSITION: usize = 16;
    /// Entries.
    pub const LEN: usize = 20;

    /// The buffer's reset values: maxima 0, minima and ids `u32::MAX`.
    pub fn initial() -> [u32; LEN] {
        let mut s = [u32::MAX; LEN];
        for k in [RATIO, ACCEL, SPEED, DROPPED, MAX, MAX + 1, MAX + 2] {
            s[k] = 0;
        }
        s
    }

    /// Undoes the prelude's `ordered_bits`.
    pub fn unordered(bits: u32) -> f32 {
        if bits & 0x8000_0000 != 0 {
            f32::from_bits(bits ^ 0x8000_0000)
        } else {
            f32::from_bits(!bits)
        }
    }
}
