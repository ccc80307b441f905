//! Raw scene → validated [`Scene`]: every check points at the offending text.

use std::ops::Range;
use std::path::Path;

use eddy_solvers::eddy_kernels::KernelKind;
use eddy_solvers::{
    BoundaryModel, EquationOfState, FluidParams, ForceField, Integrator, Model, ModelPreset, Plane,
    PressureForce, Setup, SolverError, TimeStep, Walls,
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

use fluid::{fill, fluid_params, resolution_of};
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

/// The most particles a scene may make (a typo in a spacing should fail
/// here, not exhaust memory).
const MAX_PARTICLES: usize = 50_000_000;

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

    let mut positions = Vec::new();
    let mut velocities = Vec::new();
    fill(&ctx, &f, spacing, &inside, &mut positions, &mut velocities)?;
    let mut phases = vec![0u8; positions.len()];
    let mut names = vec![f.name.clone()];
    let mut more_fluids = Vec::new();
    for (k, extra) in raw.fluids.iter().enumerate() {
        let e = extra.get_ref();
        let params = fluid_params(&ctx, e, extra.span())?;
        if resolution_of(&ctx, e)? != (h, spacing) {
            return Err(ctx.error(
                extra.span(),
                format!(
                    "every fluid needs the first fluid's spacing ({spacing}) and h ({h}): one neighbour structure serves them all"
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
    let emitters = emitters_of(&ctx, &raw.emitters, &names, spacing, &inside)?;
    if positions.is_empty() && emitters.is_empty() {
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
    let mut setup = Setup::new(fluid, spacing, positions);
    setup.h = h;
    setup.velocities = velocities;
    setup.more_fluids = more_fluids;
    setup.phases = phases;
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
    Ok(Scene {
        name,
        description: raw.description.unwrap_or_default(),
        setup,
        output,
        source: source.to_owned(),
    })
}
