// Shared by every SPH pass: the parameters, the particle buffers (one
// bind group layout for all passes), the kernels and small helpers. The
// host composes each pass as prelude + one neighbour module
// (neighbours_<structure>.wgsl) + the pass file; `eddy_wgpu::compose`
// does it, and build.rs validates every composition with naga.
//
// Each struct here is mirrored by a `#[repr(C)]` struct in
// crates/eddy-wgpu/src/layout.rs; a test checks sizes and offsets agree.

struct Params {
    n: u32,
    fluid_count: u32,
    plane_count: u32,
    field_count: u32,
    cells: u32,
    slice_count: u32,
    slots: u32,
    axis: u32,
    origin: vec3<f32>,
    cell: f32,
    dims: vec3<i32>,
    inv_cell: f32,
    gravity: vec3<f32>,
    h: f32,
    h2: f32,
    inv_h: f32,
    inv_h2: f32,
    poly6_value: f32,
    poly6_curvature: f32,
    gradient_curvature: f32,
    viscosity_curvature: f32,
    dt: f32,
    integrator: u32,
    started: u32,
    any_viscosity: u32,
    restitution: f32,
    push_distance: f32,
    table_step: f32,
    table_len: u32,
    // The density kernel's σ/h³ (the gradient's σ/h⁵ is gradient_curvature).
    density_value: f32,
    // The periodic box: bit a set where axis a is periodic (0: open space).
    periodic: u32,
    _pad0: u32,
    _pad1: u32,
    _pad2: u32,
    // Its lower corner and size (w unused).
    box_min: vec4<f32>,
    box_size: vec4<f32>,
}

// The model's density and pressure-gradient kernels, as
// eddy_kernels::KernelKind codes (0 poly6, 1 spiky, 2 cubic spline, 3
// Wendland C2): pipeline-overridable constants, set when the backend
// compiles its pipelines, so every pass is specialised for its kernels and
// no pair tests the choice (the defaults are the consistent preset's).
override DENSITY_KERNEL: u32 = 2u;
override GRADIENT_KERNEL: u32 = 2u;

// The codes the host writes, named as `eddy_wgpu::layout::code` names them
// (the layout test checks each pair): eddy_solvers::PressureForce,
// Integrator, EquationOfState and ForceField.
const PRESSURE_MULLER: u32 = 0u;
const PRESSURE_MONAGHAN: u32 = 1u;
const PRESSURE_RENORMALISED: u32 = 2u;
const INTEGRATOR_EXPLICIT_EULER: u32 = 0u;
const INTEGRATOR_SYMPLECTIC_EULER: u32 = 1u;
const INTEGRATOR_LEAP_FROG: u32 = 2u;
const EOS_LINEAR: u32 = 0u;
const EOS_TAIT: u32 = 1u;
const FIELD_UNIFORM: u32 = 0u;
const FIELD_VORTEX: u32 = 1u;

// The pressure force, like the kernels a pipeline-overridable constant:
// one pipeline per form, no pair tests it.
override PRESSURE_FORM: u32 = PRESSURE_MONAGHAN;

struct Fluid {
    mass: f32,
    rest_density: f32,
    // EOS_LINEAR: p = k (ρ − ρ0); EOS_TAIT: p = B ((ρ/ρ0)^γ − 1).
    eos: u32,
    // k (linear) or B = ρ0 c² / γ (Tait), computed on the host as the CPU does.
    stiffness: f32,
    gamma: f32,
    viscosity: f32,
    surface_tension: f32,
    surface_threshold: f32,
    clamp_negative: u32,
    // Added to every pressure, after the clamp.
    background_pressure: f32,
    _pad0: u32,
    _pad1: u32,
}

struct Plane {
    point: vec4<f32>,
    normal: vec4<f32>,
}

struct Field {
    // FIELD_UNIFORM: acceleration `a`; FIELD_VORTEX: about `b` (axis) through `a` (centre).
    kind: u32,
    strength: f32,
    radius: f32,
    _pad: u32,
    a: vec4<f32>,
    b: vec4<f32>,
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read_write> pos: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read_write> vel: array<vec4<f32>>;
@group(0) @binding(3) var<storage, read_write> half_vel: array<vec4<f32>>;
@group(0) @binding(4) var<storage, read_write> acc: array<vec4<f32>>;
@group(0) @binding(5) var<storage, read_write> rho: array<f32>;
@group(0) @binding(6) var<storage, read_write> prs: array<f32>;
@group(0) @binding(7) var<storage, read_write> phase: array<u32>;
@group(0) @binding(8) var<storage, read_write> ids: array<u32>;
@group(0) @binding(9) var<storage, read> fluids: array<Fluid>;
@group(0) @binding(10) var<storage, read> planes: array<Plane>;
@group(0) @binding(11) var<storage, read> fields: array<Field>;
@group(0) @binding(12) var<storage, read> wall_table: array<f32>;
// cell_start after the counting sort: the particles of cell c are the
// slots cell_start[c] .. cell_start[c + 1] (particles are reordered by cell).
@group(0) @binding(13) var<storage, read_write> cell_start: array<u32>;
// Buckets only: `slots` particle slots per voxel, NONE where empty.
@group(0) @binding(14) var<storage, read_write> slots: array<u32>;
// Sliced grid only: per slice (u0, u1, v0, v1) of its cells' 2-D box.
@group(0) @binding(15) var<storage, read_write> slice_bounds: array<atomic<i32>>;
// Sliced grid only: slice sizes, then (scanned) each slice's first cell.
@group(0) @binding(16) var<storage, read_write> slice_offsets: array<u32>;
@group(0) @binding(17) var<storage, read_write> keys: array<u32>;
@group(0) @binding(18) var<storage, read_write> order: array<u32>;
@group(0) @binding(19) var<storage, read_write> stats: array<atomic<u32>>;
// Renormalised pressure force only: 1/κ per particle.
@group(0) @binding(20) var<storage, read_write> inv_kappa: array<f32>;

const NONE: u32 = 0xffffffffu;
const WORKGROUP: u32 = 256u;

// Layout of `stats` (eddy_wgpu::layout::stat mirrors it).
const STAT_RATIO: u32 = 0u;
const STAT_ACCEL: u32 = 1u;
const STAT_SPEED: u32 = 2u;
const STAT_RATIO_ID: u32 = 3u;
const STAT_ACCEL_ID: u32 = 4u;
const STAT_SPEED_ID: u32 = 5u;
const STAT_BAD_DENSITY: u32 = 6u;
const STAT_BAD_ACCEL: u32 = 7u;
const STAT_BAD_SPEED: u32 = 8u;
const STAT_DROPPED: u32 = 9u;
const STAT_MIN: u32 = 10u;
const STAT_MAX: u32 = 13u;
const STAT_BAD_POSITION: u32 = 16u;

// The particle a thread handles: dispatches are 2-D past 65,535 workgroups.
fn thread_index(gid: vec3<u32>, nwg: vec3<u32>) -> u32 {
    return gid.x + gid.y * nwg.x * WORKGROUP;
}

// Cell coordinates, as eddy_spatial::CellGeometry::coord.
fn cell_coord(p: vec3<f32>) -> vec3<i32> {
    return vec3<i32>(floor((p - params.origin) * params.inv_cell));
}

// (slice, u, v) of a cell, as eddy_spatial's Axis::split.
fn split(c: vec3<i32>) -> vec3<i32> {
    if (params.axis == 0u) {
        return vec3<i32>(c.x, c.y, c.z);
    }
    if (params.axis == 1u) {
        return vec3<i32>(c.y, c.x, c.z);
    }
    return vec3<i32>(c.z, c.x, c.y);
}

// The query box's reach: h plus the round-off padding of eddy_spatial.
// `x` moved by whole box lengths into the periodic box along its
// periodic axes: eddy_spatial::PeriodicBox::wrap.
fn wrap_periodic(x: vec3<f32>) -> vec3<f32> {
    var y = x;
    for (var a = 0u; a < 3u; a = a + 1u) {
        if ((params.periodic >> a & 1u) == 0u) {
            continue;
        }
        let lo = params.box_min[a];
        let l = params.box_size[a];
        let hi = lo + l;
        var v = x[a];
        if (!(lo <= v && v < hi)) {
            v = v - l * floor((v - lo) / l);
            if (v >= hi) {
                v = v - l;
            }
            if (v < lo) {
                v = v + l;
                if (v >= hi) {
                    v = lo;
                }
            }
        }
        y[a] = v;
    }
    return y;
}

fn query_reach(q: vec3<f32>) -> f32 {
    let m = max(abs(q), abs(params.origin));
    let magnitude = max(m.x, max(m.y, m.z));
    return params.h + (params.h * 1e-4 + magnitude * 1e-6);
}

// A query over a dense box of cells (uniform grid, buckets): the box
// clamped to the array, one row per (y, z).
struct DenseQuery {
    lo: vec3<i32>,
    hi: vec3<i32>,
    rows: u32,
}

fn dense_index(c: vec3<i32>) -> u32 {
    return u32(c.x + params.dims.x * (c.y + params.dims.y * c.z));
}

fn dense_query(q: vec3<f32>) -> DenseQuery {
    let reach = query_reach(q);
    let lo = max(cell_coord(q - vec3<f32>(reach)), vec3<i32>(0));
    let hi = min(cell_coord(q + vec3<f32>(reach)), params.dims - vec3<i32>(1));
    var rows = 0u;
    if (all(lo <= hi)) {
        rows = u32(hi.y - lo.y + 1) * u32(hi.z - lo.z + 1);
    }
    return DenseQuery(lo, hi, rows);
}

// The first and last cell of row t.
fn dense_row(b: DenseQuery, t: u32) -> vec2<u32> {
    let ny = u32(b.hi.y - b.lo.y + 1);
    let y = b.lo.y + i32(t % ny);
    let z = b.lo.z + i32(t / ny);
    return vec2<u32>(dense_index(vec3<i32>(b.lo.x, y, z)), dense_index(vec3<i32>(b.hi.x, y, z)));
}

// Kernels, as eddy_kernels evaluates them from the same f32 constants
// (poly6 for the colour field).
fn poly6_gradient_factor(r2: f32) -> f32 {
    if (r2 < params.h2 && r2 > 0.0) {
        let q = sqrt(r2 * params.inv_h2);
        let a = 1.0 - q * q;
        return params.poly6_curvature * (-6.0 * a * a);
    }
    return 0.0;
}

fn poly6_laplacian(r: f32) -> f32 {
    if (r < params.h) {
        let q = r * params.inv_h;
        let q2 = q * q;
        let d2f = -6.0 * (1.0 - q2) * (1.0 - 5.0 * q2);
        var over_q = -6.0;
        if (q > 0.0) {
            let a = 1.0 - q * q;
            over_q = -6.0 * a * a;
        }
        return params.poly6_curvature * (d2f + 2.0 * over_q);
    }
    return 0.0;
}

// The profiles f(q) and f'(q)/q of eddy_kernels (0 ≤ q < 1), by
// KernelKind code (an override constant: the branch folds at compile time).
fn profile(kind: u32, q2: f32) -> f32 {
    switch kind {
        case 0u: {
            let a = 1.0 - q2;
            return a * a * a;
        }
        case 1u: {
            let a = 1.0 - sqrt(q2);
            return a * a * a;
        }
        case 2u: {
            let q = sqrt(q2);
            let a = 1.0 - q;
            return select(2.0 * a * a * a, 6.0 * (q * q * q - q * q) + 1.0, q <= 0.5);
        }
        default: {
            let q = sqrt(q2);
            let a = 1.0 - q;
            let a2 = a * a;
            return a2 * a2 * (1.0 + 4.0 * q);
        }
    }
}

fn profile_df_over_q(kind: u32, q: f32) -> f32 {
    switch kind {
        case 0u: {
            let a = 1.0 - q * q;
            return -6.0 * a * a;
        }
        case 1u: {
            let a = 1.0 - q;
            return (-3.0 * a * a) / q;
        }
        case 2u: {
            let a = 1.0 - q;
            return select(-6.0 * a * a / q, 18.0 * q - 12.0, q <= 0.5);
        }
        default: {
            let a = 1.0 - q;
            return -20.0 * a * a * a;
        }
    }
}

// The density kernel W(r) from r², as SmoothingKernel::value_r2.
fn density_kernel_r2(r2: f32) -> f32 {
    if (r2 < params.h2) {
        return params.density_value * profile(DENSITY_KERNEL, r2 * params.inv_h2);
    }
    return 0.0;
}

// The pressure-gradient kernel's (dW/dr)/r, as SmoothingKernel::gradient_factor.
fn gradient_factor(r2: f32) -> f32 {
    if (r2 < params.h2 && r2 > 0.0) {
        let q = sqrt(r2 * params.inv_h2);
        return params.gradient_curvature * profile_df_over_q(GRADIENT_KERNEL, q);
    }
    return 0.0;
}

fn viscosity_laplacian(r: f32) -> f32 {
    if (r < params.h) {
        return params.viscosity_curvature * (6.0 * (1.0 - r * params.inv_h));
    }
    return 0.0;
}

// Signed distance from wall k, positive on the fluid side.
fn wall_distance(k: u32, x: vec3<f32>) -> f32 {
    return dot(x - planes[k].point.xyz, planes[k].normal.xyz);
}

// f32 bits mapped so that unsigned order is float order (for atomics).
fn ordered_bits(x: f32) -> u32 {
    let b = bitcast<u32>(x);
    if ((b & 0x80000000u) != 0u) {
        return ~b;
    }
    return b | 0x80000000u;
}

fn is_finite(x: f32) -> bool {
    return (bitcast<u32>(x) & 0x7f800000u) != 0x7f800000u;
}

fn is_finite3(v: vec3<f32>) -> bool {
    return is_finite(v.x) && is_finite(v.y) && is_finite(v.z);
}

// The neighbours of particle i at q, written once for every pass and
// structure: every j ≠ i closer than h, in the structure's candidate
// order (the order of the CPU's scan). `Query`, `query_begin`,
// `query_row` and `candidate` come from the neighbour module composed
// after this prelude.
//     var w = walk_begin(i, q);
//     while (walk_next(&w)) { ... w.j, w.r (= q − x_j), w.r2 ... }
//
// In a periodic box the walk then visits the query's images across the
// periodic faces it is near (eddy_spatial::Periodic): the same query at
// q + shift for each combination of those faces, offsets to the image.
struct Walk {
    b: Query,
    i: u32,
    q: vec3<f32>,
    t: u32,
    k: u32,
    end: u32,
    j: u32,
    r: vec3<f32>,
    r2: f32,
    // The particle's own position, the periodic faces it is near (bits),
    // the shift across each, and the image being walked (0: itself).
    home: vec3<f32>,
    near: u32,
    step: vec3<f32>,
    image: u32,
}

fn walk_begin(i: u32, q: vec3<f32>) -> Walk {
    var near = 0u;
    var step = vec3<f32>(0.0);
    if (params.periodic != 0u) {
        let reach = query_reach(q);
        for (var a = 0u; a < 3u; a = a + 1u) {
            if ((params.periodic >> a & 1u) == 0u) {
                continue;
            }
            if (q[a] - params.box_min[a] < reach) {
                step[a] = params.box_size[a];
                near = near | (1u << a);
            } else if (params.box_min[a] + params.box_size[a] - q[a] < reach) {
                step[a] = -params.box_size[a];
                near = near | (1u << a);
            }
        }
    }
    return Walk(query_begin(q), i, q, 0u, 0u, 0u, NONE, vec3<f32>(0.0), 0.0, q, near, step, 0u);
}

// Moves the walk to the next image of its particle; false when none is left.
fn walk_next_image(w: ptr<function, Walk>) -> bool {
    var mask = (*w).image + 1u;
    while (mask < 8u && (mask & ~(*w).near) != 0u) {
        mask = mask + 1u;
    }
    if (mask >= 8u || (*w).near == 0u) {
        return false;
    }
    (*w).image = mask;
    let pick = vec3<f32>(f32(mask & 1u), f32(mask >> 1u & 1u), f32(mask >> 2u & 1u));
    (*w).q = (*w).home + pick * (*w).step;
    (*w).b = query_begin((*w).q);
    (*w).t = 0u;
    return true;
}

fn walk_next(w: ptr<function, Walk>) -> bool {
    loop {
        if ((*w).k >= (*w).end) {
            if ((*w).t >= (*w).b.rows) {
                if (walk_next_image(w)) {
                    continue;
                }
                return false;
            }
            let range = query_row((*w).b, (*w).t);
            (*w).t = (*w).t + 1u;
            (*w).k = range.x;
            (*w).end = range.y;
            continue;
        }
        let j = candidate((*w).k);
        (*w).k = (*w).k + 1u;
        if (j == NONE || j == (*w).i) {
            continue;
        }
        let r = (*w).q - pos[j].xyz;
        let r2 = dot(r, r);
        if (r2 < params.h2) {
            (*w).j = j;
            (*w).r = r;
            (*w).r2 = r2;
            return true;
        }
    }
    return false;
}
