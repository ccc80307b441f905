//! Bad input, edge cases, concurrency, reordering and rebuilding.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use common::{naive_sets, sorted_neighbours};
use eddy_spatial::{
    AnyStructure, Buckets, BucketsConfig, HashedGrid, HashedGridConfig, NeighbourSearch, Schedule,
    SlicedGrid, SlicedGridConfig, SpatialError, StructureKind, UniformGrid, UniformGridConfig,
    gather, samples,
};
use glam::Vec3;

fn all() -> impl Iterator<Item = AnyStructure> {
    StructureKind::ALL.into_iter().map(AnyStructure::new)
}

#[test]
fn non_finite_positions_are_errors_naming_the_particle() {
    for bad in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY] {
        let mut points = samples::dam_break_block(3, 0.5);
        points[7].y = bad;
        for mut s in all() {
            for parallel in [false, true] {
                let err = if parallel {
                    s.build_with(&points, 1.0, Schedule::Parallel)
                } else {
                    s.build(&points, 1.0)
                };
                match err {
                    Err(SpatialError::NonFinitePosition { index: 7, .. }) => {}
                    other => panic!("{}: {other:?}", s.kind()),
                }
                assert_eq!(s.len(), 0, "{} keeps nothing after an error", s.kind());
            }
        }
    }
}

#[test]
fn bad_support_radius_is_an_error() {
    let points = samples::dam_break_block(2, 0.5);
    for h in [0.0, -1.0, f32::NAN, f32::INFINITY] {
        for mut s in all() {
            let err = s.build(&points, h).unwrap_err();
            assert!(
                matches!(err, SpatialError::InvalidSupport { .. }),
                "{}: {err}",
                s.kind()
            );
            assert!(err.to_string().contains("greater than zero"));
        }
    }
}

#[test]
fn grids_past_their_memory_budget_are_refused_with_alternatives() {
    let points = [Vec3::ZERO, Vec3::splat(1000.0)];
    let tight = 1 << 20;
    let mut uniform = UniformGrid::new(UniformGridConfig {
        memory_budget: tight,
        ..UniformGridConfig::default()
    })
    .unwrap();
    let err = uniform.build(&points, 1.0).unwrap_err();
    let text = err.to_string();
    assert!(matches!(err, SpatialError::GridTooLarge { .. }));
    assert!(
        text.contains("uniform grid")
            && text.contains("hashed grid")
            && text.contains("sliced grid"),
        "{text}"
    );

    let mut buckets = Buckets::new(BucketsConfig {
        memory_budget: tight,
        ..BucketsConfig::default()
    })
    .unwrap();
    assert!(matches!(
        buckets.build(&points, 1.0),
        Err(SpatialError::GridTooLarge { .. })
    ));

    // A domain beyond anything addressable: no overflow, an error.
    let huge = [Vec3::splat(-3.0e38), Vec3::splat(3.0e38)];
    for kind in [
        StructureKind::Uniform,
        StructureKind::Buckets,
        StructureKind::Sliced,
    ] {
        let mut s = AnyStructure::new(kind);
        assert!(
            matches!(s.build(&huge, 1.0), Err(SpatialError::GridTooLarge { .. })),
            "{kind}"
        );
    }
    // The hashed grid and brute force take any domain.
    for kind in [StructureKind::Hashed, StructureKind::BruteForce] {
        let mut s = AnyStructure::new(kind);
        s.build(&huge, 1.0).unwrap();
        let mut n = 0;
        s.for_each_neighbour(0, |_| n += 1);
        assert_eq!(n, 0);
    }
}

#[test]
fn bad_configurations_are_errors() {
    assert!(
        UniformGrid::new(UniformGridConfig {
            cell_scale: f32::NAN,
            ..Default::default()
        })
        .is_err()
    );
    assert!(
        SlicedGrid::new(SlicedGridConfig {
            cell_scale: 0.0,
            ..Default::default()
        })
        .is_err()
    );
    assert!(
        HashedGrid::new(HashedGridConfig {
            table: [64, 0, 64],
            ..Default::default()
        })
        .is_err()
    );
    assert!(
        HashedGrid::new(HashedGridConfig {
            table: [1 << 16, 1 << 16, 2],
            ..Default::default()
        })
        .is_err()
    );
    for slots in [0, 65] {
        let err = Buckets::new(BucketsConfig {
            slots,
            ..Default::default()
        })
        .unwrap_err();
        assert!(err.to_string().contains("between 1 and 64"));
    }
}

#[test]
fn zero_and_one_particle() {
    for mut s in all() {
        s.build(&[], 1.0).unwrap();
        assert!(s.is_empty());
        let mut n = 0;
        s.for_each_neighbour_of_point(Vec3::ZERO, |_| n += 1);
        assert_eq!(n, 0);
        assert_eq!(s.survey().queries, 0);
        assert!(s.cell_order().is_empty());

        s.build(&[Vec3::new(1.0, 2.0, 3.0)], 1.0).unwrap();
        assert_eq!(s.len(), 1);
        s.for_each_neighbour(0, |_| n += 1);
        assert_eq!(n, 0, "{}: a lone particle has no neighbours", s.kind());
        s.for_each_neighbour_of_point(Vec3::new(1.5, 2.0, 3.0), |nb| {
            assert_eq!(nb.index, 0);
            n += 1;
        });
        assert_eq!(n, 1);
        assert_eq!(&*s.cell_order(), &[0]);
    }
}

#[test]
fn point_queries_far_outside_the_particles_find_nothing() {
    let points = samples::dam_break_block(4, 0.5);
    for mut s in all() {
        s.build(&points, 1.0).unwrap();
        for p in [
            Vec3::splat(-100.0),
            Vec3::splat(1.0e6),
            Vec3::new(2.0, -50.0, 2.0),
        ] {
            let mut n = 0;
            s.for_each_neighbour_of_point(p, |_| n += 1);
            // The hashed grid examines aliased cells there, but the
            // distance test rejects every candidate.
            assert_eq!(n, 0, "{} at {p}", s.kind());
        }
    }
}

#[test]
fn queries_from_many_threads_agree() {
    let points = samples::dam_break_block(8, 0.5);
    let truth = naive_sets(&points, 1.0);
    for mut s in all() {
        s.build(&points, 1.0).unwrap();
        let s = &s;
        std::thread::scope(|scope| {
            let workers: Vec<_> = (0..4)
                .map(|t| {
                    let points = &points;
                    scope.spawn(move || {
                        (t..points.len())
                            .step_by(4)
                            .map(|i| (i, sorted_neighbours(s, points, i)))
                            .collect::<Vec<_>>()
                    })
                })
                .collect();
            for w in workers {
                for (i, got) in w.join().unwrap() {
                    assert_eq!(got, truth[i], "{}", s.kind());
                }
            }
        });
    }
}

#[test]
fn reordering_by_cell_order_keeps_neighbours_by_stable_id() {
    // Shuffle the lattice so the cell order is not the identity.
    let mut points = samples::dam_break_block(6, 0.5);
    let n = points.len();
    let mut state = 0x9E37_79B9u32;
    for i in (1..n).rev() {
        state = state.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
        points.swap(i, state as usize % (i + 1));
    }
    let ids: Vec<u32> = (0..n as u32).collect();
    let truth = naive_sets(&points, 1.0);
    for mut s in all() {
        s.build(&points, 1.0).unwrap();
        let order = s.cell_order().into_owned();
        let mut seen = order.clone();
        seen.sort_unstable();
        assert_eq!(seen, ids, "{}: cell order is a permutation", s.kind());

        let sorted = gather(&order, &points);
        let sorted_ids = gather(&order, &ids);
        s.build(&sorted, 1.0).unwrap();
        if s.kind() != StructureKind::BruteForce {
            // Sorted input sorts to itself: the counting sort is stable.
            assert_eq!(&*s.cell_order(), &ids[..], "{}", s.kind());
        }
        for k in 0..n {
            let id = sorted_ids[k] as usize;
            let mut by_id: Vec<usize> = sorted_neighbours(&s, &sorted, k)
                .into_iter()
                .map(|j| sorted_ids[j] as usize)
                .collect();
            by_id.sort_unstable();
            assert_eq!(by_id, truth[id], "{}: particle id {id}", s.kind());
        }
    }
}

#[test]
fn rebuilding_reuses_the_structure() {
    let a = samples::dam_break_block(6, 0.5);
    let b: Vec<Vec3> = samples::dam_break_block(5, 0.5)
        .into_iter()
        .map(|p| p + Vec3::splat(7.0))
        .collect();
    let truth = naive_sets(&b, 0.9);
    for mut s in all() {
        s.build(&a, 1.0).unwrap();
        let before = s.memory_bytes();
        s.build(&b, 0.9).unwrap();
        assert!(s.memory_bytes() > 0);
        let dropped = s.dropped().to_vec();
        for (i, t) in truth.iter().enumerate() {
            let expected: Vec<usize> = t
                .iter()
                .copied()
                .filter(|&j| !dropped.contains(&(j as u32)))
                .collect();
            assert_eq!(sorted_neighbours(&s, &b, i), expected, "{}", s.kind());
        }
        // The smaller second build fits in the first one's allocations.
        assert!(
            s.memory_bytes() <= before,
            "{}: {} > {before}",
            s.kind(),
            s.memory_bytes()
        );
    }
}

#[test]
fn structure_names_round_trip() {
    for kind in StructureKind::ALL {
        assert_eq!(kind.name().parse::<StructureKind>().unwrap(), kind);
    }
    let err = "octree".parse::<StructureKind>().unwrap_err();
    assert!(
        err.to_string()
            .contains("brute, uniform, hashed, buckets, sliced")
    );
}

#[test]
fn hashed_grid_counts_aliasing_and_memory_stays_fixed() {
    // Two blocks exactly 64 cells apart alias onto the same concrete cells.
    let block = samples::dam_break_block(4, 0.5);
    let mut points = block.clone();
    points.extend(block.iter().map(|&p| p + Vec3::new(64.0, 0.0, 0.0)));
    let mut grid = HashedGrid::default();
    grid.build(&block, 1.0).unwrap();
    let alone = grid.survey();
    assert_eq!(alone.aliased, 0);
    grid.build(&points, 1.0).unwrap();
    let together = grid.survey();
    assert_eq!(together.neighbours, 2 * alone.neighbours);
    assert_eq!(together.aliased, together.candidates - 2 * alone.candidates);
    assert!(together.aliased > 0);
    // The cell table does not grow with the domain.
    let far: Vec<Vec3> = block.iter().map(|&p| p * 1000.0).collect();
    let (mut near_grid, mut far_grid) = (HashedGrid::default(), HashedGrid::default());
    near_grid.build(&block, 1.0).unwrap();
    far_grid.build(&far, 1.0).unwrap();
    assert_eq!(near_grid.memory_bytes(), far_grid.memory_bytes());
}

#[test]
fn sliced_grid_memory_follows_the_fluid() {
    let block = samples::dam_break_block(6, 0.5);
    let mut spread = block.clone();
    spread.extend(block.iter().map(|&p| p + Vec3::new(500.0, 300.0, 500.0)));
    let mut sliced = SlicedGrid::default();
    sliced.build(&spread, 1.0).unwrap();
    let mut dense = UniformGrid::default();
    dense.build(&spread, 1.0).unwrap();
    // Twice the fluid: about twice the cells of one block, not the
    // 500 × 300 × 500 box between them.
    sliced.build(&block, 1.0).unwrap();
    let one = sliced.cells();
    sliced.build(&spread, 1.0).unwrap();
    // (Each block may straddle one more cell per axis than when alone.)
    assert!(sliced.cells() <= 3 * one, "{} vs {one}", sliced.cells());
    assert!(dense.cells() > 1000 * sliced.cells());
}

proptest::proptest! {
    /// The closest pair within a distance is the brute-force double loop's.
    #[test]
    fn the_closest_pair_is_the_double_loops(
        points in proptest::collection::vec((0.0f32..1.0, 0.0f32..1.0, 0.0f32..1.0), 0..60),
        within in 0.01f32..0.5,
    ) {
        let x: Vec<glam::Vec3> = points.iter().map(|&(a, b, c)| glam::Vec3::new(a, b, c)).collect();
        let mut brute: Option<(usize, usize, f32)> = None;
        for i in 0..x.len() {
            for j in i + 1..x.len() {
                let d = x[i].distance(x[j]);
                if d < within && brute.is_none_or(|(bi, bj, bd)| (d, i, j) < (bd, bi, bj)) {
                    brute = Some((i, j, d));
                }
            }
        }
        proptest::prop_assert_eq!(eddy_spatial::closest_pair(&x, within), brute);
    }
}
