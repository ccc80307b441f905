//! The backend's GPU resources: its pipelines, the particle buffers and
//! buffer helpers.

use super::*;

/// Storage buffers the SPH passes bind at once (bindings 1–20 of the prelude).
pub(super) const STORAGE_BINDINGS: u32 = 20;

/// Every compute pipeline of the step, compiled once for the setup's
/// neighbour structure.
#[derive(Debug)]
pub(super) struct Pipelines {
    pub(super) bounds: wgpu::ComputePipeline,
    pub(super) slice_bounds: wgpu::ComputePipeline,
    pub(super) slice_sizes: wgpu::ComputePipeline,
    pub(super) cell_keys: wgpu::ComputePipeline,
    pub(super) gather: [wgpu::ComputePipeline; 5],
    pub(super) fill_slots: wgpu::ComputePipeline,
    pub(super) density: wgpu::ComputePipeline,
    pub(super) renormalisation: wgpu::ComputePipeline,
    pub(super) pressure: wgpu::ComputePipeline,
    pub(super) forces: wgpu::ComputePipeline,
    pub(super) surface_tension: wgpu::ComputePipeline,
    pub(super) external_fields: wgpu::ComputePipeline,
    pub(super) wall_density: wgpu::ComputePipeline,
    pub(super) push_back: wgpu::ComputePipeline,
    pub(super) wall_pressure: wgpu::ComputePipeline,
    pub(super) wall_viscosity: wgpu::ComputePipeline,
    pub(super) collide: wgpu::ComputePipeline,
    pub(super) integrate: wgpu::ComputePipeline,
    pub(super) maxima: wgpu::ComputePipeline,
    pub(super) arg_maxima: wgpu::ComputePipeline,
}

impl Pipelines {
    /// Every pipeline for `structure`, specialised for `model`'s kernels
    /// (the prelude's `DENSITY_KERNEL` and `GRADIENT_KERNEL`).
    pub(super) fn new(
        gpu: &GpuContext,
        layout: &wgpu::PipelineLayout,
        structure: &str,
        model: eddy_solvers::Model,
    ) -> Self {
        let module = |pass: &str| {
            let source = crate::compose::compose(
                |name| crate::shader(name).map(str::to_owned),
                structure,
                pass,
            )
            .unwrap_or_default();
            gpu.device()
                .create_shader_module(wgpu::ShaderModuleDescriptor {
                    label: Some(pass),
                    source: wgpu::ShaderSource::Wgsl(source.into()),
                })
        };
        let (grid, density, forces) = (module("grid_build"), module("density"), module("forces"));
        let (walls, integration) = (module("boundaries"), module("integration"));
        let statistics = module("statistics");
        let constants = [
            ("DENSITY_KERNEL", f64::from(model.density_kernel.code())),
            ("GRADIENT_KERNEL", f64::from(model.gradient_kernel.code())),
            (
                "PRESSURE_FORM",
                f64::from(crate::layout::code::pressure_force(model.pressure_force)),
            ),
        ];
        let p = |m: &wgpu::ShaderModule, entry: &str| {
            gpu.pipeline_with(m, entry, Some(layout), &constants)
        };
        Pipelines {
            bounds: p(&grid, "bounds"),
            slice_bounds: p(&grid, "slice_bounds_of"),
            slice_sizes: p(&grid, "slice_sizes"),
            cell_keys: p(&grid, "cell_keys"),
            gather: [
                p(&grid, "gather_pos"),
                p(&grid, "gather_vel"),
                p(&grid, "gather_half"),
                p(&grid, "gather_phase"),
                p(&grid, "gather_ids"),
            ],
            fill_slots: p(&grid, "fill_slots"),
            density: p(&density, "density"),
            renormalisation: p(&density, "renormalisation"),
            pressure: p(&density, "pressure"),
            forces: p(&forces, "forces"),
            surface_tension: p(&forces, "surface_tension"),
            external_fields: p(&forces, "external_fields"),
            wall_density: p(&walls, "wall_density"),
            push_back: p(&walls, "push_back"),
            wall_pressure: p(&walls, "wall_pressure"),
            wall_viscosity: p(&walls, "wall_viscosity"),
            collide: p(&walls, "collide"),
            integrate: p(&integration, "integrate"),
            maxima: p(&statistics, "maxima"),
            arg_maxima: p(&statistics, "arg_maxima"),
        }
    }
}

/// The particle buffers, `capacity` particles each.
#[derive(Debug)]
pub(super) struct State {
    pub(super) capacity: usize,
    pub(super) pos: wgpu::Buffer,
    pub(super) vel: wgpu::Buffer,
    pub(super) half: wgpu::Buffer,
    pub(super) acc: wgpu::Buffer,
    pub(super) rho: wgpu::Buffer,
    pub(super) prs: wgpu::Buffer,
    pub(super) phase: wgpu::Buffer,
    pub(super) ids: wgpu::Buffer,
    pub(super) keys: wgpu::Buffer,
    pub(super) order: wgpu::Buffer,
    pub(super) inv_kappa: wgpu::Buffer,
}

impl State {
    pub(super) fn new(gpu: &GpuContext, capacity: usize) -> Self {
        let vec4 = |label| buffer(gpu, label, capacity * 16);
        let word = |label| buffer(gpu, label, capacity * 4);
        State {
            capacity,
            pos: vec4("positions"),
            vel: vec4("velocities"),
            half: vec4("half-step velocities"),
            acc: vec4("accelerations"),
            rho: word("densities"),
            prs: word("pressures"),
            phase: word("phases"),
            ids: word("ids"),
            keys: word("keys"),
            order: word("order"),
            inv_kappa: word("inverse renormalisation"),
        }
    }

    /// The buffers that carry state from step to step, with bytes per particle.
    pub(super) fn persistent(&self) -> [(&wgpu::Buffer, usize); 8] {
        [
            (&self.pos, 16),
            (&self.vel, 16),
            (&self.half, 16),
            (&self.acc, 16),
            (&self.rho, 4),
            (&self.prs, 4),
            (&self.phase, 4),
            (&self.ids, 4),
        ]
    }
}

/// A storage buffer of `bytes` (at least 16), zeroed.
pub(super) fn buffer(gpu: &GpuContext, label: &str, bytes: usize) -> wgpu::Buffer {
    gpu.device().create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size: bytes.max(16) as u64,
        usage: wgpu::BufferUsages::STORAGE
            | wgpu::BufferUsages::COPY_SRC
            | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    })
}

/// A read-only storage buffer holding `data` (padded to 16 bytes).
pub(super) fn constant(gpu: &GpuContext, label: &str, data: &[u8]) -> wgpu::Buffer {
    let mut bytes = data.to_vec();
    bytes.resize(data.len().max(16), 0);
    gpu.device()
        .create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(label),
            contents: &bytes,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
        })
}

pub(super) fn vec4s(v: &[Vec3]) -> Vec<[f32; 4]> {
    v.iter().map(|p| [p.x, p.y, p.z, 0.0]).collect()
}
