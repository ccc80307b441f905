//! The stable counting sort that the uniform, hashed and sliced grids share:
//! histogram of cell keys, exclusive prefix sum, scatter.
//!
//! A stable sort by key has exactly one result, so the serial and the
//! parallel variants produce identical arrays whatever the thread count:
//! what the rayon backend's bitwise reproducibility rests on.

use crate::Schedule;

/// Sorts particle indices by `keys` (one cell key per particle, each
/// `< cells`).
///
/// On return `cell_start` has `cells + 1` entries and the particles of cell
/// `c` are `order[cell_start[c]..cell_start[c + 1]]`, ascending by index;
/// `rank` is the inverse of `order` (`order[rank[i]] == i`).
pub(crate) fn counting_sort(
    keys: &[u32],
    cells: usize,
    cell_start: &mut Vec<u32>,
    order: &mut Vec<u32>,
    rank: &mut Vec<u32>,
    schedule: Schedule,
) {
    let n = keys.len();
    cell_start.clear();
    cell_start.resize(cells + 1, 0);
    order.clear();
    order.resize(n, 0);
    rank.clear();
    rank.resize(n, 0);

    #[cfg(feature = "rayon")]
    if schedule.is_parallel() && n >= PARALLEL_THRESHOLD {
        parallel::sort(keys, cell_start, order, rank);
        return;
    }
    let _ = schedule;

    for &k in keys {
        cell_start[k as usize] += 1;
    }
    exclusive_scan(cell_start);
    // Scatter: cell_start[c] is the next free slot of cell c, and ends as
    // the start of cell c + 1.
    for (i, &k) in keys.iter().enumerate() {
        let slot = cell_start[k as usize];
        cell_start[k as usize] = slot + 1;
        order[slot as usize] = i as u32;
        rank[i] = slot;
    }
    cell_start.rotate_right(1);
    cell_start[0] = 0;
}

/// In-place exclusive prefix sum; returns the total.
pub(crate) fn exclusive_scan(values: &mut [u32]) -> u32 {
    let mut sum = 0u32;
    for v in values.iter_mut() {
        let count = *v;
        *v = sum;
        sum += count;
    }
    sum
}

/// Below this many particles the parallel sort's per-chunk histograms cost
/// more than they save.
#[cfg(feature = "rayon")]
const PARALLEL_THRESHOLD: usize = 1 << 15;

#[cfg(feature = "rayon")]
mod parallel {
    use rayon::prelude::*;

    use super::exclusive_scan;

    /// Stable parallel counting sort: particles are split into contiguous
    /// chunks; each chunk histograms its keys; chunk `t`'s particles of cell
    /// `c` go after those of cells `< c` and after chunks `< t` in cell `c`.
    pub(super) fn sort(keys: &[u32], cell_start: &mut [u32], order: &mut [u32], rank: &mut [u32]) {
        let n = keys.len();
        let cells = cell_start.len() - 1;
        let chunks = rayon::current_num_threads().clamp(1, 16);
        let chunk_len = n.div_ceil(chunks);

        // Per-chunk histograms.
        let mut local: Vec<Vec<u32>> = keys
            .par_chunks(chunk_len)
            .map(|chunk| {
                let mut h = vec![0u32; cells];
                for &k in chunk {
                    h[k as usize] += 1;
                }
                h
            })
            .collect();

        // Global counts, then each chunk's starting slot per cell.
        cell_start[..cells]
            .par_iter_mut()
            .enumerate()
            .for_each(|(c, s)| *s = local.iter().map(|h| h[c]).sum());
        cell_start[cells] = 0;
        exclusive_scan(cell_start);
        // Turn each chunk's counts into its cursors: chunk t starts cell c
        // after the earlier chunks' particles of c. Cells × chunks steps.
        for (c, &start) in cell_start[..cells].iter().enumerate() {
            let mut next = start;
            for h in local.iter_mut() {
                let count = h[c];
                h[c] = next;
                next += count;
            }
        }

        // Each chunk scatters its own particles; rank is written per chunk
        // (contiguous), order is gathered back from rank below.
        rank.par_chunks_mut(chunk_len)
            .zip(keys.par_chunks(chunk_len))
            .zip(local.par_iter_mut())
            .for_each(|((rank, keys), cursor)| {
                for (r, &k) in rank.iter_mut().zip(keys) {
                    let slot = cursor[k as usize];
                    cursor[k as usize] = slot + 1;
                    *r = slot;
                }
            });
        // Invert the permutation: serial scatter (no unsafe code), the one
        // pass that is not parallel.
        for (i, &slot) in rank.iter().enumerate() {
            order[slot as usize] = i as u32;
        }
    }
}
