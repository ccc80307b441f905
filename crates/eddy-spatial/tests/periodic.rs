//! Every structure in a periodic box finds exactly the neighbours of the
//! brute-force minimum-image double loop (Buckets: minus its drops), with
//! the minimum-image offsets; Verlet lists built from them hold across the
//! faces.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use eddy_spatial::{
    AnyStructure, NeighbourSearch, Neighbours, Periodic, PeriodicBox, SpatialError, StructureKind,
    VerletLists, squared_distance,
};
use glam::Vec3;
use proptest::prelude::*;

/// The minimum image, written out independently of `PeriodicBox`: the
/// nearest of the 27 images.
fn nearest_image(domain: &PeriodicBox, xi: Vec3, xj: Vec3) -> Vec3 {
    let l = domain.size();
    let axes = domain.axes();
    let mut best = xi - xj;
    for sx in -1..=1 {
        for sy in -1..=1 {
            for sz in -1..=1 {
                let s = [sx, sy, sz];
                if (0..3).any(|a| s[a] != 0 && !axes[a]) {
                    continue;
                }
                let shift = Vec3::new(sx as f32 * l.x, sy as f32 * l.y, sz as f32 * l.z);
                let r = xi - xj + shift;
                if r.length_squared() < best.length_squared() {
                    best = r;
                }
            }
        }
    }
    best
}

/// The truth: for each particle, its neighbours within `h` by the nearest
/// image, ascending.
fn truth(domain: &PeriodicBox, x: &[Vec3], h: f32) -> Vec<Vec<usize>> {
    (0..x.len())
        .map(|i| {
            (0..x.len())
                .filter(|&j| j != i && nearest_image(domain, x[i], x[j]).length_squared() < h * h)
                .collect()
        })
        .collect()
}

fn boxes() -> impl Strategy<Value = (PeriodicBox, f32)> {
    (
        (0.3f32..1.0, 0.3f32..1.0, 0.3f32..1.0),
        (1u8..8),
        (-5.0f32..5.0),
        (0.03f32..0.14),
    )
        .prop_map(|((lx, ly, lz), axes, origin, h)| {
            let min = Vec3::splat(origin);
            let axes = [axes & 1 != 0, axes & 2 != 0, axes & 4 != 0];
            (
                PeriodicBox::new(min, min + Vec3::new(lx, ly, lz), axes).unwrap(),
                h,
            )
        })
}

/// Positions in the box (unit coordinates scaled), some exactly on the
/// lower faces, some a box length outside (wrapped by the structure).
fn positions(domain: &PeriodicBox, unit: &[(f32, f32, f32, u8)]) -> Vec<Vec3> {
    unit.iter()
        .map(|&(u, v, w, kind)| {
            let mut p = domain.min() + Vec3::new(u, v, w) * domain.size();
            match kind % 8 {
                0 => p.x = domain.min().x,
                1 => p.y = domain.min().y + domain.size().y * (1.0 - 1e-7),
                _ => {}
            }
            p
        })
        .collect()
}

fn unit_points() -> impl Strategy<Value = Vec<(f32, f32, f32, u8)>> {
    prop::collection::vec((0.0f32..1.0, 0.0f32..1.0, 0.0f32..1.0, any::<u8>()), 1..120)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn every_structure_finds_the_minimum_image_neighbours(
        (domain, h) in boxes(),
        unit in unit_points(),
    ) {
        let raw = positions(&domain, &unit);
        let x: Vec<Vec3> = raw.iter().map(|&p| domain.wrap(p)).collect();
        for p in &x {
            for a in 0..3 {
                if domain.axes()[a] {
                    prop_assert!(p[a] >= domain.min()[a] && p[a] < domain.max()[a], "{p} wrapped");
                }
            }
        }
        if domain.check_reach(h * 1.001).is_err() {
            // Too small a box: refused, with the reason.
            let mut s = Periodic::new(AnyStructure::new(StructureKind::BruteForce), Some(domain));
            let refused = matches!(s.build(&raw, h), Err(SpatialError::InvalidPeriodicBox { .. }));
            prop_assert!(refused);
            return Ok(());
        }
        let expected = truth(&domain, &x, h);
        for kind in StructureKind::ALL {
            let mut s = Periodic::new(AnyStructure::new(kind), Some(domain));
            s.build(&raw, h).unwrap();
            prop_assert_eq!(s.periodic(), Some(&domain));
            let dropped: Vec<usize> = s.dropped().iter().map(|&d| d as usize).collect();
            for i in 0..x.len() {
                let mut got = Vec::new();
                NeighbourSearch::for_each_neighbour(&s, i, |n| {
                    assert_eq!(n.r, domain.minimum_image(x[i] - x[n.index]));
                    assert!((n.r - nearest_image(&domain, x[i], x[n.index])).length() < 1e-5);
                    assert_eq!(n.r2, squared_distance(n.r));
                    got.push(n.index);
                });
                got.sort_unstable();
                let want: Vec<usize> =
                    expected[i].iter().copied().filter(|j| !dropped.contains(j)).collect();
                prop_assert_eq!(&got, &want, "{}: neighbours of {} at {}", kind, i, x[i]);
                prop_assert_eq!(s.neighbour_stats(i).neighbours as usize >= want.len(), true);
                // A point query at the particle finds it too.
                let mut at = Vec::new();
                s.for_each_neighbour_of_point(raw[i], |n| at.push(n.index));
                at.sort_unstable();
                let mut with_self = want.clone();
                if !dropped.contains(&i) {
                    with_self.push(i);
                }
                with_self.sort_unstable();
                prop_assert_eq!(at, with_self, "{}: point query at {}", kind, i);
            }
            // Unions of consecutive runs.
            for first in 0..x.len() {
                let members: Vec<usize> = (first..(first + 4).min(x.len())).collect();
                let mut want: Vec<u32> = members
                    .iter()
                    .flat_map(|&m| expected[m].iter().map(|&j| j as u32))
                    .filter(|&j| !dropped.contains(&(j as usize)))
                    .collect();
                want.sort_unstable();
                want.dedup();
                let mut got = Vec::new();
                s.neighbours_of_any(&members, &mut got);
                prop_assert_eq!(got, want, "{}: union of {:?}", kind, members);
            }
        }
    }

    #[test]
    fn verlet_lists_hold_across_the_faces(
        (domain, h) in boxes(),
        unit in unit_points(),
        moves in prop::collection::vec((-1.0f32..1.0, -1.0f32..1.0, -1.0f32..1.0), 120),
    ) {
        let skin = 0.2 * h;
        if domain.check_reach((h + skin) * 1.001).is_err() {
            return Ok(());
        }
        let x0: Vec<Vec3> = positions(&domain, &unit).iter().map(|&p| domain.wrap(p)).collect();
        for kind in StructureKind::ALL.into_iter().filter(|&k| k != StructureKind::Buckets) {
            let mut s = Periodic::new(AnyStructure::new(kind), Some(domain));
            s.build(&x0, h + skin).unwrap();
            let mut lists = VerletLists::default();
            lists.build(&s, &x0, h, skin);
            prop_assert_eq!(lists.periodic(), Some(&domain));
            // Moves of up to 0.4 skin, wrapped: many cross a face.
            let x: Vec<Vec3> = x0
                .iter()
                .zip(&moves)
                .map(|(&p, &(a, b, c))| domain.wrap(p + Vec3::new(a, b, c) * (0.4 * skin / 3f32.sqrt())))
                .collect();
            prop_assert!(lists.holds_for(&x), "{}: lists hold after small moves", kind);
            let expected = truth(&domain, &x, h);
            let query = lists.query(&x);
            for (i, want) in expected.iter().enumerate() {
                let mut got = Vec::new();
                query.for_each_neighbour(i, |n| {
                    assert_eq!(n.r, domain.minimum_image(x[i] - x[n.index]));
                    got.push(n.index);
                });
                prop_assert_eq!(&got, want, "{}: listed neighbours of {}", kind, i);
            }
            // Lanes agree with the scalar query.
            for c in 0..lists.clusters() {
                query.for_each_candidate_lanes(c, |j, r, r2, inside| {
                    let mask = inside.to_bitmask();
                    for (l, i) in query.slots(c).into_iter().enumerate() {
                        if i != c * eddy_spatial::CLUSTER + l { continue; }
                        let scalar = domain.minimum_image(x[i] - x[j]);
                        assert_eq!([r[0].to_array()[l], r[1].to_array()[l], r[2].to_array()[l]], scalar.to_array());
                        assert_eq!(mask >> l & 1 == 1, i != j && squared_distance(scalar) < h * h);
                        assert_eq!(r2.to_array()[l], squared_distance(scalar));
                    }
                });
            }
        }
    }
}

#[test]
fn wrap_keeps_inside_points_and_folds_outside_ones() {
    let b = PeriodicBox::new(Vec3::ZERO, Vec3::new(1.0, 2.0, 3.0), [true, false, true]).unwrap();
    let inside = Vec3::new(0.25, 7.0, 2.999);
    assert_eq!(b.wrap(inside), inside);
    let w = b.wrap(Vec3::new(-0.25, -1.0, 3.5));
    assert!((w - Vec3::new(0.75, -1.0, 0.5)).length() < 1e-6, "{w}");
    assert!(b.wrap(Vec3::new(1.0, 0.0, 0.0)).x == 0.0);
    assert!(b.wrap(Vec3::new(-1e-9, 0.0, 0.0)).x < 1.0);
    assert_eq!(
        b.minimum_image(Vec3::new(0.9, 1.5, -2.0)),
        Vec3::new(0.9 - 1.0, 1.5, -2.0 + 3.0)
    );
}

#[test]
fn bad_boxes_are_refused_with_reasons() {
    let none = PeriodicBox::new(Vec3::ZERO, Vec3::ONE, [false; 3]).unwrap_err();
    assert!(none.to_string().contains("no axis"), "{none}");
    let flat = PeriodicBox::new(Vec3::ZERO, Vec3::new(0.0, 1.0, 1.0), [true, false, false]);
    assert!(flat.unwrap_err().to_string().contains("along x"));
    let small = PeriodicBox::new(Vec3::ZERO, Vec3::splat(0.1), [false, true, false]).unwrap();
    let mut s = Periodic::new(AnyStructure::new(StructureKind::Uniform), Some(small));
    let e = s.build(&[Vec3::splat(0.05)], 0.06).unwrap_err();
    assert!(e.to_string().contains("along periodic y"), "{e}");
}

#[test]
fn without_a_box_the_wrapper_is_the_structure() {
    let x = eddy_spatial::samples::dam_break_block(6, 0.02);
    for kind in StructureKind::ALL {
        let mut plain = AnyStructure::new(kind);
        plain.build(&x, 0.04).unwrap();
        let mut wrapped = Periodic::new(AnyStructure::new(kind), None);
        wrapped.build(&x, 0.04).unwrap();
        for i in 0..x.len() {
            let (mut a, mut b) = (Vec::new(), Vec::new());
            NeighbourSearch::for_each_neighbour(&plain, i, |n| a.push((n.index, n.r2.to_bits())));
            NeighbourSearch::for_each_neighbour(&wrapped, i, |n| b.push((n.index, n.r2.to_bits())));
            assert_eq!(a, b, "{kind}");
        }
        assert_eq!(wrapped.periodic(), None);
    }
}
