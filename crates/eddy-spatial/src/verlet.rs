//! Verlet neighbour lists: each particle's neighbours within `h + skin`,
//! found once with any [`NeighbourSearch`] and reused while no particle
//! has moved more than `skin / 2`.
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
use crate::{Neighbour, NeighbourSearch, Neighbours, SpatialError, squared_distance};

/// Particles per block: each block is filled by one task, so a parallel
/// build has a few hundred tasks at 10⁵–10⁶ particles.
const BLOCK: usize = 1024;

/// Particle `i`'s entries in `blocks`.
#[inline(always)]
fn entries_of(blocks: &[Block], i: usize) -> &[u32] {
    let block = &blocks[i / BLOCK];
    let k = i % BLOCK;
    &block.entries[block.start[k] as usize..block.start[k + 1] as usize]
}

/// The lists of `BLOCK` consecutive particles.
#[derive(Debug, Clone, Default)]
struct Block {
    /// `start[k]..start[k + 1]` are particle `k`'s entries (block-local).
    start: Vec<u32>,
    entries: Vec<u32>,
    /// Largest coordinate magnitude in the block at the build.
    magnitude: f32,
}

impl Block {
    /// Refills the lists of particles `first..` (one block): `list(k, out)`
    /// appends particle `k`'s entries, which are then sorted; `reference`
    /// gives the positions the magnitude is taken from.
    fn refill(
        &mut self,
        first: usize,
        reference: &[Vec3],
        mut list: impl FnMut(usize, &mut Vec<u32>),
    ) {
        let last = (first + BLOCK).min(reference.len());
        self.start.clear();
        self.entries.clear();
        self.start.push(0);
        self.magnitude = 0.0;
        for (k, x) in reference.iter().enumerate().take(last).skip(first) {
            let from = self.entries.len();
            list(k, &mut self.entries);
            // Most structures visit cells in index order already, and a
            // relabelling for a sort keeps most of the order: then this is
            // one pass.
            self.entries[from..].sort_unstable();
            self.start.push(self.entries.len() as u32);
            self.magnitude = self.magnitude.max(x.abs().max_element());
        }
    }

    /// This block's lists from a structure built for `h + skin`.
    fn fill(&mut self, s: &impl NeighbourSearch, positions: &[Vec3], first: usize) {
        self.refill(first, positions, |i, out| {
            s.for_each_neighbour(i, |n| out.push(n.index as u32));
        });
    }

    /// This block's lists after a permutation: slot `k` gets old particle
    /// `order[k]`'s list, each entry renumbered by `rank` (`reference` is
    /// already reordered).
    fn relabel(
        &mut self,
        old: &[Block],
        order: &[u32],
        rank: &[u32],
        reference: &[Vec3],
        first: usize,
    ) {
        self.refill(first, reference, |k, out| {
            let list = entries_of(old, order[k] as usize);
            out.extend(list.iter().map(|&e| rank[e as usize]));
        });
    }
}

/// Verlet lists over a set of particles (see the [module](self) docs).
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
    /// The blocks of the build before a [`permute`](Self::permute), kept
    /// for their allocations.
    spare: Vec<Block>,
    /// Scratch for `permute`: the new slot of each old index.
    rank: Vec<u32>,
    reference: Vec<Vec3>,
    h: f32,
    skin: f32,
}

impl VerletLists {
    /// Builds the lists for `positions` from `s`, which must have been built
    /// on these positions with support `h + skin`; queries answer for
    /// support `h`. Reuses the allocations of the last build.
    pub fn build(&mut self, s: &impl NeighbourSearch, positions: &[Vec3], h: f32, skin: f32) {
        self.prepare(positions, h, skin);
        for (b, block) in self.blocks.iter_mut().enumerate() {
            block.fill(s, positions, b * BLOCK);
        }
    }

    /// [`build`](Self::build) with the blocks filled on rayon's thread
    /// pool; the result is identical.
    #[cfg(feature = "rayon")]
    pub fn par_build(&mut self, s: &impl NeighbourSearch, positions: &[Vec3], h: f32, skin: f32) {
        use rayon::prelude::*;
        self.prepare(positions, h, skin);
        self.blocks
            .par_iter_mut()
            .enumerate()
            .for_each(|(b, block)| block.fill(s, positions, b * BLOCK));
    }

    /// Relabels the lists for particles reordered by `order` (`order[k]` is
    /// the old index of the particle now in slot `k`, as from
    /// [`NeighbourSearch::cell_order`]): the same pairs, renumbered and
    /// sorted again, with the reference positions reordered alike. Exactly
    /// the lists a build on the reordered reference positions would give,
    /// at a fraction of the cost: no distance is tested.
    ///
    /// # Errors
    /// [`SpatialError::InvalidPermutation`] if `order` is not a permutation
    /// of `0..self.len()`; the lists are then unchanged.
    pub fn permute(&mut self, order: &[u32]) -> Result<(), SpatialError> {
        let old = self.begin_permute(order)?;
        for (b, block) in self.blocks.iter_mut().enumerate() {
            block.relabel(&old, order, &self.rank, &self.reference, b * BLOCK);
        }
        self.spare = old;
        Ok(())
    }

    /// [`permute`](Self::permute) with the blocks on rayon's thread pool;
    /// the result is identical.
    ///
    /// # Errors
    /// As [`permute`](Self::permute).
    #[cfg(feature = "rayon")]
    pub fn par_permute(&mut self, order: &[u32]) -> Result<(), SpatialError> {
        use rayon::prelude::*;
        let old = self.begin_permute(order)?;
        let (rank, reference) = (&self.rank, &self.reference);
        self.blocks
            .par_iter_mut()
            .enumerate()
            .for_each(|(b, block)| block.relabel(&old, order, rank, reference, b * BLOCK));
        self.spare = old;
        Ok(())
    }

    /// Checks `order`, fills `rank`, reorders the reference positions and
    /// swaps in the spare blocks; returns the lists being relabelled.
    fn begin_permute(&mut self, order: &[u32]) -> Result<Vec<Block>, SpatialError> {
        let n = self.reference.len();
        let invalid = |reason: String| SpatialError::InvalidPermutation {
            particles: n,
            reason,
        };
        if order.len() != n {
            return Err(invalid(format!("it has {} entries", order.len())));
        }
        self.rank.clear();
        self.rank.resize(n, u32::MAX);
        for (k, &o) in order.iter().enumerate() {
            match self.rank.get_mut(o as usize) {
                Some(r) if *r == u32::MAX => *r = k as u32,
                Some(_) => return Err(invalid(format!("index {o} appears twice"))),
                None => return Err(invalid(format!("index {o} is out of range"))),
            }
        }
        self.reference = order.iter().map(|&o| self.reference[o as usize]).collect();
        let mut fresh = std::mem::take(&mut self.spare);
        fresh.resize_with(self.blocks.len(), Block::default);
        Ok(std::mem::replace(&mut self.blocks, fresh))
    }

    fn prepare(&mut self, positions: &[Vec3], h: f32, skin: f32) {
        self.h = h;
        self.skin = skin;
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

    /// The largest squared displacement from the reference positions at
    /// which the lists still hold every neighbour within `h`: `(skin/2)²`
    /// less a margin for `f32` round-off. Negative when the skin is zero, so
    /// a zero-skin list never holds once particles have been stepped.
    pub fn tolerated_displacement2(&self) -> f32 {
        let magnitude = self.blocks.iter().map(|b| b.magnitude).fold(0.0, f32::max);
        // Two positions and a distance compare, each off by a few ulp.
        let margin = 2.0 * padding(self.h + self.skin, magnitude);
        let reach = 0.5 * self.skin - margin;
        if reach > 0.0 { reach * reach } else { -1.0 }
    }

    /// Whether the lists hold every neighbour within `h` of `positions`:
    /// the same particles, none moved more than the tolerated displacement.
    /// (Backends with their own scheduler compute the same maximum with
    /// [`reference`](Self::reference) and
    /// [`tolerated_displacement2`](Self::tolerated_displacement2).)
    pub fn holds_for(&self, positions: &[Vec3]) -> bool {
        positions.len() == self.reference.len()
            && positions
                .iter()
                .zip(&self.reference)
                .all(|(x, r)| (*x - *r).length_squared() <= self.tolerated_displacement2())
    }

    /// The listed candidates of particle `i`, ascending.
    ///
    /// # Panics
    /// If `i >= self.len()`.
    #[inline(always)]
    pub fn candidates(&self, i: usize) -> &[u32] {
        entries_of(&self.blocks, i)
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
            + self
                .spare
                .iter()
                .map(|b| 4 * (b.start.capacity() + b.entries.capacity()))
                .sum::<usize>()
            + 4 * self.rank.capacity()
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

impl Neighbours for ListQuery<'_> {
    /// The neighbours of `i` within `h`, ascending by index.
    #[inline(always)]
    fn for_each_neighbour<F: FnMut(Neighbour)>(&self, i: usize, mut f: F) {
        let x = self.positions;
        let q = x[i];
        for &j in self.lists.candidates(i) {
            let j = j as usize;
            let r = q - x[j];
            let r2 = squared_distance(r);
            if r2 < self.h2 {
                f(Neighbour { index: j, r, r2 });
            }
        }
    }
}
