// Walls: Harada's wall density Z_wall(d) (a table made on the host by
// eddy_solvers::WallWeightTable, interpolated the same way) and push-back,
// Müller's clamp-and-reflect, and mirror walls: the GPU twin of
// eddy_solvers::boundary and eddy_solvers::mirror.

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

// Mirror walls (eddy_solvers::mirror): the images of the fluid in every
// wall within h of the particle, and in every set of two or three
// mutually orthogonal such walls (a box's edges and corners). The CPU
// lists the same images (all its images whose walls are all within reach;
// an image with a wall farther than h adds nothing). Sets of walls are
// bit masks: no arrays indexed at run time.

// The walls within h of x, as bits of their index.
fn mirror_walls(x: vec3<f32>) -> u32 {
    var near = 0u;
    for (var k = 0u; k < min(params.plane_count, MIRROR_PLANES); k = k + 1u) {
        if (wall_distance(k, x) < params.h) {
            near = near | (1u << k);
        }
    }
    return near;
}

// One past the largest set of walls (bits): every set is visited in the
// same order by every invocation, whatever its near walls (the host
// refuses mirror walls past the prelude's MIRROR_PLANES planes).

fn mirror_sets() -> u32 {
    return 1u << min(params.plane_count, MIRROR_PLANES);
}

// Whether the set of walls `walls` (bits) makes an image: one wall, or two
// or three mutually orthogonal ones.
fn is_image(walls: u32) -> bool {
    let count = countOneBits(walls);
    if (count == 0u || count > 3u) {
        return false;
    }
    for (var a = 0u; a < 32u; a = a + 1u) {
        if ((walls >> a & 1u) == 0u) {
            continue;
        }
        for (var b = a + 1u; b < 32u; b = b + 1u) {
            if ((walls >> b & 1u) != 0u
                && abs(dot(planes[a].normal.xyz, planes[b].normal.xyz)) >= 1e-4) {
                return false;
            }
        }
    }
    return true;
}

// The image of a point through the set `walls`: one reflection after another.
fn reflect_point(walls: u32, x: vec3<f32>) -> vec3<f32> {
    var y = x;
    for (var k = 0u; k < 32u; k = k + 1u) {
        if ((walls >> k & 1u) != 0u) {
            y = y - 2.0 * wall_distance(k, y) * planes[k].normal.xyz;
        }
    }
    return y;
}

// The image of a vector (an offset, a velocity).
fn reflect_vector(walls: u32, v: vec3<f32>) -> vec3<f32> {
    var y = v;
    for (var k = 0u; k < 32u; k = k + 1u) {
        if ((walls >> k & 1u) != 0u) {
            let n = planes[k].normal.xyz;
            y = y - 2.0 * dot(y, n) * n;
        }
    }
    return y;
}

// ρ_i += Σ_g Σ_j m_j W(x_i − g x_j): the GPU twin of the CPU's mirror
// branch of the wall-density pass. |x_i − g x_j| = |g x_i − x_j|, so one
// walk at g x_i finds the images (the particle's own one included).
@compute @workgroup_size(256)
fn mirror_density(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = thread_index(gid, nwg);
    if (i >= params.n) {
        return;
    }
    let x = pos[i].xyz;
    let near = mirror_walls(x);
    if (near == 0u) {
        return;
    }
    var sum = 0.0;
    for (var walls = 1u; walls < mirror_sets(); walls = walls + 1u) {
        if ((walls & ~near) == 0u && is_image(walls)) {
            var w = walk_begin(NONE, reflect_point(walls, x));
            while (walk_next(&w)) {
                sum = sum + fluids[phase[w.j]].mass * density_kernel_r2(w.r2);
            }
        }
    }
    rho[i] = rho[i] + sum;
}

// The images' pressure and viscosity forces, the fluid's pair forces with
// x_j → g x_j, v_j → g v_j and p_j → p_j + ρ_j g·(g x_j − x_j): the GPU twin of the CPU's mirror branch of
// the wall-pressure pass.
@compute @workgroup_size(256)
fn mirror_forces(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = thread_index(gid, nwg);
    if (i >= params.n) {
        return;
    }
    let x = pos[i].xyz;
    let near = mirror_walls(x);
    if (near == 0u) {
        return;
    }
    let rho_i = rho[i];
    let p_i = prs[i];
    let v_i = vel[i].xyz;
    let mu_i = fluids[phase[i]].viscosity;
    let own = p_i / (rho_i * rho_i);
    let renormalised = PRESSURE_FORM == PRESSURE_RENORMALISED;
    var inv_kappa_i = 1.0;
    if (renormalised) {
        inv_kappa_i = inv_kappa[i];
    }
    var pressure = vec3<f32>(0.0);
    var viscous = vec3<f32>(0.0);
    // Every non-empty subset of the near walls.
    for (var walls = 1u; walls < mirror_sets(); walls = walls + 1u) {
        if ((walls & ~near) != 0u || !is_image(walls)) {
            continue;
        }
        var w = walk_begin(NONE, reflect_point(walls, x));
        while (walk_next(&w)) {
            let j = w.j;
            // The walk's offset g x_i − x_j, seen from x_i: x_i − g x_j.
            let r = reflect_vector(walls, w.r);
            let rho_j = rho[j];
            var inv_kappa_j = 1.0;
            if (renormalised) {
                inv_kappa_j = inv_kappa[j];
            }
            // The image's pressure: hydrostatic equilibrium continued past
            // the walls, p_j + ρ_j g·(g x_j − x_j), by at most p_j either way
            // (the CPU's Imaged::image_pressure).
            let x_j = pos[j].xyz;
            let own_j = max(prs[j], 0.0);
            let p_j = prs[j] + clamp(rho_j * dot(params.gravity, reflect_point(walls, x_j) - x_j), -own_j, own_j);
            let coef = pressure_coefficient(rho_i, p_i, own, inv_kappa_i, rho_j, p_j, inv_kappa_j);
            let m_j = fluids[phase[j]].mass;
            if (w.r2 > 0.0) {
                pressure = pressure - r * (m_j * coef * gradient_factor(w.r2));
            }
            if (params.any_viscosity != 0u) {
                let mu = 0.5 * (mu_i + fluids[phase[j]].viscosity);
                let lap = viscous_weight(w.r2);
                viscous = viscous + (reflect_vector(walls, vel[j].xyz) - v_i) * (m_j * mu * lap / rho_j);
            }
        }
    }
    acc[i] = acc[i] + vec4<f32>((pressure + viscous) / rho_i, 0.0);
}
