//! Verlet lists hold exactly the brute-force neighbours while no particle
//! has moved more than they tolerate, whatever structure built them, and
//! say so when a particle has moved further.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use common::naive_sets;
use eddy_spatial::{AnyStructure, NeighbourSearch, Neighbours, StructureKind, VerletLists};
use glam::Vec3;
use proptest::prelude::*;

fn vec3(range: std::ops::Range<f32>) -> impl Strategy<Value = Vec3> {
    (range.clone(), range.clone(), range).prop_map(|(x, y, z)| Vec3::new(x, y, z))
}

/// Lists from every structure but Buckets (which drops by design).
fn lists_from_each(points: &[Vec3], h: f32, skin: f32) -> Vec<(StructureKind, VerletLists)> {
    StructureKind::ALL
        .into_iter()
        .filter(|&k| k != StructureKind::Buckets)
        .map(|kind| {
            let mut s = AnyStructure::new(kind);
            s.build(points, h + skin).unwrap();
            let mut lists = VerletLists::default();
            lists.build(&s, points, h, skin);
            let mut par = VerletLists::default();
            par.par_build(&s, points, h, skin);
            for i in 0..points.len() {
                assert_eq!(
                    lists.candidates(i),
                    par.candidates(i),
                    "{kind}: parallel build"
                );
            }
            (kind, lists)
        })
        .collect()
}

fn query(lists: &VerletLists, x: &[Vec3], i: usize) -> Vec<usize> {
    let mut out = Vec::new();
    lists.query(x).for_each_neighbour(i, |n| {
        assert_eq!(n.r, x[i] - x[n.index]);
        assert_eq!(n.r2, eddy_spatial::squared_distance(n.r));
        out.push(n.index);
    });
    out
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]

    /// After moves within the tolerated displacement every query is the
    /// brute-force set of the moved positions, ascending.
    #[test]
    fn lists_hold_after_small_moves(
        points in prop::collection::vec(vec3(0.0..2.0), 1..250),
        moves in prop::collection::vec(vec3(-1.0..1.0), 250),
        h in 0.1f32..0.8,
        skin_fraction in 0.0f32..0.5,
    ) {
        let skin = skin_fraction * h;
        for (kind, lists) in lists_from_each(&points, h, skin) {
            let tolerated = lists.tolerated_displacement2();
            let moved: Vec<Vec3> = points
                .iter()
                .zip(&moves)
                .map(|(p, m)| {
                    // Scale each move to just under the tolerated distance
                    // (`p + step − p` is not exactly `step` in f32).
                    let step = m.clamp_length_max(1.0) * 0.999 * tolerated.max(0.0).sqrt();
                    *p + step
                })
                .collect();
            prop_assert!(lists.holds_for(&moved) || tolerated < 0.0, "{kind}");
            if tolerated < 0.0 {
                continue;
            }
            let truth = naive_sets(&moved, h);
            for (i, t) in truth.iter().enumerate() {
                prop_assert_eq!(&query(&lists, &moved, i), t, "{} particle {}", kind, i);
            }
        }
    }
}

#[test]
fn a_long_move_invalidates_the_lists() {
    let (h, skin) = (0.1, 0.02);
    let mut x = eddy_spatial::samples::dam_break_block(5, h / 2.0);
    for (kind, lists) in lists_from_each(&x, h, skin) {
        assert!(lists.holds_for(&x), "{kind}");
        let mut moved = x.clone();
        moved[7].y += 0.51 * skin;
        assert!(!lists.holds_for(&moved), "{kind}");
        moved.pop();
        assert!(!lists.holds_for(&moved), "{kind}: fewer particles");
    }
    // With no skin the lists are exact for the build's positions only.
    for (kind, lists) in lists_from_each(&x, h, 0.0) {
        assert!(lists.tolerated_displacement2() < 0.0, "{kind}");
        x[0].x += 1e-3;
        assert!(!lists.holds_for(&x), "{kind}");
    }
}

#[test]
fn lists_are_the_same_from_every_structure() {
    let (h, skin) = (0.04, 0.004);
    let x = eddy_spatial::samples::dam_break_block(8, h / 2.0);
    let all = lists_from_each(&x, h, skin);
    let (_, reference) = &all[0];
    let within = (h + skin) * (h + skin);
    for i in 0..x.len() {
        // Everything within h + skin of i, by a plain loop, ascending.
        let truth: Vec<u32> = (0..x.len())
            .filter(|&j| j != i && eddy_spatial::squared_distance(x[i] - x[j]) < within)
            .map(|j| j as u32)
            .collect();
        assert_eq!(reference.candidates(i), truth);
        for (kind, lists) in &all[1..] {
            assert_eq!(lists.candidates(i), truth, "{kind}");
        }
    }
    assert!(reference.entries() > 26 * 64);
    assert!(reference.memory_bytes() >= 4 * reference.entries());
}

/// Relabelling for a reordering gives exactly the lists a build on the
/// reordered positions gives; a non-permutation is an error that changes
/// nothing.
#[test]
fn permuted_lists_equal_lists_built_in_the_new_order() {
    let (h, skin) = (0.04, 0.004);
    let x = eddy_spatial::samples::dam_break_block(9, h / 2.0);
    let n = x.len();
    // A scrambled order: k ↦ (k · 7919) mod n is a permutation for n = 1458
    // (7919 is prime and does not divide it).
    let order: Vec<u32> = (0..n).map(|k| ((k * 7919) % n) as u32).collect();
    let permuted: Vec<Vec3> = order.iter().map(|&o| x[o as usize]).collect();
    for (kind, mut lists) in lists_from_each(&x, h, skin) {
        let mut par = lists.clone();
        lists.permute(&order).unwrap();
        par.par_permute(&order).unwrap();
        let (_, fresh) = lists_from_each(&permuted, h, skin).swap_remove(0);
        assert_eq!(lists.reference(), permuted.as_slice(), "{kind}");
        for k in 0..n {
            assert_eq!(lists.candidates(k), fresh.candidates(k), "{kind}: slot {k}");
            assert_eq!(
                par.candidates(k),
                fresh.candidates(k),
                "{kind}: parallel, slot {k}"
            );
        }
        assert!(lists.holds_for(&permuted));
        assert!(lists.memory_bytes() >= 4 * lists.entries());
    }
    let (_, mut lists) = lists_from_each(&x, h, skin).swap_remove(0);
    let before = lists.clone();
    let mut twice = order.clone();
    twice[1] = twice[0];
    for bad in [&order[1..], &twice[..]] {
        let err = lists.permute(bad).unwrap_err();
        assert!(err.to_string().contains("not a permutation"), "{err}");
        for k in 0..n {
            assert_eq!(lists.candidates(k), before.candidates(k));
        }
    }
    let mut out_of_range = order.clone();
    out_of_range[3] = n as u32;
    assert!(lists.permute(&out_of_range).is_err());
}
