//! Exclusive prefix sum on the GPU (`shaders/prefix_sum.wgsl`).

use crate::{GpuContext, GpuError, WORKGROUP};

/// Elements per workgroup block.
pub(crate) const BLOCK: usize = 2 * WORKGROUP as usize;

/// The scan's two pipelines, compiled once.
#[derive(Debug)]
pub(crate) struct ScanKernels {
    scan_blocks: wgpu::ComputePipeline,
    add_offsets: wgpu::ComputePipeline,
}

impl ScanKernels {
    pub(crate) fn new(gpu: &GpuContext) -> Self {
        let module = gpu.module("prefix_sum");
        ScanKernels {
            scan_blocks: gpu.pipeline(&module, "scan_blocks", None),
            add_offsets: gpu.pipeline(&module, "add_block_offsets", None),
        }
    }

    /// Refuses more values than one scan can take (blocks are one
    /// dispatch dimension).
    pub(crate) fn check(gpu: &GpuContext, what: &'static str, n: usize) -> Result<(), GpuError> {
        let limit = gpu.device().limits().max_compute_workgroups_per_dimension as usize;
        if n.div_ceil(BLOCK) > limit {
            let items = (limit * BLOCK) as u64;
            return Err(GpuError::TooLarge {
                what,
                bytes: n as u64 * 4,
                max: items * 4,
                items,
            });
        }
        gpu.check_size(what, n, 4)
    }

    /// Records the scan of the first `n` values of `data` into `encoder`:
    /// block scans, the scan of the block totals (recursively), the
    /// offsets added back. Returns the buffer that will hold the total
    /// (one element).
    pub(crate) fn encode(
        &self,
        gpu: &GpuContext,
        encoder: &mut wgpu::CommandEncoder,
        data: &wgpu::Buffer,
        n: usize,
    ) -> wgpu::Buffer {
        let blocks = n.div_ceil(BLOCK).max(1);
        let sums = gpu.storage("block sums", &vec![0; blocks]);
        let params = gpu.uniform("scan params", [n as u32, 0, 0, 0]);
        let layout = self.scan_blocks.get_bind_group_layout(0);
        let bind = gpu.bind(&layout, &crate::context::numbered(&[data, &sums, &params]));
        gpu.dispatch(encoder, &self.scan_blocks, &bind, blocks as u32);
        if blocks == 1 {
            // One block: its total is the whole total.
            return sums;
        }
        let total = self.encode(gpu, encoder, &sums, blocks);
        let layout = self.add_offsets.get_bind_group_layout(0);
        let bind = gpu.bind(&layout, &crate::context::numbered(&[data, &sums, &params]));
        gpu.dispatch(encoder, &self.add_offsets, &bind, blocks as u32);
        total
    }
}

/// The exclusive prefix sum of `values` computed on the GPU, and their
/// total (which must fit a `u32`, as on the CPU).
///
/// # Errors
/// [`GpuError::TooLarge`] past the device's buffer limits; read-back errors.
pub fn exclusive_scan(gpu: &GpuContext, values: &[u32]) -> Result<(Vec<u32>, u32), GpuError> {
    ScanKernels::check(gpu, "prefix sum", values.len())?;
    let kernels = ScanKernels::new(gpu);
    let data = gpu.storage("scan data", values);
    let mut encoder = gpu
        .device()
        .create_command_encoder(&wgpu::CommandEncoderDescriptor::default());
    let total = kernels.encode(gpu, &mut encoder, &data, values.len());
    gpu.queue().submit([encoder.finish()]);
    let scanned = gpu.read(&data, values.len())?;
    let total = gpu.read(&total, 1)?.first().copied().unwrap_or(0);
    Ok((scanned, total))
}
