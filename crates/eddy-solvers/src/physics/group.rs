//! The particles one evaluation is for ([`Group`]: one particle or a
//! SIMD cluster of them), and moving values between lanes and arrays.

use eddy_kernels::{Lanes, Real};
use eddy_spatial::{CLUSTER, ListQuery, Neighbours};
use glam::Vec3;

/// The particles one evaluation is for, one per lane of [`Group::R`]: a
/// single particle (`R = f32`, any [`Neighbours`]) or a cluster of
/// [`CLUSTER`] (`R =` [`Lanes`], through [`ListQuery`]). The physics below is
/// written once against this trait, so both give the same bits per
/// particle: a lane sums its own neighbours in ascending order and adds an
/// exact zero for every candidate that is not one.
pub trait Group {
    /// One value per particle of the group.
    type R: Real;

    /// `f(i)` for each particle `i` of the group, one per lane.
    fn load(&self, f: impl Fn(usize) -> f32) -> Self::R;

    /// Calls `f(j, r, r², inside)` for each candidate `j`, ascending: `r`
    /// the offsets from `j` (`[x, y, z]`), `inside` set in the lanes `j` is
    /// a neighbour of.
    fn for_each<F: FnMut(usize, [Self::R; 3], Self::R, Mask<Self::R>)>(&self, f: F);

    /// Whether the neighbours are fluid particles, so the density counts
    /// the particle itself (false for the mirror images of
    /// mirror walls, which are summed on top: see
    /// [`BoundaryModel::Mirror`](crate::BoundaryModel::Mirror)).
    const FLUID: bool = true;

    /// A neighbour's velocity as the group sees it (an image's is
    /// reflected).
    #[inline(always)]
    fn velocity(&self, v: Vec3) -> Vec3 {
        v
    }

    /// What neighbour `j`'s pressure `p` (at density `rho`) gains as the
    /// group sees it: zero for fluid particles; a mirror image's carries
    /// the hydrostatic pressure of its depth beyond the wall (see
    /// [`BoundaryModel::Mirror`](crate::BoundaryModel::Mirror)). Only read
    /// where [`FLUID`](Self::FLUID) is false.
    #[inline(always)]
    fn image_pressure(&self, _j: usize, _rho: f32, _p: f32) -> f32 {
        0.0
    }
}

/// The comparison result of a [`Real`].
pub type Mask<R> = <R as Real>::Mask;

/// Particle `i` alone, through any [`Neighbours`].
#[derive(Debug, Clone, Copy)]
pub struct One<'a, S> {
    /// The neighbour source.
    pub s: &'a S,
    /// The particle.
    pub i: usize,
}

impl<S: Neighbours> Group for One<'_, S> {
    type R = f32;

    #[inline(always)]
    fn load(&self, f: impl Fn(usize) -> f32) -> f32 {
        f(self.i)
    }

    #[inline(always)]
    fn for_each<F: FnMut(usize, [f32; 3], f32, bool)>(&self, mut f: F) {
        self.s
            .for_each_neighbour(self.i, |n| f(n.index, n.r.to_array(), n.r2, true));
    }
}

/// Cluster `c` of Verlet lists: particles `c·CLUSTER..`, one per lane
/// (lanes past the last particle repeat it).
#[derive(Debug, Clone, Copy)]
pub struct Cluster<'a> {
    /// The lists and positions.
    pub q: &'a ListQuery<'a>,
    /// The cluster.
    pub c: usize,
}

impl Group for Cluster<'_> {
    type R = Lanes;

    #[inline(always)]
    fn load(&self, f: impl Fn(usize) -> f32) -> Lanes {
        cluster_lanes(self.q.positions().len(), self.c, f)
    }

    #[inline(always)]
    fn for_each<F: FnMut(usize, [Lanes; 3], Lanes, Lanes)>(&self, f: F) {
        self.q.for_each_candidate_lanes(self.c, f);
    }
}

/// `f(i)` for the particles `i` of cluster `c` of `n` particles, one per
/// lane (lanes past the last particle repeat it, as [`Cluster`] does): for
/// the per-particle passes that run a cluster's lanes at once.
///
/// # Panics
/// If `n == 0`.
#[inline(always)]
pub fn cluster_lanes(n: usize, c: usize, f: impl Fn(usize) -> f32) -> Lanes {
    // Plain loops, not `array::from_fn`: the light passes are a few
    // operations per lane, and `from_fn`'s closure is not always inlined.
    let mut lanes = [0.0; CLUSTER];
    for (l, v) in lanes.iter_mut().enumerate() {
        *v = f((c * CLUSTER + l).min(n - 1));
    }
    Lanes::from(lanes)
}

/// The positions (or any vectors) of cluster `c` as `[x, y, z]` lanes
/// (see [`cluster_lanes`]).
#[inline(always)]
pub fn cluster_positions(x: &[Vec3], c: usize) -> [Lanes; 3] {
    let mut lanes = [[0.0; CLUSTER]; 3];
    for l in 0..CLUSTER {
        let v = x[(c * CLUSTER + l).min(x.len() - 1)];
        lanes[0][l] = v.x;
        lanes[1][l] = v.y;
        lanes[2][l] = v.z;
    }
    let [x, y, z] = lanes;
    [Lanes::from(x), Lanes::from(y), Lanes::from(z)]
}

/// `value` where `inside`, exact zero elsewhere.
#[inline(always)]
pub(super) fn keep<R: Real>(inside: Mask<R>, value: R) -> R {
    R::select(inside, value, R::splat(0.0))
}

/// The lanes of a [`Cluster`] result into its particles' slots (`out` is
/// the cluster's chunk, shorter for the last cluster).
#[inline(always)]
pub fn store(out: &mut [f32], v: Lanes) {
    let v = v.to_array();
    out.copy_from_slice(&v[..out.len()]);
}

/// [`store`] for vectors: lane `k` of `v` is `out[k]`.
#[inline(always)]
pub fn store3(out: &mut [Vec3], v: [Lanes; 3]) {
    let [x, y, z] = v.map(|c| c.to_array());
    for (k, o) in out.iter_mut().enumerate() {
        *o = Vec3::new(x[k], y[k], z[k]);
    }
}
