//! How the SPH shaders are put together, and what each pass binds.
//!
//! Each pass file of `shaders/` is compiled as `sph_prelude.wgsl` + the
//! pass's bindings (generated here from [`SPH_PASSES`]) + for a pass that
//! searches neighbours, one structure's module (`neighbours_<structure>.wgsl`)
//! and the walk over it (`walk.wgsl`) + the pass file; so the physics is
//! written once in WGSL for every structure, and each pass declares only
//! the buffers it reads (`var<storage, read>`) and writes
//! (`var<storage, read_write>`). The host builds each pass's bind group
//! layout from the same table ([`bindings`]), so shader and layout cannot
//! disagree; `build.rs` validates every composition with naga and checks
//! the table against what the entry points really do (every binding
//! used, every writable one written).
//!
//! Shared by the library and `build.rs`, so both agree on what is built.

/// A buffer of bind group 0. Its binding number is its position here, the
/// same in every pass (a pass's layout lists the ones it uses).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Buffer {
    /// `Params`, the uniform every pass reads.
    Params,
    /// Positions (`vec4`, w unused).
    Pos,
    /// Velocities.
    Vel,
    /// Leap-frog's half-step velocities.
    HalfVel,
    /// Accelerations.
    Acc,
    /// Densities.
    Rho,
    /// Pressures.
    Prs,
    /// Each particle's fluid.
    Phase,
    /// Particle ids.
    Ids,
    /// The fluids' parameters (a uniform of the prelude's `MAX_FLUIDS`
    /// entries, `eddy_solvers::MAX_FLUIDS`).
    Fluids,
    /// The walls.
    Planes,
    /// The external force fields.
    Fields,
    /// The wall-weight tables.
    WallTable,
    /// Each cell's first particle (after the counting sort).
    CellStart,
    /// Buckets: each voxel's particle slots.
    Slots,
    /// Sliced grid: each slice's 2-D cell box (atomics while built).
    SliceBounds,
    /// Sliced grid: each slice's first cell.
    SliceOffsets,
    /// Sort keys, and scratch words for the reorder.
    Keys,
    /// The sorted particle order.
    Order,
    /// The maxima and flags the host reads back (atomics).
    Stats,
    /// The renormalised pressure force's `1/κ`.
    InvKappa,
    /// Particle shifting's terms (`∇C`, `C`) per particle.
    Shift,
    /// The continuity density's per-particle offsets
    /// (`eddy_solvers::Particles::density_offsets`).
    RhoOffset,
}

impl Buffer {
    /// The binding number.
    pub const fn binding(self) -> u32 {
        self as u32
    }

    /// The WGSL variable's name.
    pub const fn name(self) -> &'static str {
        match self {
            Buffer::Params => "params",
            Buffer::Pos => "pos",
            Buffer::Vel => "vel",
            Buffer::HalfVel => "half_vel",
            Buffer::Acc => "acc",
            Buffer::Rho => "rho",
            Buffer::Prs => "prs",
            Buffer::Phase => "phase",
            Buffer::Ids => "ids",
            Buffer::Fluids => "fluids",
            Buffer::Planes => "planes",
            Buffer::Fields => "fields",
            Buffer::WallTable => "wall_table",
            Buffer::CellStart => "cell_start",
            Buffer::Slots => "slots",
            Buffer::SliceBounds => "slice_bounds",
            Buffer::SliceOffsets => "slice_offsets",
            Buffer::Keys => "keys",
            Buffer::Order => "order",
            Buffer::Stats => "stats",
            Buffer::InvKappa => "inv_kappa",
            Buffer::Shift => "shift",
            Buffer::RhoOffset => "rho_offset",
        }
    }

    /// The WGSL type.
    const fn ty(self) -> &'static str {
        match self {
            Buffer::Params => "Params",
            Buffer::Pos | Buffer::Vel | Buffer::HalfVel | Buffer::Acc | Buffer::Shift => {
                "array<vec4<f32>>"
            }
            Buffer::Rho
            | Buffer::Prs
            | Buffer::WallTable
            | Buffer::InvKappa
            | Buffer::RhoOffset => "array<f32>",
            Buffer::Phase
            | Buffer::Ids
            | Buffer::CellStart
            | Buffer::Slots
            | Buffer::SliceOffsets
            | Buffer::Keys
            | Buffer::Order => "array<u32>",
            Buffer::Fluids => "array<Fluid, MAX_FLUIDS>",
            Buffer::Planes => "array<Plane>",
            Buffer::Fields => "array<Field>",
            Buffer::SliceBounds => "array<atomic<i32>>",
            Buffer::Stats => "array<atomic<u32>>",
        }
    }

    /// Whether the shaders touch it only through atomics, which WGSL
    /// allows only in `read_write` storage: a pass that only loads it
    /// still binds it writable.
    const fn atomic(self) -> bool {
        matches!(self, Buffer::SliceBounds | Buffer::Stats)
    }

    /// Whether it is a uniform buffer (it does not count against the
    /// storage buffers a stage may bind).
    pub const fn uniform(self) -> bool {
        matches!(self, Buffer::Params | Buffer::Fluids)
    }
}

/// How a pass binds a buffer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Access {
    /// A uniform buffer.
    Uniform,
    /// Storage the pass only reads.
    Read,
    /// Storage the pass writes (or an atomic one).
    ReadWrite,
}

/// One SPH pass file and what it binds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PassSpec {
    /// The file, `shaders/<name>.wgsl`.
    pub name: &'static str,
    /// Whether it is composed with the structure's neighbour module and
    /// the walk (it searches neighbours, or computes cell keys); it then
    /// also reads the structure's own buffers ([`structure_buffers`]).
    pub neighbours: bool,
    /// The buffers it only reads (`params` is always bound).
    pub reads: &'static [Buffer],
    /// The buffers it writes.
    pub writes: &'static [Buffer],
}

use Buffer::*;

/// The SPH pass files, in step order, with their inputs and outputs.
///
/// At most 8 storage buffers a stage where the pass allows it. Where not:
/// `forces` reads position, velocity, density, pressure, phase, `1/κ` and
/// the fields and writes the acceleration (8), and then walks the
/// structure's arrays (1 more for the grids and buckets, 3 for the sliced
/// grid); `boundaries`, whose mirror walls walk the structure too, binds
/// 9 and the structure's; `reorder` gathers every particle array (9). The
/// fluids' parameters are a uniform, outside that count.
/// Adapters are opened with their own limits (lavapipe and desktop GPUs
/// allow far more than 8); `GpuBackend` refuses one that allows fewer
/// than the structure's passes bind.
pub const SPH_PASSES: [PassSpec; 8] = [
    PassSpec {
        name: "grid_build",
        neighbours: true,
        reads: &[Pos, Ids, CellStart],
        writes: &[Keys, Slots, SliceBounds, SliceOffsets, Stats],
    },
    PassSpec {
        name: "reorder",
        neighbours: false,
        reads: &[Pos, Vel, HalfVel, Phase, Ids, Order, RhoOffset],
        writes: &[Acc, Keys],
    },
    PassSpec {
        name: "density",
        neighbours: true,
        reads: &[Pos, Phase, Fluids],
        writes: &[Rho, Prs, InvKappa, RhoOffset],
    },
    PassSpec {
        name: "forces",
        neighbours: true,
        reads: &[Pos, Vel, Rho, Prs, Phase, Fluids, Fields, InvKappa],
        writes: &[Acc],
    },
    PassSpec {
        name: "boundaries",
        neighbours: true,
        reads: &[Prs, Phase, Fluids, Planes, WallTable, InvKappa],
        writes: &[Pos, Vel, Acc, Rho],
    },
    PassSpec {
        name: "shifting",
        neighbours: true,
        reads: &[Rho, Phase, Fluids],
        writes: &[Pos, Shift],
    },
    PassSpec {
        name: "integration",
        neighbours: false,
        reads: &[Acc],
        writes: &[Pos, Vel, HalfVel],
    },
    PassSpec {
        name: "statistics",
        neighbours: false,
        reads: &[Vel, Acc, Rho, Prs, Phase, Ids, Fluids, RhoOffset],
        writes: &[Stats],
    },
];

/// The pass file named `name`.
pub fn pass(name: &str) -> Option<&'static PassSpec> {
    SPH_PASSES.iter().find(|p| p.name == name)
}

/// The neighbour modules, one per structure, named as
/// `eddy_spatial::StructureKind::name` names them.
pub const STRUCTURES: [&str; 5] = ["brute", "uniform", "hashed", "buckets", "sliced"];

/// The buffers a structure's neighbour module reads in its queries.
pub fn structure_buffers(structure: &str) -> &'static [Buffer] {
    match structure {
        "uniform" | "hashed" => &[CellStart],
        "buckets" => &[Slots],
        "sliced" => &[CellStart, SliceBounds, SliceOffsets],
        _ => &[],
    }
}

/// Shader files compiled on their own.
pub const STANDALONE: [&str; 2] = ["prefix_sum", "counting_sort"];

/// Every buffer `pass` binds when composed for `structure`, by binding
/// number, with its access: the pass's own, then the structure's (reads
/// unless the pass writes them), `params` first.
pub fn bindings(structure: &str, pass: &PassSpec) -> Vec<(Buffer, Access)> {
    let mut all = vec![(Params, Access::Uniform)];
    let mut add = |b: Buffer, access: Access| {
        if !all.iter().any(|(x, _)| *x == b) {
            let access = if b.uniform() {
                Access::Uniform
            } else if b.atomic() {
                Access::ReadWrite
            } else {
                access
            };
            all.push((b, access));
        }
    };
    for &b in pass.writes {
        add(b, Access::ReadWrite);
    }
    for &b in pass.reads {
        add(b, Access::Read);
    }
    if pass.neighbours {
        for &b in structure_buffers(structure) {
            add(b, Access::Read);
        }
    }
    all.sort_by_key(|(b, _)| b.binding());
    all
}

/// The WGSL declarations of `bindings`.
fn declarations(bindings: &[(Buffer, Access)]) -> String {
    let mut out = String::from("// Generated by eddy_wgpu::compose from SPH_PASSES.\n");
    for (b, access) in bindings {
        let space = match access {
            Access::Uniform => "uniform",
            Access::Read => "storage, read",
            Access::ReadWrite => "storage, read_write",
        };
        out.push_str(&format!(
            "@group(0) @binding({}) var<{space}> {}: {};\n",
            b.binding(),
            b.name(),
            b.ty()
        ));
    }
    out
}

/// The WGSL of pass file `pass` for `structure`, from `source(name)` (a
/// shader file's text by name, without `.wgsl`); `None` if a file is
/// missing or `pass` is not one of [`SPH_PASSES`].
pub fn compose(
    source: impl Fn(&str) -> Option<String>,
    structure: &str,
    pass: &str,
) -> Option<String> {
    let spec = self::pass(pass)?;
    let prelude = source("sph_prelude")?;
    let bindings = declarations(&bindings(structure, spec));
    let body = source(pass)?;
    if spec.neighbours {
        let neighbours = source(&format!("neighbours_{structure}"))?;
        let walk = source("walk")?;
        Some(format!(
            "{prelude}\n{bindings}\n{neighbours}\n{walk}\n{body}"
        ))
    } else {
        Some(format!("{prelude}\n{bindings}\n{body}"))
    }
}
