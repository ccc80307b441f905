//! The backend's GPU resources: its pipelines (one bind group layout per
//! pass file, from `compose::SPH_PASSES`), the particle buffers and
//! buffer helpers.

use super::*;
use crate::compose::{self, Access, Buffer};

/// One entry point's pipeline and the pass file it belongs to (whose
/// bindings its bind group holds).
#[derive(Debug)]
pub(super) struct Kernel {
    pub(super) pipeline: wgpu::ComputePipeline,
    /// Index into [`Pipelines::passes`].
    pub(super) pass: usize,
}

/// A pass file's bind group layout: the buffers it binds, as
/// `compose::bindings` lists them for the structure.
#[derive(Debug)]
pub(super) struct PassLayout {
    pub(super) bindings: Vec<(Buffer, Access)>,
    pub(super) group: wgpu::BindGroupLayout,
}

/// Every compute pipeline of the step, compiled once for the setup's
/// neighbour structure, each with its pass's own bind group layout.
#[derive(Debug)]
pub(super) struct Pipelines {
    pub(super) passes: Vec<PassLayout>,
    pub(super) bounds: Kernel,
    pub(super) slice_bounds: Kernel,
    pub(super) slice_sizes: Kernel,
    pub(super) cell_keys: Kernel,
    pub(super) gather: [Kernel; 6],
    pub(super) fill_slots: Kernel,
    pub(super) density: Kernel,
    pub(super) renormalisation: Kernel,
    pub(super) pressure: Kernel,
    pub(super) forces: Kernel,
    pub(super) surface_tension: Kernel,
    pub(super) external_fields: Kernel,
    pub(super) wall_density: Kernel,
    /// Mirror walls: the images' density, and their forces.
    pub(super) mirror_density: Kernel,
    pub(super) mirror_forces: Kernel,
    pub(super) push_back: Kernel,
    pub(super) wall_pressure: Kernel,
    pub(super) wall_viscosity: Kernel,
    pub(super) shift_terms: Kernel,
    pub(super) shift_apply: Kernel,
    pub(super) collide: Kernel,
    pub(super) integrate: Kernel,
    pub(super) maxima: Kernel,
    pub(super) arg_maxima: Kernel,
}

impl Pipelines {
    /// Every pipeline for `structure`, specialised for `model`'s kernels,
    /// pressure form and viscous form (the prelude's overridable constants).
    pub(super) fn new(gpu: &GpuContext, structure: &str, model: eddy_solvers::Model) -> Self {
        let constants = [
            ("DENSITY_KERNEL", f64::from(model.density_kernel.code())),
            ("GRADIENT_KERNEL", f64::from(model.gradient_kernel.code())),
            (
                "PRESSURE_FORM",
                f64::from(crate::layout::code::pressure_force(model.pressure_force)),
            ),
            (
                "VISCOUS_FORM",
                f64::from(crate::layout::code::viscous_form(model.viscous_form)),
            ),
            (
                "DENSITY_FORM",
                f64::from(crate::layout::code::density_form(model.density_form)),
            ),
        ];
        let (mut passes, mut modules, mut layouts) = (Vec::new(), Vec::new(), Vec::new());
        for spec in &compose::SPH_PASSES {
            let source = compose::compose(
                |name| crate::shader(name).map(str::to_owned),
                structure,
                spec.name,
            )
            .unwrap_or_default();
            modules.push(
                gpu.device()
                    .create_shader_module(wgpu::ShaderModuleDescriptor {
                        label: Some(spec.name),
                        source: wgpu::ShaderSource::Wgsl(source.into()),
                    }),
            );
            let bindings = compose::bindings(structure, spec);
            let kinds: Vec<(u32, Binding)> = bindings
                .iter()
                .map(|(b, access)| {
                    let kind = match access {
                        Access::Uniform => Binding::Uniform,
                        Access::Read => Binding::Storage { read_only: true },
                        Access::ReadWrite => Binding::Storage { read_only: false },
                    };
                    (b.binding(), kind)
                })
                .collect();
            let (group, layout) = gpu.layout(&kinds);
            passes.push(PassLayout { bindings, group });
            layouts.push(layout);
        }
        let k = |pass: &str, entry: &str| {
            let index = compose::SPH_PASSES
                .iter()
                .position(|p| p.name == pass)
                .unwrap_or_default();
            Kernel {
                pipeline: gpu.pipeline_with(
                    &modules[index],
                    entry,
                    Some(&layouts[index]),
                    &constants,
                ),
                pass: index,
            }
        };
        Pipelines {
            bounds: k("grid_build", "bounds"),
            slice_bounds: k("grid_build", "slice_bounds_of"),
            slice_sizes: k("grid_build", "slice_sizes"),
            cell_keys: k("grid_build", "cell_keys"),
            gather: [
                k("reorder", "gather_pos"),
                k("reorder", "gather_vel"),
                k("reorder", "gather_half"),
                k("reorder", "gather_phase"),
                k("reorder", "gather_ids"),
                k("reorder", "gather_offset"),
            ],
            fill_slots: k("grid_build", "fill_slots"),
            density: k("density", "density"),
            renormalisation: k("density", "renormalisation"),
            pressure: k("density", "pressure"),
            forces: k("forces", "forces"),
            surface_tension: k("forces", "surface_tension"),
            external_fields: k("forces", "external_fields"),
            wall_density: k("boundaries", "wall_density"),
            mirror_density: k("boundaries", "mirror_density"),
            mirror_forces: k("boundaries", "mirror_forces"),
            push_back: k("boundaries", "push_back"),
            wall_pressure: k("boundaries", "wall_pressure"),
            wall_viscosity: k("boundaries", "wall_viscosity"),
            shift_terms: k("shifting", "shift_terms"),
            shift_apply: k("shifting", "shift_apply"),
            collide: k("boundaries", "collide"),
            integrate: k("integration", "integrate"),
            maxima: k("statistics", "maxima"),
            arg_maxima: k("statistics", "arg_maxima"),
            passes,
        }
    }

    /// The most storage buffers any pass binds for `structure`.
    pub(super) fn storage_buffers(structure: &str) -> u32 {
        compose::SPH_PASSES
            .iter()
            .map(|spec| {
                compose::bindings(structure, spec)
                    .iter()
                    .filter(|(_, a)| *a != Access::Uniform)
                    .count() as u32
            })
            .max()
            .unwrap_or(0)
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
    pub(super) shift: wgpu::Buffer,
    /// `Particles::density_offsets`.
    pub(super) rho_offset: wgpu::Buffer,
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
            shift: vec4("shift terms"),
            rho_offset: word("density offsets"),
        }
    }

    /// The buffers that carry state from step to step, with bytes per particle.
    pub(super) fn persistent(&self) -> [(&wgpu::Buffer, usize); 9] {
        [
            (&self.pos, 16),
            (&self.vel, 16),
            (&self.half, 16),
            (&self.acc, 16),
            (&self.rho, 4),
            (&self.prs, 4),
            (&self.phase, 4),
            (&self.ids, 4),
            (&self.rho_offset, 4),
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

/// A read-only buffer holding `data`, zero-padded to `len` bytes (at
/// least 16), for `usage` (storage or uniform).
pub(super) fn constant(
    gpu: &GpuContext,
    label: &str,
    data: &[u8],
    len: usize,
    usage: wgpu::BufferUsages,
) -> wgpu::Buffer {
    let mut bytes = data.to_vec();
    bytes.resize(data.len().max(len).max(16), 0);
    gpu.device()
        .create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(label),
            contents: &bytes,
            usage: usage | wgpu::BufferUsages::COPY_DST,
        })
}

pub(super) fn vec4s(v: &[Vec3]) -> Vec<[f32; 4]> {
    v.iter().map(|p| [p.x, p.y, p.z, 0.0]).collect()
}
