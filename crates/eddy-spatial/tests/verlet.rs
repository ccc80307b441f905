//! Verlet lists hold exactly the brute-force neighbours while no particle
//! has moved more than they tolerate, whatever structure built them, and
//! say so when a particle has moved further.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use common::naive_sets;
use eddy_spatial::{
    AnyStructure, CLUSTER, FAST_PAIRS, FAST_SHARE, NeighbourSearch, Neighbours, Schedule,
    StructureKind, VerletLists,
};
use glam::Vec3;
use proptest::prelude::*;

fn vec3(range: std::ops::Range<f32>) -> impl Strategy<Value = Vec3> {
    (range.clone(), range.clone(), range).prop_map(|(x, y, z)| Vec3::new(x, y, z))
}

/// The structure and lists from every structure but Buckets (which drops
/// by design); the parallel fill is checked to be identical.
fn structures_and_lists(
    points: &[Vec3],
    h: f32,
    skin: f32,
) -> Vec<(StructureKind, AnyStructure, VerletLists)> {
    StructureKind::ALL
        .into_iter()
        .filter(|&k| k != StructureKind::Buckets)
        .map(|kind| {
            let mut s = AnyStructure::new(kind);
            s.build(points, h + skin).unwrap();
            let mut lists = VerletLists::default();
            lists.build(&s, points, h, skin);
            let mut par = VerletLists::default();
            par.build_with(&s, points, h, skin, Schedule::Parallel);
            for c in 0..lists.clusters() {
                assert_eq!(lists.cluster(c), par.cluster(c), "{kind}: parallel build");
            }
            (kind, s, lists)
        })
        .collect()
}

/// Lists from every structure but Buckets.
fn lists_from_each(points: &[Vec3], h: f32, skin: f32) -> Vec<(StructureKind, VerletLists)> {
    structures_and_lists(points, h, skin)
        .into_iter()
        .map(|(kind, _, lists)| (kind, lists))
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
                    // Scale each move to just under the tolerated distance.
                    // `p + step − p` is not exactly `step` in f32: where the
                    // skin is a few ulp of the coordinates, halve the step
                    // until the realised move is within the tolerance.
                    let mut step = m.clamp_length_max(1.0) * 0.999 * tolerated.max(0.0).sqrt();
                    while (*p + step - *p).length_squared() > tolerated && step != Vec3::ZERO {
                        step *= 0.5;
                    }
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

/// `lists.holds_for_pairs`, which the parallel test must answer alike.
fn holds(lists: &VerletLists, s: &AnyStructure, moved: &[Vec3], moved2: f32) -> bool {
    let serial = lists.holds_for_pairs(s, moved, moved2);
    assert_eq!(
        lists.holds_for_pairs_with(s, moved, moved2, Schedule::Parallel),
        serial
    );
    serial
}

/// The largest squared displacement from `a` to `b`.
fn moved2(a: &[Vec3], b: &[Vec3]) -> f32 {
    a.iter()
        .zip(b)
        .map(|(a, b)| (*a - *b).length_squared())
        .fold(0.0, f32::max)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// Where the pairwise test says the lists hold, after most particles
    /// moved within the tolerated displacement and some up to `far` skins
    /// (past one, the fast pairs are tested one by one), every query is the
    /// brute-force set of the moved positions.
    #[test]
    fn the_pairwise_test_is_exact(
        points in prop::collection::vec(vec3(0.0..1.0), 2..200),
        moves in prop::collection::vec(vec3(-1.0..1.0), 200),
        fast_every in 2usize..12,
        h in 0.1f32..0.4,
        skin_fraction in 0.05f32..0.5,
        far in prop_oneof![Just(1.0f32), 1.0f32..3.0],
    ) {
        let skin = skin_fraction * h;
        for (kind, s, lists) in structures_and_lists(&points, h, skin) {
            let slow = lists.tolerated_displacement2().sqrt();
            let moved: Vec<Vec3> = points
                .iter()
                .zip(&moves)
                .enumerate()
                .map(|(i, (p, m))| {
                    let reach = if i % fast_every == 0 { far * skin } else { 0.999 * slow };
                    *p + m.clamp_length_max(1.0) * reach
                })
                .collect();
            if holds(&lists, &s, &moved, moved2(&moved, &points)) {
                let truth = naive_sets(&moved, h);
                for (i, t) in truth.iter().enumerate() {
                    prop_assert_eq!(&query(&lists, &moved, i), t, "{} particle {}", kind, i);
                }
            }
        }
    }
}

#[test]
fn the_pairwise_test_outlasts_the_displacement_test_and_catches_new_pairs() {
    let (h, skin) = (0.1, 0.02);
    let x = eddy_spatial::samples::dam_break_block(5, h / 2.0);
    for (kind, s, lists) in structures_and_lists(&x, h, skin) {
        // One particle of a lattice moves 0.7 skin: past what `holds_for`
        // tolerates, but it meets no particle the lists lack.
        let mut moved = x.clone();
        moved[62].x += 0.7 * skin;
        assert!(!lists.holds_for(&moved), "{kind}");
        assert!(holds(&lists, &s, &moved, moved2(&moved, &x)), "{kind}");
        // Past the skin, and past twice the skin, it still holds while the
        // particle meets nothing unlisted (it moved along x in a lattice of
        // spacing h/2 = 2.5 skins, from a site to within 0.5 skin of the
        // next: the same particles within h of it).
        moved[62].x += 0.8 * skin;
        assert!(holds(&lists, &s, &moved, moved2(&moved, &x)), "{kind}");
        // Not finite: rebuild (and so report the position).
        assert!(!holds(&lists, &s, &moved, f32::NAN), "{kind}");
        assert!(!holds(&lists, &s, &moved, f32::INFINITY), "{kind}");
        moved[62].x = f32::INFINITY;
        assert!(!holds(&lists, &s, &moved, moved2(&moved, &x)), "{kind}");
    }
    // Two particles 2.5 skins beyond h, not listed; each moves 1.3 skins
    // towards the other: now within h, and neither is within h + skin of
    // where the other is now at the build (h + 1.2 skins), so no query
    // finds the pair: the test of fast pairs does. (With 30 particles far
    // away that stay put: two fast ones are fewer than one in FAST_SHARE.)
    let mut x: Vec<Vec3> = (0..32)
        .map(|k| Vec3::new(1.0, 0.0, 0.1 * k as f32))
        .collect();
    x[..2].copy_from_slice(&[Vec3::ZERO, Vec3::new(h + 2.5 * skin, 0.0, 0.0)]);
    for (kind, s, lists) in structures_and_lists(&x, h, skin) {
        assert!(!lists.cluster(0).contains(&1), "{kind}");
        let mut moved = x.clone();
        moved[..2].copy_from_slice(&[
            Vec3::new(1.3 * skin, 0.0, 0.0),
            Vec3::new(h + 1.2 * skin, 0.0, 0.0),
        ]);
        assert!(!holds(&lists, &s, &moved, moved2(&moved, &x)), "{kind}");
        // The same moves, both the same way: no new pair.
        moved[1].x = h + 3.8 * skin;
        assert!(holds(&lists, &s, &moved, moved2(&moved, &x)), "{kind}");
    }
    // FAST_PAIRS particles moved 1.1 skins together (no new pair): fine;
    // one more past the skin: rebuild (still fewer than one in FAST_SHARE).
    let x = eddy_spatial::samples::dam_break_block(13, h / 2.0);
    assert!(x.len() / FAST_SHARE > FAST_PAIRS + 1);
    for (kind, s, lists) in structures_and_lists(&x, h, skin) {
        let mut moved = x.clone();
        for p in &mut moved[..FAST_PAIRS] {
            p.x += 1.1 * skin;
        }
        assert!(
            holds(&lists, &s, &moved, moved2(&moved, &x)),
            "{kind}: {FAST_PAIRS} past the skin"
        );
        moved[FAST_PAIRS].x += 1.1 * skin;
        assert!(
            !holds(&lists, &s, &moved, moved2(&moved, &x)),
            "{kind}: one more"
        );
    }
    // Two particles 1.1 skin beyond h: not listed. One moves 0.95 skin
    // towards the other, the other 0.3 skin back: now within h.
    let x = vec![Vec3::ZERO, Vec3::new(h + 1.1 * skin, 0.0, 0.0)];
    for (kind, s, lists) in structures_and_lists(&x, h, skin) {
        assert!(lists.cluster(0).is_empty(), "{kind}");
        let moved = vec![
            Vec3::new(0.95 * skin, 0.0, 0.0),
            Vec3::new(h + 0.8 * skin, 0.0, 0.0),
        ];
        assert!(!holds(&lists, &s, &moved, moved2(&moved, &x)), "{kind}");
        // The same moves, sideways: no new pair.
        let sideways = vec![
            Vec3::new(0.0, 0.95 * skin, 0.0),
            Vec3::new(h + 1.1 * skin, -0.3 * skin, 0.0),
        ];
        assert!(
            holds(&lists, &s, &sideways, moved2(&sideways, &x)),
            "{kind}"
        );
    }
    // The same pair where the fast particle's cluster lists the other
    // (through a member near it) but the other's cluster does not list
    // the fast one: both directions are tested.
    let far = 0.2;
    let mut x = vec![Vec3::new(far, 0.0, 0.0); 2 * CLUSTER];
    x[0] = Vec3::ZERO;
    x[CLUSTER] = Vec3::new(h + 1.1 * skin, 0.0, 0.0);
    for (kind, s, lists) in structures_and_lists(&x, h, skin) {
        assert!(lists.cluster(0).contains(&(CLUSTER as u32)), "{kind}");
        assert!(!lists.cluster(1).contains(&0), "{kind}");
        let mut moved = x.clone();
        moved[0].x += 0.95 * skin;
        moved[CLUSTER].x -= 0.3 * skin;
        assert!(!holds(&lists, &s, &moved, moved2(&moved, &x)), "{kind}");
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
    assert_eq!(reference.clusters(), x.len().div_ceil(CLUSTER));
    for c in 0..reference.clusters() {
        // Everything within h + skin of a member, by a plain loop, ascending.
        let members = c * CLUSTER..((c + 1) * CLUSTER).min(x.len());
        let truth: Vec<u32> = (0..x.len())
            .filter(|&j| {
                members
                    .clone()
                    .any(|i| j != i && eddy_spatial::squared_distance(x[i] - x[j]) < within)
            })
            .map(|j| j as u32)
            .collect();
        assert_eq!(reference.cluster(c), truth);
        for (kind, lists) in &all[1..] {
            assert_eq!(lists.cluster(c), truth, "{kind}");
        }
    }
    assert!(reference.entries() > 26 * 64 / CLUSTER);
    assert!(reference.memory_bytes() >= 4 * reference.entries());
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]

    /// Each lane of a cluster pass sees exactly what a query for that
    /// member sees, bit for bit: the same neighbours in the same order,
    /// the same offsets and squared distances.
    #[test]
    fn cluster_lanes_match_the_member_queries(
        points in prop::collection::vec(vec3(0.0..1.0), 1..150),
        h in 0.1f32..0.5,
        skin_fraction in 0.0f32..0.5,
    ) {
        let skin = skin_fraction * h;
        let (_, lists) = lists_from_each(&points, h, skin).swap_remove(0);
        let q = lists.query(&points);
        for c in 0..lists.clusters() {
            let mut lanes: Vec<Vec<(usize, [u32; 4])>> = vec![Vec::new(); CLUSTER];
            q.for_each_candidate_lanes(c, |j, r, r2, inside| {
                let inside = inside.to_array();
                let (rx, ry, rz, r2) = (r[0].to_array(), r[1].to_array(), r[2].to_array(), r2.to_array());
                for k in 0..CLUSTER {
                    if inside[k].to_bits() != 0 {
                        lanes[k].push((j, [rx[k], ry[k], rz[k], r2[k]].map(f32::to_bits)));
                    }
                }
            });
            for (k, lane) in lanes.iter().enumerate() {
                let i = c * CLUSTER + k;
                if i >= points.len() {
                    break;
                }
                let mut member = Vec::new();
                q.for_each_neighbour(i, |n| {
                    member.push((n.index, [n.r.x, n.r.y, n.r.z, n.r2].map(f32::to_bits)));
                });
                prop_assert_eq!(lane, &member, "cluster {} lane {}", c, k);
            }
        }
    }
}
