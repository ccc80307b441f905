//! Particle arrangements for benchmarks, comparisons and examples.

use glam::Vec3;

/// A block of `counts[0] × counts[1] × counts[2]` particles on a
/// cell-centred cubic lattice of spacing `spacing` whose lower corner is
/// `origin`: particle `(i, j, k)` sits at `origin + (i + ½, j + ½, k + ½)·spacing`,
/// so no particle lies on a cell boundary of a grid anchored at `origin`.
/// Ordered with `x` fastest, then `y`, then `z`.
pub fn lattice_block(counts: [usize; 3], spacing: f32, origin: Vec3) -> Vec<Vec3> {
    let [nx, ny, nz] = counts;
    let mut out = Vec::with_capacity(nx * ny * nz);
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                let c = Vec3::new(i as f32 + 0.5, j as f32 + 0.5, k as f32 + 0.5);
                out.push(origin + c * spacing);
            }
        }
    }
    out
}

/// The dam-break column of the benchmark scene: `nx × 2nx × nx` particles
/// (x, y up, z) at spacing `dx`, in the corner at the origin.
/// `nx = 20, 32, 51, 80` give 16,000, 65,536, 265,302 and 1,024,000 particles.
pub fn dam_break_block(nx: usize, dx: f32) -> Vec<Vec3> {
    lattice_block([nx, 2 * nx, nx], dx, Vec3::ZERO)
}

/// The `nx` whose [`dam_break_block`] has at least `n` particles.
pub fn dam_break_nx(n: usize) -> usize {
    let mut nx = 1;
    while 2 * nx * nx * nx < n {
        nx += 1;
    }
    nx
}
