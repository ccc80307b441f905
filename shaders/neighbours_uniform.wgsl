// Uniform grid (Müller 2003): dense cells over the particles' box, index
// x + nx (y + ny z); a query reads one run of cells per (y, z) row.

struct Query {
    lo: vec3<i32>,
    hi: vec3<i32>,
    rows: u32,
}

fn dense_index(c: vec3<i32>) -> u32 {
    return u32(c.x + params.dims.x * (c.y + params.dims.y * c.z));
}

fn cell_key(p: vec3<f32>) -> u32 {
    return dense_index(cell_coord(p));
}

fn query_begin(q: vec3<f32>) -> Query {
    let reach = query_reach(q);
    let lo = max(cell_coord(q - vec3<f32>(reach)), vec3<i32>(0));
    let hi = min(cell_coord(q + vec3<f32>(reach)), params.dims - vec3<i32>(1));
    var rows = 0u;
    if (all(lo <= hi)) {
        rows = u32(hi.y - lo.y + 1) * u32(hi.z - lo.z + 1);
    }
    return Query(lo, hi, rows);
}

// Candidate slots [x, y) of row t.
fn query_row(b: Query, t: u32) -> vec2<u32> {
    let ny = u32(b.hi.y - b.lo.y + 1);
    let y = b.lo.y + i32(t % ny);
    let z = b.lo.z + i32(t / ny);
    let first = dense_index(vec3<i32>(b.lo.x, y, z));
    let last = dense_index(vec3<i32>(b.hi.x, y, z));
    return vec2<u32>(cell_start[first], cell_start[last + 1u]);
}

fn candidate(k: u32) -> u32 {
    return k;
}
