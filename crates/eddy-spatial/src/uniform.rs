//! Müller 2003's uniform grid: dense cells over the particles' bounding box.

use glam::{IVec3, Vec3};

use crate::Schedule;
use crate::cell_grid::{CellGrid, CellLayout, check_cells};
use crate::geometry::{Aabb, CellGeometry, check_scale, clamp_box, padded_cell};
use crate::{SpatialError, StructureKind};

/// The default memory budget of dense cell arrays: 512 MiB.
pub const DEFAULT_MEMORY_BUDGET: usize = 512 << 20;

/// Configuration of a [`UniformGrid`].
#[derive(Debug, Clone, PartialEq)]
pub struct UniformGridConfig {
    /// Cell side as a multiple of the support radius `h`. Default `1.0`
    /// (Müller's choice: a query reads 3 × 3 × 3 cells). Other values are
    /// for experiments; queries adapt to any cell size.
    pub cell_scale: f32,
    /// Largest cell array, in bytes (4 bytes a cell), before a build is
    /// refused. Default [`DEFAULT_MEMORY_BUDGET`].
    pub memory_budget: usize,
}

impl Default for UniformGridConfig {
    fn default() -> Self {
        UniformGridConfig {
            cell_scale: 1.0,
            memory_budget: DEFAULT_MEMORY_BUDGET,
        }
    }
}

/// Dense cells over the bounding box, indexed `x + nx (y + ny z)`.
#[derive(Debug, Clone)]
pub struct DenseLayout {
    config: UniformGridConfig,
    geometry: CellGeometry,
    dims: IVec3,
}

impl DenseLayout {
    /// Cells along each axis in the last build.
    pub fn dims(&self) -> IVec3 {
        self.dims
    }

    /// The cell geometry and cell counts per axis a build fits to particles
    /// with bounding box `aabb` (for other implementations of the same grid,
    /// e.g. on a GPU).
    ///
    /// # Errors
    /// [`SpatialError::GridTooLarge`] when over the memory budget.
    pub fn fit_box(
        config: &UniformGridConfig,
        aabb: &Aabb,
        h: f32,
    ) -> Result<(CellGeometry, IVec3), SpatialError> {
        let geometry = CellGeometry::new(aabb.min, padded_cell(h, config.cell_scale, aabb));
        let [x, y, z] = geometry.cells_to_cover(aabb);
        check_cells(Self::KIND, x * y * z, 4.0, config.memory_budget)?;
        Ok((geometry, IVec3::new(x as i32, y as i32, z as i32)))
    }
}

impl CellLayout for DenseLayout {
    type Config = UniformGridConfig;
    const KIND: StructureKind = StructureKind::Uniform;

    fn check(config: &UniformGridConfig) -> Result<(), SpatialError> {
        check_scale(Self::KIND, "cell_scale", config.cell_scale)
    }

    fn unfitted(config: &UniformGridConfig) -> Self {
        DenseLayout {
            config: config.clone(),
            geometry: CellGeometry::default(),
            dims: IVec3::ZERO,
        }
    }

    fn fit(&mut self, _: &[Vec3], aabb: &Aabb, h: f32, _: Schedule) -> Result<usize, SpatialError> {
        let (geometry, dims) = Self::fit_box(&self.config, aabb, h)?;
        self.geometry = geometry;
        self.dims = dims;
        Ok((dims.x as usize) * (dims.y as usize) * (dims.z as usize))
    }

    fn geometry(&self) -> &CellGeometry {
        &self.geometry
    }

    #[inline(always)]
    fn index(&self, c: IVec3) -> u32 {
        (c.x + self.dims.x * (c.y + self.dims.y * c.z)) as u32
    }

    #[inline(always)]
    fn for_each_run(&self, lo: IVec3, hi: IVec3, mut run: impl FnMut(u32, u32)) {
        let Some((lo, hi)) = clamp_box(lo, hi, self.dims) else {
            return;
        };
        for z in lo.z..=hi.z {
            for y in lo.y..=hi.y {
                run(
                    self.index(IVec3::new(lo.x, y, z)),
                    self.index(IVec3::new(hi.x, y, z)),
                );
            }
        }
    }
}

/// Müller 2003's uniform grid: cells of side `h` over the bounding box of
/// the particles, filled by a counting sort; a query reads the 27 cells
/// around the query point. Memory grows with the volume of the bounding
/// box, so a build over too large a domain is refused with
/// [`SpatialError::GridTooLarge`].
///
/// ```
/// use eddy_spatial::{NeighbourSearch, UniformGrid};
/// use glam::Vec3;
///
/// let mut grid = UniformGrid::default();
/// grid.build(&[Vec3::ZERO, Vec3::new(0.5, 0.0, 0.0), Vec3::splat(3.0)], 1.0)?;
/// let mut found = Vec::new();
/// grid.for_each_neighbour(0, |n| found.push(n.index));
/// assert_eq!(found, [1]);
/// # Ok::<(), eddy_spatial::SpatialError>(())
/// ```
pub type UniformGrid = CellGrid<DenseLayout>;
