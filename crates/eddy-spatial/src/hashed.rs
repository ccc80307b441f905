//! The PhysX SPH hashed grid: an unbounded grid folded onto a fixed table.

use glam::{IVec3, Vec3};

use crate::Schedule;
use crate::cell_grid::{CellGrid, CellLayout};
use crate::geometry::{Aabb, CellGeometry, check_scale, padded_cell};
use crate::{SpatialError, StructureKind};

/// Configuration of a [`HashedGrid`].
#[derive(Debug, Clone, PartialEq)]
pub struct HashedGridConfig {
    /// Concrete cells along each axis. Default `[64, 64, 64]` (PhysX SPH).
    pub table: [u32; 3],
    /// Cell side as a multiple of `h`. Default `1.0`.
    pub cell_scale: f32,
}

impl Default for HashedGridConfig {
    fn default() -> Self {
        HashedGridConfig {
            table: [64; 3],
            cell_scale: 1.0,
        }
    }
}

/// Abstract cell `(x, y, z)` stored in concrete cell
/// `(x mod nx, y mod ny, z mod nz)`.
#[derive(Debug, Clone)]
pub struct HashLayout {
    geometry: CellGeometry,
    table: IVec3,
    cell_scale: f32,
}

impl HashLayout {
    /// The cell geometry a build uses for particles with bounding box
    /// `aabb` (anchored at the world origin; the box only sets the padding).
    pub fn geometry_for(config: &HashedGridConfig, aabb: &Aabb, h: f32) -> CellGeometry {
        CellGeometry::new(Vec3::ZERO, padded_cell(h, config.cell_scale, aabb))
    }

    /// Folds one axis's inclusive coordinate range onto the table: the
    /// concrete cells it touches, as at most two inclusive runs.
    #[inline(always)]
    fn fold(lo: i32, hi: i32, n: i32) -> [(i32, i32); 2] {
        const NONE: (i32, i32) = (0, -1);
        if i64::from(hi) - i64::from(lo) + 1 >= i64::from(n) {
            // The range covers the whole table: every concrete cell, once.
            return [(0, n - 1), NONE];
        }
        let (a, b) = (lo.rem_euclid(n), hi.rem_euclid(n));
        if a <= b {
            [(a, b), NONE]
        } else {
            [(a, n - 1), (0, b)]
        }
    }
}

impl CellLayout for HashLayout {
    type Config = HashedGridConfig;
    const KIND: StructureKind = StructureKind::Hashed;

    fn check(config: &HashedGridConfig) -> Result<(), SpatialError> {
        check_scale(Self::KIND, "cell_scale", config.cell_scale)?;
        let cells: u64 = config.table.iter().map(|&n| u64::from(n)).product();
        if config.table.contains(&0) || cells > i32::MAX as u64 {
            return Err(SpatialError::InvalidConfig {
                structure: Self::KIND,
                reason: format!(
                    "table = {:?}; each axis needs at least one cell, and the table at most 2^31 − 1 cells",
                    config.table
                ),
            });
        }
        Ok(())
    }

    fn unfitted(config: &HashedGridConfig) -> Self {
        let [x, y, z] = config.table;
        HashLayout {
            geometry: CellGeometry::default(),
            table: IVec3::new(x as i32, y as i32, z as i32),
            cell_scale: config.cell_scale,
        }
    }

    fn fit(&mut self, _: &[Vec3], aabb: &Aabb, h: f32, _: Schedule) -> Result<usize, SpatialError> {
        // Anchored at the world origin: the abstract grid does not move with
        // the particles.
        let config = HashedGridConfig {
            table: [
                self.table.x as u32,
                self.table.y as u32,
                self.table.z as u32,
            ],
            cell_scale: self.cell_scale,
        };
        self.geometry = Self::geometry_for(&config, aabb, h);
        Ok((self.table.x * self.table.y * self.table.z) as usize)
    }

    fn geometry(&self) -> &CellGeometry {
        &self.geometry
    }

    #[inline(always)]
    fn index(&self, c: IVec3) -> u32 {
        let t = self.table;
        let (x, y, z) = (
            c.x.rem_euclid(t.x),
            c.y.rem_euclid(t.y),
            c.z.rem_euclid(t.z),
        );
        (x + t.x * (y + t.y * z)) as u32
    }

    #[inline(always)]
    fn for_each_run(&self, lo: IVec3, hi: IVec3, mut run: impl FnMut(u32, u32)) {
        let t = self.table;
        let xs = Self::fold(lo.x, hi.x, t.x);
        for (z0, z1) in Self::fold(lo.z, hi.z, t.z) {
            for z in z0..=z1 {
                for (y0, y1) in Self::fold(lo.y, hi.y, t.y) {
                    for y in y0..=y1 {
                        let row = (t.x * (y + t.y * z)) as u32;
                        for (x0, x1) in xs {
                            if x0 <= x1 {
                                run(row + x0 as u32, row + x1 as u32);
                            }
                        }
                    }
                }
            }
        }
    }
}

/// The hashed grid of PhysX SPH: the unbounded abstract grid of cells of
/// side `h` folded onto a concrete 64 × 64 × 64 table by
/// `(x mod 64, y mod 64, z mod 64)`. Memory is fixed whatever the domain;
/// the price is aliasing: particles from far-away cells that share a
/// concrete cell are examined too, rejected by the distance test, and
/// counted in [`QueryStats::aliased`](crate::QueryStats::aliased).
///
/// ```
/// use eddy_spatial::{HashedGrid, NeighbourSearch};
/// use glam::Vec3;
///
/// let mut grid = HashedGrid::default();
/// // 64 cells apart: the same concrete cell, but never neighbours.
/// grid.build(&[Vec3::ZERO, Vec3::new(64.0, 0.0, 0.0), Vec3::new(0.3, 0.0, 0.0)], 1.0)?;
/// let mut found = Vec::new();
/// grid.for_each_neighbour(0, |n| found.push(n.index));
/// assert_eq!(found, [2]);
/// assert_eq!(grid.neighbour_stats(0).aliased, 1);
/// # Ok::<(), eddy_spatial::SpatialError>(())
/// ```
pub type HashedGrid = CellGrid<HashLayout>;
