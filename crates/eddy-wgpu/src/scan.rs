//! Exclusive prefix sum on the GPU (`shaders/prefix_sum.wgsl`).

use crate::{GpuContext, GpuError, WORKGROUP};

/// Elements per workgroup block.
const BLOCK: usize = 2 * WORKGROUP as usize;

/// Records the scan of the first `n` values of `data` into `encoder`:
/// block scans, the scan of the block totals (recursively), the offsets
/// added back. Returns the buffer that will hold the total (one element).
pub(crate) fn encode_scan(
    gpu: &GpuContext,
    encoder: &mut wgpu::CommandEncoder,
    module: &wgpu::ShaderModule,
    data: &wgpu::Buffer,
    n: usize,
) -> wgpu::Buffer {
    let blocks = n.div_ceil(BLOCK).max(1);
    let sums = gpu.storage("block sums", &vec![0; blocks]);
    let params = gpu.uniform("scan params", [n as u32, 0, 0, 0]);
    let scan = gpu.pipeline(module, "scan_blocks", None);
    let bind = gpu.bind(&scan.get_bind_group_layout(0), &[data, &sums, &params]);
    gpu.dispatch(encoder, &scan, &bind, blocks as u32);
    if blocks == 1 {
        // One block: its total is the whole total.
        return sums;
    }
    let total = encode_scan(gpu, encoder, module, &sums, blocks);
    let add = gpu.pipeline(module, "add_block_offsets", None);
    let bind = gpu.bind(&add.get_bind_group_layout(0), &[data, &sums, &params]);
    gpu.dispatch(encoder, &add, &bind, blocks as u32);
    total
}

/// The exclusive prefix sum of `values` computed on the GPU, and their
/// total (which must fit a `u32`, as on the CPU).
///
/// # Errors
/// [`GpuError::TooLarge`] past the device's buffer limits; read-back errors.
pub fn exclusive_scan(gpu: &GpuContext, values: &[u32]) -> Result<(Vec<u32>, u32), GpuError> {
    gpu.check_size("prefix sum", values.len(), 4)?;
    if values.len().div_ceil(BLOCK)
        > gpu.device().limits().max_compute_workgroups_per_dimension as usize
    {
        return Err(GpuError::TooLarge {
            what: "prefix sum",
            bytes: values.len() as u64 * 4,
            max: u64::from(gpu.device().limits().max_compute_workgroups_per_dimension)
                * BLOCK as u64
                * 4,
            items: u64::from(gpu.device().limits().max_compute_workgroups_per_dimension)
                * BLOCK as u64,
        });
    }
    let module = gpu.module("prefix_sum");
    let data = gpu.storage("scan data", values);
    let mut encoder = gpu
        .device()
        .create_command_encoder(&wgpu::CommandEncoderDescriptor::default());
    let total = encode_scan(gpu, &mut encoder, &module, &data, values.len());
    gpu.queue().submit([encoder.finish()]);
    let scanned = gpu.read(&data, values.len())?;
    let total = gpu.read(&total, 1)?.first().copied().unwrap_or(0);
    Ok((scanned, total))
}
