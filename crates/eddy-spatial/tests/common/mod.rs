//! Shared helpers: the naive truth and the structures under test.

#![allow(dead_code)]

use eddy_spatial::{AnyStructure, NeighbourSearch, StructureKind, squared_distance};
use glam::Vec3;

/// Every structure, built serially on `points`.
pub fn build_all(points: &[Vec3], h: f32) -> Vec<(StructureKind, Result<AnyStructure, String>)> {
    StructureKind::ALL
        .into_iter()
        .map(|kind| {
            let mut s = AnyStructure::new(kind);
            let r = s.build(points, h).map(|_| s).map_err(|e| e.to_string());
            (kind, r)
        })
        .collect()
}

/// The neighbours of every particle by a plain double loop: the truth,
/// written without any structure.
pub fn naive_sets(points: &[Vec3], h: f32) -> Vec<Vec<usize>> {
    let h2 = h * h;
    points
        .iter()
        .enumerate()
        .map(|(i, &p)| {
            points
                .iter()
                .enumerate()
                .filter(|&(j, &q)| j != i && squared_distance(p - q) < h2)
                .map(|(j, _)| j)
                .collect()
        })
        .collect()
}

/// The particles within `h` of a point, by a plain loop.
pub fn naive_point(points: &[Vec3], p: Vec3, h: f32) -> Vec<usize> {
    let h2 = h * h;
    (0..points.len())
        .filter(|&j| squared_distance(p - points[j]) < h2)
        .collect()
}

/// A structure's neighbours of particle `i`, sorted, after checking that
/// each reported offset and squared distance are exactly those of the pair.
pub fn sorted_neighbours(s: &impl NeighbourSearch, points: &[Vec3], i: usize) -> Vec<usize> {
    let mut out = Vec::new();
    s.for_each_neighbour(i, |n| {
        let r = points[i] - points[n.index];
        assert_eq!(n.r, r, "offset of {i}–{}", n.index);
        assert_eq!(n.r2, squared_distance(r));
        out.push(n.index);
    });
    out.sort_unstable();
    let len = out.len();
    out.dedup();
    assert_eq!(
        len,
        out.len(),
        "{:?} visited a neighbour of {i} twice",
        s.kind()
    );
    out
}

/// Checks one built structure against the naive truth: every particle's
/// neighbour set, point queries, counted queries and (buckets) drops.
pub fn check_structure(s: &AnyStructure, points: &[Vec3], h: f32, truth: &[Vec<usize>]) {
    let kind = s.kind();
    assert_eq!(s.len(), points.len());
    let dropped: std::collections::BTreeSet<usize> =
        s.dropped().iter().map(|&d| d as usize).collect();
    if kind != StructureKind::Buckets {
        assert!(dropped.is_empty(), "{kind} dropped particles");
    }
    let mut expected_pairs = 0u64;
    for (i, t) in truth.iter().enumerate() {
        let expected: Vec<usize> = t.iter().copied().filter(|j| !dropped.contains(j)).collect();
        let got = sorted_neighbours(s, points, i);
        assert_eq!(
            got, expected,
            "{kind}: neighbours of particle {i} at {}",
            points[i]
        );
        let stats = s.neighbour_stats(i);
        assert_eq!(
            stats.neighbours,
            expected.len() as u64,
            "{kind}: counted neighbours of {i}"
        );
        assert!(stats.candidates >= stats.neighbours);
        if kind != StructureKind::Hashed {
            assert_eq!(stats.aliased, 0, "{kind} cannot alias");
        }
        expected_pairs += expected.len() as u64;
    }
    check_unions(s, points.len(), |i| {
        truth[i].iter().copied().filter(|j| !dropped.contains(j))
    });
    let survey = s.survey();
    assert_eq!(survey.neighbours, expected_pairs);
    assert_eq!(survey.queries, points.len() as u64);
    // Point queries at each particle and half-way to its successor.
    for i in 0..points.len().min(40) {
        let p = if i + 1 < points.len() {
            (points[i] + points[i + 1]) * 0.5
        } else {
            points[i]
        };
        let mut got = Vec::new();
        s.for_each_neighbour_of_point(p, |n| got.push(n.index));
        got.sort_unstable();
        let expected: Vec<usize> = naive_point(points, p, h)
            .into_iter()
            .filter(|j| !dropped.contains(j))
            .collect();
        assert_eq!(got, expected, "{kind}: neighbours of point {p}");
    }
}

/// Checks [`NeighbourSearch::neighbours_of_any`] against the union of the
/// members' neighbour sets (`truth(i)`), for runs of 1 to 6 consecutive
/// particles starting everywhere, and for members scattered over the set.
pub fn check_unions<I: Iterator<Item = usize>>(
    s: &impl NeighbourSearch,
    n: usize,
    truth: impl Fn(usize) -> I,
) {
    let mut groups: Vec<Vec<usize>> = (1..=6)
        .flat_map(|len| (0..n).map(move |first| (first..(first + len).min(n)).collect()))
        .collect();
    groups.push((0..n).step_by(n / 3 + 1).collect());
    let mut got = Vec::new();
    for members in groups {
        let mut expected: Vec<u32> = members
            .iter()
            .flat_map(|&i| truth(i))
            .map(|j| j as u32)
            .collect();
        expected.sort_unstable();
        expected.dedup();
        s.neighbours_of_any(&members, &mut got);
        assert_eq!(
            got,
            expected,
            "{:?}: neighbours of any of {members:?}",
            s.kind()
        );
    }
}
