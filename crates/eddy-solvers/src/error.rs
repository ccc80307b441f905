use eddy_kernels::KernelError;
use eddy_spatial::SpatialError;

/// Why a setup was refused or a step failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SolverError {
    /// A parameter is out of range.
    #[error("invalid {name} = {value}: expected {expected}")]
    InvalidParameter {
        /// The parameter's name, as in scene files.
        name: &'static str,
        /// The rejected value, printed.
        value: String,
        /// What is allowed.
        expected: &'static str,
    },
    /// The setup has no fluid particles.
    #[error("the setup has no fluid particles")]
    NoParticles,
    /// Positions and velocities differ in length.
    #[error("{positions} positions but {velocities} velocities")]
    LengthMismatch {
        /// Number of positions.
        positions: usize,
        /// Number of velocities.
        velocities: usize,
    },
    /// A kernel could not be built for the support radius.
    #[error(transparent)]
    Kernel(#[from] KernelError),
    /// The neighbour structure refused the particles.
    #[error(transparent)]
    Spatial(#[from] SpatialError),
    /// A backend's own machinery failed (e.g. a GPU device lost or too
    /// small); the message says what and what to do.
    #[error("{0}")]
    Backend(String),
    /// The simulation diverged; the state before this step is kept.
    #[error("{0}")]
    Diverged(Box<Divergence>),
}

/// What went wrong in a diverging step, where, and what to change.
#[derive(Debug, Clone, PartialEq)]
pub struct Divergence {
    /// The step that failed (the first step is 1).
    pub step: u64,
    /// Simulated time at the start of that step, in seconds.
    pub time: f64,
    /// Stable id of the particle that tripped the check.
    pub particle: u32,
    /// Which check failed.
    pub reason: DivergenceReason,
}

/// The checks that stop a step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DivergenceReason {
    /// A density, pressure, acceleration, velocity or position became NaN or infinite.
    NonFinite {
        /// Which quantity.
        quantity: &'static str,
    },
    /// Density beyond `max_density_ratio × ρ0`.
    DensityRatio {
        /// The ratio found.
        ratio: f32,
        /// The bound.
        bound: f32,
    },
    /// CFL number `dt (c + |v|max) / h` beyond its bound.
    Cfl {
        /// The CFL number.
        cfl: f32,
        /// The bound.
        bound: f32,
        /// The time step used.
        dt: f32,
    },
}

impl std::fmt::Display for Divergence {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let (what, advice) = match self.reason {
            DivergenceReason::NonFinite { quantity } => (
                format!("its {quantity} is not a finite number"),
                "use a smaller dt or adaptive dt, or lower the stiffness",
            ),
            DivergenceReason::DensityRatio { ratio, bound } => (
                format!("its density reached {ratio:.3} × the rest density (bound {bound})"),
                "use a smaller dt or adaptive dt, or raise the stiffness (speed of sound) so the fluid compresses less",
            ),
            DivergenceReason::Cfl { cfl, bound, dt } => (
                format!("the CFL number dt·(c + |v|)/h is {cfl:.3} (bound {bound}, dt = {dt:e} s)"),
                "use a smaller dt (or adaptive dt), or lower the stiffness: the speed of sound sets the stable dt",
            ),
        };
        write!(
            f,
            "simulation diverged at step {} (t = {:.6} s), particle id {}: {what}; {advice}",
            self.step, self.time, self.particle
        )
    }
}

impl SolverError {
    /// The divergence report, if this is one.
    pub fn divergence(&self) -> Option<&Divergence> {
        match self {
            SolverError::Diverged(d) => Some(d),
            _ => None,
        }
    }
}
