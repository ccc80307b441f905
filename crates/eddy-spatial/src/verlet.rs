//! Verlet neighbour lists: the neighbours within `h + skin` of each
//! *cluster* of [`CLUSTER`] consecutive particles, found once with any
//! [`NeighbourSearch`] and reused while no particle has moved more than
//! `skin / 2`.
//!
//! A cluster's list is the union of its members' neighbours, ascending.
//! Particles sorted by cell sit near their slot neighbours, so a cluster
//! of eight lists about 97 candidates (of four, about 68) where one
//! particle has about 30; in exchange a gather can compute for all members
//! at once, one SIMD lane each ([`Lanes`]), every lane reading the same candidate
//! ([`ListQuery::for_each_candidate_lanes`]): no gather by index, and each
//! lane still sums its own neighbours in ascending order.
//!
//! A query through the lists ([`ListQuery`]) tests each listed candidate
//! against `h` with the current positions, so it finds exactly the
//! particles a structure built now would find, the squared distance
//! computed the same way (see [`squared_distance`]). The lists are kept in
//! ascending index order, so a sum over neighbours has one order whatever
//! structure built the lists and whenever they were built: rebuilding
//! early, late or after a restart gives the same bits.

use glam::Vec3;

use crate::geometry::padding;
use eddy_kernels::Lanes;

use crate::{Neighbour, NeighbourSearch, Neighbours, PeriodicBox, Schedule, squared_distance};

/// Consecutive particles that share one list: the lanes of
/// [`ListQuery::for_each_candidate_lanes`], one per lane of
/// [`Lanes`](eddy_kernels::Lanes).
pub const CLUSTER: usize = size_of::<Lanes>() / size_of::<f32>();

/// [`VerletLists::holds_for_pairs`] tests pairs for at most one particle
/// in this many; past that it answers "rebuild".
pub const FAST_SHARE: usize = 16;

/// [`VerletLists::holds_for_pairs`] tests the pairs of particles that have
/// moved further than the skin one by one, for at most this many of them.
pub const FAST_PAIRS: usize = 256;

/// The bounds of [`VerletLists::holds_for_pairs`]'s test.
#[derive(Debug, Clone, Copy)]
struct Limits {
    /// Squared displacement past which a particle is fast.
    slow2: f32,
    /// Squared displacement past which a fast particle has escaped.
    reach2: f32,
    /// Fast particles at most.
    most: usize,
}

/// The fast and escaped particles of a pairwise test, ascending.
#[derive(Debug, Default)]
struct Fast {
    fast: Vec<u32>,
    escaped: Vec<u32>,
}

impl Fast {
    /// Within the limits: at most `most` fast, [`FAST_PAIRS`] escaped.
    fn fits(&self, limits: Limits) -> bool {
        self.fast.len() <= limits.most && self.escaped.len() <= FAST_PAIRS
    }
}

/// Particles per block: each block is filled by one task, so a parallel
/// build has a few hundred tasks at 10⁵–10⁶ particles.
const BLOCK: usize = 1024;

/// Clusters per block.
const BLOCK_CLUSTERS: usize = BLOCK / CLUSTER;

/// Cluster `c`'s entries in `blocks`.
#[inline(always)]
fn entries_of(blocks: &[Block], c: usize) -> &[u32] {
    let block = &blocks[c / BLOCK_CLUSTERS];
    let k = c % BLOCK_CLUSTERS;
    &block.entries[block.start[k] as usize..block.start[k + 1] as usize]
}

/// The lists of the `BLOCK_CLUSTERS` clusters of `BLOCK` consecutive particles.
#[derive(Debug, Clone, Default)]
struct Block {
    /// `start[k]..start[k + 1]` are cluster `k`'s entries (block-local).
    start: Vec<u32>,
    entries: Vec<u32>,
    /// Largest coordinate magnitude in the block at the build.
    magnitude: f32,
}

impl Block {
    /// This block's lists from a structure built for `h + skin`.
    fn fill(&mut self, s: &impl NeighbourSearch, positions: &[Vec3], first: usize) {
        let last = (first + BLOCK).min(positions.len());
        let mut union = Vec::new();
        self.start.clear();
        self.entries.clear();
        self.start.push(0);
        self.magnitude = positions[first..last]
            .iter()
            .fold(0.0, |m, p| m.max(p.abs().max_element()));
        for c in (first..last).step_by(CLUSTER) {
            let members: [usize; CLUSTER] = std::array::from_fn(|k| c + k);
            let members = &members[..CLUSTER.min(last - c)];
            s.neighbours_of_any(members, &mut union);
            self.entries.extend_from_slice(&union);
            self.start.push(self.entries.len() as u32);
        }
    }
}

/// Verlet lists over a set of particles: one list per cluster of
/// [`CLUSTER`] consecutive particles, the union of its members' neighbours
/// within `h + skin`, ascending.
///
/// ```
/// use eddy_spatial::{Neighbours, NeighbourSearch, UniformGrid, VerletLists, samples};
///
/// let (h, skin) = (0.04, 0.004);
/// let mut x = samples::dam_break_block(6, h / 2.0);
/// let mut grid = UniformGrid::default();
/// grid.build(&x, h + skin)?; // the structure finds everything within h + skin
/// let mut lists = VerletLists::default();
/// lists.build(&grid, &x, h, skin);
///
/// x[0].x += 0.001; // less than skin / 2: the lists still hold
/// assert!(lists.holds_for(&x));
/// let mut from_lists = Vec::new();
/// lists.query(&x).for_each_neighbour(0, |n| from_lists.push(n.index));
///
/// grid.build(&x, h)?;
/// let mut fresh = Vec::new();
/// // (Both traits are in scope here, so name the one meant.)
/// NeighbourSearch::for_each_neighbour(&grid, 0, |n| fresh.push(n.index));
/// fresh.sort();
/// assert_eq!(from_lists, fresh);
/// # Ok::<(), eddy_spatial::SpatialError>(())
/// ```
#[derive(Debug, Clone, Default)]
pub struct VerletLists {
    blocks: Vec<Block>,
    reference: Vec<Vec3>,
    h: f32,
    skin: f32,
    periodic: Option<PeriodicBox>,
}

impl VerletLists {
    /// Builds the lists for `positions` from `s`, which must have been built
    /// on these positions with support `h + skin`; queries answer for
    /// support `h`. Reuses the allocations of the last build.
    pub fn build(&mut self, s: &impl NeighbourSearch, positions: &[Vec3], h: f32, skin: f32) {
        self.build_with(s, positions, h, skin, Schedule::Serial);
    }

    /// [`build`](Self::build), the blocks filled as `schedule` says; the
    /// result is identical.
    pub fn build_with(
        &mut self,
        s: &impl NeighbourSearch,
        positions: &[Vec3],
        h: f32,
        skin: f32,
        schedule: Schedule,
    ) {
        self.prepare(s, positions, h, skin);
        #[cfg(feature = "rayon")]
        if schedule.is_parallel() {
            use rayon::prelude::*;
            self.blocks
                .par_iter_mut()
                .enumerate()
                .for_each(|(b, block)| block.fill(s, positions, b * BLOCK));
            return;
        }
        let _ = schedule;
        for (b, block) in self.blocks.iter_mut().enumerate() {
            block.fill(s, positions, b * BLOCK);
        }
    }

    fn prepare(&mut self, s: &impl NeighbourSearch, positions: &[Vec3], h: f32, skin: f32) {
        self.h = h;
        self.skin = skin;
        self.periodic = s.periodic().copied();
        self.blocks
            .resize_with(positions.len().div_ceil(BLOCK), Block::default);
        self.reference.clear();
        self.reference.extend_from_slice(positions);
    }

    /// Forgets the lists: the next [`holds_for`](Self::holds_for) is false.
    pub fn clear(&mut self) {
        self.blocks.clear();
        self.reference.clear();
    }

    /// Number of particles the lists are for.
    pub fn len(&self) -> usize {
        self.reference.len()
    }

    /// Whether the lists are for no particles.
    pub fn is_empty(&self) -> bool {
        self.reference.is_empty()
    }

    /// The skin of the last build.
    pub fn skin(&self) -> f32 {
        self.skin
    }

    /// The positions of the last build.
    pub fn reference(&self) -> &[Vec3] {
        &self.reference
    }

    /// The periodic box of the structure of the last build: offsets and
    /// displacements are its minimum images (see [`PeriodicBox::minimum_image`]).
    pub fn periodic(&self) -> Option<&PeriodicBox> {
        self.periodic.as_ref()
    }

    /// `x − y`, by the minimum image in a periodic box.
    #[inline(always)]
    fn offset(&self, x: Vec3, y: Vec3) -> Vec3 {
        match &self.periodic {
            Some(b) => b.minimum_image(x - y),
            None => x - y,
        }
    }

    /// The largest squared displacement from the reference positions at
    /// which the lists still hold every neighbour within `h`: `(skin/2)²`
    /// less a margin for `f32` round-off. Negative when the skin is zero, so
    /// a zero-skin list never holds once particles have been stepped.
    pub fn tolerated_displacement2(&self) -> f32 {
        let reach = 0.5 * self.skin - self.margin();
        if reach > 0.0 { reach * reach } else { -1.0 }
    }

    /// What a displacement test leaves for `f32` round-off: two positions
    /// and a distance compare, each off by a few ulp.
    fn margin(&self) -> f32 {
        let magnitude = self.blocks.iter().map(|b| b.magnitude).fold(0.0, f32::max);
        // Moved particles may have grown the coordinates by up to a skin.
        2.0 * padding(self.h + self.skin, magnitude + self.skin)
    }

    /// Whether the lists hold every neighbour within `h` of `positions`,
    /// tested pair by pair where a few particles have moved further than
    /// [`tolerated_displacement2`](Self::tolerated_displacement2): the
    /// lists outlast [`holds_for`](Self::holds_for) when only some
    /// particles are fast (a splash, a jet, a corner of a dam break).
    ///
    /// Two particles that both moved less than half the skin cannot have
    /// come within `h` unless they were within `h + skin` at the build, so
    /// only the pairs with a fast particle are in doubt. A slow particle
    /// now within `h` of a fast one was within `h + skin` of where the fast
    /// one is now, at the build, however far the fast one has come: `s`,
    /// which still holds the build's positions, finds it with one query at
    /// the fast particle's position. The query finds a fast partner too if
    /// that one has moved no more than the skin (less the round-off
    /// margin); the pairs among those that have moved further are tested
    /// one by one, for at most [`FAST_PAIRS`] of them. The lists hold if
    /// each particle now within `h` of a fast one is in the fast one's
    /// cluster list, and the fast one in theirs. The distance is computed
    /// as [`ListQuery`] computes it, so the test is exact.
    ///
    /// `s` must be the structure the lists were built from, unchanged
    /// since; `moved2` is the largest squared displacement since the
    /// build (as [`holds_for`](Self::holds_for) measures it; a backend
    /// computes it in parallel). False (rebuild) where `moved2` is not
    /// finite, where more than one particle in [`FAST_SHARE`] is fast (a
    /// rebuild is then cheaper than the test) or more than [`FAST_PAIRS`]
    /// have moved past the skin, or where `s` dropped particles
    /// ([`Buckets`](crate::Buckets)).
    pub fn holds_for_pairs(
        &self,
        s: &impl NeighbourSearch,
        positions: &[Vec3],
        moved2: f32,
    ) -> bool {
        self.holds_for_pairs_with(s, positions, moved2, Schedule::Serial)
    }

    /// [`holds_for_pairs`](Self::holds_for_pairs), the fast particles found
    /// and queried as `schedule` says; the same answer.
    pub fn holds_for_pairs_with(
        &self,
        s: &impl NeighbourSearch,
        positions: &[Vec3],
        moved2: f32,
        schedule: Schedule,
    ) -> bool {
        let limits = match self.pair_test(s, positions, moved2) {
            Ok(limits) => limits,
            Err(answer) => return answer,
        };
        #[cfg(feature = "rayon")]
        if schedule.is_parallel() {
            use rayon::prelude::*;
            let clusters = self.clusters();
            let parts: Option<Vec<Fast>> = (0..clusters.div_ceil(BLOCK_CLUSTERS))
                .into_par_iter()
                .map(|b| {
                    let range = b * BLOCK_CLUSTERS..((b + 1) * BLOCK_CLUSTERS).min(clusters);
                    self.fast_in(positions, range, limits)
                })
                .collect();
            let Some(parts) = parts else { return false };
            let mut fast = Fast::default();
            for part in parts {
                fast.fast.extend(part.fast);
                fast.escaped.extend(part.escaped);
            }
            return fast.fits(limits)
                && fast
                    .fast
                    .par_iter()
                    .all(|&i| self.query_holds(s, positions, i))
                && self.escaped_hold(positions, &fast.escaped);
        }
        let _ = schedule;
        let Some(fast) = self.fast_in(positions, 0..self.clusters(), limits) else {
            return false;
        };
        fast.fits(limits)
            && fast.fast.iter().all(|&i| self.query_holds(s, positions, i))
            && self.escaped_hold(positions, &fast.escaped)
    }

    /// The bounds of the pairwise test, or the answer without one: `true`
    /// where every particle is slow, `false` where the lists are for other
    /// particles or the test cannot be made (a non-finite displacement, no
    /// skin to spare, a structure that is not the lists' own or that
    /// dropped particles).
    fn pair_test(
        &self,
        s: &impl NeighbourSearch,
        positions: &[Vec3],
        moved2: f32,
    ) -> Result<Limits, bool> {
        let slow2 = self.tolerated_displacement2();
        if positions.len() != self.reference.len() {
            return Err(false);
        }
        if moved2 <= slow2 {
            return Err(true);
        }
        let reach = self.skin - 2.0 * self.margin();
        if !moved2.is_finite()
            || reach <= 0.0
            || s.len() != positions.len()
            || s.support() < self.h + self.skin
            || !s.dropped().is_empty()
        {
            return Err(false);
        }
        // A query at one particle past `reach` may miss another past it
        // that came towards it from beyond `h + skin`: those are `escaped`.
        Ok(Limits {
            slow2,
            reach2: reach * reach,
            most: positions.len() / FAST_SHARE + 1,
        })
    }

    /// The particles of the clusters `clusters` that moved further than
    /// `slow2` since the build, and those past `reach2`, ascending, a
    /// cluster's displacements compared at once; `None` as soon as either
    /// count passes its limit (the lists are then rebuilt).
    fn fast_in(
        &self,
        positions: &[Vec3],
        clusters: std::ops::Range<usize>,
        limits: Limits,
    ) -> Option<Fast> {
        let (n, reference) = (positions.len(), &self.reference);
        let mut out = Fast::default();
        let slow2 = Lanes::splat(limits.slow2);
        for c in clusters {
            let first = c * CLUSTER;
            let mut d2 = [0.0f32; CLUSTER];
            for (l, d) in d2.iter_mut().enumerate() {
                let i = (first + l).min(n - 1);
                *d = self.offset(positions[i], reference[i]).length_squared();
            }
            let moved = Lanes::from(d2).simd_gt(slow2).to_bitmask();
            if moved == 0 {
                continue;
            }
            for (l, &d) in d2.iter().enumerate().take(n - first) {
                if moved >> l & 1 == 1 {
                    out.fast.push((first + l) as u32);
                    if d > limits.reach2 {
                        out.escaped.push((first + l) as u32);
                    }
                }
            }
            if !out.fits(limits) {
                return None;
            }
        }
        Some(out)
    }

    /// Whether the pair `i, j` is fine: not within `h` now, or each listed
    /// by the other's cluster.
    fn pair_holds(&self, positions: &[Vec3], i: usize, j: usize) -> bool {
        let listed =
            |i: usize, j: usize| self.cluster(i / CLUSTER).binary_search(&(j as u32)).is_ok();
        squared_distance(self.offset(positions[i], positions[j])) >= self.h * self.h
            || (listed(i, j) && listed(j, i))
    }

    /// Whether every particle the query of `s` at fast particle `i` finds
    /// is listed both ways with it.
    fn query_holds(&self, s: &impl NeighbourSearch, positions: &[Vec3], i: u32) -> bool {
        let i = i as usize;
        let mut all = true;
        s.for_each_neighbour_of_point(positions[i], |n| {
            all = all && (n.index == i || self.pair_holds(positions, i, n.index));
        });
        all
    }

    /// Whether every pair among the escaped particles is fine.
    fn escaped_hold(&self, positions: &[Vec3], escaped: &[u32]) -> bool {
        escaped.iter().enumerate().all(|(k, &i)| {
            escaped[k + 1..]
                .iter()
                .all(|&j| self.pair_holds(positions, i as usize, j as usize))
        })
    }

    /// Whether the lists hold every neighbour within `h` of `positions`:
    /// the same particles, none moved more than the tolerated displacement.
    /// (Backends with their own scheduler compute the same maximum with
    /// [`reference`](Self::reference) and
    /// [`tolerated_displacement2`](Self::tolerated_displacement2).)
    pub fn holds_for(&self, positions: &[Vec3]) -> bool {
        positions.len() == self.reference.len()
            && positions.iter().zip(&self.reference).all(|(x, r)| {
                self.offset(*x, *r).length_squared() <= self.tolerated_displacement2()
            })
    }

    /// Number of clusters: `len() / CLUSTER`, rounded up.
    pub fn clusters(&self) -> usize {
        self.reference.len().div_ceil(CLUSTER)
    }

    /// The listed candidates of cluster `c` (particles `c·CLUSTER..`): every
    /// particle within `h + skin` of a member at the build, ascending; a
    /// member is listed where it is within reach of another member.
    ///
    /// # Panics
    /// If `c >= self.clusters()`.
    #[inline(always)]
    pub fn cluster(&self, c: usize) -> &[u32] {
        entries_of(&self.blocks, c)
    }

    /// Entries in all lists.
    pub fn entries(&self) -> usize {
        self.blocks.iter().map(|b| b.entries.len()).sum()
    }

    /// Bytes held (allocated capacity).
    pub fn memory_bytes(&self) -> usize {
        self.blocks
            .iter()
            .map(|b| 4 * (b.start.capacity() + b.entries.capacity()))
            .sum::<usize>()
            + 12 * self.reference.capacity()
    }

    /// Neighbour queries against the current `positions` (the particles the
    /// lists were built for, moved by no more than the tolerated
    /// displacement: see [`holds_for`](Self::holds_for)).
    pub fn query<'a>(&'a self, positions: &'a [Vec3]) -> ListQuery<'a> {
        ListQuery {
            lists: self,
            positions,
            h2: self.h * self.h,
        }
    }
}

/// Neighbour queries through [`VerletLists`] (see [`VerletLists::query`]).
#[derive(Debug, Clone, Copy)]
pub struct ListQuery<'a> {
    lists: &'a VerletLists,
    positions: &'a [Vec3],
    h2: f32,
}

impl ListQuery<'_> {
    /// The positions queried against.
    pub fn positions(&self) -> &[Vec3] {
        self.positions
    }

    /// The lists queried through.
    pub fn lists(&self) -> &VerletLists {
        self.lists
    }

    /// The slot of each lane of cluster `c`: `c·CLUSTER + k`, lanes past
    /// the last particle repeating it.
    ///
    /// # Panics
    /// If there are no particles.
    #[inline(always)]
    pub fn slots(&self, c: usize) -> [usize; CLUSTER] {
        let last = self.positions.len() - 1;
        std::array::from_fn(|k| (c * CLUSTER + k).min(last))
    }

    /// For each listed candidate `j` of cluster `c`, ascending, calls
    /// `f(j, r, r², inside)` with, in lane `k`, member `c·CLUSTER + k`'s
    /// offset `r = x_member − x_j` (`[x, y, z]`), its
    /// [`squared_distance`], and a mask that is set where `j` is that
    /// member's neighbour (`r² < h²`, `j` not the member itself). Each
    /// lane is computed exactly as [`for_each_neighbour`](Neighbours::for_each_neighbour)
    /// computes it for the member, so a sum that adds zero where the mask
    /// is clear gives the member's bits. Lanes past the last particle
    /// repeat the last particle; ignore their results.
    #[inline(always)]
    pub fn for_each_candidate_lanes<F>(&self, c: usize, f: F)
    where
        F: FnMut(usize, [Lanes; 3], Lanes, Lanes),
    {
        // One loop per case, so that open space pays nothing for boxes.
        match self.lists.periodic {
            None => self.candidate_lanes(c, |r| r, f),
            Some(b) => self.candidate_lanes(c, |r| b.minimum_image_lanes(r), f),
        }
    }

    #[inline(always)]
    fn candidate_lanes<F>(&self, c: usize, image: impl Fn([Lanes; 3]) -> [Lanes; 3], mut f: F)
    where
        F: FnMut(usize, [Lanes; 3], Lanes, Lanes),
    {
        let x = self.positions;
        let first = c * CLUSTER;
        let slots = self.slots(c);
        let lanes = |axis: usize| Lanes::from(slots.map(|i| x[i][axis]));
        let (qx, qy, qz) = (lanes(0), lanes(1), lanes(2));
        let h2 = Lanes::splat(self.h2);
        for &j in self.lists.cluster(c) {
            let j = j as usize;
            let xj = x[j];
            let [rx, ry, rz] = image([
                qx - Lanes::splat(xj.x),
                qy - Lanes::splat(xj.y),
                qz - Lanes::splat(xj.z),
            ]);
            // The same sum, in the same order, as `squared_distance`.
            let r2 = rx * rx + ry * ry + rz * rz;
            let mut inside = r2.simd_lt(h2);
            let own = j.wrapping_sub(first);
            if own < CLUSTER {
                inside &= NOT_LANE[own];
            }
            f(j, [rx, ry, rz], r2, inside);
        }
    }
}

/// Masks with every lane set but one.
const NOT_LANE: [Lanes; CLUSTER] = {
    let set = f32::from_bits(u32::MAX);
    let mut masks = [[set; CLUSTER]; CLUSTER];
    let mut k = 0;
    while k < CLUSTER {
        masks[k][k] = 0.0;
        k += 1;
    }
    let mut out = [Lanes::splat(0.0); CLUSTER];
    let mut k = 0;
    while k < CLUSTER {
        out[k] = Lanes::new(masks[k]);
        k += 1;
    }
    out
};

impl Neighbours for ListQuery<'_> {
    /// The neighbours of `i` within `h`, ascending by index.
    #[inline(always)]
    fn for_each_neighbour<F: FnMut(Neighbour)>(&self, i: usize, mut f: F) {
        let x = self.positions;
        let q = x[i];
        for &j in self.lists.cluster(i / CLUSTER) {
            let j = j as usize;
            let r = self.lists.offset(q, x[j]);
            let r2 = squared_distance(r);
            if r2 < self.h2 && j != i {
                f(Neighbour { index: j, r, r2 });
            }
        }
    }
}
