//! The GPU prefix sum and counting sort against CPU results, for sizes 1
//! to 10⁶, including sizes that are not multiples of the workgroup size.
//!
//! Without a GPU adapter these tests print that they skipped; with
//! `EDDY_REQUIRE_GPU=1` (CI, on Mesa's lavapipe) a missing adapter fails.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use eddy_wgpu::{GpuContext, counting_sort, exclusive_scan};

fn gpu() -> Option<GpuContext> {
    let gpu = eddy_wgpu::context_or_skip("the GPU primitive tests").unwrap()?;
    eprintln!("GPU tests on: {}", gpu.adapter_name());
    Some(gpu)
}

/// Sizes around every block boundary, and big ones.
const SIZES: [usize; 16] = [
    1, 2, 3, 255, 256, 257, 511, 512, 513, 1023, 1025, 4097, 65_535, 262_145, 524_289, 1_000_000,
];

fn values(n: usize, seed: u32) -> Vec<u32> {
    let mut s = seed;
    (0..n)
        .map(|_| {
            s = s.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            s >> 28 // 0..16, so a million sum to well under u32::MAX
        })
        .collect()
}

#[test]
fn gpu_exclusive_scan_matches_the_cpu() {
    let Some(gpu) = gpu() else { return };
    for n in SIZES {
        let input = values(n, n as u32);
        let mut expected = Vec::with_capacity(n);
        let mut sum = 0u32;
        for &v in &input {
            expected.push(sum);
            sum += v;
        }
        let (got, total) = exclusive_scan(&gpu, &input).unwrap();
        assert_eq!(total, sum, "total of {n}");
        if let Some(k) = (0..n).find(|&k| got[k] != expected[k]) {
            panic!(
                "n = {n}: first difference at {k}: {} vs {}",
                got[k], expected[k]
            );
        }
    }
    let (empty, total) = exclusive_scan(&gpu, &[]).unwrap();
    assert!(empty.is_empty() && total == 0);
}

#[test]
fn gpu_counting_sort_is_the_cpu_stable_sort() {
    let Some(gpu) = gpu() else { return };
    for n in SIZES {
        // One cell for everything only at small sizes: each cell's slice is
        // sorted by one thread (cells of particles hold a handful).
        let one_cell = if n <= 4097 { Some(1) } else { None };
        for cells in one_cell.into_iter().chain([n / 8 + 1, 4 * n + 3]) {
            let mut state = (n as u32)
                .wrapping_mul(2_654_435_761)
                .wrapping_add(cells as u32);
            let keys: Vec<u32> = (0..n)
                .map(|_| {
                    state ^= state << 13;
                    state ^= state >> 17;
                    state ^= state << 5;
                    state % cells as u32
                })
                .collect();
            // CPU truth: stable sort of indices by key.
            let mut order: Vec<u32> = (0..n as u32).collect();
            order.sort_by_key(|&i| keys[i as usize]);
            let mut start = vec![0u32; cells + 1];
            for &k in &keys {
                start[k as usize + 1] += 1;
            }
            for c in 0..cells {
                start[c + 1] += start[c];
            }
            let (gpu_start, gpu_order) = counting_sort(&gpu, &keys, cells).unwrap();
            assert_eq!(gpu_start, start, "cell starts, n = {n}, cells = {cells}");
            assert_eq!(gpu_order, order, "order, n = {n}, cells = {cells}");
        }
    }
}

#[test]
fn every_shader_in_the_folder_is_listed_by_name() {
    let names: Vec<&str> = eddy_wgpu::SHADERS.iter().map(|(n, _)| *n).collect();
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../shaders");
    let mut files: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| {
            let p = e.unwrap().path();
            (p.extension()? == "wgsl")
                .then(|| p.file_stem().unwrap().to_string_lossy().into_owned())
        })
        .collect();
    files.sort();
    let mut sorted = names.clone();
    sorted.sort();
    assert_eq!(sorted, files, "SHADERS lists every file in shaders/");
    assert!(
        eddy_wgpu::shader("prefix_sum")
            .unwrap()
            .contains("fn scan_blocks")
    );
    assert!(eddy_wgpu::shader("nope").is_none());
}
