// Hashed grid (PhysX SPH): the unbounded grid of cells folded onto a
// table of dims cells per axis (64³) by (x mod nx, y mod ny, z mod nz);
// a query reads each concrete cell its box touches once.

struct Query {
    lo: vec3<i32>,
    span: vec3<i32>,
    count: vec3<u32>,
    rows: u32,
}

fn fold(c: i32, n: i32) -> i32 {
    return ((c % n) + n) % n;
}

fn hashed_index(c: vec3<i32>) -> u32 {
    let t = params.dims;
    return u32(fold(c.x, t.x) + t.x * (fold(c.y, t.y) + t.y * fold(c.z, t.z)));
}

fn cell_key(p: vec3<f32>) -> u32 {
    return hashed_index(cell_coord(p));
}

fn query_begin(q: vec3<f32>) -> Query {
    let reach = query_reach(q);
    let lo = cell_coord(q - vec3<f32>(reach));
    let hi = cell_coord(q + vec3<f32>(reach));
    // A box at least as wide as the table covers every concrete cell once.
    let span = hi - lo + vec3<i32>(1);
    let count = vec3<u32>(min(span, params.dims));
    return Query(lo, span, count, count.x * count.y * count.z);
}

fn axis_cell(lo: i32, span: i32, n: i32, k: u32) -> i32 {
    if (span >= n) {
        return i32(k);
    }
    return fold(lo + i32(k), n);
}

fn query_row(b: Query, t: u32) -> vec2<u32> {
    let kx = t % b.count.x;
    let ky = (t / b.count.x) % b.count.y;
    let kz = t / (b.count.x * b.count.y);
    let t3 = params.dims;
    let x = axis_cell(b.lo.x, b.span.x, t3.x, kx);
    let y = axis_cell(b.lo.y, b.span.y, t3.y, ky);
    let z = axis_cell(b.lo.z, b.span.z, t3.z, kz);
    let c = u32(x + t3.x * (y + t3.y * z));
    return vec2<u32>(cell_start[c], cell_start[c + 1u]);
}

fn candidate(k: u32) -> u32 {
    return k;
}
