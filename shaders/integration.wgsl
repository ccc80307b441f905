// Time integration: explicit Euler (Harada), symplectic Euler, leap-frog
// (Müller): the GPU twin of eddy_solvers::Integrator::advance.

@compute @workgroup_size(256)
fn integrate(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = thread_index(gid, nwg);
    if (i >= params.n) {
        return;
    }
    let dt = params.dt;
    let a = acc[i].xyz;
    var x = pos[i].xyz;
    var v = vel[i].xyz;
    if (params.integrator == INTEGRATOR_EXPLICIT_EULER) {
        x = x + v * dt;
        v = v + a * dt;
    } else if (params.integrator == INTEGRATOR_SYMPLECTIC_EULER) {
        v = v + a * dt;
        x = x + v * dt;
    } else {
        var previous = half_vel[i].xyz;
        if (params.started == 0u) {
            previous = v - a * (0.5 * dt);
        }
        let half = previous + a * dt;
        half_vel[i] = vec4<f32>(half, 0.0);
        x = x + half * dt;
        v = half + a * (0.5 * dt);
    }
    if (params.periodic != 0u) {
        x = wrap_periodic(x);
    }
    pos[i] = vec4<f32>(x, 0.0);
    vel[i] = vec4<f32>(v, 0.0);
}
