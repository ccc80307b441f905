//! The O(n²) reference every other structure is tested against.

use std::borrow::Cow;

use glam::Vec3;

use crate::Schedule;
use crate::geometry::validate;
use crate::search::test_candidate;
use crate::{Neighbour, NeighbourSearch, QueryStats, SpatialError, StructureKind};

/// Every pair, tested directly: O(n²) per full pass, no build cost beyond a
/// copy, and no way to be wrong. The truth for tests and the baseline for
/// comparisons; too slow for anything past a few tens of thousands of
/// particles.
///
/// ```
/// use eddy_spatial::{BruteForce, NeighbourSearch};
/// use glam::Vec3;
///
/// let mut brute = BruteForce::default();
/// brute.build(&[Vec3::ZERO, Vec3::X * 0.9, Vec3::X * 2.0], 1.0)?;
/// let mut found = Vec::new();
/// brute.for_each_neighbour_of_point(Vec3::X * 1.5, |n| found.push(n.index));
/// assert_eq!(found, [1, 2]);
/// # Ok::<(), eddy_spatial::SpatialError>(())
/// ```
#[derive(Debug, Clone, Default)]
pub struct BruteForce {
    h: f32,
    h2: f32,
    points: Vec<Vec3>,
    identity: Vec<u32>,
}

impl BruteForce {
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
        for (j, &p) in self.points.iter().enumerate() {
            if j == skip {
                continue;
            }
            test_candidate::<COUNT>(q, p, j, self.h2, &mut stats, &mut f);
        }
        stats
    }

    fn build_impl(
        &mut self,
        positions: &[Vec3],
        h: f32,
        schedule: Schedule,
    ) -> Result<(), SpatialError> {
        self.points.clear();
        self.identity.clear();
        validate(positions, h, schedule)?;
        self.h = h;
        self.h2 = h * h;
        self.points.extend_from_slice(positions);
        self.identity.extend(0..positions.len() as u32);
        Ok(())
    }
}

impl NeighbourSearch for BruteForce {
    fn kind(&self) -> StructureKind {
        StructureKind::BruteForce
    }

    fn build_with(
        &mut self,
        positions: &[Vec3],
        h: f32,
        schedule: Schedule,
    ) -> Result<(), SpatialError> {
        self.build_impl(positions, h, schedule)
    }

    fn len(&self) -> usize {
        self.points.len()
    }

    fn support(&self) -> f32 {
        self.h
    }

    fn for_each_neighbour<F: FnMut(Neighbour)>(&self, i: usize, f: F) {
        self.visit::<false, F>(self.points[i], i, f);
    }

    fn for_each_neighbour_of_point<F: FnMut(Neighbour)>(&self, p: Vec3, f: F) {
        self.visit::<false, F>(p, usize::MAX, f);
    }

    fn neighbour_stats(&self, i: usize) -> QueryStats {
        self.visit::<true, _>(self.points[i], i, |_| {})
    }

    fn memory_bytes(&self) -> usize {
        std::mem::size_of::<Vec3>() * self.points.capacity() + 4 * self.identity.capacity()
    }

    /// The identity: brute force has no cells.
    fn cell_order(&self) -> Cow<'_, [u32]> {
        Cow::Borrowed(&self.identity)
    }
}
