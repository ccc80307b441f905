//! How the SPH shaders are put together: each pass file of `shaders/` is
//! compiled as `sph_prelude.wgsl` + the neighbour module of one structure
//! (`neighbours_<structure>.wgsl`) + the pass, so that the physics is
//! written once in WGSL for every structure. Shared by the library (which
//! compiles the compositions) and `build.rs` (which validates every one of
//! them with naga), so both agree on what is built.

/// The neighbour modules, one per structure, named as
/// `eddy_spatial::StructureKind::name` names them.
pub const STRUCTURES: [&str; 5] = ["brute", "uniform", "hashed", "buckets", "sliced"];

/// The pass files composed with the prelude and a neighbour module.
pub const SPH_PASSES: [&str; 6] = [
    "grid_build",
    "density",
    "forces",
    "boundaries",
    "integration",
    "statistics",
];

/// Shader files compiled on their own.
pub const STANDALONE: [&str; 2] = ["prefix_sum", "counting_sort"];

/// The WGSL of `pass` for `structure`, from `source(name)` (a shader file's
/// text by name, without `.wgsl`); `None` if a file is missing.
pub fn compose(
    source: impl Fn(&str) -> Option<String>,
    structure: &str,
    pass: &str,
) -> Option<String> {
    let prelude = source("sph_prelude")?;
    let neighbours = source(&format!("neighbours_{structure}"))?;
    let pass = source(pass)?;
    Some(format!("{prelude}\n{neighbours}\n{pass}"))
}
