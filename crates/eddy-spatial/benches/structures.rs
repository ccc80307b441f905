//! `cargo bench -p eddy-spatial`: build time and one full neighbour pass
//! (every neighbour of every particle visited) for each structure, on the
//! dam-break block of the benchmark scene (spacing h/2, h = 0.04 m) at
//! 16,000, 265,302 and 1,024,000 particles, and the Verlet-list build from
//! each. Divan prints medians.

use std::sync::OnceLock;

use divan::Bencher;
use eddy_spatial::{
    BruteForce, Buckets, HashedGrid, NeighbourSearch, Schedule, SlicedGrid, UniformGrid,
    VerletLists, samples,
};
use glam::Vec3;
use rayon::prelude::*;

fn main() {
    divan::main();
}

const H: f32 = 0.04;
/// `nx` of the `nx × 2nx × nx` block.
const NX: [usize; 3] = [20, 51, 80];

fn positions(nx: usize) -> &'static [Vec3] {
    static BLOCKS: OnceLock<Vec<(usize, Vec<Vec3>)>> = OnceLock::new();
    let blocks = BLOCKS.get_or_init(|| {
        NX.iter()
            .map(|&nx| (nx, samples::dam_break_block(nx, H / 2.0)))
            .collect()
    });
    blocks
        .iter()
        .find(|(n, _)| *n == nx)
        .map(|(_, p)| p.as_slice())
        .unwrap_or_default()
}

fn built<S: NeighbourSearch + Default>(nx: usize) -> S {
    let mut s = S::default();
    if let Err(e) = s.build(positions(nx), H) {
        eprintln!("build failed: {e}");
    }
    s
}

/// What a density pass does per neighbour, minus the kernel: enough work
/// that the visit cannot be optimised away.
fn full_pass<S: NeighbourSearch>(s: &S, out: &mut [f32]) {
    out.par_iter_mut().enumerate().for_each(|(i, o)| {
        let mut acc = 0.0;
        s.for_each_neighbour(i, |n| acc += n.r2);
        *o = acc;
    });
}

fn build<S: NeighbourSearch + Default>(bencher: Bencher<'_, '_>, nx: usize) {
    let mut s = built::<S>(nx);
    let points = positions(nx);
    bencher
        .counter(divan::counter::ItemsCount::new(points.len()))
        .bench_local(|| s.build(points, H));
}

fn par_build<S: NeighbourSearch + Default>(bencher: Bencher<'_, '_>, nx: usize) {
    let mut s = built::<S>(nx);
    let points = positions(nx);
    bencher
        .counter(divan::counter::ItemsCount::new(points.len()))
        .bench_local(|| s.build_with(points, H, Schedule::Parallel));
}

fn neighbour_pass<S: NeighbourSearch + Default>(bencher: Bencher<'_, '_>, nx: usize) {
    let s = built::<S>(nx);
    let mut out = vec![0.0; s.len()];
    bencher
        .counter(divan::counter::ItemsCount::new(s.len()))
        .bench_local(|| full_pass(&s, &mut out));
}

/// Verlet lists within `h` with a skin of `h / 10` (the solver's default),
/// built in parallel from the structure, on the block sorted by the
/// structure's cell order as the solver keeps its particles.
fn list_par_build<S: NeighbourSearch + Default>(bencher: Bencher<'_, '_>, nx: usize) {
    let skin = H / 10.0;
    let s = built::<S>(nx);
    let points = eddy_spatial::gather(&s.cell_order(), positions(nx));
    let mut s = S::default();
    if let Err(e) = s.build(&points, H + skin) {
        eprintln!("build failed: {e}");
    }
    let mut lists = VerletLists::default();
    bencher
        .counter(divan::counter::ItemsCount::new(points.len()))
        .bench_local(|| lists.build_with(&s, &points, H, skin, Schedule::Parallel));
}

/// One module per structure, so the report reads `uniform::build` etc.
macro_rules! structure_benches {
    ($name:ident, $structure:ty) => {
        mod $name {
            use super::*;

            #[divan::bench(args = NX, sample_count = 20)]
            fn build(bencher: Bencher<'_, '_>, nx: usize) {
                super::build::<$structure>(bencher, nx);
            }

            #[divan::bench(args = NX, sample_count = 20)]
            fn par_build(bencher: Bencher<'_, '_>, nx: usize) {
                super::par_build::<$structure>(bencher, nx);
            }

            #[divan::bench(args = NX, sample_count = 20)]
            fn neighbour_pass(bencher: Bencher<'_, '_>, nx: usize) {
                super::neighbour_pass::<$structure>(bencher, nx);
            }

            #[divan::bench(args = NX, sample_count = 10)]
            fn list_par_build(bencher: Bencher<'_, '_>, nx: usize) {
                super::list_par_build::<$structure>(bencher, nx);
            }
        }
    };
}

structure_benches!(uniform, UniformGrid);
structure_benches!(hashed, HashedGrid);
structure_benches!(buckets, Buckets);
structure_benches!(sliced, SlicedGrid);

/// Brute force only at the smallest size: O(n²) (2.6 × 10⁸ pairs there).
#[divan::bench(sample_count = 5)]
fn brute_neighbour_pass(bencher: Bencher<'_, '_>) {
    let s = built::<BruteForce>(NX[0]);
    let mut out = vec![0.0; s.len()];
    bencher.bench_local(|| full_pass(&s, &mut out));
}
