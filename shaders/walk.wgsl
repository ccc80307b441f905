// The neighbour walk, composed after the structure's neighbour module (its
// `Query`, `query_begin`, `query_row` and `candidate`) into every pass that
// searches neighbours (eddy_wgpu::compose::PassSpec::neighbours): it reads
// `pos` and the structure's buffers.

// The neighbours of particle i at q, written once for every pass and
// structure: every j ≠ i closer than h, in the structure's candidate
// order (the order of the CPU's scan). `Query`, `query_begin`,
// `query_row` and `candidate` come from the neighbour module composed
// after this prelude.
//     var w = walk_begin(i, q);
//     while (walk_next(&w)) { ... w.j, w.r (= q − x_j), w.r2 ... }
//
// In a periodic box the walk then visits the query's images across the
// periodic faces it is near (eddy_spatial::Periodic): the same query at
// q + shift for each combination of those faces, offsets to the image.
struct Walk {
    b: Query,
    i: u32,
    q: vec3<f32>,
    t: u32,
    k: u32,
    end: u32,
    j: u32,
    r: vec3<f32>,
    r2: f32,
    // The particle's own position, the periodic faces it is near (bits),
    // the shift across each, and the image being walked (0: itself).
    home: vec3<f32>,
    near: u32,
    step: vec3<f32>,
    image: u32,
}

fn walk_begin(i: u32, q: vec3<f32>) -> Walk {
    var near = 0u;
    var step = vec3<f32>(0.0);
    if (params.periodic != 0u) {
        let reach = query_reach(q);
        for (var a = 0u; a < 3u; a = a + 1u) {
            if ((params.periodic >> a & 1u) == 0u) {
                continue;
            }
            if (q[a] - params.box_min[a] < reach) {
                step[a] = params.box_size[a];
                near = near | (1u << a);
            } else if (params.box_min[a] + params.box_size[a] - q[a] < reach) {
                step[a] = -params.box_size[a];
                near = near | (1u << a);
            }
        }
    }
    return Walk(query_begin(q), i, q, 0u, 0u, 0u, NONE, vec3<f32>(0.0), 0.0, q, near, step, 0u);
}

// Moves the walk to the next image of its particle; false when none is left.
fn walk_next_image(w: ptr<function, Walk>) -> bool {
    var mask = (*w).image + 1u;
    while (mask < 8u && (mask & ~(*w).near) != 0u) {
        mask = mask + 1u;
    }
    if (mask >= 8u || (*w).near == 0u) {
        return false;
    }
    (*w).image = mask;
    let pick = vec3<f32>(f32(mask & 1u), f32(mask >> 1u & 1u), f32(mask >> 2u & 1u));
    (*w).q = (*w).home + pick * (*w).step;
    (*w).b = query_begin((*w).q);
    (*w).t = 0u;
    return true;
}

fn walk_next(w: ptr<function, Walk>) -> bool {
    loop {
        if ((*w).k >= (*w).end) {
            if ((*w).t >= (*w).b.rows) {
                if (walk_next_image(w)) {
                    continue;
                }
                return false;
            }
            let range = query_row((*w).b, (*w).t);
            (*w).t = (*w).t + 1u;
            (*w).k = range.x;
            (*w).end = range.y;
            continue;
        }
        let j = candidate((*w).k);
        (*w).k = (*w).k + 1u;
        if (j == NONE || j == (*w).i) {
            continue;
        }
        let r = (*w).q - pos[j].xyz;
        let r2 = dot(r, r);
        if (r2 < params.h2) {
            (*w).j = j;
            (*w).r = r;
            (*w).r2 = r2;
            return true;
        }
    }
    return false;
}
