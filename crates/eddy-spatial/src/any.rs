//! One value that is any of the six structures, for code that picks the
//! structure at run time (a scene file, a command-line flag, a sweep).

use std::borrow::Cow;

use glam::Vec3;

use crate::Schedule;
use crate::{
    BruteForce, Buckets, CompactHashGrid, HashedGrid, Neighbour, NeighbourSearch, QueryStats,
    SlicedGrid, SpatialError, StructureKind, UniformGrid,
};

/// Any neighbour structure, chosen at run time. Dispatch is a `match`, so
/// the closures passed to queries are still inlined into each structure's
/// loop.
///
/// ```
/// use eddy_spatial::{AnyStructure, NeighbourSearch, StructureKind};
/// use glam::Vec3;
///
/// let points = [Vec3::ZERO, Vec3::new(0.2, 0.0, 0.0)];
/// for kind in StructureKind::ALL {
///     let mut s = AnyStructure::new(kind);
///     s.build(&points, 0.5)?;
///     let mut n = 0;
///     s.for_each_neighbour(0, |_| n += 1);
///     assert_eq!(n, 1, "{kind}");
/// }
/// # Ok::<(), eddy_spatial::SpatialError>(())
/// ```
#[derive(Debug, Clone)]
pub enum AnyStructure {
    /// [`BruteForce`].
    BruteForce(BruteForce),
    /// [`UniformGrid`].
    Uniform(UniformGrid),
    /// [`HashedGrid`].
    Hashed(HashedGrid),
    /// [`Buckets`].
    Buckets(Buckets),
    /// [`SlicedGrid`].
    Sliced(SlicedGrid),
    /// [`CompactHashGrid`].
    Compact(CompactHashGrid),
}

impl AnyStructure {
    /// The structure of this kind with its default configuration.
    pub fn new(kind: StructureKind) -> Self {
        match kind {
            StructureKind::BruteForce => AnyStructure::BruteForce(BruteForce::default()),
            StructureKind::Uniform => AnyStructure::Uniform(UniformGrid::default()),
            StructureKind::Hashed => AnyStructure::Hashed(HashedGrid::default()),
            StructureKind::Buckets => AnyStructure::Buckets(Buckets::default()),
            StructureKind::Sliced => AnyStructure::Sliced(SlicedGrid::default()),
            StructureKind::Compact => AnyStructure::Compact(CompactHashGrid::default()),
        }
    }
}

macro_rules! dispatch {
    ($self:expr, $s:ident => $body:expr) => {
        match $self {
            AnyStructure::BruteForce($s) => $body,
            AnyStructure::Uniform($s) => $body,
            AnyStructure::Hashed($s) => $body,
            AnyStructure::Buckets($s) => $body,
            AnyStructure::Sliced($s) => $body,
            AnyStructure::Compact($s) => $body,
        }
    };
}

impl NeighbourSearch for AnyStructure {
    fn kind(&self) -> StructureKind {
        dispatch!(self, s => s.kind())
    }

    fn build_with(
        &mut self,
        positions: &[Vec3],
        h: f32,
        schedule: Schedule,
    ) -> Result<(), SpatialError> {
        dispatch!(self, s => s.build_with(positions, h, schedule))
    }

    fn len(&self) -> usize {
        dispatch!(self, s => s.len())
    }

    fn support(&self) -> f32 {
        dispatch!(self, s => s.support())
    }

    #[inline]
    fn for_each_neighbour<F: FnMut(Neighbour)>(&self, i: usize, f: F) {
        dispatch!(self, s => s.for_each_neighbour(i, f))
    }

    #[inline]
    fn for_each_neighbour_of_point<F: FnMut(Neighbour)>(&self, p: Vec3, f: F) {
        dispatch!(self, s => s.for_each_neighbour_of_point(p, f))
    }

    fn neighbours_of_any(&self, members: &[usize], out: &mut Vec<u32>) {
        dispatch!(self, s => s.neighbours_of_any(members, out))
    }

    fn neighbour_stats(&self, i: usize) -> QueryStats {
        dispatch!(self, s => s.neighbour_stats(i))
    }

    fn memory_bytes(&self) -> usize {
        dispatch!(self, s => s.memory_bytes())
    }

    fn dropped(&self) -> &[u32] {
        dispatch!(self, s => s.dropped())
    }

    fn cell_order(&self) -> Cow<'_, [u32]> {
        dispatch!(self, s => s.cell_order())
    }

    fn renumber_to_cell_order(&mut self) -> bool {
        dispatch!(self, s => s.renumber_to_cell_order())
    }
}
