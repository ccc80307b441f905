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
    /// Total energy rose past [`Limits::max_energy_gain`](crate::Limits)
    /// with nothing adding it (the particle named is the fastest).
    EnergyGain {
        /// The rise, as a fraction of what the run started with and was given.
        gain: f64,
        /// The bound.
        bound: f32,
    },
    /// Half or more of an emitter's next layer would land on fluid already
    /// there (the particle named is in the way): the tank has filled up
    /// to it.
    EmitterBlocked {
        /// Which emitter (its index in the setup).
        emitter: usize,
    },
}

impl std::fmt::Display for Divergence {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let (what, advice) = match self.reason {
            DivergenceReason::NonFinite { quantity } => (
                format!("its {quantity} is not a finite number"),
                "use a smaller dt or adaptive dt, or lower the stiffness",
            ),
            // At the first step nothing has moved yet: the start itself is
            // too dense.
            DivergenceReason::DensityRatio { ratio, bound } if self.step <= 1 => (
                format!(
                    "its density is {ratio:.3} × the rest density at the start (bound {bound})"
                ),
                "particles start too close together (regions filled on top of each other, or closer than the spacing), or a light fluid touches a much denser one (plain SPH sums its neighbours' mass into its density: ratios past about 1 : 10 need a multiphase formulation); check the initial positions and fluids",
            ),
            DivergenceReason::DensityRatio { ratio, bound } => (
                format!("its density reached {ratio:.3} × the rest density (bound {bound})"),
                "use a smaller dt or adaptive dt, or raise the stiffness (speed of sound) so the fluid compresses less",
            ),
            DivergenceReason::EnergyGain { gain, bound } => (
                format!(
                    "total energy has risen {:+.2} % since the start with nothing adding it (bound {:.2} %)",
                    100.0 * gain,
                    100.0 * bound
                ),
                "the model, the walls or the time step create energy: use model = \"consistent\" and \"wall-pressure\" walls, lower `cfl` or `max_dt`, or raise the speed of sound where the flow nears it",
            ),
            DivergenceReason::EmitterBlocked { emitter } => (
                format!(
                    "it lies where emitter {emitter} would put its next layer, with fluid under half of it or more"
                ),
                "the fluid has reached the emitter's nozzle (the tank is full up to it): give the emitter a `duration`, or move it",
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
