// Counting sort of particle indices by cell key, the GPU twin of
// `eddy_spatial`'s stable CPU counting sort: histogram (atomic), exclusive
// prefix sum (prefix_sum.wgsl, run by the host), scatter (atomic cursors),
// then each particle placed in its cell's slice by index (into `sorted`,
// copied back by the host) so the result is the stable sort the CPU
// computes, bit for bit, whatever order the atomics ran in.
// Dispatches are 2-D past 65,535 workgroups (index = x + y · width).

struct Params {
    n: u32,
    cells: u32,
    _pad0: u32,
    _pad1: u32,
}

@group(0) @binding(0) var<storage, read> keys: array<u32>;
@group(0) @binding(1) var<storage, read_write> counts: array<atomic<u32>>;
@group(0) @binding(2) var<storage, read_write> order: array<u32>;
@group(0) @binding(3) var<storage, read> cell_start: array<u32>;
@group(0) @binding(4) var<uniform> params: Params;
@group(0) @binding(5) var<storage, read_write> sorted: array<u32>;

@compute @workgroup_size(256)
fn histogram(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = gid.x + gid.y * nwg.x * 256u;
    if (i < params.n) {
        atomicAdd(&counts[keys[i]], 1u);
    }
}

// `counts` holds each cell's start on entry (a copy of cell_start) and is
// used as the cell's cursor.
@compute @workgroup_size(256)
fn scatter(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = gid.x + gid.y * nwg.x * 256u;
    if (i < params.n) {
        let slot = atomicAdd(&counts[keys[i]], 1u);
        order[slot] = i;
    }
}

// Each particle's place in its cell's slice: as many slots past the
// cell's start as the slice holds smaller indices, which is the CPU's
// stable order whatever order the scatter's atomics ran in. One thread
// per slot, one loop over its own cell's slice: no invocation loops longer
// than the largest cell (lavapipe, the software Vulkan the tests run on,
// ends a shader's loops after 65,535 iterations in all, so a single
// thread sorting a large cell would stop half way).
@compute @workgroup_size(256)
fn place(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let s = gid.x + gid.y * nwg.x * 256u;
    if (s >= params.n) {
        return;
    }
    let i = order[s];
    let c = keys[i];
    let start = cell_start[c];
    let end = cell_start[c + 1u];
    var rank = 0u;
    for (var k = start; k < end; k = k + 1u) {
        rank = rank + u32(order[k] < i);
    }
    sorted[start + rank] = i;
}
