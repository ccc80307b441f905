// Buckets (Harada 2007): dense voxels of side h/2 with `slots` particle
// slots each (4: the RGBA of Harada's 3-D texture); a particle whose voxel
// is full is in no slot, so no query finds it.

alias Query = DenseQuery;

fn cell_key(p: vec3<f32>) -> u32 {
    return dense_index(cell_coord(p));
}

fn query_begin(q: vec3<f32>) -> Query {
    return dense_query(q);
}

// Slot indices [x, y) of row t; `candidate` reads the particle in a slot.
fn query_row(b: Query, t: u32) -> vec2<u32> {
    let voxels = dense_row(b, t);
    return vec2<u32>(voxels.x * params.slots, (voxels.y + 1u) * params.slots);
}

fn candidate(k: u32) -> u32 {
    return slots[k];
}
