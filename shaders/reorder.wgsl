// The particle arrays in the order of the counting sort (`order`), as
// eddy_solvers::Particles::permute puts them on the CPU: each gather_*
// writes one array's sorted copy into scratch the host copies back.
// Composed with the prelude only (it searches no neighbours).

// Gathers into `acc` (recomputed every step, so free as scratch) or
// `keys` (no longer needed once sorted); the host copies them back.
@compute @workgroup_size(256)
fn gather_pos(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let k = thread_index(gid, nwg);
    if (k < params.n) {
        acc[k] = pos[order[k]];
    }
}

@compute @workgroup_size(256)
fn gather_vel(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let k = thread_index(gid, nwg);
    if (k < params.n) {
        acc[k] = vel[order[k]];
    }
}

@compute @workgroup_size(256)
fn gather_half(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let k = thread_index(gid, nwg);
    if (k < params.n) {
        acc[k] = half_vel[order[k]];
    }
}

@compute @workgroup_size(256)
fn gather_phase(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let k = thread_index(gid, nwg);
    if (k < params.n) {
        keys[k] = phase[order[k]];
    }
}

@compute @workgroup_size(256)
fn gather_offset(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let k = thread_index(gid, nwg);
    if (k < params.n) {
        keys[k] = bitcast<u32>(rho_offset[order[k]]);
    }
}

@compute @workgroup_size(256)
fn gather_ids(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let k = thread_index(gid, nwg);
    if (k < params.n) {
        keys[k] = ids[order[k]];
    }
}
