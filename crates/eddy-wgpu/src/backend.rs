//! The SPH step on the GPU: [`GpuBackend`] implements
//! [`eddy_solvers::Backend`] with every pass in WGSL. The particles stay on
//! the GPU, reordered by cell every step; the host reads back only what a
//! step must decide on (the bounding box that sizes the grid, the maxima
//! that choose `dt` and catch divergence) and, on request, the state.

use eddy_solvers::timestep::{StepMaxima, assess};
use eddy_solvers::{
    Backend, BoundaryModel, Clock, DivergenceReason, EquationOfState, ForceField, Integrator,
    Particles, Pass, PressureForce, Setup, SolverError, StepReport,
};
use eddy_spatial::{
    Aabb, Buckets, BucketsConfig, CellGeometry, DenseLayout, HashLayout, HashedGridConfig,
    SliceLayout, SlicedGridConfig, SpatialError, StructureKind, UniformGridConfig,
};
use glam::Vec3;
use wgpu::util::DeviceExt;

use crate::context::Binding;
use crate::layout::{self, Params, stat};
use crate::scan::ScanKernels;
use crate::sort::{SortBuffers, SortKernels};
use crate::{GpuContext, GpuError};

/// Storage buffers the SPH passes bind at once (bindings 1–20 of the prelude).
const STORAGE_BINDINGS: u32 = 20;

/// Every compute pipeline of the step, compiled once for the setup's
/// neighbour structure.
#[derive(Debug)]
struct Pipelines {
    bounds: wgpu::ComputePipeline,
    slice_bounds: wgpu::ComputePipeline,
    slice_sizes: wgpu::ComputePipeline,
    cell_keys: wgpu::ComputePipeline,
    gather: [wgpu::ComputePipeline; 5],
    fill_slots: wgpu::ComputePipeline,
    density: wgpu::ComputePipeline,
    renormalisation: wgpu::ComputePipeline,
    pressure: wgpu::ComputePipeline,
    forces: wgpu::ComputePipeline,
    surface_tension: wgpu::ComputePipeline,
    external_fields: wgpu::ComputePipeline,
    wall_density: wgpu::ComputePipeline,
    push_back: wgpu::ComputePipeline,
    wall_pressure: wgpu::ComputePipeline,
    wall_viscosity: wgpu::ComputePipeline,
    collide: wgpu::ComputePipeline,
    integrate: wgpu::ComputePipeline,
    maxima: wgpu::ComputePipeline,
    arg_maxima: wgpu::ComputePipeline,
}

impl Pipelines {
    /// Every pipeline for `structure`, specialised for `model`'s kernels
    /// (the prelude's `DENSITY_KERNEL` and `GRADIENT_KERNEL`).
    fn new(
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
struct State {
    capacity: usize,
    pos: wgpu::Buffer,
    vel: wgpu::Buffer,
    half: wgpu::Buffer,
    acc: wgpu::Buffer,
    rho: wgpu::Buffer,
    prs: wgpu::Buffer,
    phase: wgpu::Buffer,
    ids: wgpu::Buffer,
    keys: wgpu::Buffer,
    order: wgpu::Buffer,
    inv_kappa: wgpu::Buffer,
}

impl State {
    fn new(gpu: &GpuContext, capacity: usize) -> Self {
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
    fn persistent(&self) -> [(&wgpu::Buffer, usize); 8] {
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
fn buffer(gpu: &GpuContext, label: &str, bytes: usize) -> wgpu::Buffer {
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
fn constant(gpu: &GpuContext, label: &str, data: &[u8]) -> wgpu::Buffer {
    let mut bytes = data.to_vec();
    bytes.resize(data.len().max(16), 0);
    gpu.device()
        .create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(label),
            contents: &bytes,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
        })
}

fn vec4s(v: &[Vec3]) -> Vec<[f32; 4]> {
    v.iter().map(|p| [p.x, p.y, p.z, 0.0]).collect()
}

/// The SPH step on a GPU through wgpu: the same physics as the CPU
/// backends (`eddy_solvers::physics`), written in WGSL, for every neighbour
/// structure, boundary model and integrator.
///
/// Results match the serial backend within f32 tolerances, not bit for
/// bit: sums run in another order and the GPU may fuse multiply-adds.
/// Particles are reordered by cell every step (the CPU's `sort_every` is a
/// CPU cache setting), so compare states by id.
///
/// Timings: each pass is submitted and waited for on its own, so the
/// per-pass times are real; the waits cost a few microseconds a pass.
#[derive(Debug)]
pub struct GpuBackend {
    gpu: GpuContext,
    setup: Setup,
    kind: StructureKind,
    /// Step, time, emission, timings: the shared driver's.
    clock: Clock,
    masses: Vec<f32>,
    sound: f32,
    params: Params,
    n: usize,
    state: State,
    cells_capacity: usize,
    cell_start: wgpu::Buffer,
    cursor: wgpu::Buffer,
    slots: wgpu::Buffer,
    slice_capacity: usize,
    slice_bounds: wgpu::Buffer,
    slice_offsets: wgpu::Buffer,
    stats: wgpu::Buffer,
    params_buffer: wgpu::Buffer,
    fluids: wgpu::Buffer,
    planes: wgpu::Buffer,
    fields: wgpu::Buffer,
    table: wgpu::Buffer,
    group: wgpu::BindGroupLayout,
    pipelines: Pipelines,
    sort: SortKernels,
    scan: ScanKernels,
    /// The bounding box of the current positions, when known.
    aabb: Option<Aabb>,
    dropped: usize,
    /// The last read-back, until the next step.
    cache: Option<Particles>,
    /// Whether each pass waits for the GPU (real per-pass timings).
    pass_waits: bool,
}

impl GpuBackend {
    /// Validates `setup`, uploads its particles and compiles the passes for
    /// its neighbour structure.
    ///
    /// # Errors
    /// [`GpuError::Setup`] for a bad setup; [`GpuError::TooManyParticles`] when
    /// the particles do not fit the device (the message names the largest
    /// count that does); [`GpuError::Device`] when the adapter lacks what
    /// the passes need.
    pub fn new(setup: Setup, gpu: GpuContext) -> Result<Self, GpuError> {
        let mut setup = setup;
        setup.validate()?;
        let particles = setup.take_particles();
        let clock = Clock::new(&setup);
        let mut sim = Self::with_particles(setup, gpu, &particles, clock)?;
        sim.emit()?;
        sim.build_if_any()?;
        Ok(sim)
    }

    /// Continues a run from a saved state (a checkpoint): `particles` after
    /// `steps` steps at simulated `time`; the setup's own particle arrays
    /// are ignored.
    ///
    /// # Errors
    /// As [`new`](Self::new), and [`GpuError::Setup`] for an inconsistent state.
    pub fn resume(
        setup: Setup,
        gpu: GpuContext,
        particles: Particles,
        steps: u64,
        time: f64,
    ) -> Result<Self, GpuError> {
        particles.check_resumable(time)?;
        setup.validate_for(
            &particles.positions,
            &particles.velocities,
            &particles.phases,
        )?;
        let clock = Clock::resumed(&setup, steps, time);
        let mut sim = Self::with_particles(setup, gpu, &particles, clock)?;
        sim.build_if_any()?;
        Ok(sim)
    }

    /// Fails early on bad positions or a grid over budget, as the CPU does.
    fn build_if_any(&mut self) -> Result<(), GpuError> {
        if self.n > 0 {
            self.build()?;
        }
        Ok(())
    }

    /// The backend of a validated `setup` (whose particle arrays are
    /// dropped), its buffers holding `particles`, at `clock`.
    fn with_particles(
        mut setup: Setup,
        gpu: GpuContext,
        particles: &Particles,
        clock: Clock,
    ) -> Result<Self, GpuError> {
        drop(setup.take_particles());
        let limits = gpu.device().limits();
        if limits.max_storage_buffers_per_shader_stage < STORAGE_BINDINGS {
            return Err(GpuError::Device(format!(
                "the SPH passes bind {STORAGE_BINDINGS} storage buffers at once; adapter {} allows {}",
                gpu.adapter_name(),
                limits.max_storage_buffers_per_shader_stage
            )));
        }
        Self::check_particles(&gpu, particles.len())?;
        // As the CPU structures refuse them, before anything is uploaded.
        if let Some(index) = particles.positions.iter().position(|p| !p.is_finite()) {
            let p = particles.positions[index];
            let (x, y, z) = (p.x, p.y, p.z);
            return Err(SpatialError::NonFinitePosition { index, x, y, z }.into());
        }
        let fluid = setup.fluid;
        let fluids = setup.fluids();
        let masses = setup.particle_masses();
        let kind = setup.neighbours;
        let sound = setup.max_speed_of_sound();
        let model = setup.model;
        let kernels = eddy_solvers::physics::Kernels::new(fluid.h, model)?;
        let (poly6, viscosity) = (kernels.poly6.scales(), kernels.viscosity.scales());
        let density = eddy_solvers::with_kernel!(kernels, model.density_kernel, k => k.scales());
        let gradient = eddy_solvers::with_kernel!(kernels, model.gradient_kernel, k => k.scales());
        let table = setup.wall_table(masses[0])?;
        let restitution = setup.walls.model.collision_restitution().unwrap_or(0.0);
        let push_distance = match setup.walls.model {
            BoundaryModel::Harada { push_distance } => push_distance,
            _ => 0.0,
        };
        // One buffer for both wall tables: Harada's `Z` (zeros where the
        // model adds no wall density), then the no-slip `V` where the walls
        // are no-slip; both have `table_len` entries and the same step.
        let no_slip = setup.no_slip_table(masses[0])?;
        let mut table_values: Vec<f32> = table.as_ref().map_or(Vec::new(), |t| t.values().to_vec());
        let mut table_step = table.as_ref().map_or(1.0, |t| t.step());
        if let Some(v) = &no_slip {
            if table_values.is_empty() {
                table_values = vec![0.0; v.values().len()];
            }
            table_values.extend_from_slice(v.values());
            table_step = v.step();
        }
        let table_len = no_slip
            .as_ref()
            .map_or(table_values.len(), |v| v.values().len());
        let params = Params {
            n: particles.len() as u32,
            fluid_count: fluids.len() as u32,
            plane_count: setup.walls.planes.len() as u32,
            field_count: setup.fields.len() as u32,
            cells: 0,
            slice_count: 0,
            slots: BucketsConfig::default().slots as u32,
            axis: match SlicedGridConfig::default().axis {
                eddy_spatial::Axis::X => 0,
                eddy_spatial::Axis::Y => 1,
                eddy_spatial::Axis::Z => 2,
            },
            origin: [0.0; 3],
            cell: 1.0,
            dims: [1; 3],
            inv_cell: 1.0,
            gravity: setup.gravity.to_array(),
            h: fluid.h,
            h2: poly6.h2,
            inv_h: poly6.inv_h,
            inv_h2: poly6.inv_h2,
            poly6_value: poly6.value,
            poly6_curvature: poly6.curvature,
            gradient_curvature: gradient.curvature,
            viscosity_curvature: viscosity.curvature,
            dt: 0.0,
            integrator: match setup.integrator {
                Integrator::ExplicitEuler => 0,
                Integrator::SymplecticEuler => 1,
                Integrator::LeapFrog => 2,
            },
            started: 0,
            pressure_form: match fluid.pressure_force {
                PressureForce::Muller => 0,
                PressureForce::Monaghan => 1,
                PressureForce::MonaghanRenormalised => 2,
            },
            any_viscosity: u32::from(fluids.iter().any(|f| f.viscosity > 0.0)),
            restitution,
            push_distance,
            table_step,
            table_len: table_len as u32,
            density_value: density.value,
            pad: [0; 3],
        };
        let fluid_data: Vec<layout::Fluid> = fluids
            .iter()
            .zip(&masses)
            .map(|(f, &mass)| {
                let (eos, stiffness, gamma) = match f.eos {
                    EquationOfState::Linear { stiffness } => (0, stiffness, 1.0),
                    EquationOfState::Tait {
                        speed_of_sound,
                        gamma,
                    } => (
                        1,
                        f.rest_density * speed_of_sound * speed_of_sound / gamma,
                        gamma,
                    ),
                };
                layout::Fluid {
                    mass,
                    rest_density: f.rest_density,
                    eos,
                    stiffness,
                    gamma,
                    viscosity: f.viscosity,
                    surface_tension: f.surface_tension,
                    surface_threshold: f.surface_threshold,
                    clamp_negative: u32::from(f.clamp_negative_pressure),
                    pad: [0; 3],
                }
            })
            .collect();
        let planes: Vec<layout::Plane> = setup
            .walls
            .planes
            .iter()
            .map(|p| layout::Plane {
                // w: 1 for a no-slip wall (the wall viscosity pass reads it).
                point: [
                    p.point.x,
                    p.point.y,
                    p.point.z,
                    f32::from(u8::from(p.no_slip)),
                ],
                normal: [p.normal.x, p.normal.y, p.normal.z, 0.0],
            })
            .collect();
        let fields: Vec<layout::Field> = setup
            .fields
            .iter()
            .map(|f| match *f {
                ForceField::Uniform { acceleration } => layout::Field {
                    kind: 0,
                    strength: 0.0,
                    radius: 0.0,
                    pad: 0,
                    a: acceleration.extend(0.0).to_array(),
                    b: [0.0; 4],
                },
                ForceField::Vortex {
                    centre,
                    axis,
                    strength,
                    radius,
                } => layout::Field {
                    kind: 1,
                    strength,
                    radius,
                    pad: 0,
                    a: centre.extend(0.0).to_array(),
                    b: axis.extend(0.0).to_array(),
                },
            })
            .collect();

        let read = Binding::Storage { read_only: true };
        let write = Binding::Storage { read_only: false };
        let mut kinds = vec![Binding::Uniform];
        kinds.extend([write; 8]);
        kinds.extend([read; 4]);
        kinds.extend([write; 8]);
        let (group, pipeline_layout) = gpu.layout(&kinds);
        let pipelines = Pipelines::new(&gpu, &pipeline_layout, kind.name(), model);
        let params_buffer = gpu
            .device()
            .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("params"),
                contents: bytemuck::bytes_of(&params),
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            });
        let state = State::new(&gpu, particles.len().max(1));
        let mut sim = GpuBackend {
            fluids: constant(&gpu, "fluids", bytemuck::cast_slice(&fluid_data)),
            planes: constant(&gpu, "planes", bytemuck::cast_slice(&planes)),
            fields: constant(&gpu, "fields", bytemuck::cast_slice(&fields)),
            table: constant(&gpu, "wall table", bytemuck::cast_slice(&table_values)),
            cell_start: buffer(&gpu, "cell start", 16),
            cursor: buffer(&gpu, "cursor", 16),
            slots: buffer(&gpu, "slots", 16),
            slice_bounds: buffer(&gpu, "slice bounds", 16),
            slice_offsets: buffer(&gpu, "slice offsets", 16),
            stats: buffer(&gpu, "stats", stat::LEN * 4),
            cells_capacity: 0,
            slice_capacity: 0,
            sort: SortKernels::new(&gpu),
            scan: ScanKernels::new(&gpu),
            group,
            pipelines,
            params_buffer,
            state,
            n: 0,
            clock,
            kind,
            masses,
            sound,
            params,
            setup,
            gpu,
            aabb: None,
            dropped: 0,
            cache: None,
            pass_waits: true,
        };
        sim.append(particles)?;
        Ok(sim)
    }

    /// The adapter this backend runs on.
    pub fn gpu(&self) -> &GpuContext {
        &self.gpu
    }

    /// The largest particle count this device can take: one `vec4` per
    /// particle in one storage binding, and one thread per particle.
    pub fn max_particles(gpu: &GpuContext) -> u64 {
        (Self::binding_size(gpu) / 16).min(gpu.max_dispatch_items())
    }

    fn binding_size(gpu: &GpuContext) -> u64 {
        let limits = gpu.device().limits();
        limits
            .max_storage_buffer_binding_size
            .min(limits.max_buffer_size)
    }

    /// Whether `n` particles fit this device.
    ///
    /// # Errors
    /// [`GpuError::TooManyParticles`] naming the largest count that fits.
    pub fn check_particles(gpu: &GpuContext, n: usize) -> Result<(), GpuError> {
        let max = Self::max_particles(gpu);
        if n as u64 > max {
            return Err(GpuError::TooManyParticles {
                particles: n as u64,
                max,
                binding: Self::binding_size(gpu),
                adapter: gpu.adapter_name().to_owned(),
            });
        }
        Ok(())
    }

    /// Appends particles (ids, phases and all) after the current ones.
    fn append(&mut self, p: &Particles) -> Result<(), GpuError> {
        let add = p.len();
        if add == 0 {
            return Ok(());
        }
        let n = self.n + add;
        Self::check_particles(&self.gpu, n)?;
        if n > self.state.capacity {
            let grown = State::new(&self.gpu, n.max(2 * self.state.capacity));
            let mut encoder = self.encoder();
            for ((old, size), (new, _)) in self.state.persistent().iter().zip(grown.persistent()) {
                let bytes = (self.n * size) as u64;
                if bytes > 0 {
                    encoder.copy_buffer_to_buffer(old, 0, new, 0, bytes);
                }
            }
            self.gpu.queue().submit([encoder.finish()]);
            self.state = grown;
        }
        let q = self.gpu.queue();
        let at = |size: usize| (self.n * size) as u64;
        let phases: Vec<u32> = p.phases.iter().map(|&f| u32::from(f)).collect();
        let s = &self.state;
        q.write_buffer(&s.pos, at(16), bytemuck::cast_slice(&vec4s(&p.positions)));
        q.write_buffer(&s.vel, at(16), bytemuck::cast_slice(&vec4s(&p.velocities)));
        q.write_buffer(
            &s.half,
            at(16),
            bytemuck::cast_slice(&vec4s(&p.half_velocities)),
        );
        q.write_buffer(
            &s.acc,
            at(16),
            bytemuck::cast_slice(&vec4s(&p.accelerations)),
        );
        q.write_buffer(&s.rho, at(4), bytemuck::cast_slice(&p.densities));
        q.write_buffer(&s.prs, at(4), bytemuck::cast_slice(&p.pressures));
        q.write_buffer(&s.phase, at(4), bytemuck::cast_slice(&phases));
        q.write_buffer(&s.ids, at(4), bytemuck::cast_slice(&p.ids));
        self.n = n;
        self.params.n = n as u32;
        self.aabb = None;
        Ok(())
    }

    /// Emits every layer due by the current time, through the same
    /// schedule as the CPU (`eddy_solvers::emitter::emit_due`).
    fn emit(&mut self) -> Result<(), GpuError> {
        let mut fresh = Particles::default();
        let first_id = self.n as u32;
        self.clock
            .emit_due(&self.setup, |x, v, phase| fresh.push(x, v, phase));
        for id in &mut fresh.ids {
            *id += first_id;
        }
        self.append(&fresh)
    }

    fn encoder(&self) -> wgpu::CommandEncoder {
        self.gpu
            .device()
            .create_command_encoder(&wgpu::CommandEncoderDescriptor::default())
    }

    fn bind_group(&self) -> wgpu::BindGroup {
        let s = &self.state;
        self.gpu.bind(
            &self.group,
            &[
                &self.params_buffer,
                &s.pos,
                &s.vel,
                &s.half,
                &s.acc,
                &s.rho,
                &s.prs,
                &s.phase,
                &s.ids,
                &self.fluids,
                &self.planes,
                &self.fields,
                &self.table,
                &self.cell_start,
                &self.slots,
                &self.slice_bounds,
                &self.slice_offsets,
                &s.keys,
                &s.order,
                &self.stats,
                &s.inv_kappa,
            ],
        )
    }

    fn write_params(&self) {
        self.gpu
            .queue()
            .write_buffer(&self.params_buffer, 0, bytemuck::bytes_of(&self.params));
    }

    /// Runs `pipelines` one after another over `items` threads each, and
    /// (with per-pass waits) waits for them.
    fn run(&self, pipelines: &[&wgpu::ComputePipeline], items: usize) -> Result<(), GpuError> {
        let bind = self.bind_group();
        let mut encoder = self.encoder();
        for p in pipelines {
            self.gpu.dispatch_items(&mut encoder, p, &bind, items);
        }
        self.gpu.queue().submit([encoder.finish()]);
        if self.pass_waits {
            self.gpu.wait()?;
        }
        Ok(())
    }

    /// Whether each pass waits for the GPU (the default). With waits, the
    /// per-pass [`timings`](Backend::timings) are real; without, passes
    /// are only submitted and the GPU's time lands in the next pass that
    /// reads back (the neighbour build and the time-step pass, which both
    /// wait), so the split into neighbour build and physics stays real and
    /// the step is faster by a wait per pass. The name becomes
    /// `wgpu (batched)`.
    pub fn set_pass_waits(&mut self, on: bool) {
        self.pass_waits = on;
    }

    fn reset_stats(&self, range: std::ops::Range<usize>) {
        let initial = stat::initial();
        self.gpu.queue().write_buffer(
            &self.stats,
            (range.start * 4) as u64,
            bytemuck::cast_slice(&initial[range]),
        );
    }

    fn read_stats(&self) -> Result<Vec<u32>, GpuError> {
        self.gpu.read(&self.stats, stat::LEN)
    }

    fn diverged(&self, particle: u32, reason: DivergenceReason) -> GpuError {
        GpuError::Setup(self.clock.diverged(particle, reason))
    }

    /// The bounding box of the positions; a non-finite position is a
    /// divergence of this step.
    fn measure_bounds(&mut self) -> Result<Aabb, GpuError> {
        self.write_params();
        self.reset_stats(stat::MIN..stat::LEN);
        self.run(&[&self.pipelines.bounds], self.n)?;
        let s = self.read_stats()?;
        if s[stat::BAD_POSITION] != u32::MAX {
            let id = s[stat::BAD_POSITION];
            return Err(self.diverged(
                id,
                DivergenceReason::NonFinite {
                    quantity: "position",
                },
            ));
        }
        let v = |k: usize| stat::unordered(s[k]);
        Ok(Aabb {
            min: Vec3::new(v(stat::MIN), v(stat::MIN + 1), v(stat::MIN + 2)),
            max: Vec3::new(v(stat::MAX), v(stat::MAX + 1), v(stat::MAX + 2)),
        })
    }

    /// Grows the cell buffers to `cells` cells (and their slots).
    fn ensure_cells(&mut self, cells: usize) -> Result<(), GpuError> {
        SortKernels::check(&self.gpu, self.n, cells)?;
        let slots = self.params.slots as usize;
        if self.kind == StructureKind::Buckets {
            self.gpu.check_size("bucket slots", cells * slots, 4)?;
        }
        if cells + 1 > self.cells_capacity {
            let capacity = (cells + 1).max(self.cells_capacity * 3 / 2);
            self.cell_start = buffer(&self.gpu, "cell start", capacity * 4);
            self.cursor = buffer(&self.gpu, "cursor", capacity * 4);
            if self.kind == StructureKind::Buckets {
                self.slots = buffer(&self.gpu, "slots", capacity * slots * 4);
            }
            self.cells_capacity = capacity;
        }
        Ok(())
    }

    /// Fits the structure to the particles: cell geometry from the bounding
    /// box (the CPU layouts' own functions), and for the sliced grid the
    /// slices' boxes and offsets on the GPU. Returns the cell count.
    fn fit(&mut self, aabb: &Aabb) -> Result<usize, GpuError> {
        let h = self.setup.fluid.h;
        let geometry = |p: &mut Params, g: CellGeometry, dims: [i32; 3]| {
            p.origin = g.origin.to_array();
            p.cell = g.cell;
            p.inv_cell = g.inv_cell;
            p.dims = dims;
        };
        let cells = |d: glam::IVec3| (d.x as usize) * (d.y as usize) * (d.z as usize);
        Ok(match self.kind {
            StructureKind::BruteForce => 1,
            StructureKind::Uniform => {
                let (g, dims) = DenseLayout::fit_box(&UniformGridConfig::default(), aabb, h)?;
                geometry(&mut self.params, g, dims.to_array());
                cells(dims)
            }
            StructureKind::Hashed => {
                let config = HashedGridConfig::default();
                let g = HashLayout::geometry_for(&config, aabb, h);
                let [x, y, z] = config.table;
                geometry(&mut self.params, g, [x as i32, y as i32, z as i32]);
                (x * y * z) as usize
            }
            StructureKind::Buckets => {
                let (g, dims) = Buckets::fit_box(&BucketsConfig::default(), aabb, h)?;
                geometry(&mut self.params, g, dims.to_array());
                cells(dims)
            }
            StructureKind::Sliced => {
                let config = SlicedGridConfig::default();
                let (g, count) = SliceLayout::fit_box(&config, aabb, h)?;
                geometry(&mut self.params, g, [0; 3]);
                self.params.slice_count = count as u32;
                ScanKernels::check(&self.gpu, "slices", count + 1)?;
                if count + 1 > self.slice_capacity {
                    let capacity = (count + 1).max(self.slice_capacity * 3 / 2);
                    self.slice_bounds = buffer(&self.gpu, "slice bounds", capacity * 16);
                    self.slice_offsets = buffer(&self.gpu, "slice offsets", capacity * 4);
                    self.slice_capacity = capacity;
                }
                let empty: Vec<i32> = (0..count)
                    .flat_map(|_| [i32::MAX, i32::MIN, i32::MAX, i32::MIN])
                    .collect();
                self.gpu
                    .queue()
                    .write_buffer(&self.slice_bounds, 0, bytemuck::cast_slice(&empty));
                self.write_params();
                let bind = self.bind_group();
                let mut encoder = self.encoder();
                let p = &self.pipelines;
                self.gpu
                    .dispatch_items(&mut encoder, &p.slice_bounds, &bind, self.n);
                self.gpu
                    .dispatch_items(&mut encoder, &p.slice_sizes, &bind, count + 1);
                let _ = self
                    .scan
                    .encode(&self.gpu, &mut encoder, &self.slice_offsets, count + 1);
                self.gpu.queue().submit([encoder.finish()]);
                let offsets = self.gpu.read(&self.slice_offsets, count + 1)?;
                let total = offsets.last().copied().unwrap_or(0) as u64;
                SliceLayout::check_total(&config, total)?;
                total as usize
            }
        })
    }

    /// The neighbour pass: fit the structure, sort the particles by cell
    /// and reorder every particle array; buckets then fill their slots.
    fn build(&mut self) -> Result<(), GpuError> {
        // Reordering keeps the set of positions, so the box stays valid
        // until the particles move.
        let aabb = match self.aabb {
            Some(a) => a,
            None => {
                let a = self.measure_bounds()?;
                self.aabb = Some(a);
                a
            }
        };
        if self.kind == StructureKind::BruteForce {
            // Every particle is every query's candidate: nothing to sort
            // (and one cell of all particles would make the per-cell sort
            // quadratic).
            self.write_params();
            return Ok(());
        }
        let cells = self.fit(&aabb)?;
        self.ensure_cells(cells)?;
        self.params.cells = cells as u32;
        self.write_params();
        let n = self.n;
        let bind = self.bind_group();
        let mut encoder = self.encoder();
        let p = &self.pipelines;
        let s = &self.state;
        self.gpu
            .dispatch_items(&mut encoder, &p.cell_keys, &bind, n);
        let buffers = SortBuffers {
            keys: &s.keys,
            counts: &self.cell_start,
            cursor: &self.cursor,
            order: &s.order,
        };
        self.sort.encode(&self.gpu, &mut encoder, buffers, n, cells);
        // Gather into scratch (acc for vectors, keys for words) and copy back.
        let targets = [
            (&s.pos, 16),
            (&s.vel, 16),
            (&s.half, 16),
            (&s.phase, 4),
            (&s.ids, 4),
        ];
        for (pipeline, (target, size)) in p.gather.iter().zip(targets) {
            self.gpu.dispatch_items(&mut encoder, pipeline, &bind, n);
            let scratch = if size == 16 { &s.acc } else { &s.keys };
            encoder.copy_buffer_to_buffer(scratch, 0, target, 0, (n * size) as u64);
        }
        if self.kind == StructureKind::Buckets {
            let initial = stat::initial();
            self.gpu.queue().write_buffer(
                &self.stats,
                (stat::DROPPED * 4) as u64,
                bytemuck::bytes_of(&initial[stat::DROPPED]),
            );
            self.gpu
                .dispatch_items(&mut encoder, &p.fill_slots, &bind, cells);
        }
        self.gpu.queue().submit([encoder.finish()]);
        if self.kind == StructureKind::Buckets {
            self.dropped = self.read_stats()?[stat::DROPPED] as usize;
        } else {
            self.gpu.wait()?;
        }
        Ok(())
    }

    /// The time-step pass: maxima on the GPU, `dt` and the divergence
    /// checks by the shared `assess`.
    fn time_step(&mut self) -> Result<StepReport, GpuError> {
        let maxima = if self.n == 0 {
            None
        } else {
            self.reset_stats(0..stat::DROPPED);
            let p = &self.pipelines;
            self.run(&[&p.maxima, &p.arg_maxima], self.n)?;
            let s = self.read_stats()?;
            let pick = |value: usize, id: usize, bad: usize| {
                if s[bad] != u32::MAX {
                    (f32::NAN, s[bad])
                } else {
                    (f32::from_bits(s[value]), s[id])
                }
            };
            Some(StepMaxima {
                density_ratio: pick(stat::RATIO, stat::RATIO_ID, stat::BAD_DENSITY),
                acceleration: pick(stat::ACCEL, stat::ACCEL_ID, stat::BAD_ACCEL),
                speed: pick(stat::SPEED, stat::SPEED_ID, stat::BAD_SPEED),
            })
        };
        let report = assess(
            &self.setup,
            self.sound,
            self.clock.step,
            self.clock.time,
            maxima,
        )?;
        self.params.dt = report.dt;
        self.params.started = u32::from(self.clock.started);
        self.write_params();
        Ok(report)
    }

    fn execute(&mut self, pass: Pass, report: &mut Option<StepReport>) -> Result<(), GpuError> {
        // The state is about to change: the last read-back is stale.
        self.cache = None;
        let n = self.n;
        let p = &self.pipelines;
        // The last pass that moves particles also measures their new
        // bounding box: it catches non-finite positions in this step and
        // sizes the next step's grid.
        let moves_last = |this: Pass| {
            let last = if self.clock.passes.contains(&Pass::WallCollision) {
                Pass::WallCollision
            } else {
                Pass::Integrate
            };
            this == last
        };
        match pass {
            Pass::Neighbours => self.build()?,
            Pass::Density => {
                if self.params.pressure_form == 2 {
                    // Positions are fixed for the step: computed with the densities.
                    self.run(&[&p.density, &p.renormalisation], n)?;
                } else {
                    self.run(&[&p.density], n)?;
                }
            }
            Pass::WallDensity => self.run(&[&p.wall_density], n)?,
            Pass::Pressure => self.run(&[&p.pressure], n)?,
            Pass::Forces => self.run(&[&p.forces], n)?,
            Pass::SurfaceTension => self.run(&[&p.surface_tension], n)?,
            Pass::ExternalFields => self.run(&[&p.external_fields], n)?,
            Pass::TimeStep => *report = Some(self.time_step()?),
            Pass::WallPushBack => self.run(&[&p.push_back], n)?,
            Pass::WallPressure => self.run(&[&p.wall_pressure], n)?,
            Pass::WallViscosity => self.run(&[&p.wall_viscosity], n)?,
            Pass::Integrate | Pass::WallCollision => {
                let pipeline = if pass == Pass::Integrate {
                    &p.integrate
                } else {
                    &p.collide
                };
                self.run(&[pipeline], n)?;
                if pass == Pass::Integrate {
                    self.clock.started = true;
                }
                if moves_last(pass) {
                    self.aabb = Some(self.measure_bounds()?);
                }
            }
            Pass::Emit => {
                if let Some(r) = report {
                    self.clock.time = r.time;
                    self.emit()?;
                }
            }
        }
        Ok(())
    }

    /// Reads the state back from the GPU.
    fn read_back(&self) -> Result<Particles, GpuError> {
        let n = self.n;
        let s = &self.state;
        let vectors = |b: &wgpu::Buffer| -> Result<Vec<Vec3>, GpuError> {
            let words = self.gpu.read(b, 4 * n)?;
            Ok(words
                .chunks_exact(4)
                .map(|c| {
                    Vec3::new(
                        f32::from_bits(c[0]),
                        f32::from_bits(c[1]),
                        f32::from_bits(c[2]),
                    )
                })
                .collect())
        };
        let floats = |b: &wgpu::Buffer| -> Result<Vec<f32>, GpuError> {
            Ok(self
                .gpu
                .read(b, n)?
                .into_iter()
                .map(f32::from_bits)
                .collect())
        };
        Ok(Particles {
            positions: vectors(&s.pos)?,
            velocities: vectors(&s.vel)?,
            half_velocities: vectors(&s.half)?,
            densities: floats(&s.rho)?,
            pressures: floats(&s.prs)?,
            accelerations: vectors(&s.acc)?,
            ids: self.gpu.read(&s.ids, n)?,
            phases: self
                .gpu
                .read(&s.phase, n)?
                .into_iter()
                .map(|f| f as u8)
                .collect(),
        })
    }
}

impl From<GpuError> for SolverError {
    fn from(e: GpuError) -> Self {
        match e {
            GpuError::Setup(e) => e,
            other => SolverError::Backend(other.to_string()),
        }
    }
}

impl Backend for GpuBackend {
    fn name(&self) -> &str {
        if self.pass_waits {
            "wgpu"
        } else {
            "wgpu (batched)"
        }
    }

    fn clock(&self) -> &Clock {
        &self.clock
    }

    fn clock_mut(&mut self) -> &mut Clock {
        &mut self.clock
    }

    fn run_pass(&mut self, pass: Pass, report: &mut Option<StepReport>) -> Result<(), SolverError> {
        self.execute(pass, report).map_err(SolverError::from)
    }

    fn len(&self) -> usize {
        self.n
    }

    fn read_state(&mut self) -> Result<&Particles, SolverError> {
        if self.cache.is_none() {
            self.cache = Some(self.read_back()?);
        }
        self.cache
            .as_ref()
            .ok_or_else(|| SolverError::Backend("read-back lost".into()))
    }

    fn dropped(&self) -> usize {
        self.dropped
    }

    fn particle_masses(&self) -> &[f32] {
        &self.masses
    }
}
