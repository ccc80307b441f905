//! From a setup to the GPU: parameters, constant buffers, pipelines and
//! the particle buffers.

use super::resources::constant;
use super::*;
use eddy_solvers::{FluidParams, Plane};

impl GpuBackend {
    /// The backend of a validated `setup`, its buffers holding `particles`,
    /// at `clock`.
    pub(super) fn with_particles(
        setup: Setup,
        gpu: GpuContext,
        particles: &Particles,
        clock: Clock,
    ) -> Result<Self, GpuError> {
        if !setup.neighbours.on_gpu() {
            return Err(GpuError::NotOnGpu(setup.neighbours));
        }
        let limits = gpu.device().limits();
        let needed = Pipelines::storage_buffers(setup.neighbours.name());
        if limits.max_storage_buffers_per_shader_stage < needed {
            return Err(GpuError::Device(format!(
                "the SPH passes bind up to {needed} storage buffers a stage with the {} structure; adapter {} allows {}",
                setup.neighbours.name(),
                gpu.adapter_name(),
                limits.max_storage_buffers_per_shader_stage
            )));
        }
        Self::check_particles(&gpu, particles.len())?;
        Self::check_loop_limit(&gpu, &setup, particles.len())?;
        let planes = setup.walls.planes.len();
        if matches!(setup.walls.model, BoundaryModel::Mirror { .. })
            && planes > crate::context::MIRROR_PLANES
        {
            return Err(GpuError::TooManyMirrors {
                planes,
                max: crate::context::MIRROR_PLANES,
            });
        }
        // As the CPU structures refuse them, before anything is uploaded.
        if let Some(index) = particles.positions.iter().position(|p| !p.is_finite()) {
            let p = particles.positions[index];
            let (x, y, z) = (p.x, p.y, p.z);
            return Err(SpatialError::NonFinitePosition { index, x, y, z }.into());
        }
        let fluids = setup.fluids();
        let masses = setup.particle_masses();
        let kind = setup.neighbours;
        let sound = setup.max_speed_of_sound();
        let model = setup.model;
        let kernels = eddy_solvers::physics::Kernels::new(setup.h, model)?;
        let (poly6, viscosity) = (kernels.poly6.scales(), kernels.viscosity.scales());
        let density = eddy_solvers::with_kernel!(kernels, model.density_kernel, k => k.scales());
        let gradient = eddy_solvers::with_kernel!(kernels, model.gradient_kernel, k => k.scales());
        let (table_values, table_step, table_len) = wall_tables(&setup, masses[0])?;
        let restitution = setup.walls.model.collision_restitution().unwrap_or(0.0);
        let push_distance = match setup.walls.model {
            BoundaryModel::Harada { push_distance } => push_distance,
            _ => 0.0,
        };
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
            h: setup.h,
            h2: poly6.h2,
            inv_h: poly6.inv_h,
            inv_h2: poly6.inv_h2,
            poly6_value: poly6.value,
            poly6_curvature: poly6.curvature,
            gradient_curvature: gradient.curvature,
            viscosity_curvature: viscosity.curvature,
            dt: 0.0,
            integrator: layout::code::integrator(setup.integrator),
            started: u32::from(clock.started),
            any_viscosity: u32::from(fluids.iter().any(|f| f.viscosity > 0.0)),
            restitution,
            push_distance,
            table_step,
            table_len: table_len as u32,
            density_value: density.value,
            periodic: periodic_axes(&setup),
            // Set each step with `dt` (`GpuBackend::time_step`).
            shift_scale: 0.0,
            shift_inv_w_dx: eddy_solvers::with_kernel!(kernels, model.gradient_kernel, k => {
                // Profiles are 1 at 0, so W(0)/W(dx) is 1/profile(dx).
                k.value_r2(0.0) / k.value_r2(setup.spacing * setup.spacing)
            }),
            pad: 0,
            box_min: setup
                .periodic
                .map_or([0.0; 4], |b| b.min().extend(0.0).to_array()),
            box_size: setup
                .periodic
                .map_or([0.0; 4], |b| b.size().extend(0.0).to_array()),
        };
        let fluid_data = fluid_data(&fluids, &masses);
        let planes = plane_data(&setup.walls.planes);
        let fields = field_data(&setup.fields);

        let pipelines = Pipelines::new(&gpu, kind.name(), model);
        let params_buffer = gpu
            .device()
            .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("params"),
                contents: bytemuck::bytes_of(&params),
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            });
        let state = State::new(&gpu, particles.len().max(1));
        let (uniform, storage) = (wgpu::BufferUsages::UNIFORM, wgpu::BufferUsages::STORAGE);
        let mut sim = GpuBackend {
            // A uniform of all MAX_FLUIDS entries, as the shaders declare it.
            fluids: constant(
                &gpu,
                "fluids",
                bytemuck::cast_slice(&fluid_data),
                eddy_solvers::MAX_FLUIDS * std::mem::size_of::<layout::Fluid>(),
                uniform,
            ),
            planes: constant(&gpu, "planes", bytemuck::cast_slice(&planes), 0, storage),
            fields: constant(&gpu, "fields", bytemuck::cast_slice(&fields), 0, storage),
            table: constant(
                &gpu,
                "wall table",
                bytemuck::cast_slice(&table_values),
                0,
                storage,
            ),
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
}

/// Both wall tables in one buffer: Harada's `Z` (zeros where the model
/// adds no wall density), then the no-slip `V` where any wall is
/// no-slip; both have `table_len` entries and the same step. Returns the
/// values, the step and `table_len`.
fn wall_tables(setup: &Setup, mass: f32) -> Result<(Vec<f32>, f32, usize), SolverError> {
    let table = setup.wall_table(mass)?;
    let no_slip = setup.no_slip_table(mass)?;
    let mut values: Vec<f32> = table.as_ref().map_or(Vec::new(), |t| t.values().to_vec());
    let mut step = table.as_ref().map_or(1.0, |t| t.step());
    if let Some(v) = &no_slip {
        if values.is_empty() {
            values = vec![0.0; v.values().len()];
        }
        values.extend_from_slice(v.values());
        step = v.step();
    }
    let len = no_slip.as_ref().map_or(values.len(), |v| v.values().len());
    Ok((values, step, len))
}

/// Each fluid as the shaders read it, with its particle mass.
fn fluid_data(fluids: &[FluidParams], masses: &[f32]) -> Vec<layout::Fluid> {
    fluids
        .iter()
        .zip(masses)
        .map(|(f, &mass)| {
            let eos = layout::code::eos(f.eos);
            let (stiffness, gamma) = match f.eos {
                EquationOfState::Linear { stiffness } => (stiffness, 1.0),
                EquationOfState::Tait {
                    speed_of_sound,
                    gamma,
                } => (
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
                background_pressure: f.background_pressure,
                pad: [0; 2],
            }
        })
        .collect()
}

/// The walls as the shaders read them (`point.w`: 1 for a no-slip wall,
/// which the wall viscosity pass reads).
fn plane_data(planes: &[Plane]) -> Vec<layout::Plane> {
    planes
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
        .collect()
}

/// The force fields as the shaders read them.
fn field_data(fields: &[ForceField]) -> Vec<layout::Field> {
    fields
        .iter()
        .map(|f| match *f {
            ForceField::Uniform { acceleration } => layout::Field {
                kind: layout::code::FIELD_UNIFORM,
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
                kind: layout::code::FIELD_VORTEX,
                strength,
                radius,
                pad: 0,
                a: centre.extend(0.0).to_array(),
                b: axis.extend(0.0).to_array(),
            },
        })
        .collect()
}

/// The periodic box's axes as `Params::periodic`'s bits (0: open space).
fn periodic_axes(setup: &Setup) -> u32 {
    setup.periodic.map_or(0, |b| {
        b.axes()
            .into_iter()
            .enumerate()
            .map(|(a, on)| u32::from(on) << a)
            .sum()
    })
}
