//! Harada 2007's bucket grid: voxels with a fixed number of particle slots.

use std::borrow::Cow;

use glam::{IVec3, Vec3};

use crate::Schedule;
use crate::cell_grid::{check_cells, map_into};
use crate::counting_sort::counting_sort;
use crate::geometry::{Aabb, CellGeometry, check_scale, clamp_box, validate};
use crate::search::test_candidate;
use crate::uniform::DEFAULT_MEMORY_BUDGET;
use crate::{Neighbour, NeighbourSearch, QueryStats, SpatialError, StructureKind};

/// An empty slot.
const EMPTY: u32 = u32::MAX;

/// The side of a bucket voxel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum VoxelSide {
    /// A fraction of the support radius `h`. The default, `0.5`, is the
    /// particle spacing of a fluid whose `h` is twice its spacing (the
    /// setups Eddy builds): Harada's choice of one particle per voxel at
    /// rest.
    OfSupport(f32),
    /// An absolute length, e.g. the particle spacing of the scene.
    Absolute(f32),
}

impl Default for VoxelSide {
    fn default() -> Self {
        VoxelSide::OfSupport(0.5)
    }
}

/// Configuration of [`Buckets`].
#[derive(Debug, Clone, PartialEq)]
pub struct BucketsConfig {
    /// Particle slots per voxel. Default 4 (the RGBA channels of Harada's
    /// 3-D texture). At most 64.
    pub slots: usize,
    /// The voxel side. Default `h / 2`.
    pub voxel_side: VoxelSide,
    /// Largest slot array, in bytes, before a build is refused.
    pub memory_budget: usize,
}

impl Default for BucketsConfig {
    fn default() -> Self {
        BucketsConfig {
            slots: 4,
            voxel_side: VoxelSide::default(),
            memory_budget: DEFAULT_MEMORY_BUDGET,
        }
    }
}

/// Harada et al. 2007's buckets: a dense 3-D array of voxels over the
/// bounding box, each with a fixed number of particle slots (4 by default).
/// A particle whose voxel is already full is **dropped**: it is in no
/// voxel, so no query finds it, exactly as on Harada's GPU. Which
/// particles are kept is deterministic: the lowest indices of each voxel.
/// [`dropped`](NeighbourSearch::dropped) lists the lost ones.
///
/// ```
/// use eddy_spatial::{Buckets, BucketsConfig, NeighbourSearch};
/// use glam::Vec3;
///
/// // Five particles in one voxel: the fifth has no slot.
/// let points: Vec<Vec3> = (0..5).map(|i| Vec3::splat(0.01 * i as f32)).collect();
/// let mut buckets = Buckets::default();
/// buckets.build(&points, 1.0)?;
/// assert_eq!(buckets.dropped(), [4]);
/// let mut found = Vec::new();
/// buckets.for_each_neighbour(0, |n| found.push(n.index));
/// assert_eq!(found, [1, 2, 3]);
/// # Ok::<(), eddy_spatial::SpatialError>(())
/// ```
#[derive(Debug, Clone, Default)]
pub struct Buckets {
    config: BucketsConfig,
    geometry: CellGeometry,
    dims: IVec3,
    h: f32,
    h2: f32,
    slots: Vec<u32>,
    points: Vec<Vec3>,
    keys: Vec<u32>,
    dropped: Vec<u32>,
}

impl Buckets {
    /// Empty buckets with this configuration.
    ///
    /// # Errors
    /// [`SpatialError::InvalidConfig`] for zero or more than 64 slots, or a
    /// voxel side that is not positive and finite.
    pub fn new(config: BucketsConfig) -> Result<Self, SpatialError> {
        let kind = StructureKind::Buckets;
        if !(1..=64).contains(&config.slots) {
            return Err(SpatialError::InvalidConfig {
                structure: kind,
                reason: format!("slots = {}; it must be between 1 and 64", config.slots),
            });
        }
        match config.voxel_side {
            VoxelSide::OfSupport(f) => check_scale(kind, "voxel_side fraction of h", f)?,
            VoxelSide::Absolute(s) => check_scale(kind, "voxel_side", s)?,
        }
        Ok(Buckets {
            config,
            ..Buckets::default()
        })
    }

    /// The voxel geometry and voxel counts per axis a build fits to
    /// particles with bounding box `aabb`.
    ///
    /// # Errors
    /// [`SpatialError::GridTooLarge`] when the slot array is over budget.
    pub fn fit_box(
        config: &BucketsConfig,
        aabb: &Aabb,
        h: f32,
    ) -> Result<(CellGeometry, IVec3), SpatialError> {
        let side = match config.voxel_side {
            VoxelSide::OfSupport(f) => f * h,
            VoxelSide::Absolute(s) => s,
        };
        // Half a voxel below the lowest particle: a lattice of spacing equal
        // to the voxel side then sits at voxel centres, one particle each,
        // instead of on voxel faces where round-off would pile them up.
        let geometry = CellGeometry::new(aabb.min - Vec3::splat(0.5 * side), side);
        let [x, y, z] = geometry.cells_to_cover(aabb);
        check_cells(
            StructureKind::Buckets,
            x * y * z,
            4.0 * config.slots as f64,
            config.memory_budget,
        )?;
        Ok((geometry, IVec3::new(x as i32, y as i32, z as i32)))
    }

    /// The configuration.
    pub fn config(&self) -> &BucketsConfig {
        &self.config
    }

    /// Voxels along each axis in the last build.
    pub fn dims(&self) -> IVec3 {
        self.dims
    }

    /// The voxel side of the last build.
    pub fn voxel_side(&self) -> f32 {
        self.geometry.cell
    }

    /// Voxel coordinates of a point, in the last build's lattice.
    pub fn voxel_of(&self, p: Vec3) -> IVec3 {
        self.geometry.coord(p)
    }

    /// The occupied slots of voxel `v` (by coordinates), as particle
    /// indices; empty outside the array.
    pub fn voxel(&self, v: IVec3) -> &[u32] {
        if v.cmplt(IVec3::ZERO).any() || v.cmpge(self.dims).any() {
            return &[];
        }
        let base = self.index(v) as usize * self.config.slots;
        let slots = &self.slots[base..base + self.config.slots];
        let used = slots
            .iter()
            .position(|&j| j == EMPTY)
            .unwrap_or(slots.len());
        &slots[..used]
    }

    #[inline(always)]
    fn index(&self, c: IVec3) -> u32 {
        (c.x + self.dims.x * (c.y + self.dims.y * c.z)) as u32
    }

    fn clear(&mut self) {
        self.dims = IVec3::ZERO;
        self.slots.clear();
        self.points.clear();
        self.keys.clear();
        self.dropped.clear();
    }

    fn build_impl(
        &mut self,
        positions: &[Vec3],
        h: f32,
        schedule: Schedule,
    ) -> Result<(), SpatialError> {
        self.clear();
        validate(positions, h, schedule)?;
        self.h = h;
        self.h2 = h * h;
        let Some(aabb) = Aabb::of(positions, schedule) else {
            return Ok(());
        };
        let (geometry, dims) = Self::fit_box(&self.config, &aabb, h)?;
        self.geometry = geometry;
        self.dims = dims;
        let slots = self.config.slots;
        let voxels = (dims.x as usize) * (dims.y as usize) * (dims.z as usize);

        let geometry = self.geometry;
        let dims = self.dims;
        let key = |p: &Vec3| {
            let c = geometry.coord(*p);
            (c.x + dims.x * (c.y + dims.y * c.z)) as u32
        };
        map_into(positions, &mut self.keys, key, schedule);
        self.slots.resize(voxels * slots, EMPTY);
        // In index order, so each voxel keeps its lowest-index particles:
        // the same result as Harada's one-slot-per-pass fill, deterministic.
        for (i, &k) in self.keys.iter().enumerate() {
            let base = k as usize * slots;
            match self.slots[base..base + slots]
                .iter_mut()
                .find(|s| **s == EMPTY)
            {
                Some(slot) => *slot = i as u32,
                None => self.dropped.push(i as u32),
            }
        }
        self.points.extend_from_slice(positions);
        Ok(())
    }

    #[inline(always)]
    fn visit<const COUNT: bool, F: FnMut(Neighbour)>(
        &self,
        q: Vec3,
        skip: usize,
        mut f: F,
    ) -> QueryStats {
        let mut stats = QueryStats {
            queries: 1,
            ..QueryStats::default()
        };
        let (lo, hi) = self.geometry.query_box(q, self.h);
        let Some((lo, hi)) = clamp_box(lo, hi, self.dims) else {
            return stats;
        };
        let s = self.config.slots;
        for z in lo.z..=hi.z {
            for y in lo.y..=hi.y {
                let first = self.index(IVec3::new(lo.x, y, z)) as usize * s;
                let last = (self.index(IVec3::new(hi.x, y, z)) as usize + 1) * s;
                for voxel in self.slots[first..last].chunks_exact(s) {
                    for &j in voxel {
                        if j == EMPTY {
                            break;
                        }
                        let j = j as usize;
                        if j == skip {
                            continue;
                        }
                        test_candidate::<COUNT>(q, self.points[j], j, self.h2, &mut stats, &mut f);
                    }
                }
            }
        }
        stats
    }

    fn finish(&mut self, result: Result<(), SpatialError>) -> Result<(), SpatialError> {
        if result.is_err() {
            self.clear();
        }
        result
    }
}

impl NeighbourSearch for Buckets {
    fn kind(&self) -> StructureKind {
        StructureKind::Buckets
    }

    fn build_with(
        &mut self,
        positions: &[Vec3],
        h: f32,
        schedule: Schedule,
    ) -> Result<(), SpatialError> {
        let result = self.build_impl(positions, h, schedule);
        self.finish(result)
    }

    fn len(&self) -> usize {
        self.points.len()
    }

    fn support(&self) -> f32 {
        self.h
    }

    #[inline]
    fn for_each_neighbour<F: FnMut(Neighbour)>(&self, i: usize, f: F) {
        self.visit::<false, F>(self.points[i], i, f);
    }

    #[inline]
    fn for_each_neighbour_of_point<F: FnMut(Neighbour)>(&self, p: Vec3, f: F) {
        self.visit::<false, F>(p, usize::MAX, f);
    }

    fn neighbour_stats(&self, i: usize) -> QueryStats {
        self.visit::<true, _>(self.points[i], i, |_| {})
    }

    fn memory_bytes(&self) -> usize {
        4 * (self.slots.capacity() + self.keys.capacity() + self.dropped.capacity())
            + std::mem::size_of::<Vec3>() * self.points.capacity()
    }

    fn dropped(&self) -> &[u32] {
        &self.dropped
    }

    /// Sorted by voxel (dropped particles included, in their voxel's place):
    /// computed on request, since queries do not need it.
    fn cell_order(&self) -> Cow<'_, [u32]> {
        let voxels = (self.dims.x * self.dims.y * self.dims.z).max(0) as usize;
        let (mut start, mut order, mut rank) = (Vec::new(), Vec::new(), Vec::new());
        counting_sort(
            &self.keys,
            voxels,
            &mut start,
            &mut order,
            &mut rank,
            Schedule::Serial,
        );
        Cow::Owned(order)
    }
}
