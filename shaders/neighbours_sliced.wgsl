// Sliced grid (Harada 2007b): slices of one cell along an axis, each
// storing the 2-D box of its occupied cells; cell (s, u, v) has index
// offset[s] + (v − v0[s]) w[s] + (u − u0[s]).

struct Query {
    lo: vec3<i32>,
    hi: vec3<i32>,
    rows: u32,
}

fn bound(s: u32, k: u32) -> i32 {
    return atomicLoad(&slice_bounds[4u * s + k]);
}

fn cell_key(p: vec3<f32>) -> u32 {
    let suv = split(cell_coord(p));
    let s = u32(suv.x);
    let u0 = bound(s, 0u);
    let w = u32(bound(s, 1u) - u0 + 1);
    return slice_offsets[s] + u32(suv.z - bound(s, 2u)) * w + u32(suv.y - u0);
}

fn query_begin(q: vec3<f32>) -> Query {
    let reach = query_reach(q);
    var lo = split(cell_coord(q - vec3<f32>(reach)));
    var hi = split(cell_coord(q + vec3<f32>(reach)));
    lo.x = max(lo.x, 0);
    hi.x = min(hi.x, i32(params.slice_count) - 1);
    var rows = 0u;
    if (lo.x <= hi.x) {
        rows = u32(hi.x - lo.x + 1) * u32(hi.z - lo.z + 1);
    }
    return Query(lo, hi, rows);
}

fn query_row(b: Query, t: u32) -> vec2<u32> {
    let nv = u32(b.hi.z - b.lo.z + 1);
    let s = u32(b.lo.x) + t / nv;
    let v = b.lo.z + i32(t % nv);
    let u0 = bound(s, 0u);
    let u1 = bound(s, 1u);
    let v0 = bound(s, 2u);
    let v1 = bound(s, 3u);
    let ua = max(b.lo.y, u0);
    let ub = min(b.hi.y, u1);
    if (ua > ub || v < v0 || v > v1) {
        return vec2<u32>(0u, 0u);
    }
    let row = slice_offsets[s] + u32(v - v0) * u32(u1 - u0 + 1);
    return vec2<u32>(cell_start[row + u32(ua - u0)], cell_start[row + u32(ub - u0) + 1u]);
}

fn candidate(k: u32) -> u32 {
    return k;
}
