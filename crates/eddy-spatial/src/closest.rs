//! The closest pair of points, where it is closer than a given distance:
//! for refusing particles that sit on top of each other, and for
//! measuring clumping.

use std::collections::HashMap;

use glam::Vec3;

/// The closest pair `(i, j, distance)` with `i < j` among the pairs of
/// `positions` closer than `within`, or `None` if none is (or `within`
/// is not a positive finite distance). Expected linear time: points are
/// hashed into cells of side `within`, and only neighbouring cells are
/// compared. Non-finite points are skipped.
///
/// ```
/// use glam::Vec3;
/// let x = [Vec3::ZERO, Vec3::X, Vec3::new(0.0, 0.001, 0.0)];
/// let (i, j, d) = eddy_spatial::closest_pair(&x, 0.1).unwrap();
/// assert_eq!((i, j), (0, 2));
/// assert!((d - 0.001).abs() < 1e-6);
/// assert!(eddy_spatial::closest_pair(&x[..2], 0.5).is_none());
/// ```
pub fn closest_pair(positions: &[Vec3], within: f32) -> Option<(usize, usize, f32)> {
    if !(within.is_finite() && within > 0.0) {
        return None;
    }
    let key = |p: Vec3| {
        let c = (p.as_dvec3() / f64::from(within)).floor();
        (c.x as i64, c.y as i64, c.z as i64)
    };
    let mut cells: HashMap<(i64, i64, i64), Vec<usize>> = HashMap::new();
    for (i, &p) in positions.iter().enumerate() {
        if p.is_finite() {
            cells.entry(key(p)).or_default().push(i);
        }
    }
    let mut best: Option<(usize, usize, f32)> = None;
    for (i, &p) in positions.iter().enumerate() {
        if !p.is_finite() {
            continue;
        }
        let (x, y, z) = key(p);
        for dz in -1..=1 {
            for dy in -1..=1 {
                for dx in -1..=1 {
                    for &j in cells.get(&(x + dx, y + dy, z + dz)).into_iter().flatten() {
                        let d = p.distance(positions[j]);
                        let closer = best.is_none_or(|(bi, bj, bd)| (d, i, j) < (bd, bi, bj));
                        if j > i && d < within && closer {
                            best = Some((i, j, d));
                        }
                    }
                }
            }
        }
    }
    best
}
