//! SPH physics after Müller, Charypar & Gross 2003 and Harada et al. 2007,
//! and the serial reference backend. It is not the parallel backend
//! (`eddy-rayon`), the GPU backend (`eddy-wgpu`), a scene format
//! (`eddy-scene`) or an output writer (`eddy-io`).
//!
//! A [`Setup`] (what to simulate: fluid parameters, walls, fields,
//! integrator, time-step policy, neighbour structure) and the
//! [`Particles`] it starts from are validated once into a
//! [`Simulation`]; its step pipeline is assembled from what the setup has
//! ([`Pass::plan`]): no walls, no wall passes; no surface tension, no
//! colour-field pass; no fields, no field pass. The per-particle physics
//! is written once; an [`Executor`] decides how it is
//! scheduled: [`Serial`] here, rayon in `eddy-rayon`, with bitwise-identical
//! results. Divergence (NaN, density ratio, CFL number) is an error value
//! naming the step, the particle and what to change.
//!
//! The model is a choice ([`Model`], set by a [`ModelPreset`]): by default
//! one kernel (the cubic spline) for density and pressure gradient with
//! Monaghan's symmetric force, whose pressure does no net work, and walls
//! that do no work ([`BoundaryModel::WallPressure`]); `Muller2003` is the
//! paper exactly. [`Energy`] is the budget every run is judged by:
//! kinetic, gravitational and the equation of state's internal energy.
//!
//! # Example
//!
//! ```
//! use eddy_solvers::{Backend, FluidParams, Particles, Plane, SerialBackend, Setup, Serial};
//! use glam::Vec3;
//!
//! let dx = 0.02;
//! let positions = eddy_spatial::samples::lattice_block([6, 6, 6], dx, Vec3::splat(0.1));
//! let mut setup = Setup::new(FluidParams::water(), dx);
//! setup.walls.planes = Plane::tank(Vec3::ZERO, Vec3::splat(0.4));
//!
//! let mut sim = SerialBackend::new(setup, Particles::at_rest(positions), Serial)?;
//! for _ in 0..10 {
//!     let report = sim.step()?;
//!     assert!(report.cfl <= 0.4 + 1e-6); // adaptive dt keeps the CFL number
//! }
//! let state = sim.read_state()?;
//! assert!(state.positions.iter().all(|p| p.y < 0.1 + 6.0 * dx)); // falling
//! # Ok::<(), eddy_solvers::SolverError>(())
//! ```

mod backend;
mod boundary;
mod clock;
mod emitter;
mod energy;
mod error;
mod exec;
mod fields;
mod integrate;
mod mirror;
mod model;
mod params;
/// The per-particle physics, written once for one particle and for a
/// cluster of SIMD lanes: what the passes schedule. Public for sibling
/// crates and tests (see [`hooks`]), not a stable interface.
#[doc(hidden)]
pub mod physics;
mod pipeline;
mod setup;
mod sim;
mod state;
mod timestep;

pub use backend::{Backend, PassTimings, StepReport};
pub use boundary::{BoundaryModel, Plane, WallWeightTable, Walls};
pub use clock::{Clock, ENERGY_CHECK_EVERY, EnergyGuard};
pub use emitter::Emitter;
pub use energy::{Energy, LastStep};
pub use error::{Divergence, DivergenceReason, SolverError};
pub use exec::{Executor, Serial};
pub use fields::ForceField;
pub use integrate::Integrator;
pub use model::{Model, ModelPreset};
pub use params::{DensityForm, EquationOfState, FluidParams, PressureForce, ViscousForm};
pub use pipeline::Pass;
pub use setup::{DEFAULT_NEIGHBOUR_SKIN, MAX_FLUIDS, Setup, colliding_blocks, dam_break_benchmark};
pub use sim::Simulation;
pub use state::{Aggregates, Particles, StateDifference};
pub use timestep::{DtLimit, Limits, TimeStep};

/// The neighbour structure a simulation searches with: the setup's
/// structure, in its periodic box if it has one.
pub type Structure = eddy_spatial::Periodic<eddy_spatial::AnyStructure>;

/// What sibling crates (`eddy-rayon`, `eddy-wgpu`) and the tests use of
/// the solver's insides besides [`physics`]: the executor's reductions,
/// the time step's checks and the wall formulas. Not a stable interface:
/// everything a user needs is at the crate root.
#[doc(hidden)]
pub mod hooks {
    pub use crate::boundary::{beyond_of, collide, push_back, push_back_of};
    pub use crate::clock::prime;
    pub use crate::exec::{max_each_lanes_in, max_pair, max_pairs};
    pub use crate::fields::field_acceleration;
    pub use crate::timestep::{StepMaxima, assess};
}

#[doc(hidden)]
/// For [`with_kernel!`]: the kernels crate, at a path the macro can name.
pub use eddy_kernels;

/// The serial reference backend.
pub type SerialBackend = Simulation<Serial>;
