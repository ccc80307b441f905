use std::borrow::Cow;
use std::fmt;
use std::ops::AddAssign;
use std::str::FromStr;

use glam::Vec3;

use crate::SpatialError;

/// One neighbour found by a query.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Neighbour {
    /// The neighbour's index in the positions the structure was built from.
    pub index: usize,
    /// The offset `x_query − x_neighbour` (`r_ij` for a particle query of `i`).
    pub r: Vec3,
    /// `|r|²`, always `< h²`.
    pub r2: f32,
}

/// Counts gathered by a counted query (see [`NeighbourSearch::neighbour_stats`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct QueryStats {
    /// Queries made.
    pub queries: u64,
    /// Particles whose distance was tested (the query particle itself excluded).
    pub candidates: u64,
    /// Candidates within the support radius: the true neighbours found.
    pub neighbours: u64,
    /// Candidates from cells that are not geometrically near the query at
    /// all: hashed-grid aliasing. Zero for structures that cannot alias.
    pub aliased: u64,
}

impl QueryStats {
    /// Candidates the distance test rejected (aliased ones included).
    pub fn false_candidates(&self) -> u64 {
        self.candidates - self.neighbours
    }
}

impl AddAssign for QueryStats {
    fn add_assign(&mut self, other: Self) {
        self.queries += other.queries;
        self.candidates += other.candidates;
        self.neighbours += other.neighbours;
        self.aliased += other.aliased;
    }
}

impl std::iter::Sum for QueryStats {
    fn sum<I: Iterator<Item = Self>>(iter: I) -> Self {
        let mut total = QueryStats::default();
        for s in iter {
            total += s;
        }
        total
    }
}

/// How a build, a scan or a list build is scheduled: the one choice the
/// structures, the Verlet lists and the solver's executors share (an
/// executor says which it is; see `eddy_solvers::Executor::schedule`).
/// Every schedule gives the same result, bit for bit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Schedule {
    /// On the calling thread.
    #[default]
    Serial,
    /// Spread over rayon's current thread pool, with the crate's `rayon`
    /// feature; without it, on the calling thread.
    Parallel,
}

impl Schedule {
    /// Whether work is spread over threads (false without the `rayon`
    /// feature, whatever was asked).
    #[inline]
    pub fn is_parallel(self) -> bool {
        cfg!(feature = "rayon") && self == Schedule::Parallel
    }
}

/// The six neighbour structures, by name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum StructureKind {
    /// [`BruteForce`](crate::BruteForce): every pair, the reference.
    BruteForce,
    /// [`UniformGrid`](crate::UniformGrid): dense cells over the bounding box (Müller 2003).
    Uniform,
    /// [`HashedGrid`](crate::HashedGrid): an unbounded grid folded onto 64³ cells (PhysX SPH).
    Hashed,
    /// [`Buckets`](crate::Buckets): voxels of 4 slots (Harada 2007).
    Buckets,
    /// [`SlicedGrid`](crate::SlicedGrid): per-slice bounding boxes (Harada 2007b).
    Sliced,
    /// [`CompactHashGrid`](crate::CompactHashGrid): occupied cells only, in
    /// Z-order, through a hash table (Ihmsen et al. 2011). CPU only.
    Compact,
}

impl StructureKind {
    /// Every structure, reference first.
    pub const ALL: [StructureKind; 6] = [
        StructureKind::BruteForce,
        StructureKind::Uniform,
        StructureKind::Hashed,
        StructureKind::Buckets,
        StructureKind::Sliced,
        StructureKind::Compact,
    ];

    /// Whether the GPU backend has this structure (all but
    /// [`Compact`](StructureKind::Compact), whose hash-table probing has no
    /// WGSL version yet).
    pub const fn on_gpu(self) -> bool {
        !matches!(self, StructureKind::Compact)
    }

    /// The short name used on command lines and in scene files.
    pub const fn name(self) -> &'static str {
        match self {
            StructureKind::BruteForce => "brute",
            StructureKind::Uniform => "uniform",
            StructureKind::Hashed => "hashed",
            StructureKind::Buckets => "buckets",
            StructureKind::Sliced => "sliced",
            StructureKind::Compact => "compact",
        }
    }

    /// A longer name for reports and error messages.
    pub const fn description(self) -> &'static str {
        match self {
            StructureKind::BruteForce => "brute-force search",
            StructureKind::Uniform => "uniform grid",
            StructureKind::Hashed => "hashed grid",
            StructureKind::Buckets => "bucket grid",
            StructureKind::Sliced => "sliced grid",
            StructureKind::Compact => "compact hashed grid",
        }
    }
}

impl fmt::Display for StructureKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.description())
    }
}

/// The error for an unknown structure name.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error(
    "unknown neighbour structure `{0}`; expected one of: brute, uniform, hashed, buckets, sliced, compact"
)]
pub struct UnknownStructure(pub String);

impl FromStr for StructureKind {
    type Err = UnknownStructure;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        StructureKind::ALL
            .into_iter()
            .find(|k| k.name() == s)
            .ok_or_else(|| UnknownStructure(s.to_owned()))
    }
}

/// "The particles within `h` of particle `i`, or of a point."
///
/// Every structure answers the same question exactly: the neighbours of a
/// particle `i` are the particles `j ≠ i` with `|x_i − x_j|² < h²`, the
/// squared distance computed in `f32` as `dx·dx + dy·dy + dz·dz` (see
/// [`squared_distance`](crate::squared_distance)); the neighbours of a point are
/// all particles within `h` of it. Structures differ in what they examine
/// to find them and in what that costs. The one exception is
/// [`Buckets`](crate::Buckets), which by design loses the particles that
/// overflow their voxel's slots and lists them in
/// [`dropped`](NeighbourSearch::dropped).
///
/// Indices are those of the positions slice given to `build`. Queries take
/// `&self` and every structure is `Sync`, so queries run from many threads
/// at once. The order neighbours are visited in is fixed by the build, so
/// sums over neighbours are reproducible.
pub trait NeighbourSearch: Send + Sync {
    /// Which structure this is.
    fn kind(&self) -> StructureKind;

    /// Builds (or rebuilds, reusing allocations) from positions and the
    /// support radius `h`.
    ///
    /// # Errors
    /// [`SpatialError`] for a non-positive or non-finite `h`, a non-finite
    /// position, more than `u32::MAX − 1` particles, or (dense structures) a
    /// cell array over the memory budget. After an error the structure is
    /// empty.
    fn build(&mut self, positions: &[Vec3], h: f32) -> Result<(), SpatialError> {
        self.build_with(positions, h, Schedule::Serial)
    }

    /// [`build`](Self::build), scheduled by `schedule`: on rayon's thread
    /// pool where it is [`Schedule::Parallel`] (and the crate's `rayon`
    /// feature is on). The result is identical whatever the schedule.
    ///
    /// # Errors
    /// As [`build`](Self::build).
    fn build_with(
        &mut self,
        positions: &[Vec3],
        h: f32,
        schedule: Schedule,
    ) -> Result<(), SpatialError>;

    /// Number of particles in the last build.
    fn len(&self) -> usize;

    /// Whether the last build had no particles.
    fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The support radius of the last build.
    fn support(&self) -> f32;

    /// Calls `f` for every neighbour of particle `i`.
    ///
    /// # Panics
    /// If `i >= self.len()`, like slice indexing.
    fn for_each_neighbour<F: FnMut(Neighbour)>(&self, i: usize, f: F);

    /// Calls `f` for every particle within `h` of the point `p`.
    fn for_each_neighbour_of_point<F: FnMut(Neighbour)>(&self, p: Vec3, f: F);

    /// The union of the neighbours of the particles `members`: every
    /// particle that is a neighbour of at least one member (a member
    /// included, where it is another member's neighbour), once each,
    /// ascending, into `out` (cleared first). This is what a
    /// [`VerletLists`](crate::VerletLists) cluster lists.
    ///
    /// The default queries each member and sorts; the cell grids scan the
    /// cells around all the members once, testing each candidate against
    /// every member, with the same distance test as the member queries.
    ///
    /// # Panics
    /// If a member is out of range, like slice indexing.
    fn neighbours_of_any(&self, members: &[usize], out: &mut Vec<u32>) {
        out.clear();
        for &i in members {
            self.for_each_neighbour(i, |n| out.push(n.index as u32));
        }
        out.sort_unstable();
        out.dedup();
    }

    /// The neighbours of particle `i` counted rather than visited: how many
    /// candidates were examined, how many were neighbours, how many came
    /// from aliasing.
    ///
    /// # Panics
    /// If `i >= self.len()`.
    fn neighbour_stats(&self, i: usize) -> QueryStats;

    /// Bytes of memory the structure holds (allocated capacity, scratch included).
    fn memory_bytes(&self) -> usize;

    /// Particles this structure lost and never reports as neighbours,
    /// ascending. Empty for every structure but [`Buckets`](crate::Buckets).
    fn dropped(&self) -> &[u32] {
        &[]
    }

    /// The permutation that sorts particles by cell: `order[k]` is the index
    /// of the particle that belongs in slot `k`. Reordering particle arrays
    /// by it (see [`gather`](crate::gather)) makes neighbour queries walk
    /// memory in order. The sort is stable, so particles in one cell keep
    /// their relative order.
    fn cell_order(&self) -> Cow<'_, [u32]>;

    /// Makes this structure the one a build on its positions reordered by
    /// [`cell_order`](Self::cell_order) would give (the same particles,
    /// renumbered into cell order: a sort step's structure), without the
    /// build, and returns `true`; or returns `false`, unchanged, where the
    /// structure has no such shortcut and the caller builds.
    fn renumber_to_cell_order(&mut self) -> bool {
        false
    }

    /// The periodic box whose minimum images the offsets are (see
    /// [`Periodic`](crate::Periodic)); `None` for a structure in open space.
    fn periodic(&self) -> Option<&crate::PeriodicBox> {
        None
    }

    /// [`neighbour_stats`](Self::neighbour_stats) summed over every particle.
    fn survey(&self) -> QueryStats {
        (0..self.len()).map(|i| self.neighbour_stats(i)).sum()
    }

    /// [`survey`](Self::survey), scheduled by `schedule` (the same sums:
    /// they are integer counts).
    fn survey_with(&self, schedule: Schedule) -> QueryStats {
        #[cfg(feature = "rayon")]
        if schedule.is_parallel() {
            use rayon::prelude::*;
            return (0..self.len())
                .into_par_iter()
                .map(|i| self.neighbour_stats(i))
                .reduce(QueryStats::default, |mut a, b| {
                    a += b;
                    a
                });
        }
        let _ = schedule;
        self.survey()
    }
}

/// The one question physics code asks: "call `f` for every neighbour of
/// particle `i`". Every [`NeighbourSearch`] answers it, and so do
/// [`VerletLists`](crate::VerletLists) through their
/// [`ListQuery`](crate::ListQuery); code written against this trait runs on
/// either.
pub trait Neighbours: Sync {
    /// Calls `f` for every neighbour of particle `i`.
    ///
    /// # Panics
    /// If `i` is out of range, like slice indexing.
    fn for_each_neighbour<F: FnMut(Neighbour)>(&self, i: usize, f: F);
}

impl<S: NeighbourSearch> Neighbours for S {
    #[inline(always)]
    fn for_each_neighbour<F: FnMut(Neighbour)>(&self, i: usize, f: F) {
        NeighbourSearch::for_each_neighbour(self, i, f);
    }
}

/// The squared distance every structure tests against `h²`, computed in one
/// fixed order so that all structures agree bit for bit on borderline pairs.
#[inline(always)]
pub fn squared_distance(r: Vec3) -> f32 {
    r.x * r.x + r.y * r.y + r.z * r.z
}

/// One candidate `index` at `p` of a query from `q`: counted in `stats`
/// when `COUNT` (compiled out otherwise), and handed to `f` when closer
/// than `√h2`. The scalar structures' (brute force, buckets) inner loop,
/// written once.
#[inline(always)]
pub(crate) fn test_candidate<const COUNT: bool>(
    q: Vec3,
    p: Vec3,
    index: usize,
    h2: f32,
    stats: &mut QueryStats,
    f: &mut impl FnMut(Neighbour),
) {
    let r = q - p;
    let r2 = squared_distance(r);
    if COUNT {
        stats.candidates += 1;
    }
    if r2 < h2 {
        if COUNT {
            stats.neighbours += 1;
        }
        f(Neighbour { index, r, r2 });
    }
}

/// Reorders `data` by a permutation from [`NeighbourSearch::cell_order`]:
/// `out[k] = data[order[k]]`. Apply it to every per-particle array
/// (positions, velocities, stable ids) so they stay together.
///
/// # Panics
/// If an entry of `order` is out of range for `data`.
pub fn gather<T: Copy>(order: &[u32], data: &[T]) -> Vec<T> {
    order.iter().map(|&k| data[k as usize]).collect()
}
