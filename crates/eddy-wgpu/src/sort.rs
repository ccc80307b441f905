//! Counting sort by cell key on the GPU (`shaders/counting_sort.wgsl`).

use crate::context::Binding;
use crate::scan::encode_scan;
use crate::{GpuContext, GpuError, WORKGROUP};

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
    gpu.check_size("counting sort keys", keys.len(), 4)?;
    gpu.check_size("counting sort cells", cells + 1, 4)?;
    let n = keys.len();
    let groups = |items: usize| (items.div_ceil(WORKGROUP as usize)).max(1) as u32;
    let limit = gpu.device().limits().max_compute_workgroups_per_dimension;
    if groups(n.max(cells)) > limit {
        let items = u64::from(limit) * u64::from(WORKGROUP);
        return Err(GpuError::TooLarge {
            what: "counting sort",
            bytes: n as u64 * 4,
            max: items * 4,
            items,
        });
    }
    let scan_module = gpu.module("prefix_sum");
    let module = gpu.module("counting_sort");
    let keys_buf = gpu.storage("keys", keys);
    let counts = gpu.storage("counts", &vec![0; cells + 1]);
    let order = gpu.storage("order", &vec![0; n]);
    let cursor = gpu.storage("cursor", &vec![0; cells + 1]);
    let params = gpu.uniform("sort params", [n as u32, cells as u32, 0, 0]);
    let bytes = ((cells + 1) * 4) as u64;

    let read = Binding::Storage { read_only: true };
    let write = Binding::Storage { read_only: false };
    let (group, layout) = gpu.layout(&[read, write, write, read, Binding::Uniform]);
    let histogram = gpu.pipeline(&module, "histogram", Some(&layout));
    let scatter = gpu.pipeline(&module, "scatter", Some(&layout));
    let sort_cells = gpu.pipeline(&module, "sort_cells", Some(&layout));
    let mut encoder = gpu
        .device()
        .create_command_encoder(&wgpu::CommandEncoderDescriptor::default());
    let run = |encoder: &mut wgpu::CommandEncoder,
               pipeline: &wgpu::ComputePipeline,
               buffers: &[&wgpu::Buffer],
               x: u32| gpu.dispatch(encoder, pipeline, &gpu.bind(&group, buffers), x);
    // Every entry point binds the same five buffers; `counts` is the
    // histogram, then (a copy of) the scan is the cursor.
    run(
        &mut encoder,
        &histogram,
        &[&keys_buf, &counts, &order, &cursor, &params],
        groups(n),
    );
    encode_scan(gpu, &mut encoder, &scan_module, &counts, cells + 1);
    encoder.copy_buffer_to_buffer(&counts, 0, &cursor, 0, bytes);
    run(
        &mut encoder,
        &scatter,
        &[&keys_buf, &cursor, &order, &counts, &params],
        groups(n),
    );
    run(
        &mut encoder,
        &sort_cells,
        &[&keys_buf, &cursor, &order, &counts, &params],
        groups(cells),
    );
    gpu.queue().submit([encoder.finish()]);
    Ok((gpu.read(&counts, cells + 1)?, gpu.read(&order, n)?))
}
