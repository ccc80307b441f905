//! Counting sort by cell key on the GPU (`shaders/counting_sort.wgsl`).

use crate::context::{Binding, numbered};
use crate::scan::ScanKernels;
use crate::{GpuContext, GpuError};

/// The buffers one sort works on.
#[derive(Debug, Clone, Copy)]
pub(crate) struct SortBuffers<'a> {
    /// Each particle's cell (`n` entries).
    pub keys: &'a wgpu::Buffer,
    /// Becomes `cell_start` (`cells + 1` entries).
    pub counts: &'a wgpu::Buffer,
    /// Scratch cursors (`cells + 1` entries).
    pub cursor: &'a wgpu::Buffer,
    /// Becomes the particle indices in cell order (`n` entries).
    pub order: &'a wgpu::Buffer,
    /// Scratch for the stable placement (`n` entries).
    pub scratch: &'a wgpu::Buffer,
}

/// The sort's pipelines, compiled once.
#[derive(Debug)]
pub(crate) struct SortKernels {
    group: wgpu::BindGroupLayout,
    histogram: wgpu::ComputePipeline,
    scatter: wgpu::ComputePipeline,
    place: wgpu::ComputePipeline,
    scan: ScanKernels,
}

impl SortKernels {
    pub(crate) fn new(gpu: &GpuContext) -> Self {
        let module = gpu.module("counting_sort");
        let read = Binding::Storage { read_only: true };
        let write = Binding::Storage { read_only: false };
        let kinds = [read, write, write, read, Binding::Uniform, write];
        let (group, layout) = gpu.layout(&numbered(&kinds));
        SortKernels {
            histogram: gpu.pipeline(&module, "histogram", Some(&layout)),
            scatter: gpu.pipeline(&module, "scatter", Some(&layout)),
            place: gpu.pipeline(&module, "place", Some(&layout)),
            group,
            scan: ScanKernels::new(gpu),
        }
    }

    /// Refuses sizes past the device's limits.
    pub(crate) fn check(gpu: &GpuContext, n: usize, cells: usize) -> Result<(), GpuError> {
        gpu.check_size("counting sort keys", n, 4)?;
        gpu.check_size("counting sort cells", cells + 1, 4)?;
        ScanKernels::check(gpu, "counting sort cells", cells + 1)
    }

    /// Records the sort of `n` keys into `cells` cells: histogram, scan,
    /// scatter, then each particle placed in its cell's slice by index so
    /// the order is the stable one. `counts` is cleared here.
    pub(crate) fn encode(
        &self,
        gpu: &GpuContext,
        encoder: &mut wgpu::CommandEncoder,
        b: SortBuffers<'_>,
        n: usize,
        cells: usize,
    ) {
        let params = gpu.uniform("sort params", [n as u32, cells as u32, 0, 0]);
        let bytes = ((cells + 1) * 4) as u64;
        encoder.clear_buffer(b.counts, 0, Some(bytes));
        let run = |encoder: &mut wgpu::CommandEncoder,
                   pipeline: &wgpu::ComputePipeline,
                   buffers: &[&wgpu::Buffer],
                   items: usize| {
            gpu.dispatch_items(
                encoder,
                pipeline,
                &gpu.bind(&self.group, &numbered(buffers)),
                items,
            )
        };
        // Every entry point binds the same six buffers; `counts` is the
        // histogram, then (a copy of) the scan is the cursor.
        run(
            encoder,
            &self.histogram,
            &[b.keys, b.counts, b.order, b.cursor, &params, b.scratch],
            n,
        );
        self.scan.encode(gpu, encoder, b.counts, cells + 1);
        encoder.copy_buffer_to_buffer(b.counts, 0, b.cursor, 0, bytes);
        run(
            encoder,
            &self.scatter,
            &[b.keys, b.cursor, b.order, b.counts, &params, b.scratch],
            n,
        );
        run(
            encoder,
            &self.place,
            &[b.keys, b.cursor, b.order, b.counts, &params, b.scratch],
            n,
        );
        encoder.copy_buffer_to_buffer(b.scratch, 0, b.order, 0, (n * 4) as u64);
    }
}

/// Sorts particle indices by `keys` (each `< cells`) on the GPU, exactly as
/// the CPU's stable counting sort does: returns `cell_start` (`cells + 1`
/// entries) and `order`.
///
/// # Errors
/// [`GpuError::TooLarge`] past the device's limits; read-back errors.
pub fn counting_sort(
    gpu: &GpuContext,
    keys: &[u32],
    cells: usize,
) -> Result<(Vec<u32>, Vec<u32>), GpuError> {
    SortKernels::check(gpu, keys.len(), cells)?;
    let n = keys.len();
    let kernels = SortKernels::new(gpu);
    let keys_buf = gpu.storage("keys", keys);
    let counts = gpu.storage("counts", &vec![0; cells + 1]);
    let order = gpu.storage("order", &vec![0; n]);
    let cursor = gpu.storage("cursor", &vec![0; cells + 1]);
    let scratch = gpu.storage("sort scratch", &vec![0; n]);
    let mut encoder = gpu
        .device()
        .create_command_encoder(&wgpu::CommandEncoderDescriptor::default());
    let buffers = SortBuffers {
        keys: &keys_buf,
        counts: &counts,
        cursor: &cursor,
        order: &order,
        scratch: &scratch,
    };
    kernels.encode(gpu, &mut encoder, buffers, n, cells);
    gpu.queue().submit([encoder.finish()]);
    Ok((gpu.read(&counts, cells + 1)?, gpu.read(&order, n)?))
}
