// Brute force, the reference: every particle is a candidate.

struct Query {
    rows: u32,
}

fn cell_key(p: vec3<f32>) -> u32 {
    return 0u;
}

fn query_begin(q: vec3<f32>) -> Query {
    return Query(1u);
}

fn query_row(b: Query, t: u32) -> vec2<u32> {
    return vec2<u32>(0u, params.n);
}

fn candidate(k: u32) -> u32 {
    return k;
}
