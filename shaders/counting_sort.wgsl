// Counting sort of particle indices by cell key, the GPU twin of
// `eddy_spatial`'s stable CPU counting sort: histogram (atomic), exclusive
// prefix sum (prefix_sum.wgsl, run by the host), scatter (atomic cursors),
// then each cell's slice sorted by index so the result is the stable sort
// the CPU computes, bit for bit, whatever order the atomics ran in.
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

// Insertion sort of one cell's slice, one thread per cell: quadratic in
// the cell's count, meant for cells of a handful of particles.
@compute @workgroup_size(256)
fn sort_cells(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let c = gid.x + gid.y * nwg.x * 256u;
    if (c >= params.cells) {
        return;
    }
    let start = cell_start[c];
    let end = cell_start[c + 1u];
    for (var k = start + 1u; k < end; k = k + 1u) {
        let v = order[k];
        var j = k;
        loop {
            if (j <= start) { break; }
            let prev = order[j - 1u];
            if (prev <= v) { break; }
            order[j] = prev;
            j = j - 1u;
        }
        order[j] = v;
    }
}
