//! What every cell-based structure shares: input validation, bounding
//! boxes, and the mapping from positions to integer cell coordinates.

use glam::{IVec3, Vec3};

use crate::Schedule;
use crate::SpatialError;

/// The most particles a structure indexes: `u32::MAX` marks an empty slot.
pub(crate) const MAX_PARTICLES: usize = u32::MAX as usize - 1;

/// Checks the support radius and every position.
pub(crate) fn validate(positions: &[Vec3], h: f32, schedule: Schedule) -> Result<(), SpatialError> {
    if !(h.is_finite() && h > 0.0) {
        return Err(SpatialError::InvalidSupport { h });
    }
    if positions.len() > MAX_PARTICLES {
        return Err(SpatialError::TooManyParticles {
            count: positions.len(),
            max: MAX_PARTICLES,
        });
    }
    let bad = |p: &Vec3| !p.is_finite();
    let first_bad = if schedule.is_parallel() {
        par_position_first(positions, bad)
    } else {
        positions.iter().position(bad)
    };
    match first_bad {
        None => Ok(()),
        Some(index) => {
            let p = positions[index];
            Err(SpatialError::NonFinitePosition {
                index,
                x: p.x,
                y: p.y,
                z: p.z,
            })
        }
    }
}

#[cfg(feature = "rayon")]
fn par_position_first(
    positions: &[Vec3],
    bad: impl Fn(&Vec3) -> bool + Sync + Send,
) -> Option<usize> {
    use rayon::prelude::*;
    positions.par_iter().position_first(bad)
}

#[cfg(not(feature = "rayon"))]
fn par_position_first(positions: &[Vec3], bad: impl Fn(&Vec3) -> bool) -> Option<usize> {
    positions.iter().position(bad)
}

/// Axis-aligned bounding box of a non-empty set of positions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Aabb {
    /// The smallest coordinates.
    pub min: Vec3,
    /// The largest coordinates.
    pub max: Vec3,
}

impl Aabb {
    const EMPTY: Aabb = Aabb {
        min: Vec3::splat(f32::INFINITY),
        max: Vec3::splat(f32::NEG_INFINITY),
    };

    fn grow(self, p: Vec3) -> Aabb {
        Aabb {
            min: self.min.min(p),
            max: self.max.max(p),
        }
    }

    #[cfg_attr(not(feature = "rayon"), allow(dead_code))]
    fn union(self, o: Aabb) -> Aabb {
        Aabb {
            min: self.min.min(o.min),
            max: self.max.max(o.max),
        }
    }

    /// The box of `positions`, or `None` if there are none.
    pub(crate) fn of(positions: &[Vec3], schedule: Schedule) -> Option<Aabb> {
        if positions.is_empty() {
            return None;
        }
        #[cfg(feature = "rayon")]
        if schedule.is_parallel() {
            use rayon::prelude::*;
            return Some(
                positions
                    .par_iter()
                    .fold(|| Aabb::EMPTY, |b, &p| b.grow(p))
                    .reduce(|| Aabb::EMPTY, Aabb::union),
            );
        }
        let _ = schedule;
        Some(positions.iter().fold(Aabb::EMPTY, |b, &p| b.grow(p)))
    }
}

/// A lattice of cubic cells of side `cell` anchored at `origin`.
///
/// Cell coordinates are `floor((p − origin) / cell)`, computed with the same
/// monotone `f32` operations for particles and for query boxes; a query
/// box is padded by a hair more than `f32` round-off can move a coordinate,
/// so it always contains the cell of every particle the distance test
/// accepts, whatever the magnitude of the coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CellGeometry {
    /// Where cell `(0, 0, 0)` starts.
    pub origin: Vec3,
    /// The cell side.
    pub cell: f32,
    /// `1 / cell`.
    pub inv_cell: f32,
}

impl Default for CellGeometry {
    fn default() -> Self {
        CellGeometry {
            origin: Vec3::ZERO,
            cell: 1.0,
            inv_cell: 1.0,
        }
    }
}

impl CellGeometry {
    /// Cells of side `cell` from `origin`.
    pub fn new(origin: Vec3, cell: f32) -> Self {
        CellGeometry {
            origin,
            cell,
            inv_cell: 1.0 / cell,
        }
    }

    /// Cell coordinates of `p`; saturating at the `i32` range, which only
    /// merges cells that are far beyond `f32` resolution anyway.
    #[inline(always)]
    pub fn coord(&self, p: Vec3) -> IVec3 {
        let c = (p - self.origin) * self.inv_cell;
        IVec3::new(floor_i32(c.x), floor_i32(c.y), floor_i32(c.z))
    }

    /// The inclusive box of cell coordinates that can hold a particle
    /// within `h` of `q`.
    #[inline(always)]
    pub fn query_box(&self, q: Vec3, h: f32) -> (IVec3, IVec3) {
        let magnitude = q.abs().max(self.origin.abs()).max_element();
        let reach = h + padding(h, magnitude);
        (
            self.coord(q - Vec3::splat(reach)),
            self.coord(q + Vec3::splat(reach)),
        )
    }

    /// Number of cells along each axis needed to cover `aabb` (origin at its
    /// minimum), in `f64` so that absurd extents are caught, not wrapped.
    pub(crate) fn cells_to_cover(&self, aabb: &Aabb) -> [f64; 3] {
        let hi = self.coord_f64(aabb.max);
        [hi[0] + 1.0, hi[1] + 1.0, hi[2] + 1.0]
    }

    fn coord_f64(&self, p: Vec3) -> [f64; 3] {
        let c = (p - self.origin) * self.inv_cell;
        [c.x, c.y, c.z].map(|v| f64::from(v).floor())
    }
}

/// How much a query box is widened beyond `h` so that it contains the cell
/// of every particle the distance test accepts: relative round-off of
/// `p − origin` and of the scaling is a few ulp of the larger magnitude
/// involved; `1e-6` of it (about 8 ulp) plus `1e-4 h` covers it.
#[inline(always)]
pub(crate) fn padding(h: f32, magnitude: f32) -> f32 {
    h * 1e-4 + magnitude * 1e-6
}

/// The side of cells meant to be `h · scale` wide: a hair wider, by twice
/// the query padding for coordinates as large as `aabb`'s, so that a padded
/// query box still spans 3 cells per axis (not 4) when particles sit
/// exactly on cell boundaries, as lattice particles do.
pub(crate) fn padded_cell(h: f32, scale: f32, aabb: &Aabb) -> f32 {
    let magnitude = aabb.min.abs().max(aabb.max.abs()).max_element();
    h * scale + 2.0 * padding(h, magnitude)
}

/// `floor(x)` as an `i32`, saturating, without a libm call (baseline
/// x86-64 has no rounding instruction, and this is on every query's path).
#[inline(always)]
pub(crate) fn floor_i32(x: f32) -> i32 {
    let t = x as i32;
    t - i32::from(x < t as f32)
}

/// Clamps a coordinate box to the cells `0..dims` of a dense array;
/// `None` if nothing is left.
#[inline(always)]
pub(crate) fn clamp_box(lo: IVec3, hi: IVec3, dims: IVec3) -> Option<(IVec3, IVec3)> {
    let lo = lo.max(IVec3::ZERO);
    let hi = hi.min(dims - IVec3::ONE);
    if lo.cmpgt(hi).any() {
        None
    } else {
        Some((lo, hi))
    }
}

/// Checks a cell-size multiplier from a configuration.
pub(crate) fn check_scale(
    kind: crate::StructureKind,
    name: &str,
    value: f32,
) -> Result<(), SpatialError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(SpatialError::InvalidConfig {
            structure: kind,
            reason: format!("{name} = {value}; it must be a finite number greater than zero"),
        })
    }
}

/// Bytes to MiB, for messages.
pub(crate) fn mib(bytes: f64) -> f64 {
    bytes / (1024.0 * 1024.0)
}
