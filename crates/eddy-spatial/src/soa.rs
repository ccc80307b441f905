//! Positions as three padded coordinate arrays, and the scan that tests a
//! contiguous run of them against a query point `LANES` at a time.
//!
//! The distance test is written as a fixed-width loop over plain arrays
//! that the compiler turns into SIMD compares and a bit mask, so the
//! unpredictable "is it a neighbour?" branch is taken once per neighbour
//! rather than once per candidate: the difference between about 3 ns and
//! well under 1 ns per candidate.

use glam::Vec3;

use crate::Schedule;
use wide::f32x8;

/// Candidates tested per step.
pub(crate) const LANES: usize = 8;

/// A coordinate far enough away that padding is never a neighbour:
/// `(q − PAD)²` is `+∞` for any finite `q`.
const PAD: f32 = f32::INFINITY;

/// Structure-of-arrays positions, padded with `LANES` unreachable entries
/// so that a scan may read a whole step past the end of any run.
#[derive(Debug, Clone, Default)]
pub(crate) struct Points {
    x: Vec<f32>,
    y: Vec<f32>,
    z: Vec<f32>,
}

impl Points {
    pub fn clear(&mut self) {
        self.x.clear();
        self.y.clear();
        self.z.clear();
    }

    /// Fills with `positions[order[k]]` for each `k` (or `positions` as is
    /// when `order` is `None`), in one pass.
    pub fn fill(&mut self, positions: &[Vec3], order: Option<&[u32]>, schedule: Schedule) {
        let n = order.map_or(positions.len(), <[u32]>::len);
        let at = |k: usize| match order {
            Some(order) => positions[order[k] as usize],
            None => positions[k],
        };
        for v in [&mut self.x, &mut self.y, &mut self.z] {
            v.clear();
            v.resize(n + LANES, PAD);
        }
        let (x, y, z) = (&mut self.x[..n], &mut self.y[..n], &mut self.z[..n]);
        #[cfg(feature = "rayon")]
        if schedule.is_parallel() {
            use rayon::prelude::*;
            x.par_iter_mut()
                .zip(y.par_iter_mut())
                .zip(z.par_iter_mut())
                .enumerate()
                .for_each(|(k, ((x, y), z))| {
                    let p = at(k);
                    (*x, *y, *z) = (p.x, p.y, p.z);
                });
            return;
        }
        let _ = schedule;
        for (k, ((x, y), z)) in x.iter_mut().zip(y.iter_mut()).zip(z.iter_mut()).enumerate() {
            let p = at(k);
            (*x, *y, *z) = (p.x, p.y, p.z);
        }
    }

    /// Number of real (unpadded) points.
    pub fn len(&self) -> usize {
        self.x.len().saturating_sub(LANES)
    }

    #[inline(always)]
    pub fn get(&self, k: usize) -> Vec3 {
        Vec3::new(self.x[k], self.y[k], self.z[k])
    }

    pub fn memory_bytes(&self) -> usize {
        4 * (self.x.capacity() + self.y.capacity() + self.z.capacity())
    }

    /// Calls `hit(k, r, r2)` for every `k` in `start..end`, `k ≠ skip`, with
    /// `r = q − p_k` and `r2 = |r|² < h2`, in ascending `k`. Returns the
    /// number of candidates tested (`skip` excluded).
    #[inline(always)]
    pub fn scan(
        &self,
        q: Vec3,
        h2: f32,
        start: usize,
        end: usize,
        skip: usize,
        mut hit: impl FnMut(usize, Vec3, f32),
    ) -> u64 {
        let mut base = start;
        let mut tested = (end - start) as u64;
        if skip.wrapping_sub(start) < end - start {
            tested -= 1;
        }
        let (qx, qy, qz) = (f32x8::splat(q.x), f32x8::splat(q.y), f32x8::splat(q.z));
        let h2v = f32x8::splat(h2);
        while base < end {
            let xs: &[f32; LANES] = lane(&self.x, base);
            let ys: &[f32; LANES] = lane(&self.y, base);
            let zs: &[f32; LANES] = lane(&self.z, base);
            let dx = qx - f32x8::from(*xs);
            let dy = qy - f32x8::from(*ys);
            let dz = qz - f32x8::from(*zs);
            // Same operation order as `squared_distance`: bit-identical r².
            let r2v = dx * dx + dy * dy + dz * dz;
            let mut mask = r2v.simd_lt(h2v).to_bitmask();
            let r2s = r2v.to_array();
            let len = end - base;
            if len < LANES {
                mask &= (1u32 << len) - 1;
            }
            let own = skip.wrapping_sub(base);
            if own < LANES {
                mask &= !(1u32 << own);
            }
            while mask != 0 {
                let c = mask.trailing_zeros() as usize;
                mask &= mask - 1;
                let r = Vec3::new(q.x - xs[c], q.y - ys[c], q.z - zs[c]);
                hit(base + c, r, r2s[c]);
            }
            base += LANES;
        }
        tested
    }
}

/// Query points [`Points::scan_any`] tests each candidate against.
pub(crate) const ANY_LANES: usize = crate::verlet::CLUSTER;

impl Points {
    /// Appends to `out`, ascending, every `k` in `start..end` that is
    /// within `h2` of at least one of `qs` other than the query at slot
    /// `skips[m]` itself: each distance computed as in [`scan`](Self::scan).
    #[inline(always)]
    pub fn scan_any(
        &self,
        qs: &[Vec3; ANY_LANES],
        h2: f32,
        start: usize,
        end: usize,
        skips: &[usize; ANY_LANES],
        out: &mut Vec<u32>,
    ) {
        let q = qs.map(|q| [q.x, q.y, q.z].map(f32x8::splat));
        let h2v = f32x8::splat(h2);
        // Only the steps holding a query's own slot need the per-query
        // exclusion; the others test the nearest query alone.
        let (lo, hi) = skips
            .iter()
            .fold((usize::MAX, 0), |(lo, hi), &k| (lo.min(k), hi.max(k)));
        let mut n = out.len();
        // Room for a whole step past `end`; trimmed below.
        out.resize(n + (end - start) + LANES, 0);
        let mut base = start;
        while base < end {
            let xs = f32x8::from(*lane(&self.x, base));
            let ys = f32x8::from(*lane(&self.y, base));
            let zs = f32x8::from(*lane(&self.z, base));
            let r2 = |[qx, qy, qz]: &[f32x8; 3]| {
                let (dx, dy, dz) = (*qx - xs, *qy - ys, *qz - zs);
                dx * dx + dy * dy + dz * dz
            };
            let mut mask = if base + LANES <= lo || base > hi {
                // Within reach of one query iff the nearest is (the
                // positions are finite: no NaN distance, so `fast_min`),
                // reduced as a tree so the minima do not wait on each other.
                let mut d = q.map(|q| r2(&q));
                let mut width = ANY_LANES;
                while width > 1 {
                    width /= 2;
                    for k in 0..width {
                        d[k] = d[k].fast_min(d[k + width]);
                    }
                }
                let nearest = d[0];
                nearest.simd_lt(h2v).to_bitmask()
            } else {
                let mut mask = 0u32;
                for (m, q) in q.iter().enumerate() {
                    let mut hit = r2(q).simd_lt(h2v).to_bitmask();
                    let own = skips[m].wrapping_sub(base);
                    if own < LANES {
                        hit &= !(1u32 << own);
                    }
                    mask |= hit;
                }
                mask
            };
            let len = end - base;
            if len < LANES {
                mask &= (1u32 << len) - 1;
            }
            // Branch-free: whether a candidate is kept is unpredictable.
            // `out` has room for a whole step past `end`, so the chunk is
            // always there, and `k & (LANES - 1)` is `k` (at most LANES - 1
            // are kept before the last write): no bounds test per write.
            let Some(step) = out[n..].first_chunk_mut::<LANES>() else {
                break;
            };
            let mut k = 0;
            for c in 0..LANES {
                step[k & (LANES - 1)] = (base + c) as u32;
                k += ((mask >> c) & 1) as usize;
            }
            n += k;
            base += LANES;
        }
        out.truncate(n);
    }
}

/// `LANES` consecutive values from `k`; in bounds thanks to the padding.
#[inline(always)]
fn lane(v: &[f32], k: usize) -> &[f32; LANES] {
    match v[k..k + LANES].try_into() {
        Ok(lane) => lane,
        // Unreachable: the slice has exactly LANES elements.
        Err(_) => &[PAD; LANES],
    }
}
