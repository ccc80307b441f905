// Walls: Harada's wall density Z_wall(d) (a table made on the host by
// eddy_solvers::WallWeightTable, interpolated the same way) and push-back,
// and Müller's clamp-and-reflect: the GPU twin of eddy_solvers::boundary.

// Signed distance from wall k, positive on the fluid side.
fn wall_distance(k: u32, x: vec3<f32>) -> f32 {
    return dot(x - planes[k].point.xyz, planes[k].normal.xyz);
}

fn wall_weight(d: f32) -> f32 {
    return wall_weight_at(0u, d);
}

// The table at `offset` in wall_table (0: Z; table_len: the no-slip V),
// interpolated as WallWeightTable::value.
fn wall_weight_at(offset: u32, d: f32) -> f32 {
    if (d >= params.h) {
        return 0.0;
    }
    let t = max(d, 0.0) / params.table_step;
    let k = min(u32(t), params.table_len - 2u);
    let f = t - f32(k);
    return wall_table[offset + k] * (1.0 - f) + wall_table[offset + k + 1u] * f;
}

@compute @workgroup_size(256)
fn wall_density(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = thread_index(gid, nwg);
    if (i >= params.n) {
        return;
    }
    // The table is for fluid 0's mass; other fluids weigh in proportion.
    let scale = fluids[phase[i]].mass / fluids[0].mass;
    let x = pos[i].xyz;
    var z = 0.0;
    for (var k = 0u; k < params.plane_count; k = k + 1u) {
        z = z + wall_weight(wall_distance(k, x));
    }
    rho[i] = rho[i] + scale * z;
}

// dZ/dd of wall_weight's interpolation (zero where it is flat), as
// WallWeightTable::slope.
fn wall_slope(d: f32) -> f32 {
    if (d < 0.0 || d >= params.h) {
        return 0.0;
    }
    let k = min(u32(d / params.table_step), params.table_len - 2u);
    return (wall_table[k + 1u] - wall_table[k]) / params.table_step;
}

// The force the walls' density implies, a = −(p/ρ²) scale Σ Z'(d) n: the
// GPU twin of WallWeightTable::pressure_acceleration.
@compute @workgroup_size(256)
fn wall_pressure(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = thread_index(gid, nwg);
    if (i >= params.n) {
        return;
    }
    let x = pos[i].xyz;
    var gradient = vec3<f32>(0.0);
    for (var k = 0u; k < params.plane_count; k = k + 1u) {
        let slope = wall_slope(wall_distance(k, x));
        if (slope != 0.0) {
            gradient = gradient + slope * planes[k].normal.xyz;
        }
    }
    let p = prs[i];
    if (p == 0.0 || all(gradient == vec3<f32>(0.0))) {
        return;
    }
    let scale = fluids[phase[i]].mass / fluids[0].mass;
    let r = rho[i];
    acc[i] = acc[i] + vec4<f32>(gradient * (-scale * p / (r * r)), 0.0);
}

// No-slip walls, a = −(μ/ρ) Σ V(d) v with V the table's second half
// (eddy_solvers::WallWeightTable::viscous): the GPU twin of
// WallWeightTable::viscous_acceleration.
@compute @workgroup_size(256)
fn wall_viscosity(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = thread_index(gid, nwg);
    if (i >= params.n) {
        return;
    }
    let x = pos[i].xyz;
    var sum = 0.0;
    for (var k = 0u; k < params.plane_count; k = k + 1u) {
        // point.w: 1 for a no-slip wall.
        if (planes[k].point.w != 0.0) {
            sum = sum + wall_weight_at(params.table_len, wall_distance(k, x));
        }
    }
    if (sum == 0.0) {
        return;
    }
    let mu = fluids[phase[i]].viscosity;
    acc[i] = acc[i] + vec4<f32>(vel[i].xyz * (-mu * sum / rho[i]), 0.0);
}

@compute @workgroup_size(256)
fn push_back(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = thread_index(gid, nwg);
    if (i >= params.n) {
        return;
    }
    let x = pos[i].xyz;
    var a = vec3<f32>(0.0);
    for (var k = 0u; k < params.plane_count; k = k + 1u) {
        let d = wall_distance(k, x);
        if (d < params.push_distance) {
            a = a + (params.push_distance - d) / (params.dt * params.dt) * planes[k].normal.xyz;
        }
    }
    acc[i] = acc[i] + vec4<f32>(a, 0.0);
}

@compute @workgroup_size(256)
fn collide(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = thread_index(gid, nwg);
    if (i >= params.n) {
        return;
    }
    var x = pos[i].xyz;
    var v = vel[i].xyz;
    for (var k = 0u; k < params.plane_count; k = k + 1u) {
        let d = wall_distance(k, x);
        if (d < 0.0) {
            let n = planes[k].normal.xyz;
            x = x - d * n;
            let vn = dot(v, n);
            if (vn < 0.0) {
                v = v - (1.0 + params.restitution) * vn * n;
            }
        }
    }
    pos[i] = vec4<f32>(x, 0.0);
    vel[i] = vec4<f32>(v, 0.0);
}
