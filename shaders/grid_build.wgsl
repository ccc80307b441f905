// Neighbour structure build on the GPU, for every structure (composed with
// its neighbours_<structure>.wgsl for `cell_key`):
//   bounds          bounding box of the positions (and the first
//                   non-finite one), by workgroup reduction + atomics;
//   slice_bounds    sliced grid: each slice's 2-D cell box, by atomics;
//   slice_sizes     sliced grid: cells per slice (then prefix-summed by
//                   prefix_sum.wgsl into each slice's offset);
//   cell_keys       each particle's cell index;
//   (counting_sort.wgsl then sorts particle indices by key, stably, and
//   reorder.wgsl puts the particle arrays in that order)
//   fill_slots      buckets: the first `slots` particles of each voxel.

var<workgroup> lows: array<vec3<u32>, 256>;
var<workgroup> highs: array<vec3<u32>, 256>;

@compute @workgroup_size(256)
fn bounds(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
          @builtin(local_invocation_index) lid: u32) {
    let i = thread_index(gid, nwg);
    var lo = vec3<u32>(NONE);
    var hi = vec3<u32>(0u);
    if (i < params.n) {
        let p = pos[i].xyz;
        if (is_finite3(p)) {
            lo = vec3<u32>(ordered_bits(p.x), ordered_bits(p.y), ordered_bits(p.z));
            hi = lo;
        } else {
            atomicMin(&stats[STAT_BAD_POSITION], ids[i]);
        }
    }
    lows[lid] = lo;
    highs[lid] = hi;
    for (var stride = WORKGROUP / 2u; stride > 0u; stride = stride / 2u) {
        workgroupBarrier();
        if (lid < stride) {
            lows[lid] = min(lows[lid], lows[lid + stride]);
            highs[lid] = max(highs[lid], highs[lid + stride]);
        }
    }
    if (lid == 0u) {
        let l = lows[0];
        let h = highs[0];
        atomicMin(&stats[STAT_MIN], l.x);
        atomicMin(&stats[STAT_MIN + 1u], l.y);
        atomicMin(&stats[STAT_MIN + 2u], l.z);
        atomicMax(&stats[STAT_MAX], h.x);
        atomicMax(&stats[STAT_MAX + 1u], h.y);
        atomicMax(&stats[STAT_MAX + 2u], h.z);
    }
}

@compute @workgroup_size(256)
fn slice_bounds_of(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = thread_index(gid, nwg);
    if (i >= params.n) {
        return;
    }
    let suv = split(cell_coord(pos[i].xyz));
    let s = u32(suv.x);
    atomicMin(&slice_bounds[4u * s], suv.y);
    atomicMax(&slice_bounds[4u * s + 1u], suv.y);
    atomicMin(&slice_bounds[4u * s + 2u], suv.z);
    atomicMax(&slice_bounds[4u * s + 3u], suv.z);
}

// One thread per slice, and one more that writes the zero the scan turns
// into the total.
@compute @workgroup_size(256)
fn slice_sizes(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let s = thread_index(gid, nwg);
    if (s > params.slice_count) {
        return;
    }
    var size = 0u;
    if (s < params.slice_count) {
        let u0 = atomicLoad(&slice_bounds[4u * s]);
        let u1 = atomicLoad(&slice_bounds[4u * s + 1u]);
        let v0 = atomicLoad(&slice_bounds[4u * s + 2u]);
        let v1 = atomicLoad(&slice_bounds[4u * s + 3u]);
        if (u0 <= u1) {
            size = u32(u1 - u0 + 1) * u32(v1 - v0 + 1);
        }
    }
    slice_offsets[s] = size;
}

@compute @workgroup_size(256)
fn cell_keys(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = thread_index(gid, nwg);
    if (i < params.n) {
        keys[i] = cell_key(pos[i].xyz);
    }
}

// One thread per voxel: after the stable sort a voxel's particles are
// contiguous and in index order, so its first `slots` are the ones the CPU
// keeps (the lowest indices); the rest are dropped and counted.
@compute @workgroup_size(256)
fn fill_slots(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let v = thread_index(gid, nwg);
    if (v >= params.cells) {
        return;
    }
    let start = cell_start[v];
    let end = cell_start[v + 1u];
    for (var s = 0u; s < params.slots; s = s + 1u) {
        var slot = NONE;
        if (start + s < end) {
            slot = start + s;
        }
        slots[v * params.slots + s] = slot;
    }
    if (end - start > params.slots) {
        atomicAdd(&stats[STAT_DROPPED], end - start - params.slots);
    }
}
