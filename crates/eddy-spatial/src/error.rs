use crate::StructureKind;

/// Why a neighbour structure could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SpatialError {
    /// The support radius was zero, negative, NaN or infinite.
    #[error("invalid support radius h = {h}: it must be a finite number greater than zero")]
    InvalidSupport {
        /// The rejected support radius.
        h: f32,
    },
    /// A particle position had a NaN or infinite coordinate.
    #[error(
        "particle {index} has a non-finite position ({x}, {y}, {z}); \
         every coordinate must be a finite number (a NaN here usually means the simulation diverged)"
    )]
    NonFinitePosition {
        /// Index of the first offending particle.
        index: usize,
        /// Its x coordinate.
        x: f32,
        /// Its y coordinate.
        y: f32,
        /// Its z coordinate.
        z: f32,
    },
    /// More particles than 32-bit particle indices can address.
    #[error("{count} particles is more than the {max} a neighbour structure can index")]
    TooManyParticles {
        /// How many were given.
        count: usize,
        /// The most that fit.
        max: usize,
    },
    /// The structure's cell array would exceed its memory budget.
    #[error(
        "the {structure} would need {cells} cells ({mib:.1} MiB), over its memory budget of \
         {budget_mib:.1} MiB: {}",
        grid_advice(*structure)
    )]
    GridTooLarge {
        /// Which structure refused.
        structure: StructureKind,
        /// Cells it would have needed.
        cells: f64,
        /// Their memory in MiB.
        mib: f64,
        /// The budget in MiB.
        budget_mib: f64,
    },
    /// A periodic box that cannot be used (see [`PeriodicBox`](crate::PeriodicBox)).
    #[error("invalid periodic box: {reason}")]
    InvalidPeriodicBox {
        /// What is wrong and what is allowed.
        reason: String,
    },
    /// A configuration value was out of range.
    #[error("invalid {structure} configuration: {reason}")]
    InvalidConfig {
        /// Which structure.
        structure: StructureKind,
        /// What is wrong and what is allowed.
        reason: String,
    },
}

/// What to do when `structure`'s cells exceed their budget.
fn grid_advice(structure: StructureKind) -> &'static str {
    if structure == StructureKind::Sliced {
        "its slices' boxes span fluid far apart across each slice. Use the hashed grid \
         (fixed memory, any domain), or raise the budget"
    } else {
        "the particles span too large a domain for dense cells. Use the hashed grid \
         (fixed memory, any domain) or the sliced grid (memory follows the fluid), \
         or raise the budget"
    }
}
