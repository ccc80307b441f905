// The time-step pass's maxima: the largest ρ/ρ0, |a| and |v| (workgroup
// reduction, then one atomic per workgroup), the particles that have them
// (a second pass: the lowest id whose value equals the maximum), and the
// lowest id of any particle whose value is not finite. The host reads them
// back and applies eddy_solvers::timestep::assess, as the CPU does.

var<workgroup> best: array<vec3<u32>, 256>;

// (ρ/ρ0, |a|, |v|) of particle i, and whether each is finite. Before the
// first integration the continuity form's ρ is rest density by
// construction: its summed density is measured instead, so a start with
// particles on top of each other is still caught (as on the CPU).
fn measures(i: u32) -> vec3<f32> {
    var density = rho[i];
    if (DENSITY_FORM == DENSITY_CONTINUITY && params.started == 0u) {
        density = density - rho_offset[i];
    }
    let ratio = density / fluids[phase[i]].rest_density;
    return vec3<f32>(ratio, length(acc[i].xyz), length(vel[i].xyz));
}

fn finite_measures(i: u32) -> vec3<bool> {
    let m = measures(i);
    return vec3<bool>(is_finite(m.x) && is_finite(prs[i]) && is_finite(rho[i]),
                      is_finite3(acc[i].xyz) && is_finite(m.y),
                      is_finite3(vel[i].xyz) && is_finite(m.z));
}

@compute @workgroup_size(256)
fn maxima(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
          @builtin(local_invocation_index) lid: u32) {
    let i = thread_index(gid, nwg);
    var mine = vec3<u32>(0u);
    if (i < params.n) {
        let m = measures(i);
        let ok = finite_measures(i);
        // Non-negative finite floats order as their bits.
        if (ok.x) { mine.x = bitcast<u32>(m.x); } else { atomicMin(&stats[STAT_BAD_DENSITY], ids[i]); }
        if (ok.y) { mine.y = bitcast<u32>(m.y); } else { atomicMin(&stats[STAT_BAD_ACCEL], ids[i]); }
        if (ok.z) { mine.z = bitcast<u32>(m.z); } else { atomicMin(&stats[STAT_BAD_SPEED], ids[i]); }
    }
    best[lid] = mine;
    for (var stride = WORKGROUP / 2u; stride > 0u; stride = stride / 2u) {
        workgroupBarrier();
        if (lid < stride) {
            best[lid] = max(best[lid], best[lid + stride]);
        }
    }
    if (lid == 0u) {
        atomicMax(&stats[STAT_RATIO], best[0].x);
        atomicMax(&stats[STAT_ACCEL], best[0].y);
        atomicMax(&stats[STAT_SPEED], best[0].z);
    }
}

@compute @workgroup_size(256)
fn arg_maxima(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = thread_index(gid, nwg);
    if (i >= params.n) {
        return;
    }
    let m = measures(i);
    let ok = finite_measures(i);
    if (ok.x && bitcast<u32>(m.x) == atomicLoad(&stats[STAT_RATIO])) {
        atomicMin(&stats[STAT_RATIO_ID], ids[i]);
    }
    if (ok.y && bitcast<u32>(m.y) == atomicLoad(&stats[STAT_ACCEL])) {
        atomicMin(&stats[STAT_ACCEL_ID], ids[i]);
    }
    if (ok.z && bitcast<u32>(m.z) == atomicLoad(&stats[STAT_SPEED])) {
        atomicMin(&stats[STAT_SPEED_ID], ids[i]);
    }
}
