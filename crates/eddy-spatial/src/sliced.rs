//! Harada 2007b's sliced grid: memory follows the fluid, not the domain.

use glam::{IVec3, Vec3};

use crate::Schedule;
use crate::cell_grid::{CellGrid, CellLayout, check_cells};
use crate::geometry::{Aabb, CellGeometry, check_scale, padded_cell};
use crate::uniform::DEFAULT_MEMORY_BUDGET;
use crate::{SpatialError, StructureKind};

/// A coordinate axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Axis {
    /// x
    X,
    /// y, the default slicing axis (gravity's, in the built-in scenes).
    #[default]
    Y,
    /// z
    Z,
}

impl Axis {
    /// `(slice, u, v)` coordinates of a cell: the slicing axis first, then
    /// the in-slice axes, `u` varying fastest in memory.
    #[inline(always)]
    fn split(self, c: IVec3) -> (i32, i32, i32) {
        match self {
            Axis::X => (c.x, c.y, c.z),
            Axis::Y => (c.y, c.x, c.z),
            Axis::Z => (c.z, c.x, c.y),
        }
    }
}

/// Configuration of a [`SlicedGrid`].
#[derive(Debug, Clone, PartialEq)]
pub struct SlicedGridConfig {
    /// The axis the domain is cut along. Default [`Axis::Y`].
    pub axis: Axis,
    /// Cell side as a multiple of `h`. Default `1.0`.
    pub cell_scale: f32,
    /// Largest cell array, in bytes, before a build is refused.
    pub memory_budget: usize,
}

impl Default for SlicedGridConfig {
    fn default() -> Self {
        SlicedGridConfig {
            axis: Axis::Y,
            cell_scale: 1.0,
            memory_budget: DEFAULT_MEMORY_BUDGET,
        }
    }
}

/// One slice: the 2-D bounding box of its particles' cells, inclusive, and
/// the index of its first cell.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Slice {
    /// Smallest in-slice `u` cell coordinate (`x` when slicing along `y`).
    pub u0: i32,
    /// Largest `u`.
    pub u1: i32,
    /// Smallest in-slice `v` cell coordinate (`z` when slicing along `y`).
    pub v0: i32,
    /// Largest `v`.
    pub v1: i32,
    /// Exclusive prefix sum of the sizes of the slices before this one.
    pub offset: u32,
}

impl Slice {
    const EMPTY: Slice = Slice {
        u0: i32::MAX,
        u1: i32::MIN,
        v0: i32::MAX,
        v1: i32::MIN,
        offset: 0,
    };

    fn is_empty(&self) -> bool {
        self.u0 > self.u1
    }

    /// Width along `u` (0 for an empty slice).
    pub fn width(&self) -> u64 {
        if self.is_empty() {
            0
        } else {
            (i64::from(self.u1) - i64::from(self.u0) + 1) as u64
        }
    }

    /// Cells in the slice.
    pub fn size(&self) -> u64 {
        if self.is_empty() {
            0
        } else {
            self.width() * (i64::from(self.v1) - i64::from(self.v0) + 1) as u64
        }
    }

    fn grow(&mut self, u: i32, v: i32) {
        self.u0 = self.u0.min(u);
        self.u1 = self.u1.max(u);
        self.v0 = self.v0.min(v);
        self.v1 = self.v1.max(v);
    }

    #[cfg_attr(not(feature = "rayon"), allow(dead_code))]
    fn union(&mut self, o: &Slice) {
        self.u0 = self.u0.min(o.u0);
        self.u1 = self.u1.max(o.u1);
        self.v0 = self.v0.min(o.v0);
        self.v1 = self.v1.max(o.v1);
    }
}

/// Cells packed slice by slice: cell `(s, u, v)` has index
/// `offset[s] + (v − v0[s]) · w[s] + (u − u0[s])`.
#[derive(Debug, Clone)]
pub struct SliceLayout {
    config: SlicedGridConfig,
    geometry: CellGeometry,
    slices: Vec<Slice>,
}

impl SliceLayout {
    /// The slices of the last build.
    pub fn slices(&self) -> &[Slice] {
        &self.slices
    }

    /// The cell geometry and the number of slices a build fits to
    /// particles with bounding box `aabb`.
    ///
    /// # Errors
    /// [`SpatialError::GridTooLarge`] when the slice table is over budget.
    pub fn fit_box(
        config: &SlicedGridConfig,
        aabb: &Aabb,
        h: f32,
    ) -> Result<(CellGeometry, usize), SpatialError> {
        let geometry = CellGeometry::new(aabb.min, padded_cell(h, config.cell_scale, aabb));
        let cover = geometry.cells_to_cover(aabb);
        let count = match config.axis {
            Axis::X => cover[0],
            Axis::Y => cover[1],
            Axis::Z => cover[2],
        };
        let slice_bytes = std::mem::size_of::<Slice>() as f64;
        check_cells(Self::KIND, count, slice_bytes, config.memory_budget)?;
        Ok((geometry, count as usize))
    }

    /// Checks the total cell count of the slices against the budget.
    ///
    /// # Errors
    /// [`SpatialError::GridTooLarge`] when over budget.
    pub fn check_total(config: &SlicedGridConfig, total: u64) -> Result<(), SpatialError> {
        check_cells(Self::KIND, total as f64, 4.0, config.memory_budget)
    }
}

impl CellLayout for SliceLayout {
    type Config = SlicedGridConfig;
    const KIND: StructureKind = StructureKind::Sliced;

    fn check(config: &SlicedGridConfig) -> Result<(), SpatialError> {
        check_scale(Self::KIND, "cell_scale", config.cell_scale)
    }

    fn unfitted(config: &SlicedGridConfig) -> Self {
        SliceLayout {
            config: config.clone(),
            geometry: CellGeometry::default(),
            slices: Vec::new(),
        }
    }

    fn fit(
        &mut self,
        positions: &[Vec3],
        aabb: &Aabb,
        h: f32,
        schedule: Schedule,
    ) -> Result<usize, SpatialError> {
        let (geometry, count) = Self::fit_box(&self.config, aabb, h)?;
        self.geometry = geometry;
        let axis = self.config.axis;

        // Per-slice 2-D bounding boxes: a reduction over the particles.
        let fold = |mut slices: Vec<Slice>, p: &Vec3| {
            let (s, u, v) = axis.split(geometry.coord(*p));
            slices[s as usize].grow(u, v);
            slices
        };
        self.slices.clear();
        #[cfg(feature = "rayon")]
        let reduced = if schedule.is_parallel() {
            use rayon::prelude::*;
            Some(
                positions
                    .par_iter()
                    .fold(|| vec![Slice::EMPTY; count], fold)
                    .reduce(
                        || vec![Slice::EMPTY; count],
                        |mut a, b| {
                            a.iter_mut().zip(&b).for_each(|(a, b)| a.union(b));
                            a
                        },
                    ),
            )
        } else {
            None
        };
        #[cfg(not(feature = "rayon"))]
        let reduced: Option<Vec<Slice>> = {
            let _ = schedule;
            None
        };
        self.slices = match reduced {
            Some(slices) => slices,
            None => positions.iter().fold(vec![Slice::EMPTY; count], fold),
        };

        // Exclusive prefix sum of slice sizes gives each slice's offset.
        let mut total = 0u64;
        for slice in &mut self.slices {
            slice.offset = total.min(u64::from(u32::MAX)) as u32;
            total += slice.size();
        }
        Self::check_total(&self.config, total)?;
        Ok(total as usize)
    }

    fn geometry(&self) -> &CellGeometry {
        &self.geometry
    }

    #[inline(always)]
    fn index(&self, c: IVec3) -> u32 {
        let (s, u, v) = self.config.axis.split(c);
        let slice = &self.slices[s as usize];
        slice.offset + ((v - slice.v0) as u32) * (slice.width() as u32) + (u - slice.u0) as u32
    }

    #[inline(always)]
    fn for_each_run(&self, lo: IVec3, hi: IVec3, mut run: impl FnMut(u32, u32)) {
        let axis = self.config.axis;
        let (s0, u0, v0) = axis.split(lo);
        let (s1, u1, v1) = axis.split(hi);
        let s0 = s0.max(0);
        let s1 = s1.min(self.slices.len() as i32 - 1);
        for s in s0..=s1 {
            let slice = &self.slices[s as usize];
            let (ua, ub) = (u0.max(slice.u0), u1.min(slice.u1));
            let (va, vb) = (v0.max(slice.v0), v1.min(slice.v1));
            if ua > ub || va > vb {
                continue;
            }
            let w = slice.width() as u32;
            for v in va..=vb {
                let row = slice.offset + (v - slice.v0) as u32 * w;
                run(row + (ua - slice.u0) as u32, row + (ub - slice.u0) as u32);
            }
        }
    }

    fn memory_bytes(&self) -> usize {
        self.slices.capacity() * std::mem::size_of::<Slice>()
    }
}

/// Harada 2007b's sliced grid: the domain is cut into slices of one cell
/// along an axis (`y` by default); each slice stores only the 2-D bounding
/// box of the cells its particles occupy, and an exclusive prefix sum of
/// the slice sizes gives each slice's offset, so that the index of cell
/// `(x, y, z)` is `offset[y] + (z − z0[y]) · w[y] + (x − x0[y])`. Empty
/// space between and around the fluid costs nothing.
///
/// ```
/// use eddy_spatial::{NeighbourSearch, SlicedGrid};
/// use glam::Vec3;
///
/// // Two droplets 10,000 h apart: a dense grid would need 10^12 cells.
/// let far = Vec3::splat(10_000.0);
/// let points = [Vec3::ZERO, Vec3::new(0.0, 0.5, 0.0), far, far + Vec3::X * 0.5];
/// let mut grid = SlicedGrid::default();
/// grid.build(&points, 1.0)?;
/// assert!(grid.cells() < 10);
/// let mut found = Vec::new();
/// grid.for_each_neighbour(2, |n| found.push(n.index));
/// assert_eq!(found, [3]);
/// # Ok::<(), eddy_spatial::SpatialError>(())
/// ```
pub type SlicedGrid = CellGrid<SliceLayout>;
