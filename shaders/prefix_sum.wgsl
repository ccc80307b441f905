// Exclusive prefix sum of u32 values (Blelloch 1990), in blocks of 512
// elements per workgroup of 256 threads. `scan_blocks` scans each block in
// place and writes its total to `block_sums`; the host scans `block_sums`
// the same way (recursively) and `add_block_offsets` adds each block's
// offset back. Mirrors `eddy_spatial`'s CPU `exclusive_scan`.

struct Params {
    n: u32,
    _pad0: u32,
    _pad1: u32,
    _pad2: u32,
}

@group(0) @binding(0) var<storage, read_write> data: array<u32>;
@group(0) @binding(1) var<storage, read_write> block_sums: array<u32>;
@group(0) @binding(2) var<uniform> params: Params;

const BLOCK: u32 = 512u;
var<workgroup> temp: array<u32, 512>;

@compute @workgroup_size(256)
fn scan_blocks(@builtin(local_invocation_id) lid: vec3<u32>, @builtin(workgroup_id) wid: vec3<u32>) {
    let i = lid.x;
    let a = wid.x * BLOCK + 2u * i;
    let b = a + 1u;
    var va = 0u;
    var vb = 0u;
    if (a < params.n) { va = data[a]; }
    if (b < params.n) { vb = data[b]; }
    temp[2u * i] = va;
    temp[2u * i + 1u] = vb;

    // Up-sweep: build partial sums in place.
    var offset = 1u;
    for (var d = BLOCK / 2u; d > 0u; d = d / 2u) {
        workgroupBarrier();
        if (i < d) {
            let ai = offset * (2u * i + 1u) - 1u;
            let bi = offset * (2u * i + 2u) - 1u;
            temp[bi] = temp[bi] + temp[ai];
        }
        offset = offset * 2u;
    }
    workgroupBarrier();
    if (i == 0u) {
        block_sums[wid.x] = temp[BLOCK - 1u];
        temp[BLOCK - 1u] = 0u;
    }
    // Down-sweep: turn the partial sums into an exclusive scan.
    for (var d = 1u; d < BLOCK; d = d * 2u) {
        offset = offset / 2u;
        workgroupBarrier();
        if (i < d) {
            let ai = offset * (2u * i + 1u) - 1u;
            let bi = offset * (2u * i + 2u) - 1u;
            let t = temp[ai];
            temp[ai] = temp[bi];
            temp[bi] = temp[bi] + t;
        }
    }
    workgroupBarrier();
    if (a < params.n) { data[a] = temp[2u * i]; }
    if (b < params.n) { data[b] = temp[2u * i + 1u]; }
}

@compute @workgroup_size(256)
fn add_block_offsets(@builtin(local_invocation_id) lid: vec3<u32>, @builtin(workgroup_id) wid: vec3<u32>) {
    let a = wid.x * BLOCK + 2u * lid.x;
    let offset = block_sums[wid.x];
    if (a < params.n) { data[a] = data[a] + offset; }
    if (a + 1u < params.n) { data[a + 1u] = data[a + 1u] + offset; }
}
