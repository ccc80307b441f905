//! Raw scene → validated [`Scene`]: every check points at the offending text.

use std::ops::Range;

use eddy_solvers::eddy_kernels::KernelKind;
use eddy_solvers::{
    BoundaryModel, EquationOfState, FluidParams, ForceField, Integrator, Model, ModelPreset, Plane,
    PressureForce, Setup, SolverError, TimeStep, Walls, boundary,
};
use eddy_spatial::StructureKind;
use glam::Vec3;
use toml::Spanned;

use crate::schema::{RawBlock, RawEos, RawField, RawFluid, RawScene, RawSphere};
use crate::{Format, OutputSpec, Scene, SceneError};

/// Builds errors that point into one source.
struct Ctx<'a> {
    file: &'a str,
    source: &'a str,
}

impl Ctx<'_> {
    fn error(&self, span: Range<usize>, message: impl Into<String>) -> SceneError {
        SceneError::at(self.file, self.source, span, message)
    }

    fn positive(&self, name: &str, v: &Spanned<f32>) -> Result<f32, SceneError> {
        let x = *v.get_ref();
        if x.is_finite() && x > 0.0 {
            Ok(x)
        } else {
            Err(self.error(
                v.span(),
                format!("{name} must be a finite number greater than zero, not {x}"),
            ))
        }
    }

    /// A solver's verdict on a value read from this file: an
    /// `InvalidParameter { name, .. }` points at the key `name` came from
    /// (`keys`: solver parameter names and the spans of their keys), any
    /// other error, or a name not in `keys`, at `fallback`. The solver's
    /// own checks are the only ones: the scene does not repeat them.
    fn solver_error(
        &self,
        e: &SolverError,
        keys: &[(&str, Option<Range<usize>>)],
        fallback: Range<usize>,
    ) -> SceneError {
        let span = match e {
            SolverError::InvalidParameter { name, .. } => keys
                .iter()
                .find(|(key, span)| key == name && span.is_some())
                .and_then(|(_, span)| span.clone()),
            _ => None,
        };
        self.error(span.unwrap_or(fallback), e.to_string())
    }

    fn choice<T: Copy>(
        &self,
        what: &str,
        v: &Spanned<String>,
        options: &[(&str, T)],
    ) -> Result<T, SceneError> {
        options
            .iter()
            .find(|(name, _)| *name == v.get_ref())
            .map(|(_, t)| *t)
            .ok_or_else(|| {
                let names: Vec<&str> = options.iter().map(|(n, _)| *n).collect();
                self.error(
                    v.span(),
                    format!(
                        "unknown {what} `{}`; expected one of: {}",
                        v.get_ref(),
                        names.join(", ")
                    ),
                )
            })
    }
}

fn vec3(v: [f32; 3]) -> Vec3 {
    Vec3::from_array(v)
}

/// Lattice points of spacing `dx`, cell-centred from `min`, inside `[min, max]`.
fn fill_block(block: &RawBlock, dx: f32) -> Vec<Vec3> {
    let (min, max) = (vec3(block.min), vec3(block.max));
    let counts = ((max - min) / dx).floor().max(Vec3::ZERO);
    eddy_spatial::samples::lattice_block(
        [counts.x as usize, counts.y as usize, counts.z as usize],
        dx,
        min,
    )
}

/// Lattice points of spacing `dx` inside the sphere.
fn fill_sphere(sphere: &RawSphere, dx: f32) -> Vec<Vec3> {
    let c = vec3(sphere.centre);
    let r = sphere.radius;
    let corner = c - Vec3::splat(r);
    let n = (2.0 * r / dx).floor() as usize;
    eddy_spatial::samples::lattice_block([n, n, n], dx, corner)
        .into_iter()
        .filter(|p| p.distance_squared(c) <= r * r)
        .collect()
}

/// The most particles a scene may make (a typo in a spacing should fail
/// here, not exhaust memory).
const MAX_PARTICLES: usize = 50_000_000;

/// A fluid's parameters from its table.
/// `preset` gives the pressure force where the table names none.
fn fluid_params(
    ctx: &Ctx<'_>,
    f: &RawFluid,
    table: Range<usize>,
    preset: ModelPreset,
) -> Result<FluidParams, SceneError> {
    // The solver's defaults (water at this spacing) and the preset's
    // pressure force, then the keys given.
    let mut fluid = FluidParams::water(*f.spacing.get_ref());
    fluid.pressure_force = preset.pressure_force();
    let set = |key: &Option<Spanned<f32>>, value: &mut f32| {
        if let Some(v) = key {
            *value = *v.get_ref();
        }
    };
    set(&f.h, &mut fluid.h);
    set(&f.rest_density, &mut fluid.rest_density);
    set(&f.viscosity, &mut fluid.viscosity);
    set(&f.surface_tension, &mut fluid.surface_tension);
    set(&f.surface_threshold, &mut fluid.surface_threshold);
    if let Some(e) = &f.eos {
        fluid.eos = match *e.get_ref() {
            RawEos::Linear { stiffness } => EquationOfState::Linear { stiffness },
            RawEos::Tait {
                speed_of_sound,
                gamma,
            } => EquationOfState::Tait {
                speed_of_sound,
                gamma: gamma.unwrap_or(7.0),
            },
        };
    }
    if let Some(c) = f.clamp_negative_pressure {
        fluid.clamp_negative_pressure = c;
    }
    if let Some(v) = &f.pressure_force {
        fluid.pressure_force = ctx.choice(
            "pressure force",
            v,
            &PressureForce::ALL.map(|f| (f.name(), f)),
        )?;
    }
    let span = |key: &Option<Spanned<f32>>| key.as_ref().map(Spanned::span);
    let eos = f.eos.as_ref().map(Spanned::span);
    let h = span(&f.h).or(Some(f.spacing.span()));
    fluid.validate().map_err(|e| {
        ctx.solver_error(
            &e,
            &[
                ("spacing", Some(f.spacing.span())),
                ("h", h.clone()),
                ("h / spacing", h.clone()),
                ("rest_density", span(&f.rest_density)),
                ("viscosity", span(&f.viscosity)),
                ("surface_tension", span(&f.surface_tension)),
                ("surface_threshold", span(&f.surface_threshold)),
                ("stiffness", eos.clone()),
                ("speed_of_sound", eos.clone()),
                ("gamma", eos.clone()),
            ],
            table.clone(),
        )
    })?;
    Ok(fluid)
}

/// Fills a fluid's blocks and spheres with particles.
fn fill(
    ctx: &Ctx<'_>,
    f: &RawFluid,
    spacing: f32,
    inside: &dyn Fn(Vec3, Vec3) -> bool,
    positions: &mut Vec<Vec3>,
    velocities: &mut Vec<Vec3>,
) -> Result<(), SceneError> {
    for block in &f.blocks {
        let b = block.get_ref();
        let (lo, hi) = (vec3(b.min), vec3(b.max));
        if !(lo.is_finite() && hi.is_finite() && vec3(b.velocity).is_finite()) {
            return Err(ctx.error(
                block.span(),
                "a block's min, max and velocity must be finite numbers",
            ));
        }
        if !lo.cmplt(hi).all() {
            return Err(ctx.error(
                block.span(),
                format!("the block's min {lo} must be below its max {hi} on every axis"),
            ));
        }
        if !inside(lo, hi) {
            return Err(ctx.error(
                block.span(),
                format!("the block [{lo}, {hi}] is not inside the tank"),
            ));
        }
        if (hi - lo).min_element() < spacing {
            return Err(ctx.error(
                block.span(),
                format!("the block is thinner than one spacing ({spacing}) on some axis: it would hold no particles"),
            ));
        }
        let count = ((hi - lo) / spacing).floor().as_dvec3();
        if count.x * count.y * count.z > MAX_PARTICLES as f64 {
            return Err(ctx.error(block.span(), format!("the block would hold more than {MAX_PARTICLES} particles; is the spacing too small?")));
        }
        let filled = fill_block(b, spacing);
        velocities.extend(std::iter::repeat_n(vec3(b.velocity), filled.len()));
        positions.extend(filled);
    }
    for sphere in &f.spheres {
        let s = sphere.get_ref();
        let c = vec3(s.centre);
        if !(c.is_finite()
            && s.radius.is_finite()
            && s.radius > 0.0
            && vec3(s.velocity).is_finite())
        {
            return Err(ctx.error(
                sphere.span(),
                "a sphere needs a finite centre and velocity and a radius greater than zero",
            ));
        }
        if s.radius < spacing {
            return Err(ctx.error(sphere.span(), format!("the sphere's radius {} is below the spacing {spacing}: it would hold no particles", s.radius)));
        }
        if (2.0 * s.radius / spacing).powi(3) > MAX_PARTICLES as f32 {
            return Err(ctx.error(sphere.span(), format!("the sphere would hold more than {MAX_PARTICLES} particles; is the spacing too small?")));
        }
        if !inside(c - Vec3::splat(s.radius), c + Vec3::splat(s.radius)) {
            return Err(ctx.error(sphere.span(), "the sphere is not inside the tank"));
        }
        let filled = fill_sphere(s, spacing);
        velocities.extend(std::iter::repeat_n(vec3(s.velocity), filled.len()));
        positions.extend(filled);
    }
    Ok(())
}

pub(crate) fn build(raw: RawScene, file: &str, source: &str) -> Result<Scene, SceneError> {
    let ctx = Ctx { file, source };
    let fluid_span = raw.fluid.span();
    let f = raw.fluid.into_inner();

    let sim = &raw.simulation;
    let preset = match &sim.model {
        Some(v) => ctx.choice("model preset", v, &ModelPreset::ALL.map(|p| (p.name(), p)))?,
        None => ModelPreset::default(),
    };
    let kernel = |v: &Option<Spanned<String>>, what: &str, default: KernelKind| match v {
        Some(v) => ctx.choice(what, v, &KernelKind::ALL.map(|k| (k.name(), k))),
        None => Ok(default),
    };
    let model = Model {
        density_kernel: kernel(
            &sim.density_kernel,
            "density kernel",
            preset.model().density_kernel,
        )?,
        gradient_kernel: kernel(
            &sim.gradient_kernel,
            "gradient kernel",
            preset.model().gradient_kernel,
        )?,
    };
    let fluid = fluid_params(&ctx, &f, fluid_span.clone(), preset)?;
    let spacing = fluid.spacing;

    // The tank, if any: blocks and spheres must lie inside it.
    let tank = match &raw.tank {
        Some(t) => {
            let (min, max) = (vec3(t.get_ref().min), vec3(t.get_ref().max));
            if !(min.is_finite() && max.is_finite() && min.cmplt(max).all()) {
                return Err(ctx.error(
                    t.span(),
                    format!("the tank's min {min} must be below its max {max} on every axis"),
                ));
            }
            Some((min, max, t))
        }
        None => None,
    };
    let inside = |lo: Vec3, hi: Vec3| {
        tank.as_ref()
            .is_none_or(|(min, max, _)| lo.cmpge(*min).all() && hi.cmple(*max).all())
    };

    let mut positions = Vec::new();
    let mut velocities = Vec::new();
    fill(&ctx, &f, spacing, &inside, &mut positions, &mut velocities)?;
    let mut phases = vec![0u8; positions.len()];
    let mut names = vec![f.name.clone()];
    let mut more_fluids = Vec::new();
    for (k, extra) in raw.fluids.iter().enumerate() {
        let e = extra.get_ref();
        let params = fluid_params(&ctx, e, extra.span(), preset)?;
        if params.spacing != spacing || params.h != fluid.h {
            return Err(ctx.error(
                extra.span(),
                format!(
                    "every fluid needs the first fluid's spacing ({spacing}) and h ({}): one neighbour structure serves them all",
                    fluid.h
                ),
            ));
        }
        if k + 2 > 256 {
            return Err(ctx.error(extra.span(), "at most 256 fluids"));
        }
        fill(&ctx, e, spacing, &inside, &mut positions, &mut velocities)?;
        phases.resize(positions.len(), (k + 1) as u8);
        more_fluids.push(params);
        names.push(e.name.clone());
    }
    let mut emitters = Vec::new();
    for emitter in &raw.emitters {
        let e = emitter.get_ref();
        let (position, direction) = (vec3(e.position), vec3(e.direction));
        let ok = position.is_finite()
            && direction.is_finite()
            && direction.length() > 1e-6
            && e.speed.is_finite()
            && e.speed > 0.0
            && e.radius.is_finite()
            && e.radius >= 0.5 * spacing
            && e.start.is_none_or(|s| s.is_finite() && s >= 0.0)
            && e.duration.is_none_or(|d| d > 0.0);
        if !ok {
            return Err(ctx.error(
                emitter.span(),
                format!(
                    "an emitter needs a finite position, a non-zero direction, a speed above zero, a radius of at least \
                     half the spacing ({}), a start of zero or more and a duration above zero",
                    0.5 * spacing
                ),
            ));
        }
        let phase = match &e.fluid {
            None => 0,
            Some(name) => match names
                .iter()
                .position(|n| n.as_deref() == Some(name.get_ref().as_str()))
            {
                Some(k) => k as u8,
                None => {
                    let known: Vec<&str> = names.iter().flatten().map(String::as_str).collect();
                    return Err(ctx.error(
                        name.span(),
                        format!(
                            "no fluid named `{}`; the fluids are named: {}",
                            name.get_ref(),
                            known.join(", ")
                        ),
                    ));
                }
            },
        };
        let direction = direction.normalize();
        // The jet must start inside the tank and point into it.
        let ahead = position + direction * (2.0 * spacing);
        if !inside(position, position) || !inside(ahead, ahead) {
            return Err(ctx.error(
                emitter.span(),
                "the emitter is outside the tank or points out of it",
            ));
        }
        emitters.push(eddy_solvers::Emitter {
            position,
            direction,
            speed: e.speed,
            radius: e.radius,
            start: e.start.unwrap_or(0.0),
            duration: e.duration.unwrap_or(f32::INFINITY),
            phase,
        });
    }
    if positions.is_empty() && emitters.is_empty() {
        return Err(ctx.error(
            fluid_span,
            "the scene has no fluid: add a [[fluid.blocks]] (min, max), [[fluid.spheres]] (centre, radius) or [[emitters]]",
        ));
    }

    // Walls: the tank's six, plus any planes.
    let mut planes = Vec::new();
    let mut wall_model = BoundaryModel::WallPressure { restitution: 0.0 };
    // Where the first no-slip wall was asked for (they need a viscosity).
    let mut no_slip_span = None;
    if let Some((min, max, t)) = &tank {
        let t = t.get_ref();
        planes.extend(
            boundary::tank(*min, *max)
                .into_iter()
                .map(|p| p.with_no_slip(no_slip(&t.no_slip))),
        );
        let restitution = t.restitution.as_ref().map_or(0.0, |r| *r.get_ref());
        wall_model = BoundaryModel::WallPressure { restitution };
        if let Some(n) = t.no_slip.as_ref().filter(|n| *n.get_ref()) {
            no_slip_span.get_or_insert(n.span());
        }
        if let Some(b) = &t.boundary {
            let models = [
                BoundaryModel::WallPressure { restitution },
                BoundaryModel::Harada {
                    push_distance: 0.5 * spacing,
                },
                BoundaryModel::Muller { restitution },
            ];
            wall_model = ctx.choice("boundary model", b, &models.map(|m| (m.name(), m)))?;
        }
    }
    for wall in &raw.walls {
        let w = wall.get_ref();
        let (point, normal) = (vec3(w.point), vec3(w.normal));
        if !(point.is_finite() && normal.is_finite() && normal.length() > 1e-6) {
            return Err(ctx.error(
                wall.span(),
                "a wall needs a finite point and a non-zero normal",
            ));
        }
        planes.push(Plane::new(point, normal).with_no_slip(no_slip(&w.no_slip)));
        if let Some(n) = w.no_slip.as_ref().filter(|n| *n.get_ref()) {
            no_slip_span.get_or_insert(n.span());
        }
    }

    let mut fields = Vec::new();
    for field in &raw.fields {
        fields.push(match *field.get_ref() {
            RawField::Uniform { acceleration } if vec3(acceleration).is_finite() => {
                ForceField::Uniform { acceleration: vec3(acceleration) }
            }
            RawField::Vortex { centre, axis, strength, radius }
                if vec3(centre).is_finite() && vec3(axis).length() > 1e-6 && strength.is_finite() && radius > 0.0 =>
            {
                ForceField::Vortex { centre: vec3(centre), axis: vec3(axis).normalize(), strength, radius }
            }
            _ => {
                return Err(ctx.error(
                    field.span(),
                    "a field needs finite values (a vortex: a non-zero axis and a radius greater than zero)",
                ));
            }
        });
    }

    let integrator = match &sim.integrator {
        Some(v) => ctx.choice("integrator", v, &Integrator::ALL.map(|i| (i.name(), i)))?,
        None => Integrator::default(),
    };
    let adaptive = match &sim.time_step {
        Some(v) => ctx.choice(
            "time step policy",
            v,
            &[("fixed", false), ("adaptive", true)],
        )?,
        None => sim.dt.is_none(),
    };
    let value =
        |key: &Option<Spanned<f32>>, default: f32| key.as_ref().map_or(default, |v| *v.get_ref());
    let time_step = if adaptive {
        TimeStep::Adaptive {
            cfl: value(&sim.cfl, TimeStep::DEFAULT_CFL),
            max_dt: value(&sim.max_dt, TimeStep::DEFAULT_MAX_DT),
        }
    } else {
        match &sim.dt {
            Some(dt) => TimeStep::Fixed(*dt.get_ref()),
            None => {
                let span = sim.time_step.as_ref().map_or(0..0, Spanned::span);
                return Err(ctx.error(
                    span,
                    "a fixed time step needs `dt` (seconds) in [simulation]",
                ));
            }
        }
    };
    let neighbours = match &sim.neighbours {
        Some(v) => ctx.choice(
            "neighbour structure",
            v,
            &StructureKind::ALL.map(|k| (k.name(), k)),
        )?,
        None => StructureKind::Uniform,
    };
    let gravity = sim.gravity.map_or(Vec3::new(0.0, -9.81, 0.0), vec3);
    if !gravity.is_finite() {
        return Err(ctx.error(0..0, "gravity must be finite"));
    }
    let mut setup = Setup::new(fluid, positions);
    setup.velocities = velocities;
    setup.more_fluids = more_fluids;
    setup.phases = phases;
    setup.gravity = gravity;
    setup.walls = Walls::new(planes, wall_model);
    setup.model = model;
    setup.fields = fields;
    setup.emitters = emitters;
    setup.integrator = integrator;
    setup.time_step = time_step;
    setup.neighbours = neighbours;
    if let Some(every) = sim.sort_every {
        setup.sort_every = every;
    }
    setup.neighbour_skin = value(&sim.neighbour_skin, setup.neighbour_skin);
    setup.limits.max_density_ratio = value(&sim.max_density_ratio, setup.limits.max_density_ratio);
    setup.limits.max_cfl = value(&sim.max_cfl, setup.limits.max_cfl);
    // The solver's own checks, each error at the key it is about.
    let span = |key: &Option<Spanned<f32>>| key.as_ref().map(Spanned::span);
    let restitution = raw
        .tank
        .as_ref()
        .and_then(|t| t.get_ref().restitution.as_ref().map(Spanned::span));
    setup.validate().map_err(|e| {
        ctx.solver_error(
            &e,
            &[
                ("dt", span(&sim.dt)),
                ("cfl", span(&sim.cfl)),
                ("max_dt", span(&sim.max_dt)),
                ("neighbour_skin", span(&sim.neighbour_skin)),
                ("max_density_ratio", span(&sim.max_density_ratio)),
                ("max_cfl", span(&sim.max_cfl)),
                ("restitution", restitution),
                ("no_slip", no_slip_span.clone()),
            ],
            fluid_span.clone(),
        )
    })?;

    let out = &raw.output;
    let frames = match &out.frames {
        Some(v) if *v.get_ref() == 0 => {
            return Err(ctx.error(v.span(), "frames must be at least 1"));
        }
        Some(v) => *v.get_ref(),
        None => 100,
    };
    let frame_time = match &out.frame_time {
        Some(v) => ctx.positive("frame_time", v)?,
        None => 1.0 / 60.0,
    };
    let formats = match &out.formats {
        Some(list) => list
            .iter()
            .map(|v| {
                ctx.choice(
                    "output format",
                    v,
                    &[
                        ("vtk", Format::Vtk),
                        ("ply", Format::Ply),
                        ("csv", Format::Csv),
                    ],
                )
            })
            .collect::<Result<Vec<_>, _>>()?,
        None => vec![Format::Vtk, Format::Csv],
    };
    let checkpoint_every = match &out.checkpoint_every {
        Some(v) if *v.get_ref() == 0 => {
            return Err(ctx.error(v.span(), "checkpoint_every must be at least 1 (frames)"));
        }
        Some(v) => *v.get_ref(),
        None => 1,
    };
    Ok(Scene {
        name: raw
            .name
            .unwrap_or_else(|| file.trim_end_matches(".toml").to_owned()),
        description: raw.description.unwrap_or_default(),
        setup,
        output: OutputSpec {
            frames,
            frame_time,
            formats,
            checkpoint_every,
        },
    })
}

/// A wall's `no_slip` key (absent: free slip).
fn no_slip(key: &Option<Spanned<bool>>) -> bool {
    key.as_ref().is_some_and(|n| *n.get_ref())
}
