// Density by kernel summation (Müller 2003, eq. 3, with the model's
// density kernel), the continuity form's per-particle offset, and pressure from the
// equation of state: the GPU twin of eddy_solvers::physics::density and
// FluidParams::pressure.

@compute @workgroup_size(256)
fn density(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = thread_index(gid, nwg);
    if (i >= params.n) {
        return;
    }
    let q = pos[i].xyz;
    let w0 = density_kernel_r2(0.0);
    let single = params.fluid_count == 1u;
    // One fluid: m (W(0) + Σ W); several: m_i W(0) + Σ m_j W, as on the CPU.
    var sum = w0;
    if (!single) {
        sum = fluids[phase[i]].mass * w0;
    }
    var w = walk_begin(i, q);
    while (walk_next(&w)) {
        if (single) {
            sum = sum + density_kernel_r2(w.r2);
        } else {
            sum = sum + fluids[phase[w.j]].mass * density_kernel_r2(w.r2);
        }
    }
    if (single) {
        rho[i] = fluids[0].mass * sum;
    } else {
        rho[i] = sum;
    }
}

// 1/κ_i, κ_i = −⅓ Σ_j (m_j/ρ0_j) r_ij·∇W (the gradient kernel), floored at ½: the GPU
// twin of eddy_solvers::physics::inverse_renormalisation.
@compute @workgroup_size(256)
fn renormalisation(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = thread_index(gid, nwg);
    if (i >= params.n) {
        return;
    }
    let q = pos[i].xyz;
    var sum = 0.0;
    var w = walk_begin(i, q);
    while (walk_next(&w)) {
        let f = fluids[phase[w.j]];
        sum = sum + (f.mass / f.rest_density) * w.r2 * gradient_factor(w.r2);
    }
    inv_kappa[i] = 1.0 / max(-sum / 3.0, 0.5);
}

// x^γ: by repeated multiplication for whole γ up to 16 (a few ulp, where
// GPU pow = exp2(γ log2 x) loses digits near x = 1), else pow.
fn power(x: f32, gamma: f32) -> f32 {
    let whole = round(gamma);
    if (whole == gamma && gamma >= 1.0 && gamma <= 16.0) {
        var result = 1.0;
        var base = x;
        var e = u32(whole);
        loop {
            if ((e & 1u) != 0u) {
                result = result * base;
            }
            e = e >> 1u;
            if (e == 0u) {
                break;
            }
            base = base * base;
        }
        return result;
    }
    return pow(x, gamma);
}

@compute @workgroup_size(256)
fn pressure(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = thread_index(gid, nwg);
    if (i >= params.n) {
        return;
    }
    let f = fluids[phase[i]];
    var density = rho[i];
    if (DENSITY_FORM == DENSITY_CONTINUITY) {
        // The sum (walls included) plus the particle's offset, anchored at
        // its first step to read rest density: the twin of
        // eddy_solvers::physics::continuity_density.
        var offset = rho_offset[i];
        if (!is_finite(offset)) {
            offset = f.rest_density - density;
            rho_offset[i] = offset;
        }
        density = density + offset;
        rho[i] = density;
    }
    var p: f32;
    if (f.eos == EOS_LINEAR) {
        p = f.stiffness * (density - f.rest_density);
    } else {
        p = f.stiffness * (power(density / f.rest_density, f.gamma) - 1.0);
    }
    if (f.clamp_negative != 0u) {
        p = max(p, 0.0);
    }
    if (f.background_pressure != 0.0) {
        p = p + f.background_pressure;
    }
    prs[i] = p;
}
