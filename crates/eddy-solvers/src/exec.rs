//! How per-particle work is scheduled: the seam between the physics
//! (written once, in [`physics`](crate::physics)) and the CPU backends.
//! The serial reference runs loops; `eddy-rayon` implements the same trait
//! with `par_iter`. Every operation here gives the same bits whatever the
//! schedule: maps write each output from its own index, and the only
//! reduction is a maximum with ties broken by the lower index.

use eddy_kernels::Lanes;
use eddy_spatial::{CLUSTER, NeighbourSearch, Schedule, SpatialError, VerletLists};

use crate::Structure;
use glam::Vec3;

/// Schedules per-particle work.
pub trait Executor: Send + Sync {
    /// A short name for reports, e.g. `"serial"`.
    fn name(&self) -> &'static str;

    /// `f(i, &mut out[i])` for every `i`.
    fn for_each<T: Send, F: Fn(usize, &mut T) + Sync + Send>(&self, out: &mut [T], f: F);

    /// `f(c, chunk)` for every chunk `out[c·len..(c + 1)·len]` (the last
    /// one shorter where `len` does not divide `out.len()`).
    ///
    /// # Panics
    /// If `len` is zero.
    fn for_each_chunk<T: Send, F: Fn(usize, &mut [T]) + Sync + Send>(
        &self,
        out: &mut [T],
        len: usize,
        f: F,
    );

    /// [`for_each_chunk`](Self::for_each_chunk) over two outputs at once:
    /// `f(c, a_chunk, b_chunk)` (the slices have equal length).
    ///
    /// # Panics
    /// If `len` is zero.
    fn for_each_chunk2<A: Send, B: Send, F: Fn(usize, &mut [A], &mut [B]) + Sync + Send>(
        &self,
        a: &mut [A],
        b: &mut [B],
        len: usize,
        f: F,
    );

    /// `f(i, &mut a[i], &mut b[i])` for every `i` (the slices have equal length).
    fn for_each2<A: Send, B: Send, F: Fn(usize, &mut A, &mut B) + Sync + Send>(
        &self,
        a: &mut [A],
        b: &mut [B],
        f: F,
    );

    /// `f(i, &mut a[i], &mut b[i], &mut c[i])` for every `i`.
    fn for_each3<A: Send, B: Send, C: Send, F: Fn(usize, &mut A, &mut B, &mut C) + Sync + Send>(
        &self,
        a: &mut [A],
        b: &mut [B],
        c: &mut [C],
        f: F,
    );

    /// The largest `f(i)` and the lowest index that has it; NaN counts as
    /// larger than everything, so a NaN is always found. `(−∞, 0)` if `n == 0`.
    fn max<F: Fn(usize) -> f32 + Sync + Send>(&self, n: usize, f: F) -> (f32, usize) {
        let [m] = self.max_each(n, |i| [f(i)]);
        m
    }

    /// [`max`](Self::max) of each of `N` quantities in one pass over the
    /// particles: element `k` of the result is the maximum of `f(i)[k]`
    /// (the step's maxima are read together).
    fn max_each<const N: usize, F: Fn(usize) -> [f32; N] + Sync + Send>(
        &self,
        n: usize,
        f: F,
    ) -> [(f32, usize); N] {
        self.max_each_lanes(n, |c| {
            // Plain loops: `array::from_fn`'s closures are not always inlined.
            let mut lanes = [[0.0; CLUSTER]; N];
            for (l, i) in (c * CLUSTER..).take(CLUSTER).enumerate() {
                for (lane, v) in lanes.iter_mut().zip(f(i.min(n - 1))) {
                    lane[l] = v;
                }
            }
            lanes.map(Lanes::from)
        })
    }

    /// [`max_each`](Self::max_each) with the values computed a cluster at
    /// a time: lane `l` of `f(c)[k]` is quantity `k` of particle
    /// `c·CLUSTER + l` (lanes past the last particle are ignored; see
    /// [`max_each_lanes_in`]).
    fn max_each_lanes<const N: usize, F: Fn(usize) -> [Lanes; N] + Sync + Send>(
        &self,
        n: usize,
        f: F,
    ) -> [(f32, usize); N];

    /// How this executor schedules the neighbour structure's and the
    /// lists' work for `n` particles: the schedule `eddy-spatial` takes.
    fn schedule(&self, n: usize) -> Schedule;

    /// Runs `f` on this executor's threads (rayon: inside its pool, so
    /// that a [`Schedule::Parallel`] build uses them).
    fn install<R: Send>(&self, f: impl FnOnce() -> R + Send) -> R {
        f()
    }

    /// Builds the neighbour structure.
    ///
    /// # Errors
    /// As [`NeighbourSearch::build`].
    fn build(&self, s: &mut Structure, positions: &[Vec3], h: f32) -> Result<(), SpatialError> {
        let schedule = self.schedule(positions.len());
        self.install(|| s.build_with(positions, h, schedule))
    }

    /// Whether `lists` still hold for `positions`, given their largest
    /// squared displacement `moved2` (see [`VerletLists::holds_for_pairs`]).
    fn lists_hold(
        &self,
        lists: &VerletLists,
        s: &Structure,
        positions: &[Vec3],
        moved2: f32,
    ) -> bool {
        let schedule = self.schedule(positions.len());
        self.install(|| lists.holds_for_pairs_with(s, positions, moved2, schedule))
    }

    /// Builds Verlet lists from a structure built with support `h + skin`
    /// (see [`VerletLists::build`]).
    fn build_lists(
        &self,
        lists: &mut VerletLists,
        s: &Structure,
        positions: &[Vec3],
        h: f32,
        skin: f32,
    ) {
        let schedule = self.schedule(positions.len());
        self.install(|| lists.build_with(s, positions, h, skin, schedule));
    }
}

/// [`max_pair`] element by element, for [`Executor::max_each`].
#[inline]
pub fn max_pairs<const N: usize>(a: [(f32, usize); N], b: [(f32, usize); N]) -> [(f32, usize); N] {
    std::array::from_fn(|k| max_pair(a[k], b[k]))
}

/// [`Executor::max_each_lanes`] over the clusters `clusters` of `n`
/// particles, in one ascending scan: each quantity keeps its first largest
/// value, or its first NaN once one is seen: the fold of [`max_pair`] over
/// the clusters' particles (`(−∞, first particle)` where every value is
/// `−∞` or there are none), at a vector compare per cluster. A cluster is
/// read lane by lane only where it holds a value above the maximum so far
/// or a NaN. Lanes past particle `n − 1` are ignored. Both executors scan
/// with it, the parallel one chunk by chunk.
#[inline]
pub fn max_each_lanes_in<const N: usize>(
    clusters: std::ops::Range<usize>,
    n: usize,
    f: impl Fn(usize) -> [Lanes; N],
) -> [(f32, usize); N] {
    let mut best = [(f32::NEG_INFINITY, (clusters.start * CLUSTER).min(n)); N];
    for c in clusters {
        let first = c * CLUSTER;
        for (b, v) in best.iter_mut().zip(f(c)) {
            // Nothing beats a NaN already found, and where no lane is
            // larger or NaN the lane-by-lane fold would keep `b`.
            if b.0.is_nan() || !(v.simd_gt(Lanes::splat(b.0)) | v.is_nan()).any() {
                continue;
            }
            for (l, v) in v.to_array().into_iter().enumerate().take(n - first) {
                // (Later equal values lose: the lower index wins ties.)
                if v > b.0 || (v.is_nan() && !b.0.is_nan()) {
                    *b = (v, first + l);
                }
            }
        }
    }
    best
}

/// Orders `(value, index)` for [`Executor::max`]: larger value wins, NaN
/// beats everything, ties go to the lower index. Associative and
/// commutative, so any reduction tree gives the same answer.
#[inline]
pub fn max_pair(a: (f32, usize), b: (f32, usize)) -> (f32, usize) {
    let a_wins = match (a.0.is_nan(), b.0.is_nan()) {
        (true, false) => true,
        (false, true) => false,
        (true, true) => a.1 < b.1,
        (false, false) => a.0 > b.0 || (a.0 == b.0 && a.1 < b.1),
    };
    if a_wins { a } else { b }
}

/// The serial reference executor: plain loops.
#[derive(Debug, Clone, Copy, Default)]
pub struct Serial;

impl Executor for Serial {
    fn name(&self) -> &'static str {
        "serial"
    }

    fn for_each<T: Send, F: Fn(usize, &mut T) + Sync + Send>(&self, out: &mut [T], f: F) {
        for (i, o) in out.iter_mut().enumerate() {
            f(i, o);
        }
    }

    fn for_each_chunk<T: Send, F: Fn(usize, &mut [T]) + Sync + Send>(
        &self,
        out: &mut [T],
        len: usize,
        f: F,
    ) {
        for (c, chunk) in out.chunks_mut(len).enumerate() {
            f(c, chunk);
        }
    }

    fn for_each_chunk2<A: Send, B: Send, F: Fn(usize, &mut [A], &mut [B]) + Sync + Send>(
        &self,
        a: &mut [A],
        b: &mut [B],
        len: usize,
        f: F,
    ) {
        for (c, (a, b)) in a.chunks_mut(len).zip(b.chunks_mut(len)).enumerate() {
            f(c, a, b);
        }
    }

    fn for_each2<A: Send, B: Send, F: Fn(usize, &mut A, &mut B) + Sync + Send>(
        &self,
        a: &mut [A],
        b: &mut [B],
        f: F,
    ) {
        for (i, (a, b)) in a.iter_mut().zip(b.iter_mut()).enumerate() {
            f(i, a, b);
        }
    }

    fn for_each3<A: Send, B: Send, C: Send, F: Fn(usize, &mut A, &mut B, &mut C) + Sync + Send>(
        &self,
        a: &mut [A],
        b: &mut [B],
        c: &mut [C],
        f: F,
    ) {
        for (i, ((a, b), c)) in a.iter_mut().zip(b.iter_mut()).zip(c.iter_mut()).enumerate() {
            f(i, a, b, c);
        }
    }

    fn max_each_lanes<const N: usize, F: Fn(usize) -> [Lanes; N] + Sync + Send>(
        &self,
        n: usize,
        f: F,
    ) -> [(f32, usize); N] {
        max_each_lanes_in(0..n.div_ceil(CLUSTER), n, f)
    }

    fn schedule(&self, _: usize) -> Schedule {
        Schedule::Serial
    }
}
