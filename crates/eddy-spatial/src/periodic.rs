//! Periodic domains: a box whose opposite faces are identified along some
//! axes ([`PeriodicBox`]), and [`Periodic`], which gives any structure the
//! neighbours of that box, offsets by the minimum image.
//!
//! One definition serves every structure, the Verlet lists and the
//! reference: the offset of `j` from `i` is `r = x_i − x_j` with, along
//! each periodic axis of length `L`, `L` added or taken away once where
//! `|r| > L/2` ([`PeriodicBox::minimum_image`]). A box at least `2h` long
//! along its periodic axes has at most one image of a particle within `h`.
//!
//! [`Periodic`] builds its structure on the positions wrapped into the box
//! and asks it, besides the query itself, at the query's images across the
//! faces it is near (at most seven; none for a query farther than `h`
//! from every periodic face). Each image hit is then measured by the
//! minimum image and kept where it is within `h`, so every structure finds
//! exactly the brute-force minimum-image neighbours.

use std::borrow::Cow;

use glam::Vec3;

use crate::Schedule;
use crate::geometry::{padding, validate};
use crate::{
    Neighbour, NeighbourSearch, QueryStats, SpatialError, StructureKind, squared_distance,
};
use eddy_kernels::Lanes;

/// A box `[min, max)` whose faces are identified along the `axes` that are
/// set: a particle leaving through one face comes back through the other.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PeriodicBox {
    min: Vec3,
    max: Vec3,
    size: Vec3,
    half: Vec3,
    axes: [bool; 3],
}

impl PeriodicBox {
    /// The box `[min, max)`, periodic along the `axes` set (`[x, y, z]`).
    /// The bounds of an axis that is not periodic are kept but not used.
    ///
    /// # Errors
    /// [`SpatialError::InvalidPeriodicBox`] where no axis is periodic, or a
    /// periodic axis has a non-finite bound or `max ≤ min`.
    pub fn new(min: Vec3, max: Vec3, axes: [bool; 3]) -> Result<Self, SpatialError> {
        if !axes.iter().any(|&a| a) {
            return Err(SpatialError::InvalidPeriodicBox {
                reason: "no axis is periodic".into(),
            });
        }
        for (a, &periodic) in axes.iter().enumerate() {
            let (lo, hi) = (min[a], max[a]);
            if periodic && !(lo.is_finite() && hi.is_finite() && hi > lo) {
                return Err(SpatialError::InvalidPeriodicBox {
                    reason: format!(
                        "along {} the box runs from {lo} to {hi}; a periodic axis needs finite bounds with max > min",
                        AXIS_NAMES[a]
                    ),
                });
            }
        }
        let size = max - min;
        Ok(PeriodicBox {
            min,
            max,
            size,
            half: 0.5 * size,
            axes,
        })
    }

    /// The lower corner.
    pub fn min(&self) -> Vec3 {
        self.min
    }

    /// The upper corner.
    pub fn max(&self) -> Vec3 {
        self.max
    }

    /// `max − min`.
    pub fn size(&self) -> Vec3 {
        self.size
    }

    /// Which axes are periodic, `[x, y, z]`.
    pub fn axes(&self) -> [bool; 3] {
        self.axes
    }

    /// Checks that the box is wider than `2 reach` along every periodic
    /// axis, so that at most one image of a particle is within `reach`.
    ///
    /// # Errors
    /// [`SpatialError::InvalidPeriodicBox`] naming the axis, its length and
    /// the least it needs.
    pub fn check_reach(&self, reach: f32) -> Result<(), SpatialError> {
        for a in self.periodic_axes() {
            // (NaN reach fails too.)
            if self.size[a] <= 2.0 * reach || reach.is_nan() {
                return Err(SpatialError::InvalidPeriodicBox {
                    reason: format!(
                        "the box is {} long along periodic {}, and it must be longer than twice the \
                         search radius, {} (make the box longer or the support radius smaller)",
                        self.size[a],
                        AXIS_NAMES[a],
                        2.0 * reach
                    ),
                });
            }
        }
        Ok(())
    }

    fn periodic_axes(&self) -> impl Iterator<Item = usize> + '_ {
        (0..3).filter(|&a| self.axes[a])
    }

    /// `x` moved by whole box lengths into `[min, max)` along the periodic
    /// axes (unchanged along the others, and unchanged where it is inside
    /// already: the same bits).
    #[inline]
    pub fn wrap(&self, x: Vec3) -> Vec3 {
        let mut y = x;
        for a in self.periodic_axes() {
            let (lo, hi, l) = (self.min[a], self.max[a], self.size[a]);
            let mut v = x[a];
            if !(lo..hi).contains(&v) {
                v -= l * ((v - lo) / l).floor();
                // Round-off can leave `v` a hair outside.
                if v >= hi {
                    v -= l;
                }
                if v < lo {
                    v += l;
                    if v >= hi {
                        v = lo;
                    }
                }
            }
            y[a] = v;
        }
        y
    }

    /// The minimum image of an offset `r = x_i − x_j` between two wrapped
    /// positions: along each periodic axis of length `L`, `r − L` where `r
    /// > L/2`, `r + L` where `r < −L/2`.
    #[inline(always)]
    pub fn minimum_image(&self, r: Vec3) -> Vec3 {
        let mut out = r;
        for a in self.periodic_axes() {
            let v = r[a];
            out[a] = if v > self.half[a] {
                v - self.size[a]
            } else if v < -self.half[a] {
                v + self.size[a]
            } else {
                v
            };
        }
        out
    }

    /// [`minimum_image`](Self::minimum_image) lane by lane, the same bits
    /// in every lane (`r` as `[x, y, z]`).
    #[inline(always)]
    pub fn minimum_image_lanes(&self, r: [Lanes; 3]) -> [Lanes; 3] {
        let mut out = r;
        for a in self.periodic_axes() {
            let (l, half) = (Lanes::splat(self.size[a]), Lanes::splat(self.half[a]));
            let v = r[a];
            let v = v.simd_gt(half).select(v - l, v);
            out[a] = v.simd_lt(-half).select(v + l, v);
        }
        out
    }

    /// Calls `f(shift)` for each nonzero shift by whole box lengths that
    /// brings an image of `q` within `reach` of the box's far faces: one
    /// per combination of the periodic axes along which `q` is within
    /// `reach` of a face, in a fixed order.
    #[inline]
    fn for_each_image(&self, q: Vec3, reach: f32, mut f: impl FnMut(Vec3)) {
        let mut step = [0.0f32; 3];
        let mut near = 0u32;
        for a in self.periodic_axes() {
            if q[a] - self.min[a] < reach {
                step[a] = self.size[a];
            } else if self.max[a] - q[a] < reach {
                step[a] = -self.size[a];
            } else {
                continue;
            }
            near |= 1 << a;
        }
        if near == 0 {
            return;
        }
        for mask in 1u32..8 {
            if mask & !near != 0 {
                continue;
            }
            let pick = |a: usize| if mask >> a & 1 == 1 { step[a] } else { 0.0 };
            f(q + Vec3::new(pick(0), pick(1), pick(2)));
        }
    }
}

const AXIS_NAMES: [&str; 3] = ["x", "y", "z"];

/// A neighbour structure in a periodic box (or, without one, the structure
/// itself, answer for answer). It builds its structure on the positions
/// wrapped into the box and asks it, besides the query, at the query's
/// images across the periodic faces it is near; each hit is measured by
/// the minimum image and kept where it is within `h`, so every structure
/// finds exactly the brute-force minimum-image neighbours.
///
/// ```
/// use eddy_spatial::{NeighbourSearch, Periodic, PeriodicBox, UniformGrid};
/// use glam::Vec3;
///
/// let domain = PeriodicBox::new(Vec3::ZERO, Vec3::ONE, [true, false, false])?;
/// let mut grid = Periodic::new(UniformGrid::default(), Some(domain));
/// // Two particles 0.02 apart across the periodic x faces.
/// grid.build(&[Vec3::new(0.01, 0.5, 0.5), Vec3::new(0.99, 0.5, 0.5)], 0.05)?;
/// let mut found = Vec::new();
/// grid.for_each_neighbour(0, |n| found.push((n.index, n.r)));
/// assert_eq!(found.len(), 1);
/// assert!((found[0].1.x - 0.02).abs() < 1e-6); // r = x_0 − x_1, minimum image
/// # Ok::<(), eddy_spatial::SpatialError>(())
/// ```
#[derive(Debug, Clone, Default)]
pub struct Periodic<S> {
    inner: S,
    domain: Option<PeriodicBox>,
    /// The wrapped positions (periodic only).
    positions: Vec<Vec3>,
    h: f32,
    h2: f32,
    /// The inner structure's support: `h` and a hair for the round-off of
    /// an image's coordinates.
    reach: f32,
}

impl<S: NeighbourSearch> Periodic<S> {
    /// `inner` in `domain` (`None`: not periodic, `inner`'s answers as they are).
    pub fn new(inner: S, domain: Option<PeriodicBox>) -> Self {
        Periodic {
            inner,
            domain,
            positions: Vec::new(),
            h: 0.0,
            h2: 0.0,
            reach: 0.0,
        }
    }

    /// The structure inside.
    pub fn inner(&self) -> &S {
        &self.inner
    }

    /// The periodic box, if any.
    pub fn domain(&self) -> Option<&PeriodicBox> {
        self.domain.as_ref()
    }

    /// The neighbours of the point `q` (wrapped) other than `skip`: the
    /// inner structure's, then each image's, filtered by the minimum image.
    #[inline]
    fn visit(
        &self,
        domain: &PeriodicBox,
        q: Vec3,
        direct: impl FnOnce(&mut dyn FnMut(Neighbour)),
        mut f: impl FnMut(Neighbour),
    ) {
        let h2 = self.h2;
        direct(&mut |n| {
            if n.r2 < h2 {
                f(n);
            }
        });
        let x = &self.positions;
        domain.for_each_image(q, self.reach, |image| {
            self.inner.for_each_neighbour_of_point(image, |n| {
                let r = domain.minimum_image(q - x[n.index]);
                let r2 = squared_distance(r);
                if r2 < h2 {
                    f(Neighbour {
                        index: n.index,
                        r,
                        r2,
                    });
                }
            });
        });
    }
}

impl<S: NeighbourSearch> NeighbourSearch for Periodic<S> {
    fn kind(&self) -> StructureKind {
        self.inner.kind()
    }

    fn build_with(
        &mut self,
        positions: &[Vec3],
        h: f32,
        schedule: Schedule,
    ) -> Result<(), SpatialError> {
        self.positions.clear();
        let Some(domain) = self.domain else {
            return self.inner.build_with(positions, h, schedule);
        };
        // The structures' own checks, on the positions as given (wrapping
        // would turn an infinite coordinate into a NaN).
        validate(positions, h, schedule)?;
        let magnitude = domain.min.abs().max(domain.max.abs()).max_element();
        let reach = h + 2.0 * padding(h, magnitude);
        domain.check_reach(reach)?;
        self.positions
            .extend(positions.iter().map(|&p| domain.wrap(p)));
        (self.h, self.h2, self.reach) = (h, h * h, reach);
        let result = self.inner.build_with(&self.positions, reach, schedule);
        if result.is_err() {
            self.positions.clear();
        }
        result
    }

    fn len(&self) -> usize {
        self.inner.len()
    }

    fn support(&self) -> f32 {
        match self.domain {
            Some(_) => self.h,
            None => self.inner.support(),
        }
    }

    #[inline]
    fn for_each_neighbour<F: FnMut(Neighbour)>(&self, i: usize, f: F) {
        match &self.domain {
            None => self.inner.for_each_neighbour(i, f),
            Some(d) => self.visit(
                d,
                self.positions[i],
                |g| self.inner.for_each_neighbour(i, g),
                f,
            ),
        }
    }

    #[inline]
    fn for_each_neighbour_of_point<F: FnMut(Neighbour)>(&self, p: Vec3, f: F) {
        match &self.domain {
            None => self.inner.for_each_neighbour_of_point(p, f),
            Some(d) => {
                let q = d.wrap(p);
                self.visit(d, q, |g| self.inner.for_each_neighbour_of_point(q, g), f);
            }
        }
    }

    /// The inner structure's union (within its slightly wider support)
    /// and the images' hits, kept where within `h` of a member other than
    /// itself by the minimum image: exactly the members' neighbours.
    fn neighbours_of_any(&self, members: &[usize], out: &mut Vec<u32>) {
        self.inner.neighbours_of_any(members, out);
        let Some(domain) = &self.domain else {
            return;
        };
        let x = &self.positions;
        let before = out.len();
        for &m in members {
            domain.for_each_image(x[m], self.reach, |image| {
                self.inner
                    .for_each_neighbour_of_point(image, |n| out.push(n.index as u32));
            });
        }
        if out.len() > before {
            out.sort_unstable();
            out.dedup();
        }
        out.retain(|&j| {
            let j = j as usize;
            members
                .iter()
                .any(|&m| m != j && squared_distance(domain.minimum_image(x[m] - x[j])) < self.h2)
        });
    }

    /// The inner structure's counts (against its support, a hair wider
    /// than `h` in a periodic box), and each image query's hits as
    /// candidates, those within `h` as neighbours.
    fn neighbour_stats(&self, i: usize) -> QueryStats {
        let mut stats = self.inner.neighbour_stats(i);
        if let Some(domain) = &self.domain {
            let q = self.positions[i];
            domain.for_each_image(q, self.reach, |image| {
                self.inner.for_each_neighbour_of_point(image, |n| {
                    stats.candidates += 1;
                    let r = domain.minimum_image(q - self.positions[n.index]);
                    stats.neighbours += u64::from(squared_distance(r) < self.h2);
                });
            });
        }
        stats
    }

    fn memory_bytes(&self) -> usize {
        self.inner.memory_bytes() + self.positions.capacity() * size_of::<Vec3>()
    }

    fn dropped(&self) -> &[u32] {
        self.inner.dropped()
    }

    fn cell_order(&self) -> Cow<'_, [u32]> {
        self.inner.cell_order()
    }

    fn renumber_to_cell_order(&mut self) -> bool {
        if self.domain.is_none() {
            return self.inner.renumber_to_cell_order();
        }
        let order = self.inner.cell_order().into_owned();
        if !self.inner.renumber_to_cell_order() {
            return false;
        }
        self.positions = crate::gather(&order, &self.positions);
        true
    }

    fn periodic(&self) -> Option<&PeriodicBox> {
        self.domain.as_ref()
    }
}
