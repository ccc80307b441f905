// Uniform grid (Müller 2003): dense cells over the particles' box, index
// x + nx (y + ny z); a query reads one run of cells per (y, z) row.

alias Query = DenseQuery;

fn cell_key(p: vec3<f32>) -> u32 {
    return dense_index(cell_coord(p));
}

fn query_begin(q: vec3<f32>) -> Query {
    return dense_query(q);
}

// Candidate slots [x, y) of row t.
fn query_row(b: Query, t: u32) -> vec2<u32> {
    let cells = dense_row(b, t);
    return vec2<u32>(cell_start[cells.x], cell_start[cells.y + 1u]);
}

fn candidate(k: u32) -> u32 {
    return k;
}
