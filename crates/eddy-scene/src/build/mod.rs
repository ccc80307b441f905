//! Raw scene → validated [`Scene`]: every check points at the offending text.

use std::ops::Range;
use std::path::Path;

use eddy_solvers::eddy_kernels::KernelKind;
use eddy_solvers::{
    BoundaryModel, DensityForm, EquationOfState, FluidParams, ForceField, Integrator, Model,
    ModelPreset, Particles, Plane, PressureForce, Setup, SolverError, TimeStep, ViscousForm, Walls,
};
use eddy_spatial::{PeriodicBox, StructureKind};
use glam::Vec3;
use toml::Spanned;

use crate::schema::{
    RawBlock, RawEmitter, RawEos, RawField, RawFluid, RawOutput, RawScene, RawSimulation,
    RawSphere, RawTank, RawWall, Vector,
};
use crate::{Format, OutputSpec, Scene, SceneError};

mod fluid;
mod tables;

use fluid::{fill, fluid_params, over_budget, resolution_of};
use tables::{emitters_of, fields_of, model_of, output_of, periodic_of, walls_of};

/// Builds errors that point into one source.
struct Ctx<'a> {
    file: &'a str,
    source: &'a str,
}

impl Ctx<'_> {
    fn error(&self, span: Range<usize>, message: impl Into<String>) -> SceneError {
        SceneError::at(self.file, self.source, span, message)
    }

    fn positive<T: Copy + Into<f64> + std::fmt::Display>(
        &self,
        name: &str,
        v: &Spanned<T>,
    ) -> Result<T, SceneError> {
        let x = *v.get_ref();
        let value: f64 = x.into();
        if value.is_finite() && value > 0.0 {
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
        let key = |name: &str| {
            keys.iter()
                .find(|(key, span)| *key == name && span.is_some())
                .and_then(|(_, span)| span.clone())
        };
        let span = match e {
            SolverError::InvalidParameter { name, .. } => key(name),
            // A structure that does not fit the particles.
            SolverError::Spatial(_) => key("neighbours"),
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
                let hint = crate::suggest::closest(v.get_ref(), names.iter().copied())
                    .map_or(String::new(), |best| format!("; did you mean `{best}`?"));
                self.error(
                    v.span(),
                    format!(
                        "unknown {what} `{}`; expected one of: {}{hint}",
                        v.get_ref(),
                        names.join(", ")
                    ),
                )
            })
    }
}

fn vec3(v: Vector) -> Vec3 {
    Vec3::from_array(v.0)
}

/// The longest scene name: it names the output folder and the `.pvd`.
const MAX_NAME: usize = 64;

/// The scene's name: the `name` key, or the file's stem. It names files
/// in the output folder, so it must be a plain file name: letters, digits,
/// `-`, `_` and `.`, not starting with `.`, at most [`MAX_NAME`] long.
fn name_of(
    ctx: &Ctx<'_>,
    name: Option<&Spanned<String>>,
    file: &str,
) -> Result<String, SceneError> {
    let (value, span) = match name {
        Some(n) => (n.get_ref().clone(), n.span()),
        None => (
            Path::new(file)
                .file_stem()
                .map_or_else(|| "scene".to_owned(), |s| s.to_string_lossy().into_owned()),
            0..0,
        ),
    };
    let plain = value
        .chars()
        .all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.'));
    if value.is_empty() || value.len() > MAX_NAME || !plain || value.starts_with('.') {
        let what = if name.is_some() {
            "the scene's `name`"
        } else {
            "the scene file's name (used as the scene's name; set `name` to choose another)"
        };
        return Err(ctx.error(
            span,
            format!(
                "{what} {value:?} cannot name output files: use 1 to {MAX_NAME} letters, digits, `-`, `_` or `.`, not starting with `.`"
            ),
        ));
    }
    Ok(value)
}

/// The most particles a scene may make, at the start and from its
/// emitters together (a typo in a spacing should fail here, not exhaust
/// memory).
pub const MAX_PARTICLES: usize = 50_000_000;

/// The most steps a run may need by the estimate of [`estimated_steps`]:
/// a typo in `frame_time` or `dt` should fail at once, not run for years.
pub const MAX_STEPS: f64 = 1e9;

/// The fewest steps a run of `run_time` seconds can take: at the longest
/// step its time-step policy allows (fixed `dt`, or `max_dt`, the CFL
/// limit at rest and the viscous limit).
pub fn estimated_steps(setup: &Setup, run_time: f64) -> f64 {
    let c = setup.max_speed_of_sound();
    let nu = setup.viscous_diffusivity();
    let dt = setup.time_step.choose(setup.h, c, 0.0, 0.0, nu);
    run_time / f64::from(dt)
}

/// About how many particles the emitters bring in `run_time` seconds:
/// each layer's disc (π r² / spacing²) times the layers due.
fn estimated_emission(setup: &Setup, run_time: f64) -> f64 {
    let dx = f64::from(setup.spacing);
    setup
        .emitters
        .iter()
        .map(|e| {
            let r = f64::from(e.radius);
            let disc = std::f64::consts::PI * (r / dx + 0.5).powi(2);
            let active = (run_time - f64::from(e.start)).clamp(0.0, f64::from(e.duration));
            disc * (active * f64::from(e.speed) / dx).ceil()
        })
        .sum()
}

/// The weakly compressible model holds density errors to about a percent
/// only where the speed of sound is well above the flow's (Mach below
/// 0.1 to 0.3). A start faster than a third of `c` is a warning (density
/// errors of several percent); one past ten times `c` is refused.
fn mach(
    ctx: &Ctx<'_>,
    setup: &Setup,
    particles: &Particles,
    span: Range<usize>,
) -> Result<Vec<String>, SceneError> {
    let c = f64::from(setup.max_speed_of_sound());
    // In f64: a speed of 1e20 has a square f32 cannot hold.
    let fastest = particles
        .velocities
        .iter()
        .map(|v| v.as_dvec3().length())
        .chain(setup.emitters.iter().map(|e| f64::from(e.speed)))
        .fold(0.0f64, f64::max);
    let mach = fastest / c;
    if mach.is_nan() || mach > 10.0 {
        return Err(ctx.error(
            span,
            format!(
                "the fastest particle starts at {fastest:.3e} m/s, Mach {mach:.3e} against the speed of sound c = {c} m/s: far outside what a weakly compressible model can follow; raise `speed_of_sound` or lower the speed"
            ),
        ));
    }
    Ok(if mach > 1.0 / 3.0 {
        vec![format!(
            "the fastest particle starts at {fastest} m/s, Mach {mach:.2} against the speed of sound c = {c} m/s: density errors will exceed a few percent (the weakly compressible model wants c ≥ 10 |v|); raise `speed_of_sound`"
        )]
    } else {
        Vec::new()
    })
}

/// Refuses keys the scene's other choices make meaningless, so none is
/// silently ignored: `dt` with the adaptive policy, `cfl` or `max_dt` with
/// a fixed step, `restitution` with Harada walls (which push back instead),
/// `neighbour_skin` with buckets (which keep no lists).
fn conflicts(
    ctx: &Ctx<'_>,
    sim: &RawSimulation,
    tank: Option<&Spanned<RawTank>>,
    setup: &Setup,
) -> Result<(), SceneError> {
    let refuse = |key: &Option<Spanned<f32>>, why: &str| match key {
        Some(v) => Err(ctx.error(v.span(), why.to_owned())),
        None => Ok(()),
    };
    match setup.time_step {
        TimeStep::Adaptive { .. } => refuse(
            &sim.dt,
            "`dt` is for time_step = \"fixed\"; the adaptive policy chooses dt from `cfl` and `max_dt` (drop `dt`, or set time_step = \"fixed\")",
        )?,
        TimeStep::Fixed(_) => {
            let why =
                "`cfl` and `max_dt` are for time_step = \"adaptive\"; a fixed step uses `dt` alone";
            refuse(&sim.cfl, why)?;
            refuse(&sim.max_dt, why)?;
        }
    }
    if setup.walls.model.collision_restitution().is_none()
        && let Some(r) = tank.and_then(|t| t.get_ref().restitution.as_ref())
    {
        return Err(ctx.error(
            r.span(),
            "Harada walls push particles back and have no `restitution` (it is for \"wall-pressure\", \"mirror\" and \"muller\" walls)",
        ));
    }
    if setup.neighbours == StructureKind::Buckets {
        refuse(
            &sim.neighbour_skin,
            "buckets keep no Verlet lists, so `neighbour_skin` would do nothing: drop it, or choose another structure",
        )?;
    }
    Ok(())
}

/// Refuses particles on the far side of a wall (`[[walls]]`; the tank's
/// walls hold every block by the inside check): they would be pushed
/// through it, or leak away.
fn behind_walls(
    ctx: &Ctx<'_>,
    setup: &Setup,
    positions: &[Vec3],
    raw_walls: &[Spanned<RawWall>],
) -> Result<(), SceneError> {
    let tank_walls = setup.walls.planes.len().saturating_sub(raw_walls.len());
    for (wall, plane) in raw_walls.iter().zip(&setup.walls.planes[tank_walls..]) {
        if let Some(p) = positions
            .iter()
            .find(|&&x| (x - plane.point).dot(plane.normal) < 0.0)
        {
            return Err(ctx.error(
                wall.span(),
                format!(
                    "there is fluid behind this wall (a particle at {p}): the wall's normal points into the fluid, so fill only its side, or turn the normal round"
                ),
            ));
        }
    }
    Ok(())
}

pub(crate) fn build(raw: RawScene, file: &str, source: &str) -> Result<Scene, SceneError> {
    let ctx = Ctx { file, source };
    let name = name_of(&ctx, raw.name.as_ref(), file)?;
    let fluid_span = raw.fluid.span();
    let f = raw.fluid.into_inner();

    let sim = &raw.simulation;
    let model = model_of(&ctx, sim)?;
    let (h, spacing) = resolution_of(&ctx, &f)?;
    let fluid = fluid_params(&ctx, &f, fluid_span.clone())?;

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

    if let Some((span, total)) = over_budget(
        std::iter::once(&f).chain(raw.fluids.iter().map(Spanned::get_ref)),
        spacing,
    ) {
        return Err(ctx.error(
            span,
            format!(
                "with this region the scene would hold {total:.3e} particles, more than a scene may make ({MAX_PARTICLES}); is the spacing too small?"
            ),
        ));
    }
    // Every fluid's blocks and spheres, fluid 0 (`[fluid]`) first; the
    // others (`[[fluids]]`) share its resolution.
    let mut particles = Particles::default();
    let mut filled = Vec::new();
    let mut names = Vec::new();
    let mut more_fluids = Vec::new();
    let every_fluid = std::iter::once((&f, fluid_span.clone()))
        .chain(raw.fluids.iter().map(|e| (e.get_ref(), e.span())));
    for (k, (e, span)) in every_fluid.enumerate() {
        if k > 0 {
            more_fluids.push(fluid_params(&ctx, e, span.clone())?);
            if resolution_of(&ctx, e)? != (h, spacing) {
                return Err(ctx.error(
                    span,
                    format!(
                        "every fluid needs the first fluid's spacing ({spacing}) and h ({h}): one neighbour structure serves them all"
                    ),
                ));
            }
            if k + 1 > eddy_solvers::MAX_FLUIDS {
                return Err(ctx.error(span, format!("at most {} fluids", eddy_solvers::MAX_FLUIDS)));
            }
        }
        // Below MAX_FLUIDS = 256 (checked above): a byte.
        let phase = k as u8;
        fill(
            &ctx,
            (e, phase),
            spacing,
            &inside,
            &mut filled,
            &mut particles,
        )?;
        names.push(e.name.clone());
    }
    let emitters = emitters_of(&ctx, &raw.emitters, &names, spacing, &inside)?;
    if particles.is_empty() && emitters.is_empty() {
        return Err(ctx.error(
            fluid_span,
            "the scene has no fluid: add a [[fluid.blocks]] (min, max), [[fluid.spheres]] (centre, radius) or [[emitters]]",
        ));
    }

    let (walls, no_slip_span) = walls_of(&ctx, tank.as_ref(), &raw.walls, spacing)?;
    let periodic = periodic_of(&ctx, tank.as_ref())?;

    let fields = fields_of(&ctx, &raw.fields)?;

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
    let gravity = sim
        .gravity
        .as_ref()
        .map_or(Vec3::new(0.0, -9.81, 0.0), |g| vec3(*g.get_ref()));
    if !gravity.is_finite() {
        let span = sim.gravity.as_ref().map_or(0..0, Spanned::span);
        return Err(ctx.error(span, format!("gravity {gravity} must be finite")));
    }
    let mut setup = Setup::new(fluid, spacing);
    setup.h = h;
    setup.more_fluids = more_fluids;
    setup.gravity = gravity;
    setup.walls = walls;
    setup.periodic = periodic;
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
    setup.particle_shifting = value(&sim.particle_shifting, setup.particle_shifting);
    setup.limits.max_density_ratio = value(&sim.max_density_ratio, setup.limits.max_density_ratio);
    setup.limits.max_energy_gain = sim.max_energy_gain.as_ref().map(|v| *v.get_ref());
    setup.limits.max_cfl = value(&sim.max_cfl, setup.limits.max_cfl);
    // The solver's own checks, each error at the key it is about.
    let span = |key: &Option<Spanned<f32>>| key.as_ref().map(Spanned::span);
    let restitution = raw
        .tank
        .as_ref()
        .and_then(|t| t.get_ref().restitution.as_ref().map(Spanned::span));
    setup.validate(&particles).map_err(|e| {
        ctx.solver_error(
            &e,
            &[
                ("dt", span(&sim.dt)),
                ("cfl", span(&sim.cfl)),
                ("max_dt", span(&sim.max_dt)),
                ("neighbour_skin", span(&sim.neighbour_skin)),
                ("particle_shifting", span(&sim.particle_shifting)),
                ("max_density_ratio", span(&sim.max_density_ratio)),
                ("max_energy_gain", span(&sim.max_energy_gain)),
                ("max_cfl", span(&sim.max_cfl)),
                ("neighbours", sim.neighbours.as_ref().map(Spanned::span)),
                ("restitution", restitution),
                ("no_slip", no_slip_span.clone()),
                (
                    "periodic",
                    raw.tank
                        .as_ref()
                        .and_then(|t| t.get_ref().periodic.as_ref().map(Spanned::span)),
                ),
            ],
            fluid_span.clone(),
        )
    })?;

    let output = output_of(&ctx, &raw.output)?;
    conflicts(&ctx, sim, raw.tank.as_ref(), &setup)?;
    behind_walls(&ctx, &setup, &particles.positions, &raw.walls)?;
    let run_time = f64::from(output.frames) * output.frame_time;
    let emitted = estimated_emission(&setup, run_time);
    if particles.len() as f64 + emitted > MAX_PARTICLES as f64 {
        let span = raw.emitters.first().map_or(0..0, Spanned::span);
        return Err(ctx.error(
            span,
            format!(
                "the emitters would bring about {emitted:.3e} particles in the run's {run_time:.3e} s (frames × frame_time), past what a scene may hold ({MAX_PARTICLES} with the {} it starts with): give them a duration, or a smaller radius or speed",
                particles.len()
            ),
        ));
    }
    let steps = estimated_steps(&setup, run_time);
    if steps > MAX_STEPS {
        let span = raw
            .output
            .frame_time
            .as_ref()
            .map(Spanned::span)
            .or(sim.dt.as_ref().map(Spanned::span))
            .or(sim.max_dt.as_ref().map(Spanned::span))
            .unwrap_or(fluid_span.clone());
        return Err(ctx.error(
            span,
            format!(
                "the run would take at least {steps:.2e} steps ({run_time:.3e} s of frames × frame_time at a dt of at most {:.3e} s), more than {MAX_STEPS:.0e}: fewer or shorter frames, or a longer time step",
                run_time / steps
            ),
        ));
    }
    let warnings = mach(&ctx, &setup, &particles, fluid_span.clone())?;
    Ok(Scene {
        name,
        warnings,
        description: raw.description.unwrap_or_default(),
        setup,
        particles,
        output,
        source: source.to_owned(),
    })
}
